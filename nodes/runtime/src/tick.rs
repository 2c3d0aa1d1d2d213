//! Lockstep input joining (docs/interfaces.md, "Tick protocol"): collect messages of
//! several kinds keyed by tick and hand out the complete input set of each tick exactly
//! once, in increasing tick order. Pure: no DDS, no clock.
//!
//! ```
//! use eslas_runtime::tick::{Insert, TickJoin};
//! // kinds: 0 = perception k, 1 = motivation k, 2 = status k-1 (required from tick 1 on)
//! let mut join = TickJoin::with_rule(3, |tick, slots: &[Option<&str>]| {
//!     slots[0].is_some() && slots[1].is_some() && (tick == 0 || slots[2].is_some())
//! });
//! assert_eq!(join.insert(1, 0, "motivation 0").unwrap(), Insert::Accepted);
//! assert!(join.pop_ready().is_none());
//! join.insert(0, 0, "perception 0").unwrap();
//! assert_eq!(join.insert(0, 0, "perception 0 again").unwrap(), Insert::Duplicate);
//! let set = join.pop_ready().unwrap();
//! assert_eq!(set.tick, 0);
//! assert_eq!(join.insert(0, 0, "late").unwrap(), Insert::Stale);
//! ```

use std::collections::BTreeMap;
use thiserror::Error;

/// A misuse of [`TickJoin`].
#[derive(Debug, Clone, Error, PartialEq, Eq)]
pub enum TickJoinError {
    /// The kind index is out of range.
    #[error("unknown message kind {kind} (this join has {kinds} kinds)")]
    UnknownKind {
        /// Kind given.
        kind: usize,
        /// Number of kinds.
        kinds: usize,
    },
}

/// What [`TickJoin::insert`] did with a message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Insert {
    /// Stored for its tick.
    Accepted,
    /// A message of this kind for this tick was already stored; the first one is kept.
    Duplicate,
    /// Its tick was already handed out (or skipped, or is before the start tick): ignored.
    Stale,
    /// Its tick is at or beyond `min_tick + window` ([`TickJoin::window`]): not a tick the
    /// node can use next, ignored (a forged or corrupt tick cannot stall the join).
    Future,
    /// More than `max_pending` ticks would be buffered: the message's tick is the newest
    /// and was not kept (the ticks the node needs first stay).
    Overflow,
}

/// Counters, for logs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TickJoinStats {
    /// Messages stored.
    pub accepted: u64,
    /// Duplicates ignored.
    pub duplicates: u64,
    /// Stale messages ignored.
    pub stale: u64,
    /// Incomplete ticks discarded because a later tick became complete first.
    pub skipped_ticks: u64,
    /// Ticks dropped because more than `max_pending` ticks were buffered.
    pub overflow_ticks: u64,
    /// Messages ignored because their tick was beyond the window.
    pub future: u64,
}

/// The complete input set of one tick.
#[derive(Debug, Clone, PartialEq)]
pub struct TickSet<M> {
    /// The tick.
    pub tick: u64,
    /// One slot per kind (optional kinds may be `None`).
    pub slots: Vec<Option<M>>,
}

impl<M> TickSet<M> {
    /// Takes the message of `kind` out of the set.
    pub fn take(&mut self, kind: usize) -> Option<M> {
        self.slots.get_mut(kind).and_then(Option::take)
    }
}

type Rule<M> = Box<dyn Fn(u64, &[Option<M>]) -> bool + Send>;

/// Joins messages of `kinds` kinds by tick.
///
/// * A tick is complete when its rule says so ([`TickJoin::all`]: every kind present).
/// * [`TickJoin::pop_ready`] hands out the lowest complete tick above the last one handed
///   out; buffered incomplete ticks below it are discarded (counted in
///   [`TickJoinStats::skipped_ticks`]; in lockstep this only happens when a node joins late
///   and receives history). Each tick is handed out at most once.
/// * Messages for ticks already handed out are [`Insert::Stale`]; a second message of the
///   same kind for a tick is [`Insert::Duplicate`] (the first is kept).
/// * Early ticks are buffered, at most `max_pending` of them (default 1024; beyond that the
///   newest is dropped, [`Insert::Overflow`], so a flood of forged future ticks never
///   pushes out the tick the node needs).
/// * With a window of `n` ticks ([`TickJoin::window`]) only ticks in
///   `[min_tick, min_tick + n)` are accepted; later ones are [`Insert::Future`]. In
///   lockstep every input of a node belongs to the tick it answers next, so the node
///   layers use a window of 1.
pub struct TickJoin<M> {
    kinds: usize,
    rule: Rule<M>,
    pending: BTreeMap<u64, Vec<Option<M>>>,
    min_tick: u64,
    max_pending: usize,
    window: Option<u64>,
    stats: TickJoinStats,
}

impl<M> std::fmt::Debug for TickJoin<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TickJoin")
            .field("kinds", &self.kinds)
            .field("pending", &self.pending.keys().collect::<Vec<_>>())
            .field("min_tick", &self.min_tick)
            .field("stats", &self.stats)
            .finish()
    }
}

impl<M> TickJoin<M> {
    /// A join where every one of the `kinds` kinds is required at every tick.
    pub fn all(kinds: usize) -> Self {
        Self::with_rule(kinds, |_, slots: &[Option<M>]| {
            slots.iter().all(Option::is_some)
        })
    }

    /// A join whose completeness rule is `rule(tick, slots)` (slots indexed by kind). The rule
    /// may look at the messages, e.g. "a SkillCommand is required when the StrategyState
    /// announces `command_tick == tick`".
    pub fn with_rule(
        kinds: usize,
        rule: impl Fn(u64, &[Option<M>]) -> bool + Send + 'static,
    ) -> Self {
        Self {
            kinds,
            rule: Box::new(rule),
            pending: BTreeMap::new(),
            min_tick: 0,
            max_pending: 1024,
            window: None,
            stats: TickJoinStats::default(),
        }
    }

    /// Only ticks in `[min_tick, min_tick + n)` (n >= 1) are accepted; the rest are
    /// [`Insert::Future`]. Default: no window (any later tick is buffered).
    pub fn window(mut self, n: u64) -> Self {
        self.window = Some(n.max(1));
        self
    }

    /// Ticks below `first_tick` are stale from the start.
    pub fn starting_at(mut self, first_tick: u64) -> Self {
        self.min_tick = first_tick;
        self.pending.retain(|t, _| *t >= first_tick);
        self
    }

    /// At most `n` (>= 1) ticks are buffered.
    pub fn max_pending(mut self, n: usize) -> Self {
        self.max_pending = n.max(1);
        self
    }

    /// Stores `msg` of `kind` for `tick`.
    pub fn insert(&mut self, kind: usize, tick: u64, msg: M) -> Result<Insert, TickJoinError> {
        if kind >= self.kinds {
            return Err(TickJoinError::UnknownKind {
                kind,
                kinds: self.kinds,
            });
        }
        if tick < self.min_tick {
            self.stats.stale += 1;
            return Ok(Insert::Stale);
        }
        if self.window.is_some_and(|w| tick - self.min_tick >= w) {
            self.stats.future += 1;
            return Ok(Insert::Future);
        }
        if !self.pending.contains_key(&tick)
            && self.pending.len() >= self.max_pending
            && self
                .pending
                .last_key_value()
                .is_some_and(|(t, _)| *t < tick)
        {
            self.stats.overflow_ticks += 1;
            return Ok(Insert::Overflow);
        }
        let kinds = self.kinds;
        let slots = self
            .pending
            .entry(tick)
            .or_insert_with(|| (0..kinds).map(|_| None).collect());
        if slots[kind].is_some() {
            self.stats.duplicates += 1;
            return Ok(Insert::Duplicate);
        }
        slots[kind] = Some(msg);
        self.stats.accepted += 1;
        while self.pending.len() > self.max_pending {
            self.pending.pop_last();
            self.stats.overflow_ticks += 1;
        }
        Ok(Insert::Accepted)
    }

    fn ready_tick(&self) -> Option<u64> {
        self.pending
            .iter()
            .find(|(t, slots)| (self.rule)(**t, slots))
            .map(|(t, _)| *t)
    }

    /// The next complete tick and its slots, without handing it out (so that a node can
    /// check a further condition, e.g. the catalog version, before [`Self::pop_ready`]).
    pub fn peek_ready(&self) -> Option<(u64, &[Option<M>])> {
        let t = self.ready_tick()?;
        self.pending.get(&t).map(|s| (t, s.as_slice()))
    }

    /// Hands out the next complete tick (see the type docs).
    pub fn pop_ready(&mut self) -> Option<TickSet<M>> {
        let t = self.ready_tick()?;
        while let Some((&first, _)) = self.pending.first_key_value() {
            if first >= t {
                break;
            }
            self.pending.pop_first();
            self.stats.skipped_ticks += 1;
        }
        let slots = self.pending.remove(&t)?;
        self.min_tick = t + 1;
        Some(TickSet { tick: t, slots })
    }

    /// The lowest tick still accepted.
    pub fn min_tick(&self) -> u64 {
        self.min_tick
    }

    /// Ticks buffered, in order.
    pub fn pending_ticks(&self) -> Vec<u64> {
        self.pending.keys().copied().collect()
    }

    /// The counters.
    pub fn stats(&self) -> TickJoinStats {
        self.stats
    }

    /// Forgets everything buffered and accepts ticks from `first_tick` on.
    pub fn reset(&mut self, first_tick: u64) {
        self.pending.clear();
        self.min_tick = first_tick;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Clone, PartialEq)]
    enum In {
        P(u64),
        M(u64),
        S(u64),
    }

    fn strategy_join() -> TickJoin<In> {
        TickJoin::with_rule(3, |tick, s: &[Option<In>]| {
            s[0].is_some() && s[1].is_some() && (tick == 0 || s[2].is_some())
        })
    }

    #[test]
    fn in_order_exactly_once() {
        let mut j = TickJoin::all(2);
        // tick 1 data arrives before tick 0 is complete: buffered
        assert_eq!(j.insert(0, 0, In::P(0)).unwrap(), Insert::Accepted);
        j.insert(0, 1, In::P(1)).unwrap();
        j.insert(1, 1, In::M(1)).unwrap();
        // tick 0 completes before anyone pops: handed out first, then tick 1
        j.insert(1, 0, In::M(0)).unwrap();
        let a = j.pop_ready().unwrap();
        assert_eq!(a.tick, 0);
        assert_eq!(a.slots, vec![Some(In::P(0)), Some(In::M(0))]);
        let b = j.pop_ready().unwrap();
        assert_eq!(b.tick, 1);
        assert!(j.pop_ready().is_none());
        assert_eq!(j.insert(0, 1, In::P(1)).unwrap(), Insert::Stale);
        assert_eq!(j.insert(0, 0, In::P(0)).unwrap(), Insert::Stale);
        assert_eq!(j.stats().stale, 2);
        assert_eq!(j.min_tick(), 2);
    }

    #[test]
    fn duplicates_keep_the_first() {
        let mut j = TickJoin::all(2);
        j.insert(0, 5, In::P(5)).unwrap();
        assert_eq!(j.insert(0, 5, In::P(99)).unwrap(), Insert::Duplicate);
        j.insert(1, 5, In::M(5)).unwrap();
        let mut s = j.pop_ready().unwrap();
        assert_eq!(s.take(0), Some(In::P(5)));
        assert_eq!(s.take(0), None);
        assert_eq!(j.stats().duplicates, 1);
    }

    #[test]
    fn rule_with_offset_kind() {
        let mut j = strategy_join();
        j.insert(0, 0, In::P(0)).unwrap();
        j.insert(1, 0, In::M(0)).unwrap();
        assert_eq!(j.pop_ready().unwrap().tick, 0); // no status needed at tick 0
        j.insert(0, 1, In::P(1)).unwrap();
        j.insert(1, 1, In::M(1)).unwrap();
        assert!(j.peek_ready().is_none()); // status 0 (keyed as tick 1) missing
        j.insert(2, 1, In::S(0)).unwrap(); // status of tick 0 is an input of tick 1
        let (t, slots) = j.peek_ready().unwrap();
        assert_eq!(t, 1);
        assert_eq!(slots[2], Some(In::S(0)));
        assert_eq!(j.pop_ready().unwrap().tick, 1);
        assert!(j.pop_ready().is_none());
    }

    #[test]
    fn late_join_skips_incomplete_history() {
        let mut j = TickJoin::all(2);
        // history: P 3..=5, M 4..=5 (M 3 was not kept)
        for t in 3..=5 {
            j.insert(0, t, In::P(t)).unwrap();
        }
        for t in 4..=5 {
            j.insert(1, t, In::M(t)).unwrap();
        }
        assert_eq!(j.pop_ready().unwrap().tick, 4);
        assert_eq!(j.stats().skipped_ticks, 1);
        assert_eq!(j.pop_ready().unwrap().tick, 5);
        assert_eq!(j.insert(1, 3, In::M(3)).unwrap(), Insert::Stale);
    }

    #[test]
    fn start_tick_overflow_and_errors() {
        let mut j = TickJoin::all(1).starting_at(10).max_pending(2);
        assert_eq!(j.insert(0, 9, In::P(9)).unwrap(), Insert::Stale);
        assert_eq!(
            j.insert(1, 10, In::P(10)),
            Err(TickJoinError::UnknownKind { kind: 1, kinds: 1 })
        );
        let mut two = TickJoin::<In>::all(2).max_pending(2);
        for t in 0..2 {
            two.insert(0, t, In::P(t)).unwrap();
        }
        assert_eq!(two.insert(0, 2, In::P(2)).unwrap(), Insert::Overflow);
        assert_eq!(two.pending_ticks(), vec![0, 1]); // the newest is dropped
        assert_eq!(two.stats().overflow_ticks, 1);
        two.reset(7);
        assert!(two.pending_ticks().is_empty());
        assert_eq!(two.insert(0, 6, In::P(6)).unwrap(), Insert::Stale);
        j.insert(0, 10, In::P(10)).unwrap();
        assert_eq!(j.pop_ready().unwrap().tick, 10);
    }

    #[test]
    fn a_window_accepts_only_the_ticks_usable_next() {
        let mut j = TickJoin::all(2).window(1);
        // a forged far-future tick (twelve 'x' read as a tick) and the next tick: ignored
        assert_eq!(
            j.insert(0, 8_680_820_740_569_200_760, In::P(0)).unwrap(),
            Insert::Future
        );
        assert_eq!(j.insert(0, 1, In::P(1)).unwrap(), Insert::Future);
        assert_eq!(j.insert(0, u64::MAX, In::P(1)).unwrap(), Insert::Future);
        j.insert(0, 0, In::P(0)).unwrap();
        j.insert(1, 0, In::M(0)).unwrap();
        assert_eq!(j.pop_ready().unwrap().tick, 0);
        // the window moved on with the answer
        assert_eq!(j.insert(0, 1, In::P(1)).unwrap(), Insert::Accepted);
        assert_eq!(j.insert(0, 2, In::P(2)).unwrap(), Insert::Future);
        assert_eq!(j.stats().future, 4);
        // a flood of 1,100 distinct future ticks cannot push the real one out
        let mut w = TickJoin::all(2).window(2000).max_pending(1024);
        w.insert(0, 0, In::P(0)).unwrap();
        let overflow = (1..=1100)
            .filter(|t| w.insert(0, *t, In::P(*t)).unwrap() == Insert::Overflow)
            .count();
        assert_eq!(overflow, 77);
        w.insert(1, 0, In::M(0)).unwrap();
        assert_eq!(w.pop_ready().unwrap().tick, 0);
    }

    #[test]
    fn content_dependent_rule() {
        // amaf: 0 = perception, 1 = strategy state (value = command_tick), 2 = command (optional)
        let mut j = TickJoin::with_rule(3, |tick, s: &[Option<(u64, u64)>]| match (&s[0], &s[1]) {
            (Some(_), Some((_, command_tick))) => *command_tick != tick || s[2].is_some(),
            _ => false,
        });
        j.insert(0, 0, (0, 0)).unwrap();
        j.insert(1, 0, (0, 0)).unwrap(); // announces a command at tick 0
        assert!(j.pop_ready().is_none());
        j.insert(2, 0, (0, 0)).unwrap();
        assert_eq!(j.pop_ready().unwrap().tick, 0);
        j.insert(0, 1, (1, 0)).unwrap();
        j.insert(1, 1, (1, 0)).unwrap(); // no new command
        assert_eq!(j.pop_ready().unwrap().tick, 1);
    }
}
