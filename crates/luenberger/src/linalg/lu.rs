//! Blocked LU with partial pivoting and the matching multi-right-hand-side solve, for `expm`'s
//! `(V − U) R = 2U` step. nalgebra's LU is unblocked (matrix-vector work), which made the solve
//! dominate `expm` from n ≈ 30 on; here the trailing updates and the block triangular solves are
//! matrix products, which nalgebra hands to `matrixmultiply`'s cache-blocked SIMD kernels.
//!
//! Right-looking algorithm (Golub & Van Loan, *Matrix Computations*, 4th ed., Algorithm 3.4.2), block
//! width [`BLOCK`]; for n ≤ BLOCK it is the classic unblocked algorithm. Everything works in place
//! on column-major slices, so `expm` can run it on its preallocated workspace.

use nalgebra::{DMatrixView, DMatrixViewMut, Dyn};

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
            sub_scaled_tail(col, &l, ujc, j + 1);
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
            sub_scaled_tail(col, l, xj, j + 1);
        }
    }
    for j in (0..N).rev() {
        let (d, u) = (m[j][j], upper[j]);
        for col in cols.iter_mut() {
            let xj = col[j] / d;
            col[j] = xj;
            sub_scaled_head(col, &u, xj, j);
        }
    }
    for (qc, mc) in q.chunks_exact_mut(N).zip(m.iter()) {
        qc.copy_from_slice(mc);
    }
    true
}

/// `x ← x − s c` where `c` is zero above row `from`: when that covers the whole first half, only
/// the second half is touched (both halves have compile-time lengths, so both branches stay
/// unrolled whole-vector code).
#[inline(always)]
fn sub_scaled_tail<const N: usize>(x: &mut [f64; N], c: &[f64; N], s: f64, from: usize) {
    let h = N / 2;
    if from >= h {
        for (xi, ci) in x[h..].iter_mut().zip(&c[h..]) {
            *xi -= ci * s;
        }
    } else {
        for i in 0..N {
            x[i] -= c[i] * s;
        }
    }
}

/// `x ← x − s c` where `c` is zero from row `to` on: the mirror of [`sub_scaled_tail`].
#[inline(always)]
fn sub_scaled_head<const N: usize>(x: &mut [f64; N], c: &[f64; N], s: f64, to: usize) {
    let h = N / 2;
    if to <= h {
        for (xi, ci) in x[..h].iter_mut().zip(&c[..h]) {
            *xi -= ci * s;
        }
    } else {
        for i in 0..N {
            x[i] -= c[i] * s;
        }
    }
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
    substitute_rows(q, n, &pivots, r);
    true
}

/// `R ← U⁻¹ L⁻¹ P R` for the factors in `q`, on the transpose of R: the rows of R become
/// contiguous columns of length `nrhs`, so every step of the substitutions inside a diagonal
/// block is a long vectorizable `axpy` across all right-hand sides (on R itself they would be
/// short column pieces of length < BLOCK, dominated by loop overhead). Between the diagonal
/// blocks the updates are products with `Lᵀ` / `Uᵀ` read in place through strided views. Each
/// entry sees the same operations in the same order as column-by-column substitution.
fn substitute_rows(q: &[f64], n: usize, pivots: &SmallPivots, r: &mut [f64]) {
    let nrhs = r.len() / n.max(1);
    // rt (nrhs × n): column i is row i of P R.
    let mut rt = vec![0.0; n * nrhs];
    for (c, col) in r.chunks_exact(n).enumerate() {
        for (i, x) in col.iter().enumerate() {
            rt[i * nrhs + c] = *x;
        }
    }
    for j in 0..n {
        let p = pivots.get(j);
        if p != j {
            let (lo, hi) = rt.split_at_mut(p * nrhs);
            lo[j * nrhs..(j + 1) * nrhs].swap_with_slice(&mut hi[..nrhs]);
        }
    }
    // Forward substitution L Y = P R, block by block.
    let mut k0 = 0;
    while k0 < n {
        let kb = BLOCK.min(n - k0);
        let k1 = k0 + kb;
        for j in k0..k1 {
            let (done, rest) = rt.split_at_mut((j + 1) * nrhs);
            let yj = &done[j * nrhs..];
            let lcol = &q[j * n + j + 1..j * n + k1];
            for (row, &lij) in rest.chunks_exact_mut(nrhs).zip(lcol) {
                if lij != 0.0 {
                    for (x, y) in row.iter_mut().zip(yj) {
                        *x -= lij * y;
                    }
                }
            }
        }
        if k1 < n {
            // R₂ᵀ -= Y₁ᵀ L₂₁ᵀ, with L₂₁ᵀ[a, b] = q[(k0 + a) n + k1 + b].
            let l21t =
                DMatrixView::<f64, Dyn, Dyn>::from_slice_with_strides(&q[k0 * n + k1..], kb, n - k1, n, 1);
            let (head, tail) = rt.split_at_mut(k1 * nrhs);
            let y1t = DMatrixView::from_slice(&head[k0 * nrhs..], nrhs, kb);
            DMatrixViewMut::from_slice(tail, nrhs, n - k1).gemm(-1.0, &y1t, &l21t, 1.0);
        }
        k0 = k1;
    }
    // Back substitution U X = Y, blocks from the bottom.
    let mut k1 = n;
    while k1 > 0 {
        let kb = BLOCK.min(k1);
        let k0 = k1 - kb;
        for j in (k0..k1).rev() {
            let (before, from_j) = rt.split_at_mut(j * nrhs);
            let xj = &mut from_j[..nrhs];
            let d = q[j * n + j];
            for x in xj.iter_mut() {
                *x /= d;
            }
            let ucol = &q[j * n + k0..j * n + j];
            for (row, &uij) in before[k0 * nrhs..].chunks_exact_mut(nrhs).zip(ucol) {
                if uij != 0.0 {
                    for (x, y) in row.iter_mut().zip(xj.iter()) {
                        *x -= uij * y;
                    }
                }
            }
        }
        if k0 > 0 {
            // R₀ᵀ -= X₁ᵀ U₀₁ᵀ, with U₀₁ᵀ[a, b] = q[(k0 + a) n + b].
            let u01t = DMatrixView::<f64, Dyn, Dyn>::from_slice_with_strides(&q[k0 * n..], kb, k0, n, 1);
            let (head, tail) = rt.split_at_mut(k0 * nrhs);
            let x1t = DMatrixView::from_slice(&tail[..kb * nrhs], nrhs, kb);
            DMatrixViewMut::from_slice(head, nrhs, k0).gemm(-1.0, &x1t, &u01t, 1.0);
        }
        k1 = k0;
    }
    for (c, col) in r.chunks_exact_mut(n).enumerate() {
        for (i, x) in col.iter_mut().enumerate() {
            *x = rt[i * nrhs + c];
        }
    }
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
