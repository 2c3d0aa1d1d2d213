//! Command tracking and status (paper IV-D, IV-F): which SkillCommand AMAF answers, a
//! commanded complex action suspended by another command and resumed at its step, and
//! the SkillStatus a tick reports.

use crate::action::ActionDef;
use crate::config::AmafConfig;
use crate::core::{Knowledge, Warnings};
use crate::interpreter::RunningAction;
use crate::skills::SkillSet;
use eslas_msgs::{SkillCommand, SkillStatus};

/// A commanded skill execution (a SkillCommand other than `train`, accepted).
#[derive(Debug, Clone, PartialEq)]
pub struct ExecuteCommand {
    /// The command's id.
    pub command_id: u64,
    /// The commanded skill.
    pub skill_id: String,
    /// Its targets.
    pub targets: Vec<String>,
    /// The decision deadline, s (the command's, or `search.default_deadline_s`).
    pub deadline_s: f64,
}

/// What the strategy layer asked for with its last accepted command.
#[derive(Debug, Clone, PartialEq)]
pub enum Assignment {
    /// Train (IV-H): AMAF chooses its own trials (or explores).
    Train {
        /// The command's id (0 before any command).
        command_id: u64,
    },
    /// Execute a skill of the catalog.
    Execute(ExecuteCommand),
}

impl Assignment {
    /// The id of the command it answers.
    pub fn command_id(&self) -> u64 {
        match self {
            Assignment::Train { command_id } => *command_id,
            Assignment::Execute(c) => c.command_id,
        }
    }
}

/// What a new command asks the core to do.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Accepted {
    /// Train.
    Train,
    /// Execute the skill of this definition.
    Execute(ActionDef),
}

/// A commanded complex action another command replaced past its first step, unfinished
/// (`complex_steps.resume_window_ticks`).
#[derive(Debug, Clone, PartialEq)]
struct SuspendedAction {
    action_id: String,
    targets: Vec<String>,
    /// The step it had reached.
    step: usize,
    /// Tick of the suspension.
    tick: u64,
}

/// The command tracker's state.
#[derive(Debug, Clone)]
pub(crate) struct CommandTracker {
    assignment: Assignment,
    last_command_id: u64,
    suspended: Option<SuspendedAction>,
}

impl Default for CommandTracker {
    fn default() -> Self {
        Self {
            assignment: Assignment::Train { command_id: 0 },
            last_command_id: 0,
            suspended: None,
        }
    }
}

impl CommandTracker {
    /// The current assignment.
    pub fn assignment(&self) -> &Assignment {
        &self.assignment
    }

    /// Whether `cmd` is new (a command is repeated every tick until the next one); marks
    /// it seen.
    pub fn is_new(&mut self, cmd: &SkillCommand) -> bool {
        if cmd.command_id == self.last_command_id {
            return false;
        }
        self.last_command_id = cmd.command_id;
        true
    }

    /// Accepts a new command if valid: `train`, or a skill `skills` can execute now with
    /// the right number of perceived targets; it becomes the assignment. An invalid
    /// command is ignored with a warning (an invalid deadline falls back to
    /// `search.default_deadline_s`).
    pub fn accept(
        &mut self,
        cmd: &SkillCommand,
        skills: &dyn SkillSet,
        k: &Knowledge,
        cfg: &AmafConfig,
        warnings: &mut Warnings,
    ) -> Option<Accepted> {
        let deadline_s = if cmd.deadline_s.is_finite() && cmd.deadline_s >= 0.0 {
            if cmd.deadline_s == 0.0 {
                cfg.search.default_deadline_s
            } else {
                cmd.deadline_s
            }
        } else {
            warnings.push(format!(
                "command {}: ignored invalid deadline_s {}",
                cmd.command_id, cmd.deadline_s
            ));
            cfg.search.default_deadline_s
        };
        if cmd.skill_id == SkillCommand::TRAIN {
            self.assignment = Assignment::Train {
                command_id: cmd.command_id,
            };
            return Some(Accepted::Train);
        }
        let Some(def) = skills.commandable(&cmd.skill_id, k, cfg) else {
            warnings.push(format!(
                "command {}: ignored unknown skill id `{}`",
                cmd.command_id, cmd.skill_id
            ));
            return None;
        };
        if cmd.targets.len() != def.targets() {
            warnings.push(format!(
                "command {}: ignored, skill `{}` takes {} target(s), got {}",
                cmd.command_id,
                cmd.skill_id,
                def.targets(),
                cmd.targets.len()
            ));
            return None;
        }
        let objects = k.registry.objects();
        if let Some(t) = cmd.targets.iter().find(|t| !objects.contains(t)) {
            warnings.push(format!(
                "command {}: ignored unknown target `{t}`",
                cmd.command_id
            ));
            return None;
        }
        self.assignment = Assignment::Execute(ExecuteCommand {
            command_id: cmd.command_id,
            skill_id: cmd.skill_id.clone(),
            targets: cmd.targets.clone(),
            deadline_s,
        });
        Some(Accepted::Execute(def))
    }

    /// Remembers the running commanded action if a new command replaces it past its
    /// first step, unfinished (`complex_steps.resume_window_ticks` on).
    pub fn suspend(&mut self, running: Option<&RunningAction>, tick: u64, cfg: &AmafConfig) {
        if cfg.complex_steps.resume_window_ticks.is_none() {
            return;
        }
        if let Some(r) = running.filter(|r| !r.training && !r.finished() && r.step > 0) {
            self.suspended = Some(SuspendedAction {
                action_id: r.action_id.clone(),
                targets: r.targets.clone(),
                step: r.step,
                tick,
            });
        }
    }

    /// The step a new command of `id` on `targets` resumes at: that of the suspended action if it
    /// is the same (id and targets) and was suspended at most `complex_steps.resume_window_ticks`
    /// ago. A resumed or expired suspension is dropped; one that the command does not match is kept
    /// for a later command (the strategy may issue short skills in between).
    pub fn resume_step(
        &mut self,
        id: &str,
        targets: &[String],
        tick: u64,
        cfg: &AmafConfig,
    ) -> Option<usize> {
        let s = self.suspended.as_ref()?;
        let window = cfg.complex_steps.resume_window_ticks.unwrap_or(0);
        if tick.saturating_sub(s.tick) > window {
            self.suspended = None;
            return None;
        }
        if s.action_id != id || s.targets.as_slice() != targets {
            return None;
        }
        let step = s.step;
        self.suspended = None;
        Some(step)
    }
}

/// The status of `r` answering command `command_id`.
pub fn running_status(r: &RunningAction, command_id: u64) -> SkillStatus {
    SkillStatus {
        command_id,
        skill_id: r.action_id.clone(),
        targets: r.targets.clone(),
        status: r.status,
        progress: r.progress,
        error: r.error,
        ..Default::default()
    }
}

/// The status of training command `command_id` while AMAF explores.
pub fn training_status(command_id: u64) -> SkillStatus {
    SkillStatus {
        command_id,
        skill_id: SkillCommand::TRAIN.to_string(),
        status: SkillStatus::EXECUTION,
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use crate::core::testing::{config, perception, run, step_world};
    use crate::core::AmafCore;
    use eslas_msgs::{Perception, PerceptionTuple, SkillCommand};
    use std::collections::BTreeMap;

    /// A training trial cut short by a skill command is logged as a failed training trial
    /// (it counts towards maturity and interest), and an ignored command cuts nothing.
    #[test]
    fn a_training_trial_cut_by_a_command_counts_as_a_failure() {
        let mut core = AmafCore::new({
            let mut c = config(true);
            c.exploration.duration_ticks = 300;
            c
        })
        .unwrap();
        let mut x = 0.5;
        let mut t = 0;
        // train until a trial runs
        while !core.running_action().is_some_and(|r| r.training) {
            run(&mut core, &mut x, t, 1);
            t += 1;
            assert!(t < 3000, "no training trial started");
        }
        let (id, targets) = core
            .running_action()
            .map(|r| (r.action_id.clone(), r.targets.clone()))
            .unwrap();
        let logged = core.knowledge().log.trials.len();
        let mut command = |core: &mut AmafCore, command_id: u64, skill: &str, t: u64| {
            let cmd = SkillCommand {
                command_id,
                skill_id: skill.to_string(),
                targets: targets.clone(),
                ..Default::default()
            };
            let out = core.process(&perception(t, x), Some(&cmd));
            x = step_world(x, &out.effort.effort);
        };
        // an unknown skill is ignored: the trial runs on
        command(&mut core, 2, "no_such_skill", t);
        assert!(core.running_action().is_some_and(|r| r.training));
        assert_eq!(core.knowledge().log.trials.len(), logged);
        // a (mature) skill of the catalog takes over: the trial is logged as failed
        if let Some(a) = core.knowledge_mut().actions.actions.get_mut(&id) {
            a.mature = true;
        }
        command(&mut core, 3, &id, t + 1);
        let rec = core.knowledge().log.trials.back().unwrap();
        assert_eq!(core.knowledge().log.trials.len(), logged + 1);
        assert_eq!((&rec.action_id, &rec.targets), (&id, &targets));
        assert!(rec.training && !rec.success, "{rec:?}");
        assert!(core.running_action().is_some_and(|r| !r.training));
    }

    /// A commanded two-step action ("x to 0, then y to 0") that another command replaced in its
    /// second step resumes there when commanded again within `complex_steps.resume_window_ticks`,
    /// though its first step no longer holds; later, or with the window 0, it starts over at its
    /// first step.
    #[test]
    fn a_replaced_complex_action_resumes_at_its_step() {
        use crate::action::{ActionDef, CoefficientFn, RefDef, StepDef, WeightedDef};
        use crate::control::Control;
        use crate::manager::ManagedAction;
        let step = |p: &str| StepDef {
            references: vec![RefDef {
                control: Control::Decrease,
                property: p.into(),
                target_index: 0,
                weight: 1.0,
                relation: None,
            }],
            success_threshold: 0.1,
            precondition_threshold: 3.0,
            actions: vec![WeightedDef {
                control: Control::Decrease,
                property: p.into(),
                target_index: 0,
                coefficient: CoefficientFn::constant(1.0),
                relation: None,
            }],
            keep_out: None,
        };
        let at = |tick: u64, x: f64, y: f64| Perception {
            tick,
            tuples: vec![
                PerceptionTuple::new("o", "x", x),
                PerceptionTuple::new("o", "y", y),
            ],
            ..Default::default()
        };
        let command = |command_id: u64, skill: &str| SkillCommand {
            command_id,
            skill_id: skill.to_string(),
            targets: vec!["o".to_string()],
            ..Default::default()
        };
        // the step index the "seq" command is at after: start with x at 0 (step 1 holds),
        // one tick, another command, `gap` ticks, "seq" again with x far from 0
        let resumed_step = |window: u64, gap: u64| -> usize {
            let mut core = AmafCore::new({
                let mut c = config(true);
                c.complex_steps.resume_window_ticks = (window > 0).then_some(window);
                c
            })
            .unwrap();
            core.process(&at(0, 0.05, 2.0), None);
            for (id, steps) in [
                ("seq", vec![step("x"), step("y")]),
                ("other", vec![step("x")]),
            ] {
                core.knowledge_mut().actions.actions.insert(
                    id.to_string(),
                    ManagedAction {
                        id: id.to_string(),
                        def: ActionDef::Complex { targets: 1, steps },
                        stats: BTreeMap::new(),
                        mature: true,
                        score: 1.0,
                    },
                );
            }
            core.process(&at(1, 0.05, 2.0), Some(&command(1, "seq")));
            core.process(&at(2, 0.05, 2.0), None);
            assert_eq!(core.running_action().map(|r| r.step), Some(1));
            core.process(&at(3, 2.0, 2.0), Some(&command(2, "other")));
            let t = 3 + gap;
            core.process(&at(t, 2.0, 2.0), Some(&command(3, "seq")));
            core.process(&at(t + 1, 2.0, 2.0), None);
            let r = core.running_action().unwrap();
            assert_eq!((r.action_id.as_str(), r.finished()), ("seq", false));
            r.step
        };
        assert_eq!(resumed_step(150, 10), 1, "resumed in its second step");
        assert_eq!(resumed_step(150, 200), 0, "after the window: starts over");
        assert_eq!(resumed_step(0, 10), 0, "window 0: starts over");
    }
}
