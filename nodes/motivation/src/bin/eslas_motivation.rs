//! Node `eslas_motivation` (paper III-A): subscribes `perception`
//! (`eslas_msgs/msg/Perception`), publishes `motivation` (`eslas_msgs/msg/Motivation`).
//!
//! Parameters (the node's section of the parameter file): `lockstep` (bool, default false:
//! free-running) and the drive configuration of [`eslas_motivation::config`].
//!
//! QoS: `motivation` is always published [`Qos::Lockstep`] (reliable, transient-local: it
//! matches volatile and transient-local readers); `perception` is read [`Qos::Lockstep`] in
//! lockstep mode and [`Qos::Default`] (reliable, volatile: matches any reliable writer) when
//! free-running.
//!
//! A bad configuration stops the node at start-up (exit code 1) with an error naming the
//! parameter, its file and line and what is allowed; a parameter the node does not know is
//! a warning. Bad input is logged and the node keeps running.

#![warn(missing_docs)]

use std::collections::HashMap;
use std::process::ExitCode;

use eslas_motivation::driver::config_from_parameters;
use eslas_motivation::{Handled, Mode, MotivationCore, MotivationDriver, MotivationWarning};
use eslas_msgs::{Motivation, Perception};
use eslas_runtime::{ros_debug, ros_error, ros_info, ros_warn, shutdown_signal, Node, Qos};

const NODE_NAME: &str = "eslas_motivation";

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    eslas_runtime::run_node(NODE_NAME, run).await
}

async fn run(node: &Node) -> Result<(), String> {
    let params = node.params();
    let lockstep = params
        .get_bool("lockstep", false)
        .map_err(|e| e.to_string())?;
    let config = config_from_parameters(params).map_err(|e| format!("configuration: {e}"))?;
    let core = MotivationCore::new(config).map_err(|e| format!("configuration: {e}"))?;
    node.warn_unused_params();
    let mode = if lockstep {
        Mode::Lockstep
    } else {
        Mode::FreeRunning
    };
    let sub_qos = if lockstep {
        Qos::Lockstep
    } else {
        Qos::Default
    };
    let sub = node
        .subscription::<Perception>("perception", sub_qos.clone())
        .map_err(|e| e.to_string())?;
    let publ = node
        .publisher::<Motivation>("motivation", Qos::Lockstep)
        .map_err(|e| e.to_string())?;
    ros_info!(
        node,
        "{mode:?} mode: {} (QoS {}) -> {} (QoS lockstep); drives: {}",
        sub.topic(),
        sub_qos.name(),
        publ.topic(),
        core.config()
            .drives
            .iter()
            .map(|d| d.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut driver = MotivationDriver::new(core, mode);
    let mut counts: HashMap<String, u64> = HashMap::new();
    let mut stale: u64 = 0;
    let mut stop = std::pin::pin!(shutdown_signal());
    loop {
        tokio::select! {
            sig = &mut stop => {
                ros_info!(node, "{sig}: shutting down");
                return Ok(());
            }
            p = sub.recv() => {
                match driver.on_perception(p) {
                    Handled::Answered(m) => {
                        log_warnings(node, driver.core().warnings(), &mut counts);
                        let tick = m.tick;
                        if let Err(e) = publ.publish_async(m).await {
                            ros_error!(node, "tick {tick}: {e}");
                        }
                    }
                    Handled::Stale { tick } => {
                        stale += 1;
                        if stale.is_power_of_two() {
                            ros_warn!(node, "lockstep: perception of tick {tick} already answered or too old; ignored ({stale} so far)");
                        }
                    }
                }
            }
        }
    }
}

/// Logs each kind of warning at its 1st, 10th, 100th... occurrence (out-of-sight
/// properties at debug level), so a steady condition does not flood the log.
fn log_warnings(node: &Node, warnings: &[MotivationWarning], counts: &mut HashMap<String, u64>) {
    for w in warnings {
        let key = match w {
            MotivationWarning::NonFiniteValue {
                object, property, ..
            } => format!("nan {object}.{property}"),
            MotivationWarning::StampNotAdvancing { .. } => "stamp".to_string(),
            MotivationWarning::TimeWentBackwards { .. } => "back".to_string(),
            MotivationWarning::PropertyMissing { drive, property } => {
                format!("missing {drive} {property}")
            }
            MotivationWarning::EvaluationFailed { drive, .. } => format!("eval {drive}"),
        };
        let n = counts.entry(key).or_insert(0);
        *n += 1;
        if !is_power_of_ten(*n) {
            continue;
        }
        if matches!(w, MotivationWarning::PropertyMissing { .. }) {
            ros_debug!(node, "{w} ({n} times)");
        } else {
            ros_warn!(node, "{w} ({n} times)");
        }
    }
}

/// 1, 10, 100, ...
fn is_power_of_ten(n: u64) -> bool {
    let digits = n.to_string();
    digits.starts_with('1') && digits[1..].bytes().all(|b| b == b'0')
}
