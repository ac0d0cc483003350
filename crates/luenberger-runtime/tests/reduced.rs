//! Reduced-order observer for C = [I 0]: the measured states pass through, the error of the
//! unmeasured ones obeys e2[k+1] = (A22 − G A12) e2[k].

mod common;

use common::mat_vec;
use luenberger_runtime::{OperatingPoint, ReducedObserver, RuntimeError};

#[test]
fn double_integrator_deadbeat_velocity() {
    // A22 − G A12 = 1 − g ts = 0 for g = 1/ts: velocity exact after one step (u known).
    let ts = 0.01;
    let a = [[1.0, ts], [0.0, 1.0]];
    let b = [[0.5 * ts * ts], [ts]];
    let mut obs =
        ReducedObserver::<f64, 2, 1, 1, 1>::try_new(&a, &b, &[[1.0 / ts]], &OperatingPoint::origin())
            .unwrap();
    let mut x = [0.2, -1.5];
    let u = [3.0];
    for k in 0..5 {
        obs.update(&[x[0]], &u);
        x = [a[0][0] * x[0] + a[0][1] * x[1] + b[0][0] * u[0], x[1] + b[1][0] * u[0]];
        if k >= 1 {
            obs.correct(&[x[0]]);
            let est = obs.estimate();
            assert_eq!(est[0], x[0]);
            assert!((est[1] - x[1]).abs() < 1e-12, "step {k}: {} vs {}", est[1], x[1]);
        }
    }
}

#[test]
fn error_dynamics_two_dof_with_operating_point() {
    // 2 measured positions, 2 velocities; coupled A21/A22 and drift; check e2[k+1] = F e2[k].
    let a = [
        [1.0, 0.0, 0.01, 0.001],
        [0.0, 1.0, 0.002, 0.01],
        [0.1, -0.05, 0.98, 0.01],
        [0.02, 0.3, -0.01, 0.97],
    ];
    let b = [[0.0, 0.0], [0.0, 0.0], [0.05, 0.01], [0.0, 0.04]];
    let g = [[30.0, 2.0], [-1.0, 25.0]];
    let op = OperatingPoint {
        x: [0.5, -0.3, 0.0, 0.0],
        u: [1.0, -2.0],
        y: [0.5, -0.3],
        drift: [0.001, -0.002, 0.003, 0.0005],
    };
    let mut obs = ReducedObserver::<f64, 4, 2, 2, 2>::try_new(&a, &b, &g, &op).unwrap();
    // F = A22 − G A12.
    let a12 = [[a[0][2], a[0][3]], [a[1][2], a[1][3]]];
    let a22 = [[a[2][2], a[2][3]], [a[3][2], a[3][3]]];
    let f: [[f64; 2]; 2] = core::array::from_fn(|i| {
        core::array::from_fn(|j| a22[i][j] - (0..2).map(|k| g[i][k] * a12[k][j]).sum::<f64>())
    });
    // Raw plant: x_dev[k+1] = A x_dev + B u_dev + drift.
    let mut xd = [0.02, -0.01, 0.4, -0.6];
    let mut prev_e: Option<[f64; 2]> = None;
    for k in 0..20 {
        let raw: [f64; 4] = core::array::from_fn(|i| xd[i] + op.x[i]);
        obs.correct(&[raw[0], raw[1]]);
        let est = obs.estimate();
        assert_eq!([est[0], est[1]], [raw[0], raw[1]]);
        let e = [raw[2] - est[2], raw[3] - est[3]];
        if let Some(pe) = prev_e {
            let pred = mat_vec(&f, &pe);
            for i in 0..2 {
                assert!((e[i] - pred[i]).abs() < 1e-12, "step {k}: {} vs {}", e[i], pred[i]);
            }
        }
        prev_e = Some(e);
        let u = [1.0 + 0.1 * k as f64, -2.0];
        obs.predict(&u);
        let ud = [u[0] - op.u[0], u[1] - op.u[1]];
        let ax = mat_vec(&a, &xd);
        let bu = mat_vec(&b, &ud);
        xd = core::array::from_fn(|i| ax[i] + bu[i] + op.drift[i]);
    }
}

#[test]
fn reset_sets_the_full_estimate() {
    let a = [[1.0, 0.1], [0.0, 1.0]];
    let b = [[0.005], [0.1]];
    let mut obs = ReducedObserver::<f32, 2, 1, 1, 1>::try_new(
        &a.map(|r| r.map(|v| v as f32)),
        &b.map(|r| r.map(|v| v as f32)),
        &[[5.0]],
        &OperatingPoint::origin(),
    )
    .unwrap();
    obs.reset(&[1.5, -2.0]);
    assert_eq!(obs.estimate(), [1.5, -2.0]);
    assert_eq!(obs.unmeasured_estimate(), [-2.0]);
    obs.correct(&[1.5]);
    assert_eq!(obs.estimate(), [1.5, -2.0]);
}

#[test]
fn wrong_partition_is_an_error() {
    let err = ReducedObserver::<f64, 3, 1, 1, 1>::try_new(
        &[[1.0; 3]; 3],
        &[[0.0]; 3],
        &[[1.0]],
        &OperatingPoint::origin(),
    )
    .unwrap_err();
    assert!(matches!(err, RuntimeError::Dimension { actual_rows: 3, expected_rows: 2, .. }), "{err:?}");
}
