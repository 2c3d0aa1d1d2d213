//! PREDICTION MODEL MANAGER (paper IV-F, IV-H): prediction models <P, M, p, f> that predict
//! the value property p takes at the next perception from the values of the properties P
//! and the output M, for several subsets P and every configured algorithm, each scored by
//! its prediction quality on the most recent data; the best usable one is chosen.

use crate::config::{Algorithm, AmafConfig};
use crate::control::wrap_angle;
use crate::log::{CentralLog, KeyId, KeyRegistry};
use crate::regress::{FitParams, RegressError, Regressor};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A prediction model <P, M, p, f> (IV-F). f predicts the change of p over one tick from
/// (values of P, M / 100); the prediction is the current value plus that change
/// (wrapped for angles).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredictionModel {
    /// Id, e.g. `pm/obj0.angle/P=obj0.angle,obj0.distance/radial_basis`.
    pub id: String,
    /// P: the input properties.
    pub inputs: Vec<KeyId>,
    /// |M|: the model uses every output (M = all n outputs).
    pub outputs: usize,
    /// p: the predicted property.
    pub predicted: KeyId,
    /// Whether p is an angle.
    pub angular: bool,
    /// f.
    pub f: Regressor,
    /// Score in (0, 1]: 1 / (1 + normalised RMSE on held-out recent data).
    pub score: f64,
    /// RMSE of the predicted change on the held-out data.
    pub holdout_rmse: f64,
}

impl PredictionModel {
    /// Predicted next value of p, given the input values (in the order of `inputs`)
    /// and the output M (percent). `buf` is scratch space of at least |P| + |M| entries.
    #[inline]
    pub fn predict_next(
        &self,
        current: f64,
        inputs: &[f64],
        output: &[f64],
        buf: &mut [f64],
    ) -> f64 {
        let n = inputs.len();
        buf[..n].copy_from_slice(inputs);
        for (b, m) in buf[n..n + output.len()].iter_mut().zip(output) {
            *b = m / 100.0;
        }
        let d = self.f.predict(&buf[..n + output.len()]);
        if self.angular {
            wrap_angle(current + d)
        } else {
            current + d
        }
    }
}

/// Training samples of one prediction model: rows (P values ++ M/100) stored flat, and
/// the change of p of each.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Samples {
    /// The rows, `dim` values each, one after another.
    pub x: Vec<f64>,
    /// Values per row: |P| + |M|.
    pub dim: usize,
    /// The change of p per row.
    pub y: Vec<f64>,
}

impl Samples {
    /// The rows as slices.
    pub fn rows(&self) -> Vec<&[f64]> {
        self.x.chunks_exact(self.dim.max(1)).collect()
    }
}

/// Builds training samples for predicting `predicted` from each input set of `subsets`:
/// (P values ++ M/100, change of p) from consecutive transitions of the log, one
/// [`Samples`] per subset. One pass over the log for all subsets: a transition's
/// predicted change and output are looked up once, not once per subset.
pub fn samples(
    log: &CentralLog,
    subsets: &[Vec<KeyId>],
    predicted: KeyId,
    angular: bool,
    dof: usize,
) -> Vec<Samples> {
    let mut out: Vec<Samples> = subsets
        .iter()
        .map(|inputs| {
            let dim = inputs.len() + dof;
            Samples {
                x: Vec::with_capacity(log.transitions.len() * dim),
                dim,
                y: Vec::with_capacity(log.transitions.len()),
            }
        })
        .collect();
    for t in &log.transitions {
        if t.output.len() != dof {
            continue;
        }
        let (Some(Some(b)), Some(Some(a))) = (t.before.get(predicted), t.after.get(predicted))
        else {
            continue;
        };
        let d = if angular { wrap_angle(a - b) } else { a - b };
        'subset: for (inputs, smp) in subsets.iter().zip(out.iter_mut()) {
            let start = smp.x.len();
            for k in inputs {
                match t.before.get(*k) {
                    Some(Some(v)) => smp.x.push(*v),
                    _ => {
                        smp.x.truncate(start);
                        continue 'subset;
                    }
                }
            }
            smp.x.extend(t.output.iter().map(|m| m / 100.0));
            smp.y.push(d);
        }
    }
    out
}

/// The input subsets P of the models predicting `key` (a property of `object`): the
/// property alone, every usable property of the object, and those plus the context
/// objects' (each only if it adds inputs).
fn input_subsets(
    reg: &KeyRegistry,
    cfg: &AmafConfig,
    key: KeyId,
    object: &str,
    usable: &dyn Fn(KeyId) -> bool,
) -> Vec<Vec<KeyId>> {
    let mut subsets: Vec<Vec<KeyId>> = vec![vec![key]];
    let all: Vec<KeyId> = reg
        .keys_of(object)
        .into_iter()
        .filter(|k| usable(*k))
        .collect();
    if all.len() > 1 {
        subsets.push(all.clone());
    }
    if !cfg.perception.context_objects.iter().any(|c| c == object) {
        let mut with_ctx = all;
        for c in &cfg.perception.context_objects {
            with_ctx.extend(reg.keys_of(c).into_iter().filter(|k| usable(*k)));
        }
        if with_ctx.len() > subsets.last().map_or(0, |s| s.len()) {
            subsets.push(with_ctx);
        }
    }
    subsets
}

/// A fitted regressor with its score and holdout RMSE ([`fit_and_score`]).
pub type Scored = (Regressor, f64, f64);

/// Fits `algorithm` on the older part of the samples and scores it on the newest
/// `holdout` share: returns (regressor, score, holdout RMSE).
pub fn fit_and_score<R: AsRef<[f64]>>(
    algorithm: Algorithm,
    rbf_width: f64,
    xs: &[R],
    ys: &[f64],
    cfg: &AmafConfig,
) -> Option<Scored> {
    let fit = |fx: &[&[f64]], fy: &[f64], p: &FitParams| {
        let p = FitParams { rbf_width, ..*p };
        vec![Regressor::fit_trimmed(
            algorithm,
            fx,
            fy,
            &p,
            cfg.models.trim_mad,
        )]
    };
    fit_and_score_with(xs, ys, cfg, 1, fit).pop().flatten()
}

/// [`fit_and_score`] of a radial basis model for each width of `widths`, in order, the
/// widths fitted together ([`Regressor::fit_trimmed_widths`]: bit for bit the separate
/// fits).
pub fn fit_and_score_widths<R: AsRef<[f64]>>(
    widths: &[f64],
    xs: &[R],
    ys: &[f64],
    cfg: &AmafConfig,
) -> Vec<Option<Scored>> {
    let fit = |fx: &[&[f64]], fy: &[f64], p: &FitParams| {
        Regressor::fit_trimmed_widths(fx, fy, p, widths, cfg.models.trim_mad)
    };
    fit_and_score_with(xs, ys, cfg, widths.len(), fit)
}

/// The split into fitted and holdout samples, `fit` on the former (`count` results), and
/// the scores on the latter.
fn fit_and_score_with<R: AsRef<[f64]>>(
    xs: &[R],
    ys: &[f64],
    cfg: &AmafConfig,
    count: usize,
    fit: impl FnOnce(&[&[f64]], &[f64], &FitParams) -> Vec<Result<Regressor, RegressError>>,
) -> Vec<Option<Scored>> {
    let n = xs.len();
    let n_hold = ((n as f64 * cfg.models.holdout_fraction).round() as usize)
        .clamp(1, n.saturating_sub(1).max(1));
    let n_fit = n - n_hold;
    if n_fit < 2 {
        return vec![None; count];
    }
    let step = (n_fit as f64 / cfg.models.max_fit_samples as f64).max(1.0);
    let mut fx: Vec<&[f64]> = Vec::new();
    let mut fy = Vec::new();
    let mut i = 0.0;
    while (i as usize) < n_fit {
        fx.push(xs[i as usize].as_ref());
        fy.push(ys[i as usize]);
        i += step;
    }
    let p = FitParams {
        rbf_centers: cfg.models.rbf_centers,
        rbf_width: 1.0,
        ridge: cfg.models.ridge,
        poly_degree: cfg.models.poly_degree,
    };
    // Trimmed refit (`models.trim_mad` robust standard deviations): the samples left out are
    // those of events the perception does not show (e.g. contacts with a wall or an
    // object), where the measured motion differs from what the outputs command.
    let fits = fit(&fx, &fy, &p);
    let hx = &xs[n_fit..];
    let hy = &ys[n_fit..];
    let mean = ys.iter().sum::<f64>() / n as f64;
    let sd = (ys.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n as f64).sqrt();
    fits.into_iter()
        .map(|f| {
            let f = f.ok()?;
            let rmse = crate::regress::rmse(&f, hx, hy);
            let score = 1.0 / (1.0 + rmse / sd.max(1e-9));
            score.is_finite().then_some((f, score, rmse))
        })
        .collect()
}

/// The PREDICTION MODEL MANAGER.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PredictionModelManager {
    /// Every model, by id.
    pub models: BTreeMap<String, PredictionModel>,
    /// Per predicted key, model ids from best to worst score.
    pub ranking: BTreeMap<KeyId, Vec<String>>,
}

fn key_name(reg: &KeyRegistry, k: KeyId) -> String {
    reg.key(k)
        .map(|(o, p)| format!("{o}.{p}"))
        .unwrap_or_else(|| format!("#{k}"))
}

impl PredictionModelManager {
    /// Refits every model from the log and updates the rankings (a learning step).
    pub fn learn(
        &mut self,
        log: &mut CentralLog,
        reg: &KeyRegistry,
        cfg: &AmafConfig,
        usable: &dyn Fn(KeyId) -> bool,
    ) {
        self.learn_with(log, reg, cfg, usable, true);
    }

    /// A learning step: with `full`, every model (each input subset P and algorithm) is
    /// refitted and every ranking rebuilt, as [`Self::learn`]; otherwise only the
    /// best-ranked model of each predicted key is refitted and rescored (the others keep
    /// their fits and scores, and the ranking is re-sorted by the scores), and keys with
    /// no model yet are fitted in full. The best model is the one the ERROR MINIMIZER
    /// uses, so it stays as fresh as with full passes at a fraction of the fits
    /// (`learning.full_fit_every`).
    pub fn learn_with(
        &mut self,
        log: &mut CentralLog,
        reg: &KeyRegistry,
        cfg: &AmafConfig,
        usable: &dyn Fn(KeyId) -> bool,
        full: bool,
    ) {
        // The samples of every key first, then the fits: the log's transitions are read
        // while they are still in cache (the fits in between would evict them, and the
        // lookups of each transition's values are most of the sample building).
        let mut plans = Vec::new();
        for key in 0..reg.len() {
            if !usable(key) {
                continue;
            }
            let Some((object, property)) = reg.key(key) else {
                continue;
            };
            let angular = cfg.is_angular(property);
            // the one model to refit (partial pass), if the key has one
            let only: Option<&PredictionModel> = if full {
                None
            } else {
                self.ranking
                    .get(&key)
                    .and_then(|r| r.first())
                    .and_then(|id| self.models.get(id))
            };
            let subsets = match only {
                Some(m) => vec![m.inputs.clone()],
                None => input_subsets(reg, cfg, key, object, usable),
            };
            let only_id = only.map(|m| m.id.clone());
            let sets = samples(log, &subsets, key, angular, cfg.dof);
            plans.push((key, angular, subsets, sets, only_id));
        }
        let mut ranking_out = Vec::new();
        for (key, angular, subsets, sets, only_id) in plans {
            let mut ranked: Vec<(String, f64)> = Vec::new();
            let wanted = |id: &str| only_id.as_deref().is_none_or(|o| o == id);
            for (inputs, smp) in subsets.into_iter().zip(&sets) {
                let (xs, ys) = (smp.rows(), &smp.y);
                if xs.len() < cfg.models.min_fit_samples {
                    continue;
                }
                let id_of = |vname: &str| {
                    format!(
                        "pm/{}/P={}/{}",
                        key_name(reg, key),
                        inputs
                            .iter()
                            .map(|k| key_name(reg, *k))
                            .collect::<Vec<_>>()
                            .join(","),
                        vname
                    )
                };
                // the radial basis widths fitted together (one pass over the samples)
                let mut fitted: Vec<(String, Option<Scored>)> = Vec::new();
                for a in &cfg.models.algorithms {
                    match a {
                        Algorithm::RadialBasis => {
                            let (ids, widths): (Vec<String>, Vec<f64>) = cfg
                                .models
                                .rbf_widths
                                .iter()
                                .map(|w| (id_of(&format!("{}_w{w}", a.name())), *w))
                                .filter(|(id, _)| wanted(id))
                                .unzip();
                            if widths.is_empty() {
                                continue;
                            }
                            let fits = fit_and_score_widths(&widths, &xs, ys, cfg);
                            fitted.extend(ids.into_iter().zip(fits));
                        }
                        Algorithm::Polynomial => {
                            let id = id_of(&format!("{}_d{}", a.name(), cfg.models.poly_degree));
                            if wanted(&id) {
                                fitted.push((id, fit_and_score(*a, 1.0, &xs, ys, cfg)));
                            }
                        }
                    }
                }
                for (id, fit) in fitted {
                    match fit {
                        Some((f, score, holdout_rmse)) => {
                            ranked.push((id.clone(), score));
                            self.models.insert(
                                id.clone(),
                                PredictionModel {
                                    id,
                                    inputs: inputs.clone(),
                                    outputs: cfg.dof,
                                    predicted: key,
                                    angular,
                                    f,
                                    score,
                                    holdout_rmse,
                                },
                            );
                        }
                        None => {
                            self.models.remove(&id);
                        }
                    }
                }
            }
            if only_id.is_some() {
                // the other models of the key (and the best one, if it had too few samples
                // to be refitted) keep their fits and scores; a failed refit is removed
                let kept = self.ranking.get(&key).into_iter().flatten();
                let others: Vec<(String, f64)> = kept
                    .filter(|id| !ranked.iter().any(|(r, _)| r == *id))
                    .filter_map(|id| self.models.get(id).map(|m| (id.clone(), m.score)))
                    .collect();
                ranked.extend(others);
            }
            ranked.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
            ranking_out.extend(ranked.iter().cloned());
            self.ranking
                .insert(key, ranked.into_iter().map(|(id, _)| id).collect());
        }
        log.set_ranking("prediction_models", ranking_out);
        // Models no ranking lists (of an input subset that no longer exists since a key
        // appeared) are never used again: dropped, so the knowledge does not grow with them.
        let ranked: std::collections::BTreeSet<&String> = self.ranking.values().flatten().collect();
        self.models.retain(|id, _| ranked.contains(id));
    }

    /// The best-scored model predicting `key` whose P is a subset of the available
    /// properties (IV-H).
    pub fn best(&self, key: KeyId, available: &dyn Fn(KeyId) -> bool) -> Option<&PredictionModel> {
        self.ranking
            .get(&key)?
            .iter()
            .filter_map(|id| self.models.get(id))
            .find(|m| m.inputs.iter().all(|k| available(*k)))
    }

    /// Whether any model exists.
    pub fn is_empty(&self) -> bool {
        self.models.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::Transition;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// One pass builds each subset's samples as a pass of its own would: a transition
    /// missing an input is left out of the subsets with that input only.
    #[test]
    fn samples_of_several_subsets_in_one_pass() {
        let mut log = CentralLog::new(100, 10);
        for t in 0..20u64 {
            let y = (t % 3 != 0).then_some(t as f64 * 0.5);
            log.push_transition(Transition {
                tick: t,
                before: vec![Some(t as f64), y],
                output: vec![10.0 * t as f64, -5.0],
                after: vec![Some(t as f64 + 0.25), y],
            });
        }
        let subsets = vec![vec![0], vec![0, 1], vec![1, 0]];
        let sets = samples(&log, &subsets, 0, false, 2);
        for (inputs, got) in subsets.iter().zip(&sets) {
            let alone = samples(&log, std::slice::from_ref(inputs), 0, false, 2);
            assert_eq!(got, &alone[0], "{inputs:?}");
        }
        assert_eq!(sets[0].y.len(), 20);
        assert_eq!(sets[1].y.len(), 13); // t % 3 == 0 has no value of key 1
        assert_eq!(sets[1].x[..4], [1.0, 0.5, 0.1, -0.05]);
        assert_eq!(sets[2].x[..4], [0.5, 1.0, 0.1, -0.05]);
    }

    /// x' = x + 0.05 * m0 with 15 % of the samples replaced by "contacts" (no change): the
    /// trimmed refit (`models.trim_mad`) recovers the free-motion function, a single fit
    /// is biased toward zero change.
    #[test]
    fn trimmed_refit_ignores_contacts() {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..1500 {
            let m0: f64 = rng.random_range(-1.0..1.0);
            let contact = rng.random::<f64>() < 0.15;
            xs.push(vec![m0]);
            ys.push(if contact { 0.0 } else { 0.05 * m0 } + rng.random_range(-0.002..0.002));
        }
        let err = |trim: f64| {
            let cfg = {
                let mut c = AmafConfig::default();
                c.models.poly_degree = 1;
                c.models.trim_mad = (trim > 0.0).then_some(trim);
                c
            };
            let (f, _, _) = fit_and_score(Algorithm::Polynomial, 1.0, &xs, &ys, &cfg).unwrap();
            (f.predict(&[0.8]) - 0.04).abs()
        };
        let (single, trimmed) = (err(0.0), err(3.0));
        assert!(trimmed < 0.001, "trimmed fit off by {trimmed}");
        assert!(single > 0.004, "single fit off by only {single}");
    }

    /// A partial pass (`learn_with(.., false)`) refits only the best-ranked model of each
    /// key: after new data its fit changes, every other model stays as the full pass left
    /// it, and the ranking keeps the same models; a key with no model yet (z) is fitted
    /// in full.
    #[test]
    fn a_partial_pass_refits_only_the_best_model() {
        let mut reg = KeyRegistry::default();
        let kx = reg.intern("o", "x");
        let _ky = reg.intern("o", "y");
        let mut log = CentralLog::new(5000, 10);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut push = |log: &mut CentralLog, t: u64, with_z: bool| {
            let z = with_z.then(|| rng.random_range(-1.0..1.0));
            let x: f64 = rng.random_range(-1.0..1.0);
            let y: f64 = rng.random_range(-1.5..1.5);
            let m0: f64 = rng.random_range(-100.0..100.0);
            let dx = 0.05 * m0 / 100.0 + 0.1 * (3.0 * y).sin();
            let mut before = vec![Some(x), Some(y)];
            let mut after = vec![Some(x + dx), Some(y)];
            if let Some(z) = z {
                before.push(Some(z));
                after.push(Some(z + 0.01 * m0 / 100.0));
            }
            log.push_transition(Transition {
                tick: t,
                before,
                output: vec![m0, 0.0],
                after,
            });
        };
        for t in 0..800 {
            push(&mut log, t, false);
        }
        let cfg = {
            let mut c = AmafConfig::default();
            c.models.poly_degree = 2;
            c
        };
        let mut pmm = PredictionModelManager::default();
        pmm.learn(&mut log, &reg, &cfg, &|_| true);
        let before = pmm.clone();
        let best_id = before.ranking[&kx][0].clone();
        assert!(before.ranking[&kx].len() > 2, "{:?}", before.ranking[&kx]);
        // new data, and a new key z
        let kz = reg.intern("o", "z");
        for t in 800..1600 {
            push(&mut log, t, true);
        }
        pmm.learn_with(&mut log, &reg, &cfg, &|_| true, false);
        assert_ne!(
            pmm.models[&best_id], before.models[&best_id],
            "best refitted"
        );
        for id in before.models.keys().filter(|id| **id != best_id) {
            if id.starts_with("pm/o.x/") {
                assert_eq!(pmm.models[id], before.models[id], "{id} kept");
            }
        }
        let mut a = pmm.ranking[&kx].clone();
        let mut b = before.ranking[&kx].clone();
        a.sort();
        b.sort();
        assert_eq!(a, b, "same models ranked");
        assert!(
            pmm.ranking[&kz].len() > 1,
            "z fitted in full: {:?}",
            pmm.ranking[&kz]
        );
        // a full pass on the same log fits every model again (P = {x} has the same ids)
        let mut full = pmm.clone();
        full.learn(&mut log, &reg, &cfg, &|_| true);
        let single: Vec<&String> = before
            .models
            .keys()
            .filter(|id| id.starts_with("pm/o.x/P=o.x/"))
            .collect();
        assert_eq!(single.len(), 3, "{single:?}");
        // the P = {x, y} models (z is an input of o's full subset now) are gone
        assert!(full.models.keys().all(|id| !id.contains("P=o.x,o.y/")));
        assert!(full.models.keys().any(|id| id.contains("P=o.x,o.y,o.z/")));
        assert!(single
            .iter()
            .all(|id| full.models[*id] != before.models[*id]));
    }

    /// Data from a known function: x' = x + 0.05 * m0 + 0.1 * sin(3 y); y' = y.
    /// A sine in y is not a cubic: radial basis must win over the polynomial.
    #[test]
    fn scoring_picks_the_better_algorithm() {
        let mut reg = KeyRegistry::default();
        let kx = reg.intern("o", "x");
        let ky = reg.intern("o", "y");
        let mut log = CentralLog::new(5000, 10);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for t in 0..1500 {
            let x: f64 = rng.random_range(-1.0..1.0);
            let y: f64 = rng.random_range(-1.5..1.5);
            let m0: f64 = rng.random_range(-100.0..100.0);
            let dx = 0.05 * m0 / 100.0 + 0.1 * (3.0 * y).sin();
            log.push_transition(Transition {
                tick: t,
                before: vec![Some(x), Some(y)],
                output: vec![m0, 0.0],
                after: vec![Some(x + dx), Some(y)],
            });
        }
        let cfg = {
            let mut c = AmafConfig::default();
            c.models.poly_degree = 2;
            c
        };
        let mut pmm = PredictionModelManager::default();
        pmm.learn(&mut log, &reg, &cfg, &|_| true);
        let best = pmm.best(kx, &|_| true).unwrap();
        assert_eq!(
            best.f.algorithm,
            Algorithm::RadialBasis,
            "{:?}",
            pmm.ranking[&kx]
        );
        assert_eq!(best.inputs, vec![kx, ky]);
        assert!(best.score > 0.75, "score {}", best.score);
        // with y unavailable, only the P = {x} models can be used
        let only_x = pmm.best(kx, &|k| k == kx).unwrap();
        assert_eq!(only_x.inputs, vec![kx]);
        // and a known linear function makes the polynomial at least as good
        let mut log2 = CentralLog::new(5000, 10);
        for t in 0..1500 {
            let x: f64 = rng.random_range(-1.0..1.0);
            let m0: f64 = rng.random_range(-100.0..100.0);
            log2.push_transition(Transition {
                tick: t,
                before: vec![Some(x), Some(0.0)],
                output: vec![m0, 0.0],
                after: vec![Some(x + 0.02 * m0 / 100.0 - 0.01 * x * x), Some(0.0)],
            });
        }
        let mut pmm2 = PredictionModelManager::default();
        pmm2.learn(&mut log2, &reg, &cfg, &|_| true);
        let best2 = pmm2.best(kx, &|_| true).unwrap();
        assert_eq!(
            best2.f.algorithm,
            Algorithm::Polynomial,
            "{:?}",
            pmm2.ranking[&kx]
        );
        let v = best2.predict_next(
            0.5,
            &best2.inputs.iter().map(|_| 0.5).collect::<Vec<_>>(),
            &[50.0, 0.0],
            &mut [0.0; 8],
        );
        let truth = 0.5 + 0.02 * 0.5 - 0.01 * 0.25;
        assert!((v - truth).abs() < 1e-3, "{v} vs {truth}");
    }
}
