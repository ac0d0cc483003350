//! # luenberger
//!
//! Design of state observers and state feedback for robot control: state-space models, exact
//! discretization, observability analysis with margins, robust pole placement by duality,
//! steady-state Kalman gains, and verification of the result.
//!
//! Conventions (see `docs/conventions.md`): state feedback `u = −K x` with closed loop `A − B K`;
//! observer error dynamics `A − L C`; predictor form
//! `x̂[k+1] = Ad x̂[k] + Bd u[k] + L (y[k] − C x̂[k] − D u[k])`; joint-space state order `[q; q̇]`.
#![deny(missing_docs)]

pub mod design;
pub mod discretize;
pub mod error;
pub mod expm;
pub mod gramian;
pub mod linalg;
pub mod observability;
pub mod serde_rows;
pub mod state_space;
pub mod validate;

pub use design::{
    Model, ObserverDesign, ObserverForm, PlacementMethod, PlacementReport, StateFeedbackDesign,
};
pub use error::{Error, Result};
pub use nalgebra::{Complex, DMatrix, DVector};
pub use state_space::{ContinuousStateSpace, DiscreteStateSpace, OperatingPoint};
