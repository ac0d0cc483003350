//! Reordering of a real Schur form: swapping adjacent 1x1/2x2 diagonal blocks by the direct
//! method of Bai & Demmel (1993): solve the small Sylvester equation `T11 X − X T22 = −T12`, take
//! an orthogonal basis of `[X; I]` by QR, and apply the similarity. The swap is accepted when the
//! new lower-left block is negligible; otherwise the caller is told (and reports it).
//!
//! # References
//! Z. Bai, J. W. Demmel, "On swapping diagonal blocks in real Schur form", Linear Algebra Appl.
//! 186, 1993.

// Guards are written `!(x > t)` on purpose: a NaN must take the rejecting branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use nalgebra::DMatrix;

/// A swap is accepted when the new lower-left block has norm at most
/// `SWAP_RESIDUAL_FACTOR · eps · ‖T‖` (LAPACK `dlaexc` accepts `10·eps·‖T‖` on its 4x4 problem;
/// the direct method here leaves more rounding, and a larger residual is a swap that failed).
pub(crate) const SWAP_RESIDUAL_FACTOR: f64 = 1e3;

/// The matrices a similarity `Z` must be applied to: `T ← Zᵀ T Z`, `Q ← Q Z`, and the
/// placement's `B̃ ← Zᵀ B̃`, `K̃ ← K̃ Z`.
pub(crate) struct SchurState {
    pub t: DMatrix<f64>,
    pub q: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub k: DMatrix<f64>,
}

impl SchurState {
    /// Applies an orthogonal `z` (s x s) acting on indices `j..j+s`.
    pub(crate) fn rotate(&mut self, j: usize, z: &DMatrix<f64>) {
        let s = z.nrows();
        let n = self.t.nrows();
        let zt = z.transpose();
        let rows = zt * self.t.rows(j, s);
        self.t.rows_mut(j, s).copy_from(&rows);
        let cols = self.t.columns(j, s) * z;
        self.t.columns_mut(j, s).copy_from(&cols);
        let qc = self.q.columns(j, s) * z;
        self.q.columns_mut(j, s).copy_from(&qc);
        let br = z.transpose() * self.b.rows(j, s);
        self.b.rows_mut(j, s).copy_from(&br);
        let kc = self.k.columns(j, s) * z;
        self.k.columns_mut(j, s).copy_from(&kc);
        let _ = n;
    }

    /// Size (1 or 2) of the diagonal block starting at `j`.
    pub(crate) fn block_size(&self, j: usize) -> usize {
        let n = self.t.nrows();
        if j + 1 < n && self.t[(j + 1, j)] != 0.0 {
            2
        } else {
            1
        }
    }

    /// Swaps the blocks of sizes `p` (at `j`) and `q` (at `j + p`). Returns false — leaving the
    /// state untouched — when the swap would be inaccurate (nearly equal eigenvalues).
    pub(crate) fn swap(&mut self, j: usize, p: usize, q: usize) -> bool {
        let s = p + q;
        let t11 = self.t.view((j, j), (p, p)).into_owned();
        let t22 = self.t.view((j + p, j + p), (q, q)).into_owned();
        let t12 = self.t.view((j, j + p), (p, q)).into_owned();
        // (I_q ⊗ T11 − T22ᵀ ⊗ I_p) vec(X) = −vec(T12)
        let pq = p * q;
        let mut m = DMatrix::zeros(pq, pq);
        for c in 0..q {
            for r in 0..p {
                let row = c * p + r;
                for k in 0..p {
                    m[(row, c * p + k)] += t11[(r, k)];
                }
                for k in 0..q {
                    m[(row, k * p + r)] -= t22[(k, c)];
                }
            }
        }
        let rhs = DMatrix::from_fn(pq, 1, |i, _| -t12[(i % p, i / p)]);
        let scale = self.t.view((j, j), (s, s)).norm().max(f64::MIN_POSITIVE);
        let x = match m.lu().solve(&rhs) {
            Some(x) if x.iter().all(|v| v.is_finite()) => x,
            _ => return false,
        };
        let mut v = DMatrix::zeros(s, q);
        for c in 0..q {
            for r in 0..p {
                v[(r, c)] = x[(c * p + r, 0)];
            }
            v[(p + c, c)] = 1.0;
        }
        let qr = v.qr();
        let mut zt = DMatrix::identity(s, s);
        qr.q_tr_mul(&mut zt);
        let z = zt.transpose();
        // The new lower-left block (rows j+q.., cols j..j+q) must vanish. `T` is block upper
        // triangular, so the new diagonal block is `Zᵀ T_jj Z` of the old `s x s` one alone: the
        // test needs no copy of the state (a copy per swap made the placement O(n⁴)).
        let trial = (&zt * self.t.view((j, j), (s, s))) * &z;
        let resid = trial.view((q, 0), (p, q)).norm();
        if !(resid <= SWAP_RESIDUAL_FACTOR * f64::EPSILON * scale) {
            return false;
        }
        self.rotate(j, &z);
        for c in 0..q {
            for r in 0..p {
                self.t[(j + q + r, j + c)] = 0.0;
            }
        }
        if q == 1 && p == 2 {
            // Fine: a 1x1 now on top, the 2x2 below.
        }
        self.standardize(j, q);
        self.standardize(j + q, p);
        true
    }

    /// A 2x2 block with real eigenvalues is split into two 1x1 blocks by a rotation; a 1x1 block
    /// or a 2x2 block with complex eigenvalues is left alone.
    pub(crate) fn standardize(&mut self, j: usize, size: usize) {
        if size != 2 {
            return;
        }
        let (a, b, c, d) = (self.t[(j, j)], self.t[(j, j + 1)], self.t[(j + 1, j)], self.t[(j + 1, j + 1)]);
        let half = 0.5 * (a - d);
        let disc = half * half + b * c;
        if disc < 0.0 {
            return;
        }
        let root = disc.sqrt();
        let l1 = 0.5 * (a + d) + if half >= 0.0 { root } else { -root };
        // Eigenvector of l1.
        let v1 = [b, l1 - a];
        let v2 = [l1 - d, c];
        let n1 = (v1[0] * v1[0] + v1[1] * v1[1]).sqrt();
        let n2 = (v2[0] * v2[0] + v2[1] * v2[1]).sqrt();
        let (v, nv) = if n1 >= n2 { (v1, n1) } else { (v2, n2) };
        if !(nv > 0.0) {
            // Already triangular (b = c = 0 and a = d).
            self.t[(j + 1, j)] = 0.0;
            return;
        }
        let (cs, sn) = (v[0] / nv, v[1] / nv);
        let z = DMatrix::from_row_slice(2, 2, &[cs, -sn, sn, cs]);
        self.rotate(j, &z);
        self.t[(j + 1, j)] = 0.0;
    }
}
