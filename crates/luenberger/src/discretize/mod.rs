//! Discretization of a continuous model at a sample time `Ts`: zero-order hold (exact for
//! piecewise-constant inputs), first-order hold, Tustin (bilinear, optionally prewarped), forward
//! and backward Euler.
//!
//! The formulas and the resulting `(Ad, Bd, Cd, Dd)` are those of `scipy.signal.cont2discrete`
//! (and MATLAB `c2d` for ZOH/FOH), so models can be compared entry by entry:
//!
//! | method | Ad | Bd | Cd | Dd |
//! |---|---|---|---|---|
//! | ZOH | `e^{A Ts}` | `∫₀^Ts e^{A s} ds B` | `C` | `D` |
//! | FOH | `Φ` | `Γ₁ − Γ₂ + Φ Γ₂` | `C` | `D + C Γ₂` |
//! | Tustin | `(I − A T/2)⁻¹ (I + A T/2)` | `(I − A T/2)⁻¹ B T` | `C (I − A T/2)⁻¹` | `D + C Bd / 2` |
//! | forward Euler | `I + A Ts` | `B Ts` | `C` | `D` |
//! | backward Euler | `(I − A Ts)⁻¹` | `(I − A Ts)⁻¹ B Ts` | `C (I − A Ts)⁻¹` | `D + C Bd` |
//!
//! ZOH and FOH come from one block exponential (Van Loan 1978): `exp([[A, B], [0, 0]] Ts)` holds
//! `Φ` and `Γ₁` side by side; FOH uses `exp([[A Ts, B Ts, 0], [0, 0, I], [0, 0, 0]])` whose last
//! block column is `Γ₂`. For Tustin `T = Ts`, or with a prewarp frequency `ω`,
//! `T = 2 tan(ω Ts / 2) / ω` (python-control's `sample_system(..., prewarp_frequency=ω)`), which makes
//! the discrete frequency response match the continuous one exactly at `ω`.
//!
//! For FOH, Tustin and backward Euler the discrete state is not the sampled continuous state but
//! the transformed state of those formulas (hence the changed `Cd`, `Dd`), exactly as in scipy.
//!
//! # Operating point and drift
//! A model in deviation coordinates `ẋ = A x + B u + f` (with `f` the operating point's drift) is
//! discretized by treating `f` as one more input column held at the constant value 1: the discrete
//! drift is the corresponding column of `Bd`, so `x[k+1] = Ad x[k] + Bd u[k] + f_d` reproduces the
//! continuous trajectory at the samples (for ZOH, `f_d = ∫₀^Ts e^{A s} ds f` exactly). Where the
//! method has a feed-through (`Dd ≠ D`: FOH, Tustin, backward Euler), the constant's feed-through
//! part `Dd_f` is moved into the output point: `y0_d = y0 + Dd_f`. `x0` and `u0` are unchanged. At an
//! equilibrium (`f = 0`) the operating point is carried over as it is.
//!
//! # References
//! * C. F. Van Loan, "Computing integrals involving the matrix exponential", IEEE TAC 23(3), 1978.
//! * G. F. Franklin, J. D. Powell, M. L. Workman, *Digital Control of Dynamic Systems*, 3rd ed.,
//!   Addison-Wesley 1998, ch. 4 and 6 (ZOH, FOH/triangle hold, Tustin with prewarping).

pub(crate) mod expm;
mod noise;

pub use self::expm::*;
pub use self::noise::*;

use self::expm::expm_block_top;
use crate::error::{Error, Result};
use crate::model::{ContinuousStateSpace, DiscreteStateSpace};
use crate::validate;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::fmt;
use std::str::FromStr;

/// Discretization method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum Method {
    /// Zero-order hold: exact for inputs constant over each sample period. The default, and the
    /// right choice for a digital controller driving a DAC or a torque command.
    #[default]
    Zoh,
    /// First-order (triangle) hold: exact for inputs linear between samples.
    Foh,
    /// Tustin / bilinear transform, optionally prewarped to match the frequency response exactly at
    /// `prewarp` (rad/s). Preserves stability (maps the left half plane into the unit disk).
    Tustin {
        /// Prewarp frequency in rad/s; `None` for the plain bilinear transform.
        prewarp: Option<f64>,
    },
    /// Forward Euler (`Ad = I + A Ts`): cheap, only first-order accurate, may turn a stable model
    /// unstable for large `Ts`. Kept for comparison with hand-written loops.
    ForwardEuler,
    /// Backward Euler (`Ad = (I − A Ts)⁻¹`): first-order accurate, unconditionally stable.
    BackwardEuler,
}

impl Method {
    /// Accepted names, as listed in error messages.
    pub const NAMES: &'static str =
        "zoh, foh, tustin (bilinear), euler (forward_euler, forward_diff), backward_euler (backward_diff)";

    /// The canonical name (the one design files use).
    pub fn name(&self) -> &'static str {
        match self {
            Method::Zoh => "zoh",
            Method::Foh => "foh",
            Method::Tustin { .. } => "tustin",
            Method::ForwardEuler => "euler",
            Method::BackwardEuler => "backward_euler",
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Method::Tustin { prewarp: Some(w) } => write!(f, "tustin (prewarp {w} rad/s)"),
            other => f.write_str(other.name()),
        }
    }
}

impl FromStr for Method {
    type Err = Error;

    /// Parses a method name (case-insensitive; `-` and `_` are the same). Tustin parses without
    /// prewarp; set it on the value afterwards.
    fn from_str(s: &str) -> Result<Self> {
        let key = s.trim().to_ascii_lowercase().replace('-', "_");
        Ok(match key.as_str() {
            "zoh" | "zero_order_hold" => Method::Zoh,
            "foh" | "first_order_hold" | "triangle" => Method::Foh,
            "tustin" | "bilinear" => Method::Tustin { prewarp: None },
            "euler" | "forward_euler" | "forward_diff" => Method::ForwardEuler,
            "backward_euler" | "backward_diff" => Method::BackwardEuler,
            _ => {
                return Err(Error::UnknownMethod {
                    what: "discretization method",
                    name: s.to_string(),
                    expected: Method::NAMES.to_string(),
                })
            }
        })
    }
}

/// Discretizes a continuous model at sample time `ts` (seconds) with `method`.
///
/// Sign and form conventions are unchanged: the result is `x[k+1] = Ad x[k] + Bd u[k]`,
/// `y[k] = Cd x[k] + Dd u[k]` with sample time `ts`; see the module documentation for the formulas,
/// the transformed state of FOH/Tustin/backward Euler and how the operating point's drift is
/// carried.
///
/// # When to use
/// ZOH for a model of a plant driven by a digital controller (the lesson's `Ad = e^{A Ts}`,
/// `Bd = ∫ e^{A s} ds B`); Tustin to map a continuous *controller or filter* to discrete time;
/// FOH for smoothly interpolated inputs; the Euler methods only for comparison.
///
/// # Errors
/// [`Error::SampleTime`] unless `ts` is positive and finite; [`Error::InvalidArgument`] for a
/// prewarp frequency that is not positive and finite or with `ω Ts ≥ π`; [`Error::Singular`]
/// when `I − α T A` is singular (Tustin/backward Euler with an eigenvalue of `A` at `1/(α T)`);
/// [`Error::Overflow`] if the exponential overflows.
///
/// # Examples
/// ```
/// use luenberger::discretize::{discretize, Method};
/// use luenberger::ContinuousStateSpace;
/// use nalgebra::dmatrix;
/// // Double integrator at Ts = 1 s: Ad = [[1, 1], [0, 1]], Bd = [0.5, 1].
/// let sys = ContinuousStateSpace::new(
///     dmatrix![0.0, 1.0; 0.0, 0.0], dmatrix![0.0; 1.0], dmatrix![1.0, 0.0], None)?;
/// let d = discretize(&sys, 1.0, Method::Zoh)?;
/// assert!((d.a() - dmatrix![1.0, 1.0; 0.0, 1.0]).norm() < 1e-15);
/// assert!((d.b() - dmatrix![0.5; 1.0]).norm() < 1e-15);
/// # Ok::<(), luenberger::Error>(())
/// ```
///
/// # References
/// Van Loan (1978); Franklin, Powell & Workman (1998); scipy `cont2discrete`.
pub fn discretize(sys: &ContinuousStateSpace, ts: f64, method: Method) -> Result<DiscreteStateSpace> {
    let ts = validate::sample_time(ts)?;
    let (n, m) = (sys.states(), sys.inputs());
    let drift = sys.operating_point().filter(|op| !op.is_equilibrium()).map(|op| op.drift.clone());
    // The drift travels as one more input column with constant value 1 (without a drift, B and
    // D are used as they are, not copied).
    let (b_ext, d_ext) = match &drift {
        Some(f) => {
            let mut b = DMatrix::<f64>::zeros(n, m + 1);
            b.view_mut((0, 0), (n, m)).copy_from(sys.b());
            b.set_column(m, f);
            let mut d = DMatrix::<f64>::zeros(sys.outputs(), m + 1);
            d.view_mut((0, 0), (sys.outputs(), m)).copy_from(sys.d());
            (Cow::Owned(b), Cow::Owned(d))
        }
        None => (Cow::Borrowed(sys.b()), Cow::Borrowed(sys.d())),
    };
    // A·Ts or B·Ts beyond f64: no method can form the discrete model (and the exponential would
    // blame its own input block).
    if sys.a().iter().chain(b_ext.iter()).any(|x| !(x * ts).is_finite()) {
        return Err(Error::Overflow { what: overflow_stage(method) });
    }
    let (ad, bd_ext, cd, dd_ext) = match method {
        Method::Zoh => zoh(sys.a(), &b_ext, sys.c(), &d_ext, ts)?,
        Method::Foh => foh(sys.a(), &b_ext, sys.c(), &d_ext, ts)?,
        Method::Tustin { prewarp } => {
            let t = match prewarp {
                None => ts,
                Some(w) => prewarped_step(w, ts)?,
            };
            gbt(sys.a(), &b_ext, sys.c(), &d_ext, t, 0.5)?
        }
        Method::ForwardEuler => gbt(sys.a(), &b_ext, sys.c(), &d_ext, ts, 0.0)?,
        Method::BackwardEuler => gbt(sys.a(), &b_ext, sys.c(), &d_ext, ts, 1.0)?,
    };
    // An overflow inside the transform (e.g. `I + A Ts` with A·Ts beyond f64) is the
    // discretization's, not a non-finite entry of the user's A: say so, naming the method.
    if ad.iter().chain(bd_ext.iter()).chain(cd.iter()).chain(dd_ext.iter()).any(|x| !x.is_finite()) {
        return Err(Error::Overflow { what: overflow_stage(method) });
    }
    // The discrete drift and its feed-through are the last columns of Bd, Dd when there is one.
    let (bd, dd, drift_d) = if drift.is_some() {
        let drift_d = (bd_ext.column(m).into_owned(), dd_ext.column(m).into_owned());
        (bd_ext.columns(0, m).into_owned(), dd_ext.columns(0, m).into_owned(), Some(drift_d))
    } else {
        (bd_ext, dd_ext, None)
    };
    let out = DiscreteStateSpace::new(ad, bd, cd, Some(dd), ts)?;
    match sys.operating_point() {
        None => Ok(out),
        Some(op) => {
            let mut op_d = op.clone();
            if let Some((f_d, y_f)) = drift_d {
                op_d.drift = DVector::from_iterator(n, f_d.iter().copied());
                op_d.y = &op.y + y_f;
            }
            out.with_operating_point(op_d)
        }
    }
}

/// What overflowed, for [`Error::Overflow`] from [`discretize`].
fn overflow_stage(method: Method) -> &'static str {
    match method {
        Method::Zoh => "the zero-order-hold discretization exp([A B; 0 0] Ts) (reduce ts)",
        Method::Foh => "the first-order-hold discretization (matrix exponential; reduce ts)",
        Method::Tustin { .. } => "the Tustin discretization (I - A Ts/2)^-1 (I + A Ts/2) (reduce ts)",
        Method::ForwardEuler => "the forward Euler discretization Ad = I + A Ts, Bd = B Ts (reduce ts)",
        Method::BackwardEuler => "the backward Euler discretization (I - A Ts)^-1 (reduce ts)",
    }
}

/// The effective step `2 tan(ω Ts / 2) / ω` of a prewarped Tustin transform.
fn prewarped_step(w: f64, ts: f64) -> Result<f64> {
    if !(w.is_finite() && w > 0.0) {
        return Err(Error::InvalidArgument {
            what: "prewarp frequency",
            value: w.to_string(),
            reason: "must be positive and finite (rad/s)".to_string(),
        });
    }
    if w * ts >= std::f64::consts::PI {
        return Err(Error::InvalidArgument {
            what: "prewarp frequency",
            value: w.to_string(),
            reason: format!(
                "must be below the Nyquist frequency pi/Ts = {} rad/s",
                std::f64::consts::PI / ts
            ),
        });
    }
    Ok(2.0 * (w * ts / 2.0).tan() / w)
}

type Abcd = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

/// `exp([[A, B], [0, 0]] Ts) = [[Φ, Γ], [0, I]]`, computed on the top rows `[A, B] Ts` only
/// (the exponential keeps the block structure; see [`crate::expm`]).
fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>, ts: f64) -> Result<Abcd> {
    let (n, m) = (a.nrows(), b.ncols());
    let mut top = DMatrix::<f64>::zeros(n, n + m);
    top.columns_mut(0, n).copy_from(a);
    top.columns_mut(n, m).copy_from(b);
    top *= ts;
    let (e, _) = expm_block_top(&top)?;
    // e = [Φ, Γ] column-major: Φ is the first n² entries, Γ the rest (one copy, not two).
    let mut phi: Vec<f64> = e.data.into();
    let gamma = phi.split_off(n * n);
    Ok((DMatrix::from_vec(n, n, phi), DMatrix::from_vec(n, m, gamma), c.clone(), d.clone()))
}

fn foh(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, d: &DMatrix<f64>, ts: f64) -> Result<Abcd> {
    let (n, m) = (a.nrows(), b.ncols());
    let mut em = DMatrix::<f64>::zeros(n + 2 * m, n + 2 * m);
    em.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    em.view_mut((0, n), (n, m)).copy_from(&(b * ts));
    em.view_mut((n, n + m), (m, m)).fill_with_identity();
    let e = expm(&em)?;
    let phi = e.view((0, 0), (n, n)).into_owned();
    let g1 = e.view((0, n), (n, m)).into_owned();
    let g2 = e.view((0, n + m), (n, m)).into_owned();
    let bd = &g1 - &g2 + &phi * &g2;
    let dd = d + c * &g2;
    Ok((phi, bd, c.clone(), dd))
}

/// Generalized bilinear transform with parameter `alpha` (0: forward Euler, 1/2: Tustin,
/// 1: backward Euler), as scipy's `gbt`.
fn gbt(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    c: &DMatrix<f64>,
    d: &DMatrix<f64>,
    t: f64,
    alpha: f64,
) -> Result<Abcd> {
    let n = a.nrows();
    let ident = DMatrix::<f64>::identity(n, n);
    if alpha == 0.0 {
        return Ok((&ident + a * t, b * t, c.clone(), d.clone()));
    }
    let ima = &ident - a * (alpha * t);
    let singular = || Error::Singular {
        what: "I - alpha*T*A (implicit discretization)",
        rcond: crate::linalg::rcond(&ima),
    };
    let lu = ima.clone().lu();
    let ad = lu.solve(&(&ident + a * ((1.0 - alpha) * t))).ok_or_else(singular)?;
    let bd = lu.solve(&(b * t)).ok_or_else(singular)?;
    let cd_t = ima.transpose().lu().solve(&c.transpose()).ok_or_else(singular)?;
    let cd = cd_t.transpose();
    let dd = d + c * &bd * alpha;
    Ok((ad, bd, cd, dd))
}
