//! Interactions I = (o_t1, a_t1, d_t1, r_t1, f_t1, o_t2) (Eq. (14)) and the heuristics that
//! end one (Sec. III-B.2): state distance > theta_o, motivation change > theta_r, elapsed
//! time > theta_t, and every success or failure of the running skill.
//!
//! The reward of an interaction for one drive is split as Eq. (4) already did in the
//! motivation layer: `lump` is the sum of the lump-sum rewards r of the ticks inside
//! (t1, t2], `rate` is the time average of the reward rates rho over (t1, t2] (each tick's
//! rate is held over the interval since the previous tick).

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Index of an action in the core's action list (`train` is 0).
pub type ActionIdx = u32;
/// Index of the built-in `train` action in the action set (always the first entry).
pub const TRAIN_IDX: ActionIdx = 0;
/// Interaction id: increases by one per interaction.
pub type InteractionId = u64;

/// The failure signal f of an interaction (Eq. (14)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Outcome {
    /// No signal.
    #[default]
    None,
    /// The skill reported success.
    Success,
    /// The skill reported failure.
    Failure,
}

/// One interaction (Eq. (14)), with its start and end states scaled.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Interaction {
    /// Id.
    pub id: InteractionId,
    /// o_t1, scaled.
    pub start: Vec<f64>,
    /// o_t2, scaled.
    pub end: Vec<f64>,
    /// a_t1.
    pub action: ActionIdx,
    /// The SkillCommand that ran.
    pub command_id: u64,
    /// t1, seconds of sim time.
    pub start_time_s: f64,
    /// d_t1 = t2 - t1, seconds.
    pub duration_s: f64,
    /// Lump-sum reward r summed over the interaction.
    pub lump: f64,
    /// Reward rate rho averaged over the interaction, per second.
    pub rate: f64,
    /// f_t1: the signal that ended this interaction (if a status ended it).
    pub signal: Outcome,
    /// The outcome of the whole command this interaction belongs to, once known (used by
    /// the failure heuristic, Eq. (19)).
    pub outcome: Outcome,
}

impl Interaction {
    /// e^{-beta d}: one sample of gamma (Eq. (5), (12)).
    pub fn discount(&self, beta_per_s: f64) -> f64 {
        (-beta_per_s * self.duration_s).exp()
    }
}

/// Why an interaction ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trigger {
    /// d(o_t1, o_t2) > theta_o.
    State,
    /// |m_t2 - m_t1| > theta_r.
    Motivation,
    /// t2 - t1 > theta_t.
    Time,
    /// The running skill reported success or failure.
    SkillEnded,
    /// The followed drive changed.
    DriveSwitch,
    /// The running action left the action set.
    ActionUnavailable,
}

/// Thresholds of the interaction heuristics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriggerParams {
    /// theta_o (scaled state units).
    pub theta_o: f64,
    /// theta_r (motivation units).
    pub theta_r: f64,
    /// theta_t, seconds.
    pub theta_t_s: f64,
}

/// The motivation vector m as drive name -> mu.
pub type MotivationVector = BTreeMap<String, f64>;

/// |m_a - m_b|: Euclidean norm over the union of drives (a missing drive counts as 0).
pub fn motivation_change(a: &MotivationVector, b: &MotivationVector) -> f64 {
    let mut s = 0.0;
    for (k, va) in a {
        let vb = b.get(k).copied().unwrap_or(0.0);
        s += (va - vb) * (va - vb);
    }
    for (k, vb) in b {
        if !a.contains_key(k) {
            s += vb * vb;
        }
    }
    s.sqrt()
}

/// The three heuristics of Sec. III-B.2 that end an interaction I of Eq. (14), in order
/// state, motivation, time.
pub fn check_triggers(
    p: &TriggerParams,
    state_distance: f64,
    motivation_delta: f64,
    elapsed_s: f64,
) -> Option<Trigger> {
    if state_distance > p.theta_o {
        Some(Trigger::State)
    } else if motivation_delta > p.theta_r {
        Some(Trigger::Motivation)
    } else if elapsed_s > p.theta_t_s {
        Some(Trigger::Time)
    } else {
        None
    }
}

/// Reward accumulated for one drive over an open interaction.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct RewardAcc {
    /// Sum of lump-sum rewards r.
    pub lump: f64,
    /// Integral of the reward rate rho over time.
    pub rate_integral: f64,
}

impl RewardAcc {
    /// Add one tick: lump r and rate rho held over `dt_s`.
    pub fn add(&mut self, lump: f64, rate: f64, dt_s: f64) {
        self.lump += lump;
        self.rate_integral += rate * dt_s;
    }

    /// The time-average rate over `duration_s`.
    pub fn mean_rate(&self, duration_s: f64) -> f64 {
        if duration_s > 0.0 {
            self.rate_integral / duration_s
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: TriggerParams = TriggerParams {
        theta_o: 0.1,
        theta_r: 0.5,
        theta_t_s: 2.0,
    };

    #[test]
    fn heuristics_fire_above_thresholds_only() {
        assert_eq!(check_triggers(&P, 0.05, 0.1, 1.0), None);
        assert_eq!(
            check_triggers(&P, 0.1, 0.5, 2.0),
            None,
            "thresholds are strict"
        );
        assert_eq!(check_triggers(&P, 0.11, 0.0, 0.0), Some(Trigger::State));
        assert_eq!(check_triggers(&P, 0.0, 0.6, 0.0), Some(Trigger::Motivation));
        assert_eq!(check_triggers(&P, 0.0, 0.0, 2.5), Some(Trigger::Time));
    }

    #[test]
    fn motivation_change_is_euclidean_over_drives() {
        let a: MotivationVector = [("x".to_string(), 1.0), ("y".to_string(), 2.0)].into();
        let b: MotivationVector = [("x".to_string(), 4.0), ("z".to_string(), 4.0)].into();
        // (1-4)^2 + (2-0)^2 + (0-4)^2 = 9 + 4 + 16
        assert!((motivation_change(&a, &b) - 29f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn reward_accumulates_lump_and_rate() {
        let mut r = RewardAcc::default();
        r.add(0.0, 1.0, 0.5);
        r.add(10.0, 3.0, 0.5);
        assert_eq!(r.lump, 10.0);
        assert!((r.mean_rate(1.0) - 2.0).abs() < 1e-12);
        assert_eq!(r.mean_rate(0.0), 0.0);
    }

    #[test]
    fn discount_sample() {
        let i = Interaction {
            id: 0,
            start: vec![],
            end: vec![],
            action: 0,
            command_id: 1,
            start_time_s: 0.0,
            duration_s: 10.0,
            lump: 0.0,
            rate: 0.0,
            signal: Outcome::None,
            outcome: Outcome::None,
        };
        assert!((i.discount(0.1) - (-1.0f64).exp()).abs() < 1e-12);
    }
}
