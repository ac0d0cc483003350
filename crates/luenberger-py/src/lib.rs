//! Python bindings of luenberger (module `luenberger._core`). Thin: every function converts numpy
//! arrays to nalgebra, calls the design crate, and converts back. Argument normalization (lists,
//! 1-D B as a column, 1-D C as a row) and the docstrings users read live in the Python layer
//! `python/luenberger/__init__.py`.

use luenberger::{Complex, DMatrix};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(_core, LuenbergerError, PyValueError, "An error reported by luenberger; the message is the Rust error's.");

fn err(e: luenberger::Error) -> PyErr {
    LuenbergerError::new_err(e.to_string())
}

fn mat(a: &PyReadonlyArray2<'_, f64>) -> DMatrix<f64> {
    let v = a.as_array();
    DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[(i, j)])
}

fn to_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let rows: Vec<Vec<f64>> = (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect();
    if m.nrows() == 0 {
        return PyArray2::zeros(py, [0, m.ncols()], false);
    }
    PyArray2::from_vec2(py, &rows).expect("rows of a matrix have equal length")
}

fn poles(re: &PyReadonlyArray1<'_, f64>, im: &PyReadonlyArray1<'_, f64>) -> PyResult<Vec<Complex<f64>>> {
    let (re, im) = (re.as_array(), im.as_array());
    if re.len() != im.len() {
        return Err(LuenbergerError::new_err("pole real and imaginary parts differ in length"));
    }
    Ok(re.iter().zip(im.iter()).map(|(&r, &i)| Complex::new(r, i)).collect())
}

fn complex_out<'py>(py: Python<'py>, v: &[Complex<f64>]) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
    let re: Vec<f64> = v.iter().map(|c| c.re).collect();
    let im: Vec<f64> = v.iter().map(|c| c.im).collect();
    (PyArray1::from_vec(py, re), PyArray1::from_vec(py, im))
}

/// Checks a state-space quadruple the way every luenberger function does; returns (n, m, p).
#[pyfunction]
#[pyo3(signature = (a, b, c, d=None))]
fn validate_state_space(
    a: PyReadonlyArray2<'_, f64>,
    b: PyReadonlyArray2<'_, f64>,
    c: PyReadonlyArray2<'_, f64>,
    d: Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<(usize, usize, usize)> {
    let sys = luenberger::ContinuousStateSpace::new(mat(&a), mat(&b), mat(&c), d.as_ref().map(mat)).map_err(err)?;
    Ok((sys.states(), sys.inputs(), sys.outputs()))
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("LuenbergerError", m.py().get_type::<LuenbergerError>())?;
    m.add_function(wrap_pyfunction!(validate_state_space, m)?)?;
    let _ = (poles, complex_out, to_py);
    Ok(())
}
