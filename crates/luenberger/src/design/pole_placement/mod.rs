//! Pole placement: a gain `K` with `eig(A − B K)` equal to requested poles, and a report of how
//! well that worked.
//!
//! Sign convention: state feedback `u = −K x`, closed loop `A − B K`. Observer gains follow by
//! duality (see [`crate::design::observer`]).
//!
//! The methods ([`PlacementMethod`]):
//! * **Robust** ([`robust`]): eigenstructure assignment in the Kautsky–Nichols–Van Dooren /
//!   Tits–Yang family. The eigenvector of each pole is chosen inside its admissible subspace so that
//!   `|det X|` of the unit-column eigenvector matrix grows monotonically, which drives the condition
//!   number `κ₂(X)` down. Real poles and complex-conjugate pairs; each pole at most rank(B) times.
//! * **Schur** ([`schur`]): Varga's method on the ordered real Schur form. Places poles of any
//!   multiplicity and can leave eigenvalues beyond a stability threshold untouched.
//! * **Ackermann** ([`ackermann`]): single input, numerically poor; a test oracle.
//! * **Auto**: Robust unless a pole is requested more often than rank(B) (then Schur). Single
//!   input with distinct poles uses the Robust code path, which for `m = 1` is the direct
//!   (non-iterative) eigenvector construction, never Ackermann.
//!
//! # References
//! * J. Kautsky, N. K. Nichols, P. Van Dooren, "Robust pole assignment in linear state feedback",
//!   Int. J. Control 41(5), 1985.
//! * A. L. Tits, Y. Yang, "Globally convergent algorithms for robust pole assignment by state
//!   feedback", IEEE TAC 41(10), 1996.
//! * A. Varga, "A Schur method for pole assignment", IEEE TAC 26(2), 1981.

// Guards are written `!(x > t)` on purpose: a NaN must take the rejecting branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod ackermann;
pub(crate) use crate::linalg::eigenvectors::eigenvector_condition;
pub mod robust;
pub mod schur;
mod status;

pub use self::status::*;

pub(crate) use crate::linalg::assignment::match_poles;
use crate::linalg::{assignment, eigenvectors};

use crate::design::{PlacementMethod, PlacementReport};
use crate::error::{Error, Result};
use crate::{linalg, validate};
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};
use std::str::FromStr;

pub(crate) use crate::model::TimeDomain;

/// Partial placement (Schur method only, as SLICOT SB01BD): eigenvalues of `A` inside the region
/// `Re λ < alpha` (continuous) or `|λ| < alpha` (discrete) are left where they are; the poles given
/// to [`place`] replace the others, so their number must equal the number of eigenvalues outside.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PartialPlacement {
    /// Domain of `alpha`.
    pub domain: TimeDomain,
    /// The stability threshold.
    pub alpha: f64,
}

impl PartialPlacement {
    /// True when the eigenvalue is kept (lies inside the threshold region).
    pub fn keeps(&self, lambda: Complex<f64>) -> bool {
        match self.domain {
            TimeDomain::Continuous => lambda.re < self.alpha,
            TimeDomain::Discrete => lambda.norm() < self.alpha,
        }
    }
}

/// Options of [`place`]. Every tolerance is relative, explicit and reported where it matters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlaceOptions {
    /// The algorithm; `Auto` picks as described in the module docs.
    pub method: PlacementMethod,
    /// Bound on the sweeps of the Robust iteration (each sweep updates every eigenvector once).
    /// Hitting it is reported as a warning, not an error.
    pub max_iterations: usize,
    /// The Robust iteration stops when a sweep increases `|det X|` by less than this fraction, or
    /// when the best Frobenius condition number `κ_F(X)` has not improved by more than this
    /// fraction in 4 consecutive sweeps (see [`robust`]). The default 1e-3 is scipy's YT `rtol`.
    pub relative_tolerance: f64,
    /// Singular values of B at or below this are treated as zero when forming the basis of
    /// range(B). `None`: `max(n, m) · eps · σ_max(B)`.
    pub rank_tolerance: Option<f64>,
    /// A mode λ of A counts as uncontrollable when `σ_min([A − λI, B]) ≤ tol · ‖[A, B]‖_F`.
    pub controllability_tolerance: f64,
    /// Two requested poles count as the same pole (for multiplicity) when they differ by at most
    /// this times `max(1, |p|)`; also the matching tolerance between an uncontrollable mode and a
    /// requested pole.
    pub multiplicity_tolerance: f64,
    /// A placed pole farther than this (relative, `|Δ| / max(1, |p|)`) from its request is warned.
    pub pole_tolerance: f64,
    /// `κ₂(X)` above this is warned as ill-conditioned.
    pub condition_warning: f64,
    /// Partial placement (Schur method only); `None` places all n poles.
    pub partial: Option<PartialPlacement>,
}

impl Default for PlaceOptions {
    fn default() -> Self {
        PlaceOptions {
            method: PlacementMethod::Auto,
            max_iterations: 30,
            relative_tolerance: 1e-3,
            rank_tolerance: None,
            controllability_tolerance: 1e-10,
            multiplicity_tolerance: 1e-8,
            pole_tolerance: 1e-8,
            condition_warning: 1e8,
            partial: None,
        }
    }
}

impl PlaceOptions {
    /// Default options with the given method.
    pub fn with_method(method: PlacementMethod) -> Self {
        PlaceOptions { method, ..PlaceOptions::default() }
    }

    fn check(&self) -> Result<()> {
        let positive = |what: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidArgument {
                    what,
                    value: v.to_string(),
                    reason: "must be positive and finite".to_string(),
                })
            }
        };
        if self.max_iterations == 0 {
            return Err(Error::InvalidArgument {
                what: "max_iterations",
                value: "0".to_string(),
                reason: "must be at least 1".to_string(),
            });
        }
        positive("relative_tolerance", self.relative_tolerance)?;
        if self.relative_tolerance >= 1.0 {
            return Err(Error::InvalidArgument {
                what: "relative_tolerance",
                value: self.relative_tolerance.to_string(),
                reason: "must be below 1".to_string(),
            });
        }
        if let Some(t) = self.rank_tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::InvalidArgument {
                    what: "rank_tolerance",
                    value: t.to_string(),
                    reason: "must be non-negative and finite".to_string(),
                });
            }
        }
        positive("controllability_tolerance", self.controllability_tolerance)?;
        positive("multiplicity_tolerance", self.multiplicity_tolerance)?;
        positive("pole_tolerance", self.pole_tolerance)?;
        positive("condition_warning", self.condition_warning)?;
        if let Some(p) = self.partial {
            if !p.alpha.is_finite() {
                return Err(Error::InvalidArgument {
                    what: "partial.alpha",
                    value: p.alpha.to_string(),
                    reason: "must be finite".to_string(),
                });
            }
        }
        Ok(())
    }
}

impl PlacementMethod {
    /// Accepted names, as listed in error messages.
    pub const NAMES: &'static str = "auto, robust, schur (varga), ackermann (acker)";

    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            PlacementMethod::Auto => "auto",
            PlacementMethod::Robust => "robust",
            PlacementMethod::Schur => "schur",
            PlacementMethod::Ackermann => "ackermann",
            PlacementMethod::Riccati => "riccati",
        }
    }
}

impl FromStr for PlacementMethod {
    type Err = Error;
    /// Parses a method name (case-insensitive). `"riccati"` is not a placement method and is
    /// refused (a Riccati gain comes from `lqr` / `kalman`).
    fn from_str(name: &str) -> Result<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(PlacementMethod::Auto),
            "robust" => Ok(PlacementMethod::Robust),
            "schur" | "varga" => Ok(PlacementMethod::Schur),
            "ackermann" | "acker" => Ok(PlacementMethod::Ackermann),
            _ => Err(Error::UnknownMethod {
                what: "pole-placement method",
                name: name.to_string(),
                expected: PlacementMethod::NAMES.to_string(),
            }),
        }
    }
}

/// A requested pole after validation: a real pole or the upper member of a conjugate pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PoleItem {
    /// A real pole.
    Real(f64),
    /// `λ` with `Im λ > 0`; its conjugate is implied.
    Pair(Complex<f64>),
}

impl PoleItem {
    fn value(self) -> Complex<f64> {
        match self {
            PoleItem::Real(r) => Complex::new(r, 0.0),
            PoleItem::Pair(c) => c,
        }
    }
}

/// Imaginary parts at most this times `max(1, |p|)` are rounding noise: the pole is real.
const REAL_SNAP: f64 = 8.0 * f64::EPSILON;
/// A conjugate partner may differ from the exact conjugate by this times `max(1, |p|)`.
const PAIR_TOLERANCE: f64 = 1e-12;

/// Validates a pole list (finite, conjugate pairs complete) and groups it into [`PoleItem`]s.
pub(crate) fn canonical_poles(poles: &[Complex<f64>]) -> Result<Vec<PoleItem>> {
    validate::finite_poles(poles)?;
    let mut items = Vec::with_capacity(poles.len());
    let mut lower: Vec<(Complex<f64>, bool)> = Vec::new();
    let mut upper: Vec<Complex<f64>> = Vec::new();
    for &p in poles {
        if p.im.abs() <= REAL_SNAP * p.norm().max(1.0) {
            items.push(PoleItem::Real(p.re));
        } else if p.im > 0.0 {
            upper.push(p);
        } else {
            lower.push((p, false));
        }
    }
    for p in upper {
        let tol = PAIR_TOLERANCE * p.norm().max(1.0);
        let partner = lower
            .iter_mut()
            .filter(|(q, used)| !*used && (q.conj() - p).norm() <= tol)
            .min_by(|(a, _), (b, _)| (a.conj() - p).norm().total_cmp(&(b.conj() - p).norm()));
        match partner {
            Some(entry) => {
                entry.1 = true;
                // Average the pair so the implied conjugate is exact.
                let q = entry.0.conj();
                items.push(PoleItem::Pair(Complex::new(0.5 * (p.re + q.re), 0.5 * (p.im + q.im))));
            }
            None => return Err(Error::UnpairedComplexPole { pole: p }),
        }
    }
    if let Some((p, _)) = lower.iter().find(|(_, used)| !*used) {
        return Err(Error::UnpairedComplexPole { pole: *p });
    }
    Ok(items)
}

/// The largest multiplicity of any pole in the list, with that pole.
pub(crate) fn max_multiplicity(items: &[PoleItem], tol: f64) -> (Complex<f64>, usize) {
    let mut best = (Complex::new(0.0, 0.0), 0);
    for a in items {
        let va = a.value();
        // |b − a| ≤ tol · max(1, |a|), compared squared (no hypot per pair).
        let bound = tol * tol * va.norm_sqr().max(1.0);
        let count = items.iter().filter(|b| (b.value() - va).norm_sqr() <= bound).count();
        if count > best.1 {
            best = (va, count);
        }
    }
    best
}

/// Expands items into the full pole list (pairs as `λ, λ̄`).
pub(crate) fn expand(items: &[PoleItem]) -> Vec<Complex<f64>> {
    let mut out = Vec::new();
    for it in items {
        match *it {
            PoleItem::Real(r) => out.push(Complex::new(r, 0.0)),
            PoleItem::Pair(c) => {
                out.push(c);
                out.push(c.conj());
            }
        }
    }
    out
}

/// An orthonormal view of B: `B = U_r Σ_r V_rᵀ` (rank r) and a full orthonormal basis `W` whose
/// first r columns span range(B).
pub(crate) struct InputBasis {
    /// Numerical rank of B.
    pub rank: usize,
    /// `U_r` (n x r).
    pub u_r: DMatrix<f64>,
    /// `V_r Σ_r⁻¹` (m x r): `K = V_r Σ_r⁻¹ U_rᵀ (A − A_cl)` is the minimum-norm gain.
    pub v_sinv: DMatrix<f64>,
    /// Full orthonormal basis (n x n); columns `r..n` span the orthogonal complement of range(B).
    pub w: DMatrix<f64>,
}

impl InputBasis {
    pub(crate) fn new(b: &DMatrix<f64>, rank_tolerance: Option<f64>) -> Result<Self> {
        let n = b.nrows();
        let m = b.ncols();
        let (u, s, vt) = thin_svd(b)?;
        let (u, vt) = (&u, &vt);
        let smax = s.iter().copied().fold(0.0, f64::max);
        let tol = rank_tolerance.unwrap_or_else(|| linalg::default_rank_tolerance(n, m, smax));
        let keep: Vec<usize> = (0..s.len()).filter(|&i| s[i] > tol && s[i] > 0.0).collect();
        let rank = keep.len();
        let u_r = DMatrix::from_fn(n, rank, |i, j| u[(i, keep[j])]);
        let v_sinv = DMatrix::from_fn(m, rank, |i, j| vt[(keep[j], i)] / s[keep[j]]);
        let w = if rank == 0 {
            DMatrix::identity(n, n)
        } else {
            let qr = u_r.clone().qr();
            let mut qt = DMatrix::identity(n, n);
            qr.q_tr_mul(&mut qt);
            qt.transpose()
        };
        Ok(InputBasis { rank, u_r, v_sinv, w })
    }

    /// Minimum-norm `K` with `B K = U_r U_rᵀ (A − A_cl)`, i.e. `A − B K = A_cl` whenever
    /// `A − A_cl` lies in range(B).
    pub(crate) fn gain_for(&self, a: &DMatrix<f64>, a_cl: &DMatrix<f64>) -> DMatrix<f64> {
        &self.v_sinv * (self.u_r.transpose() * (a - a_cl))
    }
}

/// Thin SVD `M = U diag(s) Vᵀ` with descending `s`, returned as `(U, s, Vᵀ)`. Wide matrices are
/// decomposed through their transpose (nalgebra's vectors for wide inputs are not reliable).
pub(crate) fn thin_svd(mat: &DMatrix<f64>) -> Result<(DMatrix<f64>, Vec<f64>, DMatrix<f64>)> {
    let (r, c) = mat.shape();
    let bound = linalg::schur_iteration_bound(r.max(c));
    let fail = Error::NoConvergence { algorithm: "singular value decomposition", iterations: bound };
    let wide = c > r;
    let work = if wide { mat.transpose() } else { mat.clone() };
    let svd = linalg::svd("singular value decomposition", work, true, true)?;
    let (u, vt) = match (svd.u, svd.v_t) {
        (Some(u), Some(vt)) => (u, vt),
        _ => return Err(fail),
    };
    let s: Vec<f64> = svd.singular_values.iter().copied().collect();
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&i, &j| s[j].total_cmp(&s[i]));
    let (u, vt) = if wide { (vt.transpose(), u.transpose()) } else { (u, vt) };
    let u = DMatrix::from_fn(u.nrows(), order.len(), |i, k| u[(i, order[k])]);
    let vt = DMatrix::from_fn(order.len(), vt.ncols(), |k, j| vt[(order[k], j)]);
    let s = order.iter().map(|&k| s[k]).collect();
    Ok((u, s, vt))
}

/// What a method hands back to [`place`] before the common report is built.
pub(crate) struct MethodOutcome {
    pub gain: DMatrix<f64>,
    /// κ₂(X) when the method knows its eigenvector matrix (Robust); otherwise measured.
    pub eigenvector_condition: Option<f64>,
    pub iterations: usize,
    pub warnings: Vec<PlacementWarning>,
    /// Eigenvalues of A left in place (partial placement, or requested uncontrollable modes).
    pub kept: Vec<Complex<f64>>,
}

/// Places the eigenvalues of `A − B K` at `poles` and reports how well it went.
///
/// Convention: `u = −K x`, closed loop `A − B K`; `K` is `m x n`.
///
/// When to use: state-feedback design directly, or observer design through
/// [`crate::design::observer::observer_gain`] (duality). The default [`PlaceOptions`] (method `Auto`)
/// suits almost every problem: Robust minimizes the eigenvector condition number, Schur takes over
/// when a pole is repeated more than rank(B) times. Use `partial` with the Schur method to move
/// only the eigenvalues beyond a threshold.
///
/// The achieved poles are the eigenvalues of `A − B K` (bounded QR iteration), matched pairwise to
/// the requested ones by a minimum-cost assignment. `κ₂(X)` is computed from the eigenvector matrix
/// the Robust method constructs (unit columns); for the other methods from eigenvectors obtained by
/// back-substitution in the complex Schur form of `A − B K` (unit columns). MIMO gains are not
/// unique: compare poles, not entries.
///
/// # Errors
/// * [`Error::Shape`], [`Error::Empty`], [`Error::NonFinite`] for malformed `A` or `B`;
/// * [`Error::PoleCount`] unless `poles.len()` is n (or, with partial placement, the number of
///   eigenvalues outside the threshold);
/// * [`Error::NonFinitePole`], [`Error::UnpairedComplexPole`];
/// * [`Error::PoleMultiplicity`] when Robust is forced and a pole repeats more than rank(B) times;
/// * [`Error::UncontrollableMode`] when a mode B cannot move is not among the requested poles;
/// * [`Error::InvalidArgument`] for bad options, Ackermann with several inputs, or partial
///   placement with a method other than Schur;
/// * [`Error::NoConvergence`] if an inner eigenvalue/SVD iteration hits its bound;
///   [`Error::Singular`] if no invertible eigenvector matrix is found.
///
/// # Examples
/// ```
/// use luenberger::design::{place, PlaceOptions};
/// use luenberger::Complex;
/// use nalgebra::dmatrix;
/// // Double integrator, poles at -1 +- 1j.
/// let a = dmatrix![0.0, 1.0; 0.0, 0.0];
/// let b = dmatrix![0.0; 1.0];
/// let poles = [Complex::new(-1.0, 1.0), Complex::new(-1.0, -1.0)];
/// let (k, report) = place(&a, &b, &poles, &PlaceOptions::default())?;
/// assert!((k[(0, 0)] - 2.0).abs() < 1e-12 && (k[(0, 1)] - 2.0).abs() < 1e-12);
/// assert!(report.max_relative_pole_error < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// Kautsky, Nichols & Van Dooren (1985); Tits & Yang (1996); Varga (1981) — see the module docs.
pub fn place(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex<f64>],
    options: &PlaceOptions,
) -> Result<(DMatrix<f64>, PlacementReport)> {
    let n = validate::square("A", a)?;
    validate::finite("A", a)?;
    validate::non_empty("B", b)?;
    validate::dims("B", b, Some(n), None, "rows = states of A")?;
    validate::finite("B", b)?;
    options.check()?;
    validate::finite_poles(poles)?;
    let partial = options.partial;
    if partial.is_some() && !matches!(options.method, PlacementMethod::Schur) {
        return Err(Error::InvalidArgument {
            what: "partial",
            value: format!("{:?}", options.method),
            reason: "partial placement needs method Schur".to_string(),
        });
    }
    let expected = match partial {
        Some(p) => linalg::eigenvalues(a)?.into_iter().filter(|&l| !p.keeps(l)).count(),
        None => n,
    };
    if poles.len() != expected {
        return Err(Error::PoleCount { expected, actual: poles.len() });
    }
    let items = canonical_poles(poles)?;
    let basis = InputBasis::new(b, options.rank_tolerance)?;
    let (pole, mult) = max_multiplicity(&items, options.multiplicity_tolerance);
    let method = match options.method {
        PlacementMethod::Auto => {
            if mult > basis.rank.max(1) {
                PlacementMethod::Schur
            } else {
                PlacementMethod::Robust
            }
        }
        m => m,
    };
    if method == PlacementMethod::Robust && mult > basis.rank {
        return Err(Error::PoleMultiplicity {
            pole,
            multiplicity: mult,
            inputs: basis.rank,
            method: "the Robust method",
        });
    }
    let outcome = match method {
        PlacementMethod::Robust | PlacementMethod::Auto => robust::place_robust(a, &basis, &items, options),
        PlacementMethod::Schur => schur::place_schur(a, b, &items, options),
        PlacementMethod::Ackermann => ackermann::place_ackermann(a, b, &items),
        PlacementMethod::Riccati => {
            return Err(Error::InvalidArgument {
                what: "method",
                value: "riccati".to_string(),
                reason: "a Riccati gain is not a pole placement: use design::lqr or design::kalman"
                    .to_string(),
            })
        }
    };
    let outcome = match outcome {
        Ok(o) => o,
        Err(e @ (Error::Singular { .. } | Error::NoConvergence { .. })) => {
            check_uncontrollable(a, b, poles, options)?;
            return Err(e);
        }
        // A "mode" the pair does not have: the poles are beyond what rounding lets the method
        // place (issue 15 item 12, poles [−1e160, −1] on a double integrator).
        Err(Error::UncontrollableMode { .. }) if crate::analysis::uncontrollable_modes(a, b)?.is_empty() => {
            return Err(Error::PoleRange {
                largest: poles.iter().map(|p| p.norm()).fold(0.0, f64::max),
                model_scale: linalg::frobenius(a.iter()) + linalg::frobenius(b.iter()),
            });
        }
        Err(e) => return Err(e),
    };
    let report = build_report(a, b, basis.rank, poles, method, outcome.clone_meta(), &outcome.gain, options)?;
    if report.max_relative_pole_error > 1e-6 {
        // A missed pole is most often an uncontrollable mode; name it if so.
        check_uncontrollable(a, b, poles, options)?;
    }
    Ok((outcome.gain, report))
}

struct Meta {
    eigenvector_condition: Option<f64>,
    iterations: usize,
    warnings: Vec<PlacementWarning>,
    kept: Vec<Complex<f64>>,
}

impl MethodOutcome {
    fn clone_meta(&self) -> Meta {
        Meta {
            eigenvector_condition: self.eigenvector_condition,
            iterations: self.iterations,
            warnings: self.warnings.clone(),
            kept: self.kept.clone(),
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn build_report(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    rank: usize,
    poles: &[Complex<f64>],
    method: PlacementMethod,
    meta: Meta,
    k: &DMatrix<f64>,
    options: &PlaceOptions,
) -> Result<PlacementReport> {
    let a_cl = a - b * k;
    // Kept eigenvalues join the targets so that the matching sees the whole spectrum.
    let mut targets: Vec<Complex<f64>> = poles.to_vec();
    targets.extend(meta.kept.iter().copied());
    // Computed from the returned closed loop (never copied from the construction); the targets
    // only serve as QR shifts, which changes the steps taken, not what they converge to.
    let eig = linalg::eigenvalues_with_hints(&a_cl, &targets)?;
    let order = assignment::match_poles(&targets, &eig);
    let achieved: Vec<Complex<f64>> = (0..poles.len()).map(|i| eig[order[i]]).collect();
    let max_err = pole_error(poles, &achieved, options.multiplicity_tolerance);
    let kappa = match meta.eigenvector_condition {
        Some(k) => k,
        None => eigenvectors::eigenvector_condition(&a_cl)?,
    };
    let mut warnings = meta.warnings;
    if !meta.kept.is_empty() && poles.len() < a.nrows() {
        warnings.push(PlacementWarning::PartialPlacement { kept: meta.kept.clone() });
    }
    if max_err > options.pole_tolerance {
        warnings.push(PlacementWarning::PoleError { error: max_err, tolerance: options.pole_tolerance });
    }
    let (pole, mult) = max_multiplicity(&canonical_poles(poles)?, options.multiplicity_tolerance);
    if mult > rank && !(kappa <= options.condition_warning) {
        // Unavoidable: m independent inputs give at most m independent eigenvectors per pole.
        warnings.push(PlacementWarning::Defective { pole, multiplicity: mult, rank, condition: kappa });
    } else if !(kappa <= options.condition_warning) {
        warnings.push(PlacementWarning::IllConditioned {
            condition: kappa,
            threshold: options.condition_warning,
        });
    }
    // A gain whose norm is beyond f64 is no usable answer (issue 15, the `observer_gain` fuzz
    // target); below that, the norm is computed without overflowing on the way.
    let gain_norm = linalg::frobenius(k.iter());
    if !gain_norm.is_finite() {
        return Err(Error::Overflow { what: "the gain (its norm is beyond the range of f64)" });
    }
    Ok(PlacementReport {
        requested: poles.to_vec(),
        achieved,
        max_relative_pole_error: max_err,
        eigenvector_condition: kappa,
        gain_norm,
        iterations: meta.iterations,
        method,
        status: PlacementStatus::from_warnings(&warnings),
        warnings,
    })
}

/// The report's pole error. A requested pole that occurs once: `|μ − λ| / max(1, |λ|)` against
/// its matched eigenvalue μ. A cluster of k requested poles that coincide within the
/// multiplicity tolerance: the eigenvalues of a (possibly defective) k-fold cluster are only
/// determined to about `eps^(1/k)`, but their symmetric functions are well conditioned, so the
/// error is that of the coefficients of the cluster's monic polynomial,
/// `max_j |c_j(μ) − c_j(λ)| / (C(k, j) · max(1, |λ̄|)^j)`, with `∏ (z − λ_i) = Σ c_j z^(k−j)`
/// (λ̄ the cluster mean, C the binomial coefficient); for k = 1 it is the single-pole error.
pub(crate) fn pole_error(requested: &[Complex<f64>], achieved: &[Complex<f64>], tol: f64) -> f64 {
    let mut used = vec![false; requested.len()];
    let mut worst = 0.0_f64;
    for i in 0..requested.len() {
        if used[i] {
            continue;
        }
        let p = requested[i];
        let members: Vec<usize> = (i..requested.len())
            .filter(|&j| !used[j] && (requested[j] - p).norm() <= tol * p.norm().max(1.0))
            .collect();
        for &j in &members {
            used[j] = true;
        }
        let err = if members.len() == 1 {
            (achieved[i] - p).norm() / p.norm().max(1.0)
        } else {
            let req: Vec<Complex<f64>> = members.iter().map(|&j| requested[j]).collect();
            let ach: Vec<Complex<f64>> = members.iter().map(|&j| achieved[j]).collect();
            let k = req.len();
            let mean = req.iter().sum::<Complex<f64>>() / k as f64;
            let s = mean.norm().max(1.0);
            let (cr, ca) = (monic_coefficients(&req), monic_coefficients(&ach));
            let mut e = 0.0_f64;
            let mut binom = 1.0;
            for j in 1..=k {
                binom = binom * (k + 1 - j) as f64 / j as f64;
                e = e.max((cr[j] - ca[j]).norm() / (binom * s.powi(j as i32)));
            }
            e
        };
        worst = worst.max(if err.is_nan() { f64::INFINITY } else { err });
    }
    worst
}

/// Coefficients `c_0 = 1, c_1, …, c_k` of `∏ (z − r_i) = Σ c_j z^(k−j)`.
fn monic_coefficients(roots: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut c = vec![Complex::new(0.0, 0.0); roots.len() + 1];
    c[0] = Complex::new(1.0, 0.0);
    for (i, r) in roots.iter().enumerate() {
        for j in (1..=i + 1).rev() {
            let prev = c[j - 1];
            c[j] -= r * prev;
        }
    }
    c
}

pub(crate) fn format_poles(p: &[Complex<f64>]) -> String {
    p.iter().map(|z| format_pole(*z)).collect::<Vec<_>>().join(", ")
}

pub(crate) fn format_pole(z: Complex<f64>) -> String {
    if z.im == 0.0 {
        format!("{}", z.re)
    } else if z.im > 0.0 {
        format!("{}+{}j", z.re, z.im)
    } else {
        format!("{}-{}j", z.re, -z.im)
    }
}

/// Fails with [`Error::UncontrollableMode`] at the first eigenvalue of A that the input cannot
/// move and that is not among the requested poles.
pub(crate) fn check_uncontrollable(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    poles: &[Complex<f64>],
    options: &PlaceOptions,
) -> Result<()> {
    let scale = linalg::frobenius(a.iter().chain(b.iter())).max(f64::MIN_POSITIVE);
    let at = a.transpose();
    let bt = b.transpose();
    let mut used = vec![false; poles.len()];
    // One Hessenberg reduction serves every mode (issue 16): O(n³) in all, not an SVD per mode.
    let form = linalg::pbh::PbhForm::new(&at, &bt)?;
    let eigenvalues = form.eigenvalues()?;
    let sigmas = form.sigma_mins(&eigenvalues);
    for (lambda, sigma) in eigenvalues.into_iter().zip(sigmas) {
        if sigma > options.controllability_tolerance * scale {
            continue;
        }
        let tol = options.multiplicity_tolerance.max(options.pole_tolerance) * lambda.norm().max(1.0);
        let hit = (0..poles.len()).find(|&i| !used[i] && (poles[i] - lambda).norm() <= tol.max(1e3 * sigma));
        match hit {
            Some(i) => used[i] = true,
            None => return Err(Error::UncontrollableMode { mode: lambda, sigma_min: sigma }),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conjugate_pairs_are_grouped_and_orphans_rejected() {
        let p = [Complex::new(-1.0, 2.0), Complex::new(-3.0, 0.0), Complex::new(-1.0, -2.0)];
        let items = canonical_poles(&p).unwrap();
        assert_eq!(items, vec![PoleItem::Real(-3.0), PoleItem::Pair(Complex::new(-1.0, 2.0))]);
        let bad = [Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.5)];
        assert!(matches!(canonical_poles(&bad), Err(Error::UnpairedComplexPole { .. })));
    }

    #[test]
    fn method_names_parse() {
        assert_eq!("Robust".parse::<PlacementMethod>().unwrap(), PlacementMethod::Robust);
        assert_eq!("varga".parse::<PlacementMethod>().unwrap(), PlacementMethod::Schur);
        assert!(matches!("knv9".parse::<PlacementMethod>(), Err(Error::UnknownMethod { .. })));
    }

    #[test]
    fn cluster_error_is_the_polynomial_error() {
        let c = |re: f64, im: f64| Complex::new(re, im);
        // A Jordan-block-like split ±1e-8 around -2: eigenvalues off by 1e-8, polynomial by 1e-16.
        let req = [c(-2.0, 0.0), c(-2.0, 0.0), c(-5.0, 0.0)];
        let ach = [c(-2.0 + 1e-8, 0.0), c(-2.0 - 1e-8, 0.0), c(-5.0, 0.0)];
        assert!(pole_error(&req, &ach, 1e-8) < 1e-15);
        // A split as a complex pair is the same cluster polynomial up to the sign of d².
        let ach = [c(-2.0, 1e-8), c(-2.0, -1e-8), c(-5.0, 0.0)];
        assert!(pole_error(&req, &ach, 1e-8) < 1e-15);
        // A wrong cluster, (z + 2)(z + 2.1) against (z + 2)²: c₂ = 4.2 vs 4 → 0.2 / 2² (c₁: 0.1 / (2·2)).
        let ach = [c(-2.0, 0.0), c(-2.1, 0.0), c(-5.0, 0.0)];
        assert!((pole_error(&req, &ach, 1e-8) - 0.05).abs() < 1e-12);
        // A single pole keeps the plain relative error.
        let ach = [c(-2.0, 0.0), c(-2.0, 0.0), c(-5.5, 0.0)];
        assert!((pole_error(&req, &ach, 1e-8) - 0.1).abs() < 1e-12);
    }

    /// Every padded column length of the robust ascent (the unrolled kernels for 1..=4 chunks and
    /// the run-time-length path beyond n = 16), real and complex poles, two or more inputs (a
    /// single input leaves no freedom and runs no sweep): the poles of the returned `A − BK`,
    /// computed here by nalgebra's Schur form (not the report's own eigenvalue routine), match the
    /// requested ones to within what κ(X) allows.
    #[test]
    fn robust_placement_at_every_padded_length() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
        let opts = PlaceOptions { method: PlacementMethod::Robust, ..PlaceOptions::default() };
        for n in 3..=21 {
            for m in [2, 3, n / 2].into_iter().filter(|&m| m >= 2 && m < n) {
                let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
                let b = DMatrix::from_fn(n, m, |_, _| rng.gen_range(-1.0..1.0));
                let mut poles: Vec<Complex<f64>> =
                    (0..n).map(|k| Complex::new(-1.0 - 0.25 * k as f64, 0.0)).collect();
                if n >= 4 && m >= 2 {
                    poles[0] = Complex::new(-0.5, 1.5);
                    poles[1] = Complex::new(-0.5, -1.5);
                }
                let (k, rep) = place(&a, &b, &poles, &opts).expect("places");
                let ev = linalg::eigenvalues(&(&a - &b * &k)).unwrap();
                let order = assignment::match_poles(&poles, &ev);
                let err =
                    (0..n).map(|i| (ev[order[i]] - poles[i]).norm() / poles[i].norm()).fold(0.0, f64::max);
                let kappa = rep.eigenvector_condition;
                // 1e-8 relative where κ(X) ≤ 1e4 (the issue's bound for well-conditioned
                // problems), growing with κ(X) beyond (eigenvalue sensitivity is ≈ κ · eps‖A‖).
                let bound = 1e-12 * kappa.max(1e4);
                assert!(err < bound, "n = {n}, m = {m}: pole error {err:e}, kappa {kappa:e}");
                assert!(kappa.is_finite() && kappa >= 1.0, "n = {n}, m = {m}: kappa {kappa}");
            }
        }
    }

    #[test]
    fn input_basis_of_rank_deficient_b() {
        let b = DMatrix::from_row_slice(2, 2, &[0.0, 0.0, 4.0, 4.0]);
        let basis = InputBasis::new(&b, None).unwrap();
        assert_eq!(basis.rank, 1);
        let w = &basis.w;
        assert!((w.transpose() * w - DMatrix::identity(2, 2)).norm() < 1e-14);
    }
}
