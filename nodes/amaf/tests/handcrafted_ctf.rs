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
