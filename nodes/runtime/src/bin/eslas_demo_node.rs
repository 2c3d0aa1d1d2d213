//! `eslas_demo_node`: a tiny node for the interop tests and as an example of a thin node.
//!
//! Parameters (node `eslas_demo_node`):
//! - `object_id` (string, default `demo`), `properties` (string[]), `values` (double[], same
//!   length): the tuples of the Perception it publishes on `perception` every `period_s`
//!   (double, default 0.1 s), stamped with `node.now()` (sim time with `use_sim_time`).
//! - `use_sim_time` (bool): follow `/clock`.
//!
//! Every `geometry_msgs/Twist` received on `cmd_vel` is echoed on `~/echo` as a Perception
//! with tuples `cmd_vel/linear.x`, `cmd_vel/angular.z` and `clock/now_s` (node time).
//! In lockstep test mode (`lockstep: true`) it instead answers each Perception received on
//! `lockstep_in` with a MotorEffort of the same tick on `lockstep_out`, using [`TickJoin`].

use eslas_msgs::geometry_msgs::Twist;
use eslas_msgs::{MotorEffort, Perception, PerceptionTuple};
use eslas_runtime::{
    ros_error, ros_info, ros_warn, shutdown_signal, Node, NodeError, Qos, TickJoin,
};
use std::process::ExitCode;
use std::time::Duration;

struct Config {
    tuples: Vec<PerceptionTuple>,
    period_s: f64,
    lockstep: bool,
}

fn config(node: &Node) -> Result<Config, NodeError> {
    let p = node.params();
    let object = p.get_string("object_id", "demo")?;
    let properties = p.get_string_list("properties", &[])?;
    let values = p.get_f64_list("values", &[])?;
    if properties.len() != values.len() {
        return Err(p
            .invalid(
                "values",
                format!(
                    "has {} entries but 'properties' has {}",
                    values.len(),
                    properties.len()
                ),
            )
            .into());
    }
    let period_s = p.get_finite_f64("period_s", 0.1)?;
    if period_s <= 0.0 {
        return Err(p
            .invalid("period_s", format!("must be > 0, found {period_s}"))
            .into());
    }
    let lockstep = p.get_bool("lockstep", false)?;
    let tuples = properties
        .into_iter()
        .zip(values)
        .map(|(prop, v)| PerceptionTuple::new(object.clone(), prop, v))
        .collect();
    Ok(Config {
        tuples,
        period_s,
        lockstep,
    })
}

async fn run(node: &Node) -> Result<(), NodeError> {
    let cfg = config(node)?;
    let docs = [
        ("object_id", "Object id of the published tuples (string)"),
        (
            "properties",
            "Property ids of the published tuples (string[], as many as 'values')",
        ),
        (
            "values",
            "Values of the published tuples (double[], SI units of each property)",
        ),
        ("period_s", "Publishing period, s (> 0)"),
    ];
    node.declare_read_parameters(
        &docs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
        Vec::new(),
    );
    node.warn_unused_params();
    let mut stop = std::pin::pin!(shutdown_signal());
    if cfg.lockstep {
        let input = node.subscription::<Perception>("lockstep_in", Qos::Lockstep)?;
        let output = node.publisher::<MotorEffort>("lockstep_out", Qos::Lockstep)?;
        let mut join: TickJoin<Perception> = TickJoin::all(1);
        ros_info!(
            node,
            "lockstep echo on {} -> {}",
            input.topic(),
            output.topic()
        );
        loop {
            tokio::select! {
                sig = &mut stop => { ros_info!(node, "{sig}: shutting down"); return Ok(()); }
                p = input.recv() => {
                    let tick = p.tick;
                    if let Err(e) = join.insert(0, tick, p) {
                        ros_error!(node, "{e}");
                    }
                    while let Some(mut set) = join.pop_ready() {
                        let Some(p) = set.take(0) else { continue };
                        let effort = MotorEffort { stamp: p.stamp, tick: set.tick, effort: vec![p.tuples.len() as f64] };
                        if let Err(e) = output.publish(effort) {
                            ros_warn!(node, "{e}");
                        }
                    }
                }
            }
        }
    }
    let perception = node.publisher::<Perception>("perception", Qos::Default)?;
    let echo = node.publisher::<Perception>("~/echo", Qos::Default)?;
    let cmd_vel = node.subscription::<Twist>("cmd_vel", Qos::Default)?;
    ros_info!(
        node,
        "publishing {} every {} s; echoing {} on {}",
        perception.topic(),
        cfg.period_s,
        cmd_vel.topic(),
        echo.topic()
    );
    let mut timer = tokio::time::interval(Duration::from_secs_f64(cfg.period_s));
    let mut tick = 0u64;
    loop {
        tokio::select! {
            sig = &mut stop => { ros_info!(node, "{sig}: shutting down"); return Ok(()); }
            _ = timer.tick() => {
                let msg = Perception { stamp: node.now(), tick, tuples: cfg.tuples.clone() };
                tick += 1;
                if let Err(e) = perception.publish(msg) {
                    ros_warn!(node, "{e}");
                }
            }
            t = cmd_vel.recv() => {
                let now = node.now();
                ros_info!(node, "cmd_vel linear.x={} angular.z={} at {}.{:09}", t.linear.x, t.angular.z, now.sec, now.nanosec);
                let msg = Perception {
                    stamp: now,
                    tick,
                    tuples: vec![
                        PerceptionTuple::new("cmd_vel", "linear.x", t.linear.x),
                        PerceptionTuple::new("cmd_vel", "angular.z", t.angular.z),
                        PerceptionTuple::new("clock", "now_s", now.as_secs_f64()),
                    ],
                };
                if let Err(e) = echo.publish(msg) {
                    ros_warn!(node, "{e}");
                }
            }
        }
    }
}

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    eslas_runtime::run_node("eslas_demo_node", async |node: &Node| {
        run(node).await.map_err(|e| e.to_string())
    })
    .await
}
