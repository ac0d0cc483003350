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
//! Repeated poles (e.g. deadbeat observers, Jordan blocks) perturb eigenvalues by
//! `eps^(1/k)`; expect mismatches of that size there and judge them accordingly.
//!
//! # References
//! Luenberger (1971); the lesson's Problem 3; python-control `test_estimator_iosys` (block matrix).

use crate::design::{ObserverDesign, ObserverForm, StateFeedbackDesign};
use crate::error::{Error, Result};
use crate::linalg;
use crate::observer::{domain_of, error_dynamics};
use crate::pole_placement::TimeDomain;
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
    /// Largest `|augmented − expected| / max(1, |expected|)`.
    pub max_relative_mismatch: f64,
    /// The tolerance the verdict used.
    pub tolerance: f64,
    /// `max_relative_mismatch ≤ tolerance`.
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
/// use luenberger::{closed_loop::separation, observer::observer_gain, state_feedback::state_feedback};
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
    let a_cl = controller.model.a() - controller.model.b() * &controller.gain;
    let mut expected = linalg::eigenvalues(&a_cl)?;
    expected.extend(linalg::eigenvalues(&error_dynamics(observer))?);
    let eig = linalg::eigenvalues(&m)?;
    let order = crate::pole_placement::match_poles(&expected, &eig);
    let augmented: Vec<Complex<f64>> = order.iter().map(|&i| eig[i]).collect();
    let max_relative_mismatch =
        expected.iter().zip(&augmented).map(|(e, g)| (e - g).norm() / e.norm().max(1.0)).fold(0.0, f64::max);
    Ok(SeparationReport {
        domain: domain_of(&controller.model),
        form: observer.form,
        expected,
        augmented,
        max_relative_mismatch,
        tolerance,
        holds: max_relative_mismatch <= tolerance,
    })
}
