//! The radial basis kernel loops: `sum_c w_c exp(-|z - c|^2 k)` (prediction) and the
//! features `exp(-|z - c|^2 k)` of every centre (fitting).
//!
//! Every centre's value is computed with the same operations in the same order as the
//! plain loop (`d = z_i - c_i; d2 += d * d` over the dimensions, then `exp(-d2 * k)`), and
//! the weighted sum has one fixed order ([`LANES`] partial sums, see [`rbf_sum`]) in both
//! paths: the results are bit-identical to the plain loop with `f64::exp`. Where
//! [`exp::available`] (x86-64 with FMA and AVX2, glibc) the loops run four centres per AVX2
//! lane group (eight per AVX-512 vector where the CPU also has AVX-512F, [`exp::avx512`]),
//! reading the centres dimension-major (`ct[i * k + c]`: coordinate i of centre c, k
//! centres) and evaluating exp with [`exp::exp_fma`]'s operations in each lane; elsewhere
//! a scalar loop with `f64::exp` over the row-major centres.

use super::exp;

/// The centres of a radial basis model in both layouts.
#[derive(Debug, Clone, Copy)]
pub(super) struct Centers<'a> {
    /// Row-major: centre c's coordinates at `[c * dim, (c + 1) * dim)`.
    pub rows: &'a [f64],
    /// Dimension-major: coordinate i of centre c at `i * k + c` (same data).
    pub cols: &'a [f64],
    /// Number of centres k.
    pub k: usize,
}

/// Partial sums of [`rbf_sum`]: centre c of the first `LANES * (k / LANES)` adds into
/// partial sum `c % LANES`.
pub(super) const LANES: usize = 8;

/// `acc + sum_c w_c exp(-|z - c|^2 kk)` in a fixed order: the first `8 (k / 8)` centres
/// into eight partial sums s_j (centre c into s_{c mod 8}, in order), then
/// `acc + (((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7)))`, then the remaining centres
/// one after another. Eight independent chains of additions instead of one: a single
/// chain of k dependent additions waited on the adder's latency (4 cycles each) and was
/// the longest path of a model evaluation; every path computes this same order.
#[inline]
pub(super) fn rbf_sum(acc: f64, z: &[f64], c: Centers<'_>, weights: &[f64], kk: f64) -> f64 {
    #[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
    if exp::available() && c.cols.len() == c.k * z.len() {
        if exp::avx512() {
            // SAFETY: `available()` and `avx512()` checked FMA, AVX2 and AVX-512F.
            return unsafe { avx512::rbf_sum(acc, z, c, weights, kk) };
        }
        // SAFETY: `available()` checked that the CPU has FMA and AVX2.
        return unsafe { avx2::rbf_sum(acc, z, c, weights, kk) };
    }
    scalar_sum(acc, z, c.rows, weights, kk)
}

/// The features `exp(-|z - c|^2 kk)` of every centre for each factor `kk` of `kks`:
/// `sink(i, c, e)` gets those of factor `kks[i]` for centres `c .. c + e.len()`, centre
/// by centre in order; each distance is computed once for all factors.
#[inline]
pub(super) fn rbf_features(
    z: &[f64],
    c: Centers<'_>,
    kks: &[f64],
    sink: impl FnMut(usize, usize, &[f64]),
) {
    #[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
    if exp::available() && c.cols.len() == c.k * z.len() {
        if exp::avx512() {
            // SAFETY: `available()` and `avx512()` checked FMA, AVX2 and AVX-512F.
            return unsafe { avx512::rbf_features(z, c, kks, sink) };
        }
        // SAFETY: `available()` checked that the CPU has FMA and AVX2.
        return unsafe { avx2::rbf_features(z, c, kks, sink) };
    }
    scalar_features(z, c.rows, kks, sink, 0, f64::exp)
}

/// The plain loop (row-major centres, `f64::exp`) in [`rbf_sum`]'s order.
fn scalar_sum(acc: f64, z: &[f64], rows: &[f64], w: &[f64], kk: f64) -> f64 {
    let dim = z.len().max(1);
    let k = (rows.len() / dim).min(w.len());
    let whole = k / LANES * LANES;
    let mut s = [0.0f64; LANES];
    for (c, (cr, w)) in rows.chunks_exact(dim).zip(w).take(whole).enumerate() {
        s[c % LANES] += w * (-dist2(z, cr) * kk).exp();
    }
    tail_sum(acc + combine(s), z, rows, &w[..k], whole, kk, f64::exp)
}

/// `acc` plus `w_c exp(-|z - c|^2 kk)` of the centres `from ..` (as many as `w` has), one
/// after another: the end of [`rbf_sum`]'s order in every path, with the path's exp.
#[inline(always)]
fn tail_sum(
    mut acc: f64,
    z: &[f64],
    rows: &[f64],
    w: &[f64],
    from: usize,
    kk: f64,
    exp: impl Fn(f64) -> f64,
) -> f64 {
    let dim = z.len().max(1);
    for (cr, w) in rows.chunks_exact(dim).zip(w).skip(from) {
        acc += w * exp(-dist2(z, cr) * kk);
    }
    acc
}

/// `((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))`.
#[inline(always)]
fn combine(s: [f64; LANES]) -> f64 {
    ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]))
}

/// The features of the centres `from ..`, centre by centre, with the path's exp: the
/// plain loop, and the vector paths' last centres (fewer than a vector).
#[inline(always)]
fn scalar_features(
    z: &[f64],
    rows: &[f64],
    kks: &[f64],
    mut sink: impl FnMut(usize, usize, &[f64]),
    from: usize,
    exp: impl Fn(f64) -> f64,
) {
    let dim = z.len().max(1);
    for (ci, c) in rows.chunks_exact(dim).enumerate().skip(from) {
        let d2 = dist2(z, c);
        for (i, kk) in kks.iter().enumerate() {
            sink(i, ci, &[exp(-d2 * kk)]);
        }
    }
}

#[inline(always)]
fn dist2(z: &[f64], c: &[f64]) -> f64 {
    let mut d2 = 0.0;
    for (a, b) in z.iter().zip(c) {
        let d = a - b;
        d2 += d * d;
    }
    d2
}

#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
mod avx2 {
    use super::{combine, exp, scalar_features, tail_sum, Centers, LANES};
    use std::arch::x86_64::*;

    /// exp of four lanes, lane by lane [`exp::exp_fma`]'s operations; lanes outside its
    /// fast path make the group go through the scalar function (which defers them to
    /// `f64::exp`).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn exp4(x: __m256d) -> __m256d {
        let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), x);
        let fast = _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_GE_OQ>(abs, _mm256_set1_pd(exp::FAST_MIN)),
            _mm256_cmp_pd::<_CMP_LT_OQ>(abs, _mm256_set1_pd(exp::FAST_MAX)),
        );
        if _mm256_movemask_pd(fast) != 0b1111 {
            return exp4_lanes(x);
        }
        let shift = _mm256_set1_pd(exp::SHIFT);
        let kd = _mm256_fmadd_pd(x, _mm256_set1_pd(exp::INV_LN2_N), shift);
        let ki = _mm256_castpd_si256(kd);
        let kd = _mm256_sub_pd(kd, shift);
        let r = _mm256_fmadd_pd(kd, _mm256_set1_pd(exp::NEG_LN2_HI_N), x);
        let r = _mm256_fmadd_pd(kd, _mm256_set1_pd(exp::NEG_LN2_LO_N), r);
        // table index 2 (k mod N): at most 2 (N - 1) + 1 < TABLE.len()
        let idx = _mm256_slli_epi64::<1>(_mm256_and_si256(ki, _mm256_set1_epi64x(exp::N_MASK)));
        let (tail, hi) = table_pairs(idx);
        let top = _mm256_slli_epi64::<{ 52 - exp::TABLE_BITS as i32 }>(ki);
        let scale = _mm256_castsi256_pd(_mm256_add_epi64(hi, top));
        let tail = _mm256_castsi256_pd(tail);
        let r2 = _mm256_mul_pd(r, r);
        let p23 = _mm256_fmadd_pd(r, _mm256_set1_pd(exp::C3), _mm256_set1_pd(exp::C2));
        let p45 = _mm256_fmadd_pd(r, _mm256_set1_pd(exp::C5), _mm256_set1_pd(exp::C4));
        let tmp = _mm256_fmadd_pd(p23, r2, _mm256_add_pd(tail, r));
        let tmp = _mm256_fmadd_pd(_mm256_mul_pd(r2, r2), p45, tmp);
        _mm256_fmadd_pd(scale, tmp, scale)
    }

    /// The table entries `(TABLE[i], TABLE[i + 1])` of every lane's index i (even, at most
    /// 2 (N - 1)), as two vectors: one 16-byte load per lane and two unpacks, in place of
    /// two gathers (see `avx512::table_pairs`); the same values.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn table_pairs(idx: __m256i) -> (__m256i, __m256i) {
        let mut ix = [0i64; 4];
        // SAFETY: `ix` holds four i64 (unaligned store).
        unsafe { _mm256_storeu_si256(ix.as_mut_ptr().cast(), idx) };
        let base = exp::TABLE.as_ptr();
        // SAFETY: every index is even and at most 2 (N - 1), so the pair at `base + index`
        // ends at most at entry 2N - 1: inside the table of 2N entries.
        let pair = |j: usize| unsafe {
            _mm_loadu_si128(
                base.add((ix[j] as usize) & (2 * exp::N_MASK as usize))
                    .cast(),
            )
        };
        // (lane 0, lane 2) and (lane 1, lane 3): the unpacks pair the 128-bit halves
        let a = _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(pair(0)), pair(2));
        let b = _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(pair(1)), pair(3));
        (_mm256_unpacklo_epi64(a, b), _mm256_unpackhi_epi64(a, b))
    }

    /// exp of four lanes one by one with [`exp::exp_fma`]: [`exp4`]'s rare lanes outside the
    /// fast path, out of line so that `exp4` stays small enough to be inlined.
    #[target_feature(enable = "avx2,fma")]
    #[cold]
    #[inline(never)]
    fn exp4_lanes(x: __m256d) -> __m256d {
        let mut v = [0.0f64; 4];
        // SAFETY: `v` holds four f64 (unaligned store).
        unsafe { _mm256_storeu_pd(v.as_mut_ptr(), x) };
        for e in v.iter_mut() {
            *e = exp::exp_fma(*e);
        }
        _mm256_set_pd(v[3], v[2], v[1], v[0])
    }

    /// `|z - c|^2` of the `4 G` centres from `c0` on, one lane per centre (dimension by
    /// dimension, as the plain loop); two groups at a time share the loads of z and the
    /// loop overhead.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn dist2_groups<const G: usize>(z: &[f64], cols: &[f64], k: usize, c0: usize) -> [__m256d; G] {
        let mut d2 = [_mm256_setzero_pd(); G];
        for (zi, row) in z.iter().zip(cols.chunks_exact(k.max(1))) {
            let zv = _mm256_set1_pd(*zi);
            let s = &row[c0..c0 + 4 * G];
            for (acc, s) in d2.iter_mut().zip(s.chunks_exact(4)) {
                let d = _mm256_sub_pd(zv, _mm256_set_pd(s[3], s[2], s[1], s[0]));
                *acc = _mm256_add_pd(*acc, _mm256_mul_pd(d, d));
            }
        }
        d2
    }

    /// Calls `sink(c0, d2)` with `d2` = `|z - c|^2` of centres `c0 .. c0 + 4`, for every
    /// whole group of four of the first `k` centres, in order. One loop with the sink
    /// inlined into it (a generic, not a call per group): the per-group call cost more
    /// than the exp (its result went through the stack, the constants were reloaded) and
    /// kept consecutive groups from overlapping.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn for_each_group(z: &[f64], c: Centers<'_>, k: usize, mut sink: impl FnMut(usize, __m256d)) {
        let groups = k / 4;
        for p in 0..groups / 2 {
            let [a, b] = dist2_groups::<2>(z, c.cols, c.k, 8 * p);
            sink(8 * p, a);
            sink(8 * p + 4, b);
        }
        if groups % 2 == 1 {
            let c0 = 4 * (groups - 1);
            let [a] = dist2_groups::<1>(z, c.cols, c.k, c0);
            sink(c0, a);
        }
    }

    /// `exp(-d2 kk)` of four lanes, in a register.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn kernel4v(d2: __m256d, kk: f64) -> __m256d {
        let neg = _mm256_xor_pd(d2, _mm256_set1_pd(-0.0));
        exp4(_mm256_mul_pd(neg, _mm256_set1_pd(kk)))
    }

    /// `exp(-d2 kk)` of four lanes.
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn kernel4(d2: __m256d, kk: f64) -> [f64; 4] {
        let e = kernel4v(d2, kk);
        let mut v = [0.0f64; 4];
        // SAFETY: `v` holds four f64 (unaligned store).
        unsafe { _mm256_storeu_pd(v.as_mut_ptr(), e) };
        v
    }

    #[target_feature(enable = "avx2,fma")]
    pub(super) fn rbf_sum(acc: f64, z: &[f64], c: Centers<'_>, w: &[f64], kk: f64) -> f64 {
        let k = c.k.min(w.len());
        let whole = k / LANES * LANES;
        // partial sums of centres 8p .. 8p + 4 (lo) and 8p + 4 .. 8p + 8 (hi): the lanes of
        // `lo` are s0..s3, of `hi` s4..s7; each lane w_c e_c added in order
        let (mut lo, mut hi) = (_mm256_setzero_pd(), _mm256_setzero_pd());
        for_each_group(z, c, whole, |c0, d2| {
            let e = kernel4v(d2, kk);
            // SAFETY: c0 + 4 <= whole <= w.len() (unaligned load of four f64).
            let wv = unsafe { _mm256_loadu_pd(w.as_ptr().add(c0)) };
            let p = _mm256_mul_pd(wv, e);
            if c0 % LANES == 0 {
                lo = _mm256_add_pd(lo, p);
            } else {
                hi = _mm256_add_pd(hi, p);
            }
        });
        let mut s = [0.0f64; LANES];
        // SAFETY: `s` holds eight f64 (two unaligned stores of four).
        unsafe {
            _mm256_storeu_pd(s.as_mut_ptr(), lo);
            _mm256_storeu_pd(s.as_mut_ptr().add(4), hi);
        }
        tail_sum(
            acc + combine(s),
            z,
            c.rows,
            &w[..k],
            whole,
            kk,
            exp::exp_fma,
        )
    }

    #[target_feature(enable = "avx2,fma")]
    pub(super) fn rbf_features(
        z: &[f64],
        c: Centers<'_>,
        kks: &[f64],
        mut sink: impl FnMut(usize, usize, &[f64]),
    ) {
        for_each_group(z, c, c.k, |c0, d2| {
            for (i, kk) in kks.iter().enumerate() {
                sink(i, c0, &kernel4(d2, *kk));
            }
        });
        scalar_features(z, c.rows, kks, sink, c.k / 4 * 4, exp::exp_fma);
    }
}

/// The AVX-512 paths: [`avx2`]'s operations on eight centres per vector. The partial
/// sums of [`rbf_sum`] are the eight lanes of one vector (centre c into lane c mod 8),
/// so the order is the same as the AVX2 path's two vectors of four.
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
mod avx512 {
    use super::{combine, exp, scalar_features, tail_sum, Centers, LANES};
    use std::arch::x86_64::*;

    /// exp of eight lanes, lane by lane [`exp::exp_fma`]'s operations (as `avx2::exp4`);
    /// lanes outside its fast path make the group go through the scalar function.
    #[target_feature(enable = "avx512f,avx2,fma")]
    #[inline]
    fn exp8(x: __m512d) -> __m512d {
        let abs = _mm512_abs_pd(x);
        let fast = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(abs, _mm512_set1_pd(exp::FAST_MIN))
            & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(abs, _mm512_set1_pd(exp::FAST_MAX));
        if fast != 0xff {
            return exp8_lanes(x);
        }
        let shift = _mm512_set1_pd(exp::SHIFT);
        let kd = _mm512_fmadd_pd(x, _mm512_set1_pd(exp::INV_LN2_N), shift);
        let ki = _mm512_castpd_si512(kd);
        let kd = _mm512_sub_pd(kd, shift);
        let r = _mm512_fmadd_pd(kd, _mm512_set1_pd(exp::NEG_LN2_HI_N), x);
        let r = _mm512_fmadd_pd(kd, _mm512_set1_pd(exp::NEG_LN2_LO_N), r);
        // table index 2 (k mod N): at most 2 (N - 1) + 1 < TABLE.len()
        let idx = _mm512_slli_epi64::<1>(_mm512_and_si512(ki, _mm512_set1_epi64(exp::N_MASK)));
        let (tail, hi) = table_pairs(idx);
        let top = _mm512_slli_epi64::<{ 52 - exp::TABLE_BITS }>(ki);
        let scale = _mm512_castsi512_pd(_mm512_add_epi64(hi, top));
        let tail = _mm512_castsi512_pd(tail);
        let r2 = _mm512_mul_pd(r, r);
        let p23 = _mm512_fmadd_pd(r, _mm512_set1_pd(exp::C3), _mm512_set1_pd(exp::C2));
        let p45 = _mm512_fmadd_pd(r, _mm512_set1_pd(exp::C5), _mm512_set1_pd(exp::C4));
        let tmp = _mm512_fmadd_pd(p23, r2, _mm512_add_pd(tail, r));
        let tmp = _mm512_fmadd_pd(_mm512_mul_pd(r2, r2), p45, tmp);
        _mm512_fmadd_pd(scale, tmp, scale)
    }

    /// The table entries `(TABLE[i], TABLE[i + 1])` of every lane's index i (even, at most
    /// 2 (N - 1)), as two vectors. Each lane's pair is one 16-byte load, and the pairs are
    /// split by two permutes, in place of two eight-lane gathers: on the AMD EPYC of the
    /// project machine `rbf_sum` took 104-107 ns a call with the gathers and 67-73 ns with
    /// these loads (`kernel_paths_timed`, alternated); the values are the same.
    #[target_feature(enable = "avx512f,avx2,fma")]
    #[inline]
    fn table_pairs(idx: __m512i) -> (__m512i, __m512i) {
        let mut ix = [0i64; 8];
        // SAFETY: `ix` holds eight i64 (unaligned store).
        unsafe { _mm512_storeu_si512(ix.as_mut_ptr().cast(), idx) };
        let base = exp::TABLE.as_ptr();
        // SAFETY: every index is even and at most 2 (N - 1), so the pair at `base + index`
        // ends at most at entry 2N - 1: inside the table of 2N entries.
        let pair = |j: usize| unsafe {
            _mm_loadu_si128(
                base.add((ix[j] as usize) & (2 * exp::N_MASK as usize))
                    .cast(),
            )
        };
        let four = |j: usize| {
            _mm512_inserti64x4::<1>(
                _mm512_castsi256_si512(_mm256_inserti128_si256::<1>(
                    _mm256_castsi128_si256(pair(j)),
                    pair(j + 1),
                )),
                _mm256_inserti128_si256::<1>(_mm256_castsi128_si256(pair(j + 2)), pair(j + 3)),
            )
        };
        // lanes 0-3 and 4-7 as (entry i, entry i + 1) pairs
        let (a, b) = (four(0), four(4));
        (
            _mm512_permutex2var_epi64(a, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), b),
            _mm512_permutex2var_epi64(a, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), b),
        )
    }

    /// exp of eight lanes one by one with [`exp::exp_fma`]: [`exp8`]'s rare lanes outside
    /// the fast path, out of line.
    #[target_feature(enable = "avx512f,avx2,fma")]
    #[cold]
    #[inline(never)]
    fn exp8_lanes(x: __m512d) -> __m512d {
        let mut v = [0.0f64; 8];
        // SAFETY: `v` holds eight f64 (unaligned store).
        unsafe { _mm512_storeu_pd(v.as_mut_ptr(), x) };
        for e in v.iter_mut() {
            *e = exp::exp_fma(*e);
        }
        // SAFETY: `v` holds eight f64 (unaligned load).
        unsafe { _mm512_loadu_pd(v.as_ptr()) }
    }

    /// `|z - c|^2` of the `8 G` centres from `c0` on, one lane per centre (dimension by
    /// dimension, as the plain loop: a product, then a sum, not fused).
    #[target_feature(enable = "avx512f,avx2,fma")]
    #[inline]
    fn dist2_groups<const G: usize>(z: &[f64], cols: &[f64], k: usize, c0: usize) -> [__m512d; G] {
        let mut d2 = [_mm512_setzero_pd(); G];
        for (zi, row) in z.iter().zip(cols.chunks_exact(k.max(1))) {
            let zv = _mm512_set1_pd(*zi);
            let s = &row[c0..c0 + 8 * G];
            for (acc, s) in d2.iter_mut().zip(s.chunks_exact(8)) {
                // SAFETY: `s` holds eight f64 (unaligned load).
                let cv = unsafe { _mm512_loadu_pd(s.as_ptr()) };
                let d = _mm512_sub_pd(zv, cv);
                *acc = _mm512_add_pd(*acc, _mm512_mul_pd(d, d));
            }
        }
        d2
    }

    /// Calls `sink(c0, d2)` with `d2` = `|z - c|^2` of centres `c0 .. c0 + 8`, for every
    /// whole group of eight of the first `k` centres, in order (two groups at a time).
    #[target_feature(enable = "avx512f,avx2,fma")]
    #[inline]
    fn for_each_group(z: &[f64], c: Centers<'_>, k: usize, mut sink: impl FnMut(usize, __m512d)) {
        let groups = k / 8;
        for p in 0..groups / 2 {
            let [a, b] = dist2_groups::<2>(z, c.cols, c.k, 16 * p);
            sink(16 * p, a);
            sink(16 * p + 8, b);
        }
        if groups % 2 == 1 {
            let c0 = 8 * (groups - 1);
            let [a] = dist2_groups::<1>(z, c.cols, c.k, c0);
            sink(c0, a);
        }
    }

    /// `exp(-d2 kk)` of eight lanes.
    #[target_feature(enable = "avx512f,avx2,fma")]
    #[inline]
    fn kernel8v(d2: __m512d, kk: f64) -> __m512d {
        let neg = _mm512_castsi512_pd(_mm512_xor_si512(
            _mm512_castpd_si512(d2),
            _mm512_set1_epi64(i64::MIN),
        ));
        exp8(_mm512_mul_pd(neg, _mm512_set1_pd(kk)))
    }

    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) fn rbf_sum(acc: f64, z: &[f64], c: Centers<'_>, w: &[f64], kk: f64) -> f64 {
        let k = c.k.min(w.len());
        let whole = k / LANES * LANES;
        // lane j is partial sum s_j: each w_c e_c of centre c = 8p + j added in order
        let mut s8 = _mm512_setzero_pd();
        for_each_group(z, c, whole, |c0, d2| {
            let e = kernel8v(d2, kk);
            // SAFETY: c0 + 8 <= whole <= w.len() (unaligned load of eight f64).
            let wv = unsafe { _mm512_loadu_pd(w.as_ptr().add(c0)) };
            s8 = _mm512_add_pd(s8, _mm512_mul_pd(wv, e));
        });
        let mut s = [0.0f64; LANES];
        // SAFETY: `s` holds eight f64 (unaligned store).
        unsafe { _mm512_storeu_pd(s.as_mut_ptr(), s8) };
        tail_sum(
            acc + combine(s),
            z,
            c.rows,
            &w[..k],
            whole,
            kk,
            exp::exp_fma,
        )
    }

    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) fn rbf_features(
        z: &[f64],
        c: Centers<'_>,
        kks: &[f64],
        mut sink: impl FnMut(usize, usize, &[f64]),
    ) {
        for_each_group(z, c, c.k, |c0, d2| {
            for (i, kk) in kks.iter().enumerate() {
                let mut v = [0.0f64; 8];
                // SAFETY: `v` holds eight f64 (unaligned store).
                unsafe { _mm512_storeu_pd(v.as_mut_ptr(), kernel8v(d2, *kk)) };
                sink(i, c0, &v);
            }
        });
        scalar_features(z, c.rows, kks, sink, c.k / 8 * 8, exp::exp_fma);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The kernels give exactly the plain loop's values, for every remainder of k / 4,
    /// with centres on the input (exp(-0)), far away (underflow) and in between.
    #[test]
    fn kernels_equal_the_plain_loop() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        for k in [1usize, 3, 4, 5, 8, 12, 15, 16, 17, 24, 63, 64] {
            for dim in [1usize, 2, 6] {
                let z: Vec<f64> = (0..dim).map(|_| rng.random_range(-2.0..2.0)).collect();
                let mut rows: Vec<f64> = (0..k * dim)
                    .map(|_| {
                        rng.random_range(-3.0..3.0)
                            * if rng.random::<f64>() < 0.05 {
                                40.0
                            } else {
                                1.0
                            }
                    })
                    .collect();
                rows[..dim].copy_from_slice(&z); // centre 0 on the input
                let mut cols = vec![0.0; k * dim];
                for c in 0..k {
                    for i in 0..dim {
                        cols[i * k + c] = rows[c * dim + i];
                    }
                }
                let w: Vec<f64> = (0..k).map(|_| rng.random_range(-1.0..1.0)).collect();
                let c = Centers {
                    rows: &rows,
                    cols: &cols,
                    k,
                };
                let kks = [0.5, 1.0 / 18.0];
                for kk in kks {
                    // the documented order, written out
                    let e: Vec<f64> = rows
                        .chunks_exact(dim)
                        .zip(&w)
                        .map(|(cr, w)| w * (-dist2(&z, cr) * kk).exp())
                        .collect();
                    let whole = k / 8 * 8;
                    let mut s = [0.0f64; 8];
                    for (ci, v) in e[..whole].iter().enumerate() {
                        s[ci % 8] += v;
                    }
                    let mut plain =
                        0.25 + (((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7])));
                    for v in &e[whole..] {
                        plain += v;
                    }
                    let scalar = scalar_sum(0.25, &z, &rows, &w, kk);
                    assert_eq!(scalar.to_bits(), plain.to_bits(), "k {k} dim {dim}");
                    assert_eq!(rbf_sum(0.25, &z, c, &w, kk).to_bits(), plain.to_bits());
                    // each vector path the machine has, not only the one `rbf_sum` picks
                    #[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
                    if exp::available() {
                        // SAFETY: the CPU has FMA and AVX2.
                        let v = unsafe { avx2::rbf_sum(0.25, &z, c, &w, kk) };
                        assert_eq!(v.to_bits(), plain.to_bits(), "avx2 k {k} dim {dim}");
                        if exp::avx512() {
                            // SAFETY: the CPU also has AVX-512F.
                            let v = unsafe { avx512::rbf_sum(0.25, &z, c, &w, kk) };
                            assert_eq!(v.to_bits(), plain.to_bits(), "avx512 k {k} dim {dim}");
                        }
                    }
                }
                // both factors at once, and each alone, give the plain loop's features
                let plain: Vec<Vec<u64>> = kks
                    .iter()
                    .map(|kk| {
                        let d = rows.chunks_exact(dim).map(|cr| dist2(&z, cr));
                        d.map(|d2| (-d2 * kk).exp().to_bits()).collect()
                    })
                    .collect();
                // path 0: `rbf_features`; 1: the scalar loop; 2: AVX2; 3: AVX-512
                let collect = |kks: &[f64], path: u8| {
                    let mut out = vec![vec![u64::MAX; k]; kks.len()];
                    let sink = |i: usize, c0: usize, e: &[f64]| {
                        for (o, v) in out[i][c0..c0 + e.len()].iter_mut().zip(e) {
                            *o = v.to_bits();
                        }
                    };
                    match path {
                        0 => rbf_features(&z, c, kks, sink),
                        #[cfg(all(
                            target_arch = "x86_64",
                            target_os = "linux",
                            target_env = "gnu"
                        ))]
                        // SAFETY: called only where the CPU has FMA and AVX2 (below).
                        2 => unsafe { avx2::rbf_features(&z, c, kks, sink) },
                        #[cfg(all(
                            target_arch = "x86_64",
                            target_os = "linux",
                            target_env = "gnu"
                        ))]
                        // SAFETY: called only where the CPU also has AVX-512F (below).
                        3 => unsafe { avx512::rbf_features(&z, c, kks, sink) },
                        _ => scalar_features(&z, &rows, kks, sink, 0, f64::exp),
                    }
                    out
                };
                let mut paths = vec![0, 1];
                if exp::available() {
                    paths.push(2);
                    if exp::avx512() {
                        paths.push(3);
                    }
                }
                for path in paths {
                    assert_eq!(collect(&kks, path), plain, "path {path} k {k} dim {dim}");
                    assert_eq!(collect(&kks[1..], path)[0], plain[1], "path {path} k {k}");
                }
            }
        }
    }
}
/// Timings of the vector paths (a benchmark, not run by default: `cargo test --release -p
/// eslas_amaf --lib kernel_paths_timed -- --ignored --nocapture`). Prints ns per call of
/// each path; asserts only that both give the same sums.
#[cfg(all(test, target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
mod timing {
    use super::*;

    #[test]
    #[ignore = "benchmark: run with --ignored --nocapture (release)"]
    fn kernel_paths_timed() {
        if !(exp::available() && exp::avx512()) {
            return;
        }
        // a CTF-sized model: 64 centres, 4 inputs + 2 outputs
        let (k, dim) = (64usize, 6usize);
        let rows: Vec<f64> = (0..k * dim)
            .map(|i| ((i * 37) % 19) as f64 * 0.2 - 1.8)
            .collect();
        let mut cols = vec![0.0; k * dim];
        for c in 0..k {
            for i in 0..dim {
                cols[i * k + c] = rows[c * dim + i];
            }
        }
        let w: Vec<f64> = (0..k).map(|i| (i as f64 * 0.1).sin()).collect();
        let c = Centers {
            rows: &rows,
            cols: &cols,
            k,
        };
        let z_of = |it: usize| [0.1 + (it % 7) as f64 * 0.01, -0.2, 0.3, 0.0, 0.5, -0.4];
        let mut sums = Vec::new();
        for path in 0..2 {
            let t = std::time::Instant::now();
            let mut s = 0.0;
            for it in 0..1_000_000 {
                // SAFETY: the CPU has FMA, AVX2 and AVX-512F (checked above).
                s += unsafe {
                    if path == 0 {
                        avx2::rbf_sum(0.0, &z_of(it), c, &w, 0.5)
                    } else {
                        avx512::rbf_sum(0.0, &z_of(it), c, &w, 0.5)
                    }
                };
            }
            let ns = t.elapsed().as_secs_f64() * 1e3;
            println!(
                "rbf_sum, {}: {ns:.1} ns per call",
                ["AVX2", "AVX-512"][path]
            );
            sums.push(s.to_bits());
        }
        for path in 0..2 {
            let t = std::time::Instant::now();
            let mut s = 0.0;
            for it in 0..300_000 {
                let mut out = [0.0; 128];
                let sink = |i: usize, c0: usize, e: &[f64]| {
                    out[i * 64 + c0..i * 64 + c0 + e.len()].copy_from_slice(e)
                };
                let kks = [0.5, 1.0 / 18.0];
                // SAFETY: the CPU has FMA, AVX2 and AVX-512F (checked above).
                unsafe {
                    if path == 0 {
                        avx2::rbf_features(&z_of(it), c, &kks, sink)
                    } else {
                        avx512::rbf_features(&z_of(it), c, &kks, sink)
                    }
                };
                s += out[5] + out[70];
            }
            let ns = t.elapsed().as_secs_f64() / 3e5 * 1e9;
            println!(
                "rbf_features (2 widths), {}: {ns:.1} ns per call",
                ["AVX2", "AVX-512"][path]
            );
            sums.push(s.to_bits());
        }
        assert_eq!((sums[0], sums[2]), (sums[1], sums[3]));
    }
}
