//! Evaluates the handcrafted `push_puck_to_goal` in the CTF simulator core, without the
//! strategy layer: the skill is issued again on every SUCCESS or FAILURE (the harness of
//! tests/handcrafted.rs), from (a) world resets of many seeds (random robot start,
//! the world's puck spawns) and (b) pucks placed next to walls and in corners with the
//! robot at random places. Prints delivery rate, time per delivery and failures.
//!
//! `cargo run --release -p eslas_ctf --example handcrafted_eval -- [SEEDS] [WALL_OFFSET_M]`
//! (WALL_OFFSET_M: the placed puck's centre distance from the wall(s), default touching)

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use rand::{Rng, SeedableRng};

fn main() {
    let seeds: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(50);
    // centre distance of a placed puck from the wall(s), m
    let offset_m: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.16);
    let max_ticks = 3000;
    for scenario in ["spawn", "wall", "corner"] {
        let mut times = Vec::new();
        let (mut failures, mut commands, mut lost) = (0, 0, Vec::new());
        for seed in 0..seeds {
            let mut amaf = handcrafted(seed);
            // the plain arena: the wall and corner scenarios need walls
            let mut world = plain_arena_world(seed);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            world.reset();
            let (hw, hh) = (
                world.config().arena_width_m / 2.0,
                world.config().arena_height_m / 2.0,
            );
            let r = offset_m.max(world.config().puck_radius_m + 0.01);
            let puck = match scenario {
                "wall" => {
                    let t = rng.random_range(-hw + 0.5..hw - 0.5);
                    match rng.random_range(0..4) {
                        0 => (-hw + r, t),
                        1 => (hw - r, t),
                        2 => (t, -hh + r),
                        _ => (t, hh - r),
                    }
                }
                "corner" => {
                    let sx = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    let sy = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
                    (sx * (hw - r), sy * (hh - r))
                }
                _ => {
                    let p = world.puck_poses()[0];
                    (p.x_m, p.y_m)
                }
            };
            if scenario != "spawn" {
                place_puck(&mut world, puck);
                // robot somewhere free, at least 1 m from the puck
                loop {
                    let (x, y) = (rng.random_range(-2.5..2.5), rng.random_range(-2.5..2.5));
                    if (x - puck.0).hypot(y - puck.1) > 1.0 {
                        place_robot(&mut world, (x, y, rng.random_range(-3.1..3.1)));
                        break;
                    }
                }
            }
            let run = handcrafted_push(&mut amaf, &mut world, 0, max_ticks);
            failures += run.failures;
            commands += run.commands;
            match run.delivered_ticks {
                Some(t) => times.push(t as f64 * world.config().dt_s),
                None => lost.push((seed, puck, world.puck_poses()[0], world.robot_pose())),
            }
        }
        let n = times.len();
        let mean = times.iter().sum::<f64>() / n.max(1) as f64;
        let max = times.iter().cloned().fold(0.0, f64::max);
        println!(
            "{scenario:7}: delivered {n}/{seeds} within {} s, mean {mean:.1} s, max {max:.1} s, {failures} FAILURE reports, {commands} commands",
            max_ticks as f64 * 0.1
        );
        for (seed, start, p, r) in lost {
            println!(
                "  lost seed {seed}: puck start ({:.2}, {:.2}) end ({:.2}, {:.2}), robot ({:.2}, {:.2}, {:.2})",
                start.0, start.1, p.x_m, p.y_m, r.x_m, r.y_m, r.yaw_rad
            );
        }
    }
}
