//! `eslas_monitor`: the observer of the main job (launch_scripts/ctf.sh). Subscribes to
//! every topic of the node set, records them all to an MCAP file with ROS 2 schemas, keeps
//! the per-push bookkeeping, prints progress (push k of N, sim time, real-time factor, last
//! push time), and when N pushes are done, or on SIGINT/SIGTERM, writes `pushes.csv`,
//! `summary.json` and the figures into `out_dir` and exits.
//!
//! Parameters: `pushes` (int, 30; 0 = run until stopped), `out_dir` (string, "results/ctf"),
//! `record` (bool, true: write `out_dir/ctf.mcap`; false: subscribe only to the topics the
//! bookkeeping reads, so the node set's DDS traffic and this node's CPU are smaller),
//! `condition` (string, "learning"),
//! `seed` (int, 0: the experiment seed, written into the results),
//! `sample_period_s` (float, 50), `lockstep` (bool, false), `stall_timeout_s` (float, 6;
//! 0 = never): in lockstep, when no tick topic advances for this many wall seconds the
//! monitor (30 s at the least before the first perception) names the node the set waits for (logged, and written to `out_dir/stalled`),
//! writes the results it has and exits 1, so `ctf.sh` stops the set.

use eslas_experiment::pipeline::PushBook;
use eslas_experiment::plots;
use eslas_experiment::recorder::{cdr_bytes, McapRecorder};
use eslas_experiment::summary::{write_pushes_csv, write_summary, EffortDigest, Summary};
use eslas_msgs::geometry_msgs::PoseStamped;
use eslas_msgs::nav_msgs::Odometry;
use eslas_msgs::rosgraph_msgs::Clock;
use eslas_msgs::tf2_msgs::TFMessage;
use eslas_msgs::visualization_msgs::MarkerArray;
use eslas_msgs::{
    EpisodeEvent, Motivation, MotorEffort, Perception, RosMessage, SkillCatalog, SkillCommand,
    SkillStatus, StrategyState,
};
use eslas_runtime::{ros_error, ros_info, shutdown_signal, DropReason, Node, Qos, WriterId};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::Instant;
use tokio::sync::mpsc;

/// What the bookkeeping needs from a few topics.
enum Tracked {
    Motivation(Motivation),
    Strategy(StrategyState),
    Event(EpisodeEvent),
    Effort(MotorEffort),
    Clock(Clock),
    Perception(u64),
    Other,
}

/// The latest tick each node of the set answered, to tell which one stopped answering.
#[derive(Debug, Default)]
struct Progress {
    perception: Option<u64>,
    motivation: u64,
    strategy: u64,
    effort: u64,
}

impl Progress {
    /// The node a lockstep set waits for: the first in the tick's chain (motivation,
    /// strategy, AMAF) that has not answered the sim's latest perception, else the sim.
    fn waiting_for(&self) -> (&'static str, String) {
        let Some(k) = self.perception else {
            return ("eslas_sim", "no perception yet".into());
        };
        let behind = |node: &'static str, t: u64| {
            (
                node,
                format!("it answered tick {t}, the sim is at tick {k}"),
            )
        };
        if self.motivation < k {
            behind("eslas_motivation", self.motivation)
        } else if self.strategy < k {
            behind("eslas_strategy", self.strategy)
        } else if self.effort < k {
            behind("eslas_amaf", self.effort)
        } else {
            (
                "eslas_sim",
                format!("every layer answered tick {k}, no perception {} yet", k + 1),
            )
        }
    }
}

/// One received message, encoded for the recording (`data` empty when not recording).
struct Received {
    topic: Arc<String>,
    type_name: Arc<String>,
    schema: Arc<String>,
    data: Vec<u8>,
    tracked: Tracked,
}

/// How a tick topic's samples are pinned to the node set's writer.
#[derive(Clone)]
enum Pin {
    /// Not pinned (not a tick topic).
    No,
    /// To its first writer; `Some(shared)` also makes that writer's participant the sim's.
    First(Option<SimParticipant>),
    /// To a writer of the sim's participant (`episode_event`: its first sample may come
    /// long after the run started, so "the first writer" could be anyone's).
    Sim(SimParticipant),
}

/// The DDS participant of the simulator, from its first perception.
type SimParticipant = Arc<std::sync::Mutex<Option<[u8; 12]>>>;

fn sim_participant(p: &SimParticipant) -> Option<[u8; 12]> {
    match p.lock() {
        Ok(g) => *g,
        Err(poisoned) => *poisoned.into_inner(),
    }
}

fn subscribe<T>(
    node: &Node,
    topic: &str,
    qos: Qos,
    tx: mpsc::UnboundedSender<Received>,
    track: fn(&T) -> Tracked,
    record: bool,
) -> Result<(), String>
where
    T: RosMessage + Serialize + DeserializeOwned + Send + Sync + 'static,
{
    let pin = if qos == Qos::Lockstep {
        Pin::First(None)
    } else {
        Pin::No
    };
    subscribe_pinned(node, topic, qos, pin, tx, track, record)
}

#[allow(clippy::too_many_arguments)]
fn subscribe_pinned<T>(
    node: &Node,
    topic: &str,
    qos: Qos,
    pin: Pin,
    tx: mpsc::UnboundedSender<Received>,
    track: fn(&T) -> Tracked,
    record: bool,
) -> Result<(), String>
where
    T: RosMessage + Serialize + DeserializeOwned + Send + Sync + 'static,
{
    let sub = node
        .subscription::<T>(topic, qos)
        .map_err(|e| e.to_string())?;
    let name = Arc::new(node.resolve(topic).map_err(|e| e.to_string())?);
    let type_name = Arc::new(T::ros_type_name());
    let schema = Arc::new(T::ros2msg_schema().map_err(|e| e.to_string())?);
    // A tick topic is pinned to its first writer (the node set's): another participant's
    // samples neither count as pushes nor enter the recording (docs/interfaces.md).
    let drops = node.drop_counter();
    tokio::spawn(async move {
        let mut writer: Option<WriterId> = None;
        loop {
            let (msg, from) = sub.recv_from().await;
            let foreign = match &pin {
                Pin::No => None,
                Pin::First(shared) => match writer {
                    Some(w) if w != from => Some(format!("not the set's writer {w}")),
                    Some(_) => None,
                    None => {
                        writer = Some(from);
                        if let Some(sim) = shared {
                            if let Ok(mut g) = sim.lock() {
                                *g = Some(from.participant());
                            }
                        }
                        None
                    }
                },
                Pin::Sim(sim) => match sim_participant(sim) {
                    Some(p) if p == from.participant() => None,
                    _ => Some("not of the simulator's participant".to_string()),
                },
            };
            if let Some(why) = foreign {
                drops.record(
                    &name,
                    DropReason::ForeignWriter,
                    &format!("from writer {from}, {why}"),
                );
                continue;
            }
            let data = if record {
                match cdr_bytes(&msg) {
                    Ok(d) => d,
                    Err(e) => {
                        tracing::warn!(target: "eslas", "{e}");
                        continue;
                    }
                }
            } else {
                Vec::new()
            };
            let r = Received {
                topic: name.clone(),
                type_name: type_name.clone(),
                schema: schema.clone(),
                data,
                tracked: track(&msg),
            };
            if tx.send(r).is_err() {
                break;
            }
        }
    });
    Ok(())
}

fn other<T>(_: &T) -> Tracked {
    Tracked::Other
}

fn write_outputs(
    out: &Path,
    condition: &str,
    pushes: u32,
    book: &PushBook,
    wall_s: f64,
) -> Result<Summary, String> {
    let results = std::slice::from_ref(book.result());
    let summary = Summary::from_results(condition, book.result().seed, pushes, results, wall_s);
    write_summary(&out.join("summary.json"), &summary).map_err(|e| e.to_string())?;
    write_pushes_csv(&out.join("pushes.csv"), results).map_err(|e| e.to_string())?;
    let one = std::slice::from_ref(&summary);
    plots::fig13_push_time(&out.join("fig13_push_time.png"), one).map_err(|e| e.to_string())?;
    plots::fig14_experience_regions(&out.join("fig14_experience_regions.png"), one)
        .map_err(|e| e.to_string())?;
    plots::fig15_reward_rate(&out.join("fig15_reward_rate.png"), one).map_err(|e| e.to_string())?;
    Ok(summary)
}

async fn run(node: &Node) -> Result<(), String> {
    let p = node.params();
    let pushes = p.get_i64("pushes", 30).map_err(|e| e.to_string())?;
    let pushes = u32::try_from(pushes)
        .map_err(|_| format!("parameter pushes: {pushes} is not in 0..{}", u32::MAX))?;
    let out = PathBuf::from(
        p.get_string("out_dir", "results/ctf")
            .map_err(|e| e.to_string())?,
    );
    let record = p.get_bool("record", true).map_err(|e| e.to_string())?;
    let condition = p
        .get_string("condition", "learning")
        .map_err(|e| e.to_string())?;
    let sample_period_s = p
        .get_finite_f64("sample_period_s", 50.0)
        .map_err(|e| e.to_string())?;
    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut mcap = if record {
        Some(McapRecorder::create(&out.join("ctf.mcap")).map_err(|e| e.to_string())?)
    } else {
        None
    };

    let (tx, mut rx) = mpsc::unbounded_channel();
    // what the bookkeeping reads
    subscribe::<Motivation>(
        node,
        "motivation",
        Qos::Lockstep,
        tx.clone(),
        |m| Tracked::Motivation(m.clone()),
        record,
    )?;
    subscribe::<StrategyState>(
        node,
        "strategy_state",
        Qos::Lockstep,
        tx.clone(),
        |m| Tracked::Strategy(m.clone()),
        record,
    )?;
    subscribe::<MotorEffort>(
        node,
        "motor_effort",
        Qos::Lockstep,
        tx.clone(),
        |m| Tracked::Effort(m.clone()),
        record,
    )?;
    let sim: SimParticipant = Arc::default();
    subscribe_pinned::<EpisodeEvent>(
        node,
        "episode_event",
        Qos::Lockstep,
        Pin::Sim(sim.clone()),
        tx.clone(),
        |m| Tracked::Event(m.clone()),
        record,
    )?;
    subscribe::<Clock>(
        node,
        "/clock",
        Qos::Clock,
        tx.clone(),
        |m| Tracked::Clock(*m),
        record,
    )?;
    subscribe_pinned::<Perception>(
        node,
        "perception",
        Qos::Lockstep,
        Pin::First(Some(sim)),
        tx.clone(),
        |m| Tracked::Perception(m.tick),
        record,
    )?;
    // ... and the rest of the node set's topics, for the recording only
    if record {
        subscribe::<SkillCommand>(
            node,
            "skill_command",
            Qos::Lockstep,
            tx.clone(),
            other,
            record,
        )?;
        subscribe::<SkillStatus>(
            node,
            "skill_status",
            Qos::Lockstep,
            tx.clone(),
            other,
            record,
        )?;
        subscribe::<SkillCatalog>(
            node,
            "skill_catalog",
            Qos::Latched,
            tx.clone(),
            other,
            record,
        )?;
        subscribe::<Odometry>(node, "odom", Qos::Default, tx.clone(), other, record)?;
        subscribe::<TFMessage>(node, "/tf", Qos::Default, tx.clone(), other, record)?;
        subscribe::<TFMessage>(node, "/tf_static", Qos::Latched, tx.clone(), other, record)?;
        // the world as RViz and Foxglove draw it (config/foxglove_ctf.json opens it)
        subscribe::<MarkerArray>(node, "markers", Qos::Default, tx.clone(), other, record)?;
        for gt in [
            "ground_truth/robot",
            "ground_truth/goal",
            "ground_truth/puck0",
        ] {
            subscribe::<PoseStamped>(node, gt, Qos::Default, tx.clone(), other, record)?;
        }
    }
    drop(tx);

    let seed = p.get_u64("seed", 0).map_err(|e| e.to_string())?;
    let mut book = PushBook::new(0, seed, pushes, sample_period_s);
    let mut stats = (0u32, 0u32);
    let mut last_mot_s: Option<f64> = None;
    let mut sim_s = 0.0f64;
    let wall0 = Instant::now();
    let mut last_print = Instant::now();
    let mut first_sim: Option<(f64, Instant)> = None;
    let mut digest = EffortDigest::default();
    // After the last push: the tick of its event, until whose efforts the digest runs.
    let mut digest_until: Option<u64> = None;
    let mut digest_wait: Option<Instant> = None;
    let mut last_event_tick = 0u64;
    // Efforts wait here until an event tells which side of the run's end they are on: an
    // effort can arrive before the event of its own tick (different topics), and the
    // efforts after the final event are not part of the run.
    let mut pending: VecDeque<(u64, Vec<f64>)> = VecDeque::new();
    let flush =
        |digest: &mut EffortDigest, pending: &mut VecDeque<(u64, Vec<f64>)>, before: u64| {
            while pending.front().is_some_and(|(t, _)| *t < before) {
                if let Some((t, e)) = pending.pop_front() {
                    digest.push(t, &e);
                }
            }
        };
    let lockstep = p.get_bool("lockstep", false).map_err(|e| e.to_string())?;
    let stall_timeout_s = p
        .get_finite_f64("stall_timeout_s", 6.0)
        .map_err(|e| e.to_string())?;
    let mut progress = Progress::default();
    let mut progressed_at = Instant::now();
    let mut watch = tokio::time::interval(std::time::Duration::from_millis(250));
    let mut stalled: Option<String> = None;
    let mut stop = std::pin::pin!(shutdown_signal());
    ros_info!(node, "recording to {} ({} pushes)", out.display(), pushes);
    loop {
        let r = tokio::select! {
            sig = &mut stop => { ros_info!(node, "{sig}: writing results"); break; }
            r = rx.recv() => match r { Some(r) => r, None => break },
            _ = watch.tick(), if lockstep && stall_timeout_s > 0.0 => {
                let quiet_s = progressed_at.elapsed().as_secs_f64();
                // Start-up (discovery, restoring knowledge) may take longer than a tick.
                let limit_s = if progress.perception.is_some() {
                    stall_timeout_s
                } else {
                    stall_timeout_s.max(30.0)
                };
                if quiet_s > limit_s {
                    let (who, why) = progress.waiting_for();
                    let text = format!(
                        "no tick progress for {quiet_s:.1} s: the set waits for {who} ({why}); stopping"
                    );
                    ros_error!(node, "{text}");
                    let file = out.join("stalled");
                    if let Err(e) = std::fs::write(&file, format!("{who}\n{text}\n")) {
                        ros_error!(node, "{}: {e}", file.display());
                    }
                    stalled = Some(text);
                    break;
                }
                continue;
            }
        };
        let before = (
            progress.perception,
            progress.motivation,
            progress.strategy,
            progress.effort,
        );
        match &r.tracked {
            Tracked::Perception(t) => {
                progress.perception = Some(progress.perception.map_or(*t, |p| p.max(*t)));
            }
            Tracked::Clock(c) => {
                sim_s = c.clock.as_secs_f64();
                first_sim.get_or_insert((sim_s, Instant::now()));
            }
            Tracked::Strategy(s) => {
                progress.strategy = progress.strategy.max(s.tick);
                stats = (s.regions, s.experience)
            }
            Tracked::Motivation(m) => {
                progress.motivation = progress.motivation.max(m.tick);
                let now_s = m.stamp.as_secs_f64();
                if let Some(prev) = last_mot_s {
                    if now_s > prev {
                        book.reward(prev, now_s - prev, m, stats);
                    }
                }
                last_mot_s = Some(now_s);
            }
            Tracked::Event(ev) => {
                last_event_tick = last_event_tick.max(ev.tick);
                flush(&mut digest, &mut pending, last_event_tick);
                book.event(ev, ev.stamp.as_secs_f64(), stats);
                let k = book.records().len();
                let what = if ev.outcome == EpisodeEvent::DELIVERED {
                    "delivered"
                } else {
                    "timed out"
                };
                eprintln!(
                    "push {k} of {pushes}: {what} after {:.1} s (sim {:.0} s)",
                    ev.duration_s,
                    ev.stamp.as_secs_f64()
                );
            }
            Tracked::Effort(e) => {
                progress.effort = progress.effort.max(e.tick);
                match digest_until {
                    Some(t) if e.tick < t => digest.push(e.tick, &e.effort),
                    Some(_) => {}
                    None => pending.push_back((e.tick, e.effort.clone())),
                }
            }
            Tracked::Other => {}
        }
        if before
            != (
                progress.perception,
                progress.motivation,
                progress.strategy,
                progress.effort,
            )
        {
            progressed_at = Instant::now();
        }
        if let Some(m) = mcap.as_mut() {
            let t = (sim_s * 1e9) as u64;
            if let Err(e) = m.write_raw(&r.topic, &r.type_name, &r.schema, t, &r.data) {
                ros_error!(node, "{e}; recording stopped");
                mcap = None;
            }
        }
        if last_print.elapsed().as_secs_f64() >= 2.0 {
            last_print = Instant::now();
            let rtf = first_sim.map_or(0.0, |(s0, w0)| {
                (sim_s - s0) / w0.elapsed().as_secs_f64().max(1e-9)
            });
            let last = book
                .records()
                .last()
                .map_or("-".to_string(), |p| format!("{:.1} s", p.push_time_s));
            eprintln!(
                "push {} of {pushes} | sim {:.0} s | {:.0}x real time | last push {last} | regions {} | experience {}",
                book.records().len() + 1,
                sim_s,
                rtf,
                stats.0,
                stats.1
            );
        }
        if pushes > 0 && book.done() {
            // The efforts up to the last event's tick may still be in flight on their topic.
            let until = *digest_until.get_or_insert_with(|| {
                ros_info!(node, "{pushes} pushes done");
                last_event_tick
            });
            flush(&mut digest, &mut pending, until);
            pending.clear();
            if digest.next_tick >= until
                || digest_wait
                    .get_or_insert_with(Instant::now)
                    .elapsed()
                    .as_secs_f64()
                    > 5.0
            {
                break;
            }
        }
    }
    if let Some(m) = mcap {
        m.finish().map_err(|e| e.to_string())?;
    }
    let s = write_outputs(
        &out,
        &condition,
        pushes,
        &book,
        wall0.elapsed().as_secs_f64(),
    )?;
    let digest_path = out.join("effort_digest.json");
    let text = serde_json::to_string_pretty(&digest).map_err(|e| e.to_string())?;
    std::fs::write(&digest_path, text + "\n")
        .map_err(|e| format!("{}: {e}", digest_path.display()))?;
    println!(
        "summary: {} pushes recorded, delivered {:.1} %, first push {:.1} s, last push {:.1} s, converged {:.1} s, \
         regions {:.0}, experience {:.0}; sim {:.0} s in {:.0} s wall; results in {}",
        book.records().len(),
        100.0 * s.success_rate,
        book.records().first().map_or(f64::NAN, |p| p.push_time_s),
        book.records().last().map_or(f64::NAN, |p| p.push_time_s),
        s.converged_push_time_s,
        s.regions_final_mean,
        s.experience_final_mean,
        s.sim_s,
        s.wall_s,
        out.display()
    );
    match stalled {
        Some(text) => Err(text),
        None => Ok(()),
    }
}

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    eslas_runtime::run_node("eslas_monitor", run).await
}
