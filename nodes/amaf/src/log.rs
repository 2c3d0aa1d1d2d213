//! The CENTRAL LOG SYSTEM (paper IV-E, Fig. 11): logs of everything the performing modules
//! did (transitions, decisions, trials) and the rankings <id, score> of the learning
//! modules' knowledge units. Learning modules read it at their own pace.

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, VecDeque};

/// Index of a perceived property <object id, property id> in the [`KeyRegistry`].
pub type KeyId = usize;

/// Every <object, property> pair AMAF has perceived, in order of first appearance.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyRegistry {
    keys: Vec<(String, String)>,
    #[serde(skip)]
    index: BTreeMap<(String, String), KeyId>,
}

impl KeyRegistry {
    /// The id of <object, property>, registering it when new.
    pub fn intern(&mut self, object: &str, property: &str) -> KeyId {
        if self.index.len() != self.keys.len() {
            self.rebuild();
        }
        let k = (object.to_string(), property.to_string());
        if let Some(i) = self.index.get(&k) {
            return *i;
        }
        self.keys.push(k.clone());
        self.index.insert(k, self.keys.len() - 1);
        self.keys.len() - 1
    }

    /// The id of <object, property> if known.
    pub fn get(&self, object: &str, property: &str) -> Option<KeyId> {
        if self.index.len() == self.keys.len() {
            self.index
                .get(&(object.to_string(), property.to_string()))
                .copied()
        } else {
            self.keys
                .iter()
                .position(|(o, p)| o == object && p == property)
        }
    }

    /// Rebuilds the lookup index (after deserialisation).
    pub fn rebuild(&mut self) {
        self.index = self
            .keys
            .iter()
            .cloned()
            .enumerate()
            .map(|(i, k)| (k, i))
            .collect();
    }

    /// <object, property> of an id.
    pub fn key(&self, id: KeyId) -> Option<(&str, &str)> {
        self.keys.get(id).map(|(o, p)| (o.as_str(), p.as_str()))
    }

    /// `object.property` of an id (`#id` for an unknown one), as model ids and logs name it.
    pub fn name(&self, id: KeyId) -> String {
        self.key(id)
            .map(|(o, p)| format!("{o}.{p}"))
            .unwrap_or_else(|| format!("#{id}"))
    }

    /// Number of keys.
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    /// Whether no key is registered.
    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// All keys of `object`.
    pub fn keys_of(&self, object: &str) -> Vec<KeyId> {
        self.keys
            .iter()
            .enumerate()
            .filter(|(_, (o, _))| o == object)
            .map(|(i, _)| i)
            .collect()
    }

    /// Distinct object ids, in order of appearance.
    pub fn objects(&self) -> Vec<String> {
        let mut v: Vec<String> = Vec::new();
        for (o, _) in &self.keys {
            if !v.contains(o) {
                v.push(o.clone());
            }
        }
        v
    }
}

/// One low-level interaction: the values before, the output, the values at the next tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// Tick of `before`.
    pub tick: u64,
    /// Values by [`KeyId`] (None = not perceived).
    pub before: Vec<Option<f64>>,
    /// The output M sent.
    pub output: Vec<f64>,
    /// Values at tick + 1.
    pub after: Vec<Option<f64>>,
}

/// One ERROR MINIMIZER decision for a step of an action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// Tick.
    pub tick: u64,
    /// The behaviour model it trains (action, step, targets, input properties).
    pub behavior_key: crate::behavior::BehaviorKey,
    /// The behaviour model's inputs (values of the targets' properties).
    pub inputs: Vec<f64>,
    /// The output chosen.
    pub output: Vec<f64>,
    /// Whether a full search was run (false: served by the behaviour model).
    pub full_search: bool,
    /// Predicted error of the behaviour model's proposal, when one was evaluated.
    pub behavior_error: Option<f64>,
    /// Predicted error of the chosen output.
    pub best_error: f64,
    /// The step error at the decision's perception (before acting).
    pub current_error: f64,
}

/// One execution of an action (a trial), from start to success or failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// Start tick.
    pub start_tick: u64,
    /// End tick.
    pub end_tick: u64,
    /// Action id.
    pub action_id: String,
    /// Target objects.
    pub targets: Vec<String>,
    /// Success (else failure).
    pub success: bool,
    /// Reference error of the first step at the start.
    pub initial_error: f64,
    /// Training (AMAF chose) or execution (the strategy chose).
    pub training: bool,
}

/// The CENTRAL LOG SYSTEM.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CentralLog {
    /// Recent transitions (bounded).
    pub transitions: VecDeque<Transition>,
    /// Recent decisions (bounded).
    pub decisions: VecDeque<Decision>,
    /// Trials not yet read by the ACTION MANAGER.
    pub trials: VecDeque<TrialRecord>,
    /// Rankings <id, score> per module, highest first.
    pub rankings: BTreeMap<String, Vec<(String, f64)>>,
    /// Bound of `transitions`.
    pub transition_window: usize,
    /// Bound of `decisions`.
    pub decision_window: usize,
}

impl CentralLog {
    /// An empty log with bounds.
    pub fn new(transition_window: usize, decision_window: usize) -> Self {
        Self {
            transition_window,
            decision_window,
            ..Default::default()
        }
    }

    /// Appends a transition.
    pub fn push_transition(&mut self, t: Transition) {
        self.transitions.push_back(t);
        while self.transitions.len() > self.transition_window {
            self.transitions.pop_front();
        }
    }

    /// Appends a decision.
    pub fn push_decision(&mut self, d: Decision) {
        self.decisions.push_back(d);
        while self.decisions.len() > self.decision_window {
            self.decisions.pop_front();
        }
    }

    /// Appends a trial.
    pub fn push_trial(&mut self, t: TrialRecord) {
        self.trials.push_back(t);
    }

    /// Publishes a module's ranking, sorted by score (highest first, ties by id).
    pub fn set_ranking(&mut self, module: &str, mut ranking: Vec<(String, f64)>) {
        ranking.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        self.rankings.insert(module.to_string(), ranking);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn registry_and_bounds() {
        let mut r = KeyRegistry::default();
        assert_eq!(r.intern("puck0", "angle"), 0);
        assert_eq!(r.intern("goal", "angle"), 1);
        assert_eq!(r.intern("puck0", "angle"), 0);
        assert_eq!(r.keys_of("puck0"), vec![0]);
        assert_eq!(r.objects(), vec!["puck0".to_string(), "goal".to_string()]);
        let json = serde_json::to_string(&r).unwrap();
        let r2: KeyRegistry = serde_json::from_str(&json).unwrap();
        assert_eq!(r2.get("goal", "angle"), Some(1));
        let mut log = CentralLog::new(2, 2);
        for t in 0..5 {
            log.push_transition(Transition {
                tick: t,
                before: vec![],
                output: vec![],
                after: vec![],
            });
        }
        assert_eq!(log.transitions.len(), 2);
        assert_eq!(log.transitions[0].tick, 3);
        log.set_ranking("m", vec![("a".into(), 0.1), ("b".into(), 0.9)]);
        assert_eq!(log.rankings["m"][0].0, "b");
    }
}
