//! PBH singular values at every eigenvalue from one orthogonal reduction (issue 16).
//!
//! The smallest singular value of `[λI − A; C]` does not change under `A → Qᵀ A Q`, `C → C Q`
//! with `Q` orthogonal. With `H = Qᵀ A Q` upper Hessenberg (one Householder reduction, `O(n³)`,
//! shared by all eigenvalues), the stacked matrix `[H − λI; C Q]` is reduced to an upper
//! triangular `R` by Givens rotations in `O((p + 1) n²)`: one rotation per subdiagonal entry of
//! `H − λI` and `p` per column for the rows of `C Q`. `σ_min(R) = σ_min([λI − A; C])`, and inverse
//! iteration on `RᴴR` (two triangular solves per step, `O(n²)`) finds it. The whole test then costs
//! `O(n³)` time and `O(n²)` memory instead of one dense SVD (`O(n³)`) per eigenvalue.
//!
//! Complex eigenvalues are handled in complex arithmetic (split real and imaginary arrays, so that
//! the rotations vectorize); a conjugate pair shares one evaluation (`σ_min` at `λ̄` equals that at
//! `λ` for real matrices), and so do repeated eigenvalues. Distinct eigenvalues are evaluated in
//! parallel (rayon), each worker with one workspace allocated once.

// Guards are written `!(x >= t)` on purpose: a NaN must take the guarded branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::{decomposition_scale, finite_max_abs, hessenberg_qr, HESSENBERG_STEPS_PER_EIGENVALUE};
use crate::error::Result;
use nalgebra::{Complex, DMatrix};
use rayon::prelude::*;

/// Bound on the inverse-iteration steps for one `σ_min`. Each step costs two triangular solves; a
/// simple smallest singular value converges in a handful. When the two smallest singular values
/// are nearly equal the iteration is slow, but every estimate is an upper bound within the cluster
/// (a Rayleigh quotient), so stopping at the bound costs accuracy only inside that cluster.
pub const MAX_INVERSE_ITERATIONS: usize = 60;

/// The inverse iteration stops when an estimate of `σ_min` improves on the previous one by less
/// than this fraction. The iteration contracts the error by `(σ₁/σ₂)⁴` per step, so the estimate
/// is then within about this fraction of `σ_min` (the margins are reported, and decided against
/// `√eps`-relative tolerances, to far fewer digits). Measured at 500 states: about 14 steps per
/// mode at `1e-11`, the solves then cost three times the QR.
pub const INVERSE_ITERATION_TOLERANCE: f64 = 1e-8;

/// Below this many states the modes are evaluated on one thread (the parallel split costs more
/// than it saves).
const PARALLEL_STATES: usize = 48;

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
    pr: Vec<f64>,
    pi: Vec<f64>,
    nr: Vec<f64>,
    ni: Vec<f64>,
    dr: Vec<f64>,
    di: Vec<f64>,
    xr: Vec<f64>,
    xi: Vec<f64>,
}

impl PbhWork {
    pub(crate) fn new(n: usize, p: usize) -> Self {
        let v = |k: usize| vec![0.0; k];
        PbhWork {
            rr: v(n * n),
            ri: v(n * n),
            pr: v(n),
            pi: v(n),
            nr: v(n),
            ni: v(n),
            dr: v(p * n),
            di: v(p * n),
            xr: v(n),
            xi: v(n),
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
            let workers = rayon::current_num_threads().max(1).min(unique.len());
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

    /// `σ_min([λI − A; C])`: Givens QR of `[H − λI; C Q]`, then inverse iteration on `RᴴR`.
    pub(crate) fn sigma_min(&self, lambda: Complex<f64>, w: &mut PbhWork) -> f64 {
        let (n, p) = (self.n, self.p);
        if n == 0 {
            return 0.0;
        }
        let l = lambda * self.scale;
        let floor = f64::EPSILON * self.norm.max(f64::MIN_POSITIVE);
        let PbhWork { rr, ri, pr, pi, nr, ni, dr, di, xr, xi } = w;
        // The pending row: row 0 of H − λI. Rows of C Q as complex rows.
        pr.copy_from_slice(&self.h[..n]);
        pi.fill(0.0);
        pr[0] -= l.re;
        pi[0] -= l.im;
        dr.copy_from_slice(&self.g);
        di.fill(0.0);
        for j in 0..n {
            if j + 1 < n {
                nr[j..].copy_from_slice(&self.h[(j + 1) * n + j..(j + 2) * n]);
                ni[j..].fill(0.0);
                nr[j + 1] -= l.re;
                ni[j + 1] -= l.im;
                rotate(&mut pr[j..], &mut pi[j..], &mut nr[j..], &mut ni[j..]);
            }
            for k in 0..p {
                let row = k * n;
                rotate(&mut pr[j..], &mut pi[j..], &mut dr[row + j..row + n], &mut di[row + j..row + n]);
            }
            let d = pr[j].hypot(pi[j]);
            if !(d >= floor) {
                if d > 0.0 {
                    pr[j] *= floor / d;
                    pi[j] *= floor / d;
                } else {
                    pr[j] = floor;
                    pi[j] = 0.0;
                }
            }
            rr[j * n + j..(j + 1) * n].copy_from_slice(&pr[j..]);
            ri[j * n + j..(j + 1) * n].copy_from_slice(&pi[j..]);
            std::mem::swap(pr, nr);
            std::mem::swap(pi, ni);
        }
        // Inverse iteration: x ← (RᴴR)⁻¹ x / ‖·‖; 1/‖R⁻ᴴ x‖ (x unit) decreases to σ_min(R).
        for (i, (a, b)) in xr.iter_mut().zip(xi.iter_mut()).enumerate() {
            // A fixed start with no structure a triangular factor could align with.
            *a = 1.0 + 0.5 * (((i * 7919 + 17) % 97) as f64 / 97.0);
            *b = 0.0;
        }
        normalize(xr, xi);
        let mut estimate = f64::INFINITY;
        for _ in 0..MAX_INVERSE_ITERATIONS {
            solve_conj_transpose(rr, ri, n, xr, xi);
            let ny = norm(xr, xi);
            if !(ny.is_finite() && ny > 0.0) {
                return floor / self.scale;
            }
            let sigma = 1.0 / ny;
            solve_upper(rr, ri, n, xr, xi);
            if !normalize(xr, xi) {
                return sigma.min(estimate) / self.scale;
            }
            let done = estimate - sigma <= INVERSE_ITERATION_TOLERANCE * sigma;
            estimate = estimate.min(sigma);
            if done {
                break;
            }
        }
        estimate / self.scale
    }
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
    let len = xr.len();
    let (xi, yr, yi) = (&mut xi[..len], &mut yr[..len], &mut yi[..len]);
    for k in 0..len {
        let (a_r, a_i, b_r, b_i) = (xr[k], xi[k], yr[k], yi[k]);
        xr[k] = c * a_r + sr * b_r - si * b_i;
        xi[k] = c * a_i + sr * b_i + si * b_r;
        yr[k] = c * b_r - sr * a_r - si * a_i;
        yi[k] = c * b_i - sr * a_i + si * a_r;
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

/// Scales to unit norm; false for a zero or non-finite vector.
fn normalize(xr: &mut [f64], xi: &mut [f64]) -> bool {
    let nx = norm(xr, xi);
    if !(nx.is_finite() && nx > 0.0) {
        return false;
    }
    let inv = 1.0 / nx;
    xr.iter_mut().chain(xi.iter_mut()).for_each(|v| *v *= inv);
    true
}

/// `x ← R⁻ᴴ x` for `R` upper triangular (row-major, split parts): forward substitution by rows of `R`.
fn solve_conj_transpose(rr: &[f64], ri: &[f64], n: usize, xr: &mut [f64], xi: &mut [f64]) {
    for j in 0..n {
        let (dr, di) = (rr[j * n + j], -ri[j * n + j]);
        let den = dr * dr + di * di;
        // y_j = x_j / conj(R_jj).
        let (yr, yi) = ((xr[j] * dr + xi[j] * di) / den, (xi[j] * dr - xr[j] * di) / den);
        xr[j] = yr;
        xi[j] = yi;
        let (rowr, rowi) = (&rr[j * n + j + 1..(j + 1) * n], &ri[j * n + j + 1..(j + 1) * n]);
        let (tr, ti) = (&mut xr[j + 1..n], &mut xi[j + 1..n]);
        for k in 0..rowr.len() {
            // x_k −= conj(R_jk) y_j.
            tr[k] -= rowr[k] * yr + rowi[k] * yi;
            ti[k] -= rowr[k] * yi - rowi[k] * yr;
        }
    }
}

/// `x ← R⁻¹ x` for `R` upper triangular: back substitution with dot products along rows.
fn solve_upper(rr: &[f64], ri: &[f64], n: usize, xr: &mut [f64], xi: &mut [f64]) {
    for j in (0..n).rev() {
        let (rowr, rowi) = (&rr[j * n + j + 1..(j + 1) * n], &ri[j * n + j + 1..(j + 1) * n]);
        let (zr, zi) = (&xr[j + 1..n], &xi[j + 1..n]);
        let (mut sr, mut si) = (0.0, 0.0);
        for k in 0..rowr.len() {
            sr += rowr[k] * zr[k] - rowi[k] * zi[k];
            si += rowr[k] * zi[k] + rowi[k] * zr[k];
        }
        let (br, bi) = (xr[j] - sr, xi[j] - si);
        let (dr, di) = (rr[j * n + j], ri[j * n + j]);
        let den = dr * dr + di * di;
        xr[j] = (br * dr + bi * di) / den;
        xi[j] = (bi * dr - br * di) / den;
    }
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
