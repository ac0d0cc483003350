//! The shipped runtime in the simulation loop, behind one small trait over slices so that the
//! loop is written once for every size.
//!
//! The loop runs `luenberger-runtime`'s `Observer::update` (observer only) or
//! `ObserverController::step` (controller in the loop): the deployed code, not a
//! re-implementation. The types are fixed-size, so the sizes are dispatched from a table
//! ([`RUNTIME_SIZES`]).

use crate::deploy;
use crate::design::{ObserverDesign, StateFeedbackDesign};
use crate::error::{Error, Result};
use luenberger_runtime::{InputLimits, Observer, ObserverController};

/// One step of an observer (and optionally a controller) over slices.
pub(crate) trait LoopStep: Send {
    /// Restarts from the raw estimate `xhat0`.
    fn reset(&mut self, xhat0: &[f64]);
    /// Observer only: one update with the measurement and input of this sample.
    fn update(&mut self, y: &[f64], u: &[f64]);
    /// Controller in the loop: one period, the command to apply written to `u`.
    fn step(&mut self, y: &[f64], u: &mut [f64]);
    /// The raw estimate.
    fn estimate(&self, out: &mut [f64]);
}

impl<const NX: usize, const NU: usize, const NY: usize> LoopStep for Observer<f64, NX, NU, NY> {
    fn reset(&mut self, xhat0: &[f64]) {
        Observer::reset(self, &array(xhat0));
    }
    fn update(&mut self, y: &[f64], u: &[f64]) {
        Observer::update(self, &array(y), &array(u));
    }
    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        // No controller: the input given is applied unchanged.
        let held: [f64; NU] = array(u);
        Observer::update(self, &array(y), &held);
    }
    fn estimate(&self, out: &mut [f64]) {
        out.copy_from_slice(&Observer::estimate(self));
    }
}

impl<const NX: usize, const NU: usize, const NY: usize> LoopStep for ObserverController<f64, NX, NU, NY> {
    fn reset(&mut self, xhat0: &[f64]) {
        self.observer_mut().reset(&array(xhat0));
    }
    fn update(&mut self, y: &[f64], u: &[f64]) {
        self.observer_mut().update(&array(y), &array(u));
    }
    fn step(&mut self, y: &[f64], u: &mut [f64]) {
        let out = ObserverController::step(self, &array(y));
        u.copy_from_slice(&out.u);
    }
    fn estimate(&self, out: &mut [f64]) {
        out.copy_from_slice(&self.observer().estimate());
    }
}

/// A fixed-size copy of a slice whose length the caller has checked.
fn array<const N: usize>(s: &[f64]) -> [f64; N] {
    core::array::from_fn(|i| s.get(i).copied().unwrap_or(0.0))
}

/// The sizes `(states, inputs, outputs)` the simulation can run the fixed-size runtime at: the
/// lesson's 2-DOF arm (4, 2, 2), a 1-DOF joint (2, 1, 1), the double pendulum, the UR5 (12, 6, 6)
/// and the Panda (14, 7, 7).
pub const RUNTIME_SIZES: [(usize, usize, usize); 5] =
    [(2, 1, 1), (4, 2, 2), (6, 3, 3), (12, 6, 6), (14, 7, 7)];

macro_rules! dispatch {
    ($n:expr, $m:expr, $p:expr, $make:ident; $(($nx:literal, $nu:literal, $ny:literal)),*) => {
        match ($n, $m, $p) {
            $(($nx, $nu, $ny) => Some($make::<$nx, $nu, $ny> as Maker),)*
            _ => None,
        }
    };
}

type Maker =
    fn(&ObserverDesign, Option<(&StateFeedbackDesign, Option<&Limits>)>) -> Result<Box<dyn LoopStep>>;

/// Saturation bounds, raw units, one per input.
pub(crate) type Limits = (Vec<f64>, Vec<f64>);

fn make<const NX: usize, const NU: usize, const NY: usize>(
    observer: &ObserverDesign,
    controller: Option<(&StateFeedbackDesign, Option<&Limits>)>,
) -> Result<Box<dyn LoopStep>> {
    match controller {
        None => Ok(Box::new(deploy::observer::<f64, NX, NU, NY>(observer)?)),
        Some((k, limits)) => {
            let lim = limits.map(|(lo, hi)| InputLimits::<f64, NU> { lower: array(lo), upper: array(hi) });
            Ok(Box::new(deploy::observer_controller::<f64, NX, NU, NY>(observer, k, lim.as_ref())?))
        }
    }
}

/// The deployed runtime for these designs, boxed behind [`LoopStep`].
pub(crate) fn runtime(
    observer: &ObserverDesign,
    controller: Option<(&StateFeedbackDesign, Option<&Limits>)>,
) -> Result<Box<dyn LoopStep>> {
    let (n, m, p) = (observer.model.a().nrows(), observer.model.b().ncols(), observer.model.c().nrows());
    let maker: Option<Maker> =
        dispatch!(n, m, p, make; (2, 1, 1), (4, 2, 2), (6, 3, 3), (12, 6, 6), (14, 7, 7));
    match maker {
        Some(f) => f(observer, controller),
        None => Err(Error::InvalidArgument {
            what: "observer design",
            value: format!("{n} states, {m} inputs, {p} outputs"),
            reason: format!(
                "the simulation runs the fixed-size runtime at the sizes (states, inputs, outputs) {RUNTIME_SIZES:?}"
            ),
        }),
    }
}
