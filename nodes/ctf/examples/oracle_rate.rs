//! Oracle delivery rate over seeds: `cargo run --release -p eslas_ctf --example oracle_rate
//! [-- SEEDS [PUSHES_PER_SEED [PUCKS [RANDOM_START]]]]` (defaults 50, 1, 1, 0). Prints the rate
//! and push times of the default CTF world (with PUCKS pucks, random robot start if 1).
use eslas_ctf::oracle;
use eslas_sim::WorldConfig;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seeds: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(50);
    let pushes: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1);
    let pucks: u32 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1);
    let random_start = args.get(4).is_some_and(|s| s == "1");
    let config = WorldConfig {
        puck_count: pucks,
        robot_start_random: random_start,
        ..WorldConfig::default()
    };
    match oracle::evaluate(&config, 0..seeds, pushes) {
        Ok(r) => {
            println!(
                "oracle: {} seeds x {} pushes: delivered {}/{} = {:.1} % (timeout {} s); push time mean {:.1} s, max {:.1} s; failed seeds {:?}",
                seeds,
                pushes,
                r.delivered,
                r.pushes,
                100.0 * r.delivery_rate(),
                config.episode_timeout_s,
                r.mean_delivery_time_s(),
                r.max_delivery_time_s(),
                r.failed_seeds
            );
        }
        Err(e) => {
            eprintln!("oracle_rate: {e}");
            std::process::exit(1);
        }
    }
}
