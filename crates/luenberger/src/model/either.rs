//! A state-space model in either time domain.

use crate::model::{ContinuousStateSpace, DiscreteStateSpace};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// A state-space model in either time domain, for the designs and analyses that accept both
/// (formerly `luenberger::Model`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "domain", rename_all = "snake_case")]
pub enum StateSpace {
    /// Continuous time.
    Continuous(ContinuousStateSpace),
    /// Discrete time, with its sample time.
    Discrete(DiscreteStateSpace),
}

impl StateSpace {
    /// State matrix A.
    pub fn a(&self) -> &DMatrix<f64> {
        match self {
            StateSpace::Continuous(s) => s.a(),
            StateSpace::Discrete(s) => s.a(),
        }
    }
    /// Input matrix B.
    pub fn b(&self) -> &DMatrix<f64> {
        match self {
            StateSpace::Continuous(s) => s.b(),
            StateSpace::Discrete(s) => s.b(),
        }
    }
    /// Output matrix C.
    pub fn c(&self) -> &DMatrix<f64> {
        match self {
            StateSpace::Continuous(s) => s.c(),
            StateSpace::Discrete(s) => s.c(),
        }
    }
    /// Feed-through D.
    pub fn d(&self) -> &DMatrix<f64> {
        match self {
            StateSpace::Continuous(s) => s.d(),
            StateSpace::Discrete(s) => s.d(),
        }
    }
    /// True for discrete-time models.
    pub fn is_discrete(&self) -> bool {
        matches!(self, StateSpace::Discrete(_))
    }
}

/// The former name of [`StateSpace`].
#[deprecated(since = "0.1.0", note = "renamed to StateSpace (luenberger_robot::Model is the robot model)")]
pub type Model = StateSpace;
