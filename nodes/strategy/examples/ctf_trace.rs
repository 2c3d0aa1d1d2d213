//! Per-push trace of the strategy layer in the in-process CTF loop (the composition of
//! `eslas_experiment`'s `EslasCores::tick`: perception k -> motivation k -> strategy k
//! with status k-1 and any new catalog -> AMAF k -> world step), for diagnosing how the
//! strategy chooses among the skills.
//!
//! `cargo run --release -p eslas_strategy --example ctf_trace -- [manual|learning] SEED PUSHES [config.yaml]`
//!
//! Prints, per push: its time, outcome (and where a timed-out push left robot and
//! pucks), the sim seconds each action ran and how many commands issued it, regions,
//! interactions, and the splits/merges by heuristic.

use eslas_amaf::config::SkillSource;
use eslas_amaf::AmafCore;
use eslas_motivation::MotivationCore;
use eslas_msgs::{EpisodeEvent, SkillCatalog, SkillCommand, SkillStatus};
use eslas_sim::World;
use eslas_strategy::{StrategyCore, StrategyInput};
use std::collections::BTreeMap;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let manual = args.get(1).is_none_or(|c| c == "manual");
    let seed: u64 = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let pushes: usize = args.get(3).map_or(Ok(10), |s| s.parse())?;
    let path = args.get(4).cloned().unwrap_or("config/ctf.yaml".into());
    let text = std::fs::read_to_string(&path)?;
    let mut world_cfg = eslas_sim::WorldConfig::from_ros_yaml(&text)?;
    let mp = eslas_runtime::Parameters::from_yaml_str(&path, &text, "/eslas_motivation")?;
    let mot_cfg = eslas_motivation::driver::config_from_parameters(&mp)?;
    let (mut amaf_cfg, amaf_unknown) =
        eslas_amaf::AmafConfig::from_yaml_str_checked(&text, "eslas_amaf")?;
    // in-process = lockstep: the search budget counts model evaluations (deterministic)
    amaf_cfg.lockstep = true;
    let sp = eslas_runtime::Parameters::from_yaml_str(&path, &text, "/eslas_strategy")?;
    let mut strat_cfg = eslas_strategy::params::config_from_parameters(&sp)?;
    // a parameter this build does not know (a typo, or a stale build) is named, not ignored
    let node_level = ["use_sim_time", "lockstep", "state_file", "save_period_s"];
    let unused = [
        ("eslas_motivation", mp.unused()),
        ("eslas_strategy", sp.unused()),
    ]
    .into_iter()
    .flat_map(|(sec, names)| names.into_iter().map(move |n| (sec, n)))
    .chain(amaf_unknown.into_iter().map(|n| ("eslas_amaf", n)));
    for (sec, n) in unused.filter(|(_, n)| !node_level.contains(&n.as_str())) {
        eprintln!("ctf_trace: warning: {path}: {sec}: parameter '{n}' is not used");
    }
    // the seeds of eslas_experiment's layer_seeds
    world_cfg.seed = seed;
    strat_cfg.seed = seed.wrapping_mul(104_729).wrapping_add(1);
    amaf_cfg.seed = seed.wrapping_mul(7_919).wrapping_add(2);
    // the conditions of eslas_experiment's LayerConfigs::apply_condition
    amaf_cfg.skills = if manual {
        strat_cfg.train_offer = eslas_strategy::config::TrainOffer::UntilSkill;
        SkillSource::Handcrafted
    } else {
        SkillSource::Learned
    };
    let dt_s = world_cfg.dt_s;
    let mut world = World::new(world_cfg)?;
    let mut motivation = MotivationCore::new(mot_cfg)?;
    let mut strategy = StrategyCore::new(strat_cfg)?;
    let mut amaf = AmafCore::new(amaf_cfg)?;
    let cat = amaf.catalog();
    let mut new_catalog: Option<SkillCatalog> = (!cat.skills.is_empty()).then_some(cat);
    let mut last_status: Option<SkillStatus> = None;
    let late_catalog = std::env::var_os("CTF_TRACE_LATE_CATALOG").is_some();
    let mut done = 0;
    let mut time_by: BTreeMap<String, f64> = BTreeMap::new();
    let mut cmds_by: BTreeMap<String, u32> = BTreeMap::new();
    let mut ends: BTreeMap<String, (u32, u32)> = BTreeMap::new();
    let mut adapt: BTreeMap<String, u32> = BTreeMap::new();
    let mut times = Vec::new();
    println!("push  time_s  outcome  regions  interactions  actions (sim s / commands / succ,fail)  adaptations");
    while done < pushes {
        let perception = world.perception();
        let input_tick = perception.tick;
        let mot = motivation.process(&perception);
        let input = StrategyInput {
            perception,
            motivation: mot,
            status: last_status.take(),
            // CTF_TRACE_LATE_CATALOG: the initial catalog reaches the strategy at tick 1
            // (as over DDS when the latched catalog arrives after Perception 0)
            catalog: if late_catalog && input_tick == 0 {
                None
            } else {
                new_catalog.take()
            },
        };
        let out = strategy.process(&input);
        if let Some(c) = &out.command {
            *cmds_by
                .entry(format!("{}@{}", c.skill_id, c.targets.join(",")))
                .or_default() += 1;
        }
        for (_, e) in &out.adaptations {
            *adapt.entry(format!("{:?}", e.kind)).or_default() += 1;
        }
        let a = amaf.process(&input.perception, out.command.as_ref());
        let running = if out.state.action == SkillCommand::TRAIN {
            out.state.action.clone()
        } else {
            format!("{}@{}", a.status.skill_id, a.status.targets.join(","))
        };
        *time_by.entry(running.clone()).or_default() += dt_s;
        if let Some(c) = &a.catalog {
            new_catalog = Some(c.clone());
        }
        match a.status.status {
            SkillStatus::SUCCESS => ends.entry(running.clone()).or_default().0 += 1,
            SkillStatus::FAILURE => ends.entry(running.clone()).or_default().1 += 1,
            _ => {}
        }
        if let Some(id) = std::env::var_os("CTF_TRACE_SKILL") {
            if a.status.skill_id.starts_with(id.to_str().unwrap_or("-"))
                && (input.perception.tick.is_multiple_of(10)
                    || a.status.status >= SkillStatus::SUCCESS)
            {
                let g = world.ground_truth();
                let p = |o: &str, q: &str| input.perception.get(o, q).unwrap_or(f64::NAN);
                println!(
                    "      t {:.1} {} {:?} st {} pl {:.2} err {:.2} | q a {:.2} d {:.2} gd {:.2} behind {:.2} | way a {:.2} d {:.2} | g a {:.2} d {:.2} | robot ({:.2},{:.2}) pucks {:?}",
                    g.time_s, a.status.skill_id, a.status.targets, a.status.status, a.status.progress, a.status.error,
                    p("puck0", "angle"), p("puck0", "distance"), p("puck0", "goal_distance"), p("puck0", "behind_angle"),
                    p("puck0_approach", "angle"), p("puck0_approach", "distance"),
                    p("goal", "angle"), p("goal", "distance"), g.robot.x_m, g.robot.y_m, g.pucks
                );
            }
        }
        last_status = Some(a.status.clone());
        if std::env::var_os("CTF_TRACE_STUCK").is_some()
            && input.perception.tick.is_multiple_of(300)
        {
            let g = world.ground_truth();
            println!(
                "      t {:.0} s: {} robot ({:.2}, {:.2}) pucks {:?} goal {:?}",
                g.time_s, out.state.action, g.robot.x_m, g.robot.y_m, g.pucks, g.goal
            );
        }
        let before = world.ground_truth();
        for ev in world.step(&a.effort) {
            if ev.outcome == EpisodeEvent::RESET {
                continue;
            }
            if ev.outcome != EpisodeEvent::DELIVERED {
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
                out.state.regions,
                out.state.experience,
                acts.join("  "),
                adapt
            );
            if std::env::var_os("CTF_TRACE_Q").is_some() {
                print_q(&strategy);
            }
            if std::env::var_os("CTF_TRACE_AMAF").is_some() {
                for a in amaf.knowledge().actions.actions.values() {
                    let st: Vec<String> = a
                        .stats
                        .iter()
                        .map(|(t, s)| {
                            format!("{t}: {}/{} mature {}", s.successes, s.trials, s.mature)
                        })
                        .collect();
                    println!("      amaf {}: {}", a.id, st.join("; "));
                }
            }
            time_by.clear();
            cmds_by.clear();
            ends.clear();
            adapt.clear();
        }
    }
    let later = &times[times.len().min(1)..];
    println!(
        "mean push time: all {:.1} s, pushes 2.. {:.1} s",
        times.iter().sum::<f64>() / times.len().max(1) as f64,
        later.iter().sum::<f64>() / later.len().max(1) as f64
    );
    Ok(())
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
