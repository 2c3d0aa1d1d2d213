//! The oracle: the shared push controller ([`crate::push`]) fed with ground truth, the
//! reference for what is physically possible in the CTF world (and the experiment
//! runner's `oracle` condition).
//!
//! Per tick it chooses the target puck (the shortest robot -> puck -> goal way, kept
//! unless another is shorter by [`OracleParams::retarget_margin_m`]), hands the controller
//! that puck and the goal in the robot frame (bearing and distance from the true poses)
//! and the walls ([`Walls`]: B and the orbit waypoints are clamped into the arena), and
//! never gives up (no [`StallDetection`](crate::push::StallDetection)). Switching to
//! another puck restarts the controller.

use crate::push::{
    ArenaBounds, BlockedDetection, Polar, PushController, PushParams, PushPhase, PushTuning,
    RobotLimits, Walls,
};
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::MotorEffort;
use eslas_sim::{GroundTruth, Pose2D, World, WorldConfig, WorldError};

/// Tuning of the oracle; the world's sizes and limits come from its [`WorldConfig`].
/// `Default` is tuned for the default CTF world.
#[derive(Debug, Clone, PartialEq)]
pub struct OracleParams {
    /// The push scheme's tuning.
    pub tuning: PushTuning,
    /// Extra clearance beyond puck radius + half robot width for the straight way to B, m.
    pub path_clearance_m: f64,
    /// Blocked-waypoint detection on top of the clamped waypoints; `None`: off.
    pub blocked: Option<BlockedDetection>,
    /// Another puck becomes the target when its robot -> puck -> goal way is shorter than
    /// the current target's by more than this, m.
    pub retarget_margin_m: f64,
    /// Margin between the robot's corners and the walls kept by clamped waypoints, m.
    pub wall_margin_m: f64,
}

impl Default for OracleParams {
    fn default() -> Self {
        Self {
            tuning: PushTuning {
                behind_gap_m: 0.2,
                orbit_radius_m: 0.7,
                orbit_step_rad: 45f64.to_radians(),
                arrive_tolerance_m: 0.08,
                align_tolerance_rad: 10f64.to_radians(),
                push_speed_mps: 0.35,
                push_depth_m: 0.06,
                push_max_lateral_m: 0.15,
                push_max_bearing_rad: 30f64.to_radians(),
                turn_gain: 2.5,
            },
            path_clearance_m: 0.1,
            blocked: None,
            retarget_margin_m: 1.0,
            wall_margin_m: 0.05,
        }
    }
}

impl OracleParams {
    /// The push controller's tuning for the world of `config`: contact at puck radius +
    /// half robot length, the straight way's clearance puck radius + half robot width +
    /// [`OracleParams::path_clearance_m`], the world's speed and acceleration bounds,
    /// success at the goal radius, no stall detection.
    pub fn push_params(&self, config: &WorldConfig) -> PushParams {
        let contact = config.puck_radius_m + config.robot_length_m / 2.0;
        PushParams {
            reach_distance_m: contact,
            goal_distance_m: config.goal_radius_m,
            contact_distance_m: contact,
            clearance_m: config.puck_radius_m + config.robot_width_m / 2.0 + self.path_clearance_m,
            tuning: self.tuning,
            limits: RobotLimits {
                max_speed_mps: config.max_speed_mps,
                max_turn_rate_radps: config.max_turn_rate_radps,
                max_accel_mps2: config.max_accel_mps2,
                max_turn_accel_radps2: config.max_turn_accel_radps2,
            },
            blocked: self.blocked,
            stall: None,
        }
    }

    /// Where the robot centre may go in the world of `config`: the arena shrunk by the
    /// robot's half diagonal + [`OracleParams::wall_margin_m`].
    pub fn arena_bounds(&self, config: &WorldConfig) -> ArenaBounds {
        let m =
            (config.robot_length_m / 2.0).hypot(config.robot_width_m / 2.0) + self.wall_margin_m;
        ArenaBounds {
            half_width_m: (config.arena_width_m / 2.0 - m).max(0.0),
            half_height_m: (config.arena_height_m / 2.0 - m).max(0.0),
        }
    }
}

/// The oracle: the shared push controller on ground truth, with the walls and a choice
/// among several pucks. Deterministic, stateful (controller state and target puck).
#[derive(Debug, Clone)]
pub struct Oracle {
    controller: PushController,
    bounds: ArenaBounds,
    retarget_margin_m: f64,
    target: Option<usize>,
}

impl Oracle {
    /// An oracle for the world of `config` with the default tuning.
    pub fn new(config: &WorldConfig) -> Self {
        Self::with_params(config, &OracleParams::default())
    }

    /// An oracle with explicit tuning.
    pub fn with_params(config: &WorldConfig, params: &OracleParams) -> Self {
        Self {
            controller: PushController::new(params.push_params(config)),
            bounds: params.arena_bounds(config),
            retarget_margin_m: params.retarget_margin_m,
            target: None,
        }
    }

    /// The controller's phase.
    pub fn phase(&self) -> PushPhase {
        self.controller.phase()
    }

    /// The index of the puck being pushed, once chosen.
    pub fn target(&self) -> Option<usize> {
        self.target
    }

    /// This tick's motor effort `[tangent %, rotation %]` (paper IV-C) from ground truth.
    pub fn effort(&mut self, gt: &GroundTruth) -> MotorEffort {
        MotorEffort {
            stamp: Time::from_secs_f64(gt.time_s),
            tick: gt.tick,
            effort: self.effort_pct(gt).to_vec(),
        }
    }

    fn effort_pct(&mut self, gt: &GroundTruth) -> [f64; 2] {
        if gt.pucks.is_empty() {
            return [0.0, 0.0];
        }
        let r = gt.robot;
        let (gx, gy) = (gt.goal.x_m, gt.goal.y_m);
        // the puck with the shortest robot -> puck -> goal way; kept unless another is
        // shorter by more than the margin
        let cost = |p: &Pose2D| r.distance_to(p.x_m, p.y_m) + p.distance_to(gx, gy);
        let mut best = 0;
        for (i, p) in gt.pucks.iter().enumerate() {
            if cost(p) < cost(&gt.pucks[best]) {
                best = i;
            }
        }
        let target = match self.target {
            Some(t)
                if t < gt.pucks.len()
                    && cost(&gt.pucks[t]) <= cost(&gt.pucks[best]) + self.retarget_margin_m =>
            {
                t
            }
            _ => {
                self.controller.reset();
                best
            }
        };
        self.target = Some(target);
        let p = gt.pucks[target];
        let seen = |x_m: f64, y_m: f64| Polar {
            angle_rad: r.bearing_to(x_m, y_m),
            distance_m: r.distance_to(x_m, y_m),
        };
        let walls = Walls {
            bounds: self.bounds,
            robot: r,
        };
        // without stall detection the outcome is never a failure: the oracle keeps pushing
        self.controller
            .push(seen(p.x_m, p.y_m), seen(gx, gy), Some(&walls))
            .effort
    }
}

/// The outcome of oracle pushes over several seeds ([`evaluate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct OracleReport {
    /// Pushes attempted.
    pub pushes: u32,
    /// Pushes that ended in a delivery.
    pub delivered: u32,
    /// Pushes that timed out.
    pub timeouts: u32,
    /// Duration of every delivered push, sim seconds.
    pub delivery_times_s: Vec<f64>,
    /// The seeds of the pushes that timed out.
    pub failed_seeds: Vec<u64>,
}

impl OracleReport {
    /// Delivered / attempted (0 when nothing was attempted).
    pub fn delivery_rate(&self) -> f64 {
        if self.pushes == 0 {
            0.0
        } else {
            self.delivered as f64 / self.pushes as f64
        }
    }

    /// Mean duration of the delivered pushes, sim seconds (NaN when none).
    pub fn mean_delivery_time_s(&self) -> f64 {
        self.delivery_times_s.iter().sum::<f64>() / self.delivery_times_s.len() as f64
    }

    /// Longest delivered push, sim seconds (0 when none).
    pub fn max_delivery_time_s(&self) -> f64 {
        self.delivery_times_s.iter().cloned().fold(0.0, f64::max)
    }
}

/// Runs the oracle in a fresh world for every seed (`config` with `seed` replaced) until
/// `pushes_per_seed` episodes have ended (delivered or timed out) and counts the outcomes.
pub fn evaluate(
    config: &WorldConfig,
    seeds: impl IntoIterator<Item = u64>,
    pushes_per_seed: u32,
) -> Result<OracleReport, WorldError> {
    let mut report = OracleReport {
        pushes: 0,
        delivered: 0,
        timeouts: 0,
        delivery_times_s: Vec::new(),
        failed_seeds: Vec::new(),
    };
    for seed in seeds {
        let mut world = World::new(WorldConfig {
            seed,
            ..config.clone()
        })?;
        let mut oracle = Oracle::new(world.config());
        let mut ended = 0;
        while ended < pushes_per_seed {
            let effort = oracle.effort(&world.ground_truth());
            for ev in world.step(&effort) {
                ended += 1;
                report.pushes += 1;
                if ev.outcome == eslas_msgs::EpisodeEvent::DELIVERED {
                    report.delivered += 1;
                    report.delivery_times_s.push(ev.duration_s);
                } else {
                    report.timeouts += 1;
                    report.failed_seeds.push(seed);
                }
            }
        }
    }
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn effort_is_within_range() {
        let config = WorldConfig::default();
        let mut world = World::new(config.clone()).unwrap();
        let mut oracle = Oracle::new(&config);
        for _ in 0..50 {
            let e = oracle.effort(&world.ground_truth());
            assert_eq!(e.effort.len(), 2);
            assert!(e.effort.iter().all(|x| x.abs() <= 100.0));
            assert!(world.step_with_status(&e).input_error.is_none());
        }
    }

    #[test]
    fn the_bounds_keep_the_robot_off_the_walls() {
        let config = WorldConfig::default();
        let b = OracleParams::default().arena_bounds(&config);
        let m = (0.22f64).hypot(0.19) + 0.05;
        assert!((b.half_width_m - (3.0 - m)).abs() < 1e-12);
        assert!((b.half_height_m - (3.0 - m)).abs() < 1e-12);
    }
}
