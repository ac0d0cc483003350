//! The shipped runtime in the simulation loop, behind one small trait over slices so that the
//! loop is written once.
//!
//! The loop runs `luenberger-runtime`'s run-time-sized `DynObserver::update` (observer only) or
//! `DynObserverController::step` (controller in the loop), built by
//! [`deploy::dyn_observer`](crate::deploy::dyn_observer) and
//! [`deploy::dyn_observer_controller`](crate::deploy::dyn_observer_controller): the deployed code
//! (the same step implementation as the fixed-size types, bit for bit), not a re-implementation,
//! at any size.

use crate::deploy;
use crate::design::{ObserverDesign, StateFeedbackDesign};
use crate::error::Result;
use luenberger_runtime::{DynInputLimits, DynObserver, DynObserverController};

/// One step of an observer (and optionally a controller) over slices. The caller checks the
/// lengths (the simulation's options are validated against the design's sizes before the loop).
pub(crate) trait LoopStep: Send {
    /// Restarts from the raw estimate `xhat0`.
    fn reset(&mut self, xhat0: &[f64]) -> Result<()>;
    /// Observer only: one update with the measurement and input of this sample.
    fn update(&mut self, y: &[f64], u: &[f64]);
    /// Controller in the loop: one period, the command to apply written to `u`.
    fn step(&mut self, y: &[f64], u: &mut [f64]);
    /// The raw estimate.
    fn estimate(&self, out: &mut [f64]);
}

impl LoopStep for DynObserver<f64> {
    fn reset(&mut self, xhat0: &[f64]) -> Result<()> {
        DynObserver::reset(self, xhat0).map_err(crate::Error::Runtime)
    }
    fn update(&mut self, y: &[f64], u: &[f64]) {
        // A rejected measurement (NaN from a diverging plant) is the runtime's fault policy at
        // work: the loop records what the deployed code does with it.
        let _ = DynObserver::update(self, y, u);
    }
    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        // No controller: the input given is applied unchanged.
        let _ = DynObserver::update(self, y, u);
    }
    fn estimate(&self, out: &mut [f64]) {
        out.copy_from_slice(DynObserver::estimate(self));
    }
}

impl LoopStep for DynObserverController<f64> {
    fn reset(&mut self, xhat0: &[f64]) -> Result<()> {
        self.observer_mut().reset(xhat0).map_err(crate::Error::Runtime)
    }
    fn update(&mut self, y: &[f64], u: &[f64]) {
        let _ = self.observer_mut().update(y, u);
    }
    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        let out = DynObserverController::step(self, y);
        u.copy_from_slice(out.u);
    }
    fn estimate(&self, out: &mut [f64]) {
        out.copy_from_slice(self.observer().estimate());
    }
}

/// Saturation bounds, raw units, one per input.
pub(crate) type Limits = (Vec<f64>, Vec<f64>);

/// The deployed run-time-sized runtime for these designs, boxed behind [`LoopStep`].
pub(crate) fn runtime(
    observer: &ObserverDesign,
    controller: Option<(&StateFeedbackDesign, Option<&Limits>)>,
) -> Result<Box<dyn LoopStep>> {
    match controller {
        None => Ok(Box::new(deploy::dyn_observer::<f64>(observer)?)),
        Some((k, limits)) => {
            let lim = limits.map(|(lower, upper)| DynInputLimits { lower: &lower[..], upper: &upper[..] });
            Ok(Box::new(deploy::dyn_observer_controller::<f64>(k, observer, lim.as_ref())?))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{observer_gain, Complex, DiscreteStateSpace, ObserverForm, PlaceOptions, StateSpace};
    use nalgebra::DMatrix;

    /// A size no fixed-size table held (5 states, 1 input, 1 output): a chain of integrators.
    #[test]
    fn any_size_runs_through_the_run_time_sized_runtime() {
        let n = 5;
        let a = DMatrix::from_fn(n, n, |i, j| if i == j || j == i + 1 { 1.0 } else { 0.0 });
        let b = DMatrix::from_fn(n, 1, |i, _| if i == n - 1 { 1.0 } else { 0.0 });
        let c = DMatrix::from_fn(1, n, |_, j| if j == 0 { 1.0 } else { 0.0 });
        let sys = DiscreteStateSpace::new(a, b, c, None, 0.01).unwrap();
        let poles: Vec<Complex<f64>> = (0..n).map(|i| Complex::new(0.1 * i as f64, 0.0)).collect();
        let obs = observer_gain(
            &StateSpace::Discrete(sys),
            &poles,
            ObserverForm::Predictor,
            &PlaceOptions::default(),
        )
        .unwrap();
        let mut rt = runtime(&obs, None).unwrap();
        rt.reset(&[0.0; 5]).unwrap();
        rt.update(&[1.0], &[0.0]);
        let mut x = [0.0; 5];
        rt.estimate(&mut x);
        // One predictor step from 0 with y = 1: x̂ = L · 1.
        for (xi, li) in x.iter().zip(obs.gain.column(0).iter()) {
            assert!((xi - li).abs() <= 1e-12 * li.abs().max(1.0), "{xi} vs {li}");
        }
    }
}
