//! Benchmark: time per interaction (one `StrategyCore::process` call that ends an
//! interaction: recording, experience heuristic, split/merge heuristics, prioritized
//! sweeping, decision) with 10,000 interactions in memory.
//!
//! Method: the corridor world of tests/common (every tick ends one interaction) with
//! theta_M = 10,000; 10,000 warm-up interactions fill the memory, then 5,000 measured
//! interactions are timed one by one with `std::time::Instant`; p50, p99, max and mean
//! are printed. Run: `cargo run --release -p eslas_strategy --example bench_interaction`.
#[path = "../tests/common/mod.rs"]
mod common;
use common::*;
use eslas_strategy::{StrategyConfig, StrategyCore};
use std::time::Instant;

fn main() {
    for seed in [1, 2, 3] {
        bench(seed);
    }
}

fn bench(seed: u64) {
    let cfg = StrategyConfig {
        theta_m: Some(10_000),
        ..config_30_visits()
    };
    let mut core = match StrategyCore::new(cfg) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            return;
        }
    };
    let mut w = Corridor::new(seed);
    w.run(&mut core, 10_001);
    let mut times = Vec::with_capacity(5000);
    for _ in 0..5000 {
        let inp = w.input();
        let t0 = Instant::now();
        let out = core.process(&inp);
        times.push(t0.elapsed().as_secs_f64() * 1e6);
        w.step(&out);
    }
    let st = core
        .strategy(DRIVE)
        .map(|s| (s.experience_len(), s.regions().region_count(), s.counts()));
    times.sort_by(f64::total_cmp);
    let p = |q: f64| times[((times.len() as f64 - 1.0) * q).round() as usize];
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    println!("seed {seed}: interactions in memory, regions, heuristics fired over the run: {st:?}");
    println!(
        "seed {seed}: time per interaction over {} interactions: p50 {:.1} us, p99 {:.1} us, max {:.1} us, mean {:.1} us",
        times.len(),
        p(0.5),
        p(0.99),
        times[times.len() - 1],
        mean
    );
}
