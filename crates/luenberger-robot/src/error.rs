//! The error type of the robot crate. Every variant names the link or joint at fault.

use thiserror::Error;

/// Everything that can go wrong between a URDF file and a linear model.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RobotError {
    /// The file could not be read.
    #[error("cannot read URDF file {path}: {reason}")]
    Io {
        /// The path given.
        path: String,
        /// The operating system's message.
        reason: String,
    },
    /// The text is not well-formed XML (position and message from the XML parser).
    #[error("malformed URDF XML: {0}")]
    Xml(String),
    /// The XML is well formed but not a URDF urdf-rs can read (missing attributes, bad numbers).
    #[error("invalid URDF: {0}")]
    Urdf(String),
    /// Two links or two joints share a name.
    #[error("duplicate {kind} name `{name}`")]
    DuplicateName {
        /// `"link"` or `"joint"`.
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint refers to a link that does not exist.
    #[error("joint `{joint}` refers to unknown link `{link}`")]
    UnknownLink {
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A joint name (selection, lock list, operating point, mimic leader) that the robot lacks.
    #[error("unknown joint `{name}` in {context}")]
    UnknownJoint {
        /// The name given.
        name: String,
        /// Where it was given (e.g. `"the joint selection"`).
        context: String,
    },
    /// The links do not form a tree (a link with two parents, a cycle, or several roots).
    #[error("kinematic loop or non-tree structure at link `{link}`: {reason}")]
    KinematicLoop {
        /// A link on the loop or with two parents.
        link: String,
        /// What is wrong.
        reason: String,
    },
    /// A joint type outside the scope (floating, planar, spherical).
    #[error(
        "joint `{joint}` has type {kind}, which is not supported: luenberger-robot models fixed-base arms \
         (revolute, continuous, prismatic and fixed joints)"
    )]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its URDF type.
        kind: String,
    },
    /// A moving link (child of a revolute, continuous or prismatic joint) has no `<inertial>`.
    #[error(
        "link `{link}` moves with joint `{joint}` but has no <inertial> element (urdf-rs would silently give it zero mass)"
    )]
    MissingInertial {
        /// The link.
        link: String,
        /// The joint that moves it.
        joint: String,
    },
    /// A mass that is negative, not finite, or zero on a moving link.
    #[error("link `{link}` has mass {mass}: {reason}")]
    NonPositiveMass {
        /// The link.
        link: String,
        /// The mass found.
        mass: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// A rotational inertia that is not positive definite or violates the triangle inequality.
    #[error("link `{link}` has an invalid inertia tensor: {reason} (principal moments {principal:?})")]
    InvalidInertia {
        /// The link.
        link: String,
        /// What is wrong.
        reason: &'static str,
        /// Principal moments of inertia (ascending).
        principal: [f64; 3],
    },
    /// A joint axis or origin that is zero or not finite.
    #[error("joint `{joint}`: {reason}")]
    InvalidJoint {
        /// The joint.
        joint: String,
        /// What is wrong.
        reason: String,
    },
    /// A joint is named twice, or in two roles (modelled and locked), or in a role it cannot take.
    #[error("joint `{joint}` in {context}: {reason}")]
    JointSelection {
        /// The joint.
        joint: String,
        /// Where it was named.
        context: String,
        /// What is wrong.
        reason: String,
    },
    /// A value (lock position, operating-point entry, gravity) that is not finite or out of range.
    #[error("{what} = {value}: {reason}")]
    InvalidValue {
        /// What the value is.
        what: String,
        /// The value.
        value: f64,
        /// What is allowed.
        reason: String,
    },
    /// A vector of the wrong length.
    #[error("{what} has length {actual}, expected {expected}")]
    Length {
        /// Which vector.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        actual: usize,
    },
    /// No movable joint is left to model.
    #[error("the robot has no modelled joint (every movable joint is locked or there is none)")]
    NoJoints,
    /// The joint-space inertia matrix is not positive definite at the configuration.
    #[error("the joint-space inertia matrix is not positive definite at this configuration (pivot {pivot:e} at joint `{joint}`)")]
    SingularInertia {
        /// The joint whose pivot failed.
        joint: String,
        /// The pivot value.
        pivot: f64,
    },
    /// A workspace made for another model.
    #[error("the workspace was made for a model with {workspace} tree joints, this model has {model}")]
    WorkspaceMismatch {
        /// Tree joints the workspace was sized for.
        workspace: usize,
        /// Tree joints of the model.
        model: usize,
    },
    /// An error from the design crate (building the state-space model).
    #[error(transparent)]
    Design(#[from] luenberger::Error),
}

/// Result alias of the robot crate.
pub type Result<T> = core::result::Result<T, RobotError>;
