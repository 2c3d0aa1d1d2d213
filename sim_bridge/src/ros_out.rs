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
use eslas_msgs::std_msgs::{ColorRGBA, Header};
use eslas_msgs::tf2_msgs::TFMessage;
use eslas_msgs::visualization_msgs::{Marker, MarkerArray};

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

/// Height of the drawn walls, m.
const WALL_HEIGHT_M: f64 = 0.3;
/// Height of the drawn pucks, m.
const PUCK_HEIGHT_M: f64 = 0.1;
/// Height of the drawn robot footprint, m.
const ROBOT_HEIGHT_M: f64 = 0.2;
/// Height of the running skill's name above the ground, m.
const SKILL_TEXT_Z_M: f64 = 0.7;

/// The world for RViz and Foxglove (`visualization_msgs/MarkerArray` in `map`, issue #32):
/// namespace `walls` (ids 0-3: +y, -y, +x, -x; boxes of the wall thickness around the
/// arena), `goal` (id 0: a flat cylinder of the goal base's radius), `pucks` (id i: puck i,
/// a cylinder of the puck radius), `robot` (id 0: a box of the robot's length and width at
/// its pose) and `skill` (id 0: the running skill's name above the robot; deleted when
/// `skill` is `None`). Every marker's pose is the ground truth of its object at the
/// world's current tick (z: half the drawn height), stamped with the world's time.
pub fn markers(world: &World, skill: Option<&str>) -> MarkerArray {
    let c = world.config();
    let header = Header::new(world.stamp(), MAP_FRAME);
    let marker =
        |ns: &str, id: i32, kind: i32, pose: Pose, scale: Vector3, color: ColorRGBA| Marker {
            header: header.clone(),
            ns: ns.to_string(),
            id,
            r#type: kind,
            action: Marker::ADD,
            pose,
            scale,
            color,
            ..Default::default()
        };
    let at = |x: f64, y: f64, z: f64, yaw: f64| {
        let mut p = Pose::planar(x, y, yaw);
        p.position.z = z;
        p
    };
    let (hw, hh, t) = (
        c.arena_width_m / 2.0,
        c.arena_height_m / 2.0,
        c.wall_thickness_m,
    );
    let grey = ColorRGBA::new(0.5, 0.5, 0.55, 1.0);
    let zw = WALL_HEIGHT_M / 2.0;
    let mut out = vec![
        marker(
            "walls",
            0,
            Marker::CUBE,
            at(0.0, hh + t / 2.0, zw, 0.0),
            Vector3::new(c.arena_width_m + 2.0 * t, t, WALL_HEIGHT_M),
            grey,
        ),
        marker(
            "walls",
            1,
            Marker::CUBE,
            at(0.0, -hh - t / 2.0, zw, 0.0),
            Vector3::new(c.arena_width_m + 2.0 * t, t, WALL_HEIGHT_M),
            grey,
        ),
        marker(
            "walls",
            2,
            Marker::CUBE,
            at(hw + t / 2.0, 0.0, zw, 0.0),
            Vector3::new(t, c.arena_height_m, WALL_HEIGHT_M),
            grey,
        ),
        marker(
            "walls",
            3,
            Marker::CUBE,
            at(-hw - t / 2.0, 0.0, zw, 0.0),
            Vector3::new(t, c.arena_height_m, WALL_HEIGHT_M),
            grey,
        ),
    ];
    let g = world.goal();
    out.push(marker(
        "goal",
        0,
        Marker::CYLINDER,
        at(g.x_m, g.y_m, 0.005, 0.0),
        Vector3::new(2.0 * g.radius_m, 2.0 * g.radius_m, 0.01),
        ColorRGBA::new(1.0, 0.85, 0.0, 0.6),
    ));
    for (i, p) in world.puck_poses().into_iter().enumerate() {
        let d = 2.0 * c.puck_radius_m;
        out.push(marker(
            "pucks",
            i32::try_from(i).unwrap_or(i32::MAX),
            Marker::CYLINDER,
            at(p.x_m, p.y_m, PUCK_HEIGHT_M / 2.0, p.yaw_rad),
            Vector3::new(d, d, PUCK_HEIGHT_M),
            ColorRGBA::new(0.85, 0.1, 0.1, 1.0),
        ));
    }
    let r = world.robot_pose();
    out.push(marker(
        "robot",
        0,
        Marker::CUBE,
        at(r.x_m, r.y_m, ROBOT_HEIGHT_M / 2.0, r.yaw_rad),
        Vector3::new(c.robot_length_m, c.robot_width_m, ROBOT_HEIGHT_M),
        ColorRGBA::new(0.1, 0.35, 0.9, 1.0),
    ));
    let mut text = marker(
        "skill",
        0,
        Marker::TEXT_VIEW_FACING,
        at(r.x_m, r.y_m, SKILL_TEXT_Z_M, 0.0),
        Vector3::new(0.0, 0.0, 0.25),
        ColorRGBA::new(1.0, 1.0, 1.0, 1.0),
    );
    match skill {
        Some(s) => text.text = s.to_string(),
        None => text.action = Marker::DELETE,
    }
    out.push(text);
    MarkerArray { markers: out }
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

/// Wall-time statistics of the lockstep loop, measured by the `eslas_sim` node (issue 7's
/// speed targets). Per tick `k` the node records two spans in whole microseconds:
/// - the **round trip**: from publishing `Perception k` to receiving `MotorEffort k`, i.e. the
///   whole chain sim -> motivation -> strategy -> amaf -> sim over DDS;
/// - the **sim span**: from receiving `MotorEffort k` to publishing `Perception k+1` (the
///   step, the tick's `EpisodeEvent`s and `/clock`; what the node publishes after the
///   perception, e.g. odometry, overlaps the chain and counts in the next round trip).
///
/// The two spans tile the wall time, so the achieved real-time factor of the measured window
/// is `ticks x dt_s / sum(round trip + sim span)`. The first `warmup_ticks` ticks (discovery,
/// page faults, first allocations) are recorded but left out of the summary. Recording never
/// allocates while the pre-sized capacity lasts. The caller reads the wall clock (this module
/// stays clock-free).
#[derive(Debug, Clone)]
pub struct LockstepStats {
    dt_s: f64,
    warmup_ticks: usize,
    round_trip_us: Vec<u32>,
    sim_us: Vec<u32>,
}

/// Percentiles of one span over the measured ticks, microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SpanSummary {
    /// Median (nearest rank).
    pub p50_us: u32,
    /// 90th percentile (nearest rank).
    pub p90_us: u32,
    /// 99th percentile (nearest rank).
    pub p99_us: u32,
    /// Largest value.
    pub max_us: u32,
    /// Arithmetic mean.
    pub mean_us: f64,
}

impl SpanSummary {
    /// The summary of `values` (sorted in place); all zero when empty.
    pub fn of(values: &mut [u32]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        values.sort_unstable();
        let n = values.len();
        let rank = |p: f64| values[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        let sum: u64 = values.iter().map(|&v| u64::from(v)).sum();
        Self {
            p50_us: rank(0.50),
            p90_us: rank(0.90),
            p99_us: rank(0.99),
            max_us: values[n - 1],
            mean_us: sum as f64 / n as f64,
        }
    }

    fn json(&self) -> String {
        format!(
            "{{\"p50_us\": {}, \"p90_us\": {}, \"p99_us\": {}, \"max_us\": {}, \"mean_us\": {:.1}}}",
            self.p50_us, self.p90_us, self.p99_us, self.max_us, self.mean_us
        )
    }
}

/// The figures of [`LockstepStats`] over its measured ticks (warm-up excluded).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LockstepSummary {
    /// Ticks recorded in all, warm-up included.
    pub ticks_total: usize,
    /// Warm-up ticks left out.
    pub warmup_ticks: usize,
    /// Ticks summarised.
    pub ticks_measured: usize,
    /// Perception k published -> MotorEffort k received.
    pub round_trip: SpanSummary,
    /// MotorEffort k received -> Perception k+1 published (the sim's own share).
    pub sim: SpanSummary,
    /// Wall time of the measured ticks, s.
    pub wall_s: f64,
    /// Sim time of the measured ticks, s.
    pub sim_time_s: f64,
    /// Achieved real-time factor: sim seconds per wall second.
    pub real_time_factor: f64,
    /// Ticks per wall second.
    pub ticks_per_s: f64,
}

impl LockstepSummary {
    /// The summary as one JSON object (`dt_s` and any `extra` fields, already JSON-encoded
    /// as `"name": value`, are added).
    pub fn to_json(&self, dt_s: f64, extra: &[String]) -> String {
        let mut s = format!(
            "{{\n  \"ticks_total\": {},\n  \"warmup_ticks\": {},\n  \"ticks_measured\": {},\n  \
             \"dt_s\": {dt_s},\n  \"round_trip\": {},\n  \"sim_step\": {},\n  \
             \"wall_s\": {:.6},\n  \"sim_time_s\": {:.6},\n  \"real_time_factor\": {:.3},\n  \
             \"ticks_per_s\": {:.3}",
            self.ticks_total,
            self.warmup_ticks,
            self.ticks_measured,
            self.round_trip.json(),
            self.sim.json(),
            self.wall_s,
            self.sim_time_s,
            self.real_time_factor,
            self.ticks_per_s
        );
        for e in extra {
            s.push_str(",\n  ");
            s.push_str(e);
        }
        s.push_str("\n}\n");
        s
    }
}

impl LockstepStats {
    /// Statistics for ticks of `dt_s` sim seconds, leaving out the first `warmup_ticks`,
    /// with room for `capacity` ticks before the buffers grow.
    pub fn new(dt_s: f64, warmup_ticks: usize, capacity: usize) -> Self {
        Self {
            dt_s,
            warmup_ticks,
            round_trip_us: Vec::with_capacity(capacity),
            sim_us: Vec::with_capacity(capacity),
        }
    }

    /// Records one tick: its round trip and its sim span, microseconds.
    pub fn record(&mut self, round_trip_us: u32, sim_us: u32) {
        self.round_trip_us.push(round_trip_us);
        self.sim_us.push(sim_us);
    }

    /// Ticks recorded so far.
    pub fn len(&self) -> usize {
        self.round_trip_us.len()
    }

    /// Whether no tick was recorded.
    pub fn is_empty(&self) -> bool {
        self.round_trip_us.is_empty()
    }

    /// The summary of ticks `from..` (clamped to the warm-up), sorting copies into `scratch`
    /// (reused between calls, so periodic summaries do not allocate once it is big enough).
    pub fn summary_from(&self, from: usize, scratch: &mut Vec<u32>) -> LockstepSummary {
        let from = from.max(self.warmup_ticks).min(self.len());
        let rt = &self.round_trip_us[from..];
        let sim = &self.sim_us[from..];
        let wall_us: u64 = rt
            .iter()
            .zip(sim)
            .map(|(&a, &b)| u64::from(a) + u64::from(b))
            .sum();
        let wall_s = wall_us as f64 * 1e-6;
        let sim_time_s = rt.len() as f64 * self.dt_s;
        let rate = |x: f64| if wall_s > 0.0 { x / wall_s } else { 0.0 };
        scratch.clear();
        scratch.extend_from_slice(rt);
        let round_trip = SpanSummary::of(scratch);
        scratch.clear();
        scratch.extend_from_slice(sim);
        let sim_span = SpanSummary::of(scratch);
        LockstepSummary {
            ticks_total: self.len(),
            warmup_ticks: self.warmup_ticks.min(self.len()),
            ticks_measured: rt.len(),
            round_trip,
            sim: sim_span,
            wall_s,
            sim_time_s,
            real_time_factor: rate(sim_time_s),
            ticks_per_s: rate(rt.len() as f64),
        }
    }

    /// The summary of every tick after the warm-up.
    pub fn summary(&self) -> LockstepSummary {
        self.summary_from(0, &mut Vec::new())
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

    #[test]
    fn lockstep_stats_leave_out_the_warmup() {
        let mut st = LockstepStats::new(0.1, 2, 8);
        assert!(st.is_empty());
        assert_eq!(st.summary().ticks_measured, 0);
        assert_eq!(st.summary().real_time_factor, 0.0);
        st.record(1_000_000, 1_000_000); // warm-up: discovery
        st.record(900_000, 0);
        for rt in [100, 300, 200, 400] {
            st.record(rt, 100);
        }
        let s = st.summary();
        assert_eq!((s.ticks_total, s.warmup_ticks, s.ticks_measured), (6, 2, 4));
        assert_eq!(s.round_trip.p50_us, 200);
        assert_eq!(s.round_trip.p99_us, 400);
        assert_eq!(s.round_trip.max_us, 400);
        assert!((s.round_trip.mean_us - 250.0).abs() < 1e-9);
        assert_eq!(s.sim.p50_us, 100);
        // 4 ticks of 0.1 s in 1400 us of wall time.
        assert!((s.wall_s - 1400e-6).abs() < 1e-12);
        assert!((s.real_time_factor - 0.4 / 1400e-6).abs() < 1e-6);
        assert!((s.ticks_per_s - 4.0 / 1400e-6).abs() < 1e-6);
        let mut scratch = Vec::new();
        let last = st.summary_from(5, &mut scratch);
        assert_eq!((last.ticks_measured, last.round_trip.max_us), (1, 400));
        let json = s.to_json(0.1, &["\"cores\": 2".to_string()]);
        assert!(json.contains("\"ticks_measured\": 4"), "{json}");
        assert!(json.contains("\"p50_us\": 200"), "{json}");
        assert!(json.trim_end().ends_with("\"cores\": 2\n}"), "{json}");
    }

    #[test]
    fn percentiles_use_the_nearest_rank() {
        let mut v: Vec<u32> = (1..=100).rev().collect();
        let s = SpanSummary::of(&mut v);
        assert_eq!((s.p50_us, s.p90_us, s.p99_us, s.max_us), (50, 90, 99, 100));
        assert_eq!(SpanSummary::of(&mut []), SpanSummary::default());
    }
}
