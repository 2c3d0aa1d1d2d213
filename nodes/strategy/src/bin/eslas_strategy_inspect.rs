//! `eslas_strategy_inspect STATE_FILE [--config params.json] [--png out.png --drive NAME --dims X,Y]`:
//! prints the regions and the policy (which skill where) of a saved strategy state.

use clap::Parser;
use eslas_strategy::{inspect, load, StrategyConfig};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(about = "Print the regions and the policy of a saved eslas_strategy state")]
struct Args {
    /// The saved state file.
    state: PathBuf,
    /// StrategyConfig as JSON (state dimensions and scales must match the file); default: the
    /// built-in defaults with the state space saved in the file.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Also write a PNG scatter of the stored states coloured by greedy action.
    #[arg(long)]
    png: Option<String>,
    /// Drive to plot (default: the first).
    #[arg(long)]
    drive: Option<String>,
    /// Dimensions to plot, `X,Y` (indices).
    #[arg(long, default_value = "0,1")]
    dims: String,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let cfg = match &args.config {
        None => match state_space(&args.state) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("state `{}`: {e}", args.state.display());
                return ExitCode::FAILURE;
            }
        },
        Some(p) => match std::fs::read_to_string(p)
            .map_err(|e| e.to_string())
            .and_then(|t| serde_json::from_str(&t).map_err(|e| e.to_string()))
        {
            Ok(c) => c,
            Err(e) => {
                eprintln!("config `{}`: {e}", p.display());
                return ExitCode::FAILURE;
            }
        },
    };
    let core = match load(cfg, &args.state) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    print!("{}", inspect::table(&core));
    if let Some(png) = &args.png {
        let dims: Vec<usize> = args
            .dims
            .split(',')
            .filter_map(|x| x.trim().parse().ok())
            .collect();
        let (dx, dy) = match dims.as_slice() {
            [x, y] => (*x, *y),
            _ => {
                eprintln!("--dims needs `X,Y`");
                return ExitCode::FAILURE;
            }
        };
        let drive = args
            .drive
            .clone()
            .or_else(|| core.strategies().keys().next().cloned())
            .unwrap_or_default();
        if let Err(e) = inspect::plot(&core, &drive, dx, dy, png) {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
        println!("wrote {png}");
    }
    ExitCode::SUCCESS
}

/// The default configuration with the state space (dimensions, scales, beta) of a saved
/// state file.
fn state_space(path: &std::path::Path) -> Result<StrategyConfig, String> {
    let text = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    let field = |name: &str| v.get(name).cloned().ok_or(format!("no `{name}`"));
    Ok(StrategyConfig {
        state_dims: serde_json::from_value(field("state_dims")?).map_err(|e| e.to_string())?,
        state_scales: serde_json::from_value(field("state_scales")?).map_err(|e| e.to_string())?,
        beta_per_s: serde_json::from_value(field("beta_per_s")?).map_err(|e| e.to_string())?,
        ..StrategyConfig::default()
    })
}
