//! Exploration (not specified by the paper; the reading guide asks for a documented
//! standard scheme). Two are offered:
//!
//! - [`ExplorationKind::Optimism`] (default): optimism in the face of uncertainty as in
//!   Moore & Atkeson's prioritized sweeping. It lives in the values ([`crate::values`]):
//!   an untried pair is worth `optimism.value`, so the greedy action is the exploring
//!   one and no randomness is needed.
//! - [`ExplorationKind::EpsilonGreedy`]: with probability epsilon a uniformly random
//!   available action; epsilon starts at `epsilon.start`, is multiplied by
//!   `epsilon.decay` at every decision and never drops below `epsilon.min`. The random
//!   numbers come from a ChaCha8Rng seeded from the configuration.
//! - [`ExplorationKind::OptimismEpsilon`]: both (optimistic values for untried pairs,
//!   and epsilon-greedy choices on top).
//! - [`ExplorationKind::OptimisticPrior`]: the optimistic value as a prior worth
//!   `optimism.visits` visits, mixed with the learned model (in [`crate::values`]).

use crate::config::ExplorationKind;
use crate::interaction::ActionIdx;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The exploration state.
#[derive(Debug, Clone)]
pub struct Explorer {
    kind: ExplorationKind,
    rng: ChaCha8Rng,
    epsilon: f64,
    decay: f64,
    min: f64,
    seed: u64,
    decisions: u64,
}

impl Explorer {
    /// A new explorer.
    pub fn new(
        kind: ExplorationKind,
        seed: u64,
        epsilon_start: f64,
        epsilon_decay: f64,
        epsilon_min: f64,
    ) -> Self {
        Self {
            kind,
            rng: ChaCha8Rng::seed_from_u64(seed),
            epsilon: epsilon_start,
            decay: epsilon_decay,
            min: epsilon_min,
            seed,
            decisions: 0,
        }
    }

    /// Current epsilon.
    pub fn epsilon(&self) -> f64 {
        self.epsilon
    }

    /// Decisions made so far.
    pub fn decisions(&self) -> u64 {
        self.decisions
    }

    /// Restore after a restart: epsilon and decision count; the generator is reseeded
    /// from (seed, decisions) so that a restarted node does not repeat its old stream.
    pub fn restore(&mut self, epsilon: f64, decisions: u64) {
        self.epsilon = epsilon.clamp(0.0, 1.0);
        self.decisions = decisions;
        self.rng =
            ChaCha8Rng::seed_from_u64(self.seed ^ decisions.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    }

    /// The action to run, given the greedy one and the available ones.
    pub fn choose(&mut self, greedy: ActionIdx, avail: &[ActionIdx]) -> ActionIdx {
        self.decisions += 1;
        match self.kind {
            ExplorationKind::Optimism | ExplorationKind::OptimisticPrior => greedy,
            ExplorationKind::EpsilonGreedy | ExplorationKind::OptimismEpsilon => {
                let eps = self.epsilon;
                self.epsilon = (self.epsilon * self.decay).max(self.min);
                if !avail.is_empty() && self.rng.random::<f64>() < eps {
                    avail[self.rng.random_range(0..avail.len())]
                } else {
                    greedy
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn optimism_is_greedy() {
        let mut e = Explorer::new(ExplorationKind::Optimism, 1, 1.0, 1.0, 1.0);
        for _ in 0..100 {
            assert_eq!(e.choose(3, &[0, 1, 2, 3]), 3);
        }
    }

    #[test]
    fn epsilon_decays_and_is_seeded() {
        let run = |seed| {
            let mut e = Explorer::new(ExplorationKind::EpsilonGreedy, seed, 0.5, 0.99, 0.0);
            (0..1000)
                .map(|_| e.choose(0, &[0, 1, 2]))
                .collect::<Vec<_>>()
        };
        assert_eq!(run(7), run(7));
        assert_ne!(run(7), run(8));
        let v = run(7);
        let early = v[..100].iter().filter(|a| **a != 0).count();
        let late = v[900..].iter().filter(|a| **a != 0).count();
        assert!(early > late, "{early} {late}");
        let mut e = Explorer::new(ExplorationKind::EpsilonGreedy, 1, 0.5, 0.5, 0.05);
        for _ in 0..20 {
            e.choose(0, &[0]);
        }
        assert_eq!(e.epsilon(), 0.05);
    }
}
