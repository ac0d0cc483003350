//! # luenberger
//!
//! Design of state observers and state feedback for robot control: state-space models, exact
//! discretization, observability analysis with margins, robust pole placement by duality,
//! and verification of the result.
//!
//! Conventions (see `docs/conventions.md`): state feedback `u = −K x` with closed loop `A − B K`;
//! observer error dynamics `A − L C`; predictor form
//! `x̂[k+1] = Ad x̂[k] + Bd u[k] + L (y[k] − C x̂[k] − D u[k])`; joint-space state order `[q; q̇]`.
//!
//! The modules follow the data flow, one folder per stage, each depending only on the stages
//! before it (see `docs/architecture.md`):
//!
//! | stage | module | what |
//! |---|---|---|
//! | 1 | [`model`] | continuous and discrete state-space types, operating point, time domain |
//! | 2 | [`discretize`](mod@discretize) | matrix exponential; ZOH, FOH, Tustin, Euler |
//! | 3 | [`analysis`] | Kalman matrices, PBH per mode, staircase, Gramians |
//! | 4 | [`design`] | pole placement, observer and state-feedback gains, reduced-order observers |
//! | 5 | [`verify`] | separation check and simulation |
//! | 6 | [`deploy`] | the checked conversion into the `no_std` runtime |
//!
//! Every pipeline verb is also at the crate root: [`discretize()`], [`observability`],
//! [`controllability`], [`place`], [`observer_gain`], [`state_feedback`],
//! [`reduced_order_observer`], [`separation`], [`simulate_observer`].
#![deny(missing_docs)]

pub mod analysis;
pub mod deploy;
pub mod design;
pub mod discretize;
pub mod error;
pub(crate) mod linalg;
pub mod model;
pub mod serde_rows;
pub mod validate;
pub mod verify;
pub mod warning;

pub use analysis::{
    controllability, ctrb, observability, obsv, AnalysisOptions, AnalysisStatus, AnalysisWarning, PairReport,
    Staircase,
};
pub use design::{
    deadbeat_observer, faster_poles, observer_gain, place, reduced_order_observer, state_feedback,
    ObserverDesign, ObserverForm, PlaceOptions, PlacementMethod, PlacementReport, PlacementStatus,
    PlacementWarning, ReducedObserverDesign, StateFeedbackDesign,
};
pub use discretize::{discretize, expm, Method};
pub use error::{Error, Result};
pub use model::{
    joint_model, second_order_model, ContinuousStateSpace, DiscreteStateSpace, OperatingPoint, StateOrder,
    StateSpace, TimeDomain,
};
pub use nalgebra::{Complex, DMatrix, DVector};

/// The former name of [`StateSpace`] (deprecated).
#[allow(deprecated)]
pub use model::Model;
pub use verify::{
    mismatch_sweep, separation, simulate_observer, simulate_plant, simulate_reduced_observer, Encoder,
    Metrics, Mismatch, Plant, RunStatus, SeparationReport, SimulationOptions, SimulationReport, SweepReport,
};
