//! The decision policy of the performing modules (paper IV-F, IV-H): what output the
//! running action's step gets at a tick. The ERROR MINIMIZER searches it (seeded or
//! replaced by the BEHAVIOR EXECUTOR's proposal); a searched output may be held for a few
//! ticks of the same step ([`Hold`]); outputs that did not have their predicted effect are
//! blocked for the rest of the step ([`IneffectiveOutputs`]); without a predictable
//! objective AMAF explores with random outputs ([`Exploration`]).

use crate::behavior::BehaviorKey;
use crate::config::AmafConfig;
use crate::core::{BudgetMode, Knowledge};
use crate::interpreter::RunningAction;
use crate::log::{Decision, KeyId};
use crate::minimizer::{minimize, minimize_plan, Budget, Objective, Plan};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::{BTreeMap, VecDeque};

/// The bound of every output value, % (M in [-100, 100]).
pub const OUTPUT_LIMIT: f64 = 100.0;
/// Outputs of the ineffective-output window count as one held output when each lies
/// within this share of `search.ineffective_output.radius_pct` of their mean.
pub const INEFFECTIVE_HELD_SHARE_OF_RADIUS: f64 = 0.5;
/// The window's decisions must have predicted a decrease of the error of at least this
/// share of the error at the window's start.
pub const INEFFECTIVE_MIN_PREDICTED_DECREASE: f64 = 0.05;
/// An output is ineffective when less than this share of its predicted decrease (pro rata
/// the horizon) happened.
pub const INEFFECTIVE_MAX_ACHIEVED_SHARE: f64 = 0.25;
/// At most this many outputs are blocked in a step (the oldest is dropped).
pub const MAX_BLOCKED_OUTPUTS: usize = 8;

/// Decision counters (for benchmarks and reports).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DecisionStats {
    /// ERROR MINIMIZER decisions.
    pub decisions: u64,
    /// Of which served by the behaviour model without a search.
    pub served_by_behavior: u64,
    /// Of which kept the previous search's output (`search.decision_hold.ticks`).
    pub held: u64,
    /// Model evaluations in total.
    pub evaluations: u64,
    /// Ticks with a random exploration output.
    pub exploration_ticks: u64,
    /// Lookahead searches (`search.lookahead`).
    pub lookaheads: u64,
    /// Of which found a plan the output came from.
    pub lookahead_plans: u64,
    /// Whether the plans come true.
    pub plan_audit: PlanAudit,
}

/// Whether the lookahead's plans come true (a diagnostic; it changes no decision). The
/// next plan adopted once the last audited one has resolved is audited: the step error
/// (Eq. (26), at the coefficients of its adoption) its models predicted at the end of its
/// horizon is compared with the error perceived at that tick, if the step is still
/// running then. Errors are relative to the step error when the plan was adopted.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PlanAudit {
    /// Plans audited.
    pub audited: u64,
    /// Of which the step ended before the horizon and the action went on to its next step.
    pub step_done_before: u64,
    /// Of which the action's run ended before the horizon (success, failure or
    /// preemption).
    pub run_ended_before: u64,
    /// Of which the horizon came with the step still running.
    pub at_horizon: u64,
    /// Of those, the realized decrease of the error was at least half the predicted one.
    pub kept_half_promise: u64,
    /// Over those at the horizon: the sum of predicted error / error at adoption.
    pub sum_predicted_ratio: f64,
    /// Over those at the horizon: the sum of realized error / error at adoption.
    pub sum_realized_ratio: f64,
    /// Of those at the horizon, the ones whose executed outputs the models (as they are
    /// at the horizon) could roll out from the perception at adoption.
    pub executed_predicted: u64,
    /// Over those: the sum of the error the models predict along the executed outputs /
    /// error at adoption. Near the realized ratio: the models predict what was done;
    /// far above the predicted ratio: what was done was not the plan.
    pub sum_executed_ratio: f64,
}

impl PlanAudit {
    /// Mean predicted error / error at adoption, over the plans that reached their horizon.
    pub fn mean_predicted_ratio(&self) -> Option<f64> {
        (self.at_horizon > 0).then(|| self.sum_predicted_ratio / self.at_horizon as f64)
    }

    /// Mean realized error / error at adoption, over the plans that reached their horizon.
    pub fn mean_realized_ratio(&self) -> Option<f64> {
        (self.at_horizon > 0).then(|| self.sum_realized_ratio / self.at_horizon as f64)
    }

    /// Mean error predicted along the executed outputs / error at adoption, over the
    /// plans that reached their horizon and could be rolled out.
    pub fn mean_executed_ratio(&self) -> Option<f64> {
        (self.executed_predicted > 0)
            .then(|| self.sum_executed_ratio / self.executed_predicted as f64)
    }

    /// Counts the audit of `p`, resolved for running action `r` at perception `values`;
    /// the step's error is recomputed at `p`'s coefficients.
    fn resolve(
        &mut self,
        p: &PendingAudit,
        r: &RunningAction,
        values: &BTreeMap<(String, String), f64>,
        k: &Knowledge,
        cfg: &AmafConfig,
    ) {
        if !p.run.is(r) {
            if r.start_tick == p.run.start_tick
                && r.command_id == p.run.command_id
                && r.step > p.run.step
            {
                self.step_done_before += 1;
            } else {
                self.run_ended_before += 1;
            }
            return;
        }
        // the same run: its steps and start values are the plan's
        let Some(step) = r.steps.get(p.run.step) else {
            self.run_ended_before += 1;
            return;
        };
        let Some(realized) = step
            .step_error(&p.coefficients, &r.view(values, cfg))
            .filter(|e| e.is_finite())
        else {
            // a property the step needs is no longer perceived: the run cannot go on
            self.run_ended_before += 1;
            return;
        };
        self.at_horizon += 1;
        self.sum_predicted_ratio += p.predicted_error / p.start_error;
        self.sum_realized_ratio += realized / p.start_error;
        if p.start_error - realized >= 0.5 * (p.start_error - p.predicted_error) {
            self.kept_half_promise += 1;
        }
        let executed = Objective::new(
            step,
            p.coefficients.clone(),
            &r.targets,
            &k.registry,
            &k.prediction,
            &p.perception,
            r.initial.clone(),
            crate::minimizer::ObjectiveSettings::of(cfg),
            1,
            cfg.dof,
        )
        .map(|o| o.executed_step_error(&p.executed))
        .filter(|e| e.is_finite());
        if let Some(e) = executed {
            self.executed_predicted += 1;
            self.sum_executed_ratio += e / p.start_error;
        }
    }
}

/// A plan under audit ([`PlanAudit`]): what it predicted, and when.
#[derive(Debug, Clone, PartialEq)]
struct PendingAudit {
    /// The step of the run it was adopted in (whose definition and start values the
    /// running action holds).
    run: StepRun,
    /// The step's coefficients at adoption.
    coefficients: Vec<f64>,
    start_error: f64,
    predicted_error: f64,
    due_tick: u64,
    /// The perception at adoption.
    perception: BTreeMap<KeyId, f64>,
    /// The outputs executed since, one per tick, up to the horizon.
    executed: Vec<Vec<f64>>,
    horizon: usize,
}

/// The lookahead's plan being followed: made in `step` at `planned_tick`, when the step
/// error was `entry_error`.
#[derive(Debug, Clone, PartialEq)]
struct ActivePlan {
    step: StepRun,
    plan: Plan,
    planned_tick: u64,
    entry_error: f64,
}

/// The step of a running action a decision belongs to: one step of one run of an action
/// on its targets (a run starts at `start_tick`, for command `command_id`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StepRun {
    /// The action's id.
    pub action_id: String,
    /// Its targets.
    pub targets: Vec<String>,
    /// Tick the run started.
    pub start_tick: u64,
    /// The command it answers (0 = training without a command).
    pub command_id: u64,
    /// The step (0-based).
    pub step: usize,
}

impl StepRun {
    /// The current step of `r`.
    pub fn of(r: &RunningAction) -> Self {
        Self {
            action_id: r.action_id.clone(),
            targets: r.targets.clone(),
            start_tick: r.start_tick,
            command_id: r.command_id,
            step: r.step,
        }
    }

    /// Whether `r` is still at this step of this run.
    pub fn is(&self, r: &RunningAction) -> bool {
        self.start_tick == r.start_tick
            && self.step == r.step
            && self.command_id == r.command_id
            && self.action_id == r.action_id
            && self.targets == r.targets
    }
}

/// A searched output that later decisions of the same step may keep without a search
/// (`search.decision_hold.ticks`).
#[derive(Debug, Clone, PartialEq)]
pub struct Hold {
    /// The step it was searched for.
    pub step: StepRun,
    /// Tick of the search.
    pub searched_tick: u64,
    /// The output.
    pub output: Vec<f64>,
}

impl Hold {
    /// Whether it may serve `r` at `tick`: the same step of the same run, searched before
    /// `tick` and at most `search.decision_hold.ticks` ago.
    fn serves(&self, r: &RunningAction, tick: u64, cfg: &AmafConfig) -> bool {
        self.step.is(r)
            && tick > self.searched_tick
            && cfg
                .search
                .decision_hold
                .is_some_and(|h| tick - self.searched_tick <= h.ticks)
    }
}

/// One decision as the ineffective-output detector sees it.
#[derive(Debug, Clone, PartialEq)]
struct JudgedOutput {
    /// The output.
    output: Vec<f64>,
    /// The step error at the decision's perception.
    current_error: f64,
    /// The error the models predicted for the output.
    predicted_error: f64,
}

/// Outputs of the running action that did not have their predicted effect (walls are not perceived:
/// a pinned robot's models predict motion that does not happen). Each decision records its output,
/// the current and the predicted error; when the last `search.ineffective_output.window_ticks`
/// outputs stayed within [`INEFFECTIVE_HELD_SHARE_OF_RADIUS`] of the radius of their mean, the
/// decisions predicted a decrease of the error of at least [`INEFFECTIVE_MIN_PREDICTED_DECREASE`]
/// and less than [`INEFFECTIVE_MAX_ACHIEVED_SHARE`] of it (pro rata the horizon) happened, the mean
/// output is blocked for the rest of the step ([`crate::minimizer::Objective::with_blocked`]; at
/// most [`MAX_BLOCKED_OUTPUTS`]).
#[derive(Debug, Clone, Default)]
pub struct IneffectiveOutputs {
    /// The step the record belongs to.
    step: Option<StepRun>,
    window: VecDeque<JudgedOutput>,
    blocked: Vec<Vec<f64>>,
}

impl IneffectiveOutputs {
    /// Starts a new record when `r` is at another step (or run) than the record.
    pub fn follow(&mut self, r: &RunningAction) {
        if !self.step.as_ref().is_some_and(|s| s.is(r)) {
            *self = Self {
                step: Some(StepRun::of(r)),
                ..Default::default()
            };
        }
    }

    /// The outputs blocked in the current step.
    pub fn blocked(&self) -> &[Vec<f64>] {
        &self.blocked
    }

    /// Records a decision's output `u`, the current error and the predicted error.
    pub fn record(&mut self, u: &[f64], current: f64, predicted: f64, cfg: &AmafConfig) {
        let Some(ineffective) = cfg.search.ineffective_output else {
            return;
        };
        let w = ineffective.window_ticks as usize;
        if w == 0 || !current.is_finite() || !predicted.is_finite() {
            return;
        }
        self.window.push_back(JudgedOutput {
            output: u.to_vec(),
            current_error: current,
            predicted_error: predicted,
        });
        while self.window.len() > w + 1 {
            self.window.pop_front();
        }
        if self.window.len() <= w {
            return;
        }
        let n = self.window.len() as f64;
        let mut mean = vec![0.0; u.len()];
        for j in &self.window {
            for (m, x) in mean.iter_mut().zip(&j.output) {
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
        let held = self.window.iter().all(|j| {
            dist(&j.output, &mean) <= INEFFECTIVE_HELD_SHARE_OF_RADIUS * ineffective.radius_pct
        });
        let (e0, p0) = (self.window[0].current_error, self.window[0].predicted_error);
        let e1 = self.window[w].current_error;
        let share = (w as f64 / cfg.search.horizon_ticks.max(1) as f64).min(1.0);
        let predicted_decrease = (e0 - p0) * share;
        if held
            && predicted_decrease > INEFFECTIVE_MIN_PREDICTED_DECREASE * e0
            && e0 - e1 < INEFFECTIVE_MAX_ACHIEVED_SHARE * predicted_decrease
        {
            self.blocked.push(mean);
            if self.blocked.len() > MAX_BLOCKED_OUTPUTS {
                self.blocked.remove(0);
            }
            self.window.clear();
        }
    }
}

/// A random exploration output, kept until a tick (`exploration.hold_ticks`).
#[derive(Debug, Clone, PartialEq)]
pub struct Exploration {
    /// The first tick it no longer holds.
    pub until_tick: u64,
    /// The output.
    pub output: Vec<f64>,
}

/// The decision policy's state (see the module documentation). It owns the core's random
/// generator: exploration, the search and the choice of training trials draw from it in
/// the order of a tick's phases.
pub(crate) struct DecisionPolicy {
    pub(crate) rng: ChaCha8Rng,
    exploration: Option<Exploration>,
    hold: Option<Hold>,
    /// The lookahead's plan being followed (`search.lookahead`).
    plan: Option<ActivePlan>,
    /// The plan under audit ([`PlanAudit`]).
    audit: Option<PendingAudit>,
    ineffective: IneffectiveOutputs,
    /// The output of the previous tick (seeds the search; the switch penalty's reference).
    last_output: Vec<f64>,
    pub(crate) stats: DecisionStats,
    pub(crate) budget_mode: BudgetMode,
    /// When the current tick started (wall-time budget only).
    tick_started: Option<std::time::Instant>,
}

impl DecisionPolicy {
    /// The policy before the first tick.
    pub fn new(cfg: &AmafConfig, budget_mode: BudgetMode) -> Self {
        Self {
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            exploration: None,
            hold: None,
            plan: None,
            audit: None,
            ineffective: IneffectiveOutputs::default(),
            last_output: vec![0.0; cfg.dof],
            stats: DecisionStats::default(),
            budget_mode,
            tick_started: None,
        }
    }

    /// A tick starts: the wall-time deadline counts from its arrival, so setup before the
    /// search (sanitising, the objective) is inside it.
    pub fn start_tick(&mut self) {
        self.tick_started =
            (self.budget_mode == BudgetMode::WallTime).then(std::time::Instant::now);
    }

    /// A tick ends with output `u`.
    pub fn end_tick(&mut self, u: &[f64]) {
        if let Some(a) = self.audit.as_mut().filter(|a| a.executed.len() < a.horizon) {
            a.executed.push(u.to_vec());
        }
        self.last_output.clear();
        self.last_output.extend_from_slice(u);
    }

    fn random_output(&mut self, cfg: &AmafConfig) -> Vec<f64> {
        (0..cfg.dof)
            .map(|_| self.rng.random_range(-OUTPUT_LIMIT..=OUTPUT_LIMIT))
            .collect()
    }

    /// Whether an exploration output holds at `tick`.
    pub fn exploring(&self, tick: u64) -> bool {
        self.exploration
            .as_ref()
            .is_some_and(|e| tick < e.until_tick)
    }

    /// An exploration tick: the held random output, or a new one held for
    /// `exploration.hold_ticks`.
    pub fn explore(&mut self, tick: u64, cfg: &AmafConfig) -> Vec<f64> {
        self.stats.exploration_ticks += 1;
        match &self.exploration {
            Some(e) if tick < e.until_tick => e.output.clone(),
            _ => {
                let u = self.random_output(cfg);
                self.exploration = Some(Exploration {
                    until_tick: tick + cfg.exploration.hold_ticks,
                    output: u.clone(),
                });
                u
            }
        }
    }

    /// After a training trial: with probability `exploration.burst_probability`, explore for
    /// `exploration.hold_ticks` before the next trial.
    pub fn maybe_explore_after_trial(&mut self, tick: u64, cfg: &AmafConfig) {
        if self.rng.random::<f64>() < cfg.exploration.burst_probability {
            let output = self.random_output(cfg);
            self.exploration = Some(Exploration {
                until_tick: tick + cfg.exploration.hold_ticks,
                output,
            });
        }
    }

    /// A command ends any exploration.
    pub fn stop_exploring(&mut self) {
        self.exploration = None;
    }

    /// The budget of a search with `deadline_s`: `budget_evals` (the lockstep budget at the
    /// default deadline: `search.budget_evals`, or the lookahead's) pro rata the default
    /// deadline, or the wall time since the tick's start.
    fn budget(&self, deadline_s: f64, budget_evals: u64, cfg: &AmafConfig) -> Budget {
        match self.budget_mode {
            BudgetMode::Evaluations => Budget::Evaluations(
                ((budget_evals as f64) * deadline_s / cfg.search.default_deadline_s)
                    .round()
                    .max(1.0) as u64,
            ),
            BudgetMode::WallTime => Budget::WallTime(
                self.tick_started.unwrap_or_else(std::time::Instant::now)
                    + std::time::Duration::from_secs_f64(deadline_s),
            ),
        }
    }

    /// The output for the running action's current step (ERROR MINIMIZER with the
    /// BEHAVIOR EXECUTOR, Eq. (26)'s objective): exploration while nothing is predictable;
    /// else a held output, the trusted behaviour model's proposal, or a search; the
    /// decision is logged for the BEHAVIOR MODEL MANAGER.
    pub fn decide(
        &mut self,
        r: &RunningAction,
        values: &BTreeMap<(String, String), f64>,
        tick: u64,
        deadline_s: f64,
        k: &mut Knowledge,
        cfg: &AmafConfig,
    ) -> Vec<f64> {
        let now: BTreeMap<KeyId, f64> = values
            .iter()
            .filter_map(|((o, p), v)| k.registry.get(o, p).map(|id| (id, *v)))
            .collect();
        if let Some(p) = self.audit.take_if(|p| !p.run.is(r) || tick >= p.due_tick) {
            self.stats.plan_audit.resolve(&p, r, values, k, cfg);
        }
        let Some(step) = r.steps.get(r.step) else {
            return vec![0.0; cfg.dof];
        };
        let coefficients = step.coefficients(r.progress);
        let Some(obj) = Objective::new(
            step,
            coefficients,
            &r.targets,
            &k.registry,
            &k.prediction,
            &now,
            r.initial.clone(),
            crate::minimizer::ObjectiveSettings::of(cfg),
            cfg.search.horizon_ticks,
            cfg.dof,
        )
        .map(|o| {
            self.ineffective.follow(r);
            o.with_switch_penalty(&self.last_output, cfg.search.switch_penalty)
                .with_blocked(
                    self.ineffective.blocked(),
                    cfg.search.ineffective_output.map_or(0.0, |i| i.radius_pct),
                )
        }) else {
            // nothing predictable yet: keep exploring
            return self.explore(tick, cfg);
        };
        // every `behavior_models.validate_every_decisions`-th decision (counted before this one) validates
        // a trusted behaviour model
        let validate = self
            .stats
            .decisions
            .is_multiple_of(cfg.behavior_models.validate_every_decisions);
        self.stats.decisions += 1;
        if let Some(u) = self.held_output(r, &obj, tick, cfg) {
            return u;
        }
        let (key, inputs) = behavior_inputs(r, &now, k);
        let mut chosen = self.choose(&obj, &key, &inputs, validate, deadline_s, k, cfg);
        if chosen.full_search {
            if let Some((u, e)) = self.look_ahead(r, &obj, &chosen, &now, tick, deadline_s, cfg) {
                chosen.output = u;
                chosen.error = e;
            }
        }
        if chosen.full_search
            && cfg
                .search
                .decision_hold
                .is_some_and(|h| k.age_ticks >= h.from_age_ticks.unwrap_or(0))
            && chosen.error.is_finite()
        {
            self.hold = Some(Hold {
                step: StepRun::of(r),
                searched_tick: tick,
                output: chosen.output.clone(),
            });
        }
        self.ineffective
            .record(&chosen.output, obj.current_error(), chosen.error, cfg);
        if chosen.error.is_finite() && chosen.behavior_error.is_none_or(f64::is_finite) {
            k.log.push_decision(Decision {
                tick,
                behavior_key: key,
                inputs,
                output: chosen.output.clone(),
                full_search: chosen.full_search,
                behavior_error: chosen.behavior_error,
                best_error: chosen.error,
                current_error: obj.current_error(),
            });
        }
        chosen.output
    }

    /// Holds the last search's output for `search.decision_hold.ticks` ticks of the same step
    /// (unless it became ineffective); its predicted error at this perception (one
    /// candidate) feeds the ineffective-output check as a search's would. Drops a hold
    /// that no longer serves.
    fn held_output(
        &mut self,
        r: &RunningAction,
        obj: &Objective,
        tick: u64,
        cfg: &AmafConfig,
    ) -> Option<Vec<f64>> {
        if let Some(h) = self
            .hold
            .as_ref()
            .filter(|h| h.serves(r, tick, cfg) && !obj.is_blocked(&h.output))
        {
            let mut ev = 0;
            let e = obj.evaluate(&h.output, &mut ev);
            self.stats.evaluations += ev;
            if e.is_finite() {
                let u = h.output.clone();
                self.stats.held += 1;
                self.ineffective.record(&u, obj.current_error(), e, cfg);
                return Some(u);
            }
        }
        self.hold = None;
        None
    }

    /// The lookahead (`search.lookahead`): when the greedy search's `chosen` output is not
    /// predicted to decrease the step error, or a plan of this step is still under way (the
    /// error not yet below its value when the plan began), a search over two-output plans
    /// at the longer horizon, seeded with the plan so far and `chosen` held; the first
    /// output of a plan predicted to decrease the error, with its predicted error at the
    /// greedy horizon. None: the greedy output stands. A plan adopted while none is under
    /// audit is audited ([`PlanAudit`]; `now`: the perception).
    #[allow(clippy::too_many_arguments)]
    fn look_ahead(
        &mut self,
        r: &RunningAction,
        obj: &Objective,
        chosen: &Chosen,
        now: &BTreeMap<KeyId, f64>,
        tick: u64,
        deadline_s: f64,
        cfg: &AmafConfig,
    ) -> Option<(Vec<f64>, f64)> {
        let Some(la) = cfg.search.lookahead else {
            self.plan = None;
            return None;
        };
        let current = obj.current_error();
        let progress = |e: f64, of: f64| e < of * (1.0 - la.min_gain);
        let step = StepRun::of(r);
        let active = self
            .plan
            .take()
            .filter(|p| p.step == step && !progress(current, p.entry_error));
        if !current.is_finite() || (active.is_none() && progress(chosen.error, current)) {
            return None;
        }
        let mut seeds = Vec::with_capacity(2);
        if let Some(a) = &active {
            let since = usize::try_from(tick.saturating_sub(a.planned_tick)).unwrap_or(usize::MAX);
            seeds.push(a.plan.advanced(since));
        }
        seeds.push(Plan::constant(&chosen.output));
        let budget = self.budget(deadline_s, la.budget_evals, cfg);
        let res = minimize_plan(obj, la.horizon_ticks, &seeds, budget, &mut self.rng);
        self.stats.evaluations += res.evaluations;
        self.stats.lookaheads += 1;
        if !progress(res.error, current) {
            return None;
        }
        let mut ev = 0;
        let e = obj.evaluate(&res.plan.first, &mut ev);
        self.stats.evaluations += ev;
        self.stats.lookahead_plans += 1;
        let u = res.plan.first.clone();
        // audit this plan if none is under audit and its prediction is a number
        let step_def = r.steps.get(r.step).filter(|_| self.audit.is_none());
        if let Some(step_def) = step_def.filter(|_| current > 0.0) {
            let predicted = obj.plan_step_error(&res.plan, la.horizon_ticks);
            if predicted.is_finite() {
                self.stats.plan_audit.audited += 1;
                self.audit = Some(PendingAudit {
                    run: step.clone(),
                    coefficients: step_def.coefficients(r.progress),
                    start_error: current,
                    predicted_error: predicted,
                    due_tick: tick + la.horizon_ticks as u64,
                    perception: now.clone(),
                    executed: Vec::with_capacity(la.horizon_ticks),
                    horizon: la.horizon_ticks,
                });
            }
        }
        self.plan = Some(ActivePlan {
            step,
            entry_error: active.map_or(current, |a| a.entry_error),
            plan: res.plan,
            planned_tick: tick,
        });
        Some((u, e))
    }

    /// The trusted behaviour model's proposal (unless this decision validates it, or it is
    /// blocked), else a search seeded with the proposal and the last output.
    #[allow(clippy::too_many_arguments)]
    fn choose(
        &mut self,
        obj: &Objective,
        key: &BehaviorKey,
        inputs: &[f64],
        validate: bool,
        deadline_s: f64,
        k: &Knowledge,
        cfg: &AmafConfig,
    ) -> Chosen {
        let budget = self.budget(deadline_s, cfg.search.budget_evals, cfg);
        let proposal = k.behavior.propose(key, inputs);
        let trusted = k.behavior.trusted(key, cfg);
        let serve = proposal.is_some() && trusted && !validate;
        match (serve, proposal) {
            (true, Some(p)) if !obj.is_blocked(&p) => {
                let mut ev = 0;
                let e = obj.evaluate(&p, &mut ev);
                self.stats.evaluations += ev;
                self.stats.served_by_behavior += 1;
                Chosen {
                    output: p,
                    error: e,
                    full_search: false,
                    behavior_error: Some(e),
                }
            }
            (_, proposal) => {
                let mut seeds = Vec::new();
                if let Some(p) = &proposal {
                    seeds.push(p.clone());
                }
                seeds.push(self.last_output.clone());
                let res = minimize(obj, &seeds, budget, &mut self.rng);
                self.stats.evaluations += res.evaluations;
                let behavior_error = proposal
                    .as_ref()
                    .and_then(|_| res.seed_errors.first().copied());
                Chosen {
                    output: res.output,
                    error: res.error,
                    full_search: true,
                    behavior_error,
                }
            }
        }
    }
}

/// A decision's output and how it was found.
struct Chosen {
    output: Vec<f64>,
    /// Its predicted error.
    error: f64,
    /// Whether a search found it (false: the behaviour model's proposal).
    full_search: bool,
    /// The predicted error of the behaviour model's proposal, when one was evaluated.
    behavior_error: Option<f64>,
}

/// The behaviour model's key and inputs for `r`'s current step: the targets' perceived
/// properties, in the registry's order.
fn behavior_inputs(
    r: &RunningAction,
    now: &BTreeMap<KeyId, f64>,
    k: &Knowledge,
) -> (BehaviorKey, Vec<f64>) {
    let mut properties = Vec::new();
    let mut inputs = Vec::new();
    for t in &r.targets {
        for id in k.registry.keys_of(t) {
            if let Some(v) = now.get(&id) {
                inputs.push(*v);
                if let Some((_, p)) = k.registry.key(id) {
                    properties.push(p.to_string());
                }
            }
        }
    }
    let key = BehaviorKey {
        action_id: r.action_id.clone(),
        step: r.step,
        targets: r.targets.clone(),
        inputs: properties,
    };
    (key, inputs)
}

#[cfg(test)]
mod tests {
    use crate::core::testing::{config, perception, run, step_world};
    use crate::core::AmafCore;
    use eslas_msgs::SkillCommand;
    use std::collections::BTreeMap;

    /// The plan audit compares the error a plan predicted with the error perceived at its
    /// horizon, relative to the error at adoption, and counts a step or run that ended
    /// first.
    #[test]
    fn the_plan_audit_counts_what_a_plan_promised_and_what_happened() {
        use super::{PendingAudit, PlanAudit, StepRun};
        use crate::action::ActionDef;
        use crate::control::Control;
        use crate::interpreter::RunningAction;
        let cfg = config(true);
        let def = ActionDef::Basic {
            control: Control::Decrease,
            property: "x".into(),
        };
        let targets = ["o".to_string()];
        let at = |x: f64| BTreeMap::from([(("o".to_string(), "x".to_string()), x)]);
        let r = RunningAction::start("dec", &def, &targets, &at(2.0), &cfg, 10, true, 7).unwrap();
        let step = r.steps[0].clone();
        let coefficients = step.coefficients(r.progress);
        let error_at = |x: f64| {
            step.step_error(&coefficients, &r.view(&at(x), &cfg))
                .unwrap()
        };
        let start = error_at(2.0);
        assert!(start > 0.0);
        let pending = PendingAudit {
            run: StepRun::of(&r),
            coefficients: coefficients.clone(),
            start_error: start,
            predicted_error: error_at(0.5),
            due_tick: 90,
            perception: BTreeMap::new(),
            executed: vec![vec![0.0, 0.0]; 80],
            horizon: 80,
        };
        // no prediction model yet: what was done cannot be rolled out
        let core = AmafCore::new(cfg.clone()).unwrap();
        let k = core.knowledge();
        let mut a = PlanAudit::default();
        // realized 1.0: less than half of the promised decrease (2 -> 0.5)
        a.resolve(&pending, &r, &at(1.4), k, &cfg);
        // realized 0.5: the promise kept
        a.resolve(&pending, &r, &at(0.5), k, &cfg);
        assert_eq!(a.at_horizon, 2);
        assert_eq!(a.kept_half_promise, 1);
        let predicted = error_at(0.5) / start;
        assert!((a.mean_predicted_ratio().unwrap() - predicted).abs() < 1e-12);
        let realized = (error_at(1.4) + error_at(0.5)) / (2.0 * start);
        assert!((a.mean_realized_ratio().unwrap() - realized).abs() < 1e-12);
        // the same run one step further: the step ended before the horizon
        let mut next = r.clone();
        next.step = 1;
        a.resolve(&pending, &next, &at(1.0), k, &cfg);
        // another run: the run ended before it
        let other =
            RunningAction::start("dec", &def, &targets, &at(2.0), &cfg, 50, true, 8).unwrap();
        a.resolve(&pending, &other, &at(1.0), k, &cfg);
        // the property no longer perceived: the run cannot go on
        a.resolve(&pending, &r, &BTreeMap::new(), k, &cfg);
        assert_eq!(
            (a.step_done_before, a.run_ended_before, a.at_horizon),
            (1, 2, 2)
        );
        assert_eq!((a.executed_predicted, a.mean_executed_ratio()), (0, None));
        assert_eq!(PlanAudit::default().mean_realized_ratio(), None);
    }

    /// With `search.decision_hold.ticks` a search's output is held for that many ticks of the
    /// same step; 0 holds nothing; a new command searches at once.
    #[test]
    fn a_searched_output_is_held_for_at_most_the_hold_ticks() {
        use crate::action::ActionDef;
        use crate::control::Control;
        use crate::manager::ManagedAction;
        // (held decisions, searches, outputs) of a commanded "decrease x" from x = 2,
        // after 600 ticks of exploration and training that fitted the model of x
        let held = |hold: u64, after: u64, ticks: u64, recommand: Option<u64>| {
            let mut core = AmafCore::new({
                let mut c = config(true);
                c.exploration.duration_ticks = 300;
                c.search.decision_hold = (hold > 0).then_some(crate::config::DecisionHold {
                    ticks: hold,
                    from_age_ticks: (after > 0).then_some(after),
                });
                c
            })
            .unwrap();
            let mut x = 0.5;
            run(&mut core, &mut x, 0, 600);
            assert!(!core.knowledge().prediction.is_empty(), "no model of x");
            core.knowledge_mut().actions.actions.insert(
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
            let before = core.stats();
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
            let held = core.stats().held - before.held;
            let decisions = core.stats().decisions - before.decisions;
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
        // holds start at AMAF's age `search.decision_hold.from_age_ticks` (605 ticks processed at tick 605)
        let (h, searches, _) = held(3, 605, 12, None);
        assert_eq!((h, searches), (5, 7), "searches at 600-605 and 609");
        let (h, _, _) = held(3, 10_000, 12, None);
        assert_eq!(h, 0);
    }
}
