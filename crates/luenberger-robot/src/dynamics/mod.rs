//! Joint-space rigid-body dynamics `M(q) q̈ + C(q, q̇) q̇ + g(q) = τ`, one algorithm per file
//! (Featherstone 2008; Carpentier & Mansard 2018 for the derivatives).
//!
//! The algorithms work in the base (world) frame, which is what makes the analytic derivatives
//! short; the forward dynamics of [`aba`] (the simulation's hot path) works in each body's
//! joint-axis frame, where the motion subspace is a unit vector and the body inertias are
//! constants. The public functions take the model's generalized coordinates (modelled joints) and
//! return owned results; the `*_in_place` internals fill a [`Workspace`] and never allocate.
//!
//! Gravity enters as a base acceleration `a₀ = −g` (Featherstone's trick), so RNEA's τ includes
//! `g(q)`. None of these rigid-body algorithms includes the URDF `<dynamics>` damping (as in
//! Pinocchio); [`derivatives::Damping::Viscous`] adds it where asked.

pub mod aba;
pub(crate) mod articulated;
pub mod crba;
pub mod derivatives;
pub mod gravity;
pub mod rnea;

use crate::error::{Result, RobotError};
use crate::model::Model;
use crate::spatial::{spatial, InertiaParams, Transform};
use crate::workspace::Workspace;
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

/// Checks that the workspace belongs to a model of this shape.
pub(crate) fn check_workspace(model: &Model, ws: &Workspace) -> Result<()> {
    if ws.fits(model) {
        Ok(())
    } else {
        Err(RobotError::WorkspaceMismatch { workspace: ws.ntree, model: model.joints.len() })
    }
}

/// Checks length and finiteness of a joint-space vector.
pub(crate) fn check_vector(what: &'static str, x: &DVector<f64>, n: usize) -> Result<()> {
    if x.len() != n {
        return Err(RobotError::Length { what, expected: n, actual: x.len() });
    }
    if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(RobotError::InvalidValue {
            what: format!("{what}[{i}]"),
            value: *v,
            reason: "must be finite".into(),
        });
    }
    Ok(())
}

/// Base acceleration that stands for gravity.
pub(crate) fn base_acceleration(model: &Model) -> Vector6<f64> {
    spatial(&Vector3::zeros(), &(-model.gravity))
}

/// Tree-joint positions from coordinates (`q_k = multiplier · q[c] + offset`).
pub(crate) fn expand_positions(model: &Model, q: &DVector<f64>, out: &mut [f64]) {
    for (o, j) in out.iter_mut().zip(&model.joints) {
        *o = j.multiplier * q.get(j.coordinate).copied().unwrap_or(0.0) + j.offset;
    }
}

/// Tree-joint rates from coordinate rates (no offset).
pub(crate) fn expand_rates(model: &Model, v: &DVector<f64>, out: &mut [f64]) {
    for (o, j) in out.iter_mut().zip(&model.joints) {
        *o = j.multiplier * v.get(j.coordinate).copied().unwrap_or(0.0);
    }
}

/// Generalized forces from tree-joint forces (`Gᵀ τ_tree`).
pub(crate) fn reduce_forces(model: &Model, tree: &[f64], out: &mut DVector<f64>) {
    out.fill(0.0);
    for (t, j) in tree.iter().zip(&model.joints) {
        if let Some(o) = out.get_mut(j.coordinate) {
            *o += j.multiplier * t;
        }
    }
}

/// `Gᵀ X G` for a tree-size matrix.
pub(crate) fn reduce_matrix(model: &Model, tree: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    if !model.has_followers {
        out.copy_from(tree);
        return;
    }
    out.fill(0.0);
    for (i, ji) in model.joints.iter().enumerate() {
        for (k, jk) in model.joints.iter().enumerate() {
            out[(ji.coordinate, jk.coordinate)] += ji.multiplier * jk.multiplier * tree[(i, k)];
        }
    }
}

/// Poses, world-frame motion subspaces and world-frame inertias from `ws.qt`.
pub(crate) fn kinematics(model: &Model, ws: &mut Workspace) {
    for (k, j) in model.joints.iter().enumerate() {
        let parent = match j.parent {
            Some(p) => ws.pose[p],
            None => Transform::identity(),
        };
        let pose = parent.compose(&j.placement).compose(&j.motion(ws.qt[k]));
        ws.s[k] = pose.act_motion(&j.subspace_local());
        ws.inertia[k] = InertiaParams::from_inertia(&j.inertia.transformed(&pose));
        ws.pose[k] = pose;
    }
}
