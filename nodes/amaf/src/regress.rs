//! The modelling algorithms of AMAF (IV-G): regularised radial basis interpolation and
//! polynomial approximation, both by (ridge) least squares with nalgebra.
//!
//! Inputs and the target are standardised before fitting, so one kernel width and one
//! ridge factor fit properties of any unit.

use crate::config::Algorithm;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use thiserror::Error;

mod exp;
mod gram;
mod kernel;
mod poly;

use kernel::Centers;

/// Largest input dimension a regressor accepts.
pub const MAX_DIM: usize = 32;

/// Powers of up to 8 inputs: the size of [`powers`]' array for a model of at most 8 inputs.
const SMALL_POWERS: usize = 8 * 6;

/// Errors of model fitting.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RegressError {
    /// Not enough samples for the number of parameters.
    #[error("regress: {samples} samples are too few for {params} parameters")]
    TooFewSamples {
        /// Samples given.
        samples: usize,
        /// Parameters of the model.
        params: usize,
    },
    /// Inputs of inconsistent or unsupported dimension.
    #[error("regress: input dimension {0} is unsupported or inconsistent")]
    Dimension(usize),
    /// A non-finite sample.
    #[error("regress: non-finite sample")]
    NonFinite,
    /// The normal equations could not be solved.
    #[error("regress: singular system")]
    Singular,
}

/// Affine standardisation x -> (x - mean) / scale.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Standardizer {
    /// Means.
    pub mean: Vec<f64>,
    /// Scales (standard deviations, at least 1e-9).
    pub scale: Vec<f64>,
}

impl Standardizer {
    fn fit<R: AsRef<[f64]>>(x: &[R], dim: usize) -> Self {
        let n = x.len().max(1) as f64;
        let mut mean = vec![0.0; dim];
        for r in x {
            for (m, v) in mean.iter_mut().zip(r.as_ref()) {
                *m += v / n;
            }
        }
        let mut var = vec![0.0; dim];
        for r in x {
            for ((s, v), m) in var.iter_mut().zip(r.as_ref()).zip(&mean) {
                *s += (v - m) * (v - m) / n;
            }
        }
        Self {
            mean,
            scale: var.into_iter().map(|v| v.sqrt().max(1e-9)).collect(),
        }
    }

    #[inline]
    fn apply(&self, x: &[f64], out: &mut [f64]) {
        for i in 0..self.mean.len() {
            out[i] = (x[i] - self.mean[i]) / self.scale[i];
        }
    }
}

/// A fitted function f: R^d -> R.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "RegressorRepr", into = "RegressorRepr")]
pub struct Regressor {
    /// The algorithm.
    pub algorithm: Algorithm,
    dim: usize,
    xs: Standardizer,
    y_mean: f64,
    y_scale: f64,
    /// Radial basis: centres (flattened, standardised); empty for polynomials.
    centers: Vec<f64>,
    /// The same centres dimension-major (coordinate i of centre c at `i * k + c`, k
    /// centres) for the kernel loops; derived from `centers`, not persisted.
    centers_t: Vec<f64>,
    inv_two_w2: f64,
    /// Polynomial: exponent of each input per term (flattened, `dim` per term).
    exponents: Vec<u8>,
    /// The same terms as lists of their factors other than 1 (see [`PolyTerms`]); derived
    /// from `exponents`, not persisted.
    terms: PolyTerms,
    degree: usize,
    weights: Vec<f64>,
}

/// Polynomial terms as factor lists: term t is the product of `pw[idx[t * stride + j]]`
/// for j < stride, where `pw[i * 6 + e]` = z_i^e (`pw[0]` = z_0^0 = 1 pads shorter terms).
/// The plain product over all inputs, `1 * z_0^e0 * z_1^e1 * ...`, differs from it only
/// by factors z_i^0 = 1, which leave a product bit-identical; of a degree-3 term in 6
/// inputs 3 of 6 multiplications remain.
#[derive(Debug, Clone, PartialEq, Default)]
struct PolyTerms {
    idx: Vec<u16>,
    stride: usize,
    /// The factor lists of whole groups of four terms transposed ([`poly::lanes`]).
    lanes: Vec<i32>,
    /// The largest index of `idx`.
    max_index: usize,
}

impl PolyTerms {
    fn new(exponents: &[u8], dim: usize) -> Self {
        // no terms (a radial basis model): the default, as built by `fit`, so that a
        // restored model equals the saved one
        if dim == 0 || exponents.len() < dim {
            return Self::default();
        }
        let stride = exponents
            .chunks_exact(dim)
            .map(|t| t.iter().filter(|e| **e != 0).count())
            .max()
            .unwrap_or(0)
            .max(1);
        let mut idx = Vec::with_capacity(exponents.len() / dim * stride);
        for t in exponents.chunks_exact(dim) {
            let start = idx.len();
            for (i, e) in t.iter().enumerate() {
                if *e != 0 {
                    idx.push((i * 6 + (*e as usize).min(5)) as u16);
                }
            }
            idx.resize(start + stride, 0);
        }
        Self {
            lanes: poly::lanes(&idx, stride),
            max_index: idx.iter().copied().max().map_or(0, usize::from),
            idx,
            stride,
        }
    }
}

/// z_i^e for e <= min(degree, 5) at `i * 6 + e` (1 elsewhere), the factors of [`PolyTerms`];
/// `N` >= 6 |z| (the inputs past N / 6 are left out). Prediction uses `N` = [`SMALL_POWERS`]
/// when it suffices: filling the whole `6 MAX_DIM` array with ones was 8 % of a run.
#[inline]
fn powers<const N: usize>(z: &[f64], degree: usize) -> [f64; N] {
    let mut pw = [1.0f64; N];
    for (i, zi) in z.iter().enumerate().take(N / 6) {
        for e in 1..=degree.min(5) {
            pw[i * 6 + e] = pw[i * 6 + e - 1] * zi;
        }
    }
    pw
}

/// The persisted form of a [`Regressor`] (its fields but the derived `centers_t`).
#[derive(Serialize, Deserialize)]
#[serde(rename = "Regressor")]
struct RegressorRepr {
    algorithm: Algorithm,
    dim: usize,
    xs: Standardizer,
    y_mean: f64,
    y_scale: f64,
    centers: Vec<f64>,
    inv_two_w2: f64,
    exponents: Vec<u8>,
    degree: usize,
    weights: Vec<f64>,
}

/// The centres `rows` (row-major, `dim` per centre) dimension-major.
fn transpose(rows: &[f64], dim: usize) -> Vec<f64> {
    if dim == 0 {
        return Vec::new();
    }
    let k = rows.len() / dim;
    let mut t = vec![0.0; k * dim];
    for (c, r) in rows.chunks_exact(dim).enumerate() {
        for (i, v) in r.iter().enumerate() {
            t[i * k + c] = *v;
        }
    }
    t
}

impl From<RegressorRepr> for Regressor {
    fn from(r: RegressorRepr) -> Self {
        Self {
            centers_t: transpose(&r.centers, r.dim),
            terms: PolyTerms::new(&r.exponents, r.dim),
            algorithm: r.algorithm,
            dim: r.dim,
            xs: r.xs,
            y_mean: r.y_mean,
            y_scale: r.y_scale,
            centers: r.centers,
            inv_two_w2: r.inv_two_w2,
            exponents: r.exponents,
            degree: r.degree,
            weights: r.weights,
        }
    }
}

impl From<Regressor> for RegressorRepr {
    fn from(r: Regressor) -> Self {
        Self {
            algorithm: r.algorithm,
            dim: r.dim,
            xs: r.xs,
            y_mean: r.y_mean,
            y_scale: r.y_scale,
            centers: r.centers,
            inv_two_w2: r.inv_two_w2,
            exponents: r.exponents,
            degree: r.degree,
            weights: r.weights,
        }
    }
}

/// Fitting parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitParams {
    /// Radial basis centres.
    pub rbf_centers: usize,
    /// Kernel width (standardised units).
    pub rbf_width: f64,
    /// Relative ridge factor.
    pub ridge: f64,
    /// Polynomial degree.
    pub poly_degree: usize,
}

fn monomials(dim: usize, degree: usize) -> Vec<u8> {
    let mut out = Vec::new();
    let mut cur = vec![0u8; dim];
    fn rec(i: usize, left: usize, cur: &mut Vec<u8>, out: &mut Vec<u8>) {
        if i == cur.len() {
            out.extend_from_slice(cur);
            return;
        }
        for e in 0..=left {
            cur[i] = e as u8;
            rec(i + 1, left - e, cur, out);
        }
        cur[i] = 0;
    }
    rec(0, degree, &mut cur, &mut out);
    out
}

impl Regressor {
    /// Input dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number of fitted parameters.
    pub fn params(&self) -> usize {
        self.weights.len()
    }

    /// Fits `algorithm` to samples (x_i, y_i) by ridge least squares.
    pub fn fit<R: AsRef<[f64]>>(
        algorithm: Algorithm,
        x: &[R],
        y: &[f64],
        p: &FitParams,
    ) -> Result<Self, RegressError> {
        Self::fit_inner(algorithm, x, y, p, None)
    }

    /// [`Regressor::fit`], then a trimmed refit (`trim_mad` given and > 0): samples whose residual
    /// exceeds `trim_mad` robust standard deviations (1.4826 x the median absolute
    /// residual) are left out and the weights solved again on the rest, with the same
    /// standardisation and features (radial basis centres). The refit's normal equations
    /// are the first fit's minus the left-out samples' terms (a downdate of m^2 per
    /// sample left out instead of a new design and Gram matrix). Kept: the first fit
    /// when no sample or more than half of them would be left out, fewer samples than
    /// parameters remain, or the refit cannot be solved.
    pub fn fit_trimmed<R: AsRef<[f64]>>(
        algorithm: Algorithm,
        x: &[R],
        y: &[f64],
        p: &FitParams,
        trim_mad: Option<f64>,
    ) -> Result<Self, RegressError> {
        Self::fit_inner(algorithm, x, y, p, trim_mad)
    }

    /// [`Regressor::fit_trimmed`] of a radial basis model for each kernel width of
    /// `widths` (`p.rbf_width` is not read): result i is bit for bit `fit_trimmed` with
    /// `rbf_width` = `widths[i]`. The widths share the standardisation, the centres and
    /// one pass over the samples, in which each sample's distances to the centres are
    /// computed once for all of them.
    pub fn fit_trimmed_widths<R: AsRef<[f64]>>(
        x: &[R],
        y: &[f64],
        p: &FitParams,
        widths: &[f64],
        trim_mad: Option<f64>,
    ) -> Vec<Result<Self, RegressError>> {
        let (base, yv) = match Self::prepare(Algorithm::RadialBasis, x, y, p) {
            Ok(v) => v,
            Err(e) => return vec![Err(e); widths.len()],
        };
        let models = widths
            .iter()
            .map(|w| Regressor {
                inv_two_w2: 1.0 / (2.0 * w * w),
                ..base.clone()
            })
            .collect();
        Self::fit_prepared(models, x, y, &yv, p, trim_mad)
    }

    fn fit_inner<R: AsRef<[f64]>>(
        algorithm: Algorithm,
        x: &[R],
        y: &[f64],
        p: &FitParams,
        trim_mad: Option<f64>,
    ) -> Result<Self, RegressError> {
        let (model, yv) = Self::prepare(algorithm, x, y, p)?;
        // one model in, one result out
        Self::fit_prepared(vec![model], x, y, &yv, p, trim_mad)
            .pop()
            .unwrap_or(Err(RegressError::Singular))
    }

    /// The fits of `models` (from [`Regressor::prepare`] on `x`, `y`; radial basis
    /// models of different widths if more than one) on the samples.
    fn fit_prepared<R: AsRef<[f64]>>(
        models: Vec<Self>,
        x: &[R],
        y: &[f64],
        yv: &DVector<f64>,
        p: &FitParams,
        trim_mad: Option<f64>,
    ) -> Vec<Result<Self, RegressError>> {
        let designs = Self::design(&models, x, yv);
        models
            .into_iter()
            .zip(designs)
            .map(|(model, (phi_t, b))| model.finish(phi_t, b, yv, y, p, trim_mad))
            .collect()
    }

    /// The model before its weights (checked samples, standardisation, centres or terms)
    /// and the standardised targets.
    fn prepare<R: AsRef<[f64]>>(
        algorithm: Algorithm,
        x: &[R],
        y: &[f64],
        p: &FitParams,
    ) -> Result<(Self, DVector<f64>), RegressError> {
        let dim = x.first().map(|r| r.as_ref().len()).unwrap_or(0);
        if dim == 0
            || dim > MAX_DIM
            || x.iter().any(|r| r.as_ref().len() != dim)
            || x.len() != y.len()
        {
            return Err(RegressError::Dimension(dim));
        }
        if x.iter()
            .flat_map(|r| r.as_ref())
            .chain(y)
            .any(|v| !v.is_finite())
        {
            return Err(RegressError::NonFinite);
        }
        let n = x.len();
        let xs = Standardizer::fit(x, dim);
        let y_mean = y.iter().sum::<f64>() / n as f64;
        let y_scale = (y.iter().map(|v| (v - y_mean) * (v - y_mean)).sum::<f64>() / n as f64)
            .sqrt()
            .max(1e-12);
        let mut model = Regressor {
            algorithm,
            dim,
            xs,
            y_mean,
            y_scale,
            centers: Vec::new(),
            centers_t: Vec::new(),
            inv_two_w2: 0.0,
            exponents: Vec::new(),
            terms: PolyTerms::default(),
            degree: 0,
            weights: Vec::new(),
        };
        let mut zbuf = vec![0.0; dim];
        match algorithm {
            Algorithm::RadialBasis => {
                let k = p.rbf_centers.min(n.saturating_sub(1 + dim)).max(1);
                for c in 0..k {
                    let idx = (c * n) / k + (n / k) / 2;
                    model.xs.apply(x[idx.min(n - 1)].as_ref(), &mut zbuf);
                    model.centers.extend_from_slice(&zbuf);
                }
                model.centers_t = transpose(&model.centers, dim);
                model.inv_two_w2 = 1.0 / (2.0 * p.rbf_width * p.rbf_width);
            }
            Algorithm::Polynomial => {
                model.exponents = monomials(dim, p.poly_degree);
                model.terms = PolyTerms::new(&model.exponents, dim);
                model.degree = p.poly_degree;
            }
        }
        let m = model.feature_count();
        if n < m {
            return Err(RegressError::TooFewSamples {
                samples: n,
                params: m,
            });
        }
        let yv = DVector::from_iterator(n, y.iter().map(|v| (v - y_mean) / y_scale));
        Ok((model, yv))
    }

    /// Solves the normal equations of the design `phi_t`, `b` (= phi^T yv) for the
    /// weights, then the trimmed refit ([`Regressor::fit_trimmed`]).
    fn finish(
        mut self,
        phi_t: DMatrix<f64>,
        b: DVector<f64>,
        yv: &DVector<f64>,
        y: &[f64],
        p: &FitParams,
        trim_mad: Option<f64>,
    ) -> Result<Self, RegressError> {
        let (m, n) = phi_t.shape();
        // the Gram matrix by [`gram::gram`], bit-identical to `phi.transpose() * &phi`
        let a = gram::gram(&phi_t);
        let w = solve_ridge(&a, &b, p.ridge)?;
        self.weights = w.iter().copied().collect();
        let Some(trim_mad) = trim_mad.filter(|t| *t > 0.0) else {
            return Ok(self);
        };
        let res = residuals(&self, phi_t.as_slice(), y);
        // the (n / 2)-th smallest residual (by total order: the value a sort puts there)
        let mut order = res.clone();
        let mad = match order.get(n / 2) {
            Some(_) => *order.select_nth_unstable_by(n / 2, f64::total_cmp).1,
            None => f64::NAN,
        } * 1.4826;
        let cut = trim_mad * mad;
        if !(cut > 0.0 && cut.is_finite()) {
            return Ok(self);
        }
        let dropped: Vec<usize> = (0..n)
            .filter(|&i| res[i].is_nan() || res[i] > cut)
            .collect();
        let kept = n - dropped.len();
        if dropped.is_empty() || kept < n / 2 || kept < m {
            return Ok(self);
        }
        // normal equations of the kept samples: A - D D^T, b - D y_D
        let mut d = DMatrix::<f64>::zeros(m, dropped.len());
        let mut yd = DVector::<f64>::zeros(dropped.len());
        for (j, &i) in dropped.iter().enumerate() {
            d.column_mut(j)
                .copy_from_slice(&phi_t.as_slice()[i * m..(i + 1) * m]);
            yd[j] = yv[i];
        }
        let a2 = a - &d * d.transpose();
        let b2 = b - &d * yd;
        if let Ok(w2) = solve_ridge(&a2, &b2, p.ridge) {
            self.weights = w2.iter().copied().collect();
        }
        Ok(self)
    }

    /// The design matrix transposed (phi^T, m x n, column-major: each sample's m
    /// features contiguous, so that neither product of the normal equations needs a
    /// transposed copy) and phi^T y, bit for bit nalgebra's `&phi_t * y`, of each model.
    /// That product (a matrix-vector product: nalgebra's gemv, column by column: y_0
    /// times the first column, then each next column times its y added) is accumulated
    /// while each sample's features are still in cache, instead of in a second pass over
    /// the matrix. More than one model: radial basis models that differ only in their
    /// width ([`Regressor::fit_trimmed_widths`]), whose kernel features come from one
    /// computation of the distances per sample.
    fn design<R: AsRef<[f64]>>(
        models: &[Self],
        x: &[R],
        y: &DVector<f64>,
    ) -> Vec<(DMatrix<f64>, DVector<f64>)> {
        let Some(first) = models.first() else {
            return Vec::new();
        };
        let (m, dim, n) = (first.feature_count(), first.dim, x.len());
        let kks: Vec<f64> = models.iter().map(|md| md.inv_two_w2).collect();
        let mut z = vec![0.0; dim];
        let mut data: Vec<Vec<f64>> = models.iter().map(|_| Vec::with_capacity(m * n)).collect();
        // plain slices: nalgebra's strided iterators keep these loops from vectorising
        let mut bs = vec![vec![0.0; m]; models.len()];
        for (j, (r, yj)) in x.iter().zip(y.as_slice()).enumerate() {
            first.xs.apply(r.as_ref(), &mut z);
            let start = j * m;
            for d in data.iter_mut() {
                d.resize(start + m, 0.0);
            }
            if let [d] = &mut data[..] {
                first.features(&z, &mut d[start..]);
            } else {
                for d in data.iter_mut() {
                    d[start] = 1.0;
                    d[start + 1..start + 1 + dim].copy_from_slice(&z);
                }
                let base = start + 1 + dim;
                kernel::rbf_features(&z, first.rbf_centers(), &kks, |w, c0, e| {
                    data[w][base + c0..base + c0 + e.len()].copy_from_slice(e)
                });
            }
            for (d, b) in data.iter().zip(bs.iter_mut()) {
                let f = &d[start..];
                if j == 0 {
                    for (bi, fi) in b.iter_mut().zip(f) {
                        *bi = fi * yj;
                    }
                } else {
                    for (bi, fi) in b.iter_mut().zip(f) {
                        *bi += fi * yj;
                    }
                }
            }
        }
        data.into_iter()
            .zip(bs)
            .map(|(d, b)| (DMatrix::from_vec(m, n, d), DVector::from_vec(b)))
            .collect()
    }

    fn rbf_centers(&self) -> Centers<'_> {
        Centers {
            rows: &self.centers,
            cols: &self.centers_t,
            k: self.centers.len() / self.dim.max(1),
        }
    }

    fn feature_count(&self) -> usize {
        match self.algorithm {
            Algorithm::RadialBasis => 1 + self.dim + self.centers.len() / self.dim,
            Algorithm::Polynomial => self.exponents.len() / self.dim,
        }
    }

    #[inline]
    #[allow(clippy::needless_range_loop)]
    fn features(&self, z: &[f64], out: &mut [f64]) {
        match self.algorithm {
            Algorithm::RadialBasis => {
                out[0] = 1.0;
                out[1..=self.dim].copy_from_slice(&z[..self.dim]);
                let rbf = &mut out[1 + self.dim..];
                kernel::rbf_features(
                    &z[..self.dim],
                    self.rbf_centers(),
                    &[self.inv_two_w2],
                    |_, c0, e| rbf[c0..c0 + e.len()].copy_from_slice(e),
                );
            }
            Algorithm::Polynomial => {
                let pw = powers::<{ MAX_DIM * 6 }>(&z[..self.dim], self.degree);
                let st = self.terms.stride.max(1);
                for (t, o) in self.terms.idx.chunks_exact(st).zip(out.iter_mut()) {
                    let mut v = 1.0;
                    for j in t {
                        v *= pw[*j as usize];
                    }
                    *o = v;
                }
            }
        }
    }

    /// The polynomial's sum of terms at standardised inputs `z` (`N` >= 6 |z|): four
    /// partial sums (term t into s[t mod 4]) of the first 4 (n / 4) terms, then
    /// (s0 + s1) + (s2 + s3), then the remaining terms in order. Four independent chains
    /// of additions instead of one (see `kernel::rbf_sum`); the partial sums come from
    /// [`poly::partial_sums`] (four terms per vector where the CPU has AVX2).
    #[inline]
    fn poly_sum<const N: usize>(&self, z: &[f64]) -> f64 {
        let pw = powers::<N>(z, self.degree);
        let st = self.terms.stride.max(1);
        let n = (self.terms.idx.len() / st).min(self.weights.len());
        let whole = n / 4 * 4;
        let s = poly::partial_sums(
            &pw,
            &self.terms.idx,
            &self.terms.lanes,
            self.terms.max_index,
            st,
            &self.weights[..whole],
        );
        let mut acc = (s[0] + s[1]) + (s[2] + s[3]);
        for (t, w) in self
            .terms
            .idx
            .chunks_exact(st)
            .zip(&self.weights)
            .take(n)
            .skip(whole)
        {
            acc += poly::term(&pw, t, *w);
        }
        acc
    }

    #[allow(clippy::needless_range_loop)] // indexed loops over small fixed arrays: the hot path
    /// f(x). `x` must have [`Regressor::dim`] entries; a wrong length gives NaN.
    pub fn predict(&self, x: &[f64]) -> f64 {
        if x.len() != self.dim {
            return f64::NAN;
        }
        let mut z = [0.0f64; MAX_DIM];
        self.xs.apply(x, &mut z);
        let mut acc = 0.0;
        match self.algorithm {
            Algorithm::RadialBasis => {
                acc += self.weights[0];
                for i in 0..self.dim {
                    acc += self.weights[1 + i] * z[i];
                }
                acc = kernel::rbf_sum(
                    acc,
                    &z[..self.dim],
                    self.rbf_centers(),
                    &self.weights[1 + self.dim..],
                    self.inv_two_w2,
                );
            }
            Algorithm::Polynomial => {
                acc = if self.dim * 6 <= SMALL_POWERS {
                    self.poly_sum::<SMALL_POWERS>(&z[..self.dim])
                } else {
                    self.poly_sum::<{ MAX_DIM * 6 }>(&z[..self.dim])
                };
            }
        }
        self.y_mean + acc * self.y_scale
    }
}

/// |f(x_i) - y_i| of every sample from the design matrix `phi_t` (the features of sample
/// i at `[i m, (i + 1) m)`, m = `f.params()`), each summed in weight order (predict sums
/// in partial sums, so the two may differ in the last bits).
/// Four samples at a time: each sum is a chain of dependent additions, and four
/// independent chains keep the adder busy where one waits for the previous addition.
fn residuals(f: &Regressor, phi_t: &[f64], y: &[f64]) -> Vec<f64> {
    let m = f.weights.len().max(1);
    let res = |acc: f64, y: f64| (f.y_mean + acc * f.y_scale - y).abs();
    let mut out = Vec::with_capacity(y.len());
    let mut cols = phi_t.chunks_exact(4 * m);
    let mut ys = y.chunks_exact(4);
    for (c, y4) in cols.by_ref().zip(ys.by_ref()) {
        let (c0, rest) = c.split_at(m);
        let (c1, rest) = rest.split_at(m);
        let (c2, c3) = rest.split_at(m);
        // four locals, not an array: an array indexed in the loop stayed in memory
        let (mut a0, mut a1, mut a2, mut a3) = (0.0, 0.0, 0.0, 0.0);
        for ((((w, v0), v1), v2), v3) in f.weights.iter().zip(c0).zip(c1).zip(c2).zip(c3) {
            a0 += w * v0;
            a1 += w * v1;
            a2 += w * v2;
            a3 += w * v3;
        }
        out.extend([a0, a1, a2, a3].iter().zip(y4).map(|(a, y)| res(*a, *y)));
    }
    for (col, y) in cols.remainder().chunks_exact(m).zip(ys.remainder()) {
        let mut acc = 0.0;
        for (w, v) in f.weights.iter().zip(col) {
            acc += w * v;
        }
        out.push(res(acc, *y));
    }
    out
}

/// Solves (A + lambda I) w = b by Cholesky (LU if that fails), with the ridge lambda =
/// `ridge` x the mean diagonal of A.
fn solve_ridge(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    ridge: f64,
) -> Result<DVector<f64>, RegressError> {
    let m = a.nrows();
    let tr = (0..m).map(|i| a[(i, i)]).sum::<f64>() / m.max(1) as f64;
    let lambda = ridge * tr.max(1e-12);
    let ridged = || {
        let mut r = a.clone();
        for i in 0..m {
            r[(i, i)] += lambda;
        }
        r
    };
    // the Cholesky factorisation consumes its matrix: the LU fallback (rare) builds it again
    let w = match ridged().cholesky() {
        Some(ch) => ch.solve(b),
        None => ridged().lu().solve(b).ok_or(RegressError::Singular)?,
    };
    if w.iter().any(|v| !v.is_finite()) {
        return Err(RegressError::Singular);
    }
    Ok(w)
}

/// Root mean square error of `f` on samples.
pub fn rmse<R: AsRef<[f64]>>(f: &Regressor, x: &[R], y: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::INFINITY;
    }
    let s: f64 = x
        .iter()
        .zip(y)
        .map(|(r, v)| (f.predict(r.as_ref()) - v).powi(2))
        .sum();
    (s / x.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn params() -> FitParams {
        FitParams {
            rbf_centers: 60,
            rbf_width: 1.0,
            ridge: 1e-6,
            poly_degree: 3,
        }
    }

    fn sample(n: usize, f: impl Fn(f64, f64) -> f64, seed: u64) -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = Vec::new();
        let mut y = Vec::new();
        for _ in 0..n {
            let a: f64 = rng.random_range(-2.0..2.0);
            let b: f64 = rng.random_range(-2.0..2.0);
            x.push(vec![a, b]);
            y.push(f(a, b));
        }
        (x, y)
    }

    #[test]
    fn polynomial_fits_a_cubic_exactly() {
        let f = |a: f64, b: f64| 1.0 + 2.0 * a - 0.5 * a * b + 0.25 * b * b * b;
        let (x, y) = sample(300, f, 1);
        let m = Regressor::fit(Algorithm::Polynomial, &x, &y, &params()).unwrap();
        let (xt, yt) = sample(100, f, 2);
        assert!(rmse(&m, &xt, &yt) < 1e-3, "rmse {}", rmse(&m, &xt, &yt));
        assert_eq!(m.params(), 10); // monomials of degree <= 3 in 2 variables
    }

    #[test]
    fn radial_basis_fits_a_smooth_nonpolynomial() {
        let f = |a: f64, b: f64| (1.5 * a).sin() * (-0.3 * b * b).exp();
        let (x, y) = sample(600, f, 3);
        let m = Regressor::fit(Algorithm::RadialBasis, &x, &y, &params()).unwrap();
        let (xt, yt) = sample(200, f, 4);
        let e = rmse(&m, &xt, &yt);
        assert!(e < 0.03, "rmse {e}");
    }

    /// A model restored from its persisted form equals the fitted one (the derived
    /// layouts included), for both algorithms.
    #[test]
    fn persisted_form_restores_the_same_model() {
        let (x, y) = sample(300, |a, b| a * b + (a - b).sin(), 8);
        for alg in [Algorithm::RadialBasis, Algorithm::Polynomial] {
            let m = Regressor::fit(alg, &x, &y, &params()).unwrap();
            let back: Regressor =
                serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
            assert_eq!(back, m, "{alg:?}");
        }
    }

    /// The factor lists give the plain product over all inputs bit for bit.
    #[test]
    fn poly_terms_equal_the_plain_product() {
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        for (dim, degree) in [(1, 3), (3, 2), (6, 3), (4, 5)] {
            let ex = monomials(dim, degree);
            let terms = PolyTerms::new(&ex, dim);
            for _ in 0..50 {
                let z: Vec<f64> = (0..dim).map(|_| rng.random_range(-3.0..3.0)).collect();
                let pw = powers::<{ MAX_DIM * 6 }>(&z, degree);
                for (t, f) in ex
                    .chunks_exact(dim)
                    .zip(terms.idx.chunks_exact(terms.stride))
                {
                    let plain = t
                        .iter()
                        .zip(&z)
                        .fold(1.0, |v, (e, zi)| v * zi.powi(*e as i32));
                    let mut naive = 1.0;
                    for (i, e) in t.iter().enumerate() {
                        naive *= pw[i * 6 + *e as usize];
                    }
                    let fast = f.iter().fold(1.0, |v, j| v * pw[*j as usize]);
                    assert_eq!(fast.to_bits(), naive.to_bits(), "{t:?}");
                    assert!((fast - plain).abs() <= 1e-12 * plain.abs().max(1.0));
                }
            }
        }
    }

    /// A polynomial model's prediction is the documented order: four partial sums of the
    /// terms (term t into s[t mod 4]), (s0 + s1) + (s2 + s3), then the remaining terms, for
    /// every remainder of the term count modulo 4.
    #[test]
    fn polynomial_predict_sums_in_four_partial_sums() {
        for (dim, degree) in [(1, 1), (1, 2), (2, 1), (4, 1), (2, 2), (3, 3)] {
            let mut rng = ChaCha8Rng::seed_from_u64(40 + dim as u64);
            let x: Vec<Vec<f64>> = (0..60)
                .map(|_| (0..dim).map(|_| rng.random_range(-2.0..2.0)).collect())
                .collect();
            let y: Vec<f64> = x.iter().map(|r| r.iter().map(|v| v * v).sum()).collect();
            let p = FitParams {
                poly_degree: degree,
                ..params()
            };
            let f = Regressor::fit(Algorithm::Polynomial, &x, &y, &p).unwrap();
            let st = f.terms.stride.max(1);
            let n = f.terms.idx.len() / st;
            for r in &x[..10] {
                let mut z = [0.0f64; MAX_DIM];
                f.xs.apply(r, &mut z);
                let pw = powers::<{ MAX_DIM * 6 }>(&z[..dim], degree);
                let terms: Vec<f64> = f
                    .terms
                    .idx
                    .chunks_exact(st)
                    .zip(&f.weights)
                    .map(|(t, w)| t.iter().fold(*w, |v, j| v * pw[*j as usize]))
                    .collect();
                let whole = n / 4 * 4;
                let mut s4 = [0.0f64; 4];
                for (t, v) in terms[..whole].iter().enumerate() {
                    s4[t % 4] += v;
                }
                let mut acc = (s4[0] + s4[1]) + (s4[2] + s4[3]);
                for v in &terms[whole..] {
                    acc += v;
                }
                let want = f.y_mean + acc * f.y_scale;
                assert_eq!(
                    f.predict(r).to_bits(),
                    want.to_bits(),
                    "dim {dim} degree {degree}"
                );
            }
        }
    }

    /// The widths fitted together give each width's own fit bit for bit, the trimmed
    /// refit included.
    #[test]
    fn widths_together_equal_separate_fits() {
        let (x, mut y) = sample(900, |a, b| (1.5 * a).sin() * b, 13);
        for v in y.iter_mut().step_by(9) {
            *v = 0.0; // "contacts" for the trimmed refit to leave out
        }
        let widths = [1.0, 3.0, 0.5];
        let together = Regressor::fit_trimmed_widths(&x, &y, &params(), &widths, Some(3.0));
        assert_eq!(together.len(), 3);
        for (w, got) in widths.iter().zip(together) {
            let p = FitParams {
                rbf_width: *w,
                ..params()
            };
            let alone =
                Regressor::fit_trimmed(Algorithm::RadialBasis, &x, &y, &p, Some(3.0)).unwrap();
            let got = got.unwrap();
            assert_eq!(got, alone, "width {w}");
            let bits = |r: &Regressor| r.weights.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&got), bits(&alone), "width {w}");
        }
        let few = Regressor::fit_trimmed_widths(&x[..3], &y[..3], &params(), &widths, Some(3.0));
        assert!(few.iter().all(|r| r.is_err()) && few.len() == 3);
    }

    /// phi^T y accumulated while the design matrix is built equals nalgebra's product of
    /// the finished matrix bit for bit, and the matrix holds every sample's features.
    #[test]
    fn design_product_equals_the_nalgebra_product() {
        let (x, y) = sample(700, |a, b| (a * b).sin() + a, 11);
        for alg in [Algorithm::RadialBasis, Algorithm::Polynomial] {
            let f = Regressor::fit(alg, &x, &y, &params()).unwrap();
            let yv = DVector::from_iterator(y.len(), y.iter().map(|v| v * 0.3 - 0.1));
            let (phi_t, b) = Regressor::design(std::slice::from_ref(&f), &x, &yv)
                .pop()
                .unwrap();
            let want = &phi_t * &yv;
            assert_eq!(
                b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                want.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                "{alg:?}"
            );
            let (mut z, mut feat) = (vec![0.0; 2], vec![0.0; f.params()]);
            f.xs.apply(&x[5], &mut z);
            f.features(&z, &mut feat);
            assert_eq!(phi_t.column(5).as_slice(), &feat[..], "{alg:?}");
        }
    }

    /// The four-at-a-time residuals equal one plain sum per sample bit for bit, for every
    /// remainder of n / 4.
    #[test]
    fn residuals_equal_the_plain_sum() {
        for n in [1usize, 4, 7, 30, 33] {
            let (x, y) = sample(n.max(12), |a, b| a - b * b, 10 + n as u64);
            let f = Regressor::fit(Algorithm::Polynomial, &x, &y, &params()).unwrap();
            let m = f.params();
            let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
            let phi: Vec<f64> = (0..m * n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let fast = residuals(&f, &phi, &y[..n]);
            assert_eq!(fast.len(), n);
            for (i, r) in fast.iter().enumerate() {
                let mut acc = 0.0;
                for (w, v) in f.weights.iter().zip(&phi[i * m..(i + 1) * m]) {
                    acc += w * v;
                }
                let plain = (f.y_mean + acc * f.y_scale - y[i]).abs();
                assert_eq!(r.to_bits(), plain.to_bits(), "n {n} sample {i}");
            }
        }
    }

    #[test]
    fn rejects_bad_samples() {
        let x = vec![vec![0.0, f64::NAN]; 20];
        let y = vec![0.0; 20];
        assert_eq!(
            Regressor::fit(Algorithm::Polynomial, &x, &y, &params()),
            Err(RegressError::NonFinite)
        );
        let x: Vec<Vec<f64>> = vec![];
        assert!(Regressor::fit(Algorithm::Polynomial, &x, &[], &params()).is_err());
        let m = Regressor::fit(
            Algorithm::Polynomial,
            &[vec![0.0], vec![1.0], vec![2.0]],
            &[0.0, 1.0, 2.0],
            &params(),
        );
        // degree 3 in 1 variable: 4 parameters, 3 samples
        assert!(matches!(m, Err(RegressError::TooFewSamples { .. })));
        let good = Regressor::fit(
            Algorithm::Polynomial,
            &sample(50, |a, _| a, 5).0,
            &sample(50, |a, _| a, 5).1,
            &params(),
        )
        .unwrap();
        assert!(good.predict(&[1.0]).is_nan());
    }
}
