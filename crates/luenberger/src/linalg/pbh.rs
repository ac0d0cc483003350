//! PBH singular values at every eigenvalue from one orthogonal reduction (issue 16).
//!
//! The smallest singular value of `[λI − A; C]` does not change under `A → Qᵀ A Q`, `C → C Q`
//! with `Q` orthogonal. With `H = Qᵀ A Q` upper Hessenberg (one Householder reduction, `O(n³)`,
//! shared by all eigenvalues), the stacked matrix `[H − λI; C Q]` is reduced to an upper
//! triangular `R` by Givens rotations in `O((p + 1) n²)`: one rotation per subdiagonal entry of
//! `H − λI` and `p` per column for the rows of `C Q`. `σ_min(R) = σ_min([λI − A; C])`, and a
//! Lanczos iteration on `(R Rᴴ)⁻¹` (two triangular solves per step, `O(n²)`) from a
//! condition-estimator start finds it. The whole test then costs `O(n³)` time and `O(n²)` memory
//! instead of one dense SVD (`O(n³)`) per eigenvalue.
//!
//! Complex eigenvalues are handled in complex arithmetic (split real and imaginary arrays, so that
//! the rotations vectorize), real ones in real arithmetic; a conjugate pair shares one evaluation (`σ_min` at `λ̄` equals that at
//! `λ` for real matrices), and so do repeated eigenvalues. Distinct eigenvalues are evaluated in
//! parallel (rayon), each worker with one workspace allocated once.

// Guards are written `!(x >= t)` on purpose: a NaN must take the guarded branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{decomposition_scale, finite_max_abs, hessenberg_qr, HESSENBERG_STEPS_PER_EIGENVALUE};
use crate::error::Result;
use nalgebra::{Complex, DMatrix};
use rayon::prelude::*;
use wide::f64x4;

/// Bound on the Lanczos steps for one `σ_min` (the dimension of the Krylov space). Each step
/// costs two triangular solves. A simple smallest singular value converges in a handful; when the
/// two smallest singular values are nearly equal convergence is slower, but every estimate is an
/// upper bound within the cluster (a Ritz value), so stopping at the bound costs accuracy only
/// inside that cluster.
pub const MAX_LANCZOS_STEPS: usize = 40;

/// The Lanczos iteration stops when the estimate of `σ_min` improves on the previous one by less
/// than this fraction. The margins are reported, and decided against `√eps`-relative tolerances,
/// to far fewer digits. Measured at 500 states (random `A/√n`, two outputs): plain inverse
/// iteration took 10.8 steps per mode on average at this tolerance, Lanczos from the
/// condition-estimator start takes about half that (see `docs/performance.md`).
pub const LANCZOS_TOLERANCE: f64 = 1e-8;

/// Below this many states the modes are evaluated on one thread (the parallel split costs more
/// than it saves).
const PARALLEL_STATES: usize = 48;

/// Chunks of modes per rayon thread in [`PbhForm::sigma_mins`] (each chunk allocates one
/// workspace).
const PBH_CHUNKS_PER_THREAD: usize = 4;

/// `(Qᵀ A Q, C Q)` with `Qᵀ A Q` upper Hessenberg, both times a power of two `s` that keeps the
/// entries inside the safe band of the decompositions ([`decomposition_scale`]).
pub(crate) struct PbhForm {
    n: usize,
    p: usize,
    /// `s Qᵀ A Q`, row-major, zero below the subdiagonal.
    h: Vec<f64>,
    /// `s C Q`, row-major `p × n`.
    g: Vec<f64>,
    scale: f64,
    /// `‖[s A; s C]‖_F`: the diagonal of `R` is kept at least `eps` times this (a perturbation of
    /// the size of the rounding errors of the reduction itself), so the solves cannot overflow.
    norm: f64,
}

/// Buffers of one evaluation, allocated once per worker.
pub(crate) struct PbhWork {
    rr: Vec<f64>,
    ri: Vec<f64>,
    dr: Vec<f64>,
    di: Vec<f64>,
    xr: Vec<f64>,
    xi: Vec<f64>,
    /// The Lanczos basis: `MAX_LANCZOS_STEPS + 1` vectors of length `n`, split parts.
    qr: Vec<f64>,
    qi: Vec<f64>,
    /// The Lanczos tridiagonal: diagonal and off-diagonal.
    alpha: Vec<f64>,
    beta: Vec<f64>,
}

impl PbhWork {
    pub(crate) fn new(n: usize, p: usize) -> Self {
        let v = |k: usize| vec![0.0; k];
        PbhWork {
            rr: v(n * n),
            ri: v(n * n),
            dr: v(p * n),
            di: v(p * n),
            xr: v(n),
            xi: v(n),
            qr: v((MAX_LANCZOS_STEPS + 1) * n),
            qi: v((MAX_LANCZOS_STEPS + 1) * n),
            alpha: v(MAX_LANCZOS_STEPS + 1),
            beta: v(MAX_LANCZOS_STEPS + 1),
        }
    }
}

impl PbhForm {
    /// Reduces `(A, C)` (observability form; for `[A − λI, B]` pass `(Aᵀ, Bᵀ)`).
    ///
    /// # Errors
    /// [`crate::Error::NonFiniteIntermediate`] for a non-finite entry.
    pub(crate) fn new(a: &DMatrix<f64>, c: &DMatrix<f64>) -> Result<Self> {
        let stage = "PBH singular values (Hessenberg form)";
        let (n, p) = (a.nrows(), c.nrows());
        let max_abs = finite_max_abs(stage, a)?.max(finite_max_abs(stage, c)?);
        let scale = decomposition_scale(max_abs);
        let (a_s, c_s) = if scale == 1.0 { (a.clone(), c.clone()) } else { (a * scale, c * scale) };
        let norm = super::frobenius(a_s.iter().chain(c_s.iter()));
        let (h, g) = if n == 0 {
            (Vec::new(), Vec::new())
        } else {
            let (q, hm) = nalgebra::linalg::Hessenberg::new(a_s).unpack();
            let gm = &c_s * &q;
            let h = (0..n * n).map(|k| if k / n > k % n + 1 { 0.0 } else { hm[(k / n, k % n)] }).collect();
            let g = (0..p * n).map(|k| gm[(k / n, k % n)]).collect();
            (h, g)
        };
        finite_max_abs(stage, &DMatrix::from_row_slice(1, g.len(), &g))?;
        Ok(PbhForm { n, p, h, g, scale, norm })
    }

    /// Eigenvalues of `A` from the Hessenberg form (the Francis iteration of [`hessenberg_qr`],
    /// falling back to the guarded Schur path), in the order of the quasi-triangular form reached.
    ///
    /// # Errors
    /// As [`super::eigenvalues`].
    pub(crate) fn eigenvalues(&self) -> Result<Vec<Complex<f64>>> {
        let n = self.n;
        if n == 0 {
            return Ok(Vec::new());
        }
        let mut h = self.h.clone();
        let ev = match hessenberg_qr(&mut h, n, HESSENBERG_STEPS_PER_EIGENVALUE * n, &[]) {
            Some(ev) => ev,
            None => super::eigenvalues(&DMatrix::from_row_slice(n, n, &self.h))?,
        };
        Ok(ev.into_iter().map(|z| z / self.scale).collect())
    }

    /// Whether the form holds `(Qᵀ A Q, C Q)` unscaled (no entry outside the safe band).
    pub(crate) fn is_unscaled(&self) -> bool {
        self.scale == 1.0
    }

    /// The triangular factor `R` (`n × n`) of the Kalman stack `[G; G Ĥ; …; G Ĥ^{n−1}]` with
    /// `Ĥ = H / sigma` and `G = c_scale · C Q`, which has the singular values of
    /// `c_scale · obsv(A / sigma, C)` (`obsv(A, C) Q` is that stack for `sigma = c_scale = 1`).
    /// Each block `G Ĥ^k` costs `p n²` (Ĥ is Hessenberg) and is folded into `R` by fused Givens
    /// rotations (`3 p n²`): `O(p n³)` in all, `O(n²)` memory, no stack. `None` when a block
    /// leaves `[−limit, limit]` or is NaN (the caller then retries with a larger `sigma`). Only for
    /// an unscaled form ([`Self::is_unscaled`]); `sigma` and `c_scale` powers of two.
    pub(crate) fn kalman_triangle(&self, sigma: f64, c_scale: f64, limit: f64) -> Option<DMatrix<f64>> {
        debug_assert!(self.is_unscaled());
        let (n, p) = (self.n, self.p);
        let inv = 1.0 / sigma;
        let h: Vec<f64> =
            if sigma == 1.0 { self.h.clone() } else { self.h.iter().map(|x| x * inv).collect() };
        let mut block: Vec<f64> = self.g.iter().map(|x| x * c_scale).collect();
        let mut next = vec![0.0; p * n];
        let mut r = vec![0.0; n * n];
        for k in 0..n {
            if block.iter().any(|x| !(x.abs() <= limit)) {
                return None;
            }
            if k + 1 < n {
                // next = block · Ĥ, by rows of Ĥ (row i is zero left of column i − 1).
                next.fill(0.0);
                for row in 0..p {
                    let (b, out) = (&block[row * n..(row + 1) * n], &mut next[row * n..(row + 1) * n]);
                    for (i, &bi) in b.iter().enumerate() {
                        if bi == 0.0 {
                            continue;
                        }
                        let from = i.saturating_sub(1);
                        let hrow = &h[i * n + from..(i + 1) * n];
                        out[from..].iter_mut().zip(hrow).for_each(|(o, x)| *o += bi * x);
                    }
                }
            }
            fold_rows(&mut r, n, &mut block, p);
            std::mem::swap(&mut block, &mut next);
        }
        Some(DMatrix::from_row_slice(n, n, &r))
    }

    /// `σ_min([λI − A; C])` for every `λ` (any order; conjugates and repeats computed once).
    pub(crate) fn sigma_mins(&self, lambdas: &[Complex<f64>]) -> Vec<f64> {
        // One evaluation per distinct (Re λ, |Im λ|).
        let key = |z: &Complex<f64>| (z.re.to_bits(), z.im.abs().to_bits());
        let mut unique: Vec<Complex<f64>> = Vec::new();
        let mut index = std::collections::HashMap::new();
        let slots: Vec<usize> = lambdas
            .iter()
            .map(|z| {
                *index.entry(key(z)).or_insert_with(|| {
                    unique.push(Complex::new(z.re, z.im.abs()));
                    unique.len() - 1
                })
            })
            .collect();
        let values: Vec<f64> = if self.n < PARALLEL_STATES || unique.len() < 2 {
            let mut w = PbhWork::new(self.n, self.p);
            unique.iter().map(|&z| self.sigma_min(z, &mut w)).collect()
        } else {
            // A few chunks per thread, so that a thread busy elsewhere (the analysis runs the
            // Kalman and staircase parts beside this) does not hold back half the modes.
            let workers = (PBH_CHUNKS_PER_THREAD * rayon::current_num_threads()).max(1).min(unique.len());
            let chunk = unique.len().div_ceil(workers);
            unique
                .par_chunks(chunk)
                .flat_map_iter(|part| {
                    let mut w = PbhWork::new(self.n, self.p);
                    part.iter().map(|&z| self.sigma_min(z, &mut w)).collect::<Vec<_>>()
                })
                .collect()
        };
        slots.into_iter().map(|k| values[k]).collect()
    }

    /// `σ_min([λI − A; C])`: Givens QR of `[H − λI; C Q]` (in real arithmetic for a real `λ`),
    /// then Lanczos on `(R Rᴴ)⁻¹` from a condition-estimator start vector.
    pub(crate) fn sigma_min(&self, lambda: Complex<f64>, w: &mut PbhWork) -> f64 {
        let n = self.n;
        if n == 0 {
            return 0.0;
        }
        let l = lambda * self.scale;
        let floor = f64::EPSILON * self.norm.max(f64::MIN_POSITIVE);
        let real = l.im == 0.0;
        if real {
            self.factor_real(l.re, floor, w);
        } else {
            self.factor_complex(l, floor, w);
        }
        lanczos(n, real, floor, w) / self.scale
    }

    /// `R` (row-major in `w.rr`, `w.ri`) of the Givens QR of `[H − λI; C Q]`, its diagonal kept
    /// at least `floor` in magnitude.
    fn factor_complex(&self, l: Complex<f64>, floor: f64, w: &mut PbhWork) {
        let (n, p) = (self.n, self.p);
        let PbhWork { rr, ri, dr, di, .. } = w;
        // The pending row j lives in row j of R (from column j on), and row j + 1 of H − λI is
        // loaded into row j + 1 of R: the rotations work in place, no row is copied. The one
        // entry below the diagonal this writes is rotated to zero. Rows of C Q as complex rows.
        rr[..n].copy_from_slice(&self.h[..n]);
        ri[..n].fill(0.0);
        rr[0] -= l.re;
        ri[0] -= l.im;
        dr.copy_from_slice(&self.g);
        di.fill(0.0);
        for j in 0..n {
            let (rtop, rnext) = rr.split_at_mut((j + 1) * n);
            let (itop, inext) = ri.split_at_mut((j + 1) * n);
            let (pr, pi) = (&mut rtop[j * n + j..], &mut itop[j * n + j..]);
            if j + 1 < n {
                let (nr, ni) = (&mut rnext[j..n], &mut inext[j..n]);
                nr.copy_from_slice(&self.h[(j + 1) * n + j..(j + 2) * n]);
                ni.fill(0.0);
                nr[1] -= l.re;
                ni[1] -= l.im;
                rotate(pr, pi, nr, ni);
            }
            for k in 0..p {
                let row = k * n;
                rotate(pr, pi, &mut dr[row + j..row + n], &mut di[row + j..row + n]);
            }
            let d = pr[0].hypot(pi[0]);
            if !(d >= floor) {
                if d > 0.0 {
                    pr[0] *= floor / d;
                    pi[0] *= floor / d;
                } else {
                    pr[0] = floor;
                    pi[0] = 0.0;
                }
            }
        }
    }

    /// [`Self::factor_complex`] for a real `λ`: real rotations, `R` in `w.rr` only (a quarter of
    /// the work).
    fn factor_real(&self, l: f64, floor: f64, w: &mut PbhWork) {
        let (n, p) = (self.n, self.p);
        let PbhWork { rr, dr, .. } = w;
        rr[..n].copy_from_slice(&self.h[..n]);
        rr[0] -= l;
        dr.copy_from_slice(&self.g);
        for j in 0..n {
            let (top, next) = rr.split_at_mut((j + 1) * n);
            let pr = &mut top[j * n + j..];
            if j + 1 < n {
                let nr = &mut next[j..n];
                nr.copy_from_slice(&self.h[(j + 1) * n + j..(j + 2) * n]);
                nr[1] -= l;
                rotate_real(pr, nr);
            }
            for k in 0..p {
                let row = k * n;
                rotate_real(pr, &mut dr[row + j..row + n]);
            }
            if !(pr[0].abs() >= floor) {
                pr[0] = if pr[0] < 0.0 { -floor } else { floor };
            }
        }
    }
}

/// `σ_min(R)` for the triangular factor in `w` (`w.ri` unused when `real`): Lanczos with full
/// reorthogonalization on `(R Rᴴ)⁻¹ = R⁻ᴴ R⁻¹` (two triangular solves a step), started from
/// `R⁻ᴴ e` with `e` of unit entries chosen one by one to make the solution grow (the LINPACK
/// condition estimator), which already points along the smallest left singular vector. The
/// largest Ritz value `θ` never exceeds `1/σ_min²`, so every estimate `1/√θ` is an upper bound that
/// decreases to `σ_min`. A value below the rounding level `floor` (the solves overflow) is
/// reported as `floor`.
fn lanczos(n: usize, real: bool, floor: f64, w: &mut PbhWork) -> f64 {
    let PbhWork { rr, ri, xr, xi, qr, qi, alpha, beta, .. } = w;
    // Start: y = R⁻ᴴ e.
    xr.fill(0.0);
    xi.fill(0.0);
    if real {
        solve_transpose_real(rr, n, xr, true);
    } else {
        solve_conj_transpose(rr, ri, n, xr, xi, true);
    }
    let ny = norm(xr, xi);
    if !(ny.is_finite() && ny > 0.0) {
        return floor;
    }
    // ‖Rᴴ y‖ / ‖y‖ = ‖e‖ / ‖y‖ with ‖e‖ = √n.
    let mut estimate = (n as f64).sqrt() / ny;
    let inv = 1.0 / ny;
    qr[..n].iter_mut().zip(xr.iter()).for_each(|(q, x)| *q = x * inv);
    qi[..n].iter_mut().zip(xi.iter()).for_each(|(q, x)| *q = x * inv);
    let mut theta = 0.0_f64;
    for k in 0..MAX_LANCZOS_STEPS {
        // x = R⁻ᴴ R⁻¹ q_k.
        xr.copy_from_slice(&qr[k * n..(k + 1) * n]);
        xi.copy_from_slice(&qi[k * n..(k + 1) * n]);
        if real {
            solve_upper_real(rr, n, xr);
        } else {
            solve_upper(rr, ri, n, xr, xi);
        }
        let nz = norm(xr, xi);
        if !(nz.is_finite() && nz > 0.0) {
            return floor.min(estimate);
        }
        // ‖R⁻¹ q‖ ≤ 1/σ_min for a unit q.
        estimate = estimate.min(1.0 / nz);
        if real {
            solve_transpose_real(rr, n, xr, false);
        } else {
            solve_conj_transpose(rr, ri, n, xr, xi, false);
        }
        if !xr.iter().chain(xi.iter()).all(|v| v.is_finite()) {
            return floor.min(estimate);
        }
        // Three-term recurrence, then full reorthogonalization (twice is enough).
        let (q_r, q_i) = (&qr[k * n..(k + 1) * n], &qi[k * n..(k + 1) * n]);
        let a = dot(q_r, q_i, xr, xi).re;
        alpha[k] = a;
        axpy(-a, 0.0, q_r, q_i, xr, xi);
        if k > 0 {
            let b = beta[k - 1];
            axpy(-b, 0.0, &qr[(k - 1) * n..k * n], &qi[(k - 1) * n..k * n], xr, xi);
        }
        for _ in 0..2 {
            for i in 0..=k {
                let (v_r, v_i) = (&qr[i * n..(i + 1) * n], &qi[i * n..(i + 1) * n]);
                let c = dot(v_r, v_i, xr, xi);
                axpy(-c.re, -c.im, v_r, v_i, xr, xi);
            }
        }
        let b = norm(xr, xi);
        beta[k] = b;
        theta = largest_tridiagonal_eigenvalue(&alpha[..=k], &beta[..k], theta);
        if !(theta.is_finite() && theta > 0.0) {
            return floor.min(estimate);
        }
        let sigma = 1.0 / theta.sqrt();
        let done = k > 0 && estimate - sigma <= LANCZOS_TOLERANCE * sigma;
        estimate = estimate.min(sigma);
        // An invariant subspace (β at the rounding level of θ) holds the answer exactly.
        if done || !(b > f64::EPSILON * theta) {
            break;
        }
        let inv = 1.0 / b;
        qr[(k + 1) * n..(k + 2) * n].iter_mut().zip(xr.iter()).for_each(|(q, x)| *q = x * inv);
        qi[(k + 1) * n..(k + 2) * n].iter_mut().zip(xi.iter()).for_each(|(q, x)| *q = x * inv);
    }
    estimate
}

/// `⟨v, x⟩ = vᴴ x` of split vectors.
fn dot(vr: &[f64], vi: &[f64], xr: &[f64], xi: &[f64]) -> Complex<f64> {
    let (mut re, mut im) = (0.0, 0.0);
    for k in 0..vr.len() {
        re += vr[k] * xr[k] + vi[k] * xi[k];
        im += vr[k] * xi[k] - vi[k] * xr[k];
    }
    Complex::new(re, im)
}

/// `x ← x + (cr + i ci) v` of split vectors.
fn axpy(cr: f64, ci: f64, vr: &[f64], vi: &[f64], xr: &mut [f64], xi: &mut [f64]) {
    for k in 0..vr.len() {
        xr[k] += cr * vr[k] - ci * vi[k];
        xi[k] += cr * vi[k] + ci * vr[k];
    }
}

/// Bisection steps bound of [`largest_tridiagonal_eigenvalue`]: each halves the bracket, whose
/// width is a few times its upper end (Gershgorin), so about 55 reach the rounding level.
const BISECTION_STEPS: usize = 128;

/// The largest eigenvalue of the symmetric tridiagonal matrix with diagonal `a` and off-diagonal
/// `b` (`b.len() = a.len() − 1`), by Sturm-sequence bisection in the Gershgorin interval;
/// `lower` is a known lower bound (the previous Ritz value, by interlacing).
fn largest_tridiagonal_eigenvalue(a: &[f64], b: &[f64], lower: f64) -> f64 {
    let m = a.len();
    let off = |i: usize| {
        let left = if i > 0 { b[i - 1].abs() } else { 0.0 };
        let right = if i < b.len() { b[i].abs() } else { 0.0 };
        left + right
    };
    let mut lo = (0..m).map(|i| a[i] - off(i)).fold(f64::INFINITY, f64::min).max(lower);
    let mut hi = (0..m).map(|i| a[i] + off(i)).fold(f64::NEG_INFINITY, f64::max);
    if !(lo.is_finite() && hi.is_finite()) {
        return f64::NAN;
    }
    if lo > hi {
        lo = hi;
    }
    // Eigenvalues below x: the negative pivots of the LDLᵀ factorization of T − xI.
    let below = |x: f64| {
        let mut count = 0;
        let mut d = 1.0;
        for i in 0..m {
            let coupling = if i > 0 { b[i - 1] * b[i - 1] / d } else { 0.0 };
            d = a[i] - x - coupling;
            if d == 0.0 {
                d = -f64::EPSILON * (x.abs() + f64::MIN_POSITIVE);
            }
            if d < 0.0 {
                count += 1;
            }
        }
        count
    };
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if !(mid > lo && mid < hi) || hi - lo <= 2.0 * f64::EPSILON * hi.abs().max(lo.abs()) {
            break;
        }
        if below(mid) == m {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    hi
}

/// `[R; B] → [R'; 0]` for `R` upper triangular (row-major `n × n`) and `B` (`p × n`, destroyed):
/// column by column, one Givens rotation of row `j` of `R` against each row of `B`.
fn fold_rows(r: &mut [f64], n: usize, b: &mut [f64], p: usize) {
    for j in 0..n {
        let rrow = &mut r[j * n + j..(j + 1) * n];
        for row in 0..p {
            rotate_real(rrow, &mut b[row * n + j..(row + 1) * n]);
        }
    }
}

/// Real Givens rotation of the rows `x`, `y` that zeroes `y[0]` against `x[0]`.
fn rotate_real(x: &mut [f64], y: &mut [f64]) {
    let (a, b) = (x[0], y[0]);
    if b == 0.0 {
        return;
    }
    let r = a.hypot(b);
    let (c, s) = (a / r, b / r);
    for (u, v) in x.iter_mut().zip(y.iter_mut()) {
        let (p, q) = (*u, *v);
        *u = c * p + s * q;
        *v = c * q - s * p;
    }
    y[0] = 0.0;
}

/// Complex Givens rotation of the rows `x`, `y` (split parts) that zeroes `y[0]` against `x[0]`:
/// `x ← c x + s y`, `y ← −s̄ x + c y` with `c` real.
fn rotate(xr: &mut [f64], xi: &mut [f64], yr: &mut [f64], yi: &mut [f64]) {
    let (ar, ai, br, bi) = (xr[0], xi[0], yr[0], yi[0]);
    if br == 0.0 && bi == 0.0 {
        return;
    }
    let na = ar.hypot(ai);
    let nb = br.hypot(bi);
    let rho = na.hypot(nb);
    let (c, sr, si) = if na == 0.0 {
        (0.0, br / nb, -bi / nb)
    } else {
        // s = (a / |a|) · conj(b) / ρ.
        let (ur, ui) = (ar / na, ai / na);
        (na / rho, (ur * br + ui * bi) / rho, (ui * br - ur * bi) / rho)
    };
    for (((x_r, x_i), y_r), y_i) in xr.iter_mut().zip(xi.iter_mut()).zip(yr.iter_mut()).zip(yi.iter_mut()) {
        let (a_r, a_i, b_r, b_i) = (*x_r, *x_i, *y_r, *y_i);
        *x_r = c * a_r + sr * b_r - si * b_i;
        *x_i = c * a_i + sr * b_i + si * b_r;
        *y_r = c * b_r - sr * a_r - si * a_i;
        *y_i = c * b_i - sr * a_i + si * a_r;
    }
    yr[0] = 0.0;
    yi[0] = 0.0;
}

fn norm(xr: &[f64], xi: &[f64]) -> f64 {
    let max = xr.iter().chain(xi.iter()).fold(0.0_f64, |m, v| m.max(v.abs()));
    if !(max > 0.0 && max.is_finite()) {
        return max;
    }
    let inv = 1.0 / max;
    max * xr.iter().chain(xi.iter()).map(|v| (v * inv) * (v * inv)).sum::<f64>().sqrt()
}

/// `x ← R⁻ᴴ x` for `R` upper triangular (row-major, split parts): forward substitution by rows of `R`.
/// With `adaptive`, solves `Rᴴ y = e` instead (`x` must be zero on entry) with each `e_j` of unit
/// modulus in the direction of the partial sum, so that `|y_j|` grows (the LINPACK estimator).
fn solve_conj_transpose(rr: &[f64], ri: &[f64], n: usize, xr: &mut [f64], xi: &mut [f64], adaptive: bool) {
    for j in 0..n {
        if adaptive {
            let m = xr[j].hypot(xi[j]);
            if m > 0.0 {
                xr[j] += xr[j] / m;
                xi[j] += xi[j] / m;
            } else {
                xr[j] = 1.0;
            }
        }
        let (dr, di) = (rr[j * n + j], -ri[j * n + j]);
        let den = dr * dr + di * di;
        // y_j = x_j / conj(R_jj).
        let (yr, yi) = ((xr[j] * dr + xi[j] * di) / den, (xi[j] * dr - xr[j] * di) / den);
        xr[j] = yr;
        xi[j] = yi;
        let (rowr, rowi) = (&rr[j * n + j + 1..(j + 1) * n], &ri[j * n + j + 1..(j + 1) * n]);
        let (tr, ti) = (&mut xr[j + 1..n], &mut xi[j + 1..n]);
        for (((a, b), u), v) in rowr.iter().zip(rowi).zip(tr.iter_mut()).zip(ti.iter_mut()) {
            // x_k −= conj(R_jk) y_j.
            *u -= a * yr + b * yi;
            *v -= a * yi - b * yr;
        }
    }
}

/// [`solve_conj_transpose`] for a real `R` (`x ← R⁻ᵀ x`).
fn solve_transpose_real(rr: &[f64], n: usize, x: &mut [f64], adaptive: bool) {
    for j in 0..n {
        if adaptive {
            x[j] += if x[j] < 0.0 { -1.0 } else { 1.0 };
        }
        let y = x[j] / rr[j * n + j];
        x[j] = y;
        let row = &rr[j * n + j + 1..(j + 1) * n];
        x[j + 1..n].iter_mut().zip(row).for_each(|(t, r)| *t -= r * y);
    }
}

/// `x ← R⁻¹ x` for a real `R` upper triangular (dot products in four partial sums, which the
/// compiler may keep in parallel).
fn solve_upper_real(rr: &[f64], n: usize, x: &mut [f64]) {
    for j in (0..n).rev() {
        let row = &rr[j * n + j + 1..(j + 1) * n];
        let z = &x[j + 1..n];
        let mut acc = [0.0; 4];
        let (rc, zc) = (row.chunks_exact(4), z.chunks_exact(4));
        let (rt, zt) = (rc.remainder(), zc.remainder());
        for (a, b) in rc.zip(zc) {
            for t in 0..4 {
                acc[t] += a[t] * b[t];
            }
        }
        let tail: f64 = rt.iter().zip(zt).map(|(a, b)| a * b).sum();
        let s = (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail;
        x[j] = (x[j] - s) / rr[j * n + j];
    }
}

/// `x ← R⁻¹ x` for `R` upper triangular: back substitution with dot products along rows, each
/// in 4-lane partial sums (two vectors each for the real and the imaginary part, so that the
/// additions of one row do not wait on each other).
fn solve_upper(rr: &[f64], ri: &[f64], n: usize, xr: &mut [f64], xi: &mut [f64]) {
    for j in (0..n).rev() {
        let (rowr, rowi) = (&rr[j * n + j + 1..(j + 1) * n], &ri[j * n + j + 1..(j + 1) * n]);
        let (zr, zi) = (&xr[j + 1..n], &xi[j + 1..n]);
        let (sr, si) = complex_row_dot(rowr, rowi, zr, zi);
        let (br, bi) = (xr[j] - sr, xi[j] - si);
        let (dr, di) = (rr[j * n + j], ri[j * n + j]);
        let den = dr * dr + di * di;
        xr[j] = (br * dr + bi * di) / den;
        xi[j] = (bi * dr - br * di) / den;
    }
}

#[inline(always)]
fn lanes(v: &[f64]) -> f64x4 {
    f64x4::from([v[0], v[1], v[2], v[3]])
}

/// `Σ_k r_k z_k` (no conjugate) of split complex vectors of equal length.
#[inline(always)]
fn complex_row_dot(rr: &[f64], ri: &[f64], zr: &[f64], zi: &[f64]) -> (f64, f64) {
    let len = rr.len();
    let (ri, zr, zi) = (&ri[..len], &zr[..len], &zi[..len]);
    let mut acc = [f64x4::ZERO; 4];
    let whole = len / 8 * 8;
    let blocks = rr[..whole]
        .chunks_exact(8)
        .zip(ri[..whole].chunks_exact(8))
        .zip(zr[..whole].chunks_exact(8).zip(zi[..whole].chunks_exact(8)));
    for ((a8, b8), (c8, d8)) in blocks {
        for h in 0..2 {
            let (a, b) = (lanes(&a8[4 * h..]), lanes(&b8[4 * h..]));
            let (c, d) = (lanes(&c8[4 * h..]), lanes(&d8[4 * h..]));
            acc[2 * h] += a * c - b * d;
            acc[2 * h + 1] += a * d + b * c;
        }
    }
    let (mut sr, mut si) = ((acc[0] + acc[2]).reduce_add(), (acc[1] + acc[3]).reduce_add());
    for k in whole..len {
        sr += rr[k] * zr[k] - ri[k] * zi[k];
        si += rr[k] * zi[k] + ri[k] * zr[k];
    }
    (sr, si)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The dense reference: the smallest singular value of `[λI − A; C]` by a complex SVD.
    fn dense(a: &DMatrix<f64>, c: &DMatrix<f64>, lambda: Complex<f64>) -> f64 {
        super::super::pbh_sigma_min(a, c, lambda).unwrap()
    }

    #[test]
    fn the_structured_sigma_min_matches_the_dense_svd() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(16);
        for &(n, p) in &[(1usize, 1usize), (2, 1), (3, 2), (7, 1), (12, 3), (30, 2), (60, 1), (80, 4)] {
            let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
            let c = DMatrix::from_fn(p, n, |_, _| rng.gen_range(-1.0..1.0));
            let form = PbhForm::new(&a, &c).unwrap();
            let ev = form.eigenvalues().unwrap();
            assert_eq!(ev.len(), n);
            // At the eigenvalues and away from them.
            let mut points = ev.clone();
            points.extend([Complex::new(0.3, 0.0), Complex::new(-0.2, 0.7), Complex::new(5.0, -1.0)]);
            let got = form.sigma_mins(&points);
            for (&z, &s) in points.iter().zip(&got) {
                let want = dense(&a, &c, z);
                assert!(
                    (s - want).abs() <= 1e-7 * want + 1e-14,
                    "n = {n}, p = {p}, λ = {z}: {s:e} vs {want:e}"
                );
            }
        }
    }

    #[test]
    fn hidden_modes_give_zero_and_repeated_eigenvalues_are_handled() {
        // A planted unobservable mode at 3 and an exactly repeated eigenvalue (identity block).
        let n = 9;
        let mut a = DMatrix::<f64>::identity(n, n) * 2.0;
        a[(0, 0)] = 3.0;
        for i in 1..n - 1 {
            a[(i, i + 1)] = 0.5;
        }
        let c = DMatrix::from_fn(2, n, |_, j| if j == 0 { 0.0 } else { 1.0 + j as f64 });
        let form = PbhForm::new(&a, &c).unwrap();
        let points = [Complex::new(3.0, 0.0), Complex::new(2.0, 0.0), Complex::new(1.0, 1.0)];
        let got = form.sigma_mins(&points);
        assert!(got[0] < 1e-14, "{:e}", got[0]);
        for (k, &z) in points.iter().enumerate() {
            let want = dense(&a, &c, z);
            assert!((got[k] - want).abs() <= 1e-7 * want + 1e-14, "λ = {z}: {:e} vs {want:e}", got[k]);
        }
        // A = I, C of rank 1: σ_min is 0 at λ = 1 (n − 1 directions unseen).
        let form = PbhForm::new(&DMatrix::identity(4, 4), &DMatrix::from_element(1, 4, 1.0)).unwrap();
        assert!(form.sigma_mins(&[Complex::new(1.0, 0.0)])[0] < 1e-14);
    }

    #[test]
    fn huge_and_tiny_entries_are_scaled() {
        for s in [1e200, 1e-200] {
            let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.5, 0.0, -2.0]) * s;
            let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]) * s;
            let form = PbhForm::new(&a, &c).unwrap();
            let ev = form.eigenvalues().unwrap();
            let got = form.sigma_mins(&ev);
            for (&z, &g) in ev.iter().zip(&got) {
                let want = dense(&a, &c, z);
                assert!((g - want).abs() <= 1e-7 * want.max(1e-300), "s = {s:e}: {g:e} vs {want:e}");
            }
        }
    }
}
