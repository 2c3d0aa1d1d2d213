//! [`StrategyCore`]: the strategy layer as messages in, messages out (no DDS, no wall
//! clock, deterministic for a seed). One call per tick:
//!
//! ```text
//! StrategyCore::process(&StrategyInput { perception_k, motivation_k, status_{k-1}, catalog })
//!     -> StrategyOutput { command (when one is issued), state (every tick), warnings, adaptations }
//! ```
//!
//! Per tick: the catalog (if newer) updates the action set; the status (if it answers
//! the running command) may end the running skill; the perception gives the state and
//! the sim time (message stamps only); the motivation gives each drive's reward (Eq. (4))
//! and the drive to follow (`selected_name`). When an interaction ends (Eq. (14)
//! heuristics, skill success/failure, drive switch) every drive's strategy records it
//! with its own reward, the followed drive's policy chooses the next action, and a
//! SkillCommand is issued when that choice differs from the running one or the running
//! skill ended.
//!
//! Bad input (NaN or missing perception, NaN motivation, time going backwards, statuses
//! for a command or skill not running, malformed catalog entries) never panics: it is
//! reported in [`StrategyOutput::warnings`] and ignored.

use crate::config::{ConfigError, StrategyConfig, TieOrder, TrainOffer};
use crate::exploration::Explorer;
use crate::interaction::{
    check_triggers, motivation_change, ActionIdx, Interaction, InteractionId, MotivationVector,
    Outcome, RewardAcc, Trigger, TriggerParams,
};
use crate::state::{distance, StateError, StateSpec};
use crate::strategy::{AdaptationEvent, Strategy, StrategyError};
use eslas_msgs::{Motivation, Perception, SkillCatalog, SkillCommand, SkillStatus, StrategyState};
use std::cmp::Reverse;
use std::collections::BTreeMap;
use thiserror::Error;

/// Input of one tick (owned messages; the node moves them in, tests build them).
///
/// One element of the experience stream of Eq. (2): the raw state o (the perception), the
/// motivation mu, and with the status the action a that ran and its failure signal f; the
/// duration d is the difference of the stamps.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StrategyInput {
    /// Perception k.
    pub perception: Perception,
    /// Motivation k.
    pub motivation: Motivation,
    /// SkillStatus k-1 (None at k = 0 or when none arrived).
    pub status: Option<SkillStatus>,
    /// The latest SkillCatalog, when new (a catalog already applied is ignored).
    pub catalog: Option<SkillCatalog>,
}

/// Output of one tick.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StrategyOutput {
    /// A command, when the policy changed its choice or a skill ended.
    pub command: Option<SkillCommand>,
    /// The state, every tick.
    pub state: StrategyState,
    /// Bad input met this tick (logged by the node, otherwise ignored).
    pub warnings: Vec<StrategyWarning>,
    /// Splits and merges this tick, per drive.
    pub adaptations: Vec<(String, AdaptationEvent)>,
}

/// Bad input, ignored.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StrategyWarning {
    /// The perception lacks a state dimension or has a non-finite value.
    #[error("perception ignored: {0}")]
    Perception(#[from] StateError),
    /// The motivation has a non-finite value.
    #[error("motivation tick {tick} ignored: drive `{drive}` has a non-finite value")]
    Motivation {
        /// Tick.
        tick: u64,
        /// Drive.
        drive: String,
    },
    /// Sim time went backwards; the interaction in progress is dropped.
    #[error("sim time went back from {from_s} s to {to_s} s: interaction in progress dropped")]
    TimeWentBack {
        /// Previous time.
        from_s: f64,
        /// New time.
        to_s: f64,
    },
    /// A status for a command that is not the running one.
    #[error("status for command {got} ignored: command {running} is running")]
    StatusNotRunning {
        /// Its command id.
        got: u64,
        /// Running command.
        running: u64,
    },
    /// A status naming a skill that is not the running one.
    #[error("status for skill `{got}` ignored: `{running}` is running")]
    StatusWrongSkill {
        /// Its skill.
        got: String,
        /// Running skill.
        running: String,
    },
    /// A status code out of range.
    #[error("status code {0} unknown")]
    StatusCode(u8),
    /// A catalog entry was rejected.
    #[error("catalog entry ignored: {0}")]
    Catalog(String),
    /// More drives than `max_drives`.
    #[error("drive `{0}` ignored: max_drives reached")]
    TooManyDrives(String),
    /// A strategy reported an internal inconsistency (the tick's learning is skipped).
    #[error("{0}")]
    Strategy(#[from] StrategyError),
}

/// Error creating a core.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CoreError {
    /// Bad configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Bad state specification.
    #[error(transparent)]
    State(#[from] StateError),
    /// Strategy creation failed.
    #[error(transparent)]
    Strategy(#[from] StrategyError),
}

pub use crate::interaction::TRAIN_IDX;

/// One entry of the action set A.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionDef {
    /// Skill id (or `train`).
    pub skill_id: String,
    /// Targets sent with it.
    pub targets: Vec<String>,
    /// In the latest catalog (train always).
    pub available: bool,
}

impl ActionDef {
    /// A skill on two or more target objects (a multi-target skill: first in
    /// `tie_order: multi_target_first`, optimism bound `optimism.multi_target_visits`).
    pub fn is_multi_target(&self) -> bool {
        self.targets.len() >= 2
    }
}

#[derive(Debug, Clone)]
struct Open {
    id: InteractionId,
    start: Vec<f64>,
    start_time_s: f64,
    start_mu: MotivationVector,
    rewards: BTreeMap<String, RewardAcc>,
    action: ActionIdx,
    command_id: u64,
}

/// The target lists a catalog skill is offered with: one action of the set A per list.
/// `default_targets` holds `targets` objects per list (AMAF lists every target list the
/// skill is mature on, concatenated), so a one-target skill mature on `a` and `b`
/// becomes two actions, <skill, [a]> and <skill, [b]>. A length that is not a
/// multiple of `targets` is used as given (warned).
fn target_lists(
    sk: &eslas_msgs::SkillDefinition,
    w: &mut Vec<StrategyWarning>,
) -> Vec<Vec<String>> {
    let n = sk.targets as usize;
    let all = &sk.default_targets;
    if n > 0 && !all.is_empty() && all.len().is_multiple_of(n) {
        return all.chunks(n).map(<[String]>::to_vec).collect();
    }
    if all.len() != n {
        w.push(StrategyWarning::Catalog(format!(
            "skill `{}` takes {} targets but has {} default targets (used as given)",
            sk.id,
            n,
            all.len()
        )));
    }
    vec![all.clone()]
}

/// The strategy layer core.
pub struct StrategyCore {
    pub(crate) cfg: StrategyConfig,
    spec: StateSpec,
    trig: TriggerParams,
    pub(crate) actions: Vec<ActionDef>,
    pub(crate) catalog_version: Option<u32>,
    pub(crate) strategies: BTreeMap<String, Strategy>,
    pub(crate) explorer: Explorer,
    open: Option<Open>,
    last_time_s: Option<f64>,
    pub(crate) next_id: InteractionId,
    followed: String,
    running: Option<ActionIdx>,
    skill_ended: Option<Outcome>,
    pub(crate) command_id: u64,
    command_tick: u64,
    command_time_s: f64,
    /// Left out of the next decision (`StrategyConfig::instant_success_s`).
    left_out: Option<ActionIdx>,
}

impl std::fmt::Debug for StrategyCore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StrategyCore")
            .field("strategies", &self.strategies)
            .field("actions", &self.actions.len())
            .finish()
    }
}

impl StrategyCore {
    /// A core from a validated configuration, with the action set {`train`}.
    pub fn new(cfg: StrategyConfig) -> Result<Self, CoreError> {
        cfg.validate()?;
        let spec = StateSpec::new(&cfg.state_dims, &cfg.state_scales)?;
        let trig = TriggerParams {
            theta_o: cfg.theta_o,
            theta_r: cfg.theta_r,
            theta_t_s: cfg.theta_t_s,
        };
        let explorer = Explorer::new(
            cfg.exploration,
            cfg.seed,
            cfg.epsilon.start,
            cfg.epsilon.decay,
            cfg.epsilon.min,
        );
        let actions = vec![ActionDef {
            skill_id: SkillCommand::TRAIN.into(),
            targets: cfg.train_targets.clone(),
            available: true,
        }];
        Ok(Self {
            cfg,
            spec,
            trig,
            actions,
            catalog_version: None,
            strategies: BTreeMap::new(),
            explorer,
            open: None,
            last_time_s: None,
            next_id: 0,
            followed: String::new(),
            running: None,
            skill_ended: None,
            command_id: 0,
            command_tick: 0,
            command_time_s: 0.0,
            left_out: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &StrategyConfig {
        &self.cfg
    }

    /// The state space.
    pub fn state_spec(&self) -> &StateSpec {
        &self.spec
    }

    /// The action set (index = [`ActionIdx`]).
    pub fn actions(&self) -> &[ActionDef] {
        &self.actions
    }

    /// Indices of the available actions: every skill of the latest catalog, and `train`
    /// as [`TrainOffer`] says (always, or only while the catalog offers no skill), in
    /// the [`TieOrder`] (ties of equal Q go to the earlier one).
    pub fn available(&self) -> Vec<ActionIdx> {
        let mut avail: Vec<ActionIdx> = (0..self.actions.len() as ActionIdx)
            .filter(|a| self.offered(*a))
            .collect();
        if self.cfg.tie_order == TieOrder::MultiTargetFirst {
            // more targets first; train between the multi- and the one-target skills
            let group = |a: &ActionIdx| match self.actions.get(*a as usize) {
                _ if *a == TRAIN_IDX => (1, Reverse(0)),
                Some(d) if d.is_multi_target() => (0, Reverse(d.targets.len())),
                _ => (2, Reverse(0)),
            };
            avail.sort_by_key(group);
        }
        avail
    }

    /// Whether action `a` is in the action set now (see [`StrategyCore::available`]).
    pub fn offered(&self, a: ActionIdx) -> bool {
        let Some(def) = self.actions.get(a as usize) else {
            return false;
        };
        if a != TRAIN_IDX {
            return def.available;
        }
        match self.cfg.train_offer {
            TrainOffer::Always => true,
            TrainOffer::UntilSkill => !self.actions.iter().skip(1).any(|d| d.available),
        }
    }

    /// The strategy of a drive.
    pub fn strategy(&self, drive: &str) -> Option<&Strategy> {
        self.strategies.get(drive)
    }

    /// All strategies by drive.
    pub fn strategies(&self) -> &BTreeMap<String, Strategy> {
        &self.strategies
    }

    /// The drive followed.
    pub fn followed(&self) -> &str {
        &self.followed
    }

    /// Latest command id issued.
    pub fn command_id(&self) -> u64 {
        self.command_id
    }

    /// The policy of a drive at a raw (unscaled) state: the action pi(s) of Eq. (3) would choose.
    pub fn policy_at(&self, drive: &str, raw: &[f64]) -> Option<&str> {
        let st = self.strategies.get(drive)?;
        if raw.len() != self.spec.len() {
            return None;
        }
        let scaled: Vec<f64> = raw
            .iter()
            .zip(self.spec.dims())
            .map(|(v, d)| v / d.scale)
            .collect();
        let s = st.lookup(&scaled);
        let a = st.greedy(s, &self.available())?;
        self.actions.get(a as usize).map(|d| d.skill_id.as_str())
    }

    fn apply_catalog(&mut self, cat: &SkillCatalog, w: &mut Vec<StrategyWarning>) {
        if self.catalog_version == Some(cat.version) {
            return;
        }
        self.catalog_version = Some(cat.version);
        let mut seen: Vec<&str> = Vec::new();
        let mut offered: Vec<(String, Vec<String>)> = Vec::new();
        for sk in &cat.skills {
            if sk.id.is_empty() || sk.id == SkillCommand::TRAIN {
                w.push(StrategyWarning::Catalog(format!(
                    "skill id `{}` is reserved or empty",
                    sk.id
                )));
                continue;
            }
            if seen.contains(&sk.id.as_str()) {
                w.push(StrategyWarning::Catalog(format!(
                    "skill `{}` listed twice (first kept)",
                    sk.id
                )));
                continue;
            }
            seen.push(&sk.id);
            for targets in target_lists(sk, w) {
                match self
                    .actions
                    .iter_mut()
                    .find(|a| a.skill_id == sk.id && a.targets == targets)
                {
                    Some(a) => a.available = true,
                    None => self.actions.push(ActionDef {
                        skill_id: sk.id.clone(),
                        targets: targets.clone(),
                        available: true,
                    }),
                }
                offered.push((sk.id.clone(), targets));
            }
        }
        for a in self.actions.iter_mut().skip(1) {
            a.available = offered
                .iter()
                .any(|(id, t)| *id == a.skill_id && *t == a.targets);
        }
    }

    fn apply_status(&mut self, st: &SkillStatus, w: &mut Vec<StrategyWarning>) {
        if st.command_id == 0 {
            return; // AMAF idles before the first command
        }
        if st.command_id != self.command_id {
            w.push(StrategyWarning::StatusNotRunning {
                got: st.command_id,
                running: self.command_id,
            });
            return;
        }
        let running = self
            .running
            .and_then(|a| self.actions.get(a as usize))
            .map(|a| a.skill_id.clone())
            .unwrap_or_default();
        if running != SkillCommand::TRAIN && st.skill_id != running {
            w.push(StrategyWarning::StatusWrongSkill {
                got: st.skill_id.clone(),
                running,
            });
            return;
        }
        match st.status {
            SkillStatus::STARTING | SkillStatus::EXECUTION => {}
            SkillStatus::SUCCESS => self.skill_ended = Some(Outcome::Success),
            SkillStatus::FAILURE => self.skill_ended = Some(Outcome::Failure),
            c => w.push(StrategyWarning::StatusCode(c)),
        }
    }

    fn followed_drive(&mut self, m: &Motivation) -> String {
        if !m.selected_name.is_empty() && self.strategies.contains_key(&m.selected_name) {
            return m.selected_name.clone();
        }
        if self.strategies.contains_key(&self.followed) {
            return self.followed.clone();
        }
        self.strategies.keys().next().cloned().unwrap_or_default()
    }

    fn learners(&self) -> Vec<String> {
        if self.cfg.learn_all_drives {
            self.strategies.keys().cloned().collect()
        } else {
            if self.strategies.contains_key(&self.followed) {
                vec![self.followed.clone()]
            } else {
                Vec::new()
            }
        }
    }

    /// One tick: one element (o, a, d, mu, f)_t of the experience stream, Eq. (2).
    pub fn process(&mut self, input: &StrategyInput) -> StrategyOutput {
        let mut out = StrategyOutput::default();
        if let Some(cat) = &input.catalog {
            self.apply_catalog(cat, &mut out.warnings);
        }
        if let Some(st) = &input.status {
            self.apply_status(st, &mut out.warnings);
        }
        let p = &input.perception;
        let m = &input.motivation;
        match self.learn(p, m, &mut out) {
            Ok(()) => {}
            Err(wn) => out.warnings.push(wn),
        }
        out.state = self.state_msg(p);
        out
    }

    fn learn(
        &mut self,
        p: &Perception,
        m: &Motivation,
        out: &mut StrategyOutput,
    ) -> Result<(), StrategyWarning> {
        let state = self.spec.read(p)?;
        for d in &m.drives {
            if !(d.mu.is_finite() && d.reward_lump.is_finite() && d.reward_rate.is_finite()) {
                return Err(StrategyWarning::Motivation {
                    tick: m.tick,
                    drive: d.name.clone(),
                });
            }
        }
        let t = p.stamp.as_secs_f64();
        for d in &m.drives {
            if !self.strategies.contains_key(&d.name) {
                if self.strategies.len() >= self.cfg.max_drives {
                    out.warnings
                        .push(StrategyWarning::TooManyDrives(d.name.clone()));
                    continue;
                }
                let s = Strategy::new(&d.name, &self.cfg)?;
                self.strategies.insert(d.name.clone(), s);
            }
        }
        self.sync_multi_target();
        let mu: MotivationVector = m.drives.iter().map(|d| (d.name.clone(), d.mu)).collect();
        if let Some(last) = self.last_time_s {
            if t < last {
                out.warnings.push(StrategyWarning::TimeWentBack {
                    from_s: last,
                    to_s: t,
                });
                for s in self.strategies.values_mut() {
                    s.abandon_pending();
                }
                self.open = None;
            }
        }
        let prev_time = self.last_time_s.filter(|l| *l <= t);
        self.last_time_s = Some(t);
        let new_followed = self.followed_drive(m);
        let Some(mut open) = self.open.take() else {
            self.followed = new_followed;
            self.start_open(state, t, mu, p, out)?;
            return Ok(());
        };
        let dt = prev_time.map_or(0.0, |l| t - l);
        for d in &m.drives {
            open.rewards
                .entry(d.name.clone())
                .or_default()
                .add(d.reward_lump, d.reward_rate, dt);
        }
        let elapsed = t - open.start_time_s;
        let running_unavailable = self.running.is_some_and(|a| !self.offered(a));
        let trigger = if self.skill_ended.is_some() {
            Some(Trigger::SkillEnded)
        } else if new_followed != self.followed {
            Some(Trigger::DriveSwitch)
        } else if running_unavailable {
            Some(Trigger::ActionUnavailable)
        } else {
            check_triggers(
                &self.trig,
                distance(&open.start, &state),
                motivation_change(&open.start_mu, &mu),
                elapsed,
            )
        };
        if trigger.is_none() || elapsed <= 0.0 {
            self.open = Some(open);
            return Ok(());
        }
        let signal = self.skill_ended.unwrap_or(Outcome::None);
        let next_id = self.next_id;
        self.next_id += 1;
        let avail = self.available();
        for name in self.strategies.keys().cloned().collect::<Vec<_>>() {
            let r = open.rewards.get(&name).copied().unwrap_or_default();
            let it = Interaction {
                id: open.id,
                start: open.start.clone(),
                end: state.clone(),
                action: open.action,
                command_id: open.command_id,
                start_time_s: open.start_time_s,
                duration_s: elapsed,
                lump: r.lump,
                rate: r.mean_rate(elapsed),
                signal,
                outcome: Outcome::None,
            };
            if let Some(st) = self.strategies.get_mut(&name) {
                if st.pending() == Some(open.id) {
                    st.record(it, next_id, &avail)?;
                    for e in st.take_events() {
                        out.adaptations.push((name.clone(), e));
                    }
                }
            }
        }
        self.followed = new_followed;
        // strategies that learn but had no pending point start here
        for name in self.learners() {
            if let Some(st) = self.strategies.get_mut(&name) {
                if st.pending() != Some(next_id) {
                    st.begin(next_id, &state)?;
                }
            }
        }
        // Skill commitment: a running catalog skill keeps control until it ends (success
        // or failure), becomes unavailable, or the followed drive changes; the
        // interactions it spans are still recorded one by one.
        let commitment = self.cfg.commitment.clone();
        let commitment = commitment.as_ref();
        let committed = commitment.is_some()
            && self.skill_ended.is_none()
            && matches!(
                trigger,
                Some(Trigger::State | Trigger::Motivation | Trigger::Time)
            )
            && self.running.is_some_and(|a| {
                (a != TRAIN_IDX || commitment.is_some_and(|c| c.train.is_some())) && self.offered(a)
            });
        // ... for at most `commitment.max_s` (`commitment.train.max_s` for `train`; a skill
        // that neither ends nor fails): then the policy chooses again and the choice is
        // issued as a new command.
        let commit_s = match commitment {
            Some(c) if self.running == Some(TRAIN_IDX) => {
                c.train.as_ref().map_or(c.max_s, |t| t.max_s)
            }
            Some(c) => c.max_s,
            None => f64::INFINITY,
        };
        let lapsed = committed && t - self.command_time_s >= commit_s;
        // A skill that succeeded at once is left out of this decision
        // (`instant_success_s`): choosing it again would change nothing.
        self.left_out = match (self.skill_ended, self.running) {
            (Some(Outcome::Success), Some(a))
                if a != TRAIN_IDX
                    && self
                        .cfg
                        .instant_success_s
                        .is_some_and(|w| t - self.command_time_s <= w) =>
            {
                Some(a)
            }
            _ => None,
        };
        let action = match self.running {
            Some(a) if committed && !lapsed => a,
            _ => self.decide(&avail),
        };
        let must_issue = self.skill_ended.is_some()
            || (lapsed && commitment.is_some_and(|c| c.lapse_restarts))
            || self.running != Some(action)
            || trigger == Some(Trigger::ActionUnavailable);
        self.skill_ended = None;
        if must_issue {
            self.issue(action, p, out);
        }
        self.open = Some(Open {
            id: next_id,
            start: state,
            start_time_s: t,
            start_mu: mu,
            rewards: BTreeMap::new(),
            action,
            command_id: self.command_id,
        });
        Ok(())
    }

    fn start_open(
        &mut self,
        state: Vec<f64>,
        t: f64,
        mu: MotivationVector,
        p: &Perception,
        out: &mut StrategyOutput,
    ) -> Result<(), StrategyWarning> {
        let id = self.next_id;
        self.next_id += 1;
        for name in self.learners() {
            if let Some(st) = self.strategies.get_mut(&name) {
                st.begin(id, &state)?;
            }
        }
        let avail = self.available();
        let action = self.decide(&avail);
        if self.skill_ended.is_some() || self.running != Some(action) || self.command_id == 0 {
            self.issue(action, p, out);
        }
        self.skill_ended = None;
        self.open = Some(Open {
            id,
            start: state,
            start_time_s: t,
            start_mu: mu,
            rewards: BTreeMap::new(),
            action,
            command_id: self.command_id,
        });
        Ok(())
    }

    fn decide(&mut self, avail: &[ActionIdx]) -> ActionIdx {
        let kept: Vec<ActionIdx>;
        let avail = match self.left_out.take() {
            Some(x) if avail.iter().any(|a| *a != x) => {
                kept = avail.iter().copied().filter(|a| *a != x).collect();
                &kept[..]
            }
            _ => avail,
        };
        let greedy = self
            .strategies
            .get(&self.followed)
            .and_then(|st| st.current_region().and_then(|s| st.greedy(s, avail)))
            .unwrap_or(0);
        self.explorer.choose(greedy, avail)
    }

    fn issue(&mut self, action: ActionIdx, p: &Perception, out: &mut StrategyOutput) {
        let Some(def) = self.actions.get(action as usize) else {
            return;
        };
        self.command_id += 1;
        self.command_tick = p.tick;
        self.command_time_s = p.stamp.as_secs_f64();
        self.running = Some(action);
        out.command = Some(SkillCommand {
            stamp: p.stamp,
            tick: p.tick,
            command_id: self.command_id,
            skill_id: def.skill_id.clone(),
            targets: def.targets.clone(),
            // 0: AMAF's own deadline (the message's convention)
            deadline_s: self.cfg.deadline_s.unwrap_or(0.0),
        });
    }

    fn state_msg(&self, p: &Perception) -> StrategyState {
        let st = self.strategies.get(&self.followed);
        let region = st.and_then(|s| s.current_region());
        let def = self.running.and_then(|a| self.actions.get(a as usize));
        StrategyState {
            stamp: p.stamp,
            tick: p.tick,
            drive: self.followed.clone(),
            region: region.map_or(-1, |r| i32::try_from(r).unwrap_or(i32::MAX)),
            regions: st.map_or(0, |s| s.regions().region_count() as u32),
            experience: st.map_or(0, |s| s.experience_len() as u32),
            value: match (st, region) {
                (Some(s), Some(r)) => s.value(r),
                _ => 0.0,
            },
            action: def.map(|d| d.skill_id.clone()).unwrap_or_default(),
            targets: def.map(|d| d.targets.clone()).unwrap_or_default(),
            command_id: self.command_id,
            command_tick: self.command_tick,
        }
    }

    /// Forget the interaction in progress (before a save on shutdown, or after a restore):
    /// the next tick starts a new one and issues a command.
    pub fn reset_open(&mut self) {
        for s in self.strategies.values_mut() {
            s.abandon_pending();
        }
        self.open = None;
        self.running = None;
        self.skill_ended = None;
        self.last_time_s = None;
    }

    pub(crate) fn insert_restored(&mut self, name: String, st: Strategy) {
        self.strategies.insert(name, st);
        self.sync_multi_target();
    }

    /// Tell every strategy's planner which actions are skills on two or more targets
    /// (their optimism bound is `optimism.multi_target_visits`). The action list only
    /// grows and an action's targets never change, so a length check finds the change.
    fn sync_multi_target(&mut self) {
        for s in self.strategies.values_mut() {
            if s.planner().multi_target_len() != self.actions.len() {
                s.set_multi_target(
                    self.actions
                        .iter()
                        .map(ActionDef::is_multi_target)
                        .collect(),
                );
            }
        }
    }

    pub(crate) fn set_restored_counters(
        &mut self,
        next_id: InteractionId,
        command_id: u64,
        followed: String,
    ) {
        self.next_id = next_id;
        self.command_id = command_id;
        self.followed = followed;
    }
}
