//! Metrics of a simulation run, each defined in `docs/verification.md`.

use serde::{Deserialize, Serialize};

/// The factor by which the estimation error must fall for [`Metrics::settling_steps`]: 10⁻³.
pub const SETTLING_FACTOR: f64 = 1e-3;

/// The fraction of a run, at its end, over which the steady-state error is averaged: the last
/// 10 %.
pub const STEADY_STATE_FRACTION: f64 = 0.1;

/// Velocity RMS errors of one joint (a measured position whose derivative is a state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VelocityRms {
    /// Output index of the measured position.
    pub output: usize,
    /// State index of its velocity.
    pub state: usize,
    /// RMS of `q̇̂ − q̇` (the observer's estimate).
    pub observer: f64,
    /// RMS of `(y[k] − y[k−1]) / ts − q̇` (the finite-differenced encoder).
    pub finite_difference: f64,
    /// RMS of the finite difference passed through a first-order low-pass at the observer's
    /// bandwidth, minus `q̇` (the fair baseline).
    pub filtered: f64,
}

/// Summary numbers of a run (definitions in `docs/verification.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// `‖x[0] − x̂[0]‖₂`.
    pub initial_error: f64,
    /// The last entry of the error norm.
    pub final_error: f64,
    /// First step from which the error norm stays at or below `SETTLING_FACTOR · initial_error`
    /// to the end of the run; `None` if it never does.
    pub settling_steps: Option<usize>,
    /// `max_k ‖e[k]‖ / ‖e[0]‖` (1 when the error never grows; `None` when `e[0] = 0`).
    pub peak_amplification: Option<f64>,
    /// RMS of the error norm over the last `STEADY_STATE_FRACTION` of the run.
    pub steady_state_error: f64,
    /// Cut-off (rad/s) of the low-pass baseline: the observer's slowest error pole,
    /// `min |ln z| / ts` over the eigenvalues `z` of the error dynamics.
    pub filter_bandwidth: f64,
    /// First step of the velocity RMS window (the window is `[rms_from, N)`).
    pub rms_from: usize,
    /// Per joint velocity errors over the window.
    pub velocity_rms: Vec<VelocityRms>,
}

/// First step from which `e` stays at or below `factor · e[0]`.
pub(crate) fn settling_steps(e: &[f64], factor: f64) -> Option<usize> {
    let first = *e.first()?;
    let level = factor * first;
    let mut from = None;
    for (k, &v) in e.iter().enumerate() {
        if v <= level {
            from.get_or_insert(k);
        } else {
            from = None;
        }
    }
    from
}

/// `max e / e[0]`.
pub(crate) fn peak_amplification(e: &[f64]) -> Option<f64> {
    let first = *e.first()?;
    if first > 0.0 {
        Some(e.iter().copied().fold(0.0, f64::max) / first)
    } else {
        None
    }
}

/// RMS of `e` over its last `fraction` (at least one sample).
pub(crate) fn tail_rms(e: &[f64], fraction: f64) -> f64 {
    if e.is_empty() {
        return 0.0;
    }
    let count = ((e.len() as f64 * fraction).ceil() as usize).clamp(1, e.len());
    rms(&e[e.len() - count..])
}

pub(crate) fn rms(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}
