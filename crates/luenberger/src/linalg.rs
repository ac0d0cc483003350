//! Small dense kernels shared by the algorithms: eigenvalues with a bounded iteration, singular
//! values, the machine epsilon. Anything here is a thin, checked layer over nalgebra.

use crate::error::{Error, Result};
use nalgebra::{Complex, DMatrix, Schur};

/// Iteration bound handed to nalgebra's QR iteration. nalgebra's own `Schur::new` iterates without a
/// bound; we never do. 100 sweeps per eigenvalue is far beyond what a convergent problem needs.
pub fn schur_iteration_bound(n: usize) -> usize {
    100 * n.max(1)
}

/// Real Schur decomposition `A = Q T Qᵀ` with a bounded iteration; returns `(Q, T)`.
///
/// # Errors
/// [`Error::NoConvergence`] if the QR iteration hits its bound.
pub fn real_schur(a: &DMatrix<f64>) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let bound = schur_iteration_bound(a.nrows());
    Schur::try_new(a.clone(), f64::EPSILON, bound).map(Schur::unpack).ok_or(Error::NoConvergence {
        algorithm: "real Schur decomposition (QR iteration)",
        iterations: bound,
    })
}

/// All eigenvalues of a square real matrix, complex pairs as conjugates, in the order they appear on
/// the diagonal of the real Schur form.
///
/// # Errors
/// [`Error::NoConvergence`] if the QR iteration hits its bound.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex<f64>>> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let bound = schur_iteration_bound(a.nrows());
    let schur = Schur::try_new(a.clone(), f64::EPSILON, bound)
        .ok_or(Error::NoConvergence { algorithm: "eigenvalues (QR iteration)", iterations: bound })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// Singular values in descending order (nalgebra returns them unordered).
pub fn singular_values(a: &DMatrix<f64>) -> Vec<f64> {
    if a.nrows() == 0 || a.ncols() == 0 {
        return Vec::new();
    }
    let mut s: Vec<f64> = a.singular_values().iter().copied().collect();
    s.sort_by(|x, y| y.total_cmp(x));
    s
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
pub fn pbh_sigma_min(a: &DMatrix<f64>, c: &DMatrix<f64>, lambda: Complex<f64>) -> f64 {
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
    m.singular_values().iter().copied().fold(f64::INFINITY, f64::min)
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

    #[test]
    fn singular_values_are_sorted_descending() {
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 3.0]);
        assert_eq!(singular_values(&a), vec![3.0, 1.0]);
    }

    #[test]
    fn pbh_finds_a_mode_the_output_cannot_see() {
        // x2 never reaches y: the mode at -2 is unobservable, the one at -1 is not.
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        let c = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        assert!(pbh_sigma_min(&a, &c, Complex::new(-2.0, 0.0)) < 1e-15);
        assert!(pbh_sigma_min(&a, &c, Complex::new(-1.0, 0.0)) > 0.5);
    }
}
