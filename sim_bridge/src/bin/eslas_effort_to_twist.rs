//! `eslas_effort_to_twist`: drives any differential-drive ROS 2 robot from ESLAS motor
//! efforts. Each `motor_effort` (eslas_msgs/MotorEffort, `[tangent %, rotation %]`) becomes
//! a `cmd_vel` (geometry_msgs/Twist) with the configured maxima (`eslas_sim::bridge`).
//!
//! Parameters (node `eslas_effort_to_twist`):
//! - `max_speed_mps` (double, default 0.5): linear.x at effort 100 %.
//! - `max_turn_rate_radps` (double, default pi/2): angular.z at effort 100 %.
//! - `stop_after_s` (double > 0, default 0.5; `off` = never): when no effort came for this
//!   long (wall seconds), one zero Twist is published so the robot stops.
//!
//! Read by the project's one loader (`eslas_runtime::config`): a bad value stops the node
//! (`configuration: ...`, exit code 1) naming the parameter, where it was set and what is
//! allowed; an unknown name is a warning.
//!
//! A bad effort (NaN, wrong length, out of range) is logged and a zero Twist is published.

use eslas_msgs::geometry_msgs::Twist;
use eslas_msgs::MotorEffort;
use eslas_runtime::config::{self as loader, ConfigError, Violation};
use eslas_runtime::{ros_error, ros_info, ros_warn, shutdown_signal, Node, Qos};
use eslas_sim::bridge::{effort_to_twist, TwistLimits};
use eslas_sim::node_main;
use serde::Deserialize;
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The node's parameters (see the module docs).
#[derive(Debug, Clone, PartialEq, serde::Serialize, Deserialize)]
#[serde(default)]
struct Config {
    /// linear.x at effort 100 %, m/s, > 0.
    max_speed_mps: f64,
    /// angular.z at effort 100 %, rad/s, > 0.
    max_turn_rate_radps: f64,
    /// Wall seconds without an effort before one zero Twist, > 0; `None` (`off`): never.
    stop_after_s: Option<f64>,
}

impl Default for Config {
    fn default() -> Self {
        let limits = TwistLimits::default();
        Self {
            max_speed_mps: limits.max_speed_mps,
            max_turn_rate_radps: limits.max_turn_rate_radps,
            stop_after_s: Some(0.5),
        }
    }
}

impl Config {
    /// The checked configuration of the node's parameters.
    fn load(node: &Node) -> Result<Self, ConfigError> {
        let p = node.params();
        let c: Self = loader::load_effective(p)?;
        c.validate().map_err(|v| loader::locate(p, v))?;
        Ok(c)
    }

    fn validate(&self) -> Result<(), Violation> {
        for (name, v) in [
            ("max_speed_mps", self.max_speed_mps),
            ("max_turn_rate_radps", self.max_turn_rate_radps),
        ] {
            if !v.is_finite() || v <= 0.0 {
                return Err(Violation::new(name, v, "a finite double > 0"));
            }
        }
        match self.stop_after_s {
            Some(v) if !v.is_finite() || v <= 0.0 => Err(Violation::new(
                "stop_after_s",
                v,
                "a finite double > 0, or 'off'",
            )),
            _ => Ok(()),
        }
    }
}

async fn run(node: &Node, config: Config) -> Result<(), String> {
    let limits = TwistLimits {
        max_speed_mps: config.max_speed_mps,
        max_turn_rate_radps: config.max_turn_rate_radps,
    };
    limits.validate().map_err(|e| e.to_string())?;
    let stop_after_s = config.stop_after_s;
    node.declare_read_parameters(
        &eslas_runtime::param_server::field_docs(&[
            include_str!("eslas_effort_to_twist.rs"),
            include_str!("../config.rs"),
        ]),
        Vec::new(),
    );
    node.warn_unused_params();
    // A best-effort reader matches reliable and best-effort (and transient-local) writers.
    let efforts = node
        .subscription::<MotorEffort>("motor_effort", Qos::SensorData)
        .map_err(|e| e.to_string())?;
    let cmd_vel = node
        .publisher::<Twist>("cmd_vel", Qos::Default)
        .map_err(|e| e.to_string())?;
    ros_info!(
        node,
        "{} -> {}: 100 % = {} m/s, {} rad/s",
        efforts.topic(),
        cmd_vel.topic(),
        limits.max_speed_mps,
        limits.max_turn_rate_radps
    );
    let mut stop = std::pin::pin!(shutdown_signal());
    let mut last: Option<Instant> = None;
    let mut check = tokio::time::interval(Duration::from_millis(50));
    loop {
        tokio::select! {
            sig = &mut stop => {
                ros_info!(node, "{sig}: stopping the robot and shutting down");
                let _ = cmd_vel.publish(Twist::default());
                return Ok(());
            }
            e = efforts.recv() => {
                let twist = match effort_to_twist(&e, &limits) {
                    Ok(t) => t,
                    Err(err) => {
                        ros_error!(node, "motor_effort of tick {} ignored, robot stops: {err}", e.tick);
                        Twist::default()
                    }
                };
                if let Err(err) = cmd_vel.publish(twist) {
                    ros_warn!(node, "{err}");
                }
                last = Some(Instant::now());
            }
            _ = check.tick() => {
                if let Some(t) = last {
                    if let Some(after_s) = stop_after_s.filter(|s| t.elapsed().as_secs_f64() > *s) {
                        ros_info!(node, "no motor_effort for {after_s} s: robot stops");
                        if let Err(err) = cmd_vel.publish(Twist::default()) {
                            ros_warn!(node, "{err}");
                        }
                        last = None;
                    }
                }
            }
        }
    }
}

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    let (node, config) = match node_main::start("eslas_effort_to_twist", Config::load).await {
        Ok(started) => started,
        Err(code) => return code,
    };
    let result = run(&node, config).await;
    node_main::finish(node, result).await
}
