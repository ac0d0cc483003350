//! Agreement with Pinocchio 4.1 (fixtures from tools/gen_pinocchio_fixtures.py) on M(q), RNEA,
//! g(q), nonlinear effects, ABA, RNEA derivatives and ABA derivatives, to 1e-9 relative, at 24
//! random configurations per robot: Panda (fingers locked), UR5, double pendulum. The
//! linearization's blocks (`∂q̈/∂q`, `∂q̈/∂q̇`, `M⁻¹`) are checked against the same references
//! (at these sizes `linearize` takes the dense derivatives; the O(n²) path is checked against
//! them on a 52-joint tree in `tests/linearization.rs`).

mod common;

use common::*;
use luenberger_robot::dynamics::{aba::aba, crba::crba, derivatives, gravity, rnea::rnea};
use luenberger_robot::{linearize, Damping, LinearizeOptions, Workspace};
use nalgebra::DMatrix;

/// `(∂q̈/∂q, ∂q̈/∂q̇, M⁻¹, q̈)` read off `linearize` at `(q, v, tau)`.
fn linearized_blocks(
    model: &luenberger_robot::Model,
    ws: &mut Workspace,
    (q, v, tau): (&nalgebra::DVector<f64>, &nalgebra::DVector<f64>, &nalgebra::DVector<f64>),
    damping: Damping,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, nalgebra::DVector<f64>) {
    let n = q.len();
    let opts = LinearizeOptions { qd0: Some(v.clone()), tau0: Some(tau.clone()), measured: None, damping };
    let lin = linearize(model, ws, q, &opts).unwrap();
    let (a, b) = (lin.system.a(), lin.system.b());
    assert_eq!(a.view((0, 0), (n, n)), DMatrix::<f64>::zeros(n, n));
    assert_eq!(a.view((0, n), (n, n)), DMatrix::<f64>::identity(n, n));
    assert_eq!(b.view((0, 0), (n, n)), DMatrix::<f64>::zeros(n, n));
    (
        a.view((n, 0), (n, n)).into_owned(),
        a.view((n, n), (n, n)).into_owned(),
        b.view((n, 0), (n, n)).into_owned(),
        lin.qdd0,
    )
}

const TOL: f64 = 1e-9;

fn check_robot(robot: &str) {
    let model = reference_model(robot);
    let fx = fixture(robot);
    let names: Vec<String> =
        fx["joint_names"].as_array().unwrap().iter().map(|s| s.as_str().unwrap().to_string()).collect();
    assert_eq!(model.coordinate_names(), names, "{robot}: coordinate order differs from Pinocchio's");
    let damping = vector(&fx["damping"]);
    assert_eq!(nalgebra::DVector::from_vec(model.damping()), damping, "{robot}: damping read differently");
    let mut ws = Workspace::new(&model);
    let cases = fx["cases"].as_array().unwrap();
    assert!(cases.len() >= 20);
    let mut worst = [0.0f64; 14];
    for (k, c) in cases.iter().enumerate() {
        let (q, v, a, tau) = (vector(&c["q"]), vector(&c["v"]), vector(&c["a"]), vector(&c["tau"]));
        let errs = [
            rel_err(&crba(&model, &mut ws, &q).unwrap(), &matrix(&c["mass"])),
            rel_err_v(&rnea(&model, &mut ws, &q, &v, &a).unwrap(), &vector(&c["rnea"])),
            rel_err_v(&gravity::gravity(&model, &mut ws, &q).unwrap(), &vector(&c["gravity"])),
            rel_err_v(
                &(gravity::coriolis(&model, &mut ws, &q, &v).unwrap()
                    + gravity::gravity(&model, &mut ws, &q).unwrap()),
                &vector(&c["nle"]),
            ),
            rel_err_v(&aba(&model, &mut ws, &q, &v, &tau).unwrap(), &vector(&c["aba"])),
            {
                let (dq, _) = derivatives::rnea_derivatives(&model, &mut ws, &q, &v, &a).unwrap();
                rel_err(&dq, &matrix(&c["dtau_dq"]))
            },
            {
                let (_, dv) = derivatives::rnea_derivatives(&model, &mut ws, &q, &v, &a).unwrap();
                rel_err(&dv, &matrix(&c["dtau_dv"]))
            },
            {
                derivatives::aba_derivatives(&model, &mut ws, &q, &v, &tau, Damping::RigidBody).unwrap();
                rel_err(ws.dqdd_dq(), &matrix(&c["ddq_dq"]))
            },
            rel_err(ws.dqdd_dv(), &matrix(&c["ddq_dv"])),
            rel_err(ws.minv(), &matrix(&c["minv"])),
            {
                derivatives::aba_derivatives(&model, &mut ws, &q, &v, &tau, Damping::Viscous).unwrap();
                rel_err(ws.dqdd_dq(), &matrix(&c["ddq_dq_damped"]))
                    .max(rel_err_v(ws.qdd(), &vector(&c["aba_damped"])))
            },
            rel_err(ws.dqdd_dv(), &matrix(&c["ddq_dv_damped"])),
            {
                let (dq, dv, minv, qdd) =
                    linearized_blocks(&model, &mut ws, (&q, &v, &tau), Damping::RigidBody);
                rel_err(&dq, &matrix(&c["ddq_dq"]))
                    .max(rel_err(&dv, &matrix(&c["ddq_dv"])))
                    .max(rel_err(&minv, &matrix(&c["minv"])))
                    .max(rel_err_v(&qdd, &vector(&c["aba"])))
            },
            {
                let (dq, dv, _, qdd) = linearized_blocks(&model, &mut ws, (&q, &v, &tau), Damping::Viscous);
                rel_err(&dq, &matrix(&c["ddq_dq_damped"]))
                    .max(rel_err(&dv, &matrix(&c["ddq_dv_damped"])))
                    .max(rel_err_v(&qdd, &vector(&c["aba_damped"])))
            },
        ];
        for (w, e) in worst.iter_mut().zip(errs) {
            assert!(e.is_finite());
            *w = w.max(e);
        }
        let labels = [
            "M",
            "rnea",
            "g",
            "nle",
            "aba",
            "dtau_dq",
            "dtau_dv",
            "ddq_dq",
            "ddq_dv",
            "minv",
            "damped aba/ddq_dq",
            "damped ddq_dv",
            "linearize: ddq_dq, ddq_dv, minv, aba",
            "linearize, damped: ddq_dq, ddq_dv, aba",
        ];
        for (l, e) in labels.iter().zip(errs) {
            assert!(e <= TOL, "{robot} case {k}: {l} relative error {e:e} > {TOL:e}");
        }
    }
    eprintln!("{robot}: worst relative errors {worst:?}");
}

#[test]
fn panda_fingers_locked_agrees_with_pinocchio() {
    check_robot("panda");
}

#[test]
fn ur5_agrees_with_pinocchio() {
    check_robot("ur5");
}

#[test]
fn double_pendulum_agrees_with_pinocchio() {
    check_robot("double_pendulum");
}
