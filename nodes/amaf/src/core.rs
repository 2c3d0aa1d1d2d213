//! [`AmafCore`]: the AMAF skill layer as a deterministic library core (paper III-C, IV):
//! Perception (+ SkillCommand) in, MotorEffort + SkillStatus (+ SkillCatalog) out.
//!
//! One tick ([`AmafCore::process`]), in order:
//! 1. perceive: the perception's finite, selected tuples, by <object, property>;
//! 2. the CENTRAL LOG records the transition the previous output caused;
//! 3. a new SkillCommand is accepted or ignored ([`crate::command`]);
//! 4. the skill set acts ([`crate::skills`]: the learned skills through the ACTION
//!    INTERPRETER and the decision policy of [`crate::policy`], or a task's own skills);
//! 5. the learning modules run when due ([`crate::learner`]: inline in lockstep mode, with
//!    the model fitting on a worker thread in free-running mode);
//! 6. the output: MotorEffort, SkillStatus, and the SkillCatalog when it changed.

use crate::action::ActionDef;
use crate::behavior::BehaviorModelManager;
use crate::command::{Accepted, CommandTracker};
use crate::config::AmafConfig;
use crate::interpreter::RunningAction;
use crate::learner::{self, Fits, Learner};
use crate::log::{CentralLog, KeyId, KeyRegistry, Transition};
use crate::manager::ActionManager;
use crate::minimizer::{minimize, Budget, Objective};
use crate::policy::DecisionPolicy;
pub use crate::policy::DecisionStats;
use crate::prediction::PredictionModelManager;
use crate::skills::{SkillContext, SkillSet};
use crate::template::TemplateSet;
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{MotorEffort, Perception, SkillCatalog, SkillCommand, SkillStatus};
use eslas_runtime::config::Violation;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

/// Errors of the core.
#[derive(Debug, Error)]
pub enum AmafError {
    /// Invalid configuration: the parameter (relative to AMAF's), the value, what is
    /// allowed.
    #[error(
        "amaf: parameter '{}': found {}; allowed: {}",
        .0.name,
        .0.found,
        .0.allowed
    )]
    Config(Violation),
    /// Persistence failed.
    #[error(transparent)]
    Persist(#[from] crate::persist::PersistError),
    /// Unknown action or target for a diagnostic query.
    #[error("amaf: {0}")]
    Query(String),
    /// `skills: handcrafted` without a skill set: AMAF has no handcrafted skills of its
    /// own, the task supplies them ([`AmafCore::with_skill_set`]).
    #[error(
        "amaf: parameter 'skills' is 'handcrafted', but no handcrafted skill set was given: \
         the task must supply its skill set (AmafCore::with_skill_set, or the task's AMAF \
         node binary); the generic core and node serve 'skills: learned' only"
    )]
    NoSkillSet,
}

/// One tick's output of the core.
#[derive(Debug, Clone, PartialEq)]
pub struct AmafOutput {
    /// The low-level output M, n = dof values in [-100, 100].
    pub effort: MotorEffort,
    /// Status of the running skill.
    pub status: SkillStatus,
    /// The SkillCatalog, when it changed (publish latched).
    pub catalog: Option<SkillCatalog>,
}

/// How the ERROR MINIMIZER's budget is counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BudgetMode {
    /// Model evaluations (lockstep; deterministic).
    Evaluations,
    /// Wall time (free-running).
    WallTime,
}

/// Everything AMAF has learned (persisted).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Knowledge {
    /// Perceived <object, property> keys.
    pub registry: KeyRegistry,
    /// The CENTRAL LOG.
    pub log: CentralLog,
    /// Prediction models.
    pub prediction: PredictionModelManager,
    /// Behaviour models.
    pub behavior: BehaviorModelManager,
    /// Actions and their scores.
    pub actions: ActionManager,
    /// Latest SkillCatalog version.
    pub catalog_version: u32,
    /// Ticks processed in learned mode over the knowledge's lifetime.
    pub age_ticks: u64,
}

/// Warnings about ignored input, kept until taken (at most [`Warnings::LIMIT`]; each is
/// also logged).
#[derive(Debug, Clone, Default)]
pub(crate) struct Warnings(Vec<String>);

impl Warnings {
    /// The most warnings kept (the oldest is dropped).
    pub const LIMIT: usize = 1000;

    /// Logs and keeps a warning.
    pub fn push(&mut self, msg: String) {
        tracing::warn!("{msg}");
        self.0.push(msg);
        if self.0.len() > Self::LIMIT {
            self.0.remove(0);
        }
    }

    /// The warnings since the last call.
    pub fn take(&mut self) -> Vec<String> {
        std::mem::take(&mut self.0)
    }
}

/// One tick's perception, sanitised (phase 1 of a tick).
struct Perceived {
    /// Finite values of the selected objects and properties, by <object, property>.
    values: BTreeMap<(String, String), f64>,
    /// The same by [`KeyId`] (None: not perceived at this tick).
    by_key: Vec<Option<f64>>,
}

/// The output of a tick, waiting for the next perception to become a [`Transition`].
struct PendingTransition {
    tick: u64,
    before: Vec<Option<f64>>,
    output: Vec<f64>,
}

/// The AMAF core.
pub struct AmafCore {
    cfg: AmafConfig,
    k: Knowledge,
    /// Where the skills come from.
    skills: Box<dyn SkillSet>,
    /// Command tracking (the assignment, a suspended action).
    commands: CommandTracker,
    /// The ACTION INTERPRETER's running action.
    running: Option<RunningAction>,
    /// The decision policy (and the core's random generator).
    policy: DecisionPolicy,
    /// The learning modules' scheduler.
    learner: Learner,
    pending: Option<PendingTransition>,
    catalog_due: bool,
    warnings: Warnings,
    last_stamp: Time,
}

impl AmafCore {
    /// A fresh core (no knowledge: AMAF starts with random exploration) with the learned
    /// skills. `cfg.skills` must be `learned`: a handcrafted skill set is the task's
    /// ([`AmafCore::with_skill_set`]), else [`AmafError::NoSkillSet`].
    pub fn new(cfg: AmafConfig) -> Result<Self, AmafError> {
        let skills = crate::skills::from_source(&cfg)?;
        Self::with_skill_set(cfg, skills)
    }

    /// A fresh core executing the skills of `skills` (`cfg.skills` is not read).
    pub fn with_skill_set(cfg: AmafConfig, skills: Box<dyn SkillSet>) -> Result<Self, AmafError> {
        cfg.validate().map_err(AmafError::Config)?;
        let budget_mode = if cfg.lockstep {
            BudgetMode::Evaluations
        } else {
            BudgetMode::WallTime
        };
        let mut actions = ActionManager::default();
        actions.set_templates(TemplateSet::of(&cfg.curriculum.complex_templates));
        Ok(Self {
            k: Knowledge {
                log: CentralLog::new(cfg.models.transition_window, 4000),
                actions,
                ..Default::default()
            },
            skills,
            commands: CommandTracker::default(),
            running: None,
            policy: DecisionPolicy::new(&cfg, budget_mode),
            learner: Learner::new(!cfg.lockstep),
            pending: None,
            catalog_due: true,
            warnings: Warnings::default(),
            last_stamp: Time::default(),
            cfg,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &AmafConfig {
        &self.cfg
    }

    /// The learned knowledge. While a background learning pass runs
    /// ([`AmafCore::learning_in_flight`]), the log's transitions and decisions are on the
    /// worker; [`AmafCore::wait_learning`] brings them back.
    pub fn knowledge(&self) -> &Knowledge {
        &self.k
    }

    /// Replaces the knowledge (restore); the catalog is re-announced. A running background
    /// learning pass is waited for and its models dropped.
    pub fn set_knowledge(&mut self, mut k: Knowledge) {
        self.learner.discard();
        k.registry.rebuild();
        k.log.transition_window = self.cfg.models.transition_window;
        self.k = k;
        self.catalog_due = true;
    }

    /// Chooses how the ERROR MINIMIZER budget is counted (default: evaluations in
    /// lockstep mode, wall time otherwise).
    pub fn set_budget_mode(&mut self, m: BudgetMode) {
        self.policy.budget_mode = m;
    }

    /// Chooses where the learning pass runs (default: on a worker thread in free-running
    /// mode, inline in lockstep mode). Inline, the PREDICTION MODEL MANAGER and BEHAVIOR
    /// MODEL MANAGER fit their models within the `process` call of every
    /// `learning.interval_ticks`-th tick, so a seed reproduces a run exactly. On a worker
    /// thread (IV-H; issue 6: "in free-running mode the learning modules may run on worker
    /// threads"), that tick only snapshots the log's transitions and decisions and starts the
    /// fit; `process` keeps answering with the current models and adopts the fitted ones at
    /// the first tick after the worker is done. The ACTION MANAGER (trial statistics,
    /// maturity: cheap) stays inline in both cases. A pass is not started while the
    /// previous one is still running.
    pub fn set_background_learning(&mut self, on: bool) {
        self.learner
            .set_background(on, &mut self.k, &mut self.warnings);
    }

    /// Whether a background learning pass is running.
    pub fn learning_in_flight(&self) -> bool {
        self.learner.in_flight()
    }

    /// Background learning passes whose models were adopted.
    pub fn learning_passes_adopted(&self) -> u64 {
        self.learner.passes_adopted()
    }

    /// Waits for a running background learning pass and adopts its models (e.g. before a
    /// final save). Returns whether there was one.
    pub fn wait_learning(&mut self) -> bool {
        self.learner.wait(&mut self.k, &mut self.warnings)
    }

    /// The running action's current step and step count, (0-based step, steps), or None
    /// when no action runs (diagnostics).
    pub fn running_step(&self) -> Option<(usize, usize)> {
        self.running.as_ref().map(|r| (r.step, r.steps.len()))
    }

    /// Decision counters.
    pub fn stats(&self) -> DecisionStats {
        self.policy.stats
    }

    /// Warnings about ignored input since the last call (each is also logged).
    pub fn take_warnings(&mut self) -> Vec<String> {
        self.warnings.take()
    }

    /// The current SkillCatalog.
    pub fn catalog(&self) -> SkillCatalog {
        SkillCatalog {
            stamp: self.last_stamp,
            version: self.k.catalog_version.max(1),
            skills: self.skills.definitions(&self.k, &self.cfg),
        }
    }

    /// One tick (ARCHITECTURE.md): the perception of tick k and the SkillCommand issued at
    /// tick k, if any. Non-finite tuples, unknown skills and unknown targets are logged
    /// and ignored.
    pub fn process(
        &mut self,
        perception: &Perception,
        command: Option<&SkillCommand>,
    ) -> AmafOutput {
        self.policy.start_tick();
        let tick = perception.tick;
        self.last_stamp = perception.stamp;
        // 1. perceive
        let seen = self.perceive(perception);
        // 2. the CENTRAL LOG: the transition the previous output caused
        self.log_transition(tick, &seen.by_key);
        // 3. a new command
        if let Some(cmd) = command.filter(|c| self.commands.is_new(c)) {
            self.accept_command(cmd, &seen.values, tick);
        }
        // 4. act (with the models of a background learning pass, once it is done)
        self.learner.poll(&mut self.k, &mut self.warnings);
        let (effort, status) = self.skills.act(&mut SkillContext {
            tick,
            values: &seen.values,
            cfg: &self.cfg,
            assignment: self.commands.assignment(),
            knowledge: &mut self.k,
            running: &mut self.running,
            policy: &mut self.policy,
        });
        // 5. learn: the ACTION MANAGER every `learning.interval_ticks`, the model fits on the
        // schedule (`AmafConfig::learn_interval_at`, a multiple of it)
        if self.skills.learns()
            && self
                .learner
                .tick(&mut self.k, &self.cfg, &mut self.warnings)
        {
            self.catalog_due = true;
        }
        // 6. the output
        self.policy.end_tick(&effort);
        self.pending = Some(PendingTransition {
            tick,
            before: seen.by_key,
            output: effort.clone(),
        });
        self.output(perception, effort, status)
    }

    /// Phase 1: the perception's finite tuples of the selected objects and properties
    /// (non-finite ones are warned about), their keys registered.
    fn perceive(&mut self, perception: &Perception) -> Perceived {
        let mut values: BTreeMap<(String, String), f64> = BTreeMap::new();
        for t in &perception.tuples {
            if !t.value.is_finite() {
                self.warnings.push(format!(
                    "perception tick {}: ignored non-finite {}.{} = {}",
                    perception.tick, t.object_id, t.property_id, t.value
                ));
                continue;
            }
            if (!self.cfg.perception.objects.is_empty()
                && !self.cfg.perception.objects.contains(&t.object_id))
                || (!self.cfg.perception.properties.is_empty()
                    && !self.cfg.perception.properties.contains(&t.property_id))
            {
                continue;
            }
            values.insert((t.object_id.clone(), t.property_id.clone()), t.value);
        }
        for (o, p) in values.keys() {
            self.k.registry.intern(o, p);
        }
        let mut by_key: Vec<Option<f64>> = vec![None; self.k.registry.len()];
        for ((o, p), v) in &values {
            if let Some(id) = self.k.registry.get(o, p) {
                by_key[id] = Some(*v);
            }
        }
        Perceived { values, by_key }
    }

    /// Phase 2: the previous tick's output and what followed it, if the skills learn and
    /// the ticks are consecutive.
    fn log_transition(&mut self, tick: u64, after: &[Option<f64>]) {
        if let Some(p) = self.pending.take() {
            if tick == p.tick + 1 && self.skills.learns() {
                self.k.log.push_transition(Transition {
                    tick: p.tick,
                    before: p.before,
                    output: p.output,
                    after: after.to_vec(),
                });
            }
        }
    }

    /// Phase 3: a new command becomes the assignment if valid. A training trial it cuts
    /// short counts as failed; a commanded complex action it replaces is suspended (and
    /// resumed if this command asks for it again).
    fn accept_command(
        &mut self,
        cmd: &SkillCommand,
        values: &BTreeMap<(String, String), f64>,
        tick: u64,
    ) {
        let accepted = self.commands.accept(
            cmd,
            self.skills.as_ref(),
            &self.k,
            &self.cfg,
            &mut self.warnings,
        );
        match accepted {
            None => {}
            Some(Accepted::Train) => {
                self.commands
                    .suspend(self.running.as_ref(), tick, &self.cfg);
                if self.running.as_ref().is_some_and(|r| !r.training) {
                    self.running = None;
                }
            }
            Some(Accepted::Execute(def)) => {
                self.interrupt_trial();
                self.commands
                    .suspend(self.running.as_ref(), tick, &self.cfg);
                self.skills.start(&cmd.skill_id, tick);
                self.policy.stop_exploring();
                self.running = self.start_commanded(cmd, &def, values, tick);
            }
        }
    }

    /// A training trial cut short by a skill command counts as a failed trial: it did not
    /// succeed in the time it had. Dropped unlogged, a trial that never ends
    /// within the strategy's `train` commitment (a carry longer than `commit_max_s`)
    /// would never count: its list would stay "untried" (interest 2, `interest`) and
    /// take every training period while the lists it crowds out never mature.
    fn interrupt_trial(&mut self) {
        if let Some(r) = self
            .running
            .as_mut()
            .filter(|r| r.training && !r.finished())
        {
            r.status = SkillStatus::FAILURE;
            crate::skills::log_trial(r, &mut self.k);
        }
    }

    /// The ACTION INTERPRETER starts the commanded action (at the step of its suspension,
    /// if it resumes one).
    fn start_commanded(
        &mut self,
        cmd: &SkillCommand,
        def: &ActionDef,
        values: &BTreeMap<(String, String), f64>,
        tick: u64,
    ) -> Option<RunningAction> {
        match RunningAction::start(
            &cmd.skill_id,
            def,
            &cmd.targets,
            values,
            &self.cfg,
            tick,
            false,
            cmd.command_id,
        ) {
            Ok(mut r) => {
                if let Some(step) =
                    self.commands
                        .resume_step(&cmd.skill_id, &cmd.targets, tick, &self.cfg)
                {
                    r.resume_at(step, values, &self.cfg, tick);
                }
                Some(r)
            }
            Err(e) => {
                self.warnings
                    .push(format!("command {}: {e}", cmd.command_id));
                None
            }
        }
    }

    /// Phase 6: the tick's messages; the catalog when it is due.
    fn output(
        &mut self,
        perception: &Perception,
        effort: Vec<f64>,
        status: SkillStatus,
    ) -> AmafOutput {
        let catalog = if self.catalog_due {
            self.catalog_due = false;
            if self.k.catalog_version == 0 {
                self.k.catalog_version = 1;
            }
            Some(self.catalog())
        } else {
            None
        };
        let mut status = status;
        status.catalog_version = self.k.catalog_version;
        status.stamp = perception.stamp;
        status.tick = perception.tick;
        AmafOutput {
            effort: MotorEffort {
                stamp: perception.stamp,
                tick: perception.tick,
                effort,
            },
            status,
            catalog,
        }
    }

    /// Runs the learning modules once (normally every `learning.interval_ticks`).
    pub fn learn(&mut self) {
        if learner::pass_inline(
            Fits {
                fit: true,
                full: true,
            },
            &mut self.k,
            &self.cfg,
        ) {
            self.catalog_due = true;
        }
    }

    /// Fig. 16: the output the ERROR MINIMIZER chooses for `action_id` on `target` at
    /// every (angle, distance) of a grid, with the robot at rest (context properties at
    /// zero), predicting `search.horizon_ticks` ahead (1 = the paper's "next value"). Returns rows
    /// by distance, columns by angle.
    pub fn output_map(
        &self,
        action_id: &str,
        target: &str,
        angles_rad: &[f64],
        distances_m: &[f64],
        horizon_ticks: usize,
        budget_evals: u64,
    ) -> Result<Vec<Vec<Vec<f64>>>, AmafError> {
        let def = self
            .k
            .actions
            .actions
            .get(action_id)
            .map(|a| a.def.clone())
            .ok_or_else(|| AmafError::Query(format!("unknown action `{action_id}`")))?;
        if self.k.registry.get(target, "angle").is_none()
            || self.k.registry.get(target, "distance").is_none()
        {
            return Err(AmafError::Query(format!(
                "target `{target}` has no perceived angle and distance"
            )));
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.cfg.seed ^ 0x16);
        let targets = vec![target.to_string()];
        let mut rows = Vec::new();
        for &d in distances_m {
            let mut row = Vec::new();
            for &a in angles_rad {
                let mut values: BTreeMap<(String, String), f64> = BTreeMap::new();
                for c in &self.cfg.perception.context_objects {
                    for k in self.k.registry.keys_of(c) {
                        if let Some((o, p)) = self.k.registry.key(k) {
                            values.insert((o.to_string(), p.to_string()), 0.0);
                        }
                    }
                }
                values.insert((target.to_string(), "angle".to_string()), a);
                values.insert((target.to_string(), "distance".to_string()), d);
                let r = RunningAction::start(
                    action_id, &def, &targets, &values, &self.cfg, 0, false, 0,
                )
                .map_err(|e| AmafError::Query(e.to_string()))?;
                let now: BTreeMap<KeyId, f64> = values
                    .iter()
                    .filter_map(|((o, p), v)| self.k.registry.get(o, p).map(|k| (k, *v)))
                    .collect();
                let step = &r.steps[0];
                let u = match Objective::new(
                    step,
                    step.coefficients(r.progress),
                    &targets,
                    &self.k.registry,
                    &self.k.prediction,
                    &now,
                    r.initial.clone(),
                    crate::minimizer::ObjectiveSettings::of(&self.cfg),
                    horizon_ticks,
                    self.cfg.dof,
                ) {
                    Some(obj) => {
                        minimize(
                            &obj,
                            &[vec![0.0; self.cfg.dof]],
                            Budget::Evaluations(budget_evals),
                            &mut rng,
                        )
                        .output
                    }
                    None => {
                        return Err(AmafError::Query(format!(
                            "no prediction model for `{action_id}` on `{target}`"
                        )))
                    }
                };
                row.push(u);
            }
            rows.push(row);
        }
        Ok(rows)
    }

    /// Saves the knowledge to `path` (atomic: temporary file + rename). Call
    /// [`AmafCore::wait_learning`] first if a background learning pass may be running, or
    /// the log's transitions and decisions are missing from the file.
    pub fn save(&self, path: &Path) -> Result<(), AmafError> {
        crate::persist::save(path, &self.cfg, &self.k)?;
        Ok(())
    }

    /// Restores the knowledge from `path` (with the complex-action templates of
    /// `curriculum.complex_templates`: they are not in the file); `Ok(false)` if there is
    /// no such file.
    /// A corrupt or incompatible file gives an error naming it (and is left untouched).
    pub fn restore(&mut self, path: &Path) -> Result<bool, AmafError> {
        match crate::persist::load(path, &self.cfg)? {
            Some(mut k) => {
                // the templates are configuration, not persisted
                k.actions
                    .set_templates(TemplateSet::of(&self.cfg.curriculum.complex_templates));
                self.set_knowledge(k);
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Whether a periodic save is due after the tick just processed.
    pub fn persist_due(&self) -> bool {
        self.cfg
            .persistence
            .interval_ticks
            .is_some_and(|i| self.k.age_ticks > 0 && self.k.age_ticks.is_multiple_of(i))
    }
}

#[cfg(test)]
impl AmafCore {
    /// The running action (tests of the modules).
    pub(crate) fn running_action(&self) -> Option<&RunningAction> {
        self.running.as_ref()
    }

    /// The knowledge, to set up a test.
    pub(crate) fn knowledge_mut(&mut self) -> &mut Knowledge {
        &mut self.k
    }

    /// The learning modules' scheduler (tests of the learner).
    pub(crate) fn learner_mut(&mut self) -> &mut Learner {
        &mut self.learner
    }
}

/// A one-object world to run the core in (the unit tests of the modules).
#[cfg(test)]
pub(crate) mod testing {
    use super::*;
    use eslas_msgs::PerceptionTuple;

    /// A one-object world: x' = x + 0.2 * m0 / 100 (bounded), the tick loop of the CTF tests
    /// without the simulator.
    pub(crate) fn step_world(x: f64, u: &[f64]) -> f64 {
        (x + 0.2 * u[0] / 100.0).clamp(-3.0, 3.0)
    }

    /// The perception of the one-object world at `tick`.
    pub(crate) fn perception(tick: u64, x: f64) -> Perception {
        Perception {
            tick,
            tuples: vec![PerceptionTuple::new("o", "x", x)],
            ..Default::default()
        }
    }

    /// A small configuration for the one-object world.
    pub(crate) fn config(lockstep: bool) -> AmafConfig {
        let mut c = AmafConfig {
            lockstep,
            seed: 3,
            ..AmafConfig::default()
        };
        c.exploration.duration_ticks = 10_000;
        c.learning.interval_ticks = 250;
        c.models.min_fit_samples = 100;
        c.models.rbf_centers = 16;
        c
    }

    /// Runs `ticks` ticks from `start` (tick numbers and world state carried in `x`).
    pub(crate) fn run(core: &mut AmafCore, x: &mut f64, start: u64, ticks: u64) -> Vec<Vec<f64>> {
        let mut efforts = Vec::new();
        for t in start..start + ticks {
            let cmd = (t == 0).then(|| SkillCommand {
                command_id: 1,
                skill_id: SkillCommand::TRAIN.to_string(),
                ..Default::default()
            });
            let out = core.process(&perception(t, *x), cmd.as_ref());
            assert_eq!(out.effort.tick, t);
            *x = step_world(*x, &out.effort.effort);
            efforts.push(out.effort.effort);
        }
        efforts
    }
}
