//! Recursive Newton–Euler algorithm: inverse dynamics `τ = M(q) q̈ + C(q, q̇) q̇ + g(q)`
//! (rigid-body terms only; Featherstone 2008, §5.3, in the world frame).

use super::{
    base_acceleration, check_vector, check_workspace, expand_positions, expand_rates, kinematics,
    reduce_forces,
};
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{cross_force, cross_motion};
use crate::workspace::Workspace;
use nalgebra::{DVector, Vector6};

/// Inverse dynamics: the joint forces that produce accelerations `a` at `(q, v)`.
///
/// Rigid-body terms with gravity; without joint damping or friction (as Pinocchio's `rnea`).
///
/// # Errors
/// [`crate::RobotError::Length`] or [`crate::RobotError::InvalidValue`] for vectors that are
/// not of length [`Model::dof`] or not finite; [`crate::RobotError::WorkspaceMismatch`].
///
/// # Examples
/// ```
/// # let urdf = r#"<robot name="p"><link name="base"/><link name="arm"><inertial><origin xyz="0 0 -0.5"/>
/// #   <mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
/// #   <joint name="hinge" type="continuous"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/></joint></robot>"#;
/// use luenberger_robot::{load_urdf, ModelOptions, Workspace, dynamics::rnea::rnea};
/// use nalgebra::dvector;
/// let model = load_urdf(urdf, &ModelOptions::default())?;
/// let mut ws = Workspace::new(&model);
/// // Hanging straight down, at rest, no acceleration: no torque needed.
/// let tau = rnea(&model, &mut ws, &dvector![0.0], &dvector![0.0], &dvector![0.0])?;
/// assert!(tau[0].abs() < 1e-12);
/// # Ok::<(), luenberger_robot::RobotError>(())
/// ```
///
/// # References
/// R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008, ch. 5.
pub fn rnea(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> Result<DVector<f64>> {
    check_workspace(model, ws)?;
    let n = model.dof();
    check_vector("q", q, n)?;
    check_vector("v", v, n)?;
    check_vector("a", a, n)?;
    expand_positions(model, q, &mut ws.qt);
    expand_rates(model, v, &mut ws.vt);
    expand_rates(model, a, &mut ws.at);
    kinematics(model, ws);
    rnea_in_place(model, ws, &base_acceleration(model));
    let mut tau = DVector::zeros(n);
    reduce_forces(model, &ws.taut, &mut tau);
    Ok(tau)
}

/// RNEA on the tree from `ws.qt/vt/at` with kinematics done; fills `ws.vel`, `ws.acc`,
/// `ws.force` (composite after the backward pass) and `ws.taut`. `a0` is the base acceleration
/// (`−g` for gravity, zero to leave gravity out).
pub(crate) fn rnea_in_place(model: &Model, ws: &mut Workspace, a0: &Vector6<f64>) {
    let a0 = *a0;
    for (k, j) in model.joints.iter().enumerate() {
        let (vp, ap) = match j.parent {
            Some(p) => (ws.vel[p], ws.acc[p]),
            None => (Vector6::zeros(), a0),
        };
        let s = ws.s[k];
        let vel = vp + s * ws.vt[k];
        let acc = ap + s * ws.at[k] + cross_motion(&vp, &s) * ws.vt[k];
        let i = &ws.inertia[k];
        ws.force[k] = i.mul(&acc) + cross_force(&vel, &i.mul(&vel));
        ws.vel[k] = vel;
        ws.acc[k] = acc;
    }
    for k in (0..model.joints.len()).rev() {
        ws.taut[k] = ws.s[k].dot(&ws.force[k]);
        if let Some(p) = model.joints[k].parent {
            let f = ws.force[k];
            ws.force[p] += f;
        }
    }
}
