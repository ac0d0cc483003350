//! Structured inputs and result checks shared by the fuzz targets (issue 15).
//!
//! The numeric targets do not feed raw bytes to the library: `arbitrary` turns them into
//! matrices of size 0..=8 with entries drawn from the classes the hostile-input probe found
//! dangerous (zeros, ±1, small integers, mantissas with exponents up to ±1100, NaN, ±inf, the
//! largest and smallest doubles, subnormals) and shapes (dense, diagonal, triangular, Jordan
//! blocks with repeated eigenvalues, companion), and pole lists with repeated and complex poles.
//! The checks encode the property: an `Ok` result is finite and within its reported accuracy;
//! anything else must be a typed error (a panic is a crash, a hang hits `-timeout=`).

use arbitrary::{Arbitrary, Unstructured};

/// The `luenberger` command's design-file parser, compiled from its source (the same file the
/// binary builds), so that the `design_file` target fuzzes exactly what the command runs.
#[path = "../../crates/luenberger-cli/src/design_file.rs"]
#[allow(missing_docs, dead_code)]
pub mod design_file;
use luenberger::{Complex, DMatrix};

/// Largest matrix dimension generated.
pub const MAX_DIM: usize = 8;

/// One matrix entry, by class.
#[derive(Debug, Clone, Copy, Arbitrary)]
pub enum Entry {
    /// 0.
    Zero,
    /// 1.
    One,
    /// −1.
    MinusOne,
    /// `k / 4` for a small integer `k`.
    Small(i8),
    /// `m / 64 · 2^e` with `e` in −1100..=1100 (overflow and underflow both reachable).
    Scaled {
        /// Mantissa.
        mantissa: i8,
        /// Binary exponent (reduced modulo 2201 around 0).
        exponent: i16,
    },
    /// `m · 10^k` with `k` in −320..=320 (the decimal exponents users write).
    Decimal {
        /// Mantissa.
        mantissa: i8,
        /// Decimal exponent.
        exponent: i16,
    },
    /// NaN.
    Nan,
    /// +inf.
    Inf,
    /// −inf.
    NegInf,
    /// `f64::MAX`.
    Max,
    /// The smallest positive subnormal.
    Tiny,
    /// Any bit pattern.
    Bits(u64),
}

impl Entry {
    /// The value.
    pub fn value(self) -> f64 {
        match self {
            Entry::Zero => 0.0,
            Entry::One => 1.0,
            Entry::MinusOne => -1.0,
            Entry::Small(k) => f64::from(k) / 4.0,
            Entry::Scaled { mantissa, exponent } => {
                let e = i32::from(exponent).rem_euclid(2201) - 1100;
                f64::from(mantissa) / 64.0 * 2f64.powi(e)
            }
            Entry::Decimal { mantissa, exponent } => {
                let e = i32::from(exponent).rem_euclid(641) - 320;
                f64::from(mantissa) * 10f64.powi(e)
            }
            Entry::Nan => f64::NAN,
            Entry::Inf => f64::INFINITY,
            Entry::NegInf => f64::NEG_INFINITY,
            Entry::Max => f64::MAX,
            Entry::Tiny => f64::from_bits(1),
            Entry::Bits(b) => f64::from_bits(b),
        }
    }

    /// A finite value (non-finite classes map to a large finite one).
    pub fn finite_value(self) -> f64 {
        let v = self.value();
        if v.is_finite() {
            v
        } else {
            1e300
        }
    }
}

/// How the entries are arranged.
#[derive(Debug, Clone, Copy, Arbitrary)]
pub enum Pattern {
    /// Every entry from the list.
    Dense,
    /// Diagonal only.
    Diagonal,
    /// Upper triangular.
    Upper,
    /// A Jordan block: the first entry on the diagonal (one repeated eigenvalue), ones above it.
    Jordan,
    /// Companion form: ones on the subdiagonal, the entries in the last column.
    Companion,
    /// The same entry everywhere (rank one).
    Constant,
}

/// A matrix: pattern and entries (recycled when too few).
#[derive(Debug, Clone, Arbitrary)]
pub struct MatrixSpec {
    /// Arrangement.
    pub pattern: Pattern,
    /// Entries, row-major, recycled.
    pub entries: Vec<Entry>,
}

impl MatrixSpec {
    /// The `rows × cols` matrix (`Companion` and `Jordan` need a square shape; otherwise they are
    /// `Dense`).
    pub fn build(&self, rows: usize, cols: usize) -> DMatrix<f64> {
        let e = |k: usize| {
            if self.entries.is_empty() {
                0.0
            } else {
                self.entries[k % self.entries.len()].value()
            }
        };
        match self.pattern {
            Pattern::Dense => DMatrix::from_fn(rows, cols, |i, j| e(i * cols + j)),
            Pattern::Diagonal => DMatrix::from_fn(rows, cols, |i, j| if i == j { e(i) } else { 0.0 }),
            Pattern::Upper => DMatrix::from_fn(rows, cols, |i, j| if i <= j { e(i * cols + j) } else { 0.0 }),
            Pattern::Jordan if rows == cols => DMatrix::from_fn(rows, cols, |i, j| {
                if i == j {
                    e(0)
                } else if j == i + 1 {
                    1.0
                } else {
                    0.0
                }
            }),
            Pattern::Companion if rows == cols => DMatrix::from_fn(rows, cols, |i, j| {
                if j + 1 == cols {
                    e(i)
                } else if i == j + 1 {
                    1.0
                } else {
                    0.0
                }
            }),
            Pattern::Constant => DMatrix::from_element(rows, cols, e(0)),
            Pattern::Jordan | Pattern::Companion => DMatrix::from_fn(rows, cols, |i, j| e(i * cols + j)),
        }
    }
}

/// A pole list: explicit poles (with their conjugates added when asked), or one repeated pole.
#[derive(Debug, Clone, Arbitrary)]
pub enum PoleSpec {
    /// Poles `re + i·im`, each with its conjugate when `im ≠ 0` and the flag is set.
    List(Vec<(Entry, Entry, bool)>),
    /// One pole repeated `n` times (a Jordan-block request).
    Repeated(Entry),
    /// `−1, −2, …, −n` scaled by a power of ten.
    Ladder(i8),
}

impl PoleSpec {
    /// The poles; `n` is the count wanted. `exact_count` false keeps the list's own length (so
    /// wrong counts are tried too).
    pub fn build(&self, n: usize, exact_count: bool) -> Vec<Complex<f64>> {
        let mut out = match self {
            PoleSpec::List(list) => {
                let mut v = Vec::new();
                for &(re, im, conj) in list.iter().take(2 * MAX_DIM) {
                    let p = Complex::new(re.value(), im.value());
                    v.push(p);
                    if conj && p.im != 0.0 {
                        v.push(p.conj());
                    }
                }
                v
            }
            PoleSpec::Repeated(e) => vec![Complex::new(e.value(), 0.0); n],
            PoleSpec::Ladder(k) => {
                let s = 10f64.powi(i32::from(*k) % 40);
                (1..=n).map(|i| Complex::new(-(i as f64) * s, 0.0)).collect()
            }
        };
        if exact_count {
            // Pad with real poles, drop extras, keeping conjugate pairs where possible.
            while out.len() < n {
                out.push(Complex::new(-(out.len() as f64) - 1.0, 0.0));
            }
            out.truncate(n);
        }
        out
    }
}

/// Prints the decoded input to stderr when `FUZZ_TRACE` is set, so that a crash found on raw
/// bytes can be read as matrices: `FUZZ_TRACE=1 cargo +nightly fuzz run <target> <artifact>`.
pub fn trace(input: &dyn std::fmt::Display) {
    static ON: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    if *ON.get_or_init(|| std::env::var_os("FUZZ_TRACE").is_some()) {
        eprintln!("input:\n{input}");
    }
}

/// Reads a dimension in `0..=MAX_DIM`.
pub fn dim(u: &mut Unstructured<'_>) -> arbitrary::Result<usize> {
    Ok(usize::from(u.arbitrary::<u8>()?) % (MAX_DIM + 1))
}

/// Asserts every entry of `m` is finite (the `Ok` half of the property).
#[track_caller]
pub fn assert_finite(what: &str, m: &DMatrix<f64>) {
    assert!(m.iter().all(|x| x.is_finite()), "Ok result with a non-finite {what}: {m}");
}

/// Asserts a complex value is finite.
#[track_caller]
pub fn assert_finite_c(what: &str, z: Complex<f64>) {
    assert!(z.re.is_finite() && z.im.is_finite(), "Ok result with a non-finite {what}: {z}");
}

/// Frobenius norm without underflow or overflow of the squares (nalgebra's `norm()` gives 0
/// for entries of 1e-170: a check built on it called correct tiny eigenvalues wrong).
pub fn fro(m: &DMatrix<f64>) -> f64 {
    let max_abs = m.iter().fold(0.0_f64, |acc, x| acc.max(x.abs()));
    if max_abs == 0.0 || !max_abs.is_finite() {
        return max_abs;
    }
    max_abs * m.iter().map(|x| (x / max_abs) * (x / max_abs)).sum::<f64>().sqrt()
}

/// Relative backward error of `λ` as an eigenvalue of `m`: `σ_min(m − λI) / s` with
/// `s = max(scale, ‖m‖_F, |λ|)`, computed with a bounded SVD. `scale` is the size of the terms
/// `m` was formed from (`‖A‖ + ‖B‖‖K‖` for `A − B K`: the rounding of the subtraction is relative
/// to it, not to the possibly much smaller `‖m‖`). A backward-stable eigenvalue routine gives `O(n·eps)` whatever the
/// conditioning, so this checks that the eigenvalues a report claims are eigenvalues of the matrix
/// it returned. `None` when the check itself cannot run (SVD did not converge in its bound).
pub fn eigenvalue_backward_error(m: &DMatrix<f64>, lambda: Complex<f64>, scale: f64) -> Option<f64> {
    let n = m.nrows();
    let norm = fro(m).max(lambda.norm()).max(scale).max(f64::MIN_POSITIVE);
    // Scale to norm 1 first: the SVD forms squares.
    let mut shifted = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(m[(i, j)] / norm, 0.0) - if i == j { lambda / norm } else { Complex::new(0.0, 0.0) }
    });
    // Set entries below 2^-200 of the largest to zero, as the library's decomposition guard does
    // (`linalg::NEGLIGIBLE_EXPONENT`): that moves σ_min by at most n·2^-200 of the largest entry,
    // far below the bound, and nalgebra's SVD panics on a NaN singular value for such entries even
    // in a finite matrix (a fuzzed upper bidiagonal `closed − λI`: one diagonal entry 1e-16, the rest
    // 0, and a superdiagonal of 1e-120).
    let max_abs = shifted.iter().fold(0.0_f64, |acc, z| acc.max(z.norm()));
    let negligible = max_abs * 2f64.powi(-200);
    for z in shifted.iter_mut() {
        if z.norm() < negligible {
            *z = Complex::new(0.0, 0.0);
        }
    }
    let svd = nalgebra::linalg::SVD::try_new(shifted, false, false, f64::EPSILON, 100 * n.max(1) + 100)?;
    Some(svd.singular_values.iter().copied().fold(f64::INFINITY, f64::min))
}

/// Bound on the backward error accepted in [`eigenvalue_backward_error`] checks: far above the
/// `n·eps` a backward-stable routine gives and far below a wrong eigenvalue's `O(1)`.
pub const BACKWARD_ERROR_BOUND: f64 = 1e-6;

/// Requested poles pairwise separated by more than this (relative): the report's pairwise error
/// is then a plain maximum that the check can recompute.
pub const DISTINCT_POLES: f64 = 1e-3;

/// Checks a placement report against itself and against the closed-loop matrix `closed`:
/// finite numbers, achieved poles that are eigenvalues of `closed` (backward error relative to
/// `scale`, see [`eigenvalue_backward_error`]), and a
/// reported pole error that covers the pairwise errors when the requested poles are distinct.
#[track_caller]
pub fn check_placement(closed: &DMatrix<f64>, scale: f64, report: &luenberger::PlacementReport) {
    assert_eq!(report.requested.len(), report.achieved.len(), "report: {report:?}");
    for &p in &report.achieved {
        assert_finite_c("achieved pole", p);
    }
    assert!(report.gain_norm.is_finite(), "gain norm {}", report.gain_norm);
    assert!(!report.max_relative_pole_error.is_nan(), "pole error NaN: {report:?}");
    assert!(!report.eigenvector_condition.is_nan(), "eigenvector condition NaN: {report:?}");
    if closed.iter().all(|x| x.is_finite()) {
        for &p in &report.achieved {
            if let Some(be) = eigenvalue_backward_error(closed, p, scale) {
                assert!(be <= BACKWARD_ERROR_BOUND, "achieved pole {p} is not an eigenvalue of the closed loop (backward error {be:e}): {report:?}");
            }
        }
    }
    let req = &report.requested;
    let distinct = req.iter().enumerate().all(|(i, a)| {
        req.iter().skip(i + 1).all(|b| (a - b).norm() > DISTINCT_POLES * a.norm().max(b.norm()).max(1.0))
    });
    if distinct && report.max_relative_pole_error.is_finite() {
        for (r, a) in req.iter().zip(&report.achieved) {
            let e = (a - r).norm() / r.norm().max(1.0);
            assert!(
                e <= report.max_relative_pole_error * (1.0 + 1e-9) + 1e-300,
                "pairwise error {e:e} above the reported {:e}: {report:?}",
                report.max_relative_pole_error
            );
        }
    }
}
