//! Plants the simulation runs the observer against: the discrete linear model, the continuous
//! linear model integrated exactly between samples with the input held (ZOH), and (in
//! `luenberger-robot`) the nonlinear rigid-body arm.

use crate::discretize::{discretize, Method};
use crate::error::{Error, Result};
use crate::model::{ContinuousStateSpace, DiscreteStateSpace};
use nalgebra::{DMatrix, DVector};

/// A plant advanced one control period at a time with its input held (zero-order hold), in raw
/// (not deviation) coordinates.
///
/// Implemented here for linear models ([`DiscreteLinearPlant`], [`ContinuousLinearPlant`]) and in
/// `luenberger-robot` for the nonlinear arm, so the simulation ([`crate::simulate_plant`]) does
/// not depend on the robot crate.
pub trait Plant {
    /// Number of states.
    fn states(&self) -> usize;
    /// Number of inputs.
    fn inputs(&self) -> usize;
    /// Number of outputs.
    fn outputs(&self) -> usize;
    /// The control period (s) one [`Plant::advance`] covers.
    fn ts(&self) -> f64;
    /// Sets the state (raw coordinates).
    ///
    /// # Errors
    /// [`Error::Shape`] for a wrong length, [`Error::NonFinite`] for NaN or infinite entries.
    fn reset(&mut self, x0: &[f64]) -> Result<()>;
    /// The current state.
    fn state(&self) -> &[f64];
    /// The true outputs for the current state and the input `u` (feed-through), written to `y`.
    fn output(&self, u: &[f64], y: &mut [f64]);
    /// Advances one control period with `u` held.
    ///
    /// # Errors
    /// A plant-specific error (e.g. a singular inertia on a robot); blow-up is detected by the
    /// caller from the state's norm.
    fn advance(&mut self, u: &[f64]) -> Result<()>;
    /// Pairs `(output, state)` where the state is the time derivative of the output (the joint
    /// velocity of a measured joint position): the velocities whose estimates are compared
    /// with finite differences of the encoder.
    fn velocity_pairs(&self) -> Vec<(usize, usize)>;
}

pub(crate) fn check_state(what: &'static str, x: &[f64], n: usize) -> Result<()> {
    if x.len() != n {
        return Err(Error::Shape {
            what,
            expected: format!("{n}x1 (one entry per state)"),
            actual_rows: x.len(),
            actual_cols: 1,
        });
    }
    if let Some((i, &v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::NonFinite { what, row: i, col: 0, value: v });
    }
    Ok(())
}

/// `[q; q̇]` pairs of a model with `C = [I 0]`, `n = 2p`, `D = 0` (the project's joint state
/// order); none otherwise.
fn joint_velocity_pairs(c: &DMatrix<f64>, d: &DMatrix<f64>) -> Vec<(usize, usize)> {
    let (p, n) = (c.nrows(), c.ncols());
    if n != 2 * p || d.amax() != 0.0 {
        return Vec::new();
    }
    let is_selector = (0..p).all(|i| (0..n).all(|j| c[(i, j)] == if i == j { 1.0 } else { 0.0 }));
    if is_selector {
        (0..p).map(|i| (i, p + i)).collect()
    } else {
        Vec::new()
    }
}

/// The discrete linear model as a plant:
/// `x[k+1] = x0 + Ad (x[k] − x0) + Bd (u[k] − u0) + w`, `y = y0 + C (x − x0) + D (u − u0)`.
///
/// When to use: the baseline in which the observer error obeys the design's error dynamics
/// exactly (the lesson's experiment).
#[derive(Debug, Clone)]
pub struct DiscreteLinearPlant {
    sys: DiscreteStateSpace,
    x0: DVector<f64>,
    u0: DVector<f64>,
    y0: DVector<f64>,
    w: DVector<f64>,
    x: DVector<f64>,
    dx: DVector<f64>,
    du: DVector<f64>,
}

impl DiscreteLinearPlant {
    /// The plant of `sys`, starting at its operating point (or the origin).
    pub fn new(sys: &DiscreteStateSpace) -> Self {
        let (n, m, p) = (sys.states(), sys.inputs(), sys.outputs());
        let (x0, u0, y0, w) = match sys.operating_point() {
            Some(op) => (op.x.clone(), op.u.clone(), op.y.clone(), op.drift.clone()),
            None => (DVector::zeros(n), DVector::zeros(m), DVector::zeros(p), DVector::zeros(n)),
        };
        DiscreteLinearPlant {
            sys: sys.clone(),
            x: x0.clone(),
            x0,
            u0,
            y0,
            w,
            dx: DVector::zeros(n),
            du: DVector::zeros(m),
        }
    }
}

impl Plant for DiscreteLinearPlant {
    fn states(&self) -> usize {
        self.sys.states()
    }
    fn inputs(&self) -> usize {
        self.sys.inputs()
    }
    fn outputs(&self) -> usize {
        self.sys.outputs()
    }
    fn ts(&self) -> f64 {
        self.sys.ts()
    }
    fn reset(&mut self, x0: &[f64]) -> Result<()> {
        check_state("x0", x0, self.states())?;
        self.x.copy_from_slice(x0);
        Ok(())
    }
    fn state(&self) -> &[f64] {
        self.x.as_slice()
    }
    fn output(&self, u: &[f64], y: &mut [f64]) {
        let dx = &self.x - &self.x0;
        let du = DVector::from_column_slice(u) - &self.u0;
        let out = &self.y0 + self.sys.c() * dx + self.sys.d() * du;
        y.copy_from_slice(out.as_slice());
    }
    fn advance(&mut self, u: &[f64]) -> Result<()> {
        self.dx.copy_from(&self.x);
        self.dx -= &self.x0;
        for i in 0..self.du.len() {
            self.du[i] = u[i] - self.u0[i];
        }
        self.x.copy_from(&self.x0);
        self.x.gemv(1.0, self.sys.a(), &self.dx, 1.0);
        self.x.gemv(1.0, self.sys.b(), &self.du, 1.0);
        self.x += &self.w;
        Ok(())
    }
    fn velocity_pairs(&self) -> Vec<(usize, usize)> {
        joint_velocity_pairs(self.sys.c(), self.sys.d())
    }
}

/// The continuous linear model `ẋ = A (x − x0) + B (u − u0) + drift` integrated exactly over
/// each control period `ts` with the input held (ZOH, by the matrix exponential), so that a
/// design made at one sample time can be tried at another.
///
/// When to use: to run a discrete observer against the continuous plant it was derived from,
/// at the observer's own or another period.
#[derive(Debug, Clone)]
pub struct ContinuousLinearPlant {
    inner: DiscreteLinearPlant,
}

impl ContinuousLinearPlant {
    /// The plant of `sys` sampled every `ts` seconds.
    ///
    /// # Errors
    /// [`Error::SampleTime`] for a non-positive or non-finite `ts`; the errors of
    /// [`crate::discretize::discretize`] (overflow of `e^{A ts}`).
    pub fn new(sys: &ContinuousStateSpace, ts: f64) -> Result<Self> {
        let d = discretize(sys, ts, Method::Zoh)?;
        Ok(ContinuousLinearPlant { inner: DiscreteLinearPlant::new(&d) })
    }
}

impl Plant for ContinuousLinearPlant {
    fn states(&self) -> usize {
        self.inner.states()
    }
    fn inputs(&self) -> usize {
        self.inner.inputs()
    }
    fn outputs(&self) -> usize {
        self.inner.outputs()
    }
    fn ts(&self) -> f64 {
        self.inner.ts()
    }
    fn reset(&mut self, x0: &[f64]) -> Result<()> {
        self.inner.reset(x0)
    }
    fn state(&self) -> &[f64] {
        self.inner.state()
    }
    fn output(&self, u: &[f64], y: &mut [f64]) {
        self.inner.output(u, y)
    }
    fn advance(&mut self, u: &[f64]) -> Result<()> {
        self.inner.advance(u)
    }
    fn velocity_pairs(&self) -> Vec<(usize, usize)> {
        self.inner.velocity_pairs()
    }
}
