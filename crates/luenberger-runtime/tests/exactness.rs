//! The step equals the dense formula exactly on integer data (Drake's LuenbergerObserver test,
//! reference-cases.md T5.1), in both scalar types, with and without an operating point, and the
//! split step equals the one-call step bit for bit.

use luenberger_runtime::{LinearModel, Observer, ObserverForm, OperatingPoint};

macro_rules! drake {
    ($t:ty) => {{
        let model: LinearModel<$t, 3, 1, 2> = LinearModel {
            a: [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]],
            b: [[10.0], [11.0], [12.0]],
            c: [[16.0, 17.0, 18.0], [19.0, 20.0, 21.0]],
            d: [[22.0], [23.0]],
        };
        let l: [[$t; 2]; 3] = [[24.0, 25.0], [26.0, 27.0], [28.0, 29.0]];
        (model, l)
    }};
}

/// A x̂ + B u + L (y − C x̂ − D u) in exact integer arithmetic, on the Drake matrices.
fn dense_i64(x: &[i64; 3], u: i64, y: &[i64; 2]) -> [i64; 3] {
    let mut r = [0i64; 2];
    for k in 0..2 {
        r[k] = y[k] - (0..3).map(|j| C[k][j] * x[j]).sum::<i64>() - D[k] * u;
    }
    core::array::from_fn(|i| {
        (0..3).map(|j| A[i][j] * x[j]).sum::<i64>() + B[i] * u + (0..2).map(|k| L[i][k] * r[k]).sum::<i64>()
    })
}

const A: [[i64; 3]; 3] = [[1, 2, 3], [4, 5, 6], [7, 8, 9]];
const B: [i64; 3] = [10, 11, 12];
const C: [[i64; 3]; 2] = [[16, 17, 18], [19, 20, 21]];
const D: [i64; 2] = [22, 23];
const L: [[i64; 2]; 3] = [[24, 25], [26, 27], [28, 29]];

#[test]
fn drake_case_f64_exact() {
    assert_eq!(dense_i64(&[1, 2, 3], 4, &[5, 6]), [-9634, -10402, -11170]);
    let (model, l) = drake!(f64);
    let mut obs =
        Observer::<f64, 3, 1, 2>::try_new(ObserverForm::Predictor, &model, &l, &OperatingPoint::origin())
            .unwrap();
    obs.reset(&[1.0, 2.0, 3.0]);
    obs.update(&[5.0, 6.0], &[4.0]);
    assert_eq!(obs.estimate(), [-9634.0, -10402.0, -11170.0]);
}

#[test]
fn drake_case_f32_exact() {
    let (model, l) = drake!(f32);
    let mut obs =
        Observer::<f32, 3, 1, 2>::try_new(ObserverForm::Predictor, &model, &l, &OperatingPoint::origin())
            .unwrap();
    obs.reset(&[1.0, 2.0, 3.0]);
    obs.update(&[5.0, 6.0], &[4.0]);
    assert_eq!(obs.estimate(), [-9634.0, -10402.0, -11170.0]);
}

#[test]
fn drake_case_with_operating_point_exact() {
    // Raw coordinates shifted by an integer operating point: the deviation step is the same.
    let (model, l) = drake!(f64);
    let op = OperatingPoint { x: [100.0, -200.0, 300.0], u: [7.0], y: [-50.0, 60.0], drift: [1.0, 2.0, 3.0] };
    let mut obs = Observer::<f64, 3, 1, 2>::try_new(ObserverForm::Predictor, &model, &l, &op).unwrap();
    obs.reset(&[101.0, -198.0, 303.0]); // deviation [1, 2, 3]
    obs.update(&[-45.0, 66.0], &[11.0]); // deviations y = [5, 6], u = 4
    let expected = dense_i64(&[1, 2, 3], 4, &[5, 6]);
    let raw: [f64; 3] = core::array::from_fn(|i| (expected[i] + [1, 2, 3][i]) as f64 + op.x[i]);
    assert_eq!(obs.estimate(), raw);
}

#[test]
fn several_steps_exact() {
    // Integer data stays integer step after step (magnitudes stay below 2^53 for 3 steps).
    let (model, l) = drake!(f64);
    let mut obs =
        Observer::<f64, 3, 1, 2>::try_new(ObserverForm::Predictor, &model, &l, &OperatingPoint::origin())
            .unwrap();
    let mut x = [1i64, -2, 3];
    obs.reset(&[1.0, -2.0, 3.0]);
    for k in 0..3i64 {
        let (u, y) = (k - 1, [2 * k, 3 - k]);
        x = dense_i64(&x, u, &y);
        obs.update(&[y[0] as f64, y[1] as f64], &[u as f64]);
        assert_eq!(obs.estimate(), x.map(|v| v as f64), "step {k}");
    }
}

#[test]
fn split_step_equals_update_bit_for_bit_predictor() {
    let (model, l) = drake!(f64);
    let op = OperatingPoint { x: [0.5, -0.25, 0.125], u: [0.3], y: [0.1, -0.7], drift: [0.0; 3] };
    let mut one = Observer::<f64, 3, 1, 2>::try_new(ObserverForm::Predictor, &model, &l, &op).unwrap();
    let mut two = one.clone();
    one.reset(&[0.1, 0.2, 0.3]);
    two.reset(&[0.1, 0.2, 0.3]);
    for k in 0..4 {
        let y = [0.01 * k as f64, -0.02];
        let u = [0.003 * k as f64];
        one.update(&y, &u);
        two.correct(&y);
        two.predict(&u);
        assert_eq!(one.estimate(), two.estimate());
    }
}

#[test]
fn predict_without_measurement_is_open_loop() {
    let (model, l) = drake!(f64);
    let mut obs =
        Observer::<f64, 3, 1, 2>::try_new(ObserverForm::Predictor, &model, &l, &OperatingPoint::origin())
            .unwrap();
    obs.reset(&[1.0, 2.0, 3.0]);
    obs.predict(&[4.0]);
    // A x̂ + B u = [14 + 40, 32 + 44, 50 + 48].
    assert_eq!(obs.estimate(), [54.0, 76.0, 98.0]);
}

#[test]
fn current_form_exact() {
    // x̄ = A x̂[k−1] + B u[k−1];  x̂[k] = x̄ + M (y[k] − C x̄ − D u[k]).
    let (model, m) = drake!(f64);
    let mut obs =
        Observer::<f64, 3, 1, 2>::try_new(ObserverForm::Current, &model, &m, &OperatingPoint::origin())
            .unwrap();
    obs.reset(&[1.0, 2.0, 3.0]);
    // First update after a reset: the reset value is the prior x̄ of this sample.
    let xbar: [i64; 3] = [1, 2, 3];
    let (u, y) = (4i64, [5i64, 6]);
    let r: [i64; 2] =
        core::array::from_fn(|k| y[k] - (0..3).map(|j| C[k][j] * xbar[j]).sum::<i64>() - D[k] * u);
    let xk: [i64; 3] = core::array::from_fn(|i| xbar[i] + (0..2).map(|k| L[i][k] * r[k]).sum::<i64>());
    obs.update(&[5.0, 6.0], &[4.0]);
    assert_eq!(obs.estimate(), xk.map(|v| v as f64));
    // Second update uses u[k−1] = 4 in the prediction and u[k] = −1 in the feed-through.
    let xbar2: [i64; 3] = core::array::from_fn(|i| (0..3).map(|j| A[i][j] * xk[j]).sum::<i64>() + B[i] * 4);
    let (u2, y2) = (-1i64, [1i64, -1]);
    let r2: [i64; 2] =
        core::array::from_fn(|k| y2[k] - (0..3).map(|j| C[k][j] * xbar2[j]).sum::<i64>() - D[k] * u2);
    let xk2: [i64; 3] = core::array::from_fn(|i| xbar2[i] + (0..2).map(|k| L[i][k] * r2[k]).sum::<i64>());
    obs.update(&[1.0, -1.0], &[-1.0]);
    assert_eq!(obs.estimate(), xk2.map(|v| v as f64));
}

#[test]
fn current_form_split_uses_held_input_for_feedthrough() {
    let (model, m) = drake!(f64);
    let mut obs =
        Observer::<f64, 3, 1, 2>::try_new(ObserverForm::Current, &model, &m, &OperatingPoint::origin())
            .unwrap();
    obs.reset(&[1.0, 2.0, 3.0]);
    obs.predict(&[4.0]);
    let xbar: [i64; 3] =
        core::array::from_fn(|i| (0..3).map(|j| A[i][j] * [1, 2, 3][j]).sum::<i64>() + B[i] * 4);
    assert_eq!(obs.estimate(), xbar.map(|v| v as f64));
    obs.correct(&[5.0, 6.0]);
    let r: [i64; 2] =
        core::array::from_fn(|k| [5, 6][k] - (0..3).map(|j| C[k][j] * xbar[j]).sum::<i64>() - D[k] * 4);
    let xk: [i64; 3] = core::array::from_fn(|i| xbar[i] + (0..2).map(|k| L[i][k] * r[k]).sum::<i64>());
    assert_eq!(obs.estimate(), xk.map(|v| v as f64));
}

#[test]
fn const_construction_from_literals() {
    const OBS: Observer<f64, 3, 1, 2> = match Observer::<f64, 3, 1, 2>::try_new(
        ObserverForm::Predictor,
        &LinearModel {
            a: [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]],
            b: [[10.0], [11.0], [12.0]],
            c: [[16.0, 17.0, 18.0], [19.0, 20.0, 21.0]],
            d: [[22.0], [23.0]],
        },
        &[[24.0, 25.0], [26.0, 27.0], [28.0, 29.0]],
        &OperatingPoint::origin(),
    ) {
        Ok(o) => o,
        Err(_) => panic!("bad observer data"),
    };
    let mut obs = OBS;
    obs.reset(&[1.0, 2.0, 3.0]);
    obs.update(&[5.0, 6.0], &[4.0]);
    assert_eq!(obs.estimate(), [-9634.0, -10402.0, -11170.0]);
    assert_eq!(obs.gain(), [[24.0, 25.0], [26.0, 27.0], [28.0, 29.0]]);
}
