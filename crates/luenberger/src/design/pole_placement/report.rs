//! The placement report: achieved poles, relative pole errors, κ(X) and the typed status.

use super::dispatch::MethodOutcome;
use super::poles::{canonical_poles, max_multiplicity};
use super::{PlaceOptions, PlacementStatus, PlacementWarning};
use crate::design::{PlacementMethod, PlacementReport};
use crate::error::{Error, Result};
use crate::linalg;
use crate::linalg::{assignment, eigenvectors};
use nalgebra::{Complex, DMatrix};

pub(super) struct Meta {
    eigenvector_condition: Option<f64>,
    iterations: usize,
    warnings: Vec<PlacementWarning>,
    kept: Vec<Complex<f64>>,
}

impl MethodOutcome {
    pub(super) fn clone_meta(&self) -> Meta {
        Meta {
            eigenvector_condition: self.eigenvector_condition,
            iterations: self.iterations,
            warnings: self.warnings.clone(),
            kept: self.kept.clone(),
        }
    }
}

#[allow(clippy::too_many_arguments)]
pub(super) fn build_report(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    rank: usize,
    poles: &[Complex<f64>],
    method: PlacementMethod,
    meta: Meta,
    k: &DMatrix<f64>,
    options: &PlaceOptions,
) -> Result<PlacementReport> {
    let a_cl = a - b * k;
    // Kept eigenvalues join the targets so that the matching sees the whole spectrum.
    let mut targets: Vec<Complex<f64>> = poles.to_vec();
    targets.extend(meta.kept.iter().copied());
    // Computed from the returned closed loop (never copied from the construction); the targets
    // only serve as QR shifts, which changes the steps taken, not what they converge to.
    let eig = linalg::eigenvalues_with_hints(&a_cl, &targets)?;
    let order = assignment::match_poles(&targets, &eig);
    let achieved: Vec<Complex<f64>> = (0..poles.len()).map(|i| eig[order[i]]).collect();
    let max_err = pole_error(poles, &achieved, options.multiplicity_tolerance);
    let kappa = match meta.eigenvector_condition {
        Some(k) => k,
        None => eigenvectors::eigenvector_condition(&a_cl)?,
    };
    let mut warnings = meta.warnings;
    if !meta.kept.is_empty() && poles.len() < a.nrows() {
        warnings.push(PlacementWarning::PartialPlacement { kept: meta.kept.clone() });
    }
    if max_err > options.pole_tolerance {
        warnings.push(PlacementWarning::PoleError { error: max_err, tolerance: options.pole_tolerance });
    }
    let (pole, mult) = max_multiplicity(&canonical_poles(poles)?, options.multiplicity_tolerance);
    if mult > rank && !(kappa <= options.condition_warning) {
        // Unavoidable: m independent inputs give at most m independent eigenvectors per pole.
        warnings.push(PlacementWarning::Defective { pole, multiplicity: mult, rank, condition: kappa });
    } else if !(kappa <= options.condition_warning) {
        warnings.push(PlacementWarning::IllConditioned {
            condition: kappa,
            threshold: options.condition_warning,
        });
    }
    // A gain whose norm is beyond f64 is no usable answer (issue 15, the `observer_gain` fuzz
    // target); below that, the norm is computed without overflowing on the way.
    let gain_norm = linalg::frobenius(k.iter());
    if !gain_norm.is_finite() {
        return Err(Error::Overflow { what: "the gain (its norm is beyond the range of f64)" });
    }
    Ok(PlacementReport {
        requested: poles.to_vec(),
        achieved,
        max_relative_pole_error: max_err,
        eigenvector_condition: kappa,
        gain_norm,
        iterations: meta.iterations,
        method,
        status: PlacementStatus::from_warnings(&warnings),
        warnings,
    })
}

/// The report's pole error. A requested pole that occurs once: `|μ − λ| / max(1, |λ|)` against
/// its matched eigenvalue μ. A cluster of k requested poles that coincide within the
/// multiplicity tolerance: the eigenvalues of a (possibly defective) k-fold cluster are only
/// determined to about `eps^(1/k)`, but their symmetric functions are well conditioned, so the
/// error is that of the coefficients of the cluster's monic polynomial,
/// `max_j |c_j(μ) − c_j(λ)| / (C(k, j) · max(1, |λ̄|)^j)`, with `∏ (z − λ_i) = Σ c_j z^(k−j)`
/// (λ̄ the cluster mean, C the binomial coefficient); for k = 1 it is the single-pole error.
pub(crate) fn pole_error(requested: &[Complex<f64>], achieved: &[Complex<f64>], tol: f64) -> f64 {
    let mut used = vec![false; requested.len()];
    let mut worst = 0.0_f64;
    for i in 0..requested.len() {
        if used[i] {
            continue;
        }
        let p = requested[i];
        let members: Vec<usize> = (i..requested.len())
            .filter(|&j| !used[j] && (requested[j] - p).norm() <= tol * p.norm().max(1.0))
            .collect();
        for &j in &members {
            used[j] = true;
        }
        let err = if members.len() == 1 {
            (achieved[i] - p).norm() / p.norm().max(1.0)
        } else {
            let req: Vec<Complex<f64>> = members.iter().map(|&j| requested[j]).collect();
            let ach: Vec<Complex<f64>> = members.iter().map(|&j| achieved[j]).collect();
            let k = req.len();
            let mean = req.iter().sum::<Complex<f64>>() / k as f64;
            let s = mean.norm().max(1.0);
            let (cr, ca) = (monic_coefficients(&req), monic_coefficients(&ach));
            let mut e = 0.0_f64;
            let mut binom = 1.0;
            for j in 1..=k {
                binom = binom * (k + 1 - j) as f64 / j as f64;
                e = e.max((cr[j] - ca[j]).norm() / (binom * s.powi(j as i32)));
            }
            e
        };
        worst = worst.max(if err.is_nan() { f64::INFINITY } else { err });
    }
    worst
}

/// Coefficients `c_0 = 1, c_1, …, c_k` of `∏ (z − r_i) = Σ c_j z^(k−j)`.
fn monic_coefficients(roots: &[Complex<f64>]) -> Vec<Complex<f64>> {
    let mut c = vec![Complex::new(0.0, 0.0); roots.len() + 1];
    c[0] = Complex::new(1.0, 0.0);
    for (i, r) in roots.iter().enumerate() {
        for j in (1..=i + 1).rev() {
            let prev = c[j - 1];
            c[j] -= r * prev;
        }
    }
    c
}
