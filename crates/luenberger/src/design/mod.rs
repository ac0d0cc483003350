//! Stage 4, design: pole placement (robust, Schur, Ackermann), observer gains by duality
//! (predictor and current forms), state feedback and reduced-order observers, Riccati equations
//! (DARE/CARE), LQR, steady-state Kalman gains and the speed/noise tuning sweep, and the design
//! results as plain data. The runtime crate consumes these results through one checked
//! conversion ([`crate::deploy`]).

mod kalman;
mod lqr;
pub(crate) mod observer;
pub(crate) mod pole_placement;
pub(crate) mod reduced_order;
mod riccati;
pub(crate) mod state_feedback;
mod tuning;

pub use self::kalman::*;
pub use self::lqr::*;
pub use self::observer::*;
pub use self::pole_placement::*;
pub use self::reduced_order::*;
pub use self::riccati::*;
pub use self::state_feedback::*;
pub use self::tuning::*;

use crate::model::StateSpace;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// Which observer equations the gain is meant for. An enum, never a bool.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObserverForm {
    /// `x̂[k+1] = Ad x̂[k] + Bd u[k] + L (y[k] − C x̂[k] − D u[k])`; error dynamics `Ad − L C`.
    /// In continuous time this is the only form: `dx̂/dt = A x̂ + B u + L (y − C x̂ − D u)`.
    Predictor,
    /// `x̄ = Ad x̂[k−1] + Bd u[k−1]`, `x̂[k] = x̄ + M (y[k] − C x̄ − D u[k])`; error dynamics
    /// `(I − M C) Ad`, poles placed on the pair `(Ad, C Ad)`. Discrete time only.
    Current,
}

impl ObserverForm {
    /// Accepted names, as listed in error messages.
    pub const NAMES: &'static str = "predictor, current (filter)";

    /// The canonical name (the one design files and Python use).
    pub fn name(self) -> &'static str {
        match self {
            ObserverForm::Predictor => "predictor",
            ObserverForm::Current => "current",
        }
    }
}

impl std::fmt::Display for ObserverForm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for ObserverForm {
    type Err = crate::Error;

    /// Parses a form name (case-insensitive): `"predictor"`, or `"current"` (also `"filter"`,
    /// the Kalman-filter name of the same equations). The one parser for the CLI, design files
    /// and Python.
    fn from_str(s: &str) -> crate::Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "predictor" => Ok(ObserverForm::Predictor),
            "current" | "filter" => Ok(ObserverForm::Current),
            _ => Err(crate::Error::UnknownMethod {
                what: "observer form",
                name: s.to_string(),
                expected: ObserverForm::NAMES.to_string(),
            }),
        }
    }
}

/// Pole-placement algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PlacementMethod {
    /// Robust where it applies, Schur when a multiplicity exceeds rank(B); single input uses a
    /// numerically stable method (not Ackermann).
    #[default]
    Auto,
    /// Eigenstructure assignment minimizing the eigenvector condition number (KNV / Tits–Yang).
    Robust,
    /// Varga's Schur method: repeated poles beyond rank(B), partial placement.
    Schur,
    /// Ackermann's formula: single input only, numerically poor, kept as a test oracle.
    Ackermann,
    /// Not a placement: the gain came from a Riccati equation (LQR, Kalman; see
    /// [`crate::design::dare`]); `requested` and `achieved` in the report are the optimal poles. Refused by
    /// [`crate::place`].
    Riccati,
}

/// What a pole placement achieved, next to the gain. A status, not an error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlacementReport {
    /// The poles asked for, in the order given.
    pub requested: Vec<Complex<f64>>,
    /// Eigenvalues of the closed loop, matched pairwise to `requested` (same index).
    pub achieved: Vec<Complex<f64>>,
    /// Largest `|achieved − requested| / max(1, |requested|)` over the matched pairs; for a
    /// cluster of k ≥ 2 requested poles that coincide (within the multiplicity tolerance), the
    /// relative error of the coefficients of the cluster's monic polynomial `∏ (z − λ_i)` instead:
    /// `max_j |c_j(achieved) − c_j(requested)| / (C(k, j) max(1, |λ̄|)^j)`. The eigenvalues of a
    /// Jordan block are only computable to about `eps^(1/k)`, its characteristic polynomial to
    /// working precision.
    #[serde(with = "crate::analysis::non_finite_as_string")]
    pub max_relative_pole_error: f64,
    /// Condition number κ₂(X) of the closed-loop eigenvector matrix (robustness; 1 is ideal).
    /// `inf` for a defective closed loop (in JSON the string `"inf"`, see
    /// [`crate::analysis::non_finite_as_string`]).
    #[serde(with = "crate::analysis::non_finite_as_string")]
    pub eigenvector_condition: f64,
    /// Frobenius norm of the gain.
    pub gain_norm: f64,
    /// Iterations spent by an iterative method (0 for direct methods).
    pub iterations: usize,
    /// The method actually used (Auto resolved).
    pub method: PlacementMethod,
    /// How far to trust the result: the most serious condition among `warnings`
    /// ([`PlacementStatus::from_warnings`]).
    pub status: PlacementStatus,
    /// Typed warnings: not converged within the bound, ill-conditioned result, unstable requested
    /// observer poles, ... (each with a `Display`; serialized with `kind` and `message`).
    #[serde(with = "crate::warning::serde_list")]
    pub warnings: Vec<PlacementWarning>,
}

impl PlacementReport {
    /// Adds a warning and updates [`PlacementReport::status`].
    pub fn warn(&mut self, warning: PlacementWarning) {
        self.warnings.push(warning);
        self.status = PlacementStatus::from_warnings(&self.warnings);
    }
}

/// A state-feedback gain `K` for `u = −K x` (closed loop `A − B K`), with the model it was designed on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateFeedbackDesign {
    /// The gain K (inputs x states).
    #[serde(with = "crate::serde_rows::matrix")]
    pub gain: DMatrix<f64>,
    /// The model (with its operating point, if any).
    pub model: StateSpace,
    /// How well the poles were placed.
    pub report: PlacementReport,
}

/// An observer gain with its form and model: `L` (states x outputs) for the predictor form, `M`
/// for the current form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObserverDesign {
    /// The gain L (predictor) or M (current), states x outputs.
    #[serde(with = "crate::serde_rows::matrix")]
    pub gain: DMatrix<f64>,
    /// Which observer equations `gain` belongs to.
    pub form: ObserverForm,
    /// The model (with its operating point, if any).
    pub model: StateSpace,
    /// How well the error-dynamics poles were placed.
    pub report: PlacementReport,
}
