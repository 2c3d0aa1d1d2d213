//! Shared harness of the CTF integration tests (here and in nodes/ctf/tests) and the
//! benchmark: AMAF in-process on the simulator core `eslas_sim::World`, ARCHITECTURE.md's
//! tick loop without the other layers.
#![allow(dead_code)]

use eslas_amaf::{AmafConfig, AmafCore, AmafOutput};
use eslas_msgs::{SkillCatalog, SkillCommand, SkillStatus};
use eslas_sim::{World, WorldConfig};

/// The basic skills of the CTF evaluation, each with its target: (skill, target).
pub const BASIC_SKILLS: [(&str, &str); 4] = [
    ("decrease_angle", "puck0"),
    ("decrease_angle", "goal"),
    ("decrease_distance", "puck0"),
    ("decrease_distance", "goal"),
];

/// Whether `decrease_angle` and `decrease_distance` are mature on both puck0 and goal:
/// in `catalog` with both among their default targets.
pub fn basic_skills_mature(catalog: &SkillCatalog) -> bool {
    ["decrease_angle", "decrease_distance"].iter().all(|id| {
        catalog.skills.iter().any(|s| {
            s.id == *id
                && ["puck0", "goal"]
                    .iter()
                    .all(|t| s.default_targets.iter().any(|d| d == t))
        })
    })
}

/// One line per ranked prediction of `amaf`: its best model's id, score and holdout RMSE.
pub fn best_models(amaf: &AmafCore) -> Vec<String> {
    let prediction = &amaf.knowledge().prediction;
    prediction
        .ranking
        .values()
        .map(|v| {
            let m = &prediction.models[&v[0]];
            format!(
                "  best model {} score {:.3} holdout rmse {:.4}",
                m.id, m.score, m.holdout_rmse
            )
        })
        .collect()
}

/// The puck's angles of the Fig. 16 output map, rad.
pub const FIG16_ANGLES_RAD: [f64; 7] = [-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0];
/// The puck's distances of the Fig. 16 output map, m.
pub const FIG16_DISTANCES_M: [f64; 3] = [1.0, 2.0, 3.0];

/// The learned output map of "decrease angle to the puck" (Fig. 16): the effort for each
/// of [`FIG16_DISTANCES_M`] (rows) and [`FIG16_ANGLES_RAD`] (columns), searched over the
/// configured horizon with 4,000 evaluations.
///
/// # Panics
/// When AMAF has no such map (the skill is not there).
pub fn fig16_map(amaf: &AmafCore) -> Vec<Vec<Vec<f64>>> {
    amaf.output_map(
        "decrease_angle",
        "puck0",
        &FIG16_ANGLES_RAD,
        &FIG16_DISTANCES_M,
        amaf.config().search.horizon_ticks,
        4000,
    )
    .expect("the decrease_angle output map")
}

/// Whether the rotation effort `rotation` (%, CCW positive) for the puck at the angle
/// `angle_rad` has Fig. 16's shape: toward the puck, none when centred. With the
/// configured 2 s horizon a moderate turn is optimal for a small angle (a full one would
/// overshoot; the paper's one-step search turns fully), a strong one for a large angle,
/// none when centred. Held for the horizon, the rotation that turns by 0.5 rad is ~17 %
/// (1.0 rad: ~35 %; turn rate pi/2 rad/s, 1 s to full rate): at 2 rad > 50 % toward it is
/// checked, at 1.0 > 10 %, at 0.5 the sign, centred < 30 % either way.
pub fn fig16_shape_ok(angle_rad: f64, rotation: f64) -> bool {
    let toward = rotation * angle_rad.signum();
    if angle_rad.abs() >= 2.0 {
        toward > 50.0
    } else if angle_rad.abs() >= 1.0 {
        toward > 10.0
    } else if angle_rad.abs() >= 0.5 {
        toward > 0.0
    } else {
        rotation.abs() < 30.0
    }
}

/// The AMAF configuration of the CTF tests: the `eslas_amaf` section of config/ctf.yaml.
pub fn ctf_config(seed: u64) -> AmafConfig {
    ctf_config_with(seed, &[])
}

/// [`ctf_config`] with `-p name:=value` overrides (ROS 2 names: dotted for nested
/// settings, `search.horizon_ticks`; values as on the command line, `[1.0, 3.0]`, `off`).
/// Panics on a name AMAF does not read.
pub fn ctf_config_with(seed: u64, overrides: &[(&str, &str)]) -> AmafConfig {
    use eslas_runtime::params::{ParamFile, ParamRule};
    use eslas_runtime::{ParamValue, Parameters};
    let text = include_str!("../../../../config/ctf.yaml");
    let file = ParamFile::parse("config/ctf.yaml", text).expect("config/ctf.yaml");
    let mut rules = vec![ParamRule::File(file)];
    for (name, value) in overrides {
        rules.push(ParamRule::Override {
            node: None,
            name: name.to_string(),
            value: ParamValue::parse_cli(value).expect("parameter value"),
        });
    }
    let params = Parameters::resolve(&rules, "/eslas_amaf", "eslas_amaf");
    let mut cfg = AmafConfig::from_parameters(&params).expect("config/ctf.yaml eslas_amaf section");
    let unused = params.unused();
    for (name, _) in overrides {
        assert!(
            !unused.iter().any(|u| u == name),
            "{name} is no AMAF parameter"
        );
    }
    cfg.seed = seed;
    cfg.lockstep = true;
    cfg.persistence.path = None;
    cfg
}

/// The CTF world with random robot starts.
pub fn ctf_world(seed: u64) -> World {
    let cfg = WorldConfig {
        seed,
        robot_start_random: true,
        ..WorldConfig::default()
    };
    World::new(cfg).expect("world")
}

/// The CTF world with random robot starts and no puck fence (`puck_fence_inset_m: None`):
/// scenes about walls, and the regression figures measured before the fence.
pub fn plain_arena_world(seed: u64) -> World {
    let cfg = WorldConfig {
        seed,
        robot_start_random: true,
        puck_fence_inset_m: None,
        ..WorldConfig::default()
    };
    World::new(cfg).expect("world")
}

/// A command.
pub fn command(id: u64, tick: u64, skill: &str, targets: &[&str]) -> SkillCommand {
    SkillCommand {
        tick,
        command_id: id,
        skill_id: skill.to_string(),
        targets: targets.iter().map(|s| s.to_string()).collect(),
        ..Default::default()
    }
}

/// Runs `ticks` ticks of the tick loop in the training modality; returns the efforts.
pub fn train(
    amaf: &mut AmafCore,
    world: &mut World,
    ticks: u64,
    mut on_tick: impl FnMut(&AmafOutput),
) {
    let start = world.tick();
    for i in 0..ticks {
        let p = world.perception();
        let cmd = (i == 0).then(|| command(1_000_000 + start, p.tick, SkillCommand::TRAIN, &[]));
        let out = amaf.process(&p, cmd.as_ref());
        on_tick(&out);
        world.step(&out.effort);
    }
}

/// Outcome of one evaluation trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trial {
    /// Success within the bound.
    pub success: bool,
    /// Ticks used.
    pub ticks: u64,
}

/// Runs skill `skill` on `targets` from a random start (world reset) until SUCCESS,
/// FAILURE or `max_ticks`.
pub fn trial(
    amaf: &mut AmafCore,
    world: &mut World,
    id: u64,
    skill: &str,
    targets: &[&str],
    max_ticks: u64,
) -> Trial {
    world.reset();
    for k in 0..max_ticks {
        let p = world.perception();
        let cmd = (k == 0).then(|| command(id, p.tick, skill, targets));
        let out = amaf.process(&p, cmd.as_ref());
        world.step(&out.effort);
        if out.status.command_id == id {
            if out.status.status == SkillStatus::SUCCESS {
                return Trial {
                    success: true,
                    ticks: k,
                };
            }
            if out.status.status == SkillStatus::FAILURE {
                return Trial {
                    success: false,
                    ticks: k,
                };
            }
        }
    }
    Trial {
        success: false,
        ticks: max_ticks,
    }
}
