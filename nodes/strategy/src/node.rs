//! The strategy layer as a ROS 2 node (feature `node`): [`StrategyNode`], driven by
//! [`eslas_runtime::layer_node`]. The binary `eslas_strategy` runs it.

use std::path::{Path, PathBuf};

use eslas_msgs::{Motivation, Perception, SkillCatalog, SkillCommand, SkillStatus, StrategyState};
use eslas_runtime::checkpoint::CheckpointId;
use eslas_runtime::layer_node::{publish_or_log, Inputs, LayerNode, Pacing, Route, Save, Warnings};
use eslas_runtime::DropReason;
use eslas_runtime::{ros_debug, ros_info, Node, NodeError, Publisher, Qos, TickSet};

use crate::config::StrategyConfig;
use crate::core::{StrategyCore, StrategyInput, StrategyWarning};
use crate::persist::{load, save_checkpoint};

/// What the strategy node reads from its parameters.
#[derive(Debug, Clone)]
pub struct StrategyNodeConfig {
    /// The core's configuration ([`crate::params::config_from_parameters`]).
    pub core: StrategyConfig,
    /// `state_file`: where the learnt state is restored from and saved to (empty: no
    /// persistence).
    pub state_file: Option<PathBuf>,
    /// `save_period_s`: sim seconds (perception stamps) between periodic saves.
    pub save_period_s: f64,
}

/// One message of the strategy node's topics.
#[derive(Debug, Clone, PartialEq)]
pub enum StrategyIn {
    /// `perception`, tick k.
    Perception(Perception),
    /// `motivation`, tick k.
    Motivation(Motivation),
    /// `skill_status` of tick k-1, an input of tick k.
    Status(SkillStatus),
    /// `skill_catalog` (latched), kept aside: the latest is used when new.
    Catalog(SkillCatalog),
}

/// The slots of the lockstep join ([`LayerNode::JOIN_KINDS`]).
const PERCEPTION: usize = 0;
const MOTIVATION: usize = 1;
const STATUS: usize = 2;

/// The strategy node: a [`StrategyCore`] answering tick k with Perception k, Motivation k
/// and (k > 0) SkillStatus k-1, once the SkillCatalog that status names is in.
#[derive(Debug)]
pub struct StrategyNode {
    core: StrategyCore,
    config: StrategyConfig,
    state_file: Option<PathBuf>,
    save_period_s: f64,
    /// Stamp of the last step's perception, seconds.
    stamp_s: Option<f64>,
    /// Stamp of the last save, seconds.
    saved_s: Option<f64>,
    motivation: Option<Motivation>,
    status: Option<SkillStatus>,
    catalog: Option<SkillCatalog>,
    catalog_fresh: bool,
}

/// The strategy node's publishers.
pub struct StrategyPublishers {
    command: Publisher<SkillCommand>,
    state: Publisher<StrategyState>,
}

impl StrategyNode {
    /// The node on `config`, before any input (an invalid core configuration is an error).
    fn from_config(config: StrategyNodeConfig) -> Result<Self, String> {
        Ok(Self {
            core: StrategyCore::new(config.core.clone()).map_err(|e| e.to_string())?,
            config: config.core,
            state_file: config.state_file,
            save_period_s: config.save_period_s,
            stamp_s: None,
            saved_s: None,
            motivation: None,
            status: None,
            catalog: None,
            catalog_fresh: false,
        })
    }

    /// The latest catalog if it was not handed to the core yet.
    fn fresh_catalog(&mut self) -> Option<SkillCatalog> {
        if self.catalog_fresh {
            self.catalog_fresh = false;
            self.catalog.clone()
        } else {
            None
        }
    }
}

impl LayerNode for StrategyNode {
    const NAME: &'static str = "eslas_strategy";
    const JOIN_KINDS: &'static [&'static str] = &["perception", "motivation", "skill_status"];
    fn config_sources() -> Vec<&'static str> {
        vec![include_str!("config.rs"), include_str!("node.rs")]
    }
    type Config = StrategyNodeConfig;
    type Input = StrategyIn;
    type Step = StrategyInput;
    type Output = (Option<SkillCommand>, StrategyState);
    type Publishers = StrategyPublishers;

    /// `state_file`, `save_period_s` and every field of [`StrategyConfig`] by its name;
    /// then the check across layers ([`crate::params::check_training_commitment`]) when
    /// the node's parameter files also hold `eslas_amaf`'s `trials.max_ticks` and
    /// `eslas_sim`'s `dt_s`.
    fn load_config(node: &Node) -> Result<StrategyNodeConfig, String> {
        let params = node.params();
        let state_file = params
            .get_string("state_file", "")
            .map_err(|e| e.to_string())?;
        let save_period_s = params
            .get_f64("save_period_s", 60.0)
            .map_err(|e| e.to_string())?;
        let core = crate::params::config_from_parameters(params).map_err(|e| e.to_string())?;
        let checked = crate::params::check_training_commitment_of(
            &core,
            params,
            &node.file_params_of("eslas_amaf"),
            &node.file_params_of("eslas_sim"),
        )
        .map_err(|e| e.to_string())?;
        if !checked {
            ros_debug!(
                node,
                "training commitment not checked: the parameter files hold no eslas_amaf \
                 trials.max_ticks or no eslas_sim dt_s"
            );
        }
        Ok(StrategyNodeConfig {
            core,
            state_file: (!state_file.is_empty()).then(|| PathBuf::from(&state_file)),
            save_period_s,
        })
    }

    fn new(config: StrategyNodeConfig, _pacing: Pacing, _node: &Node) -> Result<Self, String> {
        Self::from_config(config)
    }

    fn knowledge_file(&self) -> Option<PathBuf> {
        self.state_file.clone()
    }

    /// The state saved at `from` (the state file or its `.prev`, as the driver chose);
    /// an error sets the file aside ([`eslas_runtime::layer_node::unusable_knowledge`]).
    fn restore(&mut self, _node: &Node, from: &Path) -> Result<(), String> {
        self.core = load(self.config.clone(), from).map_err(|e| e.to_string())?;
        Ok(())
    }

    fn perception(step: &StrategyInput) -> Option<&Perception> {
        Some(&step.perception)
    }

    fn connect(
        &self,
        node: &Node,
        inputs: &mut Inputs<StrategyIn>,
    ) -> Result<StrategyPublishers, NodeError> {
        inputs.tick_topic(node, "perception", StrategyIn::Perception)?;
        inputs.tick_topic(node, "motivation", StrategyIn::Motivation)?;
        inputs.tick_topic(node, "skill_status", StrategyIn::Status)?;
        inputs.subscribe(node, "skill_catalog", Qos::Latched, StrategyIn::Catalog)?;
        let command = node.publisher::<SkillCommand>("skill_command", Qos::Lockstep)?;
        let state = node.publisher::<StrategyState>("strategy_state", Qos::Lockstep)?;
        ros_info!(
            node,
            "{} mode; state file {:?}",
            inputs.pacing().name(),
            self.state_file
        );
        Ok(StrategyPublishers { command, state })
    }

    /// Lockstep: the tick topics join, SkillStatus k-1 as an input of tick k.
    /// Free-running: a perception is a step with the latest motivation (none yet: no step),
    /// the latest status (used once) and the catalog if new.
    fn route(&mut self, msg: StrategyIn, pacing: Pacing) -> Route<StrategyIn, StrategyInput> {
        let join = |kind, tick, msg| Route::Join { kind, tick, msg };
        match (msg, pacing) {
            (StrategyIn::Catalog(c), _) => {
                self.catalog = Some(c);
                self.catalog_fresh = true;
                Route::Kept
            }
            (StrategyIn::Perception(p), Pacing::Lockstep) => {
                join(PERCEPTION, p.tick, StrategyIn::Perception(p))
            }
            (StrategyIn::Motivation(m), Pacing::Lockstep) => {
                join(MOTIVATION, m.tick, StrategyIn::Motivation(m))
            }
            (StrategyIn::Status(s), Pacing::Lockstep) => {
                join(STATUS, s.tick.saturating_add(1), StrategyIn::Status(s))
            }
            (StrategyIn::Motivation(m), Pacing::FreeRunning) => {
                self.motivation = Some(m);
                Route::Kept
            }
            (StrategyIn::Status(s), Pacing::FreeRunning) => {
                self.status = Some(s);
                Route::Kept
            }
            (StrategyIn::Perception(p), Pacing::FreeRunning) => match self.motivation.clone() {
                Some(motivation) => Route::Step(StrategyInput {
                    perception: p,
                    motivation,
                    status: self.status.take(),
                    catalog: self.fresh_catalog(),
                }),
                None => Route::Kept,
            },
        }
    }

    /// The catalog comes from AMAF, the participant of the `skill_status` writer.
    fn same_participant_as(msg: &StrategyIn) -> Option<(&'static str, usize)> {
        matches!(msg, StrategyIn::Catalog(_)).then_some(("skill_catalog", STATUS))
    }

    fn join_rule(tick: u64, slots: &[Option<StrategyIn>]) -> bool {
        slots[PERCEPTION].is_some()
            && slots[MOTIVATION].is_some()
            && (tick == 0 || slots[STATUS].is_some())
    }

    /// Waits for the catalog the status names.
    fn gate(&self, _tick: u64, slots: &[Option<StrategyIn>]) -> bool {
        let need = match &slots[STATUS] {
            Some(StrategyIn::Status(s)) => s.catalog_version,
            _ => 0,
        };
        need == 0 || self.catalog.as_ref().is_some_and(|c| c.version >= need)
    }

    fn assemble(&mut self, mut set: TickSet<StrategyIn>) -> Option<StrategyInput> {
        let (Some(StrategyIn::Perception(perception)), Some(StrategyIn::Motivation(motivation))) =
            (set.take(PERCEPTION), set.take(MOTIVATION))
        else {
            return None;
        };
        let status = match set.take(STATUS) {
            Some(StrategyIn::Status(s)) => Some(s),
            _ => None,
        };
        Some(StrategyInput {
            perception,
            motivation,
            status,
            catalog: self.fresh_catalog(),
        })
    }

    /// [`StrategyCore::process`]; its warnings, and its region splits and merges at info
    /// level.
    fn step(
        &mut self,
        inp: StrategyInput,
        node: &Node,
        warnings: &mut Warnings,
    ) -> (Option<SkillCommand>, StrategyState) {
        self.stamp_s = Some(inp.perception.stamp.as_secs_f64());
        let out = self.core.process(&inp);
        report(&out.warnings, warnings);
        for (d, a) in &out.adaptations {
            ros_info!(
                node,
                "drive {d}: {:?} region {} / {}",
                a.kind,
                a.region,
                a.other
            );
        }
        (out.command, out.state)
    }

    /// SkillCommand k (if any) before StrategyState k.
    async fn publish(
        &self,
        (command, state): (Option<SkillCommand>, StrategyState),
        publishers: &StrategyPublishers,
        node: &Node,
    ) {
        let tick = state.tick;
        if let Some(c) = command {
            publish_or_log(node, &publishers.command, c, tick).await;
        }
        publish_or_log(node, &publishers.state, state, tick).await;
    }

    /// Every `save_period_s` of perception time (and when time went back), from the first
    /// step on.
    fn save_due(&mut self) -> bool {
        let (Some(_), Some(t)) = (&self.state_file, self.stamp_s) else {
            return false;
        };
        if self
            .saved_s
            .is_none_or(|l| t - l >= self.save_period_s || t < l)
        {
            self.saved_s = Some(t);
            true
        } else {
            false
        }
    }

    /// At shutdown the open decisions are dropped first ([`StrategyCore::reset_open`]).
    fn save(&mut self, node: &Node, why: Save, id: &CheckpointId) -> Result<(), String> {
        let Some(p) = &self.state_file else {
            return Ok(());
        };
        if why == Save::Shutdown {
            self.core.reset_open();
        }
        save_checkpoint(&self.core, p, Some(id)).map_err(|e| e.to_string())?;
        if why == Save::Shutdown {
            ros_info!(node, "saved {}", p.display());
        }
        Ok(())
    }
}

/// The core's warnings: a status naming a skill the strategy is not running, and a drive
/// beyond `max_drives`, name ids this layer does not know: drops of their topic
/// (reason `unknown_id`, counted and logged at every power of two); the others are logged
/// as warnings.
fn report(core_warnings: &[StrategyWarning], warnings: &mut Warnings) {
    for w in core_warnings {
        let topic = match w {
            StrategyWarning::StatusWrongSkill { .. } => Some("skill_status"),
            StrategyWarning::TooManyDrives(_) => Some("motivation"),
            _ => None,
        };
        match topic {
            Some(t) => warnings.drop_message(t, DropReason::UnknownId, &w.to_string()),
            None => warnings.warn(w),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::builtin_interfaces::Time;
    use eslas_runtime::layer_node::Dispatch;
    use eslas_runtime::{LogLevel, Logger};

    fn node() -> StrategyNode {
        let config = StrategyNodeConfig {
            core: crate::config::tests::test_config(),
            state_file: None,
            save_period_s: 60.0,
        };
        StrategyNode::from_config(config).unwrap()
    }

    fn p(tick: u64) -> StrategyIn {
        StrategyIn::Perception(Perception {
            stamp: Time::from_secs_f64(tick as f64),
            tick,
            tuples: vec![],
        })
    }
    fn m(tick: u64) -> StrategyIn {
        StrategyIn::Motivation(Motivation {
            tick,
            ..Default::default()
        })
    }
    fn s(tick: u64, catalog_version: u32) -> StrategyIn {
        StrategyIn::Status(SkillStatus {
            tick,
            catalog_version,
            ..Default::default()
        })
    }
    fn c(version: u32) -> StrategyIn {
        StrategyIn::Catalog(SkillCatalog {
            version,
            ..Default::default()
        })
    }

    /// (tick, status tick, catalog version) of every step, one message at a time.
    fn steps(pacing: Pacing, msgs: Vec<StrategyIn>) -> Vec<(u64, Option<u64>, Option<u32>)> {
        let mut w = Warnings::new(Logger::stderr("test", LogLevel::Error));
        Dispatch::<StrategyNode>::new(pacing)
            .feed(&mut node(), msgs, &mut w)
            .into_iter()
            .map(|i| {
                (
                    i.perception.tick,
                    i.status.map(|s| s.tick),
                    i.catalog.map(|c| c.version),
                )
            })
            .collect()
    }

    #[test]
    fn lockstep_joins_status_k_minus_1_and_waits_for_the_catalog_it_names() {
        let got = steps(
            Pacing::Lockstep,
            vec![
                m(0),
                p(0), // tick 0 needs no status
                p(1),
                s(0, 1),
                m(1), // complete, but catalog v1 is not in yet
                c(1),
                p(2),
                m(2),
                s(1, 1),
            ],
        );
        assert_eq!(
            got,
            [(0, None, None), (1, Some(0), Some(1)), (2, Some(1), None)]
        );
    }

    #[test]
    fn unknown_ids_are_counted_as_drops_of_their_topic() {
        let mut w = Warnings::new(Logger::stderr("test", LogLevel::Error));
        report(
            &[
                StrategyWarning::StatusNotRunning { got: 9, running: 1 },
                StrategyWarning::StatusWrongSkill {
                    got: "x".into(),
                    running: "y".into(),
                },
                StrategyWarning::TooManyDrives("z".into()),
                StrategyWarning::StatusCode(9),
            ],
            &mut w,
        );
        let d = w.drops();
        assert_eq!(d.count("skill_status", DropReason::UnknownId), 1);
        assert_eq!(d.count("motivation", DropReason::UnknownId), 1);
        assert_eq!(d.total(), 2);
        assert_eq!(w.count("status code 9 unknown"), 1);
        assert_eq!(
            w.count("status for command 9 ignored: command 1 is running"),
            1
        );
    }

    #[test]
    fn free_running_steps_each_perception_with_the_latest_inputs() {
        let got = steps(
            Pacing::FreeRunning,
            vec![p(0), m(0), c(1), p(1), s(1, 1), p(2), p(3)],
        );
        // no motivation yet: no step; the status and the catalog are used once
        assert_eq!(
            got,
            [(1, None, Some(1)), (2, Some(1), None), (3, None, None)]
        );
    }
}
