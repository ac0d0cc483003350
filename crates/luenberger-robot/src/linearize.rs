//! Linearization of `M(q) q̈ + C(q, q̇) q̇ + g(q) + D q̇ = τ` at an operating point
//! `(q0, q̇0, τ0)`, with exact analytic derivatives (never finite differences).
//!
//! With state `x = [q; q̇]` (all positions, then all velocities) and input `u = τ`:
//!
//! ```text
//! A = [ 0        I       ]     B = [ 0   ]     C = [ I_measured  0 ]
//!     [ ∂q̈/∂q   ∂q̈/∂q̇  ]         [ M⁻¹ ]
//! ```
//!
//! in deviation coordinates around the point. The default `τ0` is gravity compensation
//! `g(q0)`, which with `q̇0 = 0` makes the point an equilibrium. At any other point the affine
//! term `ẋ(x0, u0) = [q̇0; q̈0]` is kept in [`luenberger::OperatingPoint::drift`] and
//! [`Linearization::equilibrium`] is false, so `ẋ_dev = A x_dev + B u_dev + drift`.

use crate::dynamics::articulated::linearize_tree;
use crate::dynamics::crba::{crba_in_place, invert_mass_in_place};
use crate::dynamics::derivatives::{aba_derivatives, Damping};
use crate::dynamics::gravity::gravity;
use crate::dynamics::{check_vector, check_workspace, expand_positions, expand_rates};
use crate::error::{Result, RobotError};
use crate::model::{LockedJoint, Model};
use crate::workspace::Workspace;
use luenberger::{ContinuousStateSpace, OperatingPoint};
use nalgebra::{DMatrix, DVector};

/// The operating point and output choice, beyond `q0`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinearizeOptions {
    /// Joint velocities `q̇0`; default zero.
    pub qd0: Option<DVector<f64>>,
    /// Joint forces `τ0`; default gravity compensation `g(q0)`.
    pub tau0: Option<DVector<f64>>,
    /// Measured joint positions by name (rows of `C`, in the order given); default all
    /// modelled joints in state order, `C = [I 0]`.
    pub measured: Option<Vec<String>>,
    /// Which dissipative terms enter the model; default [`Damping::Viscous`] (URDF damping).
    pub damping: Damping,
}

/// Where `τ0` came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tau0Source {
    /// Gravity compensation `τ0 = g(q0)` (the default).
    GravityCompensation,
    /// Given by the caller.
    Given,
}

/// Friction of a modelled joint, from the URDF `<dynamics>`.
#[derive(Debug, Clone, PartialEq)]
pub struct JointFriction {
    /// Joint name.
    pub joint: String,
    /// Viscous damping coefficient (in `A` when [`Damping::Viscous`]).
    pub viscous: f64,
    /// Coulomb friction level: reported only, since `sign(q̇)` has no derivative at `q̇ = 0`.
    pub coulomb: f64,
}

/// The result of [`linearize`]: the model and what it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    /// `ẋ = A x + B u`, `y = C x` in deviation coordinates, operating point attached.
    pub system: ContinuousStateSpace,
    /// True when the drift is exactly zero (`q̇0 = 0` and `q̈0 = 0`).
    pub equilibrium: bool,
    /// Joint accelerations at the point, `q̈0`.
    pub qdd0: DVector<f64>,
    /// Largest `|drift|` entry (0 at an equilibrium).
    pub drift_norm_inf: f64,
    /// Where `τ0` came from.
    pub tau0_source: Tau0Source,
    /// State coordinate names (the order of `q` and of `q̇` in the state).
    pub coordinates: Vec<String>,
    /// Measured joints (rows of `C`).
    pub measured: Vec<String>,
    /// Damping and Coulomb friction per modelled joint.
    pub friction: Vec<JointFriction>,
    /// Which dissipative terms are in `A`.
    pub damping: Damping,
    /// Joints held fixed, with their positions.
    pub locked: Vec<LockedJoint>,
}

/// Linearizes the joint-space dynamics at `(q0, q̇0, τ0)`.
///
/// State `x = [q; q̇]`, input `u = τ` (joint forces of the modelled joints), output the
/// measured joint positions. Derivatives are analytic (Carpentier & Mansard 2018), exact to
/// rounding. Use this to obtain the plant for observer or controller design around a pose;
/// feed the result to the design crate's discretization.
///
/// # Errors
/// [`RobotError::Length`] / [`RobotError::InvalidValue`] for operating-point vectors of the
/// wrong length or with non-finite entries, [`RobotError::UnknownJoint`] /
/// [`RobotError::JointSelection`] for measured joints that are not modelled or named twice,
/// [`RobotError::SingularInertia`], [`RobotError::WorkspaceMismatch`].
///
/// # Examples
/// See the crate documentation.
///
/// # References
/// J. Carpentier and N. Mansard, "Analytical derivatives of rigid body dynamics algorithms",
/// RSS 2018; R. Featherstone, *Rigid Body Dynamics Algorithms*, Springer 2008.
pub fn linearize(
    model: &Model,
    ws: &mut Workspace,
    q0: &DVector<f64>,
    options: &LinearizeOptions,
) -> Result<Linearization> {
    let n = model.dof();
    check_vector("q0", q0, n)?;
    let qd0 = match &options.qd0 {
        Some(v) => {
            check_vector("qd0", v, n)?;
            v.clone()
        }
        None => DVector::zeros(n),
    };
    let (tau0, tau0_source) = match &options.tau0 {
        Some(t) => {
            check_vector("tau0", t, n)?;
            (t.clone(), Tau0Source::Given)
        }
        None => (gravity(model, ws, q0)?, Tau0Source::GravityCompensation),
    };
    let measured_idx = measured_indices(model, options.measured.as_deref())?;

    let mut a = zeros(2 * n, 2 * n);
    let mut b = zeros(2 * n, n);
    // O(n²): the articulated-body factorization of M(q), written straight into A and B.
    check_workspace(model, ws)?;
    expand_positions(model, q0, &mut ws.qt);
    expand_rates(model, &qd0, &mut ws.vt);
    let (qdd0, finite) = match linearize_tree(model, ws, tau0.as_slice(), options.damping, &mut a, &mut b)? {
        // The tree path checked the entries it wrote (the others are 0 or 1).
        Some((qdd, finite)) => (DVector::from_vec(qdd), finite),
        None => {
            // Mimic followers couple tree joints through one coordinate: the dense path.
            aba_derivatives(model, ws, q0, &qd0, &tau0, options.damping)?;
            for i in 0..n {
                a[(i, n + i)] = 1.0;
            }
            a.view_mut((n, 0), (n, n)).copy_from(&ws.dqdd_dq);
            a.view_mut((n, n), (n, n)).copy_from(&ws.dqdd_dv);
            b.view_mut((n, 0), (n, n)).copy_from(&ws.minv);
            let finite = a.iter().chain(b.iter()).chain(ws.qdd.iter()).all(|x| x.is_finite());
            (ws.qdd.clone(), finite)
        }
    };
    // Finite inputs whose dynamics overflow f64 (e.g. q̇0 = 1e200: the Coriolis terms are
    // quadratic in it): blame the operating point, not "matrix A has a non-finite entry".
    if !finite {
        let (what, value) = [("q0", q0), ("qd0", &qd0), ("tau0", &tau0)]
            .into_iter()
            .map(|(w, v)| (w, v.amax()))
            .fold(("q0", 0.0), |best, x| if x.1 > best.1 { x } else { best });
        return Err(RobotError::InvalidValue {
            what: format!("{what} (its largest entry)"),
            value,
            reason: "the joint-space dynamics overflow f64 at this operating point (the linearization would have non-finite entries); use smaller velocities or forces".to_string(),
        });
    }
    let mut c = zeros(measured_idx.len(), 2 * n);
    for (r, &i) in measured_idx.iter().enumerate() {
        c[(r, i)] = 1.0;
    }
    let mut x0 = DVector::zeros(2 * n);
    x0.rows_mut(0, n).copy_from(q0);
    x0.rows_mut(n, n).copy_from(&qd0);
    let mut drift = DVector::zeros(2 * n);
    drift.rows_mut(0, n).copy_from(&qd0);
    drift.rows_mut(n, n).copy_from(&qdd0);
    // y0 = C x0: C selects the measured positions.
    let y0 = DVector::from_iterator(measured_idx.len(), measured_idx.iter().map(|&i| x0[i]));
    let op = OperatingPoint { x: x0, u: tau0, y: y0, drift };
    let equilibrium = op.is_equilibrium();
    let drift_norm_inf = op.drift.amax();
    // D = 0: `None` lets the model allocate it zeroed, with no pass over it.
    let system = ContinuousStateSpace::new(a, b, c, None)?.with_operating_point(op)?;

    let names: Vec<String> = model.coordinate_names().into_iter().map(str::to_string).collect();
    let friction = (0..n)
        .filter_map(|i| model.coordinate_joint(i))
        .map(|j| JointFriction {
            joint: j.name.clone(),
            viscous: j.properties.damping,
            coulomb: j.properties.friction,
        })
        .collect();
    Ok(Linearization {
        system,
        equilibrium,
        qdd0,
        drift_norm_inf,
        tau0_source,
        measured: measured_idx.iter().filter_map(|&i| names.get(i).cloned()).collect(),
        coordinates: names,
        friction,
        damping: options.damping,
        locked: model.locked_joints().to_vec(),
    })
}

/// `M(q)` and `M(q)⁻¹` together (CRBA and one Cholesky factorization).
///
/// # Errors
/// As [`crate::dynamics::crba::crba`], plus [`RobotError::SingularInertia`].
pub fn mass_and_inverse(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>)> {
    crate::dynamics::check_workspace(model, ws)?;
    check_vector("q", q, model.dof())?;
    crate::dynamics::expand_positions(model, q, &mut ws.qt);
    crate::dynamics::kinematics(model, ws);
    crba_in_place(model, ws);
    invert_mass_in_place(model, ws)?;
    Ok((ws.mass.clone(), ws.minv.clone()))
}

/// A zero matrix from zeroed memory (`calloc`: the pages of a large one come zero from the
/// system instead of being cleared first, and a block that stays zero costs no writes).
fn zeros(rows: usize, cols: usize) -> DMatrix<f64> {
    DMatrix::from_vec(rows, cols, vec![0.0; rows * cols])
}

fn measured_indices(model: &Model, measured: Option<&[String]>) -> Result<Vec<usize>> {
    let Some(list) = measured else { return Ok((0..model.dof()).collect()) };
    let mut out = Vec::with_capacity(list.len());
    for name in list {
        let i = model.coordinate_index(name).ok_or_else(|| RobotError::UnknownJoint {
            name: name.clone(),
            context: "the measured joints (must be modelled joints)".into(),
        })?;
        if out.contains(&i) {
            return Err(RobotError::JointSelection {
                joint: name.clone(),
                context: "the measured joints".into(),
                reason: "it is named twice".into(),
            });
        }
        out.push(i);
    }
    if out.is_empty() {
        return Err(RobotError::InvalidValue {
            what: "number of measured joints".into(),
            value: 0.0,
            reason: "at least one joint must be measured".into(),
        });
    }
    Ok(out)
}
