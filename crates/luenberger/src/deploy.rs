//! The checked conversions from design results (dynamic `f64` matrices) into the types of the
//! `no_std` runtime crate `luenberger-runtime`: the fixed-size ones ([`observer`],
//! [`observer_controller`], [`reduced_observer`]) and the run-time-sized ones ([`dyn_observer`],
//! [`dyn_observer_controller`]), which run the same step, bit for bit.
//!
//! Sizes are const generics on the fixed-size runtime side and run-time values on the design side:
//! every conversion compares them and returns [`Error::Shape`] on a mismatch, never panics. Products the
//! runtime precomputes (`Ad − L C`, `Bd − L D`, …) are formed in `f64` and rounded once to the
//! target type, so an `f32` observer is as accurate as `f32` storage allows.
//!
//! Conventions: observer error dynamics `Ad − L C` (predictor) or `(I − M C) Ad` (current);
//! state feedback `u = u0 − K (x̂ − x0)` (closed loop `Ad − Bd K`); the operating point of the
//! design's model is carried into the runtime, which subtracts `u0`, `y0` and adds `x0`.
//!
//! Every observer built here carries the re-initialisation matrix `R = C⁺` (Moore–Penrose
//! pseudo-inverse of `C`, see [`reinit_matrix`]) of the runtime's fault policy, so
//! `reinitialize(y)` sets `x̂ − x0 = C⁺ (y − y0)`: for `C = [I 0]` the positions are set and the
//! velocities zeroed.

use crate::design::{ObserverDesign, ObserverForm, StateFeedbackDesign};
use crate::error::{Error, Result};
use crate::model::DiscreteStateSpace;
use crate::model::StateSpace;
use crate::validate;
use luenberger_runtime::{
    DynInputLimits, DynModel, DynObserver, DynObserverController, DynOperatingPoint, InputLimits,
    LinearModel, Observer, ObserverController, OperatingPoint, Scalar,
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
/// use luenberger::{deploy, DiscreteStateSpace, StateSpace, ObserverDesign, ObserverForm, PlacementMethod, PlacementReport};
/// use nalgebra::dmatrix;
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// let report = PlacementReport {
///     requested: vec![], achieved: vec![], max_relative_pole_error: 0.0, eigenvector_condition: 1.0,
///     gain_norm: 0.0, iterations: 0, method: PlacementMethod::Ackermann,
///     status: luenberger::PlacementStatus::Converged, warnings: vec![],
/// };
/// let design = ObserverDesign { gain: dmatrix![2.0; 10.0], form: ObserverForm::Predictor, model: StateSpace::Discrete(sys), report };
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
        ObserverForm::Predictor => luenberger_runtime::ObserverForm::Predictor,
        ObserverForm::Current => luenberger_runtime::ObserverForm::Current,
    };
    let r = array::<NX, NY>("re-initialisation matrix C⁺", &reinit_matrix(sys.c())?)?;
    let obs = Observer::<f64, NX, NU, NY>::try_new(form, &model, &gain, &op)
        .and_then(|o| o.with_reinit(&r))
        .map_err(Error::Runtime)?;
    Ok(obs.cast::<T>())
}

/// Bound on the iterations of the SVD behind [`reinit_matrix`]; reaching it is
/// [`Error::NoConvergence`].
pub const PINV_SVD_MAX_ITERATIONS: usize = 1000;

/// The runtime's re-initialisation matrix `R = C⁺`, the Moore–Penrose pseudo-inverse of `C`
/// (NY x NX gives NX x NY), from nalgebra's SVD. Singular values below
/// `max(NY, NX) · ε · σ_max` count as zero (the usual rank tolerance, as MATLAB's `pinv`).
///
/// When to use: the conversions here call it; call it yourself to give `with_reinit` of a
/// runtime observer built by hand.
///
/// # Errors
/// [`Error::NonFinite`] for a NaN or infinite entry of `C` (checked before the SVD);
/// [`Error::NoConvergence`] when the SVD does not converge within [`PINV_SVD_MAX_ITERATIONS`].
///
/// # Examples
/// ```
/// use nalgebra::dmatrix;
/// let r = luenberger::deploy::reinit_matrix(&dmatrix![1.0, 0.0, 0.0, 0.0; 0.0, 1.0, 0.0, 0.0])?;
/// assert!((r - dmatrix![1.0, 0.0; 0.0, 1.0; 0.0, 0.0; 0.0, 0.0]).amax() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn reinit_matrix(c: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    validate::finite("C", c)?;
    let (rows, cols) = c.shape();
    if rows == 0 || cols == 0 {
        return Ok(DMatrix::zeros(cols, rows));
    }
    let svd =
        c.clone().try_svd(true, true, f64::EPSILON, PINV_SVD_MAX_ITERATIONS).ok_or(Error::NoConvergence {
            algorithm: "SVD of C (pseudo-inverse for re-initialisation)",
            iterations: PINV_SVD_MAX_ITERATIONS,
        })?;
    let sigma_max = svd.singular_values.max();
    let tol = rows.max(cols) as f64 * f64::EPSILON * sigma_max;
    // U and V were requested, so the pseudo-inverse cannot fail; report it as an internal error
    // rather than unwrap.
    svd.pseudo_inverse(tol).map_err(|_| Error::NoConvergence {
        algorithm: "pseudo-inverse of C (internal: SVD without U or V)",
        iterations: 0,
    })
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
    same_models(discrete(&observer_design.model)?, discrete(&feedback.model)?)?;
    let obs = observer::<f64, NX, NU, NY>(observer_design)?;
    let k = array::<NU, NX>("state-feedback gain K", &feedback.gain)?;
    let limits64 = match limits {
        Some(l) => InputLimits { lower: l.lower.map(Scalar::to_f64), upper: l.upper.map(Scalar::to_f64) },
        None => InputLimits::none(),
    };
    let ctl = ObserverController::<f64, NX, NU, NY>::try_new(obs, &k, &limits64).map_err(Error::Runtime)?;
    Ok(ctl.cast::<T>())
}

/// Relative tolerance on the sample times of an observer and a feedback design deployed together:
/// they come from the same configuration, so this only forgives printing and parsing.
pub const SAMPLE_TIME_MATCH_RTOL: f64 = 1e-12;

/// The observer's and the feedback's models agree in sizes and sample time.
fn same_models(obs_sys: &DiscreteStateSpace, fb_sys: &DiscreteStateSpace) -> Result<()> {
    let same_sizes = (obs_sys.states(), obs_sys.inputs()) == (fb_sys.states(), fb_sys.inputs());
    let same_ts = (obs_sys.ts() - fb_sys.ts()).abs() <= SAMPLE_TIME_MATCH_RTOL * obs_sys.ts();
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
    Ok(())
}

pub(crate) fn discrete(model: &StateSpace) -> Result<&DiscreteStateSpace> {
    match model {
        StateSpace::Discrete(s) => Ok(s),
        StateSpace::Continuous(_) => Err(Error::InvalidArgument {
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
/// use luenberger::{deploy, reduced_order_observer, Complex, DiscreteStateSpace, StateSpace, PlaceOptions};
/// use nalgebra::dmatrix;
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// let d = reduced_order_observer(&StateSpace::Discrete(sys), &[Complex::new(0.0, 0.0)], &PlaceOptions::default())?;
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
    design: &crate::design::reduced_order::ReducedObserverDesign,
) -> Result<luenberger_runtime::ReducedObserver<T, NX, NU, NY, NZ>> {
    let sys = discrete(&design.model)?;
    crate::design::reduced_order::measured_states(&design.model)?;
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

/// Flat row-major copy of a matrix (the run-time-sized runtime's input layout).
fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            out.push(m[(i, j)]);
        }
    }
    out
}

/// The run-time-sized runtime observer for `design`, in scalar type `T`: the same observer as
/// [`observer`] (same arithmetic bit for bit, same fault policy, `R = C⁺` for re-initialisation)
/// with sizes taken from the design. It allocates once, here, and never in its step.
///
/// When to use: sizes not known at compile time (simulation, Python, tools reading design files).
/// In an embedded loop prefer the fixed-size [`observer`].
///
/// # Errors
/// [`Error::InvalidArgument`] for a continuous-time model (discretize first);
/// [`Error::Shape`] when the gain is not states x outputs; [`Error::Runtime`] for a non-finite
/// entry or storage that cannot be allocated; as [`reinit_matrix`].
///
/// # Examples
/// ```
/// use luenberger::{deploy, DiscreteStateSpace, StateSpace, ObserverDesign, ObserverForm, PlacementMethod, PlacementReport};
/// use nalgebra::dmatrix;
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// let report = PlacementReport {
///     requested: vec![], achieved: vec![], max_relative_pole_error: 0.0, eigenvector_condition: 1.0,
///     gain_norm: 0.0, iterations: 0, method: PlacementMethod::Ackermann,
///     status: luenberger::PlacementStatus::Converged, warnings: vec![],
/// };
/// let design = ObserverDesign { gain: dmatrix![2.0; 10.0], form: ObserverForm::Predictor, model: StateSpace::Discrete(sys), report };
/// let mut obs = deploy::dyn_observer::<f64>(&design)?;
/// obs.update(&[1.0], &[0.0]);
/// assert_eq!(obs.estimate(), &[2.0, 10.0]);
/// // A wrong length is a status, not a panic.
/// assert!(!obs.update(&[1.0, 2.0], &[0.0]).is_accepted());
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn dyn_observer<T: Scalar>(design: &ObserverDesign) -> Result<DynObserver<T>> {
    let sys = discrete(&design.model)?;
    let (nx, nu, ny) = (sys.states(), sys.inputs(), sys.c().nrows());
    validate::dims("observer gain", &design.gain, Some(nx), Some(ny), "states x outputs of the model")?;
    let (a, b, c, d) = (row_major(sys.a()), row_major(sys.b()), row_major(sys.c()), row_major(sys.d()));
    let gain = row_major(&design.gain);
    let r = row_major(&reinit_matrix(sys.c())?);
    let model = DynModel { nx, nu, ny, a: &a, b: &b, c: &c, d: &d };
    let form = match design.form {
        ObserverForm::Predictor => luenberger_runtime::ObserverForm::Predictor,
        ObserverForm::Current => luenberger_runtime::ObserverForm::Current,
    };
    let op = sys.operating_point().map(|op| {
        (
            op.x.as_slice().to_vec(),
            op.u.as_slice().to_vec(),
            op.y.as_slice().to_vec(),
            op.drift.as_slice().to_vec(),
        )
    });
    let op_view = op.as_ref().map(|(x, u, y, drift)| DynOperatingPoint { x, u, y, drift });
    let obs = DynObserver::<f64>::try_new(form, &model, &gain, op_view.as_ref())
        .and_then(|o| o.with_reinit(&r))
        .map_err(Error::Runtime)?;
    Ok(obs.cast::<T>())
}

/// The run-time-sized observer-based controller `u = u0 − K (x̂ − x0)` for a state-feedback
/// design and an observer design on the same discrete model, with optional saturation bounds (raw
/// units, one per input): the run-time-sized twin of [`observer_controller`] (note the argument
/// order: controller first).
///
/// # Errors
/// As [`dyn_observer`]; [`Error::InvalidArgument`] when the two designs' models differ in sizes
/// or sample time; [`Error::Shape`] when the feedback gain is not inputs x states;
/// [`Error::Runtime`] for bounds of the wrong length, NaN bounds or `lower > upper`.
///
/// # Examples
/// ```
/// use luenberger::{deploy, DiscreteStateSpace, StateSpace, ObserverDesign, ObserverForm, PlacementMethod, PlacementReport, StateFeedbackDesign};
/// use luenberger_runtime::DynInputLimits;
/// use nalgebra::dmatrix;
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// let report = PlacementReport {
///     requested: vec![], achieved: vec![], max_relative_pole_error: 0.0, eigenvector_condition: 1.0,
///     gain_norm: 0.0, iterations: 0, method: PlacementMethod::Ackermann,
///     status: luenberger::PlacementStatus::Converged, warnings: vec![],
/// };
/// let observer = ObserverDesign { gain: dmatrix![1.0; 5.0], form: ObserverForm::Predictor, model: StateSpace::Discrete(sys.clone()), report: report.clone() };
/// let controller = StateFeedbackDesign { gain: dmatrix![10.0, 4.0], model: StateSpace::Discrete(sys), report };
/// let limits = DynInputLimits { lower: &[-1.0], upper: &[1.0] };
/// let mut ctl = deploy::dyn_observer_controller::<f64>(&controller, &observer, Some(&limits))?;
/// ctl.observer_mut().reset(&[1.0, 0.0]).unwrap();
/// let out = ctl.step(&[1.0]);
/// assert_eq!((out.u, out.saturated), (&[-1.0][..], &[true][..])); // −10 clipped
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn dyn_observer_controller<T: Scalar>(
    controller: &StateFeedbackDesign,
    observer: &ObserverDesign,
    limits: Option<&DynInputLimits<'_, T>>,
) -> Result<DynObserverController<T>> {
    let obs_sys = discrete(&observer.model)?;
    same_models(obs_sys, discrete(&controller.model)?)?;
    let (nx, nu) = (obs_sys.states(), obs_sys.inputs());
    validate::dims(
        "state-feedback gain K",
        &controller.gain,
        Some(nu),
        Some(nx),
        "inputs x states of the model",
    )?;
    let obs = dyn_observer::<f64>(observer)?;
    let k = row_major(&controller.gain);
    let bounds = limits.map(|l| (cast_f64(l.lower), cast_f64(l.upper)));
    let limits64 =
        bounds.as_ref().map(|(lower, upper)| DynInputLimits { lower: &lower[..], upper: &upper[..] });
    let ctl = DynObserverController::<f64>::try_new(obs, &k, limits64.as_ref()).map_err(Error::Runtime)?;
    Ok(ctl.cast::<T>())
}

fn cast_f64<T: Scalar>(v: &[T]) -> Vec<f64> {
    v.iter().map(|x| x.to_f64()).collect()
}
