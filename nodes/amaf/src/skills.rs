//! Skill sets: where the skills AMAF executes come from. [`LearnedSkills`] are the ACTION
//! MANAGER's actions, executed by the ACTION INTERPRETER and the decision policy and
//! trained by AMAF itself (paper IV); a task brings its own [`SkillSet`] (e.g. the
//! handcrafted skills of the paper's "manual" condition, `skills: handcrafted`) and builds
//! the core with [`crate::AmafCore::with_skill_set`].

use crate::action::ActionDef;
use crate::command::{running_status, training_status, Assignment};
use crate::config::AmafConfig;
use crate::core::Knowledge;
use crate::interpreter::RunningAction;
use crate::policy::DecisionPolicy;
use eslas_msgs::{SkillDefinition, SkillStatus};
use rand::Rng;
use std::collections::BTreeMap;

/// The training trials' interest scores get a random tie-break in `[0, this)`.
pub const TRIAL_TIE_BREAK: f64 = 0.05;

/// A source of skills the core announces in its SkillCatalog, accepts commands for and
/// executes. Object safe: the core holds a `Box<dyn SkillSet>`; `Send`, so that the core
/// can move to another thread. A task crate implements it on this crate's public API and
/// builds the core with [`crate::AmafCore::with_skill_set`].
pub trait SkillSet: Send {
    /// Whether the core learns with these skills: logs the transitions its outputs cause,
    /// runs the learning passes and advances AMAF's age (the knowledge's `age_ticks`).
    fn learns(&self) -> bool;

    /// The skills' definitions, for the SkillCatalog.
    fn definitions(&self, knowledge: &Knowledge, cfg: &AmafConfig) -> Vec<SkillDefinition>;

    /// The definition of skill `skill_id` if it can be commanded now (None: the command
    /// is ignored as naming an unknown skill). Its target count is checked against the
    /// command's, and the ACTION INTERPRETER tracks it (its steps, a suspension).
    fn commandable(
        &self,
        skill_id: &str,
        knowledge: &Knowledge,
        cfg: &AmafConfig,
    ) -> Option<ActionDef>;

    /// A command for skill `skill_id` was accepted at `tick`: a new execution starts.
    fn start(&mut self, skill_id: &str, tick: u64);

    /// One tick: the output M (`cfg.dof` values in [-100, 100]) and the status of the
    /// assignment ([`SkillContext::assignment`]). The core fills in the status's stamp,
    /// tick and catalog version.
    fn act(&mut self, ctx: &mut SkillContext<'_>) -> (Vec<f64>, SkillStatus);
}

/// What a skill set sees of a tick: the perception, the configuration, the assignment,
/// and the core's random exploration. The learned skills see the core's knowledge, the
/// running action and the decision policy as well (crate-internal).
pub struct SkillContext<'a> {
    pub(crate) tick: u64,
    pub(crate) values: &'a BTreeMap<(String, String), f64>,
    pub(crate) cfg: &'a AmafConfig,
    pub(crate) assignment: &'a Assignment,
    pub(crate) knowledge: &'a mut Knowledge,
    pub(crate) running: &'a mut Option<RunningAction>,
    pub(crate) policy: &'a mut DecisionPolicy,
}

impl SkillContext<'_> {
    /// The tick.
    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// The configuration.
    pub fn config(&self) -> &AmafConfig {
        self.cfg
    }

    /// The perceived (finite, selected) values by <object, property>.
    pub fn values(&self) -> &BTreeMap<(String, String), f64> {
        self.values
    }

    /// The perceived value of `object`'s `property`, if any.
    pub fn value(&self, object: &str, property: &str) -> Option<f64> {
        self.values
            .get(&(object.to_string(), property.to_string()))
            .copied()
    }

    /// What the strategy layer asked for.
    pub fn assignment(&self) -> &Assignment {
        self.assignment
    }

    /// The knowledge (read only).
    pub fn knowledge(&self) -> &Knowledge {
        self.knowledge
    }

    /// A random exploration output (held for `exploration.hold_ticks`), counted as an
    /// exploration tick.
    pub fn explore(&mut self) -> Vec<f64> {
        self.policy.explore(self.tick, self.cfg)
    }
}

/// The skill set of `cfg.skills` AMAF has itself: the learned skills; a handcrafted set
/// is the task's ([`crate::AmafError::NoSkillSet`]).
pub fn from_source(cfg: &AmafConfig) -> Result<Box<dyn SkillSet>, crate::AmafError> {
    match cfg.skills {
        crate::config::SkillSource::Learned => Ok(Box::new(LearnedSkills)),
        crate::config::SkillSource::Handcrafted => Err(crate::AmafError::NoSkillSet),
    }
}

/// The learned skills (paper IV): the ACTION MANAGER's mature actions, executed by the
/// ACTION INTERPRETER with the decision policy; under `train`, AMAF's own trials.
#[derive(Debug, Clone, Copy, Default)]
pub struct LearnedSkills;

impl SkillSet for LearnedSkills {
    fn learns(&self) -> bool {
        true
    }

    fn definitions(&self, knowledge: &Knowledge, _cfg: &AmafConfig) -> Vec<SkillDefinition> {
        knowledge.actions.catalog()
    }

    fn commandable(
        &self,
        skill_id: &str,
        knowledge: &Knowledge,
        _cfg: &AmafConfig,
    ) -> Option<ActionDef> {
        knowledge
            .actions
            .actions
            .get(skill_id)
            .filter(|a| a.mature)
            .map(|a| a.def.clone())
    }

    fn start(&mut self, _skill_id: &str, _tick: u64) {}

    fn act(&mut self, ctx: &mut SkillContext<'_>) -> (Vec<f64>, SkillStatus) {
        match ctx.assignment.clone() {
            Assignment::Execute(cmd) => {
                let Some(mut r) = ctx.running.take() else {
                    let status = SkillStatus {
                        command_id: cmd.command_id,
                        skill_id: cmd.skill_id,
                        targets: cmd.targets,
                        status: SkillStatus::FAILURE,
                        ..Default::default()
                    };
                    return (vec![0.0; ctx.cfg.dof], status);
                };
                if ctx.tick > r.start_tick {
                    r.update(ctx.values, ctx.cfg, ctx.tick);
                }
                let u = ctx.policy.decide(
                    &r,
                    ctx.values,
                    ctx.tick,
                    cmd.deadline_s,
                    ctx.knowledge,
                    ctx.cfg,
                );
                log_trial(&mut r, ctx.knowledge);
                let status = SkillStatus {
                    command_id: cmd.command_id,
                    skill_id: cmd.skill_id,
                    targets: cmd.targets,
                    status: r.status,
                    progress: r.progress,
                    error: r.error,
                    ..Default::default()
                };
                *ctx.running = Some(r);
                (u, status)
            }
            Assignment::Train { command_id } => {
                let (tick, cfg) = (ctx.tick, ctx.cfg);
                // a trial that ended at the previous tick (its final status was reported)
                if ctx.running.as_ref().is_some_and(|r| r.finished()) {
                    *ctx.running = None;
                    ctx.policy.maybe_explore_after_trial(tick, cfg);
                }
                if let Some(r) = ctx.running.as_mut() {
                    if tick > r.start_tick {
                        r.update(ctx.values, cfg, tick);
                    }
                    log_trial(r, ctx.knowledge);
                }
                if ctx.running.is_none() && !ctx.policy.exploring(tick) {
                    let ready = ctx.knowledge.age_ticks >= cfg.exploration.duration_ticks
                        && !ctx.knowledge.prediction.is_empty();
                    if ready {
                        *ctx.running = choose_trial(ctx, command_id);
                    }
                }
                match ctx.running.clone() {
                    Some(r) => {
                        let u = ctx.policy.decide(
                            &r,
                            ctx.values,
                            tick,
                            cfg.search.default_deadline_s,
                            ctx.knowledge,
                            cfg,
                        );
                        (u, running_status(&r, command_id))
                    }
                    None => (ctx.explore(), training_status(command_id)),
                }
            }
        }
    }
}

/// Logs `r`'s trial in the CENTRAL LOG once it has finished.
pub(crate) fn log_trial(r: &mut RunningAction, k: &mut Knowledge) {
    if let Some(rec) = r.trial_record() {
        k.log.push_trial(rec);
    }
}

/// ACTION INTERPRETER in the training modality: the most interesting (action, targets)
/// by the ACTION MANAGER's ranking, among those whose first step is not already at
/// success. A complex list whose first step holds is left out too, though its later steps
/// do not hold: judging it by all its steps trains no better and is slower
/// (docs/lab/2026-12-15-late-time-measured.md).
fn choose_trial(ctx: &mut SkillContext<'_>, command_id: u64) -> Option<RunningAction> {
    let k = &*ctx.knowledge;
    let mut best: Option<(f64, RunningAction)> = None;
    for (id, action) in &k.actions.actions {
        for targets in k.actions.applicable_targets(id, &k.registry) {
            let Ok(r) = RunningAction::start(
                id,
                &action.def,
                &targets,
                ctx.values,
                ctx.cfg,
                ctx.tick,
                true,
                command_id,
            ) else {
                continue;
            };
            if r.progress >= 1.0 || !r.initial_error.is_finite() {
                continue;
            }
            let score = k.actions.interest(id, &targets, ctx.cfg)
                + ctx.policy.rng.random_range(0.0..TRIAL_TIE_BREAK);
            if best.as_ref().is_none_or(|(s, _)| score > *s) {
                best = Some((score, r));
            }
        }
    }
    best.map(|(_, r)| r)
}
