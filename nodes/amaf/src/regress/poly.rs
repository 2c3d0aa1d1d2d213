//! The polynomial kernel loop: the four partial sums of a polynomial model's sum of terms
//! (`Regressor::predict`).
//!
//! Term t is `w_t * pw[i_0] * pw[i_1] * ...`, multiplied left to right over its factor
//! list (`PolyTerms`), and adds into partial sum s_{t mod 4}, the terms in order. Where the
//! CPU has AVX2, four consecutive terms are one vector: lane j holds term 4g + j, and each
//! factor of the four is loaded from `pw` by its index ([`lanes`]: the factor lists
//! transposed) into one vector. Every lane does the scalar loop's operations in the scalar
//! loop's order (one multiplication per factor, one addition per term into its own partial
//! sum), so the sums are bit-identical to the plain loop. The scalar loop's
//! data-dependent branches and bounds checks were a third of a model evaluation; the
//! four loads of a factor are scalar loads, not a gather instruction, which was slower on
//! the AMD EPYC of the project machine (an end-to-end run took 9 % more CPU).

/// The factor lists of the first `4 (terms / 4)` terms transposed for the vector path:
/// factor f of the four terms of group g at `(g * stride + f) * 4 ..`, one `i32` index
/// into the powers per lane. `idx` holds `stride` factors per term.
pub(super) fn lanes(idx: &[u16], stride: usize) -> Vec<i32> {
    let st = stride.max(1);
    let groups = idx.len() / st / 4;
    let mut out = Vec::with_capacity(groups * st * 4);
    for g in 0..groups {
        for f in 0..st {
            for j in 0..4 {
                out.push(i32::from(idx[(4 * g + j) * st + f]));
            }
        }
    }
    out
}

/// The partial sums `[s0, s1, s2, s3]` of the terms `0 .. w.len()` (`w.len()` a multiple
/// of 4; the weights of those terms): term t into `s_{t mod 4}`, in order. `idx` holds the
/// factor lists (`stride` per term), `lanes` the same transposed ([`lanes`]); `max_index`
/// is the largest index of `idx`.
#[inline]
pub(super) fn partial_sums(
    pw: &[f64],
    idx: &[u16],
    lanes: &[i32],
    max_index: usize,
    stride: usize,
    w: &[f64],
) -> [f64; 4] {
    let st = stride.max(1);
    let groups = w.len() / 4;
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2")
        && max_index < pw.len()
        && lanes.len() >= groups * st * 4
    {
        // SAFETY: the CPU has AVX2; every loaded index is at most `max_index` <
        // `pw.len()`, and `lanes` holds `st * 4` indices for each of the `groups` groups.
        return unsafe {
            match st {
                1 => avx2::sums::<1>(pw, lanes, w),
                2 => avx2::sums::<2>(pw, lanes, w),
                3 => avx2::sums::<3>(pw, lanes, w),
                4 => avx2::sums::<4>(pw, lanes, w),
                5 => avx2::sums::<5>(pw, lanes, w),
                _ => scalar(pw, idx, st, w),
            }
        };
    }
    let _ = (lanes, max_index);
    scalar(pw, idx, st, w)
}

/// One term: its weight `w` times the powers its factor list `t` indexes, left to right
/// (an index past `pw` counts as 1).
#[inline]
pub(super) fn term(pw: &[f64], t: &[u16], w: f64) -> f64 {
    let mut v = w;
    for j in t {
        v *= pw.get(*j as usize).copied().unwrap_or(1.0);
    }
    v
}

/// The plain loop of [`partial_sums`].
fn scalar(pw: &[f64], idx: &[u16], st: usize, w: &[f64]) -> [f64; 4] {
    let mut s = [0.0f64; 4];
    for (t4, w4) in idx.chunks_exact(4 * st).zip(w.chunks_exact(4)) {
        for ((si, t), w) in s.iter_mut().zip(t4.chunks_exact(st)).zip(w4) {
            *si += term(pw, t, *w);
        }
    }
    s
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    /// [`super::partial_sums`] with `ST` factors per term, four terms per vector (the
    /// factor count a constant, so that its loop unrolls).
    ///
    /// # Safety
    /// The CPU has AVX2; `lanes` holds `ST * 4` indices for each group of four weights of
    /// `w`, each less than `pw.len()`.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn sums<const ST: usize>(pw: &[f64], lanes: &[i32], w: &[f64]) -> [f64; 4] {
        let mut s = _mm256_setzero_pd();
        for (g, w4) in w.chunks_exact(4).enumerate() {
            // SAFETY: `w4` holds four f64 (unaligned load).
            let mut v = unsafe { _mm256_loadu_pd(w4.as_ptr()) };
            for f in 0..ST {
                let at = (g * ST + f) * 4;
                // SAFETY: `at + 4 <= lanes.len()` (the caller's bound on `lanes`); every
                // index is less than `pw.len()`.
                let p = unsafe {
                    let l = lanes.get_unchecked(at..at + 4);
                    let b = pw.as_ptr();
                    _mm256_set_pd(
                        *b.add(l[3] as usize),
                        *b.add(l[2] as usize),
                        *b.add(l[1] as usize),
                        *b.add(l[0] as usize),
                    )
                };
                v = _mm256_mul_pd(v, p);
            }
            s = _mm256_add_pd(s, v);
        }
        let mut out = [0.0f64; 4];
        // SAFETY: `out` holds four f64 (unaligned store).
        unsafe { _mm256_storeu_pd(out.as_mut_ptr(), s) };
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The vector path gives the plain loop's sums bit for bit, for every stride the
    /// degrees give and with padded (index 0) factors.
    #[test]
    fn vector_sums_equal_the_plain_loop() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for st in 1..=6usize {
            for terms in [4usize, 8, 12, 40, 84] {
                let pw: Vec<f64> = (0..48)
                    .map(|i| {
                        if i % 6 == 0 {
                            1.0
                        } else {
                            rng.random_range(-3.0..3.0)
                        }
                    })
                    .collect();
                let idx: Vec<u16> = (0..terms * st)
                    .map(|_| rng.random_range(0..48u16))
                    .collect();
                let w: Vec<f64> = (0..terms).map(|_| rng.random_range(-2.0..2.0)).collect();
                let l = lanes(&idx, st);
                let max = idx.iter().copied().max().unwrap_or(0) as usize;
                let fast = partial_sums(&pw, &idx, &l, max, st, &w);
                let plain = scalar(&pw, &idx, st, &w);
                for (a, b) in fast.iter().zip(&plain) {
                    assert_eq!(a.to_bits(), b.to_bits(), "stride {st}, {terms} terms");
                }
            }
        }
    }
}
