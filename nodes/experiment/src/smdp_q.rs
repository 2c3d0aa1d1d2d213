//! The model-free peer of the `smdp-q` condition: SMDP Q-learning (Bradtke & Duff 1995)
//! over a fixed set of options (the handcrafted skills) on a uniform grid of the same state
//! the strategy layer sees, with continuous-time discounting exp(-beta * tau) as in the
//! paper's Eq. (11)-(12), and epsilon-greedy exploration with a decaying epsilon.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Parameters of the SMDP Q-learner.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SmdpQConfig {
    /// Lower bound of each state dimension (values below fall into the first cell).
    pub low: Vec<f64>,
    /// Upper bound of each state dimension (values above fall into the last cell).
    pub high: Vec<f64>,
    /// Cells per dimension.
    pub cells: Vec<usize>,
    /// Number of options (actions).
    pub actions: usize,
    /// Learning rate alpha.
    pub alpha: f64,
    /// Discount rate beta in 1/s (gamma(tau) = exp(-beta tau)).
    pub beta_per_s: f64,
    /// Initial epsilon.
    pub epsilon_start: f64,
    /// Epsilon after `epsilon_decay_options` decisions and on (linear decay).
    pub epsilon_end: f64,
    /// Decisions over which epsilon decays.
    pub epsilon_decay_options: u64,
    /// Initial Q value (optimism when positive).
    pub q_init: f64,
}

/// Error building the learner.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SmdpQError {
    /// low, high and cells differ in length, or a dimension is empty.
    #[error("smdp-q grid: low ({low}), high ({high}) and cells ({cells}) must have one equal, non-zero length")]
    Shape {
        /// len(low).
        low: usize,
        /// len(high).
        high: usize,
        /// len(cells).
        cells: usize,
    },
    /// A dimension with high <= low or zero cells.
    #[error("smdp-q grid dimension {0}: needs high > low and at least one cell")]
    Dimension(usize),
    /// No actions.
    #[error("smdp-q: needs at least one action")]
    NoActions,
}

/// SMDP Q-learning on a uniform grid.
#[derive(Debug, Clone)]
pub struct SmdpQ {
    cfg: SmdpQConfig,
    q: Vec<f64>,
    rng: ChaCha8Rng,
    decisions: u64,
    /// Option in progress: (cell, action, discounted reward so far, elapsed seconds).
    running: Option<(usize, usize, f64, f64)>,
}

impl SmdpQ {
    /// A learner with every Q at `q_init`.
    pub fn new(cfg: SmdpQConfig, seed: u64) -> Result<Self, SmdpQError> {
        let (l, h, c) = (cfg.low.len(), cfg.high.len(), cfg.cells.len());
        if l != h || h != c || l == 0 {
            return Err(SmdpQError::Shape {
                low: l,
                high: h,
                cells: c,
            });
        }
        for d in 0..l {
            if cfg.high[d].partial_cmp(&cfg.low[d]) != Some(std::cmp::Ordering::Greater)
                || cfg.cells[d] == 0
            {
                return Err(SmdpQError::Dimension(d));
            }
        }
        if cfg.actions == 0 {
            return Err(SmdpQError::NoActions);
        }
        let n = cfg.cells.iter().product::<usize>() * cfg.actions;
        Ok(Self {
            q: vec![cfg.q_init; n],
            rng: ChaCha8Rng::seed_from_u64(seed),
            decisions: 0,
            running: None,
            cfg,
        })
    }

    /// The grid cell of a state (non-finite components fall into cell 0 of that dimension).
    pub fn cell(&self, state: &[f64]) -> usize {
        let mut idx = 0;
        for d in 0..self.cfg.cells.len() {
            let n = self.cfg.cells[d];
            let x = state.get(d).copied().unwrap_or(f64::NAN);
            let f = (x - self.cfg.low[d]) / (self.cfg.high[d] - self.cfg.low[d]);
            let i = if f.is_finite() {
                ((f * n as f64).floor().max(0.0) as usize).min(n - 1)
            } else {
                0
            };
            idx = idx * n + i;
        }
        idx
    }

    /// Q(cell, action).
    pub fn q(&self, cell: usize, action: usize) -> f64 {
        self.q[cell * self.cfg.actions + action]
    }

    fn greedy(&self, cell: usize) -> usize {
        let row = &self.q[cell * self.cfg.actions..(cell + 1) * self.cfg.actions];
        let mut best = 0;
        for (a, v) in row.iter().enumerate() {
            if *v > row[best] {
                best = a;
            }
        }
        best
    }

    fn epsilon(&self) -> f64 {
        let f = (self.decisions as f64 / self.cfg.epsilon_decay_options.max(1) as f64).min(1.0);
        self.cfg.epsilon_start + (self.cfg.epsilon_end - self.cfg.epsilon_start) * f
    }

    /// Accumulates the reward of one tick of the running option: `lump` plus `rate * dt_s`,
    /// discounted by the time already spent in the option.
    pub fn reward(&mut self, lump: f64, rate_per_s: f64, dt_s: f64) {
        let beta = self.cfg.beta_per_s;
        if let Some((_, _, r, t)) = self.running.as_mut() {
            let g = (-beta * *t).exp();
            *r += g * (lump + rate_per_s * dt_s);
            *t += dt_s;
        }
    }

    /// The running option ended in `state`: backs up Q and chooses the next option.
    /// Returns the chosen action index.
    pub fn decide(&mut self, state: &[f64]) -> usize {
        let cell = self.cell(state);
        if let Some((c0, a0, r, tau)) = self.running.take() {
            let target = r + (-self.cfg.beta_per_s * tau).exp() * self.q(cell, self.greedy(cell));
            let i = c0 * self.cfg.actions + a0;
            self.q[i] += self.cfg.alpha * (target - self.q[i]);
        }
        let a = if self.rng.random::<f64>() < self.epsilon() {
            self.rng.random_range(0..self.cfg.actions)
        } else {
            self.greedy(cell)
        };
        self.decisions += 1;
        self.running = Some((cell, a, 0.0, 0.0));
        a
    }

    /// Number of grid cells.
    pub fn cells(&self) -> usize {
        self.cfg.cells.iter().product()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> SmdpQConfig {
        SmdpQConfig {
            low: vec![0.0],
            high: vec![2.0],
            cells: vec![2],
            actions: 2,
            alpha: 0.5,
            beta_per_s: 0.1,
            epsilon_start: 0.0,
            epsilon_end: 0.0,
            epsilon_decay_options: 1,
            q_init: 0.0,
        }
    }

    #[test]
    fn grid_cells_clamp_and_index() {
        let q = SmdpQ::new(
            SmdpQConfig {
                low: vec![0.0, 0.0],
                high: vec![1.0, 1.0],
                cells: vec![2, 3],
                ..cfg()
            },
            0,
        )
        .unwrap();
        assert_eq!(q.cell(&[0.1, 0.1]), 0);
        assert_eq!(q.cell(&[0.9, 0.9]), 5);
        assert_eq!(q.cell(&[-5.0, 7.0]), 2);
        assert_eq!(q.cell(&[f64::NAN, 0.5]), 1);
    }

    #[test]
    fn backup_uses_discounted_option_reward() {
        let mut q = SmdpQ::new(cfg(), 0).unwrap();
        let a = q.decide(&[0.5]);
        // two seconds of reward rate 1, then a lump of 10 at t = 2 s
        q.reward(0.0, 1.0, 1.0);
        q.reward(0.0, 1.0, 1.0);
        q.reward(10.0, 0.0, 0.0);
        q.decide(&[1.5]);
        let r = 1.0 + (-0.1f64).exp() + 10.0 * (-0.2f64).exp();
        assert!((q.q(0, a) - 0.5 * r).abs() < 1e-12);
    }

    #[test]
    fn learns_the_better_option() {
        let mut q = SmdpQ::new(
            SmdpQConfig {
                epsilon_start: 0.3,
                epsilon_end: 0.3,
                ..cfg()
            },
            7,
        )
        .unwrap();
        for _ in 0..200 {
            let a = q.decide(&[0.5]);
            q.reward(if a == 1 { 1.0 } else { 0.0 }, 0.0, 1.0);
        }
        assert!(q.q(0, 1) > q.q(0, 0));
    }

    #[test]
    fn rejects_bad_grids() {
        assert!(matches!(
            SmdpQ::new(
                SmdpQConfig {
                    cells: vec![2, 2],
                    ..cfg()
                },
                0
            ),
            Err(SmdpQError::Shape { .. })
        ));
        assert_eq!(
            SmdpQ::new(
                SmdpQConfig {
                    high: vec![0.0],
                    ..cfg()
                },
                0
            )
            .err(),
            Some(SmdpQError::Dimension(0))
        );
        assert_eq!(
            SmdpQ::new(
                SmdpQConfig {
                    actions: 0,
                    ..cfg()
                },
                0
            )
            .err(),
            Some(SmdpQError::NoActions)
        );
    }
}
