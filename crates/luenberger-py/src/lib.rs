//! Python bindings of luenberger (module `luenberger._core`). Thin: every function converts numpy
//! arrays to nalgebra, calls the design crate, and converts back. Argument normalization (lists,
//! 1-D B as a column, 1-D C as a row) and the docstrings users read live in the Python layer
//! `python/luenberger/__init__.py`. Reports cross the boundary as typed classes (`results.rs`)
//! holding the Rust reports; matrices as numpy arrays. Nothing is serialized on the way.

use luenberger::{ContinuousStateSpace, DMatrix};
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
mod analysis;
mod design;
mod observer;
mod results;
mod riccati;
mod robot;
mod simulate;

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
fn err(e: luenberger::Error) -> PyErr {
    LuenbergerError::new_err(e.to_string())
}

fn mat(a: &Array2<'_>) -> DMatrix<f64> {
    let v = a.as_array();
    DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)])
}

/// Hands an owned matrix to numpy without copying: numpy gets nalgebra's column-major buffer as
/// a Fortran-ordered array (for the large matrices of a linearized robot; small results use
/// [`to_py`]).
fn into_py<'py>(py: Python<'py>, m: DMatrix<f64>) -> PyResult<Out2<'py>> {
    use numpy::ndarray::ShapeBuilder;
    let (rows, cols) = m.shape();
    let data: Vec<f64> = m.data.into();
    let array = numpy::ndarray::Array2::from_shape_vec((rows, cols).f(), data)
        .map_err(|e| LuenbergerError::new_err(format!("internal error: matrix buffer: {e}")))?;
    Ok(numpy::PyArray2::from_owned_array(py, array))
}

/// States from which a design runs with the GIL released ([`without_gil_if_long`]).
const RELEASE_GIL_FROM_STATES: usize = 16;

/// Runs `f` with the GIL released when the problem has at least [`RELEASE_GIL_FROM_STATES`]
/// states, so that other Python threads run meanwhile; a smaller design takes microseconds, less
/// than releasing and taking back the GIL would add to it.
pub(crate) fn without_gil_if_long<T: Send>(py: Python<'_>, states: usize, f: impl FnOnce() -> T + Send) -> T {
    if states >= RELEASE_GIL_FROM_STATES {
        py.detach(f)
    } else {
        f()
    }
}

fn to_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Out2<'py> {
    numpy::ndarray::Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// The runtime observer (`luenberger-runtime`), driven from Python.
#[pyclass(name = "_RuntimeObserver", module = "luenberger._core")]
struct RuntimeObserver {
    inner: Box<dyn observer::StepObserver>,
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
    #[pyo3(signature = (a, b, c, d, gain, form, x0, u0, y0, kernel = "auto"))]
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
        kernel: &str,
    ) -> PyResult<Self> {
        let sys = ContinuousStateSpace::new(mat(&a), mat(&b), mat(&c), d.as_ref().map(mat)).map_err(err)?;
        let (nx, nu, ny) = (sys.states(), sys.inputs(), sys.outputs());
        let l = mat(&gain);
        luenberger::validate::dims("L", &l, Some(nx), Some(ny), "states x outputs").map_err(err)?;
        luenberger::validate::finite("L", &l).map_err(err)?;
        let form = match form.parse::<luenberger::ObserverForm>().map_err(err)? {
            luenberger::ObserverForm::Predictor => luenberger_runtime::ObserverForm::Predictor,
            luenberger::ObserverForm::Current => luenberger_runtime::ObserverForm::Current,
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
        let inner = match kernel {
            "auto" => observer::make(&parts),
            "dynamic" => observer::build_dyn(&parts),
            "fixed" => observer::compiled(&parts).ok_or_else(|| {
                LuenbergerError::new_err(format!(
                    "no fixed-size runtime observer is compiled for {nx} states, {nu} inputs, {ny} outputs; \
                     use kernel=\"auto\" or \"dynamic\""
                ))
            })?,
            other => {
                return Err(LuenbergerError::new_err(format!(
                    "unknown kernel `{other}`; expected one of: auto, fixed, dynamic"
                )))
            }
        }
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

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("LuenbergerError", m.py().get_type::<LuenbergerError>())?;
    m.add_function(wrap_pyfunction!(analysis::validate_state_space, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::c2d, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::ctrb, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::obsv, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::observability_report, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::controllability_report, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::joint_model, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::second_order_model, m)?)?;
    m.add_function(wrap_pyfunction!(design::place, m)?)?;
    m.add_function(wrap_pyfunction!(design::place_default, m)?)?;
    m.add_class::<RuntimeObserver>()?;
    m.add_function(wrap_pyfunction!(robot::linearize_urdf, m)?)?;
    m.add_function(wrap_pyfunction!(design::observer_gain, m)?)?;
    m.add_function(wrap_pyfunction!(design::reduced_observer_gain, m)?)?;
    m.add_function(wrap_pyfunction!(design::faster_poles, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(design::_bench_place_rust, m)?)?;
    m.add_function(wrap_pyfunction!(robot::_bench_linearize_rust, m)?)?;
    m.add_class::<results::PlacementResult>()?;
    m.add_class::<results::ReducedObserverResult>()?;
    m.add_class::<results::ObservabilityReport>()?;
    m.add_class::<results::ControllabilityReport>()?;
    m.add_class::<results::RankReport>()?;
    m.add_class::<results::ModeReport>()?;
    m.add_class::<results::Linearization>()?;
    m.add_class::<results::JointFriction>()?;
    m.add_class::<results::LockedJoint>()?;
    m.add_function(wrap_pyfunction!(riccati::riccati, m)?)?;
    m.add_function(wrap_pyfunction!(riccati::kalman_gains, m)?)?;
    m.add_class::<riccati::KalmanResult>()?;
    Ok(())
}
