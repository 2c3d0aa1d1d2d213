//! PREDICTION MODEL MANAGER (paper IV-F, IV-H): prediction models <P, M, p, f> that predict
//! the value property p takes at the next perception from the values of the properties P
//! and the output M, for several subsets P and every configured algorithm, each scored by
//! its prediction quality on the most recent data; the best usable one is chosen.
//!
//! An angle among the inputs P enters f as the point (cos, sin) of the unit circle, not
//! as its value in (-pi, pi]: the dynamics are continuous where the angle wraps (an object
//! straight behind the robot), and f sees both sides of the wrap as the neighbours they are.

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
    /// Per input of P, whether it is an angle, given to f as (cos, sin) (see the module
    /// doc). Empty in knowledge files written before the encoding: every input as its
    /// value, until the model is refitted in a full pass.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub circular_inputs: Vec<bool>,
}

/// An input set P of prediction models: its properties, and which of them are angles
/// (given to f as (cos, sin)).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct InputSet {
    /// The properties of P, in input order.
    pub keys: Vec<KeyId>,
    /// Per key, whether it is an angle; missing entries count as `false`.
    pub circular: Vec<bool>,
}

impl InputSet {
    /// P with no angle encoded (each input as its value).
    pub fn plain(keys: Vec<KeyId>) -> Self {
        Self {
            keys,
            circular: Vec::new(),
        }
    }

    /// The number of values P gives f: one per input, two per angle.
    pub fn encoded_len(&self) -> usize {
        encoded_len(self.keys.len(), &self.circular)
    }
}

/// The number of values `n` inputs give f, those flagged in `circular` as two.
pub fn encoded_len(n: usize, circular: &[bool]) -> usize {
    n + circular.iter().take(n).filter(|c| **c).count()
}

/// An angle as f takes it: the point (cos, sin) of the unit circle.
#[inline]
pub(crate) fn on_circle(angle: f64) -> [f64; 2] {
    [angle.cos(), angle.sin()]
}

/// Writes f's inputs into `out` in the one layout every model takes: for each of the `n`
/// inputs j, in order, `circle(j)` (its angle as (cos, sin), [`on_circle`]) where
/// `circular` flags it (missing flags count as `false`, [`InputSet`]), else `value(j)`;
/// then each output M as M / 100. Returns the number of values written, or `None` if `out`
/// is shorter. `circle` lets a caller that encodes the inputs of several models from one
/// state compute each angle's point once (the ERROR MINIMIZER's rollouts).
#[inline]
pub(crate) fn encode(
    n: usize,
    circular: &[bool],
    value: impl Fn(usize) -> f64,
    circle: impl Fn(usize) -> [f64; 2],
    output: &[f64],
    out: &mut [f64],
) -> Option<usize> {
    let mut k = 0;
    for j in 0..n {
        if circular.get(j).copied().unwrap_or(false) {
            out.get_mut(k..k + 2)?.copy_from_slice(&circle(j));
            k += 2;
        } else {
            *out.get_mut(k)? = value(j);
            k += 1;
        }
    }
    for m in output {
        *out.get_mut(k)? = m / 100.0;
        k += 1;
    }
    Some(k)
}

impl PredictionModel {
    /// Predicted next value of p, given the input values (in the order of `inputs`)
    /// and the output M (percent). `buf` is scratch space of at least
    /// [`encoded_len`] of the inputs plus |M| entries; a shorter one gives NaN.
    #[inline]
    pub fn predict_next(
        &self,
        current: f64,
        inputs: &[f64],
        output: &[f64],
        buf: &mut [f64],
    ) -> f64 {
        let encoded = encode(
            inputs.len(),
            &self.circular_inputs,
            |j| inputs[j],
            |j| on_circle(inputs[j]),
            output,
            buf,
        );
        match encoded {
            Some(n) => self.predict_encoded(current, &buf[..n]),
            None => f64::NAN,
        }
    }

    /// Predicted next value of p from its inputs as f takes them ([`encode`]'s layout):
    /// for callers that encode the inputs of several models at once (the ERROR
    /// MINIMIZER's rollouts).
    #[inline]
    pub fn predict_encoded(&self, current: f64, encoded: &[f64]) -> f64 {
        let d = self.f.predict(encoded);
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
    subsets: &[InputSet],
    predicted: KeyId,
    angular: bool,
    dof: usize,
) -> Vec<Samples> {
    let mut out: Vec<Samples> = subsets
        .iter()
        .map(|inputs| {
            let dim = inputs.encoded_len() + dof;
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
            for (j, k) in inputs.keys.iter().enumerate() {
                match t.before.get(*k) {
                    Some(Some(v)) if inputs.circular.get(j).copied().unwrap_or(false) => {
                        smp.x.extend(on_circle(*v));
                    }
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
/// objects' (each only if it adds inputs); the angles among them marked circular.
fn input_subsets(
    reg: &KeyRegistry,
    cfg: &AmafConfig,
    key: KeyId,
    object: &str,
    usable: &dyn Fn(KeyId) -> bool,
) -> Vec<InputSet> {
    // no angle among the inputs: no flags (the persisted form of such a model is as before)
    let circular = |keys: Vec<KeyId>| {
        let flags: Vec<bool> = keys
            .iter()
            .map(|k| reg.key(*k).is_some_and(|(_, p)| cfg.is_angular(p)))
            .collect();
        InputSet {
            circular: if flags.contains(&true) {
                flags
            } else {
                Vec::new()
            },
            keys,
        }
    };
    key_subsets(cfg, reg, key, object, usable)
        .into_iter()
        .map(circular)
        .collect()
}

/// The keys of [`input_subsets`].
fn key_subsets(
    cfg: &AmafConfig,
    reg: &KeyRegistry,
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
            // a partial refit keeps the model's own encoding (a model of an older
            // knowledge file stays plain until a full pass)
            let subsets = match only {
                Some(m) => vec![InputSet {
                    keys: m.inputs.clone(),
                    circular: m.circular_inputs.clone(),
                }],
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
                        reg.name(key),
                        inputs
                            .keys
                            .iter()
                            .map(|k| reg.name(*k))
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
                                    inputs: inputs.keys.clone(),
                                    circular_inputs: inputs.circular.clone(),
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
    use std::f64::consts::PI;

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
        let subsets: Vec<InputSet> = [vec![0], vec![0, 1], vec![1, 0]]
            .into_iter()
            .map(InputSet::plain)
            .collect();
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

    /// An angle among the inputs is given to f as (cos, sin), the other inputs and the
    /// outputs as before; a transition missing it is left out as before.
    #[test]
    fn samples_give_an_angle_as_a_point_of_the_circle() {
        let mut log = CentralLog::new(100, 10);
        for t in 0..4u64 {
            let a = (t != 2).then_some(3.0 - t as f64);
            log.push_transition(Transition {
                tick: t,
                before: vec![Some(t as f64), a],
                output: vec![20.0, -40.0],
                after: vec![Some(t as f64 + 1.0), a],
            });
        }
        let set = InputSet {
            keys: vec![0, 1],
            circular: vec![false, true],
        };
        assert_eq!(set.encoded_len(), 3);
        let got = &samples(&log, std::slice::from_ref(&set), 0, false, 2)[0];
        assert_eq!(got.dim, 5);
        assert_eq!(got.y, vec![1.0; 3]);
        let a1 = 2.0f64;
        assert_eq!(got.x[5..10], [1.0, a1.cos(), a1.sin(), 0.2, -0.4]);
        // t = 2 has no angle: the third row is t = 3's
        assert_eq!(got.x[10], 3.0);
    }

    /// An object's bearing a turning with the output, a' = a + 0.1 sin(a) + 0.05 m0 (a
    /// drift continuous on the circle), with samples all round it: the fitted models take
    /// the angle as (cos, sin), so the best one predicts the same change on both sides of
    /// the wrap at +-pi, and the right one there; a model of a knowledge file without
    /// the encoding is read as plain and predicts as before.
    #[test]
    fn angle_inputs_are_continuous_across_the_wrap() {
        let mut reg = KeyRegistry::default();
        let ka = reg.intern("o", "angle");
        let mut log = CentralLog::new(5000, 10);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let step = |a: f64, m0: f64| 0.1 * a.sin() + 0.05 * m0 / 100.0;
        for t in 0..1500 {
            let a: f64 = rng.random_range(-PI..PI);
            let m0: f64 = rng.random_range(-100.0..100.0);
            log.push_transition(Transition {
                tick: t,
                before: vec![Some(a)],
                output: vec![m0, 0.0],
                after: vec![Some(wrap_angle(a + step(a, m0)))],
            });
        }
        let cfg = AmafConfig::default();
        assert!(cfg.is_angular("angle"));
        let mut pmm = PredictionModelManager::default();
        pmm.learn(&mut log, &reg, &cfg, &|_| true);
        let best = pmm.best(ka, &|_| true).unwrap();
        assert_eq!(best.circular_inputs, vec![true]);
        let mut buf = [0.0; 8];
        let change = |m: &PredictionModel, a: f64, buf: &mut [f64]| {
            wrap_angle(m.predict_next(a, &[a], &[50.0, 0.0], buf) - a)
        };
        let (below, above) = (PI - 0.01, -PI + 0.01);
        let (c_below, c_above) = (change(best, below, &mut buf), change(best, above, &mut buf));
        assert!((c_below - c_above).abs() < 0.005, "{c_below} vs {c_above}");
        assert!((c_below - step(below, 50.0)).abs() < 0.005, "{c_below}");
        let text = serde_json::to_string(best).unwrap();
        assert!(text.contains(r#""circular_inputs":[true]"#), "{text}");
        assert_eq!(
            &serde_json::from_str::<PredictionModel>(&text).unwrap(),
            best
        );
        // the same data as a property that is not an angle: a plain model, whose persisted
        // form (as files before the encoding) has no encoding field and reads back plain
        let mut reg_x = KeyRegistry::default();
        let kx = reg_x.intern("o", "x");
        let mut pmm_x = PredictionModelManager::default();
        pmm_x.learn(&mut log, &reg_x, &cfg, &|_| true);
        let plain = pmm_x.best(kx, &|_| true).unwrap();
        assert_eq!(plain.circular_inputs, Vec::<bool>::new());
        let text = serde_json::to_string(plain).unwrap();
        assert!(!text.contains("circular_inputs"), "{text}");
        assert_eq!(
            &serde_json::from_str::<PredictionModel>(&text).unwrap(),
            plain
        );
        let raw = plain.f.predict(&[below, 0.5, 0.0]);
        assert_eq!(
            plain.predict_next(0.0, &[below], &[50.0, 0.0], &mut buf),
            raw
        );
        // a scratch buffer too short for the encoded inputs gives NaN, not a panic
        assert!(best
            .predict_next(0.0, &[below], &[50.0, 0.0], &mut [0.0; 3])
            .is_nan());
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
