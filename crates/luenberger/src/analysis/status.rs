//! Typed warnings and the status of an observability / controllability analysis.

use crate::analysis::Property;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Words for the property: (holds, fails).
fn words(p: Property) -> (&'static str, &'static str, &'static str) {
    match p {
        Property::Observability => ("observable", "unobservable", "observability"),
        Property::Controllability => ("controllable", "uncontrollable", "controllability"),
    }
}

/// Something a caller should know about an analysis verdict. `Display` is a sentence;
/// [`AnalysisWarning::kind`] a stable snake_case name (the `kind` of its serde form, see
/// [`crate::warning`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum AnalysisWarning {
    /// The pair was balanced before the rank decisions: every number and verdict of the report is
    /// for `(D⁻¹ A D, C D)` with the state scaling `d` between `smallest` and `largest` (see
    /// [`crate::PairReport::state_scaling`]).
    BadlyScaled {
        /// Smallest entry of `d`.
        smallest: f64,
        /// Largest entry of `d`.
        largest: f64,
    },
    /// The powers of `A` overflow: the Kalman matrix reported is that of `A / time_scale`.
    KalmanOverflow {
        /// [`crate::PairReport::kalman_time_scale`].
        time_scale: f64,
    },
    /// The rank of the Kalman matrix and the staircase decomposition (whose verdict is used)
    /// disagree: the pair is close to losing the property, or badly scaled.
    RankDisagreement {
        /// Observability or controllability.
        property: Property,
        /// Numerical rank of the Kalman matrix.
        kalman_rank: usize,
        /// Number of states.
        states: usize,
        /// Dimension of the observable (controllable) part of the staircase form.
        staircase_order: usize,
    },
    /// The PBH test and the staircase decomposition count different numbers of lost modes.
    /// PBH losing more: the staircase's rank decisions let a rounding-level coupling through (a
    /// hidden mode larger than the visible part is amplified at every step), and the PBH
    /// verdict is used, unless the output is scaled far from the state matrix (`output_scale`:
    /// PBH then depends on units, and the staircase verdict is used). PBH losing fewer:
    /// repeated or nearly repeated eigenvalues make the PBH count ambiguous.
    PbhDisagreement {
        /// Observability or controllability.
        property: Property,
        /// Modes the PBH test marks as lost.
        pbh_lost: usize,
        /// Dimension of the hidden part of the staircase form.
        staircase_hidden: usize,
        /// `‖C‖_F / ‖A‖_F` (observability form, after balancing) when it is beyond
        /// `2^±PBH_SCALE_EXPONENT` ([`crate::analysis::PBH_SCALE_EXPONENT`]): the PBH singular
        /// values of `[λI − A; C]` then depend on the units of the output, the staircase (decided
        /// on the pair scaled to unit size) does not. `None` otherwise. Always a positive finite
        /// number: a ratio beyond the range of f64 is clamped to `f64::MIN_POSITIVE` or
        /// `f64::MAX`.
        #[serde(default)]
        output_scale: Option<f64>,
    },
    /// The Kalman matrix has full rank but is badly conditioned: the verdict is sensitive to
    /// scaling.
    IllConditioned {
        /// Observability or controllability.
        property: Property,
        /// Its 2-norm condition number.
        condition: f64,
    },
}

impl AnalysisWarning {
    /// The stable snake_case name of the variant.
    pub fn kind(&self) -> &'static str {
        match self {
            AnalysisWarning::BadlyScaled { .. } => "badly_scaled",
            AnalysisWarning::KalmanOverflow { .. } => "kalman_overflow",
            AnalysisWarning::RankDisagreement { .. } => "rank_disagreement",
            AnalysisWarning::PbhDisagreement { .. } => "pbh_disagreement",
            AnalysisWarning::IllConditioned { .. } => "ill_conditioned",
        }
    }
}

impl fmt::Display for AnalysisWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnalysisWarning::BadlyScaled { smallest, largest } => write!(
                f,
                "the pair is badly scaled: every number and verdict here is for the balanced pair (D^-1 A D, C D) with state scaling d from {smallest:e} to {largest:e} (see state_scaling)"
            ),
            AnalysisWarning::KalmanOverflow { time_scale } => write!(
                f,
                "the powers of A overflow: the Kalman matrix reported is that of A / {time_scale:e} (same rank structure, other singular values)"
            ),
            AnalysisWarning::RankDisagreement { property, kalman_rank, states, staircase_order } => {
                let (word, weak, _) = words(*property);
                write!(
                    f,
                    "the rank of the Kalman matrix ({kalman_rank} of {states}) and the staircase decomposition ({word} part of dimension {staircase_order}, the verdict used) disagree: the pair is close to {weak} or badly scaled"
                )
            }
            AnalysisWarning::PbhDisagreement { property, pbh_lost, staircase_hidden, output_scale } => {
                let (_, weak, _) = words(*property);
                write!(f, "the PBH test marks {pbh_lost} mode(s) as {weak}, the staircase decomposition {staircase_hidden} (")?;
                match output_scale {
                    Some(ratio) => write!(
                        f,
                        "the PBH singular values compare C with λI − A and ‖C‖/‖A‖ = {ratio:.1e}, so they depend on the units of the output; the staircase decides on the pair scaled to unit size)"
                    ),
                    None if pbh_lost > staircase_hidden => write!(
                        f,
                        "a PBH singular value bounds the distance to a pair without the property, and the staircase's rank decisions can miss a lost mode when a hidden mode outgrows the visible part: the PBH verdict is used)"
                    ),
                    None => write!(f, "repeated or nearly repeated eigenvalues make PBH counting ambiguous)"),
                }
            }
            AnalysisWarning::IllConditioned { property, condition } => {
                let (_, _, noun) = words(*property);
                write!(
                    f,
                    "the {noun} matrix is badly conditioned (condition {condition:.1e}); the verdict is sensitive to scaling"
                )
            }
        }
    }
}

/// How far to trust an analysis verdict: one value. `ambiguous` (the tests disagree) wins over
/// `ill_conditioned`; scaling and overflow handling are informational and leave the status
/// `clear`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum AnalysisStatus {
    /// The Kalman-matrix rank, the staircase decomposition and the PBH count agree, and the
    /// Kalman matrix is well conditioned.
    Clear,
    /// The tests agree but the Kalman matrix is badly conditioned.
    IllConditioned {
        /// Its condition number.
        condition: f64,
    },
    /// The tests disagree: the pair is close to losing the property; the staircase verdict is
    /// reported.
    Ambiguous,
}

impl AnalysisStatus {
    /// The status that a list of warnings implies.
    pub fn from_warnings(warnings: &[AnalysisWarning]) -> AnalysisStatus {
        if warnings.iter().any(|w| {
            matches!(w, AnalysisWarning::RankDisagreement { .. } | AnalysisWarning::PbhDisagreement { .. })
        }) {
            return AnalysisStatus::Ambiguous;
        }
        warnings
            .iter()
            .find_map(|w| match w {
                AnalysisWarning::IllConditioned { condition, .. } => {
                    Some(AnalysisStatus::IllConditioned { condition: *condition })
                }
                _ => None,
            })
            .unwrap_or(AnalysisStatus::Clear)
    }

    /// The stable snake_case name.
    pub fn kind(&self) -> &'static str {
        match self {
            AnalysisStatus::Clear => "clear",
            AnalysisStatus::IllConditioned { .. } => "ill_conditioned",
            AnalysisStatus::Ambiguous => "ambiguous",
        }
    }
}

impl fmt::Display for AnalysisStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AnalysisStatus::Clear => write!(f, "clear"),
            AnalysisStatus::IllConditioned { condition } => {
                write!(f, "ill-conditioned (condition {condition:.1e})")
            }
            AnalysisStatus::Ambiguous => write!(f, "ambiguous (the rank tests disagree)"),
        }
    }
}
