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

/// From this many coordinates the column blocks of [`linearize_tree`] run on rayon's threads
/// (when there is more than one): below, a block's three `O(n)` solves are too short for the
/// hand-off to pay.
pub(crate) const PARALLEL_FROM: usize = 96;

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
const LANES: usize = 8;
type Lanes = [f64; LANES];
type LaneVector = [Lanes; 6];

/// The factorization of [`factor`] with the tree, as [`solve`] reads it.
struct Factor<'a> {
    tree: &'a Tree,
    parent: &'a [Option<usize>],
    s: &'a [V6],
    u: &'a [V6],
    d_inv: &'a [f64],
}

/// A spatial vector as a plain array (indexing without bounds checks in the lane loops).
type V6 = [f64; 6];

fn arrays(v: &[Vector6<f64>]) -> Vec<V6> {
    v.iter().map(|x| std::array::from_fn(|r| x[r])).collect()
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

/// Which right-hand sides a [`solve_columns`] call builds for its columns `j`.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Rhs {
    /// `−∂τ/∂q_j` (so that the solve gives `∂q̈/∂q_j`).
    Position,
    /// `−∂τ/∂q̇_j`, viscous damping included.
    Velocity,
    /// The unit vector `e_j` (a column of `M⁻¹`).
    Unit,
}

/// What [`solve_columns`] reads besides the factorization: the RNEA derivative terms.
struct Terms<'a> {
    phi: &'a [Vector6<f64>],
    gamma: &'a [Vector6<f64>],
    sdot: &'a [Vector6<f64>],
    beta: &'a [Vector6<f64>],
    row_r: &'a [V6],
    row_s: &'a [V6],
    viscous: &'a [f64],
}

/// One block's columns of `∂q̈/∂q` and `∂q̈/∂q̇` (in `A`) and of `M⁻¹` (in `B`), with its index.
type BlockColumns<'a> = (usize, ((&'a mut [f64], &'a mut [f64]), &'a mut [f64]));

/// Scratch of [`solve_columns`]: per joint the lanes of `w` (backward), `a` (forward) and of the
/// right-hand side as the backward pass leaves it.
struct Scratch {
    w: Vec<LaneVector>,
    a: Vec<LaneVector>,
    x: Vec<Lanes>,
}

impl Scratch {
    fn new(n: usize) -> Self {
        Scratch { w: vec![ZERO_LANES; n], a: vec![ZERO_LANES; n], x: vec![[0.0; LANES]; n] }
    }
}

/// `Σ_r c_r v_r` per lane.
#[inline(always)]
fn lane_dot(c: &V6, v: &LaneVector) -> Lanes {
    let mut out = [0.0; LANES];
    for (cr, vr) in c.iter().zip(v) {
        for (o, x) in out.iter_mut().zip(vr) {
            *o += cr * x;
        }
    }
    out
}

/// `base + c xᵀ` (row `r`, lane `l`: `base_rl + c_r x_l`).
#[inline(always)]
fn lane_axpy(base: &LaneVector, c: &V6, x: &Lanes) -> LaneVector {
    let mut out = *base;
    for (or, cr) in out.iter_mut().zip(c) {
        for (o, xl) in or.iter_mut().zip(x) {
            *o += cr * xl;
        }
    }
    out
}

const ZERO_LANES: LaneVector = [[0.0; LANES]; 6];

/// Solves `M q̈ = x` for the right-hand sides `x` of kind `rhs` of the columns `j0..j0 + out.len()`
/// (at most [`LANES`]) and writes `q̈` into `out` (rows `0..n` of each). The right-hand side is
/// built inside the backward pass, lane by lane from the derivative terms: for a row `i ≼ j` it is
/// `S_iᵀ φ_j` (or `γ_j`), for `j ≺ i` the row terms against `Ṡ_j`, `β_j` (or `S_j`), else zero,
/// as in [`super::derivatives`]. Returns false when an entry written is not finite.
fn solve_columns(
    f: &Factor<'_>,
    t: &Terms<'_>,
    rhs: Rhs,
    j0: usize,
    scratch: &mut Scratch,
    out: &mut [&mut [f64]],
) -> bool {
    let nt = f.s.len();
    let count = out.len();
    debug_assert!((1..=LANES).contains(&count));
    let last = &f.tree.last;
    // The lanes' columns; a missing lane repeats the last column and is not written.
    let cols: [usize; LANES] = std::array::from_fn(|l| j0 + l.min(count - 1));
    // Per lane: the column's vector for rows i ≼ j, and the two for rows j ≺ i (against the
    // row terms R_i and S-row terms of row i), signed so that the sum is −∂τ_i/∂x_j.
    let mut anc_v: LaneVector = [[0.0; LANES]; 6];
    let mut dsc_a: LaneVector = [[0.0; LANES]; 6];
    let mut dsc_b: LaneVector = [[0.0; LANES]; 6];
    let mut diag: Lanes = [0.0; LANES];
    for (l, &j) in cols.iter().enumerate() {
        let (v, da, db) = match rhs {
            Rhs::Position => (t.phi[j], t.sdot[j], -t.beta[j]),
            Rhs::Velocity => (t.gamma[j], f.s[j].into(), t.sdot[j] * 2.0),
            Rhs::Unit => (Vector6::zeros(), Vector6::zeros(), Vector6::zeros()),
        };
        for r in 0..6 {
            anc_v[r][l] = v[r];
            dsc_a[r][l] = da[r];
            dsc_b[r][l] = db[r];
        }
        diag[l] = match rhs {
            Rhs::Velocity => t.viscous[j],
            Rhs::Unit => 1.0,
            Rhs::Position => 0.0,
        };
    }
    // Rows after the last descendant of the block's columns have a zero right-hand side and,
    // with all their subtrees, pass nothing up: the backward pass starts below them.
    let kmax = match rhs {
        Rhs::Unit => cols[LANES - 1],
        _ => cols.iter().map(|&j| last[j]).max().unwrap_or(0),
    };
    let min_last = cols.iter().map(|&j| last[j]).min().unwrap_or(0);
    let Scratch { w, a, x } = scratch;
    for k in (0..=kmax).rev() {
        // What the children pass up: read in place for the one child of a chain's joint.
        let mut sum = [[0.0; LANES]; 6];
        let kids = &f.tree.children[f.tree.start[k]..f.tree.start[k + 1]];
        let p: &LaneVector = match kids {
            [] => &ZERO_LANES,
            [c] if *c <= kmax => &w[*c],
            _ => {
                for &c in kids.iter().filter(|&&c| c <= kmax) {
                    for (pr, wr) in sum.iter_mut().zip(&w[c]) {
                        for (pl, wl) in pr.iter_mut().zip(wr) {
                            *pl += wl;
                        }
                    }
                }
                &sum
            }
        };
        let (s, u, d) = (&f.s[k], &f.u[k], f.d_inv[k]);
        // The right-hand side of row k for each lane.
        let mut xk: Lanes = [0.0; LANES];
        if rhs == Rhs::Unit {
            for (v, &j) in xk.iter_mut().zip(&cols) {
                *v = if j == k { 1.0 } else { 0.0 };
            }
        } else {
            // Row k is below every column (a descendant of each) in most rows of a block, or
            // above every column: then only one side of the right-hand side is computed.
            let last_k = last[k];
            let below = |j: usize| j < k && k <= last[j];
            let above = |j: usize| k <= j && j <= last_k;
            let down = || {
                let (da, db) = (lane_dot(&t.row_r[k], &dsc_a), lane_dot(&t.row_s[k], &dsc_b));
                std::array::from_fn::<f64, LANES, _>(|l| da[l] + db[l])
            };
            // The columns are increasing: all of them are strict ancestors of row k when the
            // last is before k and k is in the subtree of the first with the shortest subtree.
            if cols[LANES - 1] < k && k <= min_last {
                for (v, d) in xk.iter_mut().zip(down()) {
                    *v = -d;
                }
            } else if k < cols[0] && cols[LANES - 1] <= last_k {
                for (v, up) in xk.iter_mut().zip(lane_dot(s, &anc_v)) {
                    *v = -up;
                }
            } else {
                let (up, down) = (lane_dot(s, &anc_v), down());
                for (l, &j) in cols.iter().enumerate() {
                    let v = if above(j) {
                        up[l] + if j == k { diag[l] } else { 0.0 }
                    } else if below(j) {
                        down[l]
                    } else {
                        0.0
                    };
                    xk[l] = -v;
                }
            }
        }
        let sp = lane_dot(s, p);
        let mut scaled: Lanes = [0.0; LANES];
        for ((v, sc), spl) in xk.iter_mut().zip(scaled.iter_mut()).zip(&sp) {
            *v -= spl;
            *sc = *v * d;
        }
        x[k] = xk;
        let wk = lane_axpy(p, u, &scaled);
        w[k] = wk;
    }
    for k in 0..nt {
        let ap = match f.parent[k] {
            Some(p) => &a[p],
            None => &ZERO_LANES,
        };
        let (s, u, d) = (&f.s[k], &f.u[k], f.d_inv[k]);
        let ua = lane_dot(u, ap);
        let mut qdd: Lanes = if k <= kmax { x[k] } else { [0.0; LANES] };
        for (v, ual) in qdd.iter_mut().zip(&ua) {
            *v = (*v - ual) * d;
        }
        x[k] = qdd;
        let ak = lane_axpy(ap, s, &qdd);
        a[k] = ak;
    }
    // The lanes out to their columns.
    let mut finite = true;
    for (l, o) in out.iter_mut().enumerate() {
        for (ok, xk) in o.iter_mut().zip(x.iter()) {
            *ok = xk[l];
            finite &= ok.is_finite();
        }
    }
    finite
}

/// The linearization's dynamic blocks for a model without mimic followers, in `O(n²)` time and
/// no `n × n` scratch: with `n` coordinates, writes `∂q̈/∂q` into `a[n.., ..n]`, `∂q̈/∂q̇` into
/// `a[n.., n..]` and `M⁻¹` into `b[n.., ..]` (`a` is `2n × 2n`, `b` is `2n × n`, both zero on
/// entry), and returns `q̈` at `(ws.qt, ws.vt)` under the joint forces `tau`, with whether
/// it and every entry written are finite. Returns `None`,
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
) -> Result<Option<(Vec<f64>, bool)>> {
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
    let mut scratch = Scratch::new(n);
    // q̈ = M⁻¹ (τ − b(q, q̇) − D q̇): the old lane solve on one column.
    ws.at.fill(0.0);
    rnea_in_place(model, ws, &base_acceleration(model));
    let mut qdd: Vec<f64> = (0..n).map(|k| tau[k] - ws.taut[k] - viscous[k] * ws.vt[k]).collect();
    {
        let (s6, u6) = (arrays(&ws.s), arrays(&ws.u_vec));
        let f = Factor { tree: &tree, parent: &parent, s: &s6, u: &u6, d_inv: &ws.d_inv };
        let mut pad = vec![vec![0.0; n]; LANES - 1];
        let mut cols: Vec<&mut [f64]> = vec![&mut qdd[..]];
        cols.extend(pad.iter_mut().map(|p| &mut p[..]));
        solve(&f, &mut scratch.w, &mut scratch.a, &mut cols);
    }
    // ∂τ/∂(q, q̇) of RNEA at that acceleration, then −M⁻¹ times them, and the columns of M⁻¹,
    // [`LANES`] columns at a time, each right-hand side built inside its solve.
    ws.at.copy_from_slice(&qdd);
    rnea_derivative_terms(model, ws);
    let ld = 2 * n;
    let (left, right) = a.as_mut_slice().split_at_mut(n * ld);
    let bs = b.as_mut_slice();
    let (s6, u6) = (arrays(&ws.s), arrays(&ws.u_vec));
    let (row_r, row_s) = (arrays(&ws.row_r), arrays(&ws.row_s));
    let f = Factor { tree: &tree, parent: &parent, s: &s6, u: &u6, d_inv: &ws.d_inv };
    let t = Terms {
        phi: &ws.phi,
        gamma: &ws.gamma,
        sdot: &ws.sdot,
        beta: &ws.beta,
        row_r: &row_r,
        row_s: &row_s,
        viscous: &viscous,
    };
    // One block: the LANES columns g·LANES.. of ∂q̈/∂q, of ∂q̈/∂q̇ (with the identity above it in
    // A) and of M⁻¹.
    let block = |scratch: &mut Scratch, (g, ((bq, bv), bb)): BlockColumns<'_>| {
        for (c, col) in bv.chunks_mut(ld).enumerate() {
            col[g * LANES + c] = 1.0;
        }
        let mut finite = true;
        for (blk, rhs) in [(bq, Rhs::Position), (bv, Rhs::Velocity), (bb, Rhs::Unit)] {
            let mut out: Vec<&mut [f64]> = blk.chunks_mut(ld).map(|c| &mut c[n..]).collect();
            finite &= solve_columns(&f, &t, rhs, g * LANES, scratch, &mut out);
        }
        finite
    };
    let width = LANES * ld;
    let finite_blocks = if n >= PARALLEL_FROM && rayon::current_num_threads() > 1 {
        use rayon::prelude::*;
        // Blocks are independent (each reads the factorization and the derivative terms and
        // writes its own columns): spread over the threads, each with its own scratch.
        left.par_chunks_mut(width)
            .zip(right.par_chunks_mut(width))
            .zip(bs.par_chunks_mut(width))
            .enumerate()
            .map_init(|| Scratch::new(n), block)
            .reduce(|| true, |x, y| x & y)
    } else {
        let blocks = left.chunks_mut(width).zip(right.chunks_mut(width)).zip(bs.chunks_mut(width));
        blocks.enumerate().fold(true, |ok, item| ok & block(&mut scratch, item))
    };
    let finite = finite_blocks && qdd.iter().all(|v| v.is_finite());
    Ok(Some((qdd, finite)))
}
