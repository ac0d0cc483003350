//! The matrix-vector kernels of the step, over slices, shared by the fixed-size types (whose
//! column-major `[[T; R]; C]` arrays are viewed flat with `as_flattened`) and the run-time-sized
//! types (flat column-major `Vec`s).
//!
//! Matrices are stored column-major (column j is `m[j * R .. (j + 1) * R]`) so the inner loop runs
//! down a column with independent accumulators per row: the compiler vectorizes it without
//! reassociating any sum, so results are bit-for-bit reproducible across targets, optimisation
//! levels and the two storage kinds. Always inlined: with the fixed-size types every length is a
//! constant after inlining, so the loops unroll exactly as the array loops did.
//!
//! Every kernel takes its row count from `acc.len()` and its column count from `x.len()`; callers
//! pass matrices of exactly `acc.len() * x.len()` entries (checked at construction).

use crate::scalar::Scalar;

/// `acc += m x` with `m` column-major (`acc.len()` rows, `x.len()` columns).
#[inline(always)]
pub(crate) fn mv_add<T: Scalar>(acc: &mut [T], m: &[T], x: &[T]) {
    let rows = acc.len();
    if rows == 0 {
        return;
    }
    for (col, &xj) in m.chunks_exact(rows).zip(x) {
        for (a, &c) in acc.iter_mut().zip(col) {
            *a = *a + c * xj;
        }
    }
}

/// `acc −= m x` with `m` column-major.
#[inline(always)]
pub(crate) fn mv_sub<T: Scalar>(acc: &mut [T], m: &[T], x: &[T]) {
    let rows = acc.len();
    if rows == 0 {
        return;
    }
    for (col, &xj) in m.chunks_exact(rows).zip(x) {
        for (a, &c) in acc.iter_mut().zip(col) {
            *a = *a - c * xj;
        }
    }
}

/// `out = a − b` elementwise.
#[inline(always)]
pub(crate) fn sub_into<T: Scalar>(out: &mut [T], a: &[T], b: &[T]) {
    for ((o, &ai), &bi) in out.iter_mut().zip(a).zip(b) {
        *o = ai - bi;
    }
}

/// `out = a + b` elementwise.
#[inline(always)]
pub(crate) fn add_into<T: Scalar>(out: &mut [T], a: &[T], b: &[T]) {
    for ((o, &ai), &bi) in out.iter_mut().zip(a).zip(b) {
        *o = ai + bi;
    }
}

/// `(acc0, acc1) += m x` with even columns into `acc0` and odd columns into `acc1`: two
/// independent chains of additions instead of one.
#[inline(always)]
pub(crate) fn mv_add_2<T: Scalar>(acc0: &mut [T], acc1: &mut [T], m: &[T], x: &[T]) {
    let rows = acc0.len();
    if rows == 0 {
        return;
    }
    let mut pairs = m.chunks_exact(2 * rows);
    let mut xs = x.chunks_exact(2);
    for (cols, xp) in (&mut pairs).zip(&mut xs) {
        let (c0, c1) = cols.split_at(rows);
        let (x0, x1) = (xp[0], xp[1]);
        for (((a0, a1), &m0), &m1) in acc0.iter_mut().zip(acc1.iter_mut()).zip(c0).zip(c1) {
            *a0 = *a0 + m0 * x0;
            *a1 = *a1 + m1 * x1;
        }
    }
    if let (Some(&xj), col) = (xs.remainder().first(), pairs.remainder()) {
        for (a, &c) in acc0.iter_mut().zip(col) {
            *a = *a + c * xj;
        }
    }
}

/// True when every entry is finite.
#[inline(always)]
pub(crate) fn all_finite<T: Scalar>(v: &[T]) -> bool {
    // A fold without early exit: branch-free, so it vectorizes.
    v.iter().fold(true, |ok, x| ok & x.finite())
}
