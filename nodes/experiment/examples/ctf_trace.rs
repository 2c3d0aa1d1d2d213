//! Per-push trace of the strategy layer in the in-process CTF loop, for diagnosing how the
//! strategy chooses among the skills. It runs `eslas_experiment`'s own loop
//! ([`EslasCores::tick`]) on the configuration `eslas_experiment --config` loads
//! ([`load_layer_configs_checked`], [`LayerConfigs::apply_condition`],
//! [`LayerConfigs::seeded`]), so its push times are those of
//! `eslas_experiment --condition C --experiments 1 --seed SEED`.
//!
//! `cargo run --release -p eslas_experiment --example ctf_trace -- [manual|learning|learning-hint] SEED PUSHES [config.yaml]`
//!
//! Prints, per push: its time, outcome (and where a timed-out push left robot and
//! pucks), the sim seconds each action ran and how many commands issued it, regions,
//! interactions, the splits/merges by heuristic, and the skills offered (the multi-target
//! ones by name; at the end, the first push after which one was). Environment switches:
//! `CTF_TRACE_Q` (every region's values), `CTF_TRACE_AMAF` (AMAF's decision counts and
//! target lists), `CTF_TRACE_SKILL=<id prefix>` (every second of a running skill),
//! `CTF_TRACE_STUCK` (poses every 30 s), `CTF_TRACE_MOVED` (at the end, each property's
//! best prediction model's residuals over the CENTRAL LOG, in robust standard deviations).
//! At the end: the sim seconds each step of a commanded multi-step skill ran, by tens of
//! pushes and by whether the puck was within 1 m of a wall; the sim seconds the robot was
//! commanded a tangent speed of 30 % or more, and of them at a standstill
//! (pinned, as against a wall); the timed-out pushes, and how many left the puck at a wall;
//! per action (and step, of a multi-step one) running when a push's puck first came within
//! 0.4 m of a wall, those pushes and how many of them were delivered after all; per action
//! (and step) running at a delivery, the pushes delivered; the sim seconds the puck spent
//! within 0.4 m of a wall; per skill and target list, the trials that succeeded and failed,
//! split by whether the puck was within 0.4 m of a wall when they ended, and for a
//! multi-step skill the failures by the step they failed in; whether the lookahead's plans
//! came true (`eslas_amaf::policy::PlanAudit`).

use eslas_experiment::config::load_layer_configs_checked;
use eslas_experiment::pipeline::{Condition, EslasCores};
use eslas_msgs::{EpisodeEvent, SkillCommand, SkillStatus};
use eslas_strategy::interaction::TRAIN_IDX;
use eslas_strategy::StrategyCore;
use std::collections::BTreeMap;
use std::path::Path;

/// A puck within this distance of a wall counts as at the wall, m.
const AT_WALL_M: f64 = 0.4;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let condition = match args.get(1).map(String::as_str) {
        None | Some("manual") => Condition::Manual,
        Some("learning") => Condition::Learning,
        Some("learning-hint") => Condition::LearningHint,
        Some(other) => {
            return Err(format!("condition '{other}': manual, learning or learning-hint").into())
        }
    };
    let seed: u64 = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let pushes: usize = args.get(3).map_or(Ok(10), |s| s.parse())?;
    let path = args.get(4).cloned().unwrap_or("config/ctf.yaml".into());
    let (mut cfg, unused) = load_layer_configs_checked(Path::new(&path))?;
    // a parameter this build does not know (a typo, or a stale build) is named, not ignored
    for line in unused {
        eprintln!("ctf_trace: warning: {path}: {line}");
    }
    cfg.apply_condition(condition);
    let dt_s = cfg.world.dt_s;
    let mut cores = EslasCores::new(&cfg.seeded(seed))?;
    let mut done = 0;
    let mut time_by: BTreeMap<String, f64> = BTreeMap::new();
    let mut cmds_by: BTreeMap<String, u32> = BTreeMap::new();
    let mut ends: BTreeMap<String, (u32, u32)> = BTreeMap::new();
    let mut adapt: BTreeMap<String, u32> = BTreeMap::new();
    let mut step_s: BTreeMap<String, [f64; 3]> = BTreeMap::new();
    let (hw, hh) = (
        cfg.world.arena_width_m / 2.0,
        cfg.world.arena_height_m / 2.0,
    );
    // the distance of a pose from the nearest wall, m
    let wall_gap_m = |q: &eslas_sim::Pose2D| (hw - q.x_m.abs()).min(hh - q.y_m.abs());
    let mut times = Vec::new();
    // the first push at whose end a skill on two or more targets was offered
    let mut first_multi: Option<usize> = None;
    // sim s run by choices made while the chosen (region, action) was untried (n below its
    // optimism bound) and by the others: [train untried, train tried, skill untried, skill tried]
    let mut explore_s = [0.0f64; 4];
    let mut current_kind = 3usize;
    // CTF_TRACE_COMMANDS: one line per command, how it ended
    let trace_commands = std::env::var_os("CTF_TRACE_COMMANDS").is_some();
    let mut open_cmd: Option<(String, f64, usize)> = None;
    let mut trial_start_s = 0.0f64;
    let cmd_line = |c: &(String, f64, usize), now_s: f64, end: &str, push: usize| {
        let kinds = ["train untried", "train tried", "untried", "tried"];
        println!(
            "      cmd push {} t {:.1} dur {:.1} {} ({}) end {end}",
            push + 1,
            c.1,
            now_s - c.1,
            c.0,
            kinds[c.2]
        );
    };
    let mut pinned = [0.0f64; 2];
    // per action (and step) running when a push's puck first came within AT_WALL_M of a wall: [pushes,
    // of them delivered]
    let mut to_wall_by: BTreeMap<String, [u32; 2]> = BTreeMap::new();
    // this push's key of `to_wall_by`, once its puck came within AT_WALL_M of a wall
    let mut to_wall_key: Option<String> = None;
    // trial ends per skill@targets: open success / failure, at a wall success / failure
    let mut trial_ends: BTreeMap<String, [u32; 4]> = BTreeMap::new();
    // sim s with puck 0 within AT_WALL_M of a wall
    let mut wall_s = 0.0;
    // the running step at the latest tick, and a multi-step skill's failures per step
    let mut last_step: Option<(usize, usize)> = None;
    let mut fails_in_step: BTreeMap<String, Vec<u32>> = BTreeMap::new();
    // delivered pushes per action (and step) running at the delivery
    let mut delivered_by: BTreeMap<String, u32> = BTreeMap::new();
    // timed-out pushes, and of them those that left puck 0 within AT_WALL_M of a wall
    let mut timeouts = [0u32; 2];
    let trace_skill = std::env::var("CTF_TRACE_SKILL").ok();
    let trace_stuck = std::env::var_os("CTF_TRACE_STUCK").is_some();
    let trace_q = std::env::var_os("CTF_TRACE_Q").is_some();
    let trace_amaf = std::env::var_os("CTF_TRACE_AMAF").is_some();
    println!("push  time_s  outcome  regions  interactions  actions (sim s / commands / succ,fail)  adaptations");
    while done < pushes {
        // the poses the tick's perception is taken at (the world steps at its end)
        let before = cores.world.ground_truth();
        // puck 0 within AT_WALL_M of a wall at this tick's perception
        let puck_at_wall = before
            .pucks
            .first()
            .is_some_and(|q| wall_gap_m(q) < AT_WALL_M);
        let t = cores.tick();
        if let Some(c) = &t.strategy.command {
            current_kind = choice_kind(&cores.strategy, &t.strategy.state, c);
            if trace_commands {
                if let Some(o) = open_cmd.take() {
                    cmd_line(&o, before.time_s, "replaced", done);
                }
                trial_start_s = before.time_s;
                let name = format!("{}@{}", c.skill_id, c.targets.join(","));
                open_cmd = Some((name, before.time_s, current_kind));
            }
            *cmds_by
                .entry(format!("{}@{}", c.skill_id, c.targets.join(",")))
                .or_default() += 1;
        }
        for (_, e) in &t.strategy.adaptations {
            *adapt.entry(format!("{:?}", e.kind)).or_default() += 1;
        }
        let status = &t.amaf.status;
        let running = if t.strategy.state.action == SkillCommand::TRAIN {
            t.strategy.state.action.clone()
        } else {
            format!("{}@{}", status.skill_id, status.targets.join(","))
        };
        *time_by.entry(running.clone()).or_default() += dt_s;
        // sim s in each step of a multi-step skill the strategy commanded, by tens of pushes
        if t.strategy.state.action != SkillCommand::TRAIN {
            if let Some((step, n)) = cores.amaf.running_step().filter(|(_, n)| *n > 1) {
                // ... split by where the puck is: within 1 m of a wall or farther
                let near = before.pucks.first().is_some_and(|q| wall_gap_m(q) < 1.0);
                let key = format!(
                    "{} step {}/{n} puck {}",
                    running,
                    step + 1,
                    if near { "near a wall" } else { "inside" }
                );
                step_s.entry(key).or_insert([0.0; 3])[(done / 10).min(2)] += dt_s;
            }
        }
        explore_s[current_kind] += dt_s;
        // pinned: a commanded tangent speed of 30 % or more while the robot does not move
        let (v_mps, _) = cores.world.robot_velocity();
        if t.amaf
            .effort
            .effort
            .first()
            .is_some_and(|e| e.abs() >= 30.0)
        {
            pinned[0] += dt_s;
            if v_mps.abs() < 0.02 {
                pinned[1] += dt_s;
            }
        }
        if trace_commands && status.status >= SkillStatus::SUCCESS {
            if t.strategy.state.action == SkillCommand::TRAIN {
                // a `train` command runs training trials one after another: each one's list
                let now_s = before.time_s + dt_s;
                println!(
                    "      trial push {} t {:.1} dur {:.1} {}@{} {}",
                    done + 1,
                    trial_start_s,
                    now_s - trial_start_s,
                    status.skill_id,
                    status.targets.join(","),
                    if status.status == SkillStatus::SUCCESS {
                        "success"
                    } else {
                        "failure"
                    }
                );
                trial_start_s = now_s;
            }
            if let Some(o) = open_cmd.take() {
                let end = if status.status == SkillStatus::SUCCESS {
                    "success"
                } else {
                    "failure"
                };
                cmd_line(&o, before.time_s + dt_s, end, done);
            }
        }
        // trial ends per skill and target list, by where the puck was: [open success,
        // open failure, at a wall success, at a wall failure]
        if status.status >= SkillStatus::SUCCESS && !status.skill_id.is_empty() {
            let i =
                2 * usize::from(puck_at_wall) + usize::from(status.status != SkillStatus::SUCCESS);
            let key = format!("{}@{}", status.skill_id, status.targets.join(","));
            trial_ends.entry(key.clone()).or_insert([0; 4])[i] += 1;
            // a multi-step skill's failures by the step it failed in
            if let Some((step, n)) = last_step.filter(|(_, n)| *n > 1) {
                if status.status != SkillStatus::SUCCESS {
                    let k = format!("{key} {}", if puck_at_wall { "at a wall" } else { "open" });
                    let v = fails_in_step.entry(k).or_insert_with(|| vec![0; n]);
                    if let Some(c) = v.get_mut(step) {
                        *c += 1;
                    }
                }
            }
        }
        last_step = cores.amaf.running_step();
        if puck_at_wall {
            wall_s += dt_s;
        }
        match status.status {
            SkillStatus::SUCCESS => ends.entry(running.clone()).or_default().0 += 1,
            SkillStatus::FAILURE => ends.entry(running.clone()).or_default().1 += 1,
            _ => {}
        }
        if let Some(id) = &trace_skill {
            if status.skill_id.starts_with(id.as_str())
                && (t.perception.tick.is_multiple_of(10) || status.status >= SkillStatus::SUCCESS)
            {
                let p = |o: &str, q: &str| t.perception.get(o, q).unwrap_or(f64::NAN);
                println!(
                    "      t {:.1} {} {:?} st {} step {} pl {:.2} err {:.2} | q a {:.2} d {:.2} gd {:.2} behind {:.2} | way a {:.2} d {:.2} | g a {:.2} d {:.2} | robot ({:.2},{:.2}) pucks {:?}",
                    before.time_s, status.skill_id, status.targets, status.status,
                    cores.amaf.running_step().map_or("-".to_string(), |(s, n)| format!("{}/{n}", s + 1)),
                    status.progress, status.error,
                    p("puck0", "angle"), p("puck0", "distance"), p("puck0", "goal_distance"), p("puck0", "behind_angle"),
                    p("puck0_approach", "angle"), p("puck0_approach", "distance"),
                    p("goal", "angle"), p("goal", "distance"), before.robot.x_m, before.robot.y_m, before.pucks
                );
            }
        }
        if trace_stuck && t.perception.tick.is_multiple_of(300) {
            println!(
                "      t {:.0} s: {} robot ({:.2}, {:.2}) pucks {:?} goal {:?}",
                before.time_s,
                t.strategy.state.action,
                before.robot.x_m,
                before.robot.y_m,
                before.pucks,
                before.goal
            );
        }
        // the action running when this push's puck first came within AT_WALL_M of a wall
        if to_wall_key.is_none() && puck_at_wall {
            let step = cores
                .amaf
                .running_step()
                .filter(|(_, n)| *n > 1)
                .map_or(String::new(), |(s, n)| format!(" step {}/{n}", s + 1));
            let key = running_key(&t.strategy.state.action, status) + &step;
            to_wall_by.entry(key.clone()).or_default()[0] += 1;
            to_wall_key = Some(key);
        }
        for ev in &t.events {
            if ev.outcome == EpisodeEvent::RESET {
                continue;
            }
            if let Some(k) = to_wall_key.take() {
                if ev.outcome == EpisodeEvent::DELIVERED {
                    to_wall_by.entry(k).or_default()[1] += 1;
                }
            }
            if ev.outcome == EpisodeEvent::DELIVERED {
                let step = cores
                    .amaf
                    .running_step()
                    .filter(|(_, n)| *n > 1)
                    .map_or(String::new(), |(s, n)| format!(" step {}/{n}", s + 1));
                *delivered_by
                    .entry(running_key(&t.strategy.state.action, status) + &step)
                    .or_default() += 1;
            }
            if trace_commands {
                println!(
                    "      cmd push {} delivered or timed out at t {:.1}",
                    done + 1,
                    before.time_s + dt_s
                );
            }
            if ev.outcome != EpisodeEvent::DELIVERED {
                timeouts[0] += 1;
                if puck_at_wall {
                    timeouts[1] += 1;
                }
                // where a timed-out push left the robot and the pucks (the last tick's pose)
                let pucks: Vec<String> = before
                    .pucks
                    .iter()
                    .map(|p| format!("({:.2}, {:.2})", p.x_m, p.y_m))
                    .collect();
                println!(
                    "      timeout: robot ({:.2}, {:.2}) pucks {}",
                    before.robot.x_m,
                    before.robot.y_m,
                    pucks.join(" ")
                );
            }
            done += 1;
            times.push(ev.duration_s);
            let acts: Vec<String> = time_by
                .iter()
                .map(|(k, v)| {
                    let (s, f) = ends.get(k).copied().unwrap_or_default();
                    format!(
                        "{k}: {v:.1}/{}/{s},{f}",
                        cmds_by.get(k).copied().unwrap_or(0)
                    )
                })
                .collect();
            println!(
                "{done:4}  {:6.1}  {:7}  {:7}  {:12}  {}  {:?}",
                ev.duration_s,
                if ev.outcome == EpisodeEvent::DELIVERED {
                    "deliv"
                } else {
                    "timeout"
                },
                t.strategy.state.regions,
                t.strategy.state.experience,
                acts.join("  "),
                adapt
            );
            println!(
                "      choices: train untried {:.1} s, tried {:.1} s; skills untried {:.1} s, tried {:.1} s",
                explore_s[0], explore_s[1], explore_s[2], explore_s[3]
            );
            explore_s = [0.0; 4];
            // the skills the strategy can command now (its action set without `train`),
            // and the multi-target ones: the late push times follow whether a
            // multi-target skill that delivers is offered (docs/lab/2026-12-15-late-time-measured.md)
            let offered: Vec<_> = cores
                .strategy
                .available()
                .into_iter()
                .filter(|a| *a != TRAIN_IDX)
                .filter_map(|a| cores.strategy.actions().get(a as usize))
                .collect();
            let multi: Vec<String> = offered
                .iter()
                .filter(|d| d.is_multi_target())
                .map(|d| format!("{}@{}", d.skill_id, d.targets.join(",")))
                .collect();
            if !multi.is_empty() && first_multi.is_none() {
                first_multi = Some(done);
            }
            println!(
                "      skills offered {} (multi-target {}: {})",
                offered.len(),
                multi.len(),
                multi.join(" ")
            );
            if trace_q {
                print_q(&cores.strategy);
            }
            if trace_amaf {
                let d = cores.amaf.stats();
                println!(
                    "      amaf decisions {} (behaviour model served {}, held {}), evaluations {}, lookaheads {} (plans followed {}), exploration ticks {}",
                    d.decisions, d.served_by_behavior, d.held, d.evaluations, d.lookaheads, d.lookahead_plans, d.exploration_ticks
                );
                for a in cores.amaf.knowledge().actions.actions.values() {
                    let st: Vec<String> = a
                        .stats
                        .iter()
                        .map(|(t, s)| {
                            format!("{t}: {}/{} mature {}", s.successes, s.trials, s.mature)
                        })
                        .collect();
                    println!("      amaf {}: {}", a.id, st.join("; "));
                }
                // each predicted property's ranking: the best models and their scores
                let pm = &cores.amaf.knowledge().prediction;
                for ids in pm.ranking.values() {
                    let top: Vec<String> = ids
                        .iter()
                        .take(4)
                        .filter_map(|id| pm.models.get(id))
                        .map(|m| format!("{} {:.3}", m.id, m.score))
                        .collect();
                    println!("      models ({}): {}", ids.len(), top.join(" | "));
                }
            }
            time_by.clear();
            cmds_by.clear();
            ends.clear();
            adapt.clear();
        }
    }
    match first_multi {
        Some(k) => println!("first push ending with a multi-target skill offered: {k}"),
        None => println!("no multi-target skill offered by push {done}"),
    }
    for (k, v) in &step_s {
        println!(
            "steps: {k}: pushes 1-10 {:.1} s, 11-20 {:.1} s, 21-30 {:.1} s",
            v[0], v[1], v[2]
        );
    }
    println!(
        "pinned: {:.1} sim s of a commanded tangent speed >= 30 %, of which {:.1} s with the robot at < 0.02 m/s",
        pinned[0], pinned[1]
    );
    println!(
        "timeouts: {}, of which {} left the puck within {AT_WALL_M} m of a wall",
        timeouts[0], timeouts[1]
    );
    println!("sim s with the puck within {AT_WALL_M} m of a wall: {wall_s:.0}");
    for (k, [os, of, ws, wf]) in &trial_ends {
        println!("trials: {k}: open {os} succeeded, {of} failed; puck at a wall {ws} succeeded, {wf} failed");
    }
    for (k, v) in &fails_in_step {
        println!("failed in steps 1..: {k}: {v:?}");
    }
    for (k, [n, delivered]) in &to_wall_by {
        println!("to a wall: {n} pushes while {k} ran ({delivered} of them delivered)");
    }
    for (k, n) in &delivered_by {
        println!("delivered: {n} pushes while {k} ran");
    }
    let a = cores.amaf.stats().plan_audit;
    let ratio = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{r:.2}"));
    println!(
        "lookahead plans audited {}: step done before the horizon {}, run ended before {}, at the horizon {} (error / error at adoption, mean: predicted {}, along the executed outputs {} of {}, realized {}; realized at least half the predicted decrease {})",
        a.audited,
        a.step_done_before,
        a.run_ended_before,
        a.at_horizon,
        ratio(a.mean_predicted_ratio()),
        ratio(a.mean_executed_ratio()),
        a.executed_predicted,
        ratio(a.mean_realized_ratio()),
        a.kept_half_promise
    );
    if std::env::var_os("CTF_TRACE_MOVED").is_some() {
        model_residuals(cores.amaf.knowledge());
    }
    let later = &times[times.len().min(1)..];
    println!(
        "mean push time: all {:.1} s, pushes 2.. {:.1} s",
        times.iter().sum::<f64>() / times.len().max(1) as f64,
        later.iter().sum::<f64>() / later.len().max(1) as f64
    );
    Ok(())
}

/// `CTF_TRACE_MOVED`: per predicted property, the residuals of its best prediction model
/// over the transitions in the CENTRAL LOG, as robust standard deviations (1.4826 x the
/// median absolute residual): the share beyond 3 (what the trimmed refit leaves out) and
/// beyond 10. An object that something other than the robot's own motion moves (a
/// pushed puck) has more large residuals than one that nothing moves.
fn model_residuals(k: &eslas_amaf::Knowledge) {
    let mut buf = [0.0f64; eslas_amaf::regress::MAX_DIM];
    for (key, ids) in &k.prediction.ranking {
        let Some(m) = ids.first().and_then(|id| k.prediction.models.get(id)) else {
            continue;
        };
        let mut r: Vec<f64> = Vec::new();
        for t in &k.log.transitions {
            let (Some(Some(cur)), Some(Some(next))) = (t.before.get(*key), t.after.get(*key))
            else {
                continue;
            };
            let Some(inputs) = m
                .inputs
                .iter()
                .map(|&i| t.before.get(i).copied().flatten())
                .collect::<Option<Vec<f64>>>()
            else {
                continue;
            };
            let p = m.predict_next(*cur, &inputs, &t.output, &mut buf);
            let d = next - p;
            let d = if m.angular {
                eslas_amaf::control::wrap_angle(d)
            } else {
                d
            };
            if d.is_finite() {
                r.push(d.abs());
            }
        }
        if r.is_empty() {
            continue;
        }
        r.sort_by(f64::total_cmp);
        let sd = 1.4826 * r[r.len() / 2];
        let beyond = |f: f64| r.iter().filter(|&&x| x > f * sd).count() as f64 / r.len() as f64;
        let name = k.registry.name(*key);
        println!(
            "residuals: {name} ({}): n {} robust sd {:.4}, beyond 3 sd {:.2} %, beyond 10 sd {:.2} %",
            m.id,
            r.len(),
            sd,
            100.0 * beyond(3.0),
            100.0 * beyond(10.0)
        );
    }
}

/// 0 / 1: `train` chosen while (region, train) was untried / tried; 2 / 3: the same for a
/// skill. Untried = fewer visits than the optimism bound, so chosen for its optimistic value.
fn choice_kind(
    core: &StrategyCore,
    state: &eslas_msgs::StrategyState,
    c: &eslas_msgs::SkillCommand,
) -> usize {
    let train = c.skill_id == SkillCommand::TRAIN;
    let Some(a) = core
        .actions()
        .iter()
        .position(|d| d.skill_id == c.skill_id && (train || d.targets == c.targets))
    else {
        return 3;
    };
    let Some(st) = core.strategy(&state.drive) else {
        return if train { 0 } else { 2 };
    };
    let bound = st.planner().optimism_visits(a as u32, st.plan_params());
    let n = u32::try_from(state.region)
        .ok()
        .and_then(|s| st.model().sa(s, a as u32).map(|x| x.n))
        .unwrap_or(0);
    usize::from(n >= bound) + if train { 0 } else { 2 }
}

/// Every region's V, and n, R-hat, Q of each available action (CTF_TRACE_Q set).
fn print_q(core: &StrategyCore) {
    let avail = core.available();
    let beta = core.config().beta_per_s;
    for st in core.strategies().values() {
        let mut regions: Vec<_> = st.planner().values().keys().copied().collect();
        regions.sort_unstable();
        for s in regions {
            let q = st.q_values(s, &avail);
            let row: Vec<String> = q
                .iter()
                .map(|(a, v)| {
                    let sa = st.model().sa(s, *a);
                    format!(
                        "{}: n {} R {:.2} Q {:.2}",
                        core.actions()[*a as usize].skill_id,
                        sa.map_or(0, |x| x.n),
                        sa.map_or(0.0, |x| x.r_hat(beta)),
                        v
                    )
                })
                .collect();
            println!("      region {s}: V {:.2}  {}", st.value(s), row.join("  "));
        }
    }
}

/// The key of the tally by action: the strategy's action, and under `train` the trained list.
fn running_key(action: &str, status: &eslas_msgs::SkillStatus) -> String {
    if action == SkillCommand::TRAIN {
        format!("train: {}@{}", status.skill_id, status.targets.join(","))
    } else {
        format!("{}@{}", status.skill_id, status.targets.join(","))
    }
}
