//! ACTION MANAGER (paper IV-F): creates basic actions (one per control and property) and
//! complex actions (its [`TemplateSet`] of declared
//! [`ComplexTemplate`](crate::template::ComplexTemplate)s, instantiated over the basic
//! actions learned so far), scores how interesting each is to train, and decides maturity
//! from the trial outcomes in the CENTRAL LOG.

use crate::action::ActionDef;
use crate::config::{AmafConfig, RankRate};
use crate::log::{CentralLog, KeyRegistry};
use crate::template::TemplateSet;
use eslas_msgs::SkillDefinition;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, VecDeque};

/// Trial statistics of an action on one target list.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TargetStats {
    /// Trials so far.
    pub trials: u64,
    /// Successes so far.
    pub successes: u64,
    /// Outcomes of the last `maturity.window_trials` trials.
    pub recent: VecDeque<bool>,
    /// Largest reference error seen at a trial start.
    pub max_initial_error: f64,
    /// Mature on this target list.
    pub mature: bool,
    /// Failed trials since the last success (for a complex action: only those with
    /// all its component basic actions mature); retirement, `ActionManager::interest`.
    #[serde(default)]
    pub failures_in_a_row: u64,
    /// Longest run of `failures_in_a_row` so far (diagnostics: how long failure runs of
    /// lists that still matured were, `examples/carry_eval`).
    #[serde(default)]
    pub longest_failure_run: u64,
    /// Times its maturity was withdrawn (`maturity.withdraw_below`).
    #[serde(default)]
    pub withdrawals: u64,
}

impl TargetStats {
    /// Success rate over the recent window (0 with no trials).
    pub fn recent_rate(&self) -> f64 {
        if self.recent.is_empty() {
            0.0
        } else {
            self.recent.iter().filter(|s| **s).count() as f64 / self.recent.len() as f64
        }
    }

    /// Success rate over all trials (0 with no trials).
    pub fn lifetime_rate(&self) -> f64 {
        self.successes as f64 / self.trials.max(1) as f64
    }

    /// The rate that ranks an unreliable list (`curriculum.unreliable_rank_rate`).
    pub fn rank_rate(&self, cfg: &AmafConfig) -> f64 {
        match cfg.curriculum.unreliable_rank_rate {
            RankRate::Recent => self.recent_rate(),
            RankRate::RecentOrLifetime => self.recent_rate().max(self.lifetime_rate()),
        }
    }
}

/// An action known to the ACTION MANAGER (a knowledge unit).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManagedAction {
    /// Id.
    pub id: String,
    /// Definition.
    pub def: ActionDef,
    /// Statistics per target list (targets joined by ",").
    pub stats: BTreeMap<String, TargetStats>,
    /// Mature: announced to the strategy layer.
    pub mature: bool,
    /// Score (ranking value): best recent success rate over its target lists.
    pub score: f64,
}

impl ManagedAction {
    /// Target lists on which the action is mature.
    pub fn mature_targets(&self) -> Vec<Vec<String>> {
        self.stats
            .iter()
            .filter(|(_, s)| s.mature)
            .map(|(k, _)| k.split(',').map(str::to_string).collect())
            .collect()
    }
}

/// The ACTION MANAGER.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ActionManager {
    /// Actions by id.
    pub actions: BTreeMap<String, ManagedAction>,
    /// The complex-action templates it instantiates ([`TemplateSet::standard`] by
    /// default; `AmafCore` sets those of `curriculum.complex_templates`). A declaration,
    /// not knowledge: not persisted (a deserialized manager has the standard set;
    /// [`ActionManager::set_templates`] replaces it).
    #[serde(skip)]
    templates: TemplateSet,
}

/// Maturity of a target list after its latest trials (IV-E.3, IV-F): it matures when at
/// least `min_trials` recent trials succeeded at `success_rate` or more; a mature list
/// loses its maturity when its success rate over a full window (`window_trials`) falls
/// below `withdraw_below` (the ACTION MANAGER's score of it falls: e.g. after a motor
/// fault), and matures again only at `success_rate` (hysteresis: no flapping at one
/// threshold). A withdrawal is counted in `withdrawals`.
fn maturity_after(s: &mut TargetStats, m: &crate::config::Maturity) -> bool {
    let rate = s.recent_rate();
    if !s.mature {
        return s.recent.len() >= m.min_trials && rate >= m.success_rate;
    }
    let withdrawn = m
        .withdraw_below
        .is_some_and(|w| s.recent.len() >= m.window_trials && rate < w);
    if withdrawn {
        s.withdrawals += 1;
    }
    !withdrawn
}

fn target_key(targets: &[String]) -> String {
    targets.join(",")
}

impl ActionManager {
    /// The complex-action templates, in the order they are instantiated.
    pub fn templates(&self) -> &TemplateSet {
        &self.templates
    }

    /// Replaces the complex-action templates. The complex actions created so far stay;
    /// from the next learning step on only `templates` create new ones.
    pub fn set_templates(&mut self, templates: TemplateSet) {
        self.templates = templates;
    }

    /// Creates the basic action <c, p> for every configured control and every perceived
    /// property not yet covered (IV-G: "each control can produce a basic action for each
    /// perceived property").
    pub fn create_basic(&mut self, cfg: &AmafConfig, reg: &KeyRegistry) {
        for k in 0..reg.len() {
            let Some((_, p)) = reg.key(k) else { continue };
            for c in &cfg.basic_actions.controls() {
                let id = ActionDef::basic_id(c, p);
                self.actions
                    .entry(id.clone())
                    .or_insert_with(|| ManagedAction {
                        id,
                        def: ActionDef::Basic {
                            control: *c,
                            property: p.to_string(),
                        },
                        stats: BTreeMap::new(),
                        mature: false,
                        score: 0.0,
                    });
            }
        }
    }

    /// The target lists an action can be trained on: every object perceiving the
    /// properties it needs (one-target actions).
    pub fn applicable_targets(&self, id: &str, reg: &KeyRegistry) -> Vec<Vec<String>> {
        let Some(a) = self.actions.get(id) else {
            return Vec::new();
        };
        let props: Vec<String> = match &a.def {
            ActionDef::Basic { property, .. } => vec![property.clone()],
            ActionDef::Complex { targets: 1, steps } => {
                let mut v: Vec<String> = Vec::new();
                for s in steps {
                    for p in s
                        .references
                        .iter()
                        .map(|r| &r.property)
                        .chain(s.actions.iter().map(|a| &a.property))
                    {
                        if !v.contains(p) {
                            v.push(p.clone());
                        }
                    }
                }
                v
            }
            ActionDef::Complex { .. } => {
                // multi-target actions are trained on the targets they were built for
                return a
                    .stats
                    .keys()
                    .map(|k| k.split(',').map(str::to_string).collect())
                    .collect();
            }
        };
        reg.objects()
            .into_iter()
            .filter(|o| props.iter().all(|p| reg.get(o, p).is_some()))
            .map(|o| vec![o])
            .collect()
    }

    /// How interesting it is to train `id` on `targets`: the ACTION MANAGER's score of a
    /// knowledge unit, "how interesting it is to execute that action during the training
    /// modality" (paper IV-F), ranked by the ACTION INTERPRETER for `train` (IV-H). High for
    /// untried (2) and unreliable (~1-2) actions, low for mature ones (0.1-0.4).
    ///
    /// Among the unreliable lists (not mature) the paper gives no order; here the one that
    /// succeeds more ranks higher (1 + 0.5 x its rank rate + 1 / (1 + trials), the rate of
    /// `curriculum.unreliable_rank_rate`: recent, or the larger of recent and lifetime): it
    /// is the closest to maturity, so a trial of it is the most likely to add a skill.
    /// The opposite order (failing lists first) lets lists that fail again and again take
    /// the training time from a list one success short of maturity
    /// (docs/lab/2026-12-15-cut-trials-immature-lists-first.md).
    ///
    /// Two factors where the paper is silent: a complex action whose component basic actions are
    /// not all mature on the targets it uses them on is scaled by
    /// `curriculum.complex_prerequisite_factor` (a curriculum: the basic actions get the training
    /// time first, since a complex action cannot succeed before its parts do); and a list whose
    /// last `curriculum.retirement.after_failures` (n) trials all failed (for a complex action:
    /// counted while its parts were mature) is *retired*, scaled by
    /// `curriculum.retirement.interest_factor` (f) once per n failures in a row (f^(run / n): a
    /// back-off), so that training goes to lists that can still mature instead of one that fails
    /// again and again with interest ~1 (the unreliable score even rises as a list keeps failing).
    /// A retired list is still chosen when nothing more interesting is left (at f = 0.1 after n
    /// failures it ranks with the mature lists, after 2n below them), and one success restores it.
    ///
    /// With `curriculum.complex_breadth_first` a complex list tried but never successful ranks at
    /// `untried_complex_interest / (1 + trials)`, below the untried complex lists, instead
    /// of the unreliable score (which puts a list that failed once, 1.5, above them).
    pub fn interest(&self, id: &str, targets: &[String], cfg: &AmafConfig) -> f64 {
        let Some(a) = self.actions.get(id) else {
            return 0.0;
        };
        let stats = a.stats.get(&target_key(targets));
        let untried = stats.is_none_or(|s| s.trials == 0);
        let base = match stats {
            _ if untried && matches!(a.def, ActionDef::Complex { .. }) => {
                cfg.curriculum.untried_complex_interest
            }
            None => 2.0,
            Some(s)
                if cfg.curriculum.complex_breadth_first
                    && s.successes == 0
                    && matches!(a.def, ActionDef::Complex { .. }) =>
            {
                cfg.curriculum.untried_complex_interest / (1.0 + s.trials as f64)
            }
            Some(s) if s.mature => 0.1 + 0.3 * (1.0 - s.recent_rate()),
            Some(s) => 1.0 + 0.5 * s.rank_rate(cfg) + 1.0 / (1.0 + s.trials as f64),
        };
        // retirement as a back-off: x factor per `curriculum.retirement.after_failures` failures in a row
        let retirement = cfg.curriculum.retirement.as_ref();
        let retirements = match (stats, retirement) {
            (Some(s), Some(r)) if r.after_failures > 0 => s.failures_in_a_row / r.after_failures,
            _ => 0,
        };
        let base = match retirement {
            Some(r) if retirements > 0 => {
                base * r
                    .interest_factor
                    .powi(i32::try_from(retirements).unwrap_or(i32::MAX))
            }
            _ => base,
        };
        if self.components_mature(&a.def, targets) {
            base
        } else {
            base * cfg.curriculum.complex_prerequisite_factor
        }
    }

    /// Whether every basic action a complex action's steps use (references and weighted
    /// actions) is mature on the target it is applied to (always true for a basic action).
    pub fn components_mature(&self, def: &ActionDef, targets: &[String]) -> bool {
        let ActionDef::Complex { steps, .. } = def else {
            return true;
        };
        steps.iter().all(|s| {
            s.uses().into_iter().all(|(c, p, t)| {
                let Some(target) = targets.get(t) else {
                    return false;
                };
                self.actions
                    .get(&ActionDef::basic_id(&c, p))
                    .and_then(|b| b.stats.get(target))
                    .is_some_and(|st| st.mature)
            })
        })
    }

    /// Reads the new trials from the log, updates statistics, maturity, complex actions
    /// and scores (a learning step). Returns true when the set of mature skills or their
    /// targets changed (a new SkillCatalog is due).
    pub fn learn(&mut self, log: &mut CentralLog, cfg: &AmafConfig) -> bool {
        let before = self.catalog_signature();
        while let Some(t) = log.trials.pop_front() {
            // a complex action's failure counts toward retirement only with mature parts
            let counts_failure = self
                .actions
                .get(&t.action_id)
                .is_some_and(|a| self.components_mature(&a.def, &t.targets));
            let Some(a) = self.actions.get_mut(&t.action_id) else {
                continue;
            };
            let s = a.stats.entry(target_key(&t.targets)).or_default();
            s.trials += 1;
            s.successes += u64::from(t.success);
            if t.success {
                s.failures_in_a_row = 0;
            } else if counts_failure {
                s.failures_in_a_row += 1;
                s.longest_failure_run = s.longest_failure_run.max(s.failures_in_a_row);
            }
            s.recent.push_back(t.success);
            while s.recent.len() > cfg.maturity.window_trials {
                s.recent.pop_front();
            }
            if t.initial_error.is_finite() {
                s.max_initial_error = s.max_initial_error.max(t.initial_error);
            }
        }
        for a in self.actions.values_mut() {
            for s in a.stats.values_mut() {
                s.mature = maturity_after(s, &cfg.maturity);
            }
            a.mature = a.stats.values().any(|s| s.mature);
            a.score = a
                .stats
                .values()
                .map(|s| s.recent_rate())
                .fold(0.0, f64::max);
        }
        self.create_complex(cfg);
        log.set_ranking(
            "actions",
            self.actions
                .values()
                .map(|a| (a.id.clone(), a.score))
                .collect(),
        );
        before != self.catalog_signature()
    }

    /// Creates the complex actions of every template (in order) that applies to the
    /// basic actions known so far: an action id not known yet is created from
    /// [`ComplexTemplate::instantiate`](crate::template::ComplexTemplate::instantiate); a multi-target one gets every target list it
    /// applies to (an empty [`TargetStats`], trained and matured on its own), with the
    /// definition of the first list it was created for.
    fn create_complex(&mut self, cfg: &AmafConfig) {
        let Self { actions, templates } = self;
        for template in templates.templates() {
            for inst in template.bind(actions) {
                let id = template.action_id(&inst);
                if !actions.contains_key(&id) {
                    let def = template.instantiate(&inst, cfg);
                    // a relation that finds no property to relate (e.g. no polar pair)
                    // leaves a step without references or actions: no action
                    if def.check(&id).is_err() {
                        continue;
                    }
                    actions.insert(
                        id.clone(),
                        ManagedAction {
                            id: id.clone(),
                            def,
                            stats: BTreeMap::new(),
                            mature: false,
                            score: 0.0,
                        },
                    );
                }
                if let (Some(a), Some(targets)) = (actions.get_mut(&id), &inst.targets) {
                    a.stats.entry(target_key(targets)).or_default();
                }
            }
        }
    }

    fn catalog_signature(&self) -> Vec<(String, Vec<Vec<String>>)> {
        self.actions
            .values()
            .filter(|a| a.mature)
            .map(|a| (a.id.clone(), a.mature_targets()))
            .collect()
    }

    /// Definitions of every mature action, for the SkillCatalog.
    pub fn catalog(&self) -> Vec<SkillDefinition> {
        self.actions
            .values()
            .filter(|a| a.mature)
            .map(|a| {
                // every target list it is mature on, concatenated (the strategy splits
                // them into `targets`-long lists, one action each)
                let defaults = a.mature_targets().into_iter().flatten().collect::<Vec<_>>();
                a.def.to_definition(&a.id, defaults, a.score)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::action::StepDef;
    use crate::log::TrialRecord;

    /// A configuration that matures an action after 2 of its last 3 trials succeeded
    /// (at least 2 trials), and an ACTION MANAGER with the basic actions of `angle` and
    /// `distance` on each of `objects`.
    fn two_of_three(objects: &[&str]) -> (AmafConfig, KeyRegistry, ActionManager) {
        let cfg = {
            let mut c = AmafConfig::default();
            c.maturity.min_trials = 2;
            c.maturity.window_trials = 3;
            c.maturity.success_rate = 0.5;
            c
        };
        let mut reg = KeyRegistry::default();
        for o in objects {
            reg.intern(o, "angle");
            reg.intern(o, "distance");
        }
        let mut am = ActionManager::default();
        am.create_basic(&cfg, &reg);
        (cfg, reg, am)
    }

    /// Logs one training trial of `id` on `target` with initial error `e`.
    fn trial(log: &mut CentralLog, id: &str, target: &str, ok: bool, e: f64) {
        trial_on(log, id, &[target.to_string()], ok, e)
    }

    /// Logs one training trial of `id` on the target list `targets` with initial error `e`.
    fn trial_on(log: &mut CentralLog, id: &str, targets: &[String], ok: bool, e: f64) {
        log.push_trial(TrialRecord {
            start_tick: 0,
            end_tick: 1,
            action_id: id.into(),
            targets: targets.to_vec(),
            success: ok,
            initial_error: e,
            training: true,
        })
    }

    /// Two unreliable lists whose last window of trials all failed: with `recent` they rank
    /// alike (the one with fewer trials first); with `recent_or_lifetime` the one that
    /// succeeded once, before its window, ranks first.
    #[test]
    fn a_list_that_succeeded_keeps_its_rank_with_the_lifetime_rate() {
        let mut cfg = AmafConfig::default();
        cfg.maturity.window_trials = 3;
        let mut reg = KeyRegistry::default();
        reg.intern("puck0", "angle");
        reg.intern("goal", "angle");
        let mut am = ActionManager::default();
        am.create_basic(&cfg, &reg);
        let mut log = CentralLog::new(10, 10);
        for ok in [true, false, false, false] {
            trial(&mut log, "decrease_angle", "puck0", ok, 1.0);
        }
        for _ in 0..3 {
            trial(&mut log, "decrease_angle", "goal", false, 1.0);
        }
        am.learn(&mut log, &cfg);
        let rank = |cfg: &AmafConfig| {
            (
                am.interest("decrease_angle", &["puck0".into()], cfg),
                am.interest("decrease_angle", &["goal".into()], cfg),
            )
        };
        let (puck, goal) = rank(&cfg);
        assert!(puck < goal, "recent: {puck} {goal}");
        cfg.curriculum.unreliable_rank_rate = RankRate::RecentOrLifetime;
        let (puck, goal) = rank(&cfg);
        assert!(
            (puck - (1.0 + 0.5 * 0.25 + 0.2)).abs() < 1e-12 && puck > goal,
            "{puck} {goal}"
        );
    }

    #[test]
    fn maturity_and_complex_creation() {
        let cfg = {
            let mut c = AmafConfig::default();
            c.maturity.min_trials = 4;
            c.maturity.window_trials = 5;
            c.maturity.success_rate = 0.75;
            c
        };
        let mut reg = KeyRegistry::default();
        reg.intern("puck0", "angle");
        reg.intern("puck0", "distance");
        reg.intern("goal", "angle");
        let mut am = ActionManager::default();
        am.create_basic(&cfg, &reg);
        assert!(
            am.actions.contains_key("decrease_angle")
                && am.actions.contains_key("decrease_distance")
        );
        assert_eq!(am.applicable_targets("decrease_angle", &reg).len(), 2);
        assert_eq!(
            am.applicable_targets("decrease_distance", &reg),
            vec![vec!["puck0".to_string()]]
        );
        assert_eq!(am.interest("decrease_angle", &["puck0".into()], &cfg), 2.0);
        let mut log = CentralLog::new(10, 10);
        for ok in [true, false, true, true] {
            trial(&mut log, "decrease_angle", "puck0", ok, 1.0);
        }
        assert!(am.learn(&mut log, &cfg), "decrease_angle matured");
        assert!(am.actions["decrease_angle"].mature);
        assert!(am.interest("decrease_angle", &["puck0".into()], &cfg) < 0.5);
        for _ in 0..4 {
            trial(&mut log, "decrease_distance", "puck0", true, 3.0);
        }
        assert!(am.learn(&mut log, &cfg));
        let cat = am.catalog();
        assert_eq!(cat.len(), 2);
        assert!(am
            .actions
            .contains_key("decrease_angle_then_decrease_distance"));
        let c = &am.actions["decrease_angle_then_decrease_distance"].def;
        if let ActionDef::Complex { steps, .. } = c {
            assert_eq!(steps.len(), 2);
            assert_eq!(steps[1].precondition_threshold, 3.0);
        } else {
            panic!("not complex");
        }
        // nothing new: no catalog change
        assert!(!am.learn(&mut log, &cfg));
    }

    #[test]
    fn complex_actions_wait_for_their_components() {
        let (cfg, _, mut am) = two_of_three(&["puck0", "goal"]);
        let cfg = {
            let mut c = cfg;
            c.curriculum.complex_prerequisite_factor = 0.2;
            c
        };
        let mut log = CentralLog::new(10, 10);
        let trial = |log: &mut CentralLog, id: &str, target: &str, ok: bool| {
            trial(log, id, target, ok, 2.0)
        };
        for _ in 0..2 {
            trial(&mut log, "decrease_angle", "puck0", true);
            trial(&mut log, "decrease_distance", "puck0", true);
        }
        trial(&mut log, "decrease_angle", "goal", false);
        trial(&mut log, "decrease_distance", "goal", false);
        am.learn(&mut log, &cfg);
        let carry = "carry[decrease_angle+decrease_distance]";
        let then = "decrease_angle_then_decrease_distance";
        let (pg, gp) = (
            ["puck0".to_string(), "goal".to_string()],
            ["goal".to_string()],
        );
        // the carry uses P on goal, not mature yet: scaled, below the unreliable basics
        let basic_goal = am.interest("decrease_angle", &gp, &cfg);
        assert!(!am.components_mature(&am.actions[carry].def, &pg));
        assert!((am.interest(carry, &pg, &cfg) - 2.0 * 0.2).abs() < 1e-12);
        assert!(am.interest(carry, &pg, &cfg) < basic_goal);
        // the one-target complex action on puck0 has mature parts, on goal not
        assert!((am.interest(then, &["puck0".to_string()], &cfg) - 2.0).abs() < 1e-12);
        assert!(am.interest(then, &gp, &cfg) < basic_goal);
        // factor 1: no curriculum
        let flat = {
            let mut c = cfg.clone();
            c.curriculum.complex_prerequisite_factor = 1.0;
            c
        };
        assert_eq!(am.interest(carry, &pg, &flat), 2.0);
        // goal matures: no scaling any more
        for _ in 0..3 {
            trial(&mut log, "decrease_angle", "goal", true);
            trial(&mut log, "decrease_distance", "goal", true);
        }
        am.learn(&mut log, &cfg);
        assert!(am.components_mature(&am.actions[carry].def, &pg));
        assert!((am.interest(carry, &pg, &cfg) - 2.0).abs() < 1e-12);
        assert!(am.components_mature(&am.actions["decrease_angle"].def, &gp));
        // an untried complex list can rank below the untried basic ones
        let low = {
            let mut c = cfg.clone();
            c.curriculum.untried_complex_interest = 1.2;
            c
        };
        assert!((am.interest(carry, &pg, &low) - 1.2).abs() < 1e-12);
        assert_eq!(am.interest("decrease_angle", &["robot".into()], &low), 2.0);
    }

    /// `curriculum.complex_breadth_first`: a complex list that has only failed ranks below the
    /// untried ones (untried / (1 + trials)); one success gives it the unreliable score.
    #[test]
    fn complex_lists_breadth_first() {
        let (cfg, _, mut am) = two_of_three(&["puck0", "goal"]);
        let depth = {
            let mut c = cfg;
            c.curriculum.untried_complex_interest = 1.2;
            c.curriculum.retirement = None;
            c
        };
        let breadth = {
            let mut c = depth.clone();
            c.curriculum.complex_breadth_first = true;
            c
        };
        let mut log = CentralLog::new(10, 10);
        for t in ["puck0", "goal"] {
            for _ in 0..2 {
                trial(&mut log, "decrease_angle", t, true, 2.0);
                trial(&mut log, "decrease_distance", t, true, 2.0);
            }
        }
        am.learn(&mut log, &depth);
        let carry = "carry[decrease_angle+decrease_distance]";
        let pg = ["puck0".to_string(), "goal".to_string()];
        assert!(am.components_mature(&am.actions[carry].def, &pg));
        let carry_trial = |log: &mut CentralLog, ok: bool| trial_on(log, carry, &pg, ok, 2.0);
        assert!((am.interest(carry, &pg, &breadth) - 1.2).abs() < 1e-12);
        carry_trial(&mut log, false);
        am.learn(&mut log, &depth);
        // depth-first: a failed list (1 + 0 + 1/2) above an untried one (1.2)
        assert!((am.interest(carry, &pg, &depth) - 1.5).abs() < 1e-12);
        // breadth-first: below it, and lower with every failure
        assert!((am.interest(carry, &pg, &breadth) - 0.6).abs() < 1e-12);
        carry_trial(&mut log, false);
        am.learn(&mut log, &depth);
        assert!((am.interest(carry, &pg, &breadth) - 0.4).abs() < 1e-12);
        // a success: the unreliable score of both orders
        carry_trial(&mut log, true);
        am.learn(&mut log, &depth);
        let unreliable = am.interest(carry, &pg, &depth);
        assert!(unreliable > 1.0, "{unreliable}");
        assert_eq!(am.interest(carry, &pg, &breadth), unreliable);
        // basic lists are not affected
        trial(&mut log, "decrease_angle", "goal", false, 2.0);
        am.learn(&mut log, &depth);
        let r = ["goal".to_string()];
        assert_eq!(
            am.interest("decrease_angle", &r, &breadth),
            am.interest("decrease_angle", &r, &depth)
        );
    }

    #[test]
    fn lists_that_keep_failing_are_retired() {
        let (cfg, _, mut am) = two_of_three(&["puck0", "goal"]);
        let cfg = {
            let mut c = cfg;
            c.maturity.min_trials = 5;
            c.maturity.window_trials = 10;
            c.maturity.success_rate = 0.8;
            c.curriculum.retirement = Some(crate::config::Retirement {
                after_failures: 3,
                interest_factor: 0.1,
            });
            c
        };
        let mut log = CentralLog::new(10, 10);
        let (p, g) = (["puck0".to_string()], ["goal".to_string()]);
        let angle = "decrease_angle";
        // two failures: unreliable, interest still above 1 (below a list that succeeds)
        for _ in 0..2 {
            trial(&mut log, angle, "goal", false, 2.0);
            trial(&mut log, angle, "puck0", true, 2.0);
        }
        am.learn(&mut log, &cfg);
        let two = am.interest(angle, &g, &cfg);
        assert!((two - (1.0 + 1.0 / 3.0)).abs() < 1e-12, "{two}");
        // the third failure in a row retires goal; puck0, succeeding, keeps its interest
        trial(&mut log, angle, "goal", false, 2.0);
        trial(&mut log, angle, "puck0", true, 2.0);
        am.learn(&mut log, &cfg);
        assert_eq!(am.actions[angle].stats["goal"].failures_in_a_row, 3);
        let retired = am.interest(angle, &g, &cfg);
        assert!(
            (retired - 0.1 * (1.0 + 1.0 / 4.0)).abs() < 1e-12,
            "{retired}"
        );
        let ok = am.interest(angle, &p, &cfg);
        assert!((ok - (1.0 + 0.5 + 1.0 / 4.0)).abs() < 1e-12, "{ok}");
        assert!(two < ok, "a list that succeeds ranks above one that fails");
        assert!(retired < ok);
        // 0 = never retire: the old rule
        let off = {
            let mut c = cfg.clone();
            c.curriculum.retirement = None;
            c
        };
        assert!((am.interest(angle, &g, &off) - (1.0 + 1.0 / 4.0)).abs() < 1e-12);
        // back-off: three more failures scale it once more
        for _ in 0..3 {
            trial(&mut log, angle, "goal", false, 2.0);
        }
        am.learn(&mut log, &cfg);
        let twice = am.interest(angle, &g, &cfg);
        assert!((twice - 0.01 * (1.0 + 1.0 / 7.0)).abs() < 1e-12, "{twice}");
        // one success restores the list
        trial(&mut log, angle, "goal", true, 2.0);
        am.learn(&mut log, &cfg);
        let st = &am.actions[angle].stats["goal"];
        assert_eq!((st.failures_in_a_row, st.longest_failure_run), (0, 6));
        assert!(am.interest(angle, &g, &cfg) > 0.5);
        // a complex action's failures count only once its parts are mature: the
        // carry on (puck0, goal) uses P on goal, not mature
        for _ in 0..5 {
            trial(&mut log, "decrease_distance", "puck0", true, 2.0);
        }
        trial(&mut log, angle, "puck0", true, 2.0);
        trial(&mut log, angle, "puck0", true, 2.0);
        trial(&mut log, "decrease_distance", "goal", false, 2.0);
        am.learn(&mut log, &cfg);
        assert!(am.actions[angle].stats["puck0"].mature);
        let carry = "carry[decrease_angle+decrease_distance]";
        assert!(
            am.actions.contains_key(carry),
            "P mature on puck0, tried on goal"
        );
        let pg = ["puck0".to_string(), "goal".to_string()];
        assert!(!am.components_mature(&am.actions[carry].def, &pg));
        let carry_trial = |log: &mut CentralLog| trial_on(log, carry, &pg, false, 2.0);
        for _ in 0..4 {
            carry_trial(&mut log);
        }
        am.learn(&mut log, &cfg);
        assert_eq!(am.actions[carry].stats["puck0,goal"].failures_in_a_row, 0);
        // P matures on goal: from now on the carry's failures count and retire it
        for _ in 0..10 {
            trial(&mut log, angle, "goal", true, 2.0);
            trial(&mut log, "decrease_distance", "goal", true, 2.0);
        }
        am.learn(&mut log, &cfg);
        assert!(am.components_mature(&am.actions[carry].def, &pg));
        let fresh = am.interest(carry, &pg, &cfg);
        for _ in 0..3 {
            carry_trial(&mut log);
        }
        am.learn(&mut log, &cfg);
        assert_eq!(am.actions[carry].stats["puck0,goal"].failures_in_a_row, 3);
        let retired = am.interest(carry, &pg, &cfg);
        assert!(retired < 0.2 * fresh, "{retired} vs {fresh}");
    }

    /// A mature list whose success rate over a full window falls below
    /// `maturity.withdraw_below` loses maturity (the catalog changes) and matures again
    /// only at `maturity.success_rate`.
    #[test]
    fn maturity_is_withdrawn_when_the_success_rate_falls() {
        let (cfg, _, mut am) = two_of_three(&["puck0"]);
        let cfg = {
            let mut c = cfg;
            c.maturity.min_trials = 4;
            c.maturity.window_trials = 4;
            c.maturity.success_rate = 0.75;
            c.maturity.withdraw_below = Some(0.5);
            c
        };
        let mut log = CentralLog::new(10, 10);
        let angle = "decrease_angle";
        let run = |am: &mut ActionManager, log: &mut CentralLog, oks: &[bool]| {
            for ok in oks {
                trial(log, angle, "puck0", *ok, 1.0);
            }
            am.learn(log, &cfg)
        };
        assert!(run(&mut am, &mut log, &[true; 4]), "matures");
        assert_eq!(am.catalog().len(), 1);
        // 2 of 4: not below 0.5, still mature (hysteresis band)
        assert!(!run(&mut am, &mut log, &[false, false]));
        assert!(am.actions[angle].mature);
        // 1 of 4: below, withdrawn, the catalog changes
        assert!(run(&mut am, &mut log, &[false]));
        let st = &am.actions[angle].stats["puck0"];
        assert!(!st.mature && !am.actions[angle].mature);
        assert_eq!(st.withdrawals, 1);
        assert!(am.catalog().is_empty());
        // 1 of 4, 2 of 4: not again; 3 of 4 (0.75): mature again
        assert!(!run(&mut am, &mut log, &[true]));
        assert!(!run(&mut am, &mut log, &[true]));
        assert!(run(&mut am, &mut log, &[true]), "3 of 4 again: mature");
        // off: never withdrawn
        let off = {
            let mut c = cfg.clone();
            c.maturity.withdraw_below = None;
            c
        };
        for _ in 0..4 {
            trial(&mut log, angle, "puck0", false, 1.0);
        }
        assert!(!am.learn(&mut log, &off));
        assert!(am.actions[angle].mature);
    }

    /// The templates are the manager's value: without them no complex action is created,
    /// and a fourth, declared as data, is instantiated as the standard three are.
    #[test]
    fn a_declared_template_is_instantiated() {
        use crate::action::{CoefficientFn, RefDef, Shape, WeightedDef};
        use crate::control::Control;
        use crate::template::{
            Binding, ComplexTemplate, IdPattern, ReferenceTemplate, Scalar, SlotRequirement,
            StepTemplate, WeightedTemplate,
        };
        let trials = || {
            let mut log = CentralLog::new(10, 10);
            for o in ["a", "b"] {
                for _ in 0..2 {
                    trial(&mut log, "decrease_angle", o, true, 3.0);
                    trial(&mut log, "decrease_distance", o, true, 5.0);
                }
            }
            log
        };
        let (cfg, _, mut none) = two_of_three(&["a", "b"]);
        none.set_templates(TemplateSet::new(vec![]).expect("empty set"));
        none.learn(&mut trials(), &cfg);
        assert!(none
            .actions
            .values()
            .all(|a| matches!(a.def, ActionDef::Basic { .. })));
        // "visit": reach X, then reach Y fading X out, P mature on both
        let fade_out = CoefficientFn {
            shape: Shape::Smoothstep,
            scale: -1.0,
            start: 1.0,
        };
        let visit = ComplexTemplate {
            name: "visit".into(),
            binding: Binding::SharedSet {
                slots: vec![SlotRequirement::Mature, SlotRequirement::Mature],
                min_basics: 2,
            },
            id: IdPattern {
                prefix: "visit<".into(),
                separator: "&".into(),
                suffix: ">".into(),
            },
            steps: (0..2)
                .map(|slot| StepTemplate {
                    references: vec![ReferenceTemplate {
                        component: 0,
                        slot,
                        weight: Scalar::Value(0.5),
                        angular_weight: None,
                        relation: None,
                    }],
                    threshold_factor: None,
                    actions: [(slot, CoefficientFn::constant(1.0)), (0, fade_out)][..=slot]
                        .iter()
                        .map(|&(slot, coefficient)| WeightedTemplate {
                            component: 0,
                            slot,
                            coefficient,
                            relation: None,
                        })
                        .collect(),
                    keep_out: None,
                })
                .collect(),
        };
        let (_, _, mut am) = two_of_three(&["a", "b"]);
        let mut set = am.templates().clone();
        set.push(visit).expect("a valid declaration");
        am.set_templates(set);
        am.learn(&mut trials(), &cfg);
        let id = "visit<decrease_angle&decrease_distance>";
        let a = &am.actions[id];
        assert_eq!(a.stats.keys().collect::<Vec<_>>(), ["a,b", "b,a"]);
        let d = Control::Decrease;
        let refs = |t: usize| {
            ["angle", "distance"]
                .map(|p| RefDef {
                    control: d,
                    property: p.into(),
                    target_index: t,
                    weight: 0.5,
                    relation: None,
                })
                .to_vec()
        };
        let acts = |t: usize, cf: CoefficientFn| {
            ["angle", "distance"].map(|p| WeightedDef {
                control: d,
                property: p.into(),
                target_index: t,
                coefficient: cf,
                relation: None,
            })
        };
        let t_r = cfg.success_threshold("angle") + cfg.success_threshold("distance");
        let expected = ActionDef::Complex {
            targets: 2,
            steps: vec![
                StepDef {
                    references: refs(0),
                    success_threshold: t_r,
                    precondition_threshold: 8.0,
                    actions: acts(0, CoefficientFn::constant(1.0)).to_vec(),
                    keep_out: None,
                },
                StepDef {
                    references: refs(1),
                    success_threshold: t_r,
                    precondition_threshold: 8.0,
                    actions: [acts(1, CoefficientFn::constant(1.0)), acts(0, fade_out)].concat(),
                    keep_out: None,
                },
            ],
        };
        assert_eq!(a.def, expected);
        assert!(a.def.check(id).is_ok());
        // the standard three are still created next to it
        for standard in [
            "carry[decrease_angle+decrease_distance]",
            "approach_carry[decrease_angle+decrease_distance]",
            "decrease_angle_then_decrease_distance",
        ] {
            assert_eq!(
                am.actions.contains_key(standard),
                standard != "approach_carry[decrease_angle+decrease_distance]",
                "{standard}: two objects, no approach carry"
            );
        }
    }

    #[test]
    fn carry_is_created_across_objects() {
        let (cfg, reg, mut am) = two_of_three(&["puck0", "goal"]);
        let mut log = CentralLog::new(10, 10);
        // both basics mature on puck0; on goal only tried (not mature)
        for _ in 0..2 {
            trial(&mut log, "decrease_angle", "puck0", true, 3.0);
            trial(&mut log, "decrease_distance", "puck0", true, 5.0);
        }
        trial(&mut log, "decrease_angle", "goal", false, 2.0);
        trial(&mut log, "decrease_distance", "goal", false, 4.0);
        am.learn(&mut log, &cfg);
        let id = "carry[decrease_angle+decrease_distance]";
        let a = &am.actions[id];
        assert_eq!(
            a.stats.keys().collect::<Vec<_>>(),
            ["puck0,goal"],
            "only X = puck0, where P is mature"
        );
        assert_eq!(
            am.applicable_targets(id, &reg),
            vec![vec!["puck0".to_string(), "goal".to_string()]]
        );
        let ActionDef::Complex { targets, steps } = &a.def else {
            panic!("not complex");
        };
        assert_eq!(*targets, 2);
        assert!(a.def.check(id).is_ok());
        let t = cfg.success_threshold("angle") + cfg.success_threshold("distance");
        assert!((steps[0].success_threshold - t).abs() < 1e-12);
        assert_eq!(steps[0].precondition_threshold, 8.0);
        assert!(steps[0].references.iter().all(|r| r.target_index == 0));
        // step 2: reference on Y, actions on Y and X
        assert!(steps[1].references.iter().all(|r| r.target_index == 1));
        assert_eq!(steps[1].precondition_threshold, 6.0);
        assert_eq!(steps[1].actions.len(), 4);
        // goal matures too: the reverse list is added to the same action
        for _ in 0..3 {
            trial(&mut log, "decrease_angle", "goal", true, 2.0);
            trial(&mut log, "decrease_distance", "goal", true, 4.0);
        }
        am.learn(&mut log, &cfg);
        assert_eq!(am.actions[id].stats.len(), 2);
        // a carry matured on one list is announced with it as its default targets
        am.actions
            .get_mut(id)
            .unwrap()
            .stats
            .get_mut("puck0,goal")
            .unwrap()
            .recent = [true, true, true].into_iter().collect();
        am.learn(&mut log, &cfg);
        let cat = am.catalog();
        let d = cat.iter().find(|d| d.id == id).expect("in the catalog");
        assert_eq!(d.targets, 2);
        assert_eq!(d.default_targets, ["puck0", "goal"]);
    }

    #[test]
    fn approach_carry_has_three_targets_and_steps() {
        let (cfg, reg, mut am) = two_of_three(&["puck0", "goal", "puck0_approach"]);
        let trials = || {
            let mut log = CentralLog::new(10, 10);
            // P mature on puck0 and on the approach point, only tried on the goal
            for _ in 0..2 {
                for o in ["puck0", "puck0_approach"] {
                    trial(&mut log, "decrease_angle", o, true, 3.0);
                    trial(&mut log, "decrease_distance", o, true, 5.0);
                }
            }
            trial(&mut log, "decrease_angle", "goal", false, 2.0);
            trial(&mut log, "decrease_distance", "goal", false, 4.0);
            log
        };
        am.learn(&mut trials(), &cfg);
        let id = "approach_carry[decrease_angle+decrease_distance]";
        let a = &am.actions[id];
        assert_eq!(
            a.stats.keys().collect::<Vec<_>>(),
            ["puck0,puck0_approach,goal", "puck0_approach,puck0,goal"],
            "Z and X mature, Y tried"
        );
        assert!(a.def.check(id).is_ok());
        let ActionDef::Complex { targets, steps } = &a.def else {
            panic!("not complex");
        };
        assert_eq!((*targets, steps.len()), (3, 3));
        let t = cfg.success_threshold("angle") + cfg.success_threshold("distance");
        for (i, st) in steps.iter().enumerate() {
            assert!(st.references.iter().all(|r| r.target_index == i));
            assert!((st.success_threshold - t).abs() < 1e-12);
        }
        assert_eq!(steps[0].precondition_threshold, 8.0);
        assert_eq!(steps[2].precondition_threshold, 6.0);
        // step 3 keeps X (target 1) while going to Y (target 2)
        let mut on: Vec<usize> = steps[2].actions.iter().map(|w| w.target_index).collect();
        on.sort_unstable();
        assert_eq!(on, [1, 1, 2, 2]);
        assert!(steps[0].actions.iter().all(|w| w.target_index == 0));
        assert!(steps[1].actions.iter().all(|w| w.target_index == 1));
        assert_eq!(
            am.applicable_targets(id, &reg).len(),
            2,
            "trained on the lists it was built for"
        );
        // the steps of the same approach carry built with `c`
        let steps_with = |c: &AmafConfig| {
            let (_, _, mut m) = two_of_three(&["puck0", "goal", "puck0_approach"]);
            m.learn(&mut trials(), c);
            match &m.actions[id].def {
                ActionDef::Complex { steps, .. } => steps.clone(),
                _ => panic!("not complex"),
            }
        };
        // a wider first step (`complex_steps.approach_threshold_factor`), the other steps unchanged
        let s3 = steps_with(&{
            let mut c = cfg.clone();
            c.complex_steps.approach_threshold_factor = 3.0;
            c
        });
        assert!((s3[0].success_threshold - 3.0 * t).abs() < 1e-12);
        assert_eq!(s3[0].precondition_threshold, 8.0);
        assert!((s3[1].success_threshold - t).abs() < 1e-12);
        assert!((s3[2].success_threshold - t).abs() < 1e-12);
        // a wider second step (`complex_steps.reach_threshold_factor`), the other steps unchanged
        let s2 = steps_with(&{
            let mut c = cfg.clone();
            c.complex_steps.reach_threshold_factor = 2.0;
            c
        });
        assert!((s2[0].success_threshold - t).abs() < 1e-12);
        assert!((s2[1].success_threshold - 2.0 * t).abs() < 1e-12);
        assert!(s2[1].precondition_threshold > s2[1].success_threshold);
        assert!((s2[2].success_threshold - t).abs() < 1e-12);
        // the second step's angle reference at `complex_steps.reach_angle_weight`, the others at 1
        let sw = steps_with(&{
            let mut c = cfg.clone();
            c.complex_steps.reach_angle_weight = 0.25;
            c
        });
        let w = |st: &StepDef, p: &str| {
            st.references
                .iter()
                .find(|r| r.property == p)
                .map(|r| r.weight)
        };
        assert_eq!(w(&sw[1], "angle"), Some(0.25));
        assert_eq!(w(&sw[1], "distance"), Some(1.0));
        assert_eq!(w(&sw[0], "angle"), Some(1.0));
        assert_eq!(w(&sw[2], "angle"), Some(1.0));
    }
}
