//! `eslas_input_abstractor`: the Input Abstractor (paper IV-B) for any ROS 2 robot. It turns
//! `odom` (nav_msgs/Odometry) plus one geometry_msgs/PoseStamped topic per object into
//! `perception` (eslas_msgs/Perception) tuples like the simulator's (`eslas_sim::bridge`).
//!
//! Parameters (node `eslas_input_abstractor`):
//! - `objects` (string[], default `["goal", "puck0"]`): object ids.
//! - `object_topics` (string[], same length, default `["goal_pose", "puck0_pose"]`): the
//!   PoseStamped topic of each object (poses in `frame_id`).
//! - `goal_object` (string, default `goal`; `off` = none): `goal_distance` and
//!   `behind_angle` are measured to it.
//! - `odom_topic` (string, default `odom`).
//! - `frame_id` (string, default `odom`; `off` = no frame check, e.g. for `eslas_sim`'s
//!   `ground_truth/*` in `map`, which coincides with its `odom`).
//! - `max_age_s` (double > 0, default 1; `off` = never): staler object poses (against the
//!   odometry stamp), seconds, are left out.
//! - `period_s` (double > 0, default 0.1): perception period, seconds (wall time or sim
//!   time, as the node's clock); the tick counts perceptions from 0 and the stamp is the
//!   node's time.
//!
//! Read by the project's one loader (`eslas_runtime::config`): a bad configuration (a wrong
//! type or range, lengths that differ, duplicate ids, invalid topic names) stops the node
//! (`configuration: ...`, exit code 1) naming the parameter, where it was set and what is
//! allowed; an unknown name is a warning. Bad messages (NaN, wrong frame) are logged and
//! ignored.

use eslas_msgs::geometry_msgs::PoseStamped;
use eslas_msgs::nav_msgs::Odometry;
use eslas_msgs::Perception;
use eslas_runtime::config::{self as loader, ConfigError, Violation};
use eslas_runtime::{ros_error, ros_info, ros_warn, shutdown_signal, Node, Qos};
use eslas_sim::bridge::{InputAbstractor, InputAbstractorConfig};
use eslas_sim::node_main;
use serde::Deserialize;
use std::process::ExitCode;
use std::time::Duration;

/// The node's parameters (see the module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
#[serde(default)]
struct Config {
    /// Object ids.
    objects: Vec<String>,
    /// The PoseStamped topic of each object.
    object_topics: Vec<String>,
    /// The object `goal_distance` is measured to; `None`: none.
    goal_object: Option<String>,
    /// The odometry topic.
    odom_topic: String,
    /// The frame of every pose; `None`: no check.
    frame_id: Option<String>,
    /// Object poses older than this are left out, seconds, > 0; `None`: never.
    max_age_s: Option<f64>,
    /// Perception period, seconds, > 0.
    period_s: f64,
}

impl Default for Config {
    fn default() -> Self {
        let core = InputAbstractorConfig::default();
        Self {
            objects: core.objects,
            object_topics: vec!["goal_pose".into(), "puck0_pose".into()],
            goal_object: Some(core.goal_object),
            odom_topic: "odom".into(),
            frame_id: Some(core.frame_id),
            max_age_s: Some(core.max_age_s),
            period_s: 0.1,
        }
    }
}

impl Config {
    /// The checked configuration of the node's parameters.
    fn load(node: &Node) -> Result<Self, ConfigError> {
        let p = node.params();
        let c: Self = loader::load_effective(p)?;
        c.validate(node).map_err(|v| loader::locate(p, v))?;
        Ok(c)
    }

    fn validate(&self, node: &Node) -> Result<(), Violation> {
        if self.object_topics.len() != self.objects.len() {
            return Err(Violation::new(
                "object_topics",
                format!("{} topics", self.object_topics.len()),
                format!("one topic per object ({})", self.objects.len()),
            ));
        }
        for (o, t) in self.objects.iter().zip(&self.object_topics) {
            if let Err(e) = node.resolve(t) {
                return Err(Violation::new(
                    "object_topics",
                    format!("'{t}' for object '{o}'"),
                    format!("a valid topic name ({e})"),
                ));
            }
        }
        if let Some(v) = self.max_age_s {
            if !v.is_finite() || v <= 0.0 {
                return Err(Violation::new(
                    "max_age_s",
                    v,
                    "a finite double > 0, or 'off'",
                ));
            }
        }
        if !self.period_s.is_finite() || self.period_s <= 0.0 {
            return Err(Violation::new(
                "period_s",
                self.period_s,
                "a finite double > 0",
            ));
        }
        for (name, v) in [
            ("goal_object", &self.goal_object),
            ("frame_id", &self.frame_id),
        ] {
            if v.as_deref() == Some("") {
                return Err(Violation::new(name, "an empty string", "a name, or 'off'"));
            }
        }
        // the core's own checks (ids unique and not reserved, the goal among them)
        if let Err(e) = InputAbstractorConfig::validate(&self.core()) {
            return Err(Violation::new(
                "objects",
                format!("{:?}", self.objects),
                e.to_string(),
            ));
        }
        Ok(())
    }

    /// The Input Abstractor's configuration ("" and 0 are the core's "none").
    fn core(&self) -> InputAbstractorConfig {
        InputAbstractorConfig {
            objects: self.objects.clone(),
            goal_object: self.goal_object.clone().unwrap_or_default(),
            frame_id: self.frame_id.clone().unwrap_or_default(),
            max_age_s: self.max_age_s.unwrap_or(0.0),
        }
    }
}

async fn run(node: &Node, c: Config) -> Result<(), String> {
    let config = c.core();
    let (objects, topics) = (c.objects, c.object_topics);
    let odom_topic = c.odom_topic;
    let period_s = c.period_s;
    let mut abstractor = InputAbstractor::new(config).map_err(|e| e.to_string())?;
    node.declare_read_parameters(
        &eslas_runtime::param_server::field_docs(&[
            include_str!("eslas_input_abstractor.rs"),
            include_str!("../config.rs"),
        ]),
        Vec::new(),
    );
    node.warn_unused_params();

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
    let (node, config) = match node_main::start("eslas_input_abstractor", Config::load).await {
        Ok(started) => started,
        Err(code) => return code,
    };
    let result = run(&node, config).await;
    node_main::finish(node, result).await
}
