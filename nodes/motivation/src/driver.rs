//! The node's message handling without DDS: which perceptions the core processes in
//! lockstep and free-running mode (docs/interfaces.md, tick protocol).

use eslas_msgs::{Motivation, Perception};
use eslas_runtime::config::ConfigError;
use eslas_runtime::tick::{Insert, TickJoin};
use eslas_runtime::Parameters;

use crate::config::MotivationConfig;
use crate::core::MotivationCore;

/// The drive configuration from the node's ROS 2 parameters
/// ([`MotivationConfig::from_parameters`]); only the parameters it declares are read (and
/// so marked used).
pub fn config_from_parameters(params: &Parameters) -> Result<MotivationConfig, ConfigError> {
    MotivationConfig::from_parameters(params)
}

/// How the node paces itself.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Answer tick k exactly once, when Perception k arrives, in increasing tick order;
    /// a repeated or older tick is ignored.
    Lockstep,
    /// Process every perception as it arrives (the core uses its stamp, so a repeated
    /// stamp integrates nothing and an older one re-baselines).
    FreeRunning,
}

/// What happened to one incoming perception.
#[derive(Debug, Clone, PartialEq)]
pub enum Handled {
    /// Processed: publish this motivation.
    Answered(Motivation),
    /// Lockstep: this tick was already answered (or is older than the last answered one).
    Stale {
        /// Its tick.
        tick: u64,
    },
}

/// The motivation node's logic: a [`MotivationCore`] behind the mode's tick rule.
#[derive(Debug)]
pub struct MotivationDriver {
    core: MotivationCore,
    mode: Mode,
    join: TickJoin<Perception>,
}

impl MotivationDriver {
    /// A driver for `core` in `mode`.
    pub fn new(core: MotivationCore, mode: Mode) -> Self {
        Self {
            core,
            mode,
            join: TickJoin::all(1),
        }
    }

    /// The mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The core (e.g. for its warnings after [`MotivationDriver::on_perception`]).
    pub fn core(&self) -> &MotivationCore {
        &self.core
    }

    /// Handles one perception.
    pub fn on_perception(&mut self, perception: Perception) -> Handled {
        match self.mode {
            Mode::FreeRunning => Handled::Answered(self.core.process(&perception)),
            Mode::Lockstep => {
                let tick = perception.tick;
                // One kind: a tick is complete as soon as its perception is in.
                match self.join.insert(0, tick, perception) {
                    Ok(Insert::Accepted) => {}
                    Ok(Insert::Duplicate | Insert::Stale) | Err(_) => {
                        return Handled::Stale { tick }
                    }
                }
                match self.join.pop_ready().and_then(|mut set| set.take(0)) {
                    Some(p) => Handled::Answered(self.core.process(&p)),
                    None => Handled::Stale { tick },
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_msgs::builtin_interfaces::Time;
    use eslas_msgs::PerceptionTuple;

    fn p(tick: u64) -> Perception {
        Perception {
            stamp: Time::from_secs_f64(1.0 + tick as f64 * 0.1),
            tick,
            tuples: vec![PerceptionTuple::new("puck0", "angle", 2.0)],
        }
    }

    fn driver(mode: Mode) -> MotivationDriver {
        MotivationDriver::new(
            MotivationCore::new(crate::config::tests::ctf_test_config()).unwrap(),
            mode,
        )
    }

    #[test]
    fn lockstep_answers_each_tick_once_in_order() {
        let mut d = driver(Mode::Lockstep);
        assert!(matches!(d.on_perception(p(0)), Handled::Answered(m) if m.tick == 0));
        assert!(matches!(d.on_perception(p(1)), Handled::Answered(m) if m.tick == 1));
        assert_eq!(d.on_perception(p(1)), Handled::Stale { tick: 1 });
        assert_eq!(d.on_perception(p(0)), Handled::Stale { tick: 0 });
        // A gap (tick 2 lost) still answers tick 3; tick 2 arriving late is stale.
        assert!(matches!(d.on_perception(p(3)), Handled::Answered(m) if m.tick == 3));
        assert_eq!(d.on_perception(p(2)), Handled::Stale { tick: 2 });
    }

    #[test]
    fn free_running_processes_everything() {
        let mut d = driver(Mode::FreeRunning);
        for tick in [0, 1, 1, 0, 2] {
            assert!(matches!(d.on_perception(p(tick)), Handled::Answered(m) if m.tick == tick));
        }
    }

    #[test]
    fn lockstep_equals_in_process() {
        // Same calls in the same order: the lockstep driver reproduces the bare core.
        let mut d = driver(Mode::Lockstep);
        let mut core = MotivationCore::new(crate::config::tests::ctf_test_config()).unwrap();
        for tick in 0..20 {
            let expected = core.process(&p(tick));
            assert_eq!(d.on_perception(p(tick)), Handled::Answered(expected));
        }
    }
}
