//! Prints a hash of a deterministic trajectory (robot and puck poses, bit for bit, and the
//! perception values) for a seed, driven by `chase_effort`: `cargo run -p eslas_sim --example trajectory_hash [-- SEED TICKS]`.
//! The determinism test runs it twice in separate processes and compares the output.
use eslas_sim::{chase_effort, World, WorldConfig};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seed: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1);
    let ticks: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3000);
    let mut world = match World::new(WorldConfig {
        seed,
        ..WorldConfig::default()
    }) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("trajectory_hash: {e}");
            std::process::exit(1);
        }
    };
    println!(
        "seed {seed} ticks {ticks} hash {:016x}",
        eslas_sim::trajectory_hash(&mut world, chase_effort, ticks)
    );
}
