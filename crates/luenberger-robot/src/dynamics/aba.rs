//! Articulated-body algorithm: forward dynamics `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q))`
//! in O(n) (Featherstone 2008, §7.3), in each body's joint-axis frame (the other algorithms work
//! in the world frame). Rigid-body terms only, as Pinocchio's `aba`.

use super::crba::{crba_in_place, invert_mass_in_place};
use super::rnea::rnea_in_place;
use super::{
    base_acceleration, check_vector, check_workspace, expand_positions, expand_rates, kinematics,
    reduce_forces,
};
use crate::error::{Result, RobotError};
use crate::model::Model;
use crate::spatial::{angular, cross_force, linear, skew, spatial};
use crate::workspace::Workspace;
use nalgebra::{DVector, Matrix3, Matrix6, Vector3, Vector6};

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
    if model.has_followers {
        kinematics(model, ws);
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

/// ABA on the tree from `ws.qt/vt/taut` (no mimic followers), in each body's axis frame
/// (Featherstone 2008, Table 7.1; see [`crate::model::LocalJoint`]): writes the accelerations
/// into `ws.at`. It needs no kinematics pass and never allocates: per joint one `sin_cos`, the
/// body inertias are the model's constants, and `U = I_A S` is a column of `I_A`. The
/// articulated inertias are kept as their 21 distinct entries ([`ArtInertia`]); a revolute
/// joint's projection and frame change to the parent are one fused step
/// ([`revolute_to_parent`]) that adds straight into the parent's entries.
pub(crate) fn aba_in_place(model: &Model, ws: &mut Workspace) -> Result<()> {
    let nt = model.local.len();
    // Pass 1, root to leaves: joint transforms, velocities, velocity-product accelerations `c`,
    // rigid-body inertias and bias forces.
    for (k, j) in model.local.iter().enumerate() {
        let (q, qd) = (ws.qt[k], ws.vt[k]);
        let r = &j.rotation;
        let (rot, trans) = if j.axis_index == 2 {
            let (s, c) = q.sin_cos();
            let (c0, c1) = (r.column(0), r.column(1));
            (
                Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, r.column(2).into_owned()]),
                j.translation,
            )
        } else {
            (*r, j.translation + r.column(2) * q)
        };
        let vp = match j.parent {
            Some(p) => ws.vel[p],
            None => Vector6::zeros(),
        };
        let mut v = motion_to_child(&rot, &trans, &vp);
        v[j.axis_index] += qd;
        // c = v × S q̇ with S q̇ = q̇ e_z (angular or linear).
        ws.c_bias[k] = if j.axis_index == 2 {
            Vector6::new(v[1] * qd, -v[0] * qd, 0.0, v[4] * qd, -v[3] * qd, 0.0)
        } else {
            Vector6::new(0.0, 0.0, 0.0, v[1] * qd, -v[0] * qd, 0.0)
        };
        // Field by field: each copy is short enough to be inlined (the whole is a `memcpy` call).
        let (art, body) = (&mut ws.art_packed[k], &j.inertia_packed);
        art.a = body.a;
        art.b = body.b;
        art.c = body.c;
        ws.art_bias[k] = cross_force(&v, &j.inertia.mul(&v));
        ws.vel[k] = v;
        ws.x_rot[k] = rot;
        ws.x_trans[k] = trans;
    }
    // Pass 2, leaves to root: articulated inertias and bias forces.
    for k in (0..nt).rev() {
        let j = &model.local[k];
        let i = j.axis_index;
        let (ancestors, rest) = ws.art_packed.split_at_mut(k);
        let art = &rest[0];
        let u = art.column(i);
        let d = u[i];
        if !(d > 0.0 && d.is_finite()) {
            return Err(RobotError::SingularInertia { joint: model.joints[k].name.clone(), pivot: d });
        }
        let dinv = 1.0 / d;
        let us = ws.taut[k] - ws.art_bias[k][i];
        ws.u_vec[k] = u;
        ws.d_inv[k] = dinv;
        ws.u_scalar[k] = us;
        if let Some(p) = j.parent {
            let (rot, trans) = (ws.x_rot[k], ws.x_trans[k]);
            let c = ws.c_bias[k];
            // `ia S = 0`: its row and column `i` vanish, which the revolute case exploits.
            // A parent comes before its children.
            let parent = &mut ancestors[p];
            let pa = if i == 2 {
                let ia = Projected::new(art, &u, dinv);
                revolute_to_parent(&rot, &trans, &ia, parent);
                ws.art_bias[k] + ia.mul_c(&c) + u * (us * dinv)
            } else {
                let ia = art.matrix() - u * (u.transpose() * dinv);
                parent.add_matrix(&inertia_to_parent(&rot, &trans, &ia));
                ws.art_bias[k] + ia * c + u * (us * dinv)
            };
            ws.art_bias[p] += force_to_parent(&rot, &trans, &pa);
        }
    }
    // Pass 3, root to leaves: accelerations.
    let a0 = base_acceleration(model);
    for (k, j) in model.local.iter().enumerate() {
        let ap = match j.parent {
            Some(p) => ws.acc[p],
            None => a0,
        };
        let mut a = motion_to_child(&ws.x_rot[k], &ws.x_trans[k], &ap) + ws.c_bias[k];
        let qdd = (ws.u_scalar[k] - ws.u_vec[k].dot(&a)) * ws.d_inv[k];
        ws.at[k] = qdd;
        a[j.axis_index] += qdd;
        ws.acc[k] = a;
    }
    Ok(())
}

/// Index of the entry `(r, s)` of a symmetric 3 × 3 matrix stored as its upper triangle, row by
/// row: `[00, 01, 02, 11, 12, 22]`.
const fn sym(r: usize, s: usize) -> usize {
    let (r, s) = if r <= s { (r, s) } else { (s, r) };
    match (r, s) {
        (0, 0) => 0,
        (0, 1) => 1,
        (0, 2) => 2,
        (1, 1) => 3,
        (1, 2) => 4,
        _ => 5,
    }
}

/// A symmetric 6 × 6 spatial inertia `[[A, B], [Bᵀ, C]]` (rigid or articulated) as its 21
/// distinct entries: the upper triangles of `A` and `C` (see [`sym`]) and `B` by rows.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct ArtInertia {
    a: [f64; 6],
    b: [[f64; 3]; 3],
    c: [f64; 6],
}

impl ArtInertia {
    /// The symmetric part of a 6 × 6 matrix (its upper triangle).
    pub(crate) fn from_matrix(m: &Matrix6<f64>) -> Self {
        let mut out = ArtInertia::default();
        for r in 0..3 {
            for s in r..3 {
                out.a[sym(r, s)] = m[(r, s)];
                out.c[sym(r, s)] = m[(r + 3, s + 3)];
            }
            for s in 0..3 {
                out.b[r][s] = m[(r, s + 3)];
            }
        }
        out
    }

    /// The full 6 × 6 matrix.
    pub(crate) fn matrix(&self) -> Matrix6<f64> {
        Matrix6::from_fn(|r, s| match (r < 3, s < 3) {
            (true, true) => self.a[sym(r, s)],
            (true, false) => self.b[r][s - 3],
            (false, true) => self.b[s][r - 3],
            (false, false) => self.c[sym(r - 3, s - 3)],
        })
    }

    /// Column `i` of the matrix.
    #[inline]
    fn column(&self, i: usize) -> Vector6<f64> {
        if i < 3 {
            let (a, b) = (&self.a, &self.b);
            Vector6::new(a[sym(0, i)], a[sym(1, i)], a[sym(2, i)], b[i][0], b[i][1], b[i][2])
        } else {
            let (c, b, s) = (&self.c, &self.b, i - 3);
            Vector6::new(b[0][s], b[1][s], b[2][s], c[sym(0, s)], c[sym(1, s)], c[sym(2, s)])
        }
    }

    /// Adds a symmetric 6 × 6 matrix (its upper triangle).
    fn add_matrix(&mut self, m: &Matrix6<f64>) {
        let o = ArtInertia::from_matrix(m);
        for (x, y) in self.a.iter_mut().zip(o.a).chain(self.c.iter_mut().zip(o.c)) {
            *x += y;
        }
        for (x, y) in self.b.iter_mut().flatten().zip(o.b.iter().flatten()) {
            *x += y;
        }
    }
}

/// A revolute joint's projected articulated inertia `I − U Uᵀ / D` (`U` column 2 of `I`, `D = U₂`),
/// whose row and column 2 vanish: the 2 × 2 angular block `[a00 a01; a01 a11]`, the coupling
/// block's rows 0 and 1, and the full linear block `C` (upper triangle).
#[derive(Debug, Clone, Copy)]
struct Projected {
    a00: f64,
    a01: f64,
    a11: f64,
    b0: Vector3<f64>,
    b1: Vector3<f64>,
    c: [f64; 6],
}

impl Projected {
    #[inline]
    fn new(i: &ArtInertia, u: &Vector6<f64>, dinv: f64) -> Self {
        let w = u * dinv;
        let (a, b, c) = (&i.a, &i.b, &i.c);
        let ul = Vector3::new(u[3], u[4], u[5]);
        let wl = Vector3::new(w[3], w[4], w[5]);
        let row = |r: usize| Vector3::new(b[r][0], b[r][1], b[r][2]) - ul * w[r];
        Projected {
            a00: a[0] - u[0] * w[0],
            a01: a[1] - u[0] * w[1],
            a11: a[3] - u[1] * w[1],
            b0: row(0),
            b1: row(1),
            c: [
                c[0] - ul[0] * wl[0],
                c[1] - ul[0] * wl[1],
                c[2] - ul[0] * wl[2],
                c[3] - ul[1] * wl[1],
                c[4] - ul[1] * wl[2],
                c[5] - ul[2] * wl[2],
            ],
        }
    }

    /// The product with a vector whose entries 2 and 5 are zero (the revolute joint's `c`).
    #[inline]
    fn mul_c(&self, x: &Vector6<f64>) -> Vector6<f64> {
        let c = &self.c;
        let (b0, b1) = (&self.b0, &self.b1);
        Vector6::new(
            self.a00 * x[0] + self.a01 * x[1] + b0[0] * x[3] + b0[1] * x[4],
            self.a01 * x[0] + self.a11 * x[1] + b1[0] * x[3] + b1[1] * x[4],
            0.0,
            b0[0] * x[0] + b1[0] * x[1] + c[0] * x[3] + c[1] * x[4],
            b0[1] * x[0] + b1[1] * x[1] + c[1] * x[3] + c[3] * x[4],
            b0[2] * x[0] + b1[2] * x[1] + c[2] * x[3] + c[4] * x[4],
        )
    }

    /// The full 6 × 6 matrix (for the tests).
    #[cfg(test)]
    fn matrix(&self) -> Matrix6<f64> {
        ArtInertia {
            a: [self.a00, self.a01, 0.0, self.a11, 0.0, 0.0],
            b: [self.b0.into(), self.b1.into(), [0.0; 3]],
            c: self.c,
        }
        .matrix()
    }
}

/// Adds [`inertia_to_parent`] of a revolute joint's projected inertia to the parent's
/// articulated inertia `out`, computing only the 21 distinct entries. With `E = [e0 e1 e2]` the
/// joint rotation, `P = [p]×`, and the projected blocks `A` (2 × 2), `B` (rows 0 and 1) and `C`:
/// `A' = [e0 e1] A [e0 e1]ᵀ`, `B' = [e0 e1] B Eᵀ`, `C' = E C Eᵀ`, then `B'' = B' + P C'` and
/// `A'' = A' + P B'ᵀ + (P B''ᵀ)ᵀ`.
#[inline]
fn revolute_to_parent(e: &Matrix3<f64>, p: &Vector3<f64>, m: &Projected, out: &mut ArtInertia) {
    let (e0, e1) = (e.column(0).into_owned(), e.column(1).into_owned());
    let cross = |x: &Vector3<f64>| p.cross(x);
    // A' (upper triangle).
    let t0 = e0 * m.a00 + e1 * m.a01;
    let t1 = e0 * m.a01 + e1 * m.a11;
    let a1 = |r: usize, s: usize| t0[r] * e0[s] + t1[r] * e1[s];
    // B' = W Eᵀ with W = e0 b0ᵀ + e1 b1ᵀ: row r of B' is E (row r of W)ᵀ.
    let w = e0 * m.b0.transpose() + e1 * m.b1.transpose();
    let b1 = w * e.transpose();
    // C' = T Eᵀ with T = E C (upper triangle of C').
    let c = &m.c;
    let cfull = Matrix3::new(c[0], c[1], c[2], c[1], c[3], c[4], c[2], c[4], c[5]);
    let t = e * cfull;
    let c1 = |r: usize, s: usize| t.row(r).dot(&e.row(s));
    let c1 = [c1(0, 0), c1(0, 1), c1(0, 2), c1(1, 1), c1(1, 2), c1(2, 2)];
    let c1full = Matrix3::new(c1[0], c1[1], c1[2], c1[1], c1[3], c1[4], c1[2], c1[4], c1[5]);
    // B'' = B' + P C': column s of P C' is p × (column s of C').
    let pc = Matrix3::from_columns(&[
        cross(&c1full.column(0).into_owned()),
        cross(&c1full.column(1).into_owned()),
        cross(&c1full.column(2).into_owned()),
    ]);
    let b2 = b1 + pc;
    // A''_rs = A'_rs + (p × B'[s, :])_r + (p × B''[r, :])_s.
    let s0 = [cross(&b1.row(0).transpose()), cross(&b1.row(1).transpose()), cross(&b1.row(2).transpose())];
    let r0 = [cross(&b2.row(0).transpose()), cross(&b2.row(1).transpose()), cross(&b2.row(2).transpose())];
    let a2 = |r: usize, s: usize| a1(r, s) + s0[s][r] + r0[r][s];
    let oa = &mut out.a;
    oa[0] += a2(0, 0);
    oa[1] += a2(0, 1);
    oa[2] += a2(0, 2);
    oa[3] += a2(1, 1);
    oa[4] += a2(1, 2);
    oa[5] += a2(2, 2);
    for r in 0..3 {
        for s in 0..3 {
            out.b[r][s] += b2[(r, s)];
        }
    }
    for (o, x) in out.c.iter_mut().zip(c1) {
        *o += x;
    }
}

/// A motion vector of the parent's frame in the child's, for the child frame at rotation `e` and
/// origin `p` in the parent: `[eᵀ ω; eᵀ (v − p × ω)]`.
#[inline]
fn motion_to_child(e: &Matrix3<f64>, p: &Vector3<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, v) = (angular(m), linear(m));
    spatial(&e.tr_mul(&w), &e.tr_mul(&(v - p.cross(&w))))
}

/// A force vector of the child's frame in the parent's: `[e n + p × e f; e f]`.
#[inline]
fn force_to_parent(e: &Matrix3<f64>, p: &Vector3<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let fl = e * linear(f);
    spatial(&(e * angular(f) + p.cross(&fl)), &fl)
}

/// A symmetric 6 × 6 inertia (articulated or rigid) of the child's frame in the parent's,
/// `X* I X⁻¹`, by 3 × 3 blocks: with `I = [[A, B], [Bᵀ, C]]` rotated to `A', B', C'` and `P = [p]×`,
/// the result is `[[A' + P B'ᵀ − B'' P, B''], [B''ᵀ, C']]` with `B'' = B' + P C'`.
#[inline]
fn inertia_to_parent(e: &Matrix3<f64>, p: &Vector3<f64>, m: &Matrix6<f64>) -> Matrix6<f64> {
    let et = e.transpose();
    let a1 = e * m.fixed_view::<3, 3>(0, 0) * et;
    let b1 = e * m.fixed_view::<3, 3>(0, 3) * et;
    let c1 = e * m.fixed_view::<3, 3>(3, 3) * et;
    let px = skew(p);
    let b2 = b1 + px * c1;
    let a2 = a1 + px * b1.transpose() - b2 * px;
    symmetric_from_blocks(&a2, &b2, &c1)
}

/// The symmetric `[[A, B], [Bᵀ, C]]` from its 3 × 3 blocks.
#[inline]
fn symmetric_from_blocks(a: &Matrix3<f64>, b: &Matrix3<f64>, c: &Matrix3<f64>) -> Matrix6<f64> {
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(a);
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(b);
    out.fixed_view_mut::<3, 3>(3, 0).copy_from(&b.transpose());
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(c);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::{Inertia, InertiaParams, Transform};
    use approx::assert_relative_eq;

    #[test]
    fn frame_changes_agree_with_the_spatial_transform() {
        let x = Transform::from_xyz_rpy([0.3, -0.1, 0.25], [0.7, -0.4, 1.1]);
        let (e, p) = (x.rotation, x.translation);
        let m = Vector6::new(0.1, -0.7, 0.3, 1.2, 0.4, -0.9);
        let f = Vector6::new(-0.5, 0.2, 0.8, 0.3, -1.1, 0.6);
        // The child-frame motion maps back to the parent's one.
        assert_relative_eq!(x.act_motion(&motion_to_child(&e, &p, &m)), m, epsilon = 1e-14);
        assert_relative_eq!(force_to_parent(&e, &p, &f), x.act_force(&f), epsilon = 1e-14);
        // An inertia moved to the parent gives the same momentum: I_p (X m) = X* (I m), for a
        // rigid body and for an articulated inertia (any symmetric positive matrix).
        let body = Inertia {
            mass: 2.0,
            com: Vector3::new(0.1, 0.05, -0.2),
            inertia_com: Matrix3::new(0.3, 0.01, 0.02, 0.01, 0.2, 0.0, 0.02, 0.0, 0.25),
        };
        let rigid = InertiaParams::from_inertia(&body).matrix();
        assert_relative_eq!(
            inertia_to_parent(&e, &p, &rigid),
            InertiaParams::from_inertia(&body.transformed(&x)).matrix(),
            epsilon = 1e-14
        );
        let g = Matrix6::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.4);
        let art = g * g.transpose() + Matrix6::identity();
        let lhs = inertia_to_parent(&e, &p, &art) * x.act_motion(&m);
        assert_relative_eq!(lhs, x.act_force(&(art * m)), epsilon = 1e-13);
        // The revolute shortcut: projection `I − U Uᵀ / D` (zero row and column 2) and frame
        // change in packed entries, added to a parent's inertia, against the general form.
        let packed = ArtInertia::from_matrix(&art);
        assert_eq!(packed.matrix(), art);
        let u: Vector6<f64> = art.column(2).into_owned();
        assert_eq!(packed.column(2), u);
        assert_eq!(packed.column(4), art.column(4).into_owned());
        let projected = art - u * u.transpose() / u[2];
        assert!(projected.row(2).amax() < 1e-15 && projected.column(2).amax() < 1e-15);
        let fused = Projected::new(&packed, &u, 1.0 / u[2]);
        assert_relative_eq!(fused.matrix(), projected, epsilon = 1e-15);
        let c = Vector6::new(0.3, -0.8, 0.0, 1.1, 0.6, 0.0);
        assert_relative_eq!(fused.mul_c(&c), projected * c, epsilon = 1e-14);
        let parent = g.transpose() * g;
        let mut out = ArtInertia::from_matrix(&parent);
        revolute_to_parent(&e, &p, &fused, &mut out);
        assert_relative_eq!(out.matrix(), parent + inertia_to_parent(&e, &p, &projected), epsilon = 1e-13);
        let mut general = ArtInertia::from_matrix(&parent);
        general.add_matrix(&inertia_to_parent(&e, &p, &projected));
        assert_relative_eq!(out.matrix(), general.matrix(), epsilon = 1e-13);
    }

    /// Tilted and negative axes, a prismatic joint and rotated joint and inertia frames: the
    /// local-frame ABA against `M(q)⁻¹ (τ − b(q, q̇))` from CRBA and RNEA (world frame).
    #[test]
    fn local_frames_match_crba_and_rnea_on_mixed_joints() {
        use crate::dynamics::{crba::crba, rnea::rnea};
        use crate::urdf::{load_urdf, ModelOptions};
        use nalgebra::DVector;
        let inertial = |m: f64, xyz: &str, rpy: &str| {
            format!(
                r#"<inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{m}"/><inertia ixx="0.02" iyy="0.03"
                   izz="0.015" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial>"#
            )
        };
        let urdf = format!(
            r#"<robot name="mixed"><link name="base"/>
              <link name="l1">{}</link><link name="l2">{}</link><link name="l3">{}</link><link name="l4">{}</link>
              <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
                <origin xyz="0 0 0.3" rpy="0.1 -0.2 0.3"/><axis xyz="0.3 0.5 0.8"/>
                <limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
              <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/>
                <origin xyz="0.2 0 -0.1" rpy="0 0.4 0"/><axis xyz="1 0 0"/>
                <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
              <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/>
                <origin xyz="0 0.1 0" rpy="-0.3 0 0.2"/><axis xyz="0 0 -1"/></joint>
              <joint name="j4" type="prismatic"><parent link="l1"/><child link="l4"/>
                <origin xyz="-0.1 0.05 0.2" rpy="0.5 0.2 -0.1"/><axis xyz="0 -0.6 0.8"/>
                <limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
            </robot>"#,
            inertial(1.5, "0.1 0.02 -0.3", "0.2 0.1 -0.3"),
            inertial(0.8, "0 -0.05 0.1", "-0.4 0 0.6"),
            inertial(0.5, "0.05 0.05 0", "0 0 0"),
            inertial(0.3, "0 0 0.1", "0.3 -0.2 0.1"),
        );
        let model = load_urdf(&urdf, &ModelOptions::default()).unwrap();
        assert_eq!(model.dof(), 4);
        let mut ws = Workspace::new(&model);
        for k in 0..6 {
            let t = k as f64;
            let q = DVector::from_fn(4, |i, _| (0.7 * t + 1.3 * i as f64).sin());
            let v = DVector::from_fn(4, |i, _| (0.4 * t - 0.9 * i as f64).cos() * 2.0);
            let tau = DVector::from_fn(4, |i, _| (1.1 * t + 0.5 * i as f64).sin() * 3.0);
            let qdd = aba(&model, &mut ws, &q, &v, &tau).unwrap();
            let bias = rnea(&model, &mut ws, &q, &v, &DVector::zeros(4)).unwrap();
            let mass = crba(&model, &mut ws, &q).unwrap();
            let want = mass.lu().solve(&(tau - bias)).unwrap();
            assert_relative_eq!(qdd, want, epsilon = 1e-11, max_relative = 1e-11);
        }
    }
}
