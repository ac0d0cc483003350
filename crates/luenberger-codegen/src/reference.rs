//! A run-time-sized mirror of the generated step: the same stored matrices, the same operation
//! order, and the fault policy. It computes the expected values of each generated self-test, and
//! the tests check it against `luenberger-runtime` bit for bit on finite data.

use crate::spec::Spec;
use luenberger::ObserverForm;
use luenberger_runtime::Scalar;

/// The status of one step (the fault policy's item 7), with the code every target uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[repr(u8)]
pub enum Status {
    /// The measurement (if any) was used.
    Accepted = 0,
    /// A measurement entry is NaN or infinite.
    NonFiniteMeasurement = 1,
    /// A measurement entry is outside the configured range.
    OutOfRange = 2,
    /// An innovation entry exceeds the configured gate.
    InnovationGate = 3,
    /// An input entry is NaN or infinite: the estimate is unchanged.
    NonFiniteInput = 4,
    /// The new estimate was not finite: the previous one is kept.
    Diverged = 5,
}

impl Status {
    /// The integer code of the generated code (`0` accepted, `1..=5` the faults in order).
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// The health counters of the fault policy (saturating `u32`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Health {
    /// Measurements used.
    pub accepted: u32,
    /// Measurements rejected.
    pub rejected: u32,
    /// Measurements rejected since the last accepted one (or the last reinitialisation).
    pub consecutive_rejected: u32,
    /// The latest fault, `None` when none has happened since the last clear.
    pub last_fault: Option<Status>,
}

/// Row-major matrix in the scalar type of the target.
#[derive(Debug, Clone)]
struct Mat<T> {
    rows: usize,
    cols: usize,
    v: Vec<T>,
}

impl<T: Scalar> Mat<T> {
    fn from_rows(rows: &[Vec<f64>], cols: usize) -> Self {
        Mat { rows: rows.len(), cols, v: rows.iter().flatten().map(|&x| T::from_f64(x)).collect() }
    }
    #[inline]
    fn at(&self, i: usize, j: usize) -> T {
        self.v[i * self.cols + j]
    }
}

fn vecf<T: Scalar>(v: &[f64]) -> Vec<T> {
    v.iter().map(|&x| T::from_f64(x)).collect()
}

/// The observer (and, when the spec has one, the controller) of a [`Spec`], stepped exactly as the
/// generated code steps it.
#[derive(Debug, Clone)]
pub struct Reference<T> {
    form: ObserverForm,
    a: Mat<T>,
    b: Mat<T>,
    c: Mat<T>,
    d: Mat<T>,
    gain: Mat<T>,
    f: Mat<T>,
    g: Mat<T>,
    r: Mat<T>,
    k: Option<Mat<T>>,
    lower: Vec<T>,
    upper: Vec<T>,
    x0: Vec<T>,
    u0: Vec<T>,
    y0: Vec<T>,
    drift: Vec<T>,
    y_min: Option<Vec<T>>,
    y_max: Option<Vec<T>>,
    gate: Option<T>,
    xhat: Vec<T>,
    u_applied: Vec<T>,
    y_pending: Vec<T>,
    pending: bool,
    posterior: bool,
    health: Health,
}

fn finite<T: Scalar>(v: &[T]) -> bool {
    v.iter().all(|x| x.finite())
}

impl<T: Scalar> Reference<T> {
    /// The observer of `spec`, every stored matrix rounded once from its `f64` value.
    pub fn new(spec: &Spec) -> Self {
        let (nx, nu, ny) = (spec.nx, spec.nu, spec.ny);
        let (lower, upper, k) = match &spec.controller {
            Some(c) => (vecf(&c.lower), vecf(&c.upper), Some(Mat::from_rows(&c.k, nx))),
            None => (Vec::new(), Vec::new(), None),
        };
        Reference {
            form: spec.form,
            a: Mat::from_rows(&spec.a, nx),
            b: Mat::from_rows(&spec.b, nu),
            c: Mat::from_rows(&spec.c, nx),
            d: Mat::from_rows(&spec.d, nu),
            gain: Mat::from_rows(&spec.gain, ny),
            f: Mat::from_rows(&spec.f, nx),
            g: Mat::from_rows(&spec.g, nu),
            r: Mat::from_rows(&spec.r, ny),
            k,
            lower,
            upper,
            x0: vecf(&spec.x0),
            u0: vecf(&spec.u0),
            y0: vecf(&spec.y0),
            drift: vecf(&spec.drift),
            y_min: spec.faults.y_min.as_deref().map(vecf),
            y_max: spec.faults.y_max.as_deref().map(vecf),
            gate: spec.faults.gate.map(T::from_f64),
            xhat: vec![T::ZERO; nx],
            u_applied: vec![T::ZERO; nu],
            y_pending: vec![T::ZERO; ny],
            pending: false,
            posterior: false,
            health: Health::default(),
        }
    }

    fn sub(a: &[T], b: &[T]) -> Vec<T> {
        a.iter().zip(b).map(|(&x, &y)| x - y).collect()
    }

    /// Restarts from the raw estimate `x`.
    pub fn reset(&mut self, x: &[T]) {
        self.xhat = Self::sub(x, &self.x0);
        self.u_applied.iter_mut().for_each(|v| *v = T::ZERO);
        self.y_pending.iter_mut().for_each(|v| *v = T::ZERO);
        self.pending = false;
        self.posterior = false;
    }

    /// The raw estimate.
    pub fn estimate(&self) -> Vec<T> {
        self.x0.iter().zip(&self.xhat).map(|(&a, &b)| a + b).collect()
    }

    /// The health counters.
    pub fn health(&self) -> Health {
        self.health
    }

    /// `Ad x + Bd ud + w`.
    fn propagate(&self, x: &[T], ud: &[T]) -> Vec<T> {
        (0..x.len())
            .map(|i| {
                let mut s = self.drift[i];
                for j in 0..x.len() {
                    s = s + self.a.at(i, j) * x[j];
                }
                for j in 0..ud.len() {
                    s = s + self.b.at(i, j) * ud[j];
                }
                s
            })
            .collect()
    }

    /// `(F x + w) + (L yd + G ud)` with the state product in two chains (even, odd columns).
    fn fused(&self, yd: &[T], ud: &[T]) -> Vec<T> {
        let n = self.xhat.len();
        (0..n)
            .map(|i| {
                let mut s0 = self.drift[i];
                let mut s1 = T::ZERO;
                let mut j = 0;
                while j + 1 < n {
                    s0 = s0 + self.f.at(i, j) * self.xhat[j];
                    s1 = s1 + self.f.at(i, j + 1) * self.xhat[j + 1];
                    j += 2;
                }
                if j < n {
                    s0 = s0 + self.f.at(i, j) * self.xhat[j];
                }
                let mut t = T::ZERO;
                for j in 0..yd.len() {
                    t = t + self.gain.at(i, j) * yd[j];
                }
                for j in 0..ud.len() {
                    t = t + self.g.at(i, j) * ud[j];
                }
                (s0 + s1) + t
            })
            .collect()
    }

    /// Current form: `F x + M yd − G ud`.
    fn correction(&self, x: &[T], yd: &[T], ud: &[T]) -> Vec<T> {
        (0..x.len())
            .map(|i| {
                let mut s = T::ZERO;
                for j in 0..x.len() {
                    s = s + self.f.at(i, j) * x[j];
                }
                for j in 0..yd.len() {
                    s = s + self.gain.at(i, j) * yd[j];
                }
                for j in 0..ud.len() {
                    s = s - self.g.at(i, j) * ud[j];
                }
                s
            })
            .collect()
    }

    /// The fault checks of a measurement against the state `x` it would correct.
    fn check(&mut self, y: &[T], yd: &[T], x: &[T], ud: &[T]) -> Status {
        let mut status = Status::Accepted;
        if !finite(y) {
            status = Status::NonFiniteMeasurement;
        } else if let (Some(lo), Some(hi)) = (&self.y_min, &self.y_max) {
            if (0..y.len()).any(|i| !(lo[i] <= y[i] && y[i] <= hi[i])) {
                status = Status::OutOfRange;
            }
        }
        if status == Status::Accepted {
            if let Some(gate) = self.gate {
                for i in 0..yd.len() {
                    let mut e = yd[i];
                    for j in 0..x.len() {
                        e = e - self.c.at(i, j) * x[j];
                    }
                    for j in 0..ud.len() {
                        e = e - self.d.at(i, j) * ud[j];
                    }
                    if !(e <= gate && -gate <= e) {
                        status = Status::InnovationGate;
                    }
                }
            }
        }
        let h = &mut self.health;
        if status == Status::Accepted {
            h.accepted = h.accepted.saturating_add(1);
            h.consecutive_rejected = 0;
        } else {
            h.rejected = h.rejected.saturating_add(1);
            h.consecutive_rejected = h.consecutive_rejected.saturating_add(1);
            h.last_fault = Some(status);
        }
        status
    }

    /// Keeps `next` unless it is not finite (then the fault is `Diverged`).
    fn commit(&mut self, next: Vec<T>, status: Status) -> Status {
        if finite(&next) {
            self.xhat = next;
            status
        } else {
            self.health.last_fault = Some(Status::Diverged);
            Status::Diverged
        }
    }

    /// One observer step with the raw measurement and input of the same sample.
    pub fn update(&mut self, y: &[T], u: &[T]) -> Status {
        if !finite(u) {
            self.health.last_fault = Some(Status::NonFiniteInput);
            return Status::NonFiniteInput;
        }
        let yd = Self::sub(y, &self.y0);
        let ud = Self::sub(u, &self.u0);
        let out = match self.form {
            ObserverForm::Predictor => {
                let x = self.xhat.clone();
                let s = self.check(y, &yd, &x, &ud);
                let next = if s == Status::Accepted { self.fused(&yd, &ud) } else { self.propagate(&x, &ud) };
                self.commit(next, s)
            }
            ObserverForm::Current => {
                let xbar = if self.posterior {
                    self.propagate(&self.xhat, &self.u_applied)
                } else {
                    self.xhat.clone()
                };
                let s = self.check(y, &yd, &xbar, &ud);
                let next = if s == Status::Accepted { self.correction(&xbar, &yd, &ud) } else { xbar };
                let out = self.commit(next, s);
                if out != Status::Diverged {
                    self.posterior = true;
                }
                out
            }
        };
        if out != Status::Diverged {
            self.u_applied = ud;
            self.pending = false;
        }
        out
    }

    /// The first half of a split step: the raw measurement of the current sample.
    pub fn correct(&mut self, y: &[T]) -> Status {
        let yd = Self::sub(y, &self.y0);
        let ud = self.u_applied.clone();
        let x = self.xhat.clone();
        let s = self.check(y, &yd, &x, &ud);
        match self.form {
            ObserverForm::Predictor => {
                self.pending = s == Status::Accepted;
                if self.pending {
                    self.y_pending = yd;
                }
                s
            }
            ObserverForm::Current => {
                let out = if s == Status::Accepted {
                    let next = self.correction(&x, &yd, &ud);
                    self.commit(next, s)
                } else {
                    s
                };
                self.posterior = true;
                out
            }
        }
    }

    /// The second half of a split step: advance with the raw input applied over the sample.
    pub fn predict(&mut self, u: &[T]) -> Status {
        if !finite(u) {
            self.health.last_fault = Some(Status::NonFiniteInput);
            return Status::NonFiniteInput;
        }
        let ud = Self::sub(u, &self.u0);
        let next = if self.form == ObserverForm::Predictor && self.pending {
            let yd = self.y_pending.clone();
            self.fused(&yd, &ud)
        } else {
            self.propagate(&self.xhat, &ud)
        };
        let out = self.commit(next, Status::Accepted);
        if out != Status::Diverged {
            self.u_applied = ud;
            self.pending = false;
            self.posterior = false;
        }
        out
    }

    /// `x̂ = x0 + R (y − y0)`; a non-finite `y` is refused.
    pub fn reinitialize(&mut self, y: &[T]) -> Status {
        if !finite(y) {
            self.health.last_fault = Some(Status::NonFiniteMeasurement);
            return Status::NonFiniteMeasurement;
        }
        let yd = Self::sub(y, &self.y0);
        self.xhat = (0..self.xhat.len())
            .map(|i| {
                let mut s = T::ZERO;
                for j in 0..yd.len() {
                    s = s + self.r.at(i, j) * yd[j];
                }
                s
            })
            .collect();
        self.health.consecutive_rejected = 0;
        self.pending = false;
        self.posterior = false;
        Status::Accepted
    }

    /// The controller's command `u0 − K x̂_dev`, saturated, with the clipped inputs.
    ///
    /// # Panics
    /// Never for a spec with a controller; an observer-only spec gives an empty command.
    pub fn control(&self) -> (Vec<T>, Vec<bool>) {
        let Some(k) = &self.k else { return (Vec::new(), Vec::new()) };
        let mut u = Vec::with_capacity(k.rows);
        let mut sat = Vec::with_capacity(k.rows);
        for i in 0..k.rows {
            let mut s = T::ZERO;
            for j in 0..k.cols {
                s = s - k.at(i, j) * self.xhat[j];
            }
            let mut v = self.u0[i] + s;
            let mut clipped = false;
            if v > self.upper[i] {
                v = self.upper[i];
                clipped = true;
            } else if v < self.lower[i] {
                v = self.lower[i];
                clipped = true;
            }
            u.push(v);
            sat.push(clipped);
        }
        (u, sat)
    }

    /// One controller period: `correct(y)`, the command, `predict(u)`.
    pub fn step(&mut self, y: &[T]) -> (Status, Vec<T>, Vec<bool>) {
        let s1 = self.correct(y);
        let (u, sat) = self.control();
        let s2 = self.predict(&u);
        (if s1 != Status::Accepted { s1 } else { s2 }, u, sat)
    }
}
