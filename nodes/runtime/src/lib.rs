//! ROS 2 node runtime shared by every ESLAS node: `--ros-args`, parameters, names, QoS,
//! time, logging, shutdown and the lockstep tick protocol (docs/interfaces.md).
//!
//! A node binary is a thin wrapper:
//!
//! ```no_run
//! use eslas_runtime::{ros_info, ros_warn, shutdown_signal, Node, Qos, RosArgs};
//! use eslas_msgs::geometry_msgs::Twist;
//!
//! #[tokio::main(flavor = "current_thread")] // why: `run_node`'s doc
//! async fn main() -> std::process::ExitCode {
//!     let args = match RosArgs::from_env() {
//!         Ok(a) => a,
//!         Err(e) => { eprintln!("{e}"); return std::process::ExitCode::from(2); }
//!     };
//!     let node = match Node::new("my_node", &args) {
//!         Ok(n) => n,
//!         Err(e) => { eprintln!("{e}"); return std::process::ExitCode::FAILURE; }
//!     };
//!     let cmd = node.subscription::<Twist>("cmd_vel", Qos::Default).expect("subscription");
//!     let mut stop = std::pin::pin!(shutdown_signal());
//!     loop {
//!         tokio::select! {
//!             sig = &mut stop => { ros_info!(node, "{sig}: shutting down"); break; }
//!             t = cmd.recv() => ros_info!(node, "cmd_vel {:.2} m/s at {:?}", t.linear.x, node.now()),
//!         }
//!     }
//!     node.shutdown().await;
//!     std::process::ExitCode::SUCCESS
//! }
//! ```
//!
//! Pieces:
//! - [`RosArgs`]: the ROS 2 command line (`--ros-args -r/-p/--params-file/--log-level`).
//! - [`Parameters`]: typed getters with defaults; errors name the parameter, file and line.
//! - [`config`]: a layer's typed, nested configuration struct from its parameters ([`config::load`]).
//! - [`Node`]: participant from `ROS_DOMAIN_ID` / `ROS_AUTOMATIC_DISCOVERY_RANGE` /
//!   `ROS_LOCALHOST_ONLY`, name resolution with remaps, [`Qos`] profiles on both ends,
//!   publishers/subscriptions of `eslas_msgs` types, services, sim time, `/rosout`.
//! - [`shutdown_signal`]: SIGINT / SIGTERM.
//! - [`TickJoin`]: the lockstep input join (pure, no DDS), with its window of usable ticks.
//! - [`drops`]: the counts of dropped messages per topic and reason, logged rate-limited.
//! - [`layer_node`]: the driver of a layer node (motivation, strategy, AMAF): its loop,
//!   lockstep join, persistence, configuration policy and shutdown; a layer implements
//!   [`LayerNode`] and its binary calls [`layer_node::run`].
//! - [`isolation`]: is DDS traffic confined to this machine (the DDS tests' guard).
//!
//! Feature `dds` (default): everything above. Without it (`default-features = false`) the
//! crate is its DDS-free part, what the layer cores build on: [`RosArgs`], [`Parameters`]
//! and parameter files, [`names`], [`TickJoin`], [`yaml`], [`isolation`].

#![warn(missing_docs)]

pub mod args;
pub mod checkpoint;
pub mod config;
pub mod drops;
pub mod isolation;
#[cfg(feature = "dds")]
pub mod layer_node;
#[cfg(feature = "dds")]
pub mod log;
pub mod names;
#[cfg(feature = "dds")]
pub mod node;
#[cfg(feature = "dds")]
pub mod param_server;
pub mod params;
#[cfg(feature = "dds")]
pub mod qos;
pub mod strict;
#[doc(hidden)]
pub mod test_support;
pub mod tick;
#[cfg(feature = "dds")]
pub mod time;
pub mod yaml;

pub use args::{ArgsError, LogLevel, RosArgs};
pub use config::{ConfigError, Violation};
pub use drops::{DropLog, DropReason};
#[cfg(feature = "dds")]
pub use layer_node::{LayerNode, Pacing, Route, Save};
#[cfg(feature = "dds")]
pub use log::{init_tracing, Logger};
pub use names::{NameError, NameResolver, Remap};
#[cfg(feature = "dds")]
pub use node::{
    run_node, shutdown_signal, DdsEnv, DiscoveryRange, Node, NodeError, Publisher, RequestId,
    ServiceClient, ServiceServer, Subscription, WriterId,
};
#[cfg(feature = "dds")]
pub use param_server::{ParamChange, ParamSpec, Range};
pub use params::{ParamError, ParamValue, Parameters};
#[cfg(feature = "dds")]
pub use qos::Qos;
pub use tick::{Insert, TickJoin, TickJoinError, TickSet};
#[cfg(feature = "dds")]
pub use time::Clock;

/// Re-export of ros2-client for escape hatches ([`Node::with_ros_node`]).
#[cfg(feature = "dds")]
pub use ros2_client;
