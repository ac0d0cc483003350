//! Model mismatch: the plant built with scaled parameters against the observer's nominal model,
//! and a parallel sweep over a list or grid of scale factors that reports the worst case.

use super::metrics::Metrics;
use super::plant::Plant;
use super::run::{simulate_plant, RunStatus, SimulationOptions};
use crate::design::{ObserverDesign, StateFeedbackDesign};
use crate::error::{Error, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Scale factors of the plant against the observer's model (1 = exact). What each factor scales
/// is up to the plant: on the robot, `mass` scales every link's mass and rotational inertia,
/// `damping` the joint damping and friction, `payload` the mass and inertia of the last body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Mismatch {
    /// Link masses and inertias.
    pub mass: f64,
    /// Joint damping (and friction).
    pub damping: f64,
    /// Payload (the tip body).
    pub payload: f64,
}

impl Mismatch {
    /// No mismatch.
    pub fn exact() -> Self {
        Mismatch { mass: 1.0, damping: 1.0, payload: 1.0 }
    }

    /// Checks that every factor is positive and finite.
    ///
    /// # Errors
    /// [`Error::InvalidArgument`] naming the first factor that is ≤ 0, NaN or infinite.
    pub fn validate(&self) -> Result<()> {
        for (what, v) in
            [("mass scale", self.mass), ("damping scale", self.damping), ("payload scale", self.payload)]
        {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidArgument {
                    what,
                    value: v.to_string(),
                    reason: "a mismatch factor must be positive and finite".into(),
                });
            }
        }
        Ok(())
    }

    /// The grid of all combinations of the given factors (each list non-empty; an empty list
    /// stands for `[1.0]`).
    pub fn grid(mass: &[f64], damping: &[f64], payload: &[f64]) -> Vec<Mismatch> {
        let one = [1.0];
        let pick = |v: &'_ [f64]| -> Vec<f64> {
            if v.is_empty() {
                one.to_vec()
            } else {
                v.to_vec()
            }
        };
        let (ms, ds, ps) = (pick(mass), pick(damping), pick(payload));
        let mut out = Vec::with_capacity(ms.len() * ds.len() * ps.len());
        for &m in &ms {
            for &d in &ds {
                for &p in &ps {
                    out.push(Mismatch { mass: m, damping: d, payload: p });
                }
            }
        }
        out
    }
}

impl Default for Mismatch {
    fn default() -> Self {
        Mismatch::exact()
    }
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRun {
    /// The factors of this run.
    pub mismatch: Mismatch,
    /// How the run ended.
    pub status: RunStatus,
    /// Its metrics.
    pub metrics: Metrics,
}

/// The result of [`mismatch_sweep`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepReport {
    /// The runs, in the order of the cases given.
    pub runs: Vec<SweepRun>,
    /// Index of the worst run: a diverged one if any (the earliest to diverge), else the largest
    /// steady-state error.
    pub worst: usize,
}

impl SweepReport {
    /// The worst run.
    pub fn worst_run(&self) -> &SweepRun {
        &self.runs[self.worst]
    }
}

/// Runs [`simulate_plant`] once per mismatch case, in parallel (rayon), each on the plant
/// `make_plant(case)` with the same designs and options, and reports the worst case.
///
/// When to use: to test robustness as a user would — the observer keeps the nominal model while
/// the plant's masses, damping or payload change.
///
/// # Errors
/// [`Error::InvalidArgument`] for an empty case list or a factor ≤ 0 or not finite; the first
/// error of any run (or of `make_plant`).
pub fn mismatch_sweep<P, F>(
    cases: &[Mismatch],
    make_plant: F,
    observer: &ObserverDesign,
    controller: Option<&StateFeedbackDesign>,
    options: &SimulationOptions,
) -> Result<SweepReport>
where
    P: Plant,
    F: Fn(&Mismatch) -> Result<P> + Sync,
{
    if cases.is_empty() {
        return Err(Error::InvalidArgument {
            what: "mismatch cases",
            value: "[]".into(),
            reason: "a sweep needs at least one case".into(),
        });
    }
    for c in cases {
        c.validate()?;
    }
    let runs: Vec<SweepRun> = cases
        .par_iter()
        .map(|case| {
            let mut plant = make_plant(case)?;
            let r = simulate_plant(&mut plant, observer, controller, options, None)?;
            Ok(SweepRun { mismatch: *case, status: r.status, metrics: r.metrics })
        })
        .collect::<Result<Vec<_>>>()?;
    let badness = |r: &SweepRun| -> (bool, f64) {
        match r.status {
            RunStatus::Diverged { step, .. } => (true, -(step as f64)),
            RunStatus::Completed => (false, r.metrics.steady_state_error),
        }
    };
    let mut worst = 0;
    for (i, r) in runs.iter().enumerate() {
        let (a, b) = (badness(r), badness(&runs[worst]));
        if (a.0 && !b.0) || (a.0 == b.0 && a.1 > b.1) {
            worst = i;
        }
    }
    Ok(SweepReport { runs, worst })
}
