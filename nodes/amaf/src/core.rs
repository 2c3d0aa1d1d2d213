//! [`AmafCore`]: the AMAF skill layer as a deterministic library core (paper III-C, IV):
//! Perception (+ SkillCommand) in, MotorEffort + SkillStatus (+ SkillCatalog) out.
//!
//! Per tick: the performing modules act (ACTION INTERPRETER -> ERROR MINIMIZER, seeded or
//! replaced by the BEHAVIOR EXECUTOR; or random exploration) and write to the CENTRAL LOG;
//! every `learn_interval_ticks` (a schedule: [`AmafConfig::learn_interval_at`]) the learning
//! modules (PREDICTION MODEL MANAGER, BEHAVIOR MODEL MANAGER, ACTION MANAGER) read the log:
//! inline in lockstep mode (deterministic), and with the model fitting on a worker thread
//! in free-running mode ([`AmafCore::set_background_learning`]).

use crate::action::ActionDef;
use crate::behavior::{BehaviorKey, BehaviorModelManager};
use crate::config::{AmafConfig, ConfigError, SkillSource};
use crate::handcrafted;
use crate::interpreter::RunningAction;
use crate::log::{CentralLog, Decision, KeyId, KeyRegistry, Transition, TrialRecord};
use crate::manager::ActionManager;
use crate::minimizer::{minimize, Budget, Objective};
use crate::prediction::PredictionModelManager;
use eslas_msgs::builtin_interfaces::Time;
use eslas_msgs::{MotorEffort, Perception, SkillCatalog, SkillCommand, SkillStatus};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

/// Errors of the core.
#[derive(Debug, Error)]
pub enum AmafError {
    /// Invalid configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Persistence failed.
    #[error(transparent)]
    Persist(#[from] crate::persist::PersistError),
    /// Unknown action or target for a diagnostic query.
    #[error("amaf: {0}")]
    Query(String),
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

/// A searched output that later decisions of the same step may keep without a search
/// (`AmafConfig::decision_hold_ticks`).
#[derive(Debug, Clone, PartialEq)]
struct Hold {
    /// The running action it was searched for: id, targets, start tick and step.
    action_id: String,
    targets: Vec<String>,
    start_tick: u64,
    step: usize,
    /// Tick of the search.
    searched_tick: u64,
    /// The output.
    output: Vec<f64>,
}

impl Hold {
    /// Whether it was searched for the same step of the same run of `r`.
    fn is_for(&self, r: &RunningAction) -> bool {
        self.start_tick == r.start_tick
            && self.step == r.step
            && self.action_id == r.action_id
            && self.targets == r.targets
    }
}

/// Decision counters (for benchmarks and reports).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DecisionStats {
    /// ERROR MINIMIZER decisions.
    pub decisions: u64,
    /// Of which served by the behaviour model without a search.
    pub served_by_behavior: u64,
    /// Of which kept the previous search's output (`decision_hold_ticks`).
    pub held: u64,
    /// Model evaluations in total.
    pub evaluations: u64,
    /// Ticks with a random exploration output.
    pub exploration_ticks: u64,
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

#[derive(Debug, Clone, PartialEq)]
enum Mode {
    Train {
        command_id: u64,
    },
    Execute {
        command_id: u64,
        skill_id: String,
        targets: Vec<String>,
        deadline_s: f64,
    },
}

/// Outputs of the running action that did not have their predicted effect (walls are
/// not perceived: a pinned robot's models predict motion that does not happen). Each
/// decision records (output, current error, predicted error); when the last
/// `ineffective_window_ticks` outputs stayed within half the radius of their mean, the
/// decisions predicted a decrease of the error of at least 5 % and less than a quarter of
/// it (pro rata the horizon) happened, the mean output is blocked for the rest of the
/// step ([`crate::minimizer::Objective::with_blocked`]; at most 8, oldest dropped).
#[derive(Debug, Clone, Default)]
struct IneffectiveOutputs {
    /// (action, start tick, command, step) the record belongs to.
    key: Option<(String, u64, u64, usize)>,
    window: std::collections::VecDeque<(Vec<f64>, f64, f64)>,
    blocked: Vec<Vec<f64>>,
}

impl IneffectiveOutputs {
    fn follow(&mut self, r: &RunningAction) {
        let key = (r.action_id.clone(), r.start_tick, r.command_id, r.step);
        if self.key.as_ref() != Some(&key) {
            *self = Self {
                key: Some(key),
                ..Default::default()
            };
        }
    }

    fn record(&mut self, u: &[f64], current: f64, predicted: f64, cfg: &AmafConfig) {
        let w = cfg.ineffective_window_ticks as usize;
        if w == 0 || !current.is_finite() || !predicted.is_finite() {
            return;
        }
        self.window.push_back((u.to_vec(), current, predicted));
        while self.window.len() > w + 1 {
            self.window.pop_front();
        }
        if self.window.len() <= w {
            return;
        }
        let n = self.window.len() as f64;
        let mut mean = vec![0.0; u.len()];
        for (v, _, _) in &self.window {
            for (m, x) in mean.iter_mut().zip(v) {
                *m += x / n;
            }
        }
        let dist = |a: &[f64], b: &[f64]| -> f64 {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y) * (x - y))
                .sum::<f64>()
                .sqrt()
        };
        let held = self
            .window
            .iter()
            .all(|(v, _, _)| dist(v, &mean) <= 0.5 * cfg.ineffective_radius);
        let (e0, p0) = (self.window[0].1, self.window[0].2);
        let e1 = self.window[w].1;
        let share = (w as f64 / cfg.horizon_ticks.max(1) as f64).min(1.0);
        let predicted_decrease = (e0 - p0) * share;
        if held && predicted_decrease > 0.05 * e0 && e0 - e1 < 0.25 * predicted_decrease {
            self.blocked.push(mean);
            if self.blocked.len() > 8 {
                self.blocked.remove(0);
            }
            self.window.clear();
        }
    }
}

/// The AMAF core.
pub struct AmafCore {
    cfg: AmafConfig,
    rng: ChaCha8Rng,
    k: Knowledge,
    mode: Mode,
    running: Option<RunningAction>,
    /// A commanded complex action another command replaced before it finished:
    /// (action id, targets, step reached, tick) (`resume_window_ticks`).
    suspended: Option<(String, Vec<String>, usize, u64)>,
    last_command_id: u64,
    explore: Option<(u64, Vec<f64>)>,
    prev: Option<(u64, Vec<Option<f64>>, Vec<f64>)>,
    last_output: Vec<f64>,
    /// The last search's output while it may be held (`decision_hold_ticks`).
    hold: Option<Hold>,
    ineffective: IneffectiveOutputs,
    catalog_due: bool,
    budget_mode: BudgetMode,
    warnings: Vec<String>,
    stats: DecisionStats,
    last_stamp: Time,
    handcrafted_status: u8,
    hc_start_tick: u64,
    hc: handcrafted::Controller,
    background_learning: bool,
    /// When the current `process` call started (wall-time budget only).
    tick_started: Option<std::time::Instant>,
    learner: Option<BackgroundPass>,
    passes_adopted: u64,
    #[cfg(test)]
    learner_gate: Option<std::sync::mpsc::Receiver<()>>,
}

/// What a background learning pass fits (the expensive part of IV-H's learning modules).
struct LearnedModels {
    prediction: PredictionModelManager,
    behavior: BehaviorModelManager,
    /// The log's transitions and decisions the pass read (moved to the worker, handed back).
    log: CentralLog,
}

/// A learning pass running on a worker thread over a snapshot of the CENTRAL LOG.
struct BackgroundPass {
    handle: std::thread::JoinHandle<Option<LearnedModels>>,
}

impl AmafCore {
    /// A fresh core (no knowledge: AMAF starts with random exploration).
    pub fn new(cfg: AmafConfig) -> Result<Self, AmafError> {
        cfg.validate()?;
        let budget_mode = if cfg.lockstep {
            BudgetMode::Evaluations
        } else {
            BudgetMode::WallTime
        };
        Ok(Self {
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            k: Knowledge {
                log: CentralLog::new(cfg.transition_window, 4000),
                ..Default::default()
            },
            mode: Mode::Train { command_id: 0 },
            running: None,
            suspended: None,
            last_command_id: 0,
            explore: None,
            prev: None,
            last_output: vec![0.0; cfg.dof],
            hold: None,
            ineffective: IneffectiveOutputs::default(),
            catalog_due: true,
            budget_mode,
            warnings: Vec::new(),
            stats: DecisionStats::default(),
            last_stamp: Time::default(),
            handcrafted_status: SkillStatus::STARTING,
            hc_start_tick: 0,
            hc: handcrafted::Controller::new(),
            background_learning: !cfg.lockstep,
            tick_started: None,
            learner: None,
            passes_adopted: 0,
            #[cfg(test)]
            learner_gate: None,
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
        if let Some(pass) = self.learner.take() {
            let _ = pass.handle.join();
        }
        k.registry.rebuild();
        k.log.transition_window = self.cfg.transition_window;
        self.k = k;
        self.catalog_due = true;
    }

    /// Chooses how the ERROR MINIMIZER budget is counted (default: evaluations in
    /// lockstep mode, wall time otherwise).
    pub fn set_budget_mode(&mut self, m: BudgetMode) {
        self.budget_mode = m;
    }

    /// Chooses where the learning pass runs (default: on a worker thread in free-running
    /// mode, inline in lockstep mode). Inline, the PREDICTION MODEL MANAGER and BEHAVIOR
    /// MODEL MANAGER fit their models within the `process` call of every
    /// `learn_interval_ticks`-th tick, so a seed reproduces a run exactly. On a worker
    /// thread (IV-H; issue 6: "in free-running mode the learning modules may run on worker
    /// threads"), that tick only snapshots the log's transitions and decisions and starts the
    /// fit; `process` keeps answering with the current models and adopts the fitted ones at
    /// the first tick after the worker is done. The ACTION MANAGER (trial statistics,
    /// maturity: cheap) stays inline in both cases. A pass is not started while the
    /// previous one is still running.
    pub fn set_background_learning(&mut self, on: bool) {
        if !on {
            self.wait_learning();
        }
        self.background_learning = on;
    }

    /// Whether a background learning pass is running.
    pub fn learning_in_flight(&self) -> bool {
        self.learner.is_some()
    }

    /// Background learning passes whose models were adopted.
    pub fn learning_passes_adopted(&self) -> u64 {
        self.passes_adopted
    }

    /// Waits for a running background learning pass and adopts its models (e.g. before a
    /// final save). Returns whether there was one.
    pub fn wait_learning(&mut self) -> bool {
        match self.learner.take() {
            Some(pass) => {
                self.adopt(pass);
                true
            }
            None => false,
        }
    }

    fn adopt(&mut self, pass: BackgroundPass) {
        match pass.handle.join() {
            Ok(None) => self.warn("learning pass: the worker got no log; models kept".into()),
            Ok(Some(m)) => {
                self.k.prediction = m.prediction;
                self.k.behavior = m.behavior;
                // the log again: what the pass read, then what was logged meanwhile
                let mut log = m.log;
                for t in self.k.log.transitions.drain(..) {
                    log.push_transition(t);
                }
                for d in self.k.log.decisions.drain(..) {
                    log.push_decision(d);
                }
                self.k.log.transitions = log.transitions;
                self.k.log.decisions = log.decisions;
                for (module, ranking) in log.rankings {
                    self.k.log.rankings.insert(module, ranking);
                }
                self.passes_adopted += 1;
            }
            Err(_) => self.warn(
                "learning pass: the worker thread panicked; models kept, older log entries lost"
                    .into(),
            ),
        }
    }

    /// Adopts the models of a finished background pass (non-blocking).
    fn poll_learning(&mut self) {
        if self
            .learner
            .as_ref()
            .is_some_and(|p| p.handle.is_finished())
        {
            if let Some(pass) = self.learner.take() {
                self.adopt(pass);
            }
        }
    }

    /// Starts a background learning pass over a snapshot of the log (see
    /// [`AmafCore::set_background_learning`]) if `fit` (every model if `full`, else the
    /// best of each property: `PredictionModelManager::learn_with`); the ACTION MANAGER
    /// runs inline.
    fn learn_in_background(&mut self, fit: bool, full: bool) {
        self.k.actions.create_basic(&self.cfg, &self.k.registry);
        if self.k.actions.learn(&mut self.k.log, &self.cfg) {
            self.k.catalog_version = self.k.catalog_version.max(1) + 1;
            self.catalog_due = true;
        }
        if !fit || self.learner.is_some() {
            return;
        }
        // The worker takes the log's transitions and decisions (moved, not copied: the tick
        // stays short); the performing modules never read them, and the ones logged during
        // the pass are appended when it is adopted.
        let mut log = CentralLog::new(self.k.log.transition_window, self.k.log.decision_window);
        log.transitions = std::mem::take(&mut self.k.log.transitions);
        log.decisions = std::mem::take(&mut self.k.log.decisions);
        let work = LearnedModels {
            prediction: self.k.prediction.clone(),
            behavior: self.k.behavior.clone(),
            log,
        };
        // handed over through a slot, so that a failed spawn gives the log back
        let slot = std::sync::Arc::new(std::sync::Mutex::new(Some(work)));
        let theirs = std::sync::Arc::clone(&slot);
        let registry = self.k.registry.clone();
        let cfg = self.cfg.clone();
        #[cfg(test)]
        let gate = self.learner_gate.take();
        let spawned = std::thread::Builder::new()
            .name("amaf-learning".into())
            .spawn(move || {
                #[cfg(test)]
                if let Some(g) = gate {
                    let _ = g.recv();
                }
                let taken = theirs.lock().ok().and_then(|mut w| w.take());
                taken.map(|mut w| {
                    w.prediction
                        .learn_with(&mut w.log, &registry, &cfg, &|_| true, full);
                    w.behavior.learn(&mut w.log, &cfg);
                    w
                })
            });
        match spawned {
            Ok(handle) => self.learner = Some(BackgroundPass { handle }),
            Err(e) => {
                self.warn(format!(
                    "learning pass: no worker thread ({e}); learning inline"
                ));
                if let Some(w) = slot.lock().ok().and_then(|mut w| w.take()) {
                    self.k.log.transitions = w.log.transitions;
                    self.k.log.decisions = w.log.decisions;
                }
                self.fit_models(full);
            }
        }
    }

    /// The running action's current step and step count, (0-based step, steps), or None
    /// when no action runs (diagnostics: `examples/ctf_trace`).
    pub fn running_step(&self) -> Option<(usize, usize)> {
        self.running.as_ref().map(|r| (r.step, r.steps.len()))
    }

    /// Decision counters.
    pub fn stats(&self) -> DecisionStats {
        self.stats
    }

    /// Warnings about ignored input since the last call (each is also logged).
    pub fn take_warnings(&mut self) -> Vec<String> {
        std::mem::take(&mut self.warnings)
    }

    /// The current SkillCatalog.
    pub fn catalog(&self) -> SkillCatalog {
        let skills = match self.cfg.skills {
            SkillSource::Learned => self.k.actions.catalog(),
            SkillSource::Handcrafted => handcrafted::definitions(&self.cfg),
        };
        SkillCatalog {
            stamp: self.last_stamp,
            version: self.k.catalog_version.max(1),
            skills,
        }
    }

    fn warn(&mut self, msg: String) {
        tracing::warn!("{msg}");
        self.warnings.push(msg);
        if self.warnings.len() > 1000 {
            self.warnings.remove(0);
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
        // the wall-time deadline counts from the tick's arrival: setup before the search
        // (sanitising, the objective) is inside it
        self.tick_started =
            (self.budget_mode == BudgetMode::WallTime).then(std::time::Instant::now);
        let tick = perception.tick;
        self.last_stamp = perception.stamp;
        // 1. sanitise the perception
        let mut values: BTreeMap<(String, String), f64> = BTreeMap::new();
        let mut bad = Vec::new();
        for t in &perception.tuples {
            if !t.value.is_finite() {
                bad.push(format!(
                    "perception tick {tick}: ignored non-finite {}.{} = {}",
                    t.object_id, t.property_id, t.value
                ));
                continue;
            }
            if (!self.cfg.objects.is_empty() && !self.cfg.objects.contains(&t.object_id))
                || (!self.cfg.properties.is_empty()
                    && !self.cfg.properties.contains(&t.property_id))
            {
                continue;
            }
            values.insert((t.object_id.clone(), t.property_id.clone()), t.value);
        }
        for b in bad {
            self.warn(b);
        }
        for (o, p) in values.keys() {
            self.k.registry.intern(o, p);
        }
        let mut by_key: Vec<Option<f64>> = vec![None; self.k.registry.len()];
        for ((o, p), v) in &values {
            if let Some(k) = self.k.registry.get(o, p) {
                by_key[k] = Some(*v);
            }
        }
        // 2. log the transition of the previous output
        if let Some((pt, before, out)) = self.prev.take() {
            if tick == pt + 1 && self.cfg.skills == SkillSource::Learned {
                self.k.log.push_transition(Transition {
                    tick: pt,
                    before,
                    output: out,
                    after: by_key.clone(),
                });
            }
        }
        // 3. a new command
        if let Some(cmd) = command {
            if cmd.command_id != self.last_command_id {
                self.last_command_id = cmd.command_id;
                self.accept_command(cmd, &values, tick);
            }
        }
        // 4. act (with the models of a background learning pass, once it is done)
        if self.learner.is_some() {
            self.poll_learning();
        }
        let (effort, status) = match self.cfg.skills {
            SkillSource::Learned => self.act_learned(&values, tick),
            SkillSource::Handcrafted => self.act_handcrafted(&values, tick),
        };
        // 5. learn: the ACTION MANAGER every `learn_interval_ticks`, the model fits on the
        // schedule (`AmafConfig::learn_interval_at`, a multiple of it); inline, or the fits
        // on a worker thread in free-running mode
        if self.cfg.skills == SkillSource::Learned {
            self.k.age_ticks += 1;
            let age = self.k.age_ticks;
            if age.is_multiple_of(self.cfg.learn_interval_ticks.max(1)) {
                let interval = self.cfg.learn_interval_at(age);
                let fit = age.is_multiple_of(interval);
                let full = age.is_multiple_of(interval.saturating_mul(self.cfg.learn_full_every));
                if self.background_learning {
                    self.learn_in_background(fit, full);
                } else {
                    self.learn_pass(fit, full);
                }
            }
        }
        self.prev = Some((tick, by_key, effort.clone()));
        self.last_output.clone_from(&effort);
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
        status.tick = tick;
        AmafOutput {
            effort: MotorEffort {
                stamp: perception.stamp,
                tick,
                effort,
            },
            status,
            catalog,
        }
    }

    fn accept_command(
        &mut self,
        cmd: &SkillCommand,
        values: &BTreeMap<(String, String), f64>,
        tick: u64,
    ) {
        let deadline_s = if cmd.deadline_s.is_finite() && cmd.deadline_s >= 0.0 {
            if cmd.deadline_s == 0.0 {
                self.cfg.default_deadline_s
            } else {
                cmd.deadline_s
            }
        } else {
            self.warn(format!(
                "command {}: ignored invalid deadline_s {}",
                cmd.command_id, cmd.deadline_s
            ));
            self.cfg.default_deadline_s
        };
        if cmd.skill_id == SkillCommand::TRAIN {
            self.mode = Mode::Train {
                command_id: cmd.command_id,
            };
            self.suspend_running(tick);
            if self.running.as_ref().is_some_and(|r| !r.training) {
                self.running = None;
            }
            return;
        }
        let def: Option<ActionDef> = match self.cfg.skills {
            SkillSource::Learned => self
                .k
                .actions
                .actions
                .get(&cmd.skill_id)
                .filter(|a| a.mature)
                .map(|a| a.def.clone()),
            SkillSource::Handcrafted => handcrafted::definitions(&self.cfg)
                .iter()
                .find(|d| d.id == cmd.skill_id)
                .and_then(|d| ActionDef::from_definition(d, 1.0).ok()),
        };
        let Some(def) = def else {
            self.warn(format!(
                "command {}: ignored unknown skill id `{}`",
                cmd.command_id, cmd.skill_id
            ));
            return;
        };
        if cmd.targets.len() != def.targets() {
            self.warn(format!(
                "command {}: ignored, skill `{}` takes {} target(s), got {}",
                cmd.command_id,
                cmd.skill_id,
                def.targets(),
                cmd.targets.len()
            ));
            return;
        }
        let objects = self.k.registry.objects();
        if let Some(t) = cmd.targets.iter().find(|t| !objects.contains(t)) {
            self.warn(format!(
                "command {}: ignored unknown target `{t}`",
                cmd.command_id
            ));
            return;
        }
        self.interrupt_trial();
        self.suspend_running(tick);
        self.mode = Mode::Execute {
            command_id: cmd.command_id,
            skill_id: cmd.skill_id.clone(),
            targets: cmd.targets.clone(),
            deadline_s,
        };
        self.handcrafted_status = SkillStatus::STARTING;
        self.hc_start_tick = tick;
        self.hc.reset();
        self.explore = None;
        self.running = match RunningAction::start(
            &cmd.skill_id,
            &def,
            &cmd.targets,
            values,
            &self.cfg,
            tick,
            false,
            cmd.command_id,
        ) {
            Ok(mut r) => {
                if let Some(step) = self.resume_step(&cmd.skill_id, &cmd.targets, tick) {
                    r.resume_at(step, values, &self.cfg, tick);
                }
                Some(r)
            }
            Err(e) => {
                self.warn(format!("command {}: {e}", cmd.command_id));
                None
            }
        };
    }

    /// Remembers the running commanded action if a new command replaces it past its
    /// first step, unfinished (`resume_window_ticks` > 0).
    fn suspend_running(&mut self, tick: u64) {
        if self.cfg.resume_window_ticks == 0 {
            return;
        }
        if let Some(r) = self
            .running
            .as_ref()
            .filter(|r| !r.training && !r.finished() && r.step > 0)
        {
            self.suspended = Some((r.action_id.clone(), r.targets.clone(), r.step, tick));
        }
    }

    /// The step a new command of `id` on `targets` resumes at: that of the suspended
    /// action if it is the same (id and targets) and was suspended at most
    /// `resume_window_ticks` ago. A resumed or expired suspension is dropped; one that
    /// the command does not match is kept for a later command (the strategy may issue
    /// short skills in between).
    fn resume_step(&mut self, id: &str, targets: &[String], tick: u64) -> Option<usize> {
        let (sid, st, step, at) = self.suspended.as_ref()?;
        if tick.saturating_sub(*at) > self.cfg.resume_window_ticks {
            self.suspended = None;
            return None;
        }
        if sid != id || st.as_slice() != targets {
            return None;
        }
        let step = *step;
        self.suspended = None;
        Some(step)
    }

    fn random_output(&mut self) -> Vec<f64> {
        (0..self.cfg.dof)
            .map(|_| self.rng.random_range(-100.0..=100.0))
            .collect()
    }

    fn exploring(&mut self, tick: u64) -> Vec<f64> {
        match &self.explore {
            Some((until, u)) if tick < *until => u.clone(),
            _ => {
                let u = self.random_output();
                self.explore = Some((tick + self.cfg.explore_hold_ticks, u.clone()));
                u
            }
        }
    }

    /// A training trial cut short by a skill command counts as a failed trial: it did not
    /// reach its goal in the time it had. Dropped unlogged, a trial that never ends
    /// within the strategy's `train` commitment (a carry longer than `commit_max_s`)
    /// would never count: its list would stay "untried" (interest 2, `interest`) and
    /// take every training period while the lists it crowds out (seed 9: the approach
    /// way's `decrease_distance` at 5 of the 6 trials maturity needs) never mature.
    fn interrupt_trial(&mut self) {
        if let Some(r) = self
            .running
            .as_mut()
            .filter(|r| r.training && !r.finished())
        {
            r.status = SkillStatus::FAILURE;
            self.log_trial();
        }
    }

    fn log_trial(&mut self) {
        if let Some(r) = &mut self.running {
            if r.finished() && !r.logged {
                r.logged = true;
                let rec = TrialRecord {
                    start_tick: r.start_tick,
                    end_tick: self.prev.as_ref().map(|p| p.0 + 1).unwrap_or(r.start_tick),
                    action_id: r.action_id.clone(),
                    targets: r.targets.clone(),
                    success: r.status == SkillStatus::SUCCESS,
                    initial_error: r.initial_error,
                    training: r.training,
                };
                self.k.log.push_trial(rec);
            }
        }
    }

    fn act_learned(
        &mut self,
        values: &BTreeMap<(String, String), f64>,
        tick: u64,
    ) -> (Vec<f64>, SkillStatus) {
        match self.mode.clone() {
            Mode::Execute {
                command_id,
                skill_id,
                targets,
                deadline_s,
            } => {
                let Some(mut r) = self.running.take() else {
                    let status = SkillStatus {
                        command_id,
                        skill_id,
                        targets,
                        status: SkillStatus::FAILURE,
                        ..Default::default()
                    };
                    return (vec![0.0; self.cfg.dof], status);
                };
                if tick > r.start_tick {
                    r.update(values, &self.cfg, tick);
                }
                let u = self.decide(&r, values, tick, deadline_s);
                self.running = Some(r);
                self.log_trial();
                let r = self
                    .running
                    .as_ref()
                    .map(|r| (r.status, r.progress, r.error))
                    .unwrap_or_default();
                (
                    u,
                    SkillStatus {
                        command_id,
                        skill_id,
                        targets,
                        status: r.0,
                        progress: r.1,
                        error: r.2,
                        ..Default::default()
                    },
                )
            }
            Mode::Train { command_id } => {
                // a trial that ended at the previous tick (its final status was reported)
                if self.running.as_ref().is_some_and(|r| r.finished()) {
                    self.running = None;
                    if self.rng.random::<f64>() < self.cfg.explore_probability {
                        let u = self.random_output();
                        self.explore = Some((tick + self.cfg.explore_hold_ticks, u));
                    }
                }
                if let Some(mut r) = self.running.take() {
                    if tick > r.start_tick {
                        r.update(values, &self.cfg, tick);
                    }
                    self.running = Some(r);
                    self.log_trial();
                }
                let exploring = self
                    .explore
                    .as_ref()
                    .is_some_and(|(until, _)| tick < *until);
                if self.running.is_none() && !exploring {
                    let ready =
                        self.k.age_ticks >= self.cfg.explore_ticks && !self.k.prediction.is_empty();
                    if ready {
                        self.running = self.choose_trial(values, tick, command_id);
                    }
                }
                if let Some(r) = self.running.clone() {
                    let u = self.decide(&r, values, tick, self.cfg.default_deadline_s);
                    let status = SkillStatus {
                        command_id,
                        skill_id: r.action_id.clone(),
                        targets: r.targets.clone(),
                        status: r.status,
                        progress: r.progress,
                        error: r.error,
                        ..Default::default()
                    };
                    (u, status)
                } else {
                    self.stats.exploration_ticks += 1;
                    let u = self.exploring(tick);
                    let status = SkillStatus {
                        command_id,
                        skill_id: SkillCommand::TRAIN.to_string(),
                        status: SkillStatus::EXECUTION,
                        ..Default::default()
                    };
                    (u, status)
                }
            }
        }
    }

    /// ACTION INTERPRETER in the training modality: the most interesting (action, targets)
    /// by the ACTION MANAGER's ranking, among those whose first step is not already at
    /// success. A complex list whose first step holds (the robot already at the goal or at
    /// the puck) is left out too, though its later steps do not hold: judging it by all its
    /// steps was measured and is slower (nodes/experiment/README.md, "Where the late time
    /// comes from").
    fn choose_trial(
        &mut self,
        values: &BTreeMap<(String, String), f64>,
        tick: u64,
        command_id: u64,
    ) -> Option<RunningAction> {
        let mut best: Option<(f64, RunningAction)> = None;
        let ids: Vec<String> = self.k.actions.actions.keys().cloned().collect();
        for id in ids {
            let Some(def) = self.k.actions.actions.get(&id).map(|a| a.def.clone()) else {
                continue;
            };
            for targets in self.k.actions.applicable_targets(&id, &self.k.registry) {
                let Ok(r) = RunningAction::start(
                    &id, &def, &targets, values, &self.cfg, tick, true, command_id,
                ) else {
                    continue;
                };
                if r.progress >= 1.0 || !r.initial_error.is_finite() {
                    continue;
                }
                let score = self.k.actions.interest(&id, &targets, &self.cfg)
                    + self.rng.random_range(0.0..0.05);
                if best.as_ref().is_none_or(|(s, _)| score > *s) {
                    best = Some((score, r));
                }
            }
        }
        best.map(|(_, r)| r)
    }

    fn behavior_inputs(
        &self,
        r: &RunningAction,
        now: &BTreeMap<KeyId, f64>,
    ) -> (BehaviorKey, Vec<f64>) {
        let mut sig = Vec::new();
        let mut inputs = Vec::new();
        for t in &r.targets {
            for k in self.k.registry.keys_of(t) {
                if let Some(v) = now.get(&k) {
                    inputs.push(*v);
                    if let Some((_, p)) = self.k.registry.key(k) {
                        sig.push(p.to_string());
                    }
                }
            }
        }
        let key = BehaviorKey {
            action_id: r.action_id.clone(),
            step: r.step,
            targets: r.targets.clone(),
            inputs: sig,
        };
        (key, inputs)
    }

    /// ERROR MINIMIZER (with the BEHAVIOR EXECUTOR) for the running action's current step.
    fn decide(
        &mut self,
        r: &RunningAction,
        values: &BTreeMap<(String, String), f64>,
        tick: u64,
        deadline_s: f64,
    ) -> Vec<f64> {
        let now: BTreeMap<KeyId, f64> = values
            .iter()
            .filter_map(|((o, p), v)| self.k.registry.get(o, p).map(|k| (k, *v)))
            .collect();
        let Some(step) = r.steps.get(r.step) else {
            return vec![0.0; self.cfg.dof];
        };
        let coefficients = step.coefficients(r.progress);
        let Some(obj) = Objective::new(
            step,
            coefficients,
            &r.targets,
            &self.k.registry,
            &self.k.prediction,
            &now,
            r.initial.clone(),
            self.cfg.angular_properties.clone(),
            self.cfg.horizon_ticks,
            self.cfg.dof,
        )
        .map(|o| {
            self.ineffective.follow(r);
            o.with_switch_penalty(&self.last_output, self.cfg.switch_penalty)
                .with_blocked(&self.ineffective.blocked, self.cfg.ineffective_radius)
        }) else {
            // nothing predictable yet: keep exploring
            self.stats.exploration_ticks += 1;
            return self.exploring(tick);
        };
        // every 10th decision (counted before this one) validates a trusted behaviour model
        let validate = self
            .stats
            .decisions
            .is_multiple_of(self.cfg.behavior_validate_every);
        self.stats.decisions += 1;
        // hold the last search's output for `decision_hold_ticks` ticks of the same step
        // (unless it became ineffective); its predicted error at this perception (one
        // candidate) feeds the ineffective-output check as a search's would
        if let Some(h) = self.hold.as_ref().filter(|h| {
            h.is_for(r)
                && tick > h.searched_tick
                && tick - h.searched_tick <= self.cfg.decision_hold_ticks
                && !obj.is_blocked(&h.output)
        }) {
            let mut ev = 0;
            let e = obj.evaluate(&h.output, &mut ev);
            self.stats.evaluations += ev;
            if e.is_finite() {
                let u = h.output.clone();
                self.stats.held += 1;
                self.ineffective
                    .record(&u, obj.current_error(), e, &self.cfg);
                return u;
            }
        }
        self.hold = None;
        let (bkey, inputs) = self.behavior_inputs(r, &now);
        let budget = match self.budget_mode {
            BudgetMode::Evaluations => Budget::Evaluations(
                ((self.cfg.search_budget_evals as f64) * deadline_s / self.cfg.default_deadline_s)
                    .round()
                    .max(1.0) as u64,
            ),
            BudgetMode::WallTime => Budget::WallTime(
                self.tick_started.unwrap_or_else(std::time::Instant::now)
                    + std::time::Duration::from_secs_f64(deadline_s),
            ),
        };
        let proposal = self.k.behavior.propose(&bkey, &inputs);
        let trusted = self.k.behavior.trusted(&bkey, &self.cfg);
        let serve = proposal.is_some() && trusted && !validate;
        let (u, err, full, berr) = match (serve, proposal) {
            (true, Some(p)) if !obj.is_blocked(&p) => {
                let mut ev = 0;
                let e = obj.evaluate(&p, &mut ev);
                self.stats.evaluations += ev;
                self.stats.served_by_behavior += 1;
                (p, e, false, Some(e))
            }
            (_, proposal) => {
                let mut seeds = Vec::new();
                if let Some(p) = &proposal {
                    seeds.push(p.clone());
                }
                seeds.push(self.last_output.clone());
                let res = minimize(&obj, &seeds, budget, &mut self.rng);
                self.stats.evaluations += res.evaluations;
                let berr = proposal
                    .as_ref()
                    .and_then(|_| res.seed_errors.first().copied());
                (res.output, res.error, true, berr)
            }
        };
        if full
            && self.cfg.decision_hold_ticks > 0
            && self.k.age_ticks >= self.cfg.decision_hold_after_ticks
            && err.is_finite()
        {
            self.hold = Some(Hold {
                action_id: r.action_id.clone(),
                targets: r.targets.clone(),
                start_tick: r.start_tick,
                step: r.step,
                searched_tick: tick,
                output: u.clone(),
            });
        }
        self.ineffective
            .record(&u, obj.current_error(), err, &self.cfg);
        if err.is_finite() && berr.is_none_or(f64::is_finite) {
            self.k.log.push_decision(Decision {
                tick,
                behavior_key: bkey,
                inputs,
                output: u.clone(),
                full_search: full,
                behavior_error: berr,
                best_error: err,
                current_error: obj.current_error(),
            });
        }
        u
    }

    fn act_handcrafted(
        &mut self,
        values: &BTreeMap<(String, String), f64>,
        tick: u64,
    ) -> (Vec<f64>, SkillStatus) {
        let Mode::Execute {
            command_id,
            skill_id,
            targets,
            ..
        } = self.mode.clone()
        else {
            let command_id = match self.mode {
                Mode::Train { command_id } => command_id,
                Mode::Execute { command_id, .. } => command_id,
            };
            self.stats.exploration_ticks += 1;
            let u = self.exploring(tick);
            let st = SkillStatus {
                command_id,
                skill_id: SkillCommand::TRAIN.to_string(),
                status: SkillStatus::EXECUTION,
                ..Default::default()
            };
            return (u, st);
        };
        let get = |i: usize, p: &str| {
            targets
                .get(i)
                .and_then(|o| values.get(&(o.clone(), p.to_string())).copied())
        };
        let mut u = vec![0.0; self.cfg.dof];
        let out = if skill_id == handcrafted::APPROACH_PUCK {
            match (get(0, "angle"), get(0, "distance")) {
                (Some(a), Some(d)) => Some(self.hc.approach(a, d, &self.cfg)),
                _ => None,
            }
        } else {
            match (
                get(0, "angle"),
                get(0, "distance"),
                get(1, "angle"),
                get(1, "distance"),
            ) {
                (Some(a), Some(d), Some(ga), Some(gd)) => {
                    Some(self.hc.push(a, d, ga, gd, &self.cfg))
                }
                _ => None,
            }
        };
        if let Some(o) = &out {
            let n = 2.min(self.cfg.dof);
            u[..n].copy_from_slice(&o.effort[..n]);
        }
        let ok = out.is_some_and(|o| o.outcome == handcrafted::Outcome::Success);
        let err = out.map_or(0.0, |o| o.error_m);
        let status = if tick == self.hc_start_tick {
            SkillStatus::STARTING
        } else if out.is_none_or(|o| o.outcome == handcrafted::Outcome::Failure)
            || self.handcrafted_status == SkillStatus::FAILURE
        {
            SkillStatus::FAILURE
        } else if ok || self.handcrafted_status == SkillStatus::SUCCESS {
            SkillStatus::SUCCESS
        } else {
            SkillStatus::EXECUTION
        };
        self.handcrafted_status = status;
        let progress = if ok { 1.0 } else { 0.0 };
        (
            u,
            SkillStatus {
                command_id,
                skill_id,
                targets,
                status,
                progress,
                error: err,
                ..Default::default()
            },
        )
    }

    /// Runs the learning modules once (normally every `learn_interval_ticks`).
    pub fn learn(&mut self) {
        self.learn_pass(true, true);
    }

    /// The PREDICTION and BEHAVIOR MODEL MANAGERs' fits, inline (every prediction model if
    /// `full`, else the best of each property: `PredictionModelManager::learn_with`).
    fn fit_models(&mut self, full: bool) {
        self.k.prediction.learn_with(
            &mut self.k.log,
            &self.k.registry,
            &self.cfg,
            &|_| true,
            full,
        );
        self.k.behavior.learn(&mut self.k.log, &self.cfg);
    }

    /// A learning pass: the ACTION MANAGER, and before it the PREDICTION and BEHAVIOR
    /// MODEL MANAGERs' fits if `fit` (every prediction model if `full`, else the best of
    /// each property: `PredictionModelManager::learn_with`).
    fn learn_pass(&mut self, fit: bool, full: bool) {
        self.k.actions.create_basic(&self.cfg, &self.k.registry);
        if fit {
            self.fit_models(full);
        }
        if self.k.actions.learn(&mut self.k.log, &self.cfg) {
            self.k.catalog_version = self.k.catalog_version.max(1) + 1;
            self.catalog_due = true;
        }
    }

    /// Fig. 16: the output the ERROR MINIMIZER chooses for `action_id` on `target` at
    /// every (angle, distance) of a grid, with the robot at rest (context properties at
    /// zero), predicting `horizon_ticks` ahead (1 = the paper's "next value"). Returns rows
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
                for c in &self.cfg.context_objects {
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
                    self.cfg.angular_properties.clone(),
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

    /// Restores the knowledge from `path`; `Ok(false)` if there is no such file.
    /// A corrupt or incompatible file gives an error naming it (and is left untouched).
    pub fn restore(&mut self, path: &Path) -> Result<bool, AmafError> {
        match crate::persist::load(path, &self.cfg)? {
            Some(k) => {
                self.set_knowledge(k);
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// Whether a periodic save is due after the tick just processed.
    pub fn persist_due(&self) -> bool {
        self.cfg.persist_interval_ticks > 0
            && self.k.age_ticks > 0
            && self
                .k
                .age_ticks
                .is_multiple_of(self.cfg.persist_interval_ticks)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::PerceptionTuple;

    /// A one-object world: x' = x + 0.2 * m0 / 100 (bounded), the tick loop of the CTF tests
    /// without the simulator.
    fn step_world(x: f64, u: &[f64]) -> f64 {
        (x + 0.2 * u[0] / 100.0).clamp(-3.0, 3.0)
    }

    fn perception(tick: u64, x: f64) -> Perception {
        Perception {
            tick,
            tuples: vec![PerceptionTuple::new("o", "x", x)],
            ..Default::default()
        }
    }

    fn config(lockstep: bool) -> AmafConfig {
        AmafConfig {
            lockstep,
            seed: 3,
            explore_ticks: 10_000,
            learn_interval_ticks: 250,
            model_min_samples: 100,
            rbf_centers: 16,
            ..AmafConfig::default()
        }
    }

    /// Runs `ticks` ticks from `start` (tick numbers and world state carried in `x`).
    fn run(core: &mut AmafCore, x: &mut f64, start: u64, ticks: u64) -> Vec<Vec<f64>> {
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

    /// A training trial cut short by a skill command is logged as a failed training trial
    /// (it counts towards maturity and interest), and an ignored command cuts nothing.
    #[test]
    fn a_training_trial_cut_by_a_command_counts_as_a_failure() {
        let mut core = AmafCore::new(AmafConfig {
            explore_ticks: 300,
            ..config(true)
        })
        .unwrap();
        let mut x = 0.5;
        let mut t = 0;
        // train until a trial runs
        while !core.running.as_ref().is_some_and(|r| r.training) {
            run(&mut core, &mut x, t, 1);
            t += 1;
            assert!(t < 3000, "no training trial started");
        }
        let (id, targets) = core
            .running
            .as_ref()
            .map(|r| (r.action_id.clone(), r.targets.clone()))
            .unwrap();
        let logged = core.k.log.trials.len();
        let mut command = |core: &mut AmafCore, command_id: u64, skill: &str, t: u64| {
            let cmd = SkillCommand {
                command_id,
                skill_id: skill.to_string(),
                targets: targets.clone(),
                ..Default::default()
            };
            let out = core.process(&perception(t, x), Some(&cmd));
            x = step_world(x, &out.effort.effort);
        };
        // an unknown skill is ignored: the trial runs on
        command(&mut core, 2, "no_such_skill", t);
        assert!(core.running.as_ref().is_some_and(|r| r.training));
        assert_eq!(core.k.log.trials.len(), logged);
        // a (mature) skill of the catalog takes over: the trial is logged as failed
        if let Some(a) = core.k.actions.actions.get_mut(&id) {
            a.mature = true;
        }
        command(&mut core, 3, &id, t + 1);
        let rec = core.k.log.trials.back().unwrap();
        assert_eq!(core.k.log.trials.len(), logged + 1);
        assert_eq!((&rec.action_id, &rec.targets), (&id, &targets));
        assert!(rec.training && !rec.success, "{rec:?}");
        assert!(core.running.as_ref().is_some_and(|r| !r.training));
    }

    /// A commanded two-step action ("x to 0, then y to 0") that another command replaced
    /// in its second step resumes there when commanded again within
    /// `resume_window_ticks`, though its first step no longer holds; later, or with the
    /// window 0, it starts over at its first step.
    #[test]
    fn a_replaced_complex_action_resumes_at_its_step() {
        use crate::action::{CoefficientFn, RefDef, StepDef, WeightedDef};
        use crate::control::Control;
        use crate::manager::ManagedAction;
        let step = |p: &str| StepDef {
            references: vec![RefDef {
                control: Control::Decrease,
                property: p.into(),
                target_index: 0,
                weight: 1.0,
            }],
            success_threshold: 0.1,
            precondition_threshold: 3.0,
            actions: vec![WeightedDef {
                control: Control::Decrease,
                property: p.into(),
                target_index: 0,
                coefficient: CoefficientFn::constant(1.0),
            }],
        };
        let at = |tick: u64, x: f64, y: f64| Perception {
            tick,
            tuples: vec![
                PerceptionTuple::new("o", "x", x),
                PerceptionTuple::new("o", "y", y),
            ],
            ..Default::default()
        };
        let command = |command_id: u64, skill: &str| SkillCommand {
            command_id,
            skill_id: skill.to_string(),
            targets: vec!["o".to_string()],
            ..Default::default()
        };
        // the step index the "seq" command is at after: start with x at 0 (step 1 holds),
        // one tick, another command, `gap` ticks, "seq" again with x far from 0
        let resumed_step = |window: u64, gap: u64| -> usize {
            let mut core = AmafCore::new(AmafConfig {
                resume_window_ticks: window,
                ..config(true)
            })
            .unwrap();
            core.process(&at(0, 0.05, 2.0), None);
            for (id, steps) in [
                ("seq", vec![step("x"), step("y")]),
                ("other", vec![step("x")]),
            ] {
                core.k.actions.actions.insert(
                    id.to_string(),
                    ManagedAction {
                        id: id.to_string(),
                        def: ActionDef::Complex { targets: 1, steps },
                        stats: BTreeMap::new(),
                        mature: true,
                        score: 1.0,
                    },
                );
            }
            core.process(&at(1, 0.05, 2.0), Some(&command(1, "seq")));
            core.process(&at(2, 0.05, 2.0), None);
            assert_eq!(core.running.as_ref().map(|r| r.step), Some(1));
            core.process(&at(3, 2.0, 2.0), Some(&command(2, "other")));
            let t = 3 + gap;
            core.process(&at(t, 2.0, 2.0), Some(&command(3, "seq")));
            core.process(&at(t + 1, 2.0, 2.0), None);
            let r = core.running.as_ref().unwrap();
            assert_eq!((r.action_id.as_str(), r.finished()), ("seq", false));
            r.step
        };
        assert_eq!(resumed_step(150, 10), 1, "resumed in its second step");
        assert_eq!(resumed_step(150, 200), 0, "after the window: starts over");
        assert_eq!(resumed_step(0, 10), 0, "window 0: starts over");
    }

    /// With `decision_hold_ticks` a search's output is held for that many ticks of the
    /// same step; 0 holds nothing; a new command searches at once.
    #[test]
    fn a_searched_output_is_held_for_at_most_the_hold_ticks() {
        use crate::control::Control;
        use crate::manager::ManagedAction;
        // (held decisions, searches, outputs) of a commanded "decrease x" from x = 2,
        // after 600 ticks of exploration and training that fitted the model of x
        let held = |hold: u64, after: u64, ticks: u64, recommand: Option<u64>| {
            let mut core = AmafCore::new(AmafConfig {
                explore_ticks: 300,
                decision_hold_ticks: hold,
                decision_hold_after_ticks: after,
                ..config(true)
            })
            .unwrap();
            let mut x = 0.5;
            run(&mut core, &mut x, 0, 600);
            assert!(!core.k.prediction.is_empty(), "no model of x");
            core.k.actions.actions.insert(
                "dec".to_string(),
                ManagedAction {
                    id: "dec".to_string(),
                    def: ActionDef::Basic {
                        control: Control::Decrease,
                        property: "x".into(),
                    },
                    stats: BTreeMap::new(),
                    mature: true,
                    score: 1.0,
                },
            );
            let before = core.stats;
            let mut x = 2.0;
            let mut outputs = Vec::new();
            for t in 600..600 + ticks {
                let cmd = (t == 600 || Some(t) == recommand).then(|| SkillCommand {
                    command_id: t,
                    skill_id: "dec".to_string(),
                    targets: vec!["o".to_string()],
                    ..Default::default()
                });
                let out = core.process(&perception(t, x), cmd.as_ref());
                x = step_world(x, &out.effort.effort);
                outputs.push(out.effort.effort);
            }
            let held = core.stats.held - before.held;
            let decisions = core.stats.decisions - before.decisions;
            (held, decisions - held, outputs)
        };
        let (h, searches, out) = held(0, 0, 12, None);
        assert_eq!((h, searches), (0, 12));
        assert!(
            out.windows(2).any(|w| w[0] != w[1]),
            "no hold: the output follows x"
        );
        let (h, searches, out) = held(3, 0, 12, None);
        assert_eq!(
            (h, searches),
            (9, 3),
            "three searches, each held three ticks"
        );
        for w in out.chunks(4) {
            assert!(w.iter().all(|u| *u == w[0]), "a held output changed: {w:?}");
        }
        // a new command at tick 602 (the running action starts again): a search there
        let (h, searches, _) = held(3, 0, 12, Some(602));
        assert_eq!((h, searches), (8, 4));
        // holds start at AMAF's age `decision_hold_after_ticks` (605 ticks processed at tick 605)
        let (h, searches, _) = held(3, 605, 12, None);
        assert_eq!((h, searches), (5, 7), "searches at 600-605 and 609");
        let (h, _, _) = held(3, 10_000, 12, None);
        assert_eq!(h, 0);
    }

    #[test]
    fn lockstep_learns_inline_free_running_on_a_worker() {
        assert!(!AmafCore::new(config(true)).unwrap().background_learning);
        assert!(AmafCore::new(config(false)).unwrap().background_learning);
    }

    /// The free-running core keeps answering ticks while its learning pass runs on the
    /// worker (held there by a gate until the test opens it), then adopts exactly the models
    /// an inline pass fits on the same log.
    #[test]
    fn background_learning_keeps_ticking_and_adopts_the_inline_result() {
        let mut inline = AmafCore::new(config(false)).unwrap();
        inline.set_background_learning(false);
        let mut bg = AmafCore::new(config(false)).unwrap();
        let (open, gate) = std::sync::mpsc::channel();
        bg.learner_gate = Some(gate);
        let (mut xa, mut xb) = (0.5, 0.5);
        // exploration only (explore_ticks not reached): both cores see the same log
        let ea = run(&mut inline, &mut xa, 0, 250);
        let eb = run(&mut bg, &mut xb, 0, 250);
        assert_eq!(ea, eb);
        assert!(
            !inline.knowledge().prediction.is_empty(),
            "inline pass fitted"
        );
        assert!(bg.learning_in_flight(), "the pass runs on the worker");
        assert!(bg.knowledge().prediction.is_empty(), "not adopted yet");
        // 100 more ticks while the worker is held at the gate: every tick is answered
        let more = run(&mut bg, &mut xb, 250, 100);
        assert_eq!(more.len(), 100);
        assert!(bg.learning_in_flight());
        assert_eq!(bg.learning_passes_adopted(), 0);
        open.send(()).unwrap();
        assert!(bg.wait_learning());
        assert_eq!(bg.learning_passes_adopted(), 1);
        assert!(!bg.learning_in_flight());
        assert_eq!(
            bg.knowledge().prediction,
            inline.knowledge().prediction,
            "the worker fitted on the snapshot of tick 250"
        );
        assert_eq!(bg.knowledge().behavior, inline.knowledge().behavior);
        assert_eq!(
            bg.knowledge().log.rankings.get("prediction_models"),
            inline.knowledge().log.rankings.get("prediction_models")
        );
        // the next pass starts at tick 500 (age 500); waiting for it keeps the test free of
        // timing (a later tick would adopt it as soon as the worker is done)
        run(&mut bg, &mut xb, 350, 150);
        bg.wait_learning();
        assert_eq!(bg.learning_passes_adopted(), 2);
        assert!(bg.knowledge().prediction != inline.knowledge().prediction);
    }
}
