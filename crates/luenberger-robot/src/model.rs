//! The immutable rigid-body model: a tree of bodies, each moved by one 1-DoF joint relative to its
//! parent body (Pinocchio's `Model`; the scratch memory lives in [`crate::Workspace`]).
//!
//! Bodies are the links of the URDF after merging: every link attached by a fixed joint or by a
//! locked joint is merged into its parent body (inertia added, frame kept as a constant offset).
//! A *tree joint* is a modelled joint or a mimic joint that follows a modelled leader; the
//! generalized coordinates are the modelled joints only, and tree joint `k` moves with
//! `q_k = multiplier_k · q[coordinate_k] + offset_k` (multiplier 1, offset 0 for modelled joints).

use crate::dynamics::aba::ArtInertia;
use crate::error::RobotError;
use crate::spatial::{Inertia, InertiaParams, Transform};
use nalgebra::{Matrix3, Matrix6, Unit, Vector3, Vector6};

/// The kind of a 1-DoF joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Rotation about the axis, with position limits.
    Revolute,
    /// Rotation about the axis without position limits (the angle is one coordinate, as for
    /// `Revolute`; Pinocchio instead uses a (cos, sin) pair for these).
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// True for the two rotational kinds.
    pub fn is_rotational(self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }

    /// The URDF type name.
    pub fn urdf_name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// What the URDF's `<limit>` and `<dynamics>` say about a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointProperties {
    /// Lower position limit (−∞ for continuous joints).
    pub lower: f64,
    /// Upper position limit (+∞ for continuous joints).
    pub upper: f64,
    /// Effort limit (N m or N); 0 when the URDF gives none.
    pub effort: f64,
    /// Velocity limit; 0 when the URDF gives none.
    pub velocity: f64,
    /// Viscous damping coefficient `<dynamics damping>` (N m s/rad or N s/m): torque `−d q̇`.
    pub damping: f64,
    /// Coulomb friction `<dynamics friction>` (N m or N): reported, not linearized (it is not
    /// differentiable at q̇ = 0).
    pub friction: f64,
}

/// A joint of the tree: moves body `index` relative to its parent body.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeJoint {
    /// URDF joint name.
    pub name: String,
    /// URDF name of the link it moves (the body's frame is this link's frame).
    pub child_link: String,
    /// Joint kind.
    pub kind: JointKind,
    /// Parent body (tree joint index), `None` for the fixed base.
    pub parent: Option<usize>,
    /// Joint frame at zero joint position, in the parent body's frame.
    pub placement: Transform<f64>,
    /// Unit joint axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Inertia of the merged body, in the body (joint) frame.
    pub inertia: Inertia<f64>,
    /// Limits, damping and friction.
    pub properties: JointProperties,
    /// Generalized coordinate that drives this joint.
    pub coordinate: usize,
    /// `q_joint = multiplier · q[coordinate] + offset` (URDF `<mimic>`; 1 for modelled joints).
    pub multiplier: f64,
    /// See `multiplier` (0 for modelled joints).
    pub offset: f64,
}

impl TreeJoint {
    /// Motion subspace in the joint frame, `[ω; v]`.
    pub fn subspace_local(&self) -> Vector6<f64> {
        let a = self.axis.into_inner();
        if self.kind.is_rotational() {
            Vector6::new(a[0], a[1], a[2], 0.0, 0.0, 0.0)
        } else {
            Vector6::new(0.0, 0.0, 0.0, a[0], a[1], a[2])
        }
    }

    /// Pose of the body frame in the joint frame at joint position `q`.
    pub fn motion(&self, q: f64) -> Transform<f64> {
        joint_motion(self.kind, &self.axis, q)
    }
}

/// Pose of a joint's child frame in its joint frame at position `q`.
pub(crate) fn joint_motion(kind: JointKind, axis: &Unit<Vector3<f64>>, q: f64) -> Transform<f64> {
    if kind.is_rotational() {
        Transform::rotation_about(axis, q)
    } else {
        Transform::translation(axis.into_inner() * q)
    }
}

/// A joint that is not modelled: held at a fixed position and merged into its parent body.
#[derive(Debug, Clone, PartialEq)]
pub struct LockedJoint {
    /// URDF joint name.
    pub name: String,
    /// The position it is held at (rad or m).
    pub position: f64,
    /// Why it has that position.
    pub reason: LockReason,
}

/// Where a locked joint's position comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum LockReason {
    /// Given by the user in the lock list.
    Given,
    /// Not given: 0 clamped into the joint's limits.
    Default,
    /// A mimic joint following a locked leader (`multiplier · q_leader + offset`).
    MimicOfLocked {
        /// The leader joint.
        leader: String,
    },
}

/// How mimic joints (URDF `<mimic>`) are treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MimicMode {
    /// A mimic joint moves with its leader: `q = multiplier · q_leader + offset`. It adds no
    /// coordinate; if the leader is locked the follower is locked at the matching position.
    #[default]
    Follow,
    /// A mimic joint is locked like any non-modelled joint (at the lock-list position, else 0
    /// clamped into its limits), whatever its leader does.
    Lock,
}

/// The robot model: immutable once built (see [`crate::load_urdf`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) base_link: String,
    pub(crate) joints: Vec<TreeJoint>,
    /// Tree joint index of each generalized coordinate.
    pub(crate) coordinates: Vec<usize>,
    pub(crate) locked: Vec<LockedJoint>,
    pub(crate) gravity: Vector3<f64>,
    pub(crate) has_followers: bool,
    /// The joints in the local frames of the forward-dynamics recursion (one per tree joint;
    /// derived from `joints`, rebuilt with [`local_joints`] whenever they change).
    pub(crate) local: Vec<LocalJoint>,
}

/// A tree joint as the local-frame articulated-body algorithm uses it. Each body gets a frame
/// whose z axis is its joint axis (the URDF body frame turned by a constant rotation `Q` with
/// `Q e_z = axis`), so that the motion subspace is a unit vector: `e_z` angular for a rotational
/// joint, `e_z` linear for a prismatic one, and `U = I_A S` is a column of `I_A`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct LocalJoint {
    pub parent: Option<usize>,
    /// Index of the subspace's nonzero entry in `[ω; v]`: 2 (rotational) or 5 (prismatic).
    pub axis_index: usize,
    /// Rotation of the joint frame (axis along z) at zero position in the parent's axis frame.
    pub rotation: Matrix3<f64>,
    /// Origin of the joint frame in the parent's axis frame.
    pub translation: Vector3<f64>,
    /// The body's inertia in its axis frame, as ten parameters, as the 6 × 6 matrix and as the
    /// matrix's 21 distinct entries (the articulated-body algorithm's starting point).
    pub inertia: InertiaParams<f64>,
    pub inertia6: Matrix6<f64>,
    pub inertia_packed: ArtInertia,
}

/// A rotation `Q` whose third column is the unit vector `a` (exactly the identity for `a = e_z`).
fn axis_frame(a: &Vector3<f64>) -> Matrix3<f64> {
    if a == &Vector3::z() {
        return Matrix3::identity();
    }
    let t = if a[0].abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let u = (t - a * a.dot(&t)).normalize();
    let w = a.cross(&u);
    Matrix3::from_columns(&[u, w, *a])
}

/// The local-frame data of each tree joint (see [`LocalJoint`]).
pub(crate) fn local_joints(joints: &[TreeJoint]) -> Vec<LocalJoint> {
    let frames: Vec<Matrix3<f64>> = joints.iter().map(|j| axis_frame(&j.axis.into_inner())).collect();
    joints
        .iter()
        .zip(&frames)
        .map(|(j, q)| {
            let qp = j.parent.and_then(|p| frames.get(p)).copied().unwrap_or_else(Matrix3::identity);
            let qpt = qp.transpose();
            let body = Inertia {
                mass: j.inertia.mass,
                com: q.transpose() * j.inertia.com,
                inertia_com: q.transpose() * j.inertia.inertia_com * q,
            };
            let inertia = InertiaParams::from_inertia(&body);
            LocalJoint {
                parent: j.parent,
                axis_index: if j.kind.is_rotational() { 2 } else { 5 },
                rotation: qpt * j.placement.rotation * q,
                translation: qpt * j.placement.translation,
                inertia,
                inertia6: inertia.matrix(),
                inertia_packed: ArtInertia::from_matrix(&inertia.matrix()),
            }
        })
        .collect()
}

impl Model {
    /// The robot's URDF name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The URDF root link (the fixed base).
    pub fn base_link(&self) -> &str {
        &self.base_link
    }

    /// Number of generalized coordinates (modelled joints) `n`; the state has `2n` entries.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Names of the generalized coordinates, in state order (tree order, parents first).
    pub fn coordinate_names(&self) -> Vec<&str> {
        self.coordinates.iter().filter_map(|&k| self.joints.get(k).map(|j| j.name.as_str())).collect()
    }

    /// Index of the coordinate of a modelled joint, by name.
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        self.coordinates.iter().position(|&k| self.joints.get(k).is_some_and(|j| j.name == name))
    }

    /// The joints of the tree (modelled joints and mimic followers), parents before children.
    pub fn tree_joints(&self) -> &[TreeJoint] {
        &self.joints
    }

    /// Properties (limits, damping, friction) of coordinate `i`'s joint.
    pub fn coordinate_joint(&self, i: usize) -> Option<&TreeJoint> {
        self.coordinates.get(i).and_then(|&k| self.joints.get(k))
    }

    /// Joints held fixed and merged into their parents.
    pub fn locked_joints(&self) -> &[LockedJoint] {
        &self.locked
    }

    /// Gravity vector in the base frame (m/s²).
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// True when some mimic joint follows a modelled leader (the tree has more joints than
    /// coordinates).
    pub fn has_mimic_followers(&self) -> bool {
        self.has_followers
    }

    /// A joint-space vector (e.g. `q0`, `q̇0`, `τ0`) from values given by joint name, in state
    /// order. Joints not named take `default`; with `default = None` every modelled joint must
    /// be named.
    ///
    /// # Errors
    /// [`RobotError::UnknownJoint`] for a name that is not a modelled joint (locked, fixed or
    /// absent), [`RobotError::JointSelection`] for a name given twice,
    /// [`RobotError::InvalidValue`] for a non-finite value or a joint left out without a default.
    pub fn named_vector(
        &self,
        what: &str,
        values: &[(String, f64)],
        default: Option<f64>,
    ) -> Result<nalgebra::DVector<f64>, RobotError> {
        let n = self.dof();
        let mut out: Vec<Option<f64>> = vec![None; n];
        for (name, v) in values {
            let i = self.coordinate_index(name).ok_or_else(|| RobotError::UnknownJoint {
                name: name.clone(),
                context: format!("{what} (must be a modelled joint: {})", self.coordinate_names().join(", ")),
            })?;
            if !v.is_finite() {
                return Err(RobotError::InvalidValue {
                    what: format!("{what}[{name}]"),
                    value: *v,
                    reason: "must be finite".into(),
                });
            }
            if out[i].replace(*v).is_some() {
                return Err(RobotError::JointSelection {
                    joint: name.clone(),
                    context: what.to_string(),
                    reason: "it is named twice".into(),
                });
            }
        }
        let mut vec = nalgebra::DVector::zeros(n);
        for (i, o) in out.iter().enumerate() {
            vec[i] = match (o, default) {
                (Some(v), _) => *v,
                (None, Some(d)) => d,
                (None, None) => {
                    return Err(RobotError::InvalidValue {
                        what: format!("{what}[{}]", self.coordinate_names().get(i).copied().unwrap_or("?")),
                        value: f64::NAN,
                        reason: "not given (every modelled joint needs a value)".into(),
                    })
                }
            };
        }
        Ok(vec)
    }

    /// Viscous damping of each coordinate (sum over the joints it drives, weighted by
    /// `multiplier²`, which is what the power balance gives).
    pub fn damping(&self) -> Vec<f64> {
        let mut d = vec![0.0; self.dof()];
        for j in &self.joints {
            if let Some(x) = d.get_mut(j.coordinate) {
                *x += j.multiplier * j.multiplier * j.properties.damping;
            }
        }
        d
    }
}
