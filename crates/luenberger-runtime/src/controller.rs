//! Observer-based state feedback `u = u0 − K (x̂ − x0)` with optional per-input saturation.

use crate::fault::{Health, StepStatus};
use crate::observer::{cast_cols, cast_vec, scratch, Observer};
use crate::scalar::Scalar;
use crate::step::{self, Scratch};

/// Per-input saturation bounds in raw units. An absent bound is `−∞` / `+∞`.
#[derive(Debug, Clone, PartialEq)]
pub struct InputLimits<T, const NU: usize> {
    /// Lower bounds.
    pub lower: [T; NU],
    /// Upper bounds.
    pub upper: [T; NU],
}

impl<T: Scalar, const NU: usize> InputLimits<T, NU> {
    /// No saturation on any input (in a `const` item write the arrays of `±INFINITY` instead).
    pub fn none() -> Self {
        InputLimits { lower: [-T::INFINITY; NU], upper: [T::INFINITY; NU] }
    }
}

/// The command of one control step, which inputs the saturation clipped, and what the step did
/// with its measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput<T, const NU: usize> {
    /// The raw command to apply (after saturation).
    pub u: [T; NU],
    /// `saturated[i]` is true when input i was clipped to a bound.
    pub saturated: [bool; NU],
    /// The step's status (see the crate's fault policy); [`StepStatus::Accepted`] from
    /// [`ObserverController::control`], which takes no measurement.
    pub status: StepStatus,
}

impl<T, const NU: usize> ControlOutput<T, NU> {
    /// True when any input was clipped.
    pub fn any_saturated(&self) -> bool {
        self.saturated.iter().any(|&s| s)
    }
}

/// An [`Observer`] with a state-feedback gain: `u = u0 − K (x̂ − x0)`, closed loop `A − B K`.
///
/// Built by `ObserverController::try_new` (a `const fn` per scalar type) or by the design crate's
/// checked conversion. The observer is always fed the command actually applied (after saturation),
/// so saturation does not make the estimate drift away from the plant.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverController<T, const NX: usize, const NU: usize, const NY: usize> {
    pub(crate) observer: Observer<T, NX, NU, NY>,
    /// K, column-major (`k[j][i]` = row i, column j).
    pub(crate) k: [[T; NU]; NX],
    pub(crate) lower: [T; NU],
    pub(crate) upper: [T; NU],
}

impl<T: Scalar, const NX: usize, const NU: usize, const NY: usize> ObserverController<T, NX, NU, NY> {
    /// The command from the current estimate, `u0 − K (x̂ − x0)`, saturated. Does not advance the
    /// observer.
    #[inline]
    pub fn control(&self) -> ControlOutput<T, NU> {
        let mut u = [T::ZERO; NU];
        let mut saturated = [false; NU];
        step::control(
            self.k.as_flattened(),
            &self.lower,
            &self.upper,
            &self.observer.u0,
            &self.observer.xhat,
            &mut u,
            &mut saturated,
        );
        ControlOutput { u, saturated, status: StepStatus::Accepted }
    }

    /// One control period: takes the raw measurement, returns the command to apply now.
    ///
    /// `correct(y)`, then `u` from the estimate, then `predict(u)`. In the current form the
    /// command uses the filtered estimate `x̂[k|k]`; in the predictor form it uses `x̂[k|k−1]`
    /// and the update equals `update(y, u)`. The status is that of the predict part when it
    /// reports a fault, else that of the correct part.
    #[inline]
    pub fn step(&mut self, y: &[T; NY]) -> ControlOutput<T, NU> {
        scratch!(w, T, NX, NU, NY);
        let (m, mut s) = self.observer.views();
        let first = step::correct(&m, &mut s, &mut w, y);
        let mut out = ControlOutput { u: [T::ZERO; NU], saturated: [false; NU], status: first };
        step::control(
            self.k.as_flattened(),
            &self.lower,
            &self.upper,
            m.u0,
            s.xhat,
            &mut out.u,
            &mut out.saturated,
        );
        let second = step::predict(&m, &mut s, &mut w, &out.u);
        out.status = step::combine(first, second);
        out
    }

    /// The observer's fault counters.
    pub fn health(&self) -> Health {
        self.observer.health
    }

    /// The observer inside.
    pub fn observer(&self) -> &Observer<T, NX, NU, NY> {
        &self.observer
    }

    /// The observer inside, e.g. to [`reset`](Observer::reset) it or to run a split step by hand.
    pub fn observer_mut(&mut self) -> &mut Observer<T, NX, NU, NY> {
        &mut self.observer
    }

    /// The same controller in another scalar type (see [`Observer::cast`]).
    pub fn cast<U: Scalar>(&self) -> ObserverController<U, NX, NU, NY> {
        ObserverController {
            observer: self.observer.cast(),
            k: cast_cols(&self.k),
            lower: cast_vec(&self.lower),
            upper: cast_vec(&self.upper),
        }
    }
}
