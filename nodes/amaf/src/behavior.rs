//! BEHAVIOR MODEL MANAGER and BEHAVIOR EXECUTOR (paper IV-F): behaviour models <P, M, f>,
//! a direct mapping from the target objects' perceived properties to the output, learned
//! per action step from the ERROR MINIMIZER's decisions in the CENTRAL LOG. The executor's
//! proposal seeds the search; once a model is trusted it replaces the search (validated by
//! a full search every few decisions).

use crate::config::AmafConfig;
use crate::log::CentralLog;
use crate::prediction::fit_and_score;
use crate::regress::Regressor;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What a behaviour model maps for (IV-F): one step of an action on given targets, from
/// the perceived properties P of those targets. Saved (in the knowledge file and the
/// CENTRAL LOG) as the text `action#step@target,target|property,property`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(into = "String", try_from = "String")]
pub struct BehaviorKey {
    /// The action's id.
    pub action_id: String,
    /// The step of the action (0-based).
    pub step: usize,
    /// The action's target objects.
    pub targets: Vec<String>,
    /// The input properties P, in input order (the targets' perceived properties).
    pub inputs: Vec<String>,
}

impl std::fmt::Display for BehaviorKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}#{}@{}|{}",
            self.action_id,
            self.step,
            self.targets.join(","),
            self.inputs.join(",")
        )
    }
}

impl From<BehaviorKey> for String {
    fn from(k: BehaviorKey) -> String {
        k.to_string()
    }
}

/// A saved behaviour key that is not `action#step@targets|properties`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("behaviour key `{0}` is not `action#step@targets|properties`")]
pub struct BehaviorKeyError(String);

impl TryFrom<String> for BehaviorKey {
    type Error = BehaviorKeyError;

    fn try_from(s: String) -> Result<Self, Self::Error> {
        let list = |l: &str| -> Vec<String> {
            if l.is_empty() {
                Vec::new()
            } else {
                l.split(',').map(str::to_string).collect()
            }
        };
        let parsed = s.rsplit_once('|').and_then(|(head, inputs)| {
            let (head, targets) = head.rsplit_once('@')?;
            let (action_id, step) = head.rsplit_once('#')?;
            Some(BehaviorKey {
                action_id: action_id.to_string(),
                step: step.parse().ok()?,
                targets: list(targets),
                inputs: list(inputs),
            })
        });
        parsed.ok_or(BehaviorKeyError(s))
    }
}

/// A behaviour model <P, M, f> of one action step on given targets (IV-F).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BehaviorModel {
    /// What it maps for.
    pub key: BehaviorKey,
    /// |P|.
    pub inputs: usize,
    /// f, one regressor per output.
    pub f: Vec<Regressor>,
    /// Score: share of recent validations in which the proposal achieved at least
    /// (1 - `behavior_models.tolerance`) of the searched best's predicted error decrease (its "capacity to reach the success
    /// condition").
    pub score: f64,
    /// Number of validations behind the score.
    pub validations: usize,
}

impl BehaviorModel {
    /// The proposed output for inputs P, clamped to [-100, 100].
    pub fn propose(&self, inputs: &[f64]) -> Option<Vec<f64>> {
        if inputs.len() != self.inputs || inputs.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let u: Vec<f64> = self
            .f
            .iter()
            .map(|r| (r.predict(inputs) * 100.0).clamp(-100.0, 100.0))
            .collect();
        if u.iter().all(|v| v.is_finite()) {
            Some(u)
        } else {
            None
        }
    }
}

/// The BEHAVIOR MODEL MANAGER (learning) and BEHAVIOR EXECUTOR (performing).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct BehaviorModelManager {
    /// Models by key.
    pub models: BTreeMap<BehaviorKey, BehaviorModel>,
}

impl BehaviorModelManager {
    /// Refits the behaviour models from the logged full-search decisions and rescores
    /// them from the logged validations (a learning step).
    pub fn learn(&mut self, log: &mut CentralLog, cfg: &AmafConfig) {
        let mut groups: BTreeMap<&BehaviorKey, Vec<usize>> = BTreeMap::new();
        for (i, d) in log.decisions.iter().enumerate() {
            groups.entry(&d.behavior_key).or_default().push(i);
        }
        let mut ranking = Vec::new();
        for (key, idx) in groups {
            // validations: full searches that evaluated a behaviour proposal
            let vals: Vec<bool> = idx
                .iter()
                .map(|i| &log.decisions[*i])
                .filter(|d| d.full_search)
                .filter_map(|d| {
                    // good: the proposal achieves (1 - tolerance) of the best predicted improvement
                    d.behavior_error.map(|be| {
                        let best_gain = d.current_error - d.best_error;
                        d.current_error - be
                            >= (1.0 - cfg.behavior_models.tolerance) * best_gain - 1e-12
                    })
                })
                .collect();
            let recent = &vals[vals.len().saturating_sub(50)..];
            let score = if recent.is_empty() {
                0.0
            } else {
                recent.iter().filter(|g| **g).count() as f64 / recent.len() as f64
            };
            let full: Vec<usize> = idx
                .iter()
                .copied()
                .filter(|i| log.decisions[*i].full_search)
                .collect();
            let Some(last) = full.last() else { continue };
            let dim = log.decisions[*last].inputs.len();
            let xs: Vec<Vec<f64>> = full
                .iter()
                .map(|i| &log.decisions[*i])
                .filter(|d| d.inputs.len() == dim && d.output.len() == cfg.dof)
                .map(|d| d.inputs.clone())
                .collect();
            if xs.len() < cfg.models.min_fit_samples / 2 || dim == 0 {
                continue;
            }
            let mut fs = Vec::new();
            for j in 0..cfg.dof {
                let ys: Vec<f64> = full
                    .iter()
                    .map(|i| &log.decisions[*i])
                    .filter(|d| d.inputs.len() == dim && d.output.len() == cfg.dof)
                    .map(|d| d.output[j] / 100.0)
                    .collect();
                let best = cfg
                    .models
                    .algorithms
                    .iter()
                    .filter_map(|a| {
                        fit_and_score(
                            *a,
                            cfg.models.rbf_widths.first().copied().unwrap_or(1.0),
                            &xs,
                            &ys,
                            cfg,
                        )
                    })
                    .max_by(|a, b| a.1.total_cmp(&b.1));
                match best {
                    Some((f, _, _)) => fs.push(f),
                    None => break,
                }
            }
            if fs.len() != cfg.dof {
                continue;
            }
            ranking.push((key.to_string(), score));
            self.models.insert(
                key.clone(),
                BehaviorModel {
                    key: key.clone(),
                    inputs: dim,
                    f: fs,
                    score,
                    validations: recent.len(),
                },
            );
        }
        log.set_ranking("behavior_models", ranking);
    }

    /// BEHAVIOR EXECUTOR: the proposal of the model for `key`, if any.
    pub fn propose(&self, key: &BehaviorKey, inputs: &[f64]) -> Option<Vec<f64>> {
        self.models.get(key)?.propose(inputs)
    }

    /// Whether the model for `key` is trusted to replace the search.
    pub fn trusted(&self, key: &BehaviorKey, cfg: &AmafConfig) -> bool {
        self.models
            .get(key)
            .is_some_and(|m| m.validations >= 20 && m.score >= cfg.behavior_models.trust_score)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::Decision;

    fn key(action_id: &str) -> BehaviorKey {
        BehaviorKey {
            action_id: action_id.into(),
            step: 1,
            targets: vec!["a".into(), "b".into()],
            inputs: vec!["angle".into(), "distance".into()],
        }
    }

    /// The key is saved as the text earlier versions saved, and read back from it.
    #[test]
    fn a_key_is_saved_as_its_text() {
        let k = key("carry");
        let json = serde_json::to_string(&k).unwrap();
        assert_eq!(json, r#""carry#1@a,b|angle,distance""#);
        assert_eq!(serde_json::from_str::<BehaviorKey>(&json).unwrap(), k);
        let none = BehaviorKey {
            targets: vec![],
            inputs: vec![],
            ..key("x")
        };
        assert_eq!(none.to_string(), "x#1@|");
        assert_eq!(BehaviorKey::try_from(none.to_string()), Ok(none));
        assert!(BehaviorKey::try_from("carry@a|angle".to_string()).is_err());
        assert!(BehaviorKey::try_from("carry#one@a|angle".to_string()).is_err());
    }

    #[test]
    fn learns_a_mapping_and_scores_it() {
        let cfg = AmafConfig::default();
        let mut log = CentralLog::new(10, 5000);
        for i in 0..400 {
            let a = -1.5 + 3.0 * (i as f64) / 400.0;
            let d = 1.0 + (i % 7) as f64;
            log.push_decision(Decision {
                tick: i,
                behavior_key: key("k"),
                inputs: vec![a, d],
                output: vec![0.0, (100.0 * a).clamp(-100.0, 100.0)],
                full_search: true,
                behavior_error: Some(1.0),
                best_error: if i % 10 == 0 { 0.5 } else { 1.0 },
                current_error: 2.0,
            });
        }
        let mut bmm = BehaviorModelManager::default();
        bmm.learn(&mut log, &cfg);
        let u = bmm.propose(&key("k"), &[0.5, 3.0]).unwrap();
        assert!((u[1] - 50.0).abs() < 5.0, "{u:?}");
        assert!(u[0].abs() < 5.0);
        let m = &bmm.models[&key("k")];
        assert!((m.score - 0.9).abs() < 0.05, "score {}", m.score);
        assert!(bmm.trusted(&key("k"), &cfg));
        assert!(bmm.propose(&key("k"), &[0.5]).is_none());
        assert!(bmm.propose(&key("other"), &[0.5, 3.0]).is_none());
    }
}
