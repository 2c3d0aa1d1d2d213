//! Benchmark of the ERROR MINIMIZER's decision time with learned models (release):
//!
//! ```text
//! cargo run --release -p eslas_amaf --example em_bench [-- <train_ticks> <bench_ticks> <deadline_s> <worker|inline>]
//! ```
//! Method: AMAF learns in-process on the CTF simulator core (`eslas_sim::World`, lockstep
//! budget, seed 11) for `train_ticks` (default 10000; with `AMAF_LOAD=<path>` the knowledge
//! is restored from a file saved by `AMAF_SAVE=<path>` instead, so that the timed phase can
//! run alone, e.g. under `chrt -f 10`); then the core switches to free-running mechanics:
//! wall-time budget with the deadline (default 1 ms) and the learning pass on a worker
//! thread (`inline` keeps it in `process`). `bench_ticks` (default 4000) ticks run mature
//! skills (decrease_angle / decrease_distance on puck0 and goal, 150 ticks each from a world
//! reset). Each `AmafCore::process` call that made an ERROR MINIMIZER decision is timed with
//! `Instant` (the ticks that start a learning pass are timed separately), and the thread's
//! run-queue wait during the call is read from /proc/thread-self/schedstat: a decision
//! with a run-queue wait was preempted by another process. Prints p50 / p99 / max of all
//! decisions, of the decisions that were not preempted, and of the time each decision was
//! not waiting on a run queue; the search's own overshoot past its deadline; the load
//! average; and the share of decisions served by the behaviour model without a search.
//! With `AMAF_SAVE=<path>` the knowledge after training is saved (input for
//! `eslas_amaf_fig16 --state`).

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use eslas_amaf::{AmafCore, BudgetMode};
use std::time::Instant;

/// This thread's (time on a CPU, time waiting on a run queue) in seconds, from
/// /proc/thread-self/schedstat: the run-queue wait during a decision is the time the
/// scheduler did not run it (preemption by other processes), which no deadline check in
/// the search can recover.
fn schedstat() -> Option<(f64, f64)> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let mut f = s.split_whitespace().map(|v| v.parse::<f64>().ok());
    Some((f.next()?? * 1e-9, f.next()?? * 1e-9))
}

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
    let worker = args.get(3).is_none_or(|s| s != "inline");
    let seed = 11;
    let mut cfg = ctf_config(seed);
    cfg.search.default_deadline_s = deadline_s;
    let interval = cfg.learning.interval_ticks;
    let mut amaf = AmafCore::new(cfg).expect("config");
    let mut world = ctf_world(seed);
    if let Ok(path) = std::env::var("AMAF_LOAD") {
        match amaf.restore(std::path::Path::new(&path)) {
            Ok(true) => println!("knowledge restored from {path} (no training)"),
            Ok(false) => panic!("AMAF_LOAD: no file at {path}"),
            Err(e) => panic!("AMAF_LOAD: {e}"),
        }
    } else {
        let t0 = Instant::now();
        train(&mut amaf, &mut world, train_ticks, |_| {});
        println!(
            "trained {train_ticks} ticks in {:.1} s wall (lockstep budget)",
            t0.elapsed().as_secs_f64()
        );
    }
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
    amaf.set_background_learning(worker);
    let before = amaf.stats();
    let mut times = Vec::new();
    let mut waits = Vec::new();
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
            let s0 = schedstat();
            let t = Instant::now();
            let out = amaf.process(&p, cmd.as_ref());
            let dt = t.elapsed().as_secs_f64();
            let s1 = schedstat();
            let wait = match (s0, s1) {
                (Some(a), Some(b)) => (b.1 - a.1).max(0.0),
                _ => 0.0,
            };
            if amaf.knowledge().age_ticks.is_multiple_of(interval) {
                learn_times.push(dt);
            } else if amaf.stats().decisions > d0 {
                times.push(dt);
                waits.push(wait);
            }
            world.step(&out.effort);
            k += 1;
        }
        id += 1;
    }
    amaf.wait_learning();
    let after = amaf.stats();
    let decisions = after.decisions - before.decisions;
    let served = after.served_by_behavior - before.served_by_behavior;
    let n = times.len();
    let goal = deadline_s + 0.0002;
    let over = times.iter().filter(|t| **t > goal).count();
    let over_preempted = times
        .iter()
        .zip(&waits)
        .filter(|(t, w)| **t > goal && **w > 0.0)
        .count();
    let mut quiet: Vec<f64> = times
        .iter()
        .zip(&waits)
        .filter(|(_, w)| **w == 0.0)
        .map(|(t, _)| *t)
        .collect();
    let mut running: Vec<f64> = times
        .iter()
        .zip(&waits)
        .map(|(t, w)| (t - w).max(0.0))
        .collect();
    let mut after_deadline: Vec<f64> = times
        .iter()
        .zip(&waits)
        .map(|(t, w)| (t - w - deadline_s).max(0.0))
        .collect();
    let line = |name: &str, v: &mut Vec<f64>| {
        let (p50, p90, p99, max) = (pct(v, 0.5), pct(v, 0.9), pct(v, 0.99), pct(v, 1.0));
        println!(
            "{name}: p50 {:.3} ms, p90 {:.3} ms, p99 {:.3} ms, max {:.3} ms ({} decisions)",
            p50 * 1e3,
            p90 * 1e3,
            p99 * 1e3,
            max * 1e3,
            v.len()
        );
        p99
    };
    println!(
        "deadline {:.3} ms (from the start of `process`); learning pass on {}; {n} timed decisions over {bench_ticks} ticks",
        deadline_s * 1e3,
        if worker { "a worker thread" } else { "the tick (inline)" }
    );
    let p99_all = line("decision time, all", &mut times);
    let p99_quiet = line(
        "decision time, not preempted (no run-queue wait)",
        &mut quiet,
    );
    line("decision time minus run-queue wait", &mut running);
    let over_own = after_deadline.iter().filter(|x| **x > 0.0002).count();
    line(
        "time past the deadline, run-queue wait excluded",
        &mut after_deadline,
    );
    let preempted = waits.iter().filter(|w| **w > 0.0).count();
    println!(
        "preempted decisions: {preempted} of {n} ({:.1} %); over deadline + 0.2 ms: {over} ({over_preempted} of them preempted); over it by the search itself (wait excluded): {over_own}",
        100.0 * preempted as f64 / n.max(1) as f64
    );
    if let Ok(l) = std::fs::read_to_string("/proc/loadavg") {
        println!(
            "load average (this machine has 2 cores, shared): {}",
            l.trim()
        );
    }
    let verdict = |p: f64| if p <= goal { "met" } else { "NOT met" };
    println!(
        "goal p99 <= deadline + 0.2 ms = {:.3} ms: {} for all decisions, {} for the decisions not preempted",
        goal * 1e3,
        verdict(p99_all),
        verdict(p99_quiet)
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
    let lmax = pct(&mut learn_times, 1.0);
    println!(
        "ticks that start a learning pass (every {interval} ticks, {}): median {:.1} ms, max {:.1} ms ({} passes; {} adopted from the worker)",
        if worker { "snapshot + spawn; the fit runs on the worker" } else { "the whole pass inline" },
        lt * 1e3,
        lmax * 1e3,
        learn_times.len(),
        amaf.learning_passes_adopted()
    );
}
