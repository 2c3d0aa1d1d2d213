//! ERROR MINIMIZER (paper IV-F, IV-D): for each input, the output vector M that minimises
//! the predicted error of the current step, found by an anytime search that returns the
//! best output found when its budget ends.
//!
//! Prediction: the best prediction model of every property involved is rolled forward
//! `search.horizon_ticks` ticks with M held; the objective is the step error (Eq. (26)) at the end
//! of the horizon, with the coefficients c_a fixed at the current progress level (Eq. (25)).
//! A horizon of 1 tick is the paper's "error associated to the next received input"; a
//! longer one lets one-step-blind errors (distance with the target beside the robot)
//! still be decreased. A step with a keep-out (`action::KeepOut`) adds
//! `search.keep_out_weight` x the depth below its least value, summed over the predicted
//! ticks of the rollout and divided by its horizon: a soft constraint on the way, not only
//! on where the horizon ends.
//!
//! Budget: in lockstep mode counted in model evaluations (deterministic), and at most
//! [`CANDIDATES_PER_PAID_ROLLOUT`] x the candidates it pays full rollouts for (a blocked
//! candidate costs no evaluation); in free-running mode a wall-clock deadline, checked
//! before every candidate: a candidate is only started if the slowest one so far would
//! still end by the deadline, so the search overshoots it by at most the misestimate of
//! one candidate (tens of microseconds here).

use crate::action::{Relation, StepDef, ValueSource};
use crate::config::{AmafConfig, PolarPair};
use crate::log::{KeyId, KeyRegistry};
use crate::prediction::{encode, on_circle, PredictionModel, PredictionModelManager};
use crate::regress::MAX_DIM;
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use std::collections::BTreeMap;

/// The search budget of one decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Budget {
    /// At most this many model evaluations (lockstep; deterministic).
    Evaluations(u64),
    /// Until this instant (free-running).
    WallTime(std::time::Instant),
}

/// A search in model evaluations also ends after this many times the candidates its budget
/// pays full rollouts for: a candidate predicted blocked
/// ([`Objective::with_blocked`]) costs no evaluation, so a search whose candidates are all
/// blocked (a blocked radius that covers the outputs) would otherwise never spend its
/// budget. A search of free-running mode ends at its deadline anyway.
pub const CANDIDATES_PER_PAID_ROLLOUT: u64 = 16;

impl Budget {
    /// The most candidates a search of rollouts costing `rollout_evals` each may try
    /// ([`CANDIDATES_PER_PAID_ROLLOUT`]); unbounded on a wall-time budget.
    fn max_candidates(&self, rollout_evals: u64) -> u64 {
        match self {
            Budget::Evaluations(n) => {
                CANDIDATES_PER_PAID_ROLLOUT.saturating_mul((n / rollout_evals.max(1)).max(1))
            }
            Budget::WallTime(_) => u64::MAX,
        }
    }

    /// Whether the search must stop: `evals` evaluations used, or (wall time) one more
    /// candidate taking `candidate` would end past the deadline.
    fn exhausted(&self, evals: u64, candidate: std::time::Duration) -> bool {
        match self {
            Budget::Evaluations(n) => evals >= *n,
            Budget::WallTime(t) => std::time::Instant::now() + candidate >= *t,
        }
    }
}

struct RolloutModel<'a> {
    model: &'a PredictionModel,
    target: usize,
    inputs: Vec<usize>,
}

/// What an [`Objective`] reads of the configuration.
#[derive(Debug, Clone, Copy)]
pub struct ObjectiveSettings<'a> {
    /// Angular properties (`perception.angular_properties`).
    pub angular: &'a [String],
    /// The polar pair (`perception.polar`), for [`Relation::Beyond`].
    pub polar: Option<&'a PolarPair>,
    /// `search.keep_out_weight`.
    pub keep_out_weight: f64,
}

impl<'a> ObjectiveSettings<'a> {
    /// No angular property, no polar pair, keep-outs off.
    pub const NONE: ObjectiveSettings<'static> = ObjectiveSettings {
        angular: &[],
        polar: None,
        keep_out_weight: 0.0,
    };

    /// The settings of `cfg`.
    pub fn of(cfg: &'a AmafConfig) -> Self {
        Self {
            angular: &cfg.perception.angular_properties,
            polar: cfg.perception.polar.as_ref(),
            keep_out_weight: cfg.search.keep_out_weight,
        }
    }
}

/// The predicted error of an output for one step at one perception.
pub struct Objective<'a> {
    keys: Vec<KeyId>,
    state0: Vec<f64>,
    models: Vec<RolloutModel<'a>>,
    /// The state indices some model takes as an angle, ascending.
    angles: Vec<usize>,
    step: &'a StepDef,
    coefficients: Vec<f64>,
    /// (target index, property, state index)
    map: Vec<(usize, String, usize)>,
    initial: Vec<(usize, String, f64)>,
    settings: ObjectiveSettings<'a>,
    /// The step's keep-out: (weight, least value, state index).
    keep_out: Option<(f64, f64, usize)>,
    horizon: usize,
    dof: usize,
    previous: Option<(Vec<f64>, f64)>,
    blocked: Vec<Vec<f64>>,
    blocked_radius: f64,
}

struct StateView<'o, 's> {
    obj: &'o Objective<'o>,
    state: &'s [f64],
}

impl ValueSource for StateView<'_, '_> {
    fn value(&self, t: usize, p: &str) -> Option<f64> {
        self.obj
            .map
            .iter()
            .find(|(ti, pp, _)| *ti == t && pp == p)
            .map(|(_, _, i)| self.state[*i])
    }
    fn initial(&self, t: usize, p: &str) -> Option<f64> {
        self.obj
            .initial
            .iter()
            .find(|(ti, pp, _)| *ti == t && pp == p)
            .map(|(_, _, v)| *v)
    }
    fn angular(&self, p: &str) -> bool {
        self.obj.settings.angular.iter().any(|a| a == p)
    }
    fn polar(&self) -> Option<(&str, &str)> {
        self.obj.settings.polar.map(|pp| pp.names())
    }
}

impl<'a> Objective<'a> {
    /// Builds the objective of `step` on `targets` at the current values `now`, or `None`
    /// if no property the step acts on has a usable prediction model.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        step: &'a StepDef,
        coefficients: Vec<f64>,
        targets: &[String],
        reg: &KeyRegistry,
        pmm: &'a PredictionModelManager,
        now: &BTreeMap<KeyId, f64>,
        initial: Vec<(usize, String, f64)>,
        settings: ObjectiveSettings<'a>,
        horizon: usize,
        dof: usize,
    ) -> Option<Self> {
        let available = |k: KeyId| now.contains_key(&k);
        let mut keys: Vec<KeyId> = Vec::new();
        let mut map = Vec::new();
        let mut acted = Vec::new();
        // (target, property, acted on), with the other target of a relation after its own,
        // then for a point beyond a target the polar pair of both, and last the keep-out
        let polar = settings.polar.map(|pp| [&pp.angle, &pp.distance]);
        let related = move |t: usize, p: &'a String, rel: Option<Relation>, used: bool| {
            let beyond = match rel {
                Some(Relation::Beyond { other, .. }) => Some(other),
                _ => None,
            };
            std::iter::once((t, p, used))
                .chain(rel.map(|r| (r.other(), p, used)))
                .chain(beyond.into_iter().flat_map(move |o| {
                    polar
                        .into_iter()
                        .flatten()
                        .flat_map(move |q| [(t, q, used), (o, q, used)])
                }))
        };
        let refs = step
            .references
            .iter()
            .flat_map(|r| related(r.target_index, &r.property, r.relation, true));
        let acts = step
            .actions
            .iter()
            .zip(&coefficients)
            .flat_map(|(a, c)| related(a.target_index, &a.property, a.relation, *c > 0.0));
        let keep = step
            .keep_out
            .as_ref()
            .filter(|_| settings.keep_out_weight > 0.0);
        let kept = keep.map(|k| (k.target_index, &k.property, false));
        for (t, p, used) in refs.chain(acts).chain(kept) {
            let obj = targets.get(t)?;
            let k = reg.get(obj, p)?;
            if !available(k) {
                return None;
            }
            if !keys.contains(&k) {
                keys.push(k);
            }
            let si = keys.iter().position(|x| *x == k)?;
            if !map
                .iter()
                .any(|(ti, pp, _): &(usize, String, usize)| *ti == t && pp == p)
            {
                map.push((t, p.clone(), si));
            }
            if used {
                acted.push(k);
            }
        }
        // close the state under the inputs of the chosen models
        let mut models: Vec<(KeyId, &PredictionModel)> = Vec::new();
        let mut i = 0;
        while i < keys.len() {
            let k = keys[i];
            if let Some(m) = pmm.best(k, &available) {
                for inp in &m.inputs {
                    if !keys.contains(inp) {
                        keys.push(*inp);
                    }
                }
                models.push((k, m));
            }
            i += 1;
        }
        if !acted.iter().any(|k| models.iter().any(|(mk, _)| mk == k)) {
            return None;
        }
        let state0: Vec<f64> = keys
            .iter()
            .map(|k| now.get(k).copied().unwrap_or(0.0))
            .collect();
        let models: Vec<RolloutModel> = models
            .into_iter()
            .filter_map(|(k, m)| {
                let target = keys.iter().position(|x| *x == k)?;
                let inputs = m
                    .inputs
                    .iter()
                    .map(|inp| keys.iter().position(|x| x == inp))
                    .collect::<Option<Vec<_>>>()?;
                Some(RolloutModel {
                    model: m,
                    target,
                    inputs,
                })
            })
            .collect();
        let mut angles: Vec<usize> = models
            .iter()
            .flat_map(|rm| rm.inputs.iter().zip(&rm.model.circular_inputs))
            .filter(|(_, c)| **c)
            .map(|(i, _)| *i)
            .collect();
        angles.sort_unstable();
        angles.dedup();
        let keep_out = match keep {
            Some(k) => {
                let (_, _, i) = map
                    .iter()
                    .find(|(t, p, _)| *t == k.target_index && *p == k.property)?;
                Some((settings.keep_out_weight, k.min, *i))
            }
            None => None,
        };
        Some(Self {
            keys,
            state0,
            models,
            angles,
            step,
            coefficients,
            map,
            initial,
            settings,
            keep_out,
            horizon: horizon.max(1),
            dof,
            previous: None,
            blocked: Vec::new(),
            blocked_radius: 0.0,
        })
    }

    /// Penalises switching away from the previous output `u_prev`: the objective is
    /// multiplied by 1 + `penalty` * |u - u_prev| / (200 sqrt(n)), so that of two nearly
    /// equal outputs the search keeps the one it is executing (acceleration-limited
    /// actuators lose progress when the output flips).
    pub fn with_switch_penalty(mut self, u_prev: &[f64], penalty: f64) -> Self {
        if u_prev.len() == self.dof && penalty > 0.0 && u_prev.iter().all(|x| x.is_finite()) {
            self.previous = Some((u_prev.to_vec(), penalty));
        }
        self
    }

    /// Outputs observed not to have their predicted effect in the running action (the
    /// robot pinned at a wall, which is not perceived): an output within `radius` of one
    /// of them is predicted to change nothing (its error is the current error), so the
    /// search prefers any output predicted to improve.
    pub fn with_blocked(mut self, blocked: &[Vec<f64>], radius: f64) -> Self {
        if radius > 0.0 {
            self.blocked = blocked
                .iter()
                .filter(|b| b.len() == self.dof)
                .cloned()
                .collect();
            self.blocked_radius = radius;
        }
        self
    }

    /// Whether `u` is within the radius of a blocked output ([`Objective::with_blocked`]).
    pub fn is_blocked(&self, u: &[f64]) -> bool {
        let r2 = self.blocked_radius * self.blocked_radius;
        self.blocked
            .iter()
            .any(|b| b.iter().zip(u).map(|(a, x)| (a - x) * (a - x)).sum::<f64>() <= r2)
    }

    /// Number of model evaluations one call of [`Objective::evaluate`] costs.
    pub fn cost(&self) -> u64 {
        self.rollout_cost(self.horizon)
    }

    /// Number of model evaluations a rollout of `horizon` ticks costs.
    pub fn rollout_cost(&self, horizon: usize) -> u64 {
        (self.models.len() * horizon) as u64
    }

    /// The keys of the rollout state.
    pub fn keys(&self) -> &[KeyId] {
        &self.keys
    }

    /// The current (unpredicted) step error.
    pub fn current_error(&self) -> f64 {
        self.error_at(&self.state0)
    }

    /// The step error (Eq. (26)) at rollout state `state`, infinite if a value is missing.
    fn error_at(&self, state: &[f64]) -> f64 {
        let v = StateView { obj: self, state };
        self.step
            .step_error(&self.coefficients, &v)
            .unwrap_or(f64::INFINITY)
    }

    /// The switch penalty's factor for `u` ([`Objective::with_switch_penalty`]).
    fn switch_factor(&self, u: &[f64]) -> f64 {
        match &self.previous {
            Some((prev, k)) => {
                let d2: f64 = u.iter().zip(prev).map(|(a, b)| (a - b) * (a - b)).sum();
                1.0 + k * d2.sqrt() / (200.0 * (self.dof as f64).sqrt())
            }
            None => 1.0,
        }
    }

    /// Predicted error of holding output `u`: the step error (Eq. (26)) at the end of the
    /// horizon.
    pub fn evaluate(&self, u: &[f64], evals: &mut u64) -> f64 {
        self.rollout(u, usize::MAX, u, self.horizon, evals)
    }

    /// Predicted error of `plan` (its first output, then its second) at the end of
    /// `horizon` ticks: Eq. (26)'s step error, as [`Objective::evaluate`] of one output.
    pub fn evaluate_plan(&self, plan: &Plan, horizon: usize, evals: &mut u64) -> f64 {
        if plan.then.len() != self.dof {
            return f64::INFINITY;
        }
        self.rollout(&plan.first, plan.first_ticks, &plan.then, horizon, evals)
    }

    /// The error after `horizon` ticks of `u` for `first_ticks` ticks and `then` after.
    fn rollout(
        &self,
        u: &[f64],
        first_ticks: usize,
        then: &[f64],
        horizon: usize,
        evals: &mut u64,
    ) -> f64 {
        if u.len() != self.dof {
            return f64::INFINITY;
        }
        if !self.blocked.is_empty() && self.is_blocked(u) {
            let e = self.current_error() * self.switch_factor(u);
            return if e.is_finite() { e } else { f64::INFINITY };
        }
        let outputs = TwoPart {
            first: u,
            first_ticks,
            then,
        };
        let Some((state, depth)) = self.simulate(&outputs, horizon, evals) else {
            return f64::INFINITY;
        };
        let mut total = self.error_at(&state);
        if let Some((w, _, _)) = self.keep_out {
            total += w * depth / horizon.max(1) as f64;
        }
        let e = total * self.switch_factor(u);
        if e.is_finite() {
            e
        } else {
            f64::INFINITY
        }
    }

    /// The step error (Eq. (26)) alone at the end of `horizon` ticks of `plan`: no
    /// keep-out, no switch penalty, not counted as search evaluations. What the plan
    /// promises, for [`PlanAudit`](crate::policy::PlanAudit).
    pub fn plan_step_error(&self, plan: &Plan, horizon: usize) -> f64 {
        if plan.first.len() != self.dof || plan.then.len() != self.dof {
            return f64::INFINITY;
        }
        let outputs = TwoPart {
            first: &plan.first,
            first_ticks: plan.first_ticks,
            then: &plan.then,
        };
        self.bare_step_error(&outputs, horizon)
    }

    /// The step error (Eq. (26)) alone after the outputs `executed`, one per tick, as
    /// [`Objective::plan_step_error`]: what the models predict of what was done.
    pub fn executed_step_error(&self, executed: &[Vec<f64>]) -> f64 {
        if executed.is_empty() || executed.iter().any(|u| u.len() != self.dof) {
            return f64::INFINITY;
        }
        self.bare_step_error(executed, executed.len())
    }

    fn bare_step_error<O: OutputSequence + ?Sized>(&self, outputs: &O, horizon: usize) -> f64 {
        let mut evals = 0;
        self.simulate(outputs, horizon, &mut evals)
            .map_or(f64::INFINITY, |(state, _)| self.error_at(&state))
    }

    /// The rollout of the models over `horizon` ticks of `outputs`; the state at its end
    /// and the keep-out's depth summed over its ticks. `None` if a model's inputs exceed
    /// [`MAX_DIM`].
    fn simulate<O: OutputSequence + ?Sized>(
        &self,
        outputs: &O,
        horizon: usize,
        evals: &mut u64,
    ) -> Option<(Vec<f64>, f64)> {
        let mut state = self.state0.clone();
        let mut next = state.clone();
        let mut buf = [0.0f64; MAX_DIM];
        // (cos, sin) of the state's angles that some model takes as such, once a tick for
        // all the models (the same values each model's own encoding would compute)
        let mut circle = vec![[0.0f64; 2]; state.len()];
        // the keep-out's depth summed over the predicted ticks 1..=horizon
        let mut depth = 0.0;
        for t in 0..horizon.max(1) {
            let u = outputs.at(t);
            for &i in &self.angles {
                circle[i] = on_circle(state[i]);
            }
            for rm in &self.models {
                let n = encode(
                    rm.inputs.len(),
                    &rm.model.circular_inputs,
                    |j| state[rm.inputs[j]],
                    |j| circle[rm.inputs[j]],
                    u,
                    &mut buf,
                )?;
                next[rm.target] = rm.model.predict_encoded(state[rm.target], &buf[..n]);
                *evals += 1;
            }
            state.copy_from_slice(&next);
            if let Some((_, min, i)) = self.keep_out {
                depth += (min - state[i]).max(0.0);
            }
        }
        Some((state, depth))
    }
}

/// The output of each tick of a rollout.
trait OutputSequence {
    /// The output at tick `t` (0-based).
    fn at(&self, t: usize) -> &[f64];
}

/// `first` for `first_ticks` ticks, then `then`.
struct TwoPart<'a> {
    first: &'a [f64],
    first_ticks: usize,
    then: &'a [f64],
}

impl OutputSequence for TwoPart<'_> {
    fn at(&self, t: usize) -> &[f64] {
        if t < self.first_ticks {
            self.first
        } else {
            self.then
        }
    }
}

/// One output per tick; the last one held past the end.
impl OutputSequence for [Vec<f64>] {
    fn at(&self, t: usize) -> &[f64] {
        self.get(t).or(self.last()).map_or(&[], Vec::as_slice)
    }
}

/// The bookkeeping of an anytime search over candidates of type `C`: the evaluations and
/// candidates so far, the best candidate and its error, and (wall-time budget) the
/// slowest candidate's time, so that a candidate is only started if it would still end by
/// the deadline.
struct Anytime<C> {
    evals: u64,
    candidates: u32,
    /// The most candidates to try ([`Budget::max_candidates`]).
    max_candidates: u64,
    best: C,
    best_e: f64,
    /// Wall time of the slowest candidate so far (wall-time budget only).
    slowest: std::time::Duration,
    wall: bool,
}

impl<C> Anytime<C> {
    /// A search on `budget` whose full rollouts cost `rollout_evals` evaluations each.
    fn new(start: C, budget: &Budget, rollout_evals: u64) -> Self {
        Self {
            evals: 0,
            candidates: 0,
            max_candidates: budget.max_candidates(rollout_evals),
            best: start,
            best_e: f64::INFINITY,
            slowest: std::time::Duration::ZERO,
            wall: matches!(budget, Budget::WallTime(_)),
        }
    }

    /// Runs one evaluation `f` (it adds to the evaluation count), timing it on a wall-time
    /// budget; its error.
    fn timed(&mut self, f: impl FnOnce(&mut u64) -> f64) -> f64 {
        let t0 = self.wall.then(std::time::Instant::now);
        let e = f(&mut self.evals);
        if let Some(t0) = t0 {
            self.slowest = self.slowest.max(t0.elapsed());
        }
        e
    }

    /// Counts candidate `c` with error `e`; it becomes the best if it is better.
    fn offer(&mut self, c: C, e: f64) {
        self.candidates += 1;
        if e < self.best_e {
            self.best_e = e;
            self.best = c;
        }
    }

    /// Whether the budget is spent, or the most candidates tried (at least one candidate is
    /// always evaluated).
    fn done(&self, budget: &Budget) -> bool {
        self.candidates > 0
            && (budget.exhausted(self.evals, self.slowest)
                || u64::from(self.candidates) >= self.max_candidates)
    }
}

/// A plan of the lookahead (`search.lookahead`): output `first` for `first_ticks` ticks,
/// then `then` to the end of the horizon.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The output executed now.
    pub first: Vec<f64>,
    /// Ticks of `first`; >= 1.
    pub first_ticks: usize,
    /// The output after it.
    pub then: Vec<f64>,
}

impl Plan {
    /// The plan of holding `u` throughout.
    pub fn constant(u: &[f64]) -> Self {
        Self {
            first: u.to_vec(),
            first_ticks: usize::MAX,
            then: u.to_vec(),
        }
    }

    /// The same plan `ticks` ticks later: its first part shortened, or its second output
    /// alone once the first part is over.
    pub fn advanced(&self, ticks: usize) -> Self {
        if ticks < self.first_ticks {
            Self {
                first_ticks: self.first_ticks - ticks,
                ..self.clone()
            }
        } else {
            Self::constant(&self.then)
        }
    }
}

/// Result of a lookahead search.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanResult {
    /// The best plan found.
    pub plan: Plan,
    /// Its predicted error at the end of the horizon.
    pub error: f64,
    /// Model evaluations used.
    pub evaluations: u64,
}

/// The lookahead's anytime search over two-output plans at `horizon` ticks: the seeds
/// first (the plan followed so far, advanced; the greedy search's output held), then
/// alternating random plans and shrinking perturbations of the best, until the budget
/// ends. At least one candidate is evaluated.
pub fn minimize_plan(
    obj: &Objective<'_>,
    horizon: usize,
    seeds: &[Plan],
    budget: Budget,
    rng: &mut ChaCha8Rng,
) -> PlanResult {
    let dof = obj.dof;
    let horizon = horizon.max(2);
    let mut s = Anytime::new(
        Plan::constant(&vec![0.0; dof]),
        &budget,
        obj.rollout_cost(horizon),
    );
    let try_plan = |s: &mut Anytime<Plan>, mut p: Plan| {
        clamp_output(&mut p.first);
        clamp_output(&mut p.then);
        p.first_ticks = p.first_ticks.max(1);
        let e = s.timed(|evals| obj.evaluate_plan(&p, horizon, evals));
        s.offer(p, e);
    };
    for seed in seeds.iter().filter(|p| p.first.len() == dof) {
        if s.done(&budget) {
            break;
        }
        try_plan(&mut s, seed.clone());
    }
    let random_u = |rng: &mut ChaCha8Rng| -> Vec<f64> {
        (0..dof).map(|_| rng.random_range(-100.0..=100.0)).collect()
    };
    let mut sigma = 60.0;
    let mut k = 0u32;
    while !s.done(&budget) && obj.cost() > 0 {
        let p = if k.is_multiple_of(2) || !s.best_e.is_finite() {
            Plan {
                first: random_u(rng),
                first_ticks: rng.random_range(1..horizon),
                then: random_u(rng),
            }
        } else {
            let jitter = |u: &[f64], rng: &mut ChaCha8Rng| -> Vec<f64> {
                u.iter()
                    .map(|b| b + rng.random_range(-sigma..=sigma))
                    .collect()
            };
            let span = ((horizon as f64) * sigma / 200.0).max(1.0) as i64;
            let ft = s.best.first_ticks.min(horizon) as i64 + rng.random_range(-span..=span);
            Plan {
                first: jitter(&s.best.first, rng),
                first_ticks: ft.clamp(1, horizon as i64) as usize,
                then: jitter(&s.best.then, rng),
            }
        };
        try_plan(&mut s, p);
        if k % 2 == 1 {
            sigma = (sigma * 0.93).max(5.0);
        }
        k += 1;
    }
    PlanResult {
        plan: s.best,
        error: s.best_e,
        evaluations: s.evals,
    }
}

/// Result of one search.
#[derive(Debug, Clone, PartialEq)]
pub struct SearchResult {
    /// The best output found.
    pub output: Vec<f64>,
    /// Its predicted error.
    pub error: f64,
    /// Model evaluations used.
    pub evaluations: u64,
    /// Candidates evaluated.
    pub candidates: u32,
    /// Predicted error of each seed, in order.
    pub seed_errors: Vec<f64>,
}

fn clamp_output(u: &mut [f64]) {
    for x in u.iter_mut() {
        *x = if x.is_finite() {
            x.clamp(-100.0, 100.0)
        } else {
            0.0
        };
    }
}

/// The ERROR MINIMIZER's anytime search for the output that minimizes the step error of
/// Eq. (26) ([`Objective::evaluate`]): the seeds first (a behaviour model's proposal,
/// the previous output), then a coarse grid, then alternating random and shrinking
/// local candidates around the best, until the budget ends. At least one candidate is
/// always evaluated.
pub fn minimize(
    obj: &Objective<'_>,
    seeds: &[Vec<f64>],
    budget: Budget,
    rng: &mut ChaCha8Rng,
) -> SearchResult {
    // Candidates evaluated so far: (output, error, evaluations). A candidate evaluated
    // before in this search (often: a clamped local candidate at a corner, or a seed on
    // the grid) gets its recorded error and evaluation count, exactly what evaluating it
    // again would give, without the rollout.
    let mut seen: Vec<(Vec<f64>, f64, u64)> = Vec::new();
    let mut try_u = |s: &mut Anytime<Vec<f64>>, mut u: Vec<f64>| -> f64 {
        clamp_output(&mut u);
        let e = match seen
            .iter()
            .find(|(v, _, _)| v.iter().zip(&u).all(|(a, b)| a.to_bits() == b.to_bits()))
        {
            Some((_, e, n)) => {
                s.evals += n;
                *e
            }
            None => {
                let before = s.evals;
                let e = s.timed(|evals| obj.evaluate(&u, evals));
                seen.push((u.clone(), e, s.evals - before));
                e
            }
        };
        s.offer(u, e);
        e
    };
    let dof = obj.dof;
    let mut s = Anytime::new(vec![0.0; dof], &budget, obj.cost());
    let mut seed_errors = Vec::new();
    for seed in seeds {
        if seed.len() != dof {
            continue;
        }
        if s.done(&budget) {
            break;
        }
        seed_errors.push(try_u(&mut s, seed.clone()));
    }
    // coarse grid: {-100, 0, 100}^n (n <= 3), else the axes
    let mut grid: Vec<Vec<f64>> = Vec::new();
    if dof <= 3 {
        let total = 3usize.pow(dof as u32);
        for g in 0..total {
            let mut u = vec![0.0; dof];
            let mut r = g;
            for x in u.iter_mut() {
                *x = [-100.0, 0.0, 100.0][r % 3];
                r /= 3;
            }
            grid.push(u);
        }
    } else {
        grid.push(vec![0.0; dof]);
        for i in 0..dof {
            for v in [-100.0, 100.0] {
                let mut u = vec![0.0; dof];
                u[i] = v;
                grid.push(u);
            }
        }
    }
    for u in grid {
        if s.done(&budget) {
            break;
        }
        try_u(&mut s, u);
    }
    let mut sigma = 50.0;
    let mut k = 0u32;
    while !s.done(&budget) && obj.cost() > 0 {
        let u: Vec<f64> = if k % 3 == 2 {
            (0..dof).map(|_| rng.random_range(-100.0..=100.0)).collect()
        } else {
            s.best
                .iter()
                .map(|b| b + rng.random_range(-sigma..=sigma))
                .collect()
        };
        try_u(&mut s, u);
        sigma = (sigma * 0.9).max(4.0);
        k += 1;
    }
    SearchResult {
        output: s.best,
        error: s.best_e,
        evaluations: s.evals,
        candidates: s.candidates,
        seed_errors,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::action::ActionDef;
    use crate::config::{Algorithm, AmafConfig};
    use crate::control::Control;
    use crate::log::{CentralLog, Transition};
    use rand::SeedableRng;

    /// The configuration with `dof` outputs and polynomial models only, and the models it
    /// fits to the transitions of `log`.
    fn polynomial_models(
        log: &mut CentralLog,
        reg: &KeyRegistry,
        dof: usize,
    ) -> (AmafConfig, PredictionModelManager) {
        let mut cfg = AmafConfig {
            dof,
            ..AmafConfig::default()
        };
        cfg.models.algorithms = vec![Algorithm::Polynomial];
        let mut pmm = PredictionModelManager::default();
        pmm.learn(log, reg, &cfg, &|_| true);
        (cfg, pmm)
    }

    /// A CENTRAL LOG of `ticks` transitions, each `(before, output, after)` from `draw`
    /// with a random stream seeded by `seed`.
    fn random_log(
        ticks: u64,
        seed: u64,
        mut draw: impl FnMut(&mut ChaCha8Rng) -> (Vec<Option<f64>>, Vec<f64>, Vec<Option<f64>>),
    ) -> CentralLog {
        let mut log = CentralLog::new(5000, 10);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for tick in 0..ticks {
            let (before, output, after) = draw(&mut rng);
            log.push_transition(Transition {
                tick,
                before,
                output,
                after,
            });
        }
        log
    }

    /// The step "decrease each of `properties` of target 0" (weight 1, coefficient 1,
    /// t_R 0.05, s_R 2) with `keep_out`.
    fn decrease_step(properties: &[&str], keep_out: Option<crate::action::KeepOut>) -> StepDef {
        use crate::action::{CoefficientFn, RefDef, WeightedDef};
        StepDef {
            references: properties
                .iter()
                .map(|p| RefDef {
                    control: Control::Decrease,
                    property: (*p).into(),
                    target_index: 0,
                    weight: 1.0,
                    relation: None,
                })
                .collect(),
            success_threshold: 0.05,
            precondition_threshold: 2.0,
            actions: properties
                .iter()
                .map(|p| WeightedDef {
                    control: Control::Decrease,
                    property: (*p).into(),
                    target_index: 0,
                    coefficient: CoefficientFn::constant(1.0),
                    relation: None,
                })
                .collect(),
            keep_out,
        }
    }

    /// A rollout encodes each angle once a tick for all its models: it predicts, bit for
    /// bit, what each model's own `predict_next` gives tick by tick from the same state.
    #[test]
    fn a_rollout_equals_the_models_tick_by_tick() {
        let mut reg = KeyRegistry::default();
        let ka = reg.intern("o", "angle");
        let kx = reg.intern("o", "x");
        let mut log = random_log(900, 8, |rng| {
            let a: f64 = rng.random_range(-3.1..3.1);
            let x: f64 = rng.random_range(-2.0..2.0);
            let m0: f64 = rng.random_range(-100.0..100.0);
            let after = vec![
                Some(crate::control::wrap_angle(a + 0.2 * m0 / 100.0)),
                Some(x + 0.1 * a.cos()),
            ];
            (vec![Some(a), Some(x)], vec![m0], after)
        });
        let mut cfg = AmafConfig {
            dof: 1,
            ..AmafConfig::default()
        };
        cfg.perception.angular_properties = vec!["angle".into()];
        let mut pmm = PredictionModelManager::default();
        pmm.learn(&mut log, &reg, &cfg, &|_| true);
        let step = decrease_step(&["x"], None);
        let targets = vec!["o".to_string()];
        let now: BTreeMap<KeyId, f64> = [(ka, 2.9), (kx, 1.0)].into_iter().collect();
        let obj = Objective::new(
            &step,
            vec![1.0],
            &targets,
            &reg,
            &pmm,
            &now,
            vec![],
            ObjectiveSettings::of(&cfg),
            30,
            1,
        )
        .unwrap();
        assert!(
            obj.models
                .iter()
                .any(|rm| rm.model.circular_inputs.contains(&true)),
            "no model takes the angle as an angle: the test would not test the encoding"
        );
        let plan = Plan {
            first: vec![80.0],
            first_ticks: 12,
            then: vec![-60.0],
        };
        let outputs = TwoPart {
            first: &plan.first,
            first_ticks: plan.first_ticks,
            then: &plan.then,
        };
        let mut evals = 0;
        let (rolled, _) = obj.simulate(&outputs, 30, &mut evals).unwrap();
        let mut state = obj.state0.clone();
        let mut buf = [0.0f64; MAX_DIM];
        for t in 0..30 {
            let next: Vec<f64> = (0..state.len())
                .map(|i| {
                    obj.models
                        .iter()
                        .find(|rm| rm.target == i)
                        .map_or(state[i], |rm| {
                            let inputs: Vec<f64> = rm.inputs.iter().map(|j| state[*j]).collect();
                            rm.model
                                .predict_next(state[i], &inputs, outputs.at(t), &mut buf)
                        })
                })
                .collect();
            state = next;
        }
        assert_eq!(evals, 30 * obj.models.len() as u64);
        for (a, b) in rolled.iter().zip(&state) {
            assert_eq!(a.to_bits(), b.to_bits(), "{rolled:?} against {state:?}");
        }
    }

    /// x' = x + 0.1 * m0 / 100 ; decreasing |x| means m0 = -100 * sign(x), and the
    /// search must find it within its budget.
    #[test]
    fn finds_the_minimising_output_within_budget() {
        let mut reg = KeyRegistry::default();
        let kx = reg.intern("o", "x");
        let mut log = CentralLog::new(5000, 10);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for t in 0..600 {
            let x: f64 = rng.random_range(-1.0..1.0);
            let m0: f64 = rng.random_range(-100.0..100.0);
            let m1: f64 = rng.random_range(-100.0..100.0);
            log.push_transition(Transition {
                tick: t,
                before: vec![Some(x)],
                output: vec![m0, m1],
                after: vec![Some(x + 0.1 * m0 / 100.0)],
            });
        }
        let (cfg, pmm) = polynomial_models(&mut log, &reg, 2);
        let def = ActionDef::Basic {
            control: Control::Decrease,
            property: "x".into(),
        };
        let steps = def.steps(&cfg, |_, _| Some(0.5));
        let targets = vec!["o".to_string()];
        for x0 in [0.5, -0.5, 0.02] {
            let now: BTreeMap<KeyId, f64> = [(kx, x0)].into_iter().collect();
            let obj = Objective::new(
                &steps[0],
                vec![1.0],
                &targets,
                &reg,
                &pmm,
                &now,
                vec![],
                ObjectiveSettings::NONE,
                1,
                2,
            )
            .unwrap();
            let r = minimize(&obj, &[vec![0.0, 0.0]], Budget::Evaluations(200), &mut rng);
            assert!(r.evaluations <= 200);
            if x0.abs() > 0.1 {
                assert!(
                    (r.output[0] + 100.0 * x0.signum()).abs() < 1.0,
                    "x0 {x0}: {:?}",
                    r.output
                );
            } else {
                // |x| = 0.02: the best output is m0 = -20, overshooting is worse
                assert!((r.output[0] + 20.0).abs() < 10.0, "x0 {x0}: {:?}", r.output);
            }
            assert!(r.error < obj.current_error());
        }
        // a budget of one evaluation still returns an output
        let now: BTreeMap<KeyId, f64> = [(kx, 0.5)].into_iter().collect();
        let obj = Objective::new(
            &steps[0],
            vec![1.0],
            &targets,
            &reg,
            &pmm,
            &now,
            vec![],
            ObjectiveSettings::NONE,
            1,
            2,
        )
        .unwrap();
        let r = minimize(&obj, &[vec![0.0, 0.0]], Budget::Evaluations(1), &mut rng);
        assert_eq!(r.candidates, 1);
        assert_eq!(r.output.len(), 2);
        let v = StateView {
            obj: &obj,
            state: &[0.5],
        };
        assert_eq!(v.value(0, "x"), Some(0.5));
        // every output blocked (a radius over the whole output square): no candidate costs
        // an evaluation, and both searches still end, after their most candidates
        let blocked = obj.with_blocked(&[vec![0.0, 0.0]], 300.0);
        let r = minimize(
            &blocked,
            &[vec![0.0, 0.0]],
            Budget::Evaluations(200),
            &mut rng,
        );
        assert_eq!(r.evaluations, 0);
        assert_eq!(
            u64::from(r.candidates),
            CANDIDATES_PER_PAID_ROLLOUT * (200 / blocked.cost())
        );
        assert_eq!(r.error, blocked.current_error());
        let plan = minimize_plan(
            &blocked,
            10,
            &[Plan::constant(&[0.0, 0.0])],
            Budget::Evaluations(200),
            &mut rng,
        );
        assert_eq!(plan.evaluations, 0);
        assert_eq!(plan.error, blocked.current_error());
    }

    /// A double integrator (x' = x + 0.1 v, v' = v + 0.1 m0 / 100) and the step "x and v
    /// both 0": no output held over the horizon stops at 0 from x = 1 (it arrives with
    /// speed or not at all), two in sequence (brake after the push) do. The plan search
    /// finds such a plan, better than the best held output, within its budget.
    #[test]
    fn a_plan_of_two_outputs_beats_every_held_output() {
        let mut reg = KeyRegistry::default();
        let kx = reg.intern("o", "x");
        let kv = reg.intern("o", "v");
        let mut log = random_log(800, 5, |rng| {
            let x: f64 = rng.random_range(-2.0..2.0);
            let v: f64 = rng.random_range(-1.0..1.0);
            let m0: f64 = rng.random_range(-100.0..100.0);
            let after = vec![Some(x + 0.1 * v), Some(v + 0.1 * m0 / 100.0)];
            (vec![Some(x), Some(v)], vec![m0], after)
        });
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let (_, pmm) = polynomial_models(&mut log, &reg, 1);
        let step = decrease_step(&["x", "v"], None);
        let targets = vec!["o".to_string()];
        let now: BTreeMap<KeyId, f64> = [(kx, 1.0), (kv, 0.0)].into_iter().collect();
        let obj = Objective::new(
            &step,
            vec![1.0, 1.0],
            &targets,
            &reg,
            &pmm,
            &now,
            vec![],
            ObjectiveSettings::NONE,
            40,
            1,
        )
        .unwrap();
        let held = minimize(&obj, &[vec![0.0]], Budget::Evaluations(4000), &mut rng);
        let plan = minimize_plan(
            &obj,
            40,
            &[Plan::constant(&held.output)],
            Budget::Evaluations(40_000),
            &mut rng,
        );
        assert!(plan.evaluations <= 40_000 + obj.cost());
        assert!(
            plan.error < 0.5 * held.error,
            "plan {:?} {} against held {:?} {}",
            plan.plan,
            plan.error,
            held.output,
            held.error
        );
        // push toward 0 first, then brake
        assert!(
            plan.plan.first[0] < 0.0 && plan.plan.then[0] > 0.0,
            "{:?}",
            plan.plan
        );
        // a plan advanced past its first part is its second output held
        let later = plan.plan.advanced(plan.plan.first_ticks);
        assert_eq!(later, Plan::constant(&plan.plan.then));
        let mut ev = 0;
        assert_eq!(
            obj.evaluate_plan(&Plan::constant(&held.output), 40, &mut ev),
            held.error
        );
        // without keep-out and switch penalty, the plan's bare step error is its score, and
        // the same outputs given tick by tick predict the same
        let p = &plan.plan;
        let executed: Vec<Vec<f64>> = (0..40)
            .map(|t| if t < p.first_ticks { &p.first } else { &p.then }.clone())
            .collect();
        assert_eq!(obj.plan_step_error(p, 40), plan.error);
        assert_eq!(obj.executed_step_error(&executed), plan.error);
        assert!(obj.executed_step_error(&executed[..20]) != plan.error);
        assert_eq!(obj.executed_step_error(&[]), f64::INFINITY);
    }

    /// A keep-out is a constraint on the way: with x' = x + 0.001 m, from x = 1, the
    /// output that brings x to 0 in 20 ticks (m = -50) is chosen without one; with "x at
    /// least 0.5" the chosen output stops x near 0.5.
    #[test]
    fn a_keep_out_holds_the_predicted_way_out_of_its_region() {
        use crate::action::KeepOut;
        let mut reg = KeyRegistry::default();
        let kx = reg.intern("o", "x");
        let mut log = random_log(400, 9, |rng| {
            let x: f64 = rng.random_range(-2.0..2.0);
            let m0: f64 = rng.random_range(-100.0..100.0);
            (vec![Some(x)], vec![m0], vec![Some(x + 0.001 * m0)])
        });
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (_, pmm) = polynomial_models(&mut log, &reg, 1);
        let step = |keep_out: Option<KeepOut>| decrease_step(&["x"], keep_out);
        let targets = vec!["o".to_string()];
        let now: BTreeMap<KeyId, f64> = [(kx, 1.0)].into_iter().collect();
        let settings = ObjectiveSettings {
            keep_out_weight: 1000.0,
            ..ObjectiveSettings::NONE
        };
        let best = |s: &StepDef, settings: ObjectiveSettings<'_>, rng: &mut ChaCha8Rng| {
            let obj = Objective::new(
                s,
                vec![1.0],
                &targets,
                &reg,
                &pmm,
                &now,
                vec![],
                settings,
                20,
                1,
            )
            .unwrap();
            minimize(&obj, &[vec![0.0]], Budget::Evaluations(4000), rng).output[0]
        };
        let free = step(None);
        let kept = step(Some(KeepOut {
            target_index: 0,
            property: "x".into(),
            min: 0.5,
        }));
        let m_free = best(&free, settings, &mut rng);
        let m_kept = best(&kept, settings, &mut rng);
        let m_off = best(&kept, ObjectiveSettings::NONE, &mut rng);
        assert!((m_free + 50.0).abs() < 5.0, "{m_free}");
        assert!((m_off + 50.0).abs() < 5.0, "weight 0 is off: {m_off}");
        assert!((-28.0..-20.0).contains(&m_kept), "{m_kept}");
    }
}
