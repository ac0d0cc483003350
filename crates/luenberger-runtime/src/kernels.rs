//! The matrix-vector kernels of the step.
//!
//! Matrices are stored column-major (`m[j]` is column j) so the inner loop runs down a column
//! with independent accumulators per row: the compiler vectorizes it without reassociating any
//! sum, so results are bit-for-bit reproducible across targets and optimisation levels.

use crate::scalar::Scalar;

/// `acc += m x` with `m` column-major (R rows, C columns).
#[inline(always)]
pub(crate) fn mv_add<T: Scalar, const R: usize, const C: usize>(
    acc: &mut [T; R],
    m: &[[T; R]; C],
    x: &[T; C],
) {
    for j in 0..C {
        let xj = x[j];
        let col = &m[j];
        for i in 0..R {
            acc[i] = acc[i] + col[i] * xj;
        }
    }
}

/// `acc −= m x` with `m` column-major.
#[inline(always)]
pub(crate) fn mv_sub<T: Scalar, const R: usize, const C: usize>(
    acc: &mut [T; R],
    m: &[[T; R]; C],
    x: &[T; C],
) {
    for j in 0..C {
        let xj = x[j];
        let col = &m[j];
        for i in 0..R {
            acc[i] = acc[i] - col[i] * xj;
        }
    }
}

/// `a − b` elementwise.
#[inline(always)]
pub(crate) fn sub<T: Scalar, const N: usize>(a: &[T; N], b: &[T; N]) -> [T; N] {
    let mut out = *a;
    for i in 0..N {
        out[i] = a[i] - b[i];
    }
    out
}

/// `a + b` elementwise.
#[inline(always)]
pub(crate) fn add<T: Scalar, const N: usize>(a: &[T; N], b: &[T; N]) -> [T; N] {
    let mut out = *a;
    for i in 0..N {
        out[i] = a[i] + b[i];
    }
    out
}
