//! `eslas_sim_reset [--ros-args ...]`: calls the simulator's `reset` service
//! (std_srvs/srv/Empty), retrying until the server is discovered, and waits for the RESET
//! `episode_event` it causes. Prints `reset: episode <n> ended at tick <k>` and exits 0, or
//! exits 1 after `timeout_s` (parameter, wall seconds > 0, default 10; a bad value is an
//! error naming it, read by `eslas_runtime::config` as every node's configuration). For
//! users and scripts without the ROS 2 command line tools (`ros2 service call /reset
//! std_srvs/srv/Empty` does the same).

use eslas_msgs::std_srvs::{EmptyRequest, EmptyResponse};
use eslas_msgs::EpisodeEvent;
use eslas_runtime::config::{self as loader, Violation};
use eslas_runtime::{Node, NodeError, Qos};
use serde::Deserialize;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The tool's parameters (see the module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
#[serde(default)]
struct Config {
    /// Give up after this long, wall seconds, > 0.
    timeout_s: f64,
}

impl Default for Config {
    fn default() -> Self {
        Self { timeout_s: 10.0 }
    }
}

async fn run(node: &Node) -> Result<EpisodeEvent, String> {
    let p = node.params();
    let config: Config = loader::load_effective(p).map_err(|e| format!("configuration: {e}"))?;
    let timeout_s = config.timeout_s;
    if !timeout_s.is_finite() || timeout_s <= 0.0 {
        let v = Violation::new("timeout_s", timeout_s, "a finite double > 0");
        return Err(format!("configuration: {}", loader::locate(p, v)));
    }
    node.declare_read_parameters(
        &eslas_runtime::param_server::field_docs(&[
            include_str!("eslas_sim_reset.rs"),
            include_str!("../config.rs"),
        ]),
        Vec::new(),
    );
    node.warn_unused_params();
    let events = node
        .subscription::<EpisodeEvent>("episode_event", Qos::Default)
        .map_err(|e| e.to_string())?;
    let client = node
        .service_client::<EmptyRequest, EmptyResponse>("reset", "std_srvs", "Empty")
        .map_err(|e| e.to_string())?;
    let start = Instant::now();
    let left = || Duration::from_secs_f64(timeout_s).saturating_sub(start.elapsed());
    loop {
        if left().is_zero() {
            return Err(format!(
                "no answer from {} within {timeout_s} s",
                client.service()
            ));
        }
        match client
            .call(
                EmptyRequest::default(),
                Duration::from_millis(500).min(left()),
            )
            .await
        {
            Ok(_) => break,
            Err(NodeError::Timeout { .. }) => continue,
            Err(e) => return Err(e.to_string()),
        }
    }
    loop {
        match tokio::time::timeout(left(), events.recv()).await {
            Ok(ev) if ev.outcome == EpisodeEvent::RESET => return Ok(ev),
            Ok(_) => continue,
            Err(_) => {
                return Err(format!(
                    "reset answered but no RESET event on {} within {timeout_s} s",
                    events.topic()
                ))
            }
        }
    }
}

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    eslas_runtime::run_node("eslas_sim_reset", async |node: &Node| {
        let ev = run(node).await?;
        println!(
            "reset: episode {} ended at tick {} after {:.1} s",
            ev.episode, ev.tick, ev.duration_s
        );
        Ok(())
    })
    .await
}
