//! Linear-quadratic regulators, continuous and discrete, on top of [`super::riccati`].
//!
//! Convention `u = −K x`, closed loop `A − B K`.
//!
//! * Continuous: minimizes `∫ xᵀQx + uᵀRu + 2xᵀSu dt`; `K = R⁻¹(Bᵀ X + Sᵀ)` with `X` the CARE
//!   solution.
//! * Discrete: minimizes `Σ xᵀQx + uᵀRu + 2xᵀSu`; `K = (R + Bᵀ X B)⁻¹(Bᵀ X A + Sᵀ)` with `X` the
//!   DARE solution.
//!
//! python-control: `K, S, E = lqr(A, B, Q, R)` / `dlqr(...)` return the gain, the Riccati
//! solution and `eig(A − B K)`; [`lqr`] and [`dlqr`] return the same three in a [`RiccatiSolution`]
//! (`gain`, `x`, `closed_loop_eigenvalues`), and [`lqr_design`] wraps the gain as a
//! [`StateFeedbackDesign`] for the rest of the toolkit (separation check, deployment).

use super::riccati::{care, dare, RiccatiSolution};
use crate::design::{PlacementMethod, PlacementReport, StateFeedbackDesign};
use crate::error::Result;
use crate::linalg;
use crate::model::StateSpace;
use nalgebra::DMatrix;

/// Continuous LQR: the CARE solution and gain for `(A, B, Q, R, S)`.
///
/// # When to use
/// A state-feedback gain from weights instead of poles; its poles are a good choice of controller
/// poles for the lesson's observer rule.
///
/// # Errors
/// As [`care`].
///
/// # Examples
/// ```
/// use luenberger::design::lqr;
/// use nalgebra::dmatrix;
/// let sol = lqr(&dmatrix![0.0, 1.0; 0.0, 0.0], &dmatrix![0.0; 1.0], &dmatrix![1.0, 0.0; 0.0, 1.0], &dmatrix![1.0], None)?;
/// // K = [1, √3] for the double integrator with Q = I, R = 1.
/// assert!((sol.gain[(0, 0)] - 1.0).abs() < 1e-12 && (sol.gain[(0, 1)] - 3f64.sqrt()).abs() < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn lqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution> {
    care(a, b, q, r, s)
}

/// Discrete LQR: the DARE solution and gain for `(A, B, Q, R, S)`.
///
/// # Errors
/// As [`dare`].
///
/// # Examples
/// ```
/// use luenberger::design::dlqr;
/// use nalgebra::dmatrix;
/// let sol = dlqr(&dmatrix![1.0, 0.1; 0.0, 1.0], &dmatrix![0.0; 1.0], &dmatrix![1.0, 0.0; 0.0, 1.0], &dmatrix![1.0], None)?;
/// assert!((sol.gain[(0, 0)] - 0.5890881713787511).abs() < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn dlqr(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<RiccatiSolution> {
    dare(a, b, q, r, s)
}

/// LQR on a model (continuous → CARE, discrete → DARE), as a [`StateFeedbackDesign`] plus the
/// Riccati solution.
///
/// The design's [`PlacementReport`] has `method = PlacementMethod::Riccati`; `requested` and
/// `achieved` are both the optimal closed-loop poles (nothing was requested), and the Riccati
/// status warnings are copied into it.
///
/// # Errors
/// As [`care`] / [`dare`].
pub fn lqr_design(
    model: &StateSpace,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
) -> Result<(StateFeedbackDesign, RiccatiSolution)> {
    let sol = if model.is_discrete() {
        dare(model.a(), model.b(), q, r, s)?
    } else {
        care(model.a(), model.b(), q, r, s)?
    };
    let closed = model.a() - model.b() * &sol.gain;
    let report = riccati_report(&closed, &sol)?;
    Ok((StateFeedbackDesign { gain: sol.gain.clone(), model: model.clone(), report }, sol))
}

/// A [`PlacementReport`] for a gain that came from a Riccati equation: requested = achieved =
/// the closed-loop eigenvalues of `closed`, with their eigenvector condition number.
pub(crate) fn riccati_report(closed: &DMatrix<f64>, sol: &RiccatiSolution) -> Result<PlacementReport> {
    let eig = crate::linalg::eigenvalues_only(closed)?;
    let kappa = crate::design::pole_placement::eigenvector_condition(closed)?;
    Ok(PlacementReport {
        requested: eig.clone(),
        achieved: eig,
        max_relative_pole_error: 0.0,
        eigenvector_condition: kappa,
        gain_norm: linalg::frobenius(sol.gain.iter()),
        iterations: sol.iterations,
        method: PlacementMethod::Riccati,
        status: crate::design::PlacementStatus::from_warnings(&sol.warnings),
        warnings: sol.warnings.clone(),
    })
}
