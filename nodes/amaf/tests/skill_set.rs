//! A skill set from outside the crate: the core announces its skills, accepts commands for
//! them and reports the status they give, and learns nothing with them.

use eslas_amaf::action::{ActionDef, CoefficientFn, RefDef, StepDef, WeightedDef};
use eslas_amaf::command::Assignment;
use eslas_amaf::control::Control;
use eslas_amaf::{AmafConfig, AmafCore, Knowledge, SkillContext, SkillSet};
use eslas_msgs::{Perception, PerceptionTuple, SkillCommand, SkillDefinition, SkillStatus};

/// One skill, "hold": drives with 50 % while the target's x is above 0, success below.
#[derive(Default)]
struct Hold {
    started_at: Option<u64>,
}

fn hold_def() -> ActionDef {
    ActionDef::Complex {
        targets: 1,
        steps: vec![StepDef {
            references: vec![RefDef {
                control: Control::Decrease,
                property: "x".into(),
                target_index: 0,
                weight: 1.0,
                relation: None,
            }],
            success_threshold: 0.1,
            precondition_threshold: 10.0,
            actions: vec![WeightedDef {
                control: Control::Decrease,
                property: "x".into(),
                target_index: 0,
                coefficient: CoefficientFn::constant(1.0),
                relation: None,
            }],
            keep_out: None,
        }],
    }
}

impl SkillSet for Hold {
    fn learns(&self) -> bool {
        false
    }

    fn definitions(&self, _k: &Knowledge, _cfg: &AmafConfig) -> Vec<SkillDefinition> {
        vec![hold_def().to_definition("hold", vec!["o".into()], 1.0)]
    }

    fn commandable(&self, id: &str, _k: &Knowledge, _cfg: &AmafConfig) -> Option<ActionDef> {
        (id == "hold").then(hold_def)
    }

    fn start(&mut self, _id: &str, tick: u64) {
        self.started_at = Some(tick);
    }

    fn act(&mut self, ctx: &mut SkillContext<'_>) -> (Vec<f64>, SkillStatus) {
        let dof = ctx.config().dof;
        match ctx.assignment().clone() {
            Assignment::Train { command_id } => {
                let u = ctx.explore();
                let status = SkillStatus {
                    command_id,
                    skill_id: SkillCommand::TRAIN.into(),
                    status: SkillStatus::EXECUTION,
                    ..Default::default()
                };
                (u, status)
            }
            Assignment::Execute(cmd) => {
                let x = ctx.value(&cmd.targets[0], "x").unwrap_or(0.0);
                let done = x < 0.1;
                let mut u = vec![0.0; dof];
                if !done {
                    u[0] = 50.0;
                }
                let status = SkillStatus {
                    command_id: cmd.command_id,
                    skill_id: cmd.skill_id,
                    targets: cmd.targets,
                    status: if done {
                        SkillStatus::SUCCESS
                    } else {
                        SkillStatus::EXECUTION
                    },
                    error: x,
                    ..Default::default()
                };
                (u, status)
            }
        }
    }
}

fn perception(tick: u64, x: f64) -> Perception {
    Perception {
        tick,
        tuples: vec![PerceptionTuple::new("o", "x", x)],
        ..Default::default()
    }
}

#[test]
fn a_skill_set_given_from_outside_runs_in_the_core() {
    let cfg = AmafConfig {
        lockstep: true,
        ..AmafConfig::default()
    };
    let mut amaf = AmafCore::with_skill_set(cfg, Box::new(Hold::default())).unwrap();
    let first = amaf.process(&perception(0, 1.0), None);
    let catalog = first
        .catalog
        .expect("the catalog is announced at the first tick");
    let ids: Vec<&str> = catalog.skills.iter().map(|s| s.id.as_str()).collect();
    assert_eq!(ids, ["hold"]);
    assert_eq!(
        first.status.skill_id,
        SkillCommand::TRAIN,
        "trains before a command"
    );
    // an unknown skill is ignored with a warning; "hold" is accepted and executed
    let cmd = |id: u64, skill: &str| SkillCommand {
        command_id: id,
        skill_id: skill.into(),
        targets: vec!["o".into()],
        ..Default::default()
    };
    amaf.process(&perception(1, 1.0), Some(&cmd(1, "fly")));
    assert!(amaf.take_warnings().iter().any(|w| w.contains("`fly`")));
    let mut x = 1.0;
    let mut last = None;
    for t in 2..40 {
        let out = amaf.process(&perception(t, x), Some(&cmd(2, "hold")));
        assert_eq!(out.status.command_id, 2);
        assert_eq!(out.status.skill_id, "hold");
        assert_eq!(out.status.tick, t);
        x -= 0.01 * out.effort.effort[0] / 50.0 * 5.0;
        last = Some(out.status.status);
    }
    assert_eq!(last, Some(SkillStatus::SUCCESS));
    assert!(
        amaf.running_step().is_some(),
        "the interpreter tracks the commanded skill"
    );
    assert_eq!(amaf.knowledge().age_ticks, 0, "nothing learned");
    assert!(amaf.knowledge().log.transitions.is_empty());
}
