//! Blocked LU with partial pivoting and the matching multi-right-hand-side solve, for `expm`'s
//! `(V − U) R = 2U` step. nalgebra's LU is unblocked (matrix-vector work), which made the solve
//! dominate `expm` from n ≈ 30 on; here the trailing updates and the block triangular solves are
//! matrix products, which nalgebra hands to `matrixmultiply`'s cache-blocked SIMD kernels.
//!
//! Right-looking algorithm (Golub & Van Loan, *Matrix Computations*, 4th ed., Algorithm 3.4.2), block
//! width [`BLOCK`]; for n ≤ BLOCK it is the classic unblocked algorithm. Everything works in place
//! on column-major slices, so `expm` can run it on its preallocated workspace.

use nalgebra::{DMatrixView, DMatrixViewMut};

/// Panel width: wide enough for the products to run at speed, narrow enough that the unblocked
/// panel work stays a small share.
const BLOCK: usize = 24;

/// Solves `Q X = R` in place by LU with partial pivoting: `q` (n × n, column-major) is
/// overwritten by its LU factors and `r` (n × k, column-major) by `X`. Returns `false` when a
/// pivot is exactly zero or not finite (singular). For n ≤ 16 a version with the size
/// fixed at compile time runs (same operations, same pivots).
pub(crate) fn solve_in_place(q: &mut [f64], n: usize, r: &mut [f64]) -> bool {
    macro_rules! dispatch {
        ($($k:literal)*) => {
            match n {
                $($k => solve_fixed::<$k>(q, r),)*
                _ => solve_general(q, n, r),
            }
        };
    }
    dispatch!(1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16)
}

/// Fixed-size LU solve for `N ≤ 16`: the matrix lives in a stack array, and every update
/// is a whole-column operation of length `N` with the entries that must not change masked by
/// zero multipliers, which the compiler unrolls and vectorizes (the short variable-length loops
/// of the general version are dominated by loop overhead at these sizes). `x − 0·y = x` exactly
/// for finite `y`, so the result is that of [`solve_general`].
fn solve_fixed<const N: usize>(q: &mut [f64], r: &mut [f64]) -> bool {
    let mut m = [[0.0f64; N]; N];
    for (mc, qc) in m.iter_mut().zip(q.chunks_exact(N)) {
        mc.copy_from_slice(qc);
    }
    let mut pivots = [0usize; N];
    // lower[j]: multipliers of step j at rows > j, zero above.
    let mut lower = [[0.0f64; N]; N];
    for j in 0..N {
        let mut p = j;
        let mut best = m[j][j].abs();
        for i in j + 1..N {
            if m[j][i].abs() > best {
                best = m[j][i].abs();
                p = i;
            }
        }
        if best == 0.0 || !best.is_finite() {
            return false;
        }
        pivots[j] = p;
        if p != j {
            for col in m.iter_mut() {
                col.swap(p, j);
            }
            for col in lower[..j].iter_mut() {
                col.swap(p, j);
            }
        }
        let pivot = m[j][j];
        for i in j + 1..N {
            m[j][i] /= pivot;
            lower[j][i] = m[j][i];
        }
        let l = lower[j];
        for col in m[j + 1..].iter_mut() {
            let ujc = col[j];
            for i in 0..N {
                col[i] -= l[i] * ujc;
            }
        }
    }
    // upper[j]: column j of U above the diagonal, zero from the diagonal down.
    let mut upper = [[0.0f64; N]; N];
    for j in 0..N {
        upper[j][..j].copy_from_slice(&m[j][..j]);
    }
    let (cols, _) = r.as_chunks_mut::<N>();
    for col in cols.iter_mut() {
        for (j, &p) in pivots.iter().enumerate() {
            if p != j {
                col.swap(p, j);
            }
        }
    }
    for (j, l) in lower.iter().enumerate() {
        for col in cols.iter_mut() {
            let xj = col[j];
            for i in 0..N {
                col[i] -= l[i] * xj;
            }
        }
    }
    for j in (0..N).rev() {
        let (d, u) = (m[j][j], upper[j]);
        for col in cols.iter_mut() {
            let xj = col[j] / d;
            col[j] = xj;
            for i in 0..N {
                col[i] -= u[i] * xj;
            }
        }
    }
    for (qc, mc) in q.chunks_exact_mut(N).zip(m.iter()) {
        qc.copy_from_slice(mc);
    }
    true
}

/// The blocked algorithm for any n.
pub(crate) fn solve_general(q: &mut [f64], n: usize, r: &mut [f64]) -> bool {
    debug_assert_eq!(q.len(), n * n);
    debug_assert_eq!(r.len() % n.max(1), 0);
    // Row interchanges as LAPACK's ipiv: step j swapped rows j and pivots[j]. No allocation for
    // n ≤ 32 (the small systems where allocations are a visible share of the time).
    let mut pivots: SmallPivots = SmallPivots::new(n);
    let mut k0 = 0;
    while k0 < n {
        let kb = BLOCK.min(n - k0);
        let k1 = k0 + kb;
        // Unblocked factorization of the panel q[k0.., k0..k1], swapping whole rows.
        for j in k0..k1 {
            let col = &q[j * n..(j + 1) * n];
            let mut p = j;
            let mut best = col[j].abs();
            for (i, v) in col.iter().enumerate().skip(j + 1) {
                if v.abs() > best {
                    best = v.abs();
                    p = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            if p != j {
                for c in q.chunks_exact_mut(n) {
                    c.swap(p, j);
                }
            }
            pivots.set(j, p);
            // Scale the pivot column and update the rest of the panel, on contiguous columns.
            let pivot = q[j * n + j];
            for x in &mut q[j * n + j + 1..(j + 1) * n] {
                *x /= pivot;
            }
            let (left, right) = q.split_at_mut((j + 1) * n);
            let lcol = &left[j * n + j + 1..];
            for col in right[..(k1 - j - 1) * n].chunks_exact_mut(n) {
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
            let (left, right) = q.split_at_mut(k1 * n);
            for col in right.chunks_exact_mut(n) {
                forward_unit(left, n, k0, kb, &mut col[k0..k1]);
            }
            // A22 -= L21 U12: the bulk of the work, as one matrix product.
            let l21 = DMatrixView::from_slice(left, n, k1);
            let l21 = l21.view((k1, k0), (n - k1, kb));
            let mut right = DMatrixViewMut::from_slice(right, n, n - k1);
            let (u12, mut a22) = right.rows_range_pair_mut(k0..k1, k1..n);
            a22.gemm(-1.0, &l21, &u12, 1.0);
        }
        k0 = k1;
    }
    let nrhs = r.len() / n.max(1);
    // Apply the row interchanges to R in the order they were made.
    for col in r.chunks_exact_mut(n) {
        for j in 0..n {
            let p = pivots.get(j);
            if p != j {
                col.swap(p, j);
            }
        }
    }
    let lu = DMatrixView::from_slice(q, n, n);
    // Forward substitution L Y = P R, block by block.
    let mut k0 = 0;
    while k0 < n {
        let kb = BLOCK.min(n - k0);
        let k1 = k0 + kb;
        for col in r.chunks_exact_mut(n) {
            forward_unit(q, n, k0, kb, &mut col[k0..k1]);
        }
        if k1 < n {
            let l21 = lu.view((k1, k0), (n - k1, kb));
            let mut rm = DMatrixViewMut::from_slice(r, n, nrhs);
            let (y1, mut r2) = rm.rows_range_pair_mut(k0..k1, k1..n);
            r2.gemm(-1.0, &l21, &y1, 1.0);
        }
        k0 = k1;
    }
    // Back substitution U X = Y, blocks from the bottom.
    let mut k1 = n;
    while k1 > 0 {
        let kb = BLOCK.min(k1);
        let k0 = k1 - kb;
        for col in r.chunks_exact_mut(n) {
            backward(q, n, k0, kb, &mut col[k0..k1]);
        }
        if k0 > 0 {
            let u01 = lu.view((0, k0), (k0, kb));
            let mut rm = DMatrixViewMut::from_slice(r, n, nrhs);
            let (mut r0, x1) = rm.rows_range_pair_mut(0..k0, k0..k1);
            r0.gemm(-1.0, &u01, &x1, 1.0);
        }
        k1 = k0;
    }
    true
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
    use nalgebra::DMatrix;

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
            let (mut lu, mut x) = (q.clone(), r.clone());
            assert!(solve_general(lu.as_mut_slice(), n, x.as_mut_slice()));
            let resid = (&q * &x - &r).amax();
            assert!(resid < 1e-10, "n = {n}: residual {resid:e}");
        }
    }

    /// The fixed-size path does the same operations as the general one: equal results (to the
    /// last bit in practice; allow round-off in case the compiler reorders nothing else).
    #[test]
    fn fixed_size_path_equals_general_path() {
        let mut state = 777u64;
        let mut next = || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for n in 1usize..=16 {
            for nrhs in [1usize, n, n + n / 2 + 1] {
                // Graded rows force pivoting in both paths.
                let q = DMatrix::from_fn(n, n, |i, _| next() * 10f64.powi(i as i32 % 5 - 2));
                let r = DMatrix::from_fn(n, nrhs, |_, _| next());
                let (mut q1, mut x1) = (q.clone(), r.clone());
                let (mut q2, mut x2) = (q.clone(), r.clone());
                assert!(solve_in_place(q1.as_mut_slice(), n, x1.as_mut_slice()));
                assert!(solve_general(q2.as_mut_slice(), n, x2.as_mut_slice()));
                let diff = (&x1 - &x2).amax() / x2.amax();
                assert!(diff <= 4.0 * f64::EPSILON, "n = {n}, nrhs = {nrhs}: {diff:e}");
                assert!((&q1 - &q2).amax() <= 4.0 * f64::EPSILON * q2.amax(), "n = {n}: factors differ");
                // Backward-stable solve: residual of the order eps·‖Q‖·‖X‖.
                let resid = (&q * &x1 - &r).amax() / (q.amax() * x1.amax() * n as f64);
                assert!(resid < 1e-13, "n = {n}: relative residual {resid:e}");
            }
        }
    }

    #[test]
    fn fixed_size_path_detects_singular() {
        let mut q = [1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 1.0, 1.0];
        let mut r = [1.0, 0.0, 0.0];
        assert!(!solve_in_place(&mut q, 3, &mut r));
    }

    #[test]
    fn exactly_singular_is_none() {
        let mut q = [1.0, 2.0, 2.0, 4.0];
        let mut r = [1.0, 0.0, 0.0, 1.0];
        assert!(!solve_in_place(&mut q, 2, &mut r));
    }
}
