//! Continuous or discrete time, and what "stable" means in each.
//!
//! One type for the whole crate: analysis reports (observability, detectability, Gramians), pole
//! sets (warnings on unstable requested poles, the faster-poles rule, partial placement) and
//! closed-loop checks all say which domain they refer to with [`TimeDomain`].

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// Continuous or discrete time: decides what "stable" means for a mode or a pole.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimeDomain {
    /// Continuous time: stable means `Re λ < 0` (`Re λ < −margin` with a margin).
    Continuous,
    /// Discrete time: stable means `|λ| < 1` (`|λ| < 1 − margin` with a margin).
    Discrete,
}

impl TimeDomain {
    /// True when `lambda` is strictly stable in this domain.
    pub fn is_stable(self, lambda: Complex<f64>) -> bool {
        self.is_stable_with_margin(lambda, 0.0)
    }

    /// True when `lambda` is stable with the given margin: `Re λ < −margin` (continuous) or
    /// `|λ| < 1 − margin` (discrete).
    pub fn is_stable_with_margin(self, lambda: Complex<f64>, margin: f64) -> bool {
        self.stability_distance(lambda) > margin
    }

    /// Signed distance to the stability boundary: `−Re λ` (continuous) or `1 − |λ|` (discrete).
    /// Positive for stable modes.
    pub fn stability_distance(self, lambda: Complex<f64>) -> f64 {
        match self {
            TimeDomain::Continuous => -lambda.re,
            TimeDomain::Discrete => 1.0 - lambda.norm(),
        }
    }

    /// The stability requirement in words, for messages.
    pub fn requirement(self) -> &'static str {
        match self {
            TimeDomain::Continuous => "Re λ < 0",
            TimeDomain::Discrete => "|λ| < 1",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::TimeDomain;
    use nalgebra::Complex;

    #[test]
    fn stability_in_each_domain_with_and_without_margin() {
        let c = TimeDomain::Continuous;
        assert!(c.is_stable(Complex::new(-1e-3, 5.0)));
        assert!(!c.is_stable(Complex::new(0.0, 1.0)));
        assert!(!c.is_stable_with_margin(Complex::new(-0.05, 0.0), 0.1));
        let d = TimeDomain::Discrete;
        assert!(d.is_stable(Complex::new(0.6, 0.79)));
        assert!(!d.is_stable(Complex::new(0.6, 0.8)));
        assert!(d.is_stable_with_margin(Complex::new(0.5, 0.0), 0.4));
        assert!(!d.is_stable_with_margin(Complex::new(0.7, 0.0), 0.4));
        assert_eq!(d.stability_distance(Complex::new(-0.25, 0.0)), 0.75);
    }
}
