//! The driver of a layer node: what the motivation, strategy and AMAF node binaries share.
//!
//! A layer is a library core (messages in, messages out, no DDS). It becomes a ROS 2 node
//! by implementing [`LayerNode`]: its configuration hook, its topics, its lockstep input
//! join, its core's step and its persistence hooks. Its binary is then
//!
//! ```ignore
//! #[tokio::main(flavor = "current_thread")] // why: `run_node`'s doc
//! async fn main() -> std::process::ExitCode {
//!     eslas_runtime::layer_node::run::<MyLayerNode>().await
//! }
//! ```
//!
//! [`run`] owns everything else, in this order:
//! 1. the command line and the node ([`run_node`]: exit 2 on a bad command line, 1 when
//!    the node cannot be created);
//! 2. the pacing, parameter `lockstep` (bool, default false: [`Pacing`]);
//! 3. the configuration policy: [`LayerNode::load_config`] then [`LayerNode::new`]; an
//!    error refuses to start (logged as `configuration: ...`, exit 1); then a warning for
//!    every parameter that was set but never read ([`Node::warn_unused_params`]);
//! 4. persistence ([`crate::checkpoint`], [`Persistence`]): [`LayerNode::restore`] before
//!    any topic is connected, from the newest checkpoint every file of parameter
//!    `knowledge_set` holds (the layer's [`LayerNode::knowledge_file`] or its `.prev`; a
//!    corrupt file or a mismatched set goes to [`unusable_knowledge`]);
//!    [`LayerNode::save`], with the checkpoint id and the previous checkpoint kept as
//!    `.prev`, with [`Save::EpisodeEnd`] after a step whose perception begins a new
//!    episode (parameter `episode_clock`), with [`Save::Periodic`] after every step the
//!    [`Checkpoint`] schedule names (an error is logged and the node goes on), and with
//!    [`Save::Shutdown`] on SIGINT / SIGTERM (an error exits 1);
//! 5. the loop: every message of the topics [`LayerNode::connect`] subscribed goes through
//!    [`LayerNode::route`]. In lockstep it goes into the [`TickJoin`] of
//!    [`LayerNode::JOIN_KINDS`] and [`LayerNode::join_rule`], and every complete tick that
//!    [`LayerNode::gate`] lets through is answered once, in increasing tick order, with the
//!    step [`LayerNode::assemble`] makes of it. Free-running, the step that `route` returns
//!    runs at once. A step is [`LayerNode::step`] (the core) then [`LayerNode::publish`];
//! 6. the log of the core's warnings and of ignored lockstep messages ([`Warnings`]: each
//!    kind at its 1st, 10th, 100th, ... occurrence, so a steady condition does not flood it;
//!    the ids a layer does not know are drops, [`Warnings::drop_message`]);
//! 7. clean shutdown on SIGINT / SIGTERM: the last save, then the node leaves the graph;
//!    on SIGUSR1 ([`crate::node::NO_LAST_SAVE`]) the same without the last save.
//!
//! [`Dispatch`] is the DDS-free half of the loop (routing and the join), so a layer's
//! routing can be unit-tested without a participant.

use std::collections::HashMap;
use std::fmt;
use std::future::Future;
use std::path::{Path, PathBuf};
use std::pin::Pin;
use std::process::ExitCode;

use eslas_msgs::{Perception, RosMessage};
use futures::stream::{SelectAll, Stream, StreamExt};
use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::checkpoint::{choose, keep_previous, previous, CheckpointId, Choice, EpisodeClock};
use crate::drops::{DropLog, DropReason};
use crate::log::{LogLevel, Logger};
use crate::node::{run_node, shutdown_signal, Node, NodeError, Publisher, WriterId, NO_LAST_SAVE};
use crate::param_server::{ParamChange, ParamSpec};
use crate::params::Parameters;
use crate::qos::Qos;
use crate::tick::{Insert, TickJoin, TickSet};

/// How a layer node paces itself: parameter `lockstep` (docs/interfaces.md, tick protocol).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pacing {
    /// `lockstep: true`: tick k is answered exactly once, in increasing tick order, when
    /// its inputs are joined; nothing depends on wall time.
    Lockstep,
    /// `lockstep: false` (default): a triggering message is answered when it arrives, with
    /// the latest of the other inputs.
    FreeRunning,
}

impl Pacing {
    /// The pacing from parameter `lockstep` (bool, default false).
    pub fn from_params(params: &Parameters) -> Result<Pacing, String> {
        let lockstep = params
            .get_bool("lockstep", false)
            .map_err(|e| e.to_string())?;
        Ok(if lockstep {
            Pacing::Lockstep
        } else {
            Pacing::FreeRunning
        })
    }

    /// Lockstep?
    pub fn is_lockstep(self) -> bool {
        self == Pacing::Lockstep
    }

    /// The QoS the tick topics are read with: [`Qos::Lockstep`] in lockstep (reliable,
    /// transient-local, as the lockstep writers), [`Qos::Default`] free-running (reliable,
    /// volatile: matches any reliable writer).
    pub fn input_qos(self) -> Qos {
        match self {
            Pacing::Lockstep => Qos::Lockstep,
            Pacing::FreeRunning => Qos::Default,
        }
    }

    /// `lockstep` or `free-running`, for the log.
    pub fn name(self) -> &'static str {
        match self {
            Pacing::Lockstep => "lockstep",
            Pacing::FreeRunning => "free-running",
        }
    }
}

/// Where an incoming message goes ([`LayerNode::route`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Route<M, S> {
    /// Into the lockstep join, as kind `kind` (an index into [`LayerNode::JOIN_KINDS`]) of
    /// tick `tick`.
    Join {
        /// Slot of the join.
        kind: usize,
        /// Tick it belongs to.
        tick: u64,
        /// The message.
        msg: M,
    },
    /// A step of the core is due now, with this input (free-running).
    Step(S),
    /// The layer kept the message (e.g. as the latest of its kind); nothing is due.
    Kept,
}

/// Why [`LayerNode::save`] is called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Save {
    /// After a step the checkpoint schedule names ([`Checkpoint`]: every `checkpoint_ticks`
    /// in lockstep, else [`LayerNode::save_due`]).
    Periodic,
    /// After a step whose perception began a new episode
    /// ([`crate::checkpoint::EpisodeClock`]).
    EpisodeEnd,
    /// On SIGINT / SIGTERM, the last one.
    Shutdown,
}

/// A layer of ESLAS as a ROS 2 node: what the driver [`run`] needs from it.
///
/// Hooks with a default do nothing (a layer without persistence leaves them out).
pub trait LayerNode: Sized + 'static {
    /// The node's default name (`-r __node:=` renames it).
    const NAME: &'static str;
    /// The kinds of the lockstep join, in slot order, by topic (for the log); their
    /// number is the join's number of slots.
    const JOIN_KINDS: &'static [&'static str];

    /// What [`LayerNode::load_config`] reads.
    type Config;
    /// One message of any subscribed topic (an enum, one variant per topic).
    type Input: 'static;
    /// The input of one step of the core.
    type Step;
    /// What one step produces, to publish.
    type Output;
    /// The node's publishers ([`LayerNode::connect`] makes them).
    type Publishers;

    /// The configuration hook: the layer's configuration from the node's parameters. An
    /// error refuses to start.
    fn load_config(node: &Node) -> Result<Self::Config, String>;

    /// The layer (its core) for `config` and `pacing`. An error refuses to start.
    fn new(config: Self::Config, pacing: Pacing, node: &Node) -> Result<Self, String>;

    /// Persistence hook: the layer's knowledge file (`None`: no persistence). The driver
    /// chooses which checkpoint to resume from ([`crate::checkpoint::choose`]: this file or
    /// its `.prev`, the newest one every layer of the set holds) and keeps the previous
    /// checkpoint beside it at every save.
    fn knowledge_file(&self) -> Option<PathBuf> {
        None
    }

    /// Persistence hook: restores what the layer knew from the knowledge file at `from`,
    /// at start, before any topic is connected. An error means the file cannot be used
    /// (corrupt, incompatible): it is set aside and the node refuses to start unless
    /// `start_fresh` ([`unusable_knowledge`]).
    fn restore(&mut self, _node: &Node, _from: &Path) -> Result<(), String> {
        Ok(())
    }

    /// The perception a step answers (its tick and the episode clock,
    /// [`crate::checkpoint::EpisodeClock`]); `None`: the layer reads none.
    fn perception(_step: &Self::Step) -> Option<&Perception> {
        None
    }

    /// Subscribes the layer's input topics (through `inputs`) and creates its publishers.
    fn connect(
        &self,
        node: &Node,
        inputs: &mut Inputs<Self::Input>,
    ) -> Result<Self::Publishers, NodeError>;

    /// Where `msg` goes under `pacing`.
    fn route(&mut self, msg: Self::Input, pacing: Pacing) -> Route<Self::Input, Self::Step>;

    /// Lockstep: a message the layer keeps aside (not joined, e.g. a latched catalog) that
    /// must come from the same participant (node) as the writer join kind `kind` is
    /// pinned to: `Some((topic, kind))`. Once that kind is pinned, such a message from
    /// another participant is dropped and counted (`foreign_writer`). Default: none.
    fn same_participant_as(_msg: &Self::Input) -> Option<(&'static str, usize)> {
        None
    }

    /// Lockstep: is tick `tick` complete with these slots (indexed as
    /// [`LayerNode::JOIN_KINDS`])?
    fn join_rule(tick: u64, slots: &[Option<Self::Input>]) -> bool;

    /// Lockstep: may the next complete tick be answered now? `false` waits for a later
    /// message (e.g. the catalog a status names). Default: yes.
    fn gate(&self, _tick: u64, _slots: &[Option<Self::Input>]) -> bool {
        true
    }

    /// Lockstep: the step of one complete tick (`None` skips the tick).
    fn assemble(&mut self, set: TickSet<Self::Input>) -> Option<Self::Step>;

    /// One step of the core; its warnings go to `warnings`.
    fn step(&mut self, step: Self::Step, node: &Node, warnings: &mut Warnings) -> Self::Output;

    /// Publishes what a step produced (failures are logged: [`publish_or_log`]).
    fn publish(
        &self,
        out: Self::Output,
        publishers: &Self::Publishers,
        node: &Node,
    ) -> impl Future<Output = ()>;

    /// The sources of the layer's configuration structs (`include_str!("config.rs")`),
    /// whose field docs describe its parameters to `ros2 param describe`
    /// ([`crate::param_server::field_docs`]). Default: none.
    fn config_sources() -> Vec<&'static str> {
        Vec::new()
    }

    /// Parameters hook: the parameters that take effect at run time, declared settable
    /// (with ranges); every other parameter the layer read is declared read-only. Default:
    /// none.
    fn settable_params(&self) -> Vec<ParamSpec> {
        Vec::new()
    }

    /// Parameters hook: applies an accepted set of a settable parameter (its range and
    /// check passed), between steps. An error is logged. Default: nothing to apply.
    fn set_param(&mut self, _change: &ParamChange) -> Result<(), String> {
        Ok(())
    }

    /// Persistence hook: is a periodic save due after the step just made? Default: never.
    fn save_due(&mut self) -> bool {
        false
    }

    /// Persistence hook: saves what the layer knows to its knowledge file, atomically,
    /// with checkpoint `id` in it (the top-level field `checkpoint`,
    /// [`crate::checkpoint::read_id`]). Default: nothing to save.
    fn save(&mut self, _node: &Node, _why: Save, _id: &CheckpointId) -> Result<(), String> {
        Ok(())
    }
}

/// One subscription's messages, each with its writer.
type InputStream<M> = Pin<Box<dyn Stream<Item = (M, WriterId)>>>;

/// The subscriptions of a layer node, merged into one stream of the layer's input type
/// (what [`LayerNode::connect`] fills).
pub struct Inputs<M> {
    pacing: Pacing,
    streams: SelectAll<InputStream<M>>,
}

impl<M: 'static> Inputs<M> {
    /// No subscription yet.
    pub fn new(pacing: Pacing) -> Self {
        Self {
            pacing,
            streams: SelectAll::new(),
        }
    }

    /// The node's pacing.
    pub fn pacing(&self) -> Pacing {
        self.pacing
    }

    /// Subscribes `topic` (resolved and remapped) with `qos`; each message becomes an input
    /// through `wrap`. Returns the fully qualified topic name.
    pub fn subscribe<T>(
        &mut self,
        node: &Node,
        topic: &str,
        qos: Qos,
        wrap: fn(T) -> M,
    ) -> Result<String, NodeError>
    where
        T: RosMessage + DeserializeOwned + 'static,
    {
        let sub = node.subscription::<T>(topic, qos)?;
        let fqn = sub.topic().to_string();
        let stream = futures::stream::unfold(sub, move |sub| async move {
            let (msg, writer) = sub.recv_from().await;
            Some(((wrap(msg), writer), sub))
        });
        self.streams.push(Box::pin(stream));
        Ok(fqn)
    }

    /// [`Inputs::subscribe`] with the QoS of a tick topic ([`Pacing::input_qos`]).
    pub fn tick_topic<T>(
        &mut self,
        node: &Node,
        topic: &str,
        wrap: fn(T) -> M,
    ) -> Result<String, NodeError>
    where
        T: RosMessage + DeserializeOwned + 'static,
    {
        self.subscribe(node, topic, self.pacing.input_qos(), wrap)
    }

    /// The next message of any subscription and its writer (`None` when there is no
    /// subscription). Cancel-safe.
    async fn next(&mut self) -> Option<(M, WriterId)> {
        self.streams.next().await
    }
}

/// The log of a layer node's warnings: each kind is logged at its 1st, 10th, 100th, ...
/// occurrence (with the count from the 10th on), so a steady condition does not flood it.
#[derive(Debug)]
pub struct Warnings {
    logger: Logger,
    counts: HashMap<String, u64>,
    /// The messages the layer dropped in its steps (e.g. unknown ids), per topic and
    /// reason ([`Warnings::drop_message`]); the driver adds them to the node's drops.
    drops: DropLog,
}

impl Warnings {
    /// Logs through `logger`.
    pub fn new(logger: Logger) -> Self {
        Self {
            logger,
            counts: HashMap::new(),
            drops: DropLog::default(),
        }
    }

    /// Counts a message (or a part of one) the layer could not use on `topic` for
    /// `reason` (e.g. [`DropReason::UnknownId`]: a skill, object or drive id it does not
    /// know) and logs it rate-limited (the first, then every power of two,
    /// [`DropLog::record`]); reported at shutdown and in the run's summary with the
    /// node's other drops.
    pub fn drop_message(&mut self, topic: &str, reason: DropReason, detail: &str) {
        if let Some(line) = self.drops.record(topic, reason, detail) {
            self.logger.warn(&line);
        }
    }

    /// The drops [`Warnings::drop_message`] counted.
    pub fn drops(&self) -> &DropLog {
        &self.drops
    }

    /// Counts one `kind` and logs `text` at `level` if the count is a power of ten.
    pub fn report(&mut self, kind: &str, level: LogLevel, text: &str) {
        let n = self.counts.entry(kind.to_string()).or_insert(0);
        *n += 1;
        if !is_power_of_ten(*n) {
            return;
        }
        if *n == 1 {
            self.logger.log(level, text, file!(), line!());
        } else {
            let msg = format!("{text} ({n} times)");
            self.logger.log(level, &msg, file!(), line!());
        }
    }

    /// [`Warnings::report`] at warn level, the warning's text being its kind.
    pub fn warn(&mut self, warning: &dyn fmt::Display) {
        let text = warning.to_string();
        self.report(&text, LogLevel::Warn, &text);
    }

    /// How often `kind` was reported.
    pub fn count(&self, kind: &str) -> u64 {
        self.counts.get(kind).copied().unwrap_or(0)
    }
}

/// 1, 10, 100, ...
fn is_power_of_ten(n: u64) -> bool {
    let mut m = n;
    while m >= 10 && m.is_multiple_of(10) {
        m /= 10;
    }
    m == 1
}

/// The DDS-free half of the driver's loop: routing and the lockstep join.
///
/// Lockstep input that cannot stall or steer a run (docs/interfaces.md): the join has a
/// window of one tick (the tick the node answers next; [`TickJoin::window`]), so a
/// message of a later tick is dropped; each join kind (tick topic) is pinned to the writer
/// whose message was used in the first answered tick, and messages of any other writer
/// are dropped from then on. Every drop (future, stale, duplicate, foreign writer,
/// overflow) is counted per topic and reason ([`Dispatch::drops`]) and logged
/// rate-limited (the first, then every power of two).
pub struct Dispatch<L: LayerNode> {
    pacing: Pacing,
    join: TickJoin<L::Input>,
    /// The writer of each message in the join, by (tick, kind).
    writers: HashMap<(u64, usize), WriterId>,
    /// The writer each kind is pinned to, once a tick was answered.
    pinned: Vec<Option<WriterId>>,
    drops: DropLog,
    /// The tick of the last step [`Dispatch::next_ready`] handed out.
    last_tick: Option<u64>,
}

impl<L: LayerNode> Dispatch<L> {
    /// An empty join of [`LayerNode::JOIN_KINDS`] under [`LayerNode::join_rule`], with a
    /// window of one tick.
    pub fn new(pacing: Pacing) -> Self {
        Self {
            pacing,
            join: TickJoin::with_rule(L::JOIN_KINDS.len(), L::join_rule).window(1),
            writers: HashMap::new(),
            pinned: vec![None; L::JOIN_KINDS.len()],
            drops: DropLog::default(),
            last_tick: None,
        }
    }

    /// Lockstep: the tick of the last step handed out.
    pub fn last_tick(&self) -> Option<u64> {
        self.last_tick
    }

    /// The messages dropped so far, per topic (join kind) and reason.
    pub fn drops(&self) -> &DropLog {
        &self.drops
    }

    /// The writer kind `kind` is pinned to.
    pub fn pinned(&self, kind: usize) -> Option<WriterId> {
        self.pinned.get(kind).copied().flatten()
    }

    fn drop_msg(&mut self, warnings: &Warnings, topic: &str, reason: DropReason, detail: &str) {
        if let Some(line) = self.drops.record(topic, reason, detail) {
            warnings.logger.warn(&format!("lockstep: {line}"));
        }
    }

    /// [`Dispatch::receive_from`] with an unknown writer (never pinned).
    pub fn receive(
        &mut self,
        layer: &mut L,
        msg: L::Input,
        warnings: &mut Warnings,
    ) -> Option<L::Step> {
        self.receive_from(layer, msg, None, warnings)
    }

    /// Routes one message of writer `from`: returns the step due now, if any
    /// (free-running). A message for the join that is a duplicate, comes after its tick
    /// was answered, is beyond the window or comes from another writer than its topic's
    /// pinned one is dropped and counted.
    pub fn receive_from(
        &mut self,
        layer: &mut L,
        msg: L::Input,
        from: Option<WriterId>,
        warnings: &mut Warnings,
    ) -> Option<L::Step> {
        if let (Pacing::Lockstep, Some((topic, kind)), Some(w)) =
            (self.pacing, L::same_participant_as(&msg), from)
        {
            if let Some(Some(p)) = self.pinned.get(kind) {
                if w.participant() != p.participant() {
                    let detail = format!(
                        "from writer {w}, not of the participant of the set's {} writer {p}",
                        L::JOIN_KINDS.get(kind).copied().unwrap_or("?")
                    );
                    self.drop_msg(warnings, topic, DropReason::ForeignWriter, &detail);
                    return None;
                }
            }
        }
        let (kind, tick, msg) = match layer.route(msg, self.pacing) {
            Route::Kept => return None,
            Route::Step(step) => return Some(step),
            Route::Join { kind, tick, msg } => (kind, tick, msg),
        };
        let topic = L::JOIN_KINDS.get(kind).copied().unwrap_or("?");
        if let (Some(w), Some(Some(p))) = (from, self.pinned.get(kind)) {
            if w != *p {
                let detail = format!("tick {tick} from writer {w}, not the set's writer {p}");
                self.drop_msg(warnings, topic, DropReason::ForeignWriter, &detail);
                return None;
            }
        }
        let next = self.join.min_tick();
        let (reason, detail) = match self.join.insert(kind, tick, msg) {
            Ok(Insert::Accepted) => {
                if let Some(w) = from {
                    self.writers.insert((tick, kind), w);
                }
                return None;
            }
            Ok(Insert::Duplicate) => (
                DropReason::Duplicate,
                format!("a second message for tick {tick} (the first is kept)"),
            ),
            Ok(Insert::Stale) => (
                DropReason::Stale,
                format!("tick {tick}: that tick is answered (next: {next})"),
            ),
            Ok(Insert::Future) => (
                DropReason::FutureTick,
                format!("tick {tick} while the next tick to answer is {next}"),
            ),
            Ok(Insert::Overflow) => (
                DropReason::Overflow,
                format!("tick {tick}: too many ticks buffered"),
            ),
            Err(e) => {
                warnings.report("join", LogLevel::Error, &format!("lockstep: {e}"));
                return None;
            }
        };
        self.drop_msg(warnings, topic, reason, &detail);
        None
    }

    /// Pins every kind not pinned yet to the writer of its message in answered tick `tick`.
    fn pin(&mut self, tick: u64, warnings: &Warnings) {
        for (kind, pin) in self.pinned.iter_mut().enumerate() {
            if pin.is_none() {
                if let Some(w) = self.writers.get(&(tick, kind)) {
                    *pin = Some(*w);
                    let topic = L::JOIN_KINDS.get(kind).copied().unwrap_or("?");
                    warnings.logger.debug(&format!(
                        "lockstep: {topic} pinned to writer {w} (others are dropped)"
                    ));
                }
            }
        }
        self.writers.retain(|(t, _), _| *t > tick);
    }

    /// Lockstep: the step of the next complete tick that the layer's gate lets through.
    /// Complete ticks the layer skips are handed out and dropped.
    pub fn next_ready(&mut self, layer: &mut L, warnings: &Warnings) -> Option<L::Step> {
        loop {
            let (tick, slots) = self.join.peek_ready()?;
            if !layer.gate(tick, slots) {
                return None;
            }
            let set = self.join.pop_ready()?;
            self.pin(set.tick, warnings);
            self.last_tick = Some(set.tick);
            if let Some(step) = layer.assemble(set) {
                return Some(step);
            }
        }
    }

    /// Routes `msgs` one by one and returns every step made, in the order the driver's
    /// loop answers them ([`Dispatch::receive`], then [`Dispatch::next_ready`] until none).
    pub fn feed(
        &mut self,
        layer: &mut L,
        msgs: impl IntoIterator<Item = L::Input>,
        warnings: &mut Warnings,
    ) -> Vec<L::Step> {
        let mut steps = Vec::new();
        for msg in msgs {
            steps.extend(self.receive(layer, msg, warnings));
            while let Some(step) = self.next_ready(layer, warnings) {
                steps.push(step);
            }
        }
        steps
    }
}

/// Publishes `msg`; a failure is logged as an error naming the tick (the node goes on).
pub async fn publish_or_log<T: Serialize>(
    node: &Node,
    publisher: &Publisher<T>,
    msg: T,
    tick: u64,
) {
    if let Err(e) = publisher.publish_async(msg).await {
        node.error(&format!("tick {tick}: {e}"));
    }
}

/// The whole `main` of layer `L`'s node binary (see the module docs). Exit codes: 0
/// after SIGINT / SIGTERM, 1 on a bad configuration or a failed last save, 2 on a bad
/// command line.
pub async fn run<L: LayerNode>() -> ExitCode {
    run_node(L::NAME, drive::<L>).await
}

/// [`run`] on a node that exists: configuration, restore, topics, the loop until SIGINT
/// / SIGTERM, the last save.
pub async fn drive<L: LayerNode>(node: &Node) -> Result<(), String> {
    let pacing = Pacing::from_params(node.params()).map_err(|e| format!("configuration: {e}"))?;
    let config = L::load_config(node).map_err(|e| format!("configuration: {e}"))?;
    let mut layer = L::new(config, pacing, node).map_err(|e| format!("configuration: {e}"))?;
    let mut persistence = Persistence::from_params(node.params(), pacing)
        .map_err(|e| format!("configuration: {e}"))?;
    let peers = node
        .params()
        .get_string_list("knowledge_set", &[])
        .map_err(|e| format!("configuration: {e}"))?;
    node.declare_read_parameters(
        &crate::param_server::field_docs(&L::config_sources()),
        layer.settable_params(),
    );
    node.warn_unused_params();
    let mut changes = node.param_changes();
    restore_knowledge(&mut layer, node, &peers)?;
    let mut inputs = Inputs::new(pacing);
    let publishers = layer
        .connect(node, &mut inputs)
        .map_err(|e| e.to_string())?;
    let mut dispatch = Dispatch::<L>::new(pacing);
    let mut warnings = Warnings::new(node.logger());
    let mut stop = std::pin::pin!(shutdown_signal());
    loop {
        let msg = tokio::select! {
            sig = &mut stop => {
                node.info(&format!("{sig}: shutting down"));
                if sig == NO_LAST_SAVE {
                    node.merge_drops(dispatch.drops());
                    node.merge_drops(&warnings.drops);
                    node.warn(&format!(
                        "{sig}: stopping without the last save at tick {} (the knowledge files \
                         keep the last checkpoint, common to every layer)",
                        persistence.tick
                    ));
                    return Ok(());
                }
                break;
            }
            Some(change) = next_change(&mut changes) => {
                match layer.set_param(&change) {
                    Ok(()) => node.info(&format!("parameter '{}' set to {:?}", change.name, change.value)),
                    Err(e) => node.error(&format!("parameter '{}': {e}", change.name)),
                }
                continue;
            }
            msg = inputs.next() => msg,
        };
        let Some((msg, writer)) = msg else {
            return Err("no input topic to read".into());
        };
        if let Some(step) = dispatch.receive_from(&mut layer, msg, Some(writer), &mut warnings) {
            answer(
                &mut layer,
                step,
                None,
                &mut persistence,
                node,
                &publishers,
                &mut warnings,
            )
            .await;
        }
        while let Some(step) = dispatch.next_ready(&mut layer, &warnings) {
            let tick = dispatch.last_tick();
            answer(
                &mut layer,
                step,
                tick,
                &mut persistence,
                node,
                &publishers,
                &mut warnings,
            )
            .await;
        }
    }
    node.merge_drops(dispatch.drops());
    node.merge_drops(&warnings.drops);
    let saved = save_checkpoint(&mut layer, node, Save::Shutdown, &persistence);
    if saved.is_ok() && layer.knowledge_file().is_some() {
        node.info(&format!("checkpoint: {}", persistence.id()));
    }
    saved
}

/// The knowledge the layer resumes from ([`crate::checkpoint::choose`] over its file and
/// the other layers' files of `knowledge_set`); a corrupt file or a set without a common
/// checkpoint goes to [`unusable_knowledge`].
fn restore_knowledge<L: LayerNode>(
    layer: &mut L,
    node: &Node,
    knowledge_set: &[String],
) -> Result<(), String> {
    let Some(own) = layer.knowledge_file() else {
        return Ok(());
    };
    let peers: Vec<PathBuf> = knowledge_set
        .iter()
        .map(PathBuf::from)
        .filter(|p| *p != own)
        .collect();
    match choose(&own, &peers) {
        Choice::Fresh => {
            node.info(&format!(
                "no knowledge file at {}: starting from scratch",
                own.display()
            ));
            Ok(())
        }
        Choice::Load(from) => match layer.restore(node, &from) {
            Ok(()) => {
                let id = match crate::checkpoint::read_id(&from) {
                    crate::checkpoint::FileId::Id(Some(id)) => id.to_string(),
                    _ => "no checkpoint id".into(),
                };
                node.info(&format!(
                    "knowledge restored from {} ({id})",
                    from.display()
                ));
                Ok(())
            }
            Err(e) => unusable_knowledge(node, &own, Unusable::Corrupt, &e),
        },
        Choice::Corrupt(e) => unusable_knowledge(node, &own, Unusable::Corrupt, &e),
        Choice::Mismatch(e) => unusable_knowledge(node, &own, Unusable::Mismatch, &e),
    }
}

/// Why a knowledge file cannot be used ([`unusable_knowledge`]); its name is the label
/// of the set-aside file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unusable {
    /// It does not load (corrupt, truncated, of another format or configuration).
    Corrupt,
    /// It loads, but the set's files hold no common checkpoint.
    Mismatch,
}

impl Unusable {
    /// `corrupt` or `mismatch`.
    pub fn name(self) -> &'static str {
        match self {
            Unusable::Corrupt => "corrupt",
            Unusable::Mismatch => "mismatch",
        }
    }
}

/// Save points and checkpoint ids of the driver: when to save ([`Checkpoint`], and at
/// every episode end the [`EpisodeClock`] of parameter `episode_clock` marks), the run
/// (parameter `run_id`) and the last tick answered.
#[derive(Debug, Clone)]
pub struct Persistence {
    checkpoint: Checkpoint,
    clock: EpisodeClock,
    run: String,
    lockstep: bool,
    tick: u64,
}

impl Persistence {
    /// From parameters `checkpoint_ticks` ([`Checkpoint::from_params`]), `episode_clock`
    /// (`object.property`, default `""`: none) and `run_id` (default `""`).
    pub fn from_params(params: &Parameters, pacing: Pacing) -> Result<Self, String> {
        let clock = params
            .get_string("episode_clock", "")
            .map_err(|e| e.to_string())?;
        Ok(Self {
            checkpoint: Checkpoint::from_params(params, pacing)?,
            clock: EpisodeClock::new(&clock)?,
            run: params.get_string("run_id", "").map_err(|e| e.to_string())?,
            lockstep: pacing.is_lockstep(),
            tick: 0,
        })
    }

    /// The id of a checkpoint saved now.
    pub fn id(&self) -> CheckpointId {
        CheckpointId {
            run: self.run.clone(),
            tick: self.tick,
            lockstep: self.lockstep,
        }
    }

    /// Notes a step of join tick `tick` (lockstep; `None` free-running, where the
    /// perception's tick counts) before it is made: returns whether its perception begins
    /// a new episode (the episode clock went back).
    fn observe(&mut self, tick: Option<u64>, perception: Option<&Perception>) -> bool {
        if let Some(t) = tick.or(perception.map(|p| p.tick)) {
            self.tick = t;
        }
        perception.is_some_and(|p| self.clock.ended(p))
    }

    /// After the step [`Persistence::observe`] saw: why a save is due, if one is: an
    /// episode end, else the checkpoint schedule ([`Checkpoint`]).
    fn due<L: LayerNode>(&self, layer: &mut L, tick: Option<u64>, ended: bool) -> Option<Save> {
        let scheduled = self.checkpoint.due(layer, tick);
        if ended {
            Some(Save::EpisodeEnd)
        } else if scheduled {
            Some(Save::Periodic)
        } else {
            None
        }
    }
}

/// Saves a checkpoint: the previous one is kept as `<file>.prev`
/// ([`crate::checkpoint::keep_previous`]), then [`LayerNode::save`] writes the new one.
fn save_checkpoint<L: LayerNode>(
    layer: &mut L,
    node: &Node,
    why: Save,
    persistence: &Persistence,
) -> Result<(), String> {
    if let Some(path) = layer.knowledge_file() {
        keep_previous(&path)?;
    }
    layer.save(node, why, &persistence.id())
}

/// The next accepted parameter set, if the node has a receiver (else never).
async fn next_change(
    changes: &mut Option<tokio::sync::mpsc::UnboundedReceiver<ParamChange>>,
) -> Option<ParamChange> {
    match changes {
        Some(rx) => rx.recv().await,
        None => std::future::pending().await,
    }
}

/// When a layer saves what it knows between steps, besides every episode end
/// ([`Persistence`]).
///
/// Lockstep, with parameter `checkpoint_ticks` N > 0 (default 300, 30 sim s in CTF): after answering every
/// tick t with (t + 1) a multiple of N, in every layer alike, so the knowledge files of
/// all layers hold the same ticks (a consistent pair; a `kill -9` loses at most
/// the learning since the last episode end or the last N ticks); the layer's own schedule ([`LayerNode::save_due`]) is
/// not used then. Free-running, or `checkpoint_ticks: 0`: the layer's own schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Checkpoint {
    /// Every `n` ticks (lockstep).
    EveryTicks(u64),
    /// The layer's [`LayerNode::save_due`].
    LayerSchedule,
}

impl Checkpoint {
    /// From parameter `checkpoint_ticks` (int >= 0, default 300) and the pacing.
    pub fn from_params(params: &Parameters, pacing: Pacing) -> Result<Checkpoint, String> {
        let n = params
            .get_u64("checkpoint_ticks", 300)
            .map_err(|e| e.to_string())?;
        Ok(if pacing.is_lockstep() && n > 0 {
            Checkpoint::EveryTicks(n)
        } else {
            Checkpoint::LayerSchedule
        })
    }

    /// Is a save due after answering `tick` (`None`: a free-running step)?
    fn due<L: LayerNode>(self, layer: &mut L, tick: Option<u64>) -> bool {
        match (self, tick) {
            (Checkpoint::EveryTicks(n), Some(t)) => {
                t.checked_add(1).is_some_and(|x| x.is_multiple_of(n))
            }
            (Checkpoint::EveryTicks(_), None) => false,
            (Checkpoint::LayerSchedule, _) => layer.save_due(),
        }
    }
}

/// One step: the core, its outputs published, a checkpoint if one is due.
async fn answer<L: LayerNode>(
    layer: &mut L,
    step: L::Step,
    tick: Option<u64>,
    persistence: &mut Persistence,
    node: &Node,
    publishers: &L::Publishers,
    warnings: &mut Warnings,
) {
    let ended = persistence.observe(tick, L::perception(&step));
    let out = layer.step(step, node, warnings);
    layer.publish(out, publishers, node).await;
    if let Some(why) = persistence.due(layer, tick, ended) {
        if let Err(e) = save_checkpoint(layer, node, why, persistence) {
            node.error(&e);
        } else if layer.knowledge_file().is_some() {
            node.debug(&format!("checkpoint ({why:?}): {}", persistence.id()));
        }
    }
}

/// The policy for a knowledge file that exists but cannot be used, the same in every
/// layer: a corrupt one (it does not load) or a mismatched set (the layers' files hold
/// no common checkpoint, [`crate::checkpoint::choose`]). The layer's file and its `.prev`
/// are set aside (renamed to `<name>.<corrupt|mismatch>-<UTC time>`, [`set_aside_as`]),
/// never silently replaced, and the node says so. With parameter `start_fresh: true` the
/// layer then learns from scratch (and saves to `path` again); without it the node
/// refuses to start (the `Err` exits 1).
pub fn unusable_knowledge(
    node: &Node,
    path: &Path,
    why: Unusable,
    error: &str,
) -> Result<(), String> {
    let fresh = node
        .params()
        .get_bool("start_fresh", false)
        .map_err(|e| format!("configuration: {e}"))?;
    let now = std::time::SystemTime::now();
    let mut aside = Vec::new();
    // `.prev` first: another layer reading the set meanwhile sees this file (unusable)
    // or no file of this layer, a mismatch either way, never a `.prev` alone
    for p in [previous(path), path.to_path_buf()] {
        if p.exists() {
            aside.push(set_aside_as(&p, why.name(), now)?.display().to_string());
        }
    }
    let aside = if aside.is_empty() {
        "nothing to set aside".to_string()
    } else {
        format!("set aside as {}", aside.join(", "))
    };
    if fresh {
        node.warn(&format!(
            "{} ({}): {error}; {aside}; start_fresh: learning from scratch",
            path.display(),
            why.name()
        ));
        Ok(())
    } else {
        Err(format!(
            "{} ({}): {error}; {aside}; refusing to start without it (start_fresh:=true \
             learns from scratch)",
            path.display(),
            why.name()
        ))
    }
}

/// [`set_aside_as`] with label `corrupt`.
pub fn set_aside(path: &Path, now: std::time::SystemTime) -> Result<PathBuf, String> {
    set_aside_as(path, "corrupt", now)
}

/// Renames `path` to `<path>.<label>-<YYYYMMDDTHHMMSSZ>` (UTC time `now`) and returns the
/// new name.
pub fn set_aside_as(
    path: &Path,
    label: &str,
    now: std::time::SystemTime,
) -> Result<PathBuf, String> {
    let secs = now
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let mut name = path.as_os_str().to_owned();
    name.push(format!(".{label}-{}", utc_stamp(secs)));
    let aside = PathBuf::from(name);
    std::fs::rename(path, &aside).map_err(|e| {
        format!(
            "{}: cannot set the unusable file aside as {}: {e}",
            path.display(),
            aside.display()
        )
    })?;
    Ok(aside)
}

/// `YYYYMMDDTHHMMSSZ` of `secs` since the Unix epoch (civil date from days, H. Hinnant).
fn utc_stamp(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A layer that joins a "value" (kind 0) and an optional "extra" (kind 1, required
    /// when the value is odd); free-running, a value steps with the latest extra.
    struct Toy {
        latest_extra: Option<u64>,
        gate_open: bool,
    }

    #[derive(Debug, Clone, PartialEq)]
    enum In {
        Value(u64, u64),
        Extra(u64, u64),
        /// Kept aside (like a latched catalog), from the participant of "value".
        Side(u64),
    }

    impl LayerNode for Toy {
        const NAME: &'static str = "toy";
        const JOIN_KINDS: &'static [&'static str] = &["value", "extra"];
        type Config = ();
        type Input = In;
        type Step = (u64, Option<u64>);
        type Output = ();
        type Publishers = ();

        fn load_config(_node: &Node) -> Result<(), String> {
            Ok(())
        }
        fn new(_config: (), _pacing: Pacing, _node: &Node) -> Result<Self, String> {
            unreachable!("not called in these tests")
        }
        fn connect(&self, _node: &Node, _inputs: &mut Inputs<In>) -> Result<(), NodeError> {
            Ok(())
        }
        fn same_participant_as(msg: &In) -> Option<(&'static str, usize)> {
            matches!(msg, In::Side(_)).then_some(("side", 0))
        }
        fn route(&mut self, msg: In, pacing: Pacing) -> Route<In, Self::Step> {
            match (pacing, msg) {
                (_, In::Side(x)) => {
                    self.latest_extra = Some(x);
                    Route::Kept
                }
                (Pacing::Lockstep, In::Value(t, v)) => Route::Join {
                    kind: 0,
                    tick: t,
                    msg: In::Value(t, v),
                },
                (Pacing::Lockstep, In::Extra(t, x)) => Route::Join {
                    kind: 1,
                    tick: t,
                    msg: In::Extra(t, x),
                },
                (Pacing::FreeRunning, In::Value(_, v)) => {
                    Route::Step((v, self.latest_extra.take()))
                }
                (Pacing::FreeRunning, In::Extra(_, x)) => {
                    self.latest_extra = Some(x);
                    Route::Kept
                }
            }
        }
        fn join_rule(_tick: u64, slots: &[Option<In>]) -> bool {
            match &slots[0] {
                Some(In::Value(_, v)) => v % 2 == 0 || slots[1].is_some(),
                _ => false,
            }
        }
        fn gate(&self, _tick: u64, _slots: &[Option<In>]) -> bool {
            self.gate_open
        }
        fn assemble(&mut self, mut set: TickSet<In>) -> Option<Self::Step> {
            let Some(In::Value(_, v)) = set.take(0) else {
                return None;
            };
            let x = match set.take(1) {
                Some(In::Extra(_, x)) => Some(x),
                _ => None,
            };
            Some((v, x))
        }
        fn step(&mut self, _s: Self::Step, _n: &Node, _w: &mut Warnings) {}
        async fn publish(&self, _out: (), _p: &(), _n: &Node) {}
    }

    fn toy() -> Toy {
        Toy {
            latest_extra: None,
            gate_open: true,
        }
    }

    fn warnings() -> Warnings {
        Warnings::new(Logger::stderr("toy", LogLevel::Error))
    }

    fn feed(
        d: &mut Dispatch<Toy>,
        l: &mut Toy,
        w: &mut Warnings,
        msgs: Vec<In>,
    ) -> Vec<(u64, Option<u64>)> {
        d.feed(l, msgs, w)
    }

    #[test]
    fn lockstep_answers_each_complete_tick_once_in_order() {
        let (mut d, mut l, mut w) = (Dispatch::<Toy>::new(Pacing::Lockstep), toy(), warnings());
        let steps = feed(
            &mut d,
            &mut l,
            &mut w,
            vec![
                In::Value(1, 3), // beyond the window of one tick: dropped
                In::Value(0, 2),
                In::Value(1, 3), // odd: waits for its extra
                In::Extra(1, 7),
                In::Value(1, 3), // tick 1 answered: stale
                In::Value(2, 4),
                In::Value(2, 4), // tick 2 answered: stale, not duplicate
            ],
        );
        assert_eq!(steps, vec![(2, None), (3, Some(7)), (4, None)]);
        assert_eq!(d.drops().count("value", DropReason::Stale), 2);
        assert_eq!(d.drops().count("value", DropReason::FutureTick), 1);
        // a duplicate in a tick still pending
        feed(
            &mut d,
            &mut l,
            &mut w,
            vec![In::Value(3, 5), In::Value(3, 5)],
        );
        assert_eq!(d.drops().count("value", DropReason::Duplicate), 1);
        assert_eq!(d.drops().total(), 4);
    }

    #[test]
    fn a_closed_gate_holds_complete_ticks_back() {
        let (mut d, mut l, mut w) = (Dispatch::<Toy>::new(Pacing::Lockstep), toy(), warnings());
        l.gate_open = false;
        assert!(feed(&mut d, &mut l, &mut w, vec![In::Value(0, 2)]).is_empty());
        l.gate_open = true;
        assert_eq!(feed(&mut d, &mut l, &mut w, vec![]), vec![]);
        assert_eq!(
            feed(&mut d, &mut l, &mut w, vec![In::Extra(0, 0)]),
            vec![(2, Some(0))]
        );
    }

    #[test]
    fn each_kind_is_pinned_to_the_writer_of_the_first_answered_tick() {
        let (mut d, mut l, mut w) = (Dispatch::<Toy>::new(Pacing::Lockstep), toy(), warnings());
        let (set, other) = (WriterId([1; 16]), WriterId([2; 16]));
        let mut steps = Vec::new();
        let mut send = |d: &mut Dispatch<Toy>, msg, from| {
            steps.extend(d.receive_from(&mut l, msg, Some(from), &mut w));
            while let Some(s) = d.next_ready(&mut l, &w) {
                steps.push(s);
            }
        };
        send(&mut d, In::Value(0, 2), set);
        assert_eq!(d.pinned(0), Some(set));
        // no extra was used yet
        assert_eq!(d.pinned(1), None);
        // another participant's message for the tick the set's writer is about to send
        send(&mut d, In::Value(1, 99), other);
        send(&mut d, In::Value(1, 4), set);
        assert_eq!(d.drops().count("value", DropReason::ForeignWriter), 1);
        assert_eq!(steps, vec![(2, None), (4, None)]);
    }

    #[test]
    fn a_kept_aside_topic_is_pinned_to_the_participant_of_its_join_kind() {
        let (mut d, mut l, mut w) = (Dispatch::<Toy>::new(Pacing::Lockstep), toy(), warnings());
        let set = WriterId([1; 16]);
        let mut same = [1; 16];
        same[15] = 9; // another writer of the same participant
        let other = WriterId([2; 16]);
        // before the pin: taken
        d.receive_from(&mut l, In::Side(5), Some(other), &mut w);
        assert_eq!(l.latest_extra, Some(5));
        d.receive_from(&mut l, In::Value(0, 2), Some(set), &mut w);
        assert!(d.next_ready(&mut l, &w).is_some());
        d.receive_from(&mut l, In::Side(6), Some(other), &mut w);
        assert_eq!(l.latest_extra, Some(5));
        assert_eq!(d.drops().count("side", DropReason::ForeignWriter), 1);
        d.receive_from(&mut l, In::Side(7), Some(WriterId(same)), &mut w);
        assert_eq!(l.latest_extra, Some(7));
        assert_eq!(d.drops().total(), 1);
    }

    #[test]
    fn checkpoints_fall_on_episode_ends_and_the_schedule() {
        use crate::params::ParamValue;
        let params = Parameters::from_pairs(vec![
            ("checkpoint_ticks".into(), ParamValue::Integer(100)),
            (
                "episode_clock".into(),
                ParamValue::String("robot.episode_time_s".into()),
            ),
            ("run_id".into(), ParamValue::String("r1".into())),
        ]);
        let mut p = Persistence::from_params(&params, Pacing::Lockstep).unwrap();
        let mut l = toy();
        let perception = |tick: u64, clock: f64| Perception {
            tick,
            tuples: vec![eslas_msgs::PerceptionTuple::new(
                "robot",
                "episode_time_s",
                clock,
            )],
            ..Default::default()
        };
        let mut saves = Vec::new();
        for t in 0..250u64 {
            // an episode of 7 s (70 ticks), then the next one
            let clock = (t % 70) as f64 / 10.0;
            let ended = p.observe(Some(t), Some(&perception(t, clock)));
            if let Some(why) = p.due(&mut l, Some(t), ended) {
                saves.push((t, why));
            }
        }
        assert_eq!(
            saves,
            vec![
                (70, Save::EpisodeEnd),
                (99, Save::Periodic),
                (140, Save::EpisodeEnd),
                (199, Save::Periodic),
                (210, Save::EpisodeEnd),
            ]
        );
        assert_eq!(
            p.id(),
            CheckpointId {
                run: "r1".into(),
                tick: 249,
                lockstep: true
            }
        );
        assert!(Persistence::from_params(
            &Parameters::from_pairs(vec![(
                "episode_clock".into(),
                ParamValue::String("nodot".into())
            )]),
            Pacing::Lockstep
        )
        .unwrap_err()
        .contains("object.property"));
    }

    #[test]
    fn free_running_steps_every_trigger_with_the_latest_kept_input() {
        let (mut d, mut l, mut w) = (Dispatch::<Toy>::new(Pacing::FreeRunning), toy(), warnings());
        let steps = feed(
            &mut d,
            &mut l,
            &mut w,
            vec![
                In::Value(0, 1),
                In::Extra(0, 9),
                In::Value(0, 1), // same tick again: free-running steps anyway
                In::Value(5, 2),
            ],
        );
        assert_eq!(steps, vec![(1, None), (1, Some(9)), (2, None)]);
    }

    #[test]
    fn warnings_are_counted_and_logged_at_powers_of_ten() {
        assert!([1, 10, 100, 1000].iter().all(|n| is_power_of_ten(*n)));
        assert!(![0, 2, 11, 20, 101, 110].iter().any(|n| is_power_of_ten(*n)));
        let mut w = warnings();
        for _ in 0..12 {
            w.warn(&"x");
        }
        assert_eq!(w.count("x"), 12);
        assert_eq!(w.count("y"), 0);
    }

    #[test]
    fn unusable_files_are_set_aside_with_the_time() {
        assert_eq!(utc_stamp(0), "19700101T000000Z");
        assert_eq!(utc_stamp(1_798_085_686), "20261224T041446Z");
        let dir = std::env::temp_dir().join(format!("eslas_set_aside_{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("amaf.json");
        std::fs::write(&f, "{trunc").unwrap();
        let t = std::time::UNIX_EPOCH + std::time::Duration::from_secs(86_400);
        let aside = set_aside(&f, t).unwrap();
        assert_eq!(aside, dir.join("amaf.json.corrupt-19700102T000000Z"));
        assert!(!f.exists());
        assert_eq!(std::fs::read_to_string(&aside).unwrap(), "{trunc");
        assert!(set_aside(&f, t).unwrap_err().contains("cannot set"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn lockstep_checkpoints_fall_on_the_same_ticks_in_every_layer() {
        use crate::params::ParamValue;
        let p =
            |n| Parameters::from_pairs(vec![("checkpoint_ticks".into(), ParamValue::Integer(n))]);
        let c = Checkpoint::from_params(&p(100), Pacing::Lockstep).unwrap();
        assert_eq!(c, Checkpoint::EveryTicks(100));
        let mut l = toy();
        let due: Vec<u64> = (0..350).filter(|t| c.due(&mut l, Some(*t))).collect();
        assert_eq!(due, vec![99, 199, 299]);
        assert_eq!(
            Checkpoint::from_params(&p(100), Pacing::FreeRunning).unwrap(),
            Checkpoint::LayerSchedule
        );
        assert_eq!(
            Checkpoint::from_params(&p(0), Pacing::Lockstep).unwrap(),
            Checkpoint::LayerSchedule
        );
        assert_eq!(
            Checkpoint::from_params(&Parameters::default(), Pacing::Lockstep).unwrap(),
            Checkpoint::EveryTicks(300)
        );
    }

    #[test]
    fn pacing_from_the_lockstep_parameter() {
        use crate::params::ParamValue;
        let p = |v| Parameters::from_pairs(vec![("lockstep".into(), v)]);
        assert_eq!(
            Pacing::from_params(&Parameters::default()),
            Ok(Pacing::FreeRunning)
        );
        assert_eq!(
            Pacing::from_params(&p(ParamValue::Bool(true))),
            Ok(Pacing::Lockstep)
        );
        assert!(Pacing::from_params(&p(ParamValue::Integer(1)))
            .unwrap_err()
            .contains("lockstep"));
        assert_eq!(Pacing::Lockstep.input_qos(), Qos::Lockstep);
        assert_eq!(Pacing::FreeRunning.input_qos(), Qos::Default);
    }
}
