//! `eslas_sim`: the Capture-The-Flag simulator node (paper Sec. V) on the `eslas_sim::World`
//! core. Run: `eslas_sim --ros-args --params-file config/ctf.yaml`.
//!
//! Parameters (node `eslas_sim`): every world parameter of `eslas_sim::WorldConfig`
//! (`seed`, `dt_s`, `arena_width_m`, ...) and the node's own settings of
//! `eslas_sim::SimNodeConfig` (`lockstep`, `real_time_factor`, `command_timeout_s`,
//! `aux_period_ticks`, `marker_period_ticks`, `lockstep_stats_file`, `lockstep_stats_warmup_ticks`,
//! `lockstep_stats_period_s`), each documented there with its unit and range. A bad value
//! stops the node with an error naming the parameter, its file and line and what is
//! allowed (logged as `configuration: ...`, exit code 1, as every layer node); a name
//! neither declares is logged as a warning.
//!
//! Publishes: `/clock` (rosgraph_msgs/Clock, never 0), `perception` (eslas_msgs/Perception,
//! lockstep QoS), `episode_event` (eslas_msgs/EpisodeEvent, lockstep QoS), `odom`
//! (nav_msgs/Odometry, `odom` -> `base_link`), `/tf` (odom -> base_link), `/tf_static`
//! (map -> odom identity), `ground_truth/robot`, `ground_truth/goal`,
//! `ground_truth/puck<i>` (geometry_msgs/PoseStamped in `map`), `markers`
//! (visualization_msgs/MarkerArray in `map`, every `marker_period_ticks`: walls, goal base,
//! pucks, robot footprint and the running skill's name, `eslas_sim::ros_out::markers`).
//! Subscribes: `motor_effort` (eslas_msgs/MotorEffort), `cmd_vel` (geometry_msgs/Twist,
//! free-running only), `skill_status` (eslas_msgs/SkillStatus: the skill name the markers
//! show; the sim never waits for it). Service: `reset` (std_srvs/Empty): ends the episode (RESET event)
//! and puts the robot back to its start; takes effect at the next tick.
//! Bad commands (NaN, wrong length, out of range) are logged and the robot stops.

use eslas_msgs::geometry_msgs::{PoseStamped, Twist};
use eslas_msgs::nav_msgs::Odometry;
use eslas_msgs::rosgraph_msgs::Clock;
use eslas_msgs::std_srvs::{EmptyRequest, EmptyResponse};
use eslas_msgs::tf2_msgs::TFMessage;
use eslas_msgs::visualization_msgs::MarkerArray;
use eslas_msgs::{EpisodeEvent, MotorEffort, Perception, SkillStatus};
use eslas_runtime::{
    ros_error, ros_info, ros_warn, shutdown_signal, ConfigError, DropReason, Node, NodeError,
    ParamSpec, ParamValue, Publisher, Qos, RosArgs, Subscription, WriterId,
};
use eslas_sim::ros_out::{self, Command, CommandMux, LockstepStats, LockstepSummary};
use eslas_sim::{effort_to_speeds, SimNodeConfig, World, WorldConfig};
use std::process::ExitCode;
use std::time::{Duration, Instant};

struct Settings {
    world: WorldConfig,
    node: SimNodeConfig,
}

/// The world and the node's settings from the node's parameters (one loader); an error
/// names the parameter, its file and line and what is allowed.
fn settings(node: &Node) -> Result<Settings, ConfigError> {
    Ok(Settings {
        world: WorldConfig::from_parameters(node.params())?,
        node: SimNodeConfig::from_parameters(node.params())?,
    })
}

struct Outputs {
    clock: Publisher<Clock>,
    perception: Publisher<Perception>,
    events: Publisher<EpisodeEvent>,
    odom: Publisher<Odometry>,
    tf: Publisher<TFMessage>,
    ground_truth: Vec<Publisher<PoseStamped>>,
    markers: Publisher<MarkerArray>,
    /// `skill_status` (AMAF's), for the running skill's name in the markers.
    skill_status: Subscription<SkillStatus>,
    /// The latest running skill (`skill_id` of the latest `skill_status`).
    skill: std::cell::RefCell<Option<String>>,
}

impl Outputs {
    fn new(node: &Node, world: &World) -> Result<Self, NodeError> {
        let mut ground_truth = Vec::new();
        for (name, _) in ros_out::ground_truth_poses(world) {
            ground_truth.push(
                node.publisher::<PoseStamped>(&format!("ground_truth/{name}"), Qos::Default)?,
            );
        }
        Ok(Self {
            clock: node.publisher::<Clock>("/clock", Qos::Clock)?,
            perception: node.publisher::<Perception>("perception", Qos::Lockstep)?,
            events: node.publisher::<EpisodeEvent>("episode_event", Qos::Lockstep)?,
            odom: node.publisher::<Odometry>("odom", Qos::Default)?,
            tf: node.publisher::<TFMessage>("/tf", Qos::Default)?,
            ground_truth,
            markers: node.publisher::<MarkerArray>("markers", Qos::Default)?,
            skill_status: node.subscription::<SkillStatus>("skill_status", Qos::Default)?,
            skill: std::cell::RefCell::new(None),
        })
    }

    /// Publishes the state of the current tick: events, `/clock`, then the perception, so
    /// that a lockstep peer that reacts to it already has this tick's clock; then (every
    /// `aux_period_ticks` ticks) odometry, `/tf` and ground truth, which no lockstep peer
    /// waits for. Returns the wall time just before the perception was published (the
    /// start of the tick's round trip).
    fn publish(
        &self,
        node: &Node,
        world: &mut World,
        events: &[EpisodeEvent],
        aux_period_ticks: u64,
        marker_period_ticks: u64,
    ) -> Instant {
        let report = |r: Result<(), NodeError>| {
            if let Err(e) = r {
                ros_warn!(node, "{e}");
            }
        };
        // docs/interfaces.md, tick protocol: EpisodeEvent k+1, then /clock k+1, Perception k+1.
        for ev in events {
            report(self.events.publish(ev.clone()));
        }
        report(self.clock.publish(ros_out::clock(world)));
        let perception = world.perception();
        let at = Instant::now();
        report(self.perception.publish(perception));
        if world.tick().is_multiple_of(aux_period_ticks) {
            report(self.odom.publish(ros_out::odometry(world)));
            report(self.tf.publish(ros_out::odom_tf(world)));
            for (p, (_, msg)) in self
                .ground_truth
                .iter()
                .zip(ros_out::ground_truth_poses(world))
            {
                report(p.publish(msg));
            }
        }
        if world.tick().is_multiple_of(marker_period_ticks) {
            let mut skill = self.skill.borrow_mut();
            while let Some(s) = self.skill_status.try_recv() {
                *skill = Some(s.skill_id).filter(|id| !id.is_empty());
            }
            report(
                self.markers
                    .publish(ros_out::markers(world, skill.as_deref())),
            );
        }
        at
    }
}

/// Microseconds of `d`, saturating.
fn micros(d: Duration) -> u32 {
    u32::try_from(d.as_micros()).unwrap_or(u32::MAX)
}

fn log_summary(node: &Node, what: &str, s: &LockstepSummary) {
    ros_info!(
        node,
        "lockstep {what}: {} ticks, {:.0} ticks/s, real-time factor {:.1}; round trip \
         perception -> motor_effort p50 {} us, p99 {} us, max {} us (mean {:.0}); sim step \
         + publish p50 {} us, p99 {} us",
        s.ticks_measured,
        s.ticks_per_s,
        s.real_time_factor,
        s.round_trip.p50_us,
        s.round_trip.p99_us,
        s.round_trip.max_us,
        s.round_trip.mean_us,
        s.sim.p50_us,
        s.sim.p99_us
    );
}

/// Logs the lockstep statistics and writes them to `lockstep_stats_file` (if set).
fn finish_stats(node: &Node, s: &Settings, stats: &LockstepStats, since_first_s: f64) {
    if !s.node.lockstep {
        return;
    }
    let summary = stats.summary();
    log_summary(
        node,
        &format!(
            "statistics (warm-up of {} ticks excluded)",
            summary.warmup_ticks
        ),
        &summary,
    );
    let Some(file) = &s.node.lockstep_stats_file else {
        return;
    };
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let build = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    let overall = if since_first_s > 0.0 {
        stats.len() as f64 * s.world.dt_s / since_first_s
    } else {
        0.0
    };
    let extra = [
        format!("\"machine_cores\": {cores}"),
        format!("\"build\": \"{build}\""),
        format!("\"wall_s_since_first_perception\": {since_first_s:.6}"),
        format!("\"real_time_factor_with_warmup\": {overall:.3}"),
        "\"method\": \"eslas_sim node, lockstep: round trip = wall time from just before \
         publishing Perception k to receiving MotorEffort k; sim_step = MotorEffort k \
         received to just before publishing Perception k+1; wall_s = sum of both over the \
         measured ticks\""
            .to_string(),
    ];
    match std::fs::write(file, summary.to_json(s.world.dt_s, &extra)) {
        Ok(()) => ros_info!(node, "lockstep statistics written to {file}"),
        Err(e) => ros_error!(node, "cannot write lockstep statistics to {file}: {e}"),
    }
}

fn log_events(node: &Node, events: &[EpisodeEvent]) {
    for ev in events {
        let what = match ev.outcome {
            EpisodeEvent::DELIVERED => "delivered",
            EpisodeEvent::TIMEOUT => "timeout",
            _ => "reset",
        };
        ros_info!(
            node,
            "episode {} {what} ({}) after {:.1} s at tick {}",
            ev.episode,
            ev.object_id,
            ev.duration_s,
            ev.tick
        );
    }
}

/// `real_time_factor` is settable at run time (free-running: the step period follows it).
fn real_time_factor_param(s: &Settings) -> ParamSpec {
    let value = match s.node.real_time_factor {
        Some(f) => ParamValue::Double(f),
        None => ParamValue::String(eslas_runtime::config::OFF.to_string()),
    };
    let mut p = ParamSpec::settable(
        "real_time_factor",
        value,
        "Free-running speed as a multiple of real time, > 0 (1 = real time), or 'off': as fast as possible; not used in lockstep; settable at run time (takes effect at the next step)",
    )
    .with_check("a double in (0, 1000], or 'off'", |v| match v {
        ParamValue::Double(f) if f.is_finite() && *f > 0.0 && *f <= 1000.0 => Ok(()),
        ParamValue::String(t) if t == eslas_runtime::config::OFF => Ok(()),
        _ => Err("must be a double in (0, 1000], or 'off'".into()),
    });
    p.dynamic_typing = true;
    p
}

async fn run(node: &Node, s: Settings) -> Result<(), String> {
    let mut param_changes = node.param_changes();
    let mut s = s;
    let mut world = World::new(s.world.clone()).map_err(|e| e.to_string())?;
    let out = Outputs::new(node, &world).map_err(|e| e.to_string())?;
    let tf_static = node
        .publisher::<TFMessage>("/tf_static", Qos::Latched)
        .map_err(|e| e.to_string())?;
    if let Err(e) = tf_static.publish(ros_out::static_tf(world.stamp())) {
        ros_warn!(node, "{e}");
    }
    // Lockstep: reliable transient-local like every tick topic. Free-running: a best-effort
    // reader, which matches reliable and best-effort writers alike.
    let cmd_qos = if s.node.lockstep {
        Qos::Lockstep
    } else {
        Qos::SensorData
    };
    let effort_sub = node
        .subscription::<MotorEffort>("motor_effort", cmd_qos)
        .map_err(|e| e.to_string())?;
    let cmd_vel_sub = node
        .subscription::<Twist>("cmd_vel", Qos::SensorData)
        .map_err(|e| e.to_string())?;
    let reset_srv = node
        .service_server::<EmptyRequest, EmptyResponse>("reset", "std_srvs", "Empty")
        .map_err(|e| e.to_string())?;
    let (vmax, wmax) = (s.world.max_speed_mps, s.world.max_turn_rate_radps);
    ros_info!(
        node,
        "CTF world: {} x {} m, {} puck(s), dt {} s, seed {}; {}",
        s.world.arena_width_m,
        s.world.arena_height_m,
        s.world.puck_count,
        s.world.dt_s,
        s.world.seed,
        if s.node.lockstep {
            "lockstep".to_string()
        } else {
            match s.node.real_time_factor {
                Some(f) => format!("free-running at real-time factor {f}"),
                None => "free-running as fast as possible".to_string(),
            }
        }
    );
    let mut perception_at = out.publish(
        node,
        &mut world,
        &[],
        s.node.aux_period_ticks,
        s.node.marker_period_ticks,
    );
    let first_perception_at = perception_at;
    // Lockstep statistics: two u32 per tick, pre-sized for ~1 h at 300 ticks/s.
    let mut stats = LockstepStats::new(
        s.world.dt_s,
        s.node.lockstep_stats_warmup_ticks,
        if s.node.lockstep { 1 << 20 } else { 0 },
    );
    let mut stats_scratch: Vec<u32> = Vec::new();
    let mut stats_logged_at = Instant::now();
    let mut stats_logged_len = 0usize;
    let mut effort_at: Option<Instant> = None;
    let mut effort_writer: Option<WriterId> = None;

    let mut stop = std::pin::pin!(shutdown_signal());
    let mut pending_reset = false;
    let started = Instant::now();
    let wall_s = || started.elapsed().as_secs_f64();
    let mut mux = CommandMux::new(s.node.command_timeout_s);
    let period_of = |rtf: Option<f64>, dt_s: f64| match rtf {
        Some(f) => Duration::from_secs_f64(dt_s / f),
        None => Duration::ZERO,
    };
    let mut period = period_of(s.node.real_time_factor, s.world.dt_s);
    let mut next = tokio::time::Instant::now() + period;
    let mut waiting_log = tokio::time::interval(Duration::from_secs(5));
    waiting_log.tick().await;
    let mut last_progress = Instant::now();
    let mut cmd_vel_warned = false;

    loop {
        // One step (lockstep: the effort of the current tick; free-running: the latest command).
        let step: Option<Option<Command>>;
        tokio::select! {
            sig = &mut stop => {
                ros_info!(node, "{sig}: shutting down at tick {}", world.tick());
                finish_stats(node, &s, &stats, perception_at.duration_since(first_perception_at).as_secs_f64());
                return Ok(());
            }
            Some(change) = async {
                match param_changes.as_mut() {
                    Some(rx) => rx.recv().await,
                    None => std::future::pending().await,
                }
            } => {
                if change.name == "real_time_factor" {
                    s.node.real_time_factor = match change.value {
                        ParamValue::Double(f) => Some(f),
                        _ => None,
                    };
                    period = period_of(s.node.real_time_factor, s.world.dt_s);
                    next = tokio::time::Instant::now() + period;
                    ros_info!(node, "real_time_factor set to {:?} (step period {:?})", s.node.real_time_factor, period);
                }
                step = None;
            }
            (id, _req) = reset_srv.recv() => {
                pending_reset = true;
                ros_info!(node, "reset requested: takes effect at the next tick");
                if let Err(e) = reset_srv.respond(id, EmptyResponse::default()).await {
                    ros_warn!(node, "{e}");
                }
                step = None;
            }
            (e, writer) = effort_sub.recv_from() => {
                if s.node.lockstep {
                    // docs/interfaces.md: only the effort of the current tick is usable, and
                    // only from the writer whose effort was used first (AMAF's).
                    let topic = effort_sub.topic();
                    if effort_writer.is_some_and(|w| w != writer) {
                        node.drop_message(topic, DropReason::ForeignWriter, &format!("tick {} from writer {writer}, not the set's AMAF", e.tick));
                        step = None;
                    } else if e.tick == world.tick() {
                        effort_writer = Some(writer);
                        effort_at = Some(Instant::now());
                        step = Some(Some(Command::Effort(e.effort)));
                    } else {
                        let reason = if e.tick > world.tick() { DropReason::FutureTick } else { DropReason::Stale };
                        node.drop_message(topic, reason, &format!("tick {} while at tick {}", e.tick, world.tick()));
                        step = None;
                    }
                } else {
                    match effort_to_speeds(&e.effort, vmax, wmax) {
                        Ok(_) => mux.set(Command::Effort(e.effort), wall_s()),
                        Err(err) => {
                            ros_error!(node, "motor_effort ignored, robot stops: {err}");
                            mux.clear();
                        }
                    }
                    step = None;
                }
            }
            t = cmd_vel_sub.recv() => {
                if s.node.lockstep {
                    if !cmd_vel_warned {
                        ros_warn!(node, "cmd_vel ignored in lockstep mode (the robot follows motor_effort)");
                        cmd_vel_warned = true;
                    }
                } else if t.linear.x.is_finite() && t.angular.z.is_finite() {
                    mux.set(Command::Twist(t.linear.x, t.angular.z), wall_s());
                } else {
                    ros_error!(node, "cmd_vel ignored, robot stops: not finite ({}, {})", t.linear.x, t.angular.z);
                    mux.clear();
                }
                step = None;
            }
            _ = tokio::time::sleep_until(next), if !s.node.lockstep => {
                step = Some(mux.current(wall_s()).cloned());
            }
            _ = waiting_log.tick(), if s.node.lockstep => {
                if last_progress.elapsed() > Duration::from_secs(5) {
                    ros_warn!(node, "lockstep: waiting for motor_effort of tick {}", world.tick());
                }
                step = None;
            }
        }
        let Some(command) = step else { continue };
        let report = ros_out::step_with(&mut world, command.as_ref());
        if let Some(err) = &report.input_error {
            ros_error!(
                node,
                "tick {}: command rejected, robot brakes: {err}",
                world.tick() - 1
            );
        }
        let mut events = report.events;
        if pending_reset {
            pending_reset = false;
            mux.clear();
            events.push(world.reset());
        }
        log_events(node, &events);
        let published_at = out.publish(
            node,
            &mut world,
            &events,
            s.node.aux_period_ticks,
            s.node.marker_period_ticks,
        );
        if let Some(got) = effort_at.take() {
            stats.record(
                micros(got.saturating_duration_since(perception_at)),
                micros(published_at.saturating_duration_since(got)),
            );
            if s.node.lockstep_stats_period_s.is_some_and(|period_s| {
                published_at
                    .saturating_duration_since(stats_logged_at)
                    .as_secs_f64()
                    >= period_s
            }) {
                let last = stats.summary_from(stats_logged_len, &mut stats_scratch);
                if last.ticks_measured > 0 {
                    log_summary(node, "last period", &last);
                }
                stats_logged_at = published_at;
                stats_logged_len = stats.len();
            }
        }
        perception_at = published_at;
        last_progress = published_at;
        if !s.node.lockstep {
            next += period;
            let now = tokio::time::Instant::now();
            if period.is_zero() {
                next = now;
                tokio::task::yield_now().await;
            } else if next + Duration::from_secs(1) < now {
                // Fell behind by more than a second (slow machine): do not try to catch up.
                next = now + period;
            }
        }
    }
}

#[tokio::main(flavor = "current_thread")]
async fn main() -> ExitCode {
    let args = match RosArgs::from_env() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("eslas_sim: {e}");
            return ExitCode::from(2);
        }
    };
    let node = match Node::new("eslas_sim", &args) {
        Ok(n) => n,
        Err(e) => {
            eprintln!("eslas_sim: {e}");
            return ExitCode::FAILURE;
        }
    };
    let s = match settings(&node) {
        Ok(s) => s,
        Err(e) => {
            ros_error!(node, "configuration: {e}");
            node.shutdown().await;
            return ExitCode::FAILURE;
        }
    };
    node.declare_read_parameters(
        &eslas_runtime::param_server::field_docs(&[include_str!("../config.rs")]),
        vec![real_time_factor_param(&s)],
    );
    node.warn_unused_params();
    let code = match run(&node, s).await {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            ros_error!(node, "{e}");
            ExitCode::FAILURE
        }
    };
    node.shutdown().await;
    code
}
