//! Model builders: the per-joint model and the second-order model `M q̈ + D q̇ + K q = B τ`.
//!
//! | builder | model | states | outputs |
//! |---|---|---|---|
//! | [`joint_model`] | `q̈_i = −d_i q̇_i + b_i τ_i` per joint (decoupled, no stiffness) | `[q; q̇]` (or interleaved) | every `q_i` |
//! | [`second_order_model`] | `M₀ q̈ + D₀ q̇ + K₀ q = τ` | `[q; q̇]` | the measured `q_i` |
//!
//! When to use: [`joint_model`] for the lesson's independent-joint arm (viscous damping `d` and
//! input gain `b = 1/inertia` per joint); [`second_order_model`] for a coupled mechanical model
//! around an operating point (the linearization of a robot gives one: `M₀` the mass matrix,
//! `D₀` the damping, `K₀` the gravity stiffness). For a URDF use `luenberger-robot`.

use crate::error::{Error, Result};
use crate::model::ContinuousStateSpace;
use nalgebra::DMatrix;
use std::fmt;
use std::str::FromStr;

/// `M₀` counts as symmetric when `max |M₀ − M₀ᵀ| ≤ SYMMETRY_TOLERANCE · max |M₀|` (rounding in
/// numbers written with about 12 significant digits stays below it; a mistyped entry does not).
pub const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// Where joint `i`'s position and velocity sit in the state of a per-joint model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum StateOrder {
    /// `x = [q₁ … q_n, q̇₁ … q̇_n]` (the convention of this crate).
    #[default]
    Stacked,
    /// `x = [q₁, q̇₁, q₂, q̇₂, …]`.
    Interleaved,
}

impl StateOrder {
    /// Accepted names, as listed in error messages.
    pub const NAMES: &'static str = "stacked ([q; q̇]), interleaved ([q1, q̇1, q2, q̇2, ...])";

    /// The canonical name.
    pub fn name(self) -> &'static str {
        match self {
            StateOrder::Stacked => "stacked",
            StateOrder::Interleaved => "interleaved",
        }
    }

    /// `(position, velocity)` state indices of joint `i` among `n` joints.
    pub fn indices(self, i: usize, n: usize) -> (usize, usize) {
        match self {
            StateOrder::Stacked => (i, n + i),
            StateOrder::Interleaved => (2 * i, 2 * i + 1),
        }
    }
}

impl fmt::Display for StateOrder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for StateOrder {
    type Err = Error;

    /// Parses `"stacked"` or `"interleaved"` (case-insensitive).
    fn from_str(s: &str) -> Result<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "stacked" => Ok(StateOrder::Stacked),
            "interleaved" => Ok(StateOrder::Interleaved),
            _ => Err(Error::UnknownMethod {
                what: "state order",
                name: s.to_string(),
                expected: StateOrder::NAMES.to_string(),
            }),
        }
    }
}

fn finite_entries(what: &'static str, v: &[f64]) -> Result<()> {
    match v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        Some((i, &x)) => Err(Error::NonFinite { what, row: i, col: 0, value: x }),
        None => Ok(()),
    }
}

/// The independent-joint model: per joint `q̈_i = −d_i q̇_i + b_i τ_i`, every position measured.
///
/// `A` has `1` from each position to its velocity and `−d_i` on each velocity; `B` has `b_i` on
/// velocity `i`; `C` selects the positions. The lesson's 2-DOF arm is `d = [1, 1.5]`,
/// `b = [2, 1.25]`.
///
/// # Errors
/// [`Error::Empty`] without joints; [`Error::Shape`] when `b` and `d` differ in length;
/// [`Error::NonFinite`] for a NaN or infinite entry.
///
/// # Examples
/// ```
/// use luenberger::model::{joint_model, StateOrder};
/// let sys = joint_model(&[1.0, 1.5], &[2.0, 1.25], StateOrder::Stacked)?;
/// assert_eq!(sys.a()[(0, 2)], 1.0); // q̇₁ drives q₁
/// assert_eq!(sys.a()[(3, 3)], -1.5); // damping of joint 2
/// assert_eq!(sys.b()[(3, 1)], 1.25);
/// assert_eq!(sys.c()[(1, 1)], 1.0); // q₂ measured
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn joint_model(d: &[f64], b: &[f64], order: StateOrder) -> Result<ContinuousStateSpace> {
    let n = d.len();
    if n == 0 {
        return Err(Error::Empty { what: "d" });
    }
    if b.len() != n {
        return Err(Error::Shape {
            what: "b",
            expected: format!("{n} entries (one per joint, as d)"),
            actual_rows: b.len(),
            actual_cols: 1,
        });
    }
    finite_entries("d", d)?;
    finite_entries("b", b)?;
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    let mut bm = DMatrix::<f64>::zeros(2 * n, n);
    let mut c = DMatrix::<f64>::zeros(n, 2 * n);
    for i in 0..n {
        let (p, v) = order.indices(i, n);
        a[(p, v)] = 1.0;
        a[(v, v)] = -d[i];
        bm[(v, i)] = b[i];
        c[(i, p)] = 1.0;
    }
    ContinuousStateSpace::new(a, bm, c, None)
}

/// The second-order model `M₀ q̈ + D₀ q̇ + K₀ q = τ` in state space with `x = [q; q̇]`:
/// `A = [[0, I], [−M₀⁻¹ K₀, −M₀⁻¹ D₀]]`, `B = [[0], [M₀⁻¹]]`, `C` selects the `measured` joint
/// positions (all when `None`).
///
/// # Errors
/// * [`Error::Empty`], [`Error::Shape`] (`D0`, `K0` not the size of `M0`), [`Error::NonFinite`];
/// * [`Error::InvalidArgument`] for an `M0` that is not symmetric (see [`SYMMETRY_TOLERANCE`]), an
///   empty `measured` list, an index out of range or listed twice;
/// * [`Error::NotPositiveDefinite`] for an `M0` that is not positive definite (not an inertia
///   matrix); [`Error::Singular`] for one singular to working precision.
///
/// # Examples
/// ```
/// use luenberger::model::second_order_model;
/// use nalgebra::dmatrix;
/// // One joint: inertia 2, damping 1, stiffness 8: q̈ = −4 q − 0.5 q̇ + τ / 2.
/// let sys = second_order_model(&dmatrix![2.0], &dmatrix![1.0], Some(&dmatrix![8.0]), None)?;
/// assert_eq!(sys.a(), &dmatrix![0.0, 1.0; -4.0, -0.5]);
/// assert_eq!(sys.b(), &dmatrix![0.0; 0.5]);
/// # Ok::<(), luenberger::Error>(())
/// ```
pub fn second_order_model(
    m0: &DMatrix<f64>,
    d0: &DMatrix<f64>,
    k0: Option<&DMatrix<f64>>,
    measured: Option<&[usize]>,
) -> Result<ContinuousStateSpace> {
    let n = m0.nrows();
    if n == 0 || m0.ncols() == 0 {
        return Err(Error::Empty { what: "M0" });
    }
    let square = |what: &'static str, m: &DMatrix<f64>| -> Result<()> {
        if m.nrows() != n || m.ncols() != n {
            return Err(Error::Shape {
                what,
                expected: format!("{n}x{n} (the size of M0)"),
                actual_rows: m.nrows(),
                actual_cols: m.ncols(),
            });
        }
        crate::validate::finite(what, m)
    };
    square("M0", m0)?;
    square("D0", d0)?;
    let zero = DMatrix::zeros(n, n);
    let k0 = match k0 {
        Some(k) => {
            square("K0", k)?;
            k
        }
        None => &zero,
    };
    // An inertia matrix is symmetric positive definite; anything else is not a mass matrix.
    let asym = (m0 - m0.transpose()).amax();
    if asym > SYMMETRY_TOLERANCE * m0.amax() {
        return Err(Error::InvalidArgument {
            what: "M0",
            value: format!("largest |M0 - M0ᵀ| entry {asym:e}"),
            reason: "must be symmetric (an inertia matrix)".to_string(),
        });
    }
    let eig = m0.clone().symmetric_eigenvalues();
    let (lo, hi) = eig.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    let scale = eig.iter().fold(0.0_f64, |s, x| s.max(x.abs()));
    // |λ_min| at rounding level of the largest: singular, whatever its sign.
    if lo.abs() <= (n as f64) * f64::EPSILON * scale {
        return Err(Error::Singular { what: "M0", rcond: (lo / scale).abs() });
    }
    if lo < 0.0 || m0.clone().cholesky().is_none() {
        return Err(Error::NotPositiveDefinite { what: "M0", min_eigenvalue: lo, max_eigenvalue: hi });
    }
    let minv = match m0.clone().lu().try_inverse().filter(|m| m.iter().all(|x| x.is_finite())) {
        Some(m) => m,
        None => return Err(Error::Singular { what: "M0", rcond: lo / hi }),
    };
    let all: Vec<usize> = (0..n).collect();
    let measured = measured.unwrap_or(&all);
    if measured.is_empty() {
        return Err(Error::InvalidArgument {
            what: "measured",
            value: "[]".to_string(),
            reason: "needs at least one measured joint".to_string(),
        });
    }
    for (k, &i) in measured.iter().enumerate() {
        if i >= n {
            return Err(Error::InvalidArgument {
                what: "measured",
                value: i.to_string(),
                reason: format!("joint index out of range (the model has {n} joints, indices 0..{})", n - 1),
            });
        }
        if measured[..k].contains(&i) {
            return Err(Error::InvalidArgument {
                what: "measured",
                value: i.to_string(),
                reason: "joint index listed twice".to_string(),
            });
        }
    }
    let mut a = DMatrix::<f64>::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * k0));
    a.view_mut((n, n), (n, n)).copy_from(&(-&minv * d0));
    let mut b = DMatrix::<f64>::zeros(2 * n, n);
    b.view_mut((n, 0), (n, n)).copy_from(&minv);
    let mut c = DMatrix::<f64>::zeros(measured.len(), 2 * n);
    for (row, &i) in measured.iter().enumerate() {
        c[(row, i)] = 1.0;
    }
    ContinuousStateSpace::new(a, b, c, None)
}
