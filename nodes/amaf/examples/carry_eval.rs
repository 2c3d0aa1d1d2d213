//! The learned push skills alone in the CTF simulator core (release):
//!
//! ```text
//! cargo run --release -p eslas_amaf --example carry_eval -- <seed> [train_ticks] [trials] [bound_ticks]
//! ```
//! Trains from scratch in the training modality (no handcrafted controller) for
//! `train_ticks` (default 20,000), prints every action's trial statistics, then runs each
//! multi-target action on a target list ending in (puck0, goal) that exists (`carry[...]`,
//! `approach_carry[...]`; an immature one only with `EVAL_MATURE`) from `trials` random starts (world reset) for at most `bound_ticks`
//! (default 600 = 60 s), re-issuing the command on SUCCESS or FAILURE, and counts the
//! deliveries and how the commands ended (the step each ended in, its status, and how many
//! of those with the robot within 0.4 m of a wall). `AMAF_TRACE=1` prints a line per second of every trial; `EVAL_SKILL=<id>`
//! runs that one-target skill on puck0 (or on `EVAL_TARGET`) instead (once per trial); `AMAF_SAVE` / `AMAF_LOAD`
//! save the knowledge after training / restore it instead of training; `AMAF_ALL_OBJECTS=1`
//! lets AMAF use every perceived object (config/ctf.yaml limits it to goal, puck0, robot);
//! `EVAL_ALL_LISTS=1` runs every multi-target list, whatever its order; `AMAF_SET="name:=value;..."`
//! overrides parameters of config/ctf.yaml's `eslas_amaf` section (e.g. `search.lookahead:=off`);
//! `EVAL_MATURE=1` marks every action mature on every target list it was tried on before the
//! evaluation and keeps it so (`maturity.withdraw_below` off: the skills alone, whatever their
//! trial record; without it an immature action's command is ignored as an unknown skill id);
//! `EVAL_AT_WALL=1` moves each evaluation trial's puck from its spawn to the nearest wall
//! (touching it): scenes of a puck at a wall; `EVAL_WARN=1` prints AMAF's warnings (e.g. a
//! command ignored).

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use eslas_amaf::action::ActionDef;
use eslas_amaf::AmafCore;
use eslas_msgs::{EpisodeEvent, SkillStatus};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |i: usize, d: u64| args.get(i).and_then(|s| s.parse().ok()).unwrap_or(d);
    let seed = arg(0, 11);
    let train_ticks = arg(1, 20_000);
    let trials = arg(2, 20);
    let bound = arg(3, 600);
    let trace = std::env::var("AMAF_TRACE").is_ok();
    // AMAF_SET="name:=value;...": parameter overrides (ROS 2 names), e.g. search.lookahead:=off
    let set = std::env::var("AMAF_SET").unwrap_or_default();
    let overrides: Vec<(&str, &str)> = set
        .split(';')
        .filter_map(|kv| kv.split_once(":="))
        .collect();
    let mut cfg = ctf_config_with(seed, &overrides);
    let force_mature = std::env::var_os("EVAL_MATURE").is_some();
    if force_mature {
        cfg.maturity.withdraw_below = None;
    }
    if std::env::var_os("AMAF_ALL_OBJECTS").is_some() {
        cfg.perception.objects.clear(); // every perceived object, puck0_approach included
    }
    let mut amaf = AmafCore::new(cfg).expect("config");
    let mut world = ctf_world(seed);
    let t0 = std::time::Instant::now();
    if let Ok(path) = std::env::var("AMAF_LOAD") {
        amaf.restore(std::path::Path::new(&path)).expect("restore");
    } else {
        train(&mut amaf, &mut world, train_ticks, |_| {});
    }
    if let Ok(path) = std::env::var("AMAF_SAVE") {
        amaf.save(std::path::Path::new(&path)).expect("save");
    }
    if force_mature {
        let mut k = amaf.knowledge().clone();
        for a in k.actions.actions.values_mut() {
            a.mature = true;
            for s in a.stats.values_mut() {
                s.mature = true;
            }
        }
        amaf.set_knowledge(k);
    }
    println!(
        "seed {seed}: trained {train_ticks} ticks in {:.1} s wall",
        t0.elapsed().as_secs_f64()
    );
    let mut pushes = Vec::new();
    let every = std::env::var_os("EVAL_ALL_LISTS").is_some();
    for a in amaf.knowledge().actions.actions.values() {
        let st: Vec<String> = a
            .stats
            .iter()
            .map(|(t, s)| {
                format!(
                    "{t}: {}/{} mature {} longest failure run {} (now {})",
                    s.successes, s.trials, s.mature, s.longest_failure_run, s.failures_in_a_row
                )
            })
            .collect();
        println!("  {}: {}", a.id, st.join("; "));
        if matches!(a.def, ActionDef::Complex { targets: 2.., .. }) {
            for key in a
                .stats
                .keys()
                .filter(|k| every || k.ends_with("puck0,goal"))
            {
                pushes.push((a.id.clone(), key.clone()));
            }
        }
    }
    // EVAL_SKILL=<id>: evaluate that one-target skill on puck0 instead
    let single = std::env::var("EVAL_SKILL").ok();
    if let Some(s) = &single {
        let target = std::env::var("EVAL_TARGET").unwrap_or_else(|_| "puck0".to_string());
        pushes = vec![(s.clone(), target)];
    }
    // EVAL_PUSH=<id>: only that multi-target action
    if let Ok(only) = std::env::var("EVAL_PUSH") {
        pushes.retain(|(id, _)| *id == only);
    }
    let at_wall = std::env::var_os("EVAL_AT_WALL").is_some();
    let warn = std::env::var_os("EVAL_WARN").is_some();
    let mut id = 1;
    for (skill, key) in pushes {
        let targets: Vec<&str> = key.split(',').collect();
        let mut delivered = 0;
        let mut times = Vec::new();
        // (step the command ended in, its status) -> count
        let mut ends: std::collections::BTreeMap<(usize, u8), u32> = Default::default();
        let mut step_now = 0;
        // step the command ended in -> count of ends with the robot within 0.4 m of a wall
        let mut robot_at_wall: std::collections::BTreeMap<usize, u32> = Default::default();
        for trial in 0..trials {
            world.reset();
            if at_wall {
                move_puck_to_wall(&mut world);
            }
            let mut issue = true;
            for k in 0..bound {
                let p = world.perception();
                let cmd = issue.then(|| command(id, p.tick, &skill, &targets));
                issue = false;
                let out = amaf.process(&p, cmd.as_ref());
                if warn {
                    for w in amaf.take_warnings() {
                        println!("    warning: {w}");
                    }
                }
                if let Some((step, _)) = amaf.running_step() {
                    step_now = step;
                }
                if trace && k == 0 {
                    println!(
                        "    trial {trial} running {} on {:?}",
                        out.status.skill_id, out.status.targets
                    );
                }
                if trace && k % 10 == 0 {
                    let g = world.ground_truth();
                    let v = |o: &str, q: &str| p.get(o, q).unwrap_or(f64::NAN);
                    println!(
                        "    trial {trial} k {k:3} {} st {} pl {:.2} err {:.2} | q a {:5.2} d {:4.2} b {:5.2} gd {:4.2} | g a {:5.2} d {:4.2} | w a {:5.2} d {:4.2} | robot ({:5.2},{:5.2}) u ({:4.0},{:4.0})",
                        out.status.skill_id, out.status.status, out.status.progress, out.status.error,
                        v("puck0", "angle"), v("puck0", "distance"), v("puck0", "behind_angle"),
                        v("puck0", "goal_distance"), v("goal", "angle"), v("goal", "distance"),
                        v("puck0_approach", "angle"), v("puck0_approach", "distance"),
                        g.robot.x_m, g.robot.y_m, out.effort.effort[0], out.effort.effort[1]
                    );
                }
                if out.status.command_id == id
                    && (out.status.status == SkillStatus::SUCCESS
                        || out.status.status == SkillStatus::FAILURE)
                {
                    *ends.entry((step_now, out.status.status)).or_default() += 1;
                    let g = world.ground_truth();
                    let c = world.config();
                    let gap = (c.arena_width_m / 2.0 - g.robot.x_m.abs())
                        .min(c.arena_height_m / 2.0 - g.robot.y_m.abs());
                    if gap < 0.4 {
                        *robot_at_wall.entry(step_now).or_default() += 1;
                    }
                    if trace || single.is_some() {
                        let v = |o: &str, q: &str| p.get(o, q).unwrap_or(f64::NAN);
                        println!(
                            "    trial {trial} k {k:3} {skill} ends {} | behind_angle {:5.2} puck distance {:4.2} goal angle {:5.2}",
                            out.status.status,
                            v("puck0", "behind_angle"),
                            v("puck0", "distance"),
                            v("goal", "angle")
                        );
                    }
                    id += 1;
                    issue = single.is_none();
                }
                let events = world.step(&out.effort);
                if events.iter().any(|e| e.outcome == EpisodeEvent::DELIVERED) {
                    delivered += 1;
                    times.push(k as f64 / 10.0);
                    break;
                }
            }
            id += 1;
        }
        times.sort_by(f64::total_cmp);
        let median = times.get(times.len() / 2).copied().unwrap_or(f64::NAN);
        println!(
            "{skill} ({key}): delivered {delivered}/{trials} within {:.0} s; median {median:.1} s",
            bound as f64 / 10.0
        );
        let ends: Vec<String> = ends
            .iter()
            .map(|((step, st), n)| {
                let name = SkillStatus::status_name(*st).unwrap_or("?");
                format!("step {} {name} {n}", step + 1)
            })
            .collect();
        println!("  commands ended: {}", ends.join(", "));
        let robot_at_wall: Vec<String> = robot_at_wall
            .iter()
            .map(|(step, n)| format!("step {} {n}", step + 1))
            .collect();
        println!(
            "  ... of which with the robot within 0.4 m of a wall: {}",
            robot_at_wall.join(", ")
        );
    }
}

/// Moves puck 0 from where it spawned to the nearest wall, touching it (`EVAL_AT_WALL`).
fn move_puck_to_wall(world: &mut eslas_sim::World) {
    let c = world.config().clone();
    let Some(mut p) = world.puck_poses().first().copied() else {
        return;
    };
    let (hx, hy) = (
        c.arena_width_m / 2.0 - c.puck_radius_m - 0.005,
        c.arena_height_m / 2.0 - c.puck_radius_m - 0.005,
    );
    if p.x_m.abs() / hx > p.y_m.abs() / hy {
        p.x_m = hx.copysign(p.x_m);
    } else {
        p.y_m = hy.copysign(p.y_m);
    }
    world.set_puck_pose(0, p).expect("puck at the wall");
}
