//! The joint-space inertia `M(q)` through its articulated-body factorization (world frame), and
//! the forward-dynamics derivatives built on it in `O(n²)` for a tree without mimic followers.
//!
//! The backward pass of the articulated-body algorithm (Featherstone 2008, §7.3) with zero
//! velocity and gravity factors `M(q)`: per joint the articulated inertia `I^A_k`, `U_k = I^A_k S_k`
//! and `D_k = S_kᵀ U_k`. With them `M⁻¹ τ` costs two `O(n)` passes and no `n × n` matrix, so
//! the `n` columns of `∂q̈/∂τ = M⁻¹` and the `2n` columns of `∂q̈/∂(q, q̇) = −M⁻¹ ∂τ/∂(q, q̇)`
//! cost `O(n²)` in all, each written straight into the caller's output column.

use super::derivatives::{rnea_derivative_terms, Damping};
use super::rnea::rnea_in_place;
use super::{base_acceleration, kinematics};
use crate::error::{Result, RobotError};
use crate::model::Model;
use crate::workspace::Workspace;
use nalgebra::{DMatrix, Vector6};

/// Below this many coordinates the dense derivatives (`n × n` products, `O(n³)`) are faster
/// than the `O(n)` solves' fixed costs: on serial chains, 12:44 UTC 17 Dec, the dense
/// derivatives took 5.0 / 13.0 / 45.7 / 231 µs at 7 / 16 / 30 / 60 joints and this path
/// 8.2 / 22.5 / 60.7 / 198 µs (`time_linearize_chain --dense N`).
pub(crate) const DENSE_BELOW: usize = 48;

/// The tree's shape as the passes below read it.
struct Tree {
    /// Children of joint `k`: `children[start[k]..start[k + 1]]`.
    start: Vec<usize>,
    children: Vec<usize>,
    /// Last joint of the subtree of `k`: every subtree is the contiguous range `k..=last[k]`
    /// (depth-first order, as the URDF loader builds it).
    last: Vec<usize>,
}

impl Tree {
    /// The tree of `model`, or `None` when its subtrees are not contiguous ranges.
    fn new(model: &Model) -> Option<Self> {
        let nt = model.joints.len();
        let mut count = vec![0usize; nt + 1];
        for j in &model.joints {
            if let Some(p) = j.parent {
                count[p + 1] += 1;
            }
        }
        for k in 0..nt {
            count[k + 1] += count[k];
        }
        let start = count.clone();
        let mut fill = count;
        let mut children = vec![0; start[nt]];
        for (k, j) in model.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                children[fill[p]] = k;
                fill[p] += 1;
            }
        }
        let mut last: Vec<usize> = (0..nt).collect();
        for k in (0..nt).rev() {
            if let Some(p) = model.joints[k].parent {
                last[p] = last[p].max(last[k]);
            }
        }
        // Contiguous subtrees: every child starts right after its parent or after the
        // previous sibling's subtree.
        let contiguous = (0..nt).all(|k| {
            let mut next = k + 1;
            for &c in &children[start[k]..start[k + 1]] {
                if c != next {
                    return false;
                }
                next = last[c] + 1;
            }
            next == last[k] + 1
        });
        contiguous.then_some(Tree { start, children, last })
    }
}

/// Articulated-body factorization of `M(q)` from the world-frame kinematics in `ws` (`ws.s`,
/// `ws.inertia`): fills `ws.u_vec` (`U_k`) and `ws.d_inv` (`1 / D_k`), using `ws.art_inertia`.
fn factor(model: &Model, ws: &mut Workspace) -> Result<()> {
    let nt = model.joints.len();
    for k in 0..nt {
        ws.art_inertia[k] = ws.inertia[k].matrix();
    }
    for k in (0..nt).rev() {
        let s = ws.s[k];
        let u = ws.art_inertia[k] * s;
        let d = s.dot(&u);
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return Err(RobotError::SingularInertia { joint: model.joints[k].name.clone(), pivot: d });
        }
        let dinv = 1.0 / d;
        ws.u_vec[k] = u;
        ws.d_inv[k] = dinv;
        if let Some(p) = model.joints[k].parent {
            let projected = ws.art_inertia[k] - u * (u.transpose() * dinv);
            ws.art_inertia[p] += projected;
        }
    }
    Ok(())
}

/// Columns solved together: the passes run over the joints once for all of them, with the
/// columns as the lanes of short arrays that the compiler vectorizes.
const LANES: usize = 4;
type Lanes = [f64; LANES];
type LaneVector = [Lanes; 6];

/// The factorization of [`factor`] with the tree, as [`solve`] reads it.
struct Factor<'a> {
    tree: &'a Tree,
    parent: &'a [Option<usize>],
    s: &'a [Vector6<f64>],
    u: &'a [Vector6<f64>],
    d_inv: &'a [f64],
}

/// `x_l ← M⁻¹ x_l` for the [`LANES`] columns `x` in two `O(n)` passes over the factorization:
/// the backward pass of the articulated-body algorithm with zero velocity and gravity (`w` is
/// what each subtree passes to its parent), then the forward pass of accelerations (`a`).
fn solve(f: &Factor<'_>, w: &mut [LaneVector], a: &mut [LaneVector], x: &mut [&mut [f64]]) {
    assert_eq!(x.len(), LANES);
    let nt = f.s.len();
    for k in (0..nt).rev() {
        let mut p = [[0.0; LANES]; 6];
        for &c in &f.tree.children[f.tree.start[k]..f.tree.start[k + 1]] {
            for (pr, wr) in p.iter_mut().zip(&w[c]) {
                for (pl, wl) in pr.iter_mut().zip(wr) {
                    *pl += wl;
                }
            }
        }
        let (s, u, d) = (&f.s[k], &f.u[k], f.d_inv[k]);
        let mut ul: Lanes = [0.0; LANES];
        for (l, v) in ul.iter_mut().enumerate() {
            *v = x[l][k];
        }
        for r in 0..6 {
            for l in 0..LANES {
                ul[l] -= s[r] * p[r][l];
            }
        }
        for (l, v) in ul.iter().enumerate() {
            x[l][k] = *v;
        }
        let wk = &mut w[k];
        for r in 0..6 {
            for l in 0..LANES {
                wk[r][l] = p[r][l] + u[r] * (ul[l] * d);
            }
        }
    }
    for k in 0..nt {
        let ap = match f.parent[k] {
            Some(p) => a[p],
            None => [[0.0; LANES]; 6],
        };
        let (s, u, d) = (&f.s[k], &f.u[k], f.d_inv[k]);
        let mut qdd: Lanes = [0.0; LANES];
        for (l, v) in qdd.iter_mut().enumerate() {
            *v = x[l][k];
        }
        for r in 0..6 {
            for l in 0..LANES {
                qdd[l] -= u[r] * ap[r][l];
            }
        }
        for (l, v) in qdd.iter_mut().enumerate() {
            *v *= d;
            x[l][k] = *v;
        }
        let ak = &mut a[k];
        for r in 0..6 {
            for l in 0..LANES {
                ak[r][l] = ap[r][l] + s[r] * qdd[l];
            }
        }
    }
}

/// Solves rows `rows` of the consecutive columns (length `ld` each) in `block` (at most
/// [`LANES`] of them), the missing lanes taken from `pad`.
fn solve_block(
    f: &Factor<'_>,
    w: &mut [LaneVector],
    a: &mut [LaneVector],
    block: &mut [f64],
    ld: usize,
    rows: std::ops::Range<usize>,
    pad: &mut [Vec<f64>],
) {
    let mut cols: Vec<&mut [f64]> = block.chunks_mut(ld).map(|c| &mut c[rows.clone()]).collect();
    let missing = LANES - cols.len();
    for p in pad.iter_mut().take(missing) {
        p.fill(0.0);
        cols.push(&mut p[..]);
    }
    solve(f, w, a, &mut cols);
}

/// The linearization's dynamic blocks for a model without mimic followers, in `O(n²)` time and
/// no `n × n` scratch: with `n` coordinates, writes `∂q̈/∂q` into `a[n.., ..n]`, `∂q̈/∂q̇` into
/// `a[n.., n..]` and `M⁻¹` into `b[n.., ..]` (`a` is `2n × 2n`, `b` is `2n × n`, both zero on
/// entry), and returns `q̈` at `(ws.qt, ws.vt)` under the joint forces `tau`. Returns `None`,
/// with nothing written, for a model it does not apply to: mimic followers, a tree joint that is
/// not coordinate `k`, or subtrees that are not contiguous ranges of joints.
///
/// `ws.qt` and `ws.vt` must hold the point (tree order is coordinate order without followers).
pub(crate) fn linearize_tree(
    model: &Model,
    ws: &mut Workspace,
    tau: &[f64],
    damping: Damping,
    a: &mut DMatrix<f64>,
    b: &mut DMatrix<f64>,
) -> Result<Option<Vec<f64>>> {
    let n = model.joints.len();
    let one_to_one = model.joints.iter().enumerate().all(|(k, j)| j.coordinate == k && j.multiplier == 1.0);
    if model.has_followers || !one_to_one || n < DENSE_BELOW {
        return Ok(None);
    }
    let Some(tree) = Tree::new(model) else { return Ok(None) };
    let parent: Vec<Option<usize>> = model.joints.iter().map(|j| j.parent).collect();
    let viscous: Vec<f64> = model
        .joints
        .iter()
        .map(|j| {
            if damping == Damping::Viscous {
                j.multiplier * j.multiplier * j.properties.damping
            } else {
                0.0
            }
        })
        .collect();
    kinematics(model, ws);
    factor(model, ws)?;
    let mut w = vec![[[0.0; LANES]; 6]; n];
    let mut acc = vec![[[0.0; LANES]; 6]; n];
    let mut pad = vec![vec![0.0; n]; LANES];
    // q̈ = M⁻¹ (τ − b(q, q̇) − D q̇).
    ws.at.fill(0.0);
    rnea_in_place(model, ws, &base_acceleration(model));
    let mut qdd: Vec<f64> = (0..n).map(|k| tau[k] - ws.taut[k] - viscous[k] * ws.vt[k]).collect();
    {
        let f = Factor { tree: &tree, parent: &parent, s: &ws.s, u: &ws.u_vec, d_inv: &ws.d_inv };
        solve_block(&f, &mut w, &mut acc, &mut qdd, n, 0..n, &mut pad);
    }
    // ∂τ/∂(q, q̇) of RNEA at that acceleration, column by column, then −M⁻¹ times them, and
    // the columns of M⁻¹, [`LANES`] columns at a time.
    ws.at.copy_from_slice(&qdd);
    rnea_derivative_terms(model, ws);
    let ld = 2 * n;
    let (left, right) = a.as_mut_slice().split_at_mut(n * ld);
    for i in 0..n {
        right[i * ld + i] = 1.0;
    }
    let bs = b.as_mut_slice();
    let f = Factor { tree: &tree, parent: &parent, s: &ws.s, u: &ws.u_vec, d_inv: &ws.d_inv };
    let blocks = left.chunks_mut(LANES * ld).zip(right.chunks_mut(LANES * ld)).zip(bs.chunks_mut(LANES * ld));
    for (g, ((bq, bv), bb)) in blocks.enumerate() {
        let j0 = g * LANES;
        let count = bq.len() / ld;
        for (jj, (cq, cv)) in bq.chunks_mut(ld).zip(bv.chunks_mut(ld)).enumerate() {
            let j = j0 + jj;
            let (cq, cv) = (&mut cq[n..], &mut cv[n..]);
            // i ≼ j (i from j up to the root): S_iᵀ φ_j and S_iᵀ γ_j.
            let mut i = Some(j);
            while let Some(r) = i {
                cq[r] = ws.s[r].dot(&ws.phi[j]);
                cv[r] = ws.s[r].dot(&ws.gamma[j]);
                i = parent[r];
            }
            // j ≺ i: the strict descendants of j, the range after it.
            for r in j + 1..=tree.last[j] {
                cq[r] = ws.row_r[r].dot(&ws.sdot[j]) - ws.row_s[r].dot(&ws.beta[j]);
                cv[r] = 2.0 * ws.row_s[r].dot(&ws.sdot[j]) + ws.row_r[r].dot(&ws.s[j]);
            }
            cv[j] += viscous[j];
        }
        for blk in [&mut *bq, &mut *bv] {
            solve_block(&f, &mut w, &mut acc, blk, ld, n..2 * n, &mut pad);
            for c in blk.chunks_mut(ld) {
                c[n..].iter_mut().for_each(|x| *x = -*x);
            }
        }
        for (jj, cb) in bb.chunks_mut(ld).enumerate() {
            cb[n + j0 + jj] = 1.0;
        }
        solve_block(&f, &mut w, &mut acc, bb, ld, n..2 * n, &mut pad);
        debug_assert!(count <= LANES);
    }
    Ok(Some(qdd))
}
