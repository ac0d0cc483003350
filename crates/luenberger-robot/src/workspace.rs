//! Preallocated scratch memory for the dynamics algorithms (Pinocchio's `Data`).
//!
//! Create one per model with [`Workspace::new`]; every algorithm then runs without allocating
//! (the public wrappers that return owned vectors allocate only their result).

use crate::dynamics::aba::ArtInertia;
use crate::model::Model;
use crate::spatial::{InertiaParams, Transform};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};

/// Scratch memory sized for one [`Model`]. All quantities are in the base (world) frame, except
/// those of the articulated-body algorithm (`x_*`, `art_*`, `u_vec`, `c_bias`, and `vel`/`acc`
/// while it runs), which are in each body's axis frame.
#[derive(Debug, Clone)]
pub struct Workspace {
    pub(crate) ntree: usize,
    pub(crate) n: usize,
    // Tree-joint positions, velocities, accelerations, torques.
    pub(crate) qt: Vec<f64>,
    pub(crate) vt: Vec<f64>,
    pub(crate) at: Vec<f64>,
    pub(crate) taut: Vec<f64>,
    // Kinematics.
    pub(crate) pose: Vec<Transform<f64>>,
    pub(crate) s: Vec<Vector6<f64>>,
    pub(crate) inertia: Vec<InertiaParams<f64>>,
    // Recursions.
    pub(crate) vel: Vec<Vector6<f64>>,
    pub(crate) acc: Vec<Vector6<f64>>,
    pub(crate) force: Vec<Vector6<f64>>,
    pub(crate) composite: Vec<InertiaParams<f64>>,
    // Derivative terms (Carpentier–Mansard style, world frame).
    pub(crate) sdot: Vec<Vector6<f64>>,
    pub(crate) beta: Vec<Vector6<f64>>,
    pub(crate) momentum: Vec<Vector6<f64>>,
    pub(crate) inertia_dot: Vec<InertiaParams<f64>>,
    pub(crate) phi: Vec<Vector6<f64>>,
    pub(crate) gamma: Vec<Vector6<f64>>,
    pub(crate) row_r: Vec<Vector6<f64>>,
    pub(crate) row_s: Vec<Vector6<f64>>,
    // Articulated-body algorithm: each joint's transform (rotation of the body's axis frame in
    // its parent's, and its origin there).
    pub(crate) x_rot: Vec<Matrix3<f64>>,
    pub(crate) x_trans: Vec<Vector3<f64>>,
    pub(crate) art_inertia: Vec<Matrix6<f64>>,
    /// The local-frame ABA's articulated inertias as their 21 distinct entries.
    pub(crate) art_packed: Vec<ArtInertia>,
    pub(crate) art_bias: Vec<Vector6<f64>>,
    pub(crate) u_vec: Vec<Vector6<f64>>,
    pub(crate) d_inv: Vec<f64>,
    pub(crate) u_scalar: Vec<f64>,
    pub(crate) c_bias: Vec<Vector6<f64>>,
    // Joint-space matrices, tree size then coordinate size.
    pub(crate) mass_tree: DMatrix<f64>,
    pub(crate) dtau_dq_tree: DMatrix<f64>,
    pub(crate) dtau_dv_tree: DMatrix<f64>,
    pub(crate) mass: DMatrix<f64>,
    pub(crate) chol: DMatrix<f64>,
    pub(crate) minv: DMatrix<f64>,
    pub(crate) linv: DMatrix<f64>,
    pub(crate) dtau_dq: DMatrix<f64>,
    pub(crate) dtau_dv: DMatrix<f64>,
    pub(crate) dqdd_dq: DMatrix<f64>,
    pub(crate) dqdd_dv: DMatrix<f64>,
    pub(crate) qdd: DVector<f64>,
    pub(crate) tmp: DVector<f64>,
}

impl Workspace {
    /// Scratch memory for `model`.
    pub fn new(model: &Model) -> Self {
        let nt = model.joints.len();
        let n = model.dof();
        let v6 = vec![Vector6::zeros(); nt];
        let m6 = vec![Matrix6::zeros(); nt];
        let p10 = vec![InertiaParams::zero(); nt];
        Workspace {
            ntree: nt,
            n,
            qt: vec![0.0; nt],
            vt: vec![0.0; nt],
            at: vec![0.0; nt],
            taut: vec![0.0; nt],
            pose: vec![Transform::identity(); nt],
            s: v6.clone(),
            inertia: p10.clone(),
            vel: v6.clone(),
            acc: v6.clone(),
            force: v6.clone(),
            composite: p10.clone(),
            sdot: v6.clone(),
            beta: v6.clone(),
            momentum: v6.clone(),
            inertia_dot: p10,
            phi: v6.clone(),
            gamma: v6.clone(),
            row_r: v6.clone(),
            row_s: v6.clone(),
            x_rot: vec![Matrix3::identity(); nt],
            x_trans: vec![Vector3::zeros(); nt],
            art_inertia: m6,
            art_packed: vec![ArtInertia::default(); nt],
            art_bias: v6.clone(),
            u_vec: v6.clone(),
            d_inv: vec![0.0; nt],
            u_scalar: vec![0.0; nt],
            c_bias: v6,
            // The joint-space matrices are allocated by the first algorithm that needs them
            // (see `ensure_dense`): the O(n²) linearization never does.
            mass_tree: DMatrix::zeros(0, 0),
            dtau_dq_tree: DMatrix::zeros(0, 0),
            dtau_dv_tree: DMatrix::zeros(0, 0),
            mass: DMatrix::zeros(0, 0),
            chol: DMatrix::zeros(0, 0),
            minv: DMatrix::zeros(0, 0),
            linv: DMatrix::zeros(0, 0),
            dtau_dq: DMatrix::zeros(0, 0),
            dtau_dv: DMatrix::zeros(0, 0),
            dqdd_dq: DMatrix::zeros(0, 0),
            dqdd_dv: DMatrix::zeros(0, 0),
            qdd: DVector::zeros(n),
            tmp: DVector::zeros(n),
        }
    }

    /// Allocates the joint-space matrices (tree size, then coordinate size) on first use.
    pub(crate) fn ensure_dense(&mut self) {
        if self.mass.nrows() == self.n && self.mass_tree.nrows() == self.ntree {
            return;
        }
        let (nt, n) = (self.ntree, self.n);
        self.mass_tree = DMatrix::zeros(nt, nt);
        self.dtau_dq_tree = DMatrix::zeros(nt, nt);
        self.dtau_dv_tree = DMatrix::zeros(nt, nt);
        for m in [
            &mut self.mass,
            &mut self.chol,
            &mut self.minv,
            &mut self.linv,
            &mut self.dtau_dq,
            &mut self.dtau_dv,
            &mut self.dqdd_dq,
            &mut self.dqdd_dv,
        ] {
            *m = DMatrix::zeros(n, n);
        }
    }

    /// True when this workspace was made for a model of this size.
    pub(crate) fn fits(&self, model: &Model) -> bool {
        self.ntree == model.joints.len() && self.n == model.dof()
    }

    /// `∂q̈/∂q` from the last [`crate::dynamics::derivatives::aba_derivatives`] call.
    pub fn dqdd_dq(&self) -> &DMatrix<f64> {
        &self.dqdd_dq
    }

    /// `∂q̈/∂q̇` from the last derivatives call.
    pub fn dqdd_dv(&self) -> &DMatrix<f64> {
        &self.dqdd_dv
    }

    /// `M⁻¹` (= `∂q̈/∂τ`) from the last derivatives or CRBA-inverse call.
    pub fn minv(&self) -> &DMatrix<f64> {
        &self.minv
    }

    /// `q̈` from the last derivatives call.
    pub fn qdd(&self) -> &DVector<f64> {
        &self.qdd
    }

    /// `∂τ/∂q` (inverse dynamics) from the last RNEA-derivatives call.
    pub fn dtau_dq(&self) -> &DMatrix<f64> {
        &self.dtau_dq
    }

    /// `∂τ/∂q̇` (inverse dynamics, rigid-body terms) from the last RNEA-derivatives call.
    pub fn dtau_dv(&self) -> &DMatrix<f64> {
        &self.dtau_dv
    }
}
