//! The full-order observer: predictor and current forms, operating point built in.

use crate::kernels::{add, mv_add, mv_add_2, mv_sub, sub};
use crate::scalar::Scalar;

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
pub enum Form {
    /// `x̂[k+1] = Ad x̂[k] + Bd u[k] + L (y[k] − C x̂[k] − D u[k])`; error dynamics `Ad − L C`.
    Predictor,
    /// `x̄ = Ad x̂[k−1] + Bd u[k−1]`, `x̂[k] = x̄ + M (y[k] − C x̄ − D u[k])`; error dynamics
    /// `(I − M C) Ad`.
    Current,
}

/// A full-order Luenberger observer with fixed sizes: `NX` states, `NU` inputs, `NY` outputs.
///
/// Built by `Observer::try_new` (a `const fn`, one per scalar type, so generated code can build
/// it in a `const` item) or by the design crate's checked conversion. The step never allocates,
/// never fails and never panics.
///
/// # Equations (deviation coordinates `x̃ = x − x0`, `ũ = u − u0`, `ỹ = y − y0`, drift `w`)
///
/// * [`Form::Predictor`]: [`update`](Self::update)`(y[k], u[k])` computes
///   `x̃[k+1] = Ad x̃ + Bd ũ + w + L (ỹ − C x̃ − D ũ)`, evaluated as
///   `(Ad − L C) x̃ + (Bd − L D) ũ + L ỹ + w` with the two products formed once at construction.
/// * [`Form::Current`]: `update(y[k], u[k])` computes `x̄ = Ad x̃[k−1] + Bd ũ[k−1] + w` with the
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
/// In the predictor form `correct` only stores the measurement and `predict` applies the whole
/// update, so `correct(y); predict(u)` equals `update(y, u)` bit for bit; `predict` without a
/// preceding `correct` (a lost sample) is the open-loop prediction `Ad x̃ + Bd ũ + w`. In the
/// current form `correct` updates the estimate at once; its feed-through term uses the input of
/// the latest `predict` (the command being applied when the sample was taken), so with `D ≠ 0` the
/// split differs from `update`, which uses `D u[k]`; with `D = 0` (position sensors) they agree.
#[derive(Debug, Clone, PartialEq)]
pub struct Observer<T, const NX: usize, const NU: usize, const NY: usize> {
    pub(crate) form: Form,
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

impl<T: Scalar, const NX: usize, const NU: usize, const NY: usize> Observer<T, NX, NU, NY> {
    /// One observer step with the measurement `y` and the input `u` of the same sample, both raw.
    /// See the type's documentation for the equations of each form.
    // Always inlined: the caller's loop then branches on the form once and keeps the estimate in
    // registers (4.8 ns instead of 7.5 ns per 2-DOF f64 step here, docs/performance.md).
    #[inline(always)]
    pub fn update(&mut self, y: &[T; NY], u: &[T; NU]) {
        let yd = sub(y, &self.y0);
        let ud = sub(u, &self.u0);
        match self.form {
            Form::Predictor => self.fused_predictor(&yd, &ud),
            Form::Current => {
                if self.posterior {
                    let prev = self.u_applied;
                    self.propagate(&prev);
                }
                self.apply_correction(&yd, &ud);
                self.posterior = true;
            }
        }
        self.u_applied = ud;
        self.pending = false;
    }

    /// Takes the raw measurement `y` of the current sample. Predictor form: stored for the next
    /// [`predict`](Self::predict). Current form: the estimate is corrected at once (see the type's
    /// documentation for the feed-through input used).
    #[inline]
    pub fn correct(&mut self, y: &[T; NY]) {
        let yd = sub(y, &self.y0);
        match self.form {
            Form::Predictor => {
                self.y_pending = yd;
                self.pending = true;
            }
            Form::Current => {
                let ud = self.u_applied;
                self.apply_correction(&yd, &ud);
                self.posterior = true;
            }
        }
    }

    /// Advances the estimate one sample with the raw input `u` applied over it.
    #[inline]
    pub fn predict(&mut self, u: &[T; NU]) {
        let ud = sub(u, &self.u0);
        if self.form == Form::Predictor && self.pending {
            let yd = self.y_pending;
            self.fused_predictor(&yd, &ud);
        } else {
            self.propagate(&ud);
        }
        self.u_applied = ud;
        self.pending = false;
        self.posterior = false;
    }

    /// The state estimate in raw coordinates (`x0` added back).
    #[inline]
    pub fn estimate(&self) -> [T; NX] {
        add(&self.x0, &self.xhat)
    }

    /// The state estimate in deviation coordinates `x̂ − x0`.
    #[inline]
    pub fn estimate_deviation(&self) -> &[T; NX] {
        &self.xhat
    }

    /// Restarts from the raw estimate `xhat0`; forgets a pending measurement and sets the held
    /// input to `u0`.
    pub fn reset(&mut self, xhat0: &[T; NX]) {
        self.xhat = sub(xhat0, &self.x0);
        self.u_applied = [T::ZERO; NU];
        self.y_pending = [T::ZERO; NY];
        self.pending = false;
        self.posterior = false;
    }

    /// The form this observer runs.
    pub fn form(&self) -> Form {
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

    /// `x̃ ← (Ad − L C) x̃ + (Bd − L D) ũ + L ỹ + w`. The sum runs in three independent chains
    /// (even and odd columns of the state product, and the input/measurement products, which do
    /// not depend on the previous step and overlap with it): measured faster than one chain,
    /// see docs/performance.md.
    #[inline(always)]
    fn fused_predictor(&mut self, yd: &[T; NY], ud: &[T; NU]) {
        let mut acc0 = self.drift;
        let mut acc1 = [T::ZERO; NX];
        mv_add_2(&mut acc0, &mut acc1, &self.f, &self.xhat);
        let mut inputs = [T::ZERO; NX];
        mv_add(&mut inputs, &self.gain, yd);
        mv_add(&mut inputs, &self.g, ud);
        self.xhat = add(&add(&acc0, &acc1), &inputs);
    }

    /// `x̃ ← Ad x̃ + Bd ũ + w`.
    #[inline(always)]
    fn propagate(&mut self, ud: &[T; NU]) {
        let mut acc = self.drift;
        mv_add(&mut acc, &self.a, &self.xhat);
        mv_add(&mut acc, &self.b, ud);
        self.xhat = acc;
    }

    /// Current form: `x̃ ← (I − M C) x̃ + M ỹ − M D ũ`.
    #[inline(always)]
    fn apply_correction(&mut self, yd: &[T; NY], ud: &[T; NU]) {
        let mut acc = [T::ZERO; NX];
        mv_add(&mut acc, &self.f, &self.xhat);
        mv_add(&mut acc, &self.gain, yd);
        mv_sub(&mut acc, &self.g, ud);
        self.xhat = acc;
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
