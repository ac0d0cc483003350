//! Crate-private numerics shared by the stages: eigenvalues with a bounded iteration, singular
//! values and rank tolerances, eigenvector condition numbers, the blocked LU solve, the swap of
//! diagonal blocks in a real Schur form, and the assignment of computed eigenvalues to requested
//! poles. Anything here is a thin, checked layer over nalgebra or an algorithm nalgebra lacks.
//!
//! # The decomposition guard
//! Every SVD and Schur decomposition of the crate goes through [`svd`], [`real_schur`],
//! [`complex_schur`] or the functions built on them. The guard
//! * refuses non-finite input with [`Error::NonFiniteIntermediate`] (user input is checked at the
//!   door, so a NaN or inf here is an overflow inside the computation): nalgebra's SVD panics on
//!   NaN and may iterate forever on inf;
//! * bounds every iteration ([`schur_iteration_bound`]) and reports hitting the bound as
//!   [`Error::NoConvergence`];
//! * scales by a power of two (exact) when the largest entry lies outside
//!   `[2^-SAFE_EXPONENT, 2^SAFE_EXPONENT]`, so that the squares nalgebra forms internally neither
//!   overflow nor underflow; the results are scaled back exactly.

pub(crate) mod assignment;
pub(crate) mod eigenvectors;
pub(crate) mod lu;
pub(crate) mod pbh;
pub(crate) mod swap;

use crate::error::{Error, Result};
use nalgebra::{Complex, ComplexField, DMatrix, Schur, SVD};

/// Entries of magnitude within `[2^-SAFE_EXPONENT, 2^SAFE_EXPONENT]` are decomposed as they are;
/// beyond, the matrix is first scaled by a power of two. `2^300 ≈ 2e90`: the squares of such
/// entries (`2^600`) and sums of many of them stay far inside the range of `f64` (`2^1024`).
pub const SAFE_EXPONENT: i32 = 300;

/// The power of two `s` by which a matrix with largest entry magnitude `max_abs` is multiplied
/// before a decomposition: 1 inside the safe band (and for a zero matrix), otherwise `2^-e` with
/// `e = ⌊log₂ max_abs⌋` (clamped so that `s` itself is a normal number).
pub fn decomposition_scale(max_abs: f64) -> f64 {
    if max_abs == 0.0 || !max_abs.is_finite() {
        return 1.0;
    }
    let e = max_abs.log2().floor() as i32;
    if (-SAFE_EXPONENT..=SAFE_EXPONENT).contains(&e) {
        return 1.0;
    }
    2f64.powi(-e.clamp(-1000, 1000))
}

/// Entries below `2^-NEGLIGIBLE_EXPONENT` times the largest entry are set to zero before a
/// decomposition (after the power-of-two scaling). Such an entry changes no singular value or
/// eigenvalue by more than `2^-200 ≈ 6e-61` of the matrix norm, far below rounding (`eps ≈ 2e-16`),
/// but squares of entries that small underflow: nalgebra's Householder and Givens steps then
/// divide a zero norm by zero (a fuzzed `B` with entries `1e-243` next to `3e296` made its SVD
/// panic on a NaN singular value).
pub const NEGLIGIBLE_EXPONENT: i32 = 200;

/// `m · s` (a power of two, see [`decomposition_scale`]) with the negligible entries set to zero
/// (see [`NEGLIGIBLE_EXPONENT`]); `max_abs` is the largest entry magnitude of `m`.
fn prepared<T: ComplexField<RealField = f64>>(m: DMatrix<T>, s: f64, max_abs: f64) -> DMatrix<T> {
    let mut work = if s == 1.0 { m } else { m * T::from_real(s) };
    let tiny = max_abs * s * 2f64.powi(-NEGLIGIBLE_EXPONENT);
    for x in work.iter_mut() {
        if x.clone().abs() < tiny {
            *x = T::zero();
        }
    }
    work
}

/// Fails with [`Error::NonFiniteIntermediate`] unless every entry is finite; returns the largest
/// entry magnitude, measured as `max(|re|, |im|)`: the modulus of a finite complex entry can
/// overflow (`1.8e308 − 1.5e306 i`, found by the `observer_gain` fuzz target), and an infinite
/// "largest entry" would skip the scaling and hand nalgebra's SVD a matrix whose norms overflow
/// (it then panics on a NaN singular value). Within a factor `√2` of the modulus, which is all
/// the power-of-two scaling needs.
fn finite_max_abs<T: ComplexField<RealField = f64>>(stage: &'static str, m: &DMatrix<T>) -> Result<f64> {
    let mut max_abs = 0.0_f64;
    for x in m.iter() {
        if !x.clone().is_finite() {
            return Err(Error::NonFiniteIntermediate { stage });
        }
        max_abs = max_abs.max(x.clone().real().abs()).max(x.clone().imaginary().abs());
    }
    Ok(max_abs)
}

/// QR sweeps per eigenvalue allowed to nalgebra's iterations (Schur, SVD): far beyond the two or
/// three a convergent problem needs.
pub const SWEEPS_PER_EIGENVALUE: usize = 100;

/// Double steps per eigenvalue allowed to the Hessenberg fast path before it gives up and falls
/// back to the guarded Schur path (the 30 of LAPACK's `dhseqr`/EISPACK `hqr`).
pub const HESSENBERG_STEPS_PER_EIGENVALUE: usize = 30;

/// Iteration counts (per eigenvalue) at which the Hessenberg fast path takes an exceptional shift
/// (EISPACK `hqr`), and the shift's coefficients: `x = y = 0.75·s`, `w = −0.4375·s²` with `s` the
/// size of the last two subdiagonal entries.
const EXCEPTIONAL_SHIFT_AT: [usize; 2] = [10, 20];
const EXCEPTIONAL_SHIFT_X: f64 = 0.75;
const EXCEPTIONAL_SHIFT_W: f64 = -0.4375;

/// Iteration bound handed to nalgebra's QR iteration. nalgebra's own `Schur::new` iterates without a
/// bound; we never do ([`SWEEPS_PER_EIGENVALUE`] per eigenvalue).
pub fn schur_iteration_bound(n: usize) -> usize {
    SWEEPS_PER_EIGENVALUE * n.max(1)
}

/// The guarded singular value decomposition (real or complex): finite input, bounded iteration,
/// power-of-two scaling outside the safe band (see the module docs). `stage` names the
/// computation in errors. Singular values are unordered, as nalgebra returns them.
///
/// # Errors
/// [`Error::NonFiniteIntermediate`] for a NaN or infinite entry; [`Error::NoConvergence`] when the
/// iteration hits its bound or a requested factor is missing.
pub fn svd<T: ComplexField<RealField = f64>>(
    stage: &'static str,
    m: DMatrix<T>,
    compute_u: bool,
    compute_v: bool,
) -> Result<SVD<T, nalgebra::Dyn, nalgebra::Dyn>> {
    let max_abs = finite_max_abs(stage, &m)?;
    let s = decomposition_scale(max_abs);
    let bound = schur_iteration_bound(m.nrows().max(m.ncols()));
    let fail = Error::NoConvergence { algorithm: stage, iterations: bound };
    let work = prepared(m, s, max_abs);
    let mut svd = SVD::try_new(work, compute_u, compute_v, f64::EPSILON, bound).ok_or(fail.clone())?;
    if (compute_u && svd.u.is_none()) || (compute_v && svd.v_t.is_none()) {
        return Err(fail);
    }
    if s != 1.0 {
        svd.singular_values /= s;
    }
    if svd.singular_values.iter().any(|x| !x.is_finite()) {
        return Err(Error::NonFiniteIntermediate { stage });
    }
    Ok(svd)
}

/// Real Schur decomposition `A = Q T Qᵀ` with a bounded iteration; returns `(Q, T)`.
///
/// # Errors
/// [`Error::NoConvergence`] if the QR iteration hits its bound; [`Error::NonFiniteIntermediate`]
/// for a non-finite entry.
pub fn real_schur(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    guarded_schur("real Schur decomposition (QR iteration)", a)
}

/// `(Q, T)` of a complex Schur decomposition.
pub type ComplexSchur = (DMatrix<Complex<f64>>, DMatrix<Complex<f64>>);

/// Complex Schur decomposition `A = Q T Qᴴ` with the same guard as [`real_schur`].
///
/// # Errors
/// As [`real_schur`].
pub fn complex_schur(a: &DMatrix<Complex<f64>>) -> Result<ComplexSchur> {
    guarded_schur("complex Schur decomposition", a)
}

fn guarded_schur<T: ComplexField<RealField = f64>>(
    stage: &'static str,
    a: &DMatrix<T>,
) -> Result<(DMatrix<T>, DMatrix<T>)> {
    let max_abs = finite_max_abs(stage, a)?;
    let s = decomposition_scale(max_abs);
    let bound = schur_iteration_bound(a.nrows());
    let work = prepared(a.clone(), s, max_abs);
    let (q, t) = Schur::try_new(work, f64::EPSILON, bound)
        .map(Schur::unpack)
        .ok_or(Error::NoConvergence { algorithm: stage, iterations: bound })?;
    let t = if s == 1.0 { t } else { t * T::from_real(1.0 / s) };
    finite_max_abs(stage, &t)?;
    Ok((q, t))
}

/// All eigenvalues of a square real matrix, complex pairs as conjugates, in the order they appear on
/// the diagonal of the real Schur form.
///
/// # Errors
/// [`Error::NoConvergence`] if the QR iteration hits its bound; [`Error::NonFiniteIntermediate`]
/// for a non-finite entry.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let stage = "eigenvalues (QR iteration)";
    let max_abs = finite_max_abs(stage, a)?;
    let s = decomposition_scale(max_abs);
    let bound = schur_iteration_bound(a.nrows());
    let work = prepared(a.clone(), s, max_abs);
    let schur = Schur::try_new(work, f64::EPSILON, bound)
        .ok_or(Error::NoConvergence { algorithm: stage, iterations: bound })?;
    let ev: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().map(|z| z / s).collect();
    if ev.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Err(Error::NonFiniteIntermediate { stage });
    }
    Ok(ev)
}

/// Singular values in descending order (nalgebra returns them unordered), through the guard.
///
/// # Errors
/// [`Error::NonFiniteIntermediate`] for a non-finite entry, [`Error::NoConvergence`] when the
/// SVD hits its iteration bound (the guard of this module).
pub fn singular_values(a: &DMatrix<f64>) -> Result<Vec<f64>> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Ok(Vec::new());
    }
    let mut s: Vec<f64> =
        svd("singular values", a.clone(), false, false)?.singular_values.iter().copied().collect();
    s.sort_by(|x, y| y.total_cmp(x));
    Ok(s)
}

/// Singular values (descending) of a complex matrix, through the guard.
///
/// # Errors
/// As [`svd`].
pub fn singular_values_complex(a: &DMatrix<Complex<f64>>) -> Result<Vec<f64>> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Ok(Vec::new());
    }
    let mut s: Vec<f64> =
        svd("singular values", a.clone(), false, false)?.singular_values.iter().copied().collect();
    s.sort_by(|x, y| y.total_cmp(x));
    Ok(s)
}

/// Frobenius norm of the entries, without overflow or underflow: computed directly inside the
/// safe band of [`decomposition_scale`], otherwise on entries scaled by a power of two (so
/// `‖1e155·ones(2, 2)‖_F = 2e155`, not inf). Non-finite entries give a non-finite norm.
pub fn frobenius<'a>(entries: impl Iterator<Item = &'a f64> + Clone) -> f64 {
    let max_abs = entries.clone().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !max_abs.is_finite() {
        return max_abs;
    }
    let s = decomposition_scale(max_abs);
    if s == 1.0 {
        entries.map(|x| x * x).sum::<f64>().sqrt()
    } else {
        entries.map(|x| (x * s) * (x * s)).sum::<f64>().sqrt() / s
    }
}

/// `factor · ‖entries‖_F` (a relative tolerance, `factor` ≤ 1) without forming the norm when it
/// would overflow: entries of `f64::MAX` have a norm beyond f64 but a tolerance of `1e-8` times
/// it is representable, and a tolerance must not be inf for finite input (issue 15, found by the
/// `observability` fuzz target). Non-finite entries give a non-finite result.
pub fn scaled_frobenius<'a>(factor: f64, entries: impl Iterator<Item = &'a f64> + Clone) -> f64 {
    let max_abs = entries.clone().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !max_abs.is_finite() {
        return max_abs;
    }
    let s = decomposition_scale(max_abs);
    entries.map(|x| (x * s) * (x * s)).sum::<f64>().sqrt() * factor / s
}

/// Reciprocal condition estimate `σ_min / σ_max` of a matrix, for [`Error::Singular`]: 0 for an
/// exactly singular (or zero, or empty) matrix, and also 0 when the estimate itself cannot be
/// computed (a non-finite entry, an SVD that does not converge): the matrix is then unusable anyway.
pub fn rcond(m: &DMatrix<f64>) -> f64 {
    if m.nrows() != m.ncols() {
        return 0.0;
    }
    match singular_values(m) {
        Ok(s) => match (s.first(), s.last()) {
            (Some(&hi), Some(&lo)) if hi > 0.0 && s.len() == m.nrows() => lo / hi,
            _ => 0.0,
        },
        Err(_) => 0.0,
    }
}

/// The default relative rank tolerance `max(rows, cols) · eps · σ_max`, as MATLAB's `rank` and numpy's
/// `matrix_rank` use.
pub fn default_rank_tolerance(rows: usize, cols: usize, sigma_max: f64) -> f64 {
    rows.max(cols) as f64 * f64::EPSILON * sigma_max
}

/// Smallest singular value of the PBH matrix `[λI − A; C]` (observability form).
///
/// It is zero exactly when `λ` is an eigenvalue of `A` whose mode `C` cannot see. For the
/// controllability form `[A − λI, B]`, pass `(Aᵀ, Bᵀ)`: the singular values of a matrix and its
/// transpose agree. Returned without any scaling; callers compare it against a tolerance that
/// they state.
///
/// # Errors
/// As [`svd`] (a non-finite `λ` or entry, an iteration bound).
pub fn pbh_sigma_min(a: &DMatrix<f64>, c: &DMatrix<f64>, lambda: Complex<f64>) -> Result<f64> {
    let n = a.nrows();
    let p = c.nrows();
    let m = DMatrix::<Complex<f64>>::from_fn(n + p, n, |i, j| {
        if i < n {
            let diag = if i == j { lambda } else { Complex::new(0.0, 0.0) };
            diag - Complex::new(a[(i, j)], 0.0)
        } else {
            Complex::new(c[(i - n, j)], 0.0)
        }
    });
    Ok(svd("PBH singular values", m, false, false)?
        .singular_values
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min))
}

/// Eigenvalues of a square real matrix without the Schur vectors: Householder reduction to
/// Hessenberg form, then the Francis implicit double-shift QR iteration applied only to the active
/// block (EISPACK's `hqr` scheme, with exceptional shifts after 10 and 20 stalled iterations).
/// About half the work of [`eigenvalues`], which also accumulates `Q`. Falls back to
/// [`eigenvalues`] if the iteration does not converge within `30 n` double steps. The order is
/// that of the diagonal of the quasi-triangular form this iteration reaches (not necessarily the
/// order of [`eigenvalues`]).
///
/// # Errors
/// [`Error::NoConvergence`] if the fallback also fails.
pub fn eigenvalues_only(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    eigenvalues_with_hints(a, &[])
}

/// [`eigenvalues_only`] with guesses of the eigenvalues (for a closed loop: the requested poles)
/// used as the shifts of the first two double steps on each active block, in place of the
/// eigenvalues of the trailing 2x2 block: for each of those two eigenvalues the nearest hint.
/// A shift at an eigenvalue deflates it in about one step, where the usual shifts take two to
/// five; later steps on the block use the usual shifts, so wrong hints cost at most two steps
/// per block, never accuracy (every step is an orthogonal similarity either way).
///
/// # Errors
/// As [`eigenvalues_only`].
pub fn eigenvalues_with_hints(a: &DMatrix<f64>, hints: &[Complex<f64>]) -> Result<Vec<Complex<f64>>> {
    let n = a.nrows();
    if n == 0 {
        return Ok(Vec::new());
    }
    // Outside the safe band the guarded Schur path scales; this fast path does not.
    if decomposition_scale(finite_max_abs("eigenvalues (Hessenberg QR)", a)?) != 1.0 {
        return eigenvalues(a);
    }
    let hm = nalgebra::linalg::Hessenberg::new(a.clone()).h();
    // Row-major copy: the double steps sweep rows.
    let mut h: Vec<f64> = (0..n * n).map(|k| hm[(k / n, k % n)]).collect();
    let hints: Vec<Complex<f64>> =
        hints.iter().copied().filter(|z| z.re.is_finite() && z.im.is_finite()).collect();
    match hessenberg_qr(&mut h, n, HESSENBERG_STEPS_PER_EIGENVALUE * n, &hints) {
        Some(ev) => Ok(ev),
        None => eigenvalues(a),
    }
}

/// The hint nearest to `z` (by squared distance), if any.
fn nearest(hints: &[Complex<f64>], z: Complex<f64>) -> Option<Complex<f64>> {
    hints.iter().copied().min_by(|a, b| (a - z).norm_sqr().total_cmp(&(b - z).norm_sqr()))
}

/// Eigenvalues of the upper Hessenberg matrix `h` (row-major n x n, overwritten), or `None` if
/// more than `max_steps` double steps are needed. `hints`: see [`eigenvalues_with_hints`].
fn hessenberg_qr(
    h: &mut [f64],
    n: usize,
    max_steps: usize,
    hints: &[Complex<f64>],
) -> Option<Vec<Complex<f64>>> {
    let at = |i: isize, j: isize| (i as usize) * n + j as usize;
    let eps = f64::EPSILON;
    let mut anorm = 0.0;
    for i in 0..n {
        for j in i.saturating_sub(1)..n {
            anorm += h[i * n + j].abs();
        }
    }
    if !anorm.is_finite() {
        return None;
    }
    let mut wr = vec![0.0; n];
    let mut wi = vec![0.0; n];
    let mut nn = n as isize - 1;
    let mut shift = 0.0;
    let mut steps = 0;
    while nn >= 0 {
        let mut its = 0;
        loop {
            // Deflation: the lowest l with a negligible subdiagonal h[l, l−1].
            let mut l = nn;
            while l >= 1 {
                let mut s = h[at(l - 1, l - 1)].abs() + h[at(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if h[at(l, l - 1)].abs() <= eps * s {
                    h[at(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = h[at(nn, nn)];
            if l == nn {
                wr[nn as usize] = x + shift;
                wi[nn as usize] = 0.0;
                nn -= 1;
                break;
            }
            let mut y = h[at(nn - 1, nn - 1)];
            let mut w = h[at(nn, nn - 1)] * h[at(nn - 1, nn)];
            if l == nn - 1 {
                // A 2x2 block: its eigenvalues in closed form.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                let xs = x + shift;
                let (i, j) = ((nn - 1) as usize, nn as usize);
                if q >= 0.0 {
                    let z = p + z.copysign(p);
                    wr[i] = xs + z;
                    wr[j] = if z != 0.0 { xs - w / z } else { xs + z };
                    wi[i] = 0.0;
                    wi[j] = 0.0;
                } else {
                    wr[i] = xs + p;
                    wr[j] = xs + p;
                    wi[i] = z;
                    wi[j] = -z;
                }
                nn -= 2;
                break;
            }
            if steps >= max_steps {
                return None;
            }
            if its < 2 && !hints.is_empty() {
                // Shifts from the hints nearest to the eigenvalues of the trailing 2x2 block
                // (in the shifted coordinates of the exceptional shifts): (z − σ1)(z − σ2) is
                // z² − (x + y) z + (x y − w) with x = σ1, y = σ2, w = 0 for two real shifts and
                // x = y = Re σ, w = −(Im σ)² for a conjugate pair.
                let p = 0.5 * (y - x);
                let q = p * p + w;
                let z = q.abs().sqrt();
                let (mu1, mu2) = if q >= 0.0 {
                    let zz = p + z.copysign(p);
                    let a = x + zz;
                    let b = if zz != 0.0 { x - w / zz } else { x + zz };
                    (Complex::new(a + shift, 0.0), Complex::new(b + shift, 0.0))
                } else {
                    (Complex::new(x + p + shift, z), Complex::new(x + p + shift, -z))
                };
                if let (Some(s1), Some(s2)) = (nearest(hints, mu1), nearest(hints, mu2)) {
                    if s1.im != 0.0 {
                        x = s1.re - shift;
                        y = x;
                        w = -s1.im * s1.im;
                    } else if s2.im != 0.0 {
                        x = s2.re - shift;
                        y = x;
                        w = -s2.im * s2.im;
                    } else {
                        x = s1.re - shift;
                        y = s2.re - shift;
                        w = 0.0;
                    }
                }
            } else if EXCEPTIONAL_SHIFT_AT.contains(&its) {
                // Exceptional shift.
                shift += x;
                for i in 0..=nn {
                    h[at(i, i)] -= x;
                }
                let s = h[at(nn, nn - 1)].abs() + h[at(nn - 1, nn - 2)].abs();
                x = EXCEPTIONAL_SHIFT_X * s;
                y = x;
                w = EXCEPTIONAL_SHIFT_W * s * s;
            }
            its += 1;
            steps += 1;
            // Start the bulge where two consecutive subdiagonals are small enough.
            let mut m = nn - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = h[at(m, m)];
                let r0 = x - z;
                let s0 = y - z;
                p = (r0 * s0 - w) / h[at(m + 1, m)] + h[at(m, m + 1)];
                q = h[at(m + 1, m + 1)] - z - r0 - s0;
                r = h[at(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = h[at(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (h[at(m - 1, m - 1)].abs() + z.abs() + h[at(m + 1, m + 1)].abs());
                if u <= eps * v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=nn {
                h[at(i, i - 2)] = 0.0;
                if i != m + 2 {
                    h[at(i, i - 3)] = 0.0;
                }
            }
            // Double step: chase the bulge from row m down to nn.
            let mut k = m;
            while k < nn {
                let mut scale = 1.0;
                if k != m {
                    p = h[at(k, k - 1)];
                    q = h[at(k + 1, k - 1)];
                    r = if k != nn - 1 { h[at(k + 2, k - 1)] } else { 0.0 };
                    scale = p.abs() + q.abs() + r.abs();
                    if scale != 0.0 {
                        p /= scale;
                        q /= scale;
                        r /= scale;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s != 0.0 {
                    if k == m {
                        if l != m {
                            h[at(k, k - 1)] = -h[at(k, k - 1)];
                        }
                    } else {
                        h[at(k, k - 1)] = -s * scale;
                    }
                    p += s;
                    let xk = p / s;
                    let yk = q / s;
                    let zk = r / s;
                    q /= p;
                    r /= p;
                    // Rows k, k+1 (and k+2) over columns k..=nn, as contiguous row slices.
                    let (ku, jn) = (k as usize, nn as usize);
                    let (top, rest) = h.split_at_mut((ku + 1) * n);
                    let row_k = &mut top[ku * n + ku..=ku * n + jn];
                    let (mid, low) = rest.split_at_mut(n);
                    let row_k1 = &mut mid[ku..=jn];
                    if k != nn - 1 {
                        let row_k2 = &mut low[ku..=jn];
                        for ((a, b), c) in row_k.iter_mut().zip(row_k1.iter_mut()).zip(row_k2.iter_mut()) {
                            let t = *a + q * *b + r * *c;
                            *c -= t * zk;
                            *b -= t * yk;
                            *a -= t * xk;
                        }
                    } else {
                        for (a, b) in row_k.iter_mut().zip(row_k1.iter_mut()) {
                            let t = *a + q * *b;
                            *b -= t * yk;
                            *a -= t * xk;
                        }
                    }
                    let last = nn.min(k + 3);
                    let (lu, lastu) = (l as usize, last as usize);
                    if k != nn - 1 {
                        for row in h[lu * n..(lastu + 1) * n].chunks_exact_mut(n) {
                            let e = &mut row[ku..ku + 3];
                            let t = xk * e[0] + yk * e[1] + zk * e[2];
                            e[2] -= t * r;
                            e[1] -= t * q;
                            e[0] -= t;
                        }
                    } else {
                        for row in h[lu * n..(lastu + 1) * n].chunks_exact_mut(n) {
                            let e = &mut row[ku..ku + 2];
                            let t = xk * e[0] + yk * e[1];
                            e[1] -= t * q;
                            e[0] -= t;
                        }
                    }
                }
                k += 1;
            }
        }
    }
    let ev: Vec<Complex<f64>> = (0..n).map(|i| Complex::new(wr[i], wi[i])).collect();
    if ev.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Some(ev)
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvalues_of_a_rotation_are_a_conjugate_pair() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, -2.0, 2.0, 0.0]);
        let mut ev = eigenvalues(&a).unwrap();
        ev.sort_by(|x, y| x.im.total_cmp(&y.im));
        assert!((ev[0] - Complex::new(0.0, -2.0)).norm() < 1e-14);
        assert!((ev[1] - Complex::new(0.0, 2.0)).norm() < 1e-14);
    }

    /// A finite complex entry whose modulus overflows (the `observer_gain` fuzz target's
    /// `1.8e308 − 1.5e306 i` in an SVD null space) is scaled like any other large entry: nalgebra
    /// panicked on a NaN singular value; now the SVD runs scaled, and its largest singular value
    /// (that modulus, beyond f64) is a typed error. Entries just inside the range decompose.
    #[test]
    fn an_entry_whose_modulus_overflows_is_scaled_before_the_svd() {
        let at = |z: Complex<f64>| {
            DMatrix::from_fn(3, 3, |i, j| if (i, j) == (0, 0) { z } else { Complex::new(0.0, 0.0) })
        };
        let big = Complex::new(f64::MAX, -1.4971507536783615e306);
        assert!(big.norm().is_infinite());
        assert!(matches!(svd("test", at(big), false, true), Err(Error::NonFiniteIntermediate { .. })));
        let near = Complex::new(f64::MAX / 2.0, -f64::MAX / 2.0);
        let s = svd("test", at(near), false, true).unwrap().singular_values;
        assert!((s.max() / near.norm() - 1.0).abs() < 1e-14, "{s:?}");
    }

    #[test]
    fn singular_values_are_sorted_descending() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 3.0]);
        assert_eq!(singular_values(&a).unwrap(), vec![3.0, 1.0]);
    }

    #[test]
    fn pbh_finds_a_mode_the_output_cannot_see() {
        // x2 never reaches y: the mode at -2 is unobservable, the one at -1 is not.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        assert!(pbh_sigma_min(&a, &c, Complex::new(-2.0, 0.0)).unwrap() < 1e-15);
        assert!(pbh_sigma_min(&a, &c, Complex::new(-1.0, 0.0)).unwrap() > 0.5);
    }

    /// Greedy matching of two eigenvalue lists; the largest distance.
    fn spectral_distance(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
        let mut used = vec![false; b.len()];
        let mut worst = 0.0_f64;
        for &x in a {
            let (k, d) = (0..b.len())
                .filter(|&k| !used[k])
                .map(|k| (k, (b[k] - x).norm()))
                .min_by(|p, q| p.1.total_cmp(&q.1))
                .unwrap();
            used[k] = true;
            worst = worst.max(d);
        }
        worst
    }

    #[test]
    fn eigenvalues_only_agree_with_the_schur_form_on_random_matrices() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for n in 1..=40 {
            for _ in 0..3 {
                let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
                // The iteration itself, not its fallback.
                let hm = nalgebra::linalg::Hessenberg::new(a.clone()).h();
                let mut h: Vec<f64> = (0..n * n).map(|k| hm[(k / n, k % n)]).collect();
                let fast = hessenberg_qr(&mut h, n, 30 * n, &[]).expect("converges");
                let slow = eigenvalues(&a).unwrap();
                assert_eq!(fast.len(), n);
                let scale = a.norm().max(1.0);
                assert!(spectral_distance(&fast, &slow) < 1e-9 * scale, "n = {n}");
                // Each eigenvalue makes A − λI singular, and they sum to the trace.
                for &l in &fast {
                    let m = DMatrix::from_fn(n, n, |i, j| {
                        Complex::new(a[(i, j)], 0.0) - if i == j { l } else { Complex::new(0.0, 0.0) }
                    });
                    let smin = m.singular_values().iter().copied().fold(f64::INFINITY, f64::min);
                    assert!(smin < 1e-10 * scale, "n = {n}, sigma_min {smin:e}");
                }
                let sum: Complex<f64> = fast.iter().sum();
                assert!((sum.re - a.trace()).abs() < 1e-10 * scale && sum.im.abs() < 1e-10 * scale);
            }
        }
    }

    #[test]
    fn shift_hints_change_the_steps_not_the_eigenvalues() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in [2usize, 3, 4, 7, 14, 30] {
            for trial in 0..4 {
                let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
                let exact = eigenvalues(&a).unwrap();
                let scale = a.norm().max(1.0);
                // Exact hints, slightly wrong ones, wrong ones, and a single far-away one.
                let hint_sets: Vec<Vec<Complex<f64>>> = vec![
                    exact.clone(),
                    exact.iter().map(|z| z * (1.0 + 1e-3)).collect(),
                    (0..n)
                        .map(|_| Complex::new(rng.gen_range(-2.0..2.0), rng.gen_range(-1.0..1.0)))
                        .collect(),
                    vec![Complex::new(1e6, 0.0)],
                ];
                for hints in &hint_sets {
                    let hm = nalgebra::linalg::Hessenberg::new(a.clone()).h();
                    let mut h: Vec<f64> = (0..n * n).map(|k| hm[(k / n, k % n)]).collect();
                    let got = hessenberg_qr(&mut h, n, 30 * n, hints).expect("converges");
                    assert_eq!(got.len(), n);
                    let d = spectral_distance(&got, &exact);
                    assert!(d < 1e-9 * scale, "n = {n}, trial {trial}: distance {d:e}");
                    // Conjugate pairs stay exact conjugates.
                    for z in got.iter().filter(|z| z.im != 0.0) {
                        assert!(got.contains(&z.conj()), "n = {n}: {z} without its conjugate");
                    }
                }
            }
        }
        // Requested poles of a placement as hints (a rotation block and a real pole), and a NaN hint.
        let rot = DMatrix::from_row_slice(3, 3, &[0.0, -2.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 0.5]);
        let want = [Complex::new(0.0, 2.0), Complex::new(0.0, -2.0), Complex::new(0.5, 0.0)];
        let got = eigenvalues_with_hints(&rot, &want).unwrap();
        assert!(spectral_distance(&got, &want) < 1e-14);
        let nan = [Complex::new(f64::NAN, 0.0)];
        assert!(spectral_distance(&eigenvalues_with_hints(&rot, &nan).unwrap(), &want) < 1e-14);
    }

    #[test]
    fn eigenvalues_only_on_structured_matrices() {
        let rot = DMatrix::from_row_slice(2, 2, &[0.0, -2.0, 2.0, 0.0]);
        let mut ev = eigenvalues_only(&rot).unwrap();
        ev.sort_by(|x, y| x.im.total_cmp(&y.im));
        assert!((ev[0] - Complex::new(0.0, -2.0)).norm() < 1e-14);
        assert!((ev[1] - Complex::new(0.0, 2.0)).norm() < 1e-14);
        assert_eq!(eigenvalues_only(&DMatrix::zeros(5, 5)).unwrap(), vec![Complex::new(0.0, 0.0); 5]);
        assert!(eigenvalues_only(&DMatrix::zeros(0, 0)).unwrap().is_empty());
        // Triangular: the diagonal.
        let t = DMatrix::from_fn(6, 6, |i, j| if j >= i { (i + 2 * j + 1) as f64 } else { 0.0 });
        let want: Vec<Complex<f64>> = (0..6).map(|i| Complex::new(t[(i, i)], 0.0)).collect();
        assert!(spectral_distance(&eigenvalues_only(&t).unwrap(), &want) < 1e-12 * t.norm());
        // A shifted cyclic permutation: eigenvalues 0.5 + the 8th roots of unity.
        let c = DMatrix::from_fn(8, 8, |i, j| {
            f64::from(u8::from((i + 1) % 8 == j)) + if i == j { 0.5 } else { 0.0 }
        });
        let want: Vec<Complex<f64>> =
            (0..8).map(|k| Complex::from_polar(1.0, std::f64::consts::TAU * k as f64 / 8.0) + 0.5).collect();
        assert!(spectral_distance(&eigenvalues_only(&c).unwrap(), &want) < 1e-12);
    }
}
