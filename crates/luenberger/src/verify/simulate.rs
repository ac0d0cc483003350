//! Linear simulation of a discrete plant and an observer side by side, in raw coordinates.
//!
//! The reference the deployed runtime (`luenberger-runtime`) is checked against: the observer
//! here is the textbook formula evaluated directly in `f64`,
//! predictor `x̂[k+1] = Ad x̂[k] + Bd u[k] + w + L (y[k] − C x̂[k] − D u[k])`, current
//! `x̄ = Ad x̂[k−1] + Bd u[k−1] + w`, `x̂[k] = x̄ + M (y[k] − C x̄ − D u[k])`, in deviation
//! coordinates around the model's operating point `(x0, u0, y0)` with its drift `w`. The plant is
//! the same linear model: `x[k+1] = x0 + Ad (x[k] − x0) + Bd (u[k] − u0) + w`,
//! `y[k] = y0 + C (x[k] − x0) + D (u[k] − u0)`.

use crate::design::{ObserverDesign, ObserverForm};
use crate::error::{Error, Result};
use crate::model::DiscreteStateSpace;
use crate::model::StateSpace;
use crate::validate;
use nalgebra::{DMatrix, DVector};

/// Trajectories of a plant and its observer, raw coordinates, for `N` input samples.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverSimulation {
    /// Plant states `x[0], …, x[N]` (N + 1 entries).
    pub states: Vec<DVector<f64>>,
    /// Measurements `y[0], …, y[N−1]`.
    pub outputs: Vec<DVector<f64>>,
    /// The observer's estimate of `x[k]` at step k, k = 0…N−1: the prediction `x̂[k|k−1]` (before
    /// `y[k]` is used) in the predictor form, the filtered `x̂[k|k]` in the current form.
    pub estimates: Vec<DVector<f64>>,
    /// `‖x[k] − estimates[k]‖₂`.
    pub error_norms: Vec<f64>,
}

/// Runs the plant of `design.model` from `x0` and the observer of `design` from `xhat0` (the
/// estimate of `x[0]` before `y[0]` is seen, both raw) over the raw inputs `inputs[k]`.
///
/// Sign convention: observer error dynamics `Ad − L C` (predictor) or `(I − M C) Ad` (current);
/// with this plant the error obeys them exactly, so the simulation shows the design's convergence
/// and is the round-off reference for the runtime.
///
/// When to use: to check a design before deploying it, and to check a deployed runtime observer
/// against the design (they agree to round-off).
///
/// # Errors
/// [`Error::InvalidArgument`] for a continuous-time model (discretize first);
/// [`Error::Shape`] when the gain, `x0`, `xhat0` or an input has the wrong length;
/// [`Error::NonFinite`] for NaN or infinite initial states or inputs.
///
/// # Examples
/// ```
/// use luenberger::simulate_observer;
/// use luenberger::{DiscreteStateSpace, StateSpace, ObserverDesign, ObserverForm, PlacementMethod, PlacementReport};
/// use nalgebra::{dmatrix, dvector};
/// let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], dmatrix![1.0, 0.0], None, 0.1)?;
/// // Deadbeat gain: Ad − L C is nilpotent, the error vanishes after two steps.
/// let design = ObserverDesign {
///     gain: dmatrix![2.0; 10.0],
///     form: ObserverForm::Predictor,
///     model: StateSpace::Discrete(sys),
///     report: PlacementReport {
///         requested: vec![], achieved: vec![], max_relative_pole_error: 0.0,
///         eigenvector_condition: 1.0, gain_norm: 0.0, iterations: 0,
///         method: PlacementMethod::Ackermann,
///     status: luenberger::PlacementStatus::Converged, warnings: vec![],
///     },
/// };
/// let sim = simulate_observer(&design, &dvector![1.0, -0.5], &dvector![0.0, 0.0], &vec![dvector![0.0]; 5])?;
/// assert!(sim.error_norms[0] > 1.0);
/// assert!(sim.error_norms[2] < 1e-14);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// D. G. Luenberger, "An introduction to observers", IEEE TAC 16(6), 1971; G. F. Franklin,
/// J. D. Powell, M. Workman, *Digital Control of Dynamic Systems*, ch. 8 (predictor and current
/// estimators).
pub fn simulate_observer(
    design: &ObserverDesign,
    x0: &DVector<f64>,
    xhat0: &DVector<f64>,
    inputs: &[DVector<f64>],
) -> Result<ObserverSimulation> {
    let sys = discrete_model(&design.model)?;
    let (n, m, p) = (sys.states(), sys.inputs(), sys.outputs());
    validate::dims("observer gain", &design.gain, Some(n), Some(p), "states x outputs")?;
    validate::finite("observer gain", &design.gain)?;
    check_vector("x0", x0, n)?;
    check_vector("xhat0", xhat0, n)?;
    for u in inputs {
        check_vector("input", u, m)?;
    }
    let (a, b, c, d, l) = (sys.a(), sys.b(), sys.c(), sys.d(), &design.gain);
    let (xo, uo, yo, w) = match sys.operating_point() {
        Some(op) => (op.x.clone(), op.u.clone(), op.y.clone(), op.drift.clone()),
        None => (DVector::zeros(n), DVector::zeros(m), DVector::zeros(p), DVector::zeros(n)),
    };

    let mut x = x0 - &xo;
    let mut xhat = xhat0 - &xo;
    let mut u_prev = DVector::zeros(m);
    let mut have_posterior = false;
    let mut sim = ObserverSimulation {
        states: Vec::with_capacity(inputs.len() + 1),
        outputs: Vec::with_capacity(inputs.len()),
        estimates: Vec::with_capacity(inputs.len()),
        error_norms: Vec::with_capacity(inputs.len()),
    };
    for u_raw in inputs {
        let u = u_raw - &uo;
        let y = c * &x + d * &u;
        let estimate = match design.form {
            ObserverForm::Predictor => {
                let e = xhat.clone();
                xhat = a * &xhat + b * &u + &w + l * (&y - c * &xhat - d * &u);
                e
            }
            ObserverForm::Current => {
                // The initial estimate is the prior of step 0; later priors are predicted.
                let xbar = if have_posterior { a * &xhat + b * &u_prev + &w } else { xhat.clone() };
                xhat = &xbar + l * (&y - c * &xbar - d * &u);
                have_posterior = true;
                xhat.clone()
            }
        };
        sim.states.push(&x + &xo);
        sim.outputs.push(&y + &yo);
        sim.error_norms.push((&x - &estimate).norm());
        sim.estimates.push(estimate + &xo);
        x = a * &x + b * &u + &w;
        u_prev = u;
    }
    sim.states.push(&x + &xo);
    Ok(sim)
}

fn discrete_model(model: &StateSpace) -> Result<&DiscreteStateSpace> {
    match model {
        StateSpace::Discrete(s) => Ok(s),
        StateSpace::Continuous(_) => Err(Error::InvalidArgument {
            what: "model",
            value: "continuous-time".to_string(),
            reason: "the simulation runs discrete-time models; discretize the model first".to_string(),
        }),
    }
}

fn check_vector(what: &'static str, v: &DVector<f64>, n: usize) -> Result<()> {
    let as_matrix = DMatrix::from_column_slice(v.len(), 1, v.as_slice());
    validate::dims(what, &as_matrix, Some(n), Some(1), "one entry per state or input")?;
    validate::finite_vector(what, v)
}

/// Runs the plant of `design.model` from `x0` and the reduced-order observer of `design` from
/// `x2hat0` (raw estimate of the unmeasured states at step 0) over the raw inputs.
///
/// The observer is the textbook form, evaluated directly (not the `z` form the runtime uses):
/// `x̂2[k+1] = A21 x1[k] + A22 x̂2[k] + B2 u[k] + w2 + G (x1[k+1] − A11 x1[k] − A12 x̂2[k] − B1 u[k] − w1)`
/// in deviation coordinates, with `x1 = y − y0` measured. `estimates[k] = [y[k]; x̂2[k]]`
/// (raw: `x0` added to the deviations); the error obeys `e2[k+1] = (A22 − G A12) e2[k]`.
///
/// # Errors
/// As [`simulate_observer`], plus [`Error::Shape`] for `x2hat0` not of length n − p or a gain not
/// (n − p) x p, and [`Error::InvalidArgument`] unless `C = [I 0]`, `D = 0`.
///
/// # References
/// D. G. Luenberger, "An introduction to observers", IEEE TAC 16(6), 1971.
pub fn simulate_reduced_observer(
    design: &crate::design::reduced_order::ReducedObserverDesign,
    x0: &DVector<f64>,
    x2hat0: &DVector<f64>,
    inputs: &[DVector<f64>],
) -> Result<ObserverSimulation> {
    let sys = discrete_model(&design.model)?;
    let p = crate::design::reduced_order::measured_states(&design.model)?;
    let (n, m) = (sys.states(), sys.inputs());
    let q = n - p;
    validate::dims("reduced observer gain", &design.gain, Some(q), Some(p), "unmeasured x measured states")?;
    validate::finite("reduced observer gain", &design.gain)?;
    check_vector("x0", x0, n)?;
    check_vector("x2hat0", x2hat0, q)?;
    for u in inputs {
        check_vector("input", u, m)?;
    }
    let (a, b, g) = (sys.a(), sys.b(), &design.gain);
    let (xo, uo, yo, w) = match sys.operating_point() {
        Some(op) => (op.x.clone(), op.u.clone(), op.y.clone(), op.drift.clone()),
        None => (DVector::zeros(n), DVector::zeros(m), DVector::zeros(p), DVector::zeros(n)),
    };
    let a11 = a.view((0, 0), (p, p));
    let a12 = a.view((0, p), (p, q));
    let a21 = a.view((p, 0), (q, p));
    let a22 = a.view((p, p), (q, q));
    let b1 = b.rows(0, p);
    let b2 = b.rows(p, q);
    let w1 = w.rows(0, p);
    let w2 = w.rows(p, q);

    let mut x = x0 - &xo;
    let mut x2hat = x2hat0 - xo.rows(p, q);
    let mut sim = ObserverSimulation {
        states: Vec::with_capacity(inputs.len() + 1),
        outputs: Vec::with_capacity(inputs.len()),
        estimates: Vec::with_capacity(inputs.len()),
        error_norms: Vec::with_capacity(inputs.len()),
    };
    for u_raw in inputs {
        let u = u_raw - &uo;
        let x1 = x.rows(0, p).into_owned();
        let estimate = DVector::from_iterator(n, x1.iter().chain(x2hat.iter()).copied());
        sim.states.push(&x + &xo);
        sim.outputs.push(&x1 + &yo);
        sim.error_norms.push((&x - &estimate).norm());
        sim.estimates.push(estimate + &xo);
        let x_next = a * &x + b * &u + &w;
        let x1_next = x_next.rows(0, p).into_owned();
        let innovation = &x1_next - a11 * &x1 - a12 * &x2hat - b1 * &u - w1;
        x2hat = a21 * &x1 + a22 * &x2hat + b2 * &u + w2 + g * innovation;
        x = x_next;
    }
    sim.states.push(&x + &xo);
    Ok(sim)
}
