//! # luenberger-robot
//!
//! From a URDF to an exact joint-space linearization: load a fixed-base robot (urdf-rs) into an
//! immutable [`Model`] and a preallocated [`Workspace`] (Pinocchio's Model/Data split), run the
//! rigid-body algorithms ([`dynamics::rnea`], [`dynamics::crba`], [`dynamics::aba`],
//! [`dynamics::gravity`]) and their analytic derivatives ([`dynamics::derivatives`], after
//! Carpentier & Mansard 2018), and obtain `ẋ = A x + B u` of
//! `M(q) q̈ + C(q, q̇) q̇ + g(q) + D q̇ = τ` around an operating point ([`linearize()`]) as a
//! [`luenberger::ContinuousStateSpace`] in deviation coordinates, state order `[q; q̇]`.
//!
//! Units: SI (m, kg, s, rad); gravity defaults to 9.81 m/s² along −z of the base frame.
//!
//! ```
//! use luenberger_robot::{load_urdf, linearize, LinearizeOptions, ModelOptions, Workspace};
//! use nalgebra::dvector;
//! let urdf = r#"<robot name="pendulum">
//!   <link name="base"/>
//!   <link name="arm"><inertial><origin xyz="0 0 -0.5"/><mass value="1"/>
//!     <inertia ixx="0.01" iyy="0.01" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
//!   <joint name="hinge" type="continuous"><parent link="base"/><child link="arm"/>
//!     <axis xyz="0 1 0"/><dynamics damping="0.1"/></joint>
//! </robot>"#;
//! let model = load_urdf(urdf, &ModelOptions::default())?;
//! let mut ws = Workspace::new(&model);
//! let lin = linearize(&model, &mut ws, &dvector![0.0], &LinearizeOptions::default())?;
//! // Hanging pendulum: q̈ = −(m g l / J) q − (d / J) q̇ with J = 0.01 + 1·0.5² = 0.26.
//! let a = lin.system.a();
//! assert!((a[(1, 0)] + 9.81 * 0.5 / 0.26).abs() < 1e-12);
//! assert!((a[(1, 1)] + 0.1 / 0.26).abs() < 1e-12);
//! assert!(lin.equilibrium);
//! # Ok::<(), luenberger_robot::RobotError>(())
//! ```
#![deny(missing_docs)]

pub mod dynamics;
pub mod error;
pub mod linearize;
pub mod model;
pub mod plant;
pub mod spatial;
pub mod urdf;
pub mod workspace;

pub use dynamics::derivatives::Damping;
pub use error::{Result, RobotError};
pub use linearize::{linearize, JointFriction, Linearization, LinearizeOptions, Tau0Source};
pub use model::{JointKind, JointProperties, LockReason, LockedJoint, MimicMode, Model, TreeJoint};
pub use plant::RobotPlant;
pub use urdf::{load_urdf, load_urdf_file, ModelOptions};
pub use workspace::Workspace;
