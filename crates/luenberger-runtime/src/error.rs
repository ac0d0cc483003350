//! The runtime's error type: construction and configuration only. The step functions do not fail;
//! they report faults as a [`StepStatus`](crate::StepStatus).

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
    /// Run-time-sized types: a flat (row-major) slice with the wrong number of entries for the
    /// sizes given.
    Length {
        /// Which matrix or vector.
        what: &'static str,
        /// Entries expected (rows x columns).
        expected: usize,
        /// Entries found.
        actual: usize,
    },
    /// A saturation bound pair that is NaN or has `lower > upper`.
    InvalidLimits {
        /// The input index.
        input: usize,
    },
    /// A measurement range bound pair that is NaN or has `lower > upper`.
    InvalidRange {
        /// The output index.
        output: usize,
    },
    /// An innovation gate that is negative or NaN (`0` means no gate).
    InvalidGate,
    /// Run-time-sized types: the storage for the given sizes could not be allocated (or its size
    /// overflows `usize`).
    Allocation {
        /// Number of scalar entries requested.
        entries: usize,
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
            RuntimeError::Length { what, expected, actual } => {
                write!(f, "{what} has {actual} entries, expected {expected}")
            }
            RuntimeError::InvalidLimits { input } => {
                write!(f, "saturation limits of input {input} are NaN or have lower > upper")
            }
            RuntimeError::InvalidRange { output } => {
                write!(f, "measurement range of output {output} is NaN or has lower > upper")
            }
            RuntimeError::InvalidGate => f.write_str("the innovation gate must be 0 (none) or positive"),
            RuntimeError::Allocation { entries } => {
                write!(f, "could not allocate storage for {entries} entries")
            }
        }
    }
}

impl core::error::Error for RuntimeError {}
