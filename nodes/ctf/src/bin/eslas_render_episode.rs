//! `eslas_render_episode [--seed N] [--seconds S] [--params-file config/ctf.yaml] [--out episode.png] [--size PX]`:
//! runs the oracle in the CTF world for S sim seconds and draws the arena, the goal base,
//! the pucks' and the robot's paths to a PNG (see `eslas_sim::render`; the oracle is `eslas_ctf::oracle`).
use eslas_ctf::oracle::Oracle;
use eslas_sim::render::{render_png, EpisodeTrace};
use eslas_sim::{World, WorldConfig};
use std::path::PathBuf;

fn run() -> Result<(), String> {
    let mut seed: Option<u64> = None;
    let mut seconds = 120.0f64;
    let mut out = PathBuf::from("episode.png");
    let mut size = 800u32;
    let mut params: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--seed" => seed = Some(val()?.parse().map_err(|e| format!("--seed: {e}"))?),
            "--seconds" => seconds = val()?.parse().map_err(|e| format!("--seconds: {e}"))?,
            "--out" => out = PathBuf::from(val()?),
            "--size" => size = val()?.parse().map_err(|e| format!("--size: {e}"))?,
            "--params-file" => params = Some(PathBuf::from(val()?)),
            "-h" | "--help" => {
                println!("usage: eslas_render_episode [--seed N] [--seconds S] [--params-file FILE] [--out FILE.png] [--size PX]");
                return Ok(());
            }
            other => return Err(format!("unknown argument {other}")),
        }
    }
    let mut config = match &params {
        Some(p) => WorldConfig::from_params_file(p).map_err(|e| format!("{}: {e}", p.display()))?,
        None => WorldConfig::default(),
    };
    if let Some(s) = seed {
        config.seed = s;
    }
    if !(seconds.is_finite() && seconds > 0.0 && (16..=8192).contains(&size)) {
        return Err("--seconds must be > 0 and --size in [16, 8192]".into());
    }
    let mut world = World::new(config.clone()).map_err(|e| e.to_string())?;
    let mut oracle = Oracle::new(&config);
    let mut trace = EpisodeTrace::default();
    trace.record(&world, &[]);
    let ticks = (seconds / config.dt_s).ceil() as u64;
    let mut delivered = 0;
    for _ in 0..ticks {
        let effort = oracle.effort(&world.ground_truth());
        let events = world.step(&effort);
        delivered += events
            .iter()
            .filter(|e| e.outcome == eslas_msgs::EpisodeEvent::DELIVERED)
            .count();
        trace.record(&world, &events);
    }
    render_png(&world, &trace, &out, size).map_err(|e| e.to_string())?;
    println!(
        "{}: seed {}, {:.1} sim s, {} deliveries",
        out.display(),
        config.seed,
        ticks as f64 * config.dt_s,
        delivered
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("eslas_render_episode: {e}");
        std::process::exit(2);
    }
}
