//! The runtime's error type: construction-time only. The step functions cannot fail.

use core::fmt;

/// Why a runtime object could not be built. Carries the numbers that explain it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum RuntimeError {
    /// A matrix or vector entry is NaN or infinite.
    NonFinite {
        /// Which matrix or vector (e.g. `"A"`, `"operating point x0"`).
        what: &'static str,
        /// Row of the first non-finite entry (row-major scan).
        row: usize,
        /// Column of the first non-finite entry (0 for vectors).
        col: usize,
    },
    /// Sizes that the type system cannot tie together (e.g. the reduced-order observer's
    /// `NX = NY + NZ`), or a conversion from a dynamically sized design of the wrong size.
    Dimension {
        /// Which matrix or size.
        what: &'static str,
        /// Expected rows.
        expected_rows: usize,
        /// Expected columns.
        expected_cols: usize,
        /// Rows found.
        actual_rows: usize,
        /// Columns found.
        actual_cols: usize,
    },
    /// A saturation bound pair that is NaN or has `lower > upper`.
    InvalidLimits {
        /// The input index.
        input: usize,
    },
}

impl fmt::Display for RuntimeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            RuntimeError::NonFinite { what, row, col } => {
                write!(f, "{what} has a non-finite entry at ({row}, {col})")
            }
            RuntimeError::Dimension { what, expected_rows, expected_cols, actual_rows, actual_cols } => {
                write!(
                    f,
                    "{what} has shape {actual_rows}x{actual_cols}, expected {expected_rows}x{expected_cols}"
                )
            }
            RuntimeError::InvalidLimits { input } => {
                write!(f, "saturation limits of input {input} are NaN or have lower > upper")
            }
        }
    }
}

impl core::error::Error for RuntimeError {}
