//! Blocked LU with partial pivoting and the matching multi-right-hand-side solve, for `expm`'s
//! `(V − U) R = 2U` step. nalgebra's LU is unblocked (matrix-vector work), which made the solve
//! dominate `expm` from n ≈ 30 on; here the trailing updates and the block triangular solves are
//! matrix products, which nalgebra hands to `matrixmultiply`'s cache-blocked SIMD kernels.
//!
//! Right-looking algorithm (Golub & Van Loan, *Matrix Computations*, 4th ed., Algorithm 3.4.2), block
//! width [`BLOCK`]; for n ≤ BLOCK it is the classic unblocked algorithm.

use nalgebra::DMatrix;

/// Panel width: wide enough for the products to run at speed, narrow enough that the unblocked
/// panel work stays a small share.
const BLOCK: usize = 24;

/// Solves `Q X = R` by LU with partial pivoting; `None` when a pivot is exactly zero (singular).
pub(crate) fn solve(mut q: DMatrix<f64>, mut r: DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = q.nrows();
    // Row interchanges as LAPACK's ipiv: step j swapped rows j and pivots[j]. No allocation for
    // n ≤ 32 (the small systems where allocations are a visible share of the time).
    let mut pivots: SmallPivots = SmallPivots::new(n);
    let mut k0 = 0;
    while k0 < n {
        let kb = BLOCK.min(n - k0);
        let k1 = k0 + kb;
        // Unblocked factorization of the panel q[k0.., k0..k1], swapping whole rows.
        for j in k0..k1 {
            let mut p = j;
            let mut best = q[(j, j)].abs();
            for i in j + 1..n {
                let v = q[(i, j)].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return None;
            }
            if p != j {
                q.swap_rows(p, j);
            }
            pivots.set(j, p);
            // Scale the pivot column and update the rest of the panel, on contiguous columns.
            let data = q.as_mut_slice();
            let pivot = data[j * n + j];
            for x in &mut data[j * n + j + 1..(j + 1) * n] {
                *x /= pivot;
            }
            let (left, right) = data.split_at_mut((j + 1) * n);
            let lcol = &left[j * n + j + 1..(j + 1) * n];
            for c in j + 1..k1 {
                let col = &mut right[(c - j - 1) * n..(c - j) * n];
                let ujc = col[j];
                if ujc != 0.0 {
                    for (x, l) in col[j + 1..].iter_mut().zip(lcol) {
                        *x -= l * ujc;
                    }
                }
            }
        }
        if k1 < n {
            // U12 = L11⁻¹ A12 (unit lower triangular), column by column of A12; L11 lies in
            // columns before k1, A12 after, so the two halves of the storage do not overlap.
            let (left, right) = q.as_mut_slice().split_at_mut(k1 * n);
            for c in 0..n - k1 {
                forward_unit(left, n, k0, kb, &mut right[c * n + k0..c * n + k1]);
            }
            // A22 -= L21 U12: the bulk of the work, as one matrix product.
            let l21 = q.view((k1, k0), (n - k1, kb)).clone_owned();
            let u12 = q.view((k0, k1), (kb, n - k1)).clone_owned();
            q.view_mut((k1, k1), (n - k1, n - k1)).gemm(-1.0, &l21, &u12, 1.0);
        }
        k0 = k1;
    }
    // Apply the row interchanges to R in the order they were made.
    let nrhs = r.ncols();
    for j in 0..n {
        let p = pivots.get(j);
        if p != j {
            r.swap_rows(p, j);
        }
    }
    // Forward substitution L Y = P R, block by block.
    let mut k0 = 0;
    while k0 < n {
        let kb = BLOCK.min(n - k0);
        let k1 = k0 + kb;
        let (lu, data) = (q.as_slice(), r.as_mut_slice());
        for c in 0..nrhs {
            forward_unit(lu, n, k0, kb, &mut data[c * n + k0..c * n + k1]);
        }
        if k1 < n {
            let l21 = q.view((k1, k0), (n - k1, kb)).clone_owned();
            let y1 = r.rows(k0, kb).clone_owned();
            r.rows_mut(k1, n - k1).gemm(-1.0, &l21, &y1, 1.0);
        }
        k0 = k1;
    }
    // Back substitution U X = Y, blocks from the bottom.
    let mut k1 = n;
    while k1 > 0 {
        let kb = BLOCK.min(k1);
        let k0 = k1 - kb;
        let (lu, data) = (q.as_slice(), r.as_mut_slice());
        for c in 0..nrhs {
            backward(lu, n, k0, kb, &mut data[c * n + k0..c * n + k1]);
        }
        if k0 > 0 {
            let u01 = q.view((0, k0), (k0, kb)).clone_owned();
            let x1 = r.rows(k0, kb).clone_owned();
            r.rows_mut(0, k0).gemm(-1.0, &u01, &x1, 1.0);
        }
        k1 = k0;
    }
    Some(r)
}

/// `x ← L⁻¹ x` for the unit lower triangle of the diagonal block `k0..k0+k` of the column-major
/// matrix `data` with leading dimension `ld` (read in place, no copy of the block).
fn forward_unit(data: &[f64], ld: usize, k0: usize, k: usize, x: &mut [f64]) {
    for j in 0..k {
        let xj = x[j];
        if xj != 0.0 {
            let start = (k0 + j) * ld + k0;
            let col = &data[start + j + 1..start + k];
            for (xi, lij) in x[j + 1..k].iter_mut().zip(col) {
                *xi -= lij * xj;
            }
        }
    }
}

/// `x ← U⁻¹ x` for the upper triangle (with diagonal) of the diagonal block `k0..k0+k` of `data`.
fn backward(data: &[f64], ld: usize, k0: usize, k: usize, x: &mut [f64]) {
    for j in (0..k).rev() {
        let start = (k0 + j) * ld + k0;
        let xj = x[j] / data[start + j];
        x[j] = xj;
        if xj != 0.0 {
            let col = &data[start..start + j];
            for (xi, uij) in x[..j].iter_mut().zip(col) {
                *xi -= uij * xj;
            }
        }
    }
}

/// Pivot indices, on the stack up to [`INLINE_PIVOTS`] rows.
#[expect(clippy::large_enum_variant, reason = "the inline variant lives on the stack on purpose")]
enum SmallPivots {
    Inline([usize; INLINE_PIVOTS]),
    Heap(Vec<usize>),
}

const INLINE_PIVOTS: usize = 32;

impl SmallPivots {
    fn new(n: usize) -> Self {
        if n <= INLINE_PIVOTS {
            SmallPivots::Inline(std::array::from_fn(|i| i))
        } else {
            SmallPivots::Heap((0..n).collect())
        }
    }

    fn set(&mut self, j: usize, p: usize) {
        match self {
            SmallPivots::Inline(a) => a[j] = p,
            SmallPivots::Heap(v) => v[j] = p,
        }
    }

    fn get(&self, j: usize) -> usize {
        match self {
            SmallPivots::Inline(a) => a[j],
            SmallPivots::Heap(v) => v[j],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_nalgebra_lu_on_random_systems_across_block_boundaries() {
        let mut state = 12345u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for n in [1usize, 3, 47, 48, 49, 100, 130] {
            let q = DMatrix::from_fn(n, n, |_, _| next());
            let r = DMatrix::from_fn(n, 5, |_, _| next());
            let x = solve(q.clone(), r.clone()).unwrap();
            let resid = (&q * &x - &r).amax();
            assert!(resid < 1e-10, "n = {n}: residual {resid:e}");
        }
    }

    #[test]
    fn exactly_singular_is_none() {
        let q = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(solve(q, DMatrix::identity(2, 2)).is_none());
    }
}
