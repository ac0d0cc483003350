//! The admissible-subspace bases: a Hessenberg solve and a Cholesky QR per pole, an SVD null
//! space where the solve is singular (see the parent module's docs).

use crate::error::{Error, Result};
use crate::linalg;
use nalgebra::{ComplexField, DMatrix};

/// Orthonormal basis (n x d, d ≥ r) of `{ z : [H − λI, F] z = 0 }` in the Hessenberg coordinates:
/// real arithmetic for a real pole (the subspace is real), complex for a pair. Where the
/// Hessenberg solve is singular (an uncontrollable mode, or a zero of the subsystem), the SVD null
/// space, which is orthonormal already.
pub(super) fn admissible_basis<T: ComplexField<RealField = f64> + Copy>(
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
}

impl<T: ComplexField<RealField = f64> + Copy> BasisSolver<T> {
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
