//! Observer-based state feedback `u = u0 − K (x̂ − x0)` with optional per-input saturation.

use crate::kernels::{add, mv_sub};
use crate::observer::{cast_cols, cast_vec, Observer};
use crate::scalar::Scalar;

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

/// The command of one control step and which inputs the saturation clipped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlOutput<T, const NU: usize> {
    /// The raw command to apply (after saturation).
    pub u: [T; NU],
    /// `saturated[i]` is true when input i was clipped to a bound.
    pub saturated: [bool; NU],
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
        let mut ud = [T::ZERO; NU];
        mv_sub(&mut ud, &self.k, &self.observer.xhat);
        let mut u = add(&self.observer.u0, &ud);
        let mut saturated = [false; NU];
        for i in 0..NU {
            if u[i] > self.upper[i] {
                u[i] = self.upper[i];
                saturated[i] = true;
            } else if u[i] < self.lower[i] {
                u[i] = self.lower[i];
                saturated[i] = true;
            }
        }
        ControlOutput { u, saturated }
    }

    /// One control period: takes the raw measurement, returns the command to apply now.
    ///
    /// `correct(y)`, then `u` from the estimate, then `predict(u)`. In the current form the
    /// command uses the filtered estimate `x̂[k|k]`; in the predictor form it uses `x̂[k|k−1]`
    /// and the update equals `update(y, u)`.
    #[inline]
    pub fn step(&mut self, y: &[T; NY]) -> ControlOutput<T, NU> {
        self.observer.correct(y);
        let out = self.control();
        self.observer.predict(&out.u);
        out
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
