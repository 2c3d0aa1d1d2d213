//! Counts of the messages a node drops, per topic and reason, and their rate-limited log
//! (docs/interfaces.md, "Input that cannot stall or steer a run"). Pure: no DDS, no clock.
//!
//! Every node drops a sample it cannot use and says so: the first drop of a (topic,
//! reason) pair is logged, then the 2nd, 4th, 8th, ... with the count, so a flood costs a
//! few dozen lines; the totals are logged at shutdown and written to the node's
//! `drops_file` (JSON) for the run's summary.
//!
//! ```
//! use eslas_runtime::drops::{DropLog, DropReason};
//! let mut d = DropLog::default();
//! assert!(d.record("/perception", DropReason::FutureTick, "tick 99 while at 3").is_some());
//! assert!(d.record("/perception", DropReason::FutureTick, "tick 98 while at 3").is_some()); // 2nd
//! assert!(d.record("/perception", DropReason::FutureTick, "tick 97 while at 3").is_none()); // 3rd
//! assert_eq!(d.count("/perception", DropReason::FutureTick), 3);
//! assert_eq!(d.total(), 3);
//! ```

use std::collections::BTreeMap;
use std::fmt;

/// Why a message was dropped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum DropReason {
    /// The sample does not decode as its type (short, trailing bytes, impossible length).
    Undecodable,
    /// It decodes but fails [`eslas_msgs::RosMessage::validate`] or the layer's own checks.
    Invalid,
    /// Lockstep: its tick is beyond the window of ticks the node can use next.
    FutureTick,
    /// Lockstep: its tick was already answered.
    Stale,
    /// Lockstep: a second message of its topic for a tick (the first is kept).
    Duplicate,
    /// Lockstep: from another writer than the one the topic is pinned to.
    ForeignWriter,
    /// More early ticks buffered than the join holds (the newest is dropped).
    Overflow,
    /// It names an id the receiving layer does not know (a skill, object or drive id);
    /// the message, or the part of it that names the id, is not used.
    UnknownId,
}

impl DropReason {
    /// Every reason, in order.
    pub const ALL: [DropReason; 8] = [
        DropReason::Undecodable,
        DropReason::Invalid,
        DropReason::FutureTick,
        DropReason::Stale,
        DropReason::Duplicate,
        DropReason::ForeignWriter,
        DropReason::Overflow,
        DropReason::UnknownId,
    ];

    /// The reason's name in logs and JSON (`future_tick`, ...).
    pub fn name(self) -> &'static str {
        match self {
            DropReason::Undecodable => "undecodable",
            DropReason::Invalid => "invalid",
            DropReason::FutureTick => "future_tick",
            DropReason::Stale => "stale",
            DropReason::Duplicate => "duplicate",
            DropReason::ForeignWriter => "foreign_writer",
            DropReason::Overflow => "overflow",
            DropReason::UnknownId => "unknown_id",
        }
    }
}

impl fmt::Display for DropReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The counts of dropped messages per (topic, reason).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct DropLog {
    counts: BTreeMap<(String, DropReason), u64>,
}

/// 1, 2, 4, 8, ...
fn is_power_of_two(n: u64) -> bool {
    n.is_power_of_two()
}

impl DropLog {
    /// Counts one drop; returns the line to log when the count is 1 or a power of two
    /// (`None`: stay quiet).
    pub fn record(&mut self, topic: &str, reason: DropReason, detail: &str) -> Option<String> {
        let n = self.counts.entry((topic.to_string(), reason)).or_insert(0);
        *n += 1;
        if !is_power_of_two(*n) {
            return None;
        }
        Some(if *n == 1 {
            format!("dropped a message on {topic} ({reason}): {detail}")
        } else {
            format!("dropped a message on {topic} ({reason}): {detail} ({n} so far)")
        })
    }

    /// Adds every count of `other`.
    pub fn merge(&mut self, other: &DropLog) {
        for ((t, r), n) in &other.counts {
            *self.counts.entry((t.clone(), *r)).or_insert(0) += n;
        }
    }

    /// Drops of `topic` for `reason`.
    pub fn count(&self, topic: &str, reason: DropReason) -> u64 {
        self.counts
            .get(&(topic.to_string(), reason))
            .copied()
            .unwrap_or(0)
    }

    /// Every drop.
    pub fn total(&self) -> u64 {
        self.counts.values().sum()
    }

    /// `(topic, reason, count)` for every pair with a drop, sorted.
    pub fn entries(&self) -> impl Iterator<Item = (&str, DropReason, u64)> {
        self.counts.iter().map(|((t, r), n)| (t.as_str(), *r, *n))
    }

    /// One line for the shutdown log: `none`, or `/perception future_tick 3, ...`.
    pub fn summary(&self) -> String {
        if self.counts.is_empty() {
            return "none".into();
        }
        self.entries()
            .map(|(t, r, n)| format!("{t} {r} {n}"))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The counts as JSON, `{"node": ..., "total": n, "topics": {"/perception":
    /// {"future_tick": 3}}}`.
    pub fn to_json(&self, node: &str) -> String {
        let mut topics: BTreeMap<&str, Vec<String>> = BTreeMap::new();
        for (t, r, n) in self.entries() {
            topics.entry(t).or_default().push(format!("\"{r}\": {n}"));
        }
        let topics = topics
            .iter()
            .map(|(t, v)| format!("{}: {{{}}}", json_string(t), v.join(", ")))
            .collect::<Vec<_>>()
            .join(", ");
        format!(
            "{{\"node\": {}, \"total\": {}, \"topics\": {{{topics}}}}}\n",
            json_string(node),
            self.total()
        )
    }
}

fn json_string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn logs_the_first_and_every_power_of_two() {
        let mut d = DropLog::default();
        let logged = (1..=20)
            .filter(|_| d.record("/a", DropReason::Invalid, "x").is_some())
            .count();
        assert_eq!(logged, 5); // 1, 2, 4, 8, 16
        let line = d.record("/b", DropReason::Stale, "tick 1").unwrap();
        assert_eq!(line, "dropped a message on /b (stale): tick 1");
        assert_eq!(d.count("/a", DropReason::Invalid), 20);
        assert_eq!(d.summary(), "/a invalid 20, /b stale 1");
        assert_eq!(
            d.to_json("n\"1"),
            "{\"node\": \"n\\\"1\", \"total\": 21, \"topics\": {\"/a\": {\"invalid\": 20}, \"/b\": {\"stale\": 1}}}\n"
        );
        assert_eq!(DropLog::default().summary(), "none");
        assert_eq!(DropReason::ALL.len(), 8);
        assert_eq!(DropReason::UnknownId.name(), "unknown_id");
    }
}
