//! Evaluation of the learned CTF basic skills for several seeds (release):
//!
//! ```text
//! cargo run --release -p eslas_amaf --example skill_eval -- <seed> [bound_ticks] [trials]
//! ```
//! Trains like tests/ctf_learning.rs (until decrease_angle and decrease_distance are mature
//! on puck0 and goal, at least 20,000 ticks, at most 30,000), then runs each of the four
//! skills from `trials` random starts (world reset) with the time bound and prints the
//! success counts. `AMAF_LOAD=<path>` skips training (knowledge from a file),
//! `AMAF_SAVE=<path>` saves it after training, `AMAF_TRACE=1` prints a trace of failures,
//! `AMAF_MIN_TRAIN=<ticks>` trains at least that long (default 20,000),
//! `AMAF_SET="name=value,..."` overrides `eslas_amaf` parameters of config/ctf.yaml
//! (numbers, `true`/`false`; `a;b;c` for a list).

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use eslas_amaf::AmafCore;
use eslas_msgs::{SkillCommand, SkillStatus};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let seed: u64 = args.first().and_then(|s| s.parse().ok()).unwrap_or(11);
    let bound: u64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(300);
    let trials: u32 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(20);
    let trace = std::env::var("AMAF_TRACE").is_ok();
    // AMAF_MIN_TRAIN=<ticks>: train at least this long (default 20,000, as the test)
    let min_train: u64 = std::env::var("AMAF_MIN_TRAIN")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    // AMAF_SET="name=value,..." overrides parameters (experiments), by their ROS 2 names
    // (`search.horizon_ticks=10`, `models.rbf_widths=[1.0;3.0]`: `;` separates list items)
    let set = std::env::var("AMAF_SET").unwrap_or_default();
    let overrides: Vec<(String, String)> = set
        .split(',')
        .filter(|s| !s.is_empty())
        .map(|kv| {
            let (k, v) = kv.split_once('=').expect("name=value");
            (k.to_string(), v.replace(';', ","))
        })
        .collect();
    let pairs: Vec<(&str, &str)> = overrides
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    let cfg = common::ctf_config_with(seed, &pairs);
    if !set.is_empty() {
        println!("overrides {set}");
    }
    let mut amaf = AmafCore::new(cfg).expect("config");
    let mut world = ctf_world(seed);
    if let Ok(path) = std::env::var("AMAF_LOAD") {
        amaf.restore(std::path::Path::new(&path)).expect("restore");
    } else {
        let mut matured_at = None;
        let mut contact = 0u64;
        for _ in 0..30 {
            let start = world.tick();
            for i in 0..1000u64 {
                let p = world.perception();
                let cmd =
                    (i == 0).then(|| command(1_000_000 + start, p.tick, SkillCommand::TRAIN, &[]));
                let out = amaf.process(&p, cmd.as_ref());
                world.step(&out.effort);
                let g = world.ground_truth();
                if (g.robot_speed_mps - g.commanded_speed_mps).abs() > 0.01
                    || (g.robot_turn_rate_radps - g.commanded_turn_rate_radps).abs() > 0.02
                {
                    contact += 1;
                }
            }
            let cat = amaf.catalog();
            let done = basic_skills_mature(&cat);
            if done && matured_at.is_none() {
                matured_at = Some(world.tick());
            }
            {
                let mature: Vec<String> = cat
                    .skills
                    .iter()
                    .map(|s| format!("{}{:?}", s.id, s.default_targets))
                    .collect();
                println!("  tick {}: mature {}", world.tick(), mature.join(" "));
            }
            if done && world.tick() >= min_train {
                break;
            }
        }
        for a in amaf.knowledge().actions.actions.values() {
            for (t, st) in &a.stats {
                println!(
                    "  trained {}@{t}: {} trials, {} successes, recent {:.1}, mature {}, \
                     longest failure run {} (now {})",
                    a.id,
                    st.trials,
                    st.successes,
                    st.recent_rate(),
                    st.mature,
                    st.longest_failure_run,
                    st.failures_in_a_row
                );
            }
        }
        println!("ticks with measured != commanded speed: {contact}");
        println!(
            "seed {seed}: matured at {matured_at:?}, trained {} ticks",
            world.tick()
        );
        if let Ok(path) = std::env::var("AMAF_SAVE") {
            amaf.save(std::path::Path::new(&path)).expect("save");
        }
    }
    for line in best_models(&amaf) {
        println!("{line}");
    }
    let map = fig16_map(&amaf);
    let mut shape_ok = true;
    for (row, d) in map.iter().zip(FIG16_DISTANCES_M) {
        println!(
            "  d {d}: rotation {:?}",
            row.iter().map(|u| u[1].round()).collect::<Vec<_>>()
        );
        for (u, a) in row.iter().zip(FIG16_ANGLES_RAD) {
            // the test's check (tests/ctf_learning.rs)
            shape_ok &= fig16_shape_ok(a, u[1]);
        }
    }
    println!("fig16 shape ok: {shape_ok}");
    let mut id = 1;
    let mut summary = Vec::new();
    for (skill, target) in BASIC_SKILLS {
        let mut ok = 0;
        let mut ticks = Vec::new();
        for _ in 0..trials {
            world.reset();
            let mut lines = Vec::new();
            let mut result = None;
            for k in 0..bound {
                let p = world.perception();
                let cmd = (k == 0).then(|| command(id, p.tick, skill, &[target]));
                let out = amaf.process(&p, cmd.as_ref());
                if trace && k % 10 == 0 {
                    let g = world.ground_truth();
                    let get = |o: &str, q: &str| {
                        p.tuples
                            .iter()
                            .find(|t| t.object_id == o && t.property_id == q)
                            .map(|t| t.value)
                            .unwrap_or(f64::NAN)
                    };
                    lines.push(format!(
                        "    k {k:3} robot ({:5.2},{:5.2},{:5.2}) a {:5.2} d {:4.2} v {:5.2} w {:5.2} u ({:4.0},{:4.0})",
                        g.robot.x_m,
                        g.robot.y_m,
                        g.robot.yaw_rad,
                        get(target, "angle"),
                        get(target, "distance"),
                        get("robot", "speed"),
                        get("robot", "turn_rate"),
                        out.effort.effort[0],
                        out.effort.effort[1]
                    ));
                }
                world.step(&out.effort);
                if out.status.command_id == id {
                    if out.status.status == SkillStatus::SUCCESS {
                        result = Some((true, k));
                        break;
                    }
                    if out.status.status == SkillStatus::FAILURE {
                        result = Some((false, k));
                        break;
                    }
                }
            }
            let (success, k) = result.unwrap_or((false, bound));
            if success {
                ok += 1;
                ticks.push(k);
            } else if trace {
                println!("  FAIL {skill} {target} trial {id} after {k} ticks");
                for l in &lines {
                    println!("{l}");
                }
            }
            id += 1;
        }
        ticks.sort();
        let median = ticks.get(ticks.len() / 2).copied().unwrap_or(0);
        println!("{skill} {target}: {ok}/{trials} within {bound} ticks; median {median} ticks");
        summary.push(ok);
    }
    println!("seed {seed} summary {summary:?} stats {:?}", amaf.stats());
}
