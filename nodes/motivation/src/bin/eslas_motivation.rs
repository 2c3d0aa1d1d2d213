//! Node `eslas_motivation` (paper III-A): subscribes `perception`
//! (`eslas_msgs/msg/Perception`), publishes `motivation` (`eslas_msgs/msg/Motivation`).
//!
//! Parameters (the node's section of the parameter file): `lockstep` (bool, default false:
//! free-running) and the drive configuration of [`eslas_motivation::config`].
//!
//! QoS: `motivation` is always published `Qos::Lockstep` (reliable, transient-local: it
//! matches volatile and transient-local readers); `perception` is read `Qos::Lockstep` in
//! lockstep mode and `Qos::Default` (reliable, volatile: matches any reliable writer) when
//! free-running.
//!
//! The node is [`eslas_motivation::node::MotivationNode`] on the layer-node driver
//! ([`eslas_runtime::layer_node`]): a bad configuration stops it at start-up (exit code 1)
//! with an error naming the parameter, its file and line and what is allowed; a parameter
//! the node does not know is a warning; bad input is logged and the node keeps
//! running.

#![warn(missing_docs)]

#[tokio::main(flavor = "current_thread")] // why: eslas_runtime::run_node's doc
async fn main() -> std::process::ExitCode {
    eslas_runtime::layer_node::run::<eslas_motivation::node::MotivationNode>().await
}
