//! One closed-loop run: a plant, encoders, and the shipped runtime observer (and optionally the
//! observer-based controller), with trajectories and metrics.

use super::encoder::Encoder;
use super::metrics::{
    peak_amplification, rms, settling_steps, tail_rms, Metrics, VelocityRms, SETTLING_FACTOR,
    STEADY_STATE_FRACTION,
};
use super::plant::{check_state, Plant};
use super::runtime::{runtime, Limits};
use crate::design::observer::error_dynamics;
use crate::design::{ObserverDesign, ObserverForm, StateFeedbackDesign};
use crate::error::{Error, Result};
use crate::linalg;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Default bound on `‖x‖∞` of the plant state beyond which a run is stopped as diverged.
pub const DEFAULT_DIVERGENCE_LIMIT: f64 = 1e6;

/// Relative tolerance when comparing the plant's period with the design's sample time.
pub const SAMPLE_TIME_RTOL: f64 = 1e-9;

/// Settings of one run of [`simulate_plant`].
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationOptions {
    /// Number of control periods to run (> 0).
    pub steps: usize,
    /// Initial plant state (raw coordinates).
    pub x0: DVector<f64>,
    /// Initial estimate (raw); default the design's operating-point state (the origin without
    /// one).
    pub xhat0: Option<DVector<f64>>,
    /// How the outputs are measured.
    pub encoder: Encoder,
    /// Without a controller: the raw input held on the plant and given to the observer at every
    /// step; default the operating point's `u0` (gravity compensation for a linearized arm), the
    /// origin without one.
    pub input: Option<DVector<f64>>,
    /// With a controller: saturation bounds `(lower, upper)`, raw units.
    pub input_limits: Option<(DVector<f64>, DVector<f64>)>,
    /// The run stops as diverged when `‖x‖∞` exceeds this or the state is not finite.
    pub divergence_limit: f64,
    /// First step of the velocity RMS window; default `steps / 10` (the initial transient left
    /// out).
    pub rms_from: Option<usize>,
}

impl SimulationOptions {
    /// `steps` periods from `x0`, everything else at its default.
    pub fn new(steps: usize, x0: DVector<f64>) -> Self {
        SimulationOptions {
            steps,
            x0,
            xhat0: None,
            encoder: Encoder::ideal(),
            input: None,
            input_limits: None,
            divergence_limit: DEFAULT_DIVERGENCE_LIMIT,
            rms_from: None,
        }
    }
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum RunStatus {
    /// All steps ran.
    Completed,
    /// The plant state left the bound (or became non-finite) after `step` periods; the
    /// trajectories hold the steps before.
    Diverged {
        /// The period after which the state was out of bounds.
        step: usize,
        /// `‖x‖∞` there (may be inf or NaN).
        norm: f64,
    },
}

/// Rows of equal width, one per time step (row-major, flat).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Trajectory {
    /// Entries per row.
    pub width: usize,
    /// `rows · width` entries, row k at `[k · width, (k + 1) · width)`.
    pub data: Vec<f64>,
}

impl Trajectory {
    fn new(width: usize, rows: usize) -> Self {
        Trajectory { width, data: Vec::with_capacity(width * rows) }
    }
    fn push(&mut self, row: &[f64]) {
        self.data.extend_from_slice(row);
    }
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.data.len().checked_div(self.width).unwrap_or(0)
    }
    /// Row `k`.
    pub fn row(&self, k: usize) -> &[f64] {
        &self.data[k * self.width..(k + 1) * self.width]
    }
    /// Column `j` as a vector over time.
    pub fn column(&self, j: usize) -> Vec<f64> {
        self.data.iter().skip(j).step_by(self.width.max(1)).copied().collect()
    }
}

/// Everything a run produced: trajectories (one row per period `k = 0 … steps_run − 1`), the
/// error norm, metrics and the status.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulationReport {
    /// Control period (s).
    pub ts: f64,
    /// Periods actually run (fewer than asked when the plant diverged).
    pub steps_run: usize,
    /// How the run ended.
    pub status: RunStatus,
    /// True plant states `x[k]`.
    pub states: Trajectory,
    /// The runtime's estimate of `x[k]`: the prediction `x̂[k|k−1]` with a controller and in the
    /// predictor form, the filtered `x̂[k|k]` for a current-form observer without controller.
    pub estimates: Trajectory,
    /// Encoder outputs given to the observer.
    pub measurements: Trajectory,
    /// Inputs applied over period k.
    pub inputs: Trajectory,
    /// Finite-differenced encoder velocity per velocity pair (0 at k = 0).
    pub fd_velocity: Trajectory,
    /// The finite difference low-pass filtered at the observer's bandwidth.
    pub filtered_velocity: Trajectory,
    /// `‖x[k] − x̂[k]‖₂`.
    pub error_norms: Vec<f64>,
    /// Summary metrics.
    pub metrics: Metrics,
    /// Marginal results (diverged, never settled).
    #[serde(with = "crate::warning::serde_list")]
    pub warnings: Vec<RunWarning>,
}

/// Something a caller of [`simulate_plant`] should know about a run that is not an error.
/// `Display` is a sentence; [`RunWarning::kind`] a stable snake_case name (the `kind` of its serde
/// form, see [`crate::warning`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum RunWarning {
    /// The plant state left the divergence limit (or stopped being finite); the run stopped and
    /// the trajectory up to there is kept (see [`RunStatus::Diverged`]).
    Diverged {
        /// Periods run.
        step: usize,
        /// `‖x‖∞` at that step (`inf` when not finite).
        #[serde(with = "crate::analysis::non_finite_as_string")]
        norm: f64,
        /// [`SimulationOptions::divergence_limit`].
        limit: f64,
    },
    /// The estimation error never fell by [`SETTLING_FACTOR`] and stayed there within the run.
    NotSettled {
        /// [`SETTLING_FACTOR`].
        factor: f64,
    },
}

impl RunWarning {
    /// The stable snake_case name of the variant.
    pub fn kind(&self) -> &'static str {
        match self {
            RunWarning::Diverged { .. } => "diverged",
            RunWarning::NotSettled { .. } => "not_settled",
        }
    }
}

impl std::fmt::Display for RunWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunWarning::Diverged { step, norm, limit } => write!(
                f,
                "the plant state diverged after {step} periods (‖x‖∞ = {norm:e} > {limit:e}); the trajectory up to there is kept"
            ),
            RunWarning::NotSettled { factor } => {
                write!(f, "the estimation error did not fall by {factor:e} and stay there within the run")
            }
        }
    }
}

/// Runs the observer of `observer` (and the controller `u = u0 − K (x̂ − x0)` of `controller`,
/// when given) in the deployed runtime against `plant`, for `options.steps` periods.
///
/// Each period k: the plant's true output (with the input held from the previous period, so
/// there is no algebraic loop through `D`) goes through the encoder; the runtime takes the
/// measurement (`ObserverController::step`, or `Observer::update` with the held input); the
/// command is held on the plant over the period (ZOH). Sign conventions: `u = u0 − K (x̂ − x0)`,
/// observer error dynamics `Ad − L C` or `(I − M C) Ad`.
///
/// When to use: to see, before deployment, whether the observer tracks the real arm (a
/// nonlinear plant, quantized and noisy encoders, a wrong model) and whether it beats
/// differentiating the encoders. `progress`, when given, is called with the number of periods
/// done.
///
/// # Errors
/// [`Error::InvalidArgument`] for zero steps, a delay not shorter than the run, a plant whose
/// period or sizes differ from the design's, or a bad encoder setting or divergence limit;
/// [`Error::Shape`] / [`Error::NonFinite`] for bad vectors; the
/// errors of `deploy` for the designs; a plant's own error (e.g. a singular inertia), which
/// ends the run. A plant that blows up is not an error: the report's status says where, and the
/// trajectory up to there is kept.
///
/// # Examples
/// The lesson's experiment, in short: the error obeys `Ad − L C` exactly on the linear plant.
/// ```
/// use luenberger::verify::DiscreteLinearPlant;
/// use luenberger::{observer_gain, simulate_plant, Complex, DiscreteStateSpace, StateSpace, ObserverForm, PlaceOptions, SimulationOptions};
/// use nalgebra::{dmatrix, dvector};
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// let poles = [Complex::new(0.3, 0.0), Complex::new(0.4, 0.0)];
/// let obs = observer_gain(&StateSpace::Discrete(sys.clone()), &poles, ObserverForm::Predictor, &PlaceOptions::default())?;
/// let mut plant = DiscreteLinearPlant::new(&sys);
/// let r = simulate_plant(&mut plant, &obs, None, &SimulationOptions::new(60, dvector![1.0, -0.5]), None)?;
/// assert!(r.metrics.final_error < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn simulate_plant(
    plant: &mut dyn Plant,
    observer: &ObserverDesign,
    controller: Option<&StateFeedbackDesign>,
    options: &SimulationOptions,
    mut progress: Option<&mut dyn FnMut(usize)>,
) -> Result<SimulationReport> {
    let sys = crate::deploy::discrete(&observer.model)?;
    let (n, m, p) = (sys.states(), sys.inputs(), sys.outputs());
    let ts = sys.ts();
    check_options(plant, (n, m, p), ts, options)?;
    let limits: Option<Limits> = match &options.input_limits {
        Some((lo, hi)) => {
            check_state("input lower limit", lo.as_slice(), m)?;
            check_state("input upper limit", hi.as_slice(), m)?;
            Some((lo.as_slice().to_vec(), hi.as_slice().to_vec()))
        }
        None => None,
    };
    let op = sys.operating_point();
    let xhat0 = match &options.xhat0 {
        Some(v) => {
            check_state("xhat0", v.as_slice(), n)?;
            v.clone()
        }
        None => op.map(|o| o.x.clone()).unwrap_or_else(|| DVector::zeros(n)),
    };
    let mut u = match &options.input {
        Some(v) => {
            check_state("input", v.as_slice(), m)?;
            v.clone()
        }
        None => op.map(|o| o.u.clone()).unwrap_or_else(|| DVector::zeros(m)),
    };
    let mut rt = runtime(observer, controller.map(|k| (k, limits.as_ref())))?;
    rt.reset(xhat0.as_slice())?;
    plant.reset(options.x0.as_slice())?;
    let mut encoder = options.encoder.start(p)?;

    let pairs = plant.velocity_pairs();
    let bandwidth = observer_bandwidth(observer, ts)?;
    let alpha = 1.0 - (-bandwidth * ts).exp();
    let steps = options.steps;
    let mut r = SimulationReport {
        ts,
        steps_run: 0,
        status: RunStatus::Completed,
        states: Trajectory::new(n, steps),
        estimates: Trajectory::new(n, steps),
        measurements: Trajectory::new(p, steps),
        inputs: Trajectory::new(m, steps),
        fd_velocity: Trajectory::new(pairs.len(), steps),
        filtered_velocity: Trajectory::new(pairs.len(), steps),
        error_norms: Vec::with_capacity(steps),
        metrics: empty_metrics(bandwidth),
        warnings: Vec::new(),
    };
    let mut y = vec![0.0; p];
    let mut y_prev = vec![0.0; p];
    let mut xhat = vec![0.0; n];
    let mut fd = vec![0.0; pairs.len()];
    let mut filt = vec![0.0; pairs.len()];
    let report_every = (steps / 100).max(1);
    for k in 0..steps {
        plant.output(u.as_slice(), &mut y);
        encoder.measure(&mut y);
        match (controller.is_some(), observer.form) {
            (true, _) => {
                rt.estimate(&mut xhat);
                rt.step(&y, u.as_mut_slice());
            }
            (false, ObserverForm::Predictor) => {
                rt.estimate(&mut xhat);
                rt.update(&y, u.as_slice());
            }
            (false, ObserverForm::Current) => {
                rt.update(&y, u.as_slice());
                rt.estimate(&mut xhat);
            }
        }
        let x = plant.state();
        let err = x.iter().zip(&xhat).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        for (i, &(out, _)) in pairs.iter().enumerate() {
            fd[i] = if k == 0 { 0.0 } else { (y[out] - y_prev[out]) / ts };
            filt[i] += alpha * (fd[i] - filt[i]);
        }
        r.states.push(x);
        r.estimates.push(&xhat);
        r.measurements.push(&y);
        r.inputs.push(u.as_slice());
        r.fd_velocity.push(&fd);
        r.filtered_velocity.push(&filt);
        r.error_norms.push(err);
        r.steps_run = k + 1;
        y_prev.copy_from_slice(&y);
        plant.advance(u.as_slice())?;
        let norm =
            plant
                .state()
                .iter()
                .fold(0.0f64, |a, v| if v.is_finite() { a.max(v.abs()) } else { f64::INFINITY });
        if norm > options.divergence_limit {
            r.status = RunStatus::Diverged { step: k + 1, norm };
            r.warnings.push(RunWarning::Diverged { step: k + 1, norm, limit: options.divergence_limit });
            break;
        }
        if let Some(f) = progress.as_mut() {
            if (k + 1) % report_every == 0 {
                f(k + 1);
            }
        }
    }
    r.metrics = metrics(&r, &pairs, bandwidth, options.rms_from.unwrap_or(steps / 10));
    if r.metrics.settling_steps.is_none() && r.metrics.initial_error > 0.0 {
        r.warnings.push(RunWarning::NotSettled { factor: SETTLING_FACTOR });
    }
    Ok(r)
}

fn check_options(
    plant: &dyn Plant,
    (n, m, p): (usize, usize, usize),
    ts: f64,
    o: &SimulationOptions,
) -> Result<()> {
    if o.steps == 0 {
        return Err(Error::InvalidArgument {
            what: "steps",
            value: "0".into(),
            reason: "a run needs at least one step".into(),
        });
    }
    if o.encoder.delay >= o.steps {
        return Err(Error::InvalidArgument {
            what: "delay",
            value: o.encoder.delay.to_string(),
            reason: format!("must be shorter than the run ({} steps)", o.steps),
        });
    }
    o.encoder.validate()?;
    if o.divergence_limit.is_nan() || o.divergence_limit <= 0.0 {
        return Err(Error::InvalidArgument {
            what: "divergence_limit",
            value: o.divergence_limit.to_string(),
            reason: "must be positive".into(),
        });
    }
    let sizes = (plant.states(), plant.inputs(), plant.outputs());
    if sizes != (n, m, p) {
        return Err(Error::InvalidArgument {
            what: "plant",
            value: format!("{} states, {} inputs, {} outputs", sizes.0, sizes.1, sizes.2),
            reason: format!("must match the observer design's model ({n} states, {m} inputs, {p} outputs)"),
        });
    }
    if (plant.ts() - ts).abs() > SAMPLE_TIME_RTOL * ts {
        return Err(Error::InvalidArgument {
            what: "plant period",
            value: plant.ts().to_string(),
            reason: format!("must equal the design's sample time {ts}"),
        });
    }
    check_state("x0", o.x0.as_slice(), n)?;
    if let Some(r) = o.rms_from {
        if r >= o.steps {
            return Err(Error::InvalidArgument {
                what: "rms_from",
                value: r.to_string(),
                reason: format!("must be before the end of the run ({} steps)", o.steps),
            });
        }
    }
    Ok(())
}

/// The observer's bandwidth (rad/s): `min |ln z| / ts` over the error-dynamics eigenvalues.
fn observer_bandwidth(observer: &ObserverDesign, ts: f64) -> Result<f64> {
    let eig = linalg::eigenvalues(&error_dynamics(observer))?;
    Ok(eig.iter().map(|z| z.ln().norm() / ts).fold(f64::INFINITY, f64::min))
}

fn empty_metrics(bandwidth: f64) -> Metrics {
    Metrics {
        initial_error: 0.0,
        final_error: 0.0,
        settling_steps: None,
        peak_amplification: None,
        steady_state_error: 0.0,
        filter_bandwidth: bandwidth,
        rms_from: 0,
        velocity_rms: Vec::new(),
    }
}

fn metrics(r: &SimulationReport, pairs: &[(usize, usize)], bandwidth: f64, rms_from: usize) -> Metrics {
    let e = &r.error_norms;
    let from = rms_from.min(r.steps_run.saturating_sub(1));
    let velocity_rms = pairs
        .iter()
        .enumerate()
        .map(|(i, &(out, state))| {
            let truth = r.states.column(state);
            let est = r.estimates.column(state);
            let fd = r.fd_velocity.column(i);
            let lp = r.filtered_velocity.column(i);
            let diff = |v: &[f64]| -> f64 {
                let d: Vec<f64> = v.iter().zip(&truth).skip(from).map(|(a, b)| a - b).collect();
                rms(&d)
            };
            VelocityRms {
                output: out,
                state,
                observer: diff(&est),
                finite_difference: diff(&fd),
                filtered: diff(&lp),
            }
        })
        .collect();
    Metrics {
        initial_error: e.first().copied().unwrap_or(0.0),
        final_error: e.last().copied().unwrap_or(0.0),
        settling_steps: settling_steps(e, SETTLING_FACTOR),
        peak_amplification: peak_amplification(e),
        steady_state_error: tail_rms(e, STEADY_STATE_FRACTION),
        filter_bandwidth: bandwidth,
        rms_from: from,
        velocity_rms,
    }
}
