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

/// `(acc0, acc1) += m x` with even columns into `acc0` and odd columns into `acc1`: two
/// independent chains of additions instead of one.
#[inline(always)]
pub(crate) fn mv_add_2<T: Scalar, const R: usize, const C: usize>(
    acc0: &mut [T; R],
    acc1: &mut [T; R],
    m: &[[T; R]; C],
    x: &[T; C],
) {
    let mut j = 0;
    while j + 1 < C {
        let (x0, x1) = (x[j], x[j + 1]);
        let (c0, c1) = (&m[j], &m[j + 1]);
        for i in 0..R {
            acc0[i] = acc0[i] + c0[i] * x0;
            acc1[i] = acc1[i] + c1[i] * x1;
        }
        j += 2;
    }
    if j < C {
        let xj = x[j];
        let col = &m[j];
        for i in 0..R {
            acc0[i] = acc0[i] + col[i] * xj;
        }
    }
}
