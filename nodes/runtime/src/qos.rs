//! Named QoS profiles matching rclcpp's, plus the lockstep profile.
//!
//! One profile is applied to BOTH the topic (what peers are told) and the reader or writer
//! (what applies): ros2-client's own defaults differ from rclcpp's.

use ros2_client::qos::{Durability, History, QosProfile, Reliability, WhenFull};
use std::time::Duration;

/// Depth of the [`Qos::Lockstep`] history (reader and writer).
pub const LOCKSTEP_DEPTH: usize = 16;

/// History depth of a lockstep *reader* ([`Qos::reader_profile`]): a reader's keep-last
/// history is shared by every writer of its topic, so a flood of another participant's
/// samples could push the set's own sample of a tick out before the node takes it (the
/// run would stall; no sample is ever resent). 16384 samples absorb a flood that large
/// between two takes; the writers keep [`LOCKSTEP_DEPTH`].
pub const LOCKSTEP_READER_DEPTH: usize = 16_384;

/// A QoS profile by name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Qos {
    /// rclcpp default: reliable, keep-last 10, volatile.
    Default,
    /// rclcpp `SensorDataQoS`: best effort, keep-last 5, volatile.
    SensorData,
    /// Latched (like `/tf_static`): reliable, transient-local, keep-last 1. A late
    /// subscriber gets the last sample.
    Latched,
    /// rclcpp `ClockQoS` for `/clock`: best effort, keep-last 1, volatile.
    Clock,
    /// Lockstep tick topics: reliable, transient-local, keep-last [`LOCKSTEP_DEPTH`].
    /// Transient-local so that a tick published before a subscriber matched (discovery
    /// takes ~120 ms) is delivered when it does; keep-last 16 because at most one tick per
    /// topic is ever in flight in lockstep (docs/interfaces.md), with margin. Both ends
    /// must use it: a volatile writer never matches a transient-local reader.
    Lockstep,
    /// `/parameter_events`: rclcpp's `ParameterEventsQoS` (reliable, keep-last 1000) but
    /// transient-local, which still matches rclcpp's volatile readers and lets a
    /// transient-local reader that joins later read the start-up declarations.
    ParameterEvents,
    /// Any other profile.
    Custom(QosProfile),
}

impl Qos {
    /// The ros2-client profile.
    pub fn profile(&self) -> QosProfile {
        let reliable = Reliability::Reliable {
            when_full: WhenFull::Wait(Duration::from_millis(100)),
        };
        let base = QosProfile::subscription_default();
        match self {
            Qos::Default => base
                .reliability(reliable)
                .history(History::KeepLast { depth: 10 }),
            Qos::SensorData => base
                .reliability(Reliability::BestEffort)
                .history(History::KeepLast { depth: 5 }),
            Qos::Latched => base
                .reliability(reliable)
                .durability(Durability::TransientLocal)
                .history(History::KeepLast { depth: 1 }),
            Qos::Clock => base
                .reliability(Reliability::BestEffort)
                .history(History::KeepLast { depth: 1 }),
            Qos::Lockstep => base
                .reliability(reliable)
                .durability(Durability::TransientLocal)
                .history(History::KeepLast {
                    depth: LOCKSTEP_DEPTH,
                }),
            Qos::ParameterEvents => base
                .reliability(reliable)
                .durability(Durability::TransientLocal)
                .history(History::KeepLast { depth: 1000 }),
            Qos::Custom(p) => p.clone(),
        }
    }

    /// The profile of a reader: [`Qos::profile`], except that a lockstep reader keeps
    /// [`LOCKSTEP_READER_DEPTH`] samples (history is not part of QoS matching, so peers
    /// see the same profile).
    pub fn reader_profile(&self) -> QosProfile {
        match self {
            Qos::Lockstep => self.profile().history(History::KeepLast {
                depth: LOCKSTEP_READER_DEPTH,
            }),
            _ => self.profile(),
        }
    }

    /// Short name for logs and docs.
    pub fn name(&self) -> &'static str {
        match self {
            Qos::Default => "default",
            Qos::SensorData => "sensor_data",
            Qos::Latched => "latched",
            Qos::Clock => "clock",
            Qos::Lockstep => "lockstep",
            Qos::ParameterEvents => "parameter_events",
            Qos::Custom(_) => "custom",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profiles_match_rclcpp() {
        let d = Qos::Default.profile();
        assert!(matches!(d.reliability, Reliability::Reliable { .. }));
        assert_eq!(d.durability, Durability::Volatile);
        assert_eq!(d.history, History::KeepLast { depth: 10 });
        let s = Qos::SensorData.profile();
        assert_eq!(s.reliability, Reliability::BestEffort);
        assert_eq!(s.history, History::KeepLast { depth: 5 });
        let l = Qos::Latched.profile();
        assert_eq!(l.durability, Durability::TransientLocal);
        assert_eq!(l.history, History::KeepLast { depth: 1 });
        let k = Qos::Lockstep.profile();
        assert!(matches!(k.reliability, Reliability::Reliable { .. }));
        assert_eq!(k.durability, Durability::TransientLocal);
        assert_eq!(
            k.history,
            History::KeepLast {
                depth: LOCKSTEP_DEPTH
            }
        );
    }
}
