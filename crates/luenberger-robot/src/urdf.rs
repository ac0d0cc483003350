//! Loading a URDF into a [`Model`], with all validation at the door. The XML is parsed once
//! (roxmltree) and only the elements that enter the dynamics are read (the private `raw` module).

use crate::error::{Result, RobotError};
use crate::model::{
    joint_motion, local_joints, JointKind, JointProperties, LockReason, LockedJoint, MimicMode, Model,
    TreeJoint,
};
use crate::spatial::{Inertia, Transform};
use nalgebra::{Matrix3, SymmetricEigen, Unit, Vector3};
use std::collections::{HashMap, HashSet};
use std::path::Path;

/// Relative tolerance of the triangle inequality `I₁ + I₂ ≥ I₃` on principal moments, relative
/// to the largest moment: CAD exporters round inertias, so exact equality (a thin rod or a
/// planar lamina) must pass.
pub const TRIANGLE_INEQUALITY_TOLERANCE: f64 = 1e-9;

/// Which joints are modelled and where the others are held.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOptions {
    /// Modelled joints by name; `None` means every movable (revolute, continuous, prismatic),
    /// non-mimic joint. The state order is the tree order, not the order given here.
    pub joints: Option<Vec<String>>,
    /// Positions of locked joints (rad or m). A movable joint that is neither modelled nor listed
    /// is locked at 0 clamped into its limits.
    pub lock: Vec<(String, f64)>,
    /// How mimic joints are treated.
    pub mimic: MimicMode,
    /// Gravity in the base frame (m/s²); default `[0, 0, −9.81]`.
    pub gravity: [f64; 3],
}

impl Default for ModelOptions {
    fn default() -> Self {
        ModelOptions { joints: None, lock: Vec::new(), mimic: MimicMode::Follow, gravity: [0.0, 0.0, -9.81] }
    }
}

/// Largest URDF file [`load_urdf_file`] reads: 64 MiB (the largest robot descriptions in common
/// use are a few megabytes). A longer input, such as `/dev/zero`, is an error, not an unbounded read.
pub const MAX_URDF_BYTES: u64 = 64 * 1024 * 1024;

/// Reads and loads a URDF file. See [`load_urdf`].
///
/// # Errors
/// [`RobotError::Io`] when the file cannot be read, is larger than [`MAX_URDF_BYTES`] or is not
/// UTF-8, then as [`load_urdf`].
pub fn load_urdf_file(path: impl AsRef<Path>, options: &ModelOptions) -> Result<Model> {
    use std::io::Read as _;
    let path = path.as_ref();
    let io = |reason: String| RobotError::Io { path: path.display().to_string(), reason };
    let file = std::fs::File::open(path).map_err(|e| io(e.to_string()))?;
    let mut bytes = Vec::new();
    file.take(MAX_URDF_BYTES + 1).read_to_end(&mut bytes).map_err(|e| io(e.to_string()))?;
    if bytes.len() as u64 > MAX_URDF_BYTES {
        return Err(io(format!("the file is larger than the limit of {MAX_URDF_BYTES} bytes")));
    }
    let text = String::from_utf8(bytes).map_err(|e| io(format!("not UTF-8 text: {e}")))?;
    load_urdf(&text, options)
}

/// Builds a fixed-base [`Model`] from URDF text.
///
/// The URDF's root link is the fixed base. Links attached by fixed joints, and by movable
/// joints that are not modelled (locked), are merged into their parent body.
///
/// # Errors
/// Every problem is a [`RobotError`] that names the link or joint: malformed XML, duplicate or
/// unknown names, a non-tree structure (kinematic loop), floating/planar/spherical joints, a
/// moving link without `<inertial>`, a non-positive mass, an inertia that is not positive
/// definite or violates the triangle inequality, a zero joint axis, non-finite numbers, a joint
/// selection or lock list that names unknown, fixed or mimic joints or names a joint twice, a
/// lock position outside the joint's limits, and no modelled joint at all.
///
/// # Examples
/// ```
/// use luenberger_robot::{load_urdf, ModelOptions};
/// let urdf = r#"<robot name="pendulum">
///   <link name="base"/>
///   <link name="arm"><inertial><origin xyz="0 0 -0.5"/><mass value="1"/>
///     <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
///   <joint name="hinge" type="continuous"><parent link="base"/><child link="arm"/>
///     <axis xyz="0 1 0"/></joint>
/// </robot>"#;
/// let model = load_urdf(urdf, &ModelOptions::default())?;
/// assert_eq!(model.coordinate_names(), vec!["hinge"]);
/// # Ok::<(), luenberger_robot::RobotError>(())
/// ```
pub fn load_urdf(text: &str, options: &ModelOptions) -> Result<Model> {
    let robot = raw::read(text)?;
    let gravity = check_gravity(options.gravity)?;

    // Names.
    let mut link_index: HashMap<&str, usize> = HashMap::new();
    for (i, l) in robot.links.iter().enumerate() {
        if link_index.insert(l.name.as_str(), i).is_some() {
            return Err(RobotError::DuplicateName { kind: "link", name: l.name.clone() });
        }
    }
    let mut joint_index: HashMap<&str, usize> = HashMap::new();
    for (i, j) in robot.joints.iter().enumerate() {
        if joint_index.insert(j.name.as_str(), i).is_some() {
            return Err(RobotError::DuplicateName { kind: "joint", name: j.name.clone() });
        }
    }

    // Joint kinds and per-joint numbers.
    let mut kinds: Vec<Option<JointKind>> = Vec::with_capacity(robot.joints.len());
    let mut axes: Vec<Unit<Vector3<f64>>> = Vec::with_capacity(robot.joints.len());
    let mut origins: Vec<Transform<f64>> = Vec::with_capacity(robot.joints.len());
    let mut props: Vec<JointProperties> = Vec::with_capacity(robot.joints.len());
    for j in &robot.joints {
        let kind = match j.joint_type {
            raw::JointType::Revolute => Some(JointKind::Revolute),
            raw::JointType::Continuous => Some(JointKind::Continuous),
            raw::JointType::Prismatic => Some(JointKind::Prismatic),
            raw::JointType::Fixed => None,
            raw::JointType::Floating => return Err(unsupported(&j.name, "floating")),
            raw::JointType::Planar => return Err(unsupported(&j.name, "planar")),
            raw::JointType::Spherical => return Err(unsupported(&j.name, "spherical")),
        };
        kinds.push(kind);
        if !j.origin.is_finite() {
            let (xyz, rpy) = (j.origin.xyz, j.origin.rpy);
            return Err(invalid_joint(
                &j.name,
                match j.origin.quat_xyzw {
                    None => format!("origin xyz {xyz:?} rpy {rpy:?} is not finite"),
                    Some(quat) => format!("origin xyz {xyz:?} quat_xyzw {quat:?} is not finite"),
                },
            ));
        }
        origins.push(j.origin.transform());
        let a = Vector3::from(j.axis);
        let norm = a.norm();
        let axis = if kind.is_some() {
            if !norm.is_finite() || norm < 1e-12 {
                return Err(invalid_joint(&j.name, format!("axis {:?} is zero or not finite", j.axis)));
            }
            Unit::new_normalize(a)
        } else {
            Vector3::x_axis()
        };
        axes.push(axis);
        let (damping, friction) = j.dynamics.unwrap_or((0.0, 0.0));
        for (what, v) in [("damping", damping), ("friction", friction)] {
            if !v.is_finite() || v < 0.0 {
                return Err(invalid_joint(
                    &j.name,
                    format!("<dynamics {what}=\"{v}\"> must be finite and >= 0"),
                ));
            }
        }
        let (lower, upper) = match kind {
            Some(JointKind::Continuous) => (f64::NEG_INFINITY, f64::INFINITY),
            Some(_) => (j.limit.lower, j.limit.upper),
            None => (0.0, 0.0),
        };
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(invalid_joint(&j.name, format!("limits lower {lower} > upper {upper} or NaN")));
        }
        props.push(JointProperties {
            lower,
            upper,
            effort: j.limit.effort,
            velocity: j.limit.velocity,
            damping,
            friction,
        });
    }

    // Tree structure.
    let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); robot.links.len()];
    for (ji, j) in robot.joints.iter().enumerate() {
        let p = *link_index
            .get(j.parent.as_str())
            .ok_or_else(|| RobotError::UnknownLink { joint: j.name.clone(), link: j.parent.clone() })?;
        let c = *link_index
            .get(j.child.as_str())
            .ok_or_else(|| RobotError::UnknownLink { joint: j.name.clone(), link: j.child.clone() })?;
        if let Some(prev) = parent_joint[c] {
            return Err(RobotError::KinematicLoop {
                link: j.child.clone(),
                reason: format!("it is the child of both `{}` and `{}`", robot.joints[prev].name, j.name),
            });
        }
        parent_joint[c] = Some(ji);
        children[p].push(ji);
    }
    let roots: Vec<usize> = (0..robot.links.len()).filter(|&l| parent_joint[l].is_none()).collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            let link = robot.links.first().map(|l| l.name.clone()).unwrap_or_default();
            if robot.links.is_empty() {
                return Err(RobotError::Urdf("the robot has no link".into()));
            }
            return Err(RobotError::KinematicLoop {
                link,
                reason: "every link has a parent joint: the joints form a cycle".into(),
            });
        }
        [a, b, ..] => {
            return Err(RobotError::KinematicLoop {
                link: robot.links[*b].name.clone(),
                reason: format!(
                    "the robot has several root links (`{}` and `{}`); a URDF must be one connected tree",
                    robot.links[*a].name, robot.links[*b].name
                ),
            })
        }
    };
    // Depth-first order from the root; joints in file order among siblings.
    let mut order: Vec<usize> = Vec::with_capacity(robot.joints.len()); // joint indices
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    let mut visited_links = 1usize;
    while let Some(ji) = stack.pop() {
        order.push(ji);
        visited_links += 1;
        if visited_links > robot.links.len() {
            break;
        }
        let c = link_index.get(robot.joints[ji].child.as_str()).copied().unwrap_or(root);
        stack.extend(children[c].iter().rev().copied());
    }
    if visited_links != robot.links.len() {
        let reached: HashSet<usize> = order
            .iter()
            .filter_map(|&ji| link_index.get(robot.joints[ji].child.as_str()).copied())
            .chain(std::iter::once(root))
            .collect();
        let link = (0..robot.links.len())
            .find(|l| !reached.contains(l))
            .map(|l| robot.links[l].name.clone())
            .unwrap_or_default();
        return Err(RobotError::KinematicLoop {
            link,
            reason: "it lies on a cycle not connected to the root".into(),
        });
    }

    // Inertials.
    let mut link_inertia: Vec<Inertia<f64>> = Vec::with_capacity(robot.links.len());
    for (li, l) in robot.links.iter().enumerate() {
        let moving_joint = parent_joint[li].filter(|&ji| kinds[ji].is_some());
        let Some(inertial) = &l.inertial else {
            if let Some(ji) = moving_joint {
                return Err(RobotError::MissingInertial {
                    link: l.name.clone(),
                    joint: robot.joints[ji].name.clone(),
                });
            }
            link_inertia.push(Inertia::zero());
            continue;
        };
        link_inertia.push(check_inertial(&l.name, inertial, moving_joint.is_some())?);
    }

    // Joint selection.
    let is_mimic = |ji: usize| robot.joints[ji].mimic.is_some();
    let lookup = |name: &str, context: &str| -> Result<usize> {
        joint_index
            .get(name)
            .copied()
            .ok_or_else(|| RobotError::UnknownJoint { name: name.to_string(), context: context.to_string() })
    };
    let mut modelled: HashSet<usize> = HashSet::new();
    match &options.joints {
        Some(list) => {
            for name in list {
                let ji = lookup(name, "the joint selection")?;
                if kinds[ji].is_none() {
                    return Err(selection(name, "the joint selection", "it is a fixed joint"));
                }
                if is_mimic(ji) {
                    return Err(selection(
                        name,
                        "the joint selection",
                        "it is a mimic joint; it follows its leader or is locked (MimicMode), never modelled on its own",
                    ));
                }
                if !modelled.insert(ji) {
                    return Err(selection(name, "the joint selection", "it is named twice"));
                }
            }
        }
        None => {
            modelled.extend((0..robot.joints.len()).filter(|&ji| kinds[ji].is_some() && !is_mimic(ji)));
        }
    }
    let mut lock_given: HashMap<usize, f64> = HashMap::new();
    for (name, value) in &options.lock {
        let ji = lookup(name, "the lock list")?;
        if kinds[ji].is_none() {
            return Err(selection(name, "the lock list", "it is a fixed joint"));
        }
        if modelled.contains(&ji) {
            return Err(selection(name, "the lock list", "it is also a modelled joint"));
        }
        if is_mimic(ji) && options.mimic == MimicMode::Follow {
            return Err(selection(
                name,
                "the lock list",
                "it is a mimic joint that follows its leader (MimicMode::Follow); lock the leader or use MimicMode::Lock",
            ));
        }
        let p = &props[ji];
        if !value.is_finite() || *value < p.lower || *value > p.upper {
            return Err(RobotError::InvalidValue {
                what: format!("lock position of joint `{name}`"),
                value: *value,
                reason: format!("must be finite and within the joint limits [{}, {}]", p.lower, p.upper),
            });
        }
        if lock_given.insert(ji, *value).is_some() {
            return Err(selection(name, "the lock list", "it is named twice"));
        }
    }
    if modelled.is_empty() {
        return Err(RobotError::NoJoints);
    }
    // Leaders of followed mimic joints.
    let mut leader_of: HashMap<usize, (usize, f64, f64)> = HashMap::new();
    for (ji, j) in robot.joints.iter().enumerate() {
        let (Some(m), Some(_)) = (&j.mimic, kinds[ji]) else { continue };
        let li = lookup(&m.joint, &format!("the <mimic> of joint `{}`", j.name))?;
        if kinds[li].is_none() || is_mimic(li) {
            return Err(invalid_joint(
                &j.name,
                format!(
                    "mimics `{}`, which is fixed or itself a mimic joint (chains are not supported)",
                    m.joint
                ),
            ));
        }
        let (mult, off) = (m.multiplier.unwrap_or(1.0), m.offset.unwrap_or(0.0));
        if !mult.is_finite() || !off.is_finite() {
            return Err(invalid_joint(&j.name, "mimic multiplier/offset not finite".into()));
        }
        leader_of.insert(ji, (li, mult, off));
    }
    let default_lock = |ji: usize| {
        let p = &props[ji];
        0.0_f64.clamp(p.lower, p.upper)
    };
    let lock_position = |ji: usize| -> (f64, LockReason) {
        match lock_given.get(&ji) {
            Some(v) => (*v, LockReason::Given),
            None => (default_lock(ji), LockReason::Default),
        }
    };

    // Coordinates in tree order.
    let coordinate_joints: Vec<usize> = order.iter().copied().filter(|ji| modelled.contains(ji)).collect();
    let coord_of: HashMap<usize, usize> =
        coordinate_joints.iter().enumerate().map(|(c, &ji)| (ji, c)).collect();

    // Bodies.
    let mut link_body: Vec<Option<usize>> = vec![None; robot.links.len()];
    let mut link_in_body: Vec<Transform<f64>> = vec![Transform::identity(); robot.links.len()];
    let mut joints: Vec<TreeJoint> = Vec::new();
    let mut locked: Vec<LockedJoint> = Vec::new();
    let mut coordinates = vec![0usize; coordinate_joints.len()];
    let mut has_followers = false;
    for &ji in &order {
        let j = &robot.joints[ji];
        let (Some(&p), Some(&c)) = (link_index.get(j.parent.as_str()), link_index.get(j.child.as_str()))
        else {
            continue;
        };
        let to_joint = link_in_body[p].compose(&origins[ji]);
        // Some((coordinate, multiplier, offset)) when this joint is a tree joint.
        let mut drive: Option<(usize, f64, f64)> = None;
        let mut lock: Option<(f64, LockReason)> = None;
        if kinds[ji].is_some() {
            if let Some(&cidx) = coord_of.get(&ji) {
                drive = Some((cidx, 1.0, 0.0));
            } else if let (Some(&(li, mult, off)), MimicMode::Follow) = (leader_of.get(&ji), options.mimic) {
                match coord_of.get(&li) {
                    Some(&cidx) => drive = Some((cidx, mult, off)),
                    None => {
                        let (ql, _) = lock_position(li);
                        lock = Some((
                            mult * ql + off,
                            LockReason::MimicOfLocked { leader: robot.joints[li].name.clone() },
                        ));
                    }
                }
            } else {
                lock = Some(lock_position(ji));
            }
        }
        match (drive, kinds[ji]) {
            (Some((cidx, mult, off)), Some(kind)) => {
                let k = joints.len();
                if mult == 1.0 && off == 0.0 && coord_of.contains_key(&ji) {
                    if let Some(slot) = coordinates.get_mut(cidx) {
                        *slot = k;
                    }
                } else {
                    has_followers = true;
                }
                joints.push(TreeJoint {
                    name: j.name.clone(),
                    child_link: j.child.clone(),
                    kind,
                    parent: link_body[p],
                    placement: to_joint,
                    axis: axes[ji],
                    inertia: Inertia::zero(),
                    properties: props[ji],
                    coordinate: cidx,
                    multiplier: mult,
                    offset: off,
                });
                link_body[c] = Some(k);
                link_in_body[c] = Transform::identity();
            }
            _ => {
                let motion = match (kinds[ji], &lock) {
                    (Some(kind), Some((qv, reason))) => {
                        locked.push(LockedJoint {
                            name: j.name.clone(),
                            position: *qv,
                            reason: reason.clone(),
                        });
                        joint_motion(kind, &axes[ji], *qv)
                    }
                    _ => Transform::identity(),
                };
                link_body[c] = link_body[p];
                link_in_body[c] = to_joint.compose(&motion);
            }
        }
    }
    for (li, inertia) in link_inertia.iter().enumerate() {
        if let Some(k) = link_body[li] {
            if let Some(j) = joints.get_mut(k) {
                j.inertia = j.inertia.add(&inertia.transformed(&link_in_body[li]));
            }
        }
    }
    let local = local_joints(&joints);
    Ok(Model {
        name: robot.name.clone(),
        base_link: robot.links[root].name.clone(),
        joints,
        coordinates,
        locked,
        gravity,
        has_followers,
        local,
    })
}

fn unsupported(joint: &str, kind: &str) -> RobotError {
    RobotError::UnsupportedJoint { joint: joint.to_string(), kind: kind.to_string() }
}

fn invalid_joint(joint: &str, reason: String) -> RobotError {
    RobotError::InvalidJoint { joint: joint.to_string(), reason }
}

fn selection(joint: &str, context: &str, reason: &str) -> RobotError {
    RobotError::JointSelection {
        joint: joint.to_string(),
        context: context.to_string(),
        reason: reason.to_string(),
    }
}

fn check_gravity(g: [f64; 3]) -> Result<Vector3<f64>> {
    for (i, v) in g.iter().enumerate() {
        if !v.is_finite() {
            return Err(RobotError::InvalidValue {
                what: format!("gravity[{i}]"),
                value: *v,
                reason: "must be finite".into(),
            });
        }
    }
    Ok(Vector3::from(g))
}

/// Validates a declared `<inertial>` and returns it in the link frame.
fn check_inertial(link: &str, inertial: &raw::Inertial, moving: bool) -> Result<Inertia<f64>> {
    let mass = inertial.mass;
    let [ixx, ixy, ixz, iyy, iyz, izz] = inertial.inertia;
    let tensor = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let origin = inertial.origin.transform();
    if !mass.is_finite() || mass < 0.0 {
        return Err(RobotError::NonPositiveMass {
            link: link.to_string(),
            mass,
            reason: "a mass must be finite and positive",
        });
    }
    if tensor.iter().chain(origin.translation.iter()).chain(origin.rotation.iter()).any(|x| !x.is_finite()) {
        return Err(RobotError::InvalidInertia {
            link: link.to_string(),
            reason: "inertia or inertial origin is not finite",
            principal: [f64::NAN; 3],
        });
    }
    if mass == 0.0 {
        if moving {
            return Err(RobotError::NonPositiveMass {
                link: link.to_string(),
                mass,
                reason: "a link moved by a joint must have positive mass",
            });
        }
        if tensor.iter().any(|&x| x != 0.0) {
            return Err(RobotError::InvalidInertia {
                link: link.to_string(),
                reason: "a massless link must have a zero inertia tensor",
                principal: principal_moments(&tensor),
            });
        }
        return Ok(Inertia::zero());
    }
    let principal = principal_moments(&tensor);
    if principal.iter().any(|p| p.is_nan()) || principal[0] <= 0.0 {
        return Err(RobotError::InvalidInertia {
            link: link.to_string(),
            reason: "the inertia tensor is not positive definite",
            principal,
        });
    }
    let tol = TRIANGLE_INEQUALITY_TOLERANCE * principal[2];
    if principal[0] + principal[1] < principal[2] - tol {
        return Err(RobotError::InvalidInertia {
            link: link.to_string(),
            reason: "the principal moments violate the triangle inequality I1 + I2 >= I3",
            principal,
        });
    }
    let body = Inertia { mass, com: Vector3::zeros(), inertia_com: tensor };
    Ok(body.transformed(&origin))
}

/// Principal moments, ascending; NaN when the (bounded) eigenvalue iteration fails.
fn principal_moments(t: &Matrix3<f64>) -> [f64; 3] {
    let Some(eig) = SymmetricEigen::try_new(*t, f64::EPSILON, 200) else { return [f64::NAN; 3] };
    let e = eig.eigenvalues;
    let mut p = [e[0], e[1], e[2]];
    p.sort_by(|a, b| a.total_cmp(b));
    p
}

/// The parts of a URDF that the dynamics read, from one roxmltree pass over the text.
///
/// Follows the URDF specification as urdf-rs 0.10 reads it: `<origin>` defaults to zero, `<axis>`
/// to `1 0 0`, a missing `<limit>` to zeros; from `version="1.1"` an `<origin>` may give
/// `quat_xyzw` instead of `rpy`; from `version="1.2"` omitted limits are infinite and negative or
/// inverted limits are errors. `<visual>`, `<collision>`, `<material>` and other elements that do
/// not enter the dynamics are not read.
mod raw {
    use crate::error::{Result, RobotError};
    use crate::spatial::Transform;
    use nalgebra::{Quaternion, UnitQuaternion, Vector3};
    use roxmltree::Node;

    pub(super) struct Robot {
        pub name: String,
        pub links: Vec<Link>,
        pub joints: Vec<Joint>,
    }

    pub(super) struct Link {
        pub name: String,
        /// `None` when the link has no `<inertial>` element.
        pub inertial: Option<Inertial>,
    }

    pub(super) struct Inertial {
        pub origin: Pose,
        pub mass: f64,
        /// `ixx, ixy, ixz, iyy, iyz, izz`.
        pub inertia: [f64; 6],
    }

    #[derive(Clone, Copy, PartialEq, Eq)]
    pub(super) enum JointType {
        Revolute,
        Continuous,
        Prismatic,
        Fixed,
        Floating,
        Planar,
        Spherical,
    }

    pub(super) struct Pose {
        pub xyz: [f64; 3],
        pub rpy: [f64; 3],
        /// `quat_xyzw` (URDF 1.1), which replaces `rpy`.
        pub quat_xyzw: Option<[f64; 4]>,
    }

    impl Pose {
        const ZERO: Pose = Pose { xyz: [0.0; 3], rpy: [0.0; 3], quat_xyzw: None };

        pub fn is_finite(&self) -> bool {
            self.xyz.iter().chain(&self.rpy).chain(self.quat_xyzw.iter().flatten()).all(|x| x.is_finite())
        }

        /// The transform; a zero quaternion is the identity rotation (as in urdfdom).
        pub fn transform(&self) -> Transform<f64> {
            match self.quat_xyzw {
                None => Transform::from_xyz_rpy(self.xyz, self.rpy),
                Some([x, y, z, w]) => {
                    let q = Quaternion::new(w, x, y, z);
                    let rotation = if q.norm() > 0.0 {
                        UnitQuaternion::from_quaternion(q).to_rotation_matrix().into_inner()
                    } else {
                        nalgebra::Matrix3::identity()
                    };
                    Transform { rotation, translation: Vector3::from(self.xyz) }
                }
            }
        }
    }

    pub(super) struct Limit {
        pub lower: f64,
        pub upper: f64,
        pub effort: f64,
        pub velocity: f64,
    }

    pub(super) struct Mimic {
        pub joint: String,
        pub multiplier: Option<f64>,
        pub offset: Option<f64>,
    }

    pub(super) struct Joint {
        pub name: String,
        pub joint_type: JointType,
        pub origin: Pose,
        pub parent: String,
        pub child: String,
        pub axis: [f64; 3],
        pub limit: Limit,
        /// `(damping, friction)` of `<dynamics>`.
        pub dynamics: Option<(f64, f64)>,
        pub mimic: Option<Mimic>,
    }

    /// The URDF version of `<robot version="…">` as `(major, minor)`; missing or malformed is 1.0.
    fn version(robot: Node<'_, '_>) -> (u32, u32) {
        robot
            .attribute("version")
            .and_then(|v| {
                let (major, minor) = v.trim().split_once('.')?;
                Some((major.parse().ok()?, minor.parse().ok()?))
            })
            .unwrap_or((1, 0))
    }

    /// Where an element sits, for messages: `link `l2` <inertial>`.
    struct At<'a> {
        kind: &'static str,
        name: &'a str,
    }

    impl At<'_> {
        fn error(&self, what: String) -> RobotError {
            RobotError::Urdf(format!("{} `{}`: {what}", self.kind, self.name))
        }

        /// The only child element `tag` of `node`, if any.
        fn child<'a, 'i>(&self, node: Node<'a, 'i>, tag: &str) -> Result<Option<Node<'a, 'i>>> {
            let mut found = node.children().filter(|c| c.is_element() && c.tag_name().name() == tag);
            let first = found.next();
            if found.next().is_some() {
                return Err(
                    self.error(format!("<{}> has more than one <{tag}> element", node.tag_name().name()))
                );
            }
            Ok(first)
        }

        fn required_child<'a, 'i>(&self, node: Node<'a, 'i>, tag: &str) -> Result<Node<'a, 'i>> {
            self.child(node, tag)?
                .ok_or_else(|| self.error(format!("<{}> has no <{tag}> element", node.tag_name().name())))
        }

        fn required_attribute<'a>(&self, node: Node<'a, '_>, name: &str) -> Result<&'a str> {
            node.attribute(name)
                .ok_or_else(|| self.error(format!("<{}> has no `{name}` attribute", node.tag_name().name())))
        }

        fn float(&self, node: Node<'_, '_>, name: &str) -> Result<Option<f64>> {
            node.attribute(name)
                .map(|v| {
                    v.trim()
                        .parse::<f64>()
                        .map_err(|e| self.error(format!("<{} {name}=\"{v}\">: {e}", node.tag_name().name())))
                })
                .transpose()
        }

        fn required_float(&self, node: Node<'_, '_>, name: &str) -> Result<f64> {
            self.float(node, name)?
                .ok_or_else(|| self.error(format!("<{}> has no `{name}` attribute", node.tag_name().name())))
        }

        /// `N` whitespace-separated numbers.
        fn floats<const N: usize>(&self, node: Node<'_, '_>, name: &str) -> Result<Option<[f64; N]>> {
            let Some(v) = node.attribute(name) else { return Ok(None) };
            let bad =
                || self.error(format!("<{} {name}=\"{v}\">: expected {N} numbers", node.tag_name().name()));
            let mut out = [0.0; N];
            let mut tokens = v.split_whitespace();
            for x in &mut out {
                *x = tokens.next().and_then(|t| t.parse().ok()).ok_or_else(bad)?;
            }
            if tokens.next().is_some() {
                return Err(bad());
            }
            Ok(Some(out))
        }

        fn pose(&self, parent: Node<'_, '_>, version: (u32, u32)) -> Result<Pose> {
            let Some(o) = self.child(parent, "origin")? else { return Ok(Pose::ZERO) };
            let xyz = self.floats::<3>(o, "xyz")?.unwrap_or([0.0; 3]);
            let rpy = self.floats::<3>(o, "rpy")?;
            let quat_xyzw = if version >= (1, 1) { self.floats::<4>(o, "quat_xyzw")? } else { None };
            if rpy.is_some() && quat_xyzw.is_some() {
                return Err(self.error("<origin> gives both `rpy` and `quat_xyzw`; use one of them".into()));
            }
            Ok(Pose { xyz, rpy: rpy.unwrap_or([0.0; 3]), quat_xyzw })
        }
    }

    fn link(node: Node<'_, '_>, version: (u32, u32)) -> Result<Link> {
        let name = node
            .attribute("name")
            .ok_or_else(|| RobotError::Urdf("a <link> has no `name` attribute".into()))?;
        let at = At { kind: "link", name };
        let inertial = match at.child(node, "inertial")? {
            None => None,
            Some(i) => {
                let mass = at.required_float(at.required_child(i, "mass")?, "value")?;
                let t = at.required_child(i, "inertia")?;
                let mut inertia = [0.0; 6];
                for (v, a) in inertia.iter_mut().zip(["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]) {
                    *v = at.required_float(t, a)?;
                }
                Some(Inertial { origin: at.pose(i, version)?, mass, inertia })
            }
        };
        Ok(Link { name: name.to_string(), inertial })
    }

    fn joint(node: Node<'_, '_>, version: (u32, u32)) -> Result<Joint> {
        let name = node
            .attribute("name")
            .ok_or_else(|| RobotError::Urdf("a <joint> has no `name` attribute".into()))?;
        let at = At { kind: "joint", name };
        let joint_type = match at.required_attribute(node, "type")? {
            "revolute" => JointType::Revolute,
            "continuous" => JointType::Continuous,
            "prismatic" => JointType::Prismatic,
            "fixed" => JointType::Fixed,
            "floating" => JointType::Floating,
            "planar" => JointType::Planar,
            "spherical" => JointType::Spherical,
            other => return Err(at.error(format!("unknown joint type `{other}`"))),
        };
        let link_of = |tag: &str| -> Result<String> {
            Ok(at.required_attribute(at.required_child(node, tag)?, "link")?.to_string())
        };
        let (parent, child) = (link_of("parent")?, link_of("child")?);
        let axis = match at.child(node, "axis")? {
            Some(a) => {
                at.floats::<3>(a, "xyz")?.ok_or_else(|| at.error("<axis> has no `xyz` attribute".into()))?
            }
            None => [1.0, 0.0, 0.0],
        };
        let limit = match at.child(node, "limit")? {
            None => Limit { lower: 0.0, upper: 0.0, effort: 0.0, velocity: 0.0 },
            Some(l) if version < (1, 2) => Limit {
                lower: at.float(l, "lower")?.unwrap_or(0.0),
                upper: at.float(l, "upper")?.unwrap_or(0.0),
                effort: at.float(l, "effort")?.unwrap_or(0.0),
                velocity: at.required_float(l, "velocity")?,
            },
            Some(l) => {
                // URDF 1.2: omitted limits mean none; NaN, negative rates and lower > upper are errors.
                let get = |a: &str, default: f64| -> Result<f64> {
                    let v = at.float(l, a)?.unwrap_or(default);
                    if v.is_nan() {
                        return Err(at.error(format!("<limit {a}> is NaN")));
                    }
                    if !matches!(a, "lower" | "upper") && v < 0.0 {
                        return Err(at.error(format!("<limit {a}=\"{v}\"> is negative")));
                    }
                    Ok(v)
                };
                let limit = Limit {
                    lower: get("lower", f64::NEG_INFINITY)?,
                    upper: get("upper", f64::INFINITY)?,
                    effort: get("effort", f64::INFINITY)?,
                    velocity: get("velocity", f64::INFINITY)?,
                };
                for a in ["acceleration", "deceleration", "jerk"] {
                    get(a, f64::INFINITY)?;
                }
                if limit.upper < limit.lower {
                    return Err(at.error(format!(
                        "<limit> upper {} is smaller than lower {}",
                        limit.upper, limit.lower
                    )));
                }
                limit
            }
        };
        let dynamics = match at.child(node, "dynamics")? {
            Some(d) => {
                Some((at.float(d, "damping")?.unwrap_or(0.0), at.float(d, "friction")?.unwrap_or(0.0)))
            }
            None => None,
        };
        let mimic = match at.child(node, "mimic")? {
            Some(m) => Some(Mimic {
                joint: at.required_attribute(m, "joint")?.to_string(),
                multiplier: at.float(m, "multiplier")?,
                offset: at.float(m, "offset")?,
            }),
            None => None,
        };
        Ok(Joint {
            name: name.to_string(),
            joint_type,
            origin: at.pose(node, version)?,
            parent,
            child,
            axis,
            limit,
            dynamics,
            mimic,
        })
    }

    /// Parses `text` once: [`RobotError::Xml`] when it is not well-formed XML,
    /// [`RobotError::Urdf`] for a missing element or attribute or a malformed number.
    pub(super) fn read(text: &str) -> Result<Robot> {
        let doc = roxmltree::Document::parse(text).map_err(|e| RobotError::Xml(e.to_string()))?;
        let root = doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(RobotError::Urdf(format!(
                "the root element is <{}>, expected <robot>",
                root.tag_name().name()
            )));
        }
        let version = version(root);
        let mut robot = Robot {
            name: root.attribute("name").unwrap_or_default().to_string(),
            links: Vec::new(),
            joints: Vec::new(),
        };
        for node in root.children().filter(|n| n.is_element()) {
            match node.tag_name().name() {
                "link" => robot.links.push(link(node, version)?),
                "joint" => robot.joints.push(joint(node, version)?),
                _ => {}
            }
        }
        Ok(robot)
    }
}

#[cfg(test)]
mod tests {
    use super::raw;
    use crate::spatial::Transform;

    fn same_pose(ours: &raw::Pose, theirs: &urdf_rs::Pose) {
        let (a, b) = (ours.transform(), Transform::from_xyz_rpy(theirs.xyz.0, theirs.rpy.0));
        assert!((a.rotation - b.rotation).amax() <= 1e-12, "{:?} vs {:?}", a.rotation, b.rotation);
        assert_eq!(a.translation, b.translation);
    }

    /// Reads `text` with both readers and checks that every field the loader uses agrees.
    fn agree(text: &str) {
        let ours = raw::read(text).unwrap();
        let theirs = urdf_rs::read_from_string(text).unwrap();
        assert_eq!(ours.name, theirs.name);
        assert_eq!(ours.links.len(), theirs.links.len());
        for (a, b) in ours.links.iter().zip(&theirs.links) {
            assert_eq!(a.name, b.name);
            if let Some(i) = &a.inertial {
                let t = &b.inertial.inertia;
                assert_eq!(i.mass, b.inertial.mass.value, "{}", a.name);
                assert_eq!(i.inertia, [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz], "{}", a.name);
                same_pose(&i.origin, &b.inertial.origin);
            }
        }
        assert_eq!(ours.joints.len(), theirs.joints.len());
        for (a, b) in ours.joints.iter().zip(&theirs.joints) {
            assert_eq!(a.name, b.name);
            let kind = match b.joint_type {
                urdf_rs::JointType::Revolute => raw::JointType::Revolute,
                urdf_rs::JointType::Continuous => raw::JointType::Continuous,
                urdf_rs::JointType::Prismatic => raw::JointType::Prismatic,
                urdf_rs::JointType::Fixed => raw::JointType::Fixed,
                urdf_rs::JointType::Floating => raw::JointType::Floating,
                urdf_rs::JointType::Planar => raw::JointType::Planar,
                urdf_rs::JointType::Spherical => raw::JointType::Spherical,
            };
            assert!(a.joint_type == kind, "{}", a.name);
            same_pose(&a.origin, &b.origin);
            assert_eq!(
                (a.parent.as_str(), a.child.as_str()),
                (b.parent.link.as_str(), b.child.link.as_str())
            );
            assert_eq!(a.axis, b.axis.xyz.0);
            let l = &b.limit;
            assert_eq!(
                [a.limit.lower, a.limit.upper, a.limit.effort, a.limit.velocity],
                [l.lower, l.upper, l.effort, l.velocity],
                "{}",
                a.name
            );
            assert_eq!(a.dynamics, b.dynamics.as_ref().map(|d| (d.damping, d.friction)));
            let mimic = |m: &raw::Mimic| (m.joint.clone(), m.multiplier, m.offset);
            assert_eq!(
                a.mimic.as_ref().map(mimic),
                b.mimic.as_ref().map(|m| (m.joint.clone(), m.multiplier, m.offset))
            );
        }
    }

    #[test]
    fn the_one_pass_reader_agrees_with_urdf_rs_on_the_shared_robots() {
        for name in ["panda", "ur5", "double_pendulum"] {
            let path = format!("{}/tests/data/robots/{name}.urdf", env!("CARGO_MANIFEST_DIR"));
            agree(&std::fs::read_to_string(path).unwrap());
        }
    }

    const VERSIONED: &str = r#"<robot name="v" version="VERSION">
      <link name="base"/>
      <link name="a"><inertial><origin xyz="0 0 0.1" QUAT/><mass value="2"/>
        <inertia ixx="0.1" iyy="0.2" izz="0.25" ixy="0.01" ixz="0" iyz="0"/></inertial></link>
      <joint name="j" type="revolute"><parent link="base"/><child link="a"/>
        <origin xyz="0.1 0.2 0.3" QUAT/><axis xyz="0 0.6 0.8"/>LIMIT
        <dynamics friction="0.3"/><mimic joint="k" multiplier="2"/></joint>
    </robot>"#;

    fn versioned(version: &str, quat: &str, limit: &str) -> String {
        VERSIONED.replace("VERSION", version).replace("QUAT", quat).replace("LIMIT", limit)
    }

    #[test]
    fn urdf_versions_1_1_and_1_2_read_as_urdf_rs_reads_them() {
        let quat = r#"quat_xyzw="0.1 -0.3 0.2 0.9""#;
        for version in ["1.0", "1.1", "1.2", "x"] {
            for limit in [
                "",
                r#"<limit velocity="1"/>"#,
                r#"<limit lower="-1" upper="2" effort="3" velocity="4"/>"#,
                r#"<limit upper="2" effort="3" acceleration="5"/>"#,
            ] {
                if version != "1.2" && limit.contains("acceleration") {
                    continue; // no velocity: an error before 1.2 (checked below)
                }
                agree(&versioned(version, "", limit));
                agree(&versioned(version, quat, limit));
                agree(&versioned(version, r#"rpy="0.3 -0.2 1.1""#, limit));
            }
        }
    }

    #[test]
    fn what_urdf_rs_rejects_is_rejected() {
        let cases = [
            versioned("1.0", "", r#"<limit lower="0"/>"#),
            versioned("1.2", "", r#"<limit lower="1" upper="0"/>"#),
            versioned("1.2", "", r#"<limit effort="-1"/>"#),
            versioned("1.2", "", r#"<limit jerk="nan"/>"#),
            versioned("1.1", r#"rpy="0 0 0" quat_xyzw="0 0 0 1""#, ""),
            versioned("1.1", r#"quat_xyzw="0 0 1""#, ""),
            versioned("1.0", r#"rpy="0 0""#, ""),
            versioned("1.0", "", "").replace(r#"<mass value="2"/>"#, ""),
            versioned("1.0", "", "").replace(r#"ixy="0.01""#, ""),
            versioned("1.0", "", "").replace(r#"<mass value="2"/>"#, r#"<mass value="heavy"/>"#),
            versioned("1.0", "", "").replace(r#" type="revolute""#, ""),
            versioned("1.0", "", "").replace(r#"type="revolute""#, r#"type="hinge""#),
            versioned("1.0", "", "").replace(r#"<child link="a"/>"#, ""),
            versioned("1.0", "", "").replace(r#"<link name="a">"#, "<link>"),
            versioned("1.0", "", "").replace(r#"<mimic joint="k" multiplier="2"/>"#, "<mimic/>"),
        ];
        for text in &cases {
            assert!(urdf_rs::read_from_string(text).is_err(), "urdf-rs accepts {text}");
            let err = raw::read(text).err().unwrap_or_else(|| panic!("accepted: {text}"));
            assert!(matches!(err, crate::RobotError::Urdf(_)), "{err}");
        }
    }
}
