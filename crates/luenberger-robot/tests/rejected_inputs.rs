//! Bad input gets a typed error naming the link or joint, never a panic.

mod common;

use common::*;
use luenberger_robot::dynamics::{aba::aba, crba::crba, rnea::rnea};
use luenberger_robot::{
    linearize, load_urdf, load_urdf_file, LinearizeOptions, MimicMode, ModelOptions, RobotError, Workspace,
};
use nalgebra::{dvector, DVector};

const INERTIAL: &str = r#"<inertial><origin xyz="0 0 -0.2"/><mass value="1"/>
  <inertia ixx="0.01" iyy="0.01" izz="0.002" ixy="0" ixz="0" iyz="0"/></inertial>"#;

/// A two-link arm whose second link and joint can be replaced.
fn arm(link2_inertial: &str, joint2_type: &str, extra: &str) -> String {
    format!(
        r#"<robot name="arm">
  <link name="base"/>
  <link name="l1">{INERTIAL}</link>
  <link name="l2">{link2_inertial}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="{joint2_type}"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  {extra}
</robot>"#
    )
}

fn load(text: &str) -> Result<luenberger_robot::Model, RobotError> {
    load_urdf(text, &ModelOptions::default())
}

#[test]
fn the_baseline_arm_loads() {
    let m = load(&arm(INERTIAL, "revolute", "")).unwrap();
    assert_eq!(m.coordinate_names(), vec!["j1", "j2"]);
}

#[test]
fn malformed_xml() {
    let err = load("<robot name='x'><link name='a'></robot>").unwrap_err();
    assert!(matches!(err, RobotError::Xml(_)), "{err}");
    let err = load("").unwrap_err();
    assert!(matches!(err, RobotError::Xml(_)), "{err}");
    let err = load("<notarobot/>").unwrap_err();
    assert!(matches!(err, RobotError::Urdf(_)), "{err}");
}

#[test]
fn missing_file() {
    let err = load_urdf_file("/nonexistent/robot.urdf", &ModelOptions::default()).unwrap_err();
    assert!(matches!(err, RobotError::Io { .. }), "{err}");
}

#[test]
fn moving_link_without_inertial() {
    let err = load(&arm("", "revolute", "")).unwrap_err();
    assert_eq!(err, RobotError::MissingInertial { link: "l2".into(), joint: "j2".into() });
    assert!(err.to_string().contains("l2") && err.to_string().contains("zero mass"));
}

#[test]
fn fixed_link_without_inertial_is_a_frame() {
    // A link without <inertial> behind a fixed joint is a massless frame: the arm keeps one
    // coordinate, and its mass matrix is that of the arm without the link.
    let with_frame = load(&arm("", "fixed", "")).unwrap();
    assert_eq!(with_frame.coordinate_names(), vec!["j1"]);
    let without = load(&format!(
        r#"<robot name="arm">
  <link name="base"/>
  <link name="l1">{INERTIAL}</link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"#
    ))
    .unwrap();
    let q = dvector![0.7];
    let m_frame = crba(&with_frame, &mut Workspace::new(&with_frame), &q).unwrap();
    let m_none = crba(&without, &mut Workspace::new(&without), &q).unwrap();
    assert!(m_none[(0, 0)] > 0.0);
    assert!((&m_frame - &m_none).norm() <= 1e-15 * m_none.norm(), "{m_frame} vs {m_none}");
}

#[test]
fn non_positive_mass() {
    for mass in ["-1", "0"] {
        let inertial = format!(
            r#"<inertial><mass value="{mass}"/><inertia ixx="0" iyy="0" izz="0" ixy="0" ixz="0" iyz="0"/></inertial>"#
        );
        let err = load(&arm(&inertial, "revolute", "")).unwrap_err();
        assert!(matches!(&err, RobotError::NonPositiveMass { link, .. } if link == "l2"), "{err}");
    }
    let nan = r#"<inertial><mass value="nan"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let err = load(&arm(nan, "revolute", "")).unwrap_err();
    assert!(
        matches!(&err, RobotError::NonPositiveMass { link, .. } if link == "l2")
            || matches!(err, RobotError::Urdf(_))
    );
}

#[test]
fn inertia_not_positive_definite_or_violating_triangle_inequality() {
    let not_pd = r#"<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="-0.001" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let err = load(&arm(not_pd, "revolute", "")).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidInertia { link, reason, .. } if link == "l2" && reason.contains("positive definite")),
        "{err}"
    );
    let triangle = r#"<inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.05" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let err = load(&arm(triangle, "revolute", "")).unwrap_err();
    assert!(
        matches!(&err, RobotError::InvalidInertia { link, reason, .. } if link == "l2" && reason.contains("triangle")),
        "{err}"
    );
    let massless_with_inertia = r#"<inertial><mass value="0"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let err = load(&arm(massless_with_inertia, "fixed", "")).unwrap_err();
    assert!(matches!(&err, RobotError::InvalidInertia { link, .. } if link == "l2"), "{err}");
}

#[test]
fn floating_and_planar_joints_are_out_of_scope() {
    for kind in ["floating", "planar"] {
        let err = load(&arm(INERTIAL, kind, "")).unwrap_err();
        assert!(matches!(&err, RobotError::UnsupportedJoint { joint, .. } if joint == "j2"), "{err}");
        assert!(err.to_string().contains("fixed-base"), "{err}");
    }
}

#[test]
fn kinematic_loops_and_broken_trees() {
    // l2 gets a second parent.
    let two_parents = arm(
        INERTIAL,
        "revolute",
        r#"<joint name="j3" type="fixed"><parent link="base"/><child link="l2"/></joint>"#,
    );
    let err = load(&two_parents).unwrap_err();
    assert!(matches!(&err, RobotError::KinematicLoop { link, .. } if link == "l2"), "{err}");
    // base gets a parent: every link has a parent.
    let cycle = arm(
        INERTIAL,
        "revolute",
        r#"<joint name="j3" type="fixed"><parent link="l2"/><child link="base"/></joint>"#,
    );
    let err = load(&cycle).unwrap_err();
    assert!(matches!(err, RobotError::KinematicLoop { .. }), "{err}");
    // Two separate trees.
    let two_roots = arm(INERTIAL, "revolute", r#"<link name="stray"/>"#);
    let err = load(&two_roots).unwrap_err();
    assert!(matches!(&err, RobotError::KinematicLoop { link, .. } if link == "stray"), "{err}");
    // A cycle disconnected from the root.
    let island = arm(INERTIAL, "revolute", r#"<link name="x">"#.to_string().as_str()).replace(
        r#"<link name="x">"#,
        &format!(
            r#"<link name="x">{INERTIAL}</link><link name="y">{INERTIAL}</link>
        <joint name="jx" type="revolute"><parent link="x"/><child link="y"/><axis xyz="1 0 0"/></joint>
        <joint name="jy" type="revolute"><parent link="y"/><child link="x"/><axis xyz="1 0 0"/></joint>"#
        ),
    );
    let err = load(&island).unwrap_err();
    assert!(matches!(err, RobotError::KinematicLoop { .. }), "{err}");
}

#[test]
fn unknown_and_duplicate_names() {
    let bad_link = arm(INERTIAL, "revolute", "").replace(r#"<child link="l2"/>"#, r#"<child link="nope"/>"#);
    let err = load(&bad_link).unwrap_err();
    assert_eq!(err, RobotError::UnknownLink { joint: "j2".into(), link: "nope".into() });
    let dup = arm(INERTIAL, "revolute", r#"<link name="l1"/>"#);
    assert!(matches!(load(&dup).unwrap_err(), RobotError::DuplicateName { kind: "link", .. }));
    let text = arm(INERTIAL, "revolute", "");
    let opts = ModelOptions { joints: Some(vec!["j1".into(), "wrist".into()]), ..ModelOptions::default() };
    let err = load_urdf(&text, &opts).unwrap_err();
    assert!(matches!(&err, RobotError::UnknownJoint { name, .. } if name == "wrist"), "{err}");
    let opts = ModelOptions { lock: vec![("elbow".into(), 0.0)], ..ModelOptions::default() };
    let err = load_urdf(&text, &opts).unwrap_err();
    assert!(matches!(&err, RobotError::UnknownJoint { name, .. } if name == "elbow"), "{err}");
}

#[test]
fn inconsistent_joint_selection() {
    let text = arm(INERTIAL, "revolute", "");
    let twice = ModelOptions { joints: Some(vec!["j1".into(), "j1".into()]), ..ModelOptions::default() };
    assert!(matches!(load_urdf(&text, &twice).unwrap_err(), RobotError::JointSelection { .. }));
    let both = ModelOptions { lock: vec![("j1".into(), 0.0)], ..ModelOptions::default() };
    assert!(matches!(load_urdf(&text, &both).unwrap_err(), RobotError::JointSelection { .. }));
    let outside = ModelOptions {
        joints: Some(vec!["j1".into()]),
        lock: vec![("j2".into(), 2.0)],
        ..ModelOptions::default()
    };
    let err = load_urdf(&text, &outside).unwrap_err();
    assert!(matches!(&err, RobotError::InvalidValue { what, .. } if what.contains("j2")), "{err}");
    let nan = ModelOptions {
        joints: Some(vec!["j1".into()]),
        lock: vec![("j2".into(), f64::NAN)],
        ..ModelOptions::default()
    };
    assert!(matches!(load_urdf(&text, &nan).unwrap_err(), RobotError::InvalidValue { .. }));
    let none = ModelOptions { joints: Some(vec![]), ..ModelOptions::default() };
    assert_eq!(load_urdf(&text, &none).unwrap_err(), RobotError::NoJoints);
    let fixed = arm(INERTIAL, "fixed", "");
    let opts = ModelOptions { joints: Some(vec!["j2".into()]), ..ModelOptions::default() };
    assert!(matches!(load_urdf(&fixed, &opts).unwrap_err(), RobotError::JointSelection { .. }));
    let gravity = ModelOptions { gravity: [0.0, f64::INFINITY, 0.0], ..ModelOptions::default() };
    assert!(matches!(load_urdf(&text, &gravity).unwrap_err(), RobotError::InvalidValue { .. }));
}

#[test]
fn mimic_joints_cannot_be_modelled_or_locked_while_following() {
    let path = robot_path("panda.urdf");
    let opts = ModelOptions { joints: Some(vec!["panda_finger_joint2".into()]), ..ModelOptions::default() };
    let err = load_urdf_file(&path, &opts).unwrap_err();
    assert!(
        matches!(&err, RobotError::JointSelection { joint, .. } if joint == "panda_finger_joint2"),
        "{err}"
    );
    let opts = ModelOptions { lock: vec![("panda_finger_joint2".into(), 0.01)], ..ModelOptions::default() };
    let err = load_urdf_file(&path, &opts).unwrap_err();
    assert!(
        matches!(&err, RobotError::JointSelection { joint, .. } if joint == "panda_finger_joint2"),
        "{err}"
    );
    let opts = ModelOptions {
        lock: vec![("panda_finger_joint2".into(), 0.01)],
        mimic: MimicMode::Lock,
        ..ModelOptions::default()
    };
    assert!(load_urdf_file(&path, &opts).is_ok());
}

#[test]
fn zero_axis() {
    let text = arm(INERTIAL, "revolute", "").replace(r#"<axis xyz="0 1 0"/>"#, r#"<axis xyz="0 0 0"/>"#);
    let err = load(&text).unwrap_err();
    assert!(matches!(&err, RobotError::InvalidJoint { joint, .. } if joint == "j2"), "{err}");
}

#[test]
fn wrong_lengths_and_non_finite_values() {
    let model = reference_model("ur5");
    let mut ws = Workspace::new(&model);
    let z = DVector::zeros(6);
    let short = DVector::zeros(5);
    assert!(matches!(
        crba(&model, &mut ws, &short).unwrap_err(),
        RobotError::Length { what: "q", expected: 6, actual: 5 }
    ));
    assert!(matches!(
        rnea(&model, &mut ws, &z, &short, &z).unwrap_err(),
        RobotError::Length { what: "v", .. }
    ));
    assert!(matches!(
        aba(&model, &mut ws, &z, &z, &short).unwrap_err(),
        RobotError::Length { what: "tau", .. }
    ));
    let mut nan = z.clone();
    nan[3] = f64::NAN;
    assert!(matches!(rnea(&model, &mut ws, &nan, &z, &z).unwrap_err(), RobotError::InvalidValue { .. }));
    let err = linearize(&model, &mut ws, &short, &LinearizeOptions::default()).unwrap_err();
    assert!(matches!(err, RobotError::Length { what: "q0", .. }));
    let opts = LinearizeOptions { qd0: Some(dvector![1.0]), ..LinearizeOptions::default() };
    assert!(matches!(
        linearize(&model, &mut ws, &z, &opts).unwrap_err(),
        RobotError::Length { what: "qd0", .. }
    ));
    let opts = LinearizeOptions { tau0: Some(nan.clone()), ..LinearizeOptions::default() };
    assert!(matches!(linearize(&model, &mut ws, &z, &opts).unwrap_err(), RobotError::InvalidValue { .. }));
    let opts = LinearizeOptions { measured: Some(vec!["tool0".into()]), ..LinearizeOptions::default() };
    assert!(matches!(linearize(&model, &mut ws, &z, &opts).unwrap_err(), RobotError::UnknownJoint { .. }));
    let opts = LinearizeOptions { measured: Some(vec![]), ..LinearizeOptions::default() };
    assert!(matches!(linearize(&model, &mut ws, &z, &opts).unwrap_err(), RobotError::InvalidValue { .. }));
    // A workspace of another model.
    let other = reference_model("double_pendulum");
    let mut ws2 = Workspace::new(&other);
    assert!(matches!(crba(&model, &mut ws2, &z).unwrap_err(), RobotError::WorkspaceMismatch { .. }));
}

#[test]
fn named_operating_point_values() {
    let model = reference_model("panda");
    let q = model
        .named_vector("q0", &[("panda_joint4".into(), -2.0), ("panda_joint2".into(), -0.5)], Some(0.0))
        .unwrap();
    assert_eq!(q, nalgebra::dvector![0.0, -0.5, 0.0, -2.0, 0.0, 0.0, 0.0]);
    let err = model.named_vector("q0", &[("panda_finger_joint1".into(), 0.0)], Some(0.0)).unwrap_err();
    assert!(matches!(&err, RobotError::UnknownJoint { name, .. } if name == "panda_finger_joint1"), "{err}");
    let err = model.named_vector("q0", &[("elbow".into(), 0.0)], Some(0.0)).unwrap_err();
    assert!(matches!(&err, RobotError::UnknownJoint { name, .. } if name == "elbow"), "{err}");
    let twice = [("panda_joint1".to_string(), 0.0), ("panda_joint1".to_string(), 1.0)];
    assert!(matches!(
        model.named_vector("q0", &twice, Some(0.0)).unwrap_err(),
        RobotError::JointSelection { .. }
    ));
    let err = model.named_vector("q0", &[("panda_joint1".into(), 0.0)], None).unwrap_err();
    assert!(matches!(&err, RobotError::InvalidValue { what, .. } if what.contains("panda_joint2")), "{err}");
    let err = model.named_vector("tau0", &[("panda_joint1".into(), f64::INFINITY)], Some(0.0)).unwrap_err();
    assert!(matches!(err, RobotError::InvalidValue { .. }));
}
