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
    ws.ensure_dense();
    let nt = model.joints.len();
    for k in 0..nt {
        ws.composite[k] = ws.inertia[k];
    }
    for k in (0..nt).rev() {
        if let Some(p) = model.joints[k].parent {
            let c = ws.composite[k];
            ws.composite[p].add_assign(&c);
        }
    }
    ws.mass_tree.fill(0.0);
    for j in 0..nt {
        let f = ws.composite[j].mul(&ws.s[j]);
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

/// Cholesky factorization `M = Uᵀ U` of `ws.mass` (U upper, in `ws.chol`) and `ws.minv = M⁻¹`
/// as `Xᵀ X` with `X = U⁻ᵀ`. Column-major storage keeps every inner product contiguous.
pub(crate) fn invert_mass_in_place(model: &Model, ws: &mut Workspace) -> Result<()> {
    ws.ensure_dense();
    let n = ws.n;
    ws.chol.copy_from(&ws.mass);
    let u = ws.chol.as_mut_slice();
    for j in 0..n {
        let (done, rest) = u.split_at_mut(j * n);
        let col_j = &mut rest[..n];
        for i in 0..j {
            // U(i, j) = (M(i, j) − Σ_{k<i} U(k, i) U(k, j)) / U(i, i)
            let col_i = &done[i * n..i * n + n];
            let s: f64 = col_i[..i].iter().zip(&col_j[..i]).map(|(a, b)| a * b).sum();
            col_j[i] = (col_j[i] - s) / col_i[i];
        }
        let d = col_j[j] - col_j[..j].iter().map(|x| x * x).sum::<f64>();
        // Positive definiteness is a property of the physics, so any non-positive pivot is an error.
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            let joint = model.coordinate_joint(j).map(|t| t.name.clone()).unwrap_or_default();
            return Err(RobotError::SingularInertia { joint, pivot: d });
        }
        col_j[j] = d.sqrt();
        for x in &mut col_j[j + 1..] {
            *x = 0.0;
        }
    }
    // X = U⁻ᵀ (lower): column c solves Uᵀ x = e_c by forward substitution; x(i) for i < c is 0.
    let u = ws.chol.as_slice();
    let x = ws.linv.as_mut_slice();
    for c in 0..n {
        let col = &mut x[c * n..c * n + n];
        for v in col[..c].iter_mut() {
            *v = 0.0;
        }
        for i in c..n {
            let ucol = &u[i * n..i * n + n];
            let s: f64 = ucol[c..i].iter().zip(&col[c..i]).map(|(a, b)| a * b).sum();
            let rhs = if i == c { 1.0 } else { 0.0 };
            col[i] = (rhs - s) / ucol[i];
        }
    }
    // M⁻¹ = U⁻¹ U⁻ᵀ = Xᵀ X: entry (i, j) is the dot product of columns i and j of X, which
    // are zero above the diagonal, so only rows max(i, j).. contribute.
    let x = ws.linv.as_slice();
    for j in 0..n {
        for i in 0..=j {
            let (ci, cj) = (&x[i * n..i * n + n], &x[j * n..j * n + n]);
            let s: f64 = ci[j..].iter().zip(&cj[j..]).map(|(a, b)| a * b).sum();
            ws.minv[(i, j)] = s;
            ws.minv[(j, i)] = s;
        }
    }
    Ok(())
}

/// `out = alpha · a · b` for square column-major matrices of equal size, without allocating
/// (nalgebra's general gemm may allocate packing buffers; these matrices are small).
pub(crate) fn small_matmul(alpha: f64, a: &DMatrix<f64>, b: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let n = a.nrows();
    let (a, b) = (a.as_slice(), b.as_slice());
    let o = out.as_mut_slice();
    for j in 0..n {
        let bj = &b[j * n..j * n + n];
        let oj = &mut o[j * n..j * n + n];
        oj.iter_mut().for_each(|x| *x = 0.0);
        for (k, &bkj) in bj.iter().enumerate() {
            let ak = &a[k * n..k * n + n];
            for (x, &aik) in oj.iter_mut().zip(ak) {
                *x += aik * bkj;
            }
        }
        oj.iter_mut().for_each(|x| *x *= alpha);
    }
}
