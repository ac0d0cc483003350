//! Varga's Schur method: pole placement on the ordered real Schur form, one 1x1 or 2x2 block at
//! a time.
//!
//! `A = Q T Qᵀ` with the eigenvalues that stay (partial placement: inside the threshold; or
//! already equal to a requested pole, e.g. an uncontrollable mode that is requested) moved to the
//! leading part. The trailing block of `T` is assigned its poles by a feedback acting on its
//! columns only, which keeps `T − B̃ F` block upper triangular; the placed block is then swapped
//! up to join the leading part (Bai–Demmel swaps) and the next unplaced block comes to the
//! bottom. Each step is a 1- or 2-dimensional problem, so poles of any multiplicity can be
//! placed (a pole repeated more often than rank(B) yields a Jordan block: check it through the
//! characteristic polynomial, not through computed eigenvalues).
//!
//! # References
//! * A. Varga, "A Schur method for pole assignment", IEEE TAC 26(2), 1981.
//! * SLICOT SB01BD documentation (partial placement with a threshold `ALPHA`).
//! * Z. Bai, J. W. Demmel, "On swapping diagonal blocks in real Schur form", 1993.

// Guards are written `!(x > t)` on purpose: a NaN must take the rejecting branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{MethodOutcome, PlaceOptions, PlacementWarning, PoleItem};
use crate::error::{Error, Result};
use crate::linalg;
use crate::linalg::swap::SchurState;
use nalgebra::{Complex, DMatrix};

pub(crate) fn place_schur(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    items: &[PoleItem],
    options: &PlaceOptions,
) -> Result<MethodOutcome> {
    let n = a.nrows();
    let m = b.ncols();
    let (q, mut t) = linalg::real_schur(a)?;
    for i in 0..n {
        for j in 0..i.saturating_sub(1) {
            t[(i, j)] = 0.0;
        }
        if i > 0 && t[(i, i - 1)].abs() <= f64::EPSILON * (t[(i, i)].abs() + t[(i - 1, i - 1)].abs()) {
            t[(i, i - 1)] = 0.0;
        }
    }
    let bt = q.transpose() * b;
    let mut st = SchurState { t, q, b: bt, k: DMatrix::zeros(m, n) };
    let mut j = 0;
    while j < n {
        let s = st.block_size(j);
        st.standardize(j, s);
        j += st.block_size(j);
    }
    let scale = (a.norm_squared() + b.norm_squared()).sqrt().max(f64::MIN_POSITIVE);
    let ctrl_tol = options.controllability_tolerance * scale;
    let mut warnings = Vec::new();
    let mut desired: Vec<PoleItem> = items.to_vec();
    let mut kept = Vec::new();

    // Leading part: kept eigenvalues, and eigenvalues that already equal a requested pole.
    let mut top = 0;
    let mut j = 0;
    while j < n {
        let s = st.block_size(j);
        let ev = block_eigenvalue(&st.t, j, s);
        let keep = options.partial.is_some_and(|p| p.keeps(ev));
        let matched = !keep && take_matching(&mut desired, ev, s, options.multiplicity_tolerance);
        if keep || matched {
            if keep {
                kept.push(ev);
                if s == 2 {
                    kept.push(ev.conj());
                }
            }
            move_up(&mut st, j, top, &mut warnings);
            top += s;
        }
        j += s;
    }

    let mut guard = 0;
    while top < n {
        guard += 1;
        if guard > 4 * n + 4 {
            return Err(Error::NoConvergence {
                algorithm: "Schur placement block loop",
                iterations: 4 * n + 4,
            });
        }
        let last = last_block(&st, top);
        let k = n - last;
        let has_real = desired.iter().any(|d| matches!(d, PoleItem::Real(_)));
        let has_pair = desired.iter().any(|d| matches!(d, PoleItem::Pair(_)));
        let (start, targets) = if k == 1 {
            let ev = st.t[(last, last)];
            if st.b.row(last).norm() <= ctrl_tol {
                return Err(Error::UncontrollableMode {
                    mode: Complex::new(ev, 0.0),
                    sigma_min: st.b.row(last).norm(),
                });
            }
            if has_real {
                (last, vec![take_real(&mut desired)])
            } else {
                // Only pairs left: bring another 1x1 block right above the last one.
                let other = lowest_real_block(&st, top, last).ok_or(Error::NoConvergence {
                    algorithm: "Schur placement (no 1x1 block to pair with)",
                    iterations: guard,
                })?;
                move_down(&mut st, other, last - 1, &mut warnings);
                (last - 1, vec![take_pair(&mut desired)])
            }
        } else if has_pair {
            (last, vec![take_pair(&mut desired)])
        } else {
            let p1 = take_real(&mut desired);
            let p2 = take_real(&mut desired);
            (last, vec![p1, p2])
        };
        let g = n - start;
        place_block(&mut st, start, g, &targets, ctrl_tol)?;
        // The placed group joins the leading part.
        let mut jj = start;
        while jj < n {
            let s = st.block_size(jj);
            st.standardize(jj, s);
            let s = st.block_size(jj);
            move_up(&mut st, jj, top, &mut warnings);
            top += s;
            jj += s;
        }
    }
    let gain = &st.k * st.q.transpose();
    Ok(MethodOutcome { gain, eigenvector_condition: None, iterations: 0, warnings, kept })
}

/// The eigenvalue with non-negative imaginary part of the block at `j`.
fn block_eigenvalue(t: &DMatrix<f64>, j: usize, s: usize) -> Complex<f64> {
    if s == 1 {
        return Complex::new(t[(j, j)], 0.0);
    }
    let (a, b, c, d) = (t[(j, j)], t[(j, j + 1)], t[(j + 1, j)], t[(j + 1, j + 1)]);
    let half = 0.5 * (a - d);
    let disc = half * half + b * c;
    Complex::new(0.5 * (a + d), (-disc).max(0.0).sqrt())
}

fn take_matching(desired: &mut Vec<PoleItem>, ev: Complex<f64>, s: usize, tol: f64) -> bool {
    let hit = desired.iter().position(|d| match (*d, s) {
        (PoleItem::Real(x), 1) => (x - ev.re).abs() <= tol * ev.norm().max(1.0),
        (PoleItem::Pair(c), 2) => (c - ev).norm() <= tol * ev.norm().max(1.0),
        _ => false,
    });
    match hit {
        Some(i) => {
            desired.remove(i);
            true
        }
        None => false,
    }
}

fn take_real(desired: &mut Vec<PoleItem>) -> PoleItem {
    let i = desired.iter().position(|d| matches!(d, PoleItem::Real(_))).unwrap_or(0);
    desired.remove(i)
}

fn take_pair(desired: &mut Vec<PoleItem>) -> PoleItem {
    let i = desired.iter().position(|d| matches!(d, PoleItem::Pair(_))).unwrap_or(0);
    desired.remove(i)
}

/// Start of the last diagonal block at or after `top`.
fn last_block(st: &SchurState, top: usize) -> usize {
    let n = st.t.nrows();
    let mut j = top;
    let mut last = top;
    while j < n {
        last = j;
        j += st.block_size(j);
    }
    last
}

/// Start of the lowest 1x1 block in `top..before`.
fn lowest_real_block(st: &SchurState, top: usize, before: usize) -> Option<usize> {
    let mut j = top;
    let mut found = None;
    while j < before {
        let s = st.block_size(j);
        if s == 1 {
            found = Some(j);
        }
        j += s;
    }
    found
}

/// Moves the block at `from` up until it starts at `to`.
fn move_up(st: &mut SchurState, mut from: usize, to: usize, warnings: &mut Vec<PlacementWarning>) {
    while from > to {
        let s = st.block_size(from);
        // Start of the block directly above.
        let mut j = to;
        let mut above = to;
        while j < from {
            above = j;
            j += st.block_size(j);
        }
        let p = from - above;
        if !st.swap(above, p, s) {
            warnings.push(PlacementWarning::InaccurateSwap { position: above });
            return;
        }
        from = above;
    }
}

/// Moves the 1x1 block at `from` down until it sits at `to`.
fn move_down(st: &mut SchurState, mut from: usize, to: usize, warnings: &mut Vec<PlacementWarning>) {
    while from < to {
        let q = st.block_size(from + 1);
        if !st.swap(from, 1, q) {
            warnings.push(PlacementWarning::InaccurateSwap { position: from });
            return;
        }
        from += q;
    }
}

/// Assigns `targets` to the trailing `g x g` group starting at `j` by feedback on its columns.
fn place_block(st: &mut SchurState, j: usize, g: usize, targets: &[PoleItem], tol: f64) -> Result<()> {
    let m = st.b.ncols();
    let tg = st.t.view((j, j), (g, g)).into_owned();
    let bg = st.b.rows(j, g).into_owned();
    let f = if g == 1 {
        let p = match targets.first() {
            Some(PoleItem::Real(x)) => *x,
            _ => return Err(internal("1x1 block needs a real pole")),
        };
        let bn2 = bg.norm_squared();
        bg.transpose() * ((tg[(0, 0)] - p) / bn2)
    } else {
        let (sum, prod, md) = match targets {
            [PoleItem::Pair(c)] => {
                (2.0 * c.re, c.norm_sqr(), DMatrix::from_row_slice(2, 2, &[c.re, c.im, -c.im, c.re]))
            }
            [PoleItem::Real(x), PoleItem::Real(y)] => {
                (x + y, x * y, DMatrix::from_row_slice(2, 2, &[*x, 0.0, 0.0, *y]))
            }
            _ => return Err(internal("2x2 block needs a pair or two real poles")),
        };
        let (u, sv, vt) = super::thin_svd(&bg)?;
        let s1 = sv[0];
        let s2 = if sv.len() > 1 { sv[1] } else { 0.0 };
        if s1 <= tol {
            let ev = block_eigenvalue(&st.t, j, 2);
            return Err(Error::UncontrollableMode { mode: ev, sigma_min: s1 });
        }
        if s2 > tol.max(1e-8 * s1) {
            // Full rank: F = B_g⁺ (T_g − M_d) = V Σ⁻¹ Uᵀ (T_g − M_d).
            let sinv = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1.0 / s1, 1.0 / s2]));
            vt.rows(0, 2).transpose() * sinv * u.columns(0, 2).transpose() * (&tg - md)
        } else {
            // Rank one: T_g − u gᵀ with Ackermann on the 2x2 pair (T_g, u).
            let u1 = u.column(0).into_owned();
            let v1 = vt.row(0).transpose();
            let tu = &tg * &u1;
            let ctrb = DMatrix::from_columns(&[u1.clone(), tu]);
            let det = ctrb.determinant();
            if det.abs() <= tol * tg.norm().max(1.0) {
                let ev = block_eigenvalue(&st.t, j, 2);
                return Err(Error::UncontrollableMode { mode: ev, sigma_min: det.abs() });
            }
            let id = DMatrix::<f64>::identity(2, 2);
            let ptg = &tg * &tg - &tg * sum + id * prod;
            let w = ctrb.transpose().lu().solve(&DMatrix::from_column_slice(2, 1, &[0.0, 1.0])).ok_or_else(
                || Error::Singular { what: "2x2 controllability matrix", rcond: crate::linalg::rcond(&ctrb) },
            )?;
            let gt = w.transpose() * ptg; // 1 x 2
            (v1 * gt) / s1
        }
    };
    debug_assert_eq!(f.nrows(), m);
    // T[:, j..] −= B̃ F,  K̃[:, j..] += F
    let delta = &st.b * &f;
    let mut cols = st.t.columns_mut(j, g);
    cols -= delta;
    let mut kc = st.k.columns_mut(j, g);
    kc += &f;
    // Rows below j are zero in these columns except the group itself; clear rounding there.
    Ok(())
}

fn internal(what: &str) -> Error {
    Error::InvalidArgument {
        what: "Schur placement",
        value: what.to_string(),
        reason: "internal consistency check failed".to_string(),
    }
}
