//! The one checked conversion from design results (dynamic `f64` matrices) into the fixed-size
//! types of the `no_std` runtime crate `luenberger-runtime`.
//!
//! Sizes are const generics on the runtime side and run-time values on the design side: every
//! conversion compares them and returns [`Error::Shape`] on a mismatch, never panics. Products the
//! runtime precomputes (`Ad − L C`, `Bd − L D`, …) are formed in `f64` and rounded once to the
//! target type, so an `f32` observer is as accurate as `f32` storage allows.
//!
//! Conventions: observer error dynamics `Ad − L C` (predictor) or `(I − M C) Ad` (current);
//! state feedback `u = u0 − K (x̂ − x0)` (closed loop `Ad − Bd K`); the operating point of the
//! design's model is carried into the runtime, which subtracts `u0`, `y0` and adds `x0`.

use crate::design::{Model, ObserverDesign, ObserverForm, StateFeedbackDesign};
use crate::error::{Error, Result};
use crate::state_space::DiscreteStateSpace;
use crate::validate;
use luenberger_runtime::{
    Form, InputLimits, LinearModel, Observer, ObserverController, OperatingPoint, Scalar,
};
use nalgebra::{DMatrix, DVector};

/// The runtime observer for `design`, in scalar type `T` with `NX` states, `NU` inputs and `NY`
/// outputs.
///
/// When to use: to deploy a designed observer into a real-time loop (the runtime type is
/// `no_std`, allocation-free and fixed-size). The runtime starts at the operating point's state.
///
/// # Errors
/// [`Error::InvalidArgument`] for a continuous-time model (discretize first);
/// [`Error::Shape`] when `NX`, `NU`, `NY` differ from the design's sizes (or the gain is not
/// NX x NY); [`Error::Runtime`] for a non-finite gain entry.
///
/// # Examples
/// ```
/// use luenberger::{deploy, DiscreteStateSpace, Model, ObserverDesign, ObserverForm, PlacementMethod, PlacementReport};
/// use nalgebra::dmatrix;
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// let report = PlacementReport {
///     requested: vec![], achieved: vec![], max_relative_pole_error: 0.0, eigenvector_condition: 1.0,
///     gain_norm: 0.0, iterations: 0, method: PlacementMethod::Ackermann, warnings: vec![],
/// };
/// let design = ObserverDesign { gain: dmatrix![2.0; 10.0], form: ObserverForm::Predictor, model: Model::Discrete(sys), report };
/// let mut obs = deploy::observer::<f32, 2, 1, 1>(&design)?;
/// obs.update(&[1.0], &[0.0]);
/// assert_eq!(obs.estimate(), [2.0, 10.0]);
/// // Sizes that do not match the design are an error, not a panic.
/// assert!(deploy::observer::<f64, 3, 1, 1>(&design).is_err());
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// The design/runtime split follows Drake's `SteadyStateKalmanFilter` (design) and
/// `LuenbergerObserver` (runtime).
pub fn observer<T: Scalar, const NX: usize, const NU: usize, const NY: usize>(
    design: &ObserverDesign,
) -> Result<Observer<T, NX, NU, NY>> {
    let sys = discrete(&design.model)?;
    let model = linear_model::<NX, NU, NY>(sys)?;
    let gain = array::<NX, NY>("observer gain", &design.gain)?;
    let op = operating_point::<NX, NU, NY>(sys)?;
    let form = match design.form {
        ObserverForm::Predictor => Form::Predictor,
        ObserverForm::Current => Form::Current,
    };
    let obs = Observer::<f64, NX, NU, NY>::try_new(form, &model, &gain, &op).map_err(Error::Runtime)?;
    Ok(obs.cast::<T>())
}

/// The runtime observer-based controller `u = u0 − K (x̂ − x0)` for an observer design and a
/// state-feedback design on the same discrete model, with optional saturation bounds (raw units).
///
/// # Errors
/// As [`observer`]; also [`Error::Shape`] when the feedback gain is not NU x NX,
/// [`Error::InvalidArgument`] when the two designs' models differ in sizes or sample time, and
/// [`Error::Runtime`] for NaN bounds or `lower > upper`.
pub fn observer_controller<T: Scalar, const NX: usize, const NU: usize, const NY: usize>(
    observer_design: &ObserverDesign,
    feedback: &StateFeedbackDesign,
    limits: Option<&InputLimits<T, NU>>,
) -> Result<ObserverController<T, NX, NU, NY>> {
    let obs_sys = discrete(&observer_design.model)?;
    let fb_sys = discrete(&feedback.model)?;
    let same_sizes = (obs_sys.states(), obs_sys.inputs()) == (fb_sys.states(), fb_sys.inputs());
    // Sample times come from the same configuration; a relative 1e-12 only forgives printing.
    let same_ts = (obs_sys.ts() - fb_sys.ts()).abs() <= 1e-12 * obs_sys.ts();
    if !same_sizes || !same_ts {
        return Err(Error::InvalidArgument {
            what: "feedback design model",
            value: format!("{} states, {} inputs, ts = {}", fb_sys.states(), fb_sys.inputs(), fb_sys.ts()),
            reason: format!(
                "must match the observer design's model ({} states, {} inputs, ts = {})",
                obs_sys.states(),
                obs_sys.inputs(),
                obs_sys.ts()
            ),
        });
    }
    let obs = observer::<f64, NX, NU, NY>(observer_design)?;
    let k = array::<NU, NX>("state-feedback gain K", &feedback.gain)?;
    let limits64 = match limits {
        Some(l) => InputLimits { lower: l.lower.map(Scalar::to_f64), upper: l.upper.map(Scalar::to_f64) },
        None => InputLimits::none(),
    };
    let ctl = ObserverController::<f64, NX, NU, NY>::try_new(obs, &k, &limits64).map_err(Error::Runtime)?;
    Ok(ctl.cast::<T>())
}

pub(crate) fn discrete(model: &Model) -> Result<&DiscreteStateSpace> {
    match model {
        Model::Discrete(s) => Ok(s),
        Model::Continuous(_) => Err(Error::InvalidArgument {
            what: "model",
            value: "continuous-time".to_string(),
            reason: "the runtime runs discrete-time models; discretize the model first".to_string(),
        }),
    }
}

/// A row-major fixed-size copy of `m`, or [`Error::Shape`].
pub(crate) fn array<const R: usize, const C: usize>(
    what: &'static str,
    m: &DMatrix<f64>,
) -> Result<[[f64; C]; R]> {
    validate::dims(what, m, Some(R), Some(C), "the runtime type's size")?;
    Ok(core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)])))
}

pub(crate) fn vector<const N: usize>(what: &'static str, v: &DVector<f64>) -> Result<[f64; N]> {
    if v.len() != N {
        return Err(Error::Shape {
            what,
            expected: format!("{N}x1 (the runtime type's size)"),
            actual_rows: v.len(),
            actual_cols: 1,
        });
    }
    Ok(core::array::from_fn(|i| v[i]))
}

fn linear_model<const NX: usize, const NU: usize, const NY: usize>(
    sys: &DiscreteStateSpace,
) -> Result<LinearModel<f64, NX, NU, NY>> {
    Ok(LinearModel {
        a: array::<NX, NX>("A", sys.a())?,
        b: array::<NX, NU>("B", sys.b())?,
        c: array::<NY, NX>("C", sys.c())?,
        d: array::<NY, NU>("D", sys.d())?,
    })
}

pub(crate) fn operating_point<const NX: usize, const NU: usize, const NY: usize>(
    sys: &DiscreteStateSpace,
) -> Result<OperatingPoint<f64, NX, NU, NY>> {
    match sys.operating_point() {
        Some(op) => Ok(OperatingPoint {
            x: vector::<NX>("operating point x0", &op.x)?,
            u: vector::<NU>("operating point u0", &op.u)?,
            y: vector::<NY>("operating point y0", &op.y)?,
            drift: vector::<NX>("operating point drift", &op.drift)?,
        }),
        None => Ok(OperatingPoint::origin()),
    }
}

/// The runtime reduced-order observer for `design` (`C = [I 0]`, `D = 0`), in scalar type `T` with
/// `NX` states, `NU` inputs, `NY` measured and `NZ = NX − NY` estimated states. The products of the
/// Gopinath form are formed in `f64` and rounded once to `T`.
///
/// # Errors
/// [`Error::InvalidArgument`] for a continuous-time model or a model without `C = [I 0]`, `D = 0`;
/// [`Error::Shape`] when the sizes differ from the design's; [`Error::Runtime`] for a non-finite
/// gain entry or `NX ≠ NY + NZ`.
///
/// # Examples
/// ```
/// use luenberger::{deploy, reduced_order_observer, Complex, DiscreteStateSpace, Model, PlaceOptions};
/// use nalgebra::dmatrix;
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// let d = reduced_order_observer(&Model::Discrete(sys), &[Complex::new(0.0, 0.0)], &PlaceOptions::default())?;
/// let mut obs = deploy::reduced_observer::<f64, 2, 1, 1, 1>(&d)?;
/// // Constant velocity 2: deadbeat, exact after one step.
/// for k in 0..3 {
///     obs.update(&[0.2 * k as f64], &[0.0]);
/// }
/// obs.correct(&[0.6]);
/// assert!((obs.estimate()[1] - 2.0).abs() < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn reduced_observer<T: Scalar, const NX: usize, const NU: usize, const NY: usize, const NZ: usize>(
    design: &crate::reduced_order::ReducedObserverDesign,
) -> Result<luenberger_runtime::ReducedObserver<T, NX, NU, NY, NZ>> {
    let sys = discrete(&design.model)?;
    crate::reduced_order::measured_states(&design.model)?;
    let a = array::<NX, NX>("A", sys.a())?;
    let b = array::<NX, NU>("B", sys.b())?;
    // C = [I 0] with NY rows is checked through its shape.
    validate::dims("C", sys.c(), Some(NY), Some(NX), "the runtime type's size")?;
    let g = array::<NZ, NY>("reduced observer gain", &design.gain)?;
    let op = operating_point::<NX, NU, NY>(sys)?;
    let obs = luenberger_runtime::ReducedObserver::<f64, NX, NU, NY, NZ>::try_new(&a, &b, &g, &op)
        .map_err(Error::Runtime)?;
    Ok(obs.cast::<T>())
}
