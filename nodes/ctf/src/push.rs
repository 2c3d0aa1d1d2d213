//! The one CTF push controller, shared by the handcrafted skills of the paper's "manual"
//! condition (Sec. V; fed with perception) and the oracle ([`crate::oracle`]; fed with
//! ground truth).
//!
//! It works in the robot frame from the (angle, distance) of the puck and the goal, which
//! either the Input Abstractor's perception or the world's ground truth can supply. What a
//! user knows beyond that is optional: the walls ([`Walls`], per tick) to clamp its
//! waypoints into the arena, and whether it gives up ([`PushParams::stall`]) or detects
//! blocked waypoints ([`PushParams::blocked`]).
//!
//! - [`PushController::approach`] (`approach_puck`): turn toward the puck and drive to it,
//!   braking so that it arrives at rest; success when its distance is below
//!   [`PushParams::reach_distance_m`].
//! - [`PushController::push`] (`push_puck_to_goal`). With u the unit vector from the puck
//!   P to the goal:
//!   1. **Approach** the point B = P - u * (contact + gap) behind the puck; when the
//!      straight way passes too close to the puck, orbit it on the robot's side.
//!   2. **Align**: at B, turn to face along u.
//!   3. **Push** toward a point just inside the puck on the puck-goal line; back to
//!      Approach when the puck slips off the robot's front.
//!
//!   With [`Walls`], B and the orbit waypoints are clamped into the arena. Without them a
//!   waypoint may lie in (or too near) a wall and the robot stops short of it; with
//!   [`BlockedDetection`] a robot that makes no headway toward its waypoint for
//!   [`BlockedDetection::ticks`] while within [`BlockedDetection::arrive_m`] of B counts
//!   as arrived (the perception-side equivalent of clamping B); when it is blocked farther
//!   away (an orbit waypoint behind a wall) it orbits tighter, then the other way round.
//!   Success when the puck is within [`PushParams::goal_distance_m`] of the goal.
//!
//! With [`StallDetection`] both report FAILURE (and stop the robot) when their progress
//! measure (approach: the puck distance; push: puck-goal distance + distance to B,
//! smoothed) has not improved by [`StallDetection::progress_m`] for
//! [`StallDetection::ticks`], so the strategy layer chooses again.
//!
//! Speeds respect braking distances under the robot's acceleration bounds
//! (`v <= sqrt(2 a d)`), so the robot stops where it means to. The arithmetic is that of the
//! handcrafted controller the AMAF crate had (std's `f64` functions, in the same order), so
//! the manual condition ([`crate::handcrafted`]) is reproduced bit for bit
//! (nodes/experiment/tests/manual_condition.rs pins its pushes).

// eslas_sim::wrap_angle (libm::remainder) equals the handcrafted `%`-based wrap to the bit
// on the arguments used here (differences of two atan2 values, in [-2 pi, 2 pi]): both
// reduce exactly, and the one-turn correction is exact there (Sterbenz).
use eslas_runtime::config::Violation;
use eslas_sim::{wrap_angle, Pose2D};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

// The defaults of the settings' structs are those of the handcrafted skills of the manual
// condition (`handcrafted.*` parameters, [`crate::handcrafted::HandcraftedConfig`]): the
// simulated Pioneer's limits and the tuning the manual condition was measured with.

impl Default for RobotLimits {
    fn default() -> Self {
        Self {
            max_speed_mps: 0.5,
            max_turn_rate_radps: std::f64::consts::FRAC_PI_2,
            max_accel_mps2: 0.5,
            max_turn_accel_radps2: std::f64::consts::FRAC_PI_2,
        }
    }
}

impl Default for StallDetection {
    fn default() -> Self {
        Self {
            progress_m: 0.1,
            ticks: 150,
        }
    }
}

impl Default for BlockedDetection {
    fn default() -> Self {
        Self {
            arrive_m: 0.45,
            ticks: 15,
        }
    }
}

impl Default for PushParams {
    fn default() -> Self {
        Self {
            reach_distance_m: 0.6,
            goal_distance_m: 0.5,
            contact_distance_m: 0.37,
            clearance_m: 0.44,
            tuning: PushTuning::default(),
            limits: RobotLimits::default(),
            blocked: Some(BlockedDetection::default()),
            stall: Some(StallDetection::default()),
        }
    }
}

impl PushParams {
    /// Every length, angle, speed and gain must be finite and positive, the tick counts
    /// at least 1. The name in the [`Violation`] is the field's, dotted
    /// (`stall.ticks`).
    pub fn validate(&self) -> Result<(), Violation> {
        let (t, l) = (&self.tuning, &self.limits);
        let mut positive = vec![
            ("reach_distance_m", self.reach_distance_m),
            ("goal_distance_m", self.goal_distance_m),
            ("contact_distance_m", self.contact_distance_m),
            ("clearance_m", self.clearance_m),
            ("tuning.behind_gap_m", t.behind_gap_m),
            ("tuning.orbit_radius_m", t.orbit_radius_m),
            ("tuning.orbit_step_rad", t.orbit_step_rad),
            ("tuning.arrive_tolerance_m", t.arrive_tolerance_m),
            ("tuning.align_tolerance_rad", t.align_tolerance_rad),
            ("tuning.push_speed_mps", t.push_speed_mps),
            ("tuning.push_depth_m", t.push_depth_m),
            ("tuning.push_max_lateral_m", t.push_max_lateral_m),
            ("tuning.push_max_bearing_rad", t.push_max_bearing_rad),
            ("tuning.turn_gain", t.turn_gain),
            ("limits.max_speed_mps", l.max_speed_mps),
            ("limits.max_turn_rate_radps", l.max_turn_rate_radps),
            ("limits.max_accel_mps2", l.max_accel_mps2),
            ("limits.max_turn_accel_radps2", l.max_turn_accel_radps2),
        ];
        let mut ticks = Vec::new();
        if let Some(b) = &self.blocked {
            positive.push(("blocked.arrive_m", b.arrive_m));
            ticks.push(("blocked.ticks", b.ticks));
        }
        if let Some(st) = &self.stall {
            positive.push(("stall.progress_m", st.progress_m));
            ticks.push(("stall.ticks", st.ticks));
        }
        if let Some((name, v)) = positive
            .into_iter()
            .find(|(_, v)| !(v.is_finite() && *v > 0.0))
        {
            return Err(Violation::new(name, v, "a finite number > 0"));
        }
        if let Some((name, v)) = ticks.into_iter().find(|(_, v)| *v < 1) {
            return Err(Violation::new(name, v, "an integer >= 1"));
        }
        Ok(())
    }
}

impl Default for PushTuning {
    fn default() -> Self {
        Self {
            behind_gap_m: 0.2,
            orbit_radius_m: 0.7,
            orbit_step_rad: std::f64::consts::FRAC_PI_4,
            arrive_tolerance_m: 0.08,
            align_tolerance_rad: 10f64.to_radians(),
            push_speed_mps: 0.5,
            push_depth_m: 0.06,
            push_max_lateral_m: 0.15,
            push_max_bearing_rad: 30f64.to_radians(),
            turn_gain: 2.5,
        }
    }
}

/// The robot's motion limits the controller respects (the designer's knowledge of the
/// robot; the world's `max_*` bounds when it is the simulated Pioneer).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RobotLimits {
    /// Tangent speed at 100 % effort, m/s.
    pub max_speed_mps: f64,
    /// Rotation speed at 100 % effort, rad/s.
    pub max_turn_rate_radps: f64,
    /// Tangent acceleration bound (for braking distances), m/s^2.
    pub max_accel_mps2: f64,
    /// Rotation acceleration bound (for braking angles), rad/s^2.
    pub max_turn_accel_radps2: f64,
}

/// When a skill gives up: no progress of its smoothed progress measure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StallDetection {
    /// Improvement of the progress measure that counts as progress, m.
    pub progress_m: f64,
    /// Ticks without progress after which the skill reports FAILURE.
    pub ticks: u64,
}

/// Blocked-waypoint detection, the stand-in for wall knowledge when the walls are not
/// perceived.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BlockedDetection {
    /// Within this distance of B, a blocked robot counts as arrived at B, m.
    pub arrive_m: f64,
    /// Ticks without headway toward the waypoint that count as blocked.
    pub ticks: u64,
}

/// The tuning of the push scheme itself (the behind point, the orbit, alignment, pushing,
/// the turn gain), shared by every user; [`PushParams`] adds the sizes and detections.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PushTuning {
    /// Gap between the robot front and the puck at the behind point B, m.
    pub behind_gap_m: f64,
    /// Radius of the orbit round the puck, m.
    pub orbit_radius_m: f64,
    /// Angular step of the orbit waypoints, rad.
    pub orbit_step_rad: f64,
    /// Distance to B at which the robot counts as arrived, m.
    pub arrive_tolerance_m: f64,
    /// Heading error to u at which pushing starts, rad.
    pub align_tolerance_rad: f64,
    /// Tangent speed while pushing, m/s.
    pub push_speed_mps: f64,
    /// How far inside the puck the pushing target lies, m.
    pub push_depth_m: f64,
    /// Lateral offset from the puck-goal line at which pushing stops, m.
    pub push_max_lateral_m: f64,
    /// Bearing of the puck at which pushing stops, rad.
    pub push_max_bearing_rad: f64,
    /// Proportional gain of the rotation controller, 1/s.
    pub turn_gain: f64,
}

/// Everything the push controller is configured with: success distances, sizes, the
/// scheme's tuning, the robot's limits and the optional detections. The default is the
/// handcrafted skills' configuration ([`crate::handcrafted::HandcraftedConfig`], the
/// `handcrafted.*` parameters): perception only, so no walls, blocked-waypoint and stall
/// detection on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PushParams {
    /// `approach` succeeds when the puck is nearer than this, m.
    pub reach_distance_m: f64,
    /// `push` succeeds when the puck is nearer the goal than this, m.
    pub goal_distance_m: f64,
    /// Robot centre to puck centre at contact (puck radius + half robot length), m.
    pub contact_distance_m: f64,
    /// Distance from the puck centre the straight way to B must keep, m.
    pub clearance_m: f64,
    /// The push scheme's tuning.
    pub tuning: PushTuning,
    /// The robot's motion limits.
    pub limits: RobotLimits,
    /// Blocked-waypoint detection; `None`: never blocked.
    pub blocked: Option<BlockedDetection>,
    /// Giving up without progress; `None`: never gives up.
    pub stall: Option<StallDetection>,
}

/// Where the robot centre may go: the arena (centred on the world origin) shrunk by the
/// robot's reach, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArenaBounds {
    /// |x| bound of the robot centre, m.
    pub half_width_m: f64,
    /// |y| bound of the robot centre, m.
    pub half_height_m: f64,
}

/// The walls as known at one tick: the bounds and the robot's pose in the arena frame
/// (to map the controller's robot-frame waypoints into the arena and back).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Walls {
    /// Where the robot centre may go.
    pub bounds: ArenaBounds,
    /// The robot's pose in the arena frame.
    pub robot: Pose2D,
}

impl Walls {
    /// Clamps the robot-frame point (x, y) into the bounds; a point inside is returned
    /// unchanged (bit for bit).
    pub fn clamp(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let (s, c) = self.robot.yaw_rad.sin_cos();
        let wx = self.robot.x_m + (c * x_m - s * y_m);
        let wy = self.robot.y_m + (s * x_m + c * y_m);
        let (hw, hh) = (self.bounds.half_width_m, self.bounds.half_height_m);
        if wx.abs() <= hw && wy.abs() <= hh {
            return (x_m, y_m);
        }
        let dx = wx.clamp(-hw, hw) - self.robot.x_m;
        let dy = wy.clamp(-hh, hh) - self.robot.y_m;
        (c * dx + s * dy, -s * dx + c * dy)
    }
}

/// An object as the robot sees it: bearing (REP 103, CCW positive) and distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polar {
    /// Bearing from the robot's heading, rad.
    pub angle_rad: f64,
    /// Distance from the robot centre, m.
    pub distance_m: f64,
}

/// Where a skill stands after a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Still working on it.
    Running,
    /// The success condition holds.
    Success,
    /// No progress for [`StallDetection::ticks`]: the skill gives up.
    Failure,
}

/// The phase of [`PushController::push`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PushPhase {
    /// Going to the behind point B (possibly around the puck).
    Approach,
    /// At B, turning to face the goal.
    Align,
    /// Pushing the puck toward the goal.
    Push,
}

/// One tick's output of the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput {
    /// Motor effort (tangent %, rotation %), paper IV-C.
    pub effort: [f64; 2],
    /// Outcome after this tick.
    pub outcome: Outcome,
    /// The skill's error: approach: puck distance; push: puck-goal distance, m.
    pub error_m: f64,
}

/// The state of one skill execution (reset at every new command).
#[derive(Debug, Clone)]
struct ExecutionState {
    phase: PushPhase,
    ticks: u64,
    /// Smoothed progress measure, the value at the last progress and its tick.
    cost_ema_m: Option<f64>,
    cost_ref_m: f64,
    progress_tick: u64,
    /// Smoothed distance to the current waypoint, its best value and tick.
    way_ema_m: Option<f64>,
    way_best_m: f64,
    way_best_tick: u64,
    /// Whether the last Approach tick went straight to B (else round the puck).
    last_direct: Option<bool>,
    /// Orbit radius override after being blocked on the way round, m.
    orbit_radius_m: Option<f64>,
    /// Orbit direction override (+1 / -1) after being blocked on the way round.
    orbit_sign: Option<f64>,
    /// Distance to B at which Align was entered (blocked arrival), m.
    align_radius_m: f64,
    /// Aligned at a blocked B (a wall): pushing tolerates a larger offset from the line.
    wall_push: bool,
    /// Puck-goal distance of the previous tick, m.
    prev_pg_m: Option<f64>,
    ended: Option<Outcome>,
}

impl Default for ExecutionState {
    fn default() -> Self {
        Self {
            phase: PushPhase::Approach,
            ticks: 0,
            cost_ema_m: None,
            cost_ref_m: f64::INFINITY,
            progress_tick: 0,
            way_ema_m: None,
            way_best_m: f64::INFINITY,
            way_best_tick: 0,
            last_direct: None,
            orbit_radius_m: None,
            orbit_sign: None,
            align_radius_m: 0.0,
            wall_push: false,
            prev_pg_m: None,
            ended: None,
        }
    }
}

/// The push controller: its tuning and the state of the running skill (one at a time;
/// [`PushController::reset`] at every new command). Deterministic: a function of the
/// inputs since the reset.
#[derive(Debug, Clone)]
pub struct PushController {
    params: PushParams,
    state: ExecutionState,
}

impl PushController {
    /// A controller before any command.
    pub fn new(params: PushParams) -> Self {
        Self {
            params,
            state: ExecutionState::default(),
        }
    }

    /// Starts a new skill execution.
    pub fn reset(&mut self) {
        self.state = ExecutionState::default();
    }

    /// The tuning.
    pub fn params(&self) -> &PushParams {
        &self.params
    }

    /// The phase of [`PushController::push`].
    pub fn phase(&self) -> PushPhase {
        self.state.phase
    }

    /// Records the progress measure; true when the skill has stalled.
    fn stalled(&mut self, cost_m: f64) -> bool {
        let Some(stall) = self.params.stall else {
            return false;
        };
        let st = &mut self.state;
        let ema = match st.cost_ema_m {
            None => cost_m,
            Some(e) => e + 0.2 * (cost_m - e),
        };
        st.cost_ema_m = Some(ema);
        if ema < st.cost_ref_m - stall.progress_m || st.cost_ref_m.is_infinite() {
            st.cost_ref_m = ema;
            st.progress_tick = st.ticks;
        }
        st.ticks - st.progress_tick > stall.ticks
    }

    /// Records the distance to the current waypoint; true when the robot has made no
    /// headway toward it for [`BlockedDetection::ticks`].
    fn blocked(&mut self, way_m: f64, driving: bool) -> bool {
        let st = &mut self.state;
        let ema = match st.way_ema_m {
            None => way_m,
            Some(e) => e + 0.3 * (way_m - e),
        };
        st.way_ema_m = Some(ema);
        if !driving || ema < st.way_best_m - 0.02 {
            st.way_best_m = ema;
            st.way_best_tick = st.ticks;
        }
        self.params
            .blocked
            .is_some_and(|b| st.ticks - st.way_best_tick > b.ticks)
    }

    fn clear_way(&mut self) {
        let st = &mut self.state;
        st.way_ema_m = None;
        st.way_best_m = f64::INFINITY;
        st.way_best_tick = st.ticks;
    }

    fn finish(&mut self, out: Outcome) -> Outcome {
        if out != Outcome::Running {
            self.state.ended = Some(out);
        }
        out
    }

    /// `approach_puck` for one tick: drive to the puck, arriving at rest.
    pub fn approach(&mut self, puck: Polar) -> ControlOutput {
        self.state.ticks += 1;
        let (puck_angle_rad, puck_distance_m) = (puck.angle_rad, puck.distance_m);
        let reach = self.params.reach_distance_m;
        let success = puck_distance_m < reach;
        if let Some(end) = self.state.ended {
            let effort = if end == Outcome::Failure {
                [0.0, 0.0]
            } else {
                self.go_to(puck_angle_rad, puck_distance_m - reach)
            };
            return ControlOutput {
                effort,
                outcome: end,
                error_m: puck_distance_m,
            };
        }
        let stalled = self.stalled(puck_distance_m);
        let outcome = self.finish(if success {
            Outcome::Success
        } else if stalled {
            Outcome::Failure
        } else {
            Outcome::Running
        });
        let effort = match outcome {
            Outcome::Failure => [0.0, 0.0],
            _ => self.go_to(puck_angle_rad, (puck_distance_m - reach).max(0.0)),
        };
        ControlOutput {
            effort,
            outcome,
            error_m: puck_distance_m,
        }
    }

    /// `push_puck_to_goal` for one tick; `walls`, when known, clamp B and the orbit
    /// waypoints into the arena.
    pub fn push(&mut self, puck: Polar, goal: Polar, walls: Option<&Walls>) -> ControlOutput {
        self.state.ticks += 1;
        let cfg = self.params;
        let clamp = |x: f64, y: f64| match walls {
            Some(w) => w.clamp(x, y),
            None => (x, y),
        };
        let puck_angle_rad = puck.angle_rad;
        let (px, py) = (
            puck.distance_m * puck.angle_rad.cos(),
            puck.distance_m * puck.angle_rad.sin(),
        );
        let (gx, gy) = (
            goal.distance_m * goal.angle_rad.cos(),
            goal.distance_m * goal.angle_rad.sin(),
        );
        let pg = (gx - px).hypot(gy - py).max(1e-9);
        let (ux, uy) = ((gx - px) / pg, (gy - py) / pg);
        let (nx, ny) = (-uy, ux);
        // the robot (origin) relative to the puck, along u and across it
        let s = -(px * ux + py * uy);
        let l = -(px * nx + py * ny);
        let contact = cfg.contact_distance_m;
        let behind = contact + cfg.tuning.behind_gap_m;
        let (bx, by) = clamp(px - ux * behind, py - uy * behind);
        let dist_b = bx.hypot(by);
        let heading_u = uy.atan2(ux);
        // Delivered: the puck is inside the goal disc, or it was at the goal's edge and has
        // jumped away (the world respawned it; no push moves it that far in one tick).
        let delivered = self
            .state
            .prev_pg_m
            .is_some_and(|prev| prev < cfg.goal_distance_m + 0.25 && pg - prev > 0.5);
        self.state.prev_pg_m = Some(pg);
        let success = pg < cfg.goal_distance_m || delivered;

        if let Some(Outcome::Failure) = self.state.ended {
            return ControlOutput {
                effort: [0.0, 0.0],
                outcome: Outcome::Failure,
                error_m: pg,
            };
        }
        let outcome = if let Some(end) = self.state.ended {
            end
        } else {
            let stalled = self.stalled(pg + dist_b);
            self.finish(if success {
                Outcome::Success
            } else if stalled {
                Outcome::Failure
            } else {
                Outcome::Running
            })
        };
        if delivered {
            // a new puck: start over on it
            self.state.phase = PushPhase::Approach;
            self.clear_way();
        }
        if outcome == Outcome::Failure {
            return ControlOutput {
                effort: [0.0, 0.0],
                outcome,
                error_m: pg,
            };
        }

        if self.state.phase == PushPhase::Push {
            let aligned = if self.state.wall_push {
                s < 0.0 && puck_angle_rad.abs() < 1.5 * cfg.tuning.push_max_bearing_rad
            } else {
                l.abs() < cfg.tuning.push_max_lateral_m
                    && s < -(contact - 0.1)
                    && puck_angle_rad.abs() < cfg.tuning.push_max_bearing_rad
            };
            if !aligned {
                self.state.phase = PushPhase::Approach;
                self.clear_way();
            }
        }
        if self.state.phase == PushPhase::Approach
            && l.abs() < cfg.tuning.push_max_lateral_m
            && s < -(contact - 0.1)
            && s > -behind - cfg.tuning.arrive_tolerance_m
            && puck_angle_rad.abs() < cfg.tuning.push_max_bearing_rad
            && heading_u.abs() < cfg.tuning.align_tolerance_rad
        {
            // already in the pushing pose (a new command while pushing)
            self.state.phase = PushPhase::Push;
            self.state.wall_push = false;
        }
        if self.state.phase == PushPhase::Approach && dist_b < cfg.tuning.arrive_tolerance_m {
            self.state.phase = PushPhase::Align;
            self.state.align_radius_m = 2.5 * cfg.tuning.arrive_tolerance_m;
            self.state.wall_push = false;
        }
        if self.state.phase == PushPhase::Align {
            if dist_b > self.state.align_radius_m {
                self.state.phase = PushPhase::Approach;
                self.clear_way();
            } else if heading_u.abs() < cfg.tuning.align_tolerance_rad {
                self.state.phase = PushPhase::Push;
            }
        }

        let effort = match self.state.phase {
            PushPhase::Push => {
                let d = contact - cfg.tuning.push_depth_m;
                let (tx, ty) = (px - ux * d, py - uy * d);
                let e = ty.atan2(tx);
                let v = cfg.tuning.push_speed_mps.min(cfg.limits.max_speed_mps) * e.cos().max(0.0);
                self.effort(v, self.turn(e))
            }
            PushPhase::Align => self.effort(0.0, self.turn(heading_u)),
            PushPhase::Approach => {
                let clear = cfg.clearance_m;
                let direct = segment_point_distance(0.0, 0.0, bx, by, px, py) >= clear;
                let (tx, ty) = if direct {
                    (bx, by)
                } else {
                    // orbit on the robot's side toward the behind direction
                    let phi = (-py).atan2(-px);
                    let phi_b = (-uy).atan2(-ux);
                    let dphi = wrap_angle(phi_b - phi);
                    let sign =
                        self.state
                            .orbit_sign
                            .unwrap_or(if dphi >= 0.0 { 1.0 } else { -1.0 });
                    let to_go = if sign * dphi >= 0.0 {
                        dphi.abs()
                    } else {
                        2.0 * PI - dphi.abs()
                    };
                    let phi_w = phi + sign * to_go.min(cfg.tuning.orbit_step_rad);
                    let rad = self
                        .state
                        .orbit_radius_m
                        .unwrap_or(cfg.tuning.orbit_radius_m);
                    clamp(px + rad * phi_w.cos(), py + rad * phi_w.sin())
                };
                let way = tx.hypot(ty);
                if self.state.last_direct != Some(direct) {
                    self.state.last_direct = Some(direct);
                    self.clear_way();
                }
                let progress_to = if direct {
                    dist_b
                } else {
                    // arc still to go round the puck
                    let phi = (-py).atan2(-px);
                    let dphi = wrap_angle((-uy).atan2(-ux) - phi);
                    let arc_rad = match self.state.orbit_sign {
                        Some(sg) if sg * dphi < 0.0 => 2.0 * PI - dphi.abs(),
                        _ => dphi.abs(),
                    };
                    arc_rad
                        * self
                            .state
                            .orbit_radius_m
                            .unwrap_or(cfg.tuning.orbit_radius_m)
                };
                let e = ty.atan2(tx);
                let driving = e.abs() <= PI / 3.0;
                if self.blocked(progress_to, driving) {
                    let arrive_m = cfg.blocked.map_or(0.0, |b| b.arrive_m);
                    if direct || dist_b < arrive_m {
                        // B is behind a wall: as near as it gets
                        self.state.phase = PushPhase::Align;
                        self.state.align_radius_m = dist_b + 0.1;
                        self.state.wall_push = true;
                    } else if self.state.orbit_radius_m.is_none() {
                        // the way round is blocked (a wall near the puck): a tighter orbit
                        self.state.orbit_radius_m = Some(cfg.clearance_m + 0.05);
                    } else {
                        // still blocked: go round the other way
                        let cur = self.state.orbit_sign.unwrap_or_else(|| {
                            let phi = (-py).atan2(-px);
                            let phi_b = (-uy).atan2(-ux);
                            if wrap_angle(phi_b - phi) >= 0.0 {
                                1.0
                            } else {
                                -1.0
                            }
                        });
                        self.state.orbit_sign = Some(-cur);
                    }
                    self.clear_way();
                }
                self.go_to(e, way)
            }
        };
        ControlOutput {
            effort,
            outcome,
            error_m: pg,
        }
    }

    /// Effort (%, %) for speeds (m/s, rad/s), paper IV-C.
    fn effort(&self, v_mps: f64, w_radps: f64) -> [f64; 2] {
        let lim = &self.params.limits;
        [
            (100.0 * v_mps / lim.max_speed_mps).clamp(-100.0, 100.0),
            (100.0 * w_radps / lim.max_turn_rate_radps).clamp(-100.0, 100.0),
        ]
    }

    /// Turn rate toward a bearing error, braking under the turn acceleration bound.
    fn turn(&self, e_rad: f64) -> f64 {
        let lim = &self.params.limits;
        let brake = (2.0 * lim.max_turn_accel_radps2 * e_rad.abs()).sqrt() * 0.9;
        let w = (self.params.tuning.turn_gain * e_rad.abs())
            .min(brake)
            .min(lim.max_turn_rate_radps);
        w.copysign(e_rad)
    }

    /// Effort that drives to a point at bearing `e_rad`, `d_m` away, arriving at rest
    /// (`v <= sqrt(2 a d)`); turns on the spot when it is more than 60 deg off.
    fn go_to(&self, e_rad: f64, d_m: f64) -> [f64; 2] {
        let lim = &self.params.limits;
        let w = self.turn(e_rad);
        if e_rad.abs() > PI / 3.0 {
            return self.effort(0.0, w);
        }
        let brake = (2.0 * lim.max_accel_mps2 * d_m.max(0.0)).sqrt() * 0.8;
        let c = e_rad.cos();
        self.effort(lim.max_speed_mps.min(brake) * c * c, w)
    }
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
    (px - (ax + t * dx)).hypot(py - (ay + t * dy))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The manual condition's tuning (the handcrafted skills' defaults).
    fn params() -> PushParams {
        PushParams::default()
    }

    fn at(angle_rad: f64, distance_m: f64) -> Polar {
        Polar {
            angle_rad,
            distance_m,
        }
    }

    #[test]
    fn approach_turns_toward_the_puck_and_brakes() {
        let mut c = PushController::new(params());
        let o = c.approach(at(0.5, 3.0));
        assert!(o.effort[1] > 0.0 && o.effort[0] > 0.0 && o.outcome == Outcome::Running);
        let o = c.approach(at(-2.5, 3.0));
        assert!(o.effort[1] < 0.0 && o.effort[0] == 0.0);
        let o = c.approach(at(0.0, 0.65));
        assert!(o.effort[0] > 0.0 && o.effort[0] < 40.0, "{:?}", o.effort);
        assert_eq!(c.approach(at(0.0, 0.3)).outcome, Outcome::Success);
    }

    #[test]
    fn push_forward_when_behind_the_puck_and_success_at_the_goal() {
        let mut c = PushController::new(params());
        let o = c.push(at(0.0, 0.4), at(0.0, 4.0), None);
        assert_eq!(c.phase(), PushPhase::Push);
        assert!(o.effort[0] > 50.0 && o.effort[1].abs() < 1.0 && o.outcome == Outcome::Running);
        assert!((o.error_m - 3.6).abs() < 1e-9);
        assert_eq!(
            c.push(at(0.0, 0.4), at(0.0, 0.8), None).outcome,
            Outcome::Success
        );
    }

    #[test]
    fn a_blocked_push_fails_only_with_stall_detection() {
        let mut c = PushController::new(params());
        let n = (0..400)
            .take_while(|_| c.push(at(0.0, 0.4), at(0.0, 3.0), None).outcome != Outcome::Failure)
            .count();
        assert_eq!(n, 151);
        c.reset();
        assert_eq!(
            c.push(at(0.0, 0.4), at(0.0, 3.0), None).outcome,
            Outcome::Running
        );
        let mut c = PushController::new(PushParams {
            stall: None,
            ..params()
        });
        assert!(
            (0..400).all(|_| c.push(at(0.0, 0.4), at(0.0, 3.0), None).outcome == Outcome::Running)
        );
    }

    #[test]
    fn walls_clamp_points_outside_and_keep_points_inside() {
        let walls = Walls {
            bounds: ArenaBounds {
                half_width_m: 2.0,
                half_height_m: 2.0,
            },
            robot: Pose2D::new(1.0, 0.0, PI / 2.0),
        };
        // 0.5 m ahead of a robot facing +y: inside, unchanged
        assert_eq!(walls.clamp(0.5, 0.3), (0.5, 0.3));
        // 3 m to its right (world +x): clamped to x = 2, i.e. 1 m to its right
        let (x, y) = walls.clamp(0.0, -3.0);
        assert!(x.abs() < 1e-12 && (y + 1.0).abs() < 1e-12, "{x} {y}");
    }

    #[test]
    fn known_walls_move_the_behind_point_into_the_arena() {
        // robot at the wall x = 1.7, puck 0.4 m behind it, goal far behind: B (0.17 m
        // beyond the robot) is outside; clamped, B is where the robot stands
        let walls = Walls {
            bounds: ArenaBounds {
                half_width_m: 1.7,
                half_height_m: 1.7,
            },
            robot: Pose2D::new(1.7, 0.0, 0.0),
        };
        let (puck, goal) = (at(PI, 0.4), at(PI, 3.7));
        let mut free = PushController::new(params());
        free.push(puck, goal, None);
        assert_eq!(free.phase(), PushPhase::Approach);
        let mut walled = PushController::new(params());
        walled.push(puck, goal, Some(&walls));
        assert_eq!(walled.phase(), PushPhase::Align);
    }
}
