//! The handcrafted skill set of the paper's "manual" condition (Sec. V): two near-optimal
//! CTF skills written by hand on the perceived angles and distances, served through the
//! same interface (catalog + status) as the learned skills.
//!
//! Both work in the robot frame from the perceived (angle, distance) of the puck and the
//! goal only (no ground truth, no map of the walls); the robot's limits (speed, turn rate,
//! accelerations) and body size are `handcrafted_*` parameters, the designer's knowledge.
//!
//! - `approach_puck` (1 target: the puck): turn toward it and drive to it, braking so that
//!   it arrives at rest; success when its distance is below `handcrafted_reach_distance_m`.
//! - `push_puck_to_goal` (2 targets: puck, goal): the oracle's scheme (sim_bridge
//!   `oracle.rs`) in the robot frame. With u the unit vector from the puck P to the goal:
//!   1. **Approach** the point B = P - u * (contact + gap) behind the puck; when the
//!      straight way passes too close to the puck, orbit it on the robot's side.
//!   2. **Align**: at B, turn to face along u.
//!   3. **Push** toward a point just inside the puck on the puck-goal line; back to
//!      Approach when the puck slips off the robot's front.
//!
//!   Walls are not perceived. When B or an orbit waypoint lies in (or too near) a wall the
//!   robot stops short of it: a robot that makes no headway toward its waypoint for
//!   `handcrafted_blocked_ticks` while within `handcrafted_blocked_arrive_m` of B counts
//!   as arrived (the perception-side equivalent of the oracle clamping B into the arena);
//!   when it is blocked farther away (an orbit waypoint behind a wall) it orbits the other
//!   way round. Success when the puck is within `handcrafted_goal_distance_m` of the goal.
//!
//! Both report FAILURE (and stop the robot) when their progress measure (approach: the
//! puck distance; push: puck-goal distance + distance to B, smoothed) has not improved by
//! `handcrafted_progress_m` for `handcrafted_stall_ticks`, or when a target is not
//! perceived, so the strategy layer chooses again.

use crate::action::{ActionDef, CoefficientFn, RefDef, Shape, StepDef, WeightedDef};
use crate::command::{training_status, Assignment};
use crate::config::AmafConfig;
use crate::control::{wrap_angle, Control};
use crate::core::Knowledge;
use crate::skills::{SkillContext, SkillSet};
use eslas_msgs::{SkillDefinition, SkillStatus};
use std::f64::consts::PI;

/// Id of the approach skill.
pub const APPROACH_PUCK: &str = "approach_puck";
/// Id of the push skill.
pub const PUSH_PUCK_TO_GOAL: &str = "push_puck_to_goal";

/// Definitions of the two handcrafted skills, for the SkillCatalog. Their steps describe
/// the success conditions (reference errors); the outputs come from the controllers.
pub fn definitions(cfg: &AmafConfig) -> Vec<SkillDefinition> {
    let dec = |p: &str, t: usize, w: f64| RefDef {
        control: Control::Decrease,
        property: p.into(),
        target_index: t,
        weight: w,
    };
    let act = |p: &str, t: usize| WeightedDef {
        control: Control::Decrease,
        property: p.into(),
        target_index: t,
        coefficient: CoefficientFn {
            shape: Shape::Step,
            scale: 1.0,
            start: 0.0,
        },
    };
    let approach = ActionDef::Complex {
        targets: 1,
        steps: vec![StepDef {
            references: vec![dec("distance", 0, 1.0)],
            success_threshold: cfg.handcrafted_reach_distance_m,
            precondition_threshold: 20.0,
            actions: vec![act("angle", 0), act("distance", 0)],
        }],
    };
    let push = ActionDef::Complex {
        targets: 2,
        steps: vec![StepDef {
            references: vec![dec("distance", 1, 1.0)],
            success_threshold: cfg.handcrafted_goal_distance_m,
            precondition_threshold: 20.0,
            actions: vec![act("distance", 0), act("distance", 1)],
        }],
    };
    vec![
        approach.to_definition(APPROACH_PUCK, vec!["puck0".into()], 1.0),
        push.to_definition(PUSH_PUCK_TO_GOAL, vec!["puck0".into(), "goal".into()], 1.0),
    ]
}

/// The handcrafted skill set (a [`SkillSet`] on eslas_amaf's public API only): the two
/// skills of [`definitions`], each executed by the [`Controller`]; under `train` it
/// explores (it learns nothing).
#[derive(Debug, Clone)]
pub struct HandcraftedSkills {
    controller: Controller,
    /// The status reported at the previous tick (a final status is kept).
    status: u8,
    /// Tick the running execution was commanded.
    start_tick: u64,
}

impl Default for HandcraftedSkills {
    fn default() -> Self {
        Self {
            controller: Controller::new(),
            status: SkillStatus::STARTING,
            start_tick: 0,
        }
    }
}

impl SkillSet for HandcraftedSkills {
    fn learns(&self) -> bool {
        false
    }

    fn definitions(&self, _knowledge: &Knowledge, cfg: &AmafConfig) -> Vec<SkillDefinition> {
        definitions(cfg)
    }

    fn commandable(
        &self,
        skill_id: &str,
        _knowledge: &Knowledge,
        cfg: &AmafConfig,
    ) -> Option<ActionDef> {
        definitions(cfg)
            .iter()
            .find(|d| d.id == skill_id)
            .and_then(|d| ActionDef::from_definition(d, 1.0).ok())
    }

    fn start(&mut self, _skill_id: &str, tick: u64) {
        self.status = SkillStatus::STARTING;
        self.start_tick = tick;
        self.controller.reset();
    }

    fn act(&mut self, ctx: &mut SkillContext<'_>) -> (Vec<f64>, SkillStatus) {
        let cmd = match ctx.assignment() {
            Assignment::Execute(cmd) => cmd.clone(),
            Assignment::Train { command_id } => {
                let status = training_status(*command_id);
                return (ctx.explore(), status);
            }
        };
        let cfg = ctx.config();
        let get = |i: usize, p: &str| cmd.targets.get(i).and_then(|o| ctx.value(o, p));
        let mut u = vec![0.0; cfg.dof];
        let out = if cmd.skill_id == APPROACH_PUCK {
            match (get(0, "angle"), get(0, "distance")) {
                (Some(a), Some(d)) => Some(self.controller.approach(a, d, cfg)),
                _ => None,
            }
        } else {
            match (
                get(0, "angle"),
                get(0, "distance"),
                get(1, "angle"),
                get(1, "distance"),
            ) {
                (Some(a), Some(d), Some(ga), Some(gd)) => {
                    Some(self.controller.push(a, d, ga, gd, cfg))
                }
                _ => None,
            }
        };
        if let Some(o) = &out {
            let n = 2.min(cfg.dof);
            u[..n].copy_from_slice(&o.effort[..n]);
        }
        let ok = out.is_some_and(|o| o.outcome == Outcome::Success);
        let status = if ctx.tick() == self.start_tick {
            SkillStatus::STARTING
        } else if out.is_none_or(|o| o.outcome == Outcome::Failure)
            || self.status == SkillStatus::FAILURE
        {
            SkillStatus::FAILURE
        } else if ok || self.status == SkillStatus::SUCCESS {
            SkillStatus::SUCCESS
        } else {
            SkillStatus::EXECUTION
        };
        self.status = status;
        let status = SkillStatus {
            command_id: cmd.command_id,
            skill_id: cmd.skill_id,
            targets: cmd.targets,
            status,
            progress: if ok { 1.0 } else { 0.0 },
            error: out.map_or(0.0, |o| o.error_m),
            ..Default::default()
        };
        (u, status)
    }
}

/// Where a handcrafted skill stands after a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Still working on it.
    Running,
    /// The success condition holds.
    Success,
    /// No progress for `handcrafted_stall_ticks`: the skill gives up.
    Failure,
}

/// The phase of `push_puck_to_goal`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PushPhase {
    /// Going to the behind point B (possibly around the puck).
    Approach,
    /// At B, turning to face the goal.
    Align,
    /// Pushing the puck toward the goal.
    Push,
}

/// One tick's output of a handcrafted controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HcOutput {
    /// Motor effort (tangent %, rotation %).
    pub effort: [f64; 2],
    /// Outcome after this tick.
    pub outcome: Outcome,
    /// The skill's error: approach: puck distance; push: puck-goal distance, m.
    pub error_m: f64,
}

/// The state of the running handcrafted skill (one at a time; [`Controller::reset`] at
/// every new command). Deterministic: a function of the perceptions since the reset.
#[derive(Debug, Clone)]
pub struct Controller {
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

impl Default for Controller {
    fn default() -> Self {
        Self::new()
    }
}

impl Controller {
    /// A controller before any command.
    pub fn new() -> Self {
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

    /// Starts a new skill execution.
    pub fn reset(&mut self) {
        *self = Self::new();
    }

    /// The phase of `push_puck_to_goal`.
    pub fn phase(&self) -> PushPhase {
        self.phase
    }

    /// Records the progress measure; true when the skill has stalled.
    fn stalled(&mut self, cost_m: f64, cfg: &AmafConfig) -> bool {
        let ema = match self.cost_ema_m {
            None => cost_m,
            Some(e) => e + 0.2 * (cost_m - e),
        };
        self.cost_ema_m = Some(ema);
        if ema < self.cost_ref_m - cfg.handcrafted_progress_m || self.cost_ref_m.is_infinite() {
            self.cost_ref_m = ema;
            self.progress_tick = self.ticks;
        }
        self.ticks - self.progress_tick > cfg.handcrafted_stall_ticks
    }

    /// Records the distance to the current waypoint; true when the robot has made no
    /// headway toward it for `handcrafted_blocked_ticks`.
    fn blocked(&mut self, way_m: f64, driving: bool, cfg: &AmafConfig) -> bool {
        let ema = match self.way_ema_m {
            None => way_m,
            Some(e) => e + 0.3 * (way_m - e),
        };
        self.way_ema_m = Some(ema);
        if !driving || ema < self.way_best_m - 0.02 {
            self.way_best_m = ema;
            self.way_best_tick = self.ticks;
        }
        self.ticks - self.way_best_tick > cfg.handcrafted_blocked_ticks
    }

    fn clear_way(&mut self) {
        self.way_ema_m = None;
        self.way_best_m = f64::INFINITY;
        self.way_best_tick = self.ticks;
    }

    fn finish(&mut self, out: Outcome) -> Outcome {
        if out != Outcome::Running {
            self.ended = Some(out);
        }
        out
    }

    /// `approach_puck` for one tick.
    pub fn approach(
        &mut self,
        puck_angle_rad: f64,
        puck_distance_m: f64,
        cfg: &AmafConfig,
    ) -> HcOutput {
        self.ticks += 1;
        let reach = cfg.handcrafted_reach_distance_m;
        let success = puck_distance_m < reach;
        if let Some(end) = self.ended {
            let effort = if end == Outcome::Failure {
                [0.0, 0.0]
            } else {
                self.go_to(puck_angle_rad, puck_distance_m - reach, cfg)
            };
            return HcOutput {
                effort,
                outcome: end,
                error_m: puck_distance_m,
            };
        }
        let stalled = self.stalled(puck_distance_m, cfg);
        let outcome = self.finish(if success {
            Outcome::Success
        } else if stalled {
            Outcome::Failure
        } else {
            Outcome::Running
        });
        let effort = match outcome {
            Outcome::Failure => [0.0, 0.0],
            _ => self.go_to(puck_angle_rad, (puck_distance_m - reach).max(0.0), cfg),
        };
        HcOutput {
            effort,
            outcome,
            error_m: puck_distance_m,
        }
    }

    /// `push_puck_to_goal` for one tick.
    pub fn push(
        &mut self,
        puck_angle_rad: f64,
        puck_distance_m: f64,
        goal_angle_rad: f64,
        goal_distance_m: f64,
        cfg: &AmafConfig,
    ) -> HcOutput {
        self.ticks += 1;
        let (px, py) = (
            puck_distance_m * puck_angle_rad.cos(),
            puck_distance_m * puck_angle_rad.sin(),
        );
        let (gx, gy) = (
            goal_distance_m * goal_angle_rad.cos(),
            goal_distance_m * goal_angle_rad.sin(),
        );
        let pg = (gx - px).hypot(gy - py).max(1e-9);
        let (ux, uy) = ((gx - px) / pg, (gy - py) / pg);
        let (nx, ny) = (-uy, ux);
        // the robot (origin) relative to the puck, along u and across it
        let s = -(px * ux + py * uy);
        let l = -(px * nx + py * ny);
        let contact = cfg.handcrafted_contact_distance_m;
        let behind = contact + cfg.handcrafted_behind_gap_m;
        let (bx, by) = (px - ux * behind, py - uy * behind);
        let dist_b = bx.hypot(by);
        let heading_u = uy.atan2(ux);
        // Delivered: the puck is inside the goal disc, or it was at the goal's edge and has
        // jumped away (the world respawned it; no push moves it that far in one tick).
        let delivered = self
            .prev_pg_m
            .is_some_and(|prev| prev < cfg.handcrafted_goal_distance_m + 0.25 && pg - prev > 0.5);
        self.prev_pg_m = Some(pg);
        let success = pg < cfg.handcrafted_goal_distance_m || delivered;

        if let Some(Outcome::Failure) = self.ended {
            return HcOutput {
                effort: [0.0, 0.0],
                outcome: Outcome::Failure,
                error_m: pg,
            };
        }
        let outcome = if let Some(end) = self.ended {
            end
        } else {
            let stalled = self.stalled(pg + dist_b, cfg);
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
            self.phase = PushPhase::Approach;
            self.clear_way();
        }
        if outcome == Outcome::Failure {
            return HcOutput {
                effort: [0.0, 0.0],
                outcome,
                error_m: pg,
            };
        }

        if self.phase == PushPhase::Push {
            let aligned = if self.wall_push {
                s < 0.0 && puck_angle_rad.abs() < 1.5 * cfg.handcrafted_push_max_bearing_rad
            } else {
                l.abs() < cfg.handcrafted_push_max_lateral_m
                    && s < -(contact - 0.1)
                    && puck_angle_rad.abs() < cfg.handcrafted_push_max_bearing_rad
            };
            if !aligned {
                self.phase = PushPhase::Approach;
                self.clear_way();
            }
        }
        if self.phase == PushPhase::Approach
            && l.abs() < cfg.handcrafted_push_max_lateral_m
            && s < -(contact - 0.1)
            && s > -behind - cfg.handcrafted_arrive_tolerance_m
            && puck_angle_rad.abs() < cfg.handcrafted_push_max_bearing_rad
            && heading_u.abs() < cfg.handcrafted_align_tolerance_rad
        {
            // already in the pushing pose (a new command while pushing)
            self.phase = PushPhase::Push;
            self.wall_push = false;
        }
        if self.phase == PushPhase::Approach && dist_b < cfg.handcrafted_arrive_tolerance_m {
            self.phase = PushPhase::Align;
            self.align_radius_m = 2.5 * cfg.handcrafted_arrive_tolerance_m;
            self.wall_push = false;
        }
        if self.phase == PushPhase::Align {
            if dist_b > self.align_radius_m {
                self.phase = PushPhase::Approach;
                self.clear_way();
            } else if heading_u.abs() < cfg.handcrafted_align_tolerance_rad {
                self.phase = PushPhase::Push;
            }
        }

        let effort = match self.phase {
            PushPhase::Push => {
                let d = contact - cfg.handcrafted_push_depth_m;
                let (tx, ty) = (px - ux * d, py - uy * d);
                let e = ty.atan2(tx);
                let v = cfg
                    .handcrafted_push_speed_mps
                    .min(cfg.handcrafted_max_speed_mps)
                    * e.cos().max(0.0);
                self.effort(v, self.turn(e, cfg), cfg)
            }
            PushPhase::Align => self.effort(0.0, self.turn(heading_u, cfg), cfg),
            PushPhase::Approach => {
                let clear = cfg.handcrafted_clearance_m;
                let direct = segment_point_distance(0.0, 0.0, bx, by, px, py) >= clear;
                let (tx, ty) = if direct {
                    (bx, by)
                } else {
                    // orbit on the robot's side toward the behind direction
                    let phi = (-py).atan2(-px);
                    let phi_b = (-uy).atan2(-ux);
                    let dphi = wrap_angle(phi_b - phi);
                    let sign = self
                        .orbit_sign
                        .unwrap_or(if dphi >= 0.0 { 1.0 } else { -1.0 });
                    let to_go = if sign * dphi >= 0.0 {
                        dphi.abs()
                    } else {
                        2.0 * PI - dphi.abs()
                    };
                    let phi_w = phi + sign * to_go.min(cfg.handcrafted_orbit_step_rad);
                    let rad = self
                        .orbit_radius_m
                        .unwrap_or(cfg.handcrafted_orbit_radius_m);
                    (px + rad * phi_w.cos(), py + rad * phi_w.sin())
                };
                let way = tx.hypot(ty);
                if self.last_direct != Some(direct) {
                    self.last_direct = Some(direct);
                    self.clear_way();
                }
                let progress_to = if direct {
                    dist_b
                } else {
                    // arc still to go round the puck
                    let phi = (-py).atan2(-px);
                    let dphi = wrap_angle((-uy).atan2(-ux) - phi);
                    let arc_rad = match self.orbit_sign {
                        Some(sg) if sg * dphi < 0.0 => 2.0 * PI - dphi.abs(),
                        _ => dphi.abs(),
                    };
                    arc_rad
                        * self
                            .orbit_radius_m
                            .unwrap_or(cfg.handcrafted_orbit_radius_m)
                };
                let e = ty.atan2(tx);
                let driving = e.abs() <= PI / 3.0;
                if self.blocked(progress_to, driving, cfg) {
                    if direct || dist_b < cfg.handcrafted_blocked_arrive_m {
                        // B is behind a wall: as near as it gets
                        self.phase = PushPhase::Align;
                        self.align_radius_m = dist_b + 0.1;
                        self.wall_push = true;
                    } else if self.orbit_radius_m.is_none() {
                        // the way round is blocked (a wall near the puck): a tighter orbit
                        self.orbit_radius_m = Some(cfg.handcrafted_clearance_m + 0.05);
                    } else {
                        // still blocked: go round the other way
                        let cur = self.orbit_sign.unwrap_or_else(|| {
                            let phi = (-py).atan2(-px);
                            let phi_b = (-uy).atan2(-ux);
                            if wrap_angle(phi_b - phi) >= 0.0 {
                                1.0
                            } else {
                                -1.0
                            }
                        });
                        self.orbit_sign = Some(-cur);
                    }
                    self.clear_way();
                }
                self.go_to(e, way, cfg)
            }
        };
        HcOutput {
            effort,
            outcome,
            error_m: pg,
        }
    }

    /// Effort (%, %) for speeds (m/s, rad/s).
    fn effort(&self, v_mps: f64, w_radps: f64, cfg: &AmafConfig) -> [f64; 2] {
        [
            (100.0 * v_mps / cfg.handcrafted_max_speed_mps).clamp(-100.0, 100.0),
            (100.0 * w_radps / cfg.handcrafted_max_turn_rate_radps).clamp(-100.0, 100.0),
        ]
    }

    /// Turn rate toward a bearing error, braking under the turn acceleration bound.
    fn turn(&self, e_rad: f64, cfg: &AmafConfig) -> f64 {
        let brake = (2.0 * cfg.handcrafted_max_turn_accel_radps2 * e_rad.abs()).sqrt() * 0.9;
        let w = (cfg.handcrafted_turn_gain * e_rad.abs())
            .min(brake)
            .min(cfg.handcrafted_max_turn_rate_radps);
        w.copysign(e_rad)
    }

    /// Effort that drives to a point at bearing `e_rad`, `d_m` away, arriving at rest
    /// (`v <= sqrt(2 a d)`); turns on the spot when it is more than 60 deg off.
    fn go_to(&self, e_rad: f64, d_m: f64, cfg: &AmafConfig) -> [f64; 2] {
        let w = self.turn(e_rad, cfg);
        if e_rad.abs() > PI / 3.0 {
            return self.effort(0.0, w, cfg);
        }
        let brake = (2.0 * cfg.handcrafted_max_accel_mps2 * d_m.max(0.0)).sqrt() * 0.8;
        let c = e_rad.cos();
        self.effort(cfg.handcrafted_max_speed_mps.min(brake) * c * c, w, cfg)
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

    #[test]
    fn approach_turns_toward_the_puck_and_brakes() {
        let cfg = AmafConfig::default();
        let mut c = Controller::new();
        let o = c.approach(0.5, 3.0, &cfg);
        assert!(o.effort[1] > 0.0 && o.effort[0] > 0.0 && o.outcome == Outcome::Running);
        let o = c.approach(-2.5, 3.0, &cfg);
        assert!(o.effort[1] < 0.0 && o.effort[0] == 0.0);
        // just outside the reach distance: slow
        let o = c.approach(0.0, cfg.handcrafted_reach_distance_m + 0.05, &cfg);
        assert!(o.effort[0] > 0.0 && o.effort[0] < 40.0, "{:?}", o.effort);
        assert_eq!(c.approach(0.0, 0.3, &cfg).outcome, Outcome::Success);
        assert_eq!(definitions(&cfg).len(), 2);
    }

    #[test]
    fn push_forward_when_behind_the_puck_and_success_at_the_goal() {
        let cfg = AmafConfig::default();
        let mut c = Controller::new();
        // puck straight ahead at contact, goal straight behind it: push forward
        let o = c.push(0.0, 0.4, 0.0, 4.0, &cfg);
        assert_eq!(c.phase(), PushPhase::Push);
        assert!(o.effort[0] > 50.0 && o.effort[1].abs() < 1.0 && o.outcome == Outcome::Running);
        assert!((o.error_m - 3.6).abs() < 1e-9);
        assert_eq!(c.push(0.0, 0.4, 0.0, 0.8, &cfg).outcome, Outcome::Success);
        // a puck at the goal's edge that jumps away was delivered (respawned)
        let mut c = Controller::new();
        assert_eq!(c.push(0.0, 0.4, 0.0, 1.0, &cfg).outcome, Outcome::Running);
        assert_eq!(c.push(1.0, 2.5, 0.0, 1.0, &cfg).outcome, Outcome::Success);
    }

    #[test]
    fn push_goes_round_a_puck_between_robot_and_goal_side() {
        let cfg = AmafConfig::default();
        let mut c = Controller::new();
        // puck 1 m ahead, goal behind the robot: the robot must go round the puck,
        // not drive into it
        let o = c.push(0.0, 1.0, PI, 2.0, &cfg);
        assert_eq!(c.phase(), PushPhase::Approach);
        assert!(o.effort[1].abs() > 10.0, "{:?}", o.effort);
    }

    #[test]
    fn a_blocked_push_reports_failure_and_stops() {
        let cfg = AmafConfig::default();
        let mut c = Controller::new();
        let mut failed_at = None;
        // the perception never changes: the puck does not move however the robot pushes
        for k in 0..cfg.handcrafted_stall_ticks + 10 {
            let o = c.push(0.0, 0.4, 0.0, 3.0, &cfg);
            if o.outcome == Outcome::Failure {
                failed_at = Some(k);
                assert_eq!(o.effort, [0.0, 0.0]);
                break;
            }
        }
        assert_eq!(failed_at, Some(cfg.handcrafted_stall_ticks + 1));
        assert_eq!(c.push(0.0, 0.4, 0.0, 3.0, &cfg).outcome, Outcome::Failure);
        // a new command starts afresh
        c.reset();
        assert_eq!(c.push(0.0, 0.4, 0.0, 3.0, &cfg).outcome, Outcome::Running);
    }

    #[test]
    fn a_stuck_approach_reports_failure() {
        let cfg = AmafConfig::default();
        let mut c = Controller::new();
        let n = (0..cfg.handcrafted_stall_ticks + 10)
            .take_while(|_| c.approach(0.3, 2.0, &cfg).outcome != Outcome::Failure)
            .count() as u64;
        assert_eq!(n, cfg.handcrafted_stall_ticks + 1);
    }
}
