//! [`WorldConfig`]: every parameter of the Capture-The-Flag world (paper Sec. V), with the
//! CTF defaults, loadable from a flat map of ROS 2 parameters or from the `eslas_sim`
//! section of `config/ctf.yaml`.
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
//! - A puck fence 0.75 m inside the walls that stops pucks but not the robot: a puck
//!   pressed against a wall cannot be pushed off it from behind (the robot cannot get
//!   between puck and wall), which lost pushes for every condition (`eslas_experiment
//!   --condition learning`: 17 of 21 timeouts traced on seeds 3, 5, 6, 7 ended with the puck
//!   at a wall). Puck centres stay 0.9 m from the walls, the spawn margin, and the robot
//!   always fits behind a puck. `puck_fence_inset_m: 0` gives the plain arena.
//! - One tick = 0.1 s of sim time = 2 physics substeps of 0.05 s.
//! - Episode timeout 600 s of sim time.
//! - Perception noise: Gaussian, sigma 0.02 rad on angles and 0.02 m on distances.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use thiserror::Error;

/// A malformed configuration value or file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ConfigError {
    /// A parameter has a value outside its valid range (or not finite).
    #[error("parameter `{name}` = {value}: {reason}")]
    InvalidValue {
        /// The parameter.
        name: String,
        /// Its value.
        value: f64,
        /// What is wrong with it.
        reason: String,
    },
    /// The parameter name is not one of [`WorldConfig::KEYS`].
    #[error("unknown world parameter `{0}`")]
    UnknownKey(String),
    /// A parameter has a type that cannot be read as a number.
    #[error("parameter `{name}` is not a number or boolean: {found}")]
    NotANumber {
        /// The parameter.
        name: String,
        /// What was found.
        found: String,
    },
    /// The YAML text could not be parsed.
    #[error("YAML parameter file: {0}")]
    Yaml(String),
}

/// Every parameter of the CTF world. `Default` is the CTF world described in the module docs.
/// Parameter names equal the field names (and the ROS 2 parameter names of node `eslas_sim`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct WorldConfig {
    /// Seed of the world's random numbers (puck spawns; perception noise uses a stream
    /// derived from it).
    pub seed: u64,
    /// Sim time per tick (one [`crate::World::step`]), seconds.
    pub dt_s: f64,
    /// Physics substeps per tick (each `dt_s / physics_substeps` long).
    pub physics_substeps: u32,
    /// Sim time at tick 0, seconds. Positive so that `/clock` is never 0 (ROS 2 reads a zero
    /// time as "unset").
    pub start_time_s: f64,
    /// Inner width (x extent) of the arena, metres.
    pub arena_width_m: f64,
    /// Inner height (y extent) of the arena, metres.
    pub arena_height_m: f64,
    /// Wall thickness, metres.
    pub wall_thickness_m: f64,
    /// Robot length along its heading, metres.
    pub robot_length_m: f64,
    /// Robot width, metres.
    pub robot_width_m: f64,
    /// Robot mass, kilograms (it pushes pucks and is stopped by walls).
    pub robot_mass_kg: f64,
    /// Maximum tangent speed, m/s (effort +-100 % maps onto +-this).
    pub max_speed_mps: f64,
    /// Maximum rotation speed, rad/s.
    pub max_turn_rate_radps: f64,
    /// Tangent acceleration bound, m/s^2.
    pub max_accel_mps2: f64,
    /// Rotational acceleration bound, rad/s^2.
    pub max_turn_accel_radps2: f64,
    /// Robot start x, metres.
    pub robot_start_x_m: f64,
    /// Robot start y, metres.
    pub robot_start_y_m: f64,
    /// Robot start yaw, radians.
    pub robot_start_yaw_rad: f64,
    /// Start the robot at a random free pose (on construction and reset) instead of the
    /// fixed start pose.
    pub robot_start_random: bool,
    /// Number of pucks (ids `puck0`, `puck1`, ...).
    pub puck_count: u32,
    /// Puck radius, metres.
    pub puck_radius_m: f64,
    /// Puck mass, kilograms.
    pub puck_mass_kg: f64,
    /// Puck linear damping, 1/s (there is no floor friction in top-down 2-D).
    pub puck_linear_damping: f64,
    /// Puck angular damping, 1/s.
    pub puck_angular_damping: f64,
    /// Friction coefficient of every contact (robot, puck, walls).
    pub friction: f64,
    /// Restitution of puck contacts.
    pub puck_restitution: f64,
    /// Goal base centre x, metres.
    pub goal_x_m: f64,
    /// Goal base centre y, metres.
    pub goal_y_m: f64,
    /// Goal base radius, metres; delivery when a puck centre is inside.
    pub goal_radius_m: f64,
    /// Minimum distance of a spawned puck centre from the walls, metres.
    pub spawn_wall_margin_m: f64,
    /// Puck fence: a low kerb this far inside each wall that stops pucks but not the robot
    /// (it drives over it), metres; 0 = no fence. A puck pressed against a wall cannot be
    /// pushed off it by a robot that pushes from behind (the robot cannot get between the
    /// puck and the wall): the push is lost for every condition. With the fence a puck
    /// centre stays `puck_fence_inset_m + puck_radius_m` from the walls, and the robot
    /// (0.38 m wide) always fits behind it. Needs `spawn_wall_margin_m >= puck_fence_inset_m
    /// + puck_radius_m` (pucks spawn inside the fence).
    pub puck_fence_inset_m: f64,
    /// Minimum distance of a spawned puck centre from the goal centre, metres.
    pub spawn_goal_clearance_m: f64,
    /// Minimum distance of a spawned puck centre from the robot centre, metres.
    pub spawn_robot_clearance_m: f64,
    /// Minimum distance between spawned puck centres, metres.
    pub spawn_puck_clearance_m: f64,
    /// An episode (one push) fails with TIMEOUT after this much sim time, seconds.
    pub episode_timeout_s: f64,
    /// Standard deviation of the Gaussian noise on perceived angles, radians (0 = none).
    pub noise_angle_rad: f64,
    /// Standard deviation of the Gaussian noise on perceived distances, metres (0 = none).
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
            puck_fence_inset_m: 0.75,
            spawn_goal_clearance_m: 1.5,
            spawn_robot_clearance_m: 0.8,
            spawn_puck_clearance_m: 0.6,
            episode_timeout_s: 600.0,
            noise_angle_rad: 0.02,
            noise_distance_m: 0.02,
        }
    }
}

fn invalid(name: &str, value: f64, reason: &str) -> ConfigError {
    ConfigError::InvalidValue {
        name: name.to_string(),
        value,
        reason: reason.to_string(),
    }
}

/// Reads a whole number >= `min` from an f64 parameter.
fn to_count(name: &str, value: f64, min: f64, max: f64) -> Result<f64, ConfigError> {
    if !value.is_finite() || value.fract() != 0.0 || value < min || value > max {
        return Err(invalid(
            name,
            value,
            &format!("must be a whole number in [{min}, {max}]"),
        ));
    }
    Ok(value)
}

impl WorldConfig {
    /// Every parameter name [`WorldConfig::set`] accepts (the field names).
    pub const KEYS: &'static [&'static str] = &[
        "seed",
        "dt_s",
        "physics_substeps",
        "start_time_s",
        "arena_width_m",
        "arena_height_m",
        "wall_thickness_m",
        "robot_length_m",
        "robot_width_m",
        "robot_mass_kg",
        "max_speed_mps",
        "max_turn_rate_radps",
        "max_accel_mps2",
        "max_turn_accel_radps2",
        "robot_start_x_m",
        "robot_start_y_m",
        "robot_start_yaw_rad",
        "robot_start_random",
        "puck_count",
        "puck_radius_m",
        "puck_mass_kg",
        "puck_linear_damping",
        "puck_angular_damping",
        "friction",
        "puck_restitution",
        "goal_x_m",
        "goal_y_m",
        "goal_radius_m",
        "spawn_wall_margin_m",
        "puck_fence_inset_m",
        "spawn_goal_clearance_m",
        "spawn_robot_clearance_m",
        "spawn_puck_clearance_m",
        "episode_timeout_s",
        "noise_angle_rad",
        "noise_distance_m",
    ];

    /// Sets one parameter by name. Booleans are 0 (false) or 1 (true); counts and the seed
    /// must be whole numbers. Does not check cross-parameter consistency: call
    /// [`WorldConfig::validate`] after the last `set`.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ConfigError> {
        if !value.is_finite() {
            return Err(invalid(name, value, "must be finite"));
        }
        match name {
            "seed" => self.seed = to_count(name, value, 0.0, 9.007_199_254_740_992e15)? as u64,
            "dt_s" => self.dt_s = value,
            "physics_substeps" => {
                self.physics_substeps = to_count(name, value, 1.0, 1000.0)? as u32
            }
            "start_time_s" => self.start_time_s = value,
            "arena_width_m" => self.arena_width_m = value,
            "arena_height_m" => self.arena_height_m = value,
            "wall_thickness_m" => self.wall_thickness_m = value,
            "robot_length_m" => self.robot_length_m = value,
            "robot_width_m" => self.robot_width_m = value,
            "robot_mass_kg" => self.robot_mass_kg = value,
            "max_speed_mps" => self.max_speed_mps = value,
            "max_turn_rate_radps" => self.max_turn_rate_radps = value,
            "max_accel_mps2" => self.max_accel_mps2 = value,
            "max_turn_accel_radps2" => self.max_turn_accel_radps2 = value,
            "robot_start_x_m" => self.robot_start_x_m = value,
            "robot_start_y_m" => self.robot_start_y_m = value,
            "robot_start_yaw_rad" => self.robot_start_yaw_rad = value,
            "robot_start_random" => {
                self.robot_start_random = to_count(name, value, 0.0, 1.0)? == 1.0
            }
            "puck_count" => self.puck_count = to_count(name, value, 1.0, 64.0)? as u32,
            "puck_radius_m" => self.puck_radius_m = value,
            "puck_mass_kg" => self.puck_mass_kg = value,
            "puck_linear_damping" => self.puck_linear_damping = value,
            "puck_angular_damping" => self.puck_angular_damping = value,
            "friction" => self.friction = value,
            "puck_restitution" => self.puck_restitution = value,
            "goal_x_m" => self.goal_x_m = value,
            "goal_y_m" => self.goal_y_m = value,
            "goal_radius_m" => self.goal_radius_m = value,
            "spawn_wall_margin_m" => self.spawn_wall_margin_m = value,
            "puck_fence_inset_m" => self.puck_fence_inset_m = value,
            "spawn_goal_clearance_m" => self.spawn_goal_clearance_m = value,
            "spawn_robot_clearance_m" => self.spawn_robot_clearance_m = value,
            "spawn_puck_clearance_m" => self.spawn_puck_clearance_m = value,
            "episode_timeout_s" => self.episode_timeout_s = value,
            "noise_angle_rad" => self.noise_angle_rad = value,
            "noise_distance_m" => self.noise_distance_m = value,
            _ => return Err(ConfigError::UnknownKey(name.to_string())),
        }
        Ok(())
    }

    /// The CTF defaults overridden by every key of `params` that is a world parameter
    /// ([`WorldConfig::KEYS`]); other keys (node parameters such as `lockstep`) are ignored.
    /// The result is validated.
    pub fn from_params<'a, I>(params: I) -> Result<Self, ConfigError>
    where
        I: IntoIterator<Item = (&'a str, f64)>,
    {
        let mut config = Self::default();
        for (name, value) in params {
            if Self::KEYS.contains(&name) {
                config.set(name, value)?;
            }
        }
        config.validate()?;
        Ok(config)
    }

    /// [`WorldConfig::from_params`] over a map.
    pub fn from_map(params: &BTreeMap<String, f64>) -> Result<Self, ConfigError> {
        Self::from_params(params.iter().map(|(k, v)| (k.as_str(), *v)))
    }

    /// Reads a ROS 2 parameter file (`node: ros__parameters: {...}` and `/**:`), taking the
    /// numeric and boolean parameters of `/**` then of `node_name` (the latter win).
    /// Unknown keys of the node section are ignored (they belong to the node wrapper).
    pub fn params_from_ros_yaml(
        text: &str,
        node_name: &str,
    ) -> Result<BTreeMap<String, f64>, ConfigError> {
        use yaml_rust2::{Yaml, YamlLoader};
        let docs = YamlLoader::load_from_str(text).map_err(|e| ConfigError::Yaml(e.to_string()))?;
        let mut out = BTreeMap::new();
        let Some(doc) = docs.first() else {
            return Ok(out);
        };
        for section in ["/**", node_name] {
            let params = &doc[section]["ros__parameters"];
            let Yaml::Hash(map) = params else {
                continue;
            };
            for (k, v) in map {
                let Some(key) = k.as_str() else {
                    continue;
                };
                let value = match v {
                    Yaml::Real(s) => s.parse::<f64>().ok(),
                    Yaml::Integer(i) => Some(*i as f64),
                    Yaml::Boolean(b) => Some(if *b { 1.0 } else { 0.0 }),
                    _ => None,
                };
                match value {
                    Some(x) => {
                        out.insert(key.to_string(), x);
                    }
                    None if Self::KEYS.contains(&key) => {
                        return Err(ConfigError::NotANumber {
                            name: key.to_string(),
                            found: format!("{v:?}"),
                        });
                    }
                    None => {}
                }
            }
        }
        Ok(out)
    }

    /// The world of the `eslas_sim` section of a ROS 2 parameter file such as
    /// `config/ctf.yaml` (CTF defaults for everything it does not set).
    pub fn from_ros_yaml(text: &str) -> Result<Self, ConfigError> {
        Self::from_map(&Self::params_from_ros_yaml(text, "eslas_sim")?)
    }

    /// Checks every value and their consistency (positive sizes, goal inside the arena,
    /// a spawn area left over, ...).
    pub fn validate(&self) -> Result<(), ConfigError> {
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
                return Err(invalid(name, v, "must be finite and > 0"));
            }
        }
        let non_negative = [
            ("puck_linear_damping", self.puck_linear_damping),
            ("puck_angular_damping", self.puck_angular_damping),
            ("friction", self.friction),
            ("puck_restitution", self.puck_restitution),
            ("spawn_wall_margin_m", self.spawn_wall_margin_m),
            ("puck_fence_inset_m", self.puck_fence_inset_m),
            ("spawn_goal_clearance_m", self.spawn_goal_clearance_m),
            ("spawn_robot_clearance_m", self.spawn_robot_clearance_m),
            ("spawn_puck_clearance_m", self.spawn_puck_clearance_m),
            ("noise_angle_rad", self.noise_angle_rad),
            ("noise_distance_m", self.noise_distance_m),
        ];
        for (name, v) in non_negative {
            if !v.is_finite() || v < 0.0 {
                return Err(invalid(name, v, "must be finite and >= 0"));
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
                return Err(invalid(name, v, "must be finite"));
            }
        }
        if self.physics_substeps == 0 {
            return Err(invalid("physics_substeps", 0.0, "must be >= 1"));
        }
        if self.puck_count == 0 {
            return Err(invalid("puck_count", 0.0, "must be >= 1"));
        }
        if self.puck_restitution > 1.0 {
            return Err(invalid(
                "puck_restitution",
                self.puck_restitution,
                "must be <= 1",
            ));
        }
        let hw = self.arena_width_m / 2.0;
        let hh = self.arena_height_m / 2.0;
        if self.goal_x_m.abs() + self.goal_radius_m > hw
            || self.goal_y_m.abs() + self.goal_radius_m > hh
        {
            return Err(invalid(
                "goal_radius_m",
                self.goal_radius_m,
                "the goal base must lie inside the arena",
            ));
        }
        let margin = self.spawn_wall_margin_m.max(self.puck_radius_m);
        if margin * 2.0 >= self.arena_width_m || margin * 2.0 >= self.arena_height_m {
            return Err(invalid(
                "spawn_wall_margin_m",
                self.spawn_wall_margin_m,
                "leaves no spawn area in the arena",
            ));
        }
        if self.puck_fence_inset_m > 0.0 {
            let inside = self.puck_fence_inset_m + self.puck_radius_m;
            if self.spawn_wall_margin_m < inside - 1e-9 {
                return Err(invalid(
                    "spawn_wall_margin_m",
                    self.spawn_wall_margin_m,
                    &format!(
                        "pucks would spawn in or outside the puck fence: must be >= \
                         puck_fence_inset_m + puck_radius_m = {inside} m"
                    ),
                ));
            }
            if self.goal_x_m.abs() + self.goal_radius_m > hw - self.puck_fence_inset_m
                || self.goal_y_m.abs() + self.goal_radius_m > hh - self.puck_fence_inset_m
            {
                return Err(invalid(
                    "puck_fence_inset_m",
                    self.puck_fence_inset_m,
                    "the goal base must lie inside the puck fence",
                ));
            }
        }
        let robot_half_diag = 0.5 * libm::hypot(self.robot_length_m, self.robot_width_m);
        if !self.robot_start_random
            && (self.robot_start_x_m.abs() + robot_half_diag > hw
                || self.robot_start_y_m.abs() + robot_half_diag > hh)
        {
            return Err(invalid(
                "robot_start_x_m",
                self.robot_start_x_m,
                "the robot start pose must lie inside the arena",
            ));
        }
        Ok(())
    }

    /// Physics substep length, seconds.
    pub fn substep_s(&self) -> f64 {
        self.dt_s / self.physics_substeps as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate() {
        WorldConfig::default().validate().unwrap();
        assert_eq!(WorldConfig::KEYS.len(), 36);
    }

    #[test]
    fn every_key_is_settable() {
        let mut c = WorldConfig::default();
        for k in WorldConfig::KEYS {
            let v = match *k {
                "robot_start_random" => 1.0,
                _ => 1.0,
            };
            c.set(k, v).unwrap_or_else(|e| panic!("{k}: {e}"));
        }
        assert!(matches!(
            c.set("no_such", 1.0),
            Err(ConfigError::UnknownKey(_))
        ));
    }

    #[test]
    fn bad_values_are_named() {
        let mut c = WorldConfig::default();
        let e = c.set("puck_count", 1.5).unwrap_err();
        assert!(e.to_string().contains("puck_count"), "{e}");
        let e = c.set("dt_s", f64::NAN).unwrap_err();
        assert!(e.to_string().contains("dt_s"), "{e}");
        c.dt_s = -1.0;
        assert!(c.validate().unwrap_err().to_string().contains("dt_s"));
        let mut c = WorldConfig {
            goal_x_m: 10.0,
            ..WorldConfig::default()
        };
        assert!(c.validate().is_err());
        c.goal_x_m = 0.0;
        c.validate().unwrap();
    }

    #[test]
    fn from_params_ignores_node_keys() {
        let c = WorldConfig::from_params([("lockstep", 1.0), ("seed", 7.0), ("puck_count", 2.0)])
            .unwrap();
        assert_eq!(c.seed, 7);
        assert_eq!(c.puck_count, 2);
    }

    #[test]
    fn reads_ros_yaml() {
        let text = "/**:\n  ros__parameters:\n    use_sim_time: true\n    seed: 3\n\
                    eslas_sim:\n  ros__parameters:\n    lockstep: false\n    seed: 5\n    dt_s: 0.05\n    robot_start_random: true\n\
                    other:\n  ros__parameters:\n    seed: 9\n";
        let c = WorldConfig::from_ros_yaml(text).unwrap();
        assert_eq!(c.seed, 5);
        assert_eq!(c.dt_s, 0.05);
        assert!(c.robot_start_random);
        let bad = "eslas_sim:\n  ros__parameters:\n    dt_s: fast\n";
        assert!(matches!(
            WorldConfig::from_ros_yaml(bad),
            Err(ConfigError::NotANumber { .. })
        ));
        assert!(WorldConfig::from_ros_yaml("eslas_sim: [").is_err());
    }

    #[test]
    fn serde_round_trip_and_defaults() {
        let c = WorldConfig {
            seed: 42,
            puck_count: 3,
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

    #[test]
    fn reads_the_project_config() {
        let text =
            std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../config/ctf.yaml"))
                .unwrap();
        // The file spells out the defaults (so users see every parameter).
        assert_eq!(
            WorldConfig::from_ros_yaml(&text).unwrap(),
            WorldConfig::default()
        );
    }
}
