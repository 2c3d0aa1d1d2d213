//! The Gram matrix Phi^T Phi of the normal equations from the transposed design matrix,
//! bit-identical to nalgebra's product and computing only the half on and above the
//! diagonal.
//!
//! nalgebra multiplies dynamic matrices larger than 5 x 5 with matrixmultiply 0.3, whose
//! kernels give each element as blocks of `KC` = 256 samples: within a block one chain
//! of fused multiply-adds from zero in sample order, the blocks' sums then added in order
//! (C = AB of the first block, C + AB of each next). Where the CPU has FMA (its AVX2 and
//! AVX-512 kernels) the same chains are computed here, tile by tile with AVX2: element
//! (i, j) and (j, i) are the same chain (fma(a, b, c) = fma(b, a, c)), so the half below
//! the diagonal is copied instead of computed, and the design matrix is read in place
//! instead of being packed into panels first; where the CPU has AVX-512F, with eight rows
//! per vector (the same chains). Elsewhere (no FMA, or a matrix that nalgebra multiplies
//! without matrixmultiply) nalgebra's product itself.

use nalgebra::{DMatrix, DMatrixView};

/// `phi_t * phi_t^T` for the transposed design matrix `phi_t` (m features x n samples,
/// column-major: each sample's features contiguous), bit for bit nalgebra's
/// `&phi_t * phi_t.transpose()`.
pub(super) fn gram(phi_t: &DMatrix<f64>) -> DMatrix<f64> {
    let (m, n) = phi_t.shape();
    #[cfg(target_arch = "x86_64")]
    // m >= 8: a column tile; n > 5 and m > 5: nalgebra's product goes to matrixmultiply
    if m >= avx512::COLS && n > 5 && std::arch::is_x86_feature_detected!("avx512f") {
        let mut g = vec![0.0; m * m];
        // SAFETY: the CPU has AVX-512F (checked above).
        unsafe { avx512::gram_upper(phi_t.as_slice(), m, n, &mut g) };
        mirror(&mut g, m);
        return DMatrix::from_vec(m, m, g);
    }
    #[cfg(target_arch = "x86_64")]
    // m >= 8: a row tile; n > 5 and m > 5: nalgebra's product goes to matrixmultiply
    if m >= avx2::ROWS
        && n > 5
        && std::arch::is_x86_feature_detected!("fma")
        && std::arch::is_x86_feature_detected!("avx2")
    {
        let mut g = vec![0.0; m * m];
        // SAFETY: the CPU has FMA and AVX2 (checked above).
        unsafe { avx2::gram_upper(phi_t.as_slice(), m, n, &mut g) };
        mirror(&mut g, m);
        return DMatrix::from_vec(m, m, g);
    }
    let phi = DMatrixView::from_slice_with_strides(phi_t.as_slice(), n, m, m, 1);
    phi_t * phi
}

/// Samples per block of matrixmultiply's dgemm (`D_KC`).
#[cfg(target_arch = "x86_64")]
const KC: usize = 256;

/// The block order both vector paths keep: for each block of [`KC`] samples,
/// `block_sums(block, part)` writes the block's sum of every element on and above the
/// diagonal into `part` (column-major m x m); `g` gets the first block's sums, then each
/// next block's added (matrixmultiply's C = AB, then C + AB).
#[cfg(target_arch = "x86_64")]
fn by_blocks(
    x: &[f64],
    m: usize,
    n: usize,
    g: &mut [f64],
    mut block_sums: impl FnMut(&[f64], &mut [f64]),
) {
    let mut part = vec![0.0; m * m];
    for (b, k0) in (0..n).step_by(KC).enumerate() {
        block_sums(&x[k0 * m..(k0 + KC).min(n) * m], &mut part);
        if b == 0 {
            g.copy_from_slice(&part);
            continue;
        }
        for j in 0..m {
            for i in 0..=j {
                g[j * m + i] += part[j * m + i];
            }
        }
    }
}

/// Calls `tile(j0)` for the column tiles of `cols` columns from column `i0` on, the last
/// one moved left to end at column m (m >= `cols`): it recomputes elements of its
/// neighbour, the same values.
#[cfg(target_arch = "x86_64")]
fn column_tiles(m: usize, i0: usize, cols: usize, mut tile: impl FnMut(usize)) {
    let mut j0 = i0;
    loop {
        let js = j0.min(m - cols);
        tile(js);
        if js + cols >= m {
            break;
        }
        j0 += cols;
    }
}

/// Copies the half above the diagonal of the column-major m x m `g` below it.
#[cfg(target_arch = "x86_64")]
fn mirror(g: &mut [f64], m: usize) {
    for j in 0..m {
        for i in j + 1..m {
            g[j * m + i] = g[i * m + j];
        }
    }
}

/// The AVX-512 path: the same chains as [`avx2`] (and matrixmultiply's AVX-512 kernel),
/// eight rows per vector. A tile is 16 rows (two vectors; the last tile of rows is
/// masked to the rows left instead of being moved up, so no element is computed twice
/// along the rows) by 8 columns: 16 accumulators, two row vectors and a broadcast.
#[cfg(target_arch = "x86_64")]
mod avx512 {
    use std::arch::x86_64::*;

    /// Rows of a tile (two vectors of eight).
    const ROWS: usize = 16;
    /// Columns of a tile.
    pub(super) const COLS: usize = 8;

    /// The elements (i, j), j >= i, of `x x^T` into `g` (column-major m x m; `x` m x n
    /// column-major, m >= [`COLS`]); other elements of `g` are left unspecified.
    #[target_feature(enable = "avx512f")]
    pub(super) fn gram_upper(x: &[f64], m: usize, n: usize, g: &mut [f64]) {
        // Row tiles of 16 from the top, the last one masked; column tiles of 8 from the
        // tile's first row on (`column_tiles`)
        super::by_blocks(x, m, n, g, |block, part| {
            for i0 in (0..m).step_by(ROWS) {
                let rows = (m - i0).min(ROWS);
                // (closures inherit the function's target features)
                super::column_tiles(m, i0, COLS, |j0| {
                    if rows > 8 {
                        tile::<2>(block, m, i0, rows, j0, part)
                    } else {
                        tile::<1>(block, m, i0, rows, j0, part)
                    }
                });
            }
        });
    }

    /// Rows `i0 .. i0 + rows` (at most 8 H) x columns `j0 .. j0 + 8` of `block block^T`
    /// (one chain of fused multiply-adds per element, sample by sample) into `out`
    /// (column-major m x m).
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn tile<const H: usize>(
        block: &[f64],
        m: usize,
        i0: usize,
        rows: usize,
        j0: usize,
        out: &mut [f64],
    ) {
        // lanes of each row vector that hold rows of the tile
        let masks: [__mmask8; H] =
            std::array::from_fn(|h| (((1u32 << (rows - 8 * h).min(8)) - 1) & 0xff) as __mmask8);
        let mut acc = [[_mm512_setzero_pd(); H]; COLS];
        for col in block.chunks_exact(m) {
            // SAFETY: lane l of vector h is read only if its mask bit is set, that is if
            // i0 + 8 h + l < i0 + rows <= m: inside `col`.
            let a: [__m512d; H] = std::array::from_fn(|h| unsafe {
                _mm512_maskz_loadu_pd(masks[h], col.as_ptr().add(i0 + 8 * h))
            });
            let b = &col[j0..j0 + COLS];
            for (acc, bj) in acc.iter_mut().zip(b) {
                let bv = _mm512_set1_pd(*bj);
                for (acc, a) in acc.iter_mut().zip(&a) {
                    *acc = _mm512_fmadd_pd(*a, bv, *acc);
                }
            }
        }
        for (t, acc) in acc.iter().enumerate() {
            let o = &mut out[(j0 + t) * m..(j0 + t + 1) * m];
            for (h, acc) in acc.iter().enumerate() {
                // SAFETY: as the loads: only the lanes of rows < i0 + rows <= m are stored.
                unsafe { _mm512_mask_storeu_pd(o.as_mut_ptr().add(i0 + 8 * h), masks[h], *acc) };
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use std::arch::x86_64::*;

    /// Rows of a tile (two vectors of four).
    pub(super) const ROWS: usize = 8;
    /// Columns of a tile: 2 x 6 accumulators, two row vectors and a broadcast fill 15 of
    /// the 16 registers.
    const COLS: usize = 6;

    /// The elements (i, j), j >= i, of `x x^T` into `g` (column-major m x m; `x` m x n
    /// column-major, m >= [`ROWS`]); other elements of `g` are left unspecified.
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn gram_upper(x: &[f64], m: usize, n: usize, g: &mut [f64]) {
        // Row tiles of 8 from the top, the last one moved up to end at row m; column tiles
        // of 6 from the tile's first row on (`column_tiles`). Moved tiles recompute
        // elements of their neighbours (the same values): each block's sums go to the
        // block's part first and are added to `g` once (`by_blocks`).
        let mut rows: Vec<usize> = (0..m / ROWS).map(|t| t * ROWS).collect();
        if !m.is_multiple_of(ROWS) {
            rows.push(m - ROWS);
        }
        super::by_blocks(x, m, n, g, |block, part| {
            for &i0 in &rows {
                super::column_tiles(m, i0, COLS, |j0| tile(block, m, i0, j0, part));
            }
        });
    }

    /// Rows `i0 .. i0 + 8` x columns `j0 .. j0 + 6` of `block block^T` (one chain of fused
    /// multiply-adds per element, sample by sample) into `out` (column-major m x m).
    #[target_feature(enable = "avx2,fma")]
    #[inline]
    fn tile(block: &[f64], m: usize, i0: usize, j0: usize, out: &mut [f64]) {
        let mut acc = [[_mm256_setzero_pd(); 2]; COLS];
        for col in block.chunks_exact(m) {
            let a = &col[i0..i0 + ROWS];
            let a0 = _mm256_set_pd(a[3], a[2], a[1], a[0]);
            let a1 = _mm256_set_pd(a[7], a[6], a[5], a[4]);
            let b = &col[j0..j0 + COLS];
            for (acc, bj) in acc.iter_mut().zip(b) {
                let bv = _mm256_set1_pd(*bj);
                acc[0] = _mm256_fmadd_pd(a0, bv, acc[0]);
                acc[1] = _mm256_fmadd_pd(a1, bv, acc[1]);
            }
        }
        for (t, acc) in acc.iter().enumerate() {
            let o = &mut out[(j0 + t) * m + i0..(j0 + t) * m + i0 + ROWS];
            // SAFETY: `o` holds eight f64 (unaligned stores).
            unsafe {
                _mm256_storeu_pd(o.as_mut_ptr(), acc[0]);
                _mm256_storeu_pd(o.as_mut_ptr().add(4), acc[1]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The Gram matrix equals nalgebra's product bit for bit: sizes with and without
    /// remainders of the tiles and of the 256-sample blocks, small ones that nalgebra
    /// multiplies itself, and features of very different magnitudes (as radial basis
    /// features far from every centre).
    #[test]
    fn gram_equals_the_nalgebra_product() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        for (m, n) in [
            (3, 40),
            (8, 5),
            (8, 6),
            (9, 300),
            (16, 300),
            (17, 513),
            (20, 256),
            (35, 257),
            (71, 1600),
            (84, 1999),
        ] {
            let phi_t = DMatrix::from_fn(m, n, |_, _| {
                rng.random_range(-2.0..2.0) * 10f64.powi(rng.random_range(-8..3))
            });
            let phi = DMatrixView::from_slice_with_strides(phi_t.as_slice(), n, m, m, 1);
            let want = &phi_t * phi;
            let got = gram(&phi_t);
            assert_eq!(got.shape(), (m, m));
            for (a, b) in got.iter().zip(want.iter()) {
                assert_eq!(a.to_bits(), b.to_bits(), "m {m} n {n}");
            }
            // each vector path the machine has, not only the one `gram` picks
            #[cfg(target_arch = "x86_64")]
            for path in 0..2 {
                let has = if path == 0 {
                    m >= avx2::ROWS
                        && std::arch::is_x86_feature_detected!("fma")
                        && std::arch::is_x86_feature_detected!("avx2")
                } else {
                    m >= avx512::COLS && std::arch::is_x86_feature_detected!("avx512f")
                };
                if !has || n <= 5 {
                    continue;
                }
                let mut g = vec![0.0; m * m];
                // SAFETY: the CPU has the path's features (checked above).
                unsafe {
                    if path == 0 {
                        avx2::gram_upper(phi_t.as_slice(), m, n, &mut g)
                    } else {
                        avx512::gram_upper(phi_t.as_slice(), m, n, &mut g)
                    }
                }
                mirror(&mut g, m);
                for (a, b) in g.iter().zip(want.iter()) {
                    assert_eq!(a.to_bits(), b.to_bits(), "path {path} m {m} n {n}");
                }
            }
        }
    }
}

/// Timings of the vector paths (a benchmark, not run by default: `cargo test --release -p
/// eslas_amaf --lib gram_paths_timed -- --ignored --nocapture`). Prints us per Gram matrix
/// of a CTF-sized design (71 features x 2,000 samples); asserts only equal results.
#[cfg(all(test, target_arch = "x86_64"))]
mod timing {
    use super::*;

    #[test]
    #[ignore = "benchmark: run with --ignored --nocapture (release)"]
    fn gram_paths_timed() {
        if !(std::arch::is_x86_feature_detected!("fma")
            && std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("avx512f"))
        {
            return;
        }
        let (m, n) = (71, 2000);
        let phi_t = DMatrix::from_fn(m, n, |i, j| ((i * 7 + j * 13) % 17) as f64 * 0.1 - 0.8);
        let mut out = Vec::new();
        for path in 0..2 {
            let t = std::time::Instant::now();
            let mut g = vec![0.0; m * m];
            for _ in 0..200 {
                // SAFETY: the CPU has FMA, AVX2 and AVX-512F (checked above).
                unsafe {
                    if path == 0 {
                        avx2::gram_upper(phi_t.as_slice(), m, n, &mut g)
                    } else {
                        avx512::gram_upper(phi_t.as_slice(), m, n, &mut g)
                    }
                };
            }
            let us = t.elapsed().as_secs_f64() / 200.0 * 1e6;
            println!(
                "gram_upper 71 x 2000, {}: {us:.1} us",
                ["AVX2", "AVX-512"][path]
            );
            mirror(&mut g, m);
            out.push(g);
        }
        assert_eq!(out[0], out[1]);
    }
}
