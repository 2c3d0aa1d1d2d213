//! The oracle: a scripted push controller on ground truth, the reference for what is
//! physically possible in the CTF world (and the experiment runner's `oracle` condition).
//!
//! Per tick, for the target puck P and the goal G, with u the unit vector from P to G:
//! 1. **Approach**: drive to the point B = P - u * (puck radius + half robot length + gap)
//!    behind the puck on the puck-goal line. When the straight way to B passes too close to
//!    the puck (the robot is on the wrong side), orbit the puck on the robot's side, through
//!    waypoints on a circle around P, until B is in clear view.
//! 2. At B, turn to face along u.
//! 3. **Push**: drive at the push speed towards a point just inside the puck on the
//!    puck-goal line (T = P - u * (contact distance - push depth)), which steers the puck
//!    back onto the line; fall back to Approach when the puck slips off the robot's front.
//!
//! Speeds respect braking distances under the world's acceleration bounds
//! (`v <= sqrt(2 a d)`), so the robot stops where it means to.

use crate::config::WorldConfig;
use crate::geom::{wrap_angle, Pose2D, PI};
use crate::world::GroundTruth;
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::MotorEffort;

/// Tuning of the oracle. `Default` is tuned for the default CTF world.
#[derive(Debug, Clone, PartialEq)]
pub struct OracleParams {
    /// Gap between the robot front and the puck at the behind point B, metres.
    pub behind_gap_m: f64,
    /// Radius of the orbit around the puck when going around it, metres.
    pub orbit_radius_m: f64,
    /// Extra clearance beyond puck radius + half robot width for the straight way to B, metres.
    pub path_clearance_m: f64,
    /// Angular step of the orbit waypoints, radians.
    pub orbit_step_rad: f64,
    /// Distance to B at which the robot counts as arrived, metres.
    pub arrive_tolerance_m: f64,
    /// Heading error to u at which pushing starts, radians.
    pub align_tolerance_rad: f64,
    /// Tangent speed while pushing, m/s.
    pub push_speed_mps: f64,
    /// How far inside the puck the pushing target lies, metres.
    pub push_depth_m: f64,
    /// Lateral offset from the puck-goal line at which pushing stops, metres.
    pub push_max_lateral_m: f64,
    /// Bearing of the puck at which pushing stops, radians.
    pub push_max_bearing_rad: f64,
    /// Proportional gain of the rotation controller, 1/s.
    pub turn_gain: f64,
}

impl Default for OracleParams {
    fn default() -> Self {
        Self {
            behind_gap_m: 0.2,
            orbit_radius_m: 0.7,
            path_clearance_m: 0.1,
            orbit_step_rad: 45f64.to_radians(),
            arrive_tolerance_m: 0.08,
            align_tolerance_rad: 10f64.to_radians(),
            push_speed_mps: 0.35,
            push_depth_m: 0.06,
            push_max_lateral_m: 0.15,
            push_max_bearing_rad: 30f64.to_radians(),
            turn_gain: 2.5,
        }
    }
}

/// The controller's phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OraclePhase {
    /// Going to the behind point (possibly around the puck).
    Approach,
    /// At the behind point, turning to face the goal.
    Align,
    /// Pushing the puck towards the goal.
    Push,
}

/// The scripted push controller. Deterministic, stateful (phase and target puck).
#[derive(Debug, Clone)]
pub struct Oracle {
    params: OracleParams,
    max_speed_mps: f64,
    max_turn_rate_radps: f64,
    max_accel_mps2: f64,
    max_turn_accel_radps2: f64,
    puck_radius_m: f64,
    robot_half_length_m: f64,
    robot_half_width_m: f64,
    arena_half_w_m: f64,
    arena_half_h_m: f64,
    phase: OraclePhase,
    target: Option<usize>,
}

impl Oracle {
    /// An oracle for the world of `config` with the default tuning.
    pub fn new(config: &WorldConfig) -> Self {
        Self::with_params(config, OracleParams::default())
    }

    /// An oracle with explicit tuning.
    pub fn with_params(config: &WorldConfig, params: OracleParams) -> Self {
        Self {
            params,
            max_speed_mps: config.max_speed_mps,
            max_turn_rate_radps: config.max_turn_rate_radps,
            max_accel_mps2: config.max_accel_mps2,
            max_turn_accel_radps2: config.max_turn_accel_radps2,
            puck_radius_m: config.puck_radius_m,
            robot_half_length_m: config.robot_length_m / 2.0,
            robot_half_width_m: config.robot_width_m / 2.0,
            arena_half_w_m: config.arena_width_m / 2.0,
            arena_half_h_m: config.arena_height_m / 2.0,
            phase: OraclePhase::Approach,
            target: None,
        }
    }

    /// The current phase.
    pub fn phase(&self) -> OraclePhase {
        self.phase
    }

    /// The index of the puck being pushed, once chosen.
    pub fn target(&self) -> Option<usize> {
        self.target
    }

    /// Target speeds (tangent m/s, rotation rad/s) for this tick.
    pub fn twist(&mut self, gt: &GroundTruth) -> (f64, f64) {
        if gt.pucks.is_empty() {
            return (0.0, 0.0);
        }
        let r = gt.robot;
        let (gx, gy) = (gt.goal.x_m, gt.goal.y_m);
        // Choose the puck with the shortest robot -> puck -> goal way; keep it unless
        // another is better by more than 1 m.
        let cost = |p: &Pose2D| r.distance_to(p.x_m, p.y_m) + p.distance_to(gx, gy);
        let mut best = 0;
        for (i, p) in gt.pucks.iter().enumerate() {
            if cost(p) < cost(&gt.pucks[best]) {
                best = i;
            }
        }
        let target = match self.target {
            Some(t) if t < gt.pucks.len() && cost(&gt.pucks[t]) <= cost(&gt.pucks[best]) + 1.0 => t,
            _ => {
                self.phase = OraclePhase::Approach;
                best
            }
        };
        self.target = Some(target);
        let p = gt.pucks[target];

        let dgp = libm::hypot(gx - p.x_m, gy - p.y_m).max(1e-9);
        let (ux, uy) = ((gx - p.x_m) / dgp, (gy - p.y_m) / dgp);
        let (nx, ny) = (-uy, ux);
        let (rx, ry) = (r.x_m - p.x_m, r.y_m - p.y_m);
        let s = rx * ux + ry * uy;
        let l = rx * nx + ry * ny;
        let contact = self.puck_radius_m + self.robot_half_length_m;
        let behind = contact + self.params.behind_gap_m;
        let (bx, by) = self.clamp_to_arena(p.x_m - ux * behind, p.y_m - uy * behind);
        let heading_u = libm::atan2(uy, ux);
        let bearing_puck = r.bearing_to(p.x_m, p.y_m);

        if self.phase == OraclePhase::Push {
            let aligned = l.abs() < self.params.push_max_lateral_m
                && s < -(contact - 0.1)
                && bearing_puck.abs() < self.params.push_max_bearing_rad;
            if !aligned {
                self.phase = OraclePhase::Approach;
            }
        }
        if self.phase == OraclePhase::Approach
            && r.distance_to(bx, by) < self.params.arrive_tolerance_m
        {
            self.phase = OraclePhase::Align;
        }
        if self.phase == OraclePhase::Align {
            if r.distance_to(bx, by) > 2.5 * self.params.arrive_tolerance_m {
                self.phase = OraclePhase::Approach;
            } else if wrap_angle(heading_u - r.yaw_rad).abs() < self.params.align_tolerance_rad {
                self.phase = OraclePhase::Push;
            }
        }

        match self.phase {
            OraclePhase::Push => {
                let d = contact - self.params.push_depth_m;
                let (tx, ty) = (p.x_m - ux * d, p.y_m - uy * d);
                let e = r.bearing_to(tx, ty);
                let v = self.params.push_speed_mps.min(self.max_speed_mps) * libm::cos(e).max(0.0);
                (v, self.turn(e))
            }
            OraclePhase::Align => (0.0, self.turn(wrap_angle(heading_u - r.yaw_rad))),
            OraclePhase::Approach => {
                let clear =
                    self.puck_radius_m + self.robot_half_width_m + self.params.path_clearance_m;
                let (tx, ty) =
                    if segment_point_distance(r.x_m, r.y_m, bx, by, p.x_m, p.y_m) >= clear {
                        (bx, by)
                    } else {
                        // Orbit on the robot's side towards the behind direction.
                        let phi = libm::atan2(ry, rx);
                        let phi_b = libm::atan2(-uy, -ux);
                        let dphi = wrap_angle(phi_b - phi);
                        let sign = if dphi >= 0.0 { 1.0 } else { -1.0 };
                        let step = dphi.abs().min(self.params.orbit_step_rad);
                        let phi_w = phi + sign * step;
                        let rad = self.params.orbit_radius_m;
                        self.clamp_to_arena(
                            p.x_m + rad * libm::cos(phi_w),
                            p.y_m + rad * libm::sin(phi_w),
                        )
                    };
                self.go_to(r, tx, ty, l)
            }
        }
    }

    /// This tick's motor effort `[tangent %, rotation %]` (paper IV-C) from ground truth.
    pub fn effort(&mut self, gt: &GroundTruth) -> MotorEffort {
        let (v, w) = self.twist(gt);
        MotorEffort {
            stamp: Time::from_secs_f64(gt.time_s),
            tick: gt.tick,
            effort: vec![
                (100.0 * v / self.max_speed_mps).clamp(-100.0, 100.0),
                (100.0 * w / self.max_turn_rate_radps).clamp(-100.0, 100.0),
            ],
        }
    }

    fn turn(&self, e: f64) -> f64 {
        let brake = libm::sqrt(2.0 * self.max_turn_accel_radps2 * e.abs()) * 0.9;
        let w = (self.params.turn_gain * e.abs())
            .min(brake)
            .min(self.max_turn_rate_radps);
        if e >= 0.0 {
            w
        } else {
            -w
        }
    }

    fn go_to(&self, r: Pose2D, tx: f64, ty: f64, _lateral: f64) -> (f64, f64) {
        let e = r.bearing_to(tx, ty);
        let d = r.distance_to(tx, ty);
        let w = self.turn(e);
        if e.abs() > PI / 3.0 {
            return (0.0, w);
        }
        let brake = libm::sqrt(2.0 * self.max_accel_mps2 * d) * 0.8;
        let c = libm::cos(e);
        (self.max_speed_mps.min(brake) * c * c, w)
    }

    fn clamp_to_arena(&self, x: f64, y: f64) -> (f64, f64) {
        let m = libm::hypot(self.robot_half_length_m, self.robot_half_width_m) + 0.05;
        let hw = (self.arena_half_w_m - m).max(0.0);
        let hh = (self.arena_half_h_m - m).max(0.0);
        (x.clamp(-hw, hw), y.clamp(-hh, hh))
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
) -> Result<OracleReport, crate::WorldError> {
    let mut report = OracleReport {
        pushes: 0,
        delivered: 0,
        timeouts: 0,
        delivery_times_s: Vec::new(),
        failed_seeds: Vec::new(),
    };
    for seed in seeds {
        let mut world = crate::World::new(WorldConfig {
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

/// Distance from point (px, py) to the segment (ax, ay)-(bx, by).
fn segment_point_distance(ax: f64, ay: f64, bx: f64, by: f64, px: f64, py: f64) -> f64 {
    let (dx, dy) = (bx - ax, by - ay);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((px - ax) * dx + (py - ay) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    libm::hypot(px - (ax + t * dx), py - (ay + t * dy))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance() {
        assert!((segment_point_distance(0.0, 0.0, 2.0, 0.0, 1.0, 1.0) - 1.0).abs() < 1e-12);
        assert!((segment_point_distance(0.0, 0.0, 2.0, 0.0, 3.0, 0.0) - 1.0).abs() < 1e-12);
        assert!((segment_point_distance(0.0, 0.0, 0.0, 0.0, 3.0, 4.0) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn effort_is_within_range() {
        let config = WorldConfig::default();
        let mut world = crate::World::new(config.clone()).unwrap();
        let mut oracle = Oracle::new(&config);
        for _ in 0..50 {
            let e = oracle.effort(&world.ground_truth());
            assert_eq!(e.effort.len(), 2);
            assert!(e.effort.iter().all(|x| x.abs() <= 100.0));
            assert!(world.step_with_status(&e).input_error.is_none());
        }
    }
}
