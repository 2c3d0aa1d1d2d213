//! Node `eslas_amaf` (paper III-C, IV): the AMAF skill layer on DDS.
//!
//! Subscribes `perception` (Perception), `strategy_state` (StrategyState), `skill_command`
//! (SkillCommand); publishes `motor_effort` (MotorEffort), `skill_status` (SkillStatus),
//! `skill_catalog` (SkillCatalog, latched).
//!
//! Lockstep mode (`lockstep: true`): tick k is answered once Perception k and
//! StrategyState k are there, plus SkillCommand k when `StrategyState.command_tick == k`
//! (docs/interfaces.md); the ERROR MINIMIZER budget is counted in model evaluations, so a
//! seed reproduces the in-process run. Free-running: every perception is answered with
//! the latest command; the budget is wall time from the perception's arrival, and the
//! learning pass (model fitting) runs on a worker thread, so ticks go on being answered
//! while it runs.
//!
//! Parameters: section `eslas_amaf` of `config/ctf.yaml` ([`eslas_amaf::AmafConfig`]).
//! A bad parameter is logged and its default kept. Knowledge is restored from
//! `persist_path` at start (a corrupt file is reported and left untouched, and persistence
//! is then disabled), saved every `persist_interval_ticks` and on shutdown.

#![warn(missing_docs)]

use std::path::PathBuf;
use std::process::ExitCode;

use eslas_amaf::{AmafConfig, AmafCore, ParamValue};
use eslas_msgs::{MotorEffort, Perception, SkillCatalog, SkillCommand, SkillStatus, StrategyState};
use eslas_runtime::{ros_error, ros_info, ros_warn, shutdown_signal, Node, Qos, TickJoin};

const NODE_NAME: &str = "eslas_amaf";

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    eslas_runtime::run_node(NODE_NAME, run).await
}

fn convert(v: &eslas_runtime::ParamValue) -> Option<ParamValue> {
    use eslas_runtime::ParamValue as R;
    Some(match v {
        R::Bool(b) => ParamValue::Bool(*b),
        R::Integer(i) => ParamValue::Int(*i),
        R::Double(x) => ParamValue::Float(*x),
        R::String(s) => ParamValue::Str(s.clone()),
        R::DoubleArray(a) => ParamValue::FloatList(a.clone()),
        R::IntegerArray(a) => ParamValue::FloatList(a.iter().map(|i| *i as f64).collect()),
        R::StringArray(a) => ParamValue::StrList(a.clone()),
        R::BoolArray(_) | R::Other(_) => return None,
    })
}

/// The configuration from the node's parameters; bad ones are logged and skipped.
fn config(node: &Node) -> AmafConfig {
    let mut cfg = AmafConfig::default();
    let params = node.params();
    for name in params.names() {
        let Some(p) = params.get(&name) else { continue };
        let Some(v) = convert(&p.value) else {
            ros_warn!(
                node,
                "parameter `{name}` ({}): unsupported type, ignored",
                p.source
            );
            continue;
        };
        match cfg.set(&name, &v) {
            Ok(true) => {}
            // the words of Node::warn_unused_params, which the other nodes call
            Ok(false) if name != "use_sim_time" => ros_warn!(
                node,
                "parameter '{name}' ({}) is not used by this node",
                p.source
            ),
            Ok(false) => {}
            Err(e) => ros_error!(node, "{e} ({}); default kept", p.source),
        }
    }
    if let Err(e) = cfg.validate() {
        let d = AmafConfig::default();
        ros_error!(node, "{e}; success thresholds reset to their defaults");
        cfg.success_threshold_properties = d.success_threshold_properties;
        cfg.success_threshold_values = d.success_threshold_values;
        if cfg.controls.is_empty() {
            cfg.controls = d.controls;
        }
    }
    cfg
}

enum In {
    P(Perception),
    S(StrategyState),
    C(SkillCommand),
}

async fn run(node: &Node) -> Result<(), String> {
    let cfg = config(node);
    let lockstep = cfg.lockstep;
    let mut persist: Option<PathBuf> =
        (!cfg.persist_path.is_empty()).then(|| PathBuf::from(&cfg.persist_path));
    let mut core = AmafCore::new(cfg.clone()).map_err(|e| format!("configuration: {e}"))?;
    if let Some(path) = persist.clone() {
        match core.restore(&path) {
            Ok(true) => ros_info!(node, "knowledge restored from {}", path.display()),
            Ok(false) => ros_info!(
                node,
                "no knowledge file at {}: starting from scratch",
                path.display()
            ),
            Err(e) => {
                ros_error!(
                    node,
                    "{e}; starting from scratch, persistence disabled (file left untouched)"
                );
                persist = None;
            }
        }
    }
    let sub_qos = if lockstep {
        Qos::Lockstep
    } else {
        Qos::Default
    };
    let perception = node
        .subscription::<Perception>("perception", sub_qos.clone())
        .map_err(|e| e.to_string())?;
    let strategy = node
        .subscription::<StrategyState>("strategy_state", sub_qos.clone())
        .map_err(|e| e.to_string())?;
    let command = node
        .subscription::<SkillCommand>("skill_command", sub_qos.clone())
        .map_err(|e| e.to_string())?;
    let effort_pub = node
        .publisher::<MotorEffort>("motor_effort", Qos::Lockstep)
        .map_err(|e| e.to_string())?;
    let status_pub = node
        .publisher::<SkillStatus>("skill_status", Qos::Lockstep)
        .map_err(|e| e.to_string())?;
    let catalog_pub = node
        .publisher::<SkillCatalog>("skill_catalog", Qos::Latched)
        .map_err(|e| e.to_string())?;
    ros_info!(
        node,
        "{} mode, dof {}, skills {:?}: {} + {} + {} -> {} + {} + {}",
        if lockstep { "lockstep" } else { "free-running" },
        cfg.dof,
        cfg.skills,
        perception.topic(),
        strategy.topic(),
        command.topic(),
        effort_pub.topic(),
        status_pub.topic(),
        catalog_pub.topic()
    );
    let mut join: TickJoin<In> = TickJoin::with_rule(3, |tick, slots: &[Option<In>]| {
        let s = match &slots[1] {
            Some(In::S(s)) => s,
            _ => return false,
        };
        slots[0].is_some() && (s.command_tick != tick || s.command_id == 0 || slots[2].is_some())
    });
    let mut latest_command: Option<SkillCommand> = None;
    let mut stop = std::pin::pin!(shutdown_signal());
    loop {
        let mut ready: Vec<(Perception, Option<SkillCommand>)> = Vec::new();
        tokio::select! {
            sig = &mut stop => {
                ros_info!(node, "{sig}: shutting down");
                break;
            }
            p = perception.recv() => {
                if lockstep {
                    let t = p.tick;
                    if let Err(e) = join.insert(0, t, In::P(p)) { ros_warn!(node, "{e}"); }
                } else {
                    ready.push((p, latest_command.take()));
                }
            }
            s = strategy.recv() => {
                if lockstep {
                    let t = s.tick;
                    if let Err(e) = join.insert(1, t, In::S(s)) { ros_warn!(node, "{e}"); }
                }
            }
            c = command.recv() => {
                if lockstep {
                    let t = c.tick;
                    if let Err(e) = join.insert(2, t, In::C(c)) { ros_warn!(node, "{e}"); }
                } else {
                    latest_command = Some(c);
                }
            }
        }
        while let Some(mut set) = join.pop_ready() {
            let p = match set.take(0) {
                Some(In::P(p)) => p,
                _ => continue,
            };
            let c = match set.take(2) {
                Some(In::C(c)) => Some(c),
                _ => None,
            };
            ready.push((p, c));
        }
        for (p, c) in ready {
            let out = core.process(&p, c.as_ref());
            for w in core.take_warnings() {
                ros_warn!(node, "{w}");
            }
            let tick = out.status.tick;
            if let Some(cat) = out.catalog {
                ros_info!(
                    node,
                    "skill catalog v{}: {} skill(s)",
                    cat.version,
                    cat.skills.len()
                );
                if let Err(e) = catalog_pub.publish_async(cat).await {
                    ros_error!(node, "tick {tick}: catalog: {e}");
                }
            }
            if let Err(e) = status_pub.publish_async(out.status).await {
                ros_error!(node, "tick {tick}: status: {e}");
            }
            if let Err(e) = effort_pub.publish_async(out.effort).await {
                ros_error!(node, "tick {tick}: effort: {e}");
            }
            if core.persist_due() {
                if let Some(path) = &persist {
                    core.wait_learning();
                    if let Err(e) = core.save(path) {
                        ros_error!(node, "{e}");
                    }
                }
            }
        }
    }
    // a learning pass still running on its worker (free-running mode) is finished first
    core.wait_learning();
    if let Some(path) = &persist {
        match core.save(path) {
            Ok(()) => ros_info!(node, "knowledge saved to {}", path.display()),
            Err(e) => ros_error!(node, "{e}"),
        }
    }
    Ok(())
}
