//! Cost of one `MotivationCore::process` tick with the default CTF drive on a perception
//! like sim_bridge's (11 tuples).
//!
//! Method: 200,000 ticks of a scripted perception (puck pushed, delivered every 500 ticks),
//! timed with `std::time::Instant` around the whole loop, after 10,000 warm-up ticks;
//! prints the mean time per tick. Run: `cargo run --release -p eslas_motivation --example
//! process_cost` (or without `--release` for the dev profile).

use std::time::Instant;

use eslas_motivation::MotivationCore;
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{Perception, PerceptionTuple};

fn perception(tick: u64) -> Perception {
    let phase = (tick % 500) as f64;
    let tuples = vec![
        PerceptionTuple::new("goal", "angle", 0.1),
        PerceptionTuple::new("goal", "distance", 2.0),
        PerceptionTuple::new("puck0", "angle", if phase < 250.0 { 1.0 } else { 0.05 }),
        PerceptionTuple::new("puck0", "distance", 0.4),
        PerceptionTuple::new("puck0", "goal_distance", 3.0 - 0.01 * phase),
        PerceptionTuple::new("robot", "speed", 0.3),
        PerceptionTuple::new("robot", "turn_rate", 0.0),
        PerceptionTuple::new("robot", "deliveries", (tick / 500) as f64),
        PerceptionTuple::new("robot", "time_since_delivery_s", phase * 0.1),
        PerceptionTuple::new("robot", "episode_time_s", phase * 0.1),
        PerceptionTuple::new("puck0", "extra", 0.0),
    ];
    Perception {
        stamp: Time::from_secs_f64(1.0 + tick as f64 * 0.1),
        tick,
        tuples,
    }
}

fn main() {
    let mut core = match MotivationCore::new(eslas_ctf::motivation::config()) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let inputs: Vec<Perception> = (0..210_000).map(perception).collect();
    let mut lumps = 0.0;
    for p in &inputs[..10_000] {
        lumps += core.process(p).drives[0].reward_lump;
    }
    let start = Instant::now();
    for p in &inputs[10_000..] {
        lumps += core.process(p).drives[0].reward_lump;
    }
    let elapsed = start.elapsed();
    let n = inputs.len() - 10_000;
    println!(
        "MotivationCore::process (CTF drive, 11 tuples): {:.2} us/tick over {n} ticks ({:.0} ticks/s); lump sum total {lumps}",
        elapsed.as_secs_f64() * 1e6 / n as f64,
        n as f64 / elapsed.as_secs_f64()
    );
}
