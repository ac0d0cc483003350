//! Ackermann's formula `K = e_nᵀ 𝒞⁻¹ p(A)` for a single input. Exact in exact arithmetic,
//! numerically poor (the controllability matrix `𝒞` is typically very ill conditioned); kept as a
//! test oracle and for teaching. Use [`super::place`] with `Auto` for real designs.
//!
//! # References
//! J. Ackermann, "Der Entwurf linearer Regelungssysteme im Zustandsraum", Regelungstechnik 20, 1972.

use super::{expand, MethodOutcome, PoleItem};
use crate::error::{Error, Result};
use nalgebra::DMatrix;

pub(crate) fn place_ackermann(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    items: &[PoleItem],
) -> Result<MethodOutcome> {
    let n = a.nrows();
    if b.ncols() != 1 {
        return Err(Error::InvalidArgument {
            what: "method",
            value: "ackermann".to_string(),
            reason: format!("Ackermann's formula needs a single input; B has {} columns", b.ncols()),
        });
    }
    let ctrb = controllability_matrix(a, b);
    let mut en = DMatrix::zeros(n, 1);
    en[(n - 1, 0)] = 1.0;
    let w =
        ctrb.transpose().lu().solve(&en).filter(|w| w.iter().all(|v| v.is_finite())).ok_or_else(|| {
            Error::Singular { what: "controllability matrix", rcond: crate::linalg::rcond(&ctrb) }
        })?;
    let gain = w.transpose() * characteristic_matrix(a, items);
    let _ = expand(items);
    Ok(MethodOutcome {
        gain,
        eigenvector_condition: None,
        iterations: 0,
        warnings: Vec::new(),
        kept: Vec::new(),
    })
}

/// `[b, A b, …, Aⁿ⁻¹ b]`.
pub(crate) fn controllability_matrix(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let mut c = DMatrix::zeros(n, n);
    let mut v = b.column(0).into_owned();
    for k in 0..n {
        c.set_column(k, &v);
        v = a * v;
    }
    c
}

/// `p(A) = Π (A − λ I)` over the poles, conjugate pairs as the real quadratic `A² − 2 Re λ A + |λ|² I`.
pub(crate) fn characteristic_matrix(a: &DMatrix<f64>, items: &[PoleItem]) -> DMatrix<f64> {
    let n = a.nrows();
    let id = DMatrix::<f64>::identity(n, n);
    let mut p = id.clone();
    for it in items {
        match *it {
            PoleItem::Real(x) => p = &p * (a - &id * x),
            PoleItem::Pair(c) => p = &p * (a * a - a * (2.0 * c.re) + &id * c.norm_sqr()),
        }
    }
    p
}
