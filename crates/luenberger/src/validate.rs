//! Checks done at the door: shapes, emptiness, finiteness. Every public constructor and design
//! function runs its inputs through these before trusting them.

use crate::error::{Error, Result};
use nalgebra::{Complex, DMatrix, DVector};

/// Fails with [`Error::NonFinite`] at the first NaN or infinite entry (row-major scan order).
pub fn finite(what: &'static str, m: &DMatrix<f64>) -> Result<()> {
    // The common case in storage order (contiguous, column-major); only a failing matrix is
    // walked again by rows, so the entry reported is still the first in reading order.
    if m.iter().all(|v| v.is_finite()) {
        return Ok(());
    }
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            let value = m[(i, j)];
            if !value.is_finite() {
                return Err(Error::NonFinite { what, row: i, col: j, value });
            }
        }
    }
    Ok(())
}

/// Fails with [`Error::NonFinite`] (column 0) at the first NaN or infinite entry of a vector.
pub fn finite_vector(what: &'static str, v: &DVector<f64>) -> Result<()> {
    for (i, &value) in v.iter().enumerate() {
        if !value.is_finite() {
            return Err(Error::NonFinite { what, row: i, col: 0, value });
        }
    }
    Ok(())
}

/// Fails with [`Error::Empty`] when the matrix has no rows or no columns.
pub fn non_empty(what: &'static str, m: &DMatrix<f64>) -> Result<()> {
    if m.nrows() == 0 || m.ncols() == 0 {
        return Err(Error::Empty { what });
    }
    Ok(())
}

/// Fails with [`Error::Shape`] unless the matrix is square; non-empty is checked too.
pub fn square(what: &'static str, m: &DMatrix<f64>) -> Result<usize> {
    non_empty(what, m)?;
    if m.nrows() != m.ncols() {
        return Err(shape(what, "square".to_string(), m));
    }
    Ok(m.nrows())
}

/// Fails with [`Error::Shape`] unless `m.nrows() == rows` (when given) and `m.ncols() == cols`
/// (when given). `hint` says where the expected size comes from, for the message.
pub fn dims(
    what: &'static str,
    m: &DMatrix<f64>,
    rows: Option<usize>,
    cols: Option<usize>,
    hint: &str,
) -> Result<()> {
    let rows_ok = rows.is_none_or(|r| m.nrows() == r);
    let cols_ok = cols.is_none_or(|c| m.ncols() == c);
    if rows_ok && cols_ok {
        return Ok(());
    }
    let fmt = |d: Option<usize>| d.map_or("?".to_string(), |d| d.to_string());
    Err(shape(what, format!("{}x{} ({hint})", fmt(rows), fmt(cols)), m))
}

fn shape(what: &'static str, expected: String, m: &DMatrix<f64>) -> Error {
    Error::Shape { what, expected, actual_rows: m.nrows(), actual_cols: m.ncols() }
}

/// Fails with [`Error::SampleTime`] unless `ts` is positive and finite.
pub fn sample_time(ts: f64) -> Result<f64> {
    if ts.is_finite() && ts > 0.0 {
        Ok(ts)
    } else {
        Err(Error::SampleTime(ts))
    }
}

/// Fails with [`Error::NonFinitePole`] at the first NaN or infinite pole.
pub fn finite_poles(poles: &[Complex<f64>]) -> Result<()> {
    for (index, &pole) in poles.iter().enumerate() {
        if !(pole.re.is_finite() && pole.im.is_finite()) {
            return Err(Error::NonFinitePole { index, pole });
        }
    }
    Ok(())
}
