//! Placement from Python: state feedback, observer gains, the reduced-order observer and the
//! faster-poles rule. Arrays come in as numpy arrays and results go out as the typed classes of
//! [`crate::results`]; nothing is serialized on the way.

use crate::results::{complex_array, PlacementResult, ReducedObserverResult};
use crate::{err, LuenbergerError};
// Layout-dependent paths (issue #11): `luenberger::design::{...}` after the move to stage folders.
use luenberger::design::{PartialPlacement, PlaceOptions};
use luenberger::reduced_order_observer;
use luenberger::{
    Complex, ContinuousStateSpace, DMatrix, DiscreteStateSpace, ObserverForm, StateSpace, TimeDomain,
};
use numpy::{Complex64, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;

/// A float64 matrix argument. Taken as the array itself and copied element by element (any
/// memory layout) without numpy's borrow tracking, which costs about as much as a small
/// placement's conversion: the array is only read, and only while the GIL is held.
pub(crate) type In2<'py> = Bound<'py, PyArray2<f64>>;
type Poles<'py> = Bound<'py, PyArray1<Complex64>>;

/// The matrix of an [`In2`] argument: one copy, straight from numpy's memory (any strides).
pub(crate) fn dmat(a: &In2<'_>) -> DMatrix<f64> {
    // SAFETY: the view is only read, and only here, while the GIL is held; nothing in this call
    // writes to a numpy array (arguments that alias each other are only read too).
    let v = unsafe { a.as_array() };
    DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)])
}

fn poles(p: &Poles<'_>) -> Vec<Complex<f64>> {
    // SAFETY: as in `dmat`.
    unsafe { p.as_array() }.iter().map(|z| Complex::new(z.re, z.im)).collect()
}

fn format_poles(p: &[Complex<f64>]) -> String {
    let items: Vec<String> = p
        .iter()
        .map(|z| if z.im == 0.0 { format!("{}", z.re) } else { format!("{}{:+}j", z.re, z.im) })
        .collect();
    format!("[{}]", items.join(", "))
}

/// The guard for a forgotten `dt`: without `dt` a design is continuous, and poles that all lie
/// inside the unit circle while some have `Re >= 0` (unstable as continuous poles, stable as
/// discrete ones) are almost surely discrete poles. Such a call is refused with a message naming
/// both ways out, instead of designing a continuous observer and warning about "unstable" poles.
/// `dt_given` is true when the caller passed `dt` explicitly (`dt=None` included).
pub(crate) fn check_forgotten_dt(p: &[Complex<f64>], dt: Option<f64>, dt_given: bool) -> PyResult<()> {
    if dt_given || dt.is_some() || p.is_empty() {
        return Ok(());
    }
    let inside = p.iter().all(|z| z.norm() < 1.0);
    let unstable_if_continuous = p.iter().filter(|z| z.re >= 0.0).count();
    if inside && unstable_if_continuous > 0 {
        return Err(LuenbergerError::new_err(format!(
            "dt is missing, so this is a continuous-time design, but the poles {} all lie inside the unit circle and \
             {unstable_if_continuous} of them would be unstable in continuous time (Re >= 0): they look like discrete poles. \
             Pass dt=<sample time in seconds> for a discrete model (or design on the StateSpace that c2d returns, which \
             carries dt), or pass dt=None to design in continuous time on purpose",
            format_poles(p)
        )));
    }
    Ok(())
}

fn place_options(
    method: &str,
    maxiter: Option<usize>,
    rtol: Option<f64>,
    alpha: Option<f64>,
    discrete: bool,
) -> PyResult<PlaceOptions> {
    let method: luenberger::PlacementMethod = method.parse().map_err(err)?;
    let mut opts = PlaceOptions::with_method(method);
    if let Some(it) = maxiter {
        opts.max_iterations = it;
    }
    if let Some(r) = rtol {
        opts.relative_tolerance = r;
    }
    if let Some(alpha) = alpha {
        let domain = if discrete { TimeDomain::Discrete } else { TimeDomain::Continuous };
        opts.partial = Some(PartialPlacement { domain, alpha });
    }
    Ok(opts)
}

/// A model for a design on the pair (A, B) or (A, C): the missing matrix is a zero column/row,
/// which neither the gain nor the report depends on.
fn design_model(
    a: DMatrix<f64>,
    b: Option<DMatrix<f64>>,
    c: Option<DMatrix<f64>>,
    dt: Option<f64>,
) -> luenberger::Result<StateSpace> {
    let n = a.nrows();
    let b = b.unwrap_or_else(|| DMatrix::zeros(n, 1));
    let c = c.unwrap_or_else(|| DMatrix::zeros(1, a.ncols()));
    Ok(match dt {
        None => StateSpace::Continuous(ContinuousStateSpace::new(a, b, c, None)?),
        Some(ts) => StateSpace::Discrete(DiscreteStateSpace::new(a, b, c, None, ts)?),
    })
}

/// State feedback K with eig(A − B K) = poles, on a continuous model or a discrete one (`dt`).
#[pyfunction]
#[pyo3(signature = (a, b, poles_, method, maxiter, rtol, alpha, dt, dt_given))]
#[allow(clippy::too_many_arguments)]
pub fn place<'py>(
    py: Python<'py>,
    a: In2<'py>,
    b: In2<'py>,
    poles_: Poles<'py>,
    method: &str,
    maxiter: Option<usize>,
    rtol: Option<f64>,
    alpha: Option<f64>,
    dt: Option<f64>,
    dt_given: bool,
) -> PyResult<PlacementResult> {
    let p = poles(&poles_);
    check_forgotten_dt(&p, dt, dt_given)?;
    let opts = place_options(method, maxiter, rtol, alpha, dt.is_some())?;
    let (a, b) = (dmat(&a), dmat(&b));
    let (gain, report) = match dt {
        // Continuous time: `luenberger::place` and the unstable-pole warning, which is all that
        // `state_feedback` adds; building (and cloning) a model around A and B would only be
        // thrown away. Both validate A and B the same way.
        None => crate::without_gil_if_long(py, a.nrows(), || continuous_state_feedback(&a, &b, &p, &opts)),
        Some(_) => crate::without_gil_if_long(py, a.nrows(), || {
            design_model(a, Some(b), None, dt).and_then(|m| luenberger::state_feedback(&m, &p, &opts))
        })
        .map(|d| (d.gain, d.report)),
    }
    .map_err(err)?;
    Ok(PlacementResult::new(py, &gain, report, dt, None))
}

/// `place(A, B, poles)` with the default options and no `dt`, for the Python wrapper's fast path:
/// `None` (and nothing done) unless `A` and `B` are float64 matrices and `poles` a complex128
/// vector, in which case the wrapper takes its general path. The type tests are numpy's own,
/// so the common call pays for them once, here.
#[pyfunction]
pub fn place_default<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    poles_: &Bound<'py, PyAny>,
) -> PyResult<Option<PlacementResult>> {
    let (Ok(a), Ok(b), Ok(p)) =
        (a.cast::<PyArray2<f64>>(), b.cast::<PyArray2<f64>>(), poles_.cast::<PyArray1<Complex64>>())
    else {
        return Ok(None);
    };
    place(py, a.clone(), b.clone(), p.clone(), "auto", None, None, None, None, false).map(Some)
}

/// `luenberger::state_feedback` on the continuous model (A, B) without building the model: the
/// gain and report of `luenberger::place`, with the warning for requested poles that are not
/// stable in continuous time.
fn continuous_state_feedback(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    p: &[Complex<f64>],
    opts: &PlaceOptions,
) -> luenberger::Result<(DMatrix<f64>, luenberger::PlacementReport)> {
    let (gain, mut report) = luenberger::place(a, b, p, opts)?;
    let domain = TimeDomain::Continuous;
    let unstable: Vec<Complex<f64>> = p.iter().copied().filter(|z| !domain.is_stable(*z)).collect();
    if !unstable.is_empty() {
        report.warn(luenberger::PlacementWarning::UnstableControllerPoles { domain, poles: unstable });
    }
    Ok((gain, report))
}

fn observer_form(form: &str) -> PyResult<(ObserverForm, &'static str)> {
    let f: ObserverForm = form.parse().map_err(err)?;
    Ok((f, f.name()))
}

/// Observer gain for (A, C) by duality.
#[pyfunction]
#[pyo3(signature = (a, c, poles_, form, dt, dt_given, method, maxiter, rtol))]
#[allow(clippy::too_many_arguments)]
pub fn observer_gain<'py>(
    py: Python<'py>,
    a: In2<'py>,
    c: In2<'py>,
    poles_: Poles<'py>,
    form: &str,
    dt: Option<f64>,
    dt_given: bool,
    method: &str,
    maxiter: Option<usize>,
    rtol: Option<f64>,
) -> PyResult<PlacementResult> {
    let p = poles(&poles_);
    let (form, form_name) = observer_form(form)?;
    check_forgotten_dt(&p, dt, dt_given)?;
    let opts = place_options(method, maxiter, rtol, None, dt.is_some())?;
    let (a, c) = (dmat(&a), dmat(&c));
    let design = crate::without_gil_if_long(py, a.nrows(), || {
        design_model(a, None, Some(c), dt).and_then(|m| luenberger::observer_gain(&m, &p, form, &opts))
    })
    .map_err(err)?;
    Ok(PlacementResult::new(py, &design.gain, design.report, dt, Some(form_name)))
}

/// Reduced-order observer for C = [I 0].
#[pyfunction]
#[pyo3(signature = (a, b, c, poles_, dt, dt_given, method, maxiter, rtol))]
#[allow(clippy::too_many_arguments)]
pub fn reduced_observer_gain<'py>(
    py: Python<'py>,
    a: In2<'py>,
    b: In2<'py>,
    c: In2<'py>,
    poles_: Poles<'py>,
    dt: Option<f64>,
    dt_given: bool,
    method: &str,
    maxiter: Option<usize>,
    rtol: Option<f64>,
) -> PyResult<ReducedObserverResult> {
    let p = poles(&poles_);
    check_forgotten_dt(&p, dt, dt_given)?;
    let opts = place_options(method, maxiter, rtol, None, dt.is_some())?;
    let (a, b, c) = (dmat(&a), dmat(&b), dmat(&c));
    let (design, form) = py
        .detach(|| {
            let model = design_model(a, Some(b), Some(c), dt)?;
            let design = reduced_order_observer(&model, &p, &opts)?;
            let form = design.gopinath_form()?;
            Ok::<_, luenberger::Error>((design, form))
        })
        .map_err(err)?;
    Ok(ReducedObserverResult::new(py, &form, design.report, dt))
}

/// Poles `factor` times faster: s -> factor·s (continuous), z -> z^factor (discrete).
#[pyfunction]
pub fn faster_poles<'py>(
    py: Python<'py>,
    poles_: Poles<'py>,
    factor: f64,
    discrete: bool,
) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
    let p = poles(&poles_);
    let domain = if discrete { TimeDomain::Discrete } else { TimeDomain::Continuous };
    let out = luenberger::faster_poles(&p, factor, domain).map_err(err)?;
    Ok(complex_array(py, &out))
}

/// For `tools/bench_python.py`: seconds per call of the plain Rust `luenberger::place` (default
/// options) on already converted matrices, over `reps` calls, timed inside Rust. The Python
/// overhead of `luenberger.place` is its per-call time minus this, measured in the same process.
#[pyfunction]
pub fn _bench_place_rust(a: In2<'_>, b: In2<'_>, poles_: Poles<'_>, reps: usize) -> PyResult<f64> {
    let p = poles(&poles_);
    let (a, b) = (dmat(&a), dmat(&b));
    let opts = PlaceOptions::default();
    let reps = reps.max(1);
    let start = std::time::Instant::now();
    for _ in 0..reps {
        std::hint::black_box(luenberger::place(&a, &b, &p, &opts).map_err(err)?);
    }
    Ok(start.elapsed().as_secs_f64() / reps as f64)
}
