//! Loading a URDF (parsed by urdf-rs) into a [`Model`], with all validation at the door.
//!
//! urdf-rs gives a link without `<inertial>` a zero inertia without a word, so the raw XML is read
//! as well (roxmltree) to know which links really declare one.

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
    let declared_inertial = links_declaring_inertial(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| RobotError::Urdf(e.to_string()))?;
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
            urdf_rs::JointType::Revolute => Some(JointKind::Revolute),
            urdf_rs::JointType::Continuous => Some(JointKind::Continuous),
            urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
            urdf_rs::JointType::Fixed => None,
            urdf_rs::JointType::Floating => return Err(unsupported(&j.name, "floating")),
            urdf_rs::JointType::Planar => return Err(unsupported(&j.name, "planar")),
            urdf_rs::JointType::Spherical => return Err(unsupported(&j.name, "spherical")),
        };
        kinds.push(kind);
        let xyz = j.origin.xyz.0;
        let rpy = j.origin.rpy.0;
        if xyz.iter().chain(rpy.iter()).any(|x| !x.is_finite()) {
            return Err(invalid_joint(&j.name, format!("origin xyz {xyz:?} rpy {rpy:?} is not finite")));
        }
        origins.push(Transform::from_xyz_rpy(xyz, rpy));
        let a = Vector3::from(j.axis.xyz.0);
        let norm = a.norm();
        let axis = if kind.is_some() {
            if !norm.is_finite() || norm < 1e-12 {
                return Err(invalid_joint(&j.name, format!("axis {:?} is zero or not finite", j.axis.xyz.0)));
            }
            Unit::new_normalize(a)
        } else {
            Vector3::x_axis()
        };
        axes.push(axis);
        let (damping, friction) = j.dynamics.as_ref().map(|d| (d.damping, d.friction)).unwrap_or((0.0, 0.0));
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
            .get(j.parent.link.as_str())
            .ok_or_else(|| RobotError::UnknownLink { joint: j.name.clone(), link: j.parent.link.clone() })?;
        let c = *link_index
            .get(j.child.link.as_str())
            .ok_or_else(|| RobotError::UnknownLink { joint: j.name.clone(), link: j.child.link.clone() })?;
        if let Some(prev) = parent_joint[c] {
            return Err(RobotError::KinematicLoop {
                link: j.child.link.clone(),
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
        let c = link_index.get(robot.joints[ji].child.link.as_str()).copied().unwrap_or(root);
        stack.extend(children[c].iter().rev().copied());
    }
    if visited_links != robot.links.len() {
        let reached: HashSet<usize> = order
            .iter()
            .filter_map(|&ji| link_index.get(robot.joints[ji].child.link.as_str()).copied())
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
        let declared = declared_inertial.contains(l.name.as_str());
        if !declared {
            if let Some(ji) = moving_joint {
                return Err(RobotError::MissingInertial {
                    link: l.name.clone(),
                    joint: robot.joints[ji].name.clone(),
                });
            }
            link_inertia.push(Inertia::zero());
            continue;
        }
        link_inertia.push(check_inertial(&l.name, &l.inertial, moving_joint.is_some())?);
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
        let (Some(&p), Some(&c)) =
            (link_index.get(j.parent.link.as_str()), link_index.get(j.child.link.as_str()))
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
                    child_link: j.child.link.clone(),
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

/// Names of the `<link>` elements that contain an `<inertial>` element.
fn links_declaring_inertial(text: &str) -> Result<HashSet<String>> {
    let doc = roxmltree::Document::parse(text).map_err(|e| RobotError::Xml(e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(RobotError::Urdf(format!(
            "the root element is <{}>, expected <robot>",
            root.tag_name().name()
        )));
    }
    Ok(root
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "link")
        .filter(|l| l.children().any(|n| n.is_element() && n.tag_name().name() == "inertial"))
        .filter_map(|l| l.attribute("name").map(str::to_string))
        .collect())
}

/// Validates a declared `<inertial>` and returns it in the link frame.
fn check_inertial(link: &str, inertial: &urdf_rs::Inertial, moving: bool) -> Result<Inertia<f64>> {
    let mass = inertial.mass.value;
    let i = &inertial.inertia;
    let tensor = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
    let origin = Transform::from_xyz_rpy(inertial.origin.xyz.0, inertial.origin.rpy.0);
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
