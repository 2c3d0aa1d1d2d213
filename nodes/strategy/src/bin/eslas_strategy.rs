//! Node `eslas_strategy` (paper III-B): subscribes `perception`, `motivation`,
//! `skill_status`, `skill_catalog` (latched); publishes `skill_command` and
//! `strategy_state`.
//!
//! Lockstep mode (`lockstep: true`, docs/interfaces.md tick protocol): tick k is answered
//! once, in order, when Perception k, Motivation k and (k > 0) SkillStatus k-1 are there,
//! plus a SkillCatalog of at least the version that status names; SkillCommand k (if
//! any) is published before StrategyState k. All tick topics use `Qos::Lockstep`.
//!
//! Free-running mode: every Perception is processed with the latest Motivation, the
//! latest SkillStatus (each used once) and the latest SkillCatalog.
//!
//! Parameters (the node's section of the parameter file): `lockstep`,
//! `state_file` (path; empty = no persistence), `save_period_s` (sim seconds), and
//! every field of `StrategyConfig` by its name (`seed`, `theta_tv`, `state_dims`,
//! `commitment.max_s`, ...; `eslas_strategy::params::config_from_parameters`); a field not
//! set keeps its default. A bad value stops the node at start-up (exit code 1) naming the
//! parameter, its file and line and what is allowed; a parameter that is no field is a
//! warning.
//! A state file that exists but cannot be loaded stops the node (it is never overwritten).

use eslas_msgs::{Motivation, Perception, SkillCatalog, SkillCommand, SkillStatus, StrategyState};
use eslas_runtime::{
    ros_debug, ros_error, ros_info, ros_warn, shutdown_signal, Insert, Node, Qos, TickJoin,
};
use eslas_strategy::{load_or_new, save, StrategyConfig, StrategyCore, StrategyInput};
use std::path::PathBuf;
use std::process::ExitCode;

const NODE_NAME: &str = "eslas_strategy";

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    eslas_runtime::run_node(NODE_NAME, run).await
}

fn config(node: &Node) -> Result<StrategyConfig, String> {
    eslas_strategy::params::config_from_parameters(node.params())
        .map_err(|e| format!("configuration: {e}"))
}

enum Msg {
    P(Perception),
    M(Motivation),
    S(SkillStatus),
}

struct Persist {
    path: Option<PathBuf>,
    period_s: f64,
    last_s: Option<f64>,
}

impl Persist {
    fn tick(&mut self, node: &Node, core: &StrategyCore, t: f64) {
        if let Some(p) = &self.path {
            if self.last_s.is_none_or(|l| t - l >= self.period_s || t < l) {
                self.last_s = Some(t);
                if let Err(e) = save(core, p) {
                    ros_error!(node, "{e}");
                }
            }
        }
    }
}

async fn answer(
    node: &Node,
    core: &mut StrategyCore,
    inp: &StrategyInput,
    pub_cmd: &eslas_runtime::Publisher<SkillCommand>,
    pub_state: &eslas_runtime::Publisher<StrategyState>,
) {
    let out = core.process(inp);
    for w in &out.warnings {
        ros_warn!(node, "{w}");
    }
    for (d, a) in &out.adaptations {
        ros_info!(
            node,
            "drive {d}: {:?} region {} / {}",
            a.kind,
            a.region,
            a.other
        );
    }
    if let Some(c) = out.command {
        if let Err(e) = pub_cmd.publish_async(c).await {
            ros_error!(node, "skill_command: {e}");
        }
    }
    if let Err(e) = pub_state.publish_async(out.state).await {
        ros_error!(node, "strategy_state: {e}");
    }
}

async fn run(node: &Node) -> Result<(), String> {
    let params = node.params();
    let lockstep = params
        .get_bool("lockstep", false)
        .map_err(|e| e.to_string())?;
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
        None => StrategyCore::new(cfg).map_err(|e| e.to_string())?,
    };
    let sub_qos = if lockstep {
        Qos::Lockstep
    } else {
        Qos::Default
    };
    let perc = node
        .subscription::<Perception>("perception", sub_qos.clone())
        .map_err(|e| e.to_string())?;
    let moti = node
        .subscription::<Motivation>("motivation", sub_qos.clone())
        .map_err(|e| e.to_string())?;
    let stat = node
        .subscription::<SkillStatus>("skill_status", sub_qos.clone())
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
    ros_info!(
        node,
        "{} mode; state file {:?}",
        if lockstep { "lockstep" } else { "free-running" },
        path
    );
    let mut persist = Persist {
        path: path.clone(),
        period_s: save_period_s,
        last_s: None,
    };
    let mut motivation: Option<Motivation> = None;
    let mut status: Option<SkillStatus> = None;
    let mut catalog: Option<SkillCatalog> = None;
    let mut catalog_fresh = false;
    let mut join: TickJoin<Msg> = TickJoin::with_rule(3, |tick, slots: &[Option<Msg>]| {
        slots[0].is_some() && slots[1].is_some() && (tick == 0 || slots[2].is_some())
    });
    let mut stop = std::pin::pin!(shutdown_signal());
    loop {
        let inserted = tokio::select! {
            sig = &mut stop => {
                ros_info!(node, "{sig}: shutting down");
                if let Some(p) = &path {
                    core.reset_open();
                    save(&core, p).map_err(|e| e.to_string())?;
                    ros_info!(node, "saved {}", p.display());
                }
                return Ok(());
            }
            c = cata.recv() => {
                catalog = Some(c);
                catalog_fresh = true;
                None
            }
            m = moti.recv() => {
                if lockstep { Some((1, m.tick, Msg::M(m))) } else { motivation = Some(m); None }
            }
            s = stat.recv() => {
                if lockstep { Some((2, s.tick + 1, Msg::S(s))) } else { status = Some(s); None }
            }
            p = perc.recv() => {
                if lockstep {
                    Some((0, p.tick, Msg::P(p)))
                } else {
                    if let Some(m) = motivation.clone() {
                        let t = p.stamp.as_secs_f64();
                        let cat = if catalog_fresh { catalog_fresh = false; catalog.clone() } else { None };
                        let inp = StrategyInput { perception: p, motivation: m, status: status.take(), catalog: cat };
                        answer(node, &mut core, &inp, &pub_cmd, &pub_state).await;
                        persist.tick(node, &core, t);
                    }
                    None
                }
            }
        };
        if let Some((kind, tick, msg)) = inserted {
            match join.insert(kind, tick, msg) {
                Ok(Insert::Accepted) => {}
                Ok(Insert::Duplicate) => ros_warn!(
                    node,
                    "lockstep: duplicate message (kind {kind}) for tick {tick} ignored"
                ),
                Ok(Insert::Stale) => ros_debug!(
                    node,
                    "lockstep: message for tick {tick} already answered; ignored"
                ),
                Err(e) => ros_error!(node, "lockstep: {e}"),
            }
        }
        // answer every complete tick whose catalog condition holds
        while let Some((_, slots)) = join.peek_ready() {
            let need = match &slots[2] {
                Some(Msg::S(s)) => s.catalog_version,
                _ => 0,
            };
            if need > 0 && catalog.as_ref().is_none_or(|c| c.version < need) {
                break; // wait for the catalog that status names
            }
            let Some(mut set) = join.pop_ready() else {
                break;
            };
            let (Some(Msg::P(p)), Some(Msg::M(m))) = (set.take(0), set.take(1)) else {
                continue;
            };
            let st = match set.take(2) {
                Some(Msg::S(s)) => Some(s),
                _ => None,
            };
            let t = p.stamp.as_secs_f64();
            let cat = if catalog_fresh {
                catalog_fresh = false;
                catalog.clone()
            } else {
                None
            };
            let inp = StrategyInput {
                perception: p,
                motivation: m,
                status: st,
                catalog: cat,
            };
            answer(node, &mut core, &inp, &pub_cmd, &pub_state).await;
            persist.tick(node, &core, t);
        }
    }
}
