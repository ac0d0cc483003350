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

pub mod deploy;
pub mod design;
pub mod discretize;
pub mod domain;
pub mod error;
pub mod expm;
pub mod gramian;
pub mod linalg;
mod lu_blocked;
pub mod observability;
pub mod observer;
pub mod pole_placement;
pub mod reduced_order;
pub mod serde_rows;
pub mod state_feedback;
pub mod state_space;
pub mod validate;
pub mod verify;

pub use design::{
    Model, ObserverDesign, ObserverForm, PlacementMethod, PlacementReport, StateFeedbackDesign,
};
pub use domain::TimeDomain;
pub use error::{Error, Result};
pub use nalgebra::{Complex, DMatrix, DVector};
pub use observer::{deadbeat_observer, faster_poles, observer_gain};
pub use pole_placement::{place, PlaceOptions};
pub use state_feedback::state_feedback;
pub use state_space::{ContinuousStateSpace, DiscreteStateSpace, OperatingPoint};
pub use verify::{
    mismatch_sweep, separation, simulate_observer, simulate_plant, simulate_reduced_observer, Encoder,
    Metrics, Mismatch, Plant, RunStatus, SeparationReport, SimulationOptions, SimulationReport, SweepReport,
};
