//! Shared harness of the CTF integration tests (here and in nodes/ctf/tests) and the
//! benchmark: AMAF in-process on the simulator core `eslas_sim::World`, ARCHITECTURE.md's
//! tick loop without the other layers.
#![allow(dead_code)]

use eslas_amaf::{AmafConfig, AmafCore, AmafOutput};
use eslas_msgs::{SkillCommand, SkillStatus};
use eslas_sim::{World, WorldConfig};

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
