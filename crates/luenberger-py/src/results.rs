//! Typed result classes handed to Python without serialization: each holds the Rust report and
//! converts a field when it is read. Complex fields are complex because the Rust field is
//! `Complex<f64>` (Python `complex`, or a complex128 array for a list), not because of a list of
//! names. The stubs in `python/luenberger/__init__.pyi` document every field.

// Layout-dependent paths (issue #11): `luenberger::analysis::{...}` and `luenberger::design::GopinathForm`
// after the move to stage folders.
use luenberger::analysis::{ModeReport as RustMode, ModeVerdict, PairReport, RankReport as RustRank};
use luenberger::design::GopinathForm;
use luenberger::{Complex, DMatrix, PlacementMethod, PlacementReport, TimeDomain};
use numpy::{PyArray1, PyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyAttributeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::PyComplex;

pub(crate) fn complex_array<'py>(
    py: Python<'py>,
    v: &[Complex<f64>],
) -> Bound<'py, PyArray1<numpy::Complex64>> {
    PyArray1::from_iter(py, v.iter().map(|z| numpy::Complex64::new(z.re, z.im)))
}

fn float_array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

fn method_name(m: PlacementMethod) -> &'static str {
    match m {
        PlacementMethod::Auto => "auto",
        PlacementMethod::Robust => "robust",
        PlacementMethod::Schur => "schur",
        PlacementMethod::Ackermann => "ackermann",
        PlacementMethod::Riccati => "riccati",
    }
}

/// A placement: the gain and what it achieved (see the stub for the field list).
#[pyclass(name = "PlacementResult", module = "luenberger", frozen)]
pub struct PlacementResult {
    gain: Py<PyArray2<f64>>,
    report: PlacementReport,
    dt: Option<f64>,
    form: Option<&'static str>,
}

impl PlacementResult {
    pub(crate) fn new(
        py: Python<'_>,
        gain: &DMatrix<f64>,
        report: PlacementReport,
        dt: Option<f64>,
        form: Option<&'static str>,
    ) -> Self {
        PlacementResult { gain: crate::to_py(py, gain).unbind(), report, dt, form }
    }
}

const NOT_AN_ARRAY: &str =
    "a PlacementResult is not the gain matrix itself: the gain is `.gain` (an ndarray), \
     e.g. `K = luenberger.place(A, B, p).gain` gives python-control's K";

#[pymethods]
impl PlacementResult {
    /// The gain: `K` (u = −K x), `L` (predictor observer) or `M` (current observer).
    #[getter]
    fn gain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.gain.bind(py).clone()
    }
    /// scipy's name for `gain`.
    #[getter]
    fn gain_matrix<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.gain(py)
    }
    #[getter]
    fn requested_poles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
        complex_array(py, &self.report.requested)
    }
    #[getter]
    fn achieved_poles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
        complex_array(py, &self.report.achieved)
    }
    /// scipy's name for `achieved_poles`.
    #[getter]
    fn computed_poles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
        self.achieved_poles(py)
    }
    #[getter]
    fn max_relative_pole_error(&self) -> f64 {
        self.report.max_relative_pole_error
    }
    #[getter]
    fn eigenvector_condition(&self) -> f64 {
        self.report.eigenvector_condition
    }
    #[getter]
    fn gain_norm(&self) -> f64 {
        self.report.gain_norm
    }
    #[getter]
    fn iterations(&self) -> usize {
        self.report.iterations
    }
    #[getter]
    fn method(&self) -> &'static str {
        method_name(self.report.method)
    }
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.report.warnings.iter().map(|w| w.to_string()).collect()
    }
    /// `"converged"`, `"iteration_limit"`, `"inaccurate"`, `"defective"`, `"ill_conditioned"`,
    /// `"marginal"` or `"unstable_poles"` (the most serious condition among the warnings).
    #[getter]
    fn status(&self) -> &'static str {
        self.report.status.kind()
    }
    /// Sample time of the model designed on (`None`: continuous time).
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.dt
    }
    /// Observer form (`"predictor"` or `"current"`), `None` for state feedback.
    #[getter]
    fn form(&self) -> Option<&'static str> {
        self.form
    }
    /// numpy protocol: `A - B @ result` works as with python-control's `K`.
    #[pyo3(signature = (dtype=None, copy=None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let gain = self.gain.bind(py).clone().into_any();
        match (dtype, copy) {
            (Some(dt), _) => gain.call_method1("astype", (dt,)),
            (None, Some(true)) => gain.call_method0("copy"),
            _ => Ok(gain),
        }
    }
    fn __getattr__(&self, name: &str) -> PyResult<Py<PyAny>> {
        Err(PyAttributeError::new_err(format!("PlacementResult has no attribute `{name}`; {NOT_AN_ARRAY}")))
    }
    fn __getitem__(&self, _index: Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        Err(PyTypeError::new_err(format!("PlacementResult is not subscriptable; {NOT_AN_ARRAY}")))
    }
    fn __repr__(&self) -> String {
        format!(
            "PlacementResult(status={:?}, method={:?}, max_relative_pole_error={:.3e}, eigenvector_condition={:.4}, gain_norm={:.4}, iterations={}, warnings={})",
            self.status(),
            self.method(),
            self.report.max_relative_pole_error,
            self.report.eigenvector_condition,
            self.report.gain_norm,
            self.report.iterations,
            self.report.warnings.len()
        )
    }
}

/// A reduced-order observer: the gain `G`, the Gopinath form and the placement report.
#[pyclass(name = "ReducedObserverResult", module = "luenberger", frozen)]
pub struct ReducedObserverResult {
    #[pyo3(get)]
    gain: Py<PyArray2<f64>>,
    #[pyo3(get, name = "F")]
    f: Py<PyArray2<f64>>,
    #[pyo3(get, name = "H")]
    h: Py<PyArray2<f64>>,
    #[pyo3(get, name = "J")]
    j: Py<PyArray2<f64>>,
    report: PlacementReport,
    #[pyo3(get)]
    dt: Option<f64>,
}

impl ReducedObserverResult {
    pub(crate) fn new(py: Python<'_>, form: &GopinathForm, report: PlacementReport, dt: Option<f64>) -> Self {
        ReducedObserverResult {
            gain: crate::to_py(py, &form.g).unbind(),
            f: crate::to_py(py, &form.f).unbind(),
            h: crate::to_py(py, &form.h).unbind(),
            j: crate::to_py(py, &form.j).unbind(),
            report,
            dt,
        }
    }
}

#[pymethods]
impl ReducedObserverResult {
    /// The same matrix as `gain`.
    #[getter(G)]
    fn g<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        self.gain.bind(py).clone()
    }
    #[getter]
    fn requested_poles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
        complex_array(py, &self.report.requested)
    }
    #[getter]
    fn achieved_poles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
        complex_array(py, &self.report.achieved)
    }
    #[getter]
    fn max_relative_pole_error(&self) -> f64 {
        self.report.max_relative_pole_error
    }
    #[getter]
    fn eigenvector_condition(&self) -> f64 {
        self.report.eigenvector_condition
    }
    #[getter]
    fn gain_norm(&self) -> f64 {
        self.report.gain_norm
    }
    #[getter]
    fn iterations(&self) -> usize {
        self.report.iterations
    }
    #[getter]
    fn method(&self) -> &'static str {
        method_name(self.report.method)
    }
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.report.warnings.iter().map(|w| w.to_string()).collect()
    }
    /// `"converged"`, `"iteration_limit"`, `"inaccurate"`, `"defective"`, `"ill_conditioned"`,
    /// `"marginal"` or `"unstable_poles"` (the most serious condition among the warnings).
    #[getter]
    fn status(&self) -> &'static str {
        self.report.status.kind()
    }
    fn __repr__(&self) -> String {
        format!(
            "ReducedObserverResult(status={:?}, method={:?}, max_relative_pole_error={:.3e}, eigenvector_condition={:.4}, warnings={})",
            self.status(),
            self.method(),
            self.report.max_relative_pole_error,
            self.report.eigenvector_condition,
            self.report.warnings.len()
        )
    }
}

/// Rank of the Kalman matrix `obsv(A, C)` or `ctrb(A, B)`.
#[pyclass(name = "RankReport", module = "luenberger", frozen)]
pub struct RankReport {
    inner: RustRank,
}

#[pymethods]
impl RankReport {
    #[getter]
    fn rank(&self) -> usize {
        self.inner.rank
    }
    #[getter]
    fn required(&self) -> usize {
        self.inner.required
    }
    #[getter]
    fn tolerance(&self) -> f64 {
        self.inner.tolerance
    }
    #[getter]
    fn singular_values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        float_array(py, &self.inner.singular_values)
    }
    #[getter]
    fn sigma_min(&self) -> f64 {
        self.inner.sigma_min
    }
    #[getter]
    fn condition(&self) -> f64 {
        self.inner.condition
    }
    #[getter]
    fn full_rank(&self) -> bool {
        self.inner.full_rank
    }
    fn __repr__(&self) -> String {
        format!(
            "RankReport(rank={}, required={}, tolerance={:.3e}, sigma_min={:.3e})",
            self.inner.rank, self.inner.required, self.inner.tolerance, self.inner.sigma_min
        )
    }
}

/// The PBH test at one eigenvalue.
#[pyclass(name = "ModeReport", module = "luenberger", frozen)]
pub struct ModeReport {
    inner: RustMode,
}

#[pymethods]
impl ModeReport {
    #[getter]
    fn eigenvalue<'py>(&self, py: Python<'py>) -> Bound<'py, PyComplex> {
        PyComplex::from_doubles(py, self.inner.eigenvalue.re, self.inner.eigenvalue.im)
    }
    #[getter]
    fn sigma_min(&self) -> f64 {
        self.inner.sigma_min
    }
    #[getter]
    fn tolerance(&self) -> f64 {
        self.inner.tolerance
    }
    /// `"retained"` (the output sees / the input moves the mode) or `"lost"`.
    #[getter]
    fn verdict(&self) -> &'static str {
        match self.inner.verdict {
            ModeVerdict::Retained => "retained",
            ModeVerdict::Lost => "lost",
        }
    }
    #[getter]
    fn stable(&self) -> bool {
        self.inner.stable
    }
    #[getter]
    fn stability_distance(&self) -> f64 {
        self.inner.stability_distance
    }
    fn __repr__(&self) -> String {
        let z = self.inner.eigenvalue;
        format!(
            "ModeReport(eigenvalue=({}{:+}j), sigma_min={:.3e}, verdict={:?}, stable={})",
            z.re,
            z.im,
            self.inner.sigma_min,
            self.verdict(),
            if self.inner.stable { "True" } else { "False" }
        )
    }
}

/// Fields shared by the observability and controllability reports; `strong`/`weak` are the
/// Python names of `holds`/`weakly_holds`.
macro_rules! pair_report {
    ($ty:ident, $pyname:literal, $strong:ident, $weak:ident, $st_strong:literal, $st_weak:literal, $st_none:literal) => {
        #[doc = concat!("The ", $pyname, " (see the stub for the field list).")]
        #[pyclass(name = $pyname, module = "luenberger", frozen)]
        pub struct $ty {
            inner: PairReport,
            dt: Option<f64>,
        }

        impl $ty {
            pub(crate) fn new(inner: PairReport, dt: Option<f64>) -> Self {
                $ty { inner, dt }
            }
        }

        #[pymethods]
        impl $ty {
            #[getter]
            fn $strong(&self) -> bool {
                self.inner.holds
            }
            #[getter]
            fn $weak(&self) -> bool {
                self.inner.weakly_holds
            }
            #[doc = concat!("`\"", $st_strong, "\"`, `\"", $st_weak, "\"` (only the weak form holds) or `\"", $st_none, "\"`.")]
            #[getter]
            fn status(&self) -> &'static str {
                if self.inner.holds {
                    $st_strong
                } else if self.inner.weakly_holds {
                    $st_weak
                } else {
                    $st_none
                }
            }
            #[getter]
            fn states(&self) -> usize {
                self.inner.states
            }
            #[getter]
            fn dt(&self) -> Option<f64> {
                self.dt
            }
            #[getter]
            fn matrix_rank(&self) -> RankReport {
                RankReport { inner: self.inner.matrix_rank.clone() }
            }
            #[getter]
            fn modes(&self) -> Vec<ModeReport> {
                self.inner.modes.iter().map(|m| ModeReport { inner: m.clone() }).collect()
            }
            #[getter]
            fn staircase_order(&self) -> usize {
                self.inner.staircase_order
            }
            #[getter]
            fn hidden_modes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
                complex_array(py, &self.inner.hidden_modes)
            }
            #[getter]
            fn offending_modes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<numpy::Complex64>> {
                complex_array(py, &self.inner.offending_modes)
            }
            #[getter]
            fn stability_margin(&self) -> f64 {
                self.inner.stability_margin
            }
            #[getter]
            fn stability_tolerance(&self) -> f64 {
                self.inner.stability_tolerance
            }
            #[getter]
            fn min_mode_sigma(&self) -> f64 {
                self.inner.min_mode_sigma
            }
            #[getter]
            fn warnings(&self) -> Vec<String> {
                self.inner.warnings.iter().map(|w| w.to_string()).collect()
            }
            /// How far to trust the verdict: `"clear"`, `"ill_conditioned"` (the Kalman matrix is
            /// badly conditioned) or `"ambiguous"` (the rank tests disagree; see the warnings).
            #[getter]
            fn confidence(&self) -> &'static str {
                self.inner.status.kind()
            }
            fn __repr__(&self) -> String {
                let domain = match self.inner.domain {
                    TimeDomain::Continuous => "continuous".to_string(),
                    TimeDomain::Discrete => format!("dt={}", self.dt.unwrap_or(f64::NAN)),
                };
                format!(
                    "{}({}={}, {}={}, states={}, staircase_order={}, min_mode_sigma={:.3e}, {}, warnings={})",
                    $pyname,
                    stringify!($strong),
                    if self.inner.holds { "True" } else { "False" },
                    stringify!($weak),
                    if self.inner.weakly_holds { "True" } else { "False" },
                    self.inner.states,
                    self.inner.staircase_order,
                    self.inner.min_mode_sigma,
                    domain,
                    self.inner.warnings.len()
                )
            }
        }
    };
}

pair_report!(
    ObservabilityReport,
    "ObservabilityReport",
    observable,
    detectable,
    "observable",
    "detectable",
    "undetectable"
);
pair_report!(
    ControllabilityReport,
    "ControllabilityReport",
    controllable,
    stabilizable,
    "controllable",
    "stabilizable",
    "unstabilizable"
);

/// Friction of a modelled joint, from the URDF `<dynamics>`.
#[pyclass(name = "JointFriction", module = "luenberger", frozen, get_all)]
pub struct JointFriction {
    joint: String,
    viscous: f64,
    coulomb: f64,
}

#[pymethods]
impl JointFriction {
    fn __repr__(&self) -> String {
        format!("JointFriction(joint={:?}, viscous={}, coulomb={})", self.joint, self.viscous, self.coulomb)
    }
}

/// A joint held fixed by the linearization.
#[pyclass(name = "LockedJoint", module = "luenberger", frozen, get_all)]
pub struct LockedJoint {
    joint: String,
    position: f64,
}

#[pymethods]
impl LockedJoint {
    fn __repr__(&self) -> String {
        format!("LockedJoint(joint={:?}, position={})", self.joint, self.position)
    }
}

/// A linearized robot: the continuous model in deviation coordinates and what it rests on.
#[pyclass(name = "Linearization", module = "luenberger", frozen, get_all)]
pub struct Linearization {
    #[pyo3(name = "A")]
    a: Py<PyArray2<f64>>,
    #[pyo3(name = "B")]
    b: Py<PyArray2<f64>>,
    #[pyo3(name = "C")]
    c: Py<PyArray2<f64>>,
    #[pyo3(name = "D")]
    d: Py<PyArray2<f64>>,
    x0: Py<PyArray1<f64>>,
    u0: Py<PyArray1<f64>>,
    y0: Py<PyArray1<f64>>,
    drift: Py<PyArray1<f64>>,
    qdd0: Py<PyArray1<f64>>,
    equilibrium: bool,
    drift_norm_inf: f64,
    tau0_source: &'static str,
    damping: &'static str,
    coordinates: Vec<String>,
    measured: Vec<String>,
    friction: Vec<Py<JointFriction>>,
    locked: Vec<Py<LockedJoint>>,
}

impl Linearization {
    /// Takes the linearization by value: its matrices go to numpy without a copy (a 1000-link
    /// chain's `A` alone is 32 MB).
    pub(crate) fn new(py: Python<'_>, lin: luenberger_robot::Linearization) -> PyResult<Self> {
        use luenberger_robot::{Damping, Tau0Source};
        let (n, m, p) = (lin.system.states(), lin.system.inputs(), lin.system.outputs());
        let (a, b, c, d, op) = lin.system.into_parts();
        let op = op.as_ref();
        let vector = |v: Option<&luenberger::DVector<f64>>, len: usize| -> Py<PyArray1<f64>> {
            match v {
                Some(v) => float_array(py, v.as_slice()).unbind(),
                None => float_array(py, &vec![0.0; len]).unbind(),
            }
        };
        Ok(Linearization {
            a: crate::into_py(py, a)?.unbind(),
            b: crate::into_py(py, b)?.unbind(),
            c: crate::into_py(py, c)?.unbind(),
            d: crate::into_py(py, d)?.unbind(),
            x0: vector(op.map(|o| &o.x), n),
            u0: vector(op.map(|o| &o.u), m),
            y0: vector(op.map(|o| &o.y), p),
            drift: vector(op.map(|o| &o.drift), n),
            qdd0: float_array(py, lin.qdd0.as_slice()).unbind(),
            equilibrium: lin.equilibrium,
            drift_norm_inf: lin.drift_norm_inf,
            tau0_source: match lin.tau0_source {
                Tau0Source::GravityCompensation => "gravity_compensation",
                Tau0Source::Given => "given",
            },
            damping: match lin.damping {
                Damping::Viscous => "viscous",
                Damping::RigidBody => "rigid_body",
            },
            coordinates: lin.coordinates,
            measured: lin.measured,
            friction: lin
                .friction
                .iter()
                .map(|f| {
                    Py::new(
                        py,
                        JointFriction { joint: f.joint.clone(), viscous: f.viscous, coulomb: f.coulomb },
                    )
                })
                .collect::<PyResult<_>>()?,
            locked: lin
                .locked
                .iter()
                .map(|l| Py::new(py, LockedJoint { joint: l.name.clone(), position: l.position }))
                .collect::<PyResult<_>>()?,
        })
    }
}

#[pymethods]
impl Linearization {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Linearization(states={}, inputs={}, outputs={}, equilibrium={}, tau0_source={:?}, coordinates={:?})",
            self.a.bind(py).shape()[0],
            self.b.bind(py).shape()[1],
            self.c.bind(py).shape()[0],
            if self.equilibrium { "True" } else { "False" },
            self.tau0_source,
            self.coordinates
        )
    }
}
