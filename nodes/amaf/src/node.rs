//! The AMAF skill layer as a ROS 2 node (feature `node`): [`AmafNode`], driven by
//! [`eslas_runtime::layer_node`]. The binary `eslas_amaf` runs it with the learned skills
//! ([`LearnedOnly`]); a task's binary runs `AmafNode<Task>` with its [`TaskSkills`] (its
//! own skill set, e.g. a handcrafted one for `skills: handcrafted`).

use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use eslas_msgs::{MotorEffort, Perception, SkillCatalog, SkillCommand, SkillStatus, StrategyState};
use eslas_runtime::checkpoint::CheckpointId;
use eslas_runtime::layer_node::{publish_or_log, Inputs, LayerNode, Pacing, Route, Save, Warnings};
use eslas_runtime::DropReason;
use eslas_runtime::{ros_info, Node, NodeError, Parameters, Publisher, Qos, TickSet};

use crate::config::AmafConfig;
use crate::core::{AmafCore, AmafOutput};
use crate::skills::SkillSet;

/// What a task adds to the AMAF node: its own skill set, configured from the node's
/// parameters.
pub trait TaskSkills: Sized + 'static {
    /// Reads the task's settings from the node's parameters (an error refuses to start).
    /// The names it reads are the task's: AMAF's configuration leaves them alone.
    fn load(params: &Parameters) -> Result<Self, String>;

    /// The skill set the core runs for `config` (`None`: AMAF's own, [`AmafCore::new`]).
    fn skill_set(&self, config: &AmafConfig) -> Option<Box<dyn SkillSet>>;

    /// The sources of the task's configuration structs, whose field docs describe its
    /// parameters to `ros2 param describe` (`eslas_runtime::param_server::field_docs`).
    fn config_sources() -> Vec<&'static str> {
        Vec::new()
    }
}

/// No task skill set: AMAF's learned skills (the generic binary `eslas_amaf`).
#[derive(Debug, Clone, Copy, Default)]
pub struct LearnedOnly;

impl TaskSkills for LearnedOnly {
    fn load(_params: &Parameters) -> Result<Self, String> {
        Ok(Self)
    }

    fn skill_set(&self, _config: &AmafConfig) -> Option<Box<dyn SkillSet>> {
        None
    }
}

/// The AMAF node's configuration: AMAF's and the task's.
#[derive(Debug, Clone)]
pub struct AmafNodeConfig<T> {
    /// AMAF's configuration.
    pub amaf: AmafConfig,
    /// The task's settings.
    pub task: T,
}

/// One message of the AMAF node's topics.
#[derive(Debug, Clone, PartialEq)]
pub enum AmafIn {
    /// `perception`, tick k.
    Perception(Perception),
    /// `strategy_state`, tick k (says whether a SkillCommand k comes).
    Strategy(StrategyState),
    /// `skill_command`, tick k.
    Command(SkillCommand),
}

/// The slots of the lockstep join ([`LayerNode::JOIN_KINDS`]).
const PERCEPTION: usize = 0;
const STRATEGY: usize = 1;
const COMMAND: usize = 2;

/// The AMAF node: an [`AmafCore`] (with the skill set of task `T`) answering tick k with
/// Perception k and, when StrategyState k announces one (`command_tick == k`),
/// SkillCommand k.
pub struct AmafNode<T: TaskSkills = LearnedOnly> {
    core: AmafCore,
    config: AmafConfig,
    /// `persistence.path`; `None` also after a knowledge file failed to load.
    persist: Option<PathBuf>,
    /// Free-running: the command not handed to the core yet.
    latest_command: Option<SkillCommand>,
    task: PhantomData<fn() -> T>,
}

/// The AMAF node's publishers.
pub struct AmafPublishers {
    effort: Publisher<MotorEffort>,
    status: Publisher<SkillStatus>,
    catalog: Publisher<SkillCatalog>,
}

impl<T: TaskSkills> LayerNode for AmafNode<T> {
    const NAME: &'static str = "eslas_amaf";
    const JOIN_KINDS: &'static [&'static str] = &["perception", "strategy_state", "skill_command"];
    fn config_sources() -> Vec<&'static str> {
        let mut sources = vec![include_str!("config.rs")];
        sources.extend(T::config_sources());
        sources
    }
    type Config = AmafNodeConfig<T>;
    type Input = AmafIn;
    type Step = (Perception, Option<SkillCommand>);
    type Output = AmafOutput;
    type Publishers = AmafPublishers;

    /// The task's settings (the names it reads are its own), then AMAF's
    /// ([`AmafConfig::from_parameters`]: it reads only the names it declares).
    fn load_config(node: &Node) -> Result<AmafNodeConfig<T>, String> {
        let params = node.params();
        let task = T::load(params)?;
        let amaf = AmafConfig::from_parameters(params).map_err(|e| e.to_string())?;
        Ok(AmafNodeConfig { amaf, task })
    }

    fn new(config: AmafNodeConfig<T>, _pacing: Pacing, _node: &Node) -> Result<Self, String> {
        let AmafNodeConfig { amaf: config, task } = config;
        let core = match task.skill_set(&config) {
            Some(skills) => AmafCore::with_skill_set(config.clone(), skills),
            None => AmafCore::new(config.clone()),
        }
        .map_err(|e| e.to_string())?;
        Ok(Self {
            core,
            persist: config.persistence.path.as_ref().map(PathBuf::from),
            config,
            latest_command: None,
            task: PhantomData,
        })
    }

    fn knowledge_file(&self) -> Option<PathBuf> {
        self.persist.clone()
    }

    /// Knowledge from `from` (`persistence.path` or its `.prev`, as the driver chose); an
    /// error sets the file aside ([`eslas_runtime::layer_node::unusable_knowledge`]).
    fn restore(&mut self, _node: &Node, from: &Path) -> Result<(), String> {
        match self.core.restore(from) {
            Ok(true) => Ok(()),
            Ok(false) => Err("the file vanished".into()),
            Err(e) => Err(e.to_string()),
        }
    }

    fn perception(step: &Self::Step) -> Option<&Perception> {
        Some(&step.0)
    }

    fn connect(
        &self,
        node: &Node,
        inputs: &mut Inputs<AmafIn>,
    ) -> Result<AmafPublishers, NodeError> {
        let perception = inputs.tick_topic(node, "perception", AmafIn::Perception)?;
        let strategy = inputs.tick_topic(node, "strategy_state", AmafIn::Strategy)?;
        let command = inputs.tick_topic(node, "skill_command", AmafIn::Command)?;
        let p = AmafPublishers {
            effort: node.publisher::<MotorEffort>("motor_effort", Qos::Lockstep)?,
            status: node.publisher::<SkillStatus>("skill_status", Qos::Lockstep)?,
            catalog: node.publisher::<SkillCatalog>("skill_catalog", Qos::Latched)?,
        };
        ros_info!(
            node,
            "{} mode, dof {}, skills {:?}: {perception} + {strategy} + {command} -> {} + {} + {}",
            inputs.pacing().name(),
            self.config.dof,
            self.config.skills,
            p.effort.topic(),
            p.status.topic(),
            p.catalog.topic()
        );
        Ok(p)
    }

    /// Lockstep: the three topics join by tick. Free-running: a perception is a step with
    /// the latest command (used once); strategy states are not used.
    fn route(&mut self, msg: AmafIn, pacing: Pacing) -> Route<AmafIn, Self::Step> {
        let join = |kind, tick, msg| Route::Join { kind, tick, msg };
        match (msg, pacing) {
            (AmafIn::Perception(p), Pacing::Lockstep) => {
                join(PERCEPTION, p.tick, AmafIn::Perception(p))
            }
            (AmafIn::Strategy(s), Pacing::Lockstep) => join(STRATEGY, s.tick, AmafIn::Strategy(s)),
            (AmafIn::Command(c), Pacing::Lockstep) => join(COMMAND, c.tick, AmafIn::Command(c)),
            (AmafIn::Perception(p), Pacing::FreeRunning) => {
                Route::Step((p, self.latest_command.take()))
            }
            (AmafIn::Strategy(_), Pacing::FreeRunning) => Route::Kept,
            (AmafIn::Command(c), Pacing::FreeRunning) => {
                self.latest_command = Some(c);
                Route::Kept
            }
        }
    }

    /// Perception k and StrategyState k, plus SkillCommand k when the state announces it.
    fn join_rule(tick: u64, slots: &[Option<AmafIn>]) -> bool {
        let Some(AmafIn::Strategy(s)) = &slots[STRATEGY] else {
            return false;
        };
        slots[PERCEPTION].is_some()
            && (s.command_tick != tick || s.command_id == 0 || slots[COMMAND].is_some())
    }

    fn assemble(&mut self, mut set: TickSet<AmafIn>) -> Option<Self::Step> {
        let Some(AmafIn::Perception(p)) = set.take(PERCEPTION) else {
            return None;
        };
        let c = match set.take(COMMAND) {
            Some(AmafIn::Command(c)) => Some(c),
            _ => None,
        };
        Some((p, c))
    }

    fn step(
        &mut self,
        (p, c): (Perception, Option<SkillCommand>),
        _node: &Node,
        warnings: &mut Warnings,
    ) -> AmafOutput {
        let out = self.core.process(&p, c.as_ref());
        report(self.core.take_warnings(), warnings);
        out
    }

    /// The catalog (when it changed), then the status, then the effort.
    async fn publish(&self, out: AmafOutput, publishers: &AmafPublishers, node: &Node) {
        let tick = out.status.tick;
        if let Some(cat) = out.catalog {
            ros_info!(
                node,
                "skill catalog v{}: {} skill(s)",
                cat.version,
                cat.skills.len()
            );
            publish_or_log(node, &publishers.catalog, cat, tick).await;
        }
        publish_or_log(node, &publishers.status, out.status, tick).await;
        publish_or_log(node, &publishers.effort, out.effort, tick).await;
    }

    /// Every `persistence.interval_ticks` ([`AmafCore::persist_due`]).
    fn save_due(&mut self) -> bool {
        self.persist.is_some() && self.core.persist_due()
    }

    /// A learning pass still running on its worker (free-running) is finished first, also
    /// at shutdown without persistence.
    fn save(&mut self, node: &Node, why: Save, id: &CheckpointId) -> Result<(), String> {
        self.core.wait_learning();
        let Some(path) = &self.persist else {
            return Ok(());
        };
        crate::persist::save_checkpoint(path, &self.config, self.core.knowledge(), Some(id))
            .map_err(|e| e.to_string())?;
        if why == Save::Shutdown {
            ros_info!(node, "knowledge saved to {}", path.display());
        }
        Ok(())
    }
}

/// The core's warnings: a command naming a skill or target id AMAF does not know is a
/// drop of `skill_command` (reason `unknown_id`, counted and logged at every power of
/// two); the others are logged as warnings.
fn report(core_warnings: Vec<String>, warnings: &mut Warnings) {
    for w in core_warnings {
        if w.contains("ignored unknown") {
            warnings.drop_message("skill_command", DropReason::UnknownId, &w);
        } else {
            warnings.warn(&w);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::builtin_interfaces::Time;
    use eslas_runtime::layer_node::Dispatch;
    use eslas_runtime::{LogLevel, Logger};

    fn node() -> AmafNode {
        let config = AmafConfig::default();
        AmafNode {
            core: AmafCore::new(config.clone()).unwrap(),
            config,
            persist: None,
            latest_command: None,
            task: PhantomData,
        }
    }

    fn p(tick: u64) -> AmafIn {
        AmafIn::Perception(Perception {
            stamp: Time::from_secs_f64(tick as f64),
            tick,
            tuples: vec![],
        })
    }
    fn s(tick: u64, command_tick: u64, command_id: u64) -> AmafIn {
        AmafIn::Strategy(StrategyState {
            tick,
            command_tick,
            command_id,
            ..Default::default()
        })
    }
    fn c(tick: u64, command_id: u64) -> AmafIn {
        AmafIn::Command(SkillCommand {
            tick,
            command_id,
            ..Default::default()
        })
    }

    /// (tick, command id) of every step, one message at a time.
    fn steps(pacing: Pacing, msgs: Vec<AmafIn>) -> Vec<(u64, Option<u64>)> {
        let mut w = Warnings::new(Logger::stderr("test", LogLevel::Error));
        Dispatch::<AmafNode>::new(pacing)
            .feed(&mut node(), msgs, &mut w)
            .into_iter()
            .map(|(p, c)| (p.tick, c.map(|c| c.command_id)))
            .collect()
    }

    #[test]
    fn lockstep_waits_for_the_command_the_strategy_state_announces() {
        let got = steps(
            Pacing::Lockstep,
            vec![
                p(0),
                s(0, 0, 0), // no command yet
                s(1, 1, 7),
                p(1), // waits for command 7
                c(1, 7),
                p(2),
                s(2, 1, 7), // the command of tick 1 is not due again
            ],
        );
        assert_eq!(got, [(0, None), (1, Some(7)), (2, None)]);
    }

    #[test]
    fn commands_with_unknown_ids_are_counted_as_drops() {
        let mut n = node();
        let mut w = Warnings::new(Logger::stderr("test", LogLevel::Error));
        let cmd = |id: u64, skill: &str, targets: Vec<String>| SkillCommand {
            tick: id,
            command_id: id,
            skill_id: skill.into(),
            targets,
            ..Default::default()
        };
        let p0 = Perception {
            stamp: Time::from_secs_f64(1.0),
            tick: 0,
            tuples: vec![eslas_msgs::PerceptionTuple::new("a", "distance", 1.0)],
        };
        n.core.process(&p0, Some(&cmd(1, "no_such_skill", vec![])));
        report(n.core.take_warnings(), &mut w);
        let d = w.drops();
        assert_eq!(
            d.count("skill_command", DropReason::UnknownId),
            1,
            "{}",
            d.summary()
        );
        // train is known; nothing dropped
        let p1 = Perception {
            tick: 1,
            ..p0.clone()
        };
        n.core
            .process(&p1, Some(&cmd(2, SkillCommand::TRAIN, vec![])));
        report(n.core.take_warnings(), &mut w);
        assert_eq!(w.drops().total(), 1);
    }

    #[test]
    fn free_running_answers_every_perception_with_the_latest_command_once() {
        let got = steps(
            Pacing::FreeRunning,
            vec![p(0), c(0, 3), s(0, 0, 3), p(1), p(2)],
        );
        assert_eq!(got, [(0, None), (1, Some(3)), (2, None)]);
    }
}
