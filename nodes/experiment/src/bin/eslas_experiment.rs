//! `eslas_experiment`: the paper's evaluation protocol in one process (no DDS).
//!
//! Runs `--experiments N` independent experiments (seeds S, S+1, ...) of `--pushes K`
//! pushes for a `--condition`, in parallel over the cores, and writes `OUT/summary.json`,
//! `OUT/pushes.csv` and the figures. Every finished experiment is also recorded in
//! `OUT/experiments/` ([`eslas_experiment::records`]); `--resume` reads the experiments
//! recorded there by an interrupted invocation of the same run instead of running them again.

use clap::Parser;
use eslas_experiment::config::load_layer_configs_layered;
use eslas_experiment::pipeline::{
    run_experiment, Condition, ExperimentParams, LayerConfigs, WorldChange,
};
use eslas_experiment::plots;
use eslas_experiment::records::{text_crc32, ExecutableId, RecordStore, RunKey};
use eslas_experiment::summary::{
    converged_range, write_pushes_csv, write_summary, ExperimentResult, Summary,
};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Mutex;
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    version,
    about = "ESLAS experiments: the four layer cores in one process"
)]
struct Cli {
    /// Evaluation condition.
    #[arg(long, value_enum, default_value = "learning")]
    condition: Condition,
    /// Independent experiments (seeds).
    #[arg(long, default_value_t = 10)]
    experiments: u32,
    /// Pushes per experiment.
    #[arg(long, default_value_t = 30)]
    pushes: u32,
    /// First seed; experiment i uses seed + i.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "results/experiment")]
    out: PathBuf,
    /// ROS 2 parameter file of the node set.
    #[arg(long, default_value = "config/ctf.yaml")]
    config: PathBuf,
    /// A parameter file applied after --config (repeatable, in order; a world variant of
    /// config/variants/ sets only what it changes).
    #[arg(long)]
    variant: Vec<PathBuf>,
    /// Worker threads (default: available cores).
    #[arg(long)]
    jobs: Option<usize>,
    /// Safety bound of sim seconds per experiment.
    #[arg(long, default_value_t = 200_000.0)]
    max_sim_s: f64,
    /// Sample period of the learning curves (Fig. 14, 15), sim seconds.
    #[arg(long, default_value_t = 50.0)]
    sample_period_s: f64,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Reuse the experiments an earlier invocation of the same run recorded in
    /// OUT/experiments/ (same build, configuration, condition and parameters; a record of
    /// another run is an error); without it the records are removed and every experiment runs.
    #[arg(long)]
    resume: bool,
    /// The first push under the `--change`s (a fault in the middle of the run).
    #[arg(long, value_name = "K")]
    change_at_push: Option<u32>,
    /// A world parameter changed from push `--change-at-push` on, NAME:=VALUE (repeatable;
    /// changeable: wheel_gain_left, wheel_gain_right), e.g. `wheel_gain_right:=0.6`.
    #[arg(long, value_name = "NAME:=VALUE")]
    change: Vec<String>,
}

/// The `--change`s, checked against a world of `cfg` (a name that cannot change, or a
/// value out of range, is an error before any run).
fn world_changes(cli: &Cli, cfg: &LayerConfigs) -> Result<Vec<WorldChange>, String> {
    let at_push = match (cli.change_at_push, cli.change.is_empty()) {
        (None, true) => return Ok(Vec::new()),
        (None, false) => return Err("--change needs --change-at-push K".into()),
        (Some(_), true) => return Err("--change-at-push needs at least one --change".into()),
        (Some(k), false) => k,
    };
    let mut probe = eslas_sim::World::new(cfg.world.clone()).map_err(|e| e.to_string())?;
    cli.change
        .iter()
        .map(|c| {
            let (name, value) = c
                .split_once(":=")
                .ok_or_else(|| format!("--change {c}: expected NAME:=VALUE"))?;
            let value: f64 = value
                .trim()
                .parse()
                .map_err(|_| format!("--change {c}: '{value}' is not a number"))?;
            probe
                .change(name.trim(), value)
                .map_err(|e| format!("--change {c}: {e}"))?;
            Ok(WorldChange {
                at_push,
                name: name.trim().to_string(),
                value,
            })
        })
        .collect()
}

fn run(cli: Cli) -> Result<Summary, String> {
    let files: Vec<&std::path::Path> = std::iter::once(cli.config.as_path())
        .chain(cli.variant.iter().map(PathBuf::as_path))
        .collect();
    if let Some(missing) = files.iter().find(|f| !f.exists()) {
        return Err(format!("{}: parameter file not found", missing.display()));
    }
    let (cfg, unused): (LayerConfigs, _) =
        load_layer_configs_layered(&files).map_err(|e| e.to_string())?;
    for w in unused {
        eprintln!("eslas_experiment: warning: {}: {w}", cli.config.display());
    }
    std::fs::create_dir_all(&cli.out).map_err(|e| format!("{}: {e}", cli.out.display()))?;
    let params = ExperimentParams {
        condition: cli.condition,
        pushes: cli.pushes,
        max_sim_s: cli.max_sim_s,
        sample_period_s: cli.sample_period_s,
        changes: world_changes(&cli, &cfg)?,
    };
    let key = RunKey {
        condition: cli.condition.name().to_string(),
        pushes: cli.pushes,
        max_sim_s: cli.max_sim_s,
        sample_period_s: cli.sample_period_s,
        changes: format!("{:?}", params.changes),
        config_crc32: text_crc32(&format!("{cfg:?}")),
        executable: ExecutableId::current().map_err(|e| e.to_string())?,
    };
    let store = RecordStore::open(&cli.out, key).map_err(|e| e.to_string())?;
    // the recorded experiments, and the indices of those still to run
    let mut recorded = Vec::new();
    let mut todo: Vec<u32> = Vec::new();
    let prior_wall_s = if cli.resume {
        for i in 0..cli.experiments {
            match store
                .load(cli.seed + i as u64, i)
                .map_err(|e| e.to_string())?
            {
                Some(r) => recorded.push(r),
                None => todo.push(i),
            }
        }
        store.prior_wall_s().map_err(|e| e.to_string())?
    } else {
        store.clear().map_err(|e| e.to_string())?;
        todo.extend(0..cli.experiments);
        0.0
    };
    let resumed = recorded.len() as u32;
    if cli.resume {
        eprintln!(
            "eslas_experiment: resuming {}: {resumed} of {} experiments recorded, {} to run",
            cli.out.display(),
            cli.experiments,
            todo.len()
        );
    }
    let jobs = cli
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let bar = if cli.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(cli.experiments as u64)
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} experiments, {elapsed} elapsed, eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_prefix(cli.condition.name());
    bar.inc(resumed as u64);
    let next = AtomicU32::new(0);
    let results: Mutex<Vec<ExperimentResult>> = Mutex::new(recorded);
    let failure: Mutex<Option<String>> = Mutex::new(None);
    let t0 = Instant::now();
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| {
                while let Some(&i) = todo.get(next.fetch_add(1, Ordering::Relaxed) as usize) {
                    match run_experiment(&cfg, &params, i, cli.seed + i as u64) {
                        Ok(r) => {
                            if let Ok(mut v) = results.lock() {
                                // recorded under the lock (one writer of wall.json at a time): a
                                // run killed from now on resumes with this experiment
                                let saved = store.save(&r).and_then(|()| {
                                    store.save_wall_s(prior_wall_s + t0.elapsed().as_secs_f64())
                                });
                                if let Err(e) = saved {
                                    if let Ok(mut f) = failure.lock() {
                                        *f = Some(e.to_string());
                                    }
                                }
                                v.push(r);
                            }
                        }
                        Err(e) => {
                            if let Ok(mut f) = failure.lock() {
                                *f = Some(format!(
                                    "experiment {i} (seed {}): {e}",
                                    cli.seed + i as u64
                                ));
                            }
                        }
                    }
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish_and_clear();
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    let mut results = results
        .into_inner()
        .map_err(|_| "a worker panicked".to_string())?;
    results.sort_by_key(|r| r.experiment);
    let wall_s = prior_wall_s + t0.elapsed().as_secs_f64();
    let mut summary =
        Summary::from_results(cli.condition.name(), cli.seed, cli.pushes, &results, wall_s);
    summary.resumed_experiments = resumed;
    write_summary(&cli.out.join("summary.json"), &summary).map_err(|e| e.to_string())?;
    write_pushes_csv(&cli.out.join("pushes.csv"), &results).map_err(|e| e.to_string())?;
    let one = std::slice::from_ref(&summary);
    plots::fig13_push_time(&cli.out.join("fig13_push_time.png"), one).map_err(|e| e.to_string())?;
    plots::fig14_experience_regions(&cli.out.join("fig14_experience_regions.png"), one)
        .map_err(|e| e.to_string())?;
    plots::fig15_reward_rate(&cli.out.join("fig15_reward_rate.png"), one)
        .map_err(|e| e.to_string())?;
    Ok(summary)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let out = cli.out.clone();
    match run(cli) {
        Ok(s) => {
            let first = s.push_time_mean_s.first().copied().unwrap_or(f64::NAN);
            let conv = converged_range(s.pushes);
            println!(
                "{}: {} experiments x {} pushes: first push {:.1} s, converged (pushes {}-{}) {:.1} s, \
                 delivered {:.1} %, regions {:.1}, experience {:.0}, sim {:.0} s in {:.1} s wall ({:.0}x)",
                s.condition,
                s.experiments,
                s.pushes,
                first,
                conv.start + 1,
                conv.end,
                s.converged_push_time_s,
                100.0 * s.success_rate,
                s.regions_final_mean,
                s.experience_final_mean,
                s.sim_s,
                s.wall_s,
                s.sim_s / s.wall_s.max(1e-9)
            );
            println!(
                "wrote {}/summary.json, pushes.csv, fig13-15 PNG",
                out.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("eslas_experiment: {e}");
            ExitCode::FAILURE
        }
    }
}
