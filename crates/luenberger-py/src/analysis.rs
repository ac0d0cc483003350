//! Models and their analysis from Python: validation, discretization, the Kalman matrices and the
//! observability/controllability reports (typed classes, no serialization).

use crate::design::{dmat as mat, In2 as Array2};
use crate::results::{ControllabilityReport, ObservabilityReport};
use crate::{err, to_py, LuenbergerError, Out2};
use luenberger::discretize::{discretize, Method};
// Layout-dependent path (issue #11): `luenberger::analysis::{self as observability, AnalysisOptions}` after the move.
use luenberger::analysis::{self as observability, AnalysisOptions};
use luenberger::{ContinuousStateSpace, DMatrix, DiscreteStateSpace};
use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;

/// Checks a state-space quadruple the way every luenberger function does; returns (n, m, p).
#[pyfunction]
#[pyo3(signature = (a, b, c, d=None, dt=None))]
pub fn validate_state_space(
    a: Array2<'_>,
    b: Array2<'_>,
    c: Array2<'_>,
    d: Option<Array2<'_>>,
    dt: Option<f64>,
) -> PyResult<(usize, usize, usize)> {
    let (a, b, c, d) = (mat(&a), mat(&b), mat(&c), d.as_ref().map(mat));
    Ok(match dt {
        None => {
            let s = ContinuousStateSpace::new(a, b, c, d).map_err(err)?;
            (s.states(), s.inputs(), s.outputs())
        }
        Some(ts) => {
            let s = DiscreteStateSpace::new(a, b, c, d, ts).map_err(err)?;
            (s.states(), s.inputs(), s.outputs())
        }
    })
}

/// Discretizes (A, B, C, D) with sample time `dt`; returns (Ad, Bd, Cd, Dd).
#[pyfunction]
#[pyo3(signature = (a, b, c, d, dt, method, prewarp=None))]
#[allow(clippy::too_many_arguments)]
pub fn c2d<'py>(
    py: Python<'py>,
    a: Array2<'py>,
    b: Array2<'py>,
    c: Array2<'py>,
    d: Option<Array2<'py>>,
    dt: f64,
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
    let s = py.detach(|| discretize(&sys, dt, method)).map_err(err)?;
    Ok((to_py(py, s.a()), to_py(py, s.b()), to_py(py, s.c()), to_py(py, s.d())))
}

/// Controllability matrix [B, AB, ..., A^(n-1) B].
#[pyfunction]
pub fn ctrb<'py>(py: Python<'py>, a: Array2<'py>, b: Array2<'py>) -> PyResult<Out2<'py>> {
    Ok(to_py(py, &observability::ctrb(&mat(&a), &mat(&b)).map_err(err)?))
}

/// Observability matrix [C; CA; ...; C A^(n-1)].
#[pyfunction]
pub fn obsv<'py>(py: Python<'py>, a: Array2<'py>, c: Array2<'py>) -> PyResult<Out2<'py>> {
    Ok(to_py(py, &observability::obsv(&mat(&a), &mat(&c)).map_err(err)?))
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

/// Observability report of (A, C) (continuous, or discrete when dt is given).
#[pyfunction]
#[pyo3(signature = (a, c, dt, rank_tol, pbh_tol, staircase_tol, margin))]
#[allow(clippy::too_many_arguments)]
pub fn observability_report(
    py: Python<'_>,
    a: Array2<'_>,
    c: Array2<'_>,
    dt: Option<f64>,
    rank_tol: Option<f64>,
    pbh_tol: Option<f64>,
    staircase_tol: Option<f64>,
    margin: f64,
) -> PyResult<ObservabilityReport> {
    let b = DMatrix::zeros(a.shape()[0], 1);
    let (a, c) = (mat(&a), mat(&c));
    let opts = options(rank_tol, pbh_tol, staircase_tol, margin);
    let report = py
        .detach(|| match dt {
            None => {
                ContinuousStateSpace::new(a, b, c, None).and_then(|m| observability::observability(&m, &opts))
            }
            Some(ts) => DiscreteStateSpace::new(a, b, c, None, ts)
                .and_then(|m| observability::observability(&m, &opts)),
        })
        .map_err(err)?;
    Ok(ObservabilityReport::new(report, dt))
}

/// Controllability report of (A, B) (continuous, or discrete when dt is given).
#[pyfunction]
#[pyo3(signature = (a, b, dt, rank_tol, pbh_tol, staircase_tol, margin))]
#[allow(clippy::too_many_arguments)]
pub fn controllability_report(
    py: Python<'_>,
    a: Array2<'_>,
    b: Array2<'_>,
    dt: Option<f64>,
    rank_tol: Option<f64>,
    pbh_tol: Option<f64>,
    staircase_tol: Option<f64>,
    margin: f64,
) -> PyResult<ControllabilityReport> {
    let c = DMatrix::zeros(1, a.shape()[1]);
    let (a, b) = (mat(&a), mat(&b));
    let opts = options(rank_tol, pbh_tol, staircase_tol, margin);
    let report = py
        .detach(|| match dt {
            None => ContinuousStateSpace::new(a, b, c, None)
                .and_then(|m| observability::controllability(&m, &opts)),
            Some(ts) => DiscreteStateSpace::new(a, b, c, None, ts)
                .and_then(|m| observability::controllability(&m, &opts)),
        })
        .map_err(err)?;
    Ok(ControllabilityReport::new(report, dt))
}

/// The independent-joint model (`luenberger::joint_model`); returns (A, B, C).
#[pyfunction]
#[pyo3(signature = (d, b, state_order="stacked"))]
pub fn joint_model<'py>(
    py: Python<'py>,
    d: Vec<f64>,
    b: Vec<f64>,
    state_order: &str,
) -> PyResult<(Out2<'py>, Out2<'py>, Out2<'py>)> {
    let order: luenberger::StateOrder = state_order.parse().map_err(err)?;
    let s = luenberger::joint_model(&d, &b, order).map_err(err)?;
    Ok((to_py(py, s.a()), to_py(py, s.b()), to_py(py, s.c())))
}

/// The second-order model `M0 q'' + D0 q' + K0 q = tau` (`luenberger::second_order_model`);
/// returns (A, B, C).
#[pyfunction]
#[pyo3(signature = (m0, d0, k0=None, measured=None))]
pub fn second_order_model<'py>(
    py: Python<'py>,
    m0: Array2<'py>,
    d0: Array2<'py>,
    k0: Option<Array2<'py>>,
    measured: Option<Vec<usize>>,
) -> PyResult<(Out2<'py>, Out2<'py>, Out2<'py>)> {
    let k0 = k0.as_ref().map(mat);
    let s = luenberger::second_order_model(&mat(&m0), &mat(&d0), k0.as_ref(), measured.as_deref())
        .map_err(err)?;
    Ok((to_py(py, s.a()), to_py(py, s.b()), to_py(py, s.c())))
}
