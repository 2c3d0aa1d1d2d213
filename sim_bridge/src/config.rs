//! [`WorldConfig`]: every parameter of the Capture-The-Flag world (paper Sec. V), with the
//! CTF defaults, and [`SimNodeConfig`]: the `eslas_sim` node's own settings. Both are read
//! from the node's ROS 2 parameters (the `eslas_sim` section of `config/ctf.yaml`) by the
//! project's one loader, [`eslas_runtime::config`]: every field is the parameter of the
//! same name, booleans are bools, a setting that can be off is an `Option` (`off`).
//!
//! Frames and units follow REP 103: the arena is centred on the world origin, x to the
//! right, y up, yaw counter-clockwise positive, metres, radians, seconds.
//!
//! # The default world and why
//!
//! - Arena 6 x 6 m (inner), walls 0.5 m thick (thick walls avoid tunnelling).
//! - Goal base: a disc of radius 0.5 m centred at (1.5, 1.5) m; a puck is delivered when its
//!   centre is inside the disc.
//! - Robot: Pioneer 2-DX as Stage models it: 0.44 x 0.38 m, 9 kg, +-0.5 m/s, +-90 deg/s,
//!   acceleration bounds 0.5 m/s^2 and 90 deg/s^2. Starts at (-1.5, -1.5), yaw 0.
//! - One puck, radius 0.15 m, 0.5 kg, linear damping 2 /s (a puck hit at 0.5 m/s slides
//!   about 0.25 m) and angular damping 2 /s.
//! - Pucks spawn uniformly at least 0.9 m from the walls (room for the robot to get behind
//!   them), at least 1.5 m from the goal centre, 0.8 m from the robot and 0.6 m from other
//!   pucks. With these sizes the scripted push (`eslas_ctf::oracle`) takes 20-60 s per push,
//!   leaving room for a learner that starts slower (the paper: ~1000 s for the first push).
//! - No puck fence (the paper's world): pucks can come to rest against the walls. As a world
//!   option (`puck_fence_inset_m: 0.75`), a kerb that far inside the walls stops pucks but
//!   not the robot, so a puck never presses against a wall (from behind, the robot cannot
//!   get between puck and wall) and the robot always fits behind it.
//! - One tick = 0.1 s of sim time = 2 physics substeps of 0.05 s.
//! - Episode timeout 600 s of sim time.
//! - Perception noise: Gaussian, sigma 0.02 rad on angles and 0.02 m on distances.

use eslas_runtime::config::{self as loader, ConfigError, Violation};
use eslas_runtime::params::{ParamFile, ParamRule};
use eslas_runtime::Parameters;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The simulator node's name: its section of a parameter file holds the world.
pub const NODE_NAME: &str = "eslas_sim";

/// Every parameter of the CTF world. `Default` is the CTF world described in the module docs.
/// Parameter names equal the field names (the ROS 2 parameter names of node `eslas_sim`);
/// ranges are checked by [`WorldConfig::validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WorldConfig {
    /// Seed of the world's random numbers (puck spawns; perception noise uses a stream
    /// derived from it). Any integer >= 0.
    pub seed: u64,
    /// Sim time per tick (one [`crate::World::step`]), seconds, > 0.
    pub dt_s: f64,
    /// Physics substeps per tick (each `dt_s / physics_substeps` long), 1 to 1000.
    pub physics_substeps: u32,
    /// Sim time at tick 0, seconds, > 0 (ROS 2 reads a zero time as "unset", so `/clock` is
    /// never 0).
    pub start_time_s: f64,
    /// Inner width (x extent) of the arena, metres, > 0.
    pub arena_width_m: f64,
    /// Inner height (y extent) of the arena, metres, > 0.
    pub arena_height_m: f64,
    /// Wall thickness, metres, > 0.
    pub wall_thickness_m: f64,
    /// Robot length along its heading, metres, > 0.
    pub robot_length_m: f64,
    /// Robot width, metres, > 0.
    pub robot_width_m: f64,
    /// Robot mass, kilograms, > 0 (it pushes pucks and is stopped by walls).
    pub robot_mass_kg: f64,
    /// Maximum tangent speed, m/s, > 0 (effort +-100 % maps onto +-this).
    pub max_speed_mps: f64,
    /// Maximum rotation speed, rad/s, > 0.
    pub max_turn_rate_radps: f64,
    /// Tangent acceleration bound, m/s^2, > 0.
    pub max_accel_mps2: f64,
    /// Rotational acceleration bound, rad/s^2, > 0.
    pub max_turn_accel_radps2: f64,
    /// Gain of the left wheel of the differential drive, in [0, 2] (1.0 nominal): the
    /// left wheel turns at this fraction of its commanded speed (a motor fault; the
    /// wheel track is `robot_width_m`). With both gains 1.0 the drive is exactly the
    /// commanded (v, w).
    pub wheel_gain_left: f64,
    /// Gain of the right wheel, in [0, 2] (1.0 nominal); see `wheel_gain_left`.
    pub wheel_gain_right: f64,
    /// Robot start x, metres (the robot must lie inside the arena).
    pub robot_start_x_m: f64,
    /// Robot start y, metres (the robot must lie inside the arena).
    pub robot_start_y_m: f64,
    /// Robot start yaw, radians (any finite value).
    pub robot_start_yaw_rad: f64,
    /// Start the robot at a random free pose (on construction and reset) instead of the
    /// fixed start pose.
    pub robot_start_random: bool,
    /// Number of pucks (ids `puck0`, `puck1`, ...), 1 to 64.
    pub puck_count: u32,
    /// Puck radius, metres, > 0.
    pub puck_radius_m: f64,
    /// Puck mass, kilograms, > 0.
    pub puck_mass_kg: f64,
    /// Puck linear damping, 1/s, >= 0 (there is no floor friction in top-down 2-D).
    pub puck_linear_damping: f64,
    /// Puck angular damping, 1/s, >= 0.
    pub puck_angular_damping: f64,
    /// Friction coefficient of every contact (robot, puck, walls), dimensionless, >= 0.
    pub friction: f64,
    /// Restitution of puck contacts, dimensionless, 0 to 1.
    pub puck_restitution: f64,
    /// Goal base centre x, metres (the goal base must lie inside the arena).
    pub goal_x_m: f64,
    /// Goal base centre y, metres (the goal base must lie inside the arena).
    pub goal_y_m: f64,
    /// Goal base radius, metres, > 0; delivery when a puck centre is inside.
    pub goal_radius_m: f64,
    /// Minimum distance of a spawned puck centre from the walls, metres, >= 0 (a spawn area
    /// must be left over).
    pub spawn_wall_margin_m: f64,
    /// Puck fence: a low kerb this far inside each wall that stops pucks but not the robot
    /// (it drives over it), metres, > 0; `off` (`None`): no fence. A puck pressed against a
    /// wall cannot be pushed off it by a robot that pushes from behind (the robot cannot get
    /// between the puck and the wall). With the fence a puck centre stays
    /// `puck_fence_inset_m + puck_radius_m` from the walls, and the robot (0.38 m wide)
    /// always fits behind it. Needs `spawn_wall_margin_m >= puck_fence_inset_m +
    /// puck_radius_m` (pucks spawn inside the fence) and the goal base inside the fence.
    pub puck_fence_inset_m: Option<f64>,
    /// Minimum distance of a spawned puck centre from the goal centre, metres, >= 0.
    pub spawn_goal_clearance_m: f64,
    /// Minimum distance of a spawned puck centre from the robot centre, metres, >= 0.
    pub spawn_robot_clearance_m: f64,
    /// Minimum distance between spawned puck centres, metres, >= 0.
    pub spawn_puck_clearance_m: f64,
    /// An episode (one push) fails with TIMEOUT after this much sim time, seconds, > 0.
    pub episode_timeout_s: f64,
    /// Standard deviation of the Gaussian noise on perceived angles, radians, >= 0 (0: exact
    /// angles).
    pub noise_angle_rad: f64,
    /// Standard deviation of the Gaussian noise on perceived distances, metres, >= 0 (0:
    /// exact distances).
    pub noise_distance_m: f64,
}

impl Default for WorldConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            dt_s: 0.1,
            physics_substeps: 2,
            start_time_s: 1.0,
            arena_width_m: 6.0,
            arena_height_m: 6.0,
            wall_thickness_m: 0.5,
            robot_length_m: 0.44,
            robot_width_m: 0.38,
            robot_mass_kg: 9.0,
            max_speed_mps: 0.5,
            max_turn_rate_radps: std::f64::consts::FRAC_PI_2,
            max_accel_mps2: 0.5,
            max_turn_accel_radps2: std::f64::consts::FRAC_PI_2,
            wheel_gain_left: 1.0,
            wheel_gain_right: 1.0,
            robot_start_x_m: -1.5,
            robot_start_y_m: -1.5,
            robot_start_yaw_rad: 0.0,
            robot_start_random: false,
            puck_count: 1,
            puck_radius_m: 0.15,
            puck_mass_kg: 0.5,
            puck_linear_damping: 2.0,
            puck_angular_damping: 2.0,
            friction: 0.3,
            puck_restitution: 0.1,
            goal_x_m: 1.5,
            goal_y_m: 1.5,
            goal_radius_m: 0.5,
            spawn_wall_margin_m: 0.9,
            puck_fence_inset_m: None,
            spawn_goal_clearance_m: 1.5,
            spawn_robot_clearance_m: 0.8,
            spawn_puck_clearance_m: 0.6,
            episode_timeout_s: 600.0,
            noise_angle_rad: 0.02,
            noise_distance_m: 0.02,
        }
    }
}

/// The largest number of physics substeps per tick.
pub const MAX_PHYSICS_SUBSTEPS: u32 = 1000;

/// The largest number of pucks.
pub const MAX_PUCKS: u32 = 64;

impl WorldConfig {
    /// The world of a node's parameters (`eslas_sim`'s section of a parameter file, with
    /// `/**` and `-p` overrides): the CTF defaults overridden by every parameter named like
    /// a field, checked ([`WorldConfig::validate`]). Errors name the parameter, its file and
    /// line, and what is allowed; names that are no field stay unread
    /// ([`Parameters::unused`]: the node's own settings, [`SimNodeConfig`], or a warning).
    pub fn from_parameters(p: &Parameters) -> Result<Self, ConfigError> {
        let config: Self = loader::load_effective(p)?;
        config.validate().map_err(|v| loader::locate(p, v))?;
        Ok(config)
    }

    /// The world of node `eslas_sim` in a ROS 2 parameter file such as `config/ctf.yaml`
    /// (its `/**` and `eslas_sim` sections), as the node reads it; CTF defaults for what the
    /// file does not set.
    pub fn from_params_file(path: &Path) -> Result<Self, ConfigError> {
        let file = ParamFile::load(path)?;
        let p = Parameters::resolve(
            &[ParamRule::File(file)],
            &format!("/{NODE_NAME}"),
            NODE_NAME,
        );
        Self::from_parameters(&p)
    }

    /// Checks every value and their consistency (positive sizes, goal inside the arena,
    /// a spawn area left over, ...); the first problem found is returned.
    pub fn validate(&self) -> Result<(), Violation> {
        let positive = [
            ("dt_s", self.dt_s),
            ("arena_width_m", self.arena_width_m),
            ("arena_height_m", self.arena_height_m),
            ("wall_thickness_m", self.wall_thickness_m),
            ("robot_length_m", self.robot_length_m),
            ("robot_width_m", self.robot_width_m),
            ("robot_mass_kg", self.robot_mass_kg),
            ("max_speed_mps", self.max_speed_mps),
            ("max_turn_rate_radps", self.max_turn_rate_radps),
            ("max_accel_mps2", self.max_accel_mps2),
            ("max_turn_accel_radps2", self.max_turn_accel_radps2),
            ("puck_radius_m", self.puck_radius_m),
            ("puck_mass_kg", self.puck_mass_kg),
            ("goal_radius_m", self.goal_radius_m),
            ("episode_timeout_s", self.episode_timeout_s),
            ("start_time_s", self.start_time_s),
        ];
        for (name, v) in positive {
            if !v.is_finite() || v <= 0.0 {
                return Err(Violation::new(name, v, "a finite double > 0"));
            }
        }
        for (name, v) in [
            ("wheel_gain_left", self.wheel_gain_left),
            ("wheel_gain_right", self.wheel_gain_right),
        ] {
            if !(0.0..=2.0).contains(&v) {
                return Err(Violation::new(name, v, "a double in [0, 2] (1.0 nominal)"));
            }
        }
        if let Some(v) = self.puck_fence_inset_m {
            if !v.is_finite() || v <= 0.0 {
                return Err(Violation::new(
                    "puck_fence_inset_m",
                    v,
                    "a finite double > 0, or 'off'",
                ));
            }
        }
        let non_negative = [
            ("puck_linear_damping", self.puck_linear_damping),
            ("puck_angular_damping", self.puck_angular_damping),
            ("friction", self.friction),
            ("puck_restitution", self.puck_restitution),
            ("spawn_wall_margin_m", self.spawn_wall_margin_m),
            ("spawn_goal_clearance_m", self.spawn_goal_clearance_m),
            ("spawn_robot_clearance_m", self.spawn_robot_clearance_m),
            ("spawn_puck_clearance_m", self.spawn_puck_clearance_m),
            ("noise_angle_rad", self.noise_angle_rad),
            ("noise_distance_m", self.noise_distance_m),
        ];
        for (name, v) in non_negative {
            if !v.is_finite() || v < 0.0 {
                return Err(Violation::new(name, v, "a finite double >= 0"));
            }
        }
        for (name, v) in [
            ("robot_start_x_m", self.robot_start_x_m),
            ("robot_start_y_m", self.robot_start_y_m),
            ("robot_start_yaw_rad", self.robot_start_yaw_rad),
            ("goal_x_m", self.goal_x_m),
            ("goal_y_m", self.goal_y_m),
        ] {
            if !v.is_finite() {
                return Err(Violation::new(name, v, "a finite double"));
            }
        }
        if !(1..=MAX_PHYSICS_SUBSTEPS).contains(&self.physics_substeps) {
            return Err(Violation::new(
                "physics_substeps",
                self.physics_substeps,
                format!("an integer in 1..={MAX_PHYSICS_SUBSTEPS}"),
            ));
        }
        if !(1..=MAX_PUCKS).contains(&self.puck_count) {
            return Err(Violation::new(
                "puck_count",
                self.puck_count,
                format!("an integer in 1..={MAX_PUCKS}"),
            ));
        }
        if self.puck_restitution > 1.0 {
            return Err(Violation::new(
                "puck_restitution",
                self.puck_restitution,
                "a double in [0, 1]",
            ));
        }
        let hw = self.arena_width_m / 2.0;
        let hh = self.arena_height_m / 2.0;
        if self.goal_x_m.abs() + self.goal_radius_m > hw
            || self.goal_y_m.abs() + self.goal_radius_m > hh
        {
            return Err(Violation::new(
                "goal_radius_m",
                self.goal_radius_m,
                format!(
                    "a goal base inside the arena: |goal_x_m| + goal_radius_m <= {hw} m and \
                     |goal_y_m| + goal_radius_m <= {hh} m"
                ),
            ));
        }
        let margin = self.spawn_wall_margin_m.max(self.puck_radius_m);
        if margin * 2.0 >= self.arena_width_m || margin * 2.0 >= self.arena_height_m {
            return Err(Violation::new(
                "spawn_wall_margin_m",
                self.spawn_wall_margin_m,
                "a margin that leaves a spawn area: 2 x max(spawn_wall_margin_m, \
                 puck_radius_m) < arena_width_m and arena_height_m",
            ));
        }
        if let Some(inset) = self.puck_fence_inset_m {
            let inside = inset + self.puck_radius_m;
            if self.spawn_wall_margin_m < inside - 1e-9 {
                return Err(Violation::new(
                    "spawn_wall_margin_m",
                    self.spawn_wall_margin_m,
                    format!(
                        "pucks that spawn inside the puck fence: >= puck_fence_inset_m + \
                         puck_radius_m = {inside} m"
                    ),
                ));
            }
            if self.goal_x_m.abs() + self.goal_radius_m > hw - inset
                || self.goal_y_m.abs() + self.goal_radius_m > hh - inset
            {
                return Err(Violation::new(
                    "puck_fence_inset_m",
                    inset,
                    "a fence with the goal base inside it: |goal_x_m| + goal_radius_m <= \
                     arena_width_m / 2 - puck_fence_inset_m (y alike), or 'off'",
                ));
            }
        }
        let robot_half_diag = 0.5 * libm::hypot(self.robot_length_m, self.robot_width_m);
        if !self.robot_start_random
            && (self.robot_start_x_m.abs() + robot_half_diag > hw
                || self.robot_start_y_m.abs() + robot_half_diag > hh)
        {
            return Err(Violation::new(
                "robot_start_x_m",
                self.robot_start_x_m,
                format!(
                    "a start pose with the robot inside the arena: |robot_start_x_m| and \
                     |robot_start_y_m| <= the half arena size - {robot_half_diag} m (half the \
                     robot's diagonal)"
                ),
            ));
        }
        Ok(())
    }

    /// Physics substep length, seconds.
    pub fn substep_s(&self) -> f64 {
        self.dt_s / self.physics_substeps as f64
    }
}

/// The `eslas_sim` node's own settings, read from the same parameters as its
/// [`WorldConfig`] (flat names, as the world's). Ranges are checked by
/// [`SimNodeConfig::validate`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SimNodeConfig {
    /// Step once per `motor_effort` of the current tick (docs/interfaces.md, tick protocol);
    /// false: free-running.
    pub lockstep: bool,
    /// Free-running speed as a multiple of real time, > 0 (1 = real time); `off` (`None`):
    /// as fast as possible. Not used in lockstep.
    pub real_time_factor: Option<f64>,
    /// Free-running watchdog, wall seconds, > 0: the robot stops when neither
    /// `motor_effort` nor `cmd_vel` arrived for this long.
    pub command_timeout_s: f64,
    /// `odom`, `/tf` and the ground-truth poses are published every this many ticks, >= 1
    /// (1 = every tick). They are not part of the tick protocol and are published after the
    /// perception, off the lockstep critical path.
    pub aux_period_ticks: u64,
    /// `markers` (`visualization_msgs/MarkerArray`: walls, goal base, pucks, robot, the
    /// running skill's name) is published every this many ticks, >= 1.
    pub marker_period_ticks: u64,
    /// Lockstep only: at shutdown, write the per-tick wall-time statistics
    /// ([`crate::ros_out::LockstepStats`]) to this file as JSON; `off` (`None`): no file
    /// (they are logged at shutdown anyway).
    pub lockstep_stats_file: Option<String>,
    /// First ticks left out of the lockstep statistics (discovery, warm-up), >= 0.
    pub lockstep_stats_warmup_ticks: usize,
    /// Wall seconds between info logs of the last period's lockstep statistics, > 0; `off`
    /// (`None`): only at shutdown.
    pub lockstep_stats_period_s: Option<f64>,
}

impl Default for SimNodeConfig {
    fn default() -> Self {
        Self {
            lockstep: false,
            real_time_factor: Some(1.0),
            command_timeout_s: 0.5,
            aux_period_ticks: 1,
            marker_period_ticks: 5,
            lockstep_stats_file: None,
            lockstep_stats_warmup_ticks: 100,
            lockstep_stats_period_s: Some(10.0),
        }
    }
}

impl SimNodeConfig {
    /// The node settings of a node's parameters, checked ([`SimNodeConfig::validate`]);
    /// errors as [`WorldConfig::from_parameters`].
    pub fn from_parameters(p: &Parameters) -> Result<Self, ConfigError> {
        let config: Self = loader::load_effective(p)?;
        config.validate().map_err(|v| loader::locate(p, v))?;
        Ok(config)
    }

    /// Checks every value; the first problem found is returned.
    pub fn validate(&self) -> Result<(), Violation> {
        for (name, v) in [
            ("real_time_factor", self.real_time_factor),
            ("lockstep_stats_period_s", self.lockstep_stats_period_s),
        ] {
            if let Some(v) = v {
                if !v.is_finite() || v <= 0.0 {
                    return Err(Violation::new(name, v, "a finite double > 0, or 'off'"));
                }
            }
        }
        if !self.command_timeout_s.is_finite() || self.command_timeout_s <= 0.0 {
            return Err(Violation::new(
                "command_timeout_s",
                self.command_timeout_s,
                "a finite double > 0",
            ));
        }
        if self.aux_period_ticks == 0 {
            return Err(Violation::new("aux_period_ticks", 0, "an integer >= 1"));
        }
        if self.marker_period_ticks == 0 {
            return Err(Violation::new("marker_period_ticks", 0, "an integer >= 1"));
        }
        if self.lockstep_stats_file.as_deref() == Some("") {
            return Err(Violation::new(
                "lockstep_stats_file",
                "an empty string",
                "a file path, or 'off'",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(body: &str) -> Parameters {
        let text = format!("eslas_sim:\n  ros__parameters:\n{body}");
        Parameters::from_yaml_str("s.yaml", &text, "/eslas_sim").unwrap()
    }

    fn world_error(body: &str) -> String {
        WorldConfig::from_parameters(&params(body))
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn defaults_validate() {
        WorldConfig::default().validate().unwrap();
        SimNodeConfig::default().validate().unwrap();
        assert_eq!(
            WorldConfig::from_parameters(&params("")).unwrap(),
            WorldConfig::default()
        );
    }

    #[test]
    fn parameters_override_fields_and_keep_defaults() {
        let p = Parameters::from_yaml_str(
            "s.yaml",
            "/**:\n  ros__parameters:\n    use_sim_time: true\n    seed: 3\n\
             eslas_sim:\n  ros__parameters:\n    lockstep: true\n    seed: 5\n    dt_s: 0.05\n\
             \x20   robot_start_random: true\n    puck_count: 2\n    puck_fence_inset_m: off\n\
             \x20   real_time_factor: off\n\
             other:\n  ros__parameters:\n    seed: 9\n",
            "/eslas_sim",
        )
        .unwrap();
        let c = WorldConfig::from_parameters(&p).unwrap();
        assert_eq!(c.seed, 5);
        assert_eq!(c.dt_s, 0.05);
        assert!(c.robot_start_random);
        assert_eq!(c.puck_count, 2);
        assert_eq!(c.puck_fence_inset_m, None);
        assert_eq!(c.goal_x_m, WorldConfig::default().goal_x_m);
        // the node's names are not the world's: they stay for the node
        assert_eq!(p.unused(), ["use_sim_time", "lockstep", "real_time_factor"]);
        let n = SimNodeConfig::from_parameters(&p).unwrap();
        assert!(n.lockstep);
        assert_eq!(n.real_time_factor, None);
        assert_eq!(p.unused(), ["use_sim_time"]);
    }

    #[test]
    fn wrong_types_name_the_parameter_its_line_and_what_is_allowed() {
        assert_eq!(
            world_error("    seed: 1\n    dt_s: fast\n"),
            "parameter 'dt_s' (s.yaml:4): found string \"fast\"; allowed: a double"
        );
        let e = world_error("    robot_start_random: 1\n");
        assert!(
            e.contains("'robot_start_random' (s.yaml:3)") && e.contains("a bool"),
            "{e}"
        );
        let e = world_error("    puck_count: 1.5\n");
        assert!(
            e.contains("'puck_count'") && e.contains("an integer"),
            "{e}"
        );
        let e = world_error("    puck_fence_inset_m: none\n");
        assert!(e.contains("a double, or 'off'"), "{e}");
    }

    #[test]
    fn out_of_range_names_the_parameter_its_line_and_the_range() {
        let e = world_error("    seed: 1\n    dt_s: -1.0\n");
        assert_eq!(
            e,
            "parameter 'dt_s' (s.yaml:4): found -1; allowed: a finite double > 0"
        );
        let e = world_error("    puck_fence_inset_m: 0.0\n");
        assert!(
            e.contains("'puck_fence_inset_m' (s.yaml:3)") && e.contains("> 0, or 'off'"),
            "{e}"
        );
        let e = world_error("    puck_count: 0\n");
        assert!(e.contains("'puck_count'") && e.contains("1..=64"), "{e}");
        let e = world_error("    physics_substeps: 1001\n");
        assert!(e.contains("1..=1000"), "{e}");
        let e = world_error("    goal_x_m: 10.0\n");
        assert!(e.contains("'goal_radius_m' (default)"), "{e}");
        let e = world_error("    spawn_wall_margin_m: 0.5\n    puck_fence_inset_m: 0.75\n");
        assert!(
            e.contains("'spawn_wall_margin_m' (s.yaml:3)") && e.contains("0.9 m"),
            "{e}"
        );
        // without the fence the smaller margin is fine
        WorldConfig::from_parameters(&params(
            "    spawn_wall_margin_m: 0.5\n    puck_fence_inset_m: off\n",
        ))
        .unwrap();
        let e = SimNodeConfig::from_parameters(&params("    real_time_factor: 0.0\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'real_time_factor' (s.yaml:3)") && e.contains("> 0, or 'off'"),
            "{e}"
        );
        let e = SimNodeConfig::from_parameters(&params("    aux_period_ticks: 0\n"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("'aux_period_ticks'") && e.contains(">= 1"),
            "{e}"
        );
    }

    #[test]
    fn an_unknown_name_is_unused_not_an_error() {
        let p = params("    seed: 2\n    puck_counts: 3\n");
        let c = WorldConfig::from_parameters(&p).unwrap();
        SimNodeConfig::from_parameters(&p).unwrap();
        assert_eq!(c.puck_count, 1);
        assert_eq!(p.unused(), ["puck_counts"]);
    }

    #[test]
    fn reads_a_parameter_file() {
        let path =
            std::env::temp_dir().join(format!("eslas_sim_world_{}.yaml", std::process::id()));
        std::fs::write(
            &path,
            "eslas_sim:\n  ros__parameters:\n    lockstep: true\n    puck_count: 2\n",
        )
        .unwrap();
        let c = WorldConfig::from_params_file(&path);
        let _ = std::fs::remove_file(&path);
        assert_eq!(c.unwrap().puck_count, 2);
        let e = WorldConfig::from_params_file(Path::new("/no/such.yaml")).unwrap_err();
        assert!(e.to_string().contains("/no/such.yaml"), "{e}");
    }

    #[test]
    fn serde_round_trip_and_defaults() {
        let c = WorldConfig {
            seed: 42,
            puck_count: 3,
            puck_fence_inset_m: None,
            ..WorldConfig::default()
        };
        let text = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<WorldConfig>(&text).unwrap(), c);
        let partial: WorldConfig = serde_json::from_str(r#"{"seed": 9}"#).unwrap();
        assert_eq!(
            partial,
            WorldConfig {
                seed: 9,
                ..WorldConfig::default()
            }
        );
    }
}
