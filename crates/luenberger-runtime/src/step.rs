//! The observer step and the fault policy, written once over slices and run by both the
//! fixed-size types (views of their arrays; every length is a constant after inlining) and the
//! run-time-sized types (views of their `Vec`s, scratch allocated at construction).
//!
//! Arithmetic, in deviation coordinates (`x̃ = x − x0`, `ũ = u − u0`, `ỹ = y − y0`, drift `w`):
//! * predictor, measurement used: `x̃ ← (Ad − L C) x̃ + (Bd − L D) ũ + L ỹ + w`, summed as
//!   `(acc0 + acc1) + inputs` with `acc0 = w + even columns`, `acc1 = odd columns` of the state
//!   product and `inputs = L ỹ + (Bd − L D) ũ`;
//! * propagation (predictor without a usable measurement, current form's prior):
//!   `x̄ = ((w + Ad x̃) + Bd ũ)`;
//! * current form's correction: `x̃ ← (I − M C) x̄ + M ỹ − M D ũ`.
//!
//! The fault policy (crate documentation) adds only comparisons on the default path: the
//! finiteness of `y`, `u` and of the new estimate, which is formed in scratch and committed only
//! when finite.

use crate::fault::{Fault, Health, StepStatus};
use crate::kernels::{all_finite, mv_add, mv_add_2, mv_sub, sub_into};
use crate::observer::ObserverForm;
use crate::scalar::Scalar;

/// The constant data of an observer, column-major matrices (`Ad`, `Bd`, gain, `F`, `G`, `C`, `D`).
pub(crate) struct Mats<'a, T> {
    pub form: ObserverForm,
    pub a: &'a [T],
    pub b: &'a [T],
    pub gain: &'a [T],
    /// Predictor: Ad − L C. Current: I − M C.
    pub f: &'a [T],
    /// Predictor: Bd − L D. Current: M D.
    pub g: &'a [T],
    pub c: &'a [T],
    pub d: &'a [T],
    pub u0: &'a [T],
    pub y0: &'a [T],
    pub drift: &'a [T],
    /// Raw-unit measurement range `(lower, upper)`, if configured.
    pub range: Option<(&'a [T], &'a [T])>,
    /// Innovation gate; `ZERO` means none.
    pub gate: T,
}

/// The changing state of an observer.
pub(crate) struct State<'a, T> {
    pub xhat: &'a mut [T],
    pub u_applied: &'a mut [T],
    pub y_pending: &'a mut [T],
    pub pending: &'a mut bool,
    pub posterior: &'a mut bool,
    pub health: &'a mut Health,
}

/// Work space: `yd`, `e` of NY entries, `ud` of NU, `p0`, `p1`, `p2` of NX.
pub(crate) struct Scratch<'a, T> {
    pub yd: &'a mut [T],
    pub ud: &'a mut [T],
    pub e: &'a mut [T],
    pub p0: &'a mut [T],
    pub p1: &'a mut [T],
    pub p2: &'a mut [T],
}

/// Checks a raw measurement: finite (1a), then in range (1b).
#[inline(always)]
fn measurement_fault<T: Scalar>(m: &Mats<'_, T>, y: &[T]) -> Option<Fault> {
    if !all_finite(y) {
        return Some(Fault::NonFiniteMeasurement);
    }
    if let Some((lo, hi)) = m.range {
        let inside = y.iter().zip(lo).zip(hi).fold(true, |ok, ((&v, &l), &h)| ok & (v >= l) & (v <= h));
        if !inside {
            return Some(Fault::OutOfRange);
        }
    }
    None
}

/// The gate (1c): `e = ỹ − C x − D ũ`, every `|e_i| <= gate` (a NaN entry fails).
#[inline(always)]
fn gate_fault<T: Scalar>(m: &Mats<'_, T>, yd: &[T], x: &[T], ud: &[T], e: &mut [T]) -> Option<Fault> {
    if m.gate.partial_cmp(&T::ZERO) != Some(core::cmp::Ordering::Greater) {
        return None;
    }
    e.copy_from_slice(yd);
    mv_sub(e, m.c, x);
    mv_sub(e, m.d, ud);
    let gate = m.gate;
    if e.iter().fold(true, |ok, v| ok & (v.abs() <= gate)) {
        None
    } else {
        Some(Fault::InnovationGate)
    }
}

/// `out = (acc0 + acc1) + inputs`, the fused predictor update from `x`.
#[inline(always)]
fn fused<T: Scalar>(
    m: &Mats<'_, T>,
    x: &[T],
    yd: &[T],
    ud: &[T],
    out: &mut [T],
    acc1: &mut [T],
    inputs: &mut [T],
) {
    out.copy_from_slice(m.drift);
    acc1.fill(T::ZERO);
    mv_add_2(out, acc1, m.f, x);
    inputs.fill(T::ZERO);
    mv_add(inputs, m.gain, yd);
    mv_add(inputs, m.g, ud);
    for ((o, &a1), &inp) in out.iter_mut().zip(acc1.iter()).zip(inputs.iter()) {
        *o = (*o + a1) + inp;
    }
}

/// `out = Ad x + Bd ũ + w`.
#[inline(always)]
fn propagate<T: Scalar>(m: &Mats<'_, T>, x: &[T], ud: &[T], out: &mut [T]) {
    out.copy_from_slice(m.drift);
    mv_add(out, m.a, x);
    mv_add(out, m.b, ud);
}

/// Current form: `out = (I − M C) x + M ỹ − M D ũ`.
#[inline(always)]
fn correction<T: Scalar>(m: &Mats<'_, T>, x: &[T], yd: &[T], ud: &[T], out: &mut [T]) {
    out.fill(T::ZERO);
    mv_add(out, m.f, x);
    mv_add(out, m.gain, yd);
    mv_sub(out, m.g, ud);
}

/// Commits `new` unless it has a non-finite entry (rule 4); the status carries `fault` otherwise.
#[inline(always)]
fn commit<T: Scalar>(xhat: &mut [T], new: &[T], fault: Option<Fault>) -> StepStatus {
    if !all_finite(new) {
        return StepStatus::Rejected(Fault::Diverged);
    }
    xhat.copy_from_slice(new);
    match fault {
        None => StepStatus::Accepted,
        Some(f) => StepStatus::Rejected(f),
    }
}

/// `update(y, u)`: one step with the measurement and the input of the same sample.
#[inline(always)]
pub(crate) fn update<T: Scalar>(
    m: &Mats<'_, T>,
    s: &mut State<'_, T>,
    w: &mut Scratch<'_, T>,
    y: &[T],
    u: &[T],
) -> StepStatus {
    if !all_finite(u) {
        let st = StepStatus::Rejected(Fault::NonFiniteInput);
        s.health.record(st);
        return st;
    }
    sub_into(w.ud, u, m.u0);
    let mut fault = measurement_fault(m, y);
    if fault.is_none() {
        sub_into(w.yd, y, m.y0);
    }
    let status = match m.form {
        ObserverForm::Predictor => {
            if fault.is_none() {
                fault = gate_fault(m, w.yd, s.xhat, w.ud, w.e);
            }
            if fault.is_none() {
                fused(m, s.xhat, w.yd, w.ud, w.p0, w.p1, w.p2);
            } else {
                propagate(m, s.xhat, w.ud, w.p0);
            }
            commit(s.xhat, w.p0, fault)
        }
        ObserverForm::Current => {
            if *s.posterior {
                propagate(m, s.xhat, s.u_applied, w.p0);
            } else {
                w.p0.copy_from_slice(s.xhat);
            }
            if fault.is_none() {
                fault = gate_fault(m, w.yd, w.p0, w.ud, w.e);
            }
            if fault.is_none() {
                correction(m, w.p0, w.yd, w.ud, w.p1);
                commit(s.xhat, w.p1, fault)
            } else {
                commit(s.xhat, w.p0, fault)
            }
        }
    };
    if status != StepStatus::Rejected(Fault::Diverged) {
        s.u_applied.copy_from_slice(w.ud);
        *s.posterior = true;
    }
    *s.pending = false;
    s.health.record(status);
    status
}

/// `correct(y)`. Predictor form: checks (1a, 1b) and stores the measurement for the next
/// `predict`, which applies the gate and decides. Current form: corrects at once with the held
/// input's feed-through.
#[inline(always)]
pub(crate) fn correct<T: Scalar>(
    m: &Mats<'_, T>,
    s: &mut State<'_, T>,
    w: &mut Scratch<'_, T>,
    y: &[T],
) -> StepStatus {
    let mut fault = measurement_fault(m, y);
    match m.form {
        ObserverForm::Predictor => {
            if let Some(f) = fault {
                *s.pending = false;
                let st = StepStatus::Rejected(f);
                s.health.record(st);
                return st;
            }
            sub_into(s.y_pending, y, m.y0);
            *s.pending = true;
            StepStatus::Accepted
        }
        ObserverForm::Current => {
            if fault.is_none() {
                sub_into(w.yd, y, m.y0);
                fault = gate_fault(m, w.yd, s.xhat, s.u_applied, w.e);
            }
            let status = match fault {
                None => {
                    correction(m, s.xhat, w.yd, s.u_applied, w.p1);
                    commit(s.xhat, w.p1, None)
                }
                Some(f) => StepStatus::Rejected(f),
            };
            *s.posterior = true;
            s.health.record(status);
            status
        }
    }
}

/// `predict(u)`: advances one sample with the input applied over it.
#[inline(always)]
pub(crate) fn predict<T: Scalar>(
    m: &Mats<'_, T>,
    s: &mut State<'_, T>,
    w: &mut Scratch<'_, T>,
    u: &[T],
) -> StepStatus {
    let decides = m.form == ObserverForm::Predictor && *s.pending;
    *s.pending = false;
    let status = if !all_finite(u) {
        StepStatus::Rejected(Fault::NonFiniteInput)
    } else {
        sub_into(w.ud, u, m.u0);
        let mut fault = None;
        if decides {
            fault = gate_fault(m, s.y_pending, s.xhat, w.ud, w.e);
        }
        if decides && fault.is_none() {
            fused(m, s.xhat, s.y_pending, w.ud, w.p0, w.p1, w.p2);
        } else {
            propagate(m, s.xhat, w.ud, w.p0);
        }
        let status = commit(s.xhat, w.p0, fault);
        if status != StepStatus::Rejected(Fault::Diverged) {
            s.u_applied.copy_from_slice(w.ud);
            *s.posterior = false;
        }
        status
    };
    if decides {
        s.health.record(status);
    } else {
        s.health.note(status);
    }
    status
}

/// `reinitialize(y)`: `x̃ ← R (y − y0)` (rule 6), then as after `reset`.
#[inline(always)]
pub(crate) fn reinitialize<T: Scalar>(
    m: &Mats<'_, T>,
    s: &mut State<'_, T>,
    w: &mut Scratch<'_, T>,
    r: Option<&[T]>,
    y: &[T],
) -> StepStatus {
    let status = match r {
        None => StepStatus::Rejected(Fault::NoReinitMatrix),
        Some(_) if !all_finite(y) => StepStatus::Rejected(Fault::NonFiniteMeasurement),
        Some(r) => {
            sub_into(w.yd, y, m.y0);
            w.p0.fill(T::ZERO);
            mv_add(w.p0, r, w.yd);
            commit(s.xhat, w.p0, None)
        }
    };
    if status.is_accepted() {
        s.u_applied.fill(T::ZERO);
        s.y_pending.fill(T::ZERO);
        *s.pending = false;
        *s.posterior = false;
        s.health.consecutive_rejected = 0;
    } else {
        s.health.note(status);
    }
    status
}

/// Raw restart: `x̃ ← xhat0 − x0`, no pending measurement, held input `u0`.
#[inline(always)]
pub(crate) fn reset<T: Scalar>(s: &mut State<'_, T>, x0: &[T], xhat0: &[T]) {
    sub_into(s.xhat, xhat0, x0);
    s.u_applied.fill(T::ZERO);
    s.y_pending.fill(T::ZERO);
    *s.pending = false;
    *s.posterior = false;
}

/// The controller's command `u = u0 − K x̃`, clipped to `[lower, upper]`; `k` column-major NU x NX.
#[inline(always)]
pub(crate) fn control<T: Scalar>(
    k: &[T],
    lower: &[T],
    upper: &[T],
    u0: &[T],
    xhat: &[T],
    u: &mut [T],
    saturated: &mut [bool],
) {
    u.fill(T::ZERO);
    mv_sub(u, k, xhat);
    for ((((ui, &u0i), &lo), &hi), sat) in
        u.iter_mut().zip(u0).zip(lower).zip(upper).zip(saturated.iter_mut())
    {
        let mut v = u0i + *ui;
        *sat = false;
        if v > hi {
            v = hi;
            *sat = true;
        } else if v < lo {
            v = lo;
            *sat = true;
        }
        *ui = v;
    }
}

/// The status of a controller step from its `correct` and `predict` parts: the later fault wins.
#[inline(always)]
pub(crate) fn combine(correct: StepStatus, predict: StepStatus) -> StepStatus {
    if predict.is_accepted() {
        correct
    } else {
        predict
    }
}
