//! ACTION INTERPRETER (paper IV-F, IV-D): turns an abstract action on its targets into the
//! error function of its current step and determines its status (starting, execution,
//! success, failure).

use crate::action::{ActionDef, StepDef, ValueSource};
use crate::config::{AfterCarryLost, AmafConfig};
#[allow(unused_imports)] // doc links
use crate::config::{CarryConsumed, CarryLost};
use eslas_msgs::SkillStatus;
use std::collections::BTreeMap;
use thiserror::Error;

/// Errors starting an action.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum InterpretError {
    /// Wrong number of targets.
    #[error("interpreter: action `{id}` takes {expected} target(s), got {got}")]
    Targets {
        /// Action id.
        id: String,
        /// Expected count.
        expected: usize,
        /// Given count.
        got: usize,
    },
    /// A target does not perceive a property the action needs.
    #[error("interpreter: target `{target}` has no perceived property `{property}`")]
    Missing {
        /// Target object.
        target: String,
        /// Property.
        property: String,
    },
}

/// Perceived values by <object, property>, viewed through a target list.
pub struct TargetView<'a> {
    /// Target objects.
    pub targets: &'a [String],
    /// Current values.
    pub values: &'a BTreeMap<(String, String), f64>,
    /// Values at the action's start, by (target index, property).
    pub initial: &'a [(usize, String, f64)],
    /// Angular properties.
    pub angular: &'a [String],
    /// The polar pair (`perception.polar`).
    pub polar: Option<&'a crate::config::PolarPair>,
}

impl ValueSource for TargetView<'_> {
    fn value(&self, t: usize, p: &str) -> Option<f64> {
        let o = self.targets.get(t)?;
        self.values.get(&(o.clone(), p.to_string())).copied()
    }
    fn initial(&self, t: usize, p: &str) -> Option<f64> {
        self.initial
            .iter()
            .find(|(ti, pp, _)| *ti == t && pp == p)
            .map(|(_, _, v)| *v)
    }
    fn angular(&self, p: &str) -> bool {
        self.angular.iter().any(|a| a == p)
    }
    fn polar(&self) -> Option<(&str, &str)> {
        self.polar.map(|pp| pp.names())
    }
}

/// The current step of a running action at a perception.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepEvaluation {
    /// The reference error V_r.
    pub reference_error: f64,
    /// The progress level V_pl (Eq. 24).
    pub progress: f64,
    /// The step error f_s (Eq. 26).
    pub step_error: f64,
}

/// An action being executed (the ACTION INTERPRETER's state).
#[derive(Debug, Clone, PartialEq)]
pub struct RunningAction {
    /// Action id.
    pub action_id: String,
    /// Target objects.
    pub targets: Vec<String>,
    /// Steps (a basic action is one step).
    pub steps: Vec<StepDef>,
    /// Current step index.
    pub step: usize,
    /// Values at the start, (target index, property, value).
    pub initial: Vec<(usize, String, f64)>,
    /// Status (SkillStatus constants).
    pub status: u8,
    /// Tick of the start.
    pub start_tick: u64,
    /// Best reference error of the current step.
    pub best_error: f64,
    /// Tick of the last improvement of `best_error`.
    pub last_improve_tick: u64,
    /// Training (AMAF chose) or execution (the strategy chose).
    pub training: bool,
    /// The command it answers (0 = training without a command).
    pub command_id: u64,
    /// Reference error of the first step at the start.
    pub initial_error: f64,
    /// Current progress level V_pl (Eq. 24).
    pub progress: f64,
    /// Current step error f_s (Eq. 26).
    pub error: f64,
    /// [`CarryConsumed::property`] of the carried target at the last update of a last
    /// carry step (None elsewhere, and before its first update).
    pub carried_last: Option<f64>,
    /// Whether the trial outcome was logged.
    pub logged: bool,
}

/// Every (target index, property) an action uses.
pub fn used_properties(steps: &[StepDef]) -> Vec<(usize, String)> {
    let mut v: Vec<(usize, String)> = Vec::new();
    for s in steps {
        for (_, p, t) in s.uses() {
            if !v.iter().any(|(tt, pp)| *tt == t && pp == p) {
                v.push((t, p.to_string()));
            }
        }
    }
    v
}

impl RunningAction {
    /// Starts `def` on `targets` (status STARTING).
    #[allow(clippy::too_many_arguments)]
    pub fn start(
        id: &str,
        def: &ActionDef,
        targets: &[String],
        values: &BTreeMap<(String, String), f64>,
        cfg: &AmafConfig,
        tick: u64,
        training: bool,
        command_id: u64,
    ) -> Result<Self, InterpretError> {
        if targets.len() != def.targets() {
            return Err(InterpretError::Targets {
                id: id.to_string(),
                expected: def.targets(),
                got: targets.len(),
            });
        }
        let value = |t: usize, p: &str| {
            targets
                .get(t)
                .and_then(|o| values.get(&(o.clone(), p.to_string())).copied())
        };
        let steps = def.steps(cfg, |c, p| {
            value(0, p).map(|v| c.error(v, v, cfg.is_angular(p)))
        });
        let mut initial = Vec::new();
        for (t, p) in used_properties(&steps) {
            match value(t, &p) {
                Some(v) => initial.push((t, p, v)),
                None => {
                    return Err(InterpretError::Missing {
                        target: targets.get(t).cloned().unwrap_or_default(),
                        property: p,
                    })
                }
            }
        }
        let mut ra = RunningAction {
            action_id: id.to_string(),
            targets: targets.to_vec(),
            steps,
            step: 0,
            initial,
            status: SkillStatus::STARTING,
            start_tick: tick,
            best_error: f64::INFINITY,
            last_improve_tick: tick,
            training,
            command_id,
            initial_error: f64::INFINITY,
            progress: 0.0,
            error: 0.0,
            carried_last: None,
            logged: false,
        };
        let at = ra.evaluate(values, cfg).unwrap_or(StepEvaluation {
            reference_error: f64::INFINITY,
            progress: 0.0,
            step_error: f64::INFINITY,
        });
        ra.initial_error = at.reference_error;
        ra.best_error = at.reference_error;
        ra.progress = at.progress;
        ra.error = at.step_error;
        Ok(ra)
    }

    /// Continues at step `step` (0-based; clamped to the last step) as if the steps
    /// before it had reached their success condition: the step's best reference error
    /// and improvement tick restart at `tick`, progress and error are those of `values`.
    /// Used to resume a commanded complex action that another command interrupted.
    pub fn resume_at(
        &mut self,
        step: usize,
        values: &BTreeMap<(String, String), f64>,
        cfg: &AmafConfig,
        tick: u64,
    ) {
        self.step = step.min(self.steps.len().saturating_sub(1));
        // the carried target moved while another command ran: no jump to compare with
        self.carried_last = None;
        self.best_error = f64::INFINITY;
        self.last_improve_tick = tick;
        if let Some(at) = self.evaluate(values, cfg) {
            self.best_error = at.reference_error;
            self.progress = at.progress;
            self.error = at.step_error;
        }
    }

    /// Whether a carry step has lost what it carries (`complex_steps.carried_target_lost`
    /// on): the current step acts on the target the previous step reached while
    /// referencing another one (a carry's "carry X to Y" after "reach X"), and the
    /// previous step's reference error is now above [`CarryLost::factor`] x its success
    /// threshold. The caller then applies [`CarryLost::then`].
    fn carried_lost(
        &self,
        values: &BTreeMap<(String, String), f64>,
        cfg: &AmafConfig,
    ) -> Option<AfterCarryLost> {
        let lost = cfg.complex_steps.carried_target_lost?;
        self.carried_target()?;
        let prev = self.step.checked_sub(1).and_then(|i| self.steps.get(i))?;
        prev.reference_error(&self.view(values, cfg))
            .is_some_and(|e| e > prev.success_threshold * lost.factor)
            .then_some(lost.then)
    }

    /// The carried target of the current step (index into `targets`): the step acts on a
    /// target the previous step reached while referencing others ("carry X to Y" after
    /// "reach X"). None for a first step or a step that carries nothing.
    fn carried_target(&self) -> Option<usize> {
        let (prev, cur) = (
            self.steps.get(self.step.checked_sub(1)?)?,
            self.steps.get(self.step)?,
        );
        let reached = |t: usize| prev.references.iter().any(|r| r.target_index == t);
        if cur.references.iter().any(|r| reached(r.target_index)) {
            return None;
        }
        cur.actions
            .iter()
            .map(|a| a.target_index)
            .find(|t| reached(*t))
    }

    /// Whether the world took the carried target away (`complex_steps.carry_consumed` on):
    /// in the last step, a carry step, the carried target's [`CarryConsumed::property`]
    /// moved by more than [`CarryConsumed::jump`] since the last update. Remembers the
    /// value.
    fn carried_consumed(
        &mut self,
        values: &BTreeMap<(String, String), f64>,
        cfg: &AmafConfig,
    ) -> bool {
        let Some(consumed) = cfg
            .complex_steps
            .carry_consumed
            .as_ref()
            .filter(|_| self.step + 1 == self.steps.len())
        else {
            self.carried_last = None;
            return false;
        };
        let Some(t) = self.carried_target() else {
            return false;
        };
        let now = self
            .view(values, cfg)
            .value(t, &consumed.property)
            .filter(|v| v.is_finite());
        let last = std::mem::replace(&mut self.carried_last, now);
        matches!((last, now), (Some(a), Some(b)) if (b - a).abs() > consumed.jump)
    }

    /// `values` through this action's targets and start values.
    pub(crate) fn view<'a>(
        &'a self,
        values: &'a BTreeMap<(String, String), f64>,
        cfg: &'a AmafConfig,
    ) -> TargetView<'a> {
        TargetView {
            targets: &self.targets,
            values,
            initial: &self.initial,
            angular: &cfg.perception.angular_properties,
            polar: cfg.perception.polar.as_ref(),
        }
    }

    /// The current step at `values` (Eq. (24), (26)).
    pub fn evaluate(
        &self,
        values: &BTreeMap<(String, String), f64>,
        cfg: &AmafConfig,
    ) -> Option<StepEvaluation> {
        let step = self.steps.get(self.step)?;
        let view = self.view(values, cfg);
        let reference_error = step.reference_error(&view)?;
        let progress = step.progress(&view)?;
        let step_error = step.step_error(&step.coefficients(progress), &view)?;
        Some(StepEvaluation {
            reference_error,
            progress,
            step_error,
        })
    }

    /// The record of the trial once it has finished, the first time it is asked for
    /// (marks it logged).
    ///
    /// Its `end_tick` is the start tick: before the core was split, the end tick was read
    /// from the previous tick's transition, which the tick had always taken by the time a
    /// trial was logged. Nothing reads it; a true end tick is a change of the saved
    /// knowledge of its own.
    pub fn trial_record(&mut self) -> Option<crate::log::TrialRecord> {
        if !self.finished() || self.logged {
            return None;
        }
        self.logged = true;
        Some(crate::log::TrialRecord {
            start_tick: self.start_tick,
            end_tick: self.start_tick,
            action_id: self.action_id.clone(),
            targets: self.targets.clone(),
            success: self.status == SkillStatus::SUCCESS,
            initial_error: self.initial_error,
            training: self.training,
        })
    }

    /// Whether the status is final (success or failure).
    pub fn finished(&self) -> bool {
        self.status == SkillStatus::SUCCESS || self.status == SkillStatus::FAILURE
    }

    /// Updates the status after a low-level interaction (IV-D): success when the last
    /// step reaches V_pl = 1; failure when a needed property is not perceived, when the
    /// reference error has not improved for `trials.failure_window_ticks`, or after
    /// `trials.max_ticks`. A final status is kept.
    pub fn update(
        &mut self,
        values: &BTreeMap<(String, String), f64>,
        cfg: &AmafConfig,
        tick: u64,
    ) -> u8 {
        if !self.finished() && self.carried_consumed(values, cfg) {
            self.status = SkillStatus::SUCCESS;
        }
        if self.finished() {
            if let Some(at) = self.evaluate(values, cfg) {
                self.progress = at.progress;
                self.error = at.step_error;
            }
            return self.status;
        }
        loop {
            let Some(StepEvaluation {
                reference_error: vr,
                progress: vpl,
                step_error,
            }) = self.evaluate(values, cfg)
            else {
                self.status = SkillStatus::FAILURE;
                return self.status;
            };
            self.progress = vpl;
            self.error = step_error;
            if let Some(then) = self.carried_lost(values, cfg) {
                // back to the step that reaches the carried target, or to the first
                // (the failure clock restarts, as on any step change; `trials.max_ticks`
                // still bounds it)
                self.step = match then {
                    AfterCarryLost::Fail => {
                        self.status = SkillStatus::FAILURE;
                        return self.status;
                    }
                    AfterCarryLost::Restart => 0,
                    AfterCarryLost::StepBack => self.step - 1,
                };
                self.best_error = f64::INFINITY;
                self.last_improve_tick = tick;
                continue;
            }
            if vpl >= 1.0 {
                if self.step + 1 < self.steps.len() {
                    self.step += 1;
                    self.best_error = f64::INFINITY;
                    self.last_improve_tick = tick;
                    continue;
                }
                self.status = SkillStatus::SUCCESS;
                return self.status;
            }
            if vr < self.best_error * (1.0 - cfg.trials.failure_min_improvement)
                || !self.best_error.is_finite()
            {
                self.best_error = vr;
                self.last_improve_tick = tick;
            }
            break;
        }
        if tick.saturating_sub(self.last_improve_tick) > cfg.trials.failure_window_ticks
            || tick.saturating_sub(self.start_tick) > cfg.trials.max_ticks
        {
            self.status = SkillStatus::FAILURE;
        } else {
            self.status = SkillStatus::EXECUTION;
        }
        self.status
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::Control;

    fn vals(a: f64) -> BTreeMap<(String, String), f64> {
        [(("puck0".to_string(), "angle".to_string()), a)]
            .into_iter()
            .collect()
    }

    /// "decrease distance" on target t, as the weighted action of a step.
    fn act(t: usize) -> crate::action::WeightedDef {
        crate::action::WeightedDef {
            control: Control::Decrease,
            property: "distance".into(),
            target_index: t,
            coefficient: crate::action::CoefficientFn::constant(1.0),
            relation: None,
        }
    }

    /// Perceived distances of the named objects.
    fn distances(d: &[(&str, f64)]) -> BTreeMap<(String, String), f64> {
        d.iter()
            .map(|(o, v)| ((o.to_string(), "distance".to_string()), *v))
            .collect()
    }

    /// A two-target carry on distances: reach X (target 0), then reach Y (target 1) acting
    /// on both.
    fn two_step_carry() -> ActionDef {
        ActionDef::Complex {
            targets: 2,
            steps: vec![step(0, vec![act(0)]), step(1, vec![act(1), act(0)])],
        }
    }

    /// `two_step_carry` on (puck0, goal) started at puck 2 m, goal 4 m, after the update
    /// that reaches the puck (now carrying: step 1).
    fn carrying(cfg: &AmafConfig) -> RunningAction {
        let t = ["puck0".to_string(), "goal".to_string()];
        let v = |puck: f64, goal: f64| distances(&[("puck0", puck), ("goal", goal)]);
        let mut ra = RunningAction::start(
            "carry",
            &two_step_carry(),
            &t,
            &v(2.0, 4.0),
            cfg,
            0,
            true,
            0,
        )
        .unwrap();
        ra.update(&v(0.3, 3.0), cfg, 1);
        assert_eq!(ra.step, 1, "the puck reached: carrying");
        ra
    }

    /// A step referencing the distance to target t (threshold 0.5) with `actions`.
    fn step(t: usize, actions: Vec<crate::action::WeightedDef>) -> StepDef {
        StepDef {
            references: vec![crate::action::RefDef {
                control: Control::Decrease,
                property: "distance".into(),
                target_index: t,
                weight: 1.0,
                relation: None,
            }],
            success_threshold: 0.5,
            precondition_threshold: 5.0,
            actions,
            keep_out: None,
        }
    }

    #[test]
    fn status_flow() {
        let cfg = {
            let mut c = AmafConfig::default();
            c.trials.failure_window_ticks = 5;
            c.trials.max_ticks = 100;
            c
        };
        let def = ActionDef::Basic {
            control: Control::Decrease,
            property: "angle".into(),
        };
        let t = vec!["puck0".to_string()];
        let mut ra =
            RunningAction::start("decrease_angle", &def, &t, &vals(1.0), &cfg, 0, true, 0).unwrap();
        assert_eq!(ra.status, SkillStatus::STARTING);
        assert_eq!(ra.update(&vals(0.8), &cfg, 1), SkillStatus::EXECUTION);
        assert!((ra.progress - (1.0 - 0.8) / (1.0 - 0.1)).abs() < 1e-9);
        assert_eq!(ra.update(&vals(0.05), &cfg, 2), SkillStatus::SUCCESS);
        assert_eq!(
            ra.update(&vals(0.9), &cfg, 3),
            SkillStatus::SUCCESS,
            "final status is kept"
        );
        // no improvement -> failure
        let mut rb =
            RunningAction::start("decrease_angle", &def, &t, &vals(1.0), &cfg, 0, true, 0).unwrap();
        for k in 1..=6 {
            rb.update(&vals(1.0), &cfg, k);
        }
        assert_eq!(rb.status, SkillStatus::FAILURE);
        // target not perceived -> failure
        let mut rc =
            RunningAction::start("decrease_angle", &def, &t, &vals(1.0), &cfg, 0, true, 0).unwrap();
        assert_eq!(rc.update(&BTreeMap::new(), &cfg, 1), SkillStatus::FAILURE);
        // errors at start
        assert!(matches!(
            RunningAction::start("decrease_angle", &def, &[], &vals(1.0), &cfg, 0, true, 0),
            Err(InterpretError::Targets { .. })
        ));
        assert!(matches!(
            RunningAction::start(
                "decrease_angle",
                &def,
                &["goal".to_string()],
                &vals(1.0),
                &cfg,
                0,
                true,
                0
            ),
            Err(InterpretError::Missing { .. })
        ));
    }

    /// A two-target carry (reach X = puck0, then carry it to Y = goal): losing the puck in
    /// the carry step goes back to "reach X" with `complex_steps.carried_target_lost`,
    /// not without.
    #[test]
    fn a_lost_carry_goes_back_to_reaching_the_puck() {
        let v = |puck: f64, goal: f64| distances(&[("puck0", puck), ("goal", goal)]);
        for (factor, want) in [(0.0, 1), (2.0, 0)] {
            let cfg = {
                let mut c = AmafConfig::default();
                c.trials.failure_window_ticks = 50;
                c.trials.max_ticks = 100;
                c.complex_steps.carried_target_lost =
                    (factor > 0.0).then_some(crate::config::CarryLost {
                        factor,
                        then: crate::config::AfterCarryLost::StepBack,
                    });
                c
            };
            let mut ra = carrying(&cfg);
            ra.update(&v(0.9, 2.5), &cfg, 2);
            assert_eq!(ra.step, 1, "0.9 is within 2 x the threshold 0.5");
            ra.update(&v(1.2, 2.5), &cfg, 3);
            assert_eq!(ra.step, want, "factor {factor}: the puck lost at 1.2");
            assert_eq!(ra.status, SkillStatus::EXECUTION);
        }
    }

    /// The distances of an approach carry's three targets (way, puck0, goal).
    fn way_puck_goal(way: f64, puck: f64, goal: f64) -> BTreeMap<(String, String), f64> {
        distances(&[("way", way), ("puck0", puck), ("goal", goal)])
    }

    /// An approach carry (reach Z = way, reach X = puck0, carry X to Y = goal), started and
    /// driven to its carry step.
    fn approach_carry_carrying(cfg: &AmafConfig) -> RunningAction {
        let def = ActionDef::Complex {
            targets: 3,
            steps: vec![
                step(0, vec![act(0)]),
                step(1, vec![act(1)]),
                step(2, vec![act(2), act(1)]),
            ],
        };
        let t = vec!["way".to_string(), "puck0".to_string(), "goal".to_string()];
        let v = way_puck_goal;
        let mut ra =
            RunningAction::start("ac", &def, &t, &v(2.0, 3.0, 4.0), cfg, 0, true, 0).unwrap();
        ra.update(&v(0.3, 0.6, 4.0), cfg, 1);
        assert_eq!(ra.step, 1, "the way reached");
        ra.update(&v(0.5, 0.3, 3.5), cfg, 2);
        assert_eq!(ra.step, 2, "the puck reached: carrying");
        assert_eq!(ra.status, SkillStatus::EXECUTION);
        ra
    }

    /// `complex_steps.carried_target_lost` with factor 2 and the given rule.
    fn lost_carry_config(restart: bool, fails: bool) -> AmafConfig {
        let mut c = AmafConfig::default();
        c.complex_steps.carried_target_lost = Some(CarryLost {
            factor: 2.0,
            then: if fails {
                AfterCarryLost::Fail
            } else if restart {
                AfterCarryLost::Restart
            } else {
                AfterCarryLost::StepBack
            },
        });
        c.trials.failure_window_ticks = 50;
        c.trials.max_ticks = 100;
        c
    }

    /// The approach carry: losing the puck goes back to reaching it, or with
    /// `then: restart` to the approach.
    #[test]
    fn a_lost_approach_carry_restarts_from_its_approach() {
        for (restart, want) in [(false, 1), (true, 0)] {
            let cfg = lost_carry_config(restart, false);
            let mut ra = approach_carry_carrying(&cfg);
            ra.update(&way_puck_goal(1.5, 1.2, 3.0), &cfg, 3);
            assert_eq!(ra.step, want, "restart {restart}: the puck lost at 1.2");
            assert_eq!(ra.status, SkillStatus::EXECUTION);
        }
    }

    /// The approach carry with `then: fail`: losing the puck ends it in FAILURE, and the
    /// final status is kept.
    #[test]
    fn a_lost_carry_fails_with_then_fail() {
        for restart in [false, true] {
            let cfg = lost_carry_config(restart, true);
            let mut ra = approach_carry_carrying(&cfg);
            ra.update(&way_puck_goal(0.5, 0.9, 3.4), &cfg, 3);
            assert_eq!(ra.status, SkillStatus::EXECUTION, "0.9 is within 2 x 0.5");
            ra.update(&way_puck_goal(1.5, 1.2, 3.0), &cfg, 4);
            assert_eq!(
                ra.status,
                SkillStatus::FAILURE,
                "restart {restart}: lost at 1.2"
            );
            assert_eq!(ra.step, 2, "no step back");
            ra.update(&way_puck_goal(0.3, 0.3, 3.0), &cfg, 5);
            assert_eq!(ra.status, SkillStatus::FAILURE, "a final status is kept");
        }
    }

    /// The same carry: with `complex_steps.carry_consumed` a jump of the carried puck in the last
    /// step (a delivered puck respawns) is SUCCESS, before the regress to "reach X"; a
    /// jump in the first step, a small move, or the rule off are not.
    #[test]
    fn a_carried_target_taken_away_in_the_last_step_is_success() {
        let def = two_step_carry();
        let v = |puck: f64, goal: f64| distances(&[("puck0", puck), ("goal", goal)]);
        let t = vec!["puck0".to_string(), "goal".to_string()];
        let run = |jump: f64, puck_after: f64| {
            let cfg = {
                let mut c = AmafConfig::default();
                c.trials.failure_window_ticks = 50;
                c.trials.max_ticks = 100;
                c.complex_steps.carried_target_lost = Some(crate::config::CarryLost {
                    factor: 2.0,
                    then: crate::config::AfterCarryLost::StepBack,
                });
                c.complex_steps.carry_consumed =
                    (jump > 0.0).then(|| crate::config::CarryConsumed {
                        jump,
                        ..Default::default()
                    });
                c
            };
            let mut ra = carrying(&cfg);
            ra.update(&v(0.35, 1.0), &cfg, 2);
            assert_eq!(ra.status, SkillStatus::EXECUTION);
            (ra.update(&v(puck_after, 1.0), &cfg, 3), ra.step)
        };
        assert_eq!(
            run(0.3, 2.0),
            (SkillStatus::SUCCESS, 1),
            "puck jumped 1.65 m"
        );
        assert_eq!(
            run(0.0, 2.0),
            (SkillStatus::EXECUTION, 0),
            "rule off: lost, back to reach X"
        );
        assert_eq!(
            run(0.3, 0.5),
            (SkillStatus::EXECUTION, 1),
            "moved 0.15 m only"
        );
        // a jump while reaching X (the first step) is no success
        let cfg = {
            let mut c = AmafConfig::default();
            c.complex_steps.carry_consumed = Some(crate::config::CarryConsumed {
                jump: 0.3,
                ..Default::default()
            });
            c
        };
        let mut ra =
            RunningAction::start("carry", &def, &t, &v(2.0, 4.0), &cfg, 0, true, 0).unwrap();
        ra.update(&v(1.8, 4.0), &cfg, 1);
        assert_eq!(ra.update(&v(3.5, 4.0), &cfg, 2), SkillStatus::EXECUTION);
        assert_eq!(ra.step, 0);
    }
}
