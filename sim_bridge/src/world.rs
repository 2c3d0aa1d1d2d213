//! [`World`]: the Capture-The-Flag world (paper Sec. V, Fig. 12) on rapier2d, its step and
//! its perception (the paper's Input Abstractor, Sec. IV-B).
//!
//! # Physics
//! Top-down 2-D, no gravity. Four fixed walls, a dynamic robot box whose velocity is set
//! before every physics substep from the commanded (acceleration-limited) tangent and
//! rotation speeds, so the robot drives like a differential drive but is stopped by walls
//! (like Stage's stall) and pushes pucks. Pucks are dynamic discs with linear and angular
//! damping: they slide when pushed and come to rest. A puck fence
//! ([`WorldConfig::puck_fence_inset_m`], 0.75 m inside the walls by default) stops pucks but
//! not the robot, so no puck can come to rest against a wall where no push from behind
//! could free it (collision groups: walls hit everything, the fence only pucks).
//!
//! # Actuation
//! A [`MotorEffort`] has two efforts in percent of the maxima: `[tangent, rotation]`,
//! each in [-100, 100] (paper IV-C). [`World::step_twist`] takes SI speeds instead (clamped,
//! as `cmd_vel`). The target speeds are approached at most at the acceleration bounds:
//! per tick, `|v_k - v_{k-1}| <= max_accel_mps2 * dt_s` and
//! `|w_k - w_{k-1}| <= max_turn_accel_radps2 * dt_s`. A bad effort (wrong length, NaN or
//! infinite, out of range) sets the target to zero for that step (the robot brakes at the
//! acceleration bound) and is reported as a [`WorldError`].
//!
//! # Perception tuples (`<object id, property id, value>`, SI units, REP 103)
//! | object | property | value |
//! |---|---|---|
//! | `goal` | `angle` | bearing of the goal centre, robot frame, rad in (-pi, pi], CCW positive; noisy |
//! | `goal` | `distance` | robot centre to goal centre, m; noisy, >= 0 |
//! | `puck<i>` | `angle` | bearing of the puck centre, robot frame, rad; noisy |
//! | `puck<i>` | `distance` | robot centre to puck centre, m; noisy |
//! | `puck<i>` | `goal_distance` | puck centre to goal centre, m; noisy |
//! | `puck<i>` | `behind_angle` | angle at the puck centre from the direction away from the goal to the direction to the robot, rad in (-pi, pi], CCW positive: 0 with the robot behind the puck on the goal-puck line, +-pi between puck and goal ([`crate::geom::behind_angle`]); computed from the noisy goal and puck angles and distances above |
//! | `puck<i>_approach` | `angle`, `distance` | the approach way to push puck i toward the goal ([`crate::geom::approach_path`] with [`APPROACH_GEOMETRY`]): `distance` is the way's length to the contact point 0.3 m behind the puck (round the circle of [`APPROACH_STANDOFF_M`] about the puck, never through it; straight from the funnel behind it), `angle` the bearing of the point to drive at now (on the circle ahead, the approach point, or on the push line ahead); a robot at distance ~0 faces the goal behind the puck. Computed from the noisy goal and puck angles and distances |
//! | `robot` | `speed` | measured tangent speed over the last tick, m/s |
//! | `robot` | `turn_rate` | measured rotation speed over the last tick, rad/s |
//! | `robot` | `deliveries` | pucks delivered since construction or the last reset |
//! | `robot` | `time_since_delivery_s` | sim seconds since the last delivery (or reset) |
//! | `robot` | `episode_time_s` | sim seconds since the current episode (push) began |
//!
//! Noise is Gaussian with standard deviations `noise_angle_rad` and `noise_distance_m`,
//! drawn from its own ChaCha8 stream (stream 1 of the seed), so calling
//! [`World::perception`] more or less often never changes the trajectory.
//!
//! # Episodes
//! An episode is one push. When a puck centre enters the goal disc, a `DELIVERED`
//! [`EpisodeEvent`] is returned, that puck respawns at a random free place, the robot stays,
//! and the next episode begins. When an episode lasts `episode_timeout_s`, a `TIMEOUT`
//! event is returned and every puck respawns. [`World::reset`] returns a `RESET` event and
//! puts the robot back to its start pose. The tick and the sim time never go back.

use crate::config::WorldConfig;
use crate::geom::{behind_angle, wrap_angle, Pose2D};
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{EpisodeEvent, MotorEffort, Perception, PerceptionTuple};
use eslas_runtime::config::Violation;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rapier2d::prelude::*;
use thiserror::Error;

/// Object id of the goal base in perception tuples.
pub const GOAL_ID: &str = "goal";
/// Object id of the robot's own properties in perception tuples.
pub const ROBOT_ID: &str = "robot";
/// Property id: bearing in the robot frame, radians (REP 103).
pub const PROP_ANGLE: &str = "angle";
/// Property id: distance from the robot centre, metres.
pub const PROP_DISTANCE: &str = "distance";
/// Property id: a puck's centre distance to the goal centre, metres.
pub const PROP_GOAL_DISTANCE: &str = "goal_distance";
/// Property id: angle at a puck between the direction to the robot and the direction away
/// from the goal, radians in (-pi, pi] ([`crate::geom::behind_angle`]).
pub const PROP_BEHIND_ANGLE: &str = "behind_angle";
/// Property id: measured tangent speed, m/s.
pub const PROP_SPEED: &str = "speed";
/// Property id: measured rotation speed, rad/s.
pub const PROP_TURN_RATE: &str = "turn_rate";
/// Property id: deliveries count.
pub const PROP_DELIVERIES: &str = "deliveries";
/// Property id: sim seconds since the last delivery.
pub const PROP_TIME_SINCE_DELIVERY: &str = "time_since_delivery_s";
/// Property id: sim seconds since the episode began.
pub const PROP_EPISODE_TIME: &str = "episode_time_s";

/// Distance of a puck's approach point behind the puck centre (`puck<i>_approach`), m: the
/// robot's half length (0.22 m) plus the puck radius (0.15 m) plus a 0.33 m margin to turn in.
pub const APPROACH_STANDOFF_M: f64 = 0.7;

/// The approach way's geometry ([`crate::geom::approach_path`]): the circle of
/// [`APPROACH_STANDOFF_M`] round the puck, the contact point 0.3 m behind the puck centre
/// (the robot's front at the puck's edge: 0.22 + 0.15 m, less a little so the way's end is
/// reached only by touching), a 20 degree funnel at least 0.25 m either side of the push
/// line, a 30 degree lead, and in the funnel the aim 0.5 m ahead. The funnel's 0.25 m
/// lets a robot that arrives at the approach point at an angle turn onto the push line
/// without leaving the funnel, where the way's length would jump by the circle round the
/// puck (docs/lab/2026-12-21-funnel-width.md).
pub const APPROACH_GEOMETRY: crate::geom::ApproachGeometry = crate::geom::ApproachGeometry {
    standoff_m: APPROACH_STANDOFF_M,
    contact_m: 0.3,
    funnel_rad: 20.0 * std::f64::consts::PI / 180.0,
    lead_rad: 30.0 * std::f64::consts::PI / 180.0,
    funnel_half_width_m: 0.25,
    aim_ahead_m: 0.5,
};

/// The perception tuples of the approach object `id` of a puck `q` for a goal `g`, seen
/// from `robot` (all in one frame): the bearing of the approach way's aim point and the
/// way's length as its `angle` and `distance` ([`crate::geom::approach_path`] with
/// [`APPROACH_GEOMETRY`]). Shared by the simulator (robot frame) and the Input Abstractor
/// (a world-frame pose).
pub fn approach_tuples(
    robot: &Pose2D,
    id: &str,
    q: (f64, f64),
    g: (f64, f64),
) -> [PerceptionTuple; 2] {
    let p = crate::geom::approach_path((robot.x_m, robot.y_m), q, g, &APPROACH_GEOMETRY);
    [
        PerceptionTuple::new(
            id.to_string(),
            PROP_ANGLE,
            robot.bearing_to(p.aim.0, p.aim.1),
        ),
        PerceptionTuple::new(id.to_string(), PROP_DISTANCE, p.length_m),
    ]
}

/// The object id of puck `i`'s approach point: `puck<i>_approach`.
pub fn approach_id(puck: &str) -> String {
    format!("{puck}_approach")
}

/// Number of efforts of the CTF robot: tangent speed and rotation speed.
pub const EFFORT_DOF: usize = 2;

/// The object id of puck `i`: `puck<i>`.
pub fn puck_id(i: usize) -> String {
    format!("puck{i}")
}

/// A bad command given to the world. The step it came with still runs, with the robot
/// braking towards standstill.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum WorldError {
    /// The effort vector does not have [`EFFORT_DOF`] elements.
    #[error("motor effort has {got} elements, expected {expected} (tangent, rotation)")]
    EffortLength {
        /// Elements expected.
        expected: usize,
        /// Elements given.
        got: usize,
    },
    /// An effort is NaN or infinite.
    #[error("motor effort[{index}] = {value} is not finite")]
    EffortNotFinite {
        /// Index of the effort.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// An effort is outside [-100, 100].
    #[error("motor effort[{index}] = {value} is outside [-100, 100] percent")]
    EffortOutOfRange {
        /// Index of the effort.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A twist speed is NaN or infinite.
    #[error("twist is not finite: linear {v_mps} m/s, angular {w_radps} rad/s")]
    TwistNotFinite {
        /// Tangent speed given.
        v_mps: f64,
        /// Rotation speed given.
        w_radps: f64,
    },
    /// No puck has this index.
    #[error("no puck with index {index} (the world has {count})")]
    UnknownPuck {
        /// Index asked for.
        index: usize,
        /// Number of pucks.
        count: usize,
    },
    /// A pose given to the world is not finite.
    #[error("{what} pose is not finite: {pose:?}")]
    PoseNotFinite {
        /// Which body.
        what: &'static str,
        /// The pose.
        pose: Pose2D,
    },
    /// The configuration is invalid ([`WorldConfig::validate`]).
    #[error(
        "world parameter '{}': found {}; allowed: {}",
        .0.name,
        .0.found,
        .0.allowed
    )]
    Config(Violation),
    /// A parameter cannot be changed during a run, or its new value is invalid
    /// ([`World::change`]).
    #[error("world change: {0}")]
    Change(String),
}

/// Checks an effort vector and converts it to target speeds (m/s, rad/s) with the given
/// maxima. Values within 1e-9 beyond +-100 are clamped (rounding); further out is an error.
pub fn effort_to_speeds(
    effort: &[f64],
    max_speed_mps: f64,
    max_turn_rate_radps: f64,
) -> Result<(f64, f64), WorldError> {
    if effort.len() != EFFORT_DOF {
        return Err(WorldError::EffortLength {
            expected: EFFORT_DOF,
            got: effort.len(),
        });
    }
    for (index, &value) in effort.iter().enumerate() {
        if !value.is_finite() {
            return Err(WorldError::EffortNotFinite { index, value });
        }
        if value.abs() > 100.0 + 1e-9 {
            return Err(WorldError::EffortOutOfRange { index, value });
        }
    }
    let t = effort[0].clamp(-100.0, 100.0) / 100.0;
    let r = effort[1].clamp(-100.0, 100.0) / 100.0;
    Ok((t * max_speed_mps, r * max_turn_rate_radps))
}

/// The point at `distance_m` and bearing `angle_rad` in the robot frame (robot at the origin).
fn polar(distance_m: f64, angle_rad: f64) -> (f64, f64) {
    (
        distance_m * libm::cos(angle_rad),
        distance_m * libm::sin(angle_rad),
    )
}

fn check_pose(what: &'static str, pose: Pose2D) -> Result<(), WorldError> {
    if pose.x_m.is_finite() && pose.y_m.is_finite() && pose.yaw_rad.is_finite() {
        Ok(())
    } else {
        Err(WorldError::PoseNotFinite { what, pose })
    }
}

/// The goal base: a disc.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Goal {
    /// Centre x, metres.
    pub x_m: f64,
    /// Centre y, metres.
    pub y_m: f64,
    /// Radius, metres.
    pub radius_m: f64,
}

/// Ground truth of the world at one tick (noise-free; for the oracle, tests and plots).
#[derive(Debug, Clone, PartialEq)]
pub struct GroundTruth {
    /// Tick (steps taken since construction).
    pub tick: u64,
    /// Sim time, seconds.
    pub time_s: f64,
    /// Robot pose.
    pub robot: Pose2D,
    /// Measured tangent speed over the last tick, m/s.
    pub robot_speed_mps: f64,
    /// Measured rotation speed over the last tick, rad/s.
    pub robot_turn_rate_radps: f64,
    /// Commanded (acceleration-limited) tangent speed in force, m/s.
    pub commanded_speed_mps: f64,
    /// Commanded (acceleration-limited) rotation speed in force, rad/s.
    pub commanded_turn_rate_radps: f64,
    /// Puck poses, in id order.
    pub pucks: Vec<Pose2D>,
    /// The goal base.
    pub goal: Goal,
    /// Current episode index.
    pub episode: u32,
    /// Sim seconds since the episode began.
    pub episode_time_s: f64,
}

/// What one step did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StepReport {
    /// Episode events of this step (deliveries, timeout), stamped with the new tick.
    pub events: Vec<EpisodeEvent>,
    /// The problem with the command, if it was rejected (the robot braked instead).
    pub input_error: Option<WorldError>,
}

/// The CTF world. See the module docs for physics, actuation, perception and episodes.
pub struct World {
    config: WorldConfig,
    physics: PhysicsWorld,
    robot: RigidBodyHandle,
    pucks: Vec<RigidBodyHandle>,
    rng: ChaCha8Rng,
    noise_rng: ChaCha8Rng,
    tick: u64,
    dt_ns: u64,
    start_ns: u64,
    episode: u32,
    episode_start_tick: u64,
    deliveries: u32,
    last_delivery_tick: u64,
    cmd_v_mps: f64,
    cmd_w_radps: f64,
    meas_v_mps: f64,
    meas_w_radps: f64,
    last_error: Option<WorldError>,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("tick", &self.tick)
            .field("episode", &self.episode)
            .finish_non_exhaustive()
    }
}

/// Collision groups: walls collide with everything (rapier's default); the puck fence
/// only with pucks; the robot with everything but the fence.
const ROBOT_GROUP: Group = Group::GROUP_1;
const FENCE_GROUP: Group = Group::GROUP_2;
const PUCK_GROUP: Group = Group::GROUP_3;
const ROBOT_GROUPS: InteractionGroups = InteractionGroups::new(
    ROBOT_GROUP,
    Group::ALL.difference(FENCE_GROUP),
    InteractionTestMode::And,
);
const FENCE_GROUPS: InteractionGroups =
    InteractionGroups::new(FENCE_GROUP, PUCK_GROUP, InteractionTestMode::And);
const PUCK_GROUPS: InteractionGroups =
    InteractionGroups::new(PUCK_GROUP, Group::ALL, InteractionTestMode::And);

/// Four fixed bars of half thickness `t` whose inner faces lie at x = +-`inner.0` and
/// y = +-`inner.1`, overlapping at the corners (the walls, the puck fence).
fn insert_bars(
    physics: &mut PhysicsWorld,
    inner: (f32, f32),
    t: f32,
    friction: f32,
    groups: InteractionGroups,
) {
    let (hw, hh) = inner;
    for (x, y, hx, hy) in [
        (0.0, hh + t, hw + 2.0 * t, t),
        (0.0, -hh - t, hw + 2.0 * t, t),
        (hw + t, 0.0, t, hh + 2.0 * t),
        (-hw - t, 0.0, t, hh + 2.0 * t),
    ] {
        physics.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(x, y)),
            ColliderBuilder::cuboid(hx, hy)
                .friction(friction)
                .collision_groups(groups),
        );
    }
}

impl World {
    /// Builds the world of `config` (validated first), robot at its start pose and pucks at
    /// random free places drawn from `config.seed`.
    pub fn new(config: WorldConfig) -> Result<Self, WorldError> {
        config.validate().map_err(WorldError::Config)?;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0);
        physics.integration_parameters.dt = config.substep_s() as f32;

        let hw = (config.arena_width_m / 2.0) as f32;
        let hh = (config.arena_height_m / 2.0) as f32;
        let t = (config.wall_thickness_m / 2.0) as f32;
        let friction = config.friction as f32;
        // Four walls overlapping at the corners.
        insert_bars(
            &mut physics,
            (hw, hh),
            t,
            friction,
            InteractionGroups::all(),
        );
        // The puck fence (WorldConfig::puck_fence_inset_m): four thin bars whose inner faces
        // lie the inset inside the walls, colliding with pucks only (the robot drives over).
        if let Some(inset) = config.puck_fence_inset_m {
            let inset = inset as f32;
            insert_bars(
                &mut physics,
                (hw - inset, hh - inset),
                0.1,
                friction,
                FENCE_GROUPS,
            );
        }
        let (robot, _) = physics.insert(
            RigidBodyBuilder::dynamic().can_sleep(false),
            ColliderBuilder::cuboid(
                (config.robot_length_m / 2.0) as f32,
                (config.robot_width_m / 2.0) as f32,
            )
            .mass(config.robot_mass_kg as f32)
            .friction(friction)
            .restitution(0.0)
            .collision_groups(ROBOT_GROUPS),
        );
        let mut pucks = Vec::with_capacity(config.puck_count as usize);
        for _ in 0..config.puck_count {
            let (h, _) = physics.insert(
                RigidBodyBuilder::dynamic()
                    .linear_damping(config.puck_linear_damping as f32)
                    .angular_damping(config.puck_angular_damping as f32),
                ColliderBuilder::ball(config.puck_radius_m as f32)
                    .mass(config.puck_mass_kg as f32)
                    .friction(friction)
                    .restitution(config.puck_restitution as f32)
                    .collision_groups(PUCK_GROUPS),
            );
            pucks.push(h);
        }
        let rng = ChaCha8Rng::seed_from_u64(config.seed);
        let mut noise_rng = ChaCha8Rng::seed_from_u64(config.seed);
        noise_rng.set_stream(1);
        let dt_ns = (config.dt_s * 1e9).round() as u64;
        let start_ns = (config.start_time_s * 1e9).round() as u64;
        let mut world = Self {
            config,
            physics,
            robot,
            pucks,
            rng,
            noise_rng,
            tick: 0,
            dt_ns: dt_ns.max(1),
            start_ns,
            episode: 0,
            episode_start_tick: 0,
            deliveries: 0,
            last_delivery_tick: 0,
            cmd_v_mps: 0.0,
            cmd_w_radps: 0.0,
            meas_v_mps: 0.0,
            meas_w_radps: 0.0,
            last_error: None,
        };
        world.place_robot_at_start();
        world.respawn_all_pucks();
        Ok(world)
    }

    /// The configuration in force.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Tick: steps taken since construction. Perception k is taken at tick k.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Sim time at the current tick: `start_time_s + tick * dt_s` (exact in nanoseconds).
    pub fn stamp(&self) -> Time {
        Time::from_nanos(self.start_ns + self.tick * self.dt_ns)
    }

    /// Sim time at the current tick, seconds.
    pub fn time_s(&self) -> f64 {
        self.stamp().as_secs_f64()
    }

    /// Current episode index (from 0).
    pub fn episode(&self) -> u32 {
        self.episode
    }

    /// Pucks delivered since construction or the last reset.
    pub fn deliveries(&self) -> u32 {
        self.deliveries
    }

    /// Sim seconds since the current episode began.
    pub fn episode_time_s(&self) -> f64 {
        self.ticks_to_s(self.tick - self.episode_start_tick)
    }

    /// The error of the last command, if it was rejected.
    pub fn last_input_error(&self) -> Option<&WorldError> {
        self.last_error.as_ref()
    }

    /// The object ids of the pucks, in order.
    pub fn puck_ids(&self) -> Vec<String> {
        (0..self.pucks.len()).map(puck_id).collect()
    }

    /// Ground-truth robot pose.
    pub fn robot_pose(&self) -> Pose2D {
        self.body_pose(self.robot)
    }

    /// Measured (tangent m/s, rotation rad/s) speed of the robot over the last tick.
    pub fn robot_velocity(&self) -> (f64, f64) {
        (self.meas_v_mps, self.meas_w_radps)
    }

    /// Ground-truth puck poses, in id order.
    pub fn puck_poses(&self) -> Vec<Pose2D> {
        self.pucks.iter().map(|&h| self.body_pose(h)).collect()
    }

    /// Ground-truth puck velocities (vx, vy) in m/s, world frame.
    pub fn puck_velocities(&self) -> Vec<(f64, f64)> {
        self.pucks
            .iter()
            .map(|&h| {
                let v = self.physics.bodies[h].linvel();
                (v.x as f64, v.y as f64)
            })
            .collect()
    }

    /// The goal base.
    pub fn goal(&self) -> Goal {
        Goal {
            x_m: self.config.goal_x_m,
            y_m: self.config.goal_y_m,
            radius_m: self.config.goal_radius_m,
        }
    }

    /// Everything true about the world now.
    pub fn ground_truth(&self) -> GroundTruth {
        GroundTruth {
            tick: self.tick,
            time_s: self.time_s(),
            robot: self.robot_pose(),
            robot_speed_mps: self.meas_v_mps,
            robot_turn_rate_radps: self.meas_w_radps,
            commanded_speed_mps: self.cmd_v_mps,
            commanded_turn_rate_radps: self.cmd_w_radps,
            pucks: self.puck_poses(),
            goal: self.goal(),
            episode: self.episode,
            episode_time_s: self.episode_time_s(),
        }
    }

    /// Perception of the current tick (the Input Abstractor's output, paper IV-B): the
    /// tuples of the module docs' table, stamped with the sim time and the tick.
    pub fn perception(&mut self) -> Perception {
        let robot = self.robot_pose();
        let goal = self.goal();
        let mut tuples = Vec::with_capacity(2 + 6 * self.pucks.len() + 5);
        let ga = self.noisy_angle(robot.bearing_to(goal.x_m, goal.y_m));
        let gd = self.noisy_distance(robot.distance_to(goal.x_m, goal.y_m));
        // the goal in the robot frame, as perceived (behind_angle draws no noise of its own,
        // so the noise stream, and every other tuple, is as without it)
        let goal_r = polar(gd, ga);
        let mut approach = Vec::with_capacity(self.pucks.len());
        tuples.push(PerceptionTuple::new(GOAL_ID, PROP_ANGLE, ga));
        tuples.push(PerceptionTuple::new(GOAL_ID, PROP_DISTANCE, gd));
        for (i, p) in self.puck_poses().into_iter().enumerate() {
            let id = puck_id(i);
            let a = self.noisy_angle(robot.bearing_to(p.x_m, p.y_m));
            let d = self.noisy_distance(robot.distance_to(p.x_m, p.y_m));
            let g = self.noisy_distance(p.distance_to(goal.x_m, goal.y_m));
            tuples.push(PerceptionTuple::new(id.clone(), PROP_ANGLE, a));
            tuples.push(PerceptionTuple::new(id.clone(), PROP_DISTANCE, d));
            tuples.push(PerceptionTuple::new(id.clone(), PROP_GOAL_DISTANCE, g));
            let b = behind_angle((0.0, 0.0), polar(d, a), goal_r);
            tuples.push(PerceptionTuple::new(id.clone(), PROP_BEHIND_ANGLE, b));
            approach.push((approach_id(&id), polar(d, a)));
        }
        for (id, q) in approach {
            tuples.extend(approach_tuples(&Pose2D::default(), &id, q, goal_r));
        }
        tuples.push(PerceptionTuple::new(ROBOT_ID, PROP_SPEED, self.meas_v_mps));
        tuples.push(PerceptionTuple::new(
            ROBOT_ID,
            PROP_TURN_RATE,
            self.meas_w_radps,
        ));
        tuples.push(PerceptionTuple::new(
            ROBOT_ID,
            PROP_DELIVERIES,
            self.deliveries as f64,
        ));
        tuples.push(PerceptionTuple::new(
            ROBOT_ID,
            PROP_TIME_SINCE_DELIVERY,
            self.ticks_to_s(self.tick - self.last_delivery_tick),
        ));
        tuples.push(PerceptionTuple::new(
            ROBOT_ID,
            PROP_EPISODE_TIME,
            self.episode_time_s(),
        ));
        Perception {
            stamp: self.stamp(),
            tick: self.tick,
            tuples,
        }
    }

    /// One tick with a motor effort `[tangent %, rotation %]` (paper IV-C). A bad effort
    /// makes the robot brake for this step (see [`World::step_with_status`] for the error).
    /// The effort's own `tick` is not checked here (the node's lockstep logic does).
    pub fn step(&mut self, effort: &MotorEffort) -> Vec<EpisodeEvent> {
        self.step_with_status(effort).events
    }

    /// [`World::step`], also returning the command's error, if any.
    pub fn step_with_status(&mut self, effort: &MotorEffort) -> StepReport {
        match effort_to_speeds(
            &effort.effort,
            self.config.max_speed_mps,
            self.config.max_turn_rate_radps,
        ) {
            Ok((v, w)) => self.advance(v, w, None),
            Err(e) => self.advance(0.0, 0.0, Some(e)),
        }
    }

    /// One tick with target speeds (as `cmd_vel`): clamped to +-`max_speed_mps` and
    /// +-`max_turn_rate_radps`; NaN or infinite makes the robot brake.
    pub fn step_twist(&mut self, v_mps: f64, w_radps: f64) -> Vec<EpisodeEvent> {
        self.step_twist_with_status(v_mps, w_radps).events
    }

    /// [`World::step_twist`], also returning the command's error, if any.
    pub fn step_twist_with_status(&mut self, v_mps: f64, w_radps: f64) -> StepReport {
        if !v_mps.is_finite() || !w_radps.is_finite() {
            return self.advance(
                0.0,
                0.0,
                Some(WorldError::TwistNotFinite { v_mps, w_radps }),
            );
        }
        let vm = self.config.max_speed_mps;
        let wm = self.config.max_turn_rate_radps;
        self.advance(v_mps.clamp(-vm, vm), w_radps.clamp(-wm, wm), None)
    }

    /// Ends the current episode with a `RESET` event: the robot returns to its start pose
    /// (or a random one), at rest, every puck respawns, the deliveries count restarts.
    /// Tick and sim time keep running.
    pub fn reset(&mut self) -> EpisodeEvent {
        let event = self.event(EpisodeEvent::RESET, self.nearest_puck_to_goal());
        self.episode += 1;
        self.episode_start_tick = self.tick;
        self.deliveries = 0;
        self.last_delivery_tick = self.tick;
        self.cmd_v_mps = 0.0;
        self.cmd_w_radps = 0.0;
        self.meas_v_mps = 0.0;
        self.meas_w_radps = 0.0;
        self.last_error = None;
        self.place_robot_at_start();
        self.respawn_all_pucks();
        event
    }

    /// Places the robot (at rest, commands cleared) for a test or a scripted scenario.
    /// Does not check for overlaps. Non-finite poses are rejected.
    pub fn set_robot_pose(&mut self, pose: Pose2D) -> Result<(), WorldError> {
        check_pose("robot", pose)?;
        self.cmd_v_mps = 0.0;
        self.cmd_w_radps = 0.0;
        self.meas_v_mps = 0.0;
        self.meas_w_radps = 0.0;
        self.set_body(self.robot, pose.x_m, pose.y_m, wrap_angle(pose.yaw_rad));
        Ok(())
    }

    /// Places puck `index` (at rest) for a test or a scripted scenario. Does not check for
    /// overlaps. Unknown indices and non-finite poses are rejected.
    pub fn set_puck_pose(&mut self, index: usize, pose: Pose2D) -> Result<(), WorldError> {
        check_pose("puck", pose)?;
        let Some(&h) = self.pucks.get(index) else {
            return Err(WorldError::UnknownPuck {
                index,
                count: self.pucks.len(),
            });
        };
        self.set_body(h, pose.x_m, pose.y_m, wrap_angle(pose.yaw_rad));
        Ok(())
    }

    fn advance(&mut self, target_v: f64, target_w: f64, error: Option<WorldError>) -> StepReport {
        let dt = self.config.dt_s;
        let dv = self.config.max_accel_mps2 * dt;
        let dw = self.config.max_turn_accel_radps2 * dt;
        self.cmd_v_mps += (target_v - self.cmd_v_mps).clamp(-dv, dv);
        self.cmd_w_radps += (target_w - self.cmd_w_radps).clamp(-dw, dw);
        let before = self.robot_pose();
        let (v, w) = wheel_gains(
            self.cmd_v_mps,
            self.cmd_w_radps,
            self.config.wheel_gain_left,
            self.config.wheel_gain_right,
            self.config.robot_width_m,
        );
        let (v, w) = (v as f32, w as f32);
        for _ in 0..self.config.physics_substeps {
            let body = &mut self.physics.bodies[self.robot];
            let rot = *body.rotation();
            body.set_linvel(Vector::new(rot.re * v, rot.im * v), true);
            body.set_angvel(w, true);
            self.physics.step();
        }
        let after = self.robot_pose();
        let dyaw = wrap_angle(after.yaw_rad - before.yaw_rad);
        let mid = before.yaw_rad + dyaw / 2.0;
        let (dx, dy) = (after.x_m - before.x_m, after.y_m - before.y_m);
        self.meas_v_mps = (dx * libm::cos(mid) + dy * libm::sin(mid)) / dt;
        self.meas_w_radps = dyaw / dt;
        self.tick += 1;
        self.last_error = error.clone();

        let mut events = Vec::new();
        let goal = self.goal();
        for i in 0..self.pucks.len() {
            let p = self.body_pose(self.pucks[i]);
            if p.distance_to(goal.x_m, goal.y_m) < goal.radius_m {
                events.push(self.event(EpisodeEvent::DELIVERED, i));
                self.deliveries += 1;
                self.last_delivery_tick = self.tick;
                self.episode += 1;
                self.episode_start_tick = self.tick;
                self.respawn_puck(i);
            }
        }
        if events.is_empty() && self.episode_time_s() >= self.config.episode_timeout_s {
            events.push(self.event(EpisodeEvent::TIMEOUT, self.nearest_puck_to_goal()));
            self.episode += 1;
            self.episode_start_tick = self.tick;
            self.respawn_all_pucks();
        }
        StepReport {
            events,
            input_error: error,
        }
    }

    /// Changes a world parameter in the middle of a run (`eslas_experiment --change`):
    /// only those that act on the next step without rebuilding the world, the wheel gains.
    /// Errors name the parameter and what is allowed.
    pub fn change(&mut self, name: &str, value: f64) -> Result<(), WorldError> {
        let mut next = self.config.clone();
        match name {
            "wheel_gain_left" => next.wheel_gain_left = value,
            "wheel_gain_right" => next.wheel_gain_right = value,
            _ => {
                return Err(WorldError::Change(format!(
                    "{name} cannot change during a run (changeable: wheel_gain_left, \
                     wheel_gain_right)"
                )))
            }
        }
        next.validate()
            .map_err(|v| WorldError::Change(format!("{}: {} ({})", v.name, v.found, v.allowed)))?;
        self.config = next;
        Ok(())
    }

    fn event(&self, outcome: u8, puck: usize) -> EpisodeEvent {
        EpisodeEvent {
            stamp: self.stamp(),
            tick: self.tick,
            episode: self.episode,
            outcome,
            duration_s: self.episode_time_s(),
            object_id: puck_id(puck),
        }
    }

    fn nearest_puck_to_goal(&self) -> usize {
        let goal = self.goal();
        let mut best = (0, f64::INFINITY);
        for (i, p) in self.puck_poses().iter().enumerate() {
            let d = p.distance_to(goal.x_m, goal.y_m);
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    fn ticks_to_s(&self, ticks: u64) -> f64 {
        (ticks * self.dt_ns) as f64 * 1e-9
    }

    fn body_pose(&self, h: RigidBodyHandle) -> Pose2D {
        let b = &self.physics.bodies[h];
        let t = b.translation();
        let r = b.rotation();
        Pose2D::new(
            t.x as f64,
            t.y as f64,
            libm::atan2(r.im as f64, r.re as f64),
        )
    }

    fn noisy_angle(&mut self, a: f64) -> f64 {
        let s = self.config.noise_angle_rad;
        if s > 0.0 {
            if let Ok(n) = Normal::new(0.0, s) {
                return wrap_angle(a + n.sample(&mut self.noise_rng));
            }
        }
        a
    }

    fn noisy_distance(&mut self, d: f64) -> f64 {
        let s = self.config.noise_distance_m;
        if s > 0.0 {
            if let Ok(n) = Normal::new(0.0, s) {
                return (d + n.sample(&mut self.noise_rng)).max(0.0);
            }
        }
        d
    }

    fn set_body(&mut self, h: RigidBodyHandle, x: f64, y: f64, yaw: f64) {
        let body = &mut self.physics.bodies[h];
        body.set_position(Pose::new(Vector::new(x as f32, y as f32), yaw as f32), true);
        body.set_linvel(Vector::new(0.0, 0.0), true);
        body.set_angvel(0.0, true);
    }

    fn place_robot_at_start(&mut self) {
        let c = &self.config;
        let (x, y, yaw) = if c.robot_start_random {
            let half_diag = 0.5 * libm::hypot(c.robot_length_m, c.robot_width_m) + 0.1;
            let hw = (c.arena_width_m / 2.0 - half_diag).max(0.0);
            let hh = (c.arena_height_m / 2.0 - half_diag).max(0.0);
            let (gx, gy, gr) = (c.goal_x_m, c.goal_y_m, c.goal_radius_m);
            let mut pick = (0.0, 0.0);
            for _ in 0..1000 {
                let x = self.rng.random_range(-hw..=hw);
                let y = self.rng.random_range(-hh..=hh);
                pick = (x, y);
                if libm::hypot(x - gx, y - gy) > gr + half_diag {
                    break;
                }
            }
            let yaw = self.rng.random_range(-crate::geom::PI..crate::geom::PI);
            (pick.0, pick.1, yaw)
        } else {
            (
                c.robot_start_x_m,
                c.robot_start_y_m,
                wrap_angle(c.robot_start_yaw_rad),
            )
        };
        self.set_body(self.robot, x, y, yaw);
    }

    fn respawn_all_pucks(&mut self) {
        // Move every puck out of the way first so that old positions do not block new ones.
        let far = 1e3 * (self.config.arena_width_m + self.config.arena_height_m);
        for i in 0..self.pucks.len() {
            self.set_body(self.pucks[i], far + 10.0 * i as f64, far, 0.0);
        }
        for i in 0..self.pucks.len() {
            self.respawn_puck(i);
        }
    }

    /// Puts puck `i` at a uniformly random place that satisfies every spawn clearance
    /// (or, after 1000 tries, at the sampled place violating them least).
    fn respawn_puck(&mut self, i: usize) {
        let c = &self.config;
        let m = c.spawn_wall_margin_m.max(c.puck_radius_m);
        let hw = c.arena_width_m / 2.0 - m;
        let hh = c.arena_height_m / 2.0 - m;
        let robot = self.robot_pose();
        let others: Vec<Pose2D> = self
            .pucks
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .map(|(_, &h)| self.body_pose(h))
            .collect();
        let (gx, gy) = (c.goal_x_m, c.goal_y_m);
        let (cg, cr, cp) = (
            c.spawn_goal_clearance_m,
            c.spawn_robot_clearance_m,
            c.spawn_puck_clearance_m,
        );
        let mut best = (0.0, 0.0, f64::NEG_INFINITY);
        for _ in 0..1000 {
            let x = self.rng.random_range(-hw..=hw);
            let y = self.rng.random_range(-hh..=hh);
            let mut slack = libm::hypot(x - gx, y - gy) - cg;
            slack = slack.min(robot.distance_to(x, y) - cr);
            for o in &others {
                slack = slack.min(o.distance_to(x, y) - cp);
            }
            if slack > best.2 {
                best = (x, y, slack);
            }
            if slack >= 0.0 {
                break;
            }
        }
        self.set_body(self.pucks[i], best.0, best.1, 0.0);
    }
}

/// The (v, w) a differential drive makes of the commanded (v, w) when its wheels turn at
/// `gain_left` and `gain_right` of their commanded speeds, with wheel track `track_m`:
/// wheel speeds v -+ w track / 2, scaled, then back to (v, w). Gains of 1.0 return the
/// command unchanged (bit for bit).
pub fn wheel_gains(v: f64, w: f64, gain_left: f64, gain_right: f64, track_m: f64) -> (f64, f64) {
    if gain_left == 1.0 && gain_right == 1.0 {
        return (v, w);
    }
    let left = gain_left * (v - w * track_m / 2.0);
    let right = gain_right * (v + w * track_m / 2.0);
    ((left + right) / 2.0, (right - left) / track_m)
}
