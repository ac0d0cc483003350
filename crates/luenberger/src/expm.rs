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
use nalgebra::DMatrix;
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
/// (see [`crate::discretize`]). Accuracy is that of scipy's `expm` and MATLAB's `expm`
/// (relative error a small multiple of `cond(exp, A)·eps`).
///
/// # Errors
/// [`Error::Shape`] / [`Error::Empty`] unless `A` is square and non-empty, [`Error::NonFinite`]
/// for NaN/inf entries, [`Error::Overflow`] when `e^A` does not fit in `f64`.
///
/// # Examples
/// ```
/// use luenberger::expm::expm;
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
    expm_core(a)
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
    expm_core(t)
}

/// The algorithm on top rows `a` (n × N); the input is finite and non-empty.
fn expm_core(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, ExpmInfo)> {
    let (n, big) = a.shape();
    // Column sums of the top rows are those of the full matrix (its bottom rows are zero).
    let one_norm = norm1(a);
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

    let ident = DMatrix::<f64>::identity(n, big);
    let a2 = mul(a, a);
    let a4 = mul(&a2, &a2);
    let n2 = norm1(&a2);
    let n4 = norm1(&a4);
    let overflow = || Error::Overflow { what: "matrix exponential (the powers of A overflow)" };
    if !(n2.is_finite() && n4.is_finite()) {
        // ‖A‖ beyond ~1e77: e^A cannot be represented either (or A is nilpotent-like with
        // astronomically large entries, which the Padé step could not resolve in f64 anyway).
        return Err(overflow());
    }
    let d4 = n4.powf(0.25);
    // ‖A⁶‖ ≤ ‖A⁴‖‖A²‖: an upper bound keeps the choice safe without forming A⁶ yet.
    let d6_bound = (n4 * n2).powf(1.0 / 6.0);
    let eta1 = d4.max(d6_bound);
    let abs_powers = AbsPowerNorms::new(a);
    if eta1 <= THETA3 && ell(&abs_powers, one_norm, 3, 0) == 0 {
        let (u, v) = pade_low(a, &[&ident, &a2], &B3);
        return solve_and_square(u, v, 0).map(|e| (e, info(3, 0)));
    }
    if eta1 <= THETA5 && ell(&abs_powers, one_norm, 5, 0) == 0 {
        let (u, v) = pade_low(a, &[&ident, &a2, &a4], &B5);
        return solve_and_square(u, v, 0).map(|e| (e, info(5, 0)));
    }
    let a6 = mul(&a4, &a2);
    let n6 = norm1(&a6);
    if !n6.is_finite() {
        return Err(overflow());
    }
    let d6 = n6.powf(1.0 / 6.0);
    // ‖A⁸‖₁ and ‖A¹⁰‖₁ by Hager/Higham 1-norm estimation through matrix-vector products (as
    // Al-Mohy & Higham do), capped by the submultiplicative bounds from the powers we have.
    // The estimates are only run when the cheap bounds leave the decision open.
    let n8_bound = (n4 * n4).min(n6 * n2);
    let n10_bound = (n6 * n4).min(n4 * n4 * n2);
    let bounds_decide = d6.max(n8_bound.powf(0.125)) <= THETA7;
    let n8 = if bounds_decide { n8_bound } else { norm1_estimate(&[&a4, &a4]).min(n8_bound) };
    let n10 = if bounds_decide { n10_bound } else { norm1_estimate(&[&a6, &a4]).min(n10_bound) };
    let d8 = n8.powf(0.125);
    let d10 = n10.powf(0.1);
    let eta3 = d6.max(d8);
    if eta3 <= THETA7 && ell(&abs_powers, one_norm, 7, 0) == 0 {
        let (u, v) = pade_low(a, &[&ident, &a2, &a4, &a6], &B7);
        return solve_and_square(u, v, 0).map(|e| (e, info(7, 0)));
    }
    if eta3 <= THETA9 && ell(&abs_powers, one_norm, 9, 0) == 0 {
        let a8 = mul(&a4, &a4);
        let (u, v) = pade_low(a, &[&ident, &a2, &a4, &a6, &a8], &B9);
        return solve_and_square(u, v, 0).map(|e| (e, info(9, 0)));
    }
    let eta5 = eta3.min(d8.max(d10));
    if !eta5.is_finite() {
        // The powers of A overflowed (‖A‖ beyond ~1e25): e^A cannot be represented either.
        return Err(Error::Overflow { what: "matrix exponential (the powers of A overflow)" });
    }
    let s0 = if eta5 > THETA13 { (eta5 / THETA13).log2().ceil() } else { 0.0 };
    // eta5 is finite, so s0 ≤ 1024 and the cast is exact; MAX_SQUARINGS bounds the loop anyway.
    let s0 = (s0 as u32).min(MAX_SQUARINGS);
    let s = s0.saturating_add(ell(&abs_powers, one_norm, 13, s0)).min(MAX_SQUARINGS);
    let (u, v) = pade13_scaled(a, &a2, &a4, &a6, s);
    solve_and_square(u, v, s).map(|e| (e, info(13, s)))
}

/// Top rows of the product of two block matrices with zero bottom rows: only the leading n
/// columns of `x` meet non-zero rows of `y`.
fn mul(x: &DMatrix<f64>, y: &DMatrix<f64>) -> DMatrix<f64> {
    let n = x.nrows();
    let mut out = DMatrix::<f64>::zeros(n, y.ncols());
    out.gemm(1.0, &x.columns(0, n), y, 0.0);
    out
}

/// `out ← alpha · top(X Y)` where `X` has zero bottom rows and `Y` has bottom rows `[0, yc I]`:
/// `top(X Y) = X₁₁ [Y₁₁, Y₁₂] + yc [0, X₁₂]`.
fn mul_into(out: &mut DMatrix<f64>, alpha: f64, x: &DMatrix<f64>, y: &DMatrix<f64>, yc: f64) {
    let n = x.nrows();
    let extra = x.ncols() - n;
    out.gemm(alpha, &x.columns(0, n), y, 0.0);
    if extra > 0 {
        out.columns_mut(n, extra).zip_apply(&x.columns(n, extra), |o, xi| *o += alpha * yc * xi);
    }
}

/// 1-norm (largest absolute column sum); NaN if any entry is NaN (`f64::max` would hide it).
fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter().map(|c| c.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, |acc, x| {
        if x.is_nan() || x > acc {
            x
        } else {
            acc
        }
    })
}

/// Estimate of `‖M₁ M₂ ⋯‖₁` without forming the product: Hager's method as refined by Higham
/// (LAPACK `dlacon`), at most 5 iterations of one product with the matrix and one with its
/// transpose. The result is a lower bound that is exact in most cases.
///
/// # References
/// N. J. Higham, "FORTRAN codes for estimating the one-norm of a real or complex matrix", ACM TOMS
/// 14(4), 1988.
fn norm1_estimate(factors: &[&DMatrix<f64>]) -> f64 {
    use nalgebra::DVector;
    let n = factors.first().map_or(0, |f| f.ncols());
    if n == 0 {
        return 0.0;
    }
    // The factors are top rows (r × n) of n × n matrices with zero bottom rows.
    let pad = |top: DVector<f64>| {
        let mut v = DVector::<f64>::zeros(n);
        v.rows_mut(0, top.len()).copy_from(&top);
        v
    };
    let apply = |x: &DVector<f64>| factors.iter().rev().fold(x.clone(), |v, f| pad(*f * v));
    let apply_t = |x: &DVector<f64>| factors.iter().fold(x.clone(), |v, f| f.tr_mul(&v.rows(0, f.nrows())));
    let mut x = DVector::<f64>::from_element(n, 1.0 / n as f64);
    let mut est = 0.0f64;
    let mut last_j = usize::MAX;
    for _ in 0..5 {
        let y = apply(&x);
        let y_norm = y.iter().map(|v| v.abs()).sum::<f64>();
        if y_norm <= est {
            break;
        }
        est = y_norm;
        let xi = y.map(|v| if v >= 0.0 { 1.0 } else { -1.0 });
        let z = apply_t(&xi);
        let j = z.iamax();
        if z[j].abs() <= z.dot(&x) || j == last_j {
            break;
        }
        last_j = j;
        x = DVector::zeros(n);
        x[j] = 1.0;
    }
    // Higham's extra test vector with alternating signs guards against the bad cases of Hager.
    let alt = DVector::<f64>::from_fn(n, |i, _| {
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        sign * (1.0 + i as f64 / (n as f64 - 1.0).max(1.0))
    });
    let alt_est = 2.0 * apply(&alt).iter().map(|v| v.abs()).sum::<f64>() / (3.0 * n as f64);
    est.max(alt_est)
}

/// `‖ |A|^p ‖₁` for the few `p` that the `ℓ` correction needs, by `v ← v |A|` products (the 1-norm of
/// a non-negative matrix is `max(1ᵀ M)`), so it costs `O(p n²)` instead of matrix products.
struct AbsPowerNorms<'a> {
    a: &'a DMatrix<f64>,
    abs_t: std::cell::OnceCell<DMatrix<f64>>,
}

impl<'a> AbsPowerNorms<'a> {
    fn new(a: &'a DMatrix<f64>) -> Self {
        AbsPowerNorms { a, abs_t: std::cell::OnceCell::new() }
    }

    fn norm_of_power(&self, p: usize) -> f64 {
        // |A| has zero bottom rows, so vᵀ|A| only reads the first r entries of v.
        let abs_t = self.abs_t.get_or_init(|| self.a.map(f64::abs).transpose());
        let (n, r) = abs_t.shape();
        let mut v = nalgebra::DVector::<f64>::from_element(n, 1.0);
        let mut w = nalgebra::DVector::<f64>::zeros(n);
        for _ in 0..p {
            w.gemv(1.0, abs_t, &v.rows(0, r), 0.0);
            std::mem::swap(&mut v, &mut w);
        }
        v.max()
    }
}

/// Al-Mohy & Higham's `ℓ`: extra squarings so that the dominant term `c_{2m+1} A^{2m+1}` of the
/// backward error of the (already `2^-s`-scaled) approximant stays below `u = 2^-53` relative.
fn ell(abs_powers: &AbsPowerNorms, one_norm: f64, m: usize, s: u32) -> u32 {
    let p = 2 * m + 1;
    // |c_{2m+1}| = (m!)² / ((2m)! (2m+1)!), as a product to stay in range.
    let mut c = 1.0f64;
    for k in 1..=m {
        c *= k as f64 / (m + k) as f64;
    }
    for k in 1..=p {
        c /= k as f64;
    }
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

/// U and V (top rows) of the Padé approximant of degree 3, 5, 7 or 9 from the even powers
/// `[I, A², A⁴, …]`. The bottom rows are `[0, 0]` for U and `[0, b₀ I]` for V.
fn pade_low(a: &DMatrix<f64>, even: &[&DMatrix<f64>], b: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, big) = a.shape();
    let mut odd = DMatrix::<f64>::zeros(n, big);
    let mut v = DMatrix::<f64>::zeros(n, big);
    for (k, p) in even.iter().enumerate() {
        axpy(&mut odd, b[2 * k + 1], p, 1.0);
        axpy(&mut v, b[2 * k], p, 1.0);
    }
    let mut u = DMatrix::<f64>::zeros(n, big);
    mul_into(&mut u, 1.0, a, &odd, b[1]);
    (u, v)
}

/// U and V (top rows; bottom rows as in [`pade_low`]) of the degree-13 approximant of `2^-s A`,
/// with Higham's evaluation in 6 products.
fn pade13_scaled(
    a: &DMatrix<f64>,
    a2: &DMatrix<f64>,
    a4: &DMatrix<f64>,
    a6: &DMatrix<f64>,
    s: u32,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (n, big) = a.shape();
    let b = &B13;
    let f = 2f64.powi(-(s as i32));
    let (f2, f4, f6) = (f * f, f.powi(4), f.powi(6));
    let mut w1 = DMatrix::<f64>::zeros(n, big);
    axpy(&mut w1, b[13] * f6, a6, 0.0);
    axpy(&mut w1, b[11] * f4, a4, 1.0);
    axpy(&mut w1, b[9] * f2, a2, 1.0);
    let mut inner = DMatrix::<f64>::zeros(n, big);
    mul_into(&mut inner, f6, a6, &w1, 0.0);
    axpy(&mut inner, b[7] * f6, a6, 1.0);
    axpy(&mut inner, b[5] * f4, a4, 1.0);
    axpy(&mut inner, b[3] * f2, a2, 1.0);
    for i in 0..n {
        inner[(i, i)] += b[1];
    }
    let mut u = DMatrix::<f64>::zeros(n, big);
    mul_into(&mut u, f, a, &inner, b[1]);

    let mut z1 = DMatrix::<f64>::zeros(n, big);
    axpy(&mut z1, b[12] * f6, a6, 0.0);
    axpy(&mut z1, b[10] * f4, a4, 1.0);
    axpy(&mut z1, b[8] * f2, a2, 1.0);
    let mut v = DMatrix::<f64>::zeros(n, big);
    mul_into(&mut v, f6, a6, &z1, 0.0);
    axpy(&mut v, b[6] * f6, a6, 1.0);
    axpy(&mut v, b[4] * f4, a4, 1.0);
    axpy(&mut v, b[2] * f2, a2, 1.0);
    for i in 0..n {
        v[(i, i)] += b[0];
    }
    (u, v)
}

/// `r = (V − U)⁻¹ (V + U)`, evaluated as `I + 2 (V − U)⁻¹ U` so that the identity part is exact
/// (this matters for small `‖A‖`, where `r ≈ I + A`), then `s` squarings; on top rows.
///
/// `V − U` has bottom rows `[0, b₀ I]` and `U` zero bottom rows, so the bottom rows of
/// `(V − U)⁻¹ U` vanish and its top rows solve `(V − U)₁₁ X = U` with the leading n × n block
/// only. The squarings use `[[P, G], [0, I]]² = [[P², P G + G], [0, I]]`.
fn solve_and_square(u: DMatrix<f64>, v: DMatrix<f64>, s: u32) -> Result<DMatrix<f64>> {
    let (n, big) = u.shape();
    let q = (&v - &u).columns(0, n).into_owned();
    let mut r = crate::lu_blocked::solve(q, u)
        .ok_or(Error::Singular { what: "Padé denominator V - U in expm", rcond: 0.0 })?;
    r *= 2.0;
    for i in 0..n {
        r[(i, i)] += 1.0;
    }
    let mut tmp = DMatrix::<f64>::zeros(n, big);
    for _ in 0..s {
        mul_into(&mut tmp, 1.0, &r, &r, 1.0);
        std::mem::swap(&mut r, &mut tmp);
    }
    finite_result(r)
}

/// `y ← alpha x + beta y` entrywise (nalgebra's `axpy` is for vectors only).
fn axpy(y: &mut DMatrix<f64>, alpha: f64, x: &DMatrix<f64>, beta: f64) {
    for (yi, xi) in y.as_mut_slice().iter_mut().zip(x.as_slice()) {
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

    #[test]
    fn block_top_rejects_more_rows_than_columns() {
        assert!(matches!(expm_block_top(&DMatrix::zeros(3, 2)), Err(Error::Shape { .. })));
    }
}
