//! The options of [`place`](super::place)(super::place): method, tolerances, sweeps, partial placement.

use crate::design::PlacementMethod;
use crate::error::{Error, Result};
use crate::model::TimeDomain;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// Partial placement (Schur method only, as SLICOT SB01BD): eigenvalues of `A` inside the region
/// `Re λ < alpha` (continuous) or `|λ| < alpha` (discrete) are left where they are; the poles given
/// to [`place`](super::place) replace the others, so their number must equal the number of eigenvalues outside.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PartialPlacement {
    /// Domain of `alpha`.
    pub domain: TimeDomain,
    /// The stability threshold.
    pub alpha: f64,
}

impl PartialPlacement {
    /// True when the eigenvalue is kept (lies inside the threshold region).
    pub fn keeps(&self, lambda: Complex<f64>) -> bool {
        match self.domain {
            TimeDomain::Continuous => lambda.re < self.alpha,
            TimeDomain::Discrete => lambda.norm() < self.alpha,
        }
    }
}

/// Options of [`place`](super::place). Every tolerance is relative, explicit and reported where it matters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PlaceOptions {
    /// The algorithm; `Auto` picks as described in the module docs.
    pub method: PlacementMethod,
    /// Bound on the sweeps of the Robust iteration (each sweep updates every eigenvector once).
    /// Hitting it is reported as a warning, not an error.
    pub max_iterations: usize,
    /// The Robust iteration stops when a sweep increases `|det X|` by less than this fraction, or
    /// when the best Frobenius condition number `κ_F(X)` has not improved by more than this
    /// fraction in 4 consecutive sweeps (see [`robust`](super::robust)). The default 1e-3 is scipy's YT `rtol`.
    pub relative_tolerance: f64,
    /// Singular values of B at or below this are treated as zero when forming the basis of
    /// range(B). `None`: `max(n, m) · eps · σ_max(B)`.
    pub rank_tolerance: Option<f64>,
    /// A mode λ of A counts as uncontrollable when `σ_min([A − λI, B]) ≤ tol · ‖[A, B]‖_F`.
    pub controllability_tolerance: f64,
    /// Two requested poles count as the same pole (for multiplicity) when they differ by at most
    /// this times `max(1, |p|)`; also the matching tolerance between an uncontrollable mode and a
    /// requested pole.
    pub multiplicity_tolerance: f64,
    /// A placed pole farther than this (relative, `|Δ| / max(1, |p|)`) from its request is warned.
    pub pole_tolerance: f64,
    /// `κ₂(X)` above this is warned as ill-conditioned.
    pub condition_warning: f64,
    /// Partial placement (Schur method only); `None` places all n poles.
    pub partial: Option<PartialPlacement>,
}

impl Default for PlaceOptions {
    fn default() -> Self {
        PlaceOptions {
            method: PlacementMethod::Auto,
            max_iterations: 30,
            relative_tolerance: 1e-3,
            rank_tolerance: None,
            controllability_tolerance: 1e-10,
            multiplicity_tolerance: 1e-8,
            pole_tolerance: 1e-8,
            condition_warning: 1e8,
            partial: None,
        }
    }
}

impl PlaceOptions {
    /// Default options with the given method.
    pub fn with_method(method: PlacementMethod) -> Self {
        PlaceOptions { method, ..PlaceOptions::default() }
    }

    pub(super) fn check(&self) -> Result<()> {
        let positive = |what: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::InvalidArgument {
                    what,
                    value: v.to_string(),
                    reason: "must be positive and finite".to_string(),
                })
            }
        };
        if self.max_iterations == 0 {
            return Err(Error::InvalidArgument {
                what: "max_iterations",
                value: "0".to_string(),
                reason: "must be at least 1".to_string(),
            });
        }
        positive("relative_tolerance", self.relative_tolerance)?;
        if self.relative_tolerance >= 1.0 {
            return Err(Error::InvalidArgument {
                what: "relative_tolerance",
                value: self.relative_tolerance.to_string(),
                reason: "must be below 1".to_string(),
            });
        }
        if let Some(t) = self.rank_tolerance {
            if !(t.is_finite() && t >= 0.0) {
                return Err(Error::InvalidArgument {
                    what: "rank_tolerance",
                    value: t.to_string(),
                    reason: "must be non-negative and finite".to_string(),
                });
            }
        }
        positive("controllability_tolerance", self.controllability_tolerance)?;
        positive("multiplicity_tolerance", self.multiplicity_tolerance)?;
        positive("pole_tolerance", self.pole_tolerance)?;
        positive("condition_warning", self.condition_warning)?;
        if let Some(p) = self.partial {
            if !p.alpha.is_finite() {
                return Err(Error::InvalidArgument {
                    what: "partial.alpha",
                    value: p.alpha.to_string(),
                    reason: "must be finite".to_string(),
                });
            }
        }
        Ok(())
    }
}

impl PlacementMethod {
    /// Accepted names, as listed in error messages.
    pub const NAMES: &'static str = "auto, robust, schur (varga), ackermann (acker)";

    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            PlacementMethod::Auto => "auto",
            PlacementMethod::Robust => "robust",
            PlacementMethod::Schur => "schur",
            PlacementMethod::Ackermann => "ackermann",
            PlacementMethod::Riccati => "riccati",
        }
    }
}

impl FromStr for PlacementMethod {
    type Err = Error;
    /// Parses a method name (case-insensitive). `"riccati"` is not a placement method and is
    /// refused (a Riccati gain comes from `lqr` / `kalman`).
    fn from_str(name: &str) -> Result<Self> {
        match name.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(PlacementMethod::Auto),
            "robust" => Ok(PlacementMethod::Robust),
            "schur" | "varga" => Ok(PlacementMethod::Schur),
            "ackermann" | "acker" => Ok(PlacementMethod::Ackermann),
            _ => Err(Error::UnknownMethod {
                what: "pole-placement method",
                name: name.to_string(),
                expected: PlacementMethod::NAMES.to_string(),
            }),
        }
    }
}
