//! Noise analysis of any observer gain and the speed-versus-noise sweep behind `luenberger tune`.
//!
//! # Noise analysis
//! With process noise of covariance `Qw = G W Gᵀ` and measurement noise `V`, the estimation
//! error of an observer obeys (discrete, per sample):
//! * predictor form: `e[k+1] = (A − L C) e[k] + G w[k] − L v[k]`, so its steady-state covariance
//!   solves the Stein equation `Σ = (A − L C) Σ (A − L C)ᵀ + Qw + L V Lᵀ`;
//! * current form (`e = x − x̂[k|k]`): `e[k] = (I − M C) A e[k−1] + (I − M C) G w[k−1] − M v[k]`,
//!   so `Σ = F Σ Fᵀ + (I − M C) Qw (I − M C)ᵀ + M V Mᵀ` with `F = (I − M C) A`;
//! * continuous: the Lyapunov equation `(A − L C) Σ + Σ (A − L C)ᵀ + Qw + L V Lᵀ = 0` with
//!   spectral densities.
//!
//! The per-state RMS is `√Σᵢᵢ`. For a joint-space model `[q; q̇]` the velocities are the second
//! half of the state ([`velocity_states_of_joint_model`]); their RMS is reported separately because
//! it is what fast observers amplify (they differentiate noisy positions).
//!
//! For the same noise, the Kalman gain's `Σ` is the smallest any gain achieves (in the
//! positive-semidefinite order, so for every state's RMS at once): a pole-placed observer's
//! point lies on or above it.
//!
//! # The sweep
//! Observer poles = controller poles mapped `z → z^N` ([`crate::faster_poles`]) for each factor
//! `N`; per `N`: the steps until `‖(error dynamics)^k‖₂ ≤ tolerance` (worst-case initial error
//! shrunk by the tolerance) and the velocity RMS. The recommendation is the smallest `N` whose
//! steps meet the target.

use super::kalman::{dlqe, NoiseModel};
use crate::analysis::gramian;
use crate::design::observer::{error_dynamics, faster_poles, observer_gain};
use crate::design::pole_placement::PlaceOptions;
use crate::design::{ObserverDesign, ObserverForm};
use crate::error::{Error, Result};
use crate::linalg;
use crate::model::StateSpace;
use crate::model::TimeDomain;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// Steady-state estimation-error statistics of one observer gain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NoiseAnalysis {
    /// Error covariance `Σ` (see the module docs for the equation per form).
    #[serde(with = "crate::serde_rows::matrix")]
    pub covariance: DMatrix<f64>,
    /// `√Σᵢᵢ` per state.
    pub rms: Vec<f64>,
    /// Indices of the velocity states used for `velocity_rms`.
    pub velocity_states: Vec<usize>,
    /// `√(mean over the velocity states of Σᵢᵢ)`; `None` without velocity states.
    pub velocity_rms: Option<f64>,
}

/// The velocity states of a joint-space model `[q; q̇]` with `n` states: `n/2 .. n`
/// (`None` for odd `n`).
pub fn velocity_states_of_joint_model(n: usize) -> Option<Vec<usize>> {
    (n.is_multiple_of(2) && n > 0).then(|| (n / 2..n).collect())
}

/// Noise analysis of an observer design (predictor or current form, continuous or discrete).
///
/// `velocity_states` lists the state indices called out as velocities (see
/// [`velocity_states_of_joint_model`]).
///
/// # Errors
/// Shape errors when the noise model does not fit; [`Error::Unstable`] when the observer's error
/// dynamics are not stable (the covariance grows without bound); errors of the Stein/Lyapunov
/// solver; [`Error::InvalidArgument`] for a velocity index out of range.
///
/// # Examples
/// ```
/// use luenberger::design::{dlqe, noise_analysis, NoiseModel};
/// use luenberger::{DiscreteStateSpace, StateSpace, ObserverDesign, ObserverForm, PlacementMethod, PlacementReport};
/// use nalgebra::dmatrix;
/// // Scalar random walk observed directly: any gain l gives Σ = (q + l² v) / (1 − (1 − l)²).
/// let sys = DiscreteStateSpace::new(dmatrix![1.0], dmatrix![1.0], dmatrix![1.0], None, 1.0)?;
/// let report = PlacementReport { requested: vec![], achieved: vec![], max_relative_pole_error: 0.0,
///     eigenvector_condition: 1.0, gain_norm: 0.5, iterations: 0, method: PlacementMethod::Ackermann,
///     status: luenberger::PlacementStatus::Converged, warnings: vec![] };
/// let design = ObserverDesign { gain: dmatrix![0.5], form: ObserverForm::Predictor, model: StateSpace::Discrete(sys), report };
/// let noise = NoiseModel { g: None, w: dmatrix![1.0], v: dmatrix![1.0] };
/// let a = noise_analysis(&design, &noise, &[])?;
/// assert!((a.covariance[(0, 0)] - 1.25 / 0.75).abs() < 1e-14);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn noise_analysis(
    design: &ObserverDesign,
    noise: &NoiseModel,
    velocity_states: &[usize],
) -> Result<NoiseAnalysis> {
    let a = design.model.a();
    let c = design.model.c();
    let n = a.nrows();
    let qw = noise.process_covariance(n)?;
    crate::validate::dims("V", &noise.v, Some(c.nrows()), Some(c.nrows()), "outputs x outputs")?;
    crate::validate::finite("V", &noise.v)?;
    crate::validate::finite("W", &qw)?;
    if let Some(&i) = velocity_states.iter().find(|&&i| i >= n) {
        return Err(Error::InvalidArgument {
            what: "velocity_states",
            value: i.to_string(),
            reason: format!("state index must be below {n}"),
        });
    }
    let gain = &design.gain;
    let f = error_dynamics(design);
    let lvl = gain * &noise.v * gain.transpose();
    let drive = match design.form {
        ObserverForm::Predictor => &qw + &lvl,
        ObserverForm::Current => {
            let imc = DMatrix::identity(n, n) - gain * c;
            &imc * &qw * imc.transpose() + &lvl
        }
    };
    let drive = (&drive + drive.transpose()) * 0.5;
    let covariance =
        if design.model.is_discrete() { gramian::stein(&f, &drive)? } else { gramian::lyapunov(&f, &drive)? };
    let rms: Vec<f64> = (0..n).map(|i| covariance[(i, i)].max(0.0).sqrt()).collect();
    let velocity_rms = (!velocity_states.is_empty()).then(|| {
        (velocity_states.iter().map(|&i| covariance[(i, i)].max(0.0)).sum::<f64>()
            / velocity_states.len() as f64)
            .sqrt()
    });
    Ok(NoiseAnalysis { covariance, rms, velocity_states: velocity_states.to_vec(), velocity_rms })
}

/// Default convergence tolerance of the sweep: the error shrinks by 10⁻³.
pub const DEFAULT_CONVERGENCE_TOLERANCE: f64 = 1e-3;

/// Default bound on the steps counted when measuring convergence.
pub const DEFAULT_MAX_STEPS: usize = 10_000;

/// Options of [`tune`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneOptions {
    /// Speed factors `N` to sweep (each positive; integers keep negative real poles real).
    pub factors: Vec<f64>,
    /// Convergence: steps until `‖E^k‖₂ ≤ tolerance`.
    pub tolerance: f64,
    /// Bound on the steps counted; slower observers report `None`.
    pub max_steps: usize,
    /// Recommend the smallest factor whose steps are at most this.
    pub target_steps: Option<usize>,
    /// Observer form of the swept gains (the Kalman point uses the same form).
    pub form: ObserverForm,
    /// The velocity states called out (default for `[q; q̇]`: the second half).
    pub velocity_states: Vec<usize>,
}

/// One point of the sweep (or the Kalman point).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TunePoint {
    /// The factor `N` (`None` for the Kalman point).
    pub factor: Option<f64>,
    /// Observer error-dynamics poles.
    pub poles: Vec<Complex<f64>>,
    /// Steps until `‖E^k‖₂ ≤ tolerance`, `None` beyond `max_steps`.
    pub steps_to_converge: Option<usize>,
    /// Velocity RMS due to noise (`None` without velocity states).
    pub velocity_rms: Option<f64>,
    /// Per-state RMS.
    pub rms: Vec<f64>,
    /// Frobenius norm of the gain.
    pub gain_norm: f64,
}

/// What [`tune`] found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuneReport {
    /// The controller poles the factors multiply.
    pub controller_poles: Vec<Complex<f64>>,
    /// One point per factor, in the order given.
    pub points: Vec<TunePoint>,
    /// The Kalman gain's point for the same noise.
    pub kalman: TunePoint,
    /// The smallest factor meeting `target_steps`, if any.
    pub recommended: Option<f64>,
    /// Factors that failed to place, a convergence target no factor meets.
    #[serde(with = "crate::warning::serde_list")]
    pub warnings: Vec<TuneWarning>,
}

/// Something a caller of [`tune`] should know: the sweep ran, but not every point of it did, or
/// the recommendation is missing. `Display` is a sentence; [`TuneWarning::kind`] a stable
/// snake_case name (the `kind` of its serde form, see [`crate::warning`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum TuneWarning {
    /// The observer poles of this factor could not be placed; the point is left out of the sweep.
    PlacementFailed {
        /// The speed factor `N`.
        factor: f64,
        /// The placement error, as text.
        error: String,
    },
    /// No factor of the sweep converges within the target, so nothing is recommended.
    TargetNotMet {
        /// [`TuneOptions::target_steps`].
        target_steps: usize,
    },
}

impl TuneWarning {
    /// The stable snake_case name of the variant.
    pub fn kind(&self) -> &'static str {
        match self {
            TuneWarning::PlacementFailed { .. } => "placement_failed",
            TuneWarning::TargetNotMet { .. } => "target_not_met",
        }
    }
}

impl std::fmt::Display for TuneWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TuneWarning::PlacementFailed { factor, error } => {
                write!(f, "N = {factor}: placement failed: {error}")
            }
            TuneWarning::TargetNotMet { target_steps } => {
                write!(f, "no factor in the sweep converges within {target_steps} steps")
            }
        }
    }
}

/// Steps `k ≥ 0` until `‖E^k‖₂ ≤ tolerance`, or `None` beyond `max_steps` (or on overflow).
pub fn steps_to_converge(e: &DMatrix<f64>, tolerance: f64, max_steps: usize) -> Option<usize> {
    let n = e.nrows();
    let mut p = DMatrix::<f64>::identity(n, n);
    for k in 0..=max_steps {
        if !p.iter().all(|v| v.is_finite()) {
            return None;
        }
        // ‖P‖₂ ≤ ‖P‖_F: only take the SVD when the cheap bound is not already conclusive.
        let fro = p.norm();
        let two = if fro <= tolerance {
            fro
        } else {
            linalg::singular_values(&p).ok()?.first().copied().unwrap_or(0.0)
        };
        if two <= tolerance {
            return Some(k);
        }
        p = e * p;
    }
    None
}

/// The speed/noise sweep on a discrete model (see the module docs).
///
/// # When to use
/// To pick the observer speed factor: the table shows what each `N` buys in convergence and costs
/// in velocity noise, next to the optimum (Kalman) for the given noise.
///
/// # Errors
/// [`Error::InvalidArgument`] for a continuous model, an empty or non-positive factor list or bad
/// tolerance; errors of the Kalman design and the noise analysis. A factor whose placement fails
/// is skipped with a warning.
pub fn tune(
    model: &StateSpace,
    controller_poles: &[Complex<f64>],
    noise: &NoiseModel,
    options: &TuneOptions,
) -> Result<TuneReport> {
    if !model.is_discrete() {
        return Err(Error::InvalidArgument {
            what: "model",
            value: "continuous".to_string(),
            reason: "the sweep counts steps: discretize the model first".to_string(),
        });
    }
    if options.factors.is_empty() || options.factors.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(Error::InvalidArgument {
            what: "factors",
            value: format!("{:?}", options.factors),
            reason: "need at least one positive finite factor".to_string(),
        });
    }
    if !(options.tolerance > 0.0 && options.tolerance < 1.0) {
        return Err(Error::InvalidArgument {
            what: "tolerance",
            value: options.tolerance.to_string(),
            reason: "must be in (0, 1)".to_string(),
        });
    }
    let mut warnings = Vec::new();
    let mut points = Vec::new();
    let place_opts = PlaceOptions::default();
    for &factor in &options.factors {
        let poles = faster_poles(controller_poles, factor, TimeDomain::Discrete)?;
        let design = match observer_gain(model, &poles, options.form, &place_opts) {
            Ok(d) => d,
            Err(e) => {
                warnings.push(TuneWarning::PlacementFailed { factor, error: e.to_string() });
                continue;
            }
        };
        points.push(point(Some(factor), &design, noise, options)?);
    }
    let n = model.a().nrows();
    let g = noise.g.clone().unwrap_or_else(|| DMatrix::identity(n, n));
    let k = dlqe(model.a(), &g, model.c(), &noise.w, &noise.v, None)?;
    let kalman_gain = match options.form {
        ObserverForm::Predictor => k.predictor_gain.clone(),
        ObserverForm::Current => k.filter_gain.clone(),
    };
    let report = super::lqr::riccati_report(
        &match options.form {
            ObserverForm::Predictor => model.a() - &kalman_gain * model.c(),
            ObserverForm::Current => (DMatrix::identity(n, n) - &kalman_gain * model.c()) * model.a(),
        },
        &k.riccati,
    )?;
    let kalman_design =
        ObserverDesign { gain: kalman_gain, form: options.form, model: model.clone(), report };
    let kalman = point(None, &kalman_design, noise, options)?;
    let recommended = options.target_steps.and_then(|target| {
        points
            .iter()
            .filter(|p| p.steps_to_converge.is_some_and(|s| s <= target))
            .filter_map(|p| p.factor)
            .min_by(f64::total_cmp)
    });
    if let (Some(target), None) = (options.target_steps, recommended) {
        warnings.push(TuneWarning::TargetNotMet { target_steps: target });
    }
    Ok(TuneReport { controller_poles: controller_poles.to_vec(), points, kalman, recommended, warnings })
}

fn point(
    factor: Option<f64>,
    design: &ObserverDesign,
    noise: &NoiseModel,
    options: &TuneOptions,
) -> Result<TunePoint> {
    let e = error_dynamics(design);
    let analysis = noise_analysis(design, noise, &options.velocity_states)?;
    Ok(TunePoint {
        factor,
        poles: design.report.achieved.clone(),
        steps_to_converge: steps_to_converge(&e, options.tolerance, options.max_steps),
        velocity_rms: analysis.velocity_rms,
        rms: analysis.rms,
        gain_norm: linalg::frobenius(design.gain.iter()),
    })
}
