//! Robust pole placement by eigenstructure assignment (Kautsky–Nichols–Van Dooren method 0 for
//! real poles, an exact Tits–Yang style update for complex-conjugate pairs).
//!
//! The closed loop `A − B K = X Λ X⁻¹` has eigenvector `x_j` in the admissible subspace
//! `S_j = { x : U₁ᵀ (A − λ_j I) x = 0 }` (U₁ spans the orthogonal complement of range(B)). Any
//! invertible `X` with columns in the `S_j` gives a gain; the freedom is used to make `X` well
//! conditioned. With unit columns, `κ₂(X)` is small when `|det X|` is large (Hadamard), so every
//! update replaces one eigenvector — or a conjugate pair — by the admissible unit vector that
//! maximizes `|det X|` with the other columns fixed. Each update can only increase `|det X|`,
//! so the iteration is monotone; it stops when a full sweep gains less than the relative
//! tolerance, or at the sweep bound (reported).
//!
//! Implementation notes (why it is fast):
//! * `U₁ᵀ A U₁` is reduced once to Hessenberg form `H`; each `S_j` then comes from a Hessenberg
//!   solve `(H − λ_j I) W = −F` (O(n² r)) and a thin QR, instead of an SVD per pole. A pole where
//!   that solve is singular (an uncontrollable mode, or a zero of the subsystem) falls back to an
//!   SVD null space.
//! * The row of `X⁻¹` orthogonal to the other columns is maintained by Sherman–Morrison (rank 1,
//!   real pole) and Woodbury (rank 2, pair) updates, O(n²) per update, with `X⁻¹` recomputed by LU
//!   once per sweep to stop drift.
//! * For a pair `x, x̄` the determinant ratio is the Hermitian form
//!   `cᴴ (p̄ pᵀ − q̄ qᵀ) c` of the basis coordinates `c` (`pᵀ = r_j S`, `qᵀ = r̄_j S`, `r_j` row j of
//!   `X⁻¹`): its extreme eigenvector, from a 2x2 problem, is the exact maximizer.
//!
//! The gain is computed without forming `X⁻¹`: with the real eigenvector basis `X_r` and real
//! block-diagonal `Λ_r`, `K X_r = V_r Σ_r⁻¹ U_rᵀ (A X_r − X_r Λ_r)` is solved by LU.
//!
//! `κ₂(X)` in the report is that of this constructed eigenvector matrix with unit complex columns
//! (computed exactly from `X_r` by an SVD: `κ(X) = κ(X_r D)` with `D = √2` on pair columns).
//!
//! # References
//! * J. Kautsky, N. K. Nichols, P. Van Dooren, Int. J. Control 41(5), 1985 (method 0).
//! * A. L. Tits, Y. Yang, IEEE TAC 41(10), 1996 (|det X| maximization, complex pairs).

// Guards are written `!(x > t)` on purpose: a NaN must take the rejecting branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::eigenvectors::condition_real;
use super::{InputBasis, MethodOutcome, PlaceOptions, PoleItem};
use crate::error::{Error, Result};
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

const ZERO: C64 = Complex { re: 0.0, im: 0.0 };
const ONE: C64 = Complex { re: 1.0, im: 0.0 };

/// Robust placement; `basis` describes range(B). See the module docs.
pub(crate) fn place_robust(
    a: &DMatrix<f64>,
    basis: &InputBasis,
    items: &[PoleItem],
    options: &PlaceOptions,
) -> Result<MethodOutcome> {
    let n = a.nrows();
    let r = basis.rank;
    if r == 0 {
        // Nothing can move; the report and the controllability check judge the request.
        return Ok(MethodOutcome {
            gain: DMatrix::zeros(basis.v_sinv.nrows(), n),
            eigenvector_condition: None,
            iterations: 0,
            warnings: vec!["B is zero to working precision: the gain is zero".to_string()],
            kept: Vec::new(),
        });
    }
    let lambda_r = real_block_diagonal(items, n);
    if r == n {
        // Any eigenvector matrix is admissible: X = I (κ = 1), A − B K = Λ_r.
        let gain = basis.gain_for(a, &lambda_r);
        return Ok(MethodOutcome {
            gain,
            eigenvector_condition: Some(1.0),
            iterations: 0,
            warnings: Vec::new(),
            kept: Vec::new(),
        });
    }

    // Coordinates T = [U1 Qh, U_r]: the leading (n−r) block of Tᵀ A T is Hessenberg.
    let nc = n - r;
    let u1 = basis.w.columns(r, nc).into_owned();
    let a11 = u1.transpose() * a * &u1;
    let (qh, h) = nalgebra::linalg::Hessenberg::new(a11).unpack();
    let t1 = &u1 * &qh;
    let f = t1.transpose() * a * &basis.u_r;
    let mut t = DMatrix::zeros(n, n);
    t.columns_mut(0, nc).copy_from(&t1);
    t.columns_mut(nc, r).copy_from(&basis.u_r);

    // Admissible subspaces, one per item (conjugates share the conjugate basis).
    let mut bases: Vec<DMatrix<C64>> = Vec::with_capacity(items.len());
    for (i, it) in items.iter().enumerate() {
        let lambda = match *it {
            PoleItem::Real(x) => C64::new(x, 0.0),
            PoleItem::Pair(c) => c,
        };
        if let Some(j) = (0..i).find(|&j| items[j] == *it) {
            let s = bases[j].clone();
            bases.push(s);
            continue;
        }
        let mut s = admissible_basis(&h, &f, lambda)?;
        if matches!(it, PoleItem::Real(_)) {
            // Real λ gives a real subspace; drop rounding noise so x stays real.
            s.apply(|z| z.im = 0.0);
        }
        bases.push(s);
    }

    // Column layout of X.
    let mut cols: Vec<(usize, bool)> = Vec::with_capacity(n); // (item, first of a pair)
    for (i, it) in items.iter().enumerate() {
        match it {
            PoleItem::Real(_) => cols.push((i, false)),
            PoleItem::Pair(_) => {
                cols.push((i, true));
                cols.push((i, false));
            }
        }
    }

    let mut x = initial_vectors(items, &bases, n, 0);
    let mut xinv = x.clone().lu().try_inverse();
    let mut attempt = 1;
    while xinv.is_none() || !all_finite(xinv.as_ref()) {
        if attempt > 4 {
            return Err(Error::Singular { what: "initial eigenvector matrix X", rcond: 0.0 });
        }
        x = initial_vectors(items, &bases, n, attempt);
        xinv = x.clone().lu().try_inverse();
        attempt += 1;
    }
    let mut xinv = xinv.unwrap_or_else(|| DMatrix::identity(n, n));

    let free = bases.iter().any(|s| s.ncols() > 1);
    let mut iterations = 0;
    let mut converged = !free;
    let mut warnings = Vec::new();
    if free {
        for _sweep in 0..options.max_iterations {
            iterations += 1;
            let mut log_gain = 0.0;
            let mut j = 0;
            while j < n {
                let (item, _) = cols[j];
                let s = &bases[item];
                match items[item] {
                    PoleItem::Real(_) => {
                        log_gain += update_real(&mut x, &mut xinv, s, j);
                        j += 1;
                    }
                    PoleItem::Pair(_) => {
                        log_gain += update_pair(&mut x, &mut xinv, s, j);
                        j += 2;
                    }
                }
            }
            // Refresh X⁻¹ so rounding in the rank-one updates cannot accumulate.
            match x.clone().lu().try_inverse() {
                Some(inv) if all_finite(Some(&inv)) => xinv = inv,
                _ => return Err(Error::Singular { what: "eigenvector matrix X", rcond: 0.0 }),
            }
            if log_gain.exp_m1() < options.relative_tolerance {
                converged = true;
                break;
            }
        }
    }
    if !converged {
        warnings.push(format!(
            "robust iteration not converged within {} sweeps (relative tolerance {:.1e})",
            options.max_iterations, options.relative_tolerance
        ));
    }

    // Back to original coordinates; real basis and block-diagonal Λ_r.
    let xo = t.map(|v| C64::new(v, 0.0)) * &x;
    let mut xr = DMatrix::zeros(n, n);
    let mut scaled = DMatrix::zeros(n, n);
    let mut j = 0;
    while j < n {
        let (item, _) = cols[j];
        match items[item] {
            PoleItem::Real(_) => {
                for i in 0..n {
                    xr[(i, j)] = xo[(i, j)].re;
                    scaled[(i, j)] = xo[(i, j)].re;
                }
                j += 1;
            }
            PoleItem::Pair(_) => {
                for i in 0..n {
                    xr[(i, j)] = xo[(i, j)].re;
                    xr[(i, j + 1)] = xo[(i, j)].im;
                    scaled[(i, j)] = std::f64::consts::SQRT_2 * xo[(i, j)].re;
                    scaled[(i, j + 1)] = std::f64::consts::SQRT_2 * xo[(i, j)].im;
                }
                j += 2;
            }
        }
    }
    let rhs = &basis.v_sinv * (basis.u_r.transpose() * (a * &xr - &xr * &lambda_r));
    let kt = xr
        .transpose()
        .lu()
        .solve(&rhs.transpose())
        .ok_or(Error::Singular { what: "eigenvector matrix X", rcond: 0.0 })?;
    if kt.iter().any(|v| !v.is_finite()) {
        return Err(Error::Singular { what: "eigenvector matrix X", rcond: 0.0 });
    }
    let kappa = condition_real(&scaled);
    Ok(MethodOutcome {
        gain: kt.transpose(),
        eigenvector_condition: Some(kappa),
        iterations,
        warnings,
        kept: Vec::new(),
    })
}

fn all_finite(m: Option<&DMatrix<C64>>) -> bool {
    m.is_some_and(|m| m.iter().all(|z| z.re.is_finite() && z.im.is_finite()))
}

/// Real block-diagonal matrix with the requested spectrum: `λ` for a real pole,
/// `[[a, b], [−b, a]]` for `a ± i b`.
pub(crate) fn real_block_diagonal(items: &[PoleItem], n: usize) -> DMatrix<f64> {
    let mut l = DMatrix::zeros(n, n);
    let mut j = 0;
    for it in items {
        match *it {
            PoleItem::Real(x) => {
                l[(j, j)] = x;
                j += 1;
            }
            PoleItem::Pair(c) => {
                l[(j, j)] = c.re;
                l[(j + 1, j + 1)] = c.re;
                l[(j, j + 1)] = c.im;
                l[(j + 1, j)] = -c.im;
                j += 2;
            }
        }
    }
    l
}

/// Orthonormal basis (n x d, d ≥ r) of `{ z : [H − λI, F] z = 0 }` in the Hessenberg coordinates.
fn admissible_basis(h: &DMatrix<f64>, f: &DMatrix<f64>, lambda: C64) -> Result<DMatrix<C64>> {
    let nc = h.nrows();
    let r = f.ncols();
    let n = nc + r;
    let rhs = f.map(|v| C64::new(-v, 0.0));
    let spanning = match hessenberg_solve(h, lambda, rhs) {
        Some(w) => {
            let mut m = DMatrix::zeros(n, r);
            m.rows_mut(0, nc).copy_from(&w);
            for k in 0..r {
                m[(nc + k, k)] = ONE;
            }
            m
        }
        None => null_space_svd(h, f, lambda)?,
    };
    Ok(spanning.qr().q())
}

/// Solves `(H − λI) W = R` for upper Hessenberg `H` by Gaussian elimination with partial pivoting
/// (O(n²) factorization). `None` when a pivot is negligible against `‖H − λI‖`.
fn hessenberg_solve(h: &DMatrix<f64>, lambda: C64, mut rhs: DMatrix<C64>) -> Option<DMatrix<C64>> {
    let n = h.nrows();
    let mut m = h.map(|v| C64::new(v, 0.0));
    let mut scale = 0.0_f64;
    for i in 0..n {
        m[(i, i)] -= lambda;
    }
    for z in m.iter() {
        scale = scale.max(z.norm());
    }
    let tiny = (n as f64) * f64::EPSILON * scale.max(f64::MIN_POSITIVE) * 4.0;
    let nr = rhs.ncols();
    for k in 0..n.saturating_sub(1) {
        if m[(k + 1, k)].norm() > m[(k, k)].norm() {
            m.swap_rows(k, k + 1);
            rhs.swap_rows(k, k + 1);
        }
        let piv = m[(k, k)];
        if piv.norm() <= tiny {
            return None;
        }
        let l = m[(k + 1, k)] / piv;
        if l != ZERO {
            for j in k..n {
                let v = m[(k, j)];
                m[(k + 1, j)] -= l * v;
            }
            for j in 0..nr {
                let v = rhs[(k, j)];
                rhs[(k + 1, j)] -= l * v;
            }
        }
    }
    if n > 0 && m[(n - 1, n - 1)].norm() <= tiny {
        return None;
    }
    for j in 0..nr {
        for i in (0..n).rev() {
            let mut s = rhs[(i, j)];
            for k in i + 1..n {
                s -= m[(i, k)] * rhs[(k, j)];
            }
            rhs[(i, j)] = s / m[(i, i)];
        }
    }
    if rhs.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        Some(rhs)
    } else {
        None
    }
}

/// Null space of `[H − λI, F]` by an SVD of the zero-padded square matrix: the right singular
/// vectors of the r smallest singular values, plus any further ones that are negligible.
fn null_space_svd(h: &DMatrix<f64>, f: &DMatrix<f64>, lambda: C64) -> Result<DMatrix<C64>> {
    let nc = h.nrows();
    let r = f.ncols();
    let n = nc + r;
    let mut m = DMatrix::<C64>::zeros(n, n);
    for i in 0..nc {
        for j in 0..nc {
            m[(i, j)] = C64::new(h[(i, j)], 0.0);
        }
        m[(i, i)] -= lambda;
        for j in 0..r {
            m[(i, nc + j)] = C64::new(f[(i, j)], 0.0);
        }
    }
    let bound = 100 * n.max(1);
    let svd = nalgebra::SVD::try_new(m, false, true, f64::EPSILON, bound)
        .ok_or(Error::NoConvergence { algorithm: "SVD null space", iterations: bound })?;
    let vt = svd.v_t.ok_or(Error::NoConvergence { algorithm: "SVD null space", iterations: bound })?;
    let s = svd.singular_values;
    let smax = s.iter().copied().fold(0.0, f64::max);
    let tol = (n as f64) * f64::EPSILON * smax.max(f64::MIN_POSITIVE) * 10.0;
    // Sorted descending: the last r rows of Vᴴ are always in; earlier ones if negligible.
    let mut first = n - r;
    while first > 0 && s[first - 1] <= tol {
        first -= 1;
    }
    let d = n - first;
    Ok(DMatrix::from_fn(n, d, |i, k| vt[(first + k, i)].conj()))
}

/// Starting eigenvectors: the normalized sum of the basis vectors for the first occurrence of a
/// pole, basis vector k for its k-th repetition; `attempt > 0` mixes in fixed pseudo-random
/// weights in case the plain start is singular.
fn initial_vectors(items: &[PoleItem], bases: &[DMatrix<C64>], n: usize, attempt: usize) -> DMatrix<C64> {
    let mut x = DMatrix::zeros(n, n);
    let mut j = 0;
    let mut state: u64 = 0x2545F4914F6CDD1D ^ (attempt as u64);
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 * (1.0 / (1u64 << 53) as f64) - 0.5
    };
    for (i, it) in items.iter().enumerate() {
        let s = &bases[i];
        let occurrence = (0..i).filter(|&k| items[k] == *it).count();
        let d = s.ncols();
        let mut v = DVector::<C64>::zeros(n);
        if attempt == 0 {
            if occurrence == 0 {
                for k in 0..d {
                    v += s.column(k);
                }
            } else {
                v += s.column(occurrence % d);
            }
        } else {
            for k in 0..d {
                let w = next() + if k == occurrence % d { 1.0 } else { 0.0 };
                v += s.column(k) * C64::new(w, 0.0);
            }
        }
        let nrm = v.norm();
        if nrm > 0.0 {
            v /= C64::new(nrm, 0.0);
        }
        match it {
            PoleItem::Real(_) => {
                x.set_column(j, &v.map(|z| C64::new(z.re, 0.0)));
                j += 1;
            }
            PoleItem::Pair(_) => {
                x.set_column(j, &v);
                x.set_column(j + 1, &v.map(|z| z.conj()));
                j += 2;
            }
        }
    }
    x
}

/// KNV0 step for a real pole at column j; returns `ln` of the determinant gain.
fn update_real(x: &mut DMatrix<C64>, xinv: &mut DMatrix<C64>, s: &DMatrix<C64>, j: usize) -> f64 {
    let n = x.nrows();
    // y ⟂ all other columns: the conjugated row j of X⁻¹.
    let y: DVector<C64> = DVector::from_fn(n, |i, _| xinv[(j, i)].conj());
    let c = s.ad_mul(&y);
    let cn = c.norm();
    if !(cn > 1e-300) {
        return 0.0;
    }
    let mut xn = s * c;
    xn.apply(|z| z.im = 0.0);
    let nrm = xn.norm();
    if !(nrm > 0.0) {
        return 0.0;
    }
    xn /= C64::new(nrm, 0.0);
    let d = &xn - x.column(j);
    let u = &*xinv * &d;
    let denom = ONE + u[j];
    if !(denom.norm() > 1e-12) || !(denom.norm() >= 1.0 - 1e-12) {
        return 0.0;
    }
    let row: DVector<C64> = DVector::from_fn(n, |i, _| xinv[(j, i)]);
    xinv.ger(-ONE / denom, &u, &row, ONE);
    x.set_column(j, &xn);
    denom.norm().ln()
}

/// Exact |det X| maximizer for the pair at columns j, j+1 (`x`, `x̄`); returns `ln` of the gain.
fn update_pair(x: &mut DMatrix<C64>, xinv: &mut DMatrix<C64>, s: &DMatrix<C64>, j: usize) -> f64 {
    let n = x.nrows();
    let d = s.ncols();
    // pᵀ = r_j S, qᵀ = r̄_j S; the gain is cᴴ (P Pᴴ − Q Qᴴ) c with P = p̄, Q = q̄.
    let mut p = DVector::<C64>::zeros(d);
    let mut q = DVector::<C64>::zeros(d);
    for a in 0..d {
        let mut sp = ZERO;
        let mut sq = ZERO;
        for i in 0..n {
            let ri = xinv[(j, i)];
            let sia = s[(i, a)];
            sp += ri * sia;
            sq += ri.conj() * sia;
        }
        p[a] = sp.conj();
        q[a] = sq.conj();
    }
    let pn = p.norm();
    if !(pn > 1e-300) {
        return 0.0;
    }
    let e1 = &p / C64::new(pn, 0.0);
    let proj = e1.dotc(&q);
    let q_perp = &q - &e1 * proj;
    let qpn = q_perp.norm();
    // Coordinates of P and Q in the orthonormal pair (e1, e2).
    let (c, gain) = if qpn <= 1e-14 * q.norm().max(pn) {
        let g = pn * pn - proj.norm_sqr();
        (e1.clone(), g)
    } else {
        let e2 = &q_perp / C64::new(qpn, 0.0);
        let p_co = [C64::new(pn, 0.0), ZERO];
        let q_co = [proj, C64::new(qpn, 0.0)];
        let h = |a: usize, b: usize| p_co[a] * p_co[b].conj() - q_co[a] * q_co[b].conj();
        let h11 = h(0, 0).re;
        let h22 = h(1, 1).re;
        let h12 = h(0, 1);
        let mean = 0.5 * (h11 + h22);
        let rad = (0.25 * (h11 - h22).powi(2) + h12.norm_sqr()).sqrt();
        let mu = if (mean + rad).abs() >= (mean - rad).abs() { mean + rad } else { mean - rad };
        let v1 = [h12, C64::new(mu - h11, 0.0)];
        let v2 = [C64::new(mu - h22, 0.0), h12.conj()];
        let n1 = (v1[0].norm_sqr() + v1[1].norm_sqr()).sqrt();
        let n2 = (v2[0].norm_sqr() + v2[1].norm_sqr()).sqrt();
        let (v, nv) = if n1 >= n2 { (v1, n1) } else { (v2, n2) };
        if !(nv > 0.0) {
            (e1.clone(), h11)
        } else {
            let c = &e1 * (v[0] / nv) + &e2 * (v[1] / nv);
            (c, mu)
        }
    };
    if !(gain.abs() >= 1.0 - 1e-12) || !gain.is_finite() {
        return 0.0;
    }
    let mut xn = s * c;
    let nrm = xn.norm();
    if !(nrm > 0.0) {
        return 0.0;
    }
    xn /= C64::new(nrm, 0.0);
    let xc = xn.map(|z| z.conj());
    // Woodbury update for the two changed columns.
    let mut dm = DMatrix::<C64>::zeros(n, 2);
    dm.set_column(0, &(&xn - x.column(j)));
    dm.set_column(1, &(&xc - x.column(j + 1)));
    let u = &*xinv * &dm;
    let c11 = ONE + u[(j, 0)];
    let c12 = u[(j, 1)];
    let c21 = u[(j + 1, 0)];
    let c22 = ONE + u[(j + 1, 1)];
    let det = c11 * c22 - c12 * c21;
    if !(det.norm() > 1e-12) {
        return 0.0;
    }
    let inv = [[c22 / det, -c12 / det], [-c21 / det, c11 / det]];
    let rj: DVector<C64> = DVector::from_fn(n, |i, _| xinv[(j, i)]);
    let rk: DVector<C64> = DVector::from_fn(n, |i, _| xinv[(j + 1, i)]);
    // X⁻¹ −= U C⁻¹ [r_j; r_k]
    let w0 = u.column(0) * inv[0][0] + u.column(1) * inv[1][0];
    let w1 = u.column(0) * inv[0][1] + u.column(1) * inv[1][1];
    xinv.ger(-ONE, &w0, &rj, ONE);
    xinv.ger(-ONE, &w1, &rk, ONE);
    x.set_column(j, &xn);
    x.set_column(j + 1, &xc);
    det.norm().ln()
}
