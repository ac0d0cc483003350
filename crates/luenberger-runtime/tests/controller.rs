//! Observer-based controller: `u = u0 − K (x̂ − x0)`, saturation reported, observer fed the
//! applied (saturated) command.

use luenberger_runtime::{
    InputLimits, LinearModel, Observer, ObserverController, ObserverForm, OperatingPoint,
};

fn plant() -> LinearModel<f64, 2, 1, 1> {
    // Double integrator, Ts = 0.1: x = [q; q̇].
    LinearModel { a: [[1.0, 0.1], [0.0, 1.0]], b: [[0.005], [0.1]], c: [[1.0, 0.0]], d: [[0.0]] }
}

#[test]
fn control_law_with_operating_point() {
    let op = OperatingPoint { x: [2.0, 0.0], u: [9.81], y: [2.0], drift: [0.0; 2] };
    let obs =
        Observer::<f64, 2, 1, 1>::try_new(ObserverForm::Predictor, &plant(), &[[0.5], [1.0]], &op).unwrap();
    let mut ctl =
        ObserverController::<f64, 2, 1, 1>::try_new(obs, &[[3.0, 4.0]], &InputLimits::none()).unwrap();
    ctl.observer_mut().reset(&[2.5, -0.25]);
    let out = ctl.control();
    // u0 − K (x̂ − x0) = 9.81 − (3·0.5 + 4·(−0.25)) = 9.31.
    assert!((out.u[0] - 9.31).abs() < 1e-15);
    assert!(!out.any_saturated());
}

#[test]
fn saturation_is_reported_and_fed_to_the_observer() {
    let obs = Observer::<f64, 2, 1, 1>::try_new(
        ObserverForm::Predictor,
        &plant(),
        &[[0.5], [1.0]],
        &OperatingPoint::origin(),
    )
    .unwrap();
    let limits = InputLimits { lower: [-0.5], upper: [0.5] };
    let mut ctl = ObserverController::<f64, 2, 1, 1>::try_new(obs.clone(), &[[3.0, 4.0]], &limits).unwrap();
    ctl.observer_mut().reset(&[1.0, 0.0]);
    let mut reference = obs;
    reference.reset(&[1.0, 0.0]);
    let out = ctl.step(&[1.0]);
    assert_eq!(out.u, [-0.5]);
    assert_eq!(out.saturated, [true]);
    assert!(out.any_saturated());
    // The observer inside saw the clipped command, not −3.
    reference.update(&[1.0], &[-0.5]);
    assert_eq!(ctl.observer().estimate(), reference.estimate());
    // Upper bound.
    ctl.observer_mut().reset(&[-1.0, 0.0]);
    let out = ctl.control();
    assert_eq!((out.u, out.saturated), ([0.5], [true]));
}

#[test]
fn closed_loop_regulates_the_plant() {
    // Poles of A − B K and of A − L C inside the unit circle: the loop must bring q to x0.
    // K from Ackermann for z = 0.8 (double) and L for z = 0.5 (double), done by hand:
    // A − B K char. poly z² − 1.6 z + 0.64; A − L C char. poly z² − z + 0.25.
    let (ts, a1, a0) = (0.1f64, -1.6f64, 0.64f64);
    // For the ZOH double integrator: k1 = (1 + a1 + a0)/ts², k2 = (3 + a1 − a0)/(2 ts).
    let k = [[(1.0 + a1 + a0) / (ts * ts), (3.0 + a1 - a0) / (2.0 * ts)]];
    // Observer: l1 = 2 + c1, l2 = (1 + c1 + c0)/ts with char poly z² + c1 z + c0.
    let (c1, c0) = (-1.0f64, 0.25f64);
    let l = [[2.0 + c1], [(1.0 + c1 + c0) / ts]];
    let op = OperatingPoint { x: [1.0, 0.0], u: [0.0], y: [1.0], drift: [0.0; 2] };
    let obs = Observer::<f64, 2, 1, 1>::try_new(ObserverForm::Predictor, &plant(), &l, &op).unwrap();
    let mut ctl = ObserverController::<f64, 2, 1, 1>::try_new(obs, &k, &InputLimits::none()).unwrap();
    let a = plant().a;
    let b = plant().b;
    let mut x = [1.3, 0.0]; // raw plant state, 0.3 off the point
    for _ in 0..300 {
        let out = ctl.step(&[x[0]]);
        x = [a[0][0] * x[0] + a[0][1] * x[1] + b[0][0] * out.u[0], a[1][1] * x[1] + b[1][0] * out.u[0]];
    }
    assert!((x[0] - 1.0).abs() < 1e-9 && x[1].abs() < 1e-9, "{x:?}");
}

#[test]
fn current_form_controller_uses_filtered_estimate() {
    let obs = Observer::<f64, 2, 1, 1>::try_new(
        ObserverForm::Current,
        &plant(),
        &[[1.0], [0.0]],
        &OperatingPoint::origin(),
    )
    .unwrap();
    let mut ctl =
        ObserverController::<f64, 2, 1, 1>::try_new(obs, &[[1.0, 0.0]], &InputLimits::none()).unwrap();
    // M = [1; 0] makes q̂[k|k] = y[k] exactly: the command reacts to this sample's measurement.
    let out = ctl.step(&[0.7]);
    assert_eq!(out.u, [-0.7]);
}

#[test]
fn f32_cast_of_controller_runs() {
    let obs = Observer::<f64, 2, 1, 1>::try_new(
        ObserverForm::Predictor,
        &plant(),
        &[[0.5], [1.0]],
        &OperatingPoint::origin(),
    )
    .unwrap();
    let ctl = ObserverController::<f64, 2, 1, 1>::try_new(
        obs,
        &[[3.0, 4.0]],
        &InputLimits { lower: [-1.0], upper: [1.0] },
    )
    .unwrap();
    let mut c32 = ctl.cast::<f32>();
    c32.observer_mut().reset(&[1.0, 0.0]);
    let out = c32.control();
    assert_eq!((out.u, out.saturated), ([-1.0f32], [true]));
}
