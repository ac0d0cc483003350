//! Lyapunov and Stein equations and the controllability/observability Gramians of stable systems.
//!
//! * continuous Lyapunov equation `A X + X Aᵀ + Q = 0`;
//! * discrete Lyapunov (Stein) equation `A X Aᵀ − X + Q = 0`.
//!
//! Both are solved by the Bartels–Stewart method: reduce `A = U T Uᵀ` to real Schur form (bounded
//! QR iteration), transform `Q`, solve the quasi-triangular equation column block by column block
//! from the last one (1x1 blocks give an `n x n` system, 2x2 blocks a coupled `2n x 2n` one), and
//! transform back. The columns are solved with a dense LU of the shifted quasi-triangular matrix,
//! which costs `O(n⁴)` overall: fine for robot models (n ≤ 50 in well under a millisecond), not
//! meant for n in the hundreds.
//!
//! Gramians (signs as in python-control's `gram`):
//! `A Wc + Wc Aᵀ + B Bᵀ = 0`, `Aᵀ Wo + Wo A + Cᵀ C = 0` (continuous) and
//! `A Wc Aᵀ − Wc + B Bᵀ = 0`, `Aᵀ Wo A − Wo + Cᵀ C = 0` (discrete). They exist only for stable `A`;
//! an unstable model gets [`Error::Unstable`].
//!
//! # References
//! * R. H. Bartels, G. W. Stewart, "Solution of the matrix equation AX + XB = C", Comm. ACM 15(9), 1972.
//! * G. Kitagawa, "An algorithm for solving the matrix equation X = F X Fᵀ + S", Int. J. Control
//!   25(5), 1977 (the Stein equation on the Schur form).

use crate::analysis::LinearSystem;
use crate::error::{Error, Result};
use crate::linalg;
use crate::model::TimeDomain;
use crate::validate;
use nalgebra::DMatrix;

/// Solves the continuous Lyapunov equation `A X + X Aᵀ + Q = 0`.
///
/// A unique solution exists iff no two eigenvalues of `A` sum to zero; this function requires the
/// stronger (and for Gramians necessary) `Re λ < 0` for all eigenvalues.
///
/// # Errors
/// Shape/finiteness errors for `A` (square) and `Q` (same size); [`Error::Unstable`] when `A` has an
/// eigenvalue with `Re λ ≥ −√eps·max(1, ‖A‖_F)` (a rounding allowance, so that an integrator
/// computed as `−1e−17` is still rejected); [`Error::NoConvergence`] from the Schur iteration;
/// [`Error::Singular`] if a block system is singular to working precision.
///
/// # Examples
/// ```
/// use luenberger::analysis::lyapunov;
/// use nalgebra::dmatrix;
/// let x = lyapunov(&dmatrix![-1.0, 0.0; 0.0, -2.0], &dmatrix![2.0, 0.0; 0.0, 4.0])?;
/// assert!((x - dmatrix![1.0, 0.0; 0.0, 1.0]).amax() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    solve(a, q, TimeDomain::Continuous)
}

/// Solves the discrete Lyapunov (Stein) equation `A X Aᵀ − X + Q = 0`; requires `|λ| < 1`.
///
/// # Errors
/// As [`lyapunov`], with [`Error::Unstable`] for an eigenvalue with `|λ| ≥ 1 − √eps·max(1, ‖A‖_F)`.
///
/// # Examples
/// ```
/// use luenberger::analysis::stein;
/// use nalgebra::dmatrix;
/// // Scalar: x = q / (1 − a²).
/// let x = stein(&dmatrix![0.5], &dmatrix![3.0])?;
/// assert!((x[(0, 0)] - 4.0).abs() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn stein(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>> {
    solve(a, q, TimeDomain::Discrete)
}

/// Controllability Gramian `Wc` of a stable model (continuous: `A Wc + Wc Aᵀ + B Bᵀ = 0`,
/// discrete: `A Wc Aᵀ − Wc + B Bᵀ = 0`).
///
/// # When to use
/// Balanced truncation, energy-to-reach estimates, and a scaling-independent measure of how well
/// the inputs excite each direction (its smallest eigenvalue).
///
/// # Errors
/// [`Error::Unstable`] for an unstable model; otherwise as [`lyapunov`].
pub fn controllability_gramian<M: LinearSystem + ?Sized>(model: &M) -> Result<DMatrix<f64>> {
    let b = model.b();
    solve(model.a(), &(b * b.transpose()), model.domain())
}

/// Observability Gramian `Wo` of a stable model (continuous: `Aᵀ Wo + Wo A + Cᵀ C = 0`, discrete:
/// `Aᵀ Wo A − Wo + Cᵀ C = 0`).
///
/// # When to use
/// How strongly each state direction shows in the output: the smallest eigenvalue of `Wo` is a
/// scale-aware observability margin for stable models.
///
/// # Errors
/// As [`controllability_gramian`].
pub fn observability_gramian<M: LinearSystem + ?Sized>(model: &M) -> Result<DMatrix<f64>> {
    let c = model.c();
    solve(&model.a().transpose(), &(c.transpose() * c), model.domain())
}

fn solve(a: &DMatrix<f64>, q: &DMatrix<f64>, domain: TimeDomain) -> Result<DMatrix<f64>> {
    let n = validate::square("A", a)?;
    validate::finite("A", a)?;
    validate::dims("Q", q, Some(n), Some(n), "same size as A")?;
    validate::finite("Q", q)?;
    let (u, t) = linalg::real_schur(a)?;
    // A computed eigenvalue at the boundary (an integrator) may land a rounding error inside it;
    // the same allowance as the observability analysis keeps it out.
    let allowance = super::observability::DEFAULT_RELATIVE_TOLERANCE
        * a.iter().map(|x| x * x).sum::<f64>().sqrt().max(1.0);
    for lambda in linalg::eigenvalues(a)? {
        if !domain.is_stable_with_margin(lambda, allowance) {
            return Err(Error::Unstable { eigenvalue: lambda, requirement: domain.requirement() });
        }
    }
    let qt = u.transpose() * q * &u;
    let y = match domain {
        TimeDomain::Continuous => quasi_triangular(&t, &qt, false)?,
        TimeDomain::Discrete => quasi_triangular(&t, &qt, true)?,
    };
    let x = &u * y * u.transpose();
    // The exact solution is symmetric when Q is; remove the rounding asymmetry.
    let sym_q = (q - q.transpose()).amax() == 0.0;
    Ok(if sym_q { (&x + x.transpose()) * 0.5 } else { x })
}

/// Solves `T Y + Y Tᵀ = −Q` (continuous) or `T Y Tᵀ − Y = −Q` (discrete) for upper
/// quasi-triangular `T`, one 1x1 or 2x2 diagonal block of columns at a time from the right.
fn quasi_triangular(t: &DMatrix<f64>, q: &DMatrix<f64>, discrete: bool) -> Result<DMatrix<f64>> {
    let n = t.nrows();
    let mut y = DMatrix::<f64>::zeros(n, n);
    let ident = DMatrix::<f64>::identity(n, n);
    let singular = |m: &DMatrix<f64>| Error::Singular {
        what: "Lyapunov block system (eigenvalues of A too close to the stability boundary)",
        rcond: crate::linalg::rcond(m),
    };
    let mut j = n;
    // Each pass consumes one or two columns, so at most n passes.
    while j > 0 {
        // Block [j0, j): a 2x2 block when the subdiagonal entry is non-zero.
        let j0 = if j >= 2 && t[(j - 1, j - 2)] != 0.0 { j - 2 } else { j - 1 };
        let size = j - j0;
        // Right-hand side: −Q[:, block] minus the contribution of the columns already solved.
        // Continuous: (Y Tᵀ)[:, c] = Σ_k Y[:, k] T[c, k]; discrete: (T Y Tᵀ)[:, c] = T Σ_k Y[:, k] T[c, k].
        let mut rhs = DMatrix::<f64>::zeros(n, size);
        for (ci, c) in (j0..j).enumerate() {
            let mut acc = nalgebra::DVector::<f64>::zeros(n);
            for k in j..n {
                let tck = t[(c, k)];
                if tck != 0.0 {
                    acc.axpy(tck, &y.column(k), 1.0);
                }
            }
            let known = if discrete { t * acc } else { acc };
            let col = -q.column(c) - known;
            rhs.set_column(ci, &col);
        }
        if size == 1 {
            let tjj = t[(j0, j0)];
            let m = if discrete { t * tjj - &ident } else { t + &ident * tjj };
            let sol = m.clone().lu().solve(&rhs).ok_or_else(|| singular(&m))?;
            y.set_column(j0, &sol.column(0));
        } else {
            // Coupled 2n system for the two columns of the block.
            let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
            for r in 0..2 {
                for c in 0..2 {
                    let trc = t[(j0 + r, j0 + c)];
                    let block = if discrete {
                        let mut b = t * trc;
                        if r == c {
                            b -= &ident;
                        }
                        b
                    } else {
                        let mut b = &ident * trc;
                        if r == c {
                            b += t;
                        }
                        b
                    };
                    m.view_mut((r * n, c * n), (n, n)).copy_from(&block);
                }
            }
            let mut stacked = nalgebra::DVector::<f64>::zeros(2 * n);
            stacked.rows_mut(0, n).copy_from(&rhs.column(0));
            stacked.rows_mut(n, n).copy_from(&rhs.column(1));
            let sol = m.clone().lu().solve(&stacked).ok_or_else(|| singular(&m))?;
            y.set_column(j0, &sol.rows(0, n));
            y.set_column(j0 + 1, &sol.rows(n, n));
        }
        j = j0;
    }
    Ok(y)
}
