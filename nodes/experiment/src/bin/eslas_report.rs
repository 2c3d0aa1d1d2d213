//! `eslas_report`: combines the `summary.json` of several runs (one per condition) into
//! docs/RESULTS.md and the combined Fig. 13-15.
//!
//! `eslas_report --command "<what produced the runs>" --markdown docs/RESULTS.md
//!  --figures docs/figures [--longer LONG_RUN_DIR] RUN_DIR...`

use clap::Parser;
use eslas_experiment::plots;
use eslas_experiment::report::results_markdown_with_longer;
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
    let extra = match &cli.append {
        Some(p) => std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?,
        None => String::new(),
    };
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
