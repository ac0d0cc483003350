//! Stage 3, analysis: Kalman (controllability/observability) matrices, the PBH test per mode with
//! its margin, detectability and stabilizability, the staircase form, and the Gramians.
//!
//! Reports carry the numbers behind each verdict (singular values, the tolerance used), so a
//! marginal verdict is visible rather than hidden behind a bool.

pub(crate) mod gramian;
pub(crate) mod observability;
mod status;

pub use self::gramian::*;
pub use self::observability::*;
pub use self::status::*;
pub use crate::linalg::{eigenvalues, singular_values};
