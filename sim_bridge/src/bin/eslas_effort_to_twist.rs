//! `eslas_effort_to_twist`: drives any differential-drive ROS 2 robot from ESLAS motor
//! efforts. Each `motor_effort` (eslas_msgs/MotorEffort, `[tangent %, rotation %]`) becomes
//! a `cmd_vel` (geometry_msgs/Twist) with the configured maxima (`eslas_sim::bridge`).
//!
//! Parameters (node `eslas_effort_to_twist`):
//! - `max_speed_mps` (double, default 0.5): linear.x at effort 100 %.
//! - `max_turn_rate_radps` (double, default pi/2): angular.z at effort 100 %.
//! - `stop_after_s` (double, default 0.5, 0 = never): when no effort came for this long
//!   (wall time), one zero Twist is published so the robot stops.
//!
//! A bad effort (NaN, wrong length, out of range) is logged and a zero Twist is published.

use eslas_msgs::geometry_msgs::Twist;
use eslas_msgs::MotorEffort;
use eslas_runtime::{ros_error, ros_info, ros_warn, shutdown_signal, Node, Qos, RosArgs};
use eslas_sim::bridge::{effort_to_twist, TwistLimits};
use std::process::ExitCode;
use std::time::{Duration, Instant};

async fn run(node: &Node) -> Result<(), String> {
    let p = node.params();
    let limits = TwistLimits {
        max_speed_mps: p
            .get_finite_f64("max_speed_mps", 0.5)
            .map_err(|e| e.to_string())?,
        max_turn_rate_radps: p
            .get_finite_f64("max_turn_rate_radps", std::f64::consts::FRAC_PI_2)
            .map_err(|e| e.to_string())?,
    };
    limits.validate().map_err(|e| e.to_string())?;
    let stop_after_s = p
        .get_finite_f64("stop_after_s", 0.5)
        .map_err(|e| e.to_string())?;
    if stop_after_s < 0.0 {
        return Err(format!(
            "parameter stop_after_s = {stop_after_s} must be >= 0"
        ));
    }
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
                    if stop_after_s > 0.0 && t.elapsed().as_secs_f64() > stop_after_s {
                        ros_info!(node, "no motor_effort for {stop_after_s} s: robot stops");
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
    let args = match RosArgs::from_env() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("eslas_effort_to_twist: {e}");
            return ExitCode::from(2);
        }
    };
    let node = match Node::new("eslas_effort_to_twist", &args) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("eslas_effort_to_twist: {e}");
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
