//! Requested pole sets: validation into real poles and conjugate pairs, multiplicities,
//! formatting.

use crate::error::{Error, Result};
use crate::validate;
use nalgebra::Complex;

/// A requested pole after validation: a real pole or the upper member of a conjugate pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum PoleItem {
    /// A real pole.
    Real(f64),
    /// `λ` with `Im λ > 0`; its conjugate is implied.
    Pair(Complex<f64>),
}

impl PoleItem {
    fn value(self) -> Complex<f64> {
        match self {
            PoleItem::Real(r) => Complex::new(r, 0.0),
            PoleItem::Pair(c) => c,
        }
    }
}

/// Imaginary parts at most this times `max(1, |p|)` are rounding noise: the pole is real.
const REAL_SNAP: f64 = 8.0 * f64::EPSILON;
/// A conjugate partner may differ from the exact conjugate by this times `max(1, |p|)`.
const PAIR_TOLERANCE: f64 = 1e-12;

/// Validates a pole list (finite, conjugate pairs complete) and groups it into [`PoleItem`]s.
pub(crate) fn canonical_poles(poles: &[Complex<f64>]) -> Result<Vec<PoleItem>> {
    validate::finite_poles(poles)?;
    let mut items = Vec::with_capacity(poles.len());
    let mut lower: Vec<(Complex<f64>, bool)> = Vec::new();
    let mut upper: Vec<Complex<f64>> = Vec::new();
    for &p in poles {
        if p.im.abs() <= REAL_SNAP * p.norm().max(1.0) {
            items.push(PoleItem::Real(p.re));
        } else if p.im > 0.0 {
            upper.push(p);
        } else {
            lower.push((p, false));
        }
    }
    for p in upper {
        let tol = PAIR_TOLERANCE * p.norm().max(1.0);
        let partner = lower
            .iter_mut()
            .filter(|(q, used)| !*used && (q.conj() - p).norm() <= tol)
            .min_by(|(a, _), (b, _)| (a.conj() - p).norm().total_cmp(&(b.conj() - p).norm()));
        match partner {
            Some(entry) => {
                entry.1 = true;
                // Average the pair so the implied conjugate is exact.
                let q = entry.0.conj();
                items.push(PoleItem::Pair(Complex::new(0.5 * (p.re + q.re), 0.5 * (p.im + q.im))));
            }
            None => return Err(Error::UnpairedComplexPole { pole: p }),
        }
    }
    if let Some((p, _)) = lower.iter().find(|(_, used)| !*used) {
        return Err(Error::UnpairedComplexPole { pole: *p });
    }
    Ok(items)
}

/// The largest multiplicity of any pole in the list, with that pole.
pub(crate) fn max_multiplicity(items: &[PoleItem], tol: f64) -> (Complex<f64>, usize) {
    let mut best = (Complex::new(0.0, 0.0), 0);
    for a in items {
        let va = a.value();
        // |b − a| ≤ tol · max(1, |a|), compared squared (no hypot per pair).
        let bound = tol * tol * va.norm_sqr().max(1.0);
        let count = items.iter().filter(|b| (b.value() - va).norm_sqr() <= bound).count();
        if count > best.1 {
            best = (va, count);
        }
    }
    best
}

/// Expands items into the full pole list (pairs as `λ, λ̄`).
pub(crate) fn expand(items: &[PoleItem]) -> Vec<Complex<f64>> {
    let mut out = Vec::new();
    for it in items {
        match *it {
            PoleItem::Real(r) => out.push(Complex::new(r, 0.0)),
            PoleItem::Pair(c) => {
                out.push(c);
                out.push(c.conj());
            }
        }
    }
    out
}

pub(crate) fn format_poles(p: &[Complex<f64>]) -> String {
    p.iter().map(|z| format_pole(*z)).collect::<Vec<_>>().join(", ")
}

pub(crate) fn format_pole(z: Complex<f64>) -> String {
    if z.im == 0.0 {
        format!("{}", z.re)
    } else if z.im > 0.0 {
        format!("{}+{}j", z.re, z.im)
    } else {
        format!("{}-{}j", z.re, -z.im)
    }
}
