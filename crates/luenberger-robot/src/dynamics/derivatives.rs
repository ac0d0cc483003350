//! Exact analytic derivatives of inverse and forward dynamics, after Carpentier & Mansard (2018):
//! `∂τ/∂q`, `∂τ/∂q̇` of RNEA and `∂q̈/∂q`, `∂q̈/∂q̇`, `∂q̈/∂τ = M⁻¹` of forward dynamics.
//!
//! Everything is in the base frame. Moving joint `j` by `δq_j` moves its whole subtree rigidly
//! by the screw `S_j δq_j`: quantities fixed to those bodies change by `S_j ×` (motion) or
//! `S_j ×*` (force), and the only remaining terms come from the parent's velocity and
//! acceleration not turning with them. Collecting them gives, with composite (subtree) sums
//! `Iᶜ` (inertia), `İᶜ = Σ (v ×* I − I v ×)`, `hᶜ` (momentum) and `Fᶜ` (force),
//! `Ṡ_j = v_λ(j) × S_j` and `β_j = S_j × a_λ(j) − v_λ(j) × Ṡ_j`:
//!
//! * for `i ≼ j` (i an ancestor of j, or j itself):
//!   `∂τ_i/∂q_j = S_iᵀ (S_j ×* Fᶜ_j + Ṡ_j ×* hᶜ_j + İᶜ_j Ṡ_j − Iᶜ_j β_j)`,
//!   `∂τ_i/∂q̇_j = S_iᵀ (2 Iᶜ_j Ṡ_j + İᶜ_j S_j + S_j ×* hᶜ_j)`;
//! * for `j ≺ i` (j a strict ancestor of i):
//!   `∂τ_i/∂q_j = S_iᵀ (Ṡ_j ×* hᶜ_i + İᶜ_i Ṡ_j − Iᶜ_i β_j)`,
//!   `∂τ_i/∂q̇_j = S_iᵀ (2 Iᶜ_i Ṡ_j + İᶜ_i S_j + S_j ×* hᶜ_i)`;
//! * zero for joints on different branches.
//!
//! Forward dynamics follows from `M q̈ = τ − b`: `∂q̈/∂x = −M⁻¹ ∂τ/∂x` evaluated at the
//! forward-dynamics acceleration, and `∂q̈/∂τ = M⁻¹`. Mimic followers enter through the constant
//! map `G` from coordinates to tree joints: `∂τ/∂q = Gᵀ ∂τ_tree/∂q_tree G`.
//!
//! # References
//! J. Carpentier and N. Mansard, "Analytical derivatives of rigid body dynamics algorithms",
//! Robotics: Science and Systems, 2018.

use super::crba::{crba_in_place, invert_mass_in_place, small_matmul};
use super::rnea::rnea_in_place;
use super::{
    base_acceleration, check_vector, check_workspace, expand_positions, expand_rates, kinematics,
    reduce_forces, reduce_matrix,
};
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{crf_bar_transpose_mul, cross_force, cross_motion};
use crate::workspace::Workspace;
use nalgebra::{DMatrix, DVector, Vector6};

/// Which joint-space terms enter forward dynamics and its derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Damping {
    /// Rigid-body terms only (what Pinocchio's `aba` and `computeABADerivatives` compute).
    RigidBody,
    /// Rigid-body terms plus the URDF viscous damping `−d q̇` of each joint.
    #[default]
    Viscous,
}

/// Derivatives of inverse dynamics: returns `(∂τ/∂q, ∂τ/∂q̇)` of RNEA at `(q, v, a)`.
///
/// Rigid-body terms with gravity, as [`super::rnea::rnea`].
///
/// # Errors
/// As [`super::rnea::rnea`].
///
/// # References
/// Carpentier & Mansard, RSS 2018.
pub fn rnea_derivatives(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    check_workspace(model, ws)?;
    let n = model.dof();
    check_vector("q", q, n)?;
    check_vector("v", v, n)?;
    check_vector("a", a, n)?;
    expand_positions(model, q, &mut ws.qt);
    expand_rates(model, v, &mut ws.vt);
    expand_rates(model, a, &mut ws.at);
    kinematics(model, ws);
    rnea_derivatives_in_place(model, ws);
    Ok((ws.dtau_dq.clone(), ws.dtau_dv.clone()))
}

/// Derivatives of forward dynamics at `(q, v, tau)`, left in the workspace (no allocation):
/// [`Workspace::qdd`], [`Workspace::dqdd_dq`], [`Workspace::dqdd_dv`], [`Workspace::minv`].
///
/// With [`Damping::Viscous`], `q̈ = M⁻¹ (τ − b(q, q̇) − D q̇)` with `D` the diagonal of URDF
/// damping coefficients, so `∂q̈/∂q̇` gains `−M⁻¹ D`.
///
/// # Errors
/// [`crate::RobotError::Length`] / [`crate::RobotError::InvalidValue`] for bad vectors;
/// [`crate::RobotError::WorkspaceMismatch`]; [`crate::RobotError::SingularInertia`].
///
/// # References
/// Carpentier & Mansard, RSS 2018.
pub fn aba_derivatives(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
    damping: Damping,
) -> Result<()> {
    check_workspace(model, ws)?;
    let n = model.dof();
    check_vector("q", q, n)?;
    check_vector("v", v, n)?;
    check_vector("tau", tau, n)?;
    ws.ensure_dense();
    expand_positions(model, q, &mut ws.qt);
    expand_rates(model, v, &mut ws.vt);
    kinematics(model, ws);
    // Bias b(q, v) and M(q)⁻¹.
    ws.at.fill(0.0);
    rnea_in_place(model, ws, &base_acceleration(model));
    reduce_forces(model, &ws.taut, &mut ws.tmp);
    crba_in_place(model, ws);
    invert_mass_in_place(model, ws)?;
    // q̈ = M⁻¹ (τ − b − D v).
    for i in 0..n {
        let mut r = tau[i] - ws.tmp[i];
        if damping == Damping::Viscous {
            r -= viscous(model, i) * v[i];
        }
        ws.tmp[i] = r;
    }
    ws.qdd.gemv(1.0, &ws.minv, &ws.tmp, 0.0);
    // RNEA derivatives at that acceleration.
    expand_rates(model, &ws.qdd, &mut ws.at);
    rnea_derivatives_in_place(model, ws);
    if damping == Damping::Viscous {
        for i in 0..n {
            ws.dtau_dv[(i, i)] += viscous(model, i);
        }
    }
    small_matmul(-1.0, &ws.minv, &ws.dtau_dq, &mut ws.dqdd_dq);
    small_matmul(-1.0, &ws.minv, &ws.dtau_dv, &mut ws.dqdd_dv);
    Ok(())
}

/// Viscous damping of coordinate `i` (multiplier² times the damping of each driven joint).
fn viscous(model: &Model, i: usize) -> f64 {
    model
        .joints
        .iter()
        .filter(|j| j.coordinate == i)
        .map(|j| j.multiplier * j.multiplier * j.properties.damping)
        .sum()
}

/// RNEA and its derivatives on the tree from `ws.qt/vt/at` with kinematics done; fills
/// `ws.taut`, `ws.dtau_dq` and `ws.dtau_dv` (coordinates).
pub(crate) fn rnea_derivatives_in_place(model: &Model, ws: &mut Workspace) {
    ws.ensure_dense();
    let nt = model.joints.len();
    rnea_derivative_terms(model, ws);
    let (dq, dv) = (&mut ws.dtau_dq_tree, &mut ws.dtau_dv_tree);
    dq.fill(0.0);
    dv.fill(0.0);
    for j in 0..nt {
        // i ≼ j: i runs from j up to the root.
        let mut i = Some(j);
        while let Some(a) = i {
            dq[(a, j)] = ws.s[a].dot(&ws.phi[j]);
            dv[(a, j)] = ws.s[a].dot(&ws.gamma[j]);
            i = model.joints[a].parent;
        }
        // j ≺ i with i = this j's descendants is covered from the other side: here i = j, and
        // the strict ancestors of j play the role of the column.
        let mut anc = model.joints[j].parent;
        while let Some(c) = anc {
            dq[(j, c)] = ws.row_r[j].dot(&ws.sdot[c]) - ws.row_s[j].dot(&ws.beta[c]);
            dv[(j, c)] = 2.0 * ws.row_s[j].dot(&ws.sdot[c]) + ws.row_r[j].dot(&ws.s[c]);
            anc = model.joints[c].parent;
        }
    }
    reduce_matrix(model, &ws.dtau_dq_tree, &mut ws.dtau_dq);
    reduce_matrix(model, &ws.dtau_dv_tree, &mut ws.dtau_dv);
}

/// The per-joint terms of the RNEA derivatives (`Ṡ`, `β`, `φ`, `γ` and the row terms) on the
/// tree from `ws.qt/vt/at` with kinematics done; also fills `ws.taut`. The entries of
/// `∂τ/∂q` and `∂τ/∂q̇` are inner products of these with the subspaces `S`.
pub(crate) fn rnea_derivative_terms(model: &Model, ws: &mut Workspace) {
    let nt = model.joints.len();
    let a0 = base_acceleration(model);
    for (k, j) in model.joints.iter().enumerate() {
        let (vp, ap) = match j.parent {
            Some(p) => (ws.vel[p], ws.acc[p]),
            None => (Vector6::zeros(), a0),
        };
        let s = ws.s[k];
        let sdot = cross_motion(&vp, &s);
        let vel = vp + s * ws.vt[k];
        let acc = ap + s * ws.at[k] + sdot * ws.vt[k];
        ws.beta[k] = cross_motion(&s, &ap) - cross_motion(&vp, &sdot);
        ws.sdot[k] = sdot;
        let i = ws.inertia[k];
        let h = i.mul(&vel);
        ws.momentum[k] = h;
        ws.force[k] = i.mul(&acc) + cross_force(&vel, &h);
        ws.inertia_dot[k] = i.derivative(&vel);
        ws.composite[k] = i;
        ws.vel[k] = vel;
        ws.acc[k] = acc;
    }
    for k in (0..nt).rev() {
        let s = ws.s[k];
        let (f, h, idot, ic) = (ws.force[k], ws.momentum[k], ws.inertia_dot[k], ws.composite[k]);
        let sdot = ws.sdot[k];
        ws.taut[k] = s.dot(&f);
        let idot_s = idot.mul(&s);
        ws.phi[k] = cross_force(&s, &f) + cross_force(&sdot, &h) + idot.mul(&sdot) - ic.mul(&ws.beta[k]);
        ws.gamma[k] = ic.mul(&sdot) * 2.0 + idot_s + cross_force(&s, &h);
        // İᶜ is symmetric, so its transpose product is idot_s.
        ws.row_r[k] = crf_bar_transpose_mul(&h, &s) + idot_s;
        ws.row_s[k] = ic.mul(&s);
        if let Some(p) = model.joints[k].parent {
            ws.force[p] += f;
            ws.momentum[p] += h;
            ws.inertia_dot[p].add_assign(&idot);
            ws.composite[p].add_assign(&ic);
        }
    }
}
