//! The admissible-subspace bases: a Hessenberg solve and a Cholesky QR per pole, an SVD null
//! space where the solve is singular (see the parent module's docs).

use super::C64;
use crate::error::{Error, Result};
use crate::linalg;
use nalgebra::{ComplexField, DMatrix};
use wide::f64x4;

/// The scalar types of the basis solves (`f64` for real poles, `C64` for pairs) with the two
/// row operations of the solve written as whole 4-lane vector operations. Each entry is computed
/// exactly as the plain loop `x ∓= a * y` would (one product, one addition, no fused
/// multiply-add), so results are bit-identical to it; the plain loop was left scalar by the
/// compiler (the rows come from one buffer split in two).
pub(super) trait Lane: ComplexField<RealField = f64> + Copy {
    /// `x[i] -= a * y[i]`.
    fn sub_scaled(x: &mut [Self], a: Self, y: &[Self]);
    /// `x[i] += a * y[i]`.
    fn add_scaled(x: &mut [Self], a: Self, y: &[Self]);
    /// `B ← U⁻¹ B` for `U` the upper triangle of the row-major `n x n` matrix `u` and `B` the
    /// row-major `n x nr` matrix `b` (see [`back_substitute_rows`]).
    fn back_substitute(u: &[Self], n: usize, b: &mut [Self], nr: usize) {
        back_substitute_rows(u, n, b, nr, 0, n);
    }
}

/// Rows `lo..hi` of `B ← U⁻¹ B` by rows, with the terms of columns `hi..` already subtracted:
/// `x_i = (b_i − Σ_{i<k<hi} u_ik x_k) / u_ii`, the subtractions in decreasing k.
fn back_substitute_rows<T: Lane>(u: &[T], n: usize, b: &mut [T], nr: usize, lo: usize, hi: usize) {
    for i in (lo..hi).rev() {
        let (head, done) = b.split_at_mut((i + 1) * nr);
        let bi = &mut head[i * nr..];
        for k in (i + 1..hi).rev() {
            T::sub_scaled(bi, u[i * n + k], &done[(k - i - 1) * nr..(k - i) * nr]);
        }
        let d = u[i * n + i];
        bi.iter_mut().for_each(|x| *x /= d);
    }
}

/// Rows per block of the blocked real back substitution.
const BACK_SUBSTITUTION_BLOCK: usize = 32;

#[inline(always)]
fn load(v: &[f64]) -> f64x4 {
    f64x4::from([v[0], v[1], v[2], v[3]])
}

#[inline(always)]
fn store(v: &mut [f64], x: f64x4) {
    v[..4].copy_from_slice(&x.to_array());
}

/// `x[i] += sign · (a * y[i])` on flat `f64` slices, four entries at a time.
#[inline(always)]
fn real_update<const SUB: bool>(x: &mut [f64], a: f64, y: &[f64]) {
    let y = &y[..x.len()];
    let av = f64x4::splat(a);
    let mut xc = x.chunks_exact_mut(4);
    let mut yc = y.chunks_exact(4);
    for (xs, ys) in (&mut xc).zip(&mut yc) {
        let p = av * load(ys);
        store(xs, if SUB { load(xs) - p } else { load(xs) + p });
    }
    for (xi, yi) in xc.into_remainder().iter_mut().zip(yc.remainder()) {
        *xi = if SUB { *xi - a * *yi } else { *xi + a * *yi };
    }
}

impl Lane for f64 {
    fn sub_scaled(x: &mut [f64], a: f64, y: &[f64]) {
        real_update::<true>(x, a, y);
    }
    fn add_scaled(x: &mut [f64], a: f64, y: &[f64]) {
        real_update::<false>(x, a, y);
    }
    /// Blocked: each block of [`BACK_SUBSTITUTION_BLOCK`] rows is solved by rows, then its terms
    /// are taken off all the rows above at once by one matrix product (nalgebra's `gemm`, which
    /// uses the vector units the machine has). The row-major buffers are the column-major
    /// transposes, so `Bᵀ[:, ..lo] −= Xᵀ[:, lo..hi] · Uᵀ[lo..hi, ..lo]`.
    fn back_substitute(u: &[f64], n: usize, b: &mut [f64], nr: usize) {
        let block = BACK_SUBSTITUTION_BLOCK;
        if n < 2 * block || nr < 4 {
            back_substitute_rows(u, n, b, nr, 0, n);
            return;
        }
        let ut = nalgebra::DMatrixView::from_slice(u, n, n);
        let mut hi = n;
        while hi > 0 {
            let lo = hi.saturating_sub(block);
            back_substitute_rows(u, n, b, nr, lo, hi);
            if lo > 0 {
                let (top, rest) = b.split_at_mut(lo * nr);
                let xt = nalgebra::DMatrixView::from_slice(&rest[..(hi - lo) * nr], nr, hi - lo);
                let mut bt = nalgebra::DMatrixViewMut::from_slice(top, nr, lo);
                bt.gemm(-1.0, &xt, &ut.view((lo, 0), (hi - lo, lo)), 1.0);
            }
            hi = lo;
        }
    }
}

/// `x[i] += sign · (a * y[i])` on complex slices seen as interleaved `(re, im)` pairs, two
/// entries per vector: `a y = (a_re y_re − a_im y_im, a_re y_im + a_im y_re)`, the products and
/// the sum in the order of `num_complex`'s `Mul`.
#[inline(always)]
fn complex_update<const SUB: bool>(x: &mut [C64], a: C64, y: &[C64]) {
    let y = &y[..x.len()];
    let (re, im) = (f64x4::splat(a.re), f64x4::splat(a.im));
    let signs = f64x4::from([-1.0, 1.0, -1.0, 1.0]);
    let mut xc = x.chunks_exact_mut(2);
    let mut yc = y.chunks_exact(2);
    for (xs, ys) in (&mut xc).zip(&mut yc) {
        let yv = f64x4::from([ys[0].re, ys[0].im, ys[1].re, ys[1].im]);
        let swapped = f64x4::from([ys[0].im, ys[0].re, ys[1].im, ys[1].re]);
        // (a_re y_re) + (−(a_im y_im)), (a_re y_im) + (a_im y_re): as `Mul` rounds them.
        let p = re * yv + signs * (im * swapped);
        let xv = f64x4::from([xs[0].re, xs[0].im, xs[1].re, xs[1].im]);
        let v = (if SUB { xv - p } else { xv + p }).to_array();
        xs[0] = C64::new(v[0], v[1]);
        xs[1] = C64::new(v[2], v[3]);
    }
    for (xi, yi) in xc.into_remainder().iter_mut().zip(yc.remainder()) {
        *xi = if SUB { *xi - a * *yi } else { *xi + a * *yi };
    }
}

impl Lane for C64 {
    fn sub_scaled(x: &mut [C64], a: C64, y: &[C64]) {
        complex_update::<true>(x, a, y);
    }
    fn add_scaled(x: &mut [C64], a: C64, y: &[C64]) {
        complex_update::<false>(x, a, y);
    }
}

/// Orthonormal basis (n x d, d ≥ r) of `{ z : [H − λI, F] z = 0 }` in the Hessenberg coordinates:
/// real arithmetic for a real pole (the subspace is real), complex for a pair. Where the
/// Hessenberg solve is singular (an uncontrollable mode, or a zero of the subsystem), the SVD null
/// space, which is orthonormal already.
pub(super) fn admissible_basis<T: Lane>(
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
pub(super) struct BasisSolver<T> {
    pub(super) nc: usize,
    pub(super) r: usize,
    /// `H`, row-major.
    pub(super) h: Vec<f64>,
    /// `−F`, row-major.
    pub(super) rhs: Vec<f64>,
    /// Upper bound of `max |H_ij|`.
    pub(super) hmax: f64,
    pub(super) m: Vec<T>,
    /// The solution `W`, row-major nc x r.
    pub(super) w: Vec<T>,
    pub(super) l: Vec<T>,
    /// `WᴴW`, lower triangle, row-major r x r.
    pub(super) gram: Vec<T>,
}

impl<T: Lane> BasisSolver<T> {
    pub(super) fn new(h: &DMatrix<f64>, f: &DMatrix<f64>) -> Self {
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
            gram: vec![T::zero(); r * r],
        }
    }

    /// `(H − λI) W = −F` by Gaussian elimination with adjacent-row partial pivoting; false when a
    /// pivot is negligible against `‖H − λI‖` (`n · eps · 4 (max |H_ij| + |λ|)`, an upper bound
    /// without a modulus per entry): an uncontrollable mode or a zero of the subsystem.
    pub(super) fn solve(&mut self, lambda: T) -> bool {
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
                T::sub_scaled(&mut rk1[k..], l, &rk[k..]);
                T::sub_scaled(bk1, l, bk);
            }
        }
        if n > 0 && m[n * n - 1].modulus() <= tiny {
            return false;
        }
        T::back_substitute(m, n, b, nr);
        b.iter().all(|v| v.real().is_finite() && v.imaginary().is_finite())
    }

    /// `[W; I]` as an n x r matrix.
    pub(super) fn spanning(&self) -> DMatrix<T> {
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
    /// [`gram_schmidt_twice`]) unless `κ(G)` is at most `CHOLESKY_QR_SPREAD²` (1e4) by the Cholesky diagonal, so
    /// `QᴴQ = I` to about 1e-12. The columns span range(M) either way, so a small loss only
    /// perturbs the ascent, never the admissibility of X.
    pub(super) fn cholesky_qr(&mut self) -> Option<DMatrix<T>> {
        let (nc, r) = (self.nc, self.r);
        let w = &self.w;
        let l = &mut self.l;
        // `WᴴW` (lower triangle, row i holds entries j ≤ i) accumulated one row of W at a time,
        // so every update is contiguous; each entry is summed over the rows in the same order as
        // a column-by-column dot product would be.
        let g = &mut self.gram;
        g.iter_mut().for_each(|v| *v = T::zero());
        for row in w.chunks_exact(r) {
            for i in 0..r {
                T::add_scaled(&mut g[i * r..=i * r + i], row[i].conjugate(), &row[..=i]);
            }
        }
        let (mut dmin, mut dmax) = (f64::INFINITY, 0.0_f64);
        for j in 0..r {
            for i in j..r {
                let mut s = g[i * r + j];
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
        if !(dmax <= super::CHOLESKY_QR_SPREAD * dmin) {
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
                T::sub_scaled(v, l[j * r + k].conjugate(), qk);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocked real back substitution (matrix products for the rows above each block) solves
    /// the same system as the row-by-row one, to rounding, on sizes with a partial last block.
    #[test]
    fn blocked_back_substitution_solves_the_triangular_system() {
        let v = |k: usize| ((k as f64) * 0.618034 + 0.3).sin();
        for &(n, nr) in &[(64usize, 4usize), (100, 7), (150, 60), (70, 3)] {
            // Well-conditioned upper triangle: unit-size diagonal, small strict upper part.
            let u: Vec<f64> = (0..n * n)
                .map(|k| {
                    let (i, j) = (k / n, k % n);
                    if i == j {
                        2.0 + v(k)
                    } else if j > i {
                        0.3 * v(k) / (n as f64).sqrt()
                    } else {
                        f64::NAN // never read
                    }
                })
                .collect();
            let b0: Vec<f64> = (0..n * nr).map(|k| v(7 * k + 1)).collect();
            let mut blocked = b0.clone();
            f64::back_substitute(&u, n, &mut blocked, nr);
            let mut rows = b0.clone();
            back_substitute_rows(&u, n, &mut rows, nr, 0, n);
            let scale = rows.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let diff = blocked.iter().zip(&rows).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(diff <= 1e-13 * scale, "n = {n}, nr = {nr}: {diff:e} vs {scale:e}");
            // And it is a solution: U X = B0.
            for i in 0..n {
                for c in 0..nr {
                    let ux: f64 = (i..n).map(|k| u[i * n + k] * blocked[k * nr + c]).sum();
                    assert!((ux - b0[i * nr + c]).abs() <= 1e-12, "residual at ({i}, {c})");
                }
            }
        }
    }

    /// The vector row operations round every entry exactly as the plain loops do, at every
    /// length (whole vectors and remainders).
    #[test]
    fn lane_updates_match_the_plain_loops_bit_for_bit() {
        let v = |k: usize| ((k as f64) * 0.7548776662).sin() * 10f64.powi((k % 7) as i32 - 3);
        for len in 0..11 {
            let y: Vec<f64> = (0..len).map(|k| v(k + 3)).collect();
            let x0: Vec<f64> = (0..len).map(|k| v(k + 50)).collect();
            let a = v(99);
            let (mut xs, mut xa) = (x0.clone(), x0.clone());
            f64::sub_scaled(&mut xs, a, &y);
            f64::add_scaled(&mut xa, a, &y);
            for k in 0..len {
                assert_eq!(xs[k].to_bits(), (x0[k] - a * y[k]).to_bits());
                assert_eq!(xa[k].to_bits(), (x0[k] + a * y[k]).to_bits());
            }
            let yc: Vec<C64> = (0..len).map(|k| C64::new(v(2 * k), v(2 * k + 1))).collect();
            let xc0: Vec<C64> = (0..len).map(|k| C64::new(v(3 * k + 7), v(5 * k + 1))).collect();
            let ac = C64::new(v(17), v(18));
            let (mut xs, mut xa) = (xc0.clone(), xc0.clone());
            C64::sub_scaled(&mut xs, ac, &yc);
            C64::add_scaled(&mut xa, ac, &yc);
            for k in 0..len {
                let (s, t) = (xc0[k] - ac * yc[k], xc0[k] + ac * yc[k]);
                assert_eq!((xs[k].re.to_bits(), xs[k].im.to_bits()), (s.re.to_bits(), s.im.to_bits()));
                assert_eq!((xa[k].re.to_bits(), xa[k].im.to_bits()), (t.re.to_bits(), t.im.to_bits()));
            }
        }
    }
}
