//! Eigenvectors of a real non-symmetric matrix (nalgebra has none): back-substitution in the
//! complex Schur form `A = Q T Qᴴ`, as LAPACK's `trevc` does, with the divisor floored at
//! `eps · ‖T‖` so that repeated (defective) eigenvalues give nearly parallel vectors — and hence a
//! huge, honest condition number — instead of a division by zero.

use crate::error::Result;
use crate::linalg;
use nalgebra::{Complex, DMatrix};

/// Eigenvalues and unit eigenvector columns.
pub(crate) type Eigenpairs = (Vec<Complex<f64>>, DMatrix<Complex<f64>>);

/// Unit-norm eigenvectors (columns) of `a`, in the order of the Schur diagonal, with their
/// eigenvalues.
pub(crate) fn eigenvectors(a: &DMatrix<f64>) -> Result<Eigenpairs> {
    let n = a.nrows();
    let ac = a.map(|x| Complex::new(x, 0.0));
    let (q, t) = linalg::complex_schur(&ac)?;
    let tnorm = t.norm().max(f64::MIN_POSITIVE);
    let small = f64::EPSILON * tnorm;
    let mut v = DMatrix::<Complex<f64>>::zeros(n, n);
    for k in 0..n {
        let lambda = t[(k, k)];
        v[(k, k)] = Complex::new(1.0, 0.0);
        for i in (0..k).rev() {
            let mut s = Complex::new(0.0, 0.0);
            for j in i + 1..=k {
                s += t[(i, j)] * v[(j, k)];
            }
            let mut d = t[(i, i)] - lambda;
            if d.norm() < small {
                d = Complex::new(small, 0.0);
            }
            v[(i, k)] = -s / d;
        }
        // Rescale as we go would be LAPACK's guard against overflow; a column norm check suffices
        // at the sizes we handle.
    }
    let mut x = q * v;
    for mut col in x.column_iter_mut() {
        let nrm = col.norm();
        if nrm > 0.0 && nrm.is_finite() {
            col /= Complex::new(nrm, 0.0);
        }
    }
    let eig = (0..n).map(|i| t[(i, i)]).collect();
    Ok((eig, x))
}

/// κ₂ of the unit-column eigenvector matrix of `a` (∞ when it is singular to working precision).
pub(crate) fn eigenvector_condition(a: &DMatrix<f64>) -> Result<f64> {
    let (_, x) = eigenvectors(a)?;
    condition_complex(&x)
}

/// κ₂ of a complex square matrix from its singular values.
///
/// # Errors
/// [`Error::NoConvergence`] from the guarded SVD.
pub(crate) fn condition_complex(x: &DMatrix<Complex<f64>>) -> Result<f64> {
    if x.nrows() == 0 {
        return Ok(1.0);
    }
    if x.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())) {
        return Ok(f64::INFINITY);
    }
    let s = linalg::singular_values_complex(x)?;
    let smax = s.first().copied().unwrap_or(0.0);
    let smin = s.last().copied().unwrap_or(0.0);
    Ok(if smin > 0.0 { smax / smin } else { f64::INFINITY })
}

/// κ₂ of a real square matrix.
///
/// # Errors
/// [`Error::NoConvergence`] from the guarded SVD.
pub(crate) fn condition_real(x: &DMatrix<f64>) -> Result<f64> {
    if x.iter().any(|v| !v.is_finite()) {
        return Ok(f64::INFINITY);
    }
    let s = linalg::singular_values(x)?;
    Ok(match (s.first(), s.last()) {
        (Some(&hi), Some(&lo)) if lo > 0.0 && hi.is_finite() => hi / lo,
        (Some(_), Some(_)) => f64::INFINITY,
        _ => 1.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigenvectors_satisfy_the_eigen_equation() {
        let a = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 0.0, -3.0, 1.0, 1.0, 0.5, 0.0, -2.0]);
        let (eig, x) = eigenvectors(&a).unwrap();
        let ac = a.map(|v| Complex::new(v, 0.0));
        for (k, l) in eig.iter().enumerate() {
            let r = &ac * x.column(k) - x.column(k) * *l;
            assert!(r.norm() < 1e-12, "{}", r.norm());
        }
    }

    #[test]
    fn a_jordan_block_is_reported_as_ill_conditioned() {
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 1.0, 0.0, -1.0]);
        assert!(eigenvector_condition(&a).unwrap() > 1e12);
        let d = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        assert!((eigenvector_condition(&d).unwrap() - 1.0).abs() < 1e-12);
    }
}
