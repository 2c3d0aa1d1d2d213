//! The CTF task's handcrafted skill set (eslas_ctf::handcrafted) in AMAF's core on the CTF
//! simulator core: served through the same interface as learned skills, pushes delivered
//! from spawns and near walls, a stuck puck reported as FAILURE. No strategy layer: the
//! push skill is issued again on every SUCCESS or FAILURE ([`handcrafted_push`]). The
//! manual condition's pushes are pinned to the bit in
//! nodes/experiment/tests/manual_condition.rs.

mod common;

use common::*;
use eslas_msgs::{Perception, PerceptionTuple, SkillStatus};
use eslas_sim::World;

#[test]
fn handcrafted_skills_served_through_the_same_interface() {
    let seed = 3;
    let mut amaf = handcrafted(seed);
    let mut world = ctf_world(seed);
    let p = world.perception();
    let out = amaf.process(&p, None);
    let cat = out.catalog.expect("catalog");
    assert_eq!(
        cat.skills.iter().map(|s| s.id.as_str()).collect::<Vec<_>>(),
        ["approach_puck", "push_puck_to_goal"]
    );
    world.step(&out.effort);
    let mut ok = 0;
    for i in 0..5 {
        let t = trial(
            &mut amaf,
            &mut world,
            100 + i,
            "approach_puck",
            &["puck0"],
            300,
        );
        ok += t.success as u32;
    }
    assert!(ok >= 4, "approach_puck {ok}/5");
    let mut delivered = 0;
    for i in 0..3 {
        let t = trial(
            &mut amaf,
            &mut world,
            200 + i,
            "push_puck_to_goal",
            &["puck0", "goal"],
            1500,
        );
        delivered += t.success as u32;
    }
    assert!(delivered >= 2, "push_puck_to_goal {delivered}/3");
    let out = amaf.process(&world.perception(), None);
    assert!(
        out.status.status == SkillStatus::SUCCESS || out.status.status == SkillStatus::EXECUTION
    );
}

#[test]
fn bad_commands_are_logged_and_ignored() {
    let good = |tick| Perception {
        tick,
        tuples: vec![
            PerceptionTuple::new("puck0", "angle", 0.5),
            PerceptionTuple::new("puck0", "distance", 2.0),
        ],
        ..Default::default()
    };
    // the handcrafted skills exist from the start
    let mut hc = handcrafted(0);
    hc.process(&good(0), None);
    let cmd = command(8, 1, "approach_puck", &["puck9"]);
    let out = hc.process(&good(1), Some(&cmd));
    assert_ne!(out.status.command_id, 8);
    assert!(hc
        .take_warnings()
        .iter()
        .any(|w| w.contains("unknown target `puck9`")));
    let cmd = command(9, 2, "approach_puck", &["puck0", "goal"]);
    hc.process(&good(2), Some(&cmd));
    assert!(hc
        .take_warnings()
        .iter()
        .any(|w| w.contains("takes 1 target(s), got 2")));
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

fn placed(seed: u64, puck: (f64, f64), robot: (f64, f64, f64)) -> World {
    // the plain arena: these scenes are about walls, which a robot's own world may have
    let mut world = plain_arena_world(seed);
    world.reset();
    place_puck(&mut world, puck);
    place_robot(&mut world, robot);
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
/// delivered, max 50 s; at 0.6 m only 7/40).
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
    let stall = eslas_ctf::handcrafted::HandcraftedConfig::default().stall;
    let stall_s = stall.expect("stall detection on").ticks as f64 * 0.1;
    let mut failed_at = None;
    for k in 0..1200u64 {
        let p = world.perception();
        let cmd = (k == 0).then(|| command(7, p.tick, "push_puck_to_goal", &["puck0", "goal"]));
        let out = amaf.process(&p, cmd.as_ref());
        assert_ne!(out.status.status, SkillStatus::SUCCESS);
        if out.status.command_id == 7 && out.status.status == SkillStatus::FAILURE {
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
