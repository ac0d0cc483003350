//! The linearization: finite-difference cross-check of the analytic derivatives (tests only,
//! never in the product path), equilibrium and drift, damping, measured joints, locked and
//! mimic joints.

mod common;

use common::*;
use luenberger_robot::dynamics::{aba::aba, crba::crba, gravity::gravity};
use luenberger_robot::{
    linearize, load_urdf, load_urdf_file, Damping, LinearizeOptions, LockReason, MimicMode, Model,
    ModelOptions, Tau0Source, Workspace,
};
use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Forward dynamics with viscous damping, the function the linearization differentiates.
fn qdd(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
) -> DVector<f64> {
    let d = DVector::from_vec(model.damping());
    let tau_eff = tau - d.component_mul(v);
    aba(model, ws, q, v, &tau_eff).unwrap()
}

/// Central-difference Jacobian of `qdd` in q, v and tau.
fn fd_jacobians(
    model: &Model,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let mut ws = Workspace::new(model);
    let n = model.dof();
    let h = 1e-6;
    let mut jq = DMatrix::zeros(n, n);
    let mut jv = DMatrix::zeros(n, n);
    let mut jt = DMatrix::zeros(n, n);
    for k in 0..n {
        let mut e = DVector::zeros(n);
        e[k] = h;
        let col =
            (qdd(model, &mut ws, &(q + &e), v, tau) - qdd(model, &mut ws, &(q - &e), v, tau)) / (2.0 * h);
        jq.set_column(k, &col);
        let col =
            (qdd(model, &mut ws, q, &(v + &e), tau) - qdd(model, &mut ws, q, &(v - &e), tau)) / (2.0 * h);
        jv.set_column(k, &col);
        let col =
            (qdd(model, &mut ws, q, v, &(tau + &e)) - qdd(model, &mut ws, q, v, &(tau - &e))) / (2.0 * h);
        jt.set_column(k, &col);
    }
    (jq, jv, jt)
}

fn random_point(model: &Model, rng: &mut ChaCha8Rng) -> (DVector<f64>, DVector<f64>, DVector<f64>) {
    let n = model.dof();
    let q = DVector::from_fn(n, |i, _| {
        let p = model.coordinate_joint(i).unwrap().properties;
        if p.lower.is_finite() && p.upper > p.lower + 1e-6 {
            rng.gen_range(p.lower..p.upper)
        } else {
            rng.gen_range(-3.0..3.0)
        }
    });
    let v = DVector::from_fn(n, |_, _| rng.gen_range(-2.0..2.0));
    let tau = DVector::from_fn(n, |_, _| rng.gen_range(-5.0..5.0));
    (q, v, tau)
}

#[test]
fn analytic_derivatives_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for robot in ["panda", "ur5", "double_pendulum"] {
        let model = reference_model(robot);
        let mut ws = Workspace::new(&model);
        let n = model.dof();
        for _ in 0..4 {
            let (q, v, tau) = random_point(&model, &mut rng);
            let opts = LinearizeOptions {
                qd0: Some(v.clone()),
                tau0: Some(tau.clone()),
                ..LinearizeOptions::default()
            };
            let lin = linearize(&model, &mut ws, &q, &opts).unwrap();
            let a = lin.system.a();
            let b = lin.system.b();
            let (jq, jv, jt) = fd_jacobians(&model, &q, &v, &tau);
            let blocks = [
                (a.view((n, 0), (n, n)).into_owned(), jq, "dqdd/dq"),
                (a.view((n, n), (n, n)).into_owned(), jv, "dqdd/dv"),
                (b.view((n, 0), (n, n)).into_owned(), jt, "Minv"),
            ];
            for (ours, fd, what) in blocks {
                let e = rel_err(&ours, &fd);
                assert!(e < 1e-6, "{robot} {what}: analytic vs central difference relative error {e:e}");
            }
            assert_eq!(a.view((0, 0), (n, n)).into_owned(), DMatrix::zeros(n, n));
            assert_eq!(a.view((0, n), (n, n)).into_owned(), DMatrix::identity(n, n));
            assert_eq!(b.view((0, 0), (n, n)).into_owned(), DMatrix::zeros(n, n));
        }
    }
}

#[test]
fn default_point_is_a_gravity_compensated_equilibrium() {
    let model = reference_model("panda");
    let mut ws = Workspace::new(&model);
    let q0 = DVector::from_vec(vec![0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]);
    let lin = linearize(&model, &mut ws, &q0, &LinearizeOptions::default()).unwrap();
    assert!(lin.equilibrium);
    assert_eq!(lin.tau0_source, Tau0Source::GravityCompensation);
    assert_eq!(lin.drift_norm_inf, 0.0);
    let op = lin.system.operating_point().unwrap();
    assert!(op.is_equilibrium());
    assert_eq!(op.u, gravity(&model, &mut ws, &q0).unwrap());
    assert_eq!(op.x.rows(0, 7), q0.rows(0, 7));
    assert_eq!(op.y, q0);
    assert_eq!(lin.system.c(), &DMatrix::identity(7, 14).columns(0, 14).into_owned());
    assert_eq!(lin.coordinates, PANDA_ARM.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    // Coulomb friction reported, viscous damping in A.
    assert_eq!(lin.friction.len(), 7);
    assert!(lin.friction.iter().all(|f| f.viscous == 0.003 && f.coulomb == 0.0));
    assert_eq!(lin.locked.len(), 2);
}

#[test]
fn non_equilibrium_point_keeps_its_drift() {
    let model = reference_model("ur5");
    let mut ws = Workspace::new(&model);
    let q0 = DVector::from_vec(vec![0.1, -1.2, 1.0, -0.5, 0.3, 0.2]);
    let qd0 = DVector::from_vec(vec![0.5, -0.2, 0.1, 0.0, 0.3, -0.4]);
    let tau0 = DVector::from_vec(vec![1.0, 20.0, 5.0, 0.5, -0.2, 0.1]);
    let opts =
        LinearizeOptions { qd0: Some(qd0.clone()), tau0: Some(tau0.clone()), ..LinearizeOptions::default() };
    let lin = linearize(&model, &mut ws, &q0, &opts).unwrap();
    assert!(!lin.equilibrium);
    let op = lin.system.operating_point().unwrap();
    assert!(!op.is_equilibrium());
    assert_eq!(op.drift.rows(0, 6).into_owned(), qd0);
    let expected = qdd(&model, &mut ws, &q0, &qd0, &tau0);
    assert!(rel_err_v(&op.drift.rows(6, 6).into_owned(), &expected) < 1e-12);
    assert!(lin.drift_norm_inf > 0.0);
    // Zero velocity but a torque that is not gravity compensation: still not an equilibrium.
    let opts = LinearizeOptions { tau0: Some(tau0), ..LinearizeOptions::default() };
    assert!(!linearize(&model, &mut ws, &q0, &opts).unwrap().equilibrium);
}

#[test]
fn damping_enters_the_velocity_block_only() {
    let model = reference_model("double_pendulum");
    let mut ws = Workspace::new(&model);
    let q0 = DVector::from_vec(vec![0.3, -0.4]);
    let damped = linearize(&model, &mut ws, &q0, &LinearizeOptions::default()).unwrap();
    let rigid = linearize(
        &model,
        &mut ws,
        &q0,
        &LinearizeOptions { damping: Damping::RigidBody, ..Default::default() },
    )
    .unwrap();
    let n = 2;
    let minv = rigid.system.b().view((n, 0), (n, n)).into_owned();
    let d = DMatrix::from_diagonal(&DVector::from_vec(model.damping()));
    assert_eq!(model.damping(), vec![0.05, 0.05]);
    let diff = damped.system.a().view((n, n), (n, n)) - rigid.system.a().view((n, n), (n, n));
    assert!(rel_err(&diff, &(-&minv * &d)) < 1e-12);
    assert_eq!(damped.system.a().view((n, 0), (n, n)), rigid.system.a().view((n, 0), (n, n)));
}

#[test]
fn measured_joints_choose_the_rows_of_c() {
    let model = reference_model("ur5");
    let mut ws = Workspace::new(&model);
    let opts = LinearizeOptions {
        measured: Some(vec!["wrist_1_joint".into(), "shoulder_pan_joint".into()]),
        ..LinearizeOptions::default()
    };
    let lin = linearize(&model, &mut ws, &DVector::zeros(6), &opts).unwrap();
    let c = lin.system.c();
    assert_eq!(c.shape(), (2, 12));
    assert_eq!(c[(0, 3)], 1.0);
    assert_eq!(c[(1, 0)], 1.0);
    assert_eq!(c.sum(), 2.0);
    assert_eq!(lin.measured, vec!["wrist_1_joint", "shoulder_pan_joint"]);
}

/// The Panda with the <mimic> tag removed: both fingers are independent joints.
fn panda_without_mimic() -> String {
    std::fs::read_to_string(robot_path("panda.urdf"))
        .unwrap()
        .replace(r#"<mimic joint="panda_finger_joint1"/>"#, "")
}

#[test]
fn locked_joints_are_merged_exactly() {
    let text = panda_without_mimic();
    let full = load_urdf(&text, &ModelOptions::default()).unwrap();
    assert_eq!(full.dof(), 9);
    let opts = ModelOptions {
        joints: Some(PANDA_ARM.iter().map(|s| s.to_string()).collect()),
        lock: vec![("panda_finger_joint1".into(), 0.02), ("panda_finger_joint2".into(), 0.035)],
        ..ModelOptions::default()
    };
    let locked = load_urdf(&text, &opts).unwrap();
    assert!(locked.locked_joints().iter().all(|l| l.reason == LockReason::Given));
    let mut wf = Workspace::new(&full);
    let mut wl = Workspace::new(&locked);
    let q7 = DVector::from_vec(vec![0.3, -0.5, 0.2, -2.0, 0.4, 1.5, -0.3]);
    let mut q9 = DVector::zeros(9);
    q9.rows_mut(0, 7).copy_from(&q7);
    q9[7] = 0.02;
    q9[8] = 0.035;
    let m_full = crba(&full, &mut wf, &q9).unwrap();
    let m_locked = crba(&locked, &mut wl, &q7).unwrap();
    assert!(rel_err(&m_locked, &m_full.view((0, 0), (7, 7)).into_owned()) < 1e-13);
    let g_full = gravity(&full, &mut wf, &q9).unwrap();
    let g_locked = gravity(&locked, &mut wl, &q7).unwrap();
    assert!(rel_err_v(&g_locked, &g_full.rows(0, 7).into_owned()) < 1e-13);
}

#[test]
fn mimic_followers_reduce_through_the_coupling_map() {
    // Follow mode: finger 2 moves with finger 1 (multiplier 1), one coordinate for both.
    let follow = load_urdf_file(robot_path("panda.urdf"), &ModelOptions::default()).unwrap();
    assert_eq!(follow.dof(), 8);
    assert!(follow.has_mimic_followers());
    let free = load_urdf(&panda_without_mimic(), &ModelOptions::default()).unwrap();
    let mut g = DMatrix::zeros(9, 8);
    for i in 0..8 {
        g[(i, i)] = 1.0;
    }
    g[(8, 7)] = 1.0;
    let mut wf = Workspace::new(&follow);
    let mut wr = Workspace::new(&free);
    let q8 = DVector::from_vec(vec![0.3, -0.5, 0.2, -2.0, 0.4, 1.5, -0.3, 0.015]);
    let q9 = &g * &q8;
    let m8 = crba(&follow, &mut wf, &q8).unwrap();
    let m9 = crba(&free, &mut wr, &q9).unwrap();
    assert!(rel_err(&m8, &(g.transpose() * &m9 * &g)) < 1e-13);
    // The reduced derivatives against central differences of the reduced forward dynamics.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (mut q, v, tau) = random_point(&follow, &mut rng);
    q[7] = 0.02;
    let opts =
        LinearizeOptions { qd0: Some(v.clone()), tau0: Some(tau.clone()), ..LinearizeOptions::default() };
    let lin = linearize(&follow, &mut wf, &q, &opts).unwrap();
    let (jq, jv, jt) = fd_jacobians(&follow, &q, &v, &tau);
    let n = 8;
    assert!(rel_err(&lin.system.a().view((n, 0), (n, n)).into_owned(), &jq) < 1e-6);
    assert!(rel_err(&lin.system.a().view((n, n), (n, n)).into_owned(), &jv) < 1e-6);
    assert!(rel_err(&lin.system.b().view((n, 0), (n, n)).into_owned(), &jt) < 1e-6);
    // Lock mode: the follower is locked (at 0, its lower limit), so finger 1 alone is modelled.
    let lock = load_urdf_file(
        robot_path("panda.urdf"),
        &ModelOptions { mimic: MimicMode::Lock, ..Default::default() },
    )
    .unwrap();
    assert_eq!(lock.dof(), 8);
    assert!(!lock.has_mimic_followers());
    assert_eq!(lock.locked_joints()[0].name, "panda_finger_joint2");
}

#[test]
fn follower_of_a_locked_leader_is_locked_with_it() {
    let opts = ModelOptions {
        joints: Some(PANDA_ARM.iter().map(|s| s.to_string()).collect()),
        lock: vec![("panda_finger_joint1".into(), 0.03)],
        ..ModelOptions::default()
    };
    let model = load_urdf_file(robot_path("panda.urdf"), &opts).unwrap();
    let f2 = model.locked_joints().iter().find(|l| l.name == "panda_finger_joint2").unwrap();
    assert_eq!(f2.position, 0.03);
    assert_eq!(f2.reason, LockReason::MimicOfLocked { leader: "panda_finger_joint1".into() });
}

#[test]
fn default_lock_position_is_zero_clamped_into_the_limits() {
    let text = r#"<robot name="arm">
  <link name="base"/>
  <link name="l1"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="prismatic"><parent link="l1"/><child link="l2"/><axis xyz="1 0 0"/>
    <limit lower="0.1" upper="0.5" effort="1" velocity="1"/></joint>
</robot>"#;
    let opts = ModelOptions { joints: Some(vec!["j1".into()]), ..ModelOptions::default() };
    let model = load_urdf(text, &opts).unwrap();
    assert_eq!(model.locked_joints()[0].position, 0.1);
    assert_eq!(model.locked_joints()[0].reason, LockReason::Default);
    // A mass 0.1 m off the vertical axis: inertia about z grows by m d².
    let mut ws = Workspace::new(&model);
    let m = crba(&model, &mut ws, &DVector::zeros(1)).unwrap();
    assert!((m[(0, 0)] - (0.01 + 0.01 + 1.0 * 0.1 * 0.1)).abs() < 1e-14);
}

#[test]
fn gravity_is_configurable() {
    let up = ModelOptions { gravity: [0.0, 0.0, 9.81], ..ModelOptions::default() };
    let down = load_urdf_file(robot_path("ur5.urdf"), &ModelOptions::default()).unwrap();
    let flipped = load_urdf_file(robot_path("ur5.urdf"), &up).unwrap();
    let q = DVector::from_vec(vec![0.1, -1.2, 1.0, -0.5, 0.3, 0.2]);
    let g1 = gravity(&down, &mut Workspace::new(&down), &q).unwrap();
    let g2 = gravity(&flipped, &mut Workspace::new(&flipped), &q).unwrap();
    assert!(rel_err_v(&g1, &(-g2)) < 1e-14);
    assert!(g1.amax() > 1.0);
}

/// Branched trees of 52 and 100 joints (a trunk of 4, then three branches of 16 or 32 off
/// different trunk bodies), every fifth joint prismatic, tilted and negative axes: large enough
/// for the O(n²) linearization (articulated-body solves; smaller models take the dense path; from
/// 96 joints its column blocks run on rayon's threads), checked against the dense derivatives
/// `−M⁻¹ ∂τ/∂x` with a Cholesky inverse (themselves checked against Pinocchio), both dampings,
/// several points. On the 100-joint tree the threaded result is also the same, bit for bit, as
/// the one computed on a single thread.
#[test]
fn branched_tree_linearization_matches_the_dense_derivatives() {
    for branch in [16, 32] {
        branched_tree_case(branch);
    }
}

fn branched_tree_case(branch: usize) {
    use luenberger_robot::dynamics::derivatives::aba_derivatives;
    let axes = ["0.3 0.5 0.8", "1 0 0", "0 0 -1", "0 1 0", "0 -0.6 0.8", "-1 0.2 0"];
    let mut urdf = String::from(r#"<robot name="branched"><link name="l0"/>"#);
    let mut add = |k: usize, parent: usize| {
        let kind = if k.is_multiple_of(5) { "prismatic" } else { "revolute" };
        let m = 0.5 + 0.02 * k as f64;
        urdf.push_str(&format!(
            r#"<link name="l{k}"><inertial><origin xyz="0.05 0.02 -0.1" rpy="0.2 -0.1 0.3"/><mass value="{m}"/>
               <inertia ixx="0.02" iyy="0.03" izz="0.015" ixy="0.001" ixz="-0.002" iyz="0.0015"/></inertial></link>
               <joint name="j{k}" type="{kind}"><parent link="l{parent}"/><child link="l{k}"/>
               <origin xyz="0.05 0.02 0.1" rpy="0.1 -0.3 0.2"/><axis xyz="{}"/>
               <limit lower="-0.5" upper="0.5" effort="10" velocity="1"/><dynamics damping="0.3"/></joint>"#,
            axes[k % axes.len()]
        ));
    };
    for k in 1..=4 {
        add(k, k - 1);
    }
    let mut k = 5;
    for root in [4, 2, 3] {
        let mut parent = root;
        for _ in 0..branch {
            add(k, parent);
            parent = k;
            k += 1;
        }
    }
    urdf.push_str("</robot>");
    let model = load_urdf(&urdf, &ModelOptions::default()).unwrap();
    let n = model.dof();
    assert_eq!(n, 4 + 3 * branch);
    let mut ws = Workspace::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for _ in 0..3 {
        let (q, v, tau) = random_point(&model, &mut rng);
        for damping in [Damping::RigidBody, Damping::Viscous] {
            let opts =
                LinearizeOptions { qd0: Some(v.clone()), tau0: Some(tau.clone()), measured: None, damping };
            let lin = linearize(&model, &mut ws, &q, &opts).unwrap();
            let (a, b) = (lin.system.a().clone(), lin.system.b().clone());
            let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
            let serial = one_thread.install(|| linearize(&model, &mut ws, &q, &opts).unwrap());
            assert_eq!(serial.system, lin.system, "threaded and single-thread results differ");
            aba_derivatives(&model, &mut ws, &q, &v, &tau, damping).unwrap();
            let pairs = [
                (a.view((n, 0), (n, n)).into_owned(), ws.dqdd_dq().clone(), "dqdd/dq"),
                (a.view((n, n), (n, n)).into_owned(), ws.dqdd_dv().clone(), "dqdd/dv"),
                (b.view((n, 0), (n, n)).into_owned(), ws.minv().clone(), "Minv"),
            ];
            for (ours, dense, what) in pairs {
                let e = rel_err(&ours, &dense);
                assert!(e < 1e-10, "{damping:?} {what}: O(n²) vs dense relative error {e:e}");
            }
            assert!(rel_err_v(&lin.qdd0, ws.qdd()) < 1e-10);
            assert_eq!(a.view((0, n), (n, n)).into_owned(), DMatrix::identity(n, n));
            assert_eq!(a.view((0, 0), (n, n)).into_owned(), DMatrix::zeros(n, n));
            assert_eq!(b.view((0, 0), (n, n)).into_owned(), DMatrix::zeros(n, n));
        }
    }
}
