//! Observability and controllability: the Kalman matrices with a numerical rank report, the PBH
//! (Hautus) test at every eigenvalue, detectability and stabilizability with an optional stability
//! margin, and the orthogonal staircase decomposition that splits off the unobservable
//! (uncontrollable) part.
//!
//! Every answer is a report a user can read: the rank comes with the tolerance used and the
//! singular values it was decided on; every mode comes with its PBH singular value and verdict.
//! Tolerances are explicit arguments ([`AnalysisOptions`]) with documented defaults; nothing here
//! reads a global setting.
//!
//! Which verdict to trust: the staircase decomposition (orthogonal transformations only) is the
//! numerically reliable test and decides both verdicts (*observable/controllable* and
//! *detectable/stabilizable*). The rank of the Kalman matrix `[C; CA; …; CA^{n−1}]` — the textbook
//! test that MATLAB's `rank(obsv(A, C))` performs — is computed and reported with its singular
//! values and tolerance, but the powers of `A` make it unreliable as soon as eigenvalues differ in
//! magnitude (it routinely reports full rank for a pair with a planted unobservable mode at
//! `λ = 3`). The PBH singular values measure, mode by mode, how close the pair is to losing the
//! property. When the tests disagree the report says so in `warnings`.
//!
//! Duality: `(A, C)` is observable iff `(Aᵀ, Cᵀ)` is controllable, and `ctrb(A, B) = obsv(Aᵀ, Bᵀ)ᵀ`.
//!
//! # References
//! * R. E. Kalman, "Mathematical description of linear dynamical systems", SIAM J. Control 1(2), 1963.
//! * M. L. J. Hautus, "Controllability and observability conditions of linear autonomous
//!   systems", Indag. Math. 31, 1969 (PBH test).
//! * P. Van Dooren, "The generalized eigenstructure problem in linear system theory", IEEE TAC
//!   26(1), 1981 (staircase form); A. Varga, "Computation of irreducible generalized state-space
//!   realizations", Kybernetika 26(2), 1990; SLICOT `AB01ND`.

use crate::analysis::{AnalysisStatus, AnalysisWarning};
use crate::error::{Error, Result};
use crate::linalg;
use crate::model::StateSpace;
use crate::model::{ContinuousStateSpace, DiscreteStateSpace};
use crate::validate;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

pub(crate) use crate::model::TimeDomain;

/// The models the analysis accepts: anything with `(A, B, C)` and a time domain.
pub trait LinearSystem {
    /// State matrix.
    fn a(&self) -> &DMatrix<f64>;
    /// Input matrix.
    fn b(&self) -> &DMatrix<f64>;
    /// Output matrix.
    fn c(&self) -> &DMatrix<f64>;
    /// Time domain.
    fn domain(&self) -> TimeDomain;
}

impl LinearSystem for ContinuousStateSpace {
    fn a(&self) -> &DMatrix<f64> {
        ContinuousStateSpace::a(self)
    }
    fn b(&self) -> &DMatrix<f64> {
        ContinuousStateSpace::b(self)
    }
    fn c(&self) -> &DMatrix<f64> {
        ContinuousStateSpace::c(self)
    }
    fn domain(&self) -> TimeDomain {
        TimeDomain::Continuous
    }
}

impl LinearSystem for DiscreteStateSpace {
    fn a(&self) -> &DMatrix<f64> {
        DiscreteStateSpace::a(self)
    }
    fn b(&self) -> &DMatrix<f64> {
        DiscreteStateSpace::b(self)
    }
    fn c(&self) -> &DMatrix<f64> {
        DiscreteStateSpace::c(self)
    }
    fn domain(&self) -> TimeDomain {
        TimeDomain::Discrete
    }
}

impl LinearSystem for StateSpace {
    fn a(&self) -> &DMatrix<f64> {
        StateSpace::a(self)
    }
    fn b(&self) -> &DMatrix<f64> {
        StateSpace::b(self)
    }
    fn c(&self) -> &DMatrix<f64> {
        StateSpace::c(self)
    }
    fn domain(&self) -> TimeDomain {
        if self.is_discrete() {
            TimeDomain::Discrete
        } else {
            TimeDomain::Continuous
        }
    }
}

/// Tolerances and margin of an analysis. All optional parts have documented defaults; the values
/// actually used are reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct AnalysisOptions {
    /// Absolute tolerance for the rank of the Kalman matrix; default `max(rows, cols)·eps·σ_max`
    /// (MATLAB `rank`, numpy `matrix_rank`).
    pub rank_tolerance: Option<f64>,
    /// Absolute tolerance below which a PBH singular value marks a mode as lost; default
    /// `√eps · (‖[A; C]‖_F + |λ|)` (an eigenvalue computed with relative error `δ` gives a PBH value
    /// of order `δ·‖A‖` for a truly unobservable mode, and `δ` is `√eps` for double eigenvalues).
    pub pbh_tolerance: Option<f64>,
    /// Absolute tolerance of the staircase rank decisions; default `√eps·max(‖A‖_F, ‖B‖_F, 1)`
    /// (the `√eps` of MATLAB's `minreal`). SLICOT `AB01ND` defaults to the much smaller
    /// `n²·eps·max(‖A‖_F, ‖B‖_F)`, which declares a mode observable on rounding noise when the
    /// observable part is itself weakly coupled (the hidden subspace is then ill-conditioned); a
    /// mode seen through a coupling below `√eps` is unobservable for any practical observer.
    pub staircase_tolerance: Option<f64>,
    /// Stability margin for detectability/stabilizability: a hidden mode must satisfy
    /// `Re λ < −(margin + tol)` (continuous) or `|λ| < 1 − (margin + tol)` (discrete). Default 0.
    pub stability_margin: f64,
    /// The `tol` above: computed eigenvalues carry rounding errors, so an integrator at `λ = 0`
    /// may come out as `−1e−17` and must not count as stable. Default `√eps·max(1, ‖A‖_F)`.
    pub stability_tolerance: Option<f64>,
}

/// Numerical rank of a matrix, with everything it was decided on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RankReport {
    /// Number of singular values above `tolerance`.
    pub rank: usize,
    /// The rank needed for the property (the number of states).
    pub required: usize,
    /// The absolute tolerance used.
    pub tolerance: f64,
    /// All singular values, descending.
    pub singular_values: Vec<f64>,
    /// The `required`-th largest singular value, the one that decides full rank (0 when the
    /// matrix has fewer singular values than `required`).
    pub sigma_min: f64,
    /// `σ_max / sigma_min` (infinite when `sigma_min = 0`). JSON has no infinity: serialized as
    /// the string `"inf"` then (see [`non_finite_as_string`]), never as `null`.
    #[serde(with = "non_finite_as_string")]
    pub condition: f64,
    /// `rank == required`.
    pub full_rank: bool,
}

/// `√eps = 2^-26`, the relative size of the default tolerances of the analysis: PBH
/// (`√eps · (‖[A; C]‖_F + |λ|)`), staircase (`√eps·max(‖A‖_F, ‖B‖_F, 1)`) and stability
/// (`√eps·max(1, ‖A‖_F)`); see [`AnalysisOptions`] for why `√eps`. The gramians use the same
/// stability allowance.
pub const DEFAULT_RELATIVE_TOLERANCE: f64 = 1.490_116_119_384_765_6e-8;

/// Serde for report numbers that may be infinite (issue 15 item 7): a finite value is a JSON
/// number; `±inf` and NaN, which `serde_json` would silently write as `null`, are the strings
/// `"inf"`, `"-inf"` and `"nan"`. Reading accepts both forms. Used with `#[serde(with = ...)]`.
pub mod non_finite_as_string {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes `x` as a number, or as `"inf"`, `"-inf"`, `"nan"`.
    ///
    /// # Errors
    /// The serializer's.
    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            s.serialize_f64(*x)
        } else if x.is_nan() {
            s.serialize_str("nan")
        } else if *x > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }

    /// Reads a number or one of the strings `"inf"`, `"-inf"`, `"nan"` (also `"infinity"`,
    /// any case).
    ///
    /// # Errors
    /// Any other string or type.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Number(f64),
            Text(String),
        }
        match Repr::deserialize(d)? {
            Repr::Number(x) => Ok(x),
            Repr::Text(t) => match t.to_ascii_lowercase().as_str() {
                "inf" | "+inf" | "infinity" | "+infinity" => Ok(f64::INFINITY),
                "-inf" | "-infinity" => Ok(f64::NEG_INFINITY),
                "nan" => Ok(f64::NAN),
                other => Err(serde::de::Error::custom(format!(
                    "expected a number, \"inf\", \"-inf\" or \"nan\", not \"{other}\""
                ))),
            },
        }
    }
}

/// Largest number of entries a Kalman matrix formed by [`ctrb`] or [`obsv`] may have: `2^24`
/// (16.8 million entries, 134 MB). Beyond it they return [`Error::TooLarge`] before allocating.
/// The analyses ([`observability`], [`controllability`]) never form the full matrix: they compress
/// it block by block to at most `2n + p` rows.
pub const MAX_KALMAN_ENTRIES: usize = 1 << 24;

/// A full-rank Kalman matrix with a 2-norm condition number above this is warned as badly
/// conditioned ([`AnalysisWarning::IllConditioned`]): about `1 / sqrt(eps)` squared away from
/// singular, the verdict then depends on the scaling of the states.
pub const KALMAN_CONDITION_WARNING: f64 = 1e12;

/// Largest number of states [`observability`] and [`controllability`] accept. Every part of the
/// analysis costs `O(n³)` time and `O(n²)` memory (issue 16: one Hessenberg reduction serves the
/// PBH test of every mode; the staircase and the Kalman rank compress block by block): about a
/// second at 500 states and several at 1000 on one core, so 2048 states take of the order of a
/// minute and some 100 MB per worker thread. Larger models get [`Error::TooLarge`] instead of a
/// run of many minutes.
pub const MAX_ANALYSIS_STATES: usize = 2048;

/// Numerical rank of `m` with tolerance `tol` (default `max(rows, cols)·eps·σ_max`).
///
/// # Errors
/// As the crate's guarded SVD: a non-finite entry or an SVD that hits its iteration bound.
pub fn rank_report(m: &DMatrix<f64>, required: usize, tol: Option<f64>) -> Result<RankReport> {
    rank_report_of(linalg::singular_values(m)?, m.nrows(), m.ncols(), required, tol)
}

/// [`rank_report`] from singular values (descending) of a `rows × cols` matrix.
fn rank_report_of(
    sv: Vec<f64>,
    rows: usize,
    cols: usize,
    required: usize,
    tol: Option<f64>,
) -> Result<RankReport> {
    let sigma_max = sv.first().copied().unwrap_or(0.0);
    let sigma_min = sv.last().copied().unwrap_or(0.0);
    let tolerance = tol.unwrap_or_else(|| linalg::default_rank_tolerance(rows, cols, sigma_max));
    let rank = sv.iter().filter(|&&s| s > tolerance).count();
    // The rank relevant to `required` columns: singular values beyond the smaller dimension are 0.
    let smallest_needed = if sv.len() >= required && required > 0 { sv[required - 1] } else { 0.0 };
    let condition = if smallest_needed > 0.0 { sigma_max / smallest_needed } else { f64::INFINITY };
    Ok(RankReport {
        rank,
        required,
        tolerance,
        singular_values: sv,
        sigma_min: if required > 0 { smallest_needed } else { sigma_min },
        condition,
        full_rank: rank >= required,
    })
}

/// Bound on the sweeps of [`balance`]; each sweep rescales every state at most once. Hitting it is
/// harmless (the scaling found so far is used) and LAPACK's `gebal` needs far fewer in practice.
pub const MAX_BALANCE_SWEEPS: usize = 64;

/// Balancing whose scaling spreads less than `2^BALANCE_SKIP_EXPONENT` (1024; `max d / min d`,
/// a common factor only scales C) is not applied: the pair is then analysed as given, so that the reported singular values are those of
/// the user's matrices. A scaling that mild cannot move the `√eps`-relative tolerances across a
/// decision of a well-posed problem; the badly scaled pairs that fool unbalanced rank decisions
/// (issue 15: `A = [[0, 1e16], [0, 0]]`) need factors of `2^27` and more.
pub const BALANCE_SKIP_EXPONENT: i32 = 10;

/// Largest exponent `k` of one rescaling `2^k` in [`balance`] (`2^1023` is the largest power of two;
/// a ratio of finite norms can ask for more). A state needing more gets it over several sweeps.
pub const BALANCE_MAX_STEP: i32 = 500;

/// Rounds of [`balance`]: each round balances the states that have both a row and a column
/// (off the diagonal) and then gives the one-sided states their scale (see there). Bounded; two
/// rounds reach the fixed point in practice, the rest is a safety margin.
pub const MAX_BALANCE_ROUNDS: usize = 4;

/// gebal's rule: a state is rescaled only when the new row and column norms satisfy
/// `c'² + r'² < BALANCE_IMPROVEMENT · (c² + r²)`, a clear improvement, so the sweeps terminate.
pub const BALANCE_IMPROVEMENT: f64 = 0.95;

/// When the PBH count and the staircase disagree and `‖C‖/‖A‖` (observability form, after
/// balancing) is beyond `2^±PBH_SCALE_EXPONENT` (1024), the warning names that ratio as the cause:
/// the PBH singular values of `[λI − A; C]` are not invariant under a scalar factor of `C`, the
/// staircase verdict (decided on the pair scaled to unit size) is.
pub const PBH_SCALE_EXPONENT: i32 = 10;

/// Two eigenvalues closer than this (relative to `1 + |λ|`) are one mode when the PBH test's lost
/// unstable modes join the staircase's offending ones.
const PBH_SAME_MODE: f64 = 1e-8;

/// Diagonal state scaling `d` (powers of two) that balances the pair `(A, C)` in the manner of
/// SLICOT `TB01ID` / LAPACK `gebal`: for each state the norm of its column of `[A; C]` and of its row
/// of `A` (diagonal excluded) are brought within a factor of two of each other. The balanced pair
/// is `(D⁻¹ A D, C D)`; it has the same eigenvalues and the same observability structure, and it
/// is (up to the power-of-two rounding) the same pair whatever diagonal scaling the input had, so
/// rank decisions made on it are invariant under diagonal state scaling. The controllability form
/// passes `(Aᵀ, Bᵀ)`.
///
/// A state whose column of `[A; C]` (or whose row of `A`) is zero off the diagonal cannot be
/// balanced that way: its scale is free (e.g. a mode that nothing observes, in the form
/// `a[(j, i)] = 0`, `c[i] = 0`), and left as given it carries an arbitrary scale into the norms
/// the tolerances are relative to (issue 15 item 5). Such a one-sided state is scaled so that its
/// nonzero side has the root-mean-square size of the balanced two-sided part's off-diagonal
/// entries (1 when there is none), which again does not depend on the input's scaling. States
/// with neither a row nor a column are left alone.
pub fn balance(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Vec<f64> {
    let n = a.nrows();
    let mut ab = a.clone();
    let mut cb = c.clone();
    let mut d = vec![1.0_f64; n];
    let norms = |ab: &DMatrix<f64>, cb: &DMatrix<f64>, i: usize| {
        let col = ((0..n).filter(|&j| j != i).map(|j| ab[(j, i)].powi(2)).sum::<f64>()
            + cb.column(i).norm_squared())
        .sqrt();
        let row = (0..n).filter(|&j| j != i).map(|j| ab[(i, j)].powi(2)).sum::<f64>().sqrt();
        (col, row)
    };
    let apply = |ab: &mut DMatrix<f64>, cb: &mut DMatrix<f64>, d: &mut [f64], i: usize, f: f64| {
        d[i] *= f;
        ab.column_mut(i).scale_mut(f);
        cb.column_mut(i).scale_mut(f);
        ab.row_mut(i).scale_mut(1.0 / f);
    };
    for _ in 0..MAX_BALANCE_ROUNDS {
        let before = d.clone();
        for _ in 0..MAX_BALANCE_SWEEPS {
            let mut changed = false;
            for i in 0..n {
                let (col, row) = norms(&ab, &cb, i);
                if !(col > 0.0 && row > 0.0 && col.is_finite() && row.is_finite()) {
                    continue;
                }
                // f = 2^k with col·f ≈ row/f.
                let k =
                    ((0.5 * (row / col).log2()).round() as i32).clamp(-BALANCE_MAX_STEP, BALANCE_MAX_STEP);
                if k == 0 {
                    continue;
                }
                let f = 2f64.powi(k);
                if (col * f).powi(2) + (row / f).powi(2) >= BALANCE_IMPROVEMENT * (col * col + row * row) {
                    continue;
                }
                apply(&mut ab, &mut cb, &mut d, i, f);
                changed = true;
            }
            if !changed {
                break;
            }
        }
        // The reference size: RMS of the off-diagonal entries among two-sided states.
        let two_sided: Vec<usize> = (0..n)
            .filter(|&i| {
                let (col, row) = norms(&ab, &cb, i);
                col > 0.0 && row > 0.0
            })
            .collect();
        let (sum, count) = two_sided
            .iter()
            .flat_map(|&i| two_sided.iter().map(move |&j| (i, j)))
            .filter(|&(i, j)| i != j && ab[(i, j)] != 0.0)
            .fold((0.0_f64, 0usize), |(s, k), (i, j)| (s + ab[(i, j)].powi(2), k + 1));
        let reference = if count > 0 { (sum / count as f64).sqrt() } else { 1.0 };
        for i in 0..n {
            let (col, row) = norms(&ab, &cb, i);
            let side = match (col > 0.0, row > 0.0) {
                (true, false) => col,
                (false, true) => row,
                _ => continue,
            };
            if !(side.is_finite() && reference.is_finite() && reference > 0.0) {
                continue;
            }
            // The nonzero side holds up to n − 1 (+ outputs) entries: compare its RMS.
            let entries = if col > 0.0 { n - 1 + cb.nrows() } else { n - 1 }.max(1) as f64;
            let k = ((reference / (side / entries.sqrt())).log2().round() as i32)
                .clamp(-BALANCE_MAX_STEP, BALANCE_MAX_STEP);
            if k == 0 {
                continue;
            }
            // A column grows with f, a row shrinks with it.
            let f = if col > 0.0 { 2f64.powi(k) } else { 2f64.powi(-k) };
            apply(&mut ab, &mut cb, &mut d, i, f);
        }
        if d == before {
            break;
        }
    }
    d
}

/// Checks that a Kalman matrix of `rows × cols` entries may be formed.
fn kalman_size(what: &'static str, rows: usize, cols: usize) -> Result<()> {
    let size = (rows as u128) * (cols as u128);
    if size > MAX_KALMAN_ENTRIES as u128 {
        return Err(Error::TooLarge {
            what,
            size,
            limit: MAX_KALMAN_ENTRIES as u128,
            unit: "matrix entries",
        });
    }
    Ok(())
}

/// Singular values of the observability matrix `[C; C Â; …; C Â^{n−1}]` with `Â = A / σ`, without
/// forming it: the blocks are stacked and compressed by QR (an orthogonal transformation, which keeps
/// the singular values) whenever more than `2n` rows accumulate. `σ = 1` unless a power of `A`
/// would leave the safe range of the decompositions (see [`linalg::SAFE_EXPONENT`]); then `σ` is
/// the power of two at or above `‖A‖_F`, so `‖Â‖₂ ≤ 1` and no block can overflow. Returns the
/// singular values (descending) and `σ`.
///
/// With an unscaled Hessenberg form `(Qᵀ A Q, C Q)` of the pair at hand (`form`), the blocks are
/// `C Q (Qᵀ A Q)^k = C A^k Q` (the same singular values), formed with the Hessenberg matrix and
/// folded into one triangular factor as they come (see `PbhForm::kalman_triangle`): half the
/// products and no stack.
fn kalman_singular_values(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    form: Option<&linalg::pbh::PbhForm>,
) -> Result<(Vec<f64>, f64)> {
    let n = a.nrows();
    let limit = 2f64.powi(linalg::SAFE_EXPONENT);
    let c_abs = c.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    // A uniform power-of-two scale of C scales every singular value exactly by the same factor.
    let c_scale = linalg::decomposition_scale(c_abs);
    let c0 = c * c_scale;
    let p = c.nrows();
    // The stack of blocks lives in one buffer of 2n + p rows: compressed by QR to its triangular
    // factor whenever the next block would not fit.
    let capacity = 2 * n + p;
    let attempt = |sigma: f64| -> Option<DMatrix<f64>> {
        if let Some(form) = form.filter(|f| f.is_unscaled()) {
            return form.kalman_triangle(sigma, c_scale, limit);
        }
        let a_hat = if sigma == 1.0 { a.clone() } else { a / sigma };
        let mut acc = DMatrix::<f64>::zeros(capacity, n);
        let mut rows = 0usize;
        let mut block = c0.clone();
        let mut next = DMatrix::<f64>::zeros(p, n);
        for k in 0..n {
            if block.iter().any(|x| x.is_nan() || x.abs() > limit) {
                return None;
            }
            if rows + p > capacity {
                let r = acc.rows(0, rows).into_owned().qr().r();
                rows = r.nrows();
                acc.rows_mut(0, rows).copy_from(&r);
            }
            acc.rows_mut(rows, p).copy_from(&block);
            rows += p;
            if k + 1 < n {
                block.mul_to(&a_hat, &mut next);
                std::mem::swap(&mut block, &mut next);
            }
        }
        // Only the triangular factor's singular values are needed: a QR first halves the SVD.
        let acc = acc.rows(0, rows).into_owned();
        Some(if rows > n { acc.qr().r() } else { acc })
    };
    let (acc, sigma) = match attempt(1.0) {
        Some(acc) => (acc, 1.0),
        None => {
            let fro = linalg::frobenius(a.iter());
            let sigma = 2f64.powi(fro.log2().ceil() as i32);
            // ‖A‖_F itself beyond f64 (entries near f64::MAX): no finite time scale exists.
            if !sigma.is_finite() {
                return Err(Error::Overflow {
                    what: "the time scale of the Kalman matrix (‖A‖ is beyond the range of f64)",
                });
            }
            (attempt(sigma).ok_or(Error::NonFiniteIntermediate { stage: "observability matrix" })?, sigma)
        }
    };
    let sv: Vec<f64> = linalg::singular_values(&acc)?.into_iter().map(|s| s / c_scale).collect();
    // C (or B) near f64::MAX: the singular values in the user's units are beyond f64, and a rank
    // decided against an inf tolerance would be 0 (issue 15, the `observability` fuzz target).
    if sv.iter().any(|s| !s.is_finite()) {
        return Err(Error::Overflow {
            what: "the singular values of the Kalman matrix (obsv(A, C) or ctrb(A, B))",
        });
    }
    Ok((sv, sigma))
}

/// Controllability matrix `[B, AB, A²B, …, A^{n−1}B]` (n x n·m).
///
/// # Errors
/// [`Error::Shape`], [`Error::Empty`], [`Error::NonFinite`] for a non-square `A` or a `B` whose rows
/// differ from the states.
///
/// # Examples
/// ```
/// use luenberger::analysis::ctrb;
/// use nalgebra::dmatrix;
/// let c = ctrb(&dmatrix![1.0, 2.0; 3.0, 4.0], &dmatrix![5.0; 7.0])?;
/// assert_eq!(c, dmatrix![5.0, 19.0; 7.0, 43.0]);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn ctrb(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = check_pair(a, "B", b, true)?;
    let m = b.ncols();
    kalman_size("controllability matrix ctrb(A, B)", n, n.saturating_mul(m))?;
    let mut out = DMatrix::<f64>::zeros(n, n * m);
    let mut block = b.clone();
    for k in 0..n {
        out.view_mut((0, k * m), (n, m)).copy_from(&block);
        if k + 1 < n {
            block = a * &block;
        }
    }
    if out.iter().any(|x| !x.is_finite()) {
        return Err(Error::Overflow { what: "controllability matrix ctrb(A, B)" });
    }
    Ok(out)
}

/// Observability matrix `[C; CA; CA²; …; CA^{n−1}]` (n·p x n).
///
/// # Errors
/// As [`ctrb`], for `C` whose columns differ from the states.
///
/// # Examples
/// ```
/// use luenberger::analysis::obsv;
/// use nalgebra::dmatrix;
/// let o = obsv(&dmatrix![1.0, 2.0; 3.0, 4.0], &dmatrix![5.0, 7.0])?;
/// assert_eq!(o, dmatrix![5.0, 7.0; 26.0, 38.0]);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn obsv(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let n = check_pair(a, "C", c, false)?;
    let p = c.nrows();
    kalman_size("observability matrix obsv(A, C)", n.saturating_mul(p), n)?;
    let mut out = DMatrix::<f64>::zeros(n * p, n);
    let mut block = c.clone();
    for k in 0..n {
        out.view_mut((k * p, 0), (p, n)).copy_from(&block);
        if k + 1 < n {
            block = &block * a;
        }
    }
    if out.iter().any(|x| !x.is_finite()) {
        return Err(Error::Overflow { what: "observability matrix obsv(A, C)" });
    }
    Ok(out)
}

fn check_pair(a: &DMatrix<f64>, what: &'static str, m: &DMatrix<f64>, input: bool) -> Result<usize> {
    let n = validate::square("A", a)?;
    validate::finite("A", a)?;
    validate::non_empty(what, m)?;
    if input {
        validate::dims(what, m, Some(n), None, "rows = states of A")?;
    } else {
        validate::dims(what, m, None, Some(n), "columns = states of A")?;
    }
    validate::finite(what, m)?;
    Ok(n)
}

/// Verdict of the PBH test for one mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeVerdict {
    /// The PBH singular value is above the tolerance: the output sees (the input moves) this mode.
    Retained,
    /// At or below the tolerance: unobservable (uncontrollable) mode.
    Lost,
}

/// The PBH test at one eigenvalue of `A`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeReport {
    /// The eigenvalue `λ` of `A`.
    pub eigenvalue: Complex<f64>,
    /// Smallest singular value of `[λI − A; C]` (observability) or `[A − λI, B]` (controllability).
    pub sigma_min: f64,
    /// Tolerance it was compared against.
    pub tolerance: f64,
    /// `Retained` (observable/controllable) or `Lost`.
    pub verdict: ModeVerdict,
    /// Whether the mode is stable with the analysis's margin.
    pub stable: bool,
    /// `−Re λ` (continuous) or `1 − |λ|` (discrete); positive when stable.
    pub stability_distance: f64,
}

/// PBH test at every eigenvalue of `A` for the pair `(A, C)` (observability form `[λI − A; C]`).
/// For controllability of `(A, B)` pass `(Aᵀ, Bᵀ)`. `stability_margin` decides each mode's
/// `stable` flag (include any rounding allowance in it).
///
/// One report per eigenvalue (complex pairs both listed), in the order of the quasi-triangular
/// form the Francis iteration reaches.
///
/// Cost: one Hessenberg reduction `H = Qᵀ A Q` shared by all modes, then per distinct eigenvalue a
/// Givens QR of `[H − λI; C Q]` (`O((p + 1) n²)`) and a Lanczos iteration on its triangular factor
/// for the smallest singular value: `O(n³)` time and `O(n²)` memory in all (issue 16). The value is
/// that of a dense SVD of `[λI − A; C]` to about `1e-8` relative (the iteration stops at a
/// relative change of `1e-8`, `LANCZOS_TOLERANCE`); a value at the rounding level
/// (`~eps·‖[A; C]‖_F`) is reported as that level.
///
/// # Errors
/// Shape/finiteness errors as [`obsv`]; [`Error::NoConvergence`] if the eigenvalue iteration hits
/// its bound; [`Error::NonFiniteIntermediate`] if a decomposition meets an overflow.
pub fn pbh_modes(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    domain: TimeDomain,
    tolerance: Option<f64>,
    stability_margin: f64,
) -> Result<Vec<ModeReport>> {
    check_pair(a, "C", c, false)?;
    let form = linalg::pbh::PbhForm::new(a, c)?;
    pbh_modes_of(&form, a, c, domain, tolerance, stability_margin)
}

/// [`pbh_modes`] on the Hessenberg form `form` of `(a, c)` (checked by the caller).
fn pbh_modes_of(
    form: &linalg::pbh::PbhForm,
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    domain: TimeDomain,
    tolerance: Option<f64>,
    stability_margin: f64,
) -> Result<Vec<ModeReport>> {
    // `rel · (‖[A; C]‖_F + |λ|)`, summed term by term: the norm alone may overflow.
    let scaled = linalg::scaled_frobenius(DEFAULT_RELATIVE_TOLERANCE, a.iter().chain(c.iter()));
    let eigenvalues = form.eigenvalues()?;
    // Entries near the top of the range of f64 can give an eigenvalue that overflows although
    // every input is finite (found by fuzzing): an error, not a mode at infinity.
    if eigenvalues.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(Error::NonFiniteIntermediate { stage: "eigenvalues of A for the PBH test" });
    }
    let sigmas = form.sigma_mins(&eigenvalues);
    // A margin beyond f64 (entries near `f64::MAX` in B or C, found by fuzzing) is not a number
    // the report can carry: the overflow is an error, as for the Kalman matrix.
    if sigmas.iter().any(|s| !s.is_finite()) {
        return Err(Error::Overflow {
            what: "PBH margins σ_min([λI − A; C]) (entries near the range of f64)",
        });
    }
    eigenvalues
        .into_iter()
        .zip(sigmas)
        .map(|(lambda, sigma_min)| {
            let tol = tolerance.unwrap_or_else(|| scaled + (lambda * DEFAULT_RELATIVE_TOLERANCE).norm());
            Ok(ModeReport {
                eigenvalue: lambda,
                sigma_min,
                tolerance: tol,
                verdict: if sigma_min > tol { ModeVerdict::Retained } else { ModeVerdict::Lost },
                stable: domain.is_stable_with_margin(lambda, stability_margin),
                stability_distance: domain.stability_distance(lambda),
            })
        })
        .collect()
}

/// Which property a [`PairReport`] is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Property {
    /// Observability of `(A, C)`; the weak form is detectability.
    Observability,
    /// Controllability of `(A, B)`; the weak form is stabilizability.
    Controllability,
}

/// The full observability (or controllability) analysis of a model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairReport {
    /// Observability or controllability.
    pub property: Property,
    /// Time domain (what "stable" means).
    pub domain: TimeDomain,
    /// Number of states.
    pub states: usize,
    /// Rank of the Kalman matrix `obsv(A, C)` / `ctrb(A, B)`.
    pub matrix_rank: RankReport,
    /// PBH test at every eigenvalue.
    pub modes: Vec<ModeReport>,
    /// Observable / controllable: the staircase decomposition finds no hidden part
    /// (`staircase_order == states`), and the PBH test marks no mode lost beyond the staircase's
    /// hidden part. A mode PBH marks lost bounds the distance to a pair without the property, so
    /// it overrules the staircase, except when the output is scaled far from `A` (the
    /// [`AnalysisWarning::PbhDisagreement`] then carries `output_scale`: PBH depends on units).
    pub holds: bool,
    /// Dimension of the observable (controllable) part found by the staircase decomposition.
    pub staircase_order: usize,
    /// Detectable / stabilizable: every eigenvalue of the unobservable (uncontrollable) part of the
    /// staircase form is stable with `stability_margin`, and so is every mode the PBH test marks
    /// lost when it overrules the staircase (see `holds`).
    pub weakly_holds: bool,
    /// Eigenvalues of the unobservable (uncontrollable) part of the staircase form.
    pub hidden_modes: Vec<Complex<f64>>,
    /// Hidden modes that violate the stability requirement (they make the pair undetectable /
    /// unstabilizable): the staircase's, and the PBH test's lost unstable modes when it overrules
    /// the staircase (see `holds`).
    pub offending_modes: Vec<Complex<f64>>,
    /// The margin used.
    pub stability_margin: f64,
    /// The rounding allowance added to the margin (see [`AnalysisOptions::stability_tolerance`]).
    pub stability_tolerance: f64,
    /// Smallest PBH singular value over all modes: how close the pair is to losing the property.
    /// Serialized like [`RankReport::condition`] (it is finite for every model with a state).
    #[serde(with = "non_finite_as_string")]
    pub min_mode_sigma: f64,
    /// The diagonal state scaling `d` of the balanced pair `(D⁻¹ A D, C D)` on which every number
    /// and decision of this report was made (see [`balance`]); `None` when the pair was analysed
    /// as given. Eigenvalues are unaffected.
    pub state_scaling: Option<Vec<f64>>,
    /// `σ` of the Kalman matrix `[C; C (A/σ); …]` whose singular values `matrix_rank` reports: 1
    /// unless the powers of `A` would overflow (see [`MAX_KALMAN_ENTRIES`] and the module docs).
    pub kalman_time_scale: f64,
    /// How far to trust the verdict ([`AnalysisStatus::from_warnings`]).
    pub status: AnalysisStatus,
    /// Disagreements between the tests, scaling problems, etc. (typed; serialized with `kind`
    /// and `message`).
    #[serde(with = "crate::warning::serde_list")]
    pub warnings: Vec<AnalysisWarning>,
}

impl PairReport {
    /// Modes whose PBH verdict is [`ModeVerdict::Lost`].
    pub fn lost_modes(&self) -> impl Iterator<Item = &ModeReport> {
        self.modes.iter().filter(|m| m.verdict == ModeVerdict::Lost)
    }
}

/// Observability analysis of `(A, C)`: rank of `obsv(A, C)`, PBH at each eigenvalue, staircase
/// (which decides the verdicts), detectability with `opts.stability_margin`.
///
/// # When to use
/// Before designing an observer: an observer with arbitrary poles exists iff the pair is
/// observable; a stable observer exists iff it is detectable (hidden modes stable). The PBH
/// singular values show which mode is close to being lost, e.g. a joint whose encoder carries
/// little information.
///
/// # Errors
/// Shape/finiteness errors; [`Error::NoConvergence`] if an eigenvalue or SVD iteration hits its bound.
///
/// # Examples
/// ```
/// use luenberger::analysis::{observability, AnalysisOptions};
/// use luenberger::ContinuousStateSpace;
/// use nalgebra::dmatrix;
/// // The lesson's joint: position measured, velocity reconstructed.
/// let joint = ContinuousStateSpace::new(
///     dmatrix![0.0, 1.0; 0.0, -1.0], dmatrix![0.0; 5.0], dmatrix![1.0, 0.0], None)?;
/// let r = observability(&joint, &AnalysisOptions::default())?;
/// assert!(r.holds && r.weakly_holds);
/// assert_eq!(r.matrix_rank.rank, 2);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// Kalman (1963), Hautus (1969), Van Dooren (1981); see the module documentation.
pub fn observability<M: LinearSystem + ?Sized>(model: &M, opts: &AnalysisOptions) -> Result<PairReport> {
    analyze_pair(model.a(), model.c(), model.domain(), opts, Property::Observability)
}

/// Controllability analysis of `(A, B)` (the dual of [`observability`]): rank of `ctrb(A, B)`,
/// PBH `[A − λI, B]` at each eigenvalue, staircase, stabilizability.
///
/// # When to use
/// Before designing state feedback `u = −K x` (closed loop `A − B K`): arbitrary poles need
/// controllability, a stabilizing `K` needs stabilizability.
///
/// # Errors
/// As [`observability`].
pub fn controllability<M: LinearSystem + ?Sized>(model: &M, opts: &AnalysisOptions) -> Result<PairReport> {
    analyze_pair(
        &model.a().transpose(),
        &model.b().transpose(),
        model.domain(),
        opts,
        Property::Controllability,
    )
}

/// Observability-form analysis of `(a, c)`; controllability passes the transposed pair.
/// From this many states on, [`analyze_pair`] runs its three independent parts in parallel.
const PARALLEL_ANALYSIS_STATES: usize = 48;

fn analyze_pair(
    a: &DMatrix<f64>,
    c: &DMatrix<f64>,
    domain: TimeDomain,
    opts: &AnalysisOptions,
    property: Property,
) -> Result<PairReport> {
    if !(opts.stability_margin.is_finite() && opts.stability_margin >= 0.0) {
        return Err(Error::InvalidArgument {
            what: "stability margin",
            value: opts.stability_margin.to_string(),
            reason: "must be finite and non-negative".to_string(),
        });
    }
    for (what, t) in [
        ("rank tolerance", opts.rank_tolerance),
        ("PBH tolerance", opts.pbh_tolerance),
        ("staircase tolerance", opts.staircase_tolerance),
        ("stability tolerance", opts.stability_tolerance),
    ] {
        if let Some(t) = t {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::InvalidArgument {
                    what,
                    value: t.to_string(),
                    reason: "must be finite and non-negative".to_string(),
                });
            }
        }
    }
    let n = check_pair(a, "C", c, false)?;
    if n > MAX_ANALYSIS_STATES {
        return Err(Error::TooLarge {
            what: "the observability/controllability analysis",
            size: n as u128,
            limit: MAX_ANALYSIS_STATES as u128,
            unit: "states",
        });
    }
    // Decide on the balanced pair when balancing matters (see [`balance`]); report the scaling.
    let original = (a, c);
    let mut d = balance(a, c);
    // Only the spread of `d` matters to A (a common factor scales C alone): skip on the spread,
    // and take out the common factor (the power of two nearest the geometric mean) so that C
    // keeps its size.
    let (lo, hi) = d.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    let state_scaling = if n == 0 || hi / lo <= 2f64.powi(BALANCE_SKIP_EXPONENT) {
        None
    } else {
        let mean_exp = (d.iter().map(|x| x.log2()).sum::<f64>() / n as f64).round() as i32;
        let common = 2f64.powi(mean_exp);
        d.iter_mut().for_each(|x| *x /= common);
        Some(d)
    };
    let (a_bal, c_bal);
    let (a, c) = match &state_scaling {
        None => (a, c),
        Some(d) => {
            a_bal = DMatrix::from_fn(n, n, |i, j| a[(i, j)] * d[j] / d[i]);
            c_bal = DMatrix::from_fn(c.nrows(), n, |i, j| c[(i, j)] * d[j]);
            (&a_bal, &c_bal)
        }
    };
    // A scaling so extreme that the balanced pair overflows: analyse the pair as given.
    let (a, c, state_scaling) = if a.iter().chain(c.iter()).all(|x| x.is_finite()) {
        (a, c, state_scaling)
    } else {
        (original.0, original.1, None)
    };
    let stability_tolerance = opts.stability_tolerance.unwrap_or_else(|| {
        linalg::scaled_frobenius(DEFAULT_RELATIVE_TOLERANCE, a.iter()).max(DEFAULT_RELATIVE_TOLERANCE)
    });
    let effective_margin = opts.stability_margin + stability_tolerance;
    // Observability of (A, C) is that of (αA, γC) for any α, γ ≠ 0. With the default tolerance the
    // staircase decides on A and C each scaled by a power of two to unit size, so that its
    // tolerance `√eps·max(‖A‖, ‖C‖, 1)` is relative to both and the verdict does not depend on the
    // units of time or of the output (nor, after balancing, of the states). A user tolerance is
    // absolute: it applies to the pair as analysed.
    let (alpha, gamma) = match opts.staircase_tolerance {
        Some(_) => (1.0, 1.0),
        None => (unit_scale(a), unit_scale(c)),
    };
    // The staircase is independent of the rest, and so are the Kalman singular values and the
    // PBH test once their shared Hessenberg form exists: from `PARALLEL_ANALYSIS_STATES` states
    // on, the staircase runs beside the Hessenberg reduction and the other two beside each
    // other (the PBH test splits its modes further). Each is computed exactly as on its own, and
    // the errors are reported in the same order as one after the other.
    let parallel = n >= PARALLEL_ANALYSIS_STATES;
    let stair =
        || staircase(&(a.transpose() * alpha), &(c.transpose() * gamma), opts.staircase_tolerance, false);
    let rest = || -> Result<_> {
        // One Hessenberg form serves the Kalman singular values and the PBH test of every mode.
        let form = linalg::pbh::PbhForm::new(a, c)?;
        let kalman = || kalman_singular_values(a, c, Some(&form));
        let pbh = || pbh_modes_of(&form, a, c, domain, opts.pbh_tolerance, effective_margin);
        Ok(if parallel { rayon::join(kalman, pbh) } else { (kalman(), pbh()) })
    };
    let (stair, rest) = if parallel { rayon::join(stair, rest) } else { (stair(), rest()) };
    let (kalman, modes) = rest?;
    let (kalman_sv, kalman_time_scale) = kalman?;
    let matrix_rank = rank_report_of(kalman_sv, n * c.nrows(), n, n, opts.rank_tolerance)?;
    let modes = modes?;
    let stair = stair?;
    let order = stair.order;
    let hidden_modes = if order < n {
        let a22 = stair.a.view((order, order), (n - order, n - order)).into_owned();
        let modes: Vec<Complex<f64>> = linalg::eigenvalues(&a22)?.into_iter().map(|l| l / alpha).collect();
        // Undoing the unit scaling can overflow for entries near `f64::MAX` (found by fuzzing).
        if modes.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
            return Err(Error::NonFiniteIntermediate {
                stage: "eigenvalues of the hidden part of the staircase form",
            });
        }
        modes
    } else {
        Vec::new()
    };
    let mut offending_modes: Vec<_> = hidden_modes
        .iter()
        .copied()
        .filter(|&l| !domain.is_stable_with_margin(l, effective_margin))
        .collect();
    let lost = modes.iter().filter(|m| m.verdict == ModeVerdict::Lost).count();
    // PBH compares the size of C with that of λI − A; the staircase decides scale-free.
    // A ratio that underflows to 0 or overflows (entries near the ends of f64) is as far out.
    let output_scale = norm_ratio(c, a).filter(|r| r.log2().abs() > f64::from(PBH_SCALE_EXPONENT));
    // A PBH singular value at an eigenvalue bounds the distance to a pair that loses the
    // property, so a mode PBH marks lost is a certificate; the staircase's rank decisions are
    // not: a hidden mode larger than the visible part's chain is amplified at every step (by
    // about |λ| over the step's singular values), so with few outputs its rounding-level
    // coupling can pass the tolerance after a few steps. When PBH loses more modes than the
    // staircase hides, and the output is not scaled far from A (PBH then depends on the units),
    // the property does not hold, and PBH's unstable lost modes are offending ones.
    let pbh_veto = lost > n - order && output_scale.is_none();
    if pbh_veto {
        let seen = |z: Complex<f64>, list: &[Complex<f64>]| {
            list.iter().any(|h| (h - z).norm() <= PBH_SAME_MODE * (1.0 + z.norm()))
        };
        for m in modes.iter().filter(|m| m.verdict == ModeVerdict::Lost && !m.stable) {
            if !seen(m.eigenvalue, &offending_modes) {
                offending_modes.push(m.eigenvalue);
            }
        }
    }
    let min_mode_sigma = modes.iter().map(|m| m.sigma_min).fold(f64::INFINITY, f64::min);
    let mut warnings = Vec::new();
    if let Some(d) = &state_scaling {
        let (smallest, largest) =
            d.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), &x| (lo.min(x), hi.max(x)));
        warnings.push(AnalysisWarning::BadlyScaled { smallest, largest });
    }
    if kalman_time_scale != 1.0 {
        warnings.push(AnalysisWarning::KalmanOverflow { time_scale: kalman_time_scale });
    }
    if matrix_rank.full_rank != (order == n) {
        warnings.push(AnalysisWarning::RankDisagreement {
            property,
            kalman_rank: matrix_rank.rank,
            states: n,
            staircase_order: order,
        });
    }
    if lost != n - order {
        warnings.push(AnalysisWarning::PbhDisagreement {
            property,
            pbh_lost: lost,
            staircase_hidden: n - order,
            output_scale,
        });
    }
    if matrix_rank.condition > KALMAN_CONDITION_WARNING && matrix_rank.full_rank {
        warnings.push(AnalysisWarning::IllConditioned { property, condition: matrix_rank.condition });
    }
    Ok(PairReport {
        property,
        domain,
        states: n,
        holds: order == n && !pbh_veto,
        matrix_rank,
        modes,
        staircase_order: order,
        weakly_holds: offending_modes.is_empty(),
        hidden_modes,
        offending_modes,
        stability_margin: opts.stability_margin,
        stability_tolerance,
        min_mode_sigma,
        state_scaling,
        kalman_time_scale,
        status: AnalysisStatus::from_warnings(&warnings),
        warnings,
    })
}

/// Largest `|k|` of the unit scaling `2^k` (keeps `2^k` a normal double; the guarded
/// decompositions rescale what remains).
const UNIT_SCALE_MAX_EXPONENT: i32 = 1000;

/// The power of two `2^k` with `‖2^k m‖_F` in `[1, 2)`; 1 for a zero matrix. Exact scaling. When
/// `‖m‖_F` itself is beyond f64 (entries near `f64::MAX`, found by fuzzing: the pair was then
/// decided unscaled against an infinite tolerance, every rank 0), `k` comes from the largest
/// entry and the entry count instead, so that `‖2^k m‖_F < 1`.
fn unit_scale(m: &DMatrix<f64>) -> f64 {
    let f = linalg::frobenius(m.iter());
    let k = if f > 0.0 && f.is_finite() {
        -f.log2().floor() as i32
    } else if f.is_infinite() {
        let max_abs = m.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
        let count_bits = (m.len() as f64).sqrt().log2().ceil() as i32;
        -(max_abs.log2().floor() as i32 + count_bits + 1)
    } else {
        return 1.0;
    };
    2f64.powi(k.clamp(-UNIT_SCALE_MAX_EXPONENT, UNIT_SCALE_MAX_EXPONENT))
}

/// An orthogonal staircase (Kalman) decomposition.
///
/// Controllability form (from [`staircase_controllability`]):
/// `Zᵀ A Z = [[A_c, A_12], [0, A_u]]`, `Zᵀ B = [[B_c], [0]]`, with `(A_c, B_c)` controllable and in
/// staircase form (each sub-diagonal block has full row rank).
/// Observability form (from [`staircase_observability`]): `Zᵀ A Z = [[A_o, 0], [A_21, A_u]]`,
/// `C Z = [C_o, 0]`, with `(A_o, C_o)` observable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Staircase {
    /// The orthogonal transformation `Z` (new state `z = Zᵀ x`).
    #[serde(with = "crate::serde_rows::matrix")]
    pub z: DMatrix<f64>,
    /// `Zᵀ A Z`.
    #[serde(with = "crate::serde_rows::matrix")]
    pub a: DMatrix<f64>,
    /// `Zᵀ B` (controllability form) or `(C Z)ᵀ`'s dual `C Z` (observability form); see the type docs.
    #[serde(with = "crate::serde_rows::matrix")]
    pub io: DMatrix<f64>,
    /// Dimension of the controllable (observable) part.
    pub order: usize,
    /// Sizes of the staircase blocks (their sum is `order`).
    pub block_sizes: Vec<usize>,
    /// Absolute rank tolerance used at every step.
    pub tolerance: f64,
}

/// Controllability staircase of `(A, B)` by orthogonal transformations (SVD-based rank decisions),
/// the algorithm of SLICOT `AB01ND`.
///
/// `tol` defaults to `√eps·max(‖A‖_F, ‖B‖_F, 1)` (see [`AnalysisOptions::staircase_tolerance`]).
///
/// # Errors
/// Shape/finiteness errors as [`ctrb`]; [`Error::NoConvergence`] if an SVD hits its iteration bound.
///
/// # Examples
/// ```
/// use luenberger::analysis::staircase_controllability;
/// use nalgebra::dmatrix;
/// // x2 is not reachable from u.
/// let s = staircase_controllability(&dmatrix![-1.0, 0.0; 0.0, -2.0], &dmatrix![1.0; 0.0], None)?;
/// assert_eq!(s.order, 1);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn staircase_controllability(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: Option<f64>) -> Result<Staircase> {
    staircase(a, b, tol, true)
}

/// [`staircase_controllability`], accumulating `Z` only when `want_z` (otherwise `z` is empty):
/// the analysis needs the order and the hidden block, not the transformation.
///
/// Each step compresses the block that feeds the remaining states (`r` rows, at most `m` or the
/// previous block size columns) by a Householder QR followed by an SVD of its small triangular
/// factor, and applies the reflectors to `A`, `B` (and `Z`) directly: `O(n² · block)` per step,
/// `O(n³)` in all (issue 16), with the same rank decisions as an SVD of the block itself.
fn staircase(a: &DMatrix<f64>, b: &DMatrix<f64>, tol: Option<f64>, want_z: bool) -> Result<Staircase> {
    let n = check_pair(a, "B", b, true)?;
    let fro = |m: &DMatrix<f64>| linalg::frobenius(m.iter());
    let tolerance = tol.unwrap_or_else(|| DEFAULT_RELATIVE_TOLERANCE * fro(a).max(fro(b)).max(1.0));
    let mut at = a.clone();
    let mut bt = b.clone();
    let mut z = if want_z { DMatrix::<f64>::identity(n, n) } else { DMatrix::<f64>::zeros(0, 0) };
    let mut k = 0usize; // states already in the controllable part
    let mut prev = 0usize; // start column of the block that feeds the remaining states
    let mut block_sizes = Vec::new();
    let mut first = true;
    // Each pass either adds at least one state or stops, so n passes bound the loop.
    for _ in 0..n {
        if k == n {
            break;
        }
        let rows = n - k;
        let feed = if first {
            bt.rows(k, rows).into_owned()
        } else {
            let last = block_sizes.last().copied().unwrap_or(0);
            at.view((k, prev), (rows, last)).into_owned()
        };
        let compression = row_compression(feed, tolerance)?;
        let rank = compression.rank;
        if rank == 0 {
            // Nothing above the tolerance reaches the remaining states: the block is zero.
            if first {
                bt.rows_mut(k, rows).fill(0.0);
            } else {
                let last = block_sizes.last().copied().unwrap_or(0);
                at.view_mut((k, prev), (rows, last)).fill(0.0);
            }
            break;
        }
        // A ← diag(I, Uᵀ) A diag(I, U), likewise B and Z.
        // Rows k.. of A are zero left of the feed block (the staircase so far), and rows k.. of
        // B are zero after the first step.
        compression.apply_left(&mut at, k, prev);
        compression.apply_right(&mut at, k);
        if first {
            compression.apply_left(&mut bt, k, 0);
        }
        if want_z {
            compression.apply_right(&mut z, k);
        }
        // Exact zeros below the rank where the transformation annihilated the feed block.
        if first {
            bt.view_mut((k + rank, 0), (rows - rank, bt.ncols())).fill(0.0);
        } else {
            let last = block_sizes.last().copied().unwrap_or(0);
            at.view_mut((k + rank, prev), (rows - rank, last)).fill(0.0);
        }
        prev = k;
        k += rank;
        block_sizes.push(rank);
        first = false;
    }
    Ok(Staircase { z, a: at, io: bt, order: k, block_sizes, tolerance })
}

/// Observability staircase of `(A, C)`: the dual of [`staircase_controllability`] applied to
/// `(Aᵀ, Cᵀ)`, returned in observability form `Zᵀ A Z = [[A_o, 0], [A_21, A_u]]`, `C Z = [C_o, 0]`
/// (field `io` holds `C Z`).
///
/// # Errors
/// As [`staircase_controllability`].
pub fn staircase_observability(a: &DMatrix<f64>, c: &DMatrix<f64>, tol: Option<f64>) -> Result<Staircase> {
    check_pair(a, "C", c, false)?;
    let dual = staircase_controllability(&a.transpose(), &c.transpose(), tol)?;
    Ok(Staircase { a: dual.a.transpose(), io: dual.io.transpose(), ..dual })
}

/// An orthogonal `U = H₀ H₁ … H_{t−1} · diag(U_r, I)` with `Uᵀ M = [R; 0]`, `R` having `rank` rows:
/// Householder reflectors `H_j = I − τ_j v_j v_jᵀ` of a QR of `M`, then the left singular vectors
/// `U_r` of its `t × cols` triangular factor (`t = min(rows, cols)`). The rank counts the singular
/// values above `tol`: those of `M` itself.
struct RowCompression {
    /// `(v_j, τ_j)`, `v_j` over rows `j..`, `v_j[0] = 1`.
    reflectors: Vec<(Vec<f64>, f64)>,
    /// `U_r`, `t × t`.
    u_small: DMatrix<f64>,
    rank: usize,
}

fn row_compression(mut m: DMatrix<f64>, tol: f64) -> Result<RowCompression> {
    let (rows, cols) = m.shape();
    let t = rows.min(cols);
    let mut reflectors = Vec::with_capacity(t);
    for j in 0..t {
        let x = m.view((j, j), (rows - j, 1));
        let alpha = x[0];
        let tail = linalg::frobenius(x.iter().skip(1));
        let (v, tau, beta) = if tail == 0.0 {
            (vec![1.0; 1], 0.0, alpha)
        } else {
            let norm = alpha.hypot(tail);
            let beta = -norm.copysign(alpha);
            let denom = alpha - beta;
            let mut v: Vec<f64> = x.iter().map(|&e| e / denom).collect();
            v[0] = 1.0;
            ((v), (beta - alpha) / beta, beta)
        };
        // Columns j.. of M ← H_j M.
        if tau != 0.0 {
            for col in j + 1..cols {
                let mut c = m.view_mut((j, col), (rows - j, 1));
                let w = tau * v.iter().zip(c.iter()).map(|(a, b)| a * b).sum::<f64>();
                c.iter_mut().zip(&v).for_each(|(e, vi)| *e -= w * vi);
            }
        }
        m[(j, j)] = beta;
        m.view_mut((j + 1, j), (rows - j - 1, 1)).fill(0.0);
        reflectors.push((v, tau));
    }
    let r = m.view((0, 0), (t, cols)).into_owned();
    let (sv, u_sorted) = jacobi_left_singular(&r)?;
    let rank = sv.iter().filter(|&&s| s > tol).count();
    Ok(RowCompression { reflectors, u_small: u_sorted, rank })
}

/// Sweeps bound of [`jacobi_left_singular`]; one-sided Jacobi converges quadratically, a few
/// sweeps suffice.
const MAX_JACOBI_SWEEPS: usize = 60;

/// Singular values (descending) and left singular vectors of a small `t × cols` matrix `R`
/// (`t ≤ cols`) by one-sided Jacobi on the columns of `Rᵀ`: `Rᵀ J` has orthogonal columns whose
/// norms are the singular values, so `U = J`. Used instead of nalgebra's SVD for the staircase
/// blocks: nalgebra 0.35 returns a wrong singular value and `U` for a 2 × 2 upper-triangular
/// block with a diagonal entry at the rounding level (e.g. `[[−0.92, 0.61], [0, −5e−16]]` gives
/// `σ₁ = 1.133` instead of `1.104`), which is exactly what a rank-deficient staircase step
/// produces. Jacobi is accurate to working precision for every singular value.
fn jacobi_left_singular(r: &DMatrix<f64>) -> Result<(Vec<f64>, DMatrix<f64>)> {
    let t = r.nrows();
    let mut w = r.transpose();
    let mut j = DMatrix::<f64>::identity(t, t);
    let mut converged = t < 2;
    for _ in 0..MAX_JACOBI_SWEEPS {
        if converged {
            break;
        }
        let mut rotated = false;
        for p in 0..t {
            for q in p + 1..t {
                let a = w.column(p).norm_squared();
                let b = w.column(q).norm_squared();
                let c = w.column(p).dot(&w.column(q));
                if c == 0.0 || c.abs() <= f64::EPSILON * (a * b).sqrt() {
                    continue;
                }
                rotated = true;
                let zeta = (b - a) / (2.0 * c);
                let tan = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
                let cs = 1.0 / (1.0 + tan * tan).sqrt();
                let sn = cs * tan;
                for m in [&mut w, &mut j] {
                    for i in 0..m.nrows() {
                        let (x, y) = (m[(i, p)], m[(i, q)]);
                        m[(i, p)] = cs * x - sn * y;
                        m[(i, q)] = sn * x + cs * y;
                    }
                }
            }
        }
        converged = !rotated;
    }
    if !converged {
        return Err(Error::NoConvergence {
            algorithm: "Jacobi SVD (staircase rank decision)",
            iterations: MAX_JACOBI_SWEEPS,
        });
    }
    let norms: Vec<f64> = (0..t).map(|k| linalg::frobenius(w.column(k).iter())).collect();
    let mut order: Vec<usize> = (0..t).collect();
    order.sort_by(|&x, &y| norms[y].total_cmp(&norms[x]));
    let mut u = DMatrix::<f64>::zeros(t, t);
    for (dst, &src) in order.iter().enumerate() {
        u.column_mut(dst).copy_from(&j.column(src));
    }
    Ok((order.iter().map(|&k| norms[k]).collect(), u))
}

/// `xᵀ y` in four partial sums (which the compiler may keep in parallel).
fn dot4(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let tail: f64 = xc.remainder().iter().zip(yc.remainder()).map(|(a, b)| a * b).sum();
    for (a, b) in xc.zip(yc) {
        for t in 0..4 {
            acc[t] += a[t] * b[t];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

impl RowCompression {
    /// `M[k.., from..] ← Uᵀ M[k.., from..]` (the columns before `from` must be zero in rows `k..`).
    fn apply_left(&self, m: &mut DMatrix<f64>, k: usize, from: usize) {
        let (nrows, ncols) = m.shape();
        let data = m.as_mut_slice();
        for (j, (v, tau)) in self.reflectors.iter().enumerate() {
            if *tau == 0.0 {
                continue;
            }
            for col in from..ncols {
                // Column-major storage: rows k + j.. of column `col` are contiguous.
                let c = &mut data[col * nrows + k + j..(col + 1) * nrows];
                let w = tau * dot4(v, c);
                c.iter_mut().zip(v).for_each(|(e, vi)| *e -= w * vi);
            }
        }
        let t = self.u_small.nrows();
        if t > 0 {
            let cols = m.ncols() - from;
            let top = self.u_small.tr_mul(&m.view((k, from), (t, cols)));
            m.view_mut((k, from), (t, cols)).copy_from(&top);
        }
    }

    /// `M[:, k..] ← M[:, k..] U`.
    fn apply_right(&self, m: &mut DMatrix<f64>, k: usize) {
        let nrows = m.nrows();
        let mut w = vec![0.0; nrows];
        let data = m.as_mut_slice();
        for (j, (v, tau)) in self.reflectors.iter().enumerate() {
            if *tau == 0.0 {
                continue;
            }
            // w = M[:, k+j..] v; M[:, k+j..] −= τ w vᵀ (columns contiguous, column-major).
            w.fill(0.0);
            for (i, vi) in v.iter().enumerate() {
                let col = &data[(k + j + i) * nrows..(k + j + i + 1) * nrows];
                w.iter_mut().zip(col).for_each(|(wr, e)| *wr += vi * e);
            }
            for (i, vi) in v.iter().enumerate() {
                let f = tau * vi;
                let col = &mut data[(k + j + i) * nrows..(k + j + i + 1) * nrows];
                col.iter_mut().zip(&w).for_each(|(e, wr)| *e -= f * wr);
            }
        }
        let t = self.u_small.nrows();
        if t > 0 {
            let left = m.columns(k, t) * &self.u_small;
            m.columns_mut(k, t).copy_from(&left);
        }
    }
}

/// Cheap controllability check for design code: `true` iff the staircase decomposition of
/// `(A, B)` with its default tolerance finds no uncontrollable part. `O(n³)` and free of the
/// powers of `A` that make `rank(ctrb)` unreliable for larger `n`.
///
/// # Errors
/// As [`staircase_controllability`].
pub fn is_controllable(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<bool> {
    Ok(staircase(a, b, None, false)?.order == a.nrows())
}

/// Cheap observability check, the dual of [`is_controllable`].
///
/// # Errors
/// As [`staircase_observability`].
pub fn is_observable(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<bool> {
    check_pair(a, "C", c, false)?;
    Ok(staircase(&a.transpose(), &c.transpose(), None, false)?.order == a.nrows())
}

/// Eigenvalues of the uncontrollable part of `(A, B)` (empty when controllable), from the
/// staircase form with its default tolerance. A pole placement cannot move these.
///
/// # Errors
/// As [`staircase_controllability`]; [`Error::NoConvergence`] from the eigenvalue iteration.
pub fn uncontrollable_modes(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    let s = staircase(a, b, None, false)?;
    let n = a.nrows();
    if s.order == n {
        return Ok(Vec::new());
    }
    linalg::eigenvalues(&s.a.view((s.order, s.order), (n - s.order, n - s.order)).into_owned())
}

/// `‖C‖_F / ‖A‖_F` for finite matrices, `None` when either is zero. Each norm is taken as a
/// mantissa and a power of two (entries near `f64::MAX` have a norm beyond f64, and squares of
/// `1e-200` underflow), and the ratio is clamped to `[f64::MIN_POSITIVE, f64::MAX]`: a ratio beyond
/// the range of f64 (entries `1e-300` against `1e300`) is reported as the nearest finite value, so
/// the warning that carries it always has a number, in JSON too.
fn norm_ratio(c: &DMatrix<f64>, a: &DMatrix<f64>) -> Option<f64> {
    // (‖m‖_F · 2^-e, e) with 2^e ≤ max |m_ij| < 2^(e+1).
    let split = |m: &DMatrix<f64>| -> Option<(f64, i32)> {
        let max_abs = m.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
        if max_abs == 0.0 || !max_abs.is_finite() {
            return None;
        }
        let e = max_abs.log2().floor() as i32;
        // Two factors: 2^-e alone is not representable for the subnormal exponents.
        let (s1, s2) = (2f64.powi(-e / 2), 2f64.powi(-e + e / 2));
        Some((m.iter().map(|x| (x * s1 * s2) * (x * s1 * s2)).sum::<f64>().sqrt(), e))
    };
    let ((nc, ec), (na, ea)) = (split(c)?, split(a)?);
    let d = ec - ea;
    let ratio = nc / na * 2f64.powi(d / 2) * 2f64.powi(d - d / 2);
    Some(ratio.clamp(f64::MIN_POSITIVE, f64::MAX))
}

#[cfg(test)]
mod constant_tests {
    #[test]
    fn the_default_relative_tolerance_is_the_square_root_of_eps() {
        assert_eq!(super::DEFAULT_RELATIVE_TOLERANCE, f64::EPSILON.sqrt());
    }

    /// The PBH-to-staircase scale ratio is a positive finite number at both ends of f64: entries
    /// of f64::MAX (whose norm overflows), a ratio below the smallest normal and one above the
    /// largest double, so the warning's JSON always has a number (inf and NaN would be null).
    #[test]
    fn the_norm_ratio_is_finite_at_the_ends_of_f64() {
        use nalgebra::DMatrix;
        let big = DMatrix::from_element(3, 3, f64::MAX);
        let one = DMatrix::from_element(1, 3, 1.0);
        let r = super::norm_ratio(&big, &big).unwrap();
        assert!((r - 1.0).abs() < 1e-15, "{r}");
        assert_eq!(super::norm_ratio(&DMatrix::from_element(1, 3, 1e-300), &big), Some(f64::MIN_POSITIVE));
        assert_eq!(super::norm_ratio(&big, &DMatrix::from_element(3, 3, 1e-300)), Some(f64::MAX));
        let r = super::norm_ratio(&one, &DMatrix::from_element(3, 3, 1e200)).unwrap();
        assert!((r / (3f64.sqrt() / 3e200) - 1.0).abs() < 1e-14, "{r:e}");
        let tiny = DMatrix::from_element(3, 3, f64::from_bits(1));
        assert!((super::norm_ratio(&tiny, &tiny).unwrap() - 1.0).abs() < 1e-15);
        assert_eq!(super::norm_ratio(&DMatrix::zeros(1, 3), &big), None);
    }
}

#[cfg(test)]
mod staircase_tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn the_staircase_is_an_orthogonal_similarity_with_zero_blocks() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for &(n, m) in &[(5usize, 2usize), (6, 1), (4, 4), (3, 5), (9, 3)] {
            let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
            let b = DMatrix::from_fn(n, m, |_, _| rng.gen_range(-1.0..1.0));
            let s = staircase_controllability(&a, &b, None).unwrap();
            let tz = s.z.transpose();
            assert!((&tz * &s.z - DMatrix::identity(n, n)).amax() < 1e-13, "n {n} m {m}");
            assert!((&tz * &a * &s.z - &s.a).amax() < 1e-13, "n {n} m {m}: {}", &tz * &a * &s.z - &s.a);
            assert!((&tz * &b - &s.io).amax() < 1e-13, "n {n} m {m}");
            assert_eq!(s.order, n);
        }
    }
}

#[cfg(test)]
mod parallel_tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// From `PARALLEL_ANALYSIS_STATES` states on the three parts run side by side: the report
    /// still finds planted unobservable modes, and its PBH margins are bit for bit those of the
    /// PBH test run on its own.
    #[test]
    fn the_parallel_analysis_finds_planted_modes_and_matches_the_parts() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1416);
        let (no, nu, p) = (PARALLEL_ANALYSIS_STATES + 9, 3, 12);
        let n = no + nu;
        let mut t = DMatrix::<f64>::zeros(n, n);
        for i in 0..n {
            for j in 0..n {
                if !(i < no && j >= no) {
                    t[(i, j)] = rng.gen_range(-1.0..1.0) / (n as f64).sqrt();
                }
            }
        }
        let planted = [-3.0, -4.0, 2.5];
        let mut au = DMatrix::<f64>::zeros(nu, nu);
        for (k, &l) in planted.iter().enumerate() {
            au[(k, k)] = l;
        }
        t.view_mut((no, no), (nu, nu)).copy_from(&au);
        let mut c = DMatrix::<f64>::zeros(p, n);
        for i in 0..p {
            for j in 0..no {
                c[(i, j)] = rng.gen_range(-1.0..1.0);
            }
        }
        let q = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0)).qr().q();
        let (a, c) = (&q * &t * q.transpose(), &c * q.transpose());
        let sys =
            ContinuousStateSpace::new(a.clone(), DMatrix::from_element(n, 1, 1.0), c.clone(), None).unwrap();
        let r = observability(&sys, &AnalysisOptions::default()).unwrap();
        assert_eq!(r.states, n);
        assert_eq!(r.staircase_order, no);
        assert!(!r.holds && !r.weakly_holds);
        for &l in &planted {
            let z = Complex::new(l, 0.0);
            assert!(r.hidden_modes.iter().any(|h| (h - z).norm() < 1e-8), "{l} not hidden");
            let mode = r.modes.iter().find(|m| (m.eigenvalue - z).norm() < 1e-8).unwrap();
            assert_eq!(mode.verdict, ModeVerdict::Lost, "{mode:?}");
        }
        assert!(r.state_scaling.is_none());
        let margin = r.stability_margin + r.stability_tolerance;
        let alone = pbh_modes(&a, &c, TimeDomain::Continuous, None, margin).unwrap();
        let bits = |m: &[ModeReport]| m.iter().map(|m| m.sigma_min.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&r.modes), bits(&alone));
    }
}
