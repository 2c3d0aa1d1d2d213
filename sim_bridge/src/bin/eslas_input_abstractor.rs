//! `eslas_input_abstractor`: the Input Abstractor (paper IV-B) for any ROS 2 robot. It turns
//! `odom` (nav_msgs/Odometry) plus one geometry_msgs/PoseStamped topic per object into
//! `perception` (eslas_msgs/Perception) tuples like the simulator's (`eslas_sim::bridge`).
//!
//! Parameters (node `eslas_input_abstractor`):
//! - `objects` (string[], default `["goal", "puck0"]`): object ids.
//! - `object_topics` (string[], same length, default `["goal_pose", "puck0_pose"]`): the
//!   PoseStamped topic of each object (poses in `frame_id`).
//! - `goal_object` (string, default `goal`, "" = none): `goal_distance` and `behind_angle`
//!   are measured to it.
//! - `odom_topic` (string, default `odom`), `frame_id` (string, default `odom`; "" = no
//!   frame check, e.g. for `eslas_sim`'s `ground_truth/*` in `map`, which coincides with its
//!   `odom`), `max_age_s` (double, default 1): staler poses are left out.
//! - `period_s` (double, default 0.1): perception period (wall time or sim time, as the
//!   node's clock); the tick counts perceptions from 0 and the stamp is the node's time.
//!
//! Bad messages (NaN, wrong frame) are logged and ignored; a bad configuration (lengths
//! differ, invalid topic names, duplicate ids) stops the node with an error naming it.

use eslas_msgs::geometry_msgs::PoseStamped;
use eslas_msgs::nav_msgs::Odometry;
use eslas_msgs::Perception;
use eslas_runtime::{ros_error, ros_info, ros_warn, shutdown_signal, Node, Qos, RosArgs};
use eslas_sim::bridge::{InputAbstractor, InputAbstractorConfig};
use std::process::ExitCode;
use std::time::Duration;

async fn run(node: &Node) -> Result<(), String> {
    let p = node.params();
    let e = |e: eslas_runtime::ParamError| e.to_string();
    let objects = p
        .get_string_list("objects", &["goal", "puck0"])
        .map_err(e)?;
    let topics = p
        .get_string_list("object_topics", &["goal_pose", "puck0_pose"])
        .map_err(e)?;
    if objects.len() != topics.len() {
        return Err(format!(
            "parameter object_topics has {} entries but objects has {}",
            topics.len(),
            objects.len()
        ));
    }
    let config = InputAbstractorConfig {
        objects: objects.clone(),
        goal_object: p.get_string("goal_object", "goal").map_err(e)?,
        frame_id: p.get_string("frame_id", "odom").map_err(e)?,
        max_age_s: p.get_finite_f64("max_age_s", 1.0).map_err(e)?,
    };
    let odom_topic = p.get_string("odom_topic", "odom").map_err(e)?;
    let period_s = p.get_finite_f64("period_s", 0.1).map_err(e)?;
    if period_s <= 0.0 {
        return Err(format!("parameter period_s = {period_s} must be > 0"));
    }
    let mut abstractor = InputAbstractor::new(config).map_err(|e| e.to_string())?;
    node.warn_unused_params();
    for (o, t) in objects.iter().zip(&topics) {
        node.resolve(t)
            .map_err(|e| format!("object_topics entry `{t}` for object `{o}`: {e}"))?;
    }

    let odom = node
        .subscription::<Odometry>(&odom_topic, Qos::SensorData)
        .map_err(|e| e.to_string())?;
    let out = node
        .publisher::<Perception>("perception", Qos::Lockstep)
        .map_err(|e| e.to_string())?;
    let (tx, mut rx) = tokio::sync::mpsc::channel::<(usize, PoseStamped)>(64);
    let mut tasks = Vec::new();
    for (i, t) in topics.iter().enumerate() {
        let sub = node
            .subscription::<PoseStamped>(t, Qos::SensorData)
            .map_err(|e| e.to_string())?;
        ros_info!(node, "object `{}` <- {}", objects[i], sub.topic());
        let tx = tx.clone();
        tasks.push(tokio::spawn(async move {
            loop {
                let msg = sub.recv().await;
                if tx.send((i, msg)).await.is_err() {
                    break;
                }
            }
        }));
    }
    ros_info!(
        node,
        "robot <- {}; perception -> {} every {period_s} s",
        odom.topic(),
        out.topic()
    );
    let mut stop = std::pin::pin!(shutdown_signal());
    let mut timer = tokio::time::interval(Duration::from_secs_f64(period_s));
    let mut tick = 0u64;
    let mut waiting_warned = false;
    // A topic nobody publishes (a typo in object_topics) gets a warning after 5 s.
    let mut seen = vec![false; objects.len()];
    let mut unseen_check = tokio::time::interval(Duration::from_secs(5));
    unseen_check.tick().await;
    let mut unseen_warned = false;
    let result = loop {
        tokio::select! {
            sig = &mut stop => {
                ros_info!(node, "{sig}: shutting down");
                break Ok(());
            }
            o = odom.recv() => {
                if let Err(err) = abstractor.update_odometry(&o) {
                    ros_error!(node, "odometry ignored: {err}");
                }
            }
            Some((i, pose)) = rx.recv() => {
                seen[i] = true;
                if let Err(err) = abstractor.update_object(&objects[i], &pose) {
                    ros_error!(node, "pose ignored: {err}");
                }
            }
            _ = unseen_check.tick(), if !unseen_warned => {
                for (i, o) in objects.iter().enumerate() {
                    if !seen[i] {
                        ros_warn!(node, "object `{o}`: nothing received on `{}` for 5 s (check object_topics)", topics[i]);
                    }
                }
                unseen_warned = true;
            }
            _ = timer.tick() => {
                match abstractor.perception(tick, node.now()) {
                    Some(p) => {
                        if let Err(err) = out.publish(p) {
                            ros_warn!(node, "{err}");
                        }
                        tick += 1;
                    }
                    None if !waiting_warned => {
                        ros_info!(node, "waiting for the first odometry on {}", odom.topic());
                        waiting_warned = true;
                    }
                    None => {}
                }
            }
        }
    };
    for t in tasks {
        t.abort();
    }
    result
}

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    let args = match RosArgs::from_env() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("eslas_input_abstractor: {e}");
            return ExitCode::from(2);
        }
    };
    let node = match Node::new("eslas_input_abstractor", &args) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("eslas_input_abstractor: {e}");
            return ExitCode::FAILURE;
        }
    };
    let code = match run(&node).await {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            ros_error!(node, "{e}");
            ExitCode::from(2)
        }
    };
    node.shutdown().await;
    code
}
