//! Python bindings of luenberger (module `luenberger._core`). Thin: every function converts numpy
//! arrays to nalgebra, calls the design crate, and converts back. Argument normalization (lists,
//! 1-D B as a column, 1-D C as a row) and the docstrings users read live in the Python layer
//! `python/luenberger/__init__.py`. Reports cross the boundary as JSON text (the design crate's
//! serde form) and become Python objects there.

use luenberger::discretize::{discretize, Method};
use luenberger::observability::{self, AnalysisOptions};
use luenberger::{Complex, ContinuousStateSpace, DMatrix, DiscreteStateSpace};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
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

fn err(e: luenberger::Error) -> PyErr {
    LuenbergerError::new_err(e.to_string())
}

fn json<T: serde::Serialize>(value: &T) -> PyResult<String> {
    serde_json::to_string(value).map_err(|e| LuenbergerError::new_err(format!("cannot serialize report: {e}")))
}

fn mat(a: &Array2<'_>) -> DMatrix<f64> {
    let v = a.as_array();
    DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)])
}

fn to_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Out2<'py> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

#[allow(dead_code)]
fn poles(re: &PyReadonlyArray1<'_, f64>, im: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<Complex<f64>>> {
    let (re, im) = (re.as_array(), im.as_array());
    if re.len() != im.len() {
        return Err(LuenbergerError::new_err("pole real and imaginary parts differ in length"));
    }
    Ok(re.iter().zip(im.iter()).map(|(&r, &i)| Complex::new(r, i)).collect())
}

#[allow(dead_code)]
fn complex_out<'py>(
    py: Python<'py>,
    v: &[Complex<f64>],
) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
    let re: Vec<f64> = v.iter().map(|c| c.re).collect();
    let im: Vec<f64> = v.iter().map(|c| c.im).collect();
    (PyArray1::from_vec(py, re), PyArray1::from_vec(py, im))
}

/// A continuous model, or a discrete one when `dt` is given.
enum AnyModel {
    Continuous(ContinuousStateSpace),
    Discrete(DiscreteStateSpace),
}

fn model(a: &Array2<'_>, b: &Array2<'_>, c: &Array2<'_>, d: Option<&Array2<'_>>, dt: Option<f64>) -> PyResult<AnyModel> {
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
    let (ad, bd, cd, dd) = py.detach(|| {
        discretize(&sys, ts, method).map(|s| (s.a().clone(), s.b().clone(), s.c().clone(), s.d().clone()))
    }).map_err(err)?;
    Ok((to_py(py, &ad), to_py(py, &bd), to_py(py, &cd), to_py(py, &dd)))
}

/// Controllability matrix [B, AB, ..., A^(n-1) B].
#[pyfunction]
fn ctrb<'py>(py: Python<'py>, a: Array2<'py>, b: Array2<'py>) -> PyResult<Out2<'py>> {
    Ok(to_py(py, &observability::ctrb(&mat(&a), &mat(&b)).map_err(err)?))
}

/// Observability matrix [C; CA; ...; C A^(n-1)].
#[pyfunction]
fn obsv<'py>(py: Python<'py>, a: Array2<'py>, c: Array2<'py>) -> PyResult<Out2<'py>> {
    Ok(to_py(py, &observability::obsv(&mat(&a), &mat(&c)).map_err(err)?))
}

fn options(rank_tol: Option<f64>, pbh_tol: Option<f64>, staircase_tol: Option<f64>, margin: f64) -> AnalysisOptions {
    AnalysisOptions {
        rank_tolerance: rank_tol,
        pbh_tolerance: pbh_tol,
        staircase_tolerance: staircase_tol,
        stability_margin: margin,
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
            None => ContinuousStateSpace::new(a, b, c, None).and_then(|m| observability::observability(&m, &opts)),
            Some(ts) => {
                DiscreteStateSpace::new(a, b, c, None, ts).and_then(|m| observability::observability(&m, &opts))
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
            None => ContinuousStateSpace::new(a, b, c, None).and_then(|m| observability::controllability(&m, &opts)),
            Some(ts) => {
                DiscreteStateSpace::new(a, b, c, None, ts).and_then(|m| observability::controllability(&m, &opts))
            }
        })
        .map_err(err)?;
    json(&report)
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
    Ok(())
}
