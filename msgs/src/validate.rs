//! What a decoded sample must satisfy beyond its wire layout ([`crate::RosMessage::validate`]).
//!
//! CDR has no checksum and no field names: bytes of another type, or a forged message,
//! often decode. A node drops (and counts) a sample that fails these checks before it
//! reaches the lockstep join, so a bad sample never takes the place of the real message
//! of its tick (docs/interfaces.md, "Input that cannot stall or steer a run"). The checks
//! are what no ESLAS node ever publishes: a time with `nanosec >= 1e9`, a NaN or infinite
//! value where the publisher only writes finite ones, a constant outside its message's
//! constants, a command announced for a later tick than the state's own.

use crate::builtin_interfaces::Time;
use crate::rosgraph_msgs::Clock;
use crate::{
    EpisodeEvent, Motivation, MotorEffort, Perception, SkillCatalog, SkillCommand, SkillStatus,
    StrategyState,
};
use thiserror::Error;

/// Why a decoded sample is invalid.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{field}: {problem}")]
pub struct Invalid {
    /// The field, e.g. `stamp.nanosec`, `tuples[3].value`.
    pub field: String,
    /// What is wrong with it.
    pub problem: String,
}

impl Invalid {
    fn new(field: impl Into<String>, problem: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            problem: problem.into(),
        }
    }
}

/// A time's `nanosec` is below 1e9.
pub fn time(field: &str, t: &Time) -> Result<(), Invalid> {
    if t.nanosec >= 1_000_000_000 {
        return Err(Invalid::new(
            format!("{field}.nanosec"),
            format!("{} is not below 1e9", t.nanosec),
        ));
    }
    Ok(())
}

fn finite(field: impl FnOnce() -> String, v: f64) -> Result<(), Invalid> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Invalid::new(field(), format!("{v} is not finite")))
    }
}

fn constant(field: &str, v: u8, max: u8) -> Result<(), Invalid> {
    if v > max {
        return Err(Invalid::new(
            field,
            format!("{v} is not one of the constants 0..={max}"),
        ));
    }
    Ok(())
}

/// `rosgraph_msgs/Clock`: a valid time.
pub fn clock(m: &Clock) -> Result<(), Invalid> {
    time("clock", &m.clock)
}

/// `Perception`: a valid stamp, every tuple's value finite.
pub fn perception(m: &Perception) -> Result<(), Invalid> {
    time("stamp", &m.stamp)?;
    for (i, t) in m.tuples.iter().enumerate() {
        finite(|| format!("tuples[{i}].value"), t.value)?;
    }
    Ok(())
}

/// `MotorEffort`: a valid stamp. The efforts are the receiver's to check: a NaN or
/// out-of-range effort must reach it, because it stops the robot (the simulator brakes,
/// `eslas_effort_to_twist` sends a zero Twist) rather than keeping the last command.
pub fn motor_effort(m: &MotorEffort) -> Result<(), Invalid> {
    time("stamp", &m.stamp)
}

/// `Motivation`: a valid stamp, finite drive values and well-being, `selected` -1 or an
/// index of `drives`.
pub fn motivation(m: &Motivation) -> Result<(), Invalid> {
    time("stamp", &m.stamp)?;
    for (i, d) in m.drives.iter().enumerate() {
        for (name, v) in [
            ("mu", d.mu),
            ("threshold", d.threshold),
            ("dmu_dt", d.dmu_dt),
            ("reward_lump", d.reward_lump),
            ("reward_rate", d.reward_rate),
        ] {
            finite(|| format!("drives[{i}].{name}"), v)?;
        }
    }
    finite(|| "wellbeing".into(), m.wellbeing)?;
    let n = m.drives.len() as i64;
    if !(-1..n).contains(&(m.selected as i64)) {
        return Err(Invalid::new(
            "selected",
            format!(
                "{} is neither -1 nor an index of the {n} drives",
                m.selected
            ),
        ));
    }
    Ok(())
}

/// `SkillCommand`: a valid stamp, a finite, non-negative deadline.
pub fn skill_command(m: &SkillCommand) -> Result<(), Invalid> {
    time("stamp", &m.stamp)?;
    finite(|| "deadline_s".into(), m.deadline_s)?;
    if m.deadline_s < 0.0 {
        return Err(Invalid::new("deadline_s", "negative"));
    }
    Ok(())
}

/// `SkillStatus`: a valid stamp, `status` one of its constants, `progress` not NaN.
pub fn skill_status(m: &SkillStatus) -> Result<(), Invalid> {
    time("stamp", &m.stamp)?;
    constant("status", m.status, SkillStatus::FAILURE)?;
    if m.progress.is_nan() {
        return Err(Invalid::new("progress", "NaN"));
    }
    Ok(())
}

/// `SkillCatalog`: a valid stamp.
pub fn skill_catalog(m: &SkillCatalog) -> Result<(), Invalid> {
    time("stamp", &m.stamp)
}

/// `StrategyState`: a valid stamp, `command_tick` not after `tick`.
pub fn strategy_state(m: &StrategyState) -> Result<(), Invalid> {
    time("stamp", &m.stamp)?;
    if m.command_tick > m.tick {
        return Err(Invalid::new(
            "command_tick",
            format!("{} is after the state's tick {}", m.command_tick, m.tick),
        ));
    }
    Ok(())
}

/// `EpisodeEvent`: a valid stamp, `outcome` one of its constants, a finite duration.
pub fn episode_event(m: &EpisodeEvent) -> Result<(), Invalid> {
    time("stamp", &m.stamp)?;
    constant("outcome", m.outcome, EpisodeEvent::RESET)?;
    finite(|| "duration_s".into(), m.duration_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DriveState, PerceptionTuple, RosMessage};

    #[test]
    fn what_the_nodes_publish_is_valid_and_forgeries_are_not() {
        let mut p = Perception {
            tuples: vec![PerceptionTuple::new("goal", "angle", 0.5)],
            ..Default::default()
        };
        assert_eq!(p.validate(), Ok(()));
        p.stamp.nanosec = 0x7878_7878; // twelve 'x' of a std_msgs/String
        assert_eq!(p.validate().unwrap_err().field, "stamp.nanosec");
        p.stamp.nanosec = 0;
        p.tuples[0].value = f64::NAN;
        assert_eq!(p.validate().unwrap_err().field, "tuples[0].value");

        let mut m = Motivation {
            drives: vec![DriveState::default()],
            selected: 0,
            ..Default::default()
        };
        assert_eq!(m.validate(), Ok(()));
        m.selected = 1;
        assert!(m.validate().is_err());
        m.selected = -1;
        m.drives[0].reward_rate = f64::NAN;
        assert_eq!(m.validate().unwrap_err().field, "drives[0].reward_rate");

        let mut s = StrategyState {
            tick: 5,
            command_tick: 5,
            ..Default::default()
        };
        assert_eq!(s.validate(), Ok(()));
        s.command_tick = 6;
        assert!(s.validate().is_err());

        let mut st = SkillStatus {
            error: f64::INFINITY, // before a skill's first error: legitimate
            ..Default::default()
        };
        assert_eq!(st.validate(), Ok(()));
        st.status = 4;
        assert!(st.validate().is_err());

        let mut e = MotorEffort {
            effort: vec![0.0, f64::NAN], // the receiver's to refuse (it stops the robot)
            ..Default::default()
        };
        assert_eq!(e.validate(), Ok(()));
        e.stamp.nanosec = 1_000_000_000;
        assert_eq!(
            e.validate().unwrap_err().to_string(),
            "stamp.nanosec: 1000000000 is not below 1e9"
        );

        let mut ev = EpisodeEvent::default();
        assert_eq!(ev.validate(), Ok(()));
        ev.outcome = 3;
        assert!(ev.validate().is_err());

        let mut c = SkillCommand::default();
        assert_eq!(c.validate(), Ok(()));
        c.deadline_s = -1.0;
        assert!(c.validate().is_err());

        let clock = Clock {
            clock: Time {
                sec: 1,
                nanosec: 1_000_000_000,
            },
        };
        assert!(clock.validate().is_err());
        assert_eq!(SkillCatalog::default().validate(), Ok(()));
    }
}
