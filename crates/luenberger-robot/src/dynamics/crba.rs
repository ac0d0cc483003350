//! Composite-rigid-body algorithm: the joint-space inertia matrix `M(q)` (Featherstone 2008,
//! §6.2, world frame), and its Cholesky-based inverse.

use super::{check_vector, check_workspace, expand_positions, kinematics, reduce_matrix};
use crate::error::{Result, RobotError};
use crate::model::Model;
use crate::workspace::Workspace;
use nalgebra::{DMatrix, DVector};

/// The joint-space inertia matrix `M(q)` (symmetric positive definite, `n x n`).
///
/// # Errors
/// [`RobotError::Length`] / [`RobotError::InvalidValue`] for a bad `q`;
/// [`RobotError::WorkspaceMismatch`].
///
/// # References
/// R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008, §6.2.
pub fn crba(model: &Model, ws: &mut Workspace, q: &DVector<f64>) -> Result<DMatrix<f64>> {
    check_workspace(model, ws)?;
    check_vector("q", q, model.dof())?;
    expand_positions(model, q, &mut ws.qt);
    kinematics(model, ws);
    crba_in_place(model, ws);
    Ok(ws.mass.clone())
}

/// `M(q)⁻¹`, via the Cholesky factor of [`crba`]'s matrix.
///
/// # Errors
/// As [`crba`], plus [`RobotError::SingularInertia`] if a pivot is not positive.
pub fn crba_inverse(model: &Model, ws: &mut Workspace, q: &DVector<f64>) -> Result<DMatrix<f64>> {
    check_workspace(model, ws)?;
    check_vector("q", q, model.dof())?;
    expand_positions(model, q, &mut ws.qt);
    kinematics(model, ws);
    crba_in_place(model, ws);
    invert_mass_in_place(model, ws)?;
    Ok(ws.minv.clone())
}

/// CRBA from the kinematics in `ws`; fills `ws.mass_tree`, `ws.mass` and `ws.composite`.
pub(crate) fn crba_in_place(model: &Model, ws: &mut Workspace) {
    let nt = model.joints.len();
    for k in 0..nt {
        ws.composite[k] = ws.inertia[k];
    }
    for k in (0..nt).rev() {
        if let Some(p) = model.joints[k].parent {
            let c = ws.composite[k];
            ws.composite[p] += c;
        }
    }
    ws.mass_tree.fill(0.0);
    for j in 0..nt {
        let f = ws.composite[j] * ws.s[j];
        ws.mass_tree[(j, j)] = ws.s[j].dot(&f);
        let mut i = model.joints[j].parent;
        while let Some(a) = i {
            let m = ws.s[a].dot(&f);
            ws.mass_tree[(a, j)] = m;
            ws.mass_tree[(j, a)] = m;
            i = model.joints[a].parent;
        }
    }
    reduce_matrix(model, &ws.mass_tree, &mut ws.mass);
}

/// Cholesky factorization of `ws.mass` into `ws.chol` (lower) and `ws.minv = M⁻¹`.
pub(crate) fn invert_mass_in_place(model: &Model, ws: &mut Workspace) -> Result<()> {
    let n = ws.n;
    ws.chol.copy_from(&ws.mass);
    let l = &mut ws.chol;
    for j in 0..n {
        let mut d = l[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        // Positive definiteness is a property of the physics, so any non-positive pivot is an error.
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            let joint = model.coordinate_joint(j).map(|t| t.name.clone()).unwrap_or_default();
            return Err(RobotError::SingularInertia { joint, pivot: d });
        }
        let djj = d.sqrt();
        l[(j, j)] = djj;
        for i in (j + 1)..n {
            let mut s = l[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / djj;
        }
        for i in 0..j {
            l[(i, j)] = 0.0;
        }
    }
    // M⁻¹ = L⁻ᵀ L⁻¹: solve column by column into minv.
    let minv = &mut ws.minv;
    for c in 0..n {
        // Forward: L y = e_c.
        for i in 0..n {
            let mut s = if i == c { 1.0 } else { 0.0 };
            for k in 0..i {
                s -= l[(i, k)] * minv[(k, c)];
            }
            minv[(i, c)] = s / l[(i, i)];
        }
        // Backward: Lᵀ x = y.
        for i in (0..n).rev() {
            let mut s = minv[(i, c)];
            for k in (i + 1)..n {
                s -= l[(k, i)] * minv[(k, c)];
            }
            minv[(i, c)] = s / l[(i, i)];
        }
    }
    Ok(())
}
