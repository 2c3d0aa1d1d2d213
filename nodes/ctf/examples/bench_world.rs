//! Benchmark of the in-process world core: `cargo run --release -p eslas_ctf --example
//! bench_world [-- TICKS]`. Prints simulated seconds per wall second at the configured step.
//!
//! Method: the default CTF world (seed 0), driven by the oracle (so the puck is pushed and
//! contacts are solved), one thread; each tick = oracle effort on ground truth + one
//! `World::step` + one `World::perception` (what the experiment runner does per tick).
//! A second figure steps with a constant effort only (the bare physics step). The wall time
//! is measured with `std::time::Instant` around the whole loop, after a 1,000-tick warm-up.
use eslas_ctf::oracle::Oracle;
use eslas_msgs::MotorEffort;
use eslas_sim::{World, WorldConfig};
use std::time::Instant;

fn main() {
    let ticks: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let config = WorldConfig::default();
    let Ok(mut world) = World::new(config.clone()) else {
        eprintln!("bench_world: invalid default config");
        std::process::exit(1);
    };
    let mut oracle = Oracle::new(&config);
    let mut deliveries = 0usize;
    let mut run = |world: &mut World, n: u64| {
        for _ in 0..n {
            let p = world.perception();
            std::hint::black_box(&p);
            let e = oracle.effort(&world.ground_truth());
            deliveries += world.step(&e).len();
        }
    };
    run(&mut world, 1_000);
    let t0 = Instant::now();
    run(&mut world, ticks);
    let wall = t0.elapsed().as_secs_f64();
    let sim = ticks as f64 * config.dt_s;
    println!(
        "full tick (perception + oracle + step), dt = {} s, {} physics substeps: {} ticks = {:.0} sim s in {:.3} wall s = {:.0}x real time ({:.2} us/tick, {} episodes ended)",
        config.dt_s,
        config.physics_substeps,
        ticks,
        sim,
        wall,
        sim / wall,
        1e6 * wall / ticks as f64,
        deliveries
    );
    let e = MotorEffort {
        effort: vec![60.0, 20.0],
        ..Default::default()
    };
    let t0 = Instant::now();
    for _ in 0..ticks {
        std::hint::black_box(world.step(&e));
    }
    let wall = t0.elapsed().as_secs_f64();
    println!(
        "step only (constant effort): {} ticks = {:.0} sim s in {:.3} wall s = {:.0}x real time ({:.2} us/tick)",
        ticks,
        sim,
        wall,
        sim / wall,
        1e6 * wall / ticks as f64
    );
}
