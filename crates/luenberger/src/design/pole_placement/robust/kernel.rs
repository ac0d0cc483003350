//! The |det X| ascent kernel: padded 4-lane storage, the column steps and the inverse upkeep
//! (see the parent module's docs).

use super::{C64, NEGLIGIBLE_DRIFT, ONE, OVER_RELAXATION, PARALLEL_COEFFICIENTS, TINY_COEFFICIENTS, ZERO};
use nalgebra::DMatrix;
use wide::f64x4;

/// Four consecutive entries of a padded column ([`wide::f64x4`]: two SSE2 registers on the
/// baseline x86-64 target, one AVX register where the build enables it).
pub(super) type V = f64x4;

/// Orthonormal basis of an admissible subspace in the ascent's layout: `d` columns of `c`
/// four-entry chunks each (the state dimension rounded up to a multiple of 4, zero-padded).
#[derive(Clone)]
pub(super) struct Basis {
    pub(super) d: usize,
    /// Real pole: the basis; pair: `Re S`.
    pub(super) re: Vec<V>,
    /// Pair: `Im S` (`Sᴴ S = I`); empty for a real pole.
    pub(super) im: Vec<V>,
}

impl Basis {
    pub(super) fn pad<T: Copy>(s: &DMatrix<T>, c: usize, part: impl Fn(T) -> f64) -> Vec<V> {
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
    pub(super) fn real(s: &DMatrix<f64>, c: usize) -> Self {
        Basis { d: s.ncols(), re: Self::pad(s, c, |v| v), im: Vec::new() }
    }
    pub(super) fn pair(s: &DMatrix<C64>, c: usize) -> Self {
        Basis { d: s.ncols(), re: Self::pad(s, c, |z| z.re), im: Self::pad(s, c, |z| z.im) }
    }
    pub(super) fn is_pair(&self) -> bool {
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
pub(super) struct Workspace {
    /// Column steps are over-relaxed by [`OVER_RELAXATION`] until a sweep stalls.
    pub(super) over_relax: bool,
    pub(super) n: usize,
    /// Chunks per column.
    pub(super) c: usize,
    pub(super) x: Vec<V>,
    pub(super) yt: Vec<V>,
    pub(super) lu: Vec<f64>,
    pub(super) inv: Vec<f64>,
    pub(super) old: Vec<V>,
    pub(super) interval: usize,
    pub(super) until_refresh: usize,
    pub(super) row_a: Vec<V>,
    pub(super) row_b: Vec<V>,
    pub(super) du: Vec<V>,
    pub(super) dv: Vec<V>,
    pub(super) cf: Vec<C64>,
    pub(super) t: Vec<C64>,
    pub(super) p: Vec<C64>,
    pub(super) q: Vec<C64>,
}

/// `a · b` over the first `C` chunks, reduced as `(s0 + s1) + (s2 + s3)` from one 4-lane
/// accumulator; `C = 0`: over all of `a`, by [`dot_long`].
#[inline(always)]
pub(super) fn dot<const C: usize>(a: &[V], b: &[V]) -> f64 {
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
pub(super) fn dot_long(a: &[V], b: &[V]) -> f64 {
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
pub(super) fn axpy<const C: usize>(alpha: f64, x: &[V], y: &mut [V]) {
    let (x, y) = if C == 0 { (&x[..y.len()], y) } else { (&x[..C], &mut y[..C]) };
    let al = V::splat(alpha);
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += al * *xi;
    }
}

/// Number of 4-entry chunks of a padded column of length `n`.
pub(super) fn chunks(n: usize) -> usize {
    n.div_ceil(4)
}

impl Workspace {
    pub(super) fn new(n: usize, d: usize) -> Self {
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
    pub(super) fn unpadded(&self, x: &[V]) -> DMatrix<f64> {
        let ld = 4 * self.c;
        let flat: &[f64] = bytemuck::cast_slice(x);
        DMatrix::from_fn(self.n, self.n, |i, j| flat[j * ld + i])
    }

    /// One sweep over every update unit (first column, basis); returns `ln` of the |det X| gain.
    pub(super) fn sweep(&mut self, bases: &[Basis], units: &[(usize, usize)]) -> f64 {
        match self.c {
            1 => self.sweep_with::<1>(bases, units),
            2 => self.sweep_with::<2>(bases, units),
            3 => self.sweep_with::<3>(bases, units),
            4 => self.sweep_with::<4>(bases, units),
            _ => self.sweep_with::<0>(bases, units),
        }
    }

    pub(super) fn sweep_with<const C: usize>(&mut self, bases: &[Basis], units: &[(usize, usize)]) -> f64 {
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
    pub(super) fn maybe_refresh(&mut self) -> bool {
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
        self.interval = if drift <= NEGLIGIBLE_DRIFT * scale { (4 * self.interval).min(16) } else { 1 };
        self.until_refresh = self.interval - 1;
        true
    }

    /// `yt = (X_rᵀ)⁻¹` by the crate's LU solve (partial pivoting; fixed-size kernels for
    /// n ≤ 16) on `X_rᵀ` with identity right-hand sides; false when X_r is singular to working
    /// precision.
    pub(super) fn refresh_inverse(&mut self) -> bool {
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
    pub(super) fn rank_one<const C: usize>(&mut self, j: usize, den: f64) {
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
    pub(super) fn update_real<const C: usize>(&mut self, sl: &[V], d: usize, j: usize) -> f64 {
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
    pub(super) fn over_relax_pair<const C: usize>(&mut self, sr: &[V], si: &[V], d: usize, j: usize) {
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
    pub(super) fn update_pair<const C: usize>(&mut self, sr: &[V], si: &[V], d: usize, j: usize) -> f64 {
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
        if !(nf > TINY_COEFFICIENTS) || !nf.is_finite() {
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
        let (mu, v1, v2) = if !(g2 > PARALLEL_COEFFICIENTS * (g1.norm() + g2)) {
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

#[cfg(test)]
mod tests {
    use super::super::{initial_vectors, PoleItem};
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
