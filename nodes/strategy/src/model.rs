//! The SMDP model (Sec. III-B.1), estimated non-parametrically from the interactions
//! (Kochenderfer): per (s, a, s') the count n, gamma-hat by Eq. (12), the accumulated
//! lump-sum reward sigma_r and the sum of reward rates sigma_rho; per (s, a) the count
//! n(s, a), P(s'|s, a) = n(s, a, s') / n(s, a), R-hat by Eq. (13), and the failure and
//! success counts of the failure heuristic (Eq. (19)).
//!
//! Every statistic is updated incrementally when one interaction is added or removed
//! (removal is the algebraic inverse of Eq. (12)), so the experience heuristic and region
//! splits touch only the interactions concerned.

use crate::interaction::{ActionIdx, Outcome};
use crate::regions::RegionId;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// Statistics of one (s, a, s').
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TransStats {
    /// n(s, a, s').
    pub n: u32,
    /// gamma-hat(s, a, s') of Eq. (12): the estimate of gamma(s, a, s') of Eq. (5).
    pub gamma_hat: f64,
    /// sigma_r: accumulated lump-sum reward.
    pub sigma_r: f64,
    /// sigma_rho: sum of the reward rates.
    pub sigma_rho: f64,
}

impl TransStats {
    /// Add one transition with discount sample e^{-beta t} (Eq. (12)), lump r and rate rho.
    pub fn add(&mut self, discount: f64, lump: f64, rate: f64) {
        self.n += 1;
        // Eq. (12): gamma <- gamma + (e^{-beta t} - gamma) / n
        self.gamma_hat += (discount - self.gamma_hat) / f64::from(self.n);
        self.sigma_r += lump;
        self.sigma_rho += rate;
    }

    /// Remove one transition added before (inverse of Eq. (12)).
    pub fn remove(&mut self, discount: f64, lump: f64, rate: f64) {
        if self.n <= 1 {
            *self = Self::default();
            return;
        }
        let n = f64::from(self.n);
        self.gamma_hat = (n * self.gamma_hat - discount) / (n - 1.0);
        self.n -= 1;
        self.sigma_r -= lump;
        self.sigma_rho -= rate;
    }

    /// lambda = (1 - gamma) / beta (Sec. III-B.1, from Eq. (6)).
    pub fn lambda(&self, beta_per_s: f64) -> f64 {
        (1.0 - self.gamma_hat) / beta_per_s
    }

    /// Mean lump-sum reward r(s, a, s').
    pub fn mean_lump(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sigma_r / f64::from(self.n)
        }
    }

    /// Mean reward rate rho(s, a, s').
    pub fn mean_rate(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else {
            self.sigma_rho / f64::from(self.n)
        }
    }

    /// Eq. (13) summand: gamma (sigma_r - sigma_rho / beta) + sigma_rho / beta.
    pub fn reward_sum(&self, beta_per_s: f64) -> f64 {
        self.gamma_hat * (self.sigma_r - self.sigma_rho / beta_per_s) + self.sigma_rho / beta_per_s
    }
}

/// Statistics of one (s, a).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SaStats {
    /// n(s, a).
    pub n: u32,
    /// Per successor region s'.
    pub succ: BTreeMap<RegionId, TransStats>,
    /// Interactions of (s, a) whose command failed.
    pub failures: u32,
    /// Interactions of (s, a) whose command succeeded.
    pub successes: u32,
}

impl SaStats {
    /// P(s'|s, a) = n(s, a, s') / n(s, a).
    pub fn p(&self, s2: RegionId) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        self.succ
            .get(&s2)
            .map_or(0.0, |t| f64::from(t.n) / f64::from(self.n))
    }

    /// R-hat(s, a) by Eq. (13): (1/n(s,a)) sum_s' (gamma (sigma_r - sigma_rho/beta) + sigma_rho/beta).
    /// Equal to Eq. (11), sum_s' P(s'|s, a) (gamma r + lambda rho) with the mean r and rho of
    /// each (s, a, s') and lambda = (1 - gamma) / beta.
    pub fn r_hat(&self, beta_per_s: f64) -> f64 {
        if self.n == 0 {
            return 0.0;
        }
        self.succ
            .values()
            .map(|t| t.reward_sum(beta_per_s))
            .sum::<f64>()
            / f64::from(self.n)
    }

    /// Q(s, a, s') by Eq. (15), (16): gamma (r + V(s')) + lambda rho, with the mean r and rho of (s, a, s').
    pub fn q_to(&self, s2: RegionId, v_s2: f64, beta_per_s: f64) -> f64 {
        match self.succ.get(&s2) {
            Some(t) => t.gamma_hat * (t.mean_lump() + v_s2) + t.lambda(beta_per_s) * t.mean_rate(),
            None => 0.0,
        }
    }

    /// Failure rate f of Eq. (19): failures / (failures + successes); None without signals.
    pub fn failure_rate(&self) -> Option<f64> {
        let t = self.failures + self.successes;
        (t > 0).then(|| f64::from(self.failures) / f64::from(t))
    }

    /// True when nothing is counted.
    pub fn is_empty(&self) -> bool {
        self.n == 0 && self.failures == 0 && self.successes == 0
    }
}

/// One interaction's contribution to the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contribution {
    /// s.
    pub from: RegionId,
    /// a.
    pub action: ActionIdx,
    /// s'.
    pub to: RegionId,
    /// e^{-beta d}.
    pub discount: f64,
    /// r.
    pub lump: f64,
    /// rho.
    pub rate: f64,
    /// Command outcome (failure heuristic).
    pub outcome: Outcome,
}

/// The model: statistics per (s, a) and the predecessor index (which (p, a) lead to s).
#[derive(Debug, Clone, Default)]
pub struct Model {
    sa: HashMap<RegionId, BTreeMap<ActionIdx, SaStats>>,
    preds: HashMap<RegionId, BTreeMap<(RegionId, ActionIdx), u32>>,
}

impl Model {
    /// An empty model.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add one interaction's contribution.
    pub fn add(&mut self, c: &Contribution) {
        let sa = self
            .sa
            .entry(c.from)
            .or_default()
            .entry(c.action)
            .or_default();
        sa.n += 1;
        sa.succ
            .entry(c.to)
            .or_default()
            .add(c.discount, c.lump, c.rate);
        match c.outcome {
            Outcome::Failure => sa.failures += 1,
            Outcome::Success => sa.successes += 1,
            Outcome::None => {}
        }
        *self
            .preds
            .entry(c.to)
            .or_default()
            .entry((c.from, c.action))
            .or_default() += 1;
    }

    /// Remove a contribution added before.
    pub fn remove(&mut self, c: &Contribution) {
        if let Some(m) = self.sa.get_mut(&c.from) {
            if let Some(sa) = m.get_mut(&c.action) {
                sa.n = sa.n.saturating_sub(1);
                if let Some(t) = sa.succ.get_mut(&c.to) {
                    t.remove(c.discount, c.lump, c.rate);
                    if t.n == 0 {
                        sa.succ.remove(&c.to);
                    }
                }
                match c.outcome {
                    Outcome::Failure => sa.failures = sa.failures.saturating_sub(1),
                    Outcome::Success => sa.successes = sa.successes.saturating_sub(1),
                    Outcome::None => {}
                }
                if sa.is_empty() {
                    m.remove(&c.action);
                }
            }
            if m.is_empty() {
                self.sa.remove(&c.from);
            }
        }
        if let Some(p) = self.preds.get_mut(&c.to) {
            if let Some(k) = p.get_mut(&(c.from, c.action)) {
                *k = k.saturating_sub(1);
                if *k == 0 {
                    p.remove(&(c.from, c.action));
                }
            }
            if p.is_empty() {
                self.preds.remove(&c.to);
            }
        }
    }

    /// Change the outcome of a counted contribution (the command's outcome arrived).
    pub fn set_outcome(&mut self, from: RegionId, action: ActionIdx, old: Outcome, new: Outcome) {
        if let Some(sa) = self.sa.get_mut(&from).and_then(|m| m.get_mut(&action)) {
            match old {
                Outcome::Failure => sa.failures = sa.failures.saturating_sub(1),
                Outcome::Success => sa.successes = sa.successes.saturating_sub(1),
                Outcome::None => {}
            }
            match new {
                Outcome::Failure => sa.failures += 1,
                Outcome::Success => sa.successes += 1,
                Outcome::None => {}
            }
        }
    }

    /// Statistics of (s, a).
    pub fn sa(&self, s: RegionId, a: ActionIdx) -> Option<&SaStats> {
        self.sa.get(&s).and_then(|m| m.get(&a))
    }

    /// n(s, a), 0 when untried.
    pub fn n(&self, s: RegionId, a: ActionIdx) -> u32 {
        self.sa(s, a).map_or(0, |x| x.n)
    }

    /// All tried actions of s.
    pub fn actions_of(&self, s: RegionId) -> impl Iterator<Item = (ActionIdx, &SaStats)> {
        self.sa
            .get(&s)
            .into_iter()
            .flat_map(|m| m.iter().map(|(a, x)| (*a, x)))
    }

    /// The (p, a) pairs with a transition into s, with their counts n(p, a, s).
    pub fn preds(&self, s: RegionId) -> impl Iterator<Item = ((RegionId, ActionIdx), u32)> + '_ {
        self.preds
            .get(&s)
            .into_iter()
            .flat_map(|m| m.iter().map(|(k, v)| (*k, *v)))
    }

    /// True when no statistic mentions s (as start or successor).
    pub fn is_unused(&self, s: RegionId) -> bool {
        !self.sa.contains_key(&s) && !self.preds.contains_key(&s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(from: RegionId, to: RegionId, d: f64, lump: f64, rate: f64) -> Contribution {
        Contribution {
            from,
            action: 0,
            to,
            discount: (-0.1f64 * d).exp(),
            lump,
            rate,
            outcome: Outcome::None,
        }
    }

    #[test]
    fn eq12_is_the_running_mean_of_discount_samples() {
        let mut t = TransStats::default();
        let samples = [0.9, 0.5, 0.7];
        for s in samples {
            t.add(s, 0.0, 0.0);
        }
        // hand: 0.9; 0.9 + (0.5-0.9)/2 = 0.7; 0.7 + (0.7-0.7)/3 = 0.7
        assert!((t.gamma_hat - 0.7).abs() < 1e-12);
        t.remove(0.5, 0.0, 0.0);
        assert!((t.gamma_hat - 0.8).abs() < 1e-12);
        assert_eq!(t.n, 2);
        assert!((t.lambda(0.1) - 2.0).abs() < 1e-9, "lambda = (1 - 0.8)/0.1");
    }

    #[test]
    fn eq13_reward_estimate_by_hand() {
        // Two transitions 0 -> 1 with d = 10 s (gamma = e^-1), r = 10 and 0, rho = 1 and 3;
        // one transition 0 -> 0 with d = 0 (gamma = 1), r = 5, rho = 0.
        let mut m = Model::new();
        m.add(&c(0, 1, 10.0, 10.0, 1.0));
        m.add(&c(0, 1, 10.0, 0.0, 3.0));
        m.add(&c(0, 0, 0.0, 5.0, 0.0));
        let sa = m.sa(0, 0).unwrap();
        let g = (-1.0f64).exp();
        let beta = 0.1;
        // Eq. 13: (1/3) [ g (10 - 4/0.1) + 4/0.1  +  1 (5 - 0) + 0 ]
        let want = (g * (10.0 - 40.0) + 40.0 + 5.0) / 3.0;
        assert!((sa.r_hat(beta) - want).abs() < 1e-9);
        // Same as Eq. (11) per transition: sum P (gamma r + lambda rho)
        let lam = (1.0 - g) / beta;
        let eq11 = (2.0 / 3.0) * (g * 5.0 + lam * 2.0) + (1.0 / 3.0) * (5.0);
        assert!((sa.r_hat(beta) - eq11).abs() < 1e-9);
        assert!((sa.p(1) - 2.0 / 3.0).abs() < 1e-12);
        // Eq. 15/16 with V(1) = 7: gamma (r + V) + lambda rho
        assert!((sa.q_to(1, 7.0, beta) - (g * (5.0 + 7.0) + lam * 2.0)).abs() < 1e-9);
        assert_eq!(m.preds(1).collect::<Vec<_>>(), vec![((0, 0), 2)]);
    }

    #[test]
    fn remove_undoes_add() {
        let mut m = Model::new();
        let a = c(0, 1, 3.0, 1.0, 0.5);
        let b = Contribution {
            outcome: Outcome::Failure,
            ..c(0, 2, 1.0, 0.0, 0.1)
        };
        m.add(&a);
        m.add(&b);
        assert_eq!(m.sa(0, 0).unwrap().failure_rate(), Some(1.0));
        m.set_outcome(0, 0, Outcome::None, Outcome::Success);
        assert_eq!(m.sa(0, 0).unwrap().failure_rate(), Some(0.5));
        m.set_outcome(0, 0, Outcome::Success, Outcome::None);
        m.remove(&b);
        m.remove(&a);
        assert!(m.sa(0, 0).is_none());
        assert!(m.is_unused(0) && m.is_unused(1) && m.is_unused(2));
    }
}
