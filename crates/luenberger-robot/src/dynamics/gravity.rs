//! Gravity `g(q)` and Coriolis/centrifugal `C(q, q̇) q̇` terms, from RNEA with zero acceleration.

use super::rnea::rnea_in_place;
use super::{
    base_acceleration, check_vector, check_workspace, expand_positions, expand_rates, kinematics,
    reduce_forces,
};
use crate::error::Result;
use crate::model::Model;
use crate::workspace::Workspace;
use nalgebra::{DVector, Vector6};

/// Generalized gravity `g(q)`: the joint forces that hold the robot still at `q`.
///
/// # Errors
/// [`crate::RobotError::Length`] / [`crate::RobotError::InvalidValue`] for a bad `q`;
/// [`crate::RobotError::WorkspaceMismatch`].
pub fn gravity(model: &Model, ws: &mut Workspace, q: &DVector<f64>) -> Result<DVector<f64>> {
    check_workspace(model, ws)?;
    check_vector("q", q, model.dof())?;
    expand_positions(model, q, &mut ws.qt);
    ws.vt.fill(0.0);
    ws.at.fill(0.0);
    kinematics(model, ws);
    rnea_in_place(model, ws, &base_acceleration(model));
    let mut g = DVector::zeros(model.dof());
    reduce_forces(model, &ws.taut, &mut g);
    Ok(g)
}

/// Coriolis and centrifugal forces `C(q, q̇) q̇`: RNEA at zero acceleration with gravity left out
/// (computed directly, not as a difference, so no accuracy is lost to cancellation).
///
/// # Errors
/// As [`gravity`], plus the same checks on `v`.
pub fn coriolis(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<DVector<f64>> {
    check_workspace(model, ws)?;
    check_vector("q", q, model.dof())?;
    check_vector("v", v, model.dof())?;
    expand_positions(model, q, &mut ws.qt);
    expand_rates(model, v, &mut ws.vt);
    ws.at.fill(0.0);
    kinematics(model, ws);
    rnea_in_place(model, ws, &Vector6::zeros());
    let mut c = DVector::zeros(model.dof());
    reduce_forces(model, &ws.taut, &mut c);
    Ok(c)
}
