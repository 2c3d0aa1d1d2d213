//! Values and policy by Eq. (9) and (10), kept current by prioritized sweeping (Moore &
//! Atkeson 1993): after a model change the changed region is backed up, its predecessors
//! are queued with priority P(s|p, a) gamma(p, a, s) |delta V|, and at most
//! `max_backups` queued regions are backed up per event.
//!
//! A backup of s solves the self-transition exactly: writing the Eq. (9) term of action a
//! as c_a + k_a V(s) with k_a = P(s|s, a) gamma(s, a, s) < 1, the fixed point of
//! V(s) = max_a (c_a + k_a V(s)) is V(s) = max_a c_a / (1 - k_a). It is the same fixed point
//! as Eq. (9), reached in one backup instead of many when a region's self-transitions
//! dominate (they do in large regions).
//!
//! Exploration (the paper leaves it open), with [`crate::config::ExplorationKind::Optimism`]:
//! a pair (s, a) with n(s, a) < `optimism.visits` is valued max(`optimism.value`,
//! max_s |V(s)|) (c = that value, k = 0): an untried skill looks at least as good as the
//! best region, so it is tried in each region, and optimism propagates to predecessors
//! through the backups, as in Moore & Atkeson's prioritized sweeping. With
//! `optimism.in_backups: false` the optimism stays local: a backup uses the learned models
//! of the pairs tried at least once (V = 0 while none is), and the optimistic value only
//! ranks the untried pairs of the region where the decision is made.
//!
//! With [`crate::config::ExplorationKind::OptimisticPrior`] the optimistic value is a
//! prior worth n0 = `optimism.visits` visits: Q(s, a) = w V_opt + (1 - w) Q_model(s, a),
//! w = n0 / (n0 + n(s, a)), split as c + k V(s) like every other term.

use crate::config::ExplorationKind;
use crate::interaction::{ActionIdx, TRAIN_IDX};
use crate::model::{Model, SaStats};
use crate::regions::RegionId;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// Parameters of planning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanParams {
    /// beta, 1/s.
    pub beta_per_s: f64,
    /// Exploration scheme.
    pub exploration: ExplorationKind,
    /// Value of an untried pair (optimism).
    pub optimistic_value: f64,
    /// A pair is untried while n(s, a) < this (optimism).
    pub optimism_visits: u32,
    /// (s, `train`) is untried while n(s, train) < this.
    pub train_optimism_visits: u32,
    /// (s, a) of a skill on two or more target objects is untried while n(s, a) < this
    /// (see [`Planner::set_multi_target`]).
    pub multi_target_optimism_visits: u32,
    /// Untried pairs are optimistic in backups too (else only in decisions).
    pub optimism_in_backups: bool,
    /// Priorities below this are not queued.
    pub sweep_epsilon: f64,
    /// Backups per event.
    pub max_backups: usize,
}

/// The Eq. (10) term of one action: R-hat(s, a) + sum_s' P(s'|s, a) gamma(s, a, s') V(s'),
/// the term maximised in the Eq. (9) backup.
pub fn q_value(sa: &SaStats, v: impl Fn(RegionId) -> f64, beta_per_s: f64) -> f64 {
    sa.r_hat(beta_per_s)
        + sa.succ
            .keys()
            .map(|s2| sa.p(*s2) * sa.succ[s2].gamma_hat * v(*s2))
            .sum::<f64>()
}

/// The Eq. (10) term of action a in s split as c + k V(s) (k: the self-transition part).
fn q_parts(sa: &SaStats, s: RegionId, v: &HashMap<RegionId, f64>, beta_per_s: f64) -> (f64, f64) {
    let mut c = sa.r_hat(beta_per_s);
    let mut k = 0.0;
    for (s2, t) in &sa.succ {
        let w = sa.p(*s2) * t.gamma_hat;
        if *s2 == s {
            k += w;
        } else {
            c += w * v.get(s2).copied().unwrap_or(0.0);
        }
    }
    (c, k.min(1.0 - 1e-9))
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry(f64, RegionId);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0).then_with(|| o.1.cmp(&self.1))
    }
}

/// V per region and the prioritized sweeping queue.
///
/// V(s) estimates the value V_pi(s) of Eq. (7), (8) (the expected discounted lump sums and
/// reward rates from s under pi) as the fixed point of the Eq. (9) backups.
#[derive(Debug, Clone, Default)]
pub struct Planner {
    v: HashMap<RegionId, f64>,
    heap: BinaryHeap<Entry>,
    prio: HashMap<RegionId, f64>,
    v_max: f64,
    /// Per action index: a skill on two or more target objects.
    multi_target: Vec<bool>,
    /// Backups done since creation.
    pub backups_total: u64,
}

impl Planner {
    /// No values (every V = 0).
    pub fn new() -> Self {
        Self::default()
    }

    /// Which actions (by index) are skills on two or more target objects: their pairs use
    /// `multi_target_optimism_visits` as the optimism bound. Actions past the end of
    /// `flags` use `optimism_visits`.
    pub fn set_multi_target(&mut self, flags: Vec<bool>) {
        self.multi_target = flags;
    }

    /// Number of actions [`Planner::set_multi_target`] described.
    pub fn multi_target_len(&self) -> usize {
        self.multi_target.len()
    }

    /// The optimism bound of action `a`: (s, a) is untried while n(s, a) is below it.
    pub fn optimism_visits(&self, a: ActionIdx, p: &PlanParams) -> u32 {
        if a == TRAIN_IDX {
            p.train_optimism_visits
        } else if self.multi_target.get(a as usize).copied().unwrap_or(false) {
            p.multi_target_optimism_visits
        } else {
            p.optimism_visits
        }
    }

    /// V(s), the estimate of V_pi(s) of Eq. (7), (8) (0 for an unknown region).
    pub fn value(&self, s: RegionId) -> f64 {
        self.v.get(&s).copied().unwrap_or(0.0)
    }

    /// Set V(s).
    pub fn set_value(&mut self, s: RegionId, v: f64) {
        self.v.insert(s, v);
        self.v_max = self.v_max.max(v.abs());
    }

    /// Forget a region.
    pub fn remove_region(&mut self, s: RegionId) {
        self.v.remove(&s);
        self.prio.remove(&s);
    }

    /// All values.
    pub fn values(&self) -> &HashMap<RegionId, f64> {
        &self.v
    }

    /// max_s |V(s)| (V_max of Eq. (18); the absolute value keeps it meaningful when every
    /// value is negative).
    pub fn v_max_abs(&self) -> f64 {
        self.v.values().fold(0.0, |m, v| m.max(v.abs()))
    }

    /// (action, c, k) of every available action in s: Q(s, a) = c + k V(s).
    fn parts(
        &self,
        model: &Model,
        s: RegionId,
        avail: &[ActionIdx],
        p: &PlanParams,
        optimism: bool,
    ) -> Vec<(ActionIdx, f64, f64)> {
        let mut out = Vec::with_capacity(avail.len());
        let optimistic = p.optimistic_value.max(self.v_max);
        for &a in avail {
            let sa = model.sa(s, a).filter(|x| x.n > 0);
            let visits = self.optimism_visits(a, p);
            match (p.exploration, sa) {
                (ExplorationKind::Optimism | ExplorationKind::OptimismEpsilon, sa)
                    if optimism && sa.map_or(0, |x| x.n) < visits =>
                {
                    out.push((a, optimistic, 0.0))
                }
                (ExplorationKind::OptimisticPrior, None) if optimism && visits > 0 => {
                    out.push((a, optimistic, 0.0))
                }
                (ExplorationKind::OptimisticPrior, Some(sa)) if optimism && visits > 0 => {
                    // Q = w V_opt + (1 - w)(c + k V(s)), w = n0 / (n0 + n)
                    let (c, k) = q_parts(sa, s, &self.v, p.beta_per_s);
                    let w = f64::from(visits) / (f64::from(visits) + f64::from(sa.n));
                    out.push((a, w * optimistic + (1.0 - w) * c, (1.0 - w) * k));
                }
                (_, Some(sa)) => {
                    let (c, k) = q_parts(sa, s, &self.v, p.beta_per_s);
                    out.push((a, c, k));
                }
                (_, None) => {}
            }
        }
        out
    }

    /// Q(s, a) of every available action (Eq. (10) terms, with the current V and exploration
    /// values), in the order of `avail`.
    pub fn q_values(
        &self,
        model: &Model,
        s: RegionId,
        avail: &[ActionIdx],
        p: &PlanParams,
    ) -> Vec<(ActionIdx, f64)> {
        let vs = self.value(s);
        self.parts(model, s, avail, p, true)
            .into_iter()
            .map(|(a, c, k)| (a, c + k * vs))
            .collect()
    }

    /// The policy pi(s) of Eq. (3), by Eq. (10), and its Q; ties go to the earlier action.
    /// With no tried action (epsilon-greedy) the first available action.
    pub fn greedy(
        &self,
        model: &Model,
        s: RegionId,
        avail: &[ActionIdx],
        p: &PlanParams,
    ) -> Option<(ActionIdx, f64)> {
        let q = self.q_values(model, s, avail, p);
        let mut best: Option<(ActionIdx, f64)> = None;
        for (a, v) in q {
            if best.is_none_or(|(_, b)| v > b) {
                best = Some((a, v));
            }
        }
        best.or_else(|| avail.first().map(|a| (*a, 0.0)))
    }

    /// Back up s by Eq. (9) (self-transition solved exactly); returns |delta V|.
    pub fn backup(
        &mut self,
        model: &Model,
        s: RegionId,
        avail: &[ActionIdx],
        p: &PlanParams,
    ) -> f64 {
        self.backups_total += 1;
        let parts = self.parts(model, s, avail, p, p.optimism_in_backups);
        let new = parts
            .iter()
            .map(|(_, c, k)| c / (1.0 - k))
            .fold(f64::NEG_INFINITY, f64::max);
        let new = if new.is_finite() { new } else { 0.0 };
        let old = self.v.insert(s, new).unwrap_or(0.0);
        self.v_max = self.v_max.max(new.abs());
        (new - old).abs()
    }

    fn queue_preds(&mut self, model: &Model, s: RegionId, dv: f64, eps: f64) {
        for ((pr, a), _) in model.preds(s) {
            if pr == s {
                continue;
            }
            if let Some(sa) = model.sa(pr, a) {
                let g = sa.succ.get(&s).map_or(0.0, |t| t.gamma_hat);
                let prio = sa.p(s) * g * dv;
                if prio > eps && prio > self.prio.get(&pr).copied().unwrap_or(0.0) {
                    self.prio.insert(pr, prio);
                    self.heap.push(Entry(prio, pr));
                }
            }
        }
    }

    /// Queue a region with a priority.
    pub fn enqueue(&mut self, s: RegionId, prio: f64) {
        if prio > self.prio.get(&s).copied().unwrap_or(0.0) {
            self.prio.insert(s, prio);
            self.heap.push(Entry(prio, s));
        }
    }

    /// Prioritized sweeping after the model changed in `changed`: back them up, queue their
    /// predecessors, then back up at most `max_backups` queued regions (Eq. (9) backups).
    /// Returns the backups done.
    pub fn sweep(
        &mut self,
        model: &Model,
        changed: &[RegionId],
        avail: &[ActionIdx],
        p: &PlanParams,
    ) -> usize {
        self.v_max = self.v_max_abs();
        let mut done = 0;
        for &s in changed {
            let dv = self.backup(model, s, avail, p);
            done += 1;
            self.prio.remove(&s);
            self.queue_preds(model, s, dv.max(p.sweep_epsilon * 2.0), p.sweep_epsilon);
        }
        let mut k = 0;
        while k < p.max_backups {
            let Some(Entry(pr, s)) = self.heap.pop() else {
                break;
            };
            match self.prio.get(&s) {
                Some(q) if *q == pr => {}
                _ => continue, // stale entry
            }
            self.prio.remove(&s);
            let dv = self.backup(model, s, avail, p);
            done += 1;
            k += 1;
            self.queue_preds(model, s, dv, p.sweep_epsilon);
        }
        done
    }

    /// Number of regions queued.
    pub fn queued(&self) -> usize {
        self.prio.len()
    }

    /// Back up every region until |delta V| < tol or `max_sweeps` passes (value iteration;
    /// used after a restore and in tests).
    pub fn solve(
        &mut self,
        model: &Model,
        regions: &[RegionId],
        avail: &[ActionIdx],
        p: &PlanParams,
        tol: f64,
        max_sweeps: usize,
    ) {
        for _ in 0..max_sweeps {
            let mut d: f64 = 0.0;
            for &s in regions {
                d = d.max(self.backup(model, s, avail, p));
            }
            if d < tol {
                break;
            }
        }
        self.heap.clear();
        self.prio.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::interaction::Outcome;
    use crate::model::Contribution;

    const P: PlanParams = PlanParams {
        beta_per_s: 0.1,
        exploration: ExplorationKind::EpsilonGreedy,
        optimistic_value: 100.0,
        optimism_visits: 1,
        train_optimism_visits: 1,
        multi_target_optimism_visits: 1,
        optimism_in_backups: true,
        sweep_epsilon: 1e-9,
        max_backups: 100,
    };

    /// `P` with optimism (1 visit).
    const OPTIMISM: PlanParams = PlanParams {
        exploration: ExplorationKind::Optimism,
        ..P
    };

    fn add(
        m: &mut Model,
        from: RegionId,
        a: ActionIdx,
        to: RegionId,
        d: f64,
        lump: f64,
        rate: f64,
    ) {
        m.add(&Contribution {
            from,
            action: a,
            to,
            discount: (-0.1 * d).exp(),
            lump,
            rate,
            outcome: Outcome::None,
        });
    }

    /// Two regions: in 0, action 0 goes to 1 in 10 s with lump 10; action 1 stays in 0 for 10 s with rate 1.
    /// In 1, action 0 goes back to 0 in 10 s with nothing.
    fn world() -> Model {
        let mut m = Model::new();
        add(&mut m, 0, 0, 1, 10.0, 10.0, 0.0);
        add(&mut m, 0, 1, 0, 10.0, 0.0, 1.0);
        add(&mut m, 1, 0, 0, 10.0, 0.0, 0.0);
        m
    }

    #[test]
    fn eq9_fixed_point_by_hand() {
        let m = world();
        let g = (-1.0f64).exp();
        let lam = (1.0 - g) / 0.1;
        // V0 = max(g (10 + V1), lam * 1 + g V0), V1 = g V0.
        // Action 0 forever: V0 = 10 g / (1 - g^2); action 1 forever: V0 = lam / (1 - g).
        let v_a0 = 10.0 * g / (1.0 - g * g);
        let v_a1 = lam / (1.0 - g);
        let want = v_a0.max(v_a1);
        let mut pl = Planner::new();
        pl.solve(&m, &[0, 1], &[0, 1], &P, 1e-12, 1000);
        assert!(
            (pl.value(0) - want).abs() < 1e-6,
            "{} vs {}",
            pl.value(0),
            want
        );
        assert!((pl.value(1) - g * want).abs() < 1e-6);
        // Eq. 9 holds at the fixed point
        let v = |s: RegionId| pl.value(s);
        let q0 = q_value(m.sa(0, 0).unwrap(), v, 0.1);
        let q1 = q_value(m.sa(0, 1).unwrap(), v, 0.1);
        assert!((q0.max(q1) - pl.value(0)).abs() < 1e-6);
        // Eq. 10: lam/(1-g) = 10 > 10 g/(1-g^2) = 4.25: action 1
        assert_eq!(pl.greedy(&m, 0, &[0, 1], &P).unwrap().0, 1);
    }

    #[test]
    fn sweeping_reaches_the_value_iteration_result() {
        // chain 0 -> 1 -> 2 -> 3, lump 100 on reaching 3, 3 stays.
        let mut m = Model::new();
        for s in 0..3 {
            add(
                &mut m,
                s,
                0,
                s + 1,
                5.0,
                if s == 2 { 100.0 } else { 0.0 },
                0.0,
            );
        }
        add(&mut m, 3, 0, 3, 5.0, 0.0, 0.0);
        let mut pl = Planner::new();
        // events arrive at the end of the chain, as learning would
        let n = pl.sweep(&m, &[2], &[0], &P);
        assert!(n >= 3, "backed up predecessors too: {n}");
        let g = (-0.5f64).exp();
        assert!((pl.value(2) - 100.0 * g).abs() < 1e-9);
        assert!((pl.value(1) - 100.0 * g * g).abs() < 1e-9);
        assert!((pl.value(0) - 100.0 * g * g * g).abs() < 1e-9);
        let mut vi = Planner::new();
        vi.solve(&m, &[0, 1, 2, 3], &[0], &P, 1e-12, 100);
        for s in 0..4 {
            assert!((vi.value(s) - pl.value(s)).abs() < 1e-9);
        }
    }

    #[test]
    fn bounded_backups_per_event() {
        let mut m = Model::new();
        for s in 0..50 {
            add(
                &mut m,
                s,
                0,
                s + 1,
                1.0,
                if s == 49 { 10.0 } else { 0.0 },
                0.0,
            );
        }
        let p = PlanParams {
            max_backups: 5,
            ..P
        };
        let mut pl = Planner::new();
        assert_eq!(pl.sweep(&m, &[49], &[0], &p), 6);
        assert!(pl.queued() > 0);
        // the rest is done by later events
        for _ in 0..20 {
            pl.sweep(&m, &[], &[0], &p);
        }
        assert!(pl.value(0) > 0.0);
    }

    #[test]
    fn optimism_for_untried_pairs() {
        let m = world();
        let p = OPTIMISM;
        let pl = Planner::new();
        // action 2 is untried everywhere: it is greedy with the optimistic value
        assert_eq!(pl.greedy(&m, 0, &[0, 1, 2], &p), Some((2, 100.0)));
        let p2 = PlanParams {
            optimism_visits: 2,
            train_optimism_visits: 2,
            ..p
        };
        // with 2 visits needed, action 0 (1 visit) is optimistic too; ties go to the earlier
        assert_eq!(pl.greedy(&m, 0, &[0, 1, 2], &p2), Some((0, 100.0)));
        // action 0 is `train`: with its own bound of 1 visit it is trusted, and the greedy
        // choice goes to another optimistic action
        let p3 = PlanParams {
            train_optimism_visits: 1,
            ..p2
        };
        let (a, q) = pl.greedy(&m, 0, &[0, 1, 2], &p3).unwrap();
        assert_ne!(a, TRAIN_IDX);
        assert_eq!(q, 100.0);
    }

    #[test]
    fn multi_target_skills_have_their_own_bound() {
        let m = world();
        let p = PlanParams {
            optimism_visits: 1,
            train_optimism_visits: 1,
            multi_target_optimism_visits: 2,
            ..OPTIMISM
        };
        let mut pl = Planner::new();
        // no flags: action 1 (1 visit) is trusted, only the untried action 2 is optimistic
        assert_eq!(pl.optimism_visits(1, &p), 1);
        assert_eq!(pl.greedy(&m, 0, &[1, 2], &p), Some((2, 100.0)));
        // action 1 on several targets: 2 visits needed, so it is optimistic too and, the
        // earlier of the tie, greedy
        pl.set_multi_target(vec![false, true, false]);
        assert_eq!(pl.multi_target_len(), 3);
        assert_eq!(pl.optimism_visits(1, &p), 2);
        assert_eq!(pl.optimism_visits(0, &p), 1);
        assert_eq!(pl.optimism_visits(7, &p), 1);
        assert_eq!(pl.greedy(&m, 0, &[1, 2], &p), Some((1, 100.0)));
    }

    #[test]
    fn optimistic_prior_fades_with_visits() {
        let m = world();
        let pl = Planner::new();
        let p = PlanParams {
            exploration: ExplorationKind::OptimisticPrior,
            optimism_visits: 3,
            train_optimism_visits: 3,
            ..P
        };
        let q = pl.q_values(&m, 0, &[0, 1, 2], &p);
        let model = pl.q_values(&m, 0, &[0, 1], &P);
        // untried action 2: the optimistic value; tried actions (1 visit each): a quarter
        // of their model value and three quarters of the optimistic value
        assert_eq!(q[2], (2, 100.0));
        for i in 0..2 {
            let want = 0.75 * 100.0 + 0.25 * model[i].1;
            assert!((q[i].1 - want).abs() < 1e-9, "{:?} vs {want}", q[i]);
        }
        // no prior (0 visits): the model alone, untried pairs left out
        let none = PlanParams {
            optimism_visits: 0,
            train_optimism_visits: 0,
            ..p
        };
        assert_eq!(pl.q_values(&m, 0, &[0, 1, 2], &none), model);
    }

    #[test]
    fn local_optimism_stays_out_of_the_backups() {
        let m = world();
        let p = OPTIMISM;
        // action 2 untried in region 1: with optimism in the backups V(1) >= 100 and it
        // propagates to region 0 (whose own actions are tried)
        let mut pl = Planner::new();
        pl.solve(&m, &[0, 1], &[0, 1, 2], &p, 1e-12, 1000);
        assert!(pl.value(1) >= 100.0, "{}", pl.value(1));
        assert!(pl.value(0) > 10.0, "{}", pl.value(0));
        // local: both values are the learned models' (as without action 2), and the
        // decision in region 1 still tries an untried action (1 and 2 are; ties go to the
        // earlier) at the optimistic value
        let local = PlanParams {
            optimism_in_backups: false,
            ..p
        };
        let mut pl_local = Planner::new();
        pl_local.solve(&m, &[0, 1], &[0, 1, 2], &local, 1e-12, 1000);
        let mut pl_models = Planner::new();
        pl_models.solve(&m, &[0, 1], &[0, 1], &P, 1e-12, 1000);
        for s in 0..2 {
            assert!((pl_local.value(s) - pl_models.value(s)).abs() < 1e-9);
        }
        assert_eq!(pl_local.greedy(&m, 1, &[0, 1, 2], &local), Some((1, 100.0)));
        assert_eq!(pl_local.greedy(&m, 1, &[0, 2], &local), Some((2, 100.0)));
    }
}
