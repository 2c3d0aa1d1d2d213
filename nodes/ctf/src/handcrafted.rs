//! The handcrafted skill set of the paper's "manual" condition (Sec. V): two near-optimal
//! CTF skills written by hand on the perceived angles and distances, served by AMAF through
//! the same interface (catalog + status) as its learned skills ([`eslas_amaf::SkillSet`]).
//!
//! Both run the one push controller ([`crate::push::PushController`], shared with the
//! oracle) on the perceived (angle, distance) of the puck and the goal only (no ground
//! truth, no map of the walls, so with blocked-waypoint detection instead of wall
//! clamping); the robot's limits and body size are [`HandcraftedConfig`] settings, the
//! designer's knowledge.
//!
//! - [`APPROACH_PUCK`] (1 target: the puck): [`PushController::approach`]; success when its
//!   distance is below [`PushParams::reach_distance_m`].
//! - [`PUSH_PUCK_TO_GOAL`] (2 targets: puck, goal): [`PushController::push`]; success when
//!   the puck is within [`PushParams::goal_distance_m`] of the goal.
//!
//! Both report FAILURE (and stop the robot) when their progress measure has not improved by
//! `stall.progress_m` for `stall.ticks` ([`crate::push::StallDetection`]),
//! or when a target is not perceived, so the strategy layer chooses again.
//!
//! The settings are the `handcrafted.*` parameters of the `eslas_amaf` section
//! ([`AmafSection`]; `config/ctf.yaml`).

use crate::push::{ControlOutput, Outcome, Polar, PushController, PushParams};
use eslas_amaf::action::{ActionDef, CoefficientFn, RefDef, Shape, StepDef, WeightedDef};
use eslas_amaf::command::{training_status, Assignment};
use eslas_amaf::control::Control;
use eslas_amaf::{AmafConfig, Knowledge, SkillContext, SkillSet};
use eslas_msgs::{SkillDefinition, SkillStatus};
use serde::{Deserialize, Serialize};

/// Id of the approach skill.
pub const APPROACH_PUCK: &str = "approach_puck";
/// Id of the push skill.
pub const PUSH_PUCK_TO_GOAL: &str = "push_puck_to_goal";
/// The puck object the skills' definitions name.
pub const PUCK: &str = "puck0";
/// The goal object the push skill's definition names.
pub const GOAL: &str = "goal";

/// The handcrafted skills' settings are the push controller's parameters, read as the
/// parameters `handcrafted.*` of the `eslas_amaf` section (`handcrafted.reach_distance_m`,
/// `handcrafted.tuning.push_speed_mps`, `handcrafted.stall.ticks`, `handcrafted.blocked:
/// off`, ...); the default ([`PushParams::default`]) is the manual condition's.
pub type HandcraftedConfig = PushParams;

/// What eslas_ctf reads of the `eslas_amaf` section: `handcrafted.*` (every other name is
/// AMAF's own configuration).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct AmafSection {
    /// The handcrafted skills' settings.
    pub handcrafted: HandcraftedConfig,
}

impl AmafSection {
    /// Reads and checks `handcrafted.*` from the `eslas_amaf` section's parameters; the
    /// error names the parameter, its file and line, and what is allowed.
    pub fn load(
        params: &eslas_runtime::Parameters,
    ) -> Result<Self, eslas_runtime::config::ConfigError> {
        let s: Self = eslas_runtime::config::load_effective(params)?;
        s.handcrafted.validate().map_err(|mut v| {
            v.name = format!("handcrafted.{}", v.name);
            eslas_runtime::config::locate(params, v)
        })?;
        Ok(s)
    }
}

/// The CTF AMAF node's task (binary `eslas_amaf_ctf`): `handcrafted.*` read by
/// [`AmafSection::load`], and for `skills: handcrafted` the [`HandcraftedSkills`].
#[cfg(feature = "node")]
impl eslas_amaf::node::TaskSkills for AmafSection {
    fn load(params: &eslas_runtime::Parameters) -> Result<Self, String> {
        AmafSection::load(params).map_err(|e| e.to_string())
    }

    fn skill_set(&self, config: &AmafConfig) -> Option<Box<dyn SkillSet>> {
        (config.skills == eslas_amaf::SkillSource::Handcrafted)
            .then(|| Box::new(HandcraftedSkills::new(&self.handcrafted)) as Box<dyn SkillSet>)
    }

    fn config_sources() -> Vec<&'static str> {
        vec![include_str!("push.rs")]
    }
}

/// Definitions of the two handcrafted skills, for the SkillCatalog. Their steps describe
/// the success conditions (reference errors); the outputs come from the controller.
pub fn definitions(cfg: &HandcraftedConfig) -> Vec<SkillDefinition> {
    let dec = |p: &str, t: usize, w: f64| RefDef {
        control: Control::Decrease,
        property: p.into(),
        target_index: t,
        weight: w,
        relation: None,
    };
    let act = |p: &str, t: usize| WeightedDef {
        control: Control::Decrease,
        property: p.into(),
        target_index: t,
        coefficient: CoefficientFn {
            shape: Shape::Step,
            scale: 1.0,
            start: 0.0,
        },
        relation: None,
    };
    // one step: decrease the distance to target `to` below `success_threshold`
    let one_step = |targets, to, success_threshold, actions| ActionDef::Complex {
        targets,
        steps: vec![StepDef {
            references: vec![dec("distance", to, 1.0)],
            success_threshold,
            precondition_threshold: 20.0,
            actions,
            keep_out: None,
        }],
    };
    let approach = one_step(
        1,
        0,
        cfg.reach_distance_m,
        vec![act("angle", 0), act("distance", 0)],
    );
    let push = one_step(
        2,
        1,
        cfg.goal_distance_m,
        vec![act("distance", 0), act("distance", 1)],
    );
    vec![
        approach.to_definition(APPROACH_PUCK, vec![PUCK.into()], 1.0),
        push.to_definition(PUSH_PUCK_TO_GOAL, vec![PUCK.into(), GOAL.into()], 1.0),
    ]
}

/// The handcrafted skill set (an [`eslas_amaf::SkillSet`]): the two skills of
/// [`definitions`], each executed by the shared [`PushController`]; under `train` it
/// explores (it learns nothing). Build the core with
/// `AmafCore::with_skill_set(cfg, Box::new(HandcraftedSkills::new(&handcrafted)))`.
#[derive(Debug, Clone)]
pub struct HandcraftedSkills {
    config: HandcraftedConfig,
    controller: PushController,
    /// The status reported at the previous tick (a final status is kept).
    status: u8,
    /// Tick the running execution was commanded.
    start_tick: u64,
}

impl Default for HandcraftedSkills {
    fn default() -> Self {
        Self::new(&HandcraftedConfig::default())
    }
}

impl HandcraftedSkills {
    /// The skill set with the settings `config`.
    pub fn new(config: &HandcraftedConfig) -> Self {
        Self {
            config: *config,
            controller: PushController::new(*config),
            status: SkillStatus::STARTING,
            start_tick: 0,
        }
    }

    /// The settings.
    pub fn config(&self) -> &HandcraftedConfig {
        &self.config
    }
}

impl SkillSet for HandcraftedSkills {
    fn learns(&self) -> bool {
        false
    }

    fn definitions(&self, _knowledge: &Knowledge, _cfg: &AmafConfig) -> Vec<SkillDefinition> {
        definitions(&self.config)
    }

    fn commandable(
        &self,
        skill_id: &str,
        _knowledge: &Knowledge,
        _cfg: &AmafConfig,
    ) -> Option<ActionDef> {
        definitions(&self.config)
            .iter()
            .find(|d| d.id == skill_id)
            .and_then(|d| ActionDef::from_definition(d, 1.0).ok())
    }

    fn start(&mut self, _skill_id: &str, tick: u64) {
        self.status = SkillStatus::STARTING;
        self.start_tick = tick;
        self.controller.reset();
    }

    fn act(&mut self, ctx: &mut SkillContext<'_>) -> (Vec<f64>, SkillStatus) {
        let cmd = match ctx.assignment() {
            Assignment::Execute(cmd) => cmd.clone(),
            Assignment::Train { command_id } => {
                let status = training_status(*command_id);
                return (ctx.explore(), status);
            }
        };
        let dof = ctx.config().dof;
        let polar = |i: usize| {
            let o = cmd.targets.get(i)?;
            Some(Polar {
                angle_rad: ctx.value(o, "angle")?,
                distance_m: ctx.value(o, "distance")?,
            })
        };
        let out: Option<ControlOutput> = if cmd.skill_id == APPROACH_PUCK {
            polar(0).map(|puck| self.controller.approach(puck))
        } else {
            match (polar(0), polar(1)) {
                (Some(puck), Some(goal)) => Some(self.controller.push(puck, goal, None)),
                _ => None,
            }
        };
        let mut u = vec![0.0; dof];
        if let Some(o) = &out {
            let n = 2.min(dof);
            u[..n].copy_from_slice(&o.effort[..n]);
        }
        let ok = out.is_some_and(|o| o.outcome == Outcome::Success);
        let status = if ctx.tick() == self.start_tick {
            SkillStatus::STARTING
        } else if out.is_none_or(|o| o.outcome == Outcome::Failure)
            || self.status == SkillStatus::FAILURE
        {
            SkillStatus::FAILURE
        } else if ok || self.status == SkillStatus::SUCCESS {
            SkillStatus::SUCCESS
        } else {
            SkillStatus::EXECUTION
        };
        self.status = status;
        let status = SkillStatus {
            command_id: cmd.command_id,
            skill_id: cmd.skill_id,
            targets: cmd.targets,
            status,
            progress: if ok { 1.0 } else { 0.0 },
            error: out.map_or(0.0, |o| o.error_m),
            ..Default::default()
        };
        (u, status)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use eslas_runtime::Parameters;

    #[test]
    fn the_defaults_are_valid_and_two_skills_are_defined() {
        HandcraftedConfig::default().validate().unwrap();
        let d = definitions(&HandcraftedConfig::default());
        let ids: Vec<&str> = d.iter().map(|s| s.id.as_str()).collect();
        assert_eq!(ids, [APPROACH_PUCK, PUSH_PUCK_TO_GOAL]);
    }

    #[cfg(feature = "node")]
    #[test]
    fn the_node_runs_the_handcrafted_skills_for_skills_handcrafted_only() {
        use eslas_amaf::node::TaskSkills;
        let task = AmafSection::default();
        let mut cfg = AmafConfig::default();
        assert!(task.skill_set(&cfg).is_none(), "learned: AMAF's own");
        cfg.skills = eslas_amaf::SkillSource::Handcrafted;
        let skills = task.skill_set(&cfg).expect("the handcrafted skill set");
        assert!(!skills.learns());
        let k = Knowledge::default();
        let ids: Vec<String> = skills
            .definitions(&k, &cfg)
            .into_iter()
            .map(|d| d.id)
            .collect();
        assert_eq!(ids, [APPROACH_PUCK, PUSH_PUCK_TO_GOAL]);
        // the generic core refuses what this crate supplies
        assert!(eslas_amaf::AmafCore::new(cfg.clone()).is_err());
        assert!(eslas_amaf::AmafCore::with_skill_set(cfg, skills).is_ok());
    }

    #[test]
    fn handcrafted_parameters_are_read_and_checked() {
        let y = "eslas_amaf:\n  ros__parameters:\n    skills: handcrafted\n    handcrafted:\n      tuning:\n        push_speed_mps: 0.4\n      stall:\n        ticks: 50\n      goal_distance_m: 0.6\n      blocked: off\n";
        let p = Parameters::from_yaml_str("t.yaml", y, "/eslas_amaf").unwrap();
        let s = AmafSection::load(&p).unwrap();
        let d = HandcraftedConfig::default();
        assert_eq!(s.handcrafted.tuning.push_speed_mps, 0.4);
        assert_eq!(s.handcrafted.tuning.turn_gain, d.tuning.turn_gain);
        let stall = s.handcrafted.stall.expect("stall on");
        assert_eq!(stall.ticks, 50);
        assert_eq!(stall.progress_m, 0.1);
        assert_eq!(s.handcrafted.blocked, None);
        assert_eq!(s.handcrafted.goal_distance_m, 0.6);
        assert_eq!(s.handcrafted.reach_distance_m, d.reach_distance_m);
        assert_eq!(s.handcrafted.limits, d.limits);
        // AMAF's own names stay unread
        assert_eq!(p.unused(), ["skills"]);
        for (bad, name) in [
            ("stall.ticks: 0", "handcrafted.stall.ticks"),
            (
                "tuning.push_speed_mps: -1.0",
                "handcrafted.tuning.push_speed_mps",
            ),
            ("contact_distance_m: 0.0", "handcrafted.contact_distance_m"),
            ("tuning.turn_gain: fast", "handcrafted.tuning.turn_gain"),
        ] {
            let y = format!("eslas_amaf:\n  ros__parameters:\n    handcrafted:\n      {bad}\n");
            let p = Parameters::from_yaml_str("t.yaml", &y, "/eslas_amaf").unwrap();
            let e = AmafSection::load(&p).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains("t.yaml:4"), "{bad}: {e}");
        }
    }
}
