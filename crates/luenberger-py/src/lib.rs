//! Python bindings of luenberger (module `luenberger._core`). Thin: every function converts numpy
//! arrays to nalgebra, calls the design crate, and converts back. Argument normalization (lists,
//! 1-D B as a column, 1-D C as a row) and the docstrings users read live in the Python layer
//! `python/luenberger/__init__.py`. Reports cross the boundary as JSON text (the design crate's
//! serde form) and become Python objects there.

use luenberger::analysis::{self, AnalysisOptions};
use luenberger::design::{PartialPlacement, PlaceOptions};
use luenberger::discretize::{discretize, Method};
use luenberger::TimeDomain;
use luenberger::{
    Complex, ContinuousStateSpace, DMatrix, DiscreteStateSpace, Model, ObserverForm, PlacementMethod,
};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
mod observer;

use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    luenberger,
    LuenbergerError,
    PyValueError,
    "An error reported by luenberger; the message is the Rust error's."
);

type Array2<'py> = PyReadonlyArray2<'py, f64>;
type Out2<'py> = Bound<'py, PyArray2<f64>>;
type Out1<'py> = Bound<'py, PyArray1<f64>>;

fn err(e: luenberger::Error) -> PyErr {
    LuenbergerError::new_err(e.to_string())
}

fn json<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value)
        .map_err(|e| LuenbergerError::new_err(format!("cannot serialize report: {e}")))
}

fn mat(a: &Array2<'_>) -> DMatrix<f64> {
    let v = a.as_array();
    DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)])
}

fn to_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Out2<'py> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

fn poles(re: &PyReadonlyArray1<'_, f64>, im: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<Complex<f64>>> {
    let (re, im) = (re.as_array(), im.as_array());
    if re.len() != im.len() {
        return Err(LuenbergerError::new_err("pole real and imaginary parts differ in length"));
    }
    Ok(re.iter().zip(im.iter()).map(|(&r, &i)| Complex::new(r, i)).collect())
}

/// A continuous model, or a discrete one when `dt` is given.
enum AnyModel {
    Continuous(ContinuousStateSpace),
    Discrete(DiscreteStateSpace),
}

fn model(
    a: &Array2<'_>,
    b: &Array2<'_>,
    c: &Array2<'_>,
    d: Option<&Array2<'_>>,
    dt: Option<f64>,
) -> PyResult<AnyModel> {
    let (a, b, c, d) = (mat(a), mat(b), mat(c), d.map(mat));
    Ok(match dt {
        None => AnyModel::Continuous(ContinuousStateSpace::new(a, b, c, d).map_err(err)?),
        Some(ts) => AnyModel::Discrete(DiscreteStateSpace::new(a, b, c, d, ts).map_err(err)?),
    })
}

/// Checks a state-space quadruple the way every luenberger function does; returns (n, m, p).
#[pyfunction]
#[pyo3(signature = (a, b, c, d=None, dt=None))]
fn validate_state_space(
    a: Array2<'_>,
    b: Array2<'_>,
    c: Array2<'_>,
    d: Option<Array2<'_>>,
    dt: Option<f64>,
) -> PyResult<(usize, usize, usize)> {
    Ok(match model(&a, &b, &c, d.as_ref(), dt)? {
        AnyModel::Continuous(s) => (s.states(), s.inputs(), s.outputs()),
        AnyModel::Discrete(s) => (s.states(), s.inputs(), s.outputs()),
    })
}

/// Discretizes (A, B, C, D) at `ts`; returns (Ad, Bd, Cd, Dd).
#[pyfunction]
#[pyo3(signature = (a, b, c, d, ts, method, prewarp=None))]
#[allow(clippy::too_many_arguments)]
fn c2d<'py>(
    py: Python<'py>,
    a: Array2<'py>,
    b: Array2<'py>,
    c: Array2<'py>,
    d: Option<Array2<'py>>,
    ts: f64,
    method: &str,
    prewarp: Option<f64>,
) -> PyResult<(Out2<'py>, Out2<'py>, Out2<'py>, Out2<'py>)> {
    let mut method: Method = method.parse().map_err(err)?;
    match (&mut method, prewarp) {
        (Method::Tustin { prewarp: p }, w) => *p = w,
        (_, Some(_)) => {
            return Err(LuenbergerError::new_err(format!(
                "prewarp is only meaningful for the tustin method, not {}",
                method.name()
            )))
        }
        _ => {}
    }
    let sys = ContinuousStateSpace::new(mat(&a), mat(&b), mat(&c), d.as_ref().map(mat)).map_err(err)?;
    let (ad, bd, cd, dd) = py
        .detach(|| {
            discretize(&sys, ts, method).map(|s| (s.a().clone(), s.b().clone(), s.c().clone(), s.d().clone()))
        })
        .map_err(err)?;
    Ok((to_py(py, &ad), to_py(py, &bd), to_py(py, &cd), to_py(py, &dd)))
}

/// Controllability matrix [B, AB, ..., A^(n-1) B].
#[pyfunction]
fn ctrb<'py>(py: Python<'py>, a: Array2<'py>, b: Array2<'py>) -> PyResult<Out2<'py>> {
    Ok(to_py(py, &analysis::ctrb(&mat(&a), &mat(&b)).map_err(err)?))
}

/// Observability matrix [C; CA; ...; C A^(n-1)].
#[pyfunction]
fn obsv<'py>(py: Python<'py>, a: Array2<'py>, c: Array2<'py>) -> PyResult<Out2<'py>> {
    Ok(to_py(py, &analysis::obsv(&mat(&a), &mat(&c)).map_err(err)?))
}

fn options(
    rank_tol: Option<f64>,
    pbh_tol: Option<f64>,
    staircase_tol: Option<f64>,
    margin: f64,
) -> AnalysisOptions {
    AnalysisOptions {
        rank_tolerance: rank_tol,
        pbh_tolerance: pbh_tol,
        staircase_tolerance: staircase_tol,
        stability_margin: margin,
        ..AnalysisOptions::default()
    }
}

/// Observability report of (A, C) as JSON (continuous, or discrete when dt is given).
#[pyfunction]
#[pyo3(signature = (a, c, dt=None, rank_tol=None, pbh_tol=None, staircase_tol=None, margin=0.0))]
#[allow(clippy::too_many_arguments)]
fn observability_report(
    py: Python<'_>,
    a: Array2<'_>,
    c: Array2<'_>,
    dt: Option<f64>,
    rank_tol: Option<f64>,
    pbh_tol: Option<f64>,
    staircase_tol: Option<f64>,
    margin: f64,
) -> PyResult<String> {
    let b = DMatrix::zeros(a.as_array().nrows(), 1);
    let (a, c) = (mat(&a), mat(&c));
    let opts = options(rank_tol, pbh_tol, staircase_tol, margin);
    let report = py
        .detach(|| match dt {
            None => ContinuousStateSpace::new(a, b, c, None).and_then(|m| analysis::observability(&m, &opts)),
            Some(ts) => {
                DiscreteStateSpace::new(a, b, c, None, ts).and_then(|m| analysis::observability(&m, &opts))
            }
        })
        .map_err(err)?;
    json(&report)
}

/// Controllability report of (A, B) as JSON (continuous, or discrete when dt is given).
#[pyfunction]
#[pyo3(signature = (a, b, dt=None, rank_tol=None, pbh_tol=None, staircase_tol=None, margin=0.0))]
#[allow(clippy::too_many_arguments)]
fn controllability_report(
    py: Python<'_>,
    a: Array2<'_>,
    b: Array2<'_>,
    dt: Option<f64>,
    rank_tol: Option<f64>,
    pbh_tol: Option<f64>,
    staircase_tol: Option<f64>,
    margin: f64,
) -> PyResult<String> {
    let c = DMatrix::zeros(1, a.as_array().ncols());
    let (a, b) = (mat(&a), mat(&b));
    let opts = options(rank_tol, pbh_tol, staircase_tol, margin);
    let report = py
        .detach(|| match dt {
            None => {
                ContinuousStateSpace::new(a, b, c, None).and_then(|m| analysis::controllability(&m, &opts))
            }
            Some(ts) => {
                DiscreteStateSpace::new(a, b, c, None, ts).and_then(|m| analysis::controllability(&m, &opts))
            }
        })
        .map_err(err)?;
    json(&report)
}

#[allow(clippy::too_many_arguments)]
fn place_options(
    method: &str,
    maxiter: Option<usize>,
    rtol: Option<f64>,
    alpha: Option<f64>,
    discrete: bool,
) -> PyResult<PlaceOptions> {
    let method: PlacementMethod = method.parse().map_err(err)?;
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

/// K with eig(A - B K) = poles; returns (K, report JSON).
#[pyfunction]
#[pyo3(signature = (a, b, poles_re, poles_im, method, maxiter=None, rtol=None, alpha=None, dtime=false))]
#[allow(clippy::too_many_arguments)]
fn place<'py>(
    py: Python<'py>,
    a: Array2<'py>,
    b: Array2<'py>,
    poles_re: PyReadonlyArray1<'py, f64>,
    poles_im: PyReadonlyArray1<'py, f64>,
    method: &str,
    maxiter: Option<usize>,
    rtol: Option<f64>,
    alpha: Option<f64>,
    dtime: bool,
) -> PyResult<(Out2<'py>, String)> {
    let p = poles(&poles_re, &poles_im)?;
    let opts = place_options(method, maxiter, rtol, alpha, dtime)?;
    let (a, b) = (mat(&a), mat(&b));
    let (k, report) = py.detach(|| luenberger::place(&a, &b, &p, &opts)).map_err(err)?;
    Ok((to_py(py, &k), json(&report)?))
}

fn design_model(
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    c: DMatrix<f64>,
    dt: Option<f64>,
) -> luenberger::Result<Model> {
    Ok(match dt {
        None => Model::Continuous(ContinuousStateSpace::new(a, b, c, None)?),
        Some(ts) => Model::Discrete(DiscreteStateSpace::new(a, b, c, None, ts)?),
    })
}

/// Observer gain for (A, C); returns (gain, report JSON).
#[pyfunction]
#[pyo3(signature = (a, c, poles_re, poles_im, form, dt, method, maxiter=None, rtol=None))]
#[allow(clippy::too_many_arguments)]
fn observer_gain<'py>(
    py: Python<'py>,
    a: Array2<'py>,
    c: Array2<'py>,
    poles_re: PyReadonlyArray1<'py, f64>,
    poles_im: PyReadonlyArray1<'py, f64>,
    form: &str,
    dt: Option<f64>,
    method: &str,
    maxiter: Option<usize>,
    rtol: Option<f64>,
) -> PyResult<(Out2<'py>, String)> {
    let p = poles(&poles_re, &poles_im)?;
    let form = match form.trim().to_ascii_lowercase().as_str() {
        "predictor" => ObserverForm::Predictor,
        "current" | "filter" => ObserverForm::Current,
        other => {
            return Err(LuenbergerError::new_err(format!(
                "unknown observer form `{other}`; expected one of: predictor, current"
            )))
        }
    };
    let opts = place_options(method, maxiter, rtol, None, dt.is_some())?;
    let (a, c) = (mat(&a), mat(&c));
    // B does not enter the observer gain; a zero column makes the model well formed.
    let b = DMatrix::zeros(a.nrows(), 1);
    let design = py
        .detach(|| design_model(a, b, c, dt).and_then(|m| luenberger::observer_gain(&m, &p, form, &opts)))
        .map_err(err)?;
    Ok((to_py(py, &design.gain), json(&design.report)?))
}

/// Reduced-order observer for C = [I 0]; returns (G, F, H, J, report JSON).
#[pyfunction]
#[pyo3(signature = (a, b, c, poles_re, poles_im, dt, method, maxiter=None, rtol=None))]
#[allow(clippy::too_many_arguments)]
#[allow(clippy::type_complexity)]
fn reduced_observer_gain<'py>(
    py: Python<'py>,
    a: Array2<'py>,
    b: Array2<'py>,
    c: Array2<'py>,
    poles_re: PyReadonlyArray1<'py, f64>,
    poles_im: PyReadonlyArray1<'py, f64>,
    dt: Option<f64>,
    method: &str,
    maxiter: Option<usize>,
    rtol: Option<f64>,
) -> PyResult<(Out2<'py>, Out2<'py>, Out2<'py>, Out2<'py>, String)> {
    let p = poles(&poles_re, &poles_im)?;
    let opts = place_options(method, maxiter, rtol, None, dt.is_some())?;
    let (a, b, c) = (mat(&a), mat(&b), mat(&c));
    let (design, form) = py
        .detach(|| {
            let model = design_model(a, b, c, dt)?;
            let design = luenberger::reduced_order_observer(&model, &p, &opts)?;
            let form = design.gopinath_form()?;
            Ok::<_, luenberger::Error>((design, form))
        })
        .map_err(err)?;
    Ok((
        to_py(py, &form.g),
        to_py(py, &form.f),
        to_py(py, &form.h),
        to_py(py, &form.j),
        json(&design.report)?,
    ))
}

/// Poles `factor` times faster: s -> factor·s (continuous), z -> z^factor (discrete).
#[pyfunction]
fn faster_poles<'py>(
    py: Python<'py>,
    poles_re: PyReadonlyArray1<'py, f64>,
    poles_im: PyReadonlyArray1<'py, f64>,
    factor: f64,
    discrete: bool,
) -> PyResult<(Out1<'py>, Out1<'py>)> {
    let p = poles(&poles_re, &poles_im)?;
    let domain = if discrete { TimeDomain::Discrete } else { TimeDomain::Continuous };
    let out = luenberger::design::faster_poles(&p, factor, domain).map_err(err)?;
    let re: Vec<f64> = out.iter().map(|z| z.re).collect();
    let im: Vec<f64> = out.iter().map(|z| z.im).collect();
    Ok((re.into_pyarray(py), im.into_pyarray(py)))
}

/// The runtime observer (`luenberger-runtime`), driven from Python.
#[pyclass(name = "_RuntimeObserver", module = "luenberger._core")]
struct RuntimeObserver {
    inner: Box<dyn observer::DynObserver>,
    nx: usize,
    nu: usize,
    ny: usize,
}

fn check_len(what: &str, v: &[f64], n: usize) -> PyResult<()> {
    if v.len() != n {
        return Err(LuenbergerError::new_err(format!("{what} has length {}, expected {n}", v.len())));
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(LuenbergerError::new_err(format!("{what} has a non-finite entry {x} at {i}")));
    }
    Ok(())
}

#[pymethods]
impl RuntimeObserver {
    #[new]
    #[pyo3(signature = (a, b, c, d, gain, form, x0, u0, y0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        a: Array2<'_>,
        b: Array2<'_>,
        c: Array2<'_>,
        d: Option<Array2<'_>>,
        gain: Array2<'_>,
        form: &str,
        x0: Option<PyReadonlyArray1<'_, f64>>,
        u0: Option<PyReadonlyArray1<'_, f64>>,
        y0: Option<PyReadonlyArray1<'_, f64>>,
    ) -> PyResult<Self> {
        let sys = ContinuousStateSpace::new(mat(&a), mat(&b), mat(&c), d.as_ref().map(mat)).map_err(err)?;
        let (nx, nu, ny) = (sys.states(), sys.inputs(), sys.outputs());
        let l = mat(&gain);
        luenberger::validate::dims("L", &l, Some(nx), Some(ny), "states x outputs").map_err(err)?;
        luenberger::validate::finite("L", &l).map_err(err)?;
        let form = match form.trim().to_ascii_lowercase().as_str() {
            "predictor" => luenberger_runtime::Form::Predictor,
            "current" | "filter" => luenberger_runtime::Form::Current,
            other => {
                return Err(LuenbergerError::new_err(format!(
                    "unknown observer form `{other}`; expected one of: predictor, current"
                )))
            }
        };
        let vec_or_zero = |v: Option<PyReadonlyArray1<'_, f64>>, n: usize| -> Vec<f64> {
            v.map_or_else(|| vec![0.0; n], |v| v.as_array().to_vec())
        };
        let (x0, u0, y0) = (vec_or_zero(x0, nx), vec_or_zero(u0, nu), vec_or_zero(y0, ny));
        check_len("x0", &x0, nx)?;
        check_len("u0", &u0, nu)?;
        check_len("y0", &y0, ny)?;
        let parts = observer::Parts {
            form,
            a: sys.a(),
            b: sys.b(),
            c: sys.c(),
            d: sys.d(),
            gain: &l,
            x0: &x0,
            u0: &u0,
            y0: &y0,
        };
        let inner = observer::make(&parts)
            .ok_or_else(|| {
                LuenbergerError::new_err(format!(
                    "no runtime observer is compiled for {nx} states, {nu} inputs, {ny} outputs; supported: {}",
                    observer::SUPPORTED
                ))
            })?
            .map_err(|e| LuenbergerError::new_err(e.to_string()))?;
        Ok(RuntimeObserver { inner, nx, nu, ny })
    }

    fn update(&mut self, y: PyReadonlyArray1<'_, f64>, u: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let (y, u) = (y.as_array().to_vec(), u.as_array().to_vec());
        check_len("y", &y, self.ny)?;
        check_len("u", &u, self.nu)?;
        self.inner.update(&y, &u);
        Ok(())
    }

    fn predict(&mut self, u: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let u = u.as_array().to_vec();
        check_len("u", &u, self.nu)?;
        self.inner.predict(&u);
        Ok(())
    }

    fn correct(&mut self, y: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let y = y.as_array().to_vec();
        check_len("y", &y, self.ny)?;
        self.inner.correct(&y);
        Ok(())
    }

    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.estimate())
    }

    fn reset(&mut self, xhat0: PyReadonlyArray1<'_, f64>) -> PyResult<()> {
        let x = xhat0.as_array().to_vec();
        check_len("xhat0", &x, self.nx)?;
        self.inner.reset(&x);
        Ok(())
    }

    /// Runs update(y[k], u[k]) for every row; returns the estimates after each step (steps x n).
    fn run<'py>(&mut self, py: Python<'py>, ys: Array2<'py>, us: Array2<'py>) -> PyResult<Out2<'py>> {
        let (ys, us) = (mat(&ys), mat(&us));
        if ys.nrows() != us.nrows() || ys.ncols() != self.ny || us.ncols() != self.nu {
            return Err(LuenbergerError::new_err(format!(
                "run needs ys (steps x {}) and us (steps x {}) with the same number of rows, got {}x{} and {}x{}",
                self.ny, self.nu, ys.nrows(), ys.ncols(), us.nrows(), us.ncols()
            )));
        }
        luenberger::validate::finite("ys", &ys).map_err(err)?;
        luenberger::validate::finite("us", &us).map_err(err)?;
        let mut out = DMatrix::zeros(ys.nrows(), self.nx);
        for k in 0..ys.nrows() {
            let y: Vec<f64> = ys.row(k).iter().copied().collect();
            let u: Vec<f64> = us.row(k).iter().copied().collect();
            self.inner.update(&y, &u);
            for (j, v) in self.inner.estimate().into_iter().enumerate() {
                out[(k, j)] = v;
            }
        }
        Ok(to_py(py, &out))
    }
}

/// Linearizes a URDF robot; returns a JSON record (matrices as lists of rows).
#[pyfunction]
#[pyo3(signature = (path, q0, qd0=None, tau0=None, joints=None, lock=None, measured=None, mimic="follow", gravity=None, damping="viscous"))]
#[allow(clippy::too_many_arguments)]
fn linearize_urdf(
    py: Python<'_>,
    path: std::path::PathBuf,
    q0: Vec<f64>,
    qd0: Option<Vec<f64>>,
    tau0: Option<Vec<f64>>,
    joints: Option<Vec<String>>,
    lock: Option<Vec<(String, f64)>>,
    measured: Option<Vec<String>>,
    mimic: &str,
    gravity: Option<[f64; 3]>,
    damping: &str,
) -> PyResult<String> {
    use luenberger_robot::{Damping, LinearizeOptions, MimicMode, ModelOptions, Workspace};
    let mimic = match mimic {
        "follow" => MimicMode::Follow,
        "lock" => MimicMode::Lock,
        other => {
            return Err(LuenbergerError::new_err(format!(
                "unknown mimic mode `{other}`; expected follow or lock"
            )))
        }
    };
    let damping = match damping {
        "viscous" => Damping::Viscous,
        "rigid_body" | "none" => Damping::RigidBody,
        other => {
            return Err(LuenbergerError::new_err(format!(
                "unknown damping `{other}`; expected viscous or rigid_body"
            )))
        }
    };
    let mut model_opts =
        ModelOptions { joints, lock: lock.unwrap_or_default(), mimic, ..ModelOptions::default() };
    if let Some(g) = gravity {
        model_opts.gravity = g;
    }
    let robot_err = |e: luenberger_robot::RobotError| LuenbergerError::new_err(e.to_string());
    let lin = py.detach(|| {
        let model = luenberger_robot::load_urdf_file(&path, &model_opts)?;
        let mut ws = Workspace::new(&model);
        let opts = LinearizeOptions {
            qd0: qd0.map(luenberger::DVector::from_vec),
            tau0: tau0.map(luenberger::DVector::from_vec),
            measured,
            damping,
        };
        luenberger_robot::linearize(&model, &mut ws, &luenberger::DVector::from_vec(q0), &opts)
    });
    let lin = lin.map_err(robot_err)?;
    let sys = &lin.system;
    let rows = luenberger::serde_rows::to_rows;
    let op = sys.operating_point();
    let v = |f: fn(&luenberger::OperatingPoint) -> &luenberger::DVector<f64>| {
        op.map(|o| f(o).as_slice().to_vec()).unwrap_or_default()
    };
    let record = serde_json::json!({
        "A": rows(sys.a()), "B": rows(sys.b()), "C": rows(sys.c()), "D": rows(sys.d()),
        "x0": v(|o| &o.x), "u0": v(|o| &o.u), "y0": v(|o| &o.y), "drift": v(|o| &o.drift),
        "equilibrium": lin.equilibrium,
        "qdd0": lin.qdd0.as_slice(),
        "tau0_source": format!("{:?}", lin.tau0_source),
        "coordinates": lin.coordinates,
        "measured": lin.measured,
        "friction": lin.friction.iter().map(|f| serde_json::json!({"joint": f.joint, "viscous": f.viscous, "coulomb": f.coulomb})).collect::<Vec<_>>(),
        "locked": lin.locked.iter().map(|l| serde_json::json!({"joint": l.name, "position": l.position})).collect::<Vec<_>>(),
    });
    Ok(record.to_string())
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("LuenbergerError", m.py().get_type::<LuenbergerError>())?;
    m.add_function(wrap_pyfunction!(validate_state_space, m)?)?;
    m.add_function(wrap_pyfunction!(c2d, m)?)?;
    m.add_function(wrap_pyfunction!(ctrb, m)?)?;
    m.add_function(wrap_pyfunction!(obsv, m)?)?;
    m.add_function(wrap_pyfunction!(observability_report, m)?)?;
    m.add_function(wrap_pyfunction!(controllability_report, m)?)?;
    m.add_function(wrap_pyfunction!(place, m)?)?;
    m.add_class::<RuntimeObserver>()?;
    m.add_function(wrap_pyfunction!(linearize_urdf, m)?)?;
    m.add_function(wrap_pyfunction!(observer_gain, m)?)?;
    m.add_function(wrap_pyfunction!(reduced_observer_gain, m)?)?;
    m.add_function(wrap_pyfunction!(faster_poles, m)?)?;
    Ok(())
}
