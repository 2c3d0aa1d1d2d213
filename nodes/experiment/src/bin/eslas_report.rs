//! `eslas_report`: combines the `summary.json` of several runs (one per condition) into
//! docs/RESULTS.md and the combined Fig. 13-15.
//!
//! `eslas_report --command "<what produced the runs>" --markdown docs/RESULTS.md
//!  --figures docs/figures [--longer LONG_RUN_DIR] RUN_DIR...`

use clap::Parser;
use eslas_experiment::plots;
use eslas_experiment::report::{results_markdown_with_longer, variants_markdown, VariantRuns};
use eslas_experiment::summary::read_summary;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    version,
    about = "Combine experiment runs into docs/RESULTS.md and figures"
)]
struct Cli {
    /// Run folders holding summary.json.
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Markdown output.
    #[arg(long, default_value = "docs/RESULTS.md")]
    markdown: PathBuf,
    /// Folder of the combined figures.
    #[arg(long, default_value = "docs/figures")]
    figures: PathBuf,
    /// The command that produced the runs (written into the page).
    #[arg(long, default_value = "launch_scripts/results.sh")]
    command: String,
    /// Markdown file whose text is appended (e.g. benchmark figures).
    #[arg(long)]
    append: Option<PathBuf>,
    /// Run folder (summary.json) of a longer run of one condition, reported per block of
    /// 10 pushes in a section of its own (not in the figures or the targets).
    #[arg(long)]
    longer: Option<PathBuf>,
    /// Folder of the world-variant runs: one subfolder per world (`base`, then the stems
    /// of config/variants/*.yaml), each with one run folder per condition; reported in a
    /// table of its own.
    #[arg(long)]
    variants: Option<PathBuf>,
}

/// The runs under `dir`/<world>/<condition>/summary.json, worlds and conditions in name
/// order (`base` first).
fn read_variants(dir: &Path) -> Result<Vec<VariantRuns>, String> {
    let sorted = |d: &Path| -> Result<Vec<PathBuf>, String> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d)
            .map_err(|e| format!("{}: {e}", d.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_dir())
            .collect();
        v.sort();
        Ok(v)
    };
    let mut out = Vec::new();
    for world in sorted(dir)? {
        let mut runs = Vec::new();
        for run in sorted(&world)? {
            let f = run.join("summary.json");
            if f.exists() {
                runs.push(read_summary(&f).map_err(|e| e.to_string())?);
            }
        }
        let name = world
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        out.push(VariantRuns { name, runs });
    }
    out.sort_by_key(|v| (v.name != "base", v.name.clone()));
    Ok(out)
}

fn run(cli: &Cli) -> Result<(), String> {
    let mut runs = Vec::new();
    for r in &cli.runs {
        runs.push(read_summary(&r.join("summary.json")).map_err(|e| e.to_string())?);
    }
    std::fs::create_dir_all(&cli.figures).map_err(|e| format!("{}: {e}", cli.figures.display()))?;
    plots::fig13_push_time(&cli.figures.join("fig13_push_time.png"), &runs)
        .map_err(|e| e.to_string())?;
    plots::fig14_experience_regions(&cli.figures.join("fig14_experience_regions.png"), &runs)
        .map_err(|e| e.to_string())?;
    plots::fig15_reward_rate(&cli.figures.join("fig15_reward_rate.png"), &runs)
        .map_err(|e| e.to_string())?;
    let mut extra = String::new();
    if let Some(dir) = &cli.variants {
        extra.push_str(&variants_markdown(&read_variants(dir)?));
        extra.push('\n');
    }
    if let Some(p) = &cli.append {
        extra.push_str(&std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?);
    }
    let rel = relative(
        &cli.figures,
        cli.markdown.parent().unwrap_or(Path::new(".")),
    );
    let longer = match &cli.longer {
        Some(r) => Some(read_summary(&r.join("summary.json")).map_err(|e| e.to_string())?),
        None => None,
    };
    let md = results_markdown_with_longer(&runs, longer.as_ref(), &cli.command, &rel, &extra);
    std::fs::write(&cli.markdown, md).map_err(|e| format!("{}: {e}", cli.markdown.display()))?;
    Ok(())
}

/// `target` relative to `base` when it lies below it, else as given.
fn relative(target: &Path, base: &Path) -> String {
    target
        .strip_prefix(base)
        .unwrap_or(target)
        .display()
        .to_string()
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => {
            println!(
                "wrote {} and {}/fig13-15",
                cli.markdown.display(),
                cli.figures.display()
            );
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("eslas_report: {e}");
            ExitCode::FAILURE
        }
    }
}
