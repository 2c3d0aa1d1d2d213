//! Benchmark of the ERROR MINIMIZER's decision time with learned models (release):
//!
//! ```text
//! cargo run --release -p eslas_amaf --example em_bench [-- <train_ticks> <bench_ticks> <deadline_s>]
//! ```
//! Method: AMAF learns in-process on the CTF simulator core (`eslas_sim::World`, lockstep
//! budget, seed 11) for `train_ticks` (default 10000); then the budget switches to wall
//! time (free-running mode) with the deadline (default 1 ms) and `bench_ticks` (default
//! 4000) ticks run mature skills (decrease_angle / decrease_distance on puck0 and goal,
//! 150 ticks each from a world reset). Each `AmafCore::process` call that made an ERROR
//! MINIMIZER decision is timed with `Instant` (ticks on which the learning modules ran
//! inline are excluded: they are timed separately); prints p50 / p99 / max and the share of
//! decisions served by the behaviour model without a search. With `AMAF_SAVE=<path>` the
//! knowledge after training is saved (input for `eslas_amaf_fig16 --state`).

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use eslas_amaf::{AmafCore, BudgetMode};
use std::time::Instant;

fn pct(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let train_ticks: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let bench_ticks: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(4_000);
    let deadline_s: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.001);
    let seed = 11;
    let mut cfg = ctf_config(seed);
    cfg.default_deadline_s = deadline_s;
    let interval = cfg.learn_interval_ticks;
    let mut amaf = AmafCore::new(cfg).expect("config");
    let mut world = ctf_world(seed);
    let t0 = Instant::now();
    train(&mut amaf, &mut world, train_ticks, |_| {});
    println!(
        "trained {train_ticks} ticks in {:.1} s wall (lockstep budget)",
        t0.elapsed().as_secs_f64()
    );
    let cat = amaf.catalog();
    let skills: Vec<(String, String)> = cat
        .skills
        .iter()
        .filter(|s| s.id == "decrease_angle" || s.id == "decrease_distance")
        .flat_map(|s| {
            s.default_targets
                .iter()
                .map(move |t| (s.id.clone(), t.clone()))
        })
        .collect();
    println!("mature skills used: {skills:?}");
    if let Ok(path) = std::env::var("AMAF_SAVE") {
        match amaf.save(std::path::Path::new(&path)) {
            Ok(()) => println!("knowledge saved to {path} (for eslas_amaf_fig16 --state)"),
            Err(e) => println!("{e}"),
        }
    }
    if skills.is_empty() {
        println!("no mature skill: nothing to benchmark");
        return;
    }
    amaf.set_budget_mode(BudgetMode::WallTime);
    let before = amaf.stats();
    let mut times = Vec::new();
    let mut learn_times = Vec::new();
    let mut id = 1_000u64;
    let mut k = 0u64;
    while k < bench_ticks {
        let (skill, target) = &skills[(id as usize) % skills.len()];
        world.reset();
        for j in 0..150 {
            let p = world.perception();
            let cmd = (j == 0).then(|| command(id, p.tick, skill, &[target.as_str()]));
            let d0 = amaf.stats().decisions;
            let t = Instant::now();
            let out = amaf.process(&p, cmd.as_ref());
            let dt = t.elapsed().as_secs_f64();
            if amaf.knowledge().age_ticks.is_multiple_of(interval) {
                learn_times.push(dt);
            } else if amaf.stats().decisions > d0 {
                times.push(dt);
            }
            world.step(&out.effort);
            k += 1;
        }
        id += 1;
    }
    let after = amaf.stats();
    let decisions = after.decisions - before.decisions;
    let served = after.served_by_behavior - before.served_by_behavior;
    let n = times.len();
    let over = times.iter().filter(|t| **t > deadline_s + 0.0002).count();
    let (p50, p90, p95, p99, max) = (
        pct(&mut times, 0.5),
        pct(&mut times, 0.9),
        pct(&mut times, 0.95),
        pct(&mut times, 0.99),
        pct(&mut times, 1.0),
    );
    println!(
        "deadline {:.3} ms; {n} timed decisions over {bench_ticks} ticks",
        deadline_s * 1e3
    );
    println!(
        "decision time: p50 {:.3} ms, p90 {:.3} ms, p95 {:.3} ms, p99 {:.3} ms, max {:.3} ms; {over} over deadline + 0.2 ms",
        p50 * 1e3,
        p90 * 1e3,
        p95 * 1e3,
        p99 * 1e3,
        max * 1e3
    );
    if let Ok(l) = std::fs::read_to_string("/proc/loadavg") {
        println!(
            "load average (this machine has 2 cores, shared): {}",
            l.trim()
        );
    }
    println!(
        "goal p99 <= deadline + 0.2 ms = {:.3} ms: {}",
        (deadline_s + 0.0002) * 1e3,
        if p99 <= deadline_s + 0.0002 {
            "met"
        } else {
            "NOT met"
        }
    );
    println!(
        "served by the behaviour model: {served} of {decisions} decisions ({:.1} %)",
        100.0 * served as f64 / decisions.max(1) as f64
    );
    println!(
        "model evaluations per decision (mean): {:.0}",
        (after.evaluations - before.evaluations) as f64 / decisions.max(1) as f64
    );
    let lt = pct(&mut learn_times, 0.5);
    println!(
        "inline learning pass (every {interval} ticks): median {:.1} ms ({} passes)",
        lt * 1e3,
        learn_times.len()
    );
}
