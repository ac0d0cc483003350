//! The full-order observer: predictor and current forms, operating point built in.

use crate::error::RuntimeError;
use crate::fault::{Health, StepStatus};
use crate::kernels::add_into;
use crate::scalar::Scalar;
use crate::step::{self, Mats, Scratch, State};

/// A discrete model `x[k+1] = A x[k] + B u[k] (+ drift)`, `y[k] = C x[k] + D u[k]` in deviation
/// coordinates, as literal row-major arrays (`a[i][j]` is row i, column j).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel<T, const NX: usize, const NU: usize, const NY: usize> {
    /// State matrix Ad (NX x NX).
    pub a: [[T; NX]; NX],
    /// Input matrix Bd (NX x NU).
    pub b: [[T; NU]; NX],
    /// Output matrix C (NY x NX).
    pub c: [[T; NX]; NY],
    /// Feed-through D (NY x NU).
    pub d: [[T; NU]; NY],
}

/// The operating point `(x0, u0, y0)` in raw coordinates, and the affine term (`drift`, the
/// value of `x[k+1] − x0` at the point; zero at an equilibrium).
///
/// The runtime subtracts `u0`, `y0` from raw inputs and measurements and adds `x0` to the
/// estimate, so a loop feeds raw encoder readings and raw torques.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatingPoint<T, const NX: usize, const NU: usize, const NY: usize> {
    /// State at the point.
    pub x: [T; NX],
    /// Input at the point.
    pub u: [T; NU],
    /// Output at the point.
    pub y: [T; NY],
    /// `x[k+1] − x0` at the point, zero at an equilibrium.
    pub drift: [T; NX],
}

impl<T: Scalar, const NX: usize, const NU: usize, const NY: usize> OperatingPoint<T, NX, NU, NY> {
    /// The origin: a model already in raw coordinates.
    pub const fn origin() -> Self {
        OperatingPoint { x: [T::ZERO; NX], u: [T::ZERO; NU], y: [T::ZERO; NY], drift: [T::ZERO; NX] }
    }
}

/// Which observer equations the gain belongs to (mirrors the design crate's `ObserverForm`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObserverForm {
    /// `x̂[k+1] = Ad x̂[k] + Bd u[k] + L (y[k] − C x̂[k] − D u[k])`; error dynamics `Ad − L C`.
    Predictor,
    /// `x̄ = Ad x̂[k−1] + Bd u[k−1]`, `x̂[k] = x̄ + M (y[k] − C x̄ − D u[k])`; error dynamics
    /// `(I − M C) Ad`.
    Current,
}

/// A full-order Luenberger observer with fixed sizes: `NX` states, `NU` inputs, `NY` outputs.
///
/// Built by `Observer::try_new` (a `const fn`, one per scalar type, so generated code can build
/// it in a `const` item) or by the design crate's checked conversion. The step never allocates
/// and never panics; it follows the crate's fault policy and returns a [`StepStatus`].
///
/// # Equations (deviation coordinates `x̃ = x − x0`, `ũ = u − u0`, `ỹ = y − y0`, drift `w`)
///
/// * [`ObserverForm::Predictor`]: [`update`](Self::update)`(y[k], u[k])` computes
///   `x̃[k+1] = Ad x̃ + Bd ũ + w + L (ỹ − C x̃ − D ũ)`, evaluated as
///   `(Ad − L C) x̃ + (Bd − L D) ũ + L ỹ + w` with the two products formed once at construction.
/// * [`ObserverForm::Current`]: `update(y[k], u[k])` computes `x̄ = Ad x̃[k−1] + Bd ũ[k−1] + w` with the
///   input of the previous call, then `x̃[k] = (I − M C) x̄ + M ỹ − M D ũ[k]`.
///
/// The value given to [`reset`](Self::reset) (and the initial `x0`) is the estimate of the state
/// at the next measurement, before that measurement is used: the predictor form's `x̂[k|k−1]`,
/// and the current form's prior `x̄`, so the first current-form `update` after a reset only
/// corrects.
///
/// # Split step
/// For loops where the command goes out before the next sample arrives:
/// [`correct`](Self::correct)`(y)` then (compute the command) [`predict`](Self::predict)`(u)`.
/// In the predictor form `correct` only checks and stores the measurement and `predict` applies
/// the whole update (and the innovation gate), so `correct(y); predict(u)` equals `update(y, u)`
/// bit for bit; `predict` without a preceding `correct` (a lost sample) is the open-loop
/// prediction `Ad x̃ + Bd ũ + w`. In the current form `correct` updates the estimate at once; its
/// feed-through term uses the input of the latest `predict` (the command being applied when the
/// sample was taken), so with `D ≠ 0` the split differs from `update`, which uses `D u[k]`; with
/// `D = 0` (position sensors) they agree.
///
/// # Faults
/// See the crate documentation ("Fault policy"): a non-finite, out-of-range or gated measurement
/// is not used (the prediction is kept), a non-finite input leaves the estimate unchanged, and a
/// step that would make the estimate non-finite keeps the previous one. [`health`](Self::health)
/// counts them.
#[derive(Debug, Clone, PartialEq)]
pub struct Observer<T, const NX: usize, const NU: usize, const NY: usize> {
    pub(crate) form: ObserverForm,
    /// Ad, column-major.
    pub(crate) a: [[T; NX]; NX],
    /// Bd, column-major.
    pub(crate) b: [[T; NX]; NU],
    /// L or M, column-major.
    pub(crate) gain: [[T; NX]; NY],
    /// Predictor: Ad − L C. Current: I − M C. Column-major.
    pub(crate) f: [[T; NX]; NX],
    /// Predictor: Bd − L D. Current: M D. Column-major.
    pub(crate) g: [[T; NX]; NU],
    /// C, column-major (for the innovation gate).
    pub(crate) c: [[T; NY]; NX],
    /// D, column-major (for the innovation gate).
    pub(crate) d: [[T; NY]; NU],
    /// Re-initialisation matrix R (NX x NY), column-major, when `has_reinit`.
    pub(crate) reinit: [[T; NX]; NY],
    pub(crate) has_reinit: bool,
    /// Measurement range (raw units), when `has_range`.
    pub(crate) y_lo: [T; NY],
    pub(crate) y_hi: [T; NY],
    pub(crate) has_range: bool,
    /// Innovation gate, zero for none.
    pub(crate) gate: T,
    pub(crate) health: Health,
    pub(crate) x0: [T; NX],
    pub(crate) u0: [T; NU],
    pub(crate) y0: [T; NY],
    pub(crate) drift: [T; NX],
    /// The estimate in deviation coordinates.
    pub(crate) xhat: [T; NX],
    /// The input (deviation) given to the latest predict/update.
    pub(crate) u_applied: [T; NU],
    /// Predictor form: the measurement (deviation) stored by `correct`, used by the next predict.
    pub(crate) y_pending: [T; NY],
    pub(crate) pending: bool,
    /// Current form: the estimate is `x̂[k|k]` (after a correction) rather than a prediction.
    pub(crate) posterior: bool,
}

/// Stack scratch for one step of a fixed-size observer, as the `Scratch` view.
macro_rules! scratch {
    ($w:ident, $t:ty, $nx:expr, $nu:expr, $ny:expr) => {
        let (mut yd, mut e, mut ud) = ([<$t>::ZERO; $ny], [<$t>::ZERO; $ny], [<$t>::ZERO; $nu]);
        let (mut p0, mut p1, mut p2) = ([<$t>::ZERO; $nx], [<$t>::ZERO; $nx], [<$t>::ZERO; $nx]);
        let mut $w = Scratch { yd: &mut yd, ud: &mut ud, e: &mut e, p0: &mut p0, p1: &mut p1, p2: &mut p2 };
    };
}
pub(crate) use scratch;

impl<T: Scalar, const NX: usize, const NU: usize, const NY: usize> Observer<T, NX, NU, NY> {
    /// The constant data and the state as the shared step's views.
    #[inline(always)]
    pub(crate) fn views(&mut self) -> (Mats<'_, T>, State<'_, T>) {
        let m = Mats {
            form: self.form,
            a: self.a.as_flattened(),
            b: self.b.as_flattened(),
            gain: self.gain.as_flattened(),
            f: self.f.as_flattened(),
            g: self.g.as_flattened(),
            c: self.c.as_flattened(),
            d: self.d.as_flattened(),
            u0: &self.u0,
            y0: &self.y0,
            drift: &self.drift,
            range: if self.has_range { Some((&self.y_lo[..], &self.y_hi[..])) } else { None },
            gate: self.gate,
        };
        let s = State {
            xhat: &mut self.xhat,
            u_applied: &mut self.u_applied,
            y_pending: &mut self.y_pending,
            pending: &mut self.pending,
            posterior: &mut self.posterior,
            health: &mut self.health,
        };
        (m, s)
    }

    /// One observer step with the measurement `y` and the input `u` of the same sample, both raw.
    /// See the type's documentation for the equations of each form and the crate's for the
    /// fault policy; the status says whether `y` was used.
    // Always inlined: the caller's loop then branches on the form once and keeps the estimate in
    // registers (figures in docs/performance.md, "Runtime step").
    #[inline(always)]
    pub fn update(&mut self, y: &[T; NY], u: &[T; NU]) -> StepStatus {
        scratch!(w, T, NX, NU, NY);
        let (m, mut s) = self.views();
        step::update(&m, &mut s, &mut w, y, u)
    }

    /// Takes the raw measurement `y` of the current sample. Predictor form: checked (finite, in
    /// range) and stored for the next [`predict`](Self::predict), which applies the gate and
    /// decides; a rejection here is final. Current form: the estimate is corrected at once (see
    /// the type's documentation for the feed-through input used).
    #[inline]
    pub fn correct(&mut self, y: &[T; NY]) -> StepStatus {
        scratch!(w, T, NX, NU, NY);
        let (m, mut s) = self.views();
        step::correct(&m, &mut s, &mut w, y)
    }

    /// Advances the estimate one sample with the raw input `u` applied over it. In the predictor
    /// form after a `correct`, the status is that measurement's.
    #[inline]
    pub fn predict(&mut self, u: &[T; NU]) -> StepStatus {
        scratch!(w, T, NX, NU, NY);
        let (m, mut s) = self.views();
        step::predict(&m, &mut s, &mut w, u)
    }

    /// Re-initialises from the raw measurement `y`: `x̂ − x0 = R (y − y0)` with the matrix given
    /// to `with_reinit` (the design crate passes `R = C⁺`), then as after [`reset`](Self::reset).
    /// Resets `consecutive_rejected`.
    ///
    /// A non-finite `y` is refused ([`Fault::NonFiniteMeasurement`](crate::Fault)), as is a call
    /// without a matrix ([`Fault::NoReinitMatrix`](crate::Fault)) or one whose result would not
    /// be finite ([`Fault::Diverged`](crate::Fault)); the estimate is then unchanged.
    pub fn reinitialize(&mut self, y: &[T; NY]) -> StepStatus {
        scratch!(w, T, NX, NU, NY);
        let has = self.has_reinit;
        let r = self.reinit;
        let (m, mut s) = self.views();
        step::reinitialize(&m, &mut s, &mut w, if has { Some(r.as_flattened()) } else { None }, y)
    }

    /// The state estimate in raw coordinates (`x0` added back).
    #[inline]
    pub fn estimate(&self) -> [T; NX] {
        let mut out = self.x0;
        add_into(&mut out, &self.x0, &self.xhat);
        out
    }

    /// The state estimate in deviation coordinates `x̂ − x0`.
    #[inline]
    pub fn estimate_deviation(&self) -> &[T; NX] {
        &self.xhat
    }

    /// Restarts from the raw estimate `xhat0`; forgets a pending measurement and sets the held
    /// input to `u0`. The health counters are kept.
    pub fn reset(&mut self, xhat0: &[T; NX]) {
        let x0 = self.x0;
        let (_, mut s) = self.views();
        step::reset(&mut s, &x0, xhat0);
    }

    /// The fault counters.
    pub fn health(&self) -> Health {
        self.health
    }

    /// Zeroes the fault counters.
    pub fn clear_health(&mut self) {
        self.health = Health::new();
    }

    /// Rejects measurements outside `lower[i] <= y[i] <= upper[i]` (raw units; an infinite bound
    /// is no bound).
    ///
    /// # Errors
    /// [`RuntimeError::InvalidRange`] for a NaN bound or `lower > upper`; the observer is unchanged.
    pub fn set_measurement_range(&mut self, lower: &[T; NY], upper: &[T; NY]) -> Result<(), RuntimeError> {
        check_range(lower, upper)?;
        self.y_lo = *lower;
        self.y_hi = *upper;
        self.has_range = true;
        Ok(())
    }

    /// Removes the measurement range.
    pub fn clear_measurement_range(&mut self) {
        self.has_range = false;
    }

    /// The configured measurement range `(lower, upper)`.
    pub fn measurement_range(&self) -> Option<([T; NY], [T; NY])> {
        self.has_range.then_some((self.y_lo, self.y_hi))
    }

    /// Rejects a measurement when an entry of its innovation exceeds `gate` in magnitude (see the
    /// crate's fault policy); `0` removes the gate.
    ///
    /// # Errors
    /// [`RuntimeError::InvalidGate`] for a negative or NaN gate; the observer is unchanged.
    pub fn set_innovation_gate(&mut self, gate: T) -> Result<(), RuntimeError> {
        self.gate = check_gate(gate)?;
        Ok(())
    }

    /// The innovation gate, `0` when there is none.
    pub fn innovation_gate(&self) -> T {
        self.gate
    }

    /// The form this observer runs.
    pub fn form(&self) -> ObserverForm {
        self.form
    }

    /// The gain (L or M) as a row-major array.
    pub fn gain(&self) -> [[T; NY]; NX] {
        let mut out = [[T::ZERO; NY]; NX];
        for j in 0..NY {
            for i in 0..NX {
                out[i][j] = self.gain[j][i];
            }
        }
        out
    }

    /// The same observer in another scalar type, every stored matrix rounded once (so an `f32`
    /// observer converted from an `f64` one has its products `Ad − L C`, ... formed in `f64`).
    pub fn cast<U: Scalar>(&self) -> Observer<U, NX, NU, NY> {
        Observer {
            form: self.form,
            a: cast_cols(&self.a),
            b: cast_cols(&self.b),
            gain: cast_cols(&self.gain),
            f: cast_cols(&self.f),
            g: cast_cols(&self.g),
            c: cast_cols(&self.c),
            d: cast_cols(&self.d),
            reinit: cast_cols(&self.reinit),
            has_reinit: self.has_reinit,
            y_lo: cast_vec(&self.y_lo),
            y_hi: cast_vec(&self.y_hi),
            has_range: self.has_range,
            gate: U::from_f64(self.gate.to_f64()),
            health: self.health,
            x0: cast_vec(&self.x0),
            u0: cast_vec(&self.u0),
            y0: cast_vec(&self.y0),
            drift: cast_vec(&self.drift),
            xhat: cast_vec(&self.xhat),
            u_applied: cast_vec(&self.u_applied),
            y_pending: cast_vec(&self.y_pending),
            pending: self.pending,
            posterior: self.posterior,
        }
    }
}

/// A measurement range's bounds: no NaN, `lower <= upper`.
pub(crate) fn check_range<T: Scalar>(lower: &[T], upper: &[T]) -> Result<(), RuntimeError> {
    for (i, (&lo, &hi)) in lower.iter().zip(upper).enumerate() {
        if lo.partial_cmp(&hi).is_none_or(|o| o == core::cmp::Ordering::Greater) {
            return Err(RuntimeError::InvalidRange { output: i });
        }
    }
    Ok(())
}

/// An innovation gate: `0` (none) or positive, not NaN.
pub(crate) fn check_gate<T: Scalar>(gate: T) -> Result<T, RuntimeError> {
    if gate >= T::ZERO {
        Ok(gate)
    } else {
        Err(RuntimeError::InvalidGate)
    }
}

pub(crate) fn cast_vec<T: Scalar, U: Scalar, const N: usize>(v: &[T; N]) -> [U; N] {
    let mut out = [U::ZERO; N];
    for i in 0..N {
        out[i] = U::from_f64(v[i].to_f64());
    }
    out
}

pub(crate) fn cast_cols<T: Scalar, U: Scalar, const R: usize, const C: usize>(
    m: &[[T; R]; C],
) -> [[U; R]; C] {
    let mut out = [[U::ZERO; R]; C];
    for j in 0..C {
        out[j] = cast_vec(&m[j]);
    }
    out
}
