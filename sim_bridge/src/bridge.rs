//! The bridge to other ROS 2 robots, as pure conversions (the node binaries
//! `eslas_input_abstractor` and `eslas_effort_to_twist` only move messages):
//!
//! - [`InputAbstractor`] (paper IV-B): `nav_msgs/Odometry` of any robot plus object poses
//!   (`geometry_msgs/PoseStamped`, one topic per object) -> [`Perception`] tuples with the
//!   same ids and properties as the simulator: `<object>.angle`, `<object>.distance`,
//!   `<object>.goal_distance`, `<object>.behind_angle` and the approach way's
//!   `<object>_approach.angle` / `.distance` (objects other than the goal, once the goal
//!   pose is known; [`crate::geom::behind_angle`], [`crate::geom::approach_path`]),
//!   `robot.speed`, `robot.turn_rate`. Object poses must be in the odometry's frame (no tf
//!   lookups); stale object poses are left out.
//! - [`effort_to_twist`]: `MotorEffort` `[tangent %, rotation %]` -> `cmd_vel` Twist with
//!   configured maxima; a bad effort gives an error and a zero Twist (the robot stops).

use crate::geom::{behind_angle, Pose2D};
use crate::world::{
    approach_id, approach_tuples, effort_to_speeds, WorldError, PROP_ANGLE, PROP_BEHIND_ANGLE,
    PROP_DISTANCE, PROP_GOAL_DISTANCE, PROP_SPEED, PROP_TURN_RATE, ROBOT_ID,
};
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::geometry_msgs::{PoseStamped, Quaternion, Twist};
use eslas_msgs::nav_msgs::Odometry;
use eslas_msgs::{MotorEffort, Perception, PerceptionTuple};
use thiserror::Error;

/// A message or configuration the bridge cannot use.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BridgeError {
    /// An object id that is not configured.
    #[error("unknown object `{0}` (not in the configured objects)")]
    UnknownObject(String),
    /// A pose is in another frame than the odometry.
    #[error("pose of `{object}` is in frame `{got}`, expected `{expected}` (no tf lookups)")]
    WrongFrame {
        /// The object.
        object: String,
        /// The frame expected.
        expected: String,
        /// The frame given.
        got: String,
    },
    /// A message contains NaN or infinite values.
    #[error("{what} contains non-finite values")]
    NotFinite {
        /// Which message.
        what: String,
    },
    /// The configuration is invalid.
    #[error("bridge configuration: {0}")]
    Config(String),
    /// The motor effort is invalid.
    #[error(transparent)]
    Effort(#[from] WorldError),
}

/// Configuration of the [`InputAbstractor`].
#[derive(Debug, Clone, PartialEq)]
pub struct InputAbstractorConfig {
    /// Object ids, in tuple order (e.g. `["goal", "puck0"]`).
    pub objects: Vec<String>,
    /// The object whose distance to the others is reported as `goal_distance` ("" = none).
    pub goal_object: String,
    /// Frame the odometry pose and every object pose must be in; "" = no check (the caller
    /// knows the frames coincide, e.g. `map` and `odom` of `eslas_sim`, whose odometry is
    /// perfect).
    pub frame_id: String,
    /// Object poses older than this (against the odometry stamp) are left out, seconds;
    /// 0 = never.
    pub max_age_s: f64,
}

impl Default for InputAbstractorConfig {
    fn default() -> Self {
        Self {
            objects: vec!["goal".into(), "puck0".into()],
            goal_object: "goal".into(),
            frame_id: "odom".into(),
            max_age_s: 1.0,
        }
    }
}

impl InputAbstractorConfig {
    /// Checks the configuration (non-empty unique ids, goal among them, finite age).
    pub fn validate(&self) -> Result<(), BridgeError> {
        if self.objects.is_empty() {
            return Err(BridgeError::Config("objects is empty".into()));
        }
        for (i, o) in self.objects.iter().enumerate() {
            if o.is_empty() || o == ROBOT_ID {
                return Err(BridgeError::Config(format!(
                    "object id `{o}` is empty or reserved"
                )));
            }
            if self.objects[..i].contains(o) {
                return Err(BridgeError::Config(format!("object `{o}` listed twice")));
            }
        }
        if !self.goal_object.is_empty() && !self.objects.contains(&self.goal_object) {
            return Err(BridgeError::Config(format!(
                "goal_object `{}` is not among objects",
                self.goal_object
            )));
        }
        if !self.max_age_s.is_finite() || self.max_age_s < 0.0 {
            return Err(BridgeError::Config(format!(
                "max_age_s = {} must be finite and >= 0",
                self.max_age_s
            )));
        }
        Ok(())
    }
}

fn yaw_of(q: &Quaternion) -> f64 {
    libm::atan2(
        2.0 * (q.w * q.z + q.x * q.y),
        1.0 - 2.0 * (q.y * q.y + q.z * q.z),
    )
}

/// The Input Abstractor for a real (or other simulated) robot.
#[derive(Debug, Clone)]
pub struct InputAbstractor {
    config: InputAbstractorConfig,
    robot: Option<(Pose2D, f64, f64, Time)>,
    objects: Vec<Option<(Pose2D, Time)>>,
}

impl InputAbstractor {
    /// A new abstractor (the configuration is validated).
    pub fn new(config: InputAbstractorConfig) -> Result<Self, BridgeError> {
        config.validate()?;
        let n = config.objects.len();
        Ok(Self {
            config,
            robot: None,
            objects: vec![None; n],
        })
    }

    /// The configuration.
    pub fn config(&self) -> &InputAbstractorConfig {
        &self.config
    }

    /// Takes the robot's odometry (pose in its header frame, twist in the child frame).
    pub fn update_odometry(&mut self, odom: &Odometry) -> Result<(), BridgeError> {
        let p = &odom.pose.pose;
        let t = &odom.twist.twist;
        let vals = [
            p.position.x,
            p.position.y,
            p.orientation.z,
            p.orientation.w,
            t.linear.x,
            t.angular.z,
        ];
        if vals.iter().any(|v| !v.is_finite()) {
            return Err(BridgeError::NotFinite {
                what: "odometry".into(),
            });
        }
        if !self.config.frame_id.is_empty() && odom.header.frame_id != self.config.frame_id {
            return Err(BridgeError::WrongFrame {
                object: ROBOT_ID.into(),
                expected: self.config.frame_id.clone(),
                got: odom.header.frame_id.clone(),
            });
        }
        let pose = Pose2D::new(p.position.x, p.position.y, yaw_of(&p.orientation));
        self.robot = Some((pose, t.linear.x, t.angular.z, odom.header.stamp));
        Ok(())
    }

    /// Takes the pose of object `object`.
    pub fn update_object(&mut self, object: &str, pose: &PoseStamped) -> Result<(), BridgeError> {
        let Some(i) = self.config.objects.iter().position(|o| o == object) else {
            return Err(BridgeError::UnknownObject(object.to_string()));
        };
        let p = &pose.pose;
        if ![p.position.x, p.position.y, p.orientation.z, p.orientation.w]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(BridgeError::NotFinite {
                what: format!("pose of `{object}`"),
            });
        }
        if !self.config.frame_id.is_empty() && pose.header.frame_id != self.config.frame_id {
            return Err(BridgeError::WrongFrame {
                object: object.to_string(),
                expected: self.config.frame_id.clone(),
                got: pose.header.frame_id.clone(),
            });
        }
        self.objects[i] = Some((
            Pose2D::new(p.position.x, p.position.y, yaw_of(&p.orientation)),
            pose.header.stamp,
        ));
        Ok(())
    }

    /// The perception for `tick` at `stamp` (None until odometry arrived). Objects not seen
    /// yet, or older than `max_age_s` against the odometry stamp, are left out.
    pub fn perception(&self, tick: u64, stamp: Time) -> Option<Perception> {
        let (robot, v, w, odom_stamp) = self.robot.as_ref()?;
        let fresh = |t: &Time| {
            self.config.max_age_s <= 0.0
                || (odom_stamp.as_secs_f64() - t.as_secs_f64()).abs() <= self.config.max_age_s
        };
        let goal = self
            .config
            .objects
            .iter()
            .position(|o| *o == self.config.goal_object)
            .and_then(|i| self.objects[i].filter(|(_, t)| fresh(t)));
        let mut tuples = Vec::new();
        for (id, obj) in self.config.objects.iter().zip(&self.objects) {
            let Some((p, t)) = obj else { continue };
            if !fresh(t) {
                continue;
            }
            tuples.push(PerceptionTuple::new(
                id.clone(),
                PROP_ANGLE,
                robot.bearing_to(p.x_m, p.y_m),
            ));
            tuples.push(PerceptionTuple::new(
                id.clone(),
                PROP_DISTANCE,
                robot.distance_to(p.x_m, p.y_m),
            ));
            if *id != self.config.goal_object {
                if let Some((g, _)) = goal {
                    tuples.push(PerceptionTuple::new(
                        id.clone(),
                        PROP_GOAL_DISTANCE,
                        p.distance_to(g.x_m, g.y_m),
                    ));
                    tuples.push(PerceptionTuple::new(
                        id.clone(),
                        PROP_BEHIND_ANGLE,
                        behind_angle((robot.x_m, robot.y_m), (p.x_m, p.y_m), (g.x_m, g.y_m)),
                    ));
                    tuples.extend(approach_tuples(
                        robot,
                        &approach_id(id),
                        (p.x_m, p.y_m),
                        (g.x_m, g.y_m),
                    ));
                }
            }
        }
        tuples.push(PerceptionTuple::new(ROBOT_ID, PROP_SPEED, *v));
        tuples.push(PerceptionTuple::new(ROBOT_ID, PROP_TURN_RATE, *w));
        Some(Perception {
            stamp,
            tick,
            tuples,
        })
    }
}

/// Maxima of the robot driven through `cmd_vel`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwistLimits {
    /// Tangent speed at effort 100 %, m/s.
    pub max_speed_mps: f64,
    /// Rotation speed at effort 100 %, rad/s.
    pub max_turn_rate_radps: f64,
}

impl Default for TwistLimits {
    fn default() -> Self {
        Self {
            max_speed_mps: 0.5,
            max_turn_rate_radps: std::f64::consts::FRAC_PI_2,
        }
    }
}

impl TwistLimits {
    /// Checks that both maxima are finite and > 0.
    pub fn validate(&self) -> Result<(), BridgeError> {
        for (name, v) in [
            ("max_speed_mps", self.max_speed_mps),
            ("max_turn_rate_radps", self.max_turn_rate_radps),
        ] {
            if !v.is_finite() || v <= 0.0 {
                return Err(BridgeError::Config(format!(
                    "{name} = {v} must be finite and > 0"
                )));
            }
        }
        Ok(())
    }
}

/// `MotorEffort` `[tangent %, rotation %]` (paper IV-C) -> Twist (linear.x m/s, angular.z
/// rad/s) with the limits. A bad effort is an error; the caller should publish
/// `Twist::default()` (stop).
pub fn effort_to_twist(effort: &MotorEffort, limits: &TwistLimits) -> Result<Twist, BridgeError> {
    let (v, w) = effort_to_speeds(
        &effort.effort,
        limits.max_speed_mps,
        limits.max_turn_rate_radps,
    )?;
    Ok(Twist::planar(v, w))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::APPROACH_GEOMETRY;
    use eslas_msgs::geometry_msgs::Pose;
    use eslas_msgs::std_msgs::Header;
    use std::f64::consts::PI;

    fn odom(x: f64, y: f64, yaw: f64, v: f64, w: f64, t: f64) -> Odometry {
        let mut o = Odometry {
            header: Header::new(Time::from_secs_f64(t), "odom"),
            child_frame_id: "base_link".into(),
            ..Default::default()
        };
        o.pose.pose = Pose::planar(x, y, yaw);
        o.twist.twist = Twist::planar(v, w);
        o
    }

    fn pose(x: f64, y: f64, t: f64, frame: &str) -> PoseStamped {
        PoseStamped {
            header: Header::new(Time::from_secs_f64(t), frame),
            pose: Pose::planar(x, y, 0.0),
        }
    }

    #[test]
    fn tuples_like_the_simulator() {
        let mut ia = InputAbstractor::new(InputAbstractorConfig::default()).unwrap();
        assert!(ia.perception(0, Time::default()).is_none());
        ia.update_odometry(&odom(0.0, 0.0, PI / 2.0, 0.3, -0.1, 10.0))
            .unwrap();
        ia.update_object("goal", &pose(1.0, 1.0, 10.0, "odom"))
            .unwrap();
        ia.update_object("puck0", &pose(-1.0, 0.0, 10.0, "odom"))
            .unwrap();
        let p = ia.perception(7, Time::from_secs_f64(10.0)).unwrap();
        assert_eq!(p.tick, 7);
        let near = |a: Option<f64>, b: f64| (a.unwrap() - b).abs() < 1e-9;
        assert!(near(p.get("goal", "angle"), -PI / 4.0));
        assert!(near(p.get("goal", "distance"), 2f64.sqrt()));
        assert!(near(p.get("puck0", "angle"), PI / 2.0));
        assert!(near(p.get("puck0", "distance"), 1.0));
        assert!(near(p.get("puck0", "goal_distance"), 5f64.sqrt()));
        assert!(p.get("goal", "goal_distance").is_none());
        // the robot at (0, 0), the puck at (-1, 0), the goal at (1, 1)
        assert!(near(
            p.get("puck0", "behind_angle"),
            crate::geom::wrap_angle(0.0 - libm::atan2(-1.0, -2.0))
        ));
        assert!(p.get("goal", "behind_angle").is_none());
        // the approach way (geom::approach_path) in the world frame: the robot at (0, 0) is
        // on the goal side of the puck, so the way goes round it (tangent, arc, then B to C)
        let w = crate::geom::approach_path((0.0, 0.0), (-1.0, 0.0), (1.0, 1.0), &APPROACH_GEOMETRY);
        let theta_t = (0.7f64 / 1.0).acos();
        let phi = crate::geom::wrap_angle(0.0 - libm::atan2(-1.0, -2.0));
        let want = (1.0f64 - 0.49).sqrt() + 0.7 * (phi - theta_t) + 0.4;
        assert!((w.length_m - want).abs() < 1e-9);
        assert!(near(p.get("puck0_approach", "distance"), w.length_m));
        assert!(near(
            p.get("puck0_approach", "angle"),
            crate::geom::wrap_angle(w.aim.1.atan2(w.aim.0) - PI / 2.0)
        ));
        assert!(p.get("goal_approach", "angle").is_none());
        assert!(near(p.get("robot", "speed"), 0.3));
        assert!(near(p.get("robot", "turn_rate"), -0.1));
    }

    #[test]
    fn unknown_stale_and_wrong_frame_objects() {
        let mut ia = InputAbstractor::new(InputAbstractorConfig::default()).unwrap();
        ia.update_odometry(&odom(0.0, 0.0, 0.0, 0.0, 0.0, 10.0))
            .unwrap();
        assert!(matches!(
            ia.update_object("ball", &pose(0.0, 0.0, 10.0, "odom")),
            Err(BridgeError::UnknownObject(_))
        ));
        let e = ia
            .update_object("goal", &pose(0.0, 0.0, 10.0, "map"))
            .unwrap_err();
        assert!(e.to_string().contains("map"), "{e}");
        let e = ia
            .update_object("goal", &pose(f64::NAN, 0.0, 10.0, "odom"))
            .unwrap_err();
        assert!(matches!(e, BridgeError::NotFinite { .. }));
        assert!(ia
            .update_odometry(&odom(f64::INFINITY, 0.0, 0.0, 0.0, 0.0, 10.0))
            .is_err());
        // A pose 5 s older than the odometry is left out.
        ia.update_object("puck0", &pose(1.0, 0.0, 5.0, "odom"))
            .unwrap();
        let p = ia.perception(0, Time::default()).unwrap();
        assert!(p.get("puck0", "distance").is_none());
        ia.update_object("puck0", &pose(1.0, 0.0, 9.5, "odom"))
            .unwrap();
        let p = ia.perception(0, Time::default()).unwrap();
        assert_eq!(p.get("puck0", "distance"), Some(1.0));
        // Goal not seen: no goal_distance, no behind_angle.
        assert!(p.get("puck0", "goal_distance").is_none());
        assert!(p.get("puck0", "behind_angle").is_none());
    }

    #[test]
    fn empty_frame_id_accepts_any_frame() {
        let mut ia = InputAbstractor::new(InputAbstractorConfig {
            frame_id: String::new(),
            ..Default::default()
        })
        .unwrap();
        ia.update_odometry(&odom(0.0, 0.0, 0.0, 0.0, 0.0, 1.0))
            .unwrap();
        ia.update_object("goal", &pose(2.0, 0.0, 1.0, "map"))
            .unwrap();
        assert_eq!(
            ia.perception(0, Time::default())
                .unwrap()
                .get("goal", "distance"),
            Some(2.0)
        );
    }

    #[test]
    fn config_is_checked() {
        let bad = |c: InputAbstractorConfig| InputAbstractor::new(c).is_err();
        assert!(bad(InputAbstractorConfig {
            objects: vec![],
            ..Default::default()
        }));
        assert!(bad(InputAbstractorConfig {
            objects: vec!["a".into(), "a".into()],
            goal_object: "".into(),
            ..Default::default()
        }));
        assert!(bad(InputAbstractorConfig {
            objects: vec!["robot".into()],
            goal_object: "".into(),
            ..Default::default()
        }));
        assert!(bad(InputAbstractorConfig {
            goal_object: "home".into(),
            ..Default::default()
        }));
        assert!(bad(InputAbstractorConfig {
            max_age_s: f64::NAN,
            ..Default::default()
        }));
        assert!(TwistLimits {
            max_speed_mps: 0.0,
            ..Default::default()
        }
        .validate()
        .is_err());
    }

    #[test]
    fn efforts_map_onto_twists() {
        let lim = TwistLimits {
            max_speed_mps: 0.26,
            max_turn_rate_radps: 1.82,
        };
        let t = effort_to_twist(
            &MotorEffort {
                effort: vec![50.0, -100.0],
                ..Default::default()
            },
            &lim,
        )
        .unwrap();
        assert!((t.linear.x - 0.13).abs() < 1e-12 && (t.angular.z + 1.82).abs() < 1e-12);
        assert_eq!(t.linear.y, 0.0);
        for bad in [vec![f64::NAN, 0.0], vec![1.0], vec![0.0, 101.0]] {
            let e = effort_to_twist(
                &MotorEffort {
                    effort: bad.clone(),
                    ..Default::default()
                },
                &lim,
            );
            assert!(matches!(e, Err(BridgeError::Effort(_))), "{bad:?}");
        }
    }
}
