//! Node `eslas_strategy` (paper III-B): subscribes `perception`, `motivation`,
//! `skill_status`, `skill_catalog` (latched); publishes `skill_command` and
//! `strategy_state`.
//!
//! Free-running mode: every Perception is processed with the latest Motivation, the
//! latest SkillStatus (each used once) and the latest SkillCatalog. Lockstep mode
//! (`lockstep: true`) is NOT implemented in this node yet: the node refuses to start
//! with an error (the in-process pipeline calls `StrategyCore::process` in lockstep order).
//!
//! Parameters (section `eslas_strategy` of `config/ctf.yaml`): `lockstep`,
//! `state_file` (path; empty = no persistence), `save_period_s` (sim seconds),
//! `seed`, `theta_tv`, `theta_f`, `beta_per_s`, `optimism_visits`, `state_dims`,
//! `state_scales`; every other field of `StrategyConfig` keeps its default.
//! A state file that exists but cannot be loaded stops the node (it is never overwritten).

use eslas_msgs::{Motivation, Perception, SkillCatalog, SkillCommand, SkillStatus, StrategyState};
use eslas_runtime::{ros_error, ros_info, ros_warn, shutdown_signal, Node, Qos, RosArgs};
use eslas_strategy::{load_or_new, save, StrategyConfig, StrategyInput};
use std::path::PathBuf;
use std::process::ExitCode;

const NODE_NAME: &str = "eslas_strategy";

#[tokio::main]
async fn main() -> ExitCode {
    let args = match RosArgs::from_env() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{NODE_NAME}: {e}");
            return ExitCode::from(2);
        }
    };
    let node = match Node::new(NODE_NAME, &args) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("{NODE_NAME}: {e}");
            return ExitCode::FAILURE;
        }
    };
    let code = match run(&node).await {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            ros_error!(node, "{e}");
            ExitCode::FAILURE
        }
    };
    node.shutdown().await;
    code
}

fn config(node: &Node) -> Result<StrategyConfig, String> {
    let p = node.params();
    let d = StrategyConfig::default();
    let e = |x: eslas_runtime::ParamError| x.to_string();
    let dims: Vec<&str> = d.state_dims.iter().map(String::as_str).collect();
    Ok(StrategyConfig {
        state_dims: p.get_string_list("state_dims", &dims).map_err(e)?,
        state_scales: p.get_f64_list("state_scales", &d.state_scales).map_err(e)?,
        beta_per_s: p.get_f64("beta_per_s", d.beta_per_s).map_err(e)?,
        theta_tv: p.get_f64("theta_tv", d.theta_tv).map_err(e)?,
        theta_f: p.get_f64("theta_f", d.theta_f).map_err(e)?,
        optimism_visits: u32::try_from(
            p.get_u64("optimism_visits", u64::from(d.optimism_visits))
                .map_err(e)?,
        )
        .map_err(|x| x.to_string())?,
        seed: p.get_u64("seed", d.seed).map_err(e)?,
        ..d
    })
}

async fn run(node: &Node) -> Result<(), String> {
    let params = node.params();
    let lockstep = params
        .get_bool("lockstep", false)
        .map_err(|e| e.to_string())?;
    if lockstep {
        return Err("lockstep mode is not implemented in the eslas_strategy node yet; use the in-process pipeline".into());
    }
    let state_file = params
        .get_string("state_file", "")
        .map_err(|e| e.to_string())?;
    let save_period_s = params
        .get_f64("save_period_s", 60.0)
        .map_err(|e| e.to_string())?;
    let cfg = config(node)?;
    node.warn_unused_params();
    let path = (!state_file.is_empty()).then(|| PathBuf::from(&state_file));
    let mut core = match &path {
        Some(p) => {
            let (c, existed) = load_or_new(cfg, p).map_err(|e| e.to_string())?;
            if existed {
                ros_info!(node, "restored {}", p.display());
            }
            c
        }
        None => eslas_strategy::StrategyCore::new(cfg).map_err(|e| e.to_string())?,
    };
    let perc = node
        .subscription::<Perception>("perception", Qos::Default)
        .map_err(|e| e.to_string())?;
    let moti = node
        .subscription::<Motivation>("motivation", Qos::Default)
        .map_err(|e| e.to_string())?;
    let stat = node
        .subscription::<SkillStatus>("skill_status", Qos::Default)
        .map_err(|e| e.to_string())?;
    let cata = node
        .subscription::<SkillCatalog>("skill_catalog", Qos::Latched)
        .map_err(|e| e.to_string())?;
    let pub_cmd = node
        .publisher::<SkillCommand>("skill_command", Qos::Lockstep)
        .map_err(|e| e.to_string())?;
    let pub_state = node
        .publisher::<StrategyState>("strategy_state", Qos::Lockstep)
        .map_err(|e| e.to_string())?;
    ros_info!(node, "free-running; state file {:?}", path);
    let mut motivation: Option<Motivation> = None;
    let mut status: Option<SkillStatus> = None;
    let mut catalog: Option<SkillCatalog> = None;
    let mut last_save_s: Option<f64> = None;
    let mut stop = std::pin::pin!(shutdown_signal());
    loop {
        tokio::select! {
            sig = &mut stop => {
                ros_info!(node, "{sig}: shutting down");
                if let Some(p) = &path {
                    core.reset_open();
                    save(&core, p).map_err(|e| e.to_string())?;
                    ros_info!(node, "saved {}", p.display());
                }
                return Ok(());
            }
            m = moti.recv() => motivation = Some(m),
            s = stat.recv() => status = Some(s),
            c = cata.recv() => catalog = Some(c),
            p = perc.recv() => {
                let Some(m) = motivation.clone() else { continue };
                let t = p.stamp.as_secs_f64();
                let inp = StrategyInput { perception: p, motivation: m, status: status.take(), catalog: catalog.clone() };
                let out = core.process(&inp);
                for w in &out.warnings {
                    ros_warn!(node, "{w}");
                }
                for (d, a) in &out.adaptations {
                    ros_info!(node, "drive {d}: {:?} region {} / {}", a.kind, a.region, a.other);
                }
                if let Some(c) = out.command {
                    if let Err(e) = pub_cmd.publish_async(c).await {
                        ros_error!(node, "skill_command: {e}");
                    }
                }
                if let Err(e) = pub_state.publish_async(out.state).await {
                    ros_error!(node, "strategy_state: {e}");
                }
                if let Some(pth) = &path {
                    if last_save_s.is_none_or(|l| t - l >= save_period_s || t < l) {
                        last_save_s = Some(t);
                        if let Err(e) = save(&core, pth) {
                            ros_error!(node, "{e}");
                        }
                    }
                }
            }
        }
    }
}
