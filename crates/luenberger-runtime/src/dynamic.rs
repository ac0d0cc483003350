//! Run-time-sized observer and observer-based controller (cargo feature `alloc`).
//!
//! Same equations, same fault policy and the same arithmetic in the same order as the
//! fixed-size [`Observer`](crate::Observer) and [`ObserverController`](crate::ObserverController):
//! both run the one step implementation of this crate over slices, so on the same data the two
//! agree bit for bit. Storage (matrices, state and the step's scratch) is allocated once, in
//! `try_new`; the step never allocates.
//!
//! Matrices are given as flat row-major slices with their sizes in [`DynModel`]. A slice of the
//! wrong length at a step call is not a panic: the step does nothing and returns
//! [`StepStatus::Rejected`]`(`[`Fault::Shape`]`)`.

use alloc::vec::Vec;

use crate::error::RuntimeError;
use crate::fault::{Fault, Health, StepStatus};
use crate::kernels::add_into;
use crate::observer::{check_gate, check_range, ObserverForm};
use crate::scalar::Scalar;
use crate::step::{self, Mats, Scratch, State};

/// A discrete model in deviation coordinates with run-time sizes: flat row-major slices
/// `a` (nx x nx), `b` (nx x nu), `c` (ny x nx), `d` (ny x nu).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynModel<'a, T> {
    /// Number of states.
    pub nx: usize,
    /// Number of inputs.
    pub nu: usize,
    /// Number of outputs.
    pub ny: usize,
    /// Ad, row-major.
    pub a: &'a [T],
    /// Bd, row-major.
    pub b: &'a [T],
    /// C, row-major.
    pub c: &'a [T],
    /// D, row-major.
    pub d: &'a [T],
}

/// The operating point `(x0, u0, y0)` and drift (see [`OperatingPoint`](crate::OperatingPoint)),
/// as slices of nx, nu, ny, nx entries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynOperatingPoint<'a, T> {
    /// State at the point.
    pub x: &'a [T],
    /// Input at the point.
    pub u: &'a [T],
    /// Output at the point.
    pub y: &'a [T],
    /// `x[k+1] − x0` at the point, zero at an equilibrium.
    pub drift: &'a [T],
}

/// Per-input saturation bounds in raw units (nu entries each); an absent bound is `∓∞`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynInputLimits<'a, T> {
    /// Lower bounds.
    pub lower: &'a [T],
    /// Upper bounds.
    pub upper: &'a [T],
}

/// `n` copies of `v`, or [`RuntimeError::Allocation`] instead of an abort.
fn buffer<T: Copy>(n: usize, v: T) -> Result<Vec<T>, RuntimeError> {
    let mut out = Vec::new();
    out.try_reserve_exact(n).map_err(|_| RuntimeError::Allocation { entries: n })?;
    out.resize(n, v);
    Ok(out)
}

/// `rows * cols`, or [`RuntimeError::Allocation`] when it overflows.
fn entries(rows: usize, cols: usize) -> Result<usize, RuntimeError> {
    rows.checked_mul(cols).ok_or(RuntimeError::Allocation { entries: usize::MAX })
}

/// Checks a flat row-major `rows x cols` slice: length, then finiteness.
fn check_flat<T: Scalar>(what: &'static str, m: &[T], rows: usize, cols: usize) -> Result<(), RuntimeError> {
    let expected = entries(rows, cols)?;
    if m.len() != expected {
        return Err(RuntimeError::Length { what, expected, actual: m.len() });
    }
    if let Some(at) = m.iter().position(|v| !v.finite()) {
        return Err(RuntimeError::NonFinite { what, row: at / cols.max(1), col: at % cols.max(1) });
    }
    Ok(())
}

/// Row-major `rows x cols` to column-major storage.
fn columns<T: Scalar>(m: &[T], rows: usize, cols: usize) -> Result<Vec<T>, RuntimeError> {
    let mut out = buffer(entries(rows, cols)?, T::ZERO)?;
    for i in 0..rows {
        for j in 0..cols {
            out[j * rows + i] = m[i * cols + j];
        }
    }
    Ok(out)
}

fn copied<T: Copy>(v: &[T]) -> Result<Vec<T>, RuntimeError> {
    let mut out = Vec::new();
    out.try_reserve_exact(v.len()).map_err(|_| RuntimeError::Allocation { entries: v.len() })?;
    out.extend_from_slice(v);
    Ok(out)
}

fn cast<T: Scalar, U: Scalar>(v: &[T]) -> Vec<U> {
    v.iter().map(|x| U::from_f64(x.to_f64())).collect()
}

/// The step's scratch, allocated once.
#[derive(Debug, Clone, PartialEq)]
struct Work<T> {
    yd: Vec<T>,
    ud: Vec<T>,
    e: Vec<T>,
    p0: Vec<T>,
    p1: Vec<T>,
    p2: Vec<T>,
}

impl<T: Scalar> Work<T> {
    fn new(nx: usize, nu: usize, ny: usize) -> Result<Self, RuntimeError> {
        Ok(Work {
            yd: buffer(ny, T::ZERO)?,
            ud: buffer(nu, T::ZERO)?,
            e: buffer(ny, T::ZERO)?,
            p0: buffer(nx, T::ZERO)?,
            p1: buffer(nx, T::ZERO)?,
            p2: buffer(nx, T::ZERO)?,
        })
    }

    fn view(&mut self) -> Scratch<'_, T> {
        Scratch {
            yd: &mut self.yd,
            ud: &mut self.ud,
            e: &mut self.e,
            p0: &mut self.p0,
            p1: &mut self.p1,
            p2: &mut self.p2,
        }
    }
}

/// A full-order Luenberger observer with sizes chosen at run time: the run-time-sized twin of
/// [`Observer`](crate::Observer), with the same equations, split step, operating point and fault
/// policy (see there and the crate documentation), and the same arithmetic bit for bit.
///
/// When to use: sizes not known at compile time (Python, configuration-driven tools, the
/// simulation). For a fixed robot in a real-time loop the fixed-size type is faster and needs no
/// allocator.
///
/// # Examples
/// ```
/// use luenberger_runtime::{DynModel, DynObserver, ObserverForm, StepStatus};
/// // Drake's LuenbergerObserver test data (row-major).
/// let model = DynModel {
///     nx: 3, nu: 1, ny: 2,
///     a: &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0],
///     b: &[10.0, 11.0, 12.0],
///     c: &[16.0, 17.0, 18.0, 19.0, 20.0, 21.0],
///     d: &[22.0, 23.0],
/// };
/// let l = [24.0, 25.0, 26.0, 27.0, 28.0, 29.0];
/// let mut obs = DynObserver::<f64>::try_new(ObserverForm::Predictor, &model, &l, None)?;
/// obs.reset(&[1.0, 2.0, 3.0]);
/// assert_eq!(obs.update(&[5.0, 6.0], &[4.0]), StepStatus::Accepted);
/// assert_eq!(obs.estimate(), &[-9634.0, -10402.0, -11170.0]);
/// // A slice of the wrong length is a status, not a panic.
/// assert!(!obs.update(&[5.0], &[4.0]).is_accepted());
/// # Ok::<(), luenberger_runtime::RuntimeError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DynObserver<T> {
    nx: usize,
    nu: usize,
    ny: usize,
    form: ObserverForm,
    /// Column-major matrices, as in the fixed-size type.
    a: Vec<T>,
    b: Vec<T>,
    gain: Vec<T>,
    f: Vec<T>,
    g: Vec<T>,
    c: Vec<T>,
    d: Vec<T>,
    reinit: Option<Vec<T>>,
    range: Option<(Vec<T>, Vec<T>)>,
    gate: T,
    health: Health,
    x0: Vec<T>,
    u0: Vec<T>,
    y0: Vec<T>,
    drift: Vec<T>,
    xhat: Vec<T>,
    /// `x0 + xhat`, refreshed after every call that changes the estimate.
    xraw: Vec<T>,
    u_applied: Vec<T>,
    y_pending: Vec<T>,
    pending: bool,
    posterior: bool,
    work: Work<T>,
}

impl<T: Scalar> DynObserver<T> {
    /// Builds an observer from a discrete model (deviation coordinates), its gain (`L` for
    /// [`ObserverForm::Predictor`], `M` for [`ObserverForm::Current`], nx x ny, row-major) and the operating point
    /// (`None`: the origin). The estimate starts at `x0`. Products `Ad − L C`, `Bd − L D` (or
    /// `I − M C`, `M D`) are formed here in `T`, in the same order as the fixed-size constructor.
    ///
    /// # Errors
    /// [`RuntimeError::Dimension`] for `nx = 0`; [`RuntimeError::Length`] for a slice that does
    /// not match the sizes; [`RuntimeError::NonFinite`] naming the first NaN or infinite entry;
    /// [`RuntimeError::Allocation`] when the storage cannot be allocated.
    pub fn try_new(
        form: ObserverForm,
        model: &DynModel<'_, T>,
        gain: &[T],
        op: Option<&DynOperatingPoint<'_, T>>,
    ) -> Result<Self, RuntimeError> {
        let DynModel { nx, nu, ny, a, b, c, d } = *model;
        if nx == 0 {
            return Err(RuntimeError::Dimension {
                what: "run-time-sized observer: number of states",
                expected_rows: 1,
                expected_cols: 1,
                actual_rows: 0,
                actual_cols: 1,
            });
        }
        check_flat("A", a, nx, nx)?;
        check_flat("B", b, nx, nu)?;
        check_flat("C", c, ny, nx)?;
        check_flat("D", d, ny, nu)?;
        check_flat("observer gain", gain, nx, ny)?;
        let (x0, u0, y0, drift) = match op {
            Some(op) => {
                check_flat("operating point x0", op.x, nx, 1)?;
                check_flat("operating point u0", op.u, nu, 1)?;
                check_flat("operating point y0", op.y, ny, 1)?;
                check_flat("operating point drift", op.drift, nx, 1)?;
                (copied(op.x)?, copied(op.u)?, copied(op.y)?, copied(op.drift)?)
            }
            None => (buffer(nx, T::ZERO)?, buffer(nu, T::ZERO)?, buffer(ny, T::ZERO)?, buffer(nx, T::ZERO)?),
        };
        // f = A − L C (predictor) or I − M C (current); g = B − L D or M D; column-major. The
        // loops and sums are those of the `const fn` constructor (construct.rs).
        let mut f = buffer(entries(nx, nx)?, T::ZERO)?;
        let mut g = buffer(entries(nx, nu)?, T::ZERO)?;
        for i in 0..nx {
            for j in 0..nx {
                let mut lc = T::ZERO;
                for k in 0..ny {
                    lc = lc + gain[i * ny + k] * c[k * nx + j];
                }
                f[j * nx + i] = match form {
                    ObserverForm::Predictor => a[i * nx + j] - lc,
                    ObserverForm::Current => (if i == j { T::ONE } else { T::ZERO }) - lc,
                };
            }
            for j in 0..nu {
                let mut ld = T::ZERO;
                for k in 0..ny {
                    ld = ld + gain[i * ny + k] * d[k * nu + j];
                }
                g[j * nx + i] = match form {
                    ObserverForm::Predictor => b[i * nu + j] - ld,
                    ObserverForm::Current => ld,
                };
            }
        }
        let xraw = copied(&x0)?;
        Ok(DynObserver {
            nx,
            nu,
            ny,
            form,
            a: columns(a, nx, nx)?,
            b: columns(b, nx, nu)?,
            gain: columns(gain, nx, ny)?,
            f,
            g,
            c: columns(c, ny, nx)?,
            d: columns(d, ny, nu)?,
            reinit: None,
            range: None,
            gate: T::ZERO,
            health: Health::new(),
            x0,
            u0,
            y0,
            drift,
            xhat: buffer(nx, T::ZERO)?,
            xraw,
            u_applied: buffer(nu, T::ZERO)?,
            y_pending: buffer(ny, T::ZERO)?,
            pending: false,
            posterior: false,
            work: Work::new(nx, nu, ny)?,
        })
    }

    /// The observer with the re-initialisation matrix `R` (nx x ny, row-major) used by
    /// [`reinitialize`](Self::reinitialize); see [`Observer::with_reinit`](crate::Observer::with_reinit).
    ///
    /// # Errors
    /// [`RuntimeError::Length`] or [`RuntimeError::NonFinite`] for a bad `r`.
    pub fn with_reinit(mut self, r: &[T]) -> Result<Self, RuntimeError> {
        check_flat("re-initialisation matrix R", r, self.nx, self.ny)?;
        self.reinit = Some(columns(r, self.nx, self.ny)?);
        Ok(self)
    }

    #[inline(always)]
    fn views(&mut self) -> (Mats<'_, T>, State<'_, T>, Scratch<'_, T>) {
        let m = Mats {
            form: self.form,
            a: &self.a,
            b: &self.b,
            gain: &self.gain,
            f: &self.f,
            g: &self.g,
            c: &self.c,
            d: &self.d,
            u0: &self.u0,
            y0: &self.y0,
            drift: &self.drift,
            range: self.range.as_ref().map(|(lo, hi)| (&lo[..], &hi[..])),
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
        (m, s, self.work.view())
    }

    #[inline(always)]
    fn refresh(&mut self) {
        add_into(&mut self.xraw, &self.x0, &self.xhat);
    }

    /// A shape fault, counted as a rejected measurement when `measured`.
    #[inline(never)]
    fn shape_fault(&mut self, measured: bool) -> StepStatus {
        let st = StepStatus::Rejected(Fault::Shape);
        if measured {
            self.health.record(st);
        } else {
            self.health.note(st);
        }
        st
    }

    /// One step with the raw measurement `y` (ny entries) and input `u` (nu entries) of the same
    /// sample; see [`Observer::update`](crate::Observer::update). Wrong lengths:
    /// [`Fault::Shape`], nothing changes.
    #[inline]
    pub fn update(&mut self, y: &[T], u: &[T]) -> StepStatus {
        if y.len() != self.ny || u.len() != self.nu {
            return self.shape_fault(true);
        }
        let (m, mut s, mut w) = self.views();
        let st = step::update(&m, &mut s, &mut w, y, u);
        self.refresh();
        st
    }

    /// Takes the raw measurement of the current sample; see
    /// [`Observer::correct`](crate::Observer::correct). Wrong length: [`Fault::Shape`].
    #[inline]
    pub fn correct(&mut self, y: &[T]) -> StepStatus {
        if y.len() != self.ny {
            return self.shape_fault(true);
        }
        let (m, mut s, mut w) = self.views();
        let st = step::correct(&m, &mut s, &mut w, y);
        self.refresh();
        st
    }

    /// Advances one sample with the raw input; see [`Observer::predict`](crate::Observer::predict).
    /// Wrong length: [`Fault::Shape`] (a pending predictor-form measurement is then dropped and
    /// counted as rejected).
    #[inline]
    pub fn predict(&mut self, u: &[T]) -> StepStatus {
        if u.len() != self.nu {
            let pending = self.form == ObserverForm::Predictor && self.pending;
            self.pending = false;
            return self.shape_fault(pending);
        }
        let (m, mut s, mut w) = self.views();
        let st = step::predict(&m, &mut s, &mut w, u);
        self.refresh();
        st
    }

    /// Re-initialises from the raw measurement; see
    /// [`Observer::reinitialize`](crate::Observer::reinitialize). Wrong length: [`Fault::Shape`].
    pub fn reinitialize(&mut self, y: &[T]) -> StepStatus {
        if y.len() != self.ny {
            return self.shape_fault(false);
        }
        let r = self.reinit.take();
        let (m, mut s, mut w) = self.views();
        let st = step::reinitialize(&m, &mut s, &mut w, r.as_deref(), y);
        self.reinit = r;
        self.refresh();
        st
    }

    /// Restarts from the raw estimate `xhat0` (nx entries); see
    /// [`Observer::reset`](crate::Observer::reset).
    ///
    /// # Errors
    /// [`RuntimeError::Length`] for a wrong length; [`RuntimeError::NonFinite`] for a NaN or
    /// infinite entry. The observer is then unchanged.
    pub fn reset(&mut self, xhat0: &[T]) -> Result<(), RuntimeError> {
        check_flat("reset estimate", xhat0, self.nx, 1)?;
        let x0 = core::mem::take(&mut self.x0);
        let (_, mut s, _) = self.views();
        step::reset(&mut s, &x0, xhat0);
        self.x0 = x0;
        self.refresh();
        Ok(())
    }

    /// The state estimate in raw coordinates (`x0` added back), nx entries.
    #[inline]
    pub fn estimate(&self) -> &[T] {
        &self.xraw
    }

    /// Copies the raw estimate into `out`.
    ///
    /// # Errors
    /// [`RuntimeError::Length`] unless `out` has nx entries.
    pub fn estimate_into(&self, out: &mut [T]) -> Result<(), RuntimeError> {
        if out.len() != self.nx {
            return Err(RuntimeError::Length {
                what: "estimate output",
                expected: self.nx,
                actual: out.len(),
            });
        }
        out.copy_from_slice(&self.xraw);
        Ok(())
    }

    /// The state estimate in deviation coordinates `x̂ − x0`.
    #[inline]
    pub fn estimate_deviation(&self) -> &[T] {
        &self.xhat
    }

    /// The fault counters.
    pub fn health(&self) -> Health {
        self.health
    }

    /// Zeroes the fault counters.
    pub fn clear_health(&mut self) {
        self.health = Health::new();
    }

    /// Rejects measurements outside `lower[i] <= y[i] <= upper[i]` (raw units).
    ///
    /// # Errors
    /// [`RuntimeError::Length`] for slices that are not ny long; [`RuntimeError::InvalidRange`]
    /// for a NaN bound or `lower > upper`. The observer is then unchanged.
    pub fn set_measurement_range(&mut self, lower: &[T], upper: &[T]) -> Result<(), RuntimeError> {
        for (what, v) in [("measurement range lower", lower), ("measurement range upper", upper)] {
            if v.len() != self.ny {
                return Err(RuntimeError::Length { what, expected: self.ny, actual: v.len() });
            }
        }
        check_range(lower, upper)?;
        self.range = Some((copied(lower)?, copied(upper)?));
        Ok(())
    }

    /// Removes the measurement range.
    pub fn clear_measurement_range(&mut self) {
        self.range = None;
    }

    /// The configured measurement range `(lower, upper)`.
    pub fn measurement_range(&self) -> Option<(&[T], &[T])> {
        self.range.as_ref().map(|(lo, hi)| (&lo[..], &hi[..]))
    }

    /// Sets the innovation gate (`0` removes it); see
    /// [`Observer::set_innovation_gate`](crate::Observer::set_innovation_gate).
    ///
    /// # Errors
    /// [`RuntimeError::InvalidGate`] for a negative or NaN gate.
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

    /// Sizes `(nx, nu, ny)`.
    pub fn sizes(&self) -> (usize, usize, usize) {
        (self.nx, self.nu, self.ny)
    }

    /// The gain (L or M), row-major nx x ny.
    pub fn gain(&self) -> Vec<T> {
        let mut out = Vec::with_capacity(self.gain.len());
        for i in 0..self.nx {
            for j in 0..self.ny {
                out.push(self.gain[j * self.nx + i]);
            }
        }
        out
    }

    /// The same observer in another scalar type, every stored value rounded once (see
    /// [`Observer::cast`](crate::Observer::cast)).
    pub fn cast<U: Scalar>(&self) -> DynObserver<U> {
        let mut out = DynObserver {
            nx: self.nx,
            nu: self.nu,
            ny: self.ny,
            form: self.form,
            a: cast(&self.a),
            b: cast(&self.b),
            gain: cast(&self.gain),
            f: cast(&self.f),
            g: cast(&self.g),
            c: cast(&self.c),
            d: cast(&self.d),
            reinit: self.reinit.as_deref().map(cast),
            range: self.range.as_ref().map(|(lo, hi)| (cast(lo), cast(hi))),
            gate: U::from_f64(self.gate.to_f64()),
            health: self.health,
            x0: cast(&self.x0),
            u0: cast(&self.u0),
            y0: cast(&self.y0),
            drift: cast(&self.drift),
            xhat: cast(&self.xhat),
            xraw: cast(&self.xraw),
            u_applied: cast(&self.u_applied),
            y_pending: cast(&self.y_pending),
            pending: self.pending,
            posterior: self.posterior,
            work: Work {
                yd: cast(&self.work.yd),
                ud: cast(&self.work.ud),
                e: cast(&self.work.e),
                p0: cast(&self.work.p0),
                p1: cast(&self.work.p1),
                p2: cast(&self.work.p2),
            },
        };
        out.refresh();
        out
    }
}

/// The command of one run-time-sized control step, borrowed from the controller's buffers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynControlOutput<'a, T> {
    /// The raw command to apply (after saturation), nu entries.
    pub u: &'a [T],
    /// `saturated[i]` is true when input i was clipped to a bound.
    pub saturated: &'a [bool],
    /// The step's status (see [`ControlOutput::status`](crate::ControlOutput::status)).
    pub status: StepStatus,
}

impl<T> DynControlOutput<'_, T> {
    /// True when any input was clipped.
    pub fn any_saturated(&self) -> bool {
        self.saturated.iter().any(|&s| s)
    }
}

/// A [`DynObserver`] with a state-feedback gain, `u = u0 − K (x̂ − x0)`: the run-time-sized
/// twin of [`ObserverController`](crate::ObserverController), same arithmetic bit for bit.
///
/// # Examples
/// ```
/// use luenberger_runtime::*;
/// let model = DynModel { nx: 1, nu: 1, ny: 1, a: &[1.0], b: &[0.1], c: &[1.0], d: &[0.0] };
/// let obs = DynObserver::<f64>::try_new(ObserverForm::Predictor, &model, &[0.5], None)?;
/// let limits = DynInputLimits { lower: &[-1.0], upper: &[1.0] };
/// let mut ctl = DynObserverController::try_new(obs, &[4.0], Some(&limits))?;
/// let first = ctl.step(&[0.0]); // estimate 0: no command
/// assert_eq!((first.u, first.status), (&[0.0][..], StepStatus::Accepted));
/// ctl.observer_mut().reset(&[1.0])?;
/// let out = ctl.control(); // −4·1 clipped to −1
/// assert_eq!((out.u, out.saturated), (&[-1.0][..], &[true][..]));
/// # Ok::<(), RuntimeError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct DynObserverController<T> {
    observer: DynObserver<T>,
    /// K, column-major nu x nx.
    k: Vec<T>,
    lower: Vec<T>,
    upper: Vec<T>,
    u: Vec<T>,
    saturated: Vec<bool>,
}

impl<T: Scalar> DynObserverController<T> {
    /// Combines an observer with the state-feedback gain `K` (nu x nx, row-major) and optional
    /// saturation bounds.
    ///
    /// # Errors
    /// [`RuntimeError::Length`] / [`RuntimeError::NonFinite`] for a bad `k` or bounds of the
    /// wrong length; [`RuntimeError::InvalidLimits`] for a NaN bound or `lower > upper`.
    pub fn try_new(
        observer: DynObserver<T>,
        k: &[T],
        limits: Option<&DynInputLimits<'_, T>>,
    ) -> Result<Self, RuntimeError> {
        let (nx, nu, _) = observer.sizes();
        check_flat("state-feedback gain K", k, nu, nx)?;
        let (lower, upper) = match limits {
            Some(l) => {
                for (what, v) in [("saturation lower bounds", l.lower), ("saturation upper bounds", l.upper)]
                {
                    if v.len() != nu {
                        return Err(RuntimeError::Length { what, expected: nu, actual: v.len() });
                    }
                }
                for (i, (&lo, &hi)) in l.lower.iter().zip(l.upper).enumerate() {
                    if lo.to_f64().is_nan() || hi.to_f64().is_nan() || lo > hi {
                        return Err(RuntimeError::InvalidLimits { input: i });
                    }
                }
                (copied(l.lower)?, copied(l.upper)?)
            }
            None => (buffer(nu, -T::INFINITY)?, buffer(nu, T::INFINITY)?),
        };
        Ok(DynObserverController {
            k: columns(k, nu, nx)?,
            lower,
            upper,
            u: buffer(nu, T::ZERO)?,
            saturated: buffer(nu, false)?,
            observer,
        })
    }

    /// The command from the current estimate, `u0 − K (x̂ − x0)`, saturated; does not advance the
    /// observer. Status [`StepStatus::Accepted`].
    pub fn control(&mut self) -> DynControlOutput<'_, T> {
        step::control(
            &self.k,
            &self.lower,
            &self.upper,
            &self.observer.u0,
            &self.observer.xhat,
            &mut self.u,
            &mut self.saturated,
        );
        DynControlOutput { u: &self.u, saturated: &self.saturated, status: StepStatus::Accepted }
    }

    /// One control period: takes the raw measurement (ny entries), returns the command to apply
    /// now; see [`ObserverController::step`](crate::ObserverController::step). A `y` of the wrong
    /// length: the observer does not advance, the command is that of the current estimate and the
    /// status is [`Fault::Shape`] (counted as a rejected measurement).
    #[inline]
    pub fn step(&mut self, y: &[T]) -> DynControlOutput<'_, T> {
        if y.len() != self.observer.ny {
            let st = self.observer.shape_fault(true);
            let mut out = self.control();
            out.status = st;
            return out;
        }
        let (m, mut s, mut w) = self.observer.views();
        let first = step::correct(&m, &mut s, &mut w, y);
        step::control(&self.k, &self.lower, &self.upper, m.u0, s.xhat, &mut self.u, &mut self.saturated);
        let second = step::predict(&m, &mut s, &mut w, &self.u);
        self.observer.refresh();
        DynControlOutput { u: &self.u, saturated: &self.saturated, status: step::combine(first, second) }
    }

    /// The observer's fault counters.
    pub fn health(&self) -> Health {
        self.observer.health
    }

    /// The observer inside.
    pub fn observer(&self) -> &DynObserver<T> {
        &self.observer
    }

    /// The observer inside, e.g. to reset it, configure its fault policy or run a split step.
    pub fn observer_mut(&mut self) -> &mut DynObserver<T> {
        &mut self.observer
    }

    /// The same controller in another scalar type (see [`DynObserver::cast`]).
    pub fn cast<U: Scalar>(&self) -> DynObserverController<U> {
        DynObserverController {
            observer: self.observer.cast(),
            k: cast(&self.k),
            lower: cast(&self.lower),
            upper: cast(&self.upper),
            u: cast(&self.u),
            saturated: self.saturated.clone(),
        }
    }
}
