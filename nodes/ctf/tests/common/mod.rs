//! Harness of the handcrafted skills' tests and examples: AMAF's CTF harness
//! (nodes/amaf/tests/common: config/ctf.yaml's section, the world, commands, trials), AMAF
//! with the handcrafted skill set, and the simplest strategy over it.
#![allow(dead_code)]

#[path = "../../../amaf/tests/common/mod.rs"]
mod amaf_common;

pub use amaf_common::*;
use eslas_amaf::{AmafCore, SkillSource};
use eslas_ctf::handcrafted::{AmafSection, HandcraftedSkills};
use eslas_msgs::SkillStatus;
use eslas_sim::World;

/// AMAF with the handcrafted skill set, both configured by config/ctf.yaml's section.
pub fn handcrafted(seed: u64) -> AmafCore {
    let mut cfg = ctf_config(seed);
    cfg.skills = SkillSource::Handcrafted;
    let text = include_str!("../../../../config/ctf.yaml");
    let params = eslas_runtime::Parameters::from_yaml_str("config/ctf.yaml", text, "/eslas_amaf")
        .expect("config/ctf.yaml");
    let section = AmafSection::load(&params).expect("handcrafted.*");
    AmafCore::with_skill_set(cfg, Box::new(HandcraftedSkills::new(&section.handcrafted)))
        .expect("config")
}

/// Outcome of [`handcrafted_push`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PushRun {
    /// Tick count from the start to the delivery (None: not delivered within the bound).
    pub delivered_ticks: Option<u64>,
    /// FAILURE reports of the handcrafted skills on the way.
    pub failures: u32,
    /// Commands issued.
    pub commands: u32,
}

/// The simplest strategy over the handcrafted skill set: `push_puck_to_goal` on (puck0,
/// goal), issued again (a new command) whenever it reports SUCCESS or FAILURE, until the
/// world reports a delivery or `max_ticks` pass.
pub fn handcrafted_push(
    amaf: &mut AmafCore,
    world: &mut World,
    first_id: u64,
    max_ticks: u64,
) -> PushRun {
    let mut run = PushRun {
        delivered_ticks: None,
        failures: 0,
        commands: 0,
    };
    let mut id = first_id;
    let mut issue = true;
    for k in 0..max_ticks {
        let p = world.perception();
        let cmd = issue.then(|| {
            id += 1;
            run.commands += 1;
            command(id, p.tick, "push_puck_to_goal", &["puck0", "goal"])
        });
        issue = false;
        let out = amaf.process(&p, cmd.as_ref());
        if out.status.command_id == id {
            match out.status.status {
                SkillStatus::SUCCESS => issue = true,
                SkillStatus::FAILURE => {
                    run.failures += 1;
                    issue = true;
                }
                _ => {}
            }
        }
        let events = world.step(&out.effort);
        if events
            .iter()
            .any(|e| e.outcome == eslas_msgs::EpisodeEvent::DELIVERED)
        {
            run.delivered_ticks = Some(k + 1);
            return run;
        }
    }
    run
}

/// Puts puck 0 at `(x, y)` (m), yaw 0.
pub fn place_puck(world: &mut World, (x_m, y_m): (f64, f64)) {
    use eslas_sim::geom::Pose2D;
    world
        .set_puck_pose(
            0,
            Pose2D {
                x_m,
                y_m,
                yaw_rad: 0.0,
            },
        )
        .expect("puck pose");
}

/// Puts the robot at `(x, y, yaw)` (m, m, rad).
pub fn place_robot(world: &mut World, (x_m, y_m, yaw_rad): (f64, f64, f64)) {
    use eslas_sim::geom::Pose2D;
    world
        .set_robot_pose(Pose2D { x_m, y_m, yaw_rad })
        .expect("robot pose");
}
