//! The matrix exponential `e^A` by scaling and squaring with a diagonal Padé approximant.
//!
//! This is Higham's method (2005) with the refinements of Al-Mohy & Higham (2009): the Padé degree
//! `m ∈ {3, 5, 7, 9, 13}` and the number of squarings `s` are chosen from the quantities
//! `d_p = ‖A^p‖₁^{1/p}`, which for non-normal matrices can be far smaller than `‖A‖₁` and so avoid
//! over-scaling (the loss of accuracy that hurts the classic algorithm on matrices such as
//! `[[1, 1e8], [0, 1]]`). After that, the extra squarings `ℓ` that the backward error bound of the
//! truncated series demands are added (Al-Mohy & Higham's `ℓ` correction, computed from
//! `‖ |A|^{2m+1} ‖₁` by matrix-vector products).
//!
//! Why our own code rather than nalgebra's `exp()`: nalgebra's version is accurate, but it
//! `unwrap`s internally (a path to a panic on pathological input), reports nothing about the work
//! it did, and forms more matrix powers than needed. Here the work is bounded and reported
//! ([`ExpmInfo`]), `d_8` and `d_10` use rigorous upper bounds from the powers we already have, and
//! a non-finite result is an error, not a silent `inf`. Tests compare both against scipy and
//! against 40-digit references (`tests/expm.rs`).
//!
//! # Block-triangular inputs (ZOH)
//! The core works on the top rows `T = [A₁₁, A₁₂]` (n × N) of an N × N matrix
//! `M = [[A₁₁, A₁₂], [0, 0]]` whose last `N − n` rows are zero; a square `A` is the case `N = n`.
//! Every power of `M` keeps the zero bottom rows, the Padé polynomials have bottom rows
//! `[0, c I]` with a known scalar `c`, the denominator solve reduces to the leading n × n block
//! and `e^M = [[Φ, Γ], [0, I]]` squares as `[[Φ², Φ Γ + Γ], [0, I]]`. So ZOH at n states and m
//! inputs costs products of n × n by n × (n + m) instead of (n + m)², with the same Padé degree
//! and squarings as the full matrix (its 1-norms are those of the top rows).
//!
//! # References
//! * N. J. Higham, "The scaling and squaring method for the matrix exponential revisited",
//!   SIAM J. Matrix Anal. Appl. 26(4), 1179–1193, 2005.
//! * A. H. Al-Mohy, N. J. Higham, "A new scaling and squaring algorithm for the matrix
//!   exponential", SIAM J. Matrix Anal. Appl. 31(3), 970–989, 2009.

use crate::error::{Error, Result};
use crate::validate;
use nalgebra::{DMatrix, DMatrixView, DMatrixViewMut};
use serde::{Deserialize, Serialize};

/// What the exponential did: Padé degree, number of squarings and the 1-norm of the input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ExpmInfo {
    /// Degree `m` of the diagonal Padé approximant used (0 for the 1x1, zero and diagonal shortcuts).
    pub pade_degree: usize,
    /// Number of squarings `s` (the input was scaled by `2^-s`).
    pub squarings: u32,
    /// `‖A‖₁` of the input.
    pub one_norm: f64,
}

/// Largest `θ_m` such that the degree-`m` Padé approximant has backward error at most `2^-53` for
/// `‖A‖ ≤ θ_m` (Higham 2005, Table 2.3; `θ_13 = 4.25` as in Al-Mohy & Higham 2009, Table 3.1,
/// because the `ℓ` correction covers the rest).
const THETA3: f64 = 1.495_585_217_958_292e-2;
const THETA5: f64 = 2.539_398_330_063_23e-1;
const THETA7: f64 = 9.504_178_996_162_932e-1;
const THETA9: f64 = 2.097_847_961_257_068e0;
const THETA13: f64 = 4.25;

/// Bound on the squarings: `2^-s ‖A‖` reaches `θ_13` for every finite `‖A‖ < 2^1024` with
/// `s ≤ 1024`, and `ℓ` adds fewer than 100 more.
const MAX_SQUARINGS: u32 = 1200;

const B3: [f64; 4] = [120.0, 60.0, 12.0, 1.0];
const B5: [f64; 6] = [30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0];
const B7: [f64; 8] = [17_297_280.0, 8_648_640.0, 1_995_840.0, 277_200.0, 25_200.0, 1_512.0, 56.0, 1.0];
const B9: [f64; 10] = [
    17_643_225_600.0,
    8_821_612_800.0,
    2_075_673_600.0,
    302_702_400.0,
    30_270_240.0,
    2_162_160.0,
    110_880.0,
    3_960.0,
    90.0,
    1.0,
];
const B13: [f64; 14] = [
    64_764_752_532_480_000.0,
    32_382_376_266_240_000.0,
    7_771_770_303_897_600.0,
    1_187_353_796_428_800.0,
    129_060_195_264_000.0,
    10_559_470_521_600.0,
    670_442_572_800.0,
    33_522_128_640.0,
    1_323_241_920.0,
    40_840_800.0,
    960_960.0,
    16_380.0,
    182.0,
    1.0,
];

/// Matrix exponential `e^A` of a square, finite matrix.
///
/// # When to use
/// Any dense `e^{A t}`; ZOH discretization calls it on the block matrix `[[A, B], [0, 0]]·Ts`
/// (see [`crate::discretize()`]). Accuracy is that of scipy's `expm` and MATLAB's `expm`
/// (relative error a small multiple of `cond(exp, A)·eps`).
///
/// # Errors
/// [`Error::Shape`] / [`Error::Empty`] unless `A` is square and non-empty, [`Error::NonFinite`]
/// for NaN/inf entries, [`Error::Overflow`] when `e^A` does not fit in `f64`.
///
/// # Examples
/// ```
/// use luenberger::discretize::expm;
/// use nalgebra::dmatrix;
/// // A nilpotent matrix: e^A = I + A exactly.
/// let e = expm(&dmatrix![0.0, 2.0; 0.0, 0.0])?;
/// assert!((e - dmatrix![1.0, 2.0; 0.0, 1.0]).norm() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// Higham (2005); Al-Mohy & Higham (2009) — see the module documentation.
pub fn expm(a: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    expm_with_info(a).map(|(e, _)| e)
}

/// [`expm`] plus what it did (Padé degree, squarings, `‖A‖₁`).
///
/// # Errors
/// As [`expm`].
pub fn expm_with_info(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, ExpmInfo)> {
    validate::square("A", a)?;
    validate::finite("A", a)?;
    expm_core(a, Kernel::Auto)
}

/// Top n rows `[Φ, Γ]` of `e^M` for `M = [[A₁₁, A₁₂], [0, 0]]` given by its top rows
/// `t = [A₁₁, A₁₂]` (n × N, N ≥ n); the bottom rows of `e^M` are `[0, I]`. See the module
/// documentation; the result equals that of [`expm_with_info`] on the full N × N matrix.
///
/// # Errors
/// [`Error::Shape`] / [`Error::Empty`] unless `t` is non-empty with at least as many columns as
/// rows, otherwise as [`expm`].
pub(crate) fn expm_block_top(t: &DMatrix<f64>) -> Result<(DMatrix<f64>, ExpmInfo)> {
    validate::non_empty("[A11, A12]", t)?;
    if t.nrows() > t.ncols() {
        return Err(Error::Shape {
            what: "[A11, A12]",
            expected: format!("at most {} rows", t.ncols()),
            actual_rows: t.nrows(),
            actual_cols: t.ncols(),
        });
    }
    validate::finite("[A11, A12]", t)?;
    expm_core(t, Kernel::Auto)
}

/// Which product kernel the core uses: [`Kernel::Auto`] takes the fixed-size register kernels of
/// [`small`] for n ≤ [`small::MAX`] and nalgebra's `gemm` (matrixmultiply) above; `General`
/// always takes `gemm` (the tests check that both give the same result to round-off).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kernel {
    Auto,
    #[cfg_attr(not(test), allow(dead_code))]
    General,
}

/// The algorithm on top rows `a` (n × N); the input is finite and non-empty.
///
/// All intermediate matrices live in one preallocated workspace of column-major n × N slices
/// (A², A⁴, A⁶, A⁸, |A| by rows and two scratch blocks) plus the output; nothing is allocated after that.
fn expm_core(a: &DMatrix<f64>, kernel: Kernel) -> Result<(DMatrix<f64>, ExpmInfo)> {
    let (n, big) = a.shape();
    // Column sums of the top rows are those of the full matrix (its bottom rows are zero).
    let one_norm = norm1(a.as_slice(), n);
    let info = |m, s| ExpmInfo { pade_degree: m, squarings: s, one_norm };
    if big == 1 {
        let e = DMatrix::from_element(1, 1, a[(0, 0)].exp());
        return finite_result(e).map(|e| (e, info(0, 0)));
    }
    if one_norm == 0.0 {
        return Ok((DMatrix::identity(n, big), info(0, 0)));
    }
    if (0..big).all(|j| (0..n).all(|i| i == j || a[(i, j)] == 0.0)) {
        // Diagonal: exact entrywise; squaring would lose ~s·eps on the small diagonal entries.
        let e = DMatrix::from_fn(n, big, |i, j| if i == j { a[(i, i)].exp() } else { 0.0 });
        return finite_result(e).map(|e| (e, info(0, 0)));
    }
    if !one_norm.is_finite() {
        // Entries near f64::MAX: the norm already overflows, and so would any e^A worth computing.
        return Err(Error::Overflow { what: "matrix exponential (the 1-norm of A overflows)" });
    }

    let nc = n * big;
    let a = a.as_slice();
    let mul =
        |x: &[f64], y: &[f64], yc: f64, alpha: f64, out: &mut [f64]| mul_top(kernel, n, x, y, yc, alpha, out);
    let mut work = vec![0.0; 7 * nc + 6 * big];
    let (mats, vecs) = work.split_at_mut(7 * nc);
    let [a2, a4, a6, a8, t1, t2, abs_rows] = split_chunks(mats, nc);
    let [v1, v2, v3, v4, v5, v6] = split_chunks(vecs, big);
    let mut out = vec![0.0; nc];

    mul(a, a, 0.0, 1.0, a2);
    mul(a2, a2, 0.0, 1.0, a4);
    let n2 = norm1(a2, n);
    let n4 = norm1(a4, n);
    let overflow = || Error::Overflow { what: "matrix exponential (the powers of A overflow)" };
    if !(n2.is_finite() && n4.is_finite()) {
        // ‖A‖ beyond ~1e77: e^A cannot be represented either (or A is nilpotent-like with
        // astronomically large entries, which the Padé step could not resolve in f64 anyway).
        return Err(overflow());
    }
    // Fourth and eighth roots by repeated square roots (correctly rounded each, so within an ulp
    // of `powf` and several times cheaper).
    let d4 = n4.sqrt().sqrt();
    // ‖A⁶‖ ≤ ‖A⁴‖‖A²‖: an upper bound keeps the choice safe without forming A⁶ yet. eta1 is
    // only compared with θ₃ < θ₅: when d4 alone exceeds θ₅ the bound (a `powf`) is not needed.
    let eta1 = if d4 > THETA5 { d4 } else { d4.max((n4 * n2).powf(1.0 / 6.0)) };
    let mut abs_powers = AbsPowerNorms::new(a, n, abs_rows, v1, v2);
    let finish = |out: Vec<f64>, t1: &mut [f64], t2: &mut [f64], m: usize, s: u32| {
        solve_and_square(kernel, n, out, t1, t2, s).map(|e| (e, info(m, s)))
    };
    if eta1 <= THETA3 && ell(&mut abs_powers, one_norm, 3, 0) == 0 {
        pade_low(kernel, n, a, &[&*a2], &B3, t1, t2, &mut out);
        return finish(out, t1, t2, 3, 0);
    }
    if eta1 <= THETA5 && ell(&mut abs_powers, one_norm, 5, 0) == 0 {
        pade_low(kernel, n, a, &[&*a2, &*a4], &B5, t1, t2, &mut out);
        return finish(out, t1, t2, 5, 0);
    }
    mul(a4, a2, 0.0, 1.0, a6);
    let n6 = norm1(a6, n);
    if !n6.is_finite() {
        return Err(overflow());
    }
    let d6 = n6.powf(1.0 / 6.0);
    // ‖A⁸‖₁ and ‖A¹⁰‖₁: for n ≤ EXACT_NORMS_MAX exactly, from the products A⁴A⁴ (reused by the
    // degree-9 approximant) and A⁶A⁴, which at these sizes cost less than estimating; above, by
    // Hager/Higham 1-norm estimation through matrix-vector products (as Al-Mohy & Higham do).
    // Either is capped by the submultiplicative bound from the powers we have, and neither is
    // computed when the cheap bounds already decide.
    let exact_norms = n <= EXACT_NORMS_MAX;
    let n8_bound = (n4 * n4).min(n6 * n2);
    let n10_bound = (n6 * n4).min(n4 * n4 * n2);
    let bounds_decide = d6 <= THETA7 && n8_bound.sqrt().sqrt().sqrt() <= THETA7;
    let mut scratch = [v3, v4, v5, v6];
    let mut have_a8 = false;
    let n8 = if bounds_decide {
        n8_bound
    } else if exact_norms {
        mul(a4, a4, 0.0, 1.0, a8);
        have_a8 = true;
        norm1(a8, n).min(n8_bound)
    } else {
        norm1_estimate(n, &[&*a4, &*a4], &mut scratch).min(n8_bound)
    };
    let d8 = n8.sqrt().sqrt().sqrt();
    let eta3 = d6.max(d8);
    if eta3 <= THETA7 && ell(&mut abs_powers, one_norm, 7, 0) == 0 {
        pade_low(kernel, n, a, &[&*a2, &*a4, &*a6], &B7, t1, t2, &mut out);
        return finish(out, t1, t2, 7, 0);
    }
    if eta3 <= THETA9 && ell(&mut abs_powers, one_norm, 9, 0) == 0 {
        if !have_a8 {
            mul(a4, a4, 0.0, 1.0, a8);
        }
        pade_low(kernel, n, a, &[&*a2, &*a4, &*a6, &*a8], &B9, t1, t2, &mut out);
        return finish(out, t1, t2, 9, 0);
    }
    let n10 = if bounds_decide {
        n10_bound
    } else if exact_norms {
        // Into t2, which the degree-13 evaluation overwrites without reading.
        mul(a6, a4, 0.0, 1.0, t2);
        norm1(t2, n).min(n10_bound)
    } else {
        norm1_estimate(n, &[&*a6, &*a4], &mut scratch).min(n10_bound)
    };
    let d10 = n10.powf(0.1);
    let eta5 = eta3.min(d8.max(d10));
    if !eta5.is_finite() {
        // The powers of A overflowed (‖A‖ beyond ~1e25): e^A cannot be represented either.
        return Err(Error::Overflow { what: "matrix exponential (the powers of A overflow)" });
    }
    let s0 = if eta5 > THETA13 { (eta5 / THETA13).log2().ceil() } else { 0.0 };
    // eta5 is finite, so s0 ≤ 1024 and the cast is exact; MAX_SQUARINGS bounds the loop anyway.
    let s0 = (s0 as u32).min(MAX_SQUARINGS);
    let s = s0.saturating_add(ell(&mut abs_powers, one_norm, 13, s0)).min(MAX_SQUARINGS);
    pade13_scaled(kernel, n, a, [&*a2, &*a4, &*a6], s, t1, t2, &mut out);
    finish(out, t1, t2, 13, s)
}

/// Up to this n, `‖A⁸‖₁` and `‖A¹⁰‖₁` are computed exactly from the products (see [`expm_core`]).
const EXACT_NORMS_MAX: usize = 16;

/// Splits `buf` into `K` consecutive chunks of `len` entries (empty slices if it is too short,
/// which the callers rule out by construction).
fn split_chunks<const K: usize>(buf: &mut [f64], len: usize) -> [&mut [f64]; K] {
    let mut chunks = buf.chunks_exact_mut(len.max(1));
    std::array::from_fn(|_| chunks.next().unwrap_or_default())
}

/// `out ← alpha · top(X Y)` for top rows `x`, `y` (n × N, column-major) of block matrices where
/// `X` has zero bottom rows and `Y` has bottom rows `[0, yc I]`:
/// `top(X Y) = X₁₁ [Y₁₁, Y₁₂] + yc [0, X₁₂]` (only the leading n columns of `x` meet non-zero
/// rows of `Y`).
fn mul_top(kernel: Kernel, n: usize, x: &[f64], y: &[f64], yc: f64, alpha: f64, out: &mut [f64]) {
    let nn = n * n;
    if kernel == Kernel::Auto && n <= small::MAX {
        small::mul(n, &x[..nn], y, alpha, out);
    } else {
        let big = y.len() / n;
        let mut o = DMatrixViewMut::from_slice(out, n, big);
        o.gemm(alpha, &DMatrixView::from_slice(&x[..nn], n, n), &DMatrixView::from_slice(y, n, big), 0.0);
    }
    if yc != 0.0 {
        let f = alpha * yc;
        for (o, xi) in out[nn..].iter_mut().zip(&x[nn..]) {
            *o += f * xi;
        }
    }
}

/// 1-norm (largest absolute column sum) of a column-major matrix with `n` rows; NaN if any entry
/// is NaN (`f64::max` would hide it).
fn norm1(m: &[f64], n: usize) -> f64 {
    m.chunks_exact(n.max(1)).map(|c| c.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, |acc, x| {
        if x.is_nan() || x > acc {
            x
        } else {
            acc
        }
    })
}

/// `y ← F x` for top rows `f` (n × N) of an N × N matrix with zero bottom rows: the first n
/// entries of `y` (length N) get the product, the rest are zero.
fn top_mul_vec(n: usize, f: &[f64], x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (col, &xj) in f.chunks_exact(n).zip(x) {
        for (yi, fij) in y[..n].iter_mut().zip(col) {
            *yi += fij * xj;
        }
    }
}

/// `y ← Fᵀ x` for the same `f`: only the first n entries of `x` meet non-zero rows.
fn top_tr_mul_vec(n: usize, f: &[f64], x: &[f64], y: &mut [f64]) {
    for (yj, col) in y.iter_mut().zip(f.chunks_exact(n)) {
        *yj = col.iter().zip(&x[..n]).map(|(a, b)| a * b).sum();
    }
}

/// Estimate of `‖M₁ M₂ ⋯‖₁` without forming the product: Hager's method as refined by Higham
/// (LAPACK `dlacon`), at most 5 iterations of one product with the matrix and one with its
/// transpose. The result is a lower bound that is exact in most cases. The factors are top rows
/// (n × N) of N × N matrices with zero bottom rows; `scratch` holds four vectors of length N.
///
/// # References
/// N. J. Higham, "FORTRAN codes for estimating the one-norm of a real or complex matrix", ACM TOMS
/// 14(4), 1988.
fn norm1_estimate(n: usize, factors: &[&[f64]], scratch: &mut [&mut [f64]; 4]) -> f64 {
    let [x, y, z, t] = scratch;
    let big = x.len();
    if big == 0 || factors.is_empty() {
        return 0.0;
    }
    // y ← M x and z ← Mᵀ x, through t.
    let apply = |x: &[f64], y: &mut [f64], t: &mut [f64]| {
        y.copy_from_slice(x);
        for f in factors.iter().rev() {
            top_mul_vec(n, f, y, t);
            y.copy_from_slice(t);
        }
    };
    let apply_t = |x: &[f64], z: &mut [f64], t: &mut [f64]| {
        z.copy_from_slice(x);
        for f in factors.iter() {
            top_tr_mul_vec(n, f, z, t);
            z.copy_from_slice(t);
        }
    };
    x.fill(1.0 / big as f64);
    let mut est = 0.0f64;
    let mut last_j = usize::MAX;
    for _ in 0..5 {
        apply(x, y, t);
        let y_norm = y.iter().map(|v| v.abs()).sum::<f64>();
        if y_norm <= est {
            break;
        }
        est = y_norm;
        for v in y.iter_mut() {
            *v = if *v >= 0.0 { 1.0 } else { -1.0 };
        }
        apply_t(y, z, t);
        let mut j = 0;
        for (i, v) in z.iter().enumerate() {
            if v.abs() > z[j].abs() {
                j = i;
            }
        }
        let zx: f64 = z.iter().zip(x.iter()).map(|(a, b)| a * b).sum();
        if z[j].abs() <= zx || j == last_j {
            break;
        }
        last_j = j;
        x.fill(0.0);
        x[j] = 1.0;
    }
    // Higham's extra test vector with alternating signs guards against the bad cases of Hager.
    for (i, v) in x.iter_mut().enumerate() {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        *v = sign * (1.0 + i as f64 / (big as f64 - 1.0).max(1.0));
    }
    apply(x, y, t);
    let alt_est = 2.0 * y.iter().map(|v| v.abs()).sum::<f64>() / (3.0 * big as f64);
    est.max(alt_est)
}

/// `‖ |A|^p ‖₁` for the few `p` that the `ℓ` correction needs, by `v ← v |A|` products (the 1-norm
/// of a non-negative matrix is `max(1ᵀ M)`), so it costs `O(p n²)` instead of matrix products.
/// The row vectors `1ᵀ |A|^k` are advanced once, in order, so asking for `p = 7, 11, 15, …` in turn
/// costs no more than asking for the largest. For the top rows `[A₁₁, A₁₂]` only the first n
/// entries of `1ᵀ |A|^k` feed the next step, so the full row of length N is formed only at the
/// requested `p`.
struct AbsPowerNorms<'a> {
    a: &'a [f64],
    n: usize,
    /// Rows of `|A|` (each of length N, contiguous), filled on first use: `vᵀ |A|` is then a sum
    /// of scaled rows (vectorizable).
    abs_rows: &'a mut [f64],
    v: &'a mut [f64],
    w: &'a mut [f64],
    /// `v[..n]` holds the first n entries of `1ᵀ |A|^done`.
    done: usize,
    norms: [f64; ABS_POWERS_KEPT],
}

/// `p = 2m + 1 ≤ 27` for the degrees used.
const ABS_POWERS_KEPT: usize = 28;

impl<'a> AbsPowerNorms<'a> {
    fn new(a: &'a [f64], n: usize, abs_rows: &'a mut [f64], v: &'a mut [f64], w: &'a mut [f64]) -> Self {
        v.fill(1.0);
        AbsPowerNorms { a, n, abs_rows, v, w, done: 0, norms: [f64::NAN; ABS_POWERS_KEPT] }
    }

    /// `w[..len] ← Σ_i v_i |A|_{i, ..len}`.
    fn step(&mut self, len: usize) {
        let big = self.v.len();
        let w = &mut self.w[..len];
        w.fill(0.0);
        // Four rows per pass over w (the same additions in the same order, a quarter of the
        // loads and stores of w).
        let mut rows = self.abs_rows.chunks_exact(big).zip(&self.v[..self.n]);
        loop {
            match (rows.next(), rows.next(), rows.next(), rows.next()) {
                (Some((r0, &v0)), Some((r1, &v1)), Some((r2, &v2)), Some((r3, &v3))) => {
                    let (r0, r1, r2, r3) = (&r0[..len], &r1[..len], &r2[..len], &r3[..len]);
                    for (j, wj) in w.iter_mut().enumerate() {
                        *wj = (((*wj + r0[j] * v0) + r1[j] * v1) + r2[j] * v2) + r3[j] * v3;
                    }
                }
                (first, second, third, _) => {
                    for (row, vi) in [first, second, third].into_iter().flatten() {
                        for (wj, x) in w.iter_mut().zip(row) {
                            *wj += x * vi;
                        }
                    }
                    break;
                }
            }
        }
    }

    fn norm_of_power(&mut self, p: usize) -> f64 {
        if p == 0 {
            return 1.0;
        }
        if let Some(&norm) = self.norms.get(p).filter(|x| !x.is_nan()) {
            return norm;
        }
        let (n, big) = (self.n, self.v.len());
        if p < self.done {
            // Not asked for in increasing order (the callers do): start again from 1ᵀ.
            self.v.fill(1.0);
            self.done = 0;
        }
        if self.done == 0 {
            for (j, col) in self.a.chunks_exact(n).enumerate() {
                for (i, x) in col.iter().enumerate() {
                    self.abs_rows[i * big + j] = x.abs();
                }
            }
        }
        let steps = p - 1 - self.done;
        if !small::abs_steps(n, self.abs_rows, big, &mut self.v[..n], steps) {
            for _ in 0..steps {
                self.step(n);
                std::mem::swap(&mut self.v, &mut self.w);
            }
        }
        self.done = p - 1;
        self.step(big);
        std::mem::swap(&mut self.v, &mut self.w);
        self.done = p;
        let norm = max_entry(self.v);
        if let Some(slot) = self.norms.get_mut(p) {
            *slot = norm;
        }
        norm
    }
}

fn max_entry(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// `|c_{2m+1}| = (m!)² / ((2m)! (2m+1)!)`, the leading coefficient of the backward error of the
/// degree-m Padé approximant, as a product to stay in range.
const fn error_coefficient(m: usize) -> f64 {
    let p = 2 * m + 1;
    let mut c = 1.0f64;
    let mut k = 1;
    while k <= m {
        c *= k as f64 / (m + k) as f64;
        k += 1;
    }
    let mut k = 1;
    while k <= p {
        c /= k as f64;
        k += 1;
    }
    c
}

/// [`error_coefficient`] for m = 3, 5, 7, 9, 13, evaluated at compile time (the dozens of
/// dependent divisions cost about as much as the rest of a 4 × 4 exponential).
const ERROR_COEF: [f64; 5] = [
    error_coefficient(3),
    error_coefficient(5),
    error_coefficient(7),
    error_coefficient(9),
    error_coefficient(13),
];

/// Al-Mohy & Higham's `ℓ`: extra squarings so that the dominant term `c_{2m+1} A^{2m+1}` of the
/// backward error of the (already `2^-s`-scaled) approximant stays below `u = 2^-53` relative.
fn ell(abs_powers: &mut AbsPowerNorms, one_norm: f64, m: usize, s: u32) -> u32 {
    let p = 2 * m + 1;
    let c = match m {
        3 => ERROR_COEF[0],
        5 => ERROR_COEF[1],
        7 => ERROR_COEF[2],
        9 => ERROR_COEF[3],
        13 => ERROR_COEF[4],
        _ => error_coefficient(m),
    };
    let scale = 2f64.powi(-(s as i32));
    // ‖|A|^p‖₁ ≤ ‖A‖₁^p, so α ≤ c ‖2^-s A‖₁^{2m}: when that is already below u, ℓ = 0 without the
    // p matrix-vector products (the common case after scaling).
    if c * (one_norm * scale).powi(2 * m as i32) <= f64::EPSILON / 2.0 {
        return 0;
    }
    let num = abs_powers.norm_of_power(p) * scale.powi(p as i32);
    let den = one_norm * scale;
    if !(num > 0.0 && den > 0.0) {
        return 0;
    }
    let alpha = c * num / den;
    let value = ((alpha / f64::EPSILON * 2.0).log2() / (2 * m) as f64).ceil();
    // value is bounded by (log2(huge)/26) < 100 for finite inputs; a NaN fails the test.
    if value > 0.0 {
        value.min(2000.0) as u32
    } else {
        0
    }
}

/// U (into `u`) and V (into `v`) top rows of the Padé approximant of degree 3, 5, 7 or 9 from the
/// even powers `[A², A⁴, …]` (the identity is added on the diagonal); `odd` is scratch. The
/// bottom rows are `[0, 0]` for U and `[0, b₀ I]` for V.
#[expect(clippy::too_many_arguments, reason = "workspace slices passed apart to borrow them apart")]
fn pade_low(
    kernel: Kernel,
    n: usize,
    a: &[f64],
    even: &[&[f64]],
    b: &[f64],
    odd: &mut [f64],
    v: &mut [f64],
    u: &mut [f64],
) {
    odd.fill(0.0);
    v.fill(0.0);
    for i in 0..n {
        odd[i * n + i] = b[1];
        v[i * n + i] = b[0];
    }
    for (k, p) in even.iter().enumerate() {
        axpy(odd, b[2 * k + 3], p, 1.0);
        axpy(v, b[2 * k + 2], p, 1.0);
    }
    mul_top(kernel, n, a, odd, b[1], 1.0, u);
}

/// U (into `u`) and V (into `v`) top rows (bottom rows as in [`pade_low`]) of the degree-13
/// approximant of `2^-s A`, with Higham's evaluation in 6 products; `w` is scratch.
#[expect(clippy::too_many_arguments, reason = "workspace slices passed apart to borrow them apart")]
fn pade13_scaled(
    kernel: Kernel,
    n: usize,
    a: &[f64],
    [a2, a4, a6]: [&[f64]; 3],
    s: u32,
    w: &mut [f64],
    v: &mut [f64],
    u: &mut [f64],
) {
    let b = &B13;
    let f = 2f64.powi(-(s as i32));
    let (f2, f4, f6) = (f * f, f.powi(4), f.powi(6));
    // U = 2^-s A (A₆ (b₁₃ A₆ + b₁₁ A₄ + b₉ A₂) + b₇ A₆ + b₅ A₄ + b₃ A₂ + b₁ I), powers scaled.
    axpy(w, b[13] * f6, a6, 0.0);
    axpy(w, b[11] * f4, a4, 1.0);
    axpy(w, b[9] * f2, a2, 1.0);
    mul_top(kernel, n, a6, w, 0.0, f6, v);
    axpy(v, b[7] * f6, a6, 1.0);
    axpy(v, b[5] * f4, a4, 1.0);
    axpy(v, b[3] * f2, a2, 1.0);
    for i in 0..n {
        v[i * n + i] += b[1];
    }
    mul_top(kernel, n, a, v, b[1], f, u);
    // V = A₆ (b₁₂ A₆ + b₁₀ A₄ + b₈ A₂) + b₆ A₆ + b₄ A₄ + b₂ A₂ + b₀ I.
    axpy(w, b[12] * f6, a6, 0.0);
    axpy(w, b[10] * f4, a4, 1.0);
    axpy(w, b[8] * f2, a2, 1.0);
    mul_top(kernel, n, a6, w, 0.0, f6, v);
    axpy(v, b[6] * f6, a6, 1.0);
    axpy(v, b[4] * f4, a4, 1.0);
    axpy(v, b[2] * f2, a2, 1.0);
    for i in 0..n {
        v[i * n + i] += b[0];
    }
}

/// `r = (V − U)⁻¹ (V + U)`, evaluated as `I + 2 (V − U)⁻¹ U` so that the identity part is exact
/// (this matters for small `‖A‖`, where `r ≈ I + A`), then `s` squarings; on top rows. `u` holds
/// U on entry and becomes the result; `q` and `v` are workspace (`v` holds V on entry).
///
/// `V − U` has bottom rows `[0, b₀ I]` and `U` zero bottom rows, so the bottom rows of
/// `(V − U)⁻¹ U` vanish and its top rows solve `(V − U)₁₁ X = U` with the leading n × n block
/// only. The squarings use `[[P, G], [0, I]]² = [[P², P G + G], [0, I]]`.
fn solve_and_square(
    kernel: Kernel,
    n: usize,
    mut u: Vec<f64>,
    q: &mut [f64],
    v: &mut [f64],
    s: u32,
) -> Result<DMatrix<f64>> {
    let big = u.len() / n;
    let q = &mut q[..n * n];
    for ((qi, vi), ui) in q.iter_mut().zip(v.iter()).zip(&u) {
        *qi = vi - ui;
    }
    let solved = match kernel {
        Kernel::Auto => crate::linalg::lu::solve_in_place(q, n, &mut u),
        Kernel::General => crate::linalg::lu::solve_general(q, n, &mut u),
    };
    if !solved {
        // A pivot that is exactly zero (or not finite): exactly singular, so the estimate is 0.
        return Err(Error::Singular { what: "Padé denominator V - U in expm", rcond: 0.0 });
    }
    for x in u.iter_mut() {
        *x *= 2.0;
    }
    for i in 0..n {
        u[i * n + i] += 1.0;
    }
    for _ in 0..s {
        mul_top(kernel, n, &u, &u, 1.0, 1.0, v);
        u.copy_from_slice(v);
    }
    finite_result(DMatrix::from_vec(n, big, u))
}

/// `y ← alpha x + beta y` entrywise.
fn axpy(y: &mut [f64], alpha: f64, x: &[f64], beta: f64) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi = alpha * xi + beta * *yi;
    }
}

fn finite_result(e: DMatrix<f64>) -> Result<DMatrix<f64>> {
    if e.iter().all(|x| x.is_finite()) {
        Ok(e)
    } else {
        Err(Error::Overflow { what: "matrix exponential" })
    }
}

/// Products `X₁₁ Y` for n ≤ [`MAX`] with the size fixed at compile time, chosen at run time: the
/// columns of `X₁₁` and the accumulators are arrays the compiler keeps in registers, and nothing
/// is packed or allocated (matrixmultiply's packing and buffer allocation cost more than the
/// arithmetic at these sizes).
mod small {
    /// Largest n served by the fixed-size kernels.
    pub(super) const MAX: usize = 16;

    /// `out ← alpha X Y` for `x` (n × n) and `y`, `out` (n × N), column-major.
    pub(super) fn mul(n: usize, x: &[f64], y: &[f64], alpha: f64, out: &mut [f64]) {
        macro_rules! dispatch {
            ($($k:literal)*) => {
                match n {
                    $($k => fixed::<$k>(x, y, alpha, out),)*
                    _ => dynamic(n, x, y, alpha, out),
                }
            };
        }
        dispatch!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16);
    }

    fn fixed<const N: usize>(x: &[f64], y: &[f64], alpha: f64, out: &mut [f64]) {
        let Ok(xc) = <&[[f64; N]; N]>::try_from(x.as_chunks::<N>().0) else {
            return dynamic(N, x, y, alpha, out);
        };
        let (yc, _) = y.as_chunks::<N>();
        let (oc, _) = out.as_chunks_mut::<N>();
        // Two columns at a time: twice the independent accumulation chains.
        let mut o_pairs = oc.chunks_exact_mut(2);
        let mut y_pairs = yc.chunks_exact(2);
        for (o2, y2) in (&mut o_pairs).zip(&mut y_pairs) {
            let (mut acc0, mut acc1) = ([0.0; N], [0.0; N]);
            for (k, xk) in xc.iter().enumerate() {
                let (s0, s1) = (y2[0][k], y2[1][k]);
                for i in 0..N {
                    acc0[i] += xk[i] * s0;
                    acc1[i] += xk[i] * s1;
                }
            }
            for i in 0..N {
                o2[0][i] = alpha * acc0[i];
                o2[1][i] = alpha * acc1[i];
            }
        }
        for (o, yj) in o_pairs.into_remainder().iter_mut().zip(y_pairs.remainder()) {
            let mut acc = [0.0; N];
            for (xk, s) in xc.iter().zip(yj) {
                for i in 0..N {
                    acc[i] += xk[i] * s;
                }
            }
            for i in 0..N {
                o[i] = alpha * acc[i];
            }
        }
    }

    /// `steps` times `v ← Σ_i v_i r_i` with `r_i` the first n entries of row i of `rows` (rows of
    /// length `big`, contiguous), in registers; `false` (nothing done) for n > MAX. The same sums
    /// in the same order as the general loop.
    pub(super) fn abs_steps(n: usize, rows: &[f64], big: usize, v: &mut [f64], steps: usize) -> bool {
        macro_rules! dispatch {
            ($($k:literal)*) => {
                match n {
                    $($k => abs_steps_fixed::<$k>(rows, big, v, steps),)*
                    _ => false,
                }
            };
        }
        dispatch!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
    }

    fn abs_steps_fixed<const N: usize>(rows: &[f64], big: usize, v: &mut [f64], steps: usize) -> bool {
        let mut m = [[0.0f64; N]; N];
        for (mi, row) in m.iter_mut().zip(rows.chunks_exact(big)) {
            mi.copy_from_slice(&row[..N]);
        }
        let Ok(v) = <&mut [f64; N]>::try_from(v) else {
            return false;
        };
        let mut x = *v;
        for _ in 0..steps {
            let mut w = [0.0f64; N];
            for (mi, xi) in m.iter().zip(x) {
                for j in 0..N {
                    w[j] += mi[j] * xi;
                }
            }
            x = w;
        }
        *v = x;
        true
    }

    /// The same product for a size without a fixed kernel (not reached through [`mul`] for n ≤ MAX).
    fn dynamic(n: usize, x: &[f64], y: &[f64], alpha: f64, out: &mut [f64]) {
        for (o, yj) in out.chunks_exact_mut(n).zip(y.chunks_exact(n)) {
            o.fill(0.0);
            for (xk, s) in x.chunks_exact(n).zip(yj) {
                for (oi, xi) in o.iter_mut().zip(xk) {
                    *oi += xi * s;
                }
            }
            for oi in o.iter_mut() {
                *oi *= alpha;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The top-rows path must give the top rows of the full block exponential, over every Padé
    /// degree and with squarings (scales from 1e-3 to 50).
    #[test]
    fn block_top_rows_match_the_full_block_exponential() {
        let mut state = 99u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let mut degrees = std::collections::BTreeSet::new();
        for (n, m) in [(1usize, 1usize), (3, 2), (6, 3), (9, 4)] {
            for scale in [1e-3, 3e-2, 0.3, 1.0, 3.0, 10.0, 50.0] {
                let top = DMatrix::from_fn(n, n + m, |_, _| scale * next());
                let mut full = DMatrix::<f64>::zeros(n + m, n + m);
                full.rows_mut(0, n).copy_from(&top);
                let (e_full, info_full) = expm_with_info(&full).unwrap();
                let (e_top, info_top) = expm_block_top(&top).unwrap();
                assert_eq!(info_full, info_top);
                degrees.insert(info_top.pade_degree);
                let diff = (e_full.rows(0, n) - &e_top).amax() / e_full.amax();
                assert!(diff < 1e-13, "n = {n}, m = {m}, scale = {scale}: {diff:e}");
            }
        }
        assert!(degrees.is_superset(&[3, 5, 7, 9, 13].into()), "degrees covered: {degrees:?}");
    }

    /// The fixed-size kernels (products and LU, n ≤ 16) against the general path (nalgebra's
    /// gemm and the blocked LU) on random matrices over every Padé degree, squarings included,
    /// square and ZOH-shaped, and on the hard cases of `tests/data/expm_cases.json`: the same
    /// degree and squarings, and results equal to round-off.
    #[test]
    fn fixed_size_kernels_equal_the_general_path() {
        let mut state = 4242u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let check = |top: &DMatrix<f64>, what: &str| {
            let (fast, info_fast) = expm_core(top, Kernel::Auto).unwrap();
            let (general, info_general) = expm_core(top, Kernel::General).unwrap();
            assert_eq!(info_fast, info_general, "{what}");
            // Products summed in another order (matrixmultiply uses FMA), amplified by the
            // squarings like any round-off: allow a few eps per squaring.
            let tol = 64.0 * f64::EPSILON * (1.0 + info_fast.squarings as f64);
            let diff = (&fast - &general).amax() / general.amax();
            assert!(
                diff <= tol,
                "{what}: {diff:e} (degree {}, s {})",
                info_fast.pade_degree,
                info_fast.squarings
            );
            info_fast.pade_degree
        };
        let mut degrees = std::collections::BTreeSet::new();
        for n in 1usize..=small::MAX {
            for m in [0usize, 1, n / 2 + 1] {
                for scale in [1e-3, 3e-2, 0.3, 1.0, 3.0, 30.0] {
                    let top = DMatrix::from_fn(n, n + m, |_, _| scale * next());
                    degrees.insert(check(&top, &format!("n = {n}, m = {m}, scale = {scale}")));
                }
            }
        }
        assert!(degrees.is_superset(&[3, 5, 7, 9, 13].into()), "degrees covered: {degrees:?}");
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/expm_cases.json");
        let data: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        for case in data["cases"].as_array().unwrap() {
            let rows: Vec<Vec<f64>> = serde_json::from_value(case["a"].clone()).unwrap();
            let a = DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j]);
            if a.nrows() <= small::MAX {
                check(&a, case["name"].as_str().unwrap());
            }
        }
    }

    #[test]
    fn block_top_rejects_more_rows_than_columns() {
        assert!(matches!(expm_block_top(&DMatrix::zeros(3, 2)), Err(Error::Shape { .. })));
    }
}
