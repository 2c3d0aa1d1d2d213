//! The handcrafted skill set in the CTF simulator core (no strategy layer: the push skill
//! is issued again on every SUCCESS or FAILURE, tests/common `handcrafted_push`).

mod common;

use common::*;
use eslas_amaf::config::SkillSource;
use eslas_amaf::AmafCore;

fn handcrafted(seed: u64) -> AmafCore {
    let mut cfg = ctf_config(seed);
    cfg.skills = SkillSource::Handcrafted;
    AmafCore::new(cfg).expect("config")
}

/// From world resets (random robot start, the world's puck spawn), every puck is delivered
/// within 90 s of sim time without a FAILURE report (measured, release, 40 seeds of
/// `examples/handcrafted_eval`: mean 25 s, max 42 s).
#[test]
fn pushes_from_spawn_are_delivered() {
    for seed in 0..8 {
        let mut amaf = handcrafted(seed);
        let mut world = ctf_world(seed);
        world.reset();
        let run = handcrafted_push(&mut amaf, &mut world, 0, 900);
        assert!(run.delivered_ticks.is_some(), "seed {seed}: {run:?}");
        assert_eq!(run.failures, 0, "seed {seed}: {run:?}");
    }
}

fn placed(seed: u64, puck: (f64, f64), robot: (f64, f64, f64)) -> eslas_sim::World {
    use eslas_sim::geom::Pose2D;
    // the plain arena: these scenes are about walls, which a robot's own world may have
    let mut world = plain_arena_world(seed);
    world.reset();
    world
        .set_puck_pose(
            0,
            Pose2D {
                x_m: puck.0,
                y_m: puck.1,
                yaw_rad: 0.0,
            },
        )
        .expect("puck pose");
    world
        .set_robot_pose(Pose2D {
            x_m: robot.0,
            y_m: robot.1,
            yaw_rad: robot.2,
        })
        .expect("robot pose");
    world
}

/// A puck 0.6 m from the left wall with the goal up-right: the behind point B lies in
/// the wall (the robot stops short of it and pushes from there). Bound 90 s of sim time
/// (measured 47 s in release with the controller alone, `examples/hc_trace`).
#[test]
fn a_puck_near_a_wall_is_delivered() {
    let mut amaf = handcrafted(1);
    let mut world = placed(1, (-2.4, 0.0), (0.0, -1.0, 0.0));
    let run = handcrafted_push(&mut amaf, &mut world, 0, 900);
    assert!(run.delivered_ticks.is_some(), "{run:?}");
}

/// A puck 0.7 m from both walls of the corner opposite the goal: B (behind the puck on
/// the puck-goal diagonal) is too near the corner for the robot to reach it. Bound 90 s
/// of sim time (`examples/handcrafted_eval -- 40 0.7`: 37/40 random robot starts
/// delivered, max 50 s; at 0.6 m only 7/40, see the README).
#[test]
fn a_puck_near_a_corner_is_delivered() {
    let mut amaf = handcrafted(1);
    let mut world = placed(1, (-2.3, -2.3), (0.0, -1.0, 3.0));
    let run = handcrafted_push(&mut amaf, &mut world, 0, 900);
    assert!(run.delivered_ticks.is_some(), "{run:?}");
}

/// A puck touching both walls of the corner opposite the goal cannot be pushed out (a
/// pusher only moves it along its contact normal, which points into the corner or along
/// a wall): the skill must say so (FAILURE, robot stopped), not run forever.
#[test]
fn a_puck_stuck_in_a_corner_reports_failure() {
    let mut amaf = handcrafted(1);
    let mut world = placed(1, (-2.84, -2.84), (0.0, -1.0, 3.0));
    let stall_s = amaf.config().handcrafted_stall_ticks as f64 * 0.1;
    let mut failed_at = None;
    for k in 0..1200u64 {
        let p = world.perception();
        let cmd = (k == 0).then(|| command(7, p.tick, "push_puck_to_goal", &["puck0", "goal"]));
        let out = amaf.process(&p, cmd.as_ref());
        assert_ne!(out.status.status, eslas_msgs::SkillStatus::SUCCESS);
        if out.status.command_id == 7 && out.status.status == eslas_msgs::SkillStatus::FAILURE {
            failed_at = Some(k);
            assert!(out.effort.effort.iter().all(|e| *e == 0.0));
            break;
        }
        world.step(&out.effort);
    }
    let k = failed_at.expect("FAILURE reported");
    // the skill gives up after stall_s without progress, after at most the approach
    assert!((k as f64) * 0.1 <= stall_s + 30.0, "failed after {k} ticks");
}
