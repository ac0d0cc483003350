//! The lesson's experiment (observer-design-lesson.txt, section 6) on the runtime: 2-DOF,
//! x0 = [0.1, 0, −0.2, 0] in the lesson's per-joint order (= [0.1, −0.2, 0, 0] in our [q; q̇]
//! order), x̂0 = 0, u = 0, 1000 steps; the final estimation error must be below 1e-12.
//! Gain from the committed scipy fixture (tools/lesson_observer_fixture.py).

mod common;

use common::{lesson, mat_vec};
use luenberger_runtime::{LinearModel, Observer, ObserverForm, OperatingPoint};

fn model(f: &common::Lesson) -> LinearModel<f64, 4, 2, 2> {
    LinearModel { a: f.ad, b: f.bd, c: f.c, d: [[0.0; 2]; 2] }
}

#[test]
fn fixture_state_order_is_ours() {
    let f = lesson();
    // Lesson x0 = [q1, qd1, q2, qd2] = [0.1, 0, -0.2, 0] becomes [q1, q2, qd1, qd2].
    assert_eq!(f.x0, [0.1, -0.2, 0.0, 0.0]);
    // C = [I 0] in our order.
    assert_eq!(f.c, [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]);
}

#[test]
fn lesson_experiment_final_error_below_1e_12() {
    let f = lesson();
    let mut obs = Observer::<f64, 4, 2, 2>::try_new(
        ObserverForm::Predictor,
        &model(&f),
        &f.l,
        &OperatingPoint::origin(),
    )
    .unwrap();
    obs.reset(&[0.0; 4]);
    let u = [0.0; 2];
    let mut x = f.x0;
    let initial_error = f.x0.iter().map(|v| v.abs()).fold(0.0, f64::max);
    for _ in 0..f.steps {
        // The lesson's loop: plant first, then the observer with the new measurement.
        let bu = mat_vec(&f.bd, &u);
        let ax = mat_vec(&f.ad, &x);
        for i in 0..4 {
            x[i] = ax[i] + bu[i];
        }
        let y = mat_vec(&f.c, &x);
        obs.update(&y, &u);
    }
    let xhat = obs.estimate();
    let err = (0..4).map(|i| (x[i] - xhat[i]).abs()).fold(0.0, f64::max);
    assert!(err < 1e-12, "final error {err:e}");
    assert!(initial_error > 0.1);
    // Same plant trajectory as scipy's run of the lesson program.
    for i in 0..4 {
        assert!(
            (x[i] - f.scipy_final_x_true[i]).abs() < 1e-14,
            "state {i}: {} vs {}",
            x[i],
            f.scipy_final_x_true[i]
        );
    }
}

#[test]
fn lesson_experiment_in_f32_converges_to_f32_roundoff() {
    let f = lesson();
    let obs64 = Observer::<f64, 4, 2, 2>::try_new(
        ObserverForm::Predictor,
        &model(&f),
        &f.l,
        &OperatingPoint::origin(),
    )
    .unwrap();
    let mut obs = obs64.cast::<f32>();
    let mut x = f.x0;
    for _ in 0..f.steps {
        x = mat_vec(&f.ad, &x);
        let y = mat_vec(&f.c, &x);
        obs.update(&[y[0] as f32, y[1] as f32], &[0.0; 2]);
    }
    let xhat = obs.estimate();
    // Positions to f32 resolution of 0.2; velocities amplify the position round-off by ~L/Ts-ish
    // gains (L21 ≈ 388): allow a few hundred ulps of the position scale.
    for i in 0..2 {
        assert!((x[i] - xhat[i] as f64).abs() < 1e-6, "q{i}: {} vs {}", x[i], xhat[i]);
    }
    for i in 2..4 {
        assert!((x[i] - xhat[i] as f64).abs() < 1e-4, "qd{i}: {} vs {}", x[i], xhat[i]);
    }
}

#[test]
fn lesson_error_obeys_the_error_dynamics_each_step() {
    // e[k+1] = (Ad − L C) e[k] holds step by step, to round-off.
    let f = lesson();
    let mut obs = Observer::<f64, 4, 2, 2>::try_new(
        ObserverForm::Predictor,
        &model(&f),
        &f.l,
        &OperatingPoint::origin(),
    )
    .unwrap();
    let mut ae = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            ae[i][j] = f.ad[i][j] - (0..2).map(|k| f.l[i][k] * f.c[k][j]).sum::<f64>();
        }
    }
    let mut x = f.x0;
    for _ in 0..50 {
        let xhat = obs.estimate();
        let e: [f64; 4] = core::array::from_fn(|i| x[i] - xhat[i]);
        let predicted = mat_vec(&ae, &e);
        let y = mat_vec(&f.c, &x);
        obs.update(&y, &[0.0; 2]);
        x = mat_vec(&f.ad, &x);
        let xhat = obs.estimate();
        for i in 0..4 {
            let got = x[i] - xhat[i];
            // The terms are at most |L| |y| ≈ 80, so round-off is ~1e-14 absolute.
            assert!((got - predicted[i]).abs() < 1e-12, "{got} vs {}", predicted[i]);
        }
    }
}
