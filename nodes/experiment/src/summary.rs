//! Per-push records, time series and the `summary.json` of a run.

use crate::stats::{mean, mean_ci95};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One push (episode) of one experiment: a CSV row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushRecord {
    /// Experiment index (0-based).
    pub experiment: u32,
    /// Seed of the experiment.
    pub seed: u64,
    /// Push index (1-based, as in the paper's Fig. 13).
    pub push: u32,
    /// Sim seconds from the start of the push to the delivery (or the timeout).
    pub push_time_s: f64,
    /// Whether the puck was delivered within the timeout.
    pub delivered: bool,
    /// Sim seconds since the experiment began, at the end of the push.
    pub sim_end_s: f64,
    /// Number of abstract regions at the end of the push (0 where the condition has none).
    pub regions: u32,
    /// Number of stored interactions at the end of the push.
    pub experience: u32,
    /// Reward collected during the push (sum of lump sums plus rate x dt).
    pub reward: f64,
}

/// One sample of the learning curves (Fig. 14, 15).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeriesPoint {
    /// Sim seconds since the experiment began.
    pub sim_s: f64,
    /// Abstract regions.
    pub regions: u32,
    /// Stored interactions.
    pub experience: u32,
    /// Reward per second over the sample period.
    pub reward_per_s: f64,
}

/// Everything one experiment produced.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ExperimentResult {
    /// Experiment index.
    pub experiment: u32,
    /// Seed.
    pub seed: u64,
    /// One record per push.
    pub pushes: Vec<PushRecord>,
    /// Learning curves sampled every `sample_period_s`.
    pub series: Vec<SeriesPoint>,
    /// Sim seconds simulated.
    pub sim_s: f64,
}

/// `OUT/summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Condition name.
    pub condition: String,
    /// Number of experiments.
    pub experiments: u32,
    /// Pushes per experiment.
    pub pushes: u32,
    /// First seed.
    pub seed: u64,
    /// Mean push time per push index (sim seconds), index 0 = push 1.
    pub push_time_mean_s: Vec<f64>,
    /// Half-width of the 95 % CI of the mean per push index (null with one experiment).
    pub push_time_ci95_s: Vec<Option<f64>>,
    /// Share of all pushes delivered within the timeout.
    pub success_rate: f64,
    /// Mean number of regions at the end.
    pub regions_final_mean: f64,
    /// Mean experience size at the end.
    pub experience_final_mean: f64,
    /// Mean push time over pushes 21-30 (or the last third when fewer), sim seconds.
    pub converged_push_time_s: f64,
    /// Wall seconds of the whole run (of a resumed run: summed over its invocations, each
    /// up to the last experiment it finished).
    pub wall_s: f64,
    /// Experiments read from the records of an earlier invocation (`eslas_experiment
    /// --resume`) instead of run by the one that wrote this summary.
    #[serde(default)]
    pub resumed_experiments: u32,
    /// Sim seconds simulated, summed over experiments.
    pub sim_s: f64,
    /// Sample times of the mean learning curves, sim seconds.
    pub series_sim_s: Vec<f64>,
    /// Mean regions at each sample time.
    pub series_regions_mean: Vec<f64>,
    /// Mean experience size at each sample time.
    pub series_experience_mean: Vec<f64>,
    /// Mean reward per second at each sample time.
    pub series_reward_per_s_mean: Vec<f64>,
}

/// The push indices (0-based) that count as converged: pushes 21-30 for 30 pushes, the last
/// third otherwise.
pub fn converged_range(pushes: u32) -> std::ops::Range<usize> {
    let p = pushes as usize;
    if p >= 30 {
        20..30
    } else {
        (p - p / 3).min(p.saturating_sub(1))..p
    }
}

impl Summary {
    /// Aggregates the results of one condition.
    pub fn from_results(
        condition: &str,
        seed: u64,
        pushes: u32,
        results: &[ExperimentResult],
        wall_s: f64,
    ) -> Self {
        let mut mean_s = Vec::new();
        let mut ci_s = Vec::new();
        for k in 0..pushes as usize {
            let v: Vec<f64> = results
                .iter()
                .filter_map(|r| r.pushes.get(k))
                .map(|p| p.push_time_s)
                .collect();
            let m = mean_ci95(&v);
            mean_s.push(m.map_or(f64::NAN, |m| m.mean));
            ci_s.push(m.and_then(|m| m.ci95));
        }
        let all: Vec<&PushRecord> = results.iter().flat_map(|r| r.pushes.iter()).collect();
        let delivered = all.iter().filter(|p| p.delivered).count();
        let success_rate = if all.is_empty() {
            0.0
        } else {
            delivered as f64 / all.len() as f64
        };
        let last = |f: &dyn Fn(&PushRecord) -> f64| {
            mean(
                &results
                    .iter()
                    .filter_map(|r| r.pushes.last())
                    .map(f)
                    .collect::<Vec<_>>(),
            )
            .unwrap_or(0.0)
        };
        let conv = converged_range(pushes);
        let conv_v: Vec<f64> = results
            .iter()
            .flat_map(|r| {
                r.pushes
                    .get(conv.clone())
                    .unwrap_or(&[])
                    .iter()
                    .map(|p| p.push_time_s)
            })
            .collect();
        // Learning curves: mean over experiments of the k-th sample (all share one period).
        let n_samples = results.iter().map(|r| r.series.len()).max().unwrap_or(0);
        let col = |k: usize, f: &dyn Fn(&SeriesPoint) -> f64| {
            mean(
                &results
                    .iter()
                    .filter_map(|r| r.series.get(k))
                    .map(f)
                    .collect::<Vec<_>>(),
            )
            .unwrap_or(f64::NAN)
        };
        Self {
            condition: condition.to_string(),
            experiments: results.len() as u32,
            pushes,
            seed,
            push_time_mean_s: mean_s,
            push_time_ci95_s: ci_s,
            success_rate,
            regions_final_mean: last(&|p| p.regions as f64),
            experience_final_mean: last(&|p| p.experience as f64),
            converged_push_time_s: mean(&conv_v).unwrap_or(f64::NAN),
            wall_s,
            resumed_experiments: 0,
            sim_s: results.iter().map(|r| r.sim_s).sum(),
            series_sim_s: (0..n_samples).map(|k| col(k, &|p| p.sim_s)).collect(),
            series_regions_mean: (0..n_samples)
                .map(|k| col(k, &|p| p.regions as f64))
                .collect(),
            series_experience_mean: (0..n_samples)
                .map(|k| col(k, &|p| p.experience as f64))
                .collect(),
            series_reward_per_s_mean: (0..n_samples)
                .map(|k| col(k, &|p| p.reward_per_s))
                .collect(),
        }
    }
}

/// Error writing or reading run outputs.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// File I/O.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// CSV encoding.
    #[error("{path}: {source}")]
    Csv {
        /// File.
        path: String,
        /// Cause.
        source: csv::Error,
    },
    /// JSON encoding or decoding.
    #[error("{path}: {source}")]
    Json {
        /// File.
        path: String,
        /// Cause.
        source: serde_json::Error,
    },
}

/// Writes every push of every experiment as CSV rows.
pub fn write_pushes_csv(path: &Path, results: &[ExperimentResult]) -> Result<(), OutputError> {
    let p = path.display().to_string();
    let mut w = csv::Writer::from_path(path).map_err(|source| OutputError::Csv {
        path: p.clone(),
        source,
    })?;
    for rec in results.iter().flat_map(|r| r.pushes.iter()) {
        w.serialize(rec).map_err(|source| OutputError::Csv {
            path: p.clone(),
            source,
        })?;
    }
    w.flush()
        .map_err(|source| OutputError::Io { path: p, source })
}

/// Writes `summary` as pretty JSON (NaN becomes null).
pub fn write_summary(path: &Path, summary: &Summary) -> Result<(), OutputError> {
    let p = path.display().to_string();
    let text = serde_json::to_string_pretty(summary).map_err(|source| OutputError::Json {
        path: p.clone(),
        source,
    })?;
    std::fs::write(path, text + "\n").map_err(|source| OutputError::Io { path: p, source })
}

/// Reads a `summary.json`.
pub fn read_summary(path: &Path) -> Result<Summary, OutputError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| OutputError::Io {
        path: p.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|source| OutputError::Json { path: p, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(e: u32, push: u32, t: f64) -> PushRecord {
        PushRecord {
            experiment: e,
            seed: e as u64,
            push,
            push_time_s: t,
            delivered: t < 100.0,
            sim_end_s: 0.0,
            regions: 3 + e,
            experience: 10,
            reward: 0.0,
        }
    }

    #[test]
    fn aggregates_per_push_index() {
        let results: Vec<ExperimentResult> = (0..2)
            .map(|e| ExperimentResult {
                experiment: e,
                seed: e as u64,
                pushes: vec![
                    rec(e, 1, 10.0 + e as f64 * 10.0),
                    rec(e, 2, 50.0 + e as f64 * 100.0),
                ],
                series: vec![],
                sim_s: 100.0,
            })
            .collect();
        let s = Summary::from_results("test", 0, 2, &results, 1.0);
        assert_eq!(s.push_time_mean_s, vec![15.0, 100.0]);
        assert_eq!(s.success_rate, 0.75);
        assert_eq!(s.regions_final_mean, 3.5);
        assert_eq!(s.sim_s, 200.0);
        assert!(s.push_time_ci95_s[0].unwrap() > 0.0);
    }

    #[test]
    fn converged_range_is_pushes_21_to_30() {
        assert_eq!(converged_range(30), 20..30);
        assert_eq!(converged_range(3), 2..3);
        assert_eq!(converged_range(1), 0..1);
    }
}

/// FNV-1a digest of a run's motor efforts in tick order: the lockstep equivalence check
/// compares it between the DDS run (recorded by eslas_monitor) and the in-process run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EffortDigest {
    /// Efforts digested.
    pub efforts: u64,
    /// Tick the next effort must carry.
    pub next_tick: u64,
    /// The digest (FNV-1a over tick and effort bits).
    pub fnv1a: u64,
    /// Whether an effort arrived out of order or was missing (the digest is then void).
    pub gap: bool,
}

impl Default for EffortDigest {
    fn default() -> Self {
        Self {
            efforts: 0,
            next_tick: 0,
            fnv1a: 0xcbf2_9ce4_8422_2325,
            gap: false,
        }
    }
}

impl EffortDigest {
    fn eat(&mut self, x: u64) {
        for b in x.to_le_bytes() {
            self.fnv1a ^= b as u64;
            self.fnv1a = self.fnv1a.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// Adds the effort of the next tick (a duplicate is ignored; a gap voids the digest).
    pub fn push(&mut self, tick: u64, effort: &[f64]) {
        if tick < self.next_tick {
            return;
        }
        if tick > self.next_tick {
            self.gap = true;
        }
        self.eat(tick);
        for e in effort {
            self.eat(e.to_bits());
        }
        self.efforts += 1;
        self.next_tick = tick + 1;
    }
}
