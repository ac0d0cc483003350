//! Algebraic Riccati equations: the discrete (DARE) and continuous (CARE) equations with the
//! weighted cross term `S`.
//!
//! * DARE: `Aᵀ X A − X − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q = 0`, gain
//!   `K = (R + Bᵀ X B)⁻¹ (Bᵀ X A + Sᵀ)`;
//! * CARE: `Aᵀ X + X A − (X B + S) R⁻¹ (Bᵀ X + Sᵀ) + Q = 0`, gain `K = R⁻¹ (Bᵀ X + Sᵀ)`.
//!
//! The stabilizing solution is returned: `A − B K` is stable (`|λ| < 1`, `Re λ < 0`). Signs and
//! argument order are those of python-control's `dare`/`care` and scipy's
//! `solve_discrete_are`/`solve_continuous_are` (`u = −K x`).
//!
//! # Method, and why
//! A **structure-preserving doubling algorithm** (SDA; Chu, Fan, Lin 2005) followed, when the
//! residual is not yet at working precision, by **Newton refinement** steps (Kleinman / Hewer),
//! whose Lyapunov/Stein equations are solved by the crate's Bartels–Stewart solvers.
//!
//! * The cross term is removed first: `Ã = A − B R⁻¹ Sᵀ`, `Q̃ = Q − S R⁻¹ Sᵀ`, `G = B R⁻¹ Bᵀ`
//!   (with a Cholesky factor of `R`, which also rejects a singular or indefinite `R`).
//! * DARE: the iteration starts from `(A₀, G₀, H₀) = (Ã, G, Q̃)` and doubles
//!   `W = I + G H`, `A ← A W⁻¹ A`, `G ← G + A W⁻¹ G Aᵀ`, `H ← H + Aᵀ H W⁻¹ A`;
//!   `H → X` quadratically, with error `O(ρ^{2^k})`, `ρ` the closed-loop spectral radius. Only
//!   linear solves with `I + G H` appear — never `A⁻¹` — so a singular `A` (delays, integrators
//!   in the discrete plant, `A = 0`) is no special case.
//! * CARE: a Cayley transform with shift `γ > 0` maps the Hamiltonian to the same standard
//!   symplectic form: `A_γ = A − γ I`, `W = A_γ + G A_γ⁻ᵀ Q`, `A₀ = I + 2γ W⁻¹`,
//!   `G₀ = 2γ W⁻¹ G A_γ⁻ᵀ`, `H₀ = 2γ W⁻ᵀ Q A_γ⁻¹`, then the DARE doubling above. `γ` is chosen
//!   from the scale of the Hamiltonian's eigenvalues (`√(‖A‖²_F + ‖G‖_F ‖Q‖_F / n)`), and moved
//!   when `A_γ` or `W` is near singular (at most [`CAYLEY_SHIFT_TRIES`] shifts).
//! * Why not a QZ on the symplectic pencil: an ordered generalized Schur form is the textbook
//!   method but needs a QZ with reordering written from scratch (nalgebra has none); the doubling
//!   needs only LU and matrix products, which nalgebra does well, costs about `17 n³` flops per
//!   step (QZ on the `2n` pencil costs several times that in total), and with one Newton step
//!   reaches the same accuracy. Its weakness — slow convergence when a closed-loop pole is near
//!   the stability boundary — is bounded by [`SDA_MAX_ITERATIONS`] and reported.
//!
//! Every solve reports the solution, its scaled residual (see [`dare_residual`]), a conditioning
//! estimate, the closed-loop eigenvalues and a [`RiccatiStatus`].
//!
//! # Errors a caller can act on
//! A problem without a stabilizing solution is diagnosed after the fact: the eigenvalues of `Ã`
//! that are unstable or on the boundary are tested with the PBH test, and the first one that the
//! input cannot move (`[Ã − λI, B]` loses rank), or that the weight cannot see while sitting on the
//! boundary (`[Ã − λI; Q̃^{1/2}]` loses rank), is named in [`Error::RiccatiMode`].
//!
//! # References
//! * E. K.-W. Chu, H.-Y. Fan, W.-W. Lin, "A structure-preserving doubling algorithm for
//!   continuous-time algebraic Riccati equations", Linear Algebra Appl. 396 (2005).
//! * D. Kleinman, "On an iterative technique for Riccati equation computations", IEEE TAC 13 (1968);
//!   G. Hewer, "An iterative technique for the computation of the steady state gains for the
//!   discrete optimal regulator", IEEE TAC 16 (1971).
//! * R. Byers, "Numerical condition of the algebraic Riccati equation", Contemp. Math. 47 (1985).

use crate::analysis::gramian;
use crate::design::PlacementWarning;
use crate::error::{Error, Result};
use crate::linalg;
use crate::model::TimeDomain;
use crate::validate;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// Bound on the doubling steps. Convergence is quadratic: 64 steps reach `ρ^{2^64}`, enough for a
/// closed-loop spectral radius within `1e−15` of the boundary; hitting it is reported.
pub const SDA_MAX_ITERATIONS: usize = 64;

/// Relative change `‖H_{k+1} − H_k‖₁ / ‖H_{k+1}‖₁` below which the doubling stops (together with
/// [`SDA_A_DECAY`]): convergence is quadratic, so the error of `H_{k+1}` is about the square of
/// the last change, near the working precision; the residual check and the Newton refinement
/// (see [`REFINE_ABOVE`]) catch a case where the constant is not small.
pub const SDA_NEAR_CONVERGED: f64 = 1e-8;

/// The doubling stops only once `‖A_k‖₁ ≤ SDA_A_DECAY · max(‖A₀‖₁, 1)` as well: `A_k` decays like
/// `ρ^{2^k}` (`ρ` the closed-loop spectral radius), and a small relative change of `H` alone can
/// hide a slow mode whose share of `X` is tiny (a closed-loop pole near the boundary in a
/// direction where `X` is small, CAREX 2.4). The bound is about the square root of the working
/// precision, as [`SDA_NEAR_CONVERGED`].
pub const SDA_A_DECAY: f64 = 1.5e-8;

/// Scaled residual above which Newton refinement steps are taken.
pub const REFINE_ABOVE: f64 = 1e-14;

/// Bound on the Newton refinement steps after the doubling (each one solves a Lyapunov/Stein
/// equation); a step is kept only if it lowers the residual.
pub const MAX_REFINEMENT_STEPS: usize = 12;

/// Largest state dimension for which Newton refinement is attempted: the Bartels–Stewart solvers
/// cost `O(n⁴)`, so above this the doubling's result is returned as is.
pub const REFINE_MAX_STATES: usize = 80;

/// Closed-loop poles closer than this to the stability boundary make the status
/// [`RiccatiStatus::Marginal`] (discrete: absolute distance to the unit circle; continuous:
/// relative to `max(1, largest |λ|)` of the closed loop).
pub const MARGINAL_STABILITY: f64 = 1e-8;

/// Scaled residual above which the status is [`RiccatiStatus::Marginal`].
pub const MARGINAL_RESIDUAL: f64 = 1e-8;

/// PBH smallest singular value, relative to `max(1, ‖Ã‖_F + ‖B‖_F)`, at or below which a mode is
/// called unstabilizable (or undetectable) in the diagnosis.
pub const PBH_RELATIVE_TOLERANCE: f64 = 1e-8;

/// A weight `R` whose smallest eigenvalue is at most this times its largest is singular.
pub const WEIGHT_SINGULARITY: f64 = 1e3 * f64::EPSILON;

/// Number of Cayley shifts tried for the CARE before giving up.
pub const CAYLEY_SHIFT_TRIES: usize = 4;

/// Reciprocal condition below which `A_γ` or `W` counts as singular and the shift is moved.
const CAYLEY_RCOND: f64 = 1e-10;

/// Outcome quality of a Riccati solve: a status, not an error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RiccatiStatus {
    /// Stabilizing solution with a small residual.
    Converged,
    /// A solution was found, but a closed-loop pole is within [`MARGINAL_STABILITY`] of the
    /// boundary or the residual exceeds [`MARGINAL_RESIDUAL`]; see the warnings.
    Marginal,
}

/// The stabilizing solution of a Riccati equation with what a caller needs to trust it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RiccatiSolution {
    /// Which equation was solved.
    pub domain: TimeDomain,
    /// The solution `X` (symmetric, states x states).
    #[serde(with = "crate::serde_rows::matrix")]
    pub x: DMatrix<f64>,
    /// The gain `K` (inputs x states) with closed loop `A − B K` (see the module docs).
    #[serde(with = "crate::serde_rows::matrix")]
    pub gain: DMatrix<f64>,
    /// Eigenvalues of `A − B K`.
    pub closed_loop_eigenvalues: Vec<Complex<f64>>,
    /// Scaled residual (see [`dare_residual`] / [`care_residual`]).
    pub residual: f64,
    /// Estimate of the relative condition number of `X` (Byers' formula with the norm of the
    /// inverse Lyapunov/Stein operator estimated from the closed-loop eigenvalues:
    /// `1 / (2 min |Re λ|)` or `1 / (1 − ρ²)`; a lower bound, exact for a normal closed loop).
    pub condition: f64,
    /// Doubling steps taken.
    pub iterations: usize,
    /// Newton refinement steps kept.
    pub refinement_steps: usize,
    /// The status.
    pub status: RiccatiStatus,
    /// The typed warnings behind a `Marginal` status.
    #[serde(with = "crate::warning::serde_list")]
    pub warnings: Vec<PlacementWarning>,
}

/// Which problem a Riccati equation comes from: decides how a failing mode is described.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Problem {
    /// Regulator (LQR): `(A, B, Q)`.
    Regulator,
    /// Estimator (Kalman) solved as the dual regulator `(Aᵀ, Cᵀ, G W Gᵀ)`.
    Estimator,
}

impl Problem {
    fn equation(self, domain: TimeDomain) -> &'static str {
        match (self, domain) {
            (Problem::Regulator, TimeDomain::Discrete) => "DARE (discrete LQR)",
            (Problem::Regulator, TimeDomain::Continuous) => "CARE (continuous LQR)",
            (Problem::Estimator, TimeDomain::Discrete) => "DARE (discrete Kalman filter)",
            (Problem::Estimator, TimeDomain::Continuous) => "CARE (continuous Kalman filter)",
        }
    }
    fn unstabilizable(self) -> &'static str {
        match self {
            Problem::Regulator => {
                "is not stabilizable: it is unstable or on the stability boundary and the input cannot move it ([A − λI, B] loses rank)"
            }
            Problem::Estimator => {
                "is not detectable: it is unstable or on the stability boundary and the output cannot see it ([A − λI; C] loses rank)"
            }
        }
    }
    fn unweighted(self) -> &'static str {
        match self {
            Problem::Regulator => {
                "lies on the stability boundary and the state weight Q cannot see it ([A − λI; Q^(1/2)] loses rank)"
            }
            Problem::Estimator => {
                "lies on the stability boundary and the process noise does not excite it ([A − λI, G W^(1/2)] loses rank)"
            }
        }
    }
}

/// Solves the DARE `Aᵀ X A − X − (Aᵀ X B + S)(R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ) + Q = 0` for its
/// stabilizing solution (python-control `dare(A, B, Q, R, S)`; scipy `solve_discrete_are`).
///
/// # When to use
/// Discrete LQR (see [`crate::design::dlqr`]) and, on the dual, the discrete Kalman filter. `S`
/// (states x inputs) is the cross weight of `xᵀ S u`; `None` means zero.
///
/// # Errors
/// Shape and finiteness errors; [`Error::InvalidArgument`] for a non-symmetric `Q` or `R`;
/// [`Error::NotPositiveDefinite`] for a singular or indefinite `R`; [`Error::RiccatiMode`] naming
/// an unstabilizable mode (or an unweighted one on the unit circle);
/// [`Error::NoStabilizingSolution`] otherwise when no stabilizing solution is found within
/// [`SDA_MAX_ITERATIONS`].
///
/// # Examples
/// ```
/// use luenberger::design::dare;
/// use nalgebra::dmatrix;
/// // ControlSystems.jl: A = [[1, 0.1], [0, 1]], B = [0; 1], Q = I, R = 1.
/// let sol = dare(&dmatrix![1.0, 0.1; 0.0, 1.0], &dmatrix![0.0; 1.0], &dmatrix![1.0, 0.0; 0.0, 1.0], &dmatrix![1.0], None)?;
/// assert!((sol.gain[(0, 0)] - 0.5890881713787511).abs() < 1e-12);
/// assert!((sol.gain[(0, 1)] - 0.7118839434795103).abs() < 1e-12);
/// assert!(sol.closed_loop_eigenvalues.iter().all(|z| z.norm() < 1.0));
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn dare(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution> {
    solve(a, b, q, r, s, TimeDomain::Discrete, Problem::Regulator)
}

/// Solves the CARE `Aᵀ X + X A − (X B + S) R⁻¹ (Bᵀ X + Sᵀ) + Q = 0` for its stabilizing solution
/// (python-control `care(A, B, Q, R, S)`; scipy `solve_continuous_are`).
///
/// # When to use
/// Continuous LQR ([`crate::design::lqr`]) and, on the dual, the Kalman–Bucy filter.
///
/// # Errors
/// As [`dare`], with the imaginary axis as the boundary.
///
/// # Examples
/// ```
/// use luenberger::design::care;
/// use nalgebra::dmatrix;
/// // SLICOT SB02OD example: double integrator, Q = I, R = 1: X = [[√3, 1], [1, √3]].
/// let sol = care(&dmatrix![0.0, 1.0; 0.0, 0.0], &dmatrix![0.0; 1.0], &dmatrix![1.0, 0.0; 0.0, 1.0], &dmatrix![1.0], None)?;
/// let r3 = 3f64.sqrt();
/// assert!((sol.x.clone() - dmatrix![r3, 1.0; 1.0, r3]).amax() < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution> {
    solve(a, b, q, r, s, TimeDomain::Continuous, Problem::Regulator)
}

/// Scaled DARE residual `‖Res(X)‖_F / max(‖Q‖_F + ‖X‖_F + ‖Aᵀ X A‖_F + ‖(Aᵀ X B + S) K‖_F, tiny)`,
/// `Res` the left side of the DARE, `K` the gain: the residual relative to the size of the terms
/// that cancel in it. The same function scores any candidate `X` (ours or an anchor's).
///
/// # Errors
/// Shape errors; [`Error::Singular`] when `R + Bᵀ X B` is singular.
pub fn dare_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
    x: &DMatrix<f64>,
) -> Result<f64> {
    let n = check_shapes(a, b, q, r, s)?;
    validate::dims("X", x, Some(n), Some(n), "same size as A")?;
    scaled_residual(a, b, q, r, s, x, TimeDomain::Discrete, |m, rhs| m.clone().lu().solve(rhs))
        .map(|(residual, _)| residual)
        .map_err(|m| Error::Singular { what: "R + Bᵀ X B", rcond: linalg::rcond(&m) })
}

/// Scaled CARE residual `‖Res(X)‖_F / max(‖Q‖_F + 2 ‖Aᵀ X‖_F + ‖(X B + S) K‖_F, tiny)`.
///
/// # Errors
/// Shape errors; [`Error::Singular`] when `R` is singular.
pub fn care_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
    x: &DMatrix<f64>,
) -> Result<f64> {
    let n = check_shapes(a, b, q, r, s)?;
    validate::dims("X", x, Some(n), Some(n), "same size as A")?;
    scaled_residual(a, b, q, r, s, x, TimeDomain::Continuous, |m, rhs| m.clone().lu().solve(rhs))
        .map(|(residual, _)| residual)
        .map_err(|m| Error::Singular { what: "R", rcond: linalg::rcond(&m) })
}

fn scale(v: f64) -> f64 {
    if v > f64::MIN_POSITIVE {
        v
    } else {
        1.0
    }
}

fn check_shapes(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<usize> {
    let n = validate::square("A", a)?;
    validate::dims("B", b, Some(n), None, "rows = states of A")?;
    validate::non_empty("B", b)?;
    let m = b.ncols();
    validate::dims("Q", q, Some(n), Some(n), "states x states")?;
    validate::dims("R", r, Some(m), Some(m), "inputs x inputs")?;
    if let Some(s) = s {
        validate::dims("S", s, Some(n), Some(m), "states x inputs")?;
    }
    Ok(n)
}

fn check_symmetric(what: &'static str, m: &DMatrix<f64>) -> Result<()> {
    let asym = (m - m.transpose()).amax();
    // Symmetric up to printing/rounding of the entries.
    if asym > 1e3 * f64::EPSILON * m.amax().max(f64::MIN_POSITIVE) {
        return Err(Error::InvalidArgument {
            what,
            value: format!("asymmetry max|M − Mᵀ| = {asym:e}"),
            reason: "must be symmetric".to_string(),
        });
    }
    Ok(())
}

/// Symmetric positive definite check with the eigenvalues in the error.
pub(crate) fn check_positive_definite(what: &'static str, m: &DMatrix<f64>) -> Result<()> {
    check_symmetric(what, m)?;
    let sym = (m + m.transpose()) * 0.5;
    let eig = symmetric_eigenvalues(&sym)?;
    let max = eig.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = eig.iter().copied().fold(f64::INFINITY, f64::min);
    // NaN-safe: a NaN eigenvalue fails the test.
    let definite = min > WEIGHT_SINGULARITY * max.abs() && max > 0.0;
    if !definite {
        return Err(Error::NotPositiveDefinite { what, min_eigenvalue: min, max_eigenvalue: max });
    }
    Ok(())
}

fn symmetric_eigenvalues(m: &DMatrix<f64>) -> Result<Vec<f64>> {
    let bound = linalg::schur_iteration_bound(m.nrows());
    nalgebra::SymmetricEigen::try_new(m.clone(), f64::EPSILON, bound)
        .map(|e| e.eigenvalues.iter().copied().collect())
        .ok_or(Error::NoConvergence { algorithm: "symmetric eigenvalues", iterations: bound })
}

/// The common solver; `problem` only changes how failures are worded.
pub(crate) fn solve(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
    domain: TimeDomain,
    problem: Problem,
) -> Result<RiccatiSolution> {
    let n = check_shapes(a, b, q, r, s)?;
    validate::finite("A", a)?;
    validate::finite("B", b)?;
    validate::finite("Q", q)?;
    validate::finite("R", r)?;
    if let Some(s) = s {
        validate::finite("S", s)?;
    }
    check_symmetric("Q", q)?;
    let r_name = match problem {
        Problem::Regulator => "R (input weight)",
        Problem::Estimator => "V (measurement-noise covariance)",
    };
    check_positive_definite(r_name, r)?;
    let r_sym = (r + r.transpose()) * 0.5;
    let chol = nalgebra::Cholesky::new(r_sym.clone()).ok_or(Error::NotPositiveDefinite {
        what: r_name,
        min_eigenvalue: 0.0,
        max_eigenvalue: r.amax(),
    })?;
    // R⁻¹ Bᵀ and R⁻¹ Sᵀ through the Cholesky factor.
    let rinv_bt = chol.solve(&b.transpose());
    let g = sym(&(b * &rinv_bt));
    let q_sym = (q + q.transpose()) * 0.5;
    let (a_t, q_t) = match s {
        Some(s) => {
            let rinv_st = chol.solve(&s.transpose());
            (a - b * &rinv_st, sym(&(&q_sym - s * &rinv_st)))
        }
        None => (a.clone(), q_sym.clone()),
    };

    // Scaling X = σ X' balances the two quadratic-term weights: X' solves the same equation in
    // (Ã, σ G, Q̃ / σ), σ a power of two (exact) near √(‖Q̃‖_F / ‖G‖_F). Badly scaled problems
    // (CAREX 2.6: ‖G‖ = 1e−6, ‖Q‖ = 1e6) otherwise lose the stabilizing solution in the doubling.
    let sigma = weight_scaling(&g, &q_t);
    let (g_s, q_s) = if sigma == 1.0 { (g.clone(), q_t.clone()) } else { (&g * sigma, &q_t / sigma) };
    let doubled = match domain {
        TimeDomain::Discrete => sda(a_t.clone(), g_s, q_s),
        TimeDomain::Continuous => cayley(&a_t, &g_s, &q_s).and_then(|(a0, g0, h0)| sda(a0, g0, h0)),
    }
    .map(|(x, steps)| if sigma == 1.0 { (x, steps) } else { (x * sigma, steps) });
    let (mut x, iterations) = match doubled {
        Ok(v) if v.0.iter().all(|e| e.is_finite()) => v,
        Ok(_) => return Err(diagnose(&a_t, b, &q_t, domain, problem, "the doubling overflowed".to_string())),
        Err(e) => return Err(diagnose(&a_t, b, &q_t, domain, problem, e.to_string())),
    };

    // The scaled residual (the formula of `dare_residual` / `care_residual`) and the gain come
    // from the same products, so each candidate is scored once and the winner keeps its gain.
    let cholesky =
        |m: &DMatrix<f64>, rhs: &DMatrix<f64>| nalgebra::Cholesky::new(sym(m)).map(|c| c.solve(rhs));
    let score = |x: &DMatrix<f64>| scaled_residual(a, b, &q_sym, &r_sym, s, x, domain, cholesky).ok();
    let mut scored = score(&x);
    let mut residual = scored.as_ref().map_or(f64::INFINITY, |v| v.0);
    let mut refinement_steps = 0;
    if n <= REFINE_MAX_STATES {
        for _ in 0..MAX_REFINEMENT_STEPS {
            if residual <= REFINE_ABOVE {
                break;
            }
            let Ok(candidate) = newton_step(&a_t, &g, &q_t, &x, domain) else { break };
            let new = score(&candidate);
            let r_new = new.as_ref().map_or(f64::INFINITY, |v| v.0);
            let improved = r_new < residual;
            if !improved {
                break;
            }
            x = candidate;
            residual = r_new;
            scored = new;
            refinement_steps += 1;
        }
    }

    let gain = match scored {
        Some((_, k)) => k,
        None => {
            // R ≻ 0 was checked, so `R + Bᵀ X B` (DARE) fails to be positive definite only when
            // the computed X lost its semidefiniteness: no usable stabilizing solution.
            let detail = "R + Bᵀ X B is not positive definite at the computed X".to_string();
            return Err(diagnose(&a_t, b, &q_t, domain, problem, detail));
        }
    };
    let closed = a - b * &gain;
    let closed_loop_eigenvalues = linalg::eigenvalues_only(&closed)?;
    let mut warnings = Vec::new();
    let mut worst = f64::INFINITY;
    for &lambda in &closed_loop_eigenvalues {
        let d = domain.stability_distance(lambda);
        worst = worst.min(d);
        if d <= 0.0 {
            return Err(diagnose(
                &a_t,
                b,
                &q_t,
                domain,
                problem,
                format!(
                    "the computed closed loop has the eigenvalue {lambda} ({} violated)",
                    domain.requirement()
                ),
            ));
        }
    }
    let lambda_scale = match domain {
        TimeDomain::Discrete => 1.0,
        TimeDomain::Continuous => closed_loop_eigenvalues.iter().map(|z| z.norm()).fold(1.0, f64::max),
    };
    if worst <= MARGINAL_STABILITY * lambda_scale {
        warnings.push(PlacementWarning::NearStabilityBoundary { domain, distance: worst });
    }
    let small = residual <= MARGINAL_RESIDUAL;
    if !small {
        warnings.push(PlacementWarning::LargeResidual { residual, threshold: MARGINAL_RESIDUAL });
    }
    let condition = condition_estimate(&a_t, &g, &q_t, &x, worst, &closed_loop_eigenvalues, domain);
    Ok(RiccatiSolution {
        domain,
        x,
        gain,
        closed_loop_eigenvalues,
        residual,
        condition,
        iterations,
        refinement_steps,
        status: if warnings.is_empty() { RiccatiStatus::Converged } else { RiccatiStatus::Marginal },
        warnings,
    })
}

/// The power of two nearest `√(‖Q‖_F / ‖G‖_F)` (1 when either is zero or the ratio is not finite).
fn weight_scaling(g: &DMatrix<f64>, q: &DMatrix<f64>) -> f64 {
    let (gn, qn) = (g.norm(), q.norm());
    let ratio = (qn / gn).sqrt();
    if gn > 0.0 && qn > 0.0 && ratio.is_finite() && ratio > 0.0 {
        2f64.powi(ratio.log2().round() as i32)
    } else {
        1.0
    }
}

fn sym(m: &DMatrix<f64>) -> DMatrix<f64> {
    (m + m.transpose()) * 0.5
}

fn norm1(m: &DMatrix<f64>) -> f64 {
    m.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
}

/// In-place `(M + Mᵀ) / 2`.
fn symmetrize(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    for j in 0..n {
        for i in (j + 1)..n {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}

/// `‖X − Y‖₁` without a temporary.
fn norm1_diff(x: &DMatrix<f64>, y: &DMatrix<f64>) -> f64 {
    x.column_iter()
        .zip(y.column_iter())
        .map(|(cx, cy)| cx.iter().zip(cy.iter()).map(|(u, v)| (u - v).abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// Solves `W Y = R` in place (`R` becomes `Y`, `W` is overwritten) by Gaussian elimination with
/// partial pivoting on the augmented matrix, column-oriented (column-major storage). For the
/// doubling's small square `W` and `2n` right-hand sides this is the LU factorization and both
/// triangular solves in one pass, without the per-column overhead of a generic solver. Returns
/// `false` for a zero (or non-finite) pivot.
fn gauss_solve(w: &mut DMatrix<f64>, r: &mut DMatrix<f64>) -> bool {
    let n = w.nrows();
    for k in 0..n {
        // Pivot: largest |w[i, k]|, i ≥ k.
        let mut p = k;
        let mut best = w[(k, k)].abs();
        for i in (k + 1)..n {
            let v = w[(i, k)].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        if p != k {
            w.swap_rows(k, p);
            r.swap_rows(k, p);
        }
        let ws = w.as_mut_slice();
        let (left, right) = ws.split_at_mut((k + 1) * n);
        let col_k = &mut left[k * n..];
        let pivot = col_k[k];
        for v in &mut col_k[k + 1..] {
            *v /= pivot;
        }
        let col_k = &col_k[..];
        // Eliminate below the pivot in the remaining columns of W and in every column of R.
        for col in right.chunks_exact_mut(n).chain(r.as_mut_slice().chunks_exact_mut(n)) {
            let f = col[k];
            if f != 0.0 {
                for (x, l) in col[k + 1..].iter_mut().zip(&col_k[k + 1..]) {
                    *x -= l * f;
                }
            }
        }
    }
    // Back substitution with the upper triangle, column by column of R (one division per pivot,
    // not per entry: the divisions' latency dominated this loop).
    let ws = w.as_slice();
    let inv_diag: Vec<f64> = (0..n).map(|k| 1.0 / ws[k * n + k]).collect();
    for col in r.as_mut_slice().chunks_exact_mut(n) {
        for k in (0..n).rev() {
            let v = col[k] * inv_diag[k];
            col[k] = v;
            if v != 0.0 {
                for (x, u) in col[..k].iter_mut().zip(&ws[k * n..k * n + k]) {
                    *x -= u * v;
                }
            }
        }
    }
    true
}

/// The doubling iteration on the standard symplectic form; returns `(X, steps)`. Every buffer
/// is allocated once before the loop.
fn sda(mut a: DMatrix<f64>, mut g: DMatrix<f64>, mut h: DMatrix<f64>) -> Result<(DMatrix<f64>, usize)> {
    let n = a.nrows();
    let mut w = DMatrix::<f64>::zeros(n, n);
    let mut w_inv = DMatrix::<f64>::zeros(n, n);
    let mut wa = DMatrix::<f64>::zeros(n, n);
    let mut wg = DMatrix::<f64>::zeros(n, n);
    let mut a_next = DMatrix::<f64>::zeros(n, n);
    let mut g_next = DMatrix::<f64>::zeros(n, n);
    let mut h_next = DMatrix::<f64>::zeros(n, n);
    let mut a_tr = DMatrix::<f64>::zeros(n, n);
    let mut tmp = DMatrix::<f64>::zeros(n, n);
    let a_bound = SDA_A_DECAY * norm1(&a).max(1.0);
    for step in 1..=SDA_MAX_ITERATIONS {
        // W = I + G H
        w.gemm(1.0, &g, &h, 0.0);
        for i in 0..n {
            w[(i, i)] += 1.0;
        }
        // W⁻¹ explicitly (W = I + G H with G, H ⪰ 0 has its eigenvalues in Re ≥ 1, far from
        // singular), then W⁻¹ A and W⁻¹ G as matrix products: the elimination is scalar code,
        // the products run in the blocked kernel, and this split halves the scalar work.
        w_inv.fill_with_identity();
        if !gauss_solve(&mut w, &mut w_inv) {
            // A pivot that is exactly zero (or not finite): exactly singular, the estimate is 0.
            return Err(Error::Singular { what: "I + G H in the doubling", rcond: 0.0 });
        }
        wa.gemm(1.0, &w_inv, &a, 0.0);
        wg.gemm(1.0, &w_inv, &g, 0.0);
        // A₊ = A W⁻¹ A
        a_next.gemm(1.0, &a, &wa, 0.0);
        // G₊ = G + A (W⁻¹ G) Aᵀ
        tmp.gemm(1.0, &a, &wg, 0.0);
        a_tr.tr_copy_from(&a);
        g_next.copy_from(&g);
        g_next.gemm(1.0, &tmp, &a_tr, 1.0);
        // H₊ = H + Aᵀ H (W⁻¹ A)
        tmp.gemm(1.0, &h, &wa, 0.0);
        h_next.copy_from(&h);
        // With the explicit Aᵀ: `gemm_tr` computes dot products entry by entry, `gemm` blocks.
        h_next.gemm(1.0, &a_tr, &tmp, 1.0);
        symmetrize(&mut g_next);
        symmetrize(&mut h_next);
        let diff = norm1_diff(&h_next, &h);
        let size = norm1(&h_next);
        if !size.is_finite() {
            return Err(Error::Overflow { what: "the doubling iteration" });
        }
        std::mem::swap(&mut a, &mut a_next);
        std::mem::swap(&mut g, &mut g_next);
        std::mem::swap(&mut h, &mut h_next);
        let rel = if size > 0.0 { diff / size } else { diff };
        let a_norm = norm1(&a);
        // Quadratic convergence: the error of H_k is about the square of the last change, so a
        // change below SDA_NEAR_CONVERGED ≈ √ε (with A_k decayed as far) ends the iteration.
        if a_norm == 0.0 || (rel <= SDA_NEAR_CONVERGED && a_norm <= a_bound) {
            return Ok((h, step));
        }
    }
    Err(Error::NoConvergence { algorithm: "structure-preserving doubling", iterations: SDA_MAX_ITERATIONS })
}

/// The Cayley transform of the CARE to the standard symplectic form `(A₀, G₀, H₀)`.
fn cayley(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>, DMatrix<f64>)> {
    let n = a.nrows();
    let base = (a.norm_squared() + g.norm() * q.norm() / n as f64).sqrt() / (n as f64).sqrt();
    let mut gamma = if base > f64::MIN_POSITIVE { base } else { 1.0 };
    let ident = DMatrix::<f64>::identity(n, n);
    // The best reciprocal condition seen among the shifts' `A − γI` and `W`, for the error.
    let mut best_rcond = 0.0_f64;
    for _ in 0..CAYLEY_SHIFT_TRIES {
        let ag = a - &ident * gamma;
        let rc_ag = rcond_estimate(&ag);
        let ok_ag = rc_ag > CAYLEY_RCOND;
        if !ok_ag {
            best_rcond = best_rcond.max(rc_ag);
        }
        if ok_ag {
            let lu_ag = ag.clone().lu();
            let lu_agt = ag.transpose().lu();
            // Aγ⁻¹ G and Aγ⁻ᵀ Q.
            let (Some(ag_g), Some(agt_q)) = (lu_ag.solve(g), lu_agt.solve(q)) else {
                gamma *= 2.0;
                continue;
            };
            let w = &ag + g * &agt_q;
            let rc_w = rcond_estimate(&w);
            best_rcond = best_rcond.max(rc_w);
            if rc_w > CAYLEY_RCOND {
                if let Some(w_inv) = w.clone().try_inverse() {
                    let a0 = &ident + &w_inv * (2.0 * gamma);
                    // G₀ = 2γ W⁻¹ G Aγ⁻ᵀ = 2γ W⁻¹ (Aγ⁻¹ G)ᵀ; H₀ = 2γ W⁻ᵀ Q Aγ⁻¹ = 2γ W⁻ᵀ (Aγ⁻ᵀ Q)ᵀ.
                    let g0 = sym(&(&w_inv * ag_g.transpose() * (2.0 * gamma)));
                    let h0 = sym(&(w_inv.transpose() * agt_q.transpose() * (2.0 * gamma)));
                    return Ok((a0, g0, h0));
                }
            }
        }
        gamma *= 2.0;
    }
    Err(Error::Singular { what: "A − γI or the Cayley-transformed Hamiltonian", rcond: best_rcond })
}

/// Cheap reciprocal condition estimate `1 / (‖M‖₁ ‖M⁻¹‖₁)` (explicit inverse; only used on the
/// CARE's Cayley matrices).
fn rcond_estimate(m: &DMatrix<f64>) -> f64 {
    match m.clone().try_inverse() {
        Some(inv) => {
            let v = 1.0 / (norm1(m) * norm1(&inv));
            if v.is_finite() {
                v
            } else {
                0.0
            }
        }
        None => 0.0,
    }
}

/// One Newton (Kleinman/Hewer) step on the cross-term-free equation in `(Ã, G, Q̃)`.
fn newton_step(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
    domain: TimeDomain,
) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let ident = DMatrix::<f64>::identity(n, n);
    match domain {
        TimeDomain::Discrete => {
            // Ac = (I + G X)⁻¹ A; Res = Q + Aᵀ X Ac − X; Acᵀ Δ Ac − Δ + Res = 0.
            let m = &ident + g * x;
            let ac = m
                .clone()
                .lu()
                .solve(a)
                .ok_or_else(|| Error::Singular { what: "I + G X", rcond: linalg::rcond(&m) })?;
            let res = sym(&(q + a.transpose() * x * &ac - x));
            let delta = balanced_solve(&ac.transpose(), &res, gramian::stein)?;
            Ok(sym(&(x + delta)))
        }
        TimeDomain::Continuous => {
            // Ac = A − G X; Res = Aᵀ X + X A − X G X + Q; Acᵀ Δ + Δ Ac + Res = 0.
            let ac = a - g * x;
            let xa = x * a;
            let res = sym(&(&xa + xa.transpose() - x * g * x + q));
            let delta = balanced_solve(&ac.transpose(), &res, gramian::lyapunov)?;
            Ok(sym(&(x + delta)))
        }
    }
}

/// Bound on the balancing sweeps before a Newton step.
const BALANCE_SWEEPS: usize = 32;

/// Solves `a X aᵀ − X + q = 0` or `a X + X aᵀ + q = 0` (`solver`) after a diagonal similarity
/// `T = D⁻¹ a D` with power-of-two entries that balances row and column norms (Parlett–Reinsch):
/// `Y = D⁻¹ X D⁻¹` solves the same equation in `(T, D⁻¹ q D⁻¹)`. On badly scaled problems this keeps
/// the Bartels–Stewart solver's stability allowance (relative to `‖a‖`) meaningful.
fn balanced_solve(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
    solver: fn(&DMatrix<f64>, &DMatrix<f64>) -> Result<DMatrix<f64>>,
) -> Result<DMatrix<f64>> {
    let n = a.nrows();
    let mut t = a.clone();
    let mut d = vec![1.0f64; n];
    for _ in 0..BALANCE_SWEEPS {
        let mut changed = false;
        for i in 0..n {
            let c: f64 = (0..n).filter(|&j| j != i).map(|j| t[(j, i)].abs()).sum();
            let r: f64 = (0..n).filter(|&j| j != i).map(|j| t[(i, j)].abs()).sum();
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let f = 2f64.powi(((r / c).log2() / 2.0).round() as i32);
            if f != 1.0 && c * f + r / f < 0.95 * (c + r) {
                for j in 0..n {
                    t[(j, i)] *= f;
                    t[(i, j)] /= f;
                }
                d[i] *= f;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let qs = DMatrix::from_fn(n, n, |i, j| q[(i, j)] / (d[i] * d[j]));
    let y = solver(&t, &qs)?;
    Ok(DMatrix::from_fn(n, n, |i, j| y[(i, j)] * d[i] * d[j]))
}

/// The scaled residual of a candidate `X` (the formulas of [`dare_residual`] and
/// [`care_residual`]) and its gain `K`, solved from `M K = Bᵀ X A + Sᵀ` with `M = R + Bᵀ X B`
/// (DARE) or from `R K = Bᵀ X + Sᵀ` (CARE) by `solve`; `Err(M)` when `solve` finds `M` unusable.
/// The one place these formulas are written: the solver scores its candidates with it
/// (Cholesky) and the public residual functions call it (LU).
#[allow(clippy::too_many_arguments)]
fn scaled_residual(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
    x: &DMatrix<f64>,
    domain: TimeDomain,
    solve: impl FnOnce(&DMatrix<f64>, &DMatrix<f64>) -> Option<DMatrix<f64>>,
) -> std::result::Result<(f64, DMatrix<f64>), DMatrix<f64>> {
    match domain {
        TimeDomain::Discrete => {
            let xa = x * a;
            let atxa = a.transpose() * &xa;
            let mut bxa = b.transpose() * &xa;
            if let Some(s) = s {
                bxa += s.transpose();
            }
            let m = r + b.transpose() * x * b;
            let k = solve(&m, &bxa).ok_or(m)?;
            let quad = bxa.transpose() * &k;
            let res = &atxa - x - &quad + q;
            Ok((res.norm() / scale(q.norm() + x.norm() + atxa.norm() + quad.norm()), k))
        }
        TimeDomain::Continuous => {
            let atx = a.transpose() * x;
            let mut bx = b.transpose() * x;
            if let Some(s) = s {
                bx += s.transpose();
            }
            let k = solve(r, &bx).ok_or_else(|| r.clone())?;
            let quad = bx.transpose() * &k;
            let res = &atx + atx.transpose() - &quad + q;
            Ok((res.norm() / scale(q.norm() + 2.0 * atx.norm() + quad.norm()), k))
        }
    }
}

/// Byers-style relative condition estimate (see [`RiccatiSolution::condition`]).
fn condition_estimate(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    x: &DMatrix<f64>,
    worst: f64,
    eig: &[Complex<f64>],
    domain: TimeDomain,
) -> f64 {
    let inv_op = match domain {
        TimeDomain::Continuous => 1.0 / (2.0 * worst.max(f64::MIN_POSITIVE)),
        TimeDomain::Discrete => {
            let rho = eig.iter().map(|z| z.norm()).fold(0.0, f64::max);
            1.0 / (1.0 - rho * rho).max(f64::MIN_POSITIVE)
        }
    };
    let xn = x.norm();
    if xn == 0.0 {
        return inv_op * q.norm().max(1.0);
    }
    let an = a.norm();
    inv_op * (q.norm() + 2.0 * an * xn + g.norm() * xn * xn) / xn
}

/// Names the mode that prevents a stabilizing solution, if one does.
fn diagnose(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    domain: TimeDomain,
    problem: Problem,
    detail: String,
) -> Error {
    let equation = problem.equation(domain);
    let Ok(eig) = linalg::eigenvalues(a) else {
        return Error::NoStabilizingSolution { equation, detail };
    };
    let scale = (a.norm() + b.norm()).max(1.0);
    let tol = PBH_RELATIVE_TOLERANCE * scale;
    let boundary = f64::EPSILON.sqrt() * scale;
    let at = a.transpose();
    let bt = b.transpose();
    for &lambda in &eig {
        if domain.stability_distance(lambda) <= boundary {
            let Ok(sigma) = linalg::pbh_sigma_min(&at, &bt, lambda) else { continue };
            if sigma <= tol {
                return Error::RiccatiMode {
                    equation,
                    mode: lambda,
                    reason: problem.unstabilizable(),
                    sigma_min: sigma,
                };
            }
        }
    }
    let q_half = match psd_sqrt(q) {
        Ok(h) => h,
        Err(_) => return Error::NoStabilizingSolution { equation, detail },
    };
    for &lambda in &eig {
        if domain.stability_distance(lambda).abs() <= boundary {
            let Ok(sigma) = linalg::pbh_sigma_min(a, &q_half, lambda) else { continue };
            if sigma <= tol {
                return Error::RiccatiMode {
                    equation,
                    mode: lambda,
                    reason: problem.unweighted(),
                    sigma_min: sigma,
                };
            }
        }
    }
    Error::NoStabilizingSolution { equation, detail }
}

/// `V diag(√max(λ, 0)) Vᵀ` of a symmetric matrix.
fn psd_sqrt(q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    let bound = linalg::schur_iteration_bound(q.nrows());
    let e = nalgebra::SymmetricEigen::try_new(q.clone(), f64::EPSILON, bound)
        .ok_or(Error::NoConvergence { algorithm: "symmetric eigenvalues", iterations: bound })?;
    let d = DMatrix::from_diagonal(&e.eigenvalues.map(|v| v.max(0.0).sqrt()));
    Ok(&e.eigenvectors * d * e.eigenvectors.transpose())
}
