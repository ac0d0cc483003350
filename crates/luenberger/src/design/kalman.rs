//! Steady-state Kalman gains, continuous and discrete, from the dual Riccati equation.
//!
//! Noise model: process noise `w` with covariance `W` entering through `G` (states x noises),
//! measurement noise `v` with covariance `V`, cross covariance `E[w vᵀ] = N`:
//! continuous `ẋ = A x + B u + G w`, `y = C x + D u + v` (`W`, `V`, `N` are spectral densities);
//! discrete `x[k+1] = A x[k] + B u[k] + G w[k]`, `y[k] = C x[k] + D u[k] + v[k]`.
//!
//! # Continuous (Kalman–Bucy), python-control `L, P, E = lqe(A, G, C, W, V, N)`
//! `A P + P Aᵀ − (P Cᵀ + G N) V⁻¹ (C P + Nᵀ Gᵀ) + G W Gᵀ = 0`, `L = (P Cᵀ + G N) V⁻¹`,
//! error dynamics `A − L C`; `P` is the steady-state error covariance.
//!
//! # Discrete: two gains, two covariances
//! `P` (a priori, the covariance of `x[k] − x̂[k|k−1]`) is the stabilizing solution of
//! `P = A P Aᵀ − (A P Cᵀ + G N)(C P Cᵀ + V)⁻¹(C P Aᵀ + Nᵀ Gᵀ) + G W Gᵀ`. Then
//! * **predictor gain** `L = (A P Cᵀ + G N)(C P Cᵀ + V)⁻¹`, for
//!   `x̂[k+1|k] = A x̂[k|k−1] + B u[k] + L (y[k] − C x̂[k|k−1] − D u[k])`, error dynamics `A − L C`
//!   (this is python-control's `dlqe` gain and MATLAB `kalman`'s `L`);
//! * **filter (current) gain** `M = P Cᵀ (C P Cᵀ + V)⁻¹`, for
//!   `x̂[k|k] = x̂[k|k−1] + M (y[k] − C x̂[k|k−1] − D u[k])`, error dynamics `(I − M C) A`
//!   (MATLAB `kalman`'s `M`); with `N = 0`, `L = A M`;
//! * **a-posteriori covariance** `Z = P − M (C P Cᵀ + V) Mᵀ = (I − M C) P`, the covariance of
//!   `x[k] − x̂[k|k]`.
//!
//! The scalar `A = 0` case pins the difference: the prediction cannot use the measurement, so
//! `L = 0`, while the filter gain is `M = P / (P + V)` (`1/21` for `G = 0.1`, `W = 10`, `V = 2`).
//! The filter form maps to the runtime's `Current` form (`x̄ = A x̂[k−1] + B u[k−1]`,
//! `x̂[k] = x̄ + M (y[k] − C x̄ − D u[k])`) only without cross covariance, so [`kalman`] takes no `N`.
//!
//! Solved as the dual regulator: `(Aᵀ, Cᵀ, G W Gᵀ, V, G N)` in [`super::riccati`].

use super::lqr::riccati_report;
use super::riccati::{check_positive_definite, solve, Problem, RiccatiSolution};
use crate::design::{ObserverDesign, ObserverForm};
use crate::error::{Error, Result};
use crate::linalg;
use crate::model::StateSpace;
use crate::model::TimeDomain;
use crate::validate;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

/// Result of [`lqe`]: `L, P, E` as python-control returns them, plus the Riccati report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContinuousKalman {
    /// `L` (states x outputs), error dynamics `A − L C`.
    #[serde(with = "crate::serde_rows::matrix")]
    pub gain: DMatrix<f64>,
    /// Steady-state error covariance `P`.
    #[serde(with = "crate::serde_rows::matrix")]
    pub covariance: DMatrix<f64>,
    /// `eig(A − L C)`.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The dual Riccati solve (residual, conditioning, status).
    pub riccati: RiccatiSolution,
}

/// Result of [`dlqe`]: both discrete gains and both covariances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DiscreteKalman {
    /// Predictor gain `L` (states x outputs), error dynamics `A − L C`.
    #[serde(with = "crate::serde_rows::matrix")]
    pub predictor_gain: DMatrix<f64>,
    /// Filter (current) gain `M` (states x outputs), error dynamics `(I − M C) A`.
    #[serde(with = "crate::serde_rows::matrix")]
    pub filter_gain: DMatrix<f64>,
    /// A-priori error covariance `P` (of `x[k] − x̂[k|k−1]`).
    #[serde(with = "crate::serde_rows::matrix")]
    pub a_priori: DMatrix<f64>,
    /// A-posteriori error covariance `Z = (I − M C) P` (of `x[k] − x̂[k|k]`).
    #[serde(with = "crate::serde_rows::matrix")]
    pub a_posteriori: DMatrix<f64>,
    /// `eig(A − L C)`.
    pub eigenvalues: Vec<Complex<f64>>,
    /// The dual Riccati solve.
    pub riccati: RiccatiSolution,
}

/// The estimator Riccati equation on the dual pair `(Aᵀ, Cᵀ)` with `G W Gᵀ` and `G N`, shared
/// by [`lqe`] and [`dlqe`].
fn estimator_riccati(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
    domain: TimeDomain,
) -> Result<RiccatiSolution> {
    let (gwg, gn) = dual_inputs(a, g, c, qn, rn, nn)?;
    solve(&a.transpose(), &c.transpose(), &gwg, rn, gn.as_ref(), domain, Problem::Estimator)
}

fn dual_inputs(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    w: &DMatrix<f64>,
    v: &DMatrix<f64>,
    n: Option<&DMatrix<f64>>,
) -> Result<(DMatrix<f64>, Option<DMatrix<f64>>)> {
    let states = validate::square("A", a)?;
    validate::dims("G", g, Some(states), None, "rows = states of A")?;
    validate::non_empty("G", g)?;
    validate::dims("C", c, None, Some(states), "columns = states of A")?;
    validate::non_empty("C", c)?;
    validate::dims(
        "QN (process-noise covariance W)",
        w,
        Some(g.ncols()),
        Some(g.ncols()),
        "noises x noises (columns of G)",
    )?;
    validate::dims(
        "RN (measurement-noise covariance V)",
        v,
        Some(c.nrows()),
        Some(c.nrows()),
        "outputs x outputs",
    )?;
    validate::finite("G", g)?;
    validate::finite("QN (process-noise covariance W)", w)?;
    if let Some(n) = n {
        validate::dims("NN (cross covariance N)", n, Some(g.ncols()), Some(c.nrows()), "noises x outputs")?;
        validate::finite("NN (cross covariance N)", n)?;
    }
    let gwg = g * w * g.transpose();
    let gwg = (&gwg + gwg.transpose()) * 0.5;
    Ok((gwg, n.map(|n| g * n)))
}

/// Continuous steady-state Kalman gain, python-control's `lqe(A, G, C, QN, RN, NN)`.
///
/// # When to use
/// The optimal observer gain for given noise densities; its error covariance is the smallest any
/// observer gain achieves (compare a pole-placed gain with [`crate::design::noise_analysis`]).
///
/// # Errors
/// Shape/finiteness errors; [`Error::NotPositiveDefinite`] for a singular or indefinite `RN`;
/// [`Error::RiccatiMode`] naming an undetectable mode (or one on the imaginary axis the noise
/// does not excite).
///
/// # Examples
/// ```
/// use luenberger::design::lqe;
/// use nalgebra::dmatrix;
/// // Drake's test: double integrator, W = I, V = 1 gives L = [√3, 1].
/// let k = lqe(&dmatrix![0.0, 1.0; 0.0, 0.0], &dmatrix![1.0, 0.0; 0.0, 1.0], &dmatrix![1.0, 0.0],
///             &dmatrix![1.0, 0.0; 0.0, 1.0], &dmatrix![1.0], None)?;
/// assert!((k.gain[(0, 0)] - 3f64.sqrt()).abs() < 1e-12 && (k.gain[(1, 0)] - 1.0).abs() < 1e-12);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn lqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
) -> Result<ContinuousKalman> {
    let sol = estimator_riccati(a, g, c, qn, rn, nn, TimeDomain::Continuous)?;
    let gain = sol.gain.transpose();
    let eigenvalues = sol.closed_loop_eigenvalues.clone();
    Ok(ContinuousKalman { gain, covariance: sol.x.clone(), eigenvalues, riccati: sol })
}

/// Discrete steady-state Kalman gains, python-control's `dlqe(A, G, C, QN, RN, NN)` (whose `L`
/// is [`DiscreteKalman::predictor_gain`]), with the filter gain and both covariances.
///
/// # Errors
/// As [`lqe`], with the unit circle as the boundary.
///
/// # Examples
/// ```
/// use luenberger::design::dlqe;
/// use nalgebra::dmatrix;
/// // A = 0, G = 0.1, C = 1, W = 10, V = 2: predictor gain 0, filter gain 1/21.
/// let k = dlqe(&dmatrix![0.0], &dmatrix![0.1], &dmatrix![1.0], &dmatrix![10.0], &dmatrix![2.0], None)?;
/// assert!(k.predictor_gain[(0, 0)].abs() < 1e-15);
/// assert!((k.filter_gain[(0, 0)] - 1.0 / 21.0).abs() < 1e-15);
/// assert!((k.a_priori[(0, 0)] - 0.1).abs() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn dlqe(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    c: &DMatrix<f64>,
    qn: &DMatrix<f64>,
    rn: &DMatrix<f64>,
    nn: Option<&DMatrix<f64>>,
) -> Result<DiscreteKalman> {
    let sol = estimator_riccati(a, g, c, qn, rn, nn, TimeDomain::Discrete)?;
    let p = sol.x.clone();
    let predictor_gain = sol.gain.transpose();
    let innovation = c * &p * c.transpose() + (rn + rn.transpose()) * 0.5;
    let innovation = (&innovation + innovation.transpose()) * 0.5;
    let chol = nalgebra::Cholesky::new(innovation.clone()).ok_or_else(|| Error::Singular {
        what: "innovation covariance C P Cᵀ + V",
        rcond: crate::linalg::rcond(&innovation),
    })?;
    // M = P Cᵀ S⁻¹  ⇔  S Mᵀ = C P.
    let filter_gain = chol.solve(&(c * &p)).transpose();
    let z = &p - &filter_gain * &innovation * filter_gain.transpose();
    let a_posteriori = (&z + z.transpose()) * 0.5;
    let eigenvalues = sol.closed_loop_eigenvalues.clone();
    Ok(DiscreteKalman { predictor_gain, filter_gain, a_priori: p, a_posteriori, eigenvalues, riccati: sol })
}

/// Noise description for [`kalman`]: process noise `G w` with `E[w wᵀ] = W`, measurement noise
/// with `E[v vᵀ] = V`. For a discrete model the covariances are per sample (use
/// [`crate::discretize::process_noise`] and [`crate::discretize::measurement_noise`] to get
/// them from continuous densities).
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseModel {
    /// `G` (states x noises); `None` means the identity (noise on every state).
    pub g: Option<DMatrix<f64>>,
    /// `W` (noises x noises).
    pub w: DMatrix<f64>,
    /// `V` (outputs x outputs).
    pub v: DMatrix<f64>,
}

impl NoiseModel {
    /// `G W Gᵀ` (states x states).
    ///
    /// # Errors
    /// Shape errors when `G`, `W` do not fit `states`.
    pub fn process_covariance(&self, states: usize) -> Result<DMatrix<f64>> {
        match &self.g {
            Some(g) => {
                validate::dims("G", g, Some(states), Some(self.w.nrows()), "states x noises")?;
                validate::dims("W", &self.w, Some(g.ncols()), Some(g.ncols()), "noises x noises")?;
                Ok(g * &self.w * g.transpose())
            }
            None => {
                validate::dims("W", &self.w, Some(states), Some(states), "states x states (G = I)")?;
                Ok(self.w.clone())
            }
        }
    }
    fn g_or_identity(&self, states: usize) -> DMatrix<f64> {
        self.g.clone().unwrap_or_else(|| DMatrix::identity(states, states))
    }
}

/// A Kalman design on a model, ready for the rest of the toolkit.
#[derive(Debug, Clone, PartialEq)]
pub struct KalmanDesign {
    /// The predictor-form observer (continuous: the only form), deployable like a pole-placed one.
    pub predictor: ObserverDesign,
    /// The current (filter) form observer with gain `M` (discrete models only).
    pub current: Option<ObserverDesign>,
    /// Error covariance: continuous `P`; discrete the a-priori `P`.
    pub a_priori: DMatrix<f64>,
    /// Discrete a-posteriori covariance `Z` (None for continuous models).
    pub a_posteriori: Option<DMatrix<f64>>,
    /// The dual Riccati solve.
    pub riccati: RiccatiSolution,
}

/// Steady-state Kalman observer(s) for a model: predictor (and, discrete, current) form as
/// [`ObserverDesign`]s that [`crate::deploy::observer`] takes like pole-placed ones.
///
/// The designs' reports have `method = PlacementMethod::Riccati` with the optimal poles as both
/// `requested` and `achieved`.
///
/// # Errors
/// As [`lqe`]/[`dlqe`]; shape errors when the noise model does not fit the model.
///
/// # Examples
/// ```
/// use luenberger::design::{kalman, NoiseModel};
/// use luenberger::{DiscreteStateSpace, StateSpace, ObserverForm};
/// use nalgebra::dmatrix;
/// let sys = DiscreteStateSpace::new(dmatrix![0.0], dmatrix![1.0], dmatrix![1.0], None, 0.1)?;
/// let noise = NoiseModel { g: Some(dmatrix![0.1]), w: dmatrix![10.0], v: dmatrix![2.0] };
/// let k = kalman(&StateSpace::Discrete(sys), &noise)?;
/// let current = k.current.unwrap();
/// assert_eq!(current.form, ObserverForm::Current);
/// assert!((current.gain[(0, 0)] - 1.0 / 21.0).abs() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn kalman(model: &StateSpace, noise: &NoiseModel) -> Result<KalmanDesign> {
    let a = model.a();
    let c = model.c();
    let n = a.nrows();
    let g = noise.g_or_identity(n);
    check_positive_definite("V (measurement-noise covariance)", &noise.v)?;
    if model.is_discrete() {
        let k = dlqe(a, &g, c, &noise.w, &noise.v, None)?;
        let predictor = observer(model, k.predictor_gain.clone(), ObserverForm::Predictor, &k.riccati)?;
        let current = observer(model, k.filter_gain.clone(), ObserverForm::Current, &k.riccati)?;
        Ok(KalmanDesign {
            predictor,
            current: Some(current),
            a_priori: k.a_priori,
            a_posteriori: Some(k.a_posteriori),
            riccati: k.riccati,
        })
    } else {
        let k = lqe(a, &g, c, &noise.w, &noise.v, None)?;
        let predictor = observer(model, k.gain.clone(), ObserverForm::Predictor, &k.riccati)?;
        Ok(KalmanDesign {
            predictor,
            current: None,
            a_priori: k.covariance,
            a_posteriori: None,
            riccati: k.riccati,
        })
    }
}

fn observer(
    model: &StateSpace,
    gain: DMatrix<f64>,
    form: ObserverForm,
    sol: &RiccatiSolution,
) -> Result<ObserverDesign> {
    let a = model.a();
    let c = model.c();
    let closed = match form {
        ObserverForm::Predictor => a - &gain * c,
        ObserverForm::Current => (DMatrix::identity(a.nrows(), a.nrows()) - &gain * c) * a,
    };
    let mut report = riccati_report(&closed, sol)?;
    report.gain_norm = linalg::frobenius(gain.iter());
    Ok(ObserverDesign { gain, form, model: model.clone(), report })
}
