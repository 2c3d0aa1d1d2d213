//! The ROS 2 messages the `eslas_sim` node publishes, built from a [`World`] (pure, no DDS),
//! and the command multiplexer with its watchdog.
//!
//! Frames (REP 105): the world frame is `map`; odometry is perfect (no drift), so `odom`
//! coincides with `map` (identity `map -> odom` on `/tf_static`) and `odom -> base_link` is
//! the ground-truth robot pose. Ground-truth poses are `geometry_msgs/PoseStamped` in `map`.

use crate::world::{puck_id, World};
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::geometry_msgs::{
    Pose, PoseStamped, Quaternion, Transform, TransformStamped, Twist, Vector3,
};
use eslas_msgs::nav_msgs::Odometry;
use eslas_msgs::rosgraph_msgs::Clock;
use eslas_msgs::std_msgs::Header;
use eslas_msgs::tf2_msgs::TFMessage;

/// The world frame.
pub const MAP_FRAME: &str = "map";
/// The odometry frame.
pub const ODOM_FRAME: &str = "odom";
/// The robot frame.
pub const BASE_FRAME: &str = "base_link";

/// `/clock` at the world's current tick.
pub fn clock(world: &World) -> Clock {
    Clock {
        clock: world.stamp(),
    }
}

/// `odom`: pose of `base_link` in `odom`, twist (measured over the last tick) in `base_link`.
/// Small diagonal covariances mark the values as known.
pub fn odometry(world: &World) -> Odometry {
    let p = world.robot_pose();
    let (v, w) = world.robot_velocity();
    let mut odom = Odometry {
        header: Header::new(world.stamp(), ODOM_FRAME),
        child_frame_id: BASE_FRAME.to_string(),
        ..Default::default()
    };
    odom.pose.pose = Pose::planar(p.x_m, p.y_m, p.yaw_rad);
    odom.twist.twist = Twist::planar(v, w);
    for i in 0..6 {
        odom.pose.covariance.0[i * 7] = 1e-6;
        odom.twist.covariance.0[i * 7] = 1e-6;
    }
    odom
}

/// `/tf`: `odom -> base_link`.
pub fn odom_tf(world: &World) -> TFMessage {
    let p = world.robot_pose();
    TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(world.stamp(), ODOM_FRAME),
            child_frame_id: BASE_FRAME.to_string(),
            transform: Transform {
                translation: Vector3::new(p.x_m, p.y_m, 0.0),
                rotation: Quaternion::from_yaw(p.yaw_rad),
            },
        }],
    }
}

/// `/tf_static`: identity `map -> odom`, stamped `stamp`.
pub fn static_tf(stamp: Time) -> TFMessage {
    TFMessage {
        transforms: vec![TransformStamped {
            header: Header::new(stamp, MAP_FRAME),
            child_frame_id: ODOM_FRAME.to_string(),
            transform: Transform::default(),
        }],
    }
}

/// Ground-truth poses in `map`: `("robot", ...)`, `("goal", ...)` and `("puck<i>", ...)`,
/// published on `ground_truth/<name>`.
pub fn ground_truth_poses(world: &World) -> Vec<(String, PoseStamped)> {
    let stamp = world.stamp();
    let ps = |x, y, yaw| PoseStamped {
        header: Header::new(stamp, MAP_FRAME),
        pose: Pose::planar(x, y, yaw),
    };
    let r = world.robot_pose();
    let g = world.goal();
    let mut out = vec![
        ("robot".to_string(), ps(r.x_m, r.y_m, r.yaw_rad)),
        ("goal".to_string(), ps(g.x_m, g.y_m, 0.0)),
    ];
    for (i, p) in world.puck_poses().into_iter().enumerate() {
        out.push((puck_id(i), ps(p.x_m, p.y_m, p.yaw_rad)));
    }
    out
}

/// A velocity command for the robot.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// A `MotorEffort` vector, percent of the maxima.
    Effort(Vec<f64>),
    /// A `cmd_vel` twist: linear.x m/s, angular.z rad/s.
    Twist(f64, f64),
}

/// The latest command from either source, with a watchdog: a command older than
/// `timeout_s` (in whatever time base the caller uses, e.g. wall seconds) is replaced by a
/// stop.
#[derive(Debug, Clone)]
pub struct CommandMux {
    timeout_s: f64,
    latest: Option<(Command, f64)>,
}

impl CommandMux {
    /// A multiplexer whose commands expire after `timeout_s` (<= 0 or non-finite: never).
    pub fn new(timeout_s: f64) -> Self {
        Self {
            timeout_s,
            latest: None,
        }
    }

    /// Records `command` received at `now_s`.
    pub fn set(&mut self, command: Command, now_s: f64) {
        self.latest = Some((command, now_s));
    }

    /// The command in force at `now_s` (`None` = stop: nothing received, or it expired).
    pub fn current(&self, now_s: f64) -> Option<&Command> {
        let (c, t) = self.latest.as_ref()?;
        if self.timeout_s.is_finite() && self.timeout_s > 0.0 && now_s - t > self.timeout_s {
            None
        } else {
            Some(c)
        }
    }

    /// Forgets the command (the robot stops).
    pub fn clear(&mut self) {
        self.latest = None;
    }
}

/// Steps `world` once with `command` (`None` = stop), returning the step report.
pub fn step_with(world: &mut World, command: Option<&Command>) -> crate::world::StepReport {
    match command {
        Some(Command::Effort(e)) => world.step_with_status(&eslas_msgs::MotorEffort {
            stamp: world.stamp(),
            tick: world.tick(),
            effort: e.clone(),
        }),
        Some(Command::Twist(v, w)) => world.step_twist_with_status(*v, *w),
        None => world.step_twist_with_status(0.0, 0.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Pose2D, WorldConfig};

    #[test]
    fn messages_carry_the_world_state() {
        let mut w = World::new(WorldConfig::default()).unwrap();
        w.set_robot_pose(Pose2D::new(1.0, -0.5, 0.3)).unwrap();
        let o = odometry(&w);
        assert_eq!(o.header.frame_id, "odom");
        assert_eq!(o.child_frame_id, "base_link");
        assert!((o.pose.pose.position.x - 1.0).abs() < 1e-6);
        assert!((o.pose.pose.orientation.yaw() - 0.3).abs() < 1e-6);
        assert_eq!(o.header.stamp, w.stamp());
        assert!(clock(&w).clock.as_nanos() > 0, "/clock is never 0");
        let tf = odom_tf(&w);
        assert_eq!(tf.transforms[0].child_frame_id, "base_link");
        let gt = ground_truth_poses(&w);
        let names: Vec<&str> = gt.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["robot", "goal", "puck0"]);
        assert_eq!(gt[1].1.pose.position.x, w.config().goal_x_m);
        assert_eq!(static_tf(w.stamp()).transforms[0].header.frame_id, "map");
    }

    #[test]
    fn watchdog_expires_commands() {
        let mut m = CommandMux::new(0.5);
        assert!(m.current(0.0).is_none());
        m.set(Command::Twist(0.2, 0.0), 1.0);
        assert_eq!(m.current(1.4), Some(&Command::Twist(0.2, 0.0)));
        assert!(m.current(1.6).is_none());
        m.set(Command::Effort(vec![10.0, 0.0]), 2.0);
        assert_eq!(m.current(2.1), Some(&Command::Effort(vec![10.0, 0.0])));
        m.clear();
        assert!(m.current(2.1).is_none());
        let never = CommandMux::new(0.0);
        assert!(never.current(1e9).is_none());
    }

    #[test]
    fn step_with_commands() {
        let mut w = World::new(WorldConfig::default()).unwrap();
        for _ in 0..20 {
            step_with(&mut w, Some(&Command::Twist(0.3, 0.0)));
        }
        assert!((w.robot_velocity().0 - 0.3).abs() < 1e-3);
        let r = step_with(&mut w, Some(&Command::Effort(vec![f64::NAN])));
        assert!(r.input_error.is_some());
        for _ in 0..20 {
            step_with(&mut w, None);
        }
        assert!(w.robot_velocity().0.abs() < 1e-6);
    }
}
