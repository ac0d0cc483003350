//! Articulated-body algorithm: forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`
//! in O(n) (Featherstone 2008, §7.3, world frame). Rigid-body terms only, as Pinocchio's `aba`.

use super::crba::{crba_in_place, invert_mass_in_place};
use super::rnea::rnea_in_place;
use super::{
    base_acceleration, check_vector, check_workspace, expand_positions, expand_rates, kinematics,
    reduce_forces,
};
use crate::error::{Result, RobotError};
use crate::model::Model;
use crate::spatial::{cross_force, cross_motion};
use crate::workspace::Workspace;
use nalgebra::{DVector, Vector6};

/// Forward dynamics: joint accelerations at `(q, v)` under joint forces `tau`.
///
/// A mimic joint that follows a modelled leader couples two bodies through one coordinate,
/// which the articulated-body recursion does not express; for such models the same `q̈` is
/// obtained exactly from `M(q) q̈ = τ − b(q, v)` (CRBA, RNEA and a Cholesky solve).
///
/// # Errors
/// [`RobotError::Length`] / [`RobotError::InvalidValue`] for bad vectors;
/// [`RobotError::WorkspaceMismatch`]; [`RobotError::SingularInertia`] if an articulated
/// inertia pivot is not positive (impossible for validated models).
///
/// # References
/// R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008, §7.3.
pub fn aba(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
) -> Result<DVector<f64>> {
    check_workspace(model, ws)?;
    let n = model.dof();
    check_vector("q", q, n)?;
    check_vector("v", v, n)?;
    check_vector("tau", tau, n)?;
    expand_positions(model, q, &mut ws.qt);
    expand_rates(model, v, &mut ws.vt);
    kinematics(model, ws);
    if model.has_followers {
        ws.at.fill(0.0);
        rnea_in_place(model, ws, &base_acceleration(model));
        reduce_forces(model, &ws.taut, &mut ws.tmp);
        crba_in_place(model, ws);
        invert_mass_in_place(model, ws)?;
        let rhs = tau - &ws.tmp;
        return Ok(&ws.minv * rhs);
    }
    for (t, x) in ws.taut.iter_mut().zip(tau.iter()) {
        *t = *x;
    }
    aba_in_place(model, ws)?;
    Ok(DVector::from_column_slice(&ws.at))
}

/// ABA on the tree from `ws.qt/vt/taut` with kinematics done (no mimic followers); writes the
/// accelerations into `ws.at`.
pub(crate) fn aba_in_place(model: &Model, ws: &mut Workspace) -> Result<()> {
    let nt = model.joints.len();
    for (k, j) in model.joints.iter().enumerate() {
        let vp = match j.parent {
            Some(p) => ws.vel[p],
            None => Vector6::zeros(),
        };
        let s = ws.s[k];
        let vel = vp + s * ws.vt[k];
        ws.c_bias[k] = cross_motion(&vp, &s) * ws.vt[k];
        ws.art_inertia[k] = ws.inertia[k].matrix();
        ws.art_bias[k] = cross_force(&vel, &ws.inertia[k].mul(&vel));
        ws.vel[k] = vel;
    }
    for k in (0..nt).rev() {
        let s = ws.s[k];
        let u = ws.art_inertia[k] * s;
        let d = s.dot(&u);
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return Err(RobotError::SingularInertia { joint: model.joints[k].name.clone(), pivot: d });
        }
        let dinv = 1.0 / d;
        let us = ws.taut[k] - s.dot(&ws.art_bias[k]);
        ws.u_vec[k] = u;
        ws.d_inv[k] = dinv;
        ws.u_scalar[k] = us;
        if let Some(p) = model.joints[k].parent {
            let ia = ws.art_inertia[k] - u * u.transpose() * dinv;
            let pa = ws.art_bias[k] + ia * ws.c_bias[k] + u * (us * dinv);
            ws.art_inertia[p] += ia;
            ws.art_bias[p] += pa;
        }
    }
    let a0 = base_acceleration(model);
    for (k, j) in model.joints.iter().enumerate() {
        let ap = match j.parent {
            Some(p) => ws.acc[p],
            None => a0,
        };
        let a = ap + ws.c_bias[k];
        let qdd = (ws.u_scalar[k] - ws.u_vec[k].dot(&a)) * ws.d_inv[k];
        ws.at[k] = qdd;
        ws.acc[k] = a + ws.s[k] * qdd;
    }
    Ok(())
}
