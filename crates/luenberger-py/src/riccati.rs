//! Riccati equations, LQR and steady-state Kalman gains from Python (issue #14). The Python layer
//! (`python/luenberger/__init__.py`) gives python-control's argument order and return tuples;
//! here the matrices cross as numpy arrays (no serialization) and the Kalman design comes back as
//! the typed [`KalmanResult`], which holds the Rust result and converts a field when it is read.

use crate::design::{dmat, In2};
use crate::results::complex_array;
use crate::{err, to_py, Out2};
use luenberger::design::{
    care, dare, dlqe, lqe, ContinuousKalman, DiscreteKalman, RiccatiSolution, RiccatiStatus,
};
use numpy::{Complex64, PyArray1};
use pyo3::prelude::*;

type Eigenvalues<'py> = Bound<'py, PyArray1<Complex64>>;

fn status_name(s: RiccatiStatus) -> &'static str {
    match s {
        RiccatiStatus::Converged => "converged",
        RiccatiStatus::Marginal => "marginal",
    }
}

/// The stabilizing solution of the DARE (`discrete`) or the CARE: `(X, K, eig(A − B K))`.
#[pyfunction]
#[pyo3(signature = (a, b, q, r, s, discrete))]
pub fn riccati<'py>(
    py: Python<'py>,
    a: In2<'py>,
    b: In2<'py>,
    q: In2<'py>,
    r: In2<'py>,
    s: Option<In2<'py>>,
    discrete: bool,
) -> PyResult<(Out2<'py>, Out2<'py>, Eigenvalues<'py>)> {
    let (a, b, q, r, s) = (dmat(&a), dmat(&b), dmat(&q), dmat(&r), s.as_ref().map(dmat));
    let sol: RiccatiSolution = py
        .detach(|| if discrete { dare(&a, &b, &q, &r, s.as_ref()) } else { care(&a, &b, &q, &r, s.as_ref()) })
        .map_err(err)?;
    Ok((to_py(py, &sol.x), to_py(py, &sol.gain), complex_array(py, &sol.closed_loop_eigenvalues)))
}

enum Design {
    Continuous(ContinuousKalman),
    Discrete(DiscreteKalman),
}

/// A steady-state Kalman design. Discrete designs hold both forms: the predictor gain `L`
/// (`x̂[k+1|k]`, error dynamics `A − L C`) and the filter (current) gain `M` (`x̂[k|k]`, error
/// dynamics `(I − M C) A`), with the a-priori and a-posteriori error covariances. Continuous
/// designs have one gain and one covariance; their filter fields are `None`.
#[pyclass(name = "KalmanResult", module = "luenberger._core", frozen)]
pub struct KalmanResult {
    design: Design,
    dt: Option<f64>,
}

impl KalmanResult {
    fn riccati(&self) -> &RiccatiSolution {
        match &self.design {
            Design::Continuous(k) => &k.riccati,
            Design::Discrete(k) => &k.riccati,
        }
    }
}

#[pymethods]
impl KalmanResult {
    /// `L` (states x outputs): the predictor gain (discrete; python-control `dlqe`'s `L`) or the
    /// continuous gain (`lqe`'s `L`); error dynamics `A − L C`.
    #[getter]
    fn predictor_gain<'py>(&self, py: Python<'py>) -> Out2<'py> {
        match &self.design {
            Design::Continuous(k) => to_py(py, &k.gain),
            Design::Discrete(k) => to_py(py, &k.predictor_gain),
        }
    }
    /// `M` (states x outputs), the filter (current-form) gain; `None` for a continuous design.
    #[getter]
    fn filter_gain<'py>(&self, py: Python<'py>) -> Option<Out2<'py>> {
        match &self.design {
            Design::Continuous(_) => None,
            Design::Discrete(k) => Some(to_py(py, &k.filter_gain)),
        }
    }
    /// `P`, the covariance of `x[k] − x̂[k|k−1]` (continuous: the steady-state error covariance).
    #[getter]
    fn a_priori<'py>(&self, py: Python<'py>) -> Out2<'py> {
        match &self.design {
            Design::Continuous(k) => to_py(py, &k.covariance),
            Design::Discrete(k) => to_py(py, &k.a_priori),
        }
    }
    /// `Z = (I − M C) P`, the covariance of `x[k] − x̂[k|k]`; `None` for a continuous design.
    #[getter]
    fn a_posteriori<'py>(&self, py: Python<'py>) -> Option<Out2<'py>> {
        match &self.design {
            Design::Continuous(_) => None,
            Design::Discrete(k) => Some(to_py(py, &k.a_posteriori)),
        }
    }
    /// `eig(A − L C)` (the same spectrum as `(I − M C) A` when there is no cross covariance).
    #[getter]
    fn poles<'py>(&self, py: Python<'py>) -> Eigenvalues<'py> {
        match &self.design {
            Design::Continuous(k) => complex_array(py, &k.eigenvalues),
            Design::Discrete(k) => complex_array(py, &k.eigenvalues),
        }
    }
    /// Sample time in seconds (`None`: continuous, or a discrete design made without one).
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.dt
    }
    /// `True` for a discrete design (both forms present).
    #[getter]
    fn discrete(&self) -> bool {
        matches!(self.design, Design::Discrete(_))
    }
    /// Scaled residual of the dual Riccati equation.
    #[getter]
    fn residual(&self) -> f64 {
        self.riccati().residual
    }
    /// Relative condition estimate of the Riccati solution.
    #[getter]
    fn condition(&self) -> f64 {
        self.riccati().condition
    }
    /// `"converged"` or `"marginal"` (see `warnings`).
    #[getter]
    fn status(&self) -> &'static str {
        status_name(self.riccati().status)
    }
    /// The warnings behind a `"marginal"` status.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.riccati().warnings.iter().map(|w| w.to_string()).collect()
    }
    fn __repr__(&self) -> String {
        let r = self.riccati();
        let domain = match (&self.design, self.dt) {
            (Design::Continuous(_), _) => "continuous".to_string(),
            (Design::Discrete(_), Some(dt)) => format!("discrete, dt={dt}"),
            (Design::Discrete(_), None) => "discrete".to_string(),
        };
        format!(
            "KalmanResult({domain}, status={:?}, residual={:.2e}, condition={:.3e}, warnings={})",
            status_name(r.status),
            r.residual,
            r.condition,
            r.warnings.len()
        )
    }
}

/// Steady-state Kalman gains for `(A, G, C, QN, RN, NN)`: discrete (`dlqe`) when `discrete`,
/// else continuous (`lqe`); `dt` is the sample time the result carries (a discrete design may
/// come without one, as from python-control's `dlqe(A, G, C, QN, RN)`).
#[pyfunction]
#[pyo3(signature = (a, g, c, qn, rn, nn, discrete, dt))]
#[allow(clippy::too_many_arguments)]
pub fn kalman_gains(
    py: Python<'_>,
    a: In2<'_>,
    g: In2<'_>,
    c: In2<'_>,
    qn: In2<'_>,
    rn: In2<'_>,
    nn: Option<In2<'_>>,
    discrete: bool,
    dt: Option<f64>,
) -> PyResult<KalmanResult> {
    let (a, g, c, qn, rn, nn) = (dmat(&a), dmat(&g), dmat(&c), dmat(&qn), dmat(&rn), nn.as_ref().map(dmat));
    if let Some(ts) = dt {
        if !discrete {
            return Err(crate::LuenbergerError::new_err(format!(
                "a continuous Kalman design has no sample time, got dt={ts}"
            )));
        }
        if !(ts.is_finite() && ts > 0.0) {
            return Err(crate::LuenbergerError::new_err(format!(
                "dt must be a positive finite sample time in seconds, got {ts}"
            )));
        }
    }
    let design = py
        .detach(|| {
            if discrete {
                dlqe(&a, &g, &c, &qn, &rn, nn.as_ref()).map(Design::Discrete)
            } else {
                lqe(&a, &g, &c, &qn, &rn, nn.as_ref()).map(Design::Continuous)
            }
        })
        .map_err(err)?;
    Ok(KalmanResult { design, dt })
}
