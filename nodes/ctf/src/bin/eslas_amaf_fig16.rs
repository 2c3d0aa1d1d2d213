//! `eslas_amaf_fig16`: Fig. 16 of the paper from a saved AMAF knowledge file of the CTF
//! task: the output AMAF's ERROR MINIMIZER chooses for "decrease the angle to the puck"
//! (the defaults `--action decrease_angle --target puck0` are the CTF task's; the grid
//! and the rendering are eslas_amaf's [`eslas_amaf::fig16`]).
//!
//! ```text
//! eslas_amaf_fig16 --state <knowledge.json> [--config config/ctf.yaml] [--target puck0]
//!                  [--action decrease_angle] [--out-dir .] [--budget-evals 4000]
//! ```
//! `--horizon-ticks N` sets the prediction horizon (default: the configured
//! `search.horizon_ticks`; 1 is the paper's next-value prediction). For each point of a 30 x 30 grid of (angle in [-pi, pi], distance in [0.3, 6] m) to the
//! target, the ERROR MINIMIZER chooses the output for the action with the learned models;
//! writes `fig16_tangent.png` and `fig16_rotation.png` (red -100 %, white 0, blue +100 %;
//! angle grows to the right, distance upward) and prints the grid as CSV-like lines.

use std::path::PathBuf;
use std::process::ExitCode;

use eslas_amaf::{fig16, AmafConfig, AmafCore};

/// The CTF task's target of Fig. 16: the puck.
const TARGET: &str = eslas_ctf::handcrafted::PUCK;
/// The action of Fig. 16: "decrease the angle" to the target.
const ACTION: &str = "decrease_angle";

fn main() -> ExitCode {
    let mut state: Option<PathBuf> = None;
    let mut config: Option<PathBuf> = None;
    let mut target = TARGET.to_string();
    let mut action = ACTION.to_string();
    let mut out_dir = PathBuf::from(".");
    let mut budget: u64 = 4000;
    let mut horizon: Option<usize> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().ok_or_else(|| format!("{a} needs a value"));
        let r: Result<(), String> = (|| {
            match a.as_str() {
                "--state" => state = Some(PathBuf::from(val()?)),
                "--config" => config = Some(PathBuf::from(val()?)),
                "--target" => target = val()?,
                "--action" => action = val()?,
                "--out-dir" => out_dir = PathBuf::from(val()?),
                "--horizon-ticks" => {
                    horizon = Some(
                        val()?
                            .parse()
                            .map_err(|e| format!("--horizon-ticks: {e}"))?,
                    )
                }
                "--budget-evals" => {
                    budget = val()?.parse().map_err(|e| format!("--budget-evals: {e}"))?
                }
                "-h" | "--help" => {
                    println!("eslas_amaf_fig16 --state <knowledge.json> [--config f.yaml] [--target puck0] [--action decrease_angle] [--out-dir .] [--budget-evals 4000]");
                    std::process::exit(0);
                }
                other => return Err(format!("unknown argument `{other}`")),
            }
            Ok(())
        })();
        if let Err(e) = r {
            eprintln!("eslas_amaf_fig16: {e}");
            return ExitCode::from(2);
        }
    }
    let Some(state) = state else {
        eprintln!("eslas_amaf_fig16: --state <knowledge.json> is required (a file saved by eslas_amaf, see persistence.path)");
        return ExitCode::from(2);
    };
    let cfg = match &config {
        Some(p) => match std::fs::read_to_string(p)
            .map_err(|e| e.to_string())
            .and_then(|t| {
                AmafConfig::from_yaml_str(&p.display().to_string(), &t).map_err(|e| e.to_string())
            }) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("eslas_amaf_fig16: {}: {e}", p.display());
                return ExitCode::FAILURE;
            }
        },
        None => AmafConfig::default(),
    };
    let mut core = match AmafCore::new(cfg) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("eslas_amaf_fig16: {e}");
            return ExitCode::FAILURE;
        }
    };
    match core.restore(&state) {
        Ok(true) => {}
        Ok(false) => {
            eprintln!("eslas_amaf_fig16: no knowledge file at {}", state.display());
            return ExitCode::FAILURE;
        }
        Err(e) => {
            eprintln!("eslas_amaf_fig16: {e}");
            return ExitCode::FAILURE;
        }
    }
    let (angles, distances) = fig16::grid(30, 30);
    let map = match core.output_map(
        &action,
        &target,
        &angles,
        &distances,
        horizon.unwrap_or(core.config().search.horizon_ticks),
        budget,
    ) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("eslas_amaf_fig16: {e}");
            return ExitCode::FAILURE;
        }
    };
    for (name, dim) in [("fig16_tangent.png", 0), ("fig16_rotation.png", 1)] {
        let p = out_dir.join(name);
        if let Err(e) = fig16::render(&map, dim, &p, 12) {
            eprintln!("eslas_amaf_fig16: {e}");
            return ExitCode::FAILURE;
        }
        println!("wrote {}", p.display());
    }
    println!("# distance_m, angle_rad, tangent_pct, rotation_pct");
    for (row, d) in map.iter().zip(&distances) {
        for (u, a) in row.iter().zip(&angles) {
            println!(
                "{d:.3}, {a:.3}, {:.1}, {:.1}",
                u[0],
                u.get(1).copied().unwrap_or(0.0)
            );
        }
    }
    ExitCode::SUCCESS
}
