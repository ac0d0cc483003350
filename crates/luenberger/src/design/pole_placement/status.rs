//! What a placement reports besides its gain: typed warnings and one status.
//!
//! A status is not an error (as a solver's status is not): the gain is returned, and the status
//! says how far to trust it. The warnings carry the numbers behind it.

use super::{format_pole, format_poles};
use crate::design::ObserverForm;
use crate::model::TimeDomain;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::fmt;

/// A marginal aspect of a placement or of a gain design built on it (state feedback, observer,
/// LQR/Kalman). Its `Display` is a sentence for the user; [`PlacementWarning::kind`] a stable
/// snake_case name (also the `kind` field of its serde form, see [`crate::warning`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum PlacementWarning {
    /// `B` is zero to working precision: nothing can move, the gain is zero.
    ZeroInput,
    /// The Robust iteration reached its bound of sweeps while the last sweep still increased
    /// `|det X|` by `last_gain` (relative), more than `tolerance`; the gain of the last sweep
    /// is returned.
    IterationLimit {
        /// The bound reached ([`crate::PlaceOptions::max_iterations`]).
        sweeps: usize,
        /// Relative increase of `|det X|` in the last sweep.
        last_gain: f64,
        /// [`crate::PlaceOptions::relative_tolerance`].
        tolerance: f64,
    },
    /// A swap of the Schur reordering was inaccurate (nearly equal eigenvalues); the result may be
    /// less accurate.
    InaccurateSwap {
        /// Index of the block being moved.
        position: usize,
    },
    /// Partial placement left these eigenvalues of `A` untouched.
    PartialPlacement {
        /// The eigenvalues left in place.
        kept: Vec<Complex<f64>>,
    },
    /// The largest relative pole error exceeds the pole tolerance.
    PoleError {
        /// [`crate::PlacementReport::max_relative_pole_error`].
        error: f64,
        /// [`crate::PlaceOptions::pole_tolerance`].
        tolerance: f64,
    },
    /// A pole requested more often than `rank(B)`: the closed loop has a Jordan block there, so
    /// the eigenvector matrix is not of full rank, and a perturbation of size `d` moves those
    /// poles by about `d^(1/(multiplicity − rank + 1))`.
    Defective {
        /// The repeated pole.
        pole: Complex<f64>,
        /// How often it was requested.
        multiplicity: usize,
        /// `rank(B)`.
        rank: usize,
        /// `κ₂(X)`.
        condition: f64,
    },
    /// `κ₂(X)` exceeds [`crate::PlaceOptions::condition_warning`]: the poles are sensitive to
    /// perturbations of the model and the gain.
    IllConditioned {
        /// `κ₂(X)`.
        condition: f64,
        /// The threshold.
        threshold: f64,
    },
    /// Requested closed-loop (state-feedback) poles are not stable.
    UnstableControllerPoles {
        /// The time domain of the model.
        domain: TimeDomain,
        /// The unstable requested poles.
        poles: Vec<Complex<f64>>,
    },
    /// Requested observer poles are not stable: the estimation error will not converge.
    UnstableObserverPoles {
        /// The time domain of the model.
        domain: TimeDomain,
        /// The unstable requested poles.
        poles: Vec<Complex<f64>>,
    },
    /// The error dynamics as computed are not stable although stable poles were requested.
    UnstableErrorDynamics {
        /// The observer form (`A − L C` or `(I − M C) Ad`).
        form: ObserverForm,
        /// The unstable achieved eigenvalues.
        poles: Vec<Complex<f64>>,
    },
    /// A Riccati solution (LQR, Kalman) has a closed-loop pole within `distance` of the
    /// stability boundary.
    NearStabilityBoundary {
        /// The time domain.
        domain: TimeDomain,
        /// Distance of the closest closed-loop pole to the boundary.
        distance: f64,
    },
    /// A Riccati solution's scaled residual exceeds the threshold.
    LargeResidual {
        /// The scaled residual.
        residual: f64,
        /// The threshold.
        threshold: f64,
    },
}

impl PlacementWarning {
    /// The stable snake_case name of the variant (the `kind` of its serde form).
    pub fn kind(&self) -> &'static str {
        match self {
            PlacementWarning::ZeroInput => "zero_input",
            PlacementWarning::IterationLimit { .. } => "iteration_limit",
            PlacementWarning::InaccurateSwap { .. } => "inaccurate_swap",
            PlacementWarning::PartialPlacement { .. } => "partial_placement",
            PlacementWarning::PoleError { .. } => "pole_error",
            PlacementWarning::Defective { .. } => "defective",
            PlacementWarning::IllConditioned { .. } => "ill_conditioned",
            PlacementWarning::UnstableControllerPoles { .. } => "unstable_controller_poles",
            PlacementWarning::UnstableObserverPoles { .. } => "unstable_observer_poles",
            PlacementWarning::UnstableErrorDynamics { .. } => "unstable_error_dynamics",
            PlacementWarning::NearStabilityBoundary { .. } => "near_stability_boundary",
            PlacementWarning::LargeResidual { .. } => "large_residual",
        }
    }
}

fn domain_word(d: TimeDomain) -> &'static str {
    match d {
        TimeDomain::Continuous => "continuous",
        TimeDomain::Discrete => "discrete",
    }
}

impl fmt::Display for PlacementWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlacementWarning::ZeroInput => write!(f, "B is zero to working precision: the gain is zero"),
            PlacementWarning::IterationLimit { sweeps, last_gain, tolerance } => write!(
                f,
                "robust iteration not converged within {sweeps} sweeps: the last sweep still increased |det X| by {last_gain:.1e} (relative tolerance {tolerance:.1e})"
            ),
            PlacementWarning::InaccurateSwap { position } => write!(
                f,
                "Schur reordering: a swap at position {position} was inaccurate (nearly equal eigenvalues); result may be less accurate"
            ),
            PlacementWarning::PartialPlacement { kept } => write!(
                f,
                "partial placement: {} eigenvalue(s) left untouched: {}",
                kept.len(),
                format_poles(kept)
            ),
            PlacementWarning::PoleError { error, tolerance } => write!(
                f,
                "largest relative pole error {error:.3e} exceeds the pole tolerance {tolerance:.1e}"
            ),
            PlacementWarning::Defective { pole, multiplicity, rank, condition } => write!(
                f,
                "pole {} is requested {multiplicity} times with rank(B) = {rank}: the closed loop has a Jordan block there, so X has no full set of eigenvectors (kappa(X) = {condition:.3e}); a perturbation of size d moves those poles by about d^(1/{})",
                format_pole(*pole),
                multiplicity.saturating_sub(*rank) + 1
            ),
            PlacementWarning::IllConditioned { condition, threshold } => write!(
                f,
                "ill-conditioned eigenvector matrix: kappa(X) = {condition:.3e} > {threshold:.1e}; poles are sensitive to perturbations"
            ),
            PlacementWarning::UnstableControllerPoles { domain, poles } => write!(
                f,
                "requested closed-loop poles are not stable in {} time: {}",
                domain_word(*domain),
                format_poles(poles)
            ),
            PlacementWarning::UnstableObserverPoles { domain, poles } => write!(
                f,
                "requested observer poles are not stable in {} time: {}; the estimation error will not converge",
                domain_word(*domain),
                format_poles(poles)
            ),
            PlacementWarning::UnstableErrorDynamics { form, poles } => write!(
                f,
                "the achieved error dynamics ({}) are not stable: {}; the estimation error will not converge",
                match form {
                    ObserverForm::Current => "(I - M C) Ad",
                    ObserverForm::Predictor => "A - L C",
                },
                format_poles(poles)
            ),
            PlacementWarning::NearStabilityBoundary { domain, distance } => write!(
                f,
                "a closed-loop pole is within {distance:e} of the stability boundary ({})",
                domain.requirement()
            ),
            PlacementWarning::LargeResidual { residual, threshold } => {
                write!(f, "scaled residual {residual:e} exceeds {threshold:e}")
            }
        }
    }
}

/// How far to trust a placement: one value, the most serious condition its warnings describe.
///
/// Order of precedence (first wins): `iteration_limit`, `inaccurate`, `defective`,
/// `ill_conditioned`, `marginal`, `unstable_poles`, otherwise `converged`. Informational warnings
/// (partial placement, an inaccurate Schur swap whose result still met the pole tolerance) leave
/// the status `converged`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum PlacementStatus {
    /// Every requested pole placed within the tolerance, with an acceptable `κ₂(X)`.
    Converged,
    /// The Robust iteration stopped at its bound; the gain of the last sweep is returned.
    IterationLimit {
        /// Relative increase of `|det X|` in the last sweep.
        last_gain: f64,
    },
    /// A placed pole is farther from its request than the pole tolerance.
    Inaccurate {
        /// The largest relative pole error.
        pole_error: f64,
    },
    /// The closed loop is defective (a Jordan block at a pole requested more than `rank(B)` times).
    Defective {
        /// `κ₂(X)`.
        condition: f64,
    },
    /// `κ₂(X)` above the warning threshold.
    IllConditioned {
        /// `κ₂(X)`.
        condition: f64,
    },
    /// A Riccati solution near the stability boundary or with a large residual.
    Marginal,
    /// Requested (or achieved) poles are not stable.
    UnstablePoles,
}

impl PlacementStatus {
    /// The status that a list of warnings implies (see the type's docs for the precedence).
    pub fn from_warnings(warnings: &[PlacementWarning]) -> PlacementStatus {
        use PlacementWarning as W;
        let find = |f: &dyn Fn(&W) -> Option<PlacementStatus>| warnings.iter().find_map(f);
        find(&|w| match w {
            W::IterationLimit { last_gain, .. } => {
                Some(PlacementStatus::IterationLimit { last_gain: *last_gain })
            }
            _ => None,
        })
        .or_else(|| {
            find(&|w| match w {
                W::PoleError { error, .. } => Some(PlacementStatus::Inaccurate { pole_error: *error }),
                _ => None,
            })
        })
        .or_else(|| {
            find(&|w| match w {
                W::Defective { condition, .. } => Some(PlacementStatus::Defective { condition: *condition }),
                _ => None,
            })
        })
        .or_else(|| {
            find(&|w| match w {
                W::IllConditioned { condition, .. } => {
                    Some(PlacementStatus::IllConditioned { condition: *condition })
                }
                _ => None,
            })
        })
        .or_else(|| {
            find(&|w| {
                matches!(w, W::NearStabilityBoundary { .. } | W::LargeResidual { .. })
                    .then_some(PlacementStatus::Marginal)
            })
        })
        .or_else(|| {
            find(&|w| {
                matches!(
                    w,
                    W::UnstableControllerPoles { .. }
                        | W::UnstableObserverPoles { .. }
                        | W::UnstableErrorDynamics { .. }
                )
                .then_some(PlacementStatus::UnstablePoles)
            })
        })
        .unwrap_or(PlacementStatus::Converged)
    }

    /// The stable snake_case name (the `kind` of its serde form; Python's `.status`).
    pub fn kind(&self) -> &'static str {
        match self {
            PlacementStatus::Converged => "converged",
            PlacementStatus::IterationLimit { .. } => "iteration_limit",
            PlacementStatus::Inaccurate { .. } => "inaccurate",
            PlacementStatus::Defective { .. } => "defective",
            PlacementStatus::IllConditioned { .. } => "ill_conditioned",
            PlacementStatus::Marginal => "marginal",
            PlacementStatus::UnstablePoles => "unstable_poles",
        }
    }

    /// `true` for [`PlacementStatus::Converged`].
    pub fn is_converged(&self) -> bool {
        matches!(self, PlacementStatus::Converged)
    }
}

impl fmt::Display for PlacementStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PlacementStatus::Converged => write!(f, "converged"),
            PlacementStatus::IterationLimit { last_gain } => {
                write!(f, "iteration limit (last sweep still improved |det X| by {last_gain:.1e})")
            }
            PlacementStatus::Inaccurate { pole_error } => {
                write!(f, "inaccurate (pole error {pole_error:.1e})")
            }
            PlacementStatus::Defective { condition } => {
                write!(f, "defective closed loop (kappa(X) = {condition:.1e})")
            }
            PlacementStatus::IllConditioned { condition } => {
                write!(f, "ill-conditioned (kappa(X) = {condition:.1e})")
            }
            PlacementStatus::Marginal => write!(f, "marginal"),
            PlacementStatus::UnstablePoles => write!(f, "unstable poles"),
        }
    }
}
