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
//! (`A ≈ I`): for the Panda observer problem (n = 14) that start has `κ_F ≈ 1e19` and takes
//! 15–19 sweeps, this one starts at `κ_F ≈ 3.6e3`, next to the optimum, and takes 2.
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
//!   the measured drift stays negligible (at n = 14 one refresh costs half a sweep to a sweep).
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
use crate::linalg;
use crate::linalg::eigenvectors::condition_real;
use nalgebra::{Complex, ComplexField, DMatrix};
use wide::f64x4;

type C64 = Complex<f64>;

const ZERO: C64 = Complex { re: 0.0, im: 0.0 };
const ONE: C64 = Complex { re: 1.0, im: 0.0 };
/// Over-relaxation factor ω of the column steps (see the module docs). Chosen on the random
/// sweeps of `tests/placement_random_sweep.rs`: ω = 0.8 reaches the κ(X) of 20–30 plain sweeps
/// in about 10 (n ≤ 30) and beats scipy's YT median at n = 50..100 within 30 sweeps.
const OVER_RELAXATION: f64 = 0.8;
/// The iteration also stops after this many consecutive sweeps in which the best `κ_F(X)` did not
/// improve by more than the relative tolerance (see the module docs).
const KAPPA_PATIENCE: usize = 4;
/// Relative slack in `‖X⁻¹‖_F²` within which the final iterate counts as tied with the
/// `κ_F`-best one and is returned without comparing the two by κ₂ (see `place_robust`).
const FINAL_TIE: f64 = 2e-6;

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
    // One solver per arithmetic, built on first use.
    let (mut solver, mut csolver) = (None, None);
    let mut bases: Vec<Basis> = Vec::with_capacity(items.len());
    for (i, it) in items.iter().enumerate() {
        if let Some(j) = (0..i).find(|&j| items[j] == *it) {
            let s = bases[j].clone();
            bases.push(s);
            continue;
        }
        let b = match *it {
            PoleItem::Real(x) => {
                let solver = solver.get_or_insert_with(|| BasisSolver::<f64>::new(&h, &f));
                Basis::real(&admissible_basis(solver, &h, &f, x)?, nchunks)
            }
            PoleItem::Pair(c) => {
                let solver = csolver.get_or_insert_with(|| BasisSolver::<C64>::new(&h, &f));
                Basis::pair(&admissible_basis(solver, &h, &f, c)?, nchunks)
            }
        };
        bases.push(b);
    }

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
            return Err(Error::Singular { what: "initial eigenvector matrix X", rcond: 0.0 });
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
                    return Err(Error::Singular { what: "eigenvector matrix X", rcond: 0.0 });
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
    // without a second κ₂ SVD (≈ 10 µs at n = 14): in the random sweeps and the robot observer
    // problems such ties differ by at most about 1e-4 in κ₂ (measured against computing both).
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

/// Four consecutive entries of a padded column ([`wide::f64x4`]: two SSE2 registers on the
/// baseline x86-64 target, one AVX register where the build enables it).
type V = f64x4;

/// Orthonormal basis of an admissible subspace in the ascent's layout: `d` columns of `c`
/// four-entry chunks each (the state dimension rounded up to a multiple of 4, zero-padded).
#[derive(Clone)]
struct Basis {
    d: usize,
    /// Real pole: the basis; pair: `Re S`.
    re: Vec<V>,
    /// Pair: `Im S` (`Sᴴ S = I`); empty for a real pole.
    im: Vec<V>,
}

impl Basis {
    fn pad<T: Copy>(s: &DMatrix<T>, c: usize, part: impl Fn(T) -> f64) -> Vec<V> {
        let (n, d) = s.shape();
        let mut out = vec![V::ZERO; c * d];
        let flat: &mut [f64] = bytemuck::cast_slice_mut(&mut out);
        for (k, col) in s.as_slice().chunks_exact(n.max(1)).enumerate().take(d) {
            for (o, v) in flat[k * 4 * c..k * 4 * c + n].iter_mut().zip(col) {
                *o = part(*v);
            }
        }
        out
    }
    fn real(s: &DMatrix<f64>, c: usize) -> Self {
        Basis { d: s.ncols(), re: Self::pad(s, c, |v| v), im: Vec::new() }
    }
    fn pair(s: &DMatrix<C64>, c: usize) -> Self {
        Basis { d: s.ncols(), re: Self::pad(s, c, |z| z.re), im: Self::pad(s, c, |z| z.im) }
    }
    fn is_pair(&self) -> bool {
        !self.im.is_empty()
    }
}

/// The iterate in real arithmetic: `X_r` (column-major, n columns of `c` chunks) and
/// `Y = X_r⁻¹` stored transposed, so that row k of `Y` is the contiguous column k of `yt` (also
/// `c` chunks). A conjugate pair `x, x̄` of the complex eigenvector matrix is the real column pair
/// `(Re x, Im x)`; since `[x, x̄] = [u, v] [[1, 1], [i, −i]]`, `|det X| = 2^(pairs) |det X_r|` and
/// the |det X| ascent runs on `X_r` without any complex n x n arithmetic.
///
/// Padding: a column is `n` entries rounded up to a multiple of 4, stored as 4-lane vectors;
/// every entry past row `n` of `x`, `yt`, the bases and the work vectors is zero and stays zero
/// (every update is a combination of padded vectors), so each dot product and update is a whole
/// number of vector operations. For `n ≤ 16` the column steps are compiled once per chunk count
/// (the const parameter `C` of the kernels below, 0 = run-time length), which lets the compiler
/// unroll them completely.
struct Workspace {
    /// Column steps are over-relaxed by [`OVER_RELAXATION`] until a sweep stalls.
    over_relax: bool,
    n: usize,
    /// Chunks per column.
    c: usize,
    x: Vec<V>,
    yt: Vec<V>,
    lu: Vec<f64>,
    inv: Vec<f64>,
    old: Vec<V>,
    interval: usize,
    until_refresh: usize,
    row_a: Vec<V>,
    row_b: Vec<V>,
    du: Vec<V>,
    dv: Vec<V>,
    cf: Vec<C64>,
    t: Vec<C64>,
    p: Vec<C64>,
    q: Vec<C64>,
}

/// `a · b` over the first `C` chunks, reduced as `(s0 + s1) + (s2 + s3)` from one 4-lane
/// accumulator; `C = 0`: over all of `a`, by [`dot_long`].
#[inline(always)]
fn dot<const C: usize>(a: &[V], b: &[V]) -> f64 {
    if C == 0 {
        return dot_long(a, &b[..a.len()]);
    }
    let (a, b) = (&a[..C], &b[..C]);
    let mut s = V::ZERO;
    for (x, y) in a.iter().zip(b) {
        s += *x * *y;
    }
    s.reduce_add()
}

/// [`dot`] of run-time length: four vector accumulators, so that long vectors (n > 16) are not
/// bound by the latency of one chain of additions.
#[inline(always)]
fn dot_long(a: &[V], b: &[V]) -> f64 {
    let mut s = [V::ZERO; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            s[k] += x[k] * y[k];
        }
    }
    for (x, y) in ra.iter().zip(rb) {
        s[0] += *x * *y;
    }
    ((s[0] + s[1]) + (s[2] + s[3])).reduce_add()
}

/// `y += alpha x` over the first `C` chunks (`C > 0`) or over all of `y` (`C = 0`).
#[inline(always)]
fn axpy<const C: usize>(alpha: f64, x: &[V], y: &mut [V]) {
    let (x, y) = if C == 0 { (&x[..y.len()], y) } else { (&x[..C], &mut y[..C]) };
    let al = V::splat(alpha);
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += al * *xi;
    }
}

/// Number of 4-entry chunks of a padded column of length `n`.
fn chunks(n: usize) -> usize {
    n.div_ceil(4)
}

impl Workspace {
    fn new(n: usize, d: usize) -> Self {
        let c = chunks(n);
        Workspace {
            over_relax: true,
            n,
            c,
            x: vec![V::ZERO; n * c],
            yt: vec![V::ZERO; n * c],
            lu: vec![0.0; n * n],
            inv: vec![0.0; n * n],
            old: vec![V::ZERO; n * c],
            interval: 1,
            until_refresh: 0,
            row_a: vec![V::ZERO; c],
            row_b: vec![V::ZERO; c],
            du: vec![V::ZERO; c],
            dv: vec![V::ZERO; c],
            cf: vec![ZERO; d],
            t: vec![ZERO; d],
            p: vec![ZERO; d],
            q: vec![ZERO; d],
        }
    }

    /// `X_r` as an n x n column-major matrix (padding dropped).
    fn unpadded(&self, x: &[V]) -> DMatrix<f64> {
        let ld = 4 * self.c;
        let flat: &[f64] = bytemuck::cast_slice(x);
        DMatrix::from_fn(self.n, self.n, |i, j| flat[j * ld + i])
    }

    /// One sweep over every update unit (first column, basis); returns `ln` of the |det X| gain.
    fn sweep(&mut self, bases: &[Basis], units: &[(usize, usize)]) -> f64 {
        match self.c {
            1 => self.sweep_with::<1>(bases, units),
            2 => self.sweep_with::<2>(bases, units),
            3 => self.sweep_with::<3>(bases, units),
            4 => self.sweep_with::<4>(bases, units),
            _ => self.sweep_with::<0>(bases, units),
        }
    }

    fn sweep_with<const C: usize>(&mut self, bases: &[Basis], units: &[(usize, usize)]) -> f64 {
        let mut log_gain = 0.0;
        for &(j, item) in units {
            let s = &bases[item];
            log_gain += if s.is_pair() {
                self.update_pair::<C>(&s.re, &s.im, s.d, j)
            } else {
                self.update_real::<C>(&s.re, s.d, j)
            };
        }
        log_gain
    }

    /// Refreshes `yt` when due; the drift of the updated inverse against the recomputed one
    /// sets the next interval. False when X_r is singular.
    fn maybe_refresh(&mut self) -> bool {
        if self.until_refresh > 0 {
            self.until_refresh -= 1;
            return true;
        }
        self.old.copy_from_slice(&self.yt);
        if !self.refresh_inverse() {
            return false;
        }
        let (yt, old): (&[f64], &[f64]) = (bytemuck::cast_slice(&self.yt), bytemuck::cast_slice(&self.old));
        let scale = yt.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let drift = old.iter().zip(yt).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        self.interval = if drift <= 1e-10 * scale { (4 * self.interval).min(16) } else { 1 };
        self.until_refresh = self.interval - 1;
        true
    }

    /// `yt = (X_rᵀ)⁻¹` by the crate's LU solve (partial pivoting; fixed-size kernels for
    /// n ≤ 16) on `X_rᵀ` with identity right-hand sides; false when X_r is singular to working
    /// precision.
    fn refresh_inverse(&mut self) -> bool {
        let (n, ld) = (self.n, 4 * self.c);
        let x: &[f64] = bytemuck::cast_slice(&self.x);
        for i in 0..n {
            for j in 0..n {
                self.lu[j * n + i] = x[i * ld + j];
            }
        }
        self.inv.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..n {
            self.inv[c * n + c] = 1.0;
        }
        if !crate::linalg::lu::solve_in_place(&mut self.lu, n, &mut self.inv)
            || !self.inv.iter().all(|v| v.is_finite())
        {
            return false;
        }
        let yt: &mut [f64] = bytemuck::cast_slice_mut(&mut self.yt);
        for k in 0..n {
            yt[k * ld..k * ld + n].copy_from_slice(&self.inv[k * n..(k + 1) * n]);
        }
        true
    }

    /// Sherman–Morrison after column j of X_r changed by `du` (kept in `self.du`); `den` is
    /// `1 + Y_j · du`. Rows k ≠ j: `Y_k −= (Y_k · du / den) Y_j`; row j: `Y_j /= den`.
    #[inline(always)]
    fn rank_one<const C: usize>(&mut self, j: usize, den: f64) {
        let inv = 1.0 / den;
        // Local borrows: the loop must not reload the vectors' pointers and lengths per row.
        let (du, ra) = (&self.du[..], &self.row_a[..]);
        for (k, row) in self.yt.chunks_exact_mut(self.c).enumerate() {
            if k == j {
                let dv = V::splat(den);
                for v in row.iter_mut() {
                    *v /= dv;
                }
                continue;
            }
            let s = dot::<C>(row, du);
            axpy::<C>(-s * inv, ra, row);
        }
    }

    /// KNV0 step for the real pole at column j: the admissible unit vector that maximizes
    /// |det X_r| with the other columns fixed. Returns `ln` of the determinant gain.
    #[inline(always)]
    fn update_real<const C: usize>(&mut self, sl: &[V], d: usize, j: usize) -> f64 {
        let c = self.c;
        self.row_a.copy_from_slice(&self.yt[j * c..(j + 1) * c]);
        // y = Y_j is orthogonal to every other column; x = S Sᵀ y / ‖Sᵀ y‖ and the gain is ‖Sᵀ y‖.
        let mut cn2 = 0.0;
        let ra = &self.row_a[..];
        for (k, sk) in sl.chunks_exact(c).take(d).enumerate() {
            let ck = dot::<C>(sk, ra);
            self.cf[k] = C64::new(ck, 0.0);
            cn2 += ck * ck;
        }
        let cn = cn2.sqrt();
        // The current column is admissible and gives gain 1: nothing to win below rounding.
        if !(cn > 1.0 + 4.0 * f64::EPSILON) || !cn.is_finite() {
            return 0.0;
        }
        self.du.iter_mut().for_each(|v| *v = V::ZERO);
        let du = &mut self.du[..];
        for (ck, sk) in self.cf.iter().zip(sl.chunks_exact(c)).take(d) {
            axpy::<C>(ck.re / cn, sk, du);
        }
        let col = &mut self.x[j * c..(j + 1) * c];
        if self.over_relax {
            // Over-relaxation: go past the column optimum x* along x* − x_old, as long as
            // |det X| still grows (y·x_old = 1, y·x* = ‖Sᵀ y‖).
            let w = OVER_RELAXATION;
            let (wp, wv) = (V::splat(1.0 + w), V::splat(w));
            for ((t, u), x) in self.dv.iter_mut().zip(&self.du).zip(col.iter()) {
                *t = wp * *u - wv * *x;
            }
            let nt = dot::<C>(&self.dv, &self.dv).sqrt();
            let g = ((1.0 + w) * cn - w) / nt;
            if g > 1.0 + 4.0 * f64::EPSILON && nt.is_finite() {
                std::mem::swap(&mut self.du, &mut self.dv);
            }
        }
        let nrm = dot::<C>(&self.du, &self.du).sqrt();
        if !(nrm > 0.0) {
            return 0.0;
        }
        let inv = V::splat(1.0 / nrm);
        for (u, x) in self.du.iter_mut().zip(col.iter_mut()) {
            let new = *u * inv;
            *u = new - *x;
            *x = new;
        }
        let den = 1.0 + dot::<C>(&self.row_a, &self.du);
        if !(den.abs() > 1.0) {
            // Cannot happen in exact arithmetic (den = ‖Sᵀ y‖ > 1); undo and skip.
            for (x, u) in col.iter_mut().zip(&self.du) {
                *x -= *u;
            }
            return 0.0;
        }
        self.rank_one::<C>(j, den);
        den.abs().ln()
    }

    /// Over-relaxation of a pair step: `c ← normalize((1 + ω) c* − ω c_old)` with the phase of
    /// `c*` aligned to the current coordinates `c_old = Sᴴ x_old`, kept only if the determinant
    /// ratio `Im(conj(a·x) b·x)` still exceeds 1 (the current column gives exactly 1).
    #[inline(always)]
    fn over_relax_pair<const C: usize>(&mut self, sr: &[V], si: &[V], d: usize, j: usize) {
        let c = self.c;
        let (u, v) = (&self.x[j * c..(j + 1) * c], &self.x[(j + 1) * c..(j + 2) * c]);
        let mut z = ZERO;
        for k in 0..d {
            let (cr, ci) = (&sr[k * c..(k + 1) * c], &si[k * c..(k + 1) * c]);
            let old = C64::new(dot::<C>(cr, u) + dot::<C>(ci, v), dot::<C>(cr, v) - dot::<C>(ci, u));
            self.t[k] = old;
            z += old.conj() * self.cf[k];
        }
        let zn = z.norm();
        if !(zn > 0.0) {
            return;
        }
        let phase = z.conj() / zn;
        let w = OVER_RELAXATION;
        let mut nt2 = 0.0;
        for k in 0..d {
            let t = self.cf[k] * phase * (1.0 + w) - self.t[k] * w;
            self.t[k] = t;
            nt2 += t.norm_sqr();
        }
        let nt = nt2.sqrt();
        if !(nt > 0.0) || !nt.is_finite() {
            return;
        }
        let (mut ax, mut bx) = (ZERO, ZERO);
        for k in 0..d {
            self.t[k] /= nt;
            ax += self.p[k].conj() * self.t[k];
            bx += self.q[k].conj() * self.t[k];
        }
        if (ax.conj() * bx).im > 1.0 + 4.0 * f64::EPSILON {
            self.cf[..d].copy_from_slice(&self.t[..d]);
        }
    }

    /// Exact |det X| maximizer for the pair at columns j, j+1 (`u`, `v` with `x = u + i v`).
    /// With rows `a = Y_j`, `b = Y_{j+1}` and `x = S c`, the determinant ratio is
    /// `Im(conj(aᵀ S c) · bᵀ S c) = cᴴ H c`, `H = (f gᴴ − g fᴴ) / 2i`, `f = conj(Sᵀ a)`,
    /// `g = conj(Sᵀ b)`: a rank-2 Hermitian form whose extreme eigenvector (a 2x2 problem in
    /// span(f, g)) is the exact maximizer. Returns `ln` of the gain.
    #[inline(always)]
    fn update_pair<const C: usize>(&mut self, sr: &[V], si: &[V], d: usize, j: usize) -> f64 {
        let c = self.c;
        self.row_a.copy_from_slice(&self.yt[j * c..(j + 1) * c]);
        self.row_b.copy_from_slice(&self.yt[(j + 1) * c..(j + 2) * c]);
        let mut nf2 = 0.0;
        for k in 0..d {
            let (cr, ci) = (&sr[k * c..(k + 1) * c], &si[k * c..(k + 1) * c]);
            // f = conj(Sᵀ a), g = conj(Sᵀ b).
            self.p[k] = C64::new(dot::<C>(cr, &self.row_a), -dot::<C>(ci, &self.row_a));
            self.q[k] = C64::new(dot::<C>(cr, &self.row_b), -dot::<C>(ci, &self.row_b));
            nf2 += self.p[k].norm_sqr();
        }
        let nf = nf2.sqrt();
        if !(nf > 1e-300) || !nf.is_finite() {
            return 0.0;
        }
        // e1 = f/|f|, g = γ1 e1 + γ2 e2.
        let mut g1 = ZERO;
        for k in 0..d {
            g1 += (self.p[k] / nf).conj() * self.q[k];
        }
        let mut g2sq = 0.0;
        for k in 0..d {
            let r = self.q[k] - self.p[k] / nf * g1;
            g2sq += r.norm_sqr();
        }
        let g2 = g2sq.sqrt();
        let h11 = -nf * g1.im;
        let (mu, v1, v2) = if !(g2 > 1e-14 * (g1.norm() + g2)) {
            (h11, ONE, ZERO)
        } else {
            let h21 = C64::new(0.0, 0.5 * nf * g2);
            let rad = (h11 * h11 + nf * nf * g2 * g2).sqrt();
            let mu = 0.5 * (h11 + if h11 >= 0.0 { rad } else { -rad });
            let nv = (mu * mu + h21.norm_sqr()).sqrt();
            (mu, C64::new(mu / nv, 0.0), h21 / nv)
        };
        if !(mu.abs() > 1.0 + 4.0 * f64::EPSILON) || !mu.is_finite() {
            return 0.0;
        }
        // c = v1 e1 + v2 e2 with e2 = (g − γ1 e1)/γ2.
        for k in 0..d {
            let e1 = self.p[k] / nf;
            let e2 = if v2 == ZERO { ZERO } else { (self.q[k] - e1 * g1) / g2 };
            self.cf[k] = v1 * e1 + v2 * e2;
        }
        if self.over_relax && mu > 0.0 {
            self.over_relax_pair::<C>(sr, si, d, j);
        }
        // x = S c: u = S_re c_re − S_im c_im, v = S_re c_im + S_im c_re.
        self.du.iter_mut().for_each(|v| *v = V::ZERO);
        self.dv.iter_mut().for_each(|v| *v = V::ZERO);
        for k in 0..d {
            let (cr, ci) = (&sr[k * c..(k + 1) * c], &si[k * c..(k + 1) * c]);
            let ck = self.cf[k];
            axpy::<C>(ck.re, cr, &mut self.du);
            axpy::<C>(-ck.im, ci, &mut self.du);
            axpy::<C>(ck.im, cr, &mut self.dv);
            axpy::<C>(ck.re, ci, &mut self.dv);
        }
        let nrm = (dot::<C>(&self.du, &self.du) + dot::<C>(&self.dv, &self.dv)).sqrt();
        if !(nrm > 0.0) {
            return 0.0;
        }
        let inv = V::splat(1.0 / nrm);
        {
            let (left, right) = self.x.split_at_mut((j + 1) * c);
            let cu = &mut left[j * c..];
            let cv = &mut right[..c];
            for i in 0..c {
                let (nu, nv) = (self.du[i] * inv, self.dv[i] * inv);
                self.du[i] = nu - cu[i];
                self.dv[i] = nv - cv[i];
                cu[i] = nu;
                cv[i] = nv;
            }
        }
        // Woodbury: C = I + [a; b] [du, dv]; Y_k −= [Y_k·du, Y_k·dv] C⁻¹ [a; b]; rows j, j+1 ← C⁻¹ [a; b].
        let c11 = 1.0 + dot::<C>(&self.row_a, &self.du);
        let c12 = dot::<C>(&self.row_a, &self.dv);
        let c21 = dot::<C>(&self.row_b, &self.du);
        let c22 = 1.0 + dot::<C>(&self.row_b, &self.dv);
        let det = c11 * c22 - c12 * c21;
        if !(det.abs() > 1.0) || !det.is_finite() {
            // Cannot happen in exact arithmetic (|det| = |μ| > 1); undo and skip.
            let (left, right) = self.x.split_at_mut((j + 1) * c);
            for i in 0..c {
                left[j * c + i] -= self.du[i];
                right[i] -= self.dv[i];
            }
            return 0.0;
        }
        let (i11, i12, i21, i22) = (c22 / det, -c12 / det, -c21 / det, c11 / det);
        let m = if C == 0 { c } else { C };
        let (du, dv, ra, rb) = (&self.du[..m], &self.dv[..m], &self.row_a[..m], &self.row_b[..m]);
        for (k, row) in self.yt.chunks_exact_mut(c).enumerate() {
            if k == j || k == j + 1 {
                continue;
            }
            let s1 = dot::<C>(row, du);
            let s2 = dot::<C>(row, dv);
            let w1 = V::splat(s1 * i11 + s2 * i21);
            let w2 = V::splat(s1 * i12 + s2 * i22);
            for ((y, a), b) in row[..m].iter_mut().zip(ra).zip(rb) {
                *y -= w1 * *a + w2 * *b;
            }
        }
        let (left, right) = self.yt.split_at_mut((j + 1) * c);
        let ra = &mut left[j * c..];
        let rb = &mut right[..c];
        let (i11, i12, i21, i22) = (V::splat(i11), V::splat(i12), V::splat(i21), V::splat(i22));
        for i in 0..c {
            let (a, b) = (self.row_a[i], self.row_b[i]);
            ra[i] = i11 * a + i12 * b;
            rb[i] = i21 * a + i22 * b;
        }
        det.abs().ln()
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

/// Orthonormal basis (n x d, d ≥ r) of `{ z : [H − λI, F] z = 0 }` in the Hessenberg coordinates:
/// real arithmetic for a real pole (the subspace is real), complex for a pair. Where the
/// Hessenberg solve is singular (an uncontrollable mode, or a zero of the subsystem), the SVD null
/// space, which is orthonormal already.
fn admissible_basis<T: ComplexField<RealField = f64> + Copy>(
    solver: &mut BasisSolver<T>,
    h: &DMatrix<f64>,
    f: &DMatrix<f64>,
    lambda: T,
) -> Result<DMatrix<T>> {
    if solver.solve(lambda) {
        return Ok(match solver.cholesky_qr() {
            Some(q) => q,
            None => gram_schmidt_twice(solver.spanning()),
        });
    }
    null_space_svd(h, f, lambda)
}

/// The admissible bases `orth([W; I])`, `W = −(H − λI)⁻¹ F`, in flat row-major storage with `H`
/// and `F` copied once for all poles (real poles in `f64`, complex ones in `C64`): the Hessenberg
/// solve is Gaussian elimination with adjacent-row partial pivoting (O(nc² r)), the
/// orthonormalization a Cholesky QR of `[W; I]`, every row operation on contiguous memory.
struct BasisSolver<T> {
    nc: usize,
    r: usize,
    /// `H`, row-major.
    h: Vec<f64>,
    /// `−F`, row-major.
    rhs: Vec<f64>,
    /// Upper bound of `max |H_ij|`.
    hmax: f64,
    m: Vec<T>,
    /// The solution `W`, row-major nc x r.
    w: Vec<T>,
    l: Vec<T>,
}

impl<T: ComplexField<RealField = f64> + Copy> BasisSolver<T> {
    fn new(h: &DMatrix<f64>, f: &DMatrix<f64>) -> Self {
        let nc = h.nrows();
        let r = f.ncols();
        BasisSolver {
            nc,
            r,
            h: (0..nc * nc).map(|k| h[(k / nc, k % nc)]).collect(),
            rhs: (0..nc * r).map(|k| -f[(k / r, k % r)]).collect(),
            hmax: h.iter().fold(0.0_f64, |acc, v| acc.max(v.abs())),
            m: vec![T::zero(); nc * nc],
            w: vec![T::zero(); nc * r],
            l: vec![T::zero(); r * r],
        }
    }

    /// `(H − λI) W = −F` by Gaussian elimination with adjacent-row partial pivoting; false when a
    /// pivot is negligible against `‖H − λI‖` (`n · eps · 4 (max |H_ij| + |λ|)`, an upper bound
    /// without a modulus per entry): an uncontrollable mode or a zero of the subsystem.
    fn solve(&mut self, lambda: T) -> bool {
        let (n, nr) = (self.nc, self.r);
        for (m, h) in self.m.iter_mut().zip(&self.h) {
            *m = T::from_real(*h);
        }
        for i in 0..n {
            self.m[i * n + i] -= lambda;
        }
        for (w, v) in self.w.iter_mut().zip(&self.rhs) {
            *w = T::from_real(*v);
        }
        let scale = self.hmax + lambda.modulus();
        let tiny = (n as f64) * f64::EPSILON * scale.max(f64::MIN_POSITIVE) * 4.0;
        let (m, b) = (&mut self.m, &mut self.w);
        for k in 0..n.saturating_sub(1) {
            let (upper, lower) = m.split_at_mut((k + 1) * n);
            let (rk, rk1) = (&mut upper[k * n..], &mut lower[..n]);
            let (bu, bl) = b.split_at_mut((k + 1) * nr);
            let (bk, bk1) = (&mut bu[k * nr..], &mut bl[..nr]);
            if rk1[k].modulus() > rk[k].modulus() {
                rk[k..].swap_with_slice(&mut rk1[k..]);
                bk.swap_with_slice(bk1);
            }
            let piv = rk[k];
            if piv.modulus() <= tiny {
                return false;
            }
            let l = rk1[k] / piv;
            if l != T::zero() {
                for (x, y) in rk1[k..].iter_mut().zip(&rk[k..]) {
                    *x -= l * *y;
                }
                for (x, y) in bk1.iter_mut().zip(bk.iter()) {
                    *x -= l * *y;
                }
            }
        }
        if n > 0 && m[n * n - 1].modulus() <= tiny {
            return false;
        }
        // Row i: x_i = (b_i − Σ_{k>i} m_ik x_k) / m_ii, the subtractions in decreasing k.
        for i in (0..n).rev() {
            let (head, done) = b.split_at_mut((i + 1) * nr);
            let bi = &mut head[i * nr..];
            for k in (i + 1..n).rev() {
                let mik = m[i * n + k];
                for (x, y) in bi.iter_mut().zip(&done[(k - i - 1) * nr..(k - i) * nr]) {
                    *x -= mik * *y;
                }
            }
            let d = m[i * n + i];
            bi.iter_mut().for_each(|x| *x /= d);
        }
        b.iter().all(|v| v.real().is_finite() && v.imaginary().is_finite())
    }

    /// `[W; I]` as an n x r matrix.
    fn spanning(&self) -> DMatrix<T> {
        let (nc, r) = (self.nc, self.r);
        DMatrix::from_fn(nc + r, r, |i, k| {
            if i < nc {
                self.w[i * r + k]
            } else if i - nc == k {
                T::one()
            } else {
                T::zero()
            }
        })
    }

    /// Cholesky QR of `M = [W; I]`: `G = MᴴM = I + WᴴW = L Lᴴ`, `Q = M L⁻ᴴ` (half the flops of
    /// Gram–Schmidt twice). Its loss of orthogonality is about `eps · κ(G)`; `None` (use
    /// [`gram_schmidt_twice`]) unless `κ(G)` is at most 1e4 by the Cholesky diagonal, so
    /// `QᴴQ = I` to about 1e-12. The columns span range(M) either way, so a small loss only
    /// perturbs the ascent, never the admissibility of X.
    fn cholesky_qr(&mut self) -> Option<DMatrix<T>> {
        let (nc, r) = (self.nc, self.r);
        let w = &self.w;
        let l = &mut self.l;
        let (mut dmin, mut dmax) = (f64::INFINITY, 0.0_f64);
        for j in 0..r {
            for i in j..r {
                let mut s = T::zero();
                for row in w.chunks_exact(r) {
                    s += row[i].conjugate() * row[j];
                }
                if i == j {
                    s += T::one();
                }
                for k in 0..j {
                    s -= l[i * r + k] * l[j * r + k].conjugate();
                }
                if i == j {
                    let d = s.real();
                    if !(d > 0.0) || !d.is_finite() {
                        return None;
                    }
                    let d = d.sqrt();
                    dmin = dmin.min(d);
                    dmax = dmax.max(d);
                    l[j * r + j] = T::from_real(d);
                } else {
                    l[i * r + j] = s / l[j * r + j];
                }
            }
        }
        if !(dmax <= 1e2 * dmin) {
            return None;
        }
        // q_j = (m_j − Σ_{k<j} q_k conj(L_jk)) / L_jj, column by column.
        let n = nc + r;
        let mut q = DMatrix::<T>::zeros(n, r);
        let qd = q.as_mut_slice();
        for j in 0..r {
            let (done, rest) = qd.split_at_mut(j * n);
            let v = &mut rest[..n];
            for i in 0..nc {
                v[i] = w[i * r + j];
            }
            v[nc + j] = T::one();
            for (k, qk) in done.chunks_exact(n).enumerate() {
                let c = l[j * r + k].conjugate();
                for (vi, qi) in v.iter_mut().zip(qk) {
                    *vi -= *qi * c;
                }
            }
            let inv = T::from_real(1.0 / l[j * r + j].real());
            v.iter_mut().for_each(|z| *z *= inv);
        }
        Some(q)
    }
}

/// Orthonormal basis of the columns of `m` (full column rank) by modified Gram–Schmidt applied
/// twice ("twice is enough" for orthogonality to working precision): the fallback when the
/// Cholesky QR of [`BasisSolver::cholesky_qr`] is too ill-conditioned.
fn gram_schmidt_twice<T: ComplexField<RealField = f64> + Copy>(mut m: DMatrix<T>) -> DMatrix<T> {
    let (n, r) = m.shape();
    let data = m.as_mut_slice();
    for j in 0..r {
        let (done, rest) = data.split_at_mut(j * n);
        let v = &mut rest[..n];
        for _pass in 0..2 {
            for q in done.chunks_exact(n) {
                let mut proj = T::zero();
                for (qi, vi) in q.iter().zip(v.iter()) {
                    proj += qi.conjugate() * *vi;
                }
                for (qi, vi) in q.iter().zip(v.iter_mut()) {
                    *vi -= *qi * proj;
                }
            }
        }
        let nrm = v.iter().map(|z| z.modulus_squared()).sum::<f64>().sqrt();
        if nrm > 0.0 {
            let inv = T::from_real(1.0 / nrm);
            v.iter_mut().for_each(|z| *z *= inv);
        }
    }
    m
}

/// Null space of `[H − λI, F]` by an SVD of the zero-padded square matrix: the right singular
/// vectors of the r smallest singular values, plus any further ones that are negligible.
fn null_space_svd<T: ComplexField<RealField = f64> + Copy>(
    h: &DMatrix<f64>,
    f: &DMatrix<f64>,
    lambda: T,
) -> Result<DMatrix<T>> {
    let nc = h.nrows();
    let r = f.ncols();
    let n = nc + r;
    let mut m = DMatrix::<T>::zeros(n, n);
    for i in 0..nc {
        for j in 0..nc {
            m[(i, j)] = T::from_real(h[(i, j)]);
        }
        m[(i, i)] -= lambda;
        for j in 0..r {
            m[(i, nc + j)] = T::from_real(f[(i, j)]);
        }
    }
    let svd = linalg::svd("SVD null space", m, false, true)?;
    let vt = svd.v_t.ok_or(Error::NoConvergence {
        algorithm: "SVD null space",
        iterations: linalg::schur_iteration_bound(n),
    })?;
    let s = svd.singular_values;
    // nalgebra leaves the singular values unordered: sort, then take the r smallest plus any
    // further negligible ones.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
    let smax = s.iter().copied().fold(0.0, f64::max);
    let tol = (n as f64) * f64::EPSILON * smax.max(f64::MIN_POSITIVE) * 10.0;
    let mut first = n - r;
    while first > 0 && s[order[first - 1]] <= tol {
        first -= 1;
    }
    let d = n - first;
    Ok(DMatrix::from_fn(n, d, |i, k| vt[(order[first + k], i)].conjugate()))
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// A workspace on random orthonormal bases (real poles and pairs), started and inverted.
    fn started(n: usize, seed: u64) -> (Workspace, Vec<Basis>, Vec<(usize, usize)>) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let d = (n / 2).max(2).min(n);
        let c = chunks(n);
        let (mut items, mut bases, mut units) = (Vec::new(), Vec::new(), Vec::new());
        let mut col = 0;
        while col < n {
            if col + 2 <= n && items.len() % 3 == 1 {
                let m = DMatrix::from_fn(n, d, |_, _| {
                    C64::new(rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0))
                });
                bases.push(Basis::pair(&m.qr().q(), c));
                items.push(PoleItem::Pair(C64::new(-1.0, 1.0 + col as f64)));
                units.push((col, items.len() - 1));
                col += 2;
            } else {
                let m = DMatrix::from_fn(n, d, |_, _| rng.gen_range(-1.0..1.0));
                bases.push(Basis::real(&m.qr().q(), c));
                items.push(PoleItem::Real(-1.0 - col as f64));
                units.push((col, items.len() - 1));
                col += 1;
            }
        }
        let mut ws = Workspace::new(n, d);
        initial_vectors(&items, &bases, c, 0, &mut ws.x);
        assert!(ws.refresh_inverse());
        (ws, bases, units)
    }

    /// `max |X_r Y − I|` from the padded storage (`yt` holds the rows of `Y`), and the padding.
    fn inverse_residual(ws: &Workspace) -> f64 {
        let (n, ld) = (ws.n, 4 * ws.c);
        let x: &[f64] = bytemuck::cast_slice(&ws.x);
        let y: &[f64] = bytemuck::cast_slice(&ws.yt);
        let mut r = 0.0_f64;
        for i in 0..n {
            for j in 0..n {
                // (Y X)_ij = row i of Y · column j of X.
                let s: f64 = (0..n).map(|k| y[i * ld + k] * x[j * ld + k]).sum();
                r = r.max((s - if i == j { 1.0 } else { 0.0 }).abs());
            }
            assert!(x[i * ld + n..(i + 1) * ld]
                .iter()
                .chain(&y[i * ld + n..(i + 1) * ld])
                .all(|v| *v == 0.0));
        }
        r
    }

    /// The unrolled kernels (one per padded length, n ≤ 16) and the run-time-length ones take
    /// the same steps, and the rank-1/rank-2 updates keep `Y = X_r⁻¹` without a refresh (also on
    /// the run-time-length path, n > 16), with the padding left at zero.
    #[test]
    fn fixed_and_runtime_length_sweeps_agree_and_keep_the_inverse() {
        for n in 2..=21 {
            let (mut fixed, bases, units) = started(n, n as u64);
            let (mut general, _, _) = started(n, n as u64);
            for _ in 0..3 {
                let g1 = fixed.sweep(&bases, &units);
                let g0 = general.sweep_with::<0>(&bases, &units);
                assert!((g1 - g0).abs() <= 1e-9 * (1.0 + g0.abs()), "n = {n}: gains {g1} vs {g0}");
            }
            let (xf, xg): (&[f64], &[f64]) =
                (bytemuck::cast_slice(&fixed.x), bytemuck::cast_slice(&general.x));
            let dx = xf.iter().zip(xg).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(dx < 1e-9, "n = {n}: iterates differ by {dx:e}");
            let r = inverse_residual(&fixed);
            assert!(r < 1e-9, "n = {n}: |X Y - I| = {r:e}");
        }
    }
}
