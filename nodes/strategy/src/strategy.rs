//! One drive's strategy (Sec. III-B, Fig. 4): its experience (the interaction list),
//! its regions, its SMDP model and its values, kept consistent under every change:
//!
//! - the start state of every interaction is a point of the region index; the start
//!   state of the interaction in progress ("pending") is stored too, so that the
//!   successor region s' of an interaction is exactly the label of the next interaction's
//!   start point (the end state o_t2 of one interaction is the start o_t1 of the next);
//! - recording an interaction adds one contribution to the model (incremental Eq. (12),
//!   13), the experience heuristic removes the oldest (theta_M), then the heuristics run on
//!   the region concerned, and prioritized sweeping keeps V current;
//! - a split or merge relabels points; the model contributions of exactly the
//!   interactions that start in, or lead into, the touched regions are removed and added
//!   again with the new labels ("model statistics rebuilt for the regions a split or
//!   merge touches").

use crate::config::StrategyConfig;
use crate::heuristics::{
    best_stump, chain_merge, failure_inhomogeneous, qvar, reward_switch, sibling_merge, succ_det,
    two_means_split,
};
use crate::interaction::{ActionIdx, Interaction, InteractionId, Outcome};
use crate::model::{Contribution, Model};
use crate::regions::{RegionError, RegionId, Regions};
use crate::values::{PlanParams, Planner};
use std::collections::{BTreeSet, HashMap};
use thiserror::Error;

/// Error of a strategy.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StrategyError {
    /// The region index rejected a point.
    #[error("strategy `{drive}`: {source}")]
    Region {
        /// Drive.
        drive: String,
        /// Cause.
        source: RegionError,
    },
    /// The interaction recorded is not the one in progress.
    #[error("strategy `{drive}`: interaction {got} recorded, but {expected:?} is in progress")]
    NotPending {
        /// Drive.
        drive: String,
        /// Recorded.
        got: InteractionId,
        /// In progress.
        expected: Option<InteractionId>,
    },
}

/// Which heuristic changed the regions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Adaptation {
    /// Transition heuristic split (Eq. (15), (16), (17), (18)).
    TransitionSplit,
    /// Failure heuristic split (Eq. (19)).
    FailureSplit,
    /// Reward heuristic split (Eq. (20)).
    RewardSplit,
    /// Chain merge (Eq. (22)).
    ChainMerge,
    /// Sibling merge (Eq. (23)).
    SiblingMerge,
}

/// Counters of the heuristics that fired.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct AdaptationCounts {
    /// Transition splits.
    pub transition_splits: u64,
    /// Failure splits.
    pub failure_splits: u64,
    /// Reward splits.
    pub reward_splits: u64,
    /// Chain merges.
    pub chain_merges: u64,
    /// Sibling merges.
    pub sibling_merges: u64,
}

/// A split or merge that happened, for logs and tests.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AdaptationEvent {
    /// Which heuristic.
    pub kind: Adaptation,
    /// Region split (kept) or merged into.
    pub region: RegionId,
    /// New region of a split, or region removed by a merge.
    pub other: RegionId,
}

/// One drive's strategy.
pub struct Strategy {
    drive: String,
    cfg: StrategyConfig,
    plan: PlanParams,
    experience: std::collections::BTreeMap<InteractionId, Interaction>,
    regions: Regions,
    model: Model,
    planner: Planner,
    end_label: HashMap<InteractionId, RegionId>,
    succ_of: HashMap<InteractionId, InteractionId>,
    pred_of: HashMap<InteractionId, InteractionId>,
    dangling: BTreeSet<InteractionId>,
    pending: Option<InteractionId>,
    region_born: HashMap<RegionId, u64>,
    cooldown: HashMap<RegionId, u64>,
    recorded: u64,
    counts: AdaptationCounts,
    events: Vec<AdaptationEvent>,
}

impl std::fmt::Debug for Strategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Strategy")
            .field("drive", &self.drive)
            .field("experience", &self.experience.len())
            .field("regions", &self.regions.region_count())
            .finish()
    }
}

/// Interactions after which a failed split attempt in a region is retried.
const SPLIT_RETRY: u64 = 200;

impl Strategy {
    /// A strategy with one region and no experience.
    pub fn new(drive: &str, cfg: &StrategyConfig) -> Result<Self, StrategyError> {
        let regions = Regions::new(cfg.state_dims.len()).map_err(|e| StrategyError::Region {
            drive: drive.into(),
            source: e,
        })?;
        let plan = PlanParams {
            beta_per_s: cfg.beta_per_s,
            exploration: cfg.exploration,
            optimistic_value: cfg.optimism.value,
            optimism_visits: cfg.optimism.visits,
            train_optimism_visits: cfg.optimism.train_visits,
            multi_target_optimism_visits: cfg
                .optimism
                .multi_target_visits
                .unwrap_or(cfg.optimism.visits),
            optimism_in_backups: cfg.optimism.in_backups,
            sweep_epsilon: cfg.sweep_epsilon,
            max_backups: cfg.max_backups,
        };
        Ok(Self {
            drive: drive.to_string(),
            cfg: cfg.clone(),
            plan,
            experience: Default::default(),
            regions,
            model: Model::new(),
            planner: Planner::new(),
            end_label: HashMap::new(),
            succ_of: HashMap::new(),
            pred_of: HashMap::new(),
            dangling: BTreeSet::new(),
            pending: None,
            region_born: [(0, 0)].into(),
            cooldown: HashMap::new(),
            recorded: 0,
            counts: AdaptationCounts::default(),
            events: Vec::new(),
        })
    }

    fn rerr(&self, e: RegionError) -> StrategyError {
        StrategyError::Region {
            drive: self.drive.clone(),
            source: e,
        }
    }

    /// The drive.
    pub fn drive(&self) -> &str {
        &self.drive
    }

    /// The experience, oldest first.
    pub fn experience(&self) -> impl Iterator<Item = &Interaction> {
        self.experience.values()
    }

    /// Number of stored interactions.
    pub fn experience_len(&self) -> usize {
        self.experience.len()
    }

    /// The region index.
    pub fn regions(&self) -> &Regions {
        &self.regions
    }

    /// The SMDP model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The values.
    pub fn planner(&self) -> &Planner {
        &self.planner
    }

    /// Planning parameters.
    pub fn plan_params(&self) -> &PlanParams {
        &self.plan
    }

    /// Counts of the heuristics that fired.
    pub fn counts(&self) -> AdaptationCounts {
        self.counts
    }

    /// Splits and merges since the last call.
    pub fn take_events(&mut self) -> Vec<AdaptationEvent> {
        std::mem::take(&mut self.events)
    }

    /// The interaction in progress.
    pub fn pending(&self) -> Option<InteractionId> {
        self.pending
    }

    /// Total interactions recorded.
    pub fn recorded(&self) -> u64 {
        self.recorded
    }

    /// The region of the interaction in progress.
    pub fn current_region(&self) -> Option<RegionId> {
        self.pending.and_then(|p| self.regions.region_of_point(p))
    }

    /// Which actions (by index) are skills on two or more target objects (their own
    /// optimism bound, `optimism.multi_target_visits`).
    pub fn set_multi_target(&mut self, flags: Vec<bool>) {
        self.planner.set_multi_target(flags);
    }

    /// V(s).
    pub fn value(&self, s: RegionId) -> f64 {
        self.planner.value(s)
    }

    /// The policy pi(s) of Eq. (3), by Eq. (10), over the available actions.
    pub fn greedy(&self, s: RegionId, avail: &[ActionIdx]) -> Option<ActionIdx> {
        self.planner
            .greedy(&self.model, s, avail, &self.plan)
            .map(|x| x.0)
    }

    /// Q(s, a) of the available actions.
    pub fn q_values(&self, s: RegionId, avail: &[ActionIdx]) -> Vec<(ActionIdx, f64)> {
        self.planner.q_values(&self.model, s, avail, &self.plan)
    }

    /// Region of an observation (nearest stored point).
    pub fn lookup(&self, scaled: &[f64]) -> RegionId {
        self.regions.lookup(scaled)
    }

    fn contribution(&self, i: &Interaction) -> Option<Contribution> {
        Some(Contribution {
            from: self.regions.region_of_point(i.id)?,
            action: i.action,
            to: *self.end_label.get(&i.id)?,
            discount: i.discount(self.cfg.beta_per_s),
            lump: i.lump,
            rate: i.rate,
            outcome: i.outcome,
        })
    }

    /// Start interaction `id` at `start` (scaled): store its start point with the label
    /// of its nearest neighbour. An interaction still in progress is abandoned.
    pub fn begin(&mut self, id: InteractionId, start: &[f64]) -> Result<RegionId, StrategyError> {
        if self.pending.is_some() {
            self.abandon_pending();
        }
        let s = self.regions.lookup(start);
        self.regions
            .insert(id, start.to_vec(), s)
            .map_err(|e| self.rerr(e))?;
        self.pending = Some(id);
        Ok(s)
    }

    /// Drop the interaction in progress (time went backwards, restart): its start point
    /// is removed; the interaction before it keeps the successor region it was counted with.
    pub fn abandon_pending(&mut self) {
        if let Some(p) = self.pending.take() {
            let _ = self.regions.remove(p);
            if let Some(prev) = self.pred_of.remove(&p) {
                self.succ_of.remove(&prev);
                self.dangling.insert(prev);
            }
        }
    }

    /// Record the interaction in progress (its id must be the pending one) and start the
    /// next one, `next_id` at `it.end`. Runs the experience heuristic, the split and merge
    /// heuristics on the region concerned, and prioritized sweeping.
    pub fn record(
        &mut self,
        mut it: Interaction,
        next_id: InteractionId,
        avail: &[ActionIdx],
    ) -> Result<(), StrategyError> {
        if self.pending != Some(it.id) {
            return Err(StrategyError::NotPending {
                drive: self.drive.clone(),
                got: it.id,
                expected: self.pending,
            });
        }
        if it.signal != Outcome::None {
            it.outcome = it.signal;
        }
        let s2 = self.regions.lookup(&it.end);
        self.regions
            .insert(next_id, it.end.clone(), s2)
            .map_err(|e| self.rerr(e))?;
        self.pending = Some(next_id);
        self.succ_of.insert(it.id, next_id);
        self.pred_of.insert(next_id, it.id);
        self.end_label.insert(it.id, s2);
        let id = it.id;
        let (signal, command) = (it.signal, it.command_id);
        self.experience.insert(id, it);
        let s = self.regions.region_of_point(id).unwrap_or(s2);
        if let Some(c) = self.experience.get(&id).and_then(|i| self.contribution(i)) {
            self.model.add(&c);
        }
        self.recorded += 1;
        if signal != Outcome::None {
            self.propagate_outcome(id, command, signal);
        }
        let mut changed = vec![s];
        // Experience heuristic: memory horizon theta_M.
        while self
            .cfg
            .theta_m
            .is_some_and(|theta_m| self.experience.len() > theta_m)
        {
            if let Some(r) = self.forget_oldest() {
                if !changed.contains(&r) {
                    changed.push(r);
                }
            }
        }
        let last_action = self.experience.get(&id).map_or(0, |i| i.action);
        if self.regions.contains_region(s) {
            changed.extend(self.adapt(s, last_action, avail));
        }
        changed.retain(|r| self.regions.contains_region(*r));
        changed.dedup();
        self.planner.sweep(&self.model, &changed, avail, &self.plan);
        Ok(())
    }

    /// Set the command's outcome on its earlier interactions (failure heuristic, Eq. (19)).
    fn propagate_outcome(&mut self, last: InteractionId, command: u64, outcome: Outcome) {
        let ids: Vec<InteractionId> = self
            .experience
            .range(..last)
            .rev()
            .take_while(|(_, i)| i.command_id == command)
            .map(|(k, _)| *k)
            .collect();
        for k in ids {
            let Some(r) = self.regions.region_of_point(k) else {
                continue;
            };
            if let Some(i) = self.experience.get_mut(&k) {
                if i.outcome != outcome {
                    self.model.set_outcome(r, i.action, i.outcome, outcome);
                    i.outcome = outcome;
                }
            }
        }
    }

    /// Remove the oldest interaction (experience heuristic); returns its region.
    fn forget_oldest(&mut self) -> Option<RegionId> {
        let (&id, _) = self.experience.iter().next()?;
        let c = self.experience.get(&id).and_then(|i| self.contribution(i));
        if let Some(c) = c {
            self.model.remove(&c);
        }
        self.experience.remove(&id);
        self.end_label.remove(&id);
        self.dangling.remove(&id);
        if let Some(n) = self.succ_of.remove(&id) {
            self.pred_of.remove(&n);
        }
        if let Some(p) = self.pred_of.remove(&id) {
            self.succ_of.remove(&p);
        }
        let r = self.regions.remove(id).ok();
        if let Some(r) = r {
            if self.regions.remove_region_if_empty(r) {
                self.drop_region(r);
                self.refresh_dangling();
                return None;
            }
        }
        r
    }

    fn drop_region(&mut self, r: RegionId) {
        self.planner.remove_region(r);
        self.region_born.remove(&r);
        self.cooldown.remove(&r);
    }

    /// Recompute the successor region of interactions without a stored successor point.
    fn refresh_dangling(&mut self) {
        let ids: Vec<InteractionId> = self.dangling.iter().copied().collect();
        for id in ids {
            let Some(i) = self.experience.get(&id) else {
                continue;
            };
            let new = self.regions.lookup(&i.end);
            if self.end_label.get(&id) != Some(&new) {
                if let Some(c) = self.contribution(i) {
                    self.model.remove(&c);
                }
                self.end_label.insert(id, new);
                if let Some(c) = self.experience.get(&id).and_then(|i| self.contribution(i)) {
                    self.model.add(&c);
                }
            }
        }
    }

    /// Relabel points and rebuild the model contributions of the interactions that start
    /// in, or lead into, the `touched` regions.
    fn restructure(&mut self, relabels: &[(InteractionId, RegionId)], touched: &[RegionId]) {
        let mut affected: BTreeSet<InteractionId> = BTreeSet::new();
        for r in touched {
            if let Some(m) = self.regions.members(*r) {
                for j in m {
                    if self.experience.contains_key(j) {
                        affected.insert(*j);
                    }
                    if let Some(p) = self.pred_of.get(j) {
                        if self.experience.contains_key(p) {
                            affected.insert(*p);
                        }
                    }
                }
            }
        }
        affected.extend(self.dangling.iter().copied());
        for id in &affected {
            if let Some(c) = self.experience.get(id).and_then(|i| self.contribution(i)) {
                self.model.remove(&c);
            }
        }
        for (id, r) in relabels {
            let _ = self.regions.relabel(*id, *r);
        }
        for id in &affected {
            let label = match self
                .succ_of
                .get(id)
                .and_then(|n| self.regions.region_of_point(*n))
            {
                Some(l) => Some(l),
                None => self.experience.get(id).map(|i| self.regions.lookup(&i.end)),
            };
            if let Some(l) = label {
                self.end_label.insert(*id, l);
            }
            if let Some(c) = self.experience.get(id).and_then(|i| self.contribution(i)) {
                self.model.add(&c);
            }
        }
        for r in touched {
            if self.regions.remove_region_if_empty(*r) {
                self.drop_region(*r);
            }
        }
    }

    /// Split `s` into the two sides of the axis-aligned cut that best reproduces the
    /// labels (`true`: new region), if its balanced accuracy reaches
    /// `split.min_accuracy`. Returns the new region.
    fn split(
        &mut self,
        s: RegionId,
        labeled: &[(InteractionId, bool)],
        kind: Adaptation,
    ) -> Option<RegionId> {
        let n_true = labeled.iter().filter(|x| x.1).count();
        let n_false = labeled.len() - n_true;
        let min = self.cfg.split.min_points;
        if n_true < min
            || n_false < min
            || self.regions.region_count() >= self.cfg.split.max_regions
        {
            return None;
        }
        let samples: Vec<(&[f64], bool)> = labeled
            .iter()
            .filter_map(|(id, t)| self.regions.coords(*id).map(|c| (c, *t)))
            .collect();
        let stump = best_stump(&samples, min)?;
        if stump.accuracy < self.cfg.split.min_accuracy {
            return None;
        }
        let members = self.regions.members(s)?;
        let to_new: Vec<InteractionId> = members
            .iter()
            .copied()
            .filter(|id| self.regions.coords(*id).is_some_and(|c| stump.side(c)))
            .collect();
        if to_new.len() < min || members.len() - to_new.len() < min {
            return None;
        }
        let b = self.regions.new_region();
        self.region_born.insert(b, self.recorded);
        self.region_born.insert(s, self.recorded);
        let v = self.planner.value(s);
        self.planner.set_value(b, v);
        let relabels: Vec<(InteractionId, RegionId)> = to_new.iter().map(|id| (*id, b)).collect();
        self.restructure(&relabels, &[s, b]);
        match kind {
            Adaptation::TransitionSplit => self.counts.transition_splits += 1,
            Adaptation::FailureSplit => self.counts.failure_splits += 1,
            Adaptation::RewardSplit => self.counts.reward_splits += 1,
            _ => {}
        }
        self.events.push(AdaptationEvent {
            kind,
            region: s,
            other: b,
        });
        Some(b)
    }

    /// Merge `y` into `x`.
    fn merge(&mut self, x: RegionId, y: RegionId, kind: Adaptation) {
        let relabels: Vec<(InteractionId, RegionId)> = self
            .regions
            .members(y)
            .map(|m| m.iter().map(|id| (*id, x)).collect())
            .unwrap_or_default();
        self.restructure(&relabels, &[x, y]);
        self.region_born.insert(x, self.recorded);
        match kind {
            Adaptation::ChainMerge => self.counts.chain_merges += 1,
            Adaptation::SiblingMerge => self.counts.sibling_merges += 1,
            _ => {}
        }
        self.events.push(AdaptationEvent {
            kind,
            region: x,
            other: y,
        });
    }

    /// Q of every greedy point of s: the discounted return of its trace (the run of
    /// interactions with action a inside s, Eq. (15), (16) applied along the trace) plus the
    /// discounted V of the region the trace leaves to.
    fn trace_values(&self, s: RegionId, a: ActionIdx) -> Vec<(InteractionId, f64)> {
        let beta = self.cfg.beta_per_s;
        let Some(m) = self.regions.members(s) else {
            return Vec::new();
        };
        let mut g: HashMap<InteractionId, f64> = HashMap::new();
        let mut out = Vec::new();
        for id in m.iter().rev() {
            let Some(i) = self.experience.get(id) else {
                continue;
            };
            if i.action != a {
                continue;
            }
            let gamma = i.discount(beta);
            let lambda = (1.0 - gamma) / beta;
            let cont = match self.succ_of.get(id).and_then(|n| g.get(n)) {
                Some(v) => *v,
                None => self
                    .end_label
                    .get(id)
                    .map_or(0.0, |r| self.planner.value(*r)),
            };
            let q = gamma * (i.lump + cont) + lambda * i.rate;
            g.insert(*id, q);
            out.push((*id, q));
        }
        out
    }

    fn on_cooldown(&self, s: RegionId) -> bool {
        self.cooldown.get(&s).is_some_and(|t| self.recorded < *t)
    }

    /// Run the heuristics on region s (after an interaction starting in s with `last`).
    /// Returns the regions whose values need a backup.
    fn adapt(&mut self, s: RegionId, last: ActionIdx, avail: &[ActionIdx]) -> Vec<RegionId> {
        if self.regions.region_count() < self.cfg.split.max_regions && !self.on_cooldown(s) {
            if let Some(b) = self.try_splits(s, last, avail) {
                return vec![s, b];
            }
        }
        self.try_merges(s, avail)
    }

    /// The split heuristics on s, the first that splits wins: transition (Eq. (17), with
    /// QVar of Eq. (18) as its variance, the greedy traces clustered by 2-means), failure
    /// (Eq. (19)), reward (Eq. (20), the last n rates of the action `last` in s).
    fn try_splits(
        &mut self,
        s: RegionId,
        last: ActionIdx,
        avail: &[ActionIdx],
    ) -> Option<RegionId> {
        let mut attempted = false;
        if let Some(a) = self.greedy(s, avail) {
            if let Some(sa) = self.model.sa(s, a) {
                // Transition heuristic, Eq. (17, 18).
                if sa.n >= self.cfg.transition_min_visits {
                    let vmax = self.planner.v_max_abs();
                    let qv = qvar(sa, |r| self.planner.value(r), vmax, self.cfg.beta_per_s);
                    if qv > self.cfg.theta_tv {
                        attempted = true;
                        let tv = self.trace_values(s, a);
                        let qs: Vec<f64> = tv.iter().map(|x| x.1).collect();
                        if let Some(t) = two_means_split(&qs, self.cfg.split.min_points) {
                            let labeled: Vec<(InteractionId, bool)> =
                                tv.iter().map(|(id, q)| (*id, *q > t)).collect();
                            if let Some(b) = self.split(s, &labeled, Adaptation::TransitionSplit) {
                                return Some(b);
                            }
                        }
                    }
                }
                // Failure heuristic, Eq. (19).
                let sa = self.model.sa(s, a)?;
                if sa.failures + sa.successes >= self.cfg.failure_min_signals {
                    if let Some(f) = sa.failure_rate() {
                        if failure_inhomogeneous(f, self.cfg.theta_f) {
                            attempted = true;
                            let labeled: Vec<(InteractionId, bool)> = self
                                .regions
                                .members(s)?
                                .iter()
                                .filter_map(|id| self.experience.get(id))
                                .filter(|i| i.action == a && i.outcome != Outcome::None)
                                .map(|i| (i.id, i.outcome == Outcome::Failure))
                                .collect();
                            if let Some(b) = self.split(s, &labeled, Adaptation::FailureSplit) {
                                return Some(b);
                            }
                        }
                    }
                }
            }
        }
        // Reward heuristic, Eq. (20): the last n reward rates of `last` in s.
        let n = self.cfg.reward_window;
        let window: Vec<(InteractionId, f64)> = {
            let m = self.regions.members(s)?;
            let mut w: Vec<(InteractionId, f64)> = m
                .iter()
                .rev()
                .take(20 * n)
                .filter_map(|id| self.experience.get(id))
                .filter(|i| i.action == last)
                .take(n)
                .map(|i| (i.id, i.rate))
                .collect();
            w.reverse();
            w
        };
        if window.len() == n {
            let rates: Vec<f64> = window.iter().map(|x| x.1).collect();
            if let Some(k) = reward_switch(
                &rates,
                self.cfg.theta_rv,
                self.cfg.reward_var_zero,
                self.cfg.theta_l,
            ) {
                attempted = true;
                // The low-variance part has (nearly) one rate c: every interaction of `last`
                // in s is labelled by whether its rate is c (within 3 sqrt(var_zero)); the
                // split then follows the cut that best reproduces the labels.
                let low = {
                    let (a, b) = rates.split_at(k);
                    let spread = |x: &[f64]| x.iter().map(|v| (v - x[0]).abs()).fold(0.0, f64::max);
                    let part = if spread(a) <= spread(b) { a } else { b };
                    part.iter().sum::<f64>() / part.len() as f64
                };
                let tol = 3.0 * self.cfg.reward_var_zero.sqrt() + 1e-12;
                let labeled: Vec<(InteractionId, bool)> = self
                    .regions
                    .members(s)?
                    .iter()
                    .filter_map(|id| self.experience.get(id))
                    .filter(|i| i.action == last)
                    .map(|i| (i.id, (i.rate - low).abs() > tol))
                    .collect();
                if let Some(b) = self.split(s, &labeled, Adaptation::RewardSplit) {
                    return Some(b);
                }
            }
        }
        if attempted {
            self.cooldown.insert(s, self.recorded + SPLIT_RETRY);
        }
        None
    }

    fn mergeable(&self, r: RegionId, avail: &[ActionIdx]) -> bool {
        let age_ok = self.region_born.get(&r).is_none_or(|b| {
            self.recorded.saturating_sub(*b) >= u64::from(self.cfg.merge.min_visits)
        });
        age_ok
            && self
                .greedy(r, avail)
                .is_some_and(|a| self.model.n(r, a) >= self.cfg.merge.min_visits)
    }

    /// Guard against split/merge oscillation: |V(a) - V(b)| <= merge.value_tolerance * V_max.
    fn values_close(&self, a: RegionId, b: RegionId) -> bool {
        let vmax = self.planner.v_max_abs();
        (self.planner.value(a) - self.planner.value(b)).abs()
            <= self.cfg.merge.value_tolerance * vmax
    }

    /// The simplification heuristic on s: a chain merge (Eq. (22)) or a sibling merge
    /// (Eq. (23)), with succ of Eq. (21), guarded by `values_close`.
    fn try_merges(&mut self, s: RegionId, avail: &[ActionIdx]) -> Vec<RegionId> {
        let pi = |r: RegionId| -> Option<ActionIdx> {
            if self.regions.contains_region(r) {
                self.greedy(r, avail)
            } else {
                None
            }
        };
        let succ = |r: RegionId, a: ActionIdx| -> Option<RegionId> {
            self.model.sa(r, a).and_then(|sa| {
                succ_det(
                    sa,
                    r,
                    self.cfg.p_deterministic,
                    self.cfg.merge.ignores_self_loops,
                )
            })
        };
        // Chain merge, Eq. (22): s as s', or s as s'' (a predecessor as s').
        let mut cands = vec![s];
        cands.extend(self.model.preds(s).map(|((p, _), _)| p).filter(|p| *p != s));
        cands.dedup();
        for x in cands {
            if let Some((a, b)) = chain_merge(x, pi, succ) {
                if self.mergeable(a, avail) && self.mergeable(b, avail) && self.values_close(a, b) {
                    self.merge(a, b, Adaptation::ChainMerge);
                    return vec![a];
                }
            }
        }
        // Sibling merge, Eq. (23).
        if let Some(target) = pi(s).and_then(|a| succ(s, a)) {
            let others: BTreeSet<RegionId> =
                self.model.preds(target).map(|((p, _), _)| p).collect();
            if let Some((a, b)) = sibling_merge(s, others, pi, succ) {
                if self.mergeable(a, avail) && self.mergeable(b, avail) && self.values_close(a, b) {
                    self.merge(a, b, Adaptation::SiblingMerge);
                    return vec![a];
                }
            }
        }
        Vec::new()
    }

    /// Value iteration over all regions (after a restore).
    pub fn solve(&mut self, avail: &[ActionIdx]) {
        let regions: Vec<RegionId> = self.regions.region_ids().collect();
        self.planner
            .solve(&self.model, &regions, avail, &self.plan, 1e-9, 10_000);
    }

    /// Rebuild everything from saved parts: the experience (oldest first), each
    /// interaction's start label and successor link, the pending point and the regions.
    pub(crate) fn restore_parts(&mut self, parts: RestoreParts) -> Result<(), StrategyError> {
        let mut pts: Vec<(InteractionId, Vec<f64>, RegionId)> = parts
            .interactions
            .iter()
            .map(|(i, r)| (i.id, i.start.clone(), *r))
            .collect();
        if let Some((pid, c, r)) = &parts.pending {
            pts.push((*pid, c.clone(), *r));
        }
        self.regions = Regions::restore(
            self.cfg.state_dims.len(),
            &parts.region_ids,
            pts,
            parts.next_region,
        )
        .map_err(|e| self.rerr(e))?;
        self.pending = parts.pending.as_ref().map(|p| p.0);
        self.recorded = parts.recorded;
        self.counts = parts.counts;
        self.experience.clear();
        for (i, _) in parts.interactions {
            self.experience.insert(i.id, i);
        }
        let ids: Vec<InteractionId> = self.experience.keys().copied().collect();
        for id in ids {
            let next = id + 1;
            if self.regions.region_of_point(next).is_some() {
                self.succ_of.insert(id, next);
                self.pred_of.insert(next, id);
                if let Some(l) = self.regions.region_of_point(next) {
                    self.end_label.insert(id, l);
                }
            } else {
                self.dangling.insert(id);
                if let Some(i) = self.experience.get(&id) {
                    let l = self.regions.lookup(&i.end);
                    self.end_label.insert(id, l);
                }
            }
            if let Some(c) = self.experience.get(&id).and_then(|i| self.contribution(i)) {
                self.model.add(&c);
            }
        }
        for r in self.regions.region_ids().collect::<Vec<_>>() {
            self.region_born.insert(r, self.recorded);
        }
        for (r, v) in parts.values {
            if self.regions.contains_region(r) {
                self.planner.set_value(r, v);
            }
        }
        Ok(())
    }
}

/// Saved parts a strategy is rebuilt from (see [`crate::persist`]).
pub(crate) struct RestoreParts {
    pub interactions: Vec<(Interaction, RegionId)>,
    pub pending: Option<(InteractionId, Vec<f64>, RegionId)>,
    pub region_ids: Vec<RegionId>,
    pub next_region: RegionId,
    pub values: Vec<(RegionId, f64)>,
    pub recorded: u64,
    pub counts: AdaptationCounts,
}
