//! Noise discretization: continuous process noise by Van Loan's method, and the rule used for
//! measurement noise.
//!
//! # Process noise (exact, Van Loan 1978)
//! For `ẋ = A x + G w` with white `w` of spectral density `W`, the state noise accumulated over one
//! sample `Ts` has covariance `Qd = ∫₀^Ts e^{A τ} G W Gᵀ e^{Aᵀ τ} dτ`. With
//! `M = [[−A, G W Gᵀ], [0, Aᵀ]] Ts` and `e^M = [[F₁₁, F₁₂], [0, F₂₂]]`: `Ad = F₂₂ᵀ`,
//! `Qd = F₂₂ᵀ F₁₂`. The result is symmetrized (it is symmetric in exact arithmetic).
//!
//! # Measurement noise (the rule)
//! A continuous white measurement noise of spectral density `Vc` has infinite variance at an
//! instant; what a sampled sensor delivers depends on its anti-aliasing filter. The rule used here
//! assumes an averaging (integrate-and-dump) filter over the sample: `Vd = Vc / Ts`. When the
//! sensor's data sheet gives a per-sample standard deviation `σ`, use `Vd = σ²` directly and do
//! not call [`measurement_noise`].

use crate::error::{Error, Result};
use crate::expm::expm;
use crate::validate;
use nalgebra::DMatrix;

/// Van Loan discretization of continuous process noise: returns `(Ad, Qd)` for `ẋ = A x + G w`,
/// `E[w(t) w(s)ᵀ] = W δ(t − s)`, sample time `ts` (see the module docs for the formula).
///
/// # When to use
/// Before a discrete Kalman design or noise analysis on a ZOH-discretized model: `Qd` is the
/// per-sample process-noise covariance, `Ad` equals the ZOH state matrix.
///
/// # Errors
/// [`Error::SampleTime`]; shape/finiteness errors; [`Error::Overflow`] from the exponential.
///
/// # Examples
/// ```
/// use luenberger::discretize::process_noise;
/// use nalgebra::dmatrix;
/// // Integrator with unit noise density: Qd = W Ts.
/// let (ad, qd) = process_noise(&dmatrix![0.0], &dmatrix![1.0], &dmatrix![2.0], 0.5)?;
/// assert!((ad[(0, 0)] - 1.0).abs() < 1e-15 && (qd[(0, 0)] - 1.0).abs() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn process_noise(
    a: &DMatrix<f64>,
    g: &DMatrix<f64>,
    w: &DMatrix<f64>,
    ts: f64,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    let ts = validate::sample_time(ts)?;
    let n = validate::square("A", a)?;
    validate::dims("G", g, Some(n), None, "rows = states of A")?;
    validate::non_empty("G", g)?;
    validate::dims("W", w, Some(g.ncols()), Some(g.ncols()), "noises x noises (columns of G)")?;
    validate::finite("A", a)?;
    validate::finite("G", g)?;
    validate::finite("W", w)?;
    let gwg = g * w * g.transpose();
    let mut m = DMatrix::<f64>::zeros(2 * n, 2 * n);
    m.view_mut((0, 0), (n, n)).copy_from(&(-a * ts));
    m.view_mut((0, n), (n, n)).copy_from(&(&gwg * ts));
    m.view_mut((n, n), (n, n)).copy_from(&(a.transpose() * ts));
    let f = expm(&m)?;
    let f12 = f.view((0, n), (n, n)).clone_owned();
    let ad = f.view((n, n), (n, n)).transpose();
    let qd = &ad * f12;
    let qd = (&qd + qd.transpose()) * 0.5;
    if !qd.iter().all(|v| v.is_finite()) {
        return Err(Error::Overflow { what: "Van Loan process-noise covariance" });
    }
    Ok((ad, qd))
}

/// The measurement-noise rule: per-sample covariance `Vd = Vc / Ts` from a continuous spectral
/// density `Vc` (averaging anti-alias filter; see the module docs).
///
/// # Errors
/// [`Error::SampleTime`]; finiteness errors.
///
/// # Examples
/// ```
/// use luenberger::discretize::measurement_noise;
/// use nalgebra::dmatrix;
/// assert_eq!(measurement_noise(&dmatrix![0.01], 0.01)?, dmatrix![1.0]);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn measurement_noise(vc: &DMatrix<f64>, ts: f64) -> Result<DMatrix<f64>> {
    let ts = validate::sample_time(ts)?;
    validate::square("Vc", vc)?;
    validate::finite("Vc", vc)?;
    Ok(vc / ts)
}
