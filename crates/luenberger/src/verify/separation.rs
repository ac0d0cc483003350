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
//! * **spectrum**: each eigenvalue of the loop matrix, matched to the union, within `tolerance`
//!   relative. A pole requested k times (deadbeat designs, repeated poles: Jordan blocks) is an
//!   eigenvalue whose computed value moves by about `(eps‖M‖)^(1/k)`, so for k > 1 the allowance is
//!   `max(tolerance, 10 (2n·eps·‖M‖₂)^(1/k) / max(1, |λ|))`, where k counts the requested poles of
//!   the controller and the observer equal to it (exact repetition, as requested). Each pole's
//!   multiplicity and allowance are in the report.
//!
//! # References
//! Luenberger (1971); the lesson's Problem 3; python-control `test_estimator_iosys` (block matrix).

use crate::design::{ObserverDesign, ObserverForm, StateFeedbackDesign};
use crate::error::{Error, Result};
use crate::linalg;
use crate::model::TimeDomain;
use crate::observer::{domain_of, error_dynamics};
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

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
    /// Per expected pole: the relative mismatch allowed (`tolerance` for simple poles; see the
    /// module docs for repeated ones).
    pub allowed: Vec<f64>,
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
    let a = controller.model.a();
    let b = controller.model.b();
    let c = observer.model.c();
    let n = a.nrows();
    let bk = b * &controller.gain;
    let lc = match observer.form {
        ObserverForm::Predictor => &observer.gain * c,
        ObserverForm::Current => &observer.gain * c * a,
    };
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(a);
    m.view_mut((0, n), (n, n)).copy_from(&(-&bk));
    m.view_mut((n, 0), (n, n)).copy_from(&lc);
    m.view_mut((n, n), (n, n)).copy_from(&(a - &bk - &lc));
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
/// use luenberger::{Complex, ContinuousStateSpace, Model, ObserverForm, PlaceOptions};
/// use nalgebra::dmatrix;
/// let sys = Model::Continuous(ContinuousStateSpace::new(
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
    let n = controller.model.a().nrows();
    let a_cl = controller.model.a() - controller.model.b() * &controller.gain;
    let e_dyn = error_dynamics(observer);
    let structure_residual = structure_residual(&m, &a_cl, &e_dyn);
    let mut expected = linalg::eigenvalues(&a_cl)?;
    expected.extend(linalg::eigenvalues(&e_dyn)?);
    let eig = linalg::eigenvalues(&m)?;
    let order = crate::pole_placement::match_poles(&expected, &eig);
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
        for (j, &i) in crate::pole_placement::match_poles(&requested, &expected).iter().enumerate() {
            multiplicity[i] = requested.iter().filter(|&&q| q == requested[j]).count();
        }
    }
    let norm2 = linalg::singular_values(&m)?.into_iter().fold(0.0, f64::max);
    // 2n·eps·‖M‖₂, the backward error of the eigenvalue computation on the 2n × 2n loop matrix.
    let perturbation = (2 * n) as f64 * f64::EPSILON * norm2;
    let allowed: Vec<f64> = expected
        .iter()
        .zip(&multiplicity)
        .map(|(e, &k)| {
            if k <= 1 {
                tolerance
            } else {
                tolerance.max(10.0 * perturbation.powf(1.0 / k as f64) / e.norm().max(1.0))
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
