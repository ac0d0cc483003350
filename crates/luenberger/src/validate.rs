//! Checks done at the door: shapes, emptiness, finiteness. Every public constructor and design
//! function runs its inputs through these before trusting them.

use crate::error::{Error, Result};
use nalgebra::{Complex, DMatrix, DVector};

/// Fails with [`Error::NonFinite`] at the first NaN or infinite entry (row-major scan order).
pub fn finite(what: &'static str, m: &DMatrix<f64>) -> Result<()> {
    // The common case on the contiguous storage (column-major); only a failing matrix is walked
    // again by rows, so the entry reported is still the first in reading order.
    if all_finite(m.as_slice()) {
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

/// True when every entry is finite: a branch-free test per block of entries (it vectorizes),
/// stopping at the first block with a NaN or an infinity. About one instruction per entry,
/// against about fourteen for the matrix's element iterator (a 1000-link linearization checks
/// 9 M entries).
fn all_finite(s: &[f64]) -> bool {
    let serial = |s: &[f64]| s.chunks(64).all(|block| block.iter().fold(true, |ok, v| ok & v.is_finite()));
    if s.len() < PARALLEL_FINITE_FROM {
        return serial(s);
    }
    // A large matrix is read at memory bandwidth; the threads share it out.
    use rayon::prelude::*;
    s.par_chunks(PARALLEL_FINITE_FROM / 4).all(serial)
}

/// From this many entries (8 MiB) [`all_finite`] reads the slice on rayon's threads.
const PARALLEL_FINITE_FROM: usize = 1 << 20;

/// Fails with [`Error::NonFinite`] (column 0) at the first NaN or infinite entry of a vector.
pub fn finite_vector(what: &'static str, v: &DVector<f64>) -> Result<()> {
    if all_finite(v.as_slice()) {
        return Ok(());
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finite_reports_the_first_bad_entry_in_reading_order_wherever_it_lies() {
        // 9 x 20 = 180 entries: three storage blocks of 64, the last one partial.
        let clean = DMatrix::from_fn(9, 20, |i, j| (i * 20 + j) as f64 - 90.0);
        assert!(finite("A", &clean).is_ok());
        for &(i, j, value) in
            &[(0, 0, f64::NAN), (8, 19, f64::INFINITY), (3, 7, f64::NEG_INFINITY), (8, 7, f64::NAN)]
        {
            let mut m = clean.clone();
            m[(i, j)] = value;
            match finite("A", &m) {
                Err(Error::NonFinite { what: "A", row, col, .. }) => assert_eq!((row, col), (i, j)),
                other => panic!("({i}, {j}): {other:?}"),
            }
        }
        // Two bad entries: the one first by rows is reported, though the other is first in storage.
        let mut m = clean.clone();
        m[(5, 0)] = f64::NAN;
        m[(0, 12)] = f64::INFINITY;
        assert!(matches!(finite("A", &m), Err(Error::NonFinite { row: 0, col: 12, .. })));
        let mut v = DVector::from_element(130, 1.0);
        assert!(finite_vector("x", &v).is_ok());
        v[129] = f64::NAN;
        assert!(matches!(finite_vector("x", &v), Err(Error::NonFinite { row: 129, col: 0, .. })));
    }
}
