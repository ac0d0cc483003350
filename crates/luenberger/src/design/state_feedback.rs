//! State-feedback design `u = −K x` (closed loop `A − B K`) by pole placement.

use crate::design::observer::domain_of;
use crate::design::pole_placement::{place, PlaceOptions, PlacementWarning};
use crate::design::StateFeedbackDesign;
use crate::error::Result;
use crate::model::StateSpace;
use nalgebra::Complex;

/// Designs `K` with `eig(A − B K) = poles` for a continuous or discrete model.
///
/// Convention: `u = −K x`. When to use: the controller half of an observer-based controller;
/// pair it with [`crate::design::observer::observer_gain`] and check the loop with
/// [`crate::separation`]. Requested poles outside the stable region are allowed and
/// warned.
///
/// # Errors
/// As [`place`]: bad poles, options, or an uncontrollable mode that is not requested.
///
/// # Examples
/// ```
/// use luenberger::{state_feedback, Complex, DiscreteStateSpace, StateSpace, PlaceOptions};
/// use nalgebra::dmatrix;
/// // Discrete double integrator (Ts = 1), poles 0.78 ± 0.18j: MATLAB gives K = [0.0808, 0.3996].
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 1.0; 0.0, 1.0], dmatrix![0.5; 1.0], dmatrix![1.0, 0.0], None, 1.0)?;
/// let p = [Complex::new(0.78, 0.18), Complex::new(0.78, -0.18)];
/// let d = state_feedback(&StateSpace::Discrete(sys), &p, &PlaceOptions::default())?;
/// assert!((d.gain[(0, 0)] - 0.0808).abs() < 1e-12 && (d.gain[(0, 1)] - 0.3996).abs() < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// See [`crate::place`].
pub fn state_feedback(
    model: &StateSpace,
    poles: &[Complex<f64>],
    options: &PlaceOptions,
) -> Result<StateFeedbackDesign> {
    let (gain, mut report) = place(model.a(), model.b(), poles, options)?;
    let domain = domain_of(model);
    let unstable: Vec<Complex<f64>> = poles.iter().copied().filter(|p| !domain.is_stable(*p)).collect();
    if !unstable.is_empty() {
        report.warn(PlacementWarning::UnstableControllerPoles { domain, poles: unstable });
    }
    Ok(StateFeedbackDesign { gain, model: model.clone(), report })
}
