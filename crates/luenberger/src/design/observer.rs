//! Observer gains by duality, in the predictor and current forms, for continuous and discrete
//! models, plus the lesson's pole-selection helpers.
//!
//! Conventions: the observer error dynamics are `A − L C` (continuous, and discrete predictor
//! form `x̂[k+1] = Ad x̂[k] + Bd u[k] + L (y[k] − C x̂[k] − D u[k])`). The current (filter) form
//! `x̄ = Ad x̂[k−1] + Bd u[k−1]`, `x̂[k] = x̄ + M (y[k] − C x̄ − D u[k])` has error dynamics
//! `(I − M C) Ad`, whose poles are placed on the pair `(Ad, C Ad)`.
//!
//! Duality: `eig(A − L C) = eig(Aᵀ − Cᵀ Lᵀ)`, so `L = Kᵀ` where `K` places `(Aᵀ, Cᵀ)`
//! (D. G. Luenberger, "Observers for multivariable systems", IEEE TAC 11(2), 1966).

use crate::design::pole_placement::{place, PlaceOptions, PlacementWarning};
use crate::design::{ObserverDesign, ObserverForm};
use crate::error::{Error, Result};
use crate::model::StateSpace;
use crate::model::TimeDomain;
use nalgebra::{Complex, DMatrix};

/// Designs an observer gain whose error dynamics have the requested poles.
///
/// * `ObserverForm::Predictor`: `L` with `eig(A − L C) = poles` (continuous or discrete).
/// * `ObserverForm::Current` (discrete only): `M` with `eig((I − M C) Ad) = poles`.
///
/// When to use: the deterministic observer of the lesson; pick poles faster than the controller's
/// (see [`faster_poles`]) or all at zero for a deadbeat discrete observer ([`deadbeat_observer`]).
/// Unstable requested poles are allowed and warned in the report. The placement method and
/// tolerances come from `options` (see [`crate::design::pole_placement::place`]).
///
/// # Errors
/// * [`Error::InvalidArgument`] for the current form on a continuous model;
/// * [`Error::UnobservableMode`] when a mode the output cannot see is not among the poles;
/// * everything [`place`] returns for bad poles or options.
///
/// # Examples
/// ```
/// use luenberger::{observer_gain, Complex, ContinuousStateSpace, StateSpace, ObserverForm, PlaceOptions};
/// use nalgebra::dmatrix;
/// // ControlSystems.jl test: double integrator, observer poles at -2, -2 gives L = [4; 4].
/// let sys = ContinuousStateSpace::new(dmatrix![0.0, 1.0; 0.0, 0.0], dmatrix![0.0; 1.0], dmatrix![1.0, 0.0], None)?;
/// let p = [Complex::new(-2.0, 0.0); 2];
/// let obs = observer_gain(&StateSpace::Continuous(sys), &p, ObserverForm::Predictor, &PlaceOptions::default())?;
/// assert!((obs.gain[(0, 0)] - 4.0).abs() < 1e-9 && (obs.gain[(1, 0)] - 4.0).abs() < 1e-9);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// Luenberger (1966, 1971); Franklin, Powell & Workman, *Digital Control of Dynamic Systems*
/// (current estimator).
pub fn observer_gain(
    model: &StateSpace,
    poles: &[Complex<f64>],
    form: ObserverForm,
    options: &PlaceOptions,
) -> Result<ObserverDesign> {
    let a = model.a();
    let c = model.c();
    let pair_c: DMatrix<f64> = match (form, model.is_discrete()) {
        (ObserverForm::Predictor, _) => c.clone(),
        (ObserverForm::Current, true) => c * a,
        (ObserverForm::Current, false) => {
            return Err(Error::InvalidArgument {
                what: "form",
                value: "current".to_string(),
                reason: "the current (filter) form exists for discrete models only".to_string(),
            })
        }
    };
    if c.iter().all(|&x| x == 0.0) {
        // Said here in the observer's terms; the dual placement would talk about rank(B) = 0.
        return Err(Error::InvalidArgument {
            what: "C",
            value: "0".to_string(),
            reason:
                "the output matrix is zero: the output sees no mode, so no observer gain can move any pole"
                    .to_string(),
        });
    }
    let (k, mut report) = place(&a.transpose(), &pair_c.transpose(), poles, options).map_err(dual_error)?;
    let domain = domain_of(model);
    // The error dynamics as computed (not as requested): warn when they are not stable.
    let unstable_achieved: Vec<Complex<f64>> =
        report.achieved.iter().copied().filter(|p| !domain.is_stable(*p)).collect();
    if !unstable_achieved.is_empty() && poles.iter().all(|p| domain.is_stable(*p)) {
        report.warn(PlacementWarning::UnstableErrorDynamics { form, poles: unstable_achieved });
    }
    let unstable: Vec<Complex<f64>> = poles.iter().copied().filter(|p| !domain.is_stable(*p)).collect();
    if !unstable.is_empty() {
        report.warn(PlacementWarning::UnstableObserverPoles { domain, poles: unstable });
    }
    Ok(ObserverDesign { gain: k.transpose(), form, model: model.clone(), report })
}

fn dual_error(e: Error) -> Error {
    match e {
        Error::UncontrollableMode { mode, sigma_min } => Error::UnobservableMode { mode, sigma_min },
        other => other,
    }
}

/// The time domain of a model.
pub fn domain_of(model: &StateSpace) -> TimeDomain {
    if model.is_discrete() {
        TimeDomain::Discrete
    } else {
        TimeDomain::Continuous
    }
}

/// Poles `factor` times faster than `poles`, mapped correctly in each domain: `s → N·s`
/// (continuous), `z → z^N` (discrete; `|z|^N e^{i N arg z}`, so a discrete pole keeps its
/// damping ratio and its time constant shrinks by `N`).
///
/// When to use: the lesson's rule of thumb, observer poles 2–10 times faster than the controller.
///
/// # Errors
/// [`Error::InvalidArgument`] unless `factor` is finite and positive, or when a discrete
/// negative-real pole would map to an unpaired complex value (non-integer `factor`);
/// [`Error::NonFinitePole`] for NaN/inf poles; [`Error::Overflow`] when a mapped pole is beyond the
/// range of `f64` (`faster_poles([-10], 1e308)`).
///
/// # Examples
/// ```
/// use luenberger::{faster_poles, Complex, TimeDomain};
/// let z = faster_poles(&[Complex::new(0.9, 0.0)], 2.0, TimeDomain::Discrete)?;
/// assert!((z[0].re - 0.81).abs() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn faster_poles(poles: &[Complex<f64>], factor: f64, domain: TimeDomain) -> Result<Vec<Complex<f64>>> {
    crate::validate::finite_poles(poles)?;
    if !(factor.is_finite() && factor > 0.0) {
        return Err(Error::InvalidArgument {
            what: "factor",
            value: factor.to_string(),
            reason: "must be positive and finite".to_string(),
        });
    }
    let out: Vec<Complex<f64>> = poles
        .iter()
        .map(|&p| match domain {
            TimeDomain::Continuous => Ok(p * factor),
            TimeDomain::Discrete => {
                if p.im == 0.0 && p.re < 0.0 && factor.fract() != 0.0 {
                    return Err(Error::InvalidArgument {
                        what: "factor",
                        value: factor.to_string(),
                        reason: format!("z^N of the negative real pole {} needs an integer N", p.re),
                    });
                }
                if p.im == 0.0 {
                    // Keep real poles exactly real: (−r)^N = (−1)^N r^N for integer N.
                    let mag = p.re.abs().powf(factor);
                    let odd = p.re < 0.0 && (factor as i64) % 2 != 0;
                    return Ok(Complex::new(if odd { -mag } else { mag }, 0.0));
                }
                Ok(Complex::from_polar(p.norm().powf(factor), p.arg() * factor))
            }
        })
        .collect::<Result<_>>()?;
    if out.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(Error::Overflow { what: "the faster poles (pole times factor, or z^factor)" });
    }
    Ok(out)
}

/// A deadbeat discrete observer: all error-dynamics poles at zero, so the error vanishes in at
/// most n steps (predictor form: `(Ad − L C)ⁿ = 0`; current form: `((I − M C) Ad)ⁿ = 0`).
///
/// The pole at zero has multiplicity n, above rank(C) in general, so `Auto` resolves to the Schur
/// method; the result is a nilpotent (Jordan) error matrix whose computed eigenvalues scatter
/// around zero by `eps^(1/n)` — check `(Ad − L C)ⁿ ≈ 0`, not the eigenvalues.
///
/// # Errors
/// [`Error::InvalidArgument`] for a continuous model; otherwise as [`observer_gain`].
pub fn deadbeat_observer(
    model: &StateSpace,
    form: ObserverForm,
    options: &PlaceOptions,
) -> Result<ObserverDesign> {
    if !model.is_discrete() {
        return Err(Error::InvalidArgument {
            what: "model",
            value: "continuous".to_string(),
            reason: "deadbeat observers are discrete-time".to_string(),
        });
    }
    let n = model.a().nrows();
    observer_gain(model, &vec![Complex::new(0.0, 0.0); n], form, options)
}

/// The observer's error-dynamics matrix: `A − L C` (predictor) or `(I − M C) Ad` (current).
pub fn error_dynamics(design: &ObserverDesign) -> DMatrix<f64> {
    let a = design.model.a();
    let c = design.model.c();
    match design.form {
        ObserverForm::Predictor => a - &design.gain * c,
        ObserverForm::Current => {
            let n = a.nrows();
            (DMatrix::identity(n, n) - &design.gain * c) * a
        }
    }
}
