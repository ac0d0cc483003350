//! Verification of an observer-based controller: the separation check.
//!
//! The plant `x` with the controller `u = −K x̂` and the observer forms one linear loop in the
//! coordinates `(x, x̂)`:
//! * continuous, and discrete predictor form: `[[A, −B K], [L C, A − B K − L C]]`;
//! * discrete current form: `[[Ad, −Bd K], [M C Ad, Ad − Bd K − M C Ad]]`.
//!
//! (The feed-through D cancels in the innovation.) By the separation principle its spectrum is
//! `eig(A − B K) ∪ eig(observer error dynamics)`. The check builds this matrix in `(x, x̂)` — not
//! the block-triangular `(x, e)` form, where the claim would hold by construction — computes its
//! eigenvalues and matches them to the union.
//!
//! Two things are checked, and both must hold:
//! * **structure**: in the coordinates `(x, e)`, `e = x − x̂`, the same matrix must be block upper
//!   triangular with diagonal blocks `A − B K` and the error dynamics; the largest deviation,
//!   relative to the loop matrix's norm, is `structure_residual`. This is exact up to round-off
//!   whatever the poles.
//! * **spectrum**: each eigenvalue of the loop matrix, matched to the union, within an allowance
//!   that follows the eigenvalue's conditioning. A computed eigenvalue of a matrix `X` moves by up
//!   to about `κ(λ) · ‖ΔX‖` under the backward error `‖ΔX‖ ≈ 2n·eps·‖X‖₂` of the eigenvalue
//!   computation, where `κ(λ) = ‖x‖ ‖y‖ / |yᴴ x|` is the eigenvalue condition number (right and
//!   left eigenvectors `x`, `y`, found by inverse iteration). Both sides of the comparison are
//!   computed, so a simple pole is allowed
//!   `max(tolerance, CONDITION_SAFETY · (κ_M(λ) 2n·eps‖M‖₂ + κ_B(λ) n·eps‖B‖₂) / max(1, |λ|))`,
//!   with `M` the loop matrix and `B` the block (`A − B K` or the error dynamics) the expected
//!   pole comes from. A fixed tolerance would call a well-placed but ill-conditioned design (an
//!   observer three times faster than the controller gives `κ` of 10⁶ and more) a violation.
//!   A pole requested k times (deadbeat designs, repeated poles: Jordan blocks) is an
//!   eigenvalue whose computed value moves by about `(eps‖M‖)^(1/k)`, so for k > 1 the allowance is
//!   `max(tolerance, 10 (2n·eps·‖M‖₂)^(1/k) / max(1, |λ|))`, where k counts the requested poles of
//!   the controller and the observer equal to it (exact repetition, as requested). Each pole's
//!   multiplicity and allowance are in the report.
//!
//! # References
//! Luenberger (1971); the lesson's Problem 3; python-control `test_estimator_iosys` (block matrix).

use crate::design::observer::{domain_of, error_dynamics};
use crate::design::pole_placement::TimeDomain;
use crate::design::{ObserverDesign, ObserverForm, StateFeedbackDesign};
use crate::error::{Error, Result};
use crate::linalg;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// Safety factor on the first-order eigenvalue perturbation bound in the spectrum allowance.
pub const CONDITION_SAFETY: f64 = 10.0;

/// Inverse-iteration sweeps for each eigenvector in the condition estimate.
pub const CONDITION_ITERATIONS: usize = 3;

/// Outcome of [`separation`]: a status with its numbers, not an error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeparationReport {
    /// Domain of the model.
    pub domain: TimeDomain,
    /// Observer form used.
    pub form: ObserverForm,
    /// `eig(A − B K)` followed by the eigenvalues of the observer error dynamics.
    pub expected: Vec<Complex<f64>>,
    /// Eigenvalues of the `(x, x̂)` loop matrix, matched pairwise to `expected` (same index).
    pub augmented: Vec<Complex<f64>>,
    /// Per expected pole: how many requested poles (controller and observer together) equal the
    /// requested pole it corresponds to (1 for a simple pole).
    pub multiplicity: Vec<usize>,
    /// Per expected pole: the relative mismatch allowed (see the module docs).
    pub allowed: Vec<f64>,
    /// Per expected pole: the condition number `κ_M` of the matched eigenvalue of the loop
    /// matrix (∞ when the inverse iteration found no eigenvector).
    pub condition: Vec<f64>,
    /// Largest `|augmented − expected| / max(1, |expected|)`.
    pub max_relative_mismatch: f64,
    /// Largest deviation of the loop matrix in `(x, e)` coordinates from the block-triangular
    /// form `[[A − B K, B K], [0, error dynamics]]`, relative to its norm.
    pub structure_residual: f64,
    /// The tolerance the verdict used.
    pub tolerance: f64,
    /// `structure_residual ≤ tolerance` and every pole's mismatch within its allowance.
    pub holds: bool,
}

/// The `(x, x̂)` loop matrix of the plant with controller and observer (see the module docs).
///
/// # Errors
/// [`Error::InvalidArgument`] when the two designs were made on different models.
pub fn augmented_matrix(controller: &StateFeedbackDesign, observer: &ObserverDesign) -> Result<DMatrix<f64>> {
    let same = controller.model.is_discrete() == observer.model.is_discrete()
        && controller.model.a() == observer.model.a()
        && controller.model.b() == observer.model.b();
    if !same {
        return Err(Error::InvalidArgument {
            what: "observer",
            value: "design".to_string(),
            reason: "controller and observer must be designed on the same model (A, B and domain)"
                .to_string(),
        });
    }
    loop_matrix(controller.model.a(), controller.model.b(), observer.model.c(), controller, observer)
}

/// The `(x, x̂)` loop matrix when the plant `(Ap, Bp, Cp)` differs from the model the designs
/// were made on (model mismatch): the observer and controller keep the design's `A`, `B`, `C`.
/// Predictor: `[[Ap, −Bp K], [L Cp, A − B K − L C]]`; current:
/// `[[Ap, −Bp K], [M Cp Ap, (I − M C)(A − B K) − M Cp Bp K]]`. With the plant equal to the
/// model this is [`augmented_matrix`].
///
/// # Errors
/// [`Error::Shape`] when the plant's sizes differ from the designs'.
pub fn loop_matrix(
    ap: &DMatrix<f64>,
    bp: &DMatrix<f64>,
    cp: &DMatrix<f64>,
    controller: &StateFeedbackDesign,
    observer: &ObserverDesign,
) -> Result<DMatrix<f64>> {
    let a = observer.model.a();
    let b = observer.model.b();
    let c = observer.model.c();
    let n = a.nrows();
    crate::validate::dims("plant A", ap, Some(n), Some(n), "states x states of the design")?;
    crate::validate::dims("plant B", bp, Some(n), Some(b.ncols()), "states x inputs of the design")?;
    crate::validate::dims("plant C", cp, Some(c.nrows()), Some(n), "outputs x states of the design")?;
    let k = &controller.gain;
    let l = &observer.gain;
    let (lower_left, lower_right) = match observer.form {
        ObserverForm::Predictor => (l * cp, a - b * k - l * c),
        ObserverForm::Current => {
            let a_cl = a - b * k;
            (l * cp * ap, &a_cl - l * c * &a_cl - l * cp * bp * k)
        }
    };
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(ap);
    m.view_mut((0, n), (n, n)).copy_from(&(-(bp * k)));
    m.view_mut((n, 0), (n, n)).copy_from(&lower_left);
    m.view_mut((n, n), (n, n)).copy_from(&lower_right);
    Ok(m)
}

/// Separation check of an observer-based controller: compares the spectrum of the loop matrix in
/// `(x, x̂)` with `eig(A − B K) ∪ eig(error dynamics)`, matched pairwise, at relative `tolerance`
/// (`|Δλ| / max(1, |λ|)`).
///
/// When to use: after designing `K` and `L` (or `M`), before deployment, as a numerical
/// verification of the loop that will run.
///
/// # Errors
/// [`Error::InvalidArgument`] for designs on different models or a non-positive tolerance;
/// [`Error::NoConvergence`] if an eigenvalue iteration hits its bound.
///
/// # Examples
/// ```
/// use luenberger::{observer_gain, separation, state_feedback};
/// use luenberger::{Complex, ContinuousStateSpace, StateSpace, ObserverForm, PlaceOptions};
/// use nalgebra::dmatrix;
/// let sys = StateSpace::Continuous(ContinuousStateSpace::new(
///     dmatrix![0.0, 1.0; 0.0, -1.0], dmatrix![0.0; 5.0], dmatrix![1.0, 0.0], None)?);
/// let o = PlaceOptions::default();
/// let k = state_feedback(&sys, &[Complex::new(-2.0, 1.0), Complex::new(-2.0, -1.0)], &o)?;
/// let l = observer_gain(&sys, &[Complex::new(-10.0, 0.0), Complex::new(-12.0, 0.0)], ObserverForm::Predictor, &o)?;
/// let r = separation(&k, &l, 1e-9)?;
/// assert!(r.holds);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn separation(
    controller: &StateFeedbackDesign,
    observer: &ObserverDesign,
    tolerance: f64,
) -> Result<SeparationReport> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(Error::InvalidArgument {
            what: "tolerance",
            value: tolerance.to_string(),
            reason: "must be positive and finite".to_string(),
        });
    }
    let m = augmented_matrix(controller, observer)?;
    separation_of(&m, controller, observer, tolerance)
}

/// The separation check of the loop with a plant `plant` that differs from the designs' model
/// (same sizes and domain): with mismatch the spectrum is no longer the union, and the report
/// says by how much.
///
/// When to use: to see whether the separation principle survives a model error.
///
/// # Errors
/// As [`separation`], plus [`Error::Shape`] for a plant of other sizes and
/// [`Error::InvalidArgument`] for a plant of the other time domain.
pub fn separation_on_plant(
    plant: &crate::model::StateSpace,
    controller: &StateFeedbackDesign,
    observer: &ObserverDesign,
    tolerance: f64,
) -> Result<SeparationReport> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(Error::InvalidArgument {
            what: "tolerance",
            value: tolerance.to_string(),
            reason: "must be positive and finite".to_string(),
        });
    }
    if plant.is_discrete() != observer.model.is_discrete() {
        return Err(Error::InvalidArgument {
            what: "plant",
            value: if plant.is_discrete() { "discrete" } else { "continuous" }.to_string(),
            reason: "must be in the time domain of the designs".to_string(),
        });
    }
    augmented_matrix(controller, observer)?;
    let m = loop_matrix(plant.a(), plant.b(), plant.c(), controller, observer)?;
    separation_of(&m, controller, observer, tolerance)
}

fn separation_of(
    m: &DMatrix<f64>,
    controller: &StateFeedbackDesign,
    observer: &ObserverDesign,
    tolerance: f64,
) -> Result<SeparationReport> {
    crate::validate::finite("loop matrix", m)?;
    let n = controller.model.a().nrows();
    let a_cl = controller.model.a() - controller.model.b() * &controller.gain;
    let e_dyn = error_dynamics(observer);
    let structure_residual = structure_residual(m, &a_cl, &e_dyn);
    crate::validate::finite("A - B K", &a_cl)?;
    crate::validate::finite("observer error dynamics", &e_dyn)?;
    let mut expected = linalg::eigenvalues(&a_cl)?;
    let n_ctrl = expected.len();
    expected.extend(linalg::eigenvalues(&e_dyn)?);
    let eig = linalg::eigenvalues(m)?;
    let order = crate::design::pole_placement::match_poles(&expected, &eig);
    let augmented: Vec<Complex<f64>> = order.iter().map(|&i| eig[i]).collect();
    let mismatch: Vec<f64> =
        expected.iter().zip(&augmented).map(|(e, g)| (e - g).norm() / e.norm().max(1.0)).collect();
    let max_relative_mismatch = mismatch.iter().copied().fold(0.0, f64::max);

    // Multiplicity of each expected pole: that of the requested pole it corresponds to.
    let mut requested = controller.report.requested.clone();
    requested.extend(observer.report.requested.iter().copied());
    // (A partial placement requests fewer poles than there are eigenvalues: the others count once.)
    let mut multiplicity = vec![1usize; expected.len()];
    if requested.len() <= expected.len() {
        for (j, &i) in crate::design::pole_placement::match_poles(&requested, &expected).iter().enumerate() {
            multiplicity[i] = requested.iter().filter(|&&q| q == requested[j]).count();
        }
    }
    let norm2 = linalg::singular_values(m)?.into_iter().fold(0.0, f64::max);
    // 2n·eps·‖M‖₂, the backward error of the eigenvalue computation on the 2n × 2n loop matrix.
    let perturbation = (2 * n) as f64 * f64::EPSILON * norm2;
    let block_perturbation = |x: &DMatrix<f64>| -> Result<f64> {
        Ok(n as f64 * f64::EPSILON * linalg::singular_values(x)?.into_iter().fold(0.0, f64::max))
    };
    let (pert_ctrl, pert_obs) = (block_perturbation(&a_cl)?, block_perturbation(&e_dyn)?);
    let condition: Vec<f64> = augmented.iter().map(|&l| eigenvalue_condition(m, l)).collect();
    let allowed: Vec<f64> = expected
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let scale = e.norm().max(1.0);
            let (block, pert_block) = if i < n_ctrl { (&a_cl, pert_ctrl) } else { (&e_dyn, pert_obs) };
            let k = multiplicity[i];
            let repeated = if k <= 1 { 0.0 } else { 10.0 * perturbation.powf(1.0 / k as f64) / scale };
            let kappa_m = condition[i];
            let kappa_b = eigenvalue_condition(block, *e);
            let conditioned = if kappa_m.is_finite() && kappa_b.is_finite() {
                CONDITION_SAFETY * (kappa_m * perturbation + kappa_b * pert_block) / scale
            } else {
                // No eigenvector found (a defective eigenvalue): the double-root rule.
                10.0 * perturbation.sqrt() / scale
            };
            if k > 1 {
                // A defective (Jordan) eigenvalue has no meaningful κ: the root rule alone.
                tolerance.max(repeated)
            } else {
                tolerance.max(conditioned)
            }
        })
        .collect();
    let within = mismatch.iter().zip(&allowed).all(|(d, a)| d <= a);
    Ok(SeparationReport {
        domain: domain_of(&controller.model),
        form: observer.form,
        expected,
        augmented,
        multiplicity,
        allowed,
        condition,
        max_relative_mismatch,
        structure_residual,
        tolerance,
        holds: within && structure_residual <= tolerance,
    })
}

/// `T M T` with `T = T⁻¹ = [[I, 0], [I, −I]]` (from `(x, x̂)` to `(x, e)`) against
/// `[[A − B K, ·], [0, E]]`: the largest entry of the deviation over `max(1, ‖M‖_max)`.
fn structure_residual(m: &DMatrix<f64>, a_cl: &DMatrix<f64>, e_dyn: &DMatrix<f64>) -> f64 {
    let n = a_cl.nrows();
    let (m11, m12) = (m.view((0, 0), (n, n)), m.view((0, n), (n, n)));
    let (m21, m22) = (m.view((n, 0), (n, n)), m.view((n, n), (n, n)));
    // T M T = [[M11 + M12, −M12], [M11 + M12 − M21 − M22, M22 − M12]].
    let top_left = m11 + m12;
    let bottom_left = &top_left - m21 - m22;
    let bottom_right = m22 - m12;
    let dev = (top_left - a_cl).amax().max(bottom_left.amax()).max((bottom_right - e_dyn).amax());
    dev / m.amax().max(1.0)
}

/// The condition number `κ(λ) = ‖x‖ ‖y‖ / |yᴴ x|` of the eigenvalue `λ` of `a` (right and left
/// eigenvectors from [`CONDITION_ITERATIONS`] sweeps of inverse iteration at a shift next to
/// `λ`); ∞ when no eigenvector is found.
pub fn eigenvalue_condition(a: &DMatrix<f64>, lambda: Complex<f64>) -> f64 {
    let n = a.nrows();
    if n == 0 || !lambda.re.is_finite() || !lambda.im.is_finite() {
        return f64::INFINITY;
    }
    let scale = a.amax().max(lambda.norm()).max(f64::MIN_POSITIVE);
    // A shift off λ by a few ulps of ‖A‖ keeps A − σI invertible and the iteration on λ.
    let sigma = lambda + Complex::new(64.0 * f64::EPSILON * scale, 32.0 * f64::EPSILON * scale);
    let shifted: DMatrix<Complex<f64>> = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(a[(i, j)], 0.0) - if i == j { sigma } else { Complex::new(0.0, 0.0) }
    });
    let adjoint = shifted.adjoint();
    let right = inverse_iteration(shifted);
    let left = inverse_iteration(adjoint);
    match (right, left) {
        (Some(x), Some(y)) => {
            let dot = y.dotc(&x).norm();
            if dot > 0.0 {
                1.0 / dot
            } else {
                f64::INFINITY
            }
        }
        _ => f64::INFINITY,
    }
}

/// A unit vector in the near-null space of `shifted` (inverse iteration from a fixed start).
fn inverse_iteration(shifted: DMatrix<Complex<f64>>) -> Option<nalgebra::DVector<Complex<f64>>> {
    let n = shifted.nrows();
    let lu = shifted.lu();
    // A start with no special structure: 1, 1/2, 1/3, …, not orthogonal to any eigenvector in
    // practice.
    let mut v = nalgebra::DVector::from_fn(n, |i, _| Complex::new(1.0 / (i + 1) as f64, 0.0));
    for _ in 0..CONDITION_ITERATIONS {
        let w = lu.solve(&v)?;
        let norm = w.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v = w / Complex::new(norm, 0.0);
    }
    Some(v)
}
