//! Robust pole placement by eigenstructure assignment (Kautsky–Nichols–Van Dooren method 0 for
//! real poles, an exact Tits–Yang style update for complex-conjugate pairs).
//!
//! The closed loop `A − B K = X Λ X⁻¹` has eigenvector `x_j` in the admissible subspace
//! `S_j = { x : U₁ᵀ (A − λ_j I) x = 0 }` (U₁ spans the orthogonal complement of range(B)). Any
//! invertible `X` with columns in the `S_j` gives a gain; the freedom is used to make `X` well
//! conditioned. With unit columns, `κ₂(X)` is small when `|det X|` is large (Hadamard), so every
//! update replaces one eigenvector — or a conjugate pair — by the admissible unit vector that
//! maximizes `|det X|` with the other columns fixed (or, while over-relaxing, a step past that
//! maximizer that still increases `|det X|`), so the iteration is monotone in `|det X|`.
//!
//! `|det X|` is only a proxy for `κ(X)`, and late sweeps that still raise it can make `κ` worse.
//! After every sweep `X_r⁻¹` is recomputed anyway, so the Frobenius condition number
//! `κ_F(X) = ‖X‖_F ‖X⁻¹‖_F = √n ‖X⁻¹‖_F` (unit columns; `κ₂ ≤ κ_F ≤ n κ₂`) costs O(n²); the
//! iterate with the smallest `κ_F` is the one returned. Stopping rule, whichever comes first:
//! * a plain sweep raises `|det X|` by less than the relative tolerance (converged);
//! * the best `κ_F` has not improved by more than the relative tolerance in 4 consecutive sweeps
//!   (converged: the conditioning has stalled);
//! * the sweep bound (reported as a warning with the gain of the last sweep).
//!
//! Starting point: column `j` of `X_r` starts from the basis `s_1, …, s_d` of its subspace
//! (the orthonormalized `[W; I]` below, so `s_k` is the admissible vector whose input-space
//! coordinates are about `e_k`), a real pole from `s_(j mod d)`, a pair from `Σ_k e^{iπ k (j+1)/d}
//! s_k` (Fourier weights: `Re x` and `Im x` start from different mixtures, and pairs at different
//! columns from different frequencies). So the starting columns spread over all the input
//! directions. The plain sum of the basis vectors (as scipy's YT starts) gives nearly parallel
//! columns when the subspaces are close to each other, as they are for a discretized model
//! (`A ≈ I`), which this start avoids (`docs/performance.md`, "Pole placement", has the figures
//! for the Panda observer problem).
//!
//! Over-relaxation: the cyclic coordinate ascent converges linearly and slowly once the columns
//! interact strongly (n ≳ 30). Each column step therefore moves to `(1 + ω) x* − ω x_old`
//! (normalized; for a pair the phase of `x*` is first aligned with `x_old`), `ω = 0.8`, whenever
//! that still increases `|det X|`; the fixed points are unchanged (`x* = x_old`). When an
//! over-relaxed sweep gains less than the tolerance, the remaining sweeps are plain ones.
//!
//! Implementation notes (why it is fast):
//! * Everything runs in real arithmetic on `X_r = [.., x_j, .., Re x_k, Im x_k, ..]` (one real
//!   column per real pole, two per conjugate pair): `[x, x̄] = [Re x, Im x] [[1, 1], [i, −i]]`, so
//!   `|det X| = 2^(pairs) |det X_r|`, and only d-dimensional coefficient vectors are complex.
//! * `U₁ᵀ A U₁` is reduced once to Hessenberg form `H`; each `S_j` then comes from a Hessenberg
//!   solve `(H − λ_j I) W = −F` (O(n² r), real for real poles) and a Cholesky QR of `[W; I]`
//!   (Gram–Schmidt twice if that is ill-conditioned), instead of an SVD per
//!   pole. A pole where that solve is singular (an uncontrollable mode, or a zero of the
//!   subsystem) falls back to an SVD null space.
//! * `Y = X_r⁻¹` is kept transposed (row k of `Y` contiguous) and updated by Sherman–Morrison (real
//!   pole) and a rank-2 Woodbury step (pair), O(n²) per column with no allocation; it is
//!   recomputed by LU after the first sweeps to stop drift, then every 4 and every 16 sweeps while
//!   the measured drift stays negligible.
//! * Columns of `X_r`, rows of `Y`, the bases and the work vectors are zero-padded to a multiple
//!   of 4 entries and stored as 4-lane vectors (`wide::f64x4`), so every dot product and update
//!   is whole vector operations; for n ≤ 16 the sweep is compiled once per padded length and fully
//!   unrolled. (Plain `f64` loops were left scalar by the compiler at these lengths.)
//! * For a pair, with rows `a, b` of `Y` and `x = S c`, the determinant ratio is the Hermitian
//!   form `cᴴ H c`, `H = (f gᴴ − g fᴴ) / 2i`, `f = conj(Sᵀ a)`, `g = conj(Sᵀ b)`: its extreme
//!   eigenvector, from a 2x2 problem in span(f, g), is the exact maximizer.
//!
//! The gain is computed without forming `X⁻¹`: with the real eigenvector basis `X_r` and real
//! block-diagonal `Λ_r`, `K X_r = V_r Σ_r⁻¹ U_rᵀ (A X_r − X_r Λ_r)` is solved by LU.
//!
//! `κ₂(X)` in the report is that of this constructed eigenvector matrix with unit complex columns
//! (computed exactly from `X_r` by an SVD: `κ(X) = κ(X_r D)` with `D = √2` on pair columns).
//!
//! # References
//! * J. Kautsky, N. K. Nichols, P. Van Dooren, Int. J. Control 41(5), 1985 (method 0).
//! * A. L. Tits, Y. Yang, IEEE TAC 41(10), 1996 (|det X| maximization, complex pairs).

// Guards are written `!(x > t)` on purpose: a NaN must take the rejecting branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{InputBasis, MethodOutcome, PlaceOptions, PlacementWarning, PoleItem};
use crate::error::{Error, Result};
use crate::linalg::eigenvectors::condition_real;
use nalgebra::{Complex, ComplexField, DMatrix};

type C64 = Complex<f64>;

const ZERO: C64 = Complex { re: 0.0, im: 0.0 };
const ONE: C64 = Complex { re: 1.0, im: 0.0 };
/// Over-relaxation factor ω of the column steps (see the module docs), chosen on the random
/// sweeps of `tests/placement_random_sweep.rs` (figures in `docs/performance.md`).
const OVER_RELAXATION: f64 = 0.8;
/// The iteration also stops after this many consecutive sweeps in which the best `κ_F(X)` did not
/// improve by more than the relative tolerance (see the module docs).
const KAPPA_PATIENCE: usize = 4;
/// Relative slack in `‖X⁻¹‖_F²` within which the final iterate counts as tied with the
/// `κ_F`-best one and is returned without comparing the two by κ₂ (see `place_robust`).
const FINAL_TIE: f64 = 2e-6;
/// The updated inverse counts as drift-free, and its refresh interval grows, when a refresh
/// moves no entry by more than this times `max |X⁻¹|`.
const NEGLIGIBLE_DRIFT: f64 = 1e-10;
/// A pair's column step keeps the current vector when `‖f‖` (the determinant ratio's
/// coefficient vector) is at or below this: the step has no direction to go.
const TINY_COEFFICIENTS: f64 = 1e-300;
/// A pair's 2 × 2 Hermitian problem is treated as rank one when `γ₂` is at or below this times
/// `|γ₁| + γ₂` (g parallel to f).
const PARALLEL_COEFFICIENTS: f64 = 1e-14;
/// The Cholesky QR of `[W; I]` is kept only when its diagonal spans at most this ratio
/// (`max / min ≤` this, i.e. the Gram matrix's condition at most its square); otherwise the basis
/// is orthonormalized by Gram–Schmidt twice.
const CHOLESKY_QR_SPREAD: f64 = 1e2;

/// Below this many states of the Hessenberg subsystem the admissible bases are computed on one
/// thread (the parallel split costs more than it saves).
const PARALLEL_BASIS_STATES: usize = 48;

mod basis;
mod kernel;

use basis::{admissible_basis, BasisSolver};
use kernel::{axpy, chunks, dot, Basis, Workspace, V};

/// Robust placement; `basis` describes range(B). See the module docs.
pub(crate) fn place_robust(
    a: &DMatrix<f64>,
    basis: &InputBasis,
    items: &[PoleItem],
    options: &PlaceOptions,
) -> Result<MethodOutcome> {
    let n = a.nrows();
    let r = basis.rank;
    if r == 0 {
        // Nothing can move; the report and the controllability check judge the request.
        return Ok(MethodOutcome {
            gain: DMatrix::zeros(basis.v_sinv.nrows(), n),
            eigenvector_condition: None,
            iterations: 0,
            warnings: vec![PlacementWarning::ZeroInput],
            kept: Vec::new(),
        });
    }
    let lambda_r = real_block_diagonal(items, n);
    if r == n {
        // Any eigenvector matrix is admissible: X = I (κ = 1), A − B K = Λ_r.
        let gain = basis.gain_for(a, &lambda_r);
        return Ok(MethodOutcome {
            gain,
            eigenvector_condition: Some(1.0),
            iterations: 0,
            warnings: Vec::new(),
            kept: Vec::new(),
        });
    }

    // Coordinates T = [U1 Qh, U_r]: the leading (n−r) block of Tᵀ A T is Hessenberg.
    let nc = n - r;
    let u1 = basis.w.columns(r, nc).into_owned();
    let a11 = u1.transpose() * a * &u1;
    let (qh, h) = nalgebra::linalg::Hessenberg::new(a11).unpack();
    let t1 = &u1 * &qh;
    let f = t1.transpose() * a * &basis.u_r;
    let mut t = DMatrix::zeros(n, n);
    t.columns_mut(0, nc).copy_from(&t1);
    t.columns_mut(nc, r).copy_from(&basis.u_r);

    // Admissible subspaces, one per item (a repeated item shares the basis of its first
    // occurrence). Real poles get real bases, pairs `S = S_re + i S_im` with `Sᴴ S = I`.
    let nchunks = chunks(n);
    // The distinct items, their bases computed in parallel (each O(nc² r), independent of the
    // others), each worker with one solver per arithmetic built on first use and reused.
    let first: Vec<usize> =
        (0..items.len()).map(|i| (0..i).find(|&j| items[j] == items[i]).unwrap_or(i)).collect();
    let distinct: Vec<usize> = (0..items.len()).filter(|&i| first[i] == i).collect();
    let compute = |(solver, csolver): &mut (Option<BasisSolver<f64>>, Option<BasisSolver<C64>>), i: usize| {
        Ok(match items[i] {
            PoleItem::Real(x) => {
                let solver = solver.get_or_insert_with(|| BasisSolver::<f64>::new(&h, &f));
                Basis::real(&admissible_basis(solver, &h, &f, x)?, nchunks)
            }
            PoleItem::Pair(c) => {
                let solver = csolver.get_or_insert_with(|| BasisSolver::<C64>::new(&h, &f));
                Basis::pair(&admissible_basis(solver, &h, &f, c)?, nchunks)
            }
        })
    };
    let computed: Vec<Basis> = if nc < PARALLEL_BASIS_STATES || distinct.len() < 2 {
        let mut solvers = (None, None);
        distinct.iter().map(|&i| compute(&mut solvers, i)).collect::<Result<_>>()?
    } else {
        use rayon::prelude::*;
        distinct
            .par_iter()
            .map_init(|| (None, None), |solvers, &i| compute(solvers, i))
            .collect::<Result<_>>()?
    };
    let mut slot = vec![0usize; items.len()];
    for (k, &i) in distinct.iter().enumerate() {
        slot[i] = k;
    }
    let bases: Vec<Basis> = (0..items.len()).map(|i| computed[slot[first[i]]].clone()).collect();

    // Column layout of X_r: one column per real pole, (Re x, Im x) per pair.
    let mut cols: Vec<usize> = Vec::with_capacity(n); // item of the (first) column
    for (i, it) in items.iter().enumerate() {
        match it {
            PoleItem::Real(_) => cols.push(i),
            PoleItem::Pair(_) => {
                cols.push(i);
                cols.push(i);
            }
        }
    }

    // Update units: (first column, item).
    let mut units: Vec<(usize, usize)> = Vec::with_capacity(items.len());
    let mut col = 0;
    for (i, it) in items.iter().enumerate() {
        units.push((col, i));
        col += if matches!(it, PoleItem::Pair(_)) { 2 } else { 1 };
    }
    let mut ws = Workspace::new(n, bases.iter().map(|s| s.d).max().unwrap_or(1));
    let mut attempt = 0;
    loop {
        initial_vectors(items, &bases, nchunks, attempt, &mut ws.x);
        if ws.refresh_inverse() {
            break;
        }
        attempt += 1;
        if attempt > 4 {
            let rcond = crate::linalg::rcond(&ws.unpadded(&ws.x));
            return Err(Error::Singular { what: "initial eigenvector matrix X", rcond });
        }
    }

    let free = bases.iter().any(|s| s.d > 1);
    let mut stale = 0;
    let mut kappa_stalled = false;
    let pair_col: Vec<bool> = (0..n).map(|j| matches!(items[cols[j]], PoleItem::Pair(_))).collect();
    let mut best = Best { x: ws.x.clone(), frob: f64::INFINITY };
    if free {
        best.offer(&ws, &pair_col, 0.0);
    }
    let mut iterations = 0;
    let mut converged = !free;
    let mut last_gain = 0.0;
    let mut warnings = Vec::new();
    if free {
        for sweep in 0..options.max_iterations {
            // Refresh X⁻¹ so rounding in the rank-one updates cannot accumulate: when the
            // admissible subspaces are close to each other (A near identity, as a discretized
            // model is) X starts ill-conditioned and the updated inverse drifts within a sweep.
            // Where the measured drift is negligible the refresh interval grows 4x (up to 16).
            if sweep > 0 {
                if !ws.maybe_refresh() {
                    let rcond = crate::linalg::rcond(&ws.unpadded(&ws.x));
                    return Err(Error::Singular { what: "eigenvector matrix X", rcond });
                }
                let before = best.frob;
                best.offer(&ws, &pair_col, 0.0);
                // κ_F² relative improvement of this sweep.
                if best.frob < before * (1.0 - 2.0 * options.relative_tolerance) {
                    stale = 0;
                } else {
                    stale += 1;
                }
                if stale >= KAPPA_PATIENCE {
                    kappa_stalled = true;
                    break;
                }
            }
            iterations += 1;
            let log_gain = ws.sweep(&bases, &units);
            last_gain = log_gain.exp_m1();
            if last_gain < options.relative_tolerance {
                if !ws.over_relax {
                    converged = true;
                    break;
                }
                // Over-relaxed sweeps have stalled: finish with plain sweeps, whose stopping
                // point is a true stationary point of the coordinate ascent.
                ws.over_relax = false;
            }
        }
    }
    // The final iterate, and the κ_F-best one if that is another: the report's κ₂ decides.
    // When the last measured drift of the updated inverse was negligible (the refresh interval
    // has grown), that inverse is good enough to rank the final iterate by κ_F; otherwise it is
    // recomputed first. A tie within 1e-6 in κ_F (2e-6 in ‖X⁻¹‖_F²) keeps the final iterate
    // without a second κ₂ SVD: in the random sweeps and the robot observer problems such ties
    // differ by at most about 1e-4 in κ₂ (checked against computing both).
    let best_is_final =
        !free || ((ws.interval > 1 || ws.refresh_inverse()) && best.offer(&ws, &pair_col, FINAL_TIE));
    if !converged && !kappa_stalled {
        warnings.push(PlacementWarning::IterationLimit {
            sweeps: options.max_iterations,
            last_gain,
            tolerance: options.relative_tolerance,
        });
    }

    // Back to original coordinates; real basis and block-diagonal Λ_r.
    let to_original = |xh: &[V]| {
        let xr = &t * ws.unpadded(xh);
        let mut scaled = xr.clone();
        for (j, &pair) in pair_col.iter().enumerate() {
            if pair {
                // Unit complex column x = u + i v ↔ real columns √2 (u, v) for κ.
                scaled.column_mut(j).scale_mut(std::f64::consts::SQRT_2);
            }
        }
        condition_real(&scaled).map(|kappa| (xr, kappa))
    };
    let (xr, kappa) = if best_is_final {
        to_original(&ws.x)?
    } else {
        let last = to_original(&ws.x)?;
        let kept = to_original(&best.x)?;
        if kept.1 < last.1 {
            kept
        } else {
            last
        }
    };
    let rhs = &basis.v_sinv * (basis.u_r.transpose() * (a * &xr - &xr * &lambda_r));
    let kt = xr
        .transpose()
        .lu()
        .solve(&rhs.transpose())
        .ok_or(Error::Singular { what: "eigenvector matrix X", rcond: 1.0 / kappa })?;
    if kt.iter().any(|v| !v.is_finite()) {
        return Err(Error::Singular { what: "eigenvector matrix X", rcond: 1.0 / kappa });
    }
    Ok(MethodOutcome {
        gain: kt.transpose(),
        eigenvector_condition: Some(kappa),
        iterations,
        warnings,
        kept: Vec::new(),
    })
}

/// The iterate with the smallest `‖X⁻¹‖_F` seen (unit columns, so `κ_F(X) = √n ‖X⁻¹‖_F`).
struct Best {
    x: Vec<V>,
    frob: f64,
}

impl Best {
    /// `ws.yt` must be the inverse of `ws.x`. For a pair, the rows of `X⁻¹` are
    /// `(a ∓ i b) / 2` from rows `a, b` of `X_r⁻¹`, so they weigh 1/2 in `‖X⁻¹‖_F²`.
    /// Returns whether it was taken: when `‖X⁻¹‖_F²` is below the best one's times `1 + slack`
    /// (the final iterate gets the slack [`FINAL_TIE`]: a tie at that level is not worth a second
    /// κ₂ SVD).
    fn offer(&mut self, ws: &Workspace, pair_col: &[bool], slack: f64) -> bool {
        let mut f = 0.0;
        for (row, &pair) in ws.yt.chunks_exact(ws.c).zip(pair_col) {
            let w = if pair { 0.5 } else { 1.0 };
            f += w * dot::<0>(row, row);
        }
        if f < self.frob * (1.0 + slack) {
            self.frob = f;
            self.x.copy_from_slice(&ws.x);
            true
        } else {
            false
        }
    }
}

/// Real block-diagonal matrix with the requested spectrum: `λ` for a real pole,
/// `[[a, b], [−b, a]]` for `a ± i b`.
pub(crate) fn real_block_diagonal(items: &[PoleItem], n: usize) -> DMatrix<f64> {
    let mut l = DMatrix::zeros(n, n);
    let mut j = 0;
    for it in items {
        match *it {
            PoleItem::Real(x) => {
                l[(j, j)] = x;
                j += 1;
            }
            PoleItem::Pair(c) => {
                l[(j, j)] = c.re;
                l[(j + 1, j + 1)] = c.re;
                l[(j, j + 1)] = c.im;
                l[(j + 1, j)] = -c.im;
                j += 2;
            }
        }
    }
    l
}

/// Starting eigenvectors, written into `x` (X_r, columns of `c` chunks); see "Starting point"
/// in the module docs. `j` is the first column of the pole's first occurrence plus the
/// occurrence number, so the occurrences of a repeated pole start from different vectors.
/// `attempt > 0` adds fixed pseudo-random weights, in case this start is singular.
fn initial_vectors(items: &[PoleItem], bases: &[Basis], c: usize, attempt: usize, x: &mut [V]) {
    let mut state: u64 = 0x2545F4914F6CDD1D ^ (attempt as u64);
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 * (1.0 / (1u64 << 53) as f64) - 0.5
    };
    // First column of each item.
    let mut first_col = Vec::with_capacity(items.len());
    let mut col = 0;
    for it in items {
        first_col.push(col);
        col += if matches!(it, PoleItem::Pair(_)) { 2 } else { 1 };
    }
    for (i, it) in items.iter().enumerate() {
        let occurrence = (0..i).filter(|&k| items[k] == *it).count();
        let first = (0..i).find(|&k| items[k] == *it).unwrap_or(i);
        let s = &bases[i];
        let d = s.d;
        // Complex weights c_k of x = S c: a unit vector for a real pole, Fourier weights
        // e^{iπ k (j + 1) / d} for a pair, j the pole's starting index (see the doc comment).
        let j = first_col[first] + occurrence;
        let mut weights = vec![ZERO; d];
        if s.is_pair() {
            for (k, w) in weights.iter_mut().enumerate() {
                *w = C64::from_polar(1.0, std::f64::consts::PI * (k * (j + 1)) as f64 / d as f64);
            }
        } else {
            weights[j % d].re = 1.0;
        }
        if attempt > 0 {
            for w in weights.iter_mut() {
                w.re += next();
                if s.is_pair() {
                    w.im += next();
                }
            }
        }
        let col = first_col[i];
        let width = if s.is_pair() { 2 } else { 1 };
        let block = &mut x[col * c..(col + width) * c];
        block.iter_mut().for_each(|v| *v = V::ZERO);
        let (cu, cv) = block.split_at_mut(c);
        for (k, w) in weights.iter().enumerate() {
            let re = &s.re[k * c..(k + 1) * c];
            axpy::<0>(w.re, re, cu);
            if s.is_pair() {
                // x = S c: u = Re S c_re − Im S c_im, v = Im S c_re + Re S c_im.
                let im = &s.im[k * c..(k + 1) * c];
                axpy::<0>(-w.im, im, cu);
                axpy::<0>(w.re, im, cv);
                axpy::<0>(w.im, re, cv);
            }
        }
        let nrm = (dot::<0>(cu, cu) + dot::<0>(cv, cv)).sqrt();
        if nrm > 0.0 {
            let inv = V::splat(nrm);
            block.iter_mut().for_each(|v| *v /= inv);
        }
    }
}
