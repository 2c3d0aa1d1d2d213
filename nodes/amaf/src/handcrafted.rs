//! The handcrafted skill set of the paper's "manual" condition (Sec. V): two near-optimal
//! CTF skills written by hand on the perceived angles and distances, served through the
//! same interface (catalog + status) as the learned skills.
//!
//! - `approach_puck` (1 target: the puck): turn toward it and drive to it; success when
//!   its distance is below `handcrafted_reach_distance_m`.
//! - `push_puck_to_goal` (2 targets: puck, goal): get behind the puck on the puck-goal
//!   line (going around it when on the wrong side), then push; success when the puck is
//!   within `handcrafted_goal_distance_m` of the goal.

use crate::action::{ActionDef, CoefficientFn, RefDef, Shape, StepDef, WeightedDef};
use crate::config::AmafConfig;
use crate::control::{wrap_angle, Control};
use eslas_msgs::SkillDefinition;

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

/// Output (tangent %, rotation %) that steers toward a point at (x, y) in the robot frame.
fn steer(x: f64, y: f64, slow_within_m: f64) -> [f64; 2] {
    let a = y.atan2(x);
    let d = x.hypot(y);
    let rot = (a / (std::f64::consts::FRAC_PI_4) * 100.0).clamp(-100.0, 100.0);
    let mut tan = if a.abs() < std::f64::consts::FRAC_PI_3 {
        100.0 * a.cos()
    } else {
        0.0
    };
    if d < slow_within_m {
        tan *= (d / slow_within_m).max(0.3);
    }
    [tan, rot]
}

/// `approach_puck`: (output, success).
pub fn approach(puck_angle_rad: f64, puck_distance_m: f64, cfg: &AmafConfig) -> ([f64; 2], bool) {
    let x = puck_distance_m * puck_angle_rad.cos();
    let y = puck_distance_m * puck_angle_rad.sin();
    (
        steer(x, y, 0.0),
        puck_distance_m < cfg.handcrafted_reach_distance_m,
    )
}

/// `push_puck_to_goal`: (output, success, puck-to-goal distance in m).
pub fn push(
    puck_angle_rad: f64,
    puck_distance_m: f64,
    goal_angle_rad: f64,
    goal_distance_m: f64,
    cfg: &AmafConfig,
) -> ([f64; 2], bool, f64) {
    let (px, py) = (
        puck_distance_m * puck_angle_rad.cos(),
        puck_distance_m * puck_angle_rad.sin(),
    );
    let (gx, gy) = (
        goal_distance_m * goal_angle_rad.cos(),
        goal_distance_m * goal_angle_rad.sin(),
    );
    let (dx, dy) = (gx - px, gy - py);
    let pg = dx.hypot(dy).max(1e-6);
    let (ux, uy) = (dx / pg, dy / pg);
    let success = pg < cfg.handcrafted_goal_distance_m;
    // angle between robot->puck and puck->goal
    let misalign = wrap_angle(uy.atan2(ux) - py.atan2(px)).abs();
    let behind = 0.55;
    let target = if misalign < 0.35 && puck_distance_m < 1.5 {
        // aligned: push through the puck toward the goal
        (px + ux * 0.5, py + uy * 0.5)
    } else {
        let (bx, by) = (px - ux * behind, py - uy * behind);
        // the robot is on the goal side of the puck: go around it
        let robot_ahead = -(px * ux + py * uy) > -0.1;
        if robot_ahead && puck_distance_m < 1.2 {
            // side waypoint, on the robot's side of the puck-goal line
            let (nx, ny) = (-uy, ux);
            let side = if -(px * nx + py * ny) >= 0.0 {
                1.0
            } else {
                -1.0
            };
            (
                px + nx * side * 0.8 - ux * 0.3,
                py + ny * side * 0.8 - uy * 0.3,
            )
        } else {
            (bx, by)
        }
    };
    (steer(target.0, target.1, 0.4), success, pg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controllers_turn_toward_and_push() {
        let cfg = AmafConfig::default();
        let (u, ok) = approach(0.5, 3.0, &cfg);
        assert!(u[1] > 0.0 && u[0] > 0.0 && !ok);
        let (u, _) = approach(-2.5, 3.0, &cfg);
        assert!(u[1] < 0.0 && u[0] == 0.0);
        assert!(approach(0.0, 0.3, &cfg).1);
        // puck straight ahead, goal straight behind it: push forward
        let (u, ok, pg) = push(0.0, 0.5, 0.0, 4.0, &cfg);
        assert!(u[0] > 50.0 && u[1].abs() < 1.0 && !ok && (pg - 3.5).abs() < 1e-9);
        assert!(push(0.0, 0.5, 0.0, 1.2, &cfg).1);
        assert_eq!(definitions(&cfg).len(), 2);
    }
}
