//! The deployed runtime observer matches the design crate's simulation to round-off (both forms,
//! with an operating point and drift, f64 and f32), and the conversion rejects wrong sizes.
//! Model and gain: the lesson's 2-DOF fixture (tools/lesson_observer_fixture.py, scipy).

use luenberger::verify::simulate_observer;
use luenberger::{
    deploy, DiscreteStateSpace, Error, ObserverDesign, ObserverForm, OperatingPoint, PlacementMethod,
    PlacementReport, StateFeedbackDesign, StateSpace,
};
use luenberger_runtime::InputLimits;
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn report() -> PlacementReport {
    PlacementReport {
        requested: vec![],
        achieved: vec![],
        max_relative_pole_error: 0.0,
        eigenvector_condition: 1.0,
        gain_norm: 0.0,
        iterations: 0,
        method: PlacementMethod::Auto,
        status: luenberger::PlacementStatus::Converged,
        warnings: vec![],
    }
}

/// The lesson model with an operating point and drift, and its predictor gain L.
fn lesson() -> (DiscreteStateSpace, DMatrix<f64>) {
    let v: Value =
        serde_json::from_str(include_str!("../../luenberger-runtime/tests/data/lesson_2dof.json")).unwrap();
    let sys = DiscreteStateSpace::new(
        matrix(&v["ad"]),
        matrix(&v["bd"]),
        matrix(&v["c"]),
        None,
        v["ts"].as_f64().unwrap(),
    )
    .unwrap()
    .with_operating_point(OperatingPoint {
        x: DVector::from_vec(vec![0.7, -0.4, 0.0, 0.0]),
        u: DVector::from_vec(vec![1.5, -0.8]),
        y: DVector::from_vec(vec![0.7, -0.4]),
        drift: DVector::from_vec(vec![0.0, 0.0, 1e-4, -2e-4]),
    })
    .unwrap();
    (sys, matrix(&v["observer_gain"]))
}

fn design(form: ObserverForm) -> ObserverDesign {
    let (sys, l) = lesson();
    // Current form with M = Ad⁻¹ L: (I − M C) Ad = Ad⁻¹ (Ad − L C) Ad has the same poles.
    let gain = match form {
        ObserverForm::Predictor => l,
        ObserverForm::Current => sys.a().clone().try_inverse().unwrap() * l,
    };
    ObserverDesign { gain, form, model: StateSpace::Discrete(sys), report: report() }
}

fn inputs(n: usize) -> Vec<DVector<f64>> {
    (0..n)
        .map(|k| DVector::from_vec(vec![1.5 + 0.3 * (0.01 * k as f64).sin(), -0.8 + 0.1 * (k % 7) as f64]))
        .collect()
}

fn max_abs_diff(a: &[f64; 4], b: &DVector<f64>) -> f64 {
    (0..4).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

#[test]
fn runtime_matches_simulation_to_roundoff() {
    let x0 = DVector::from_vec(vec![0.8, -0.6, 0.1, -0.05]);
    let xhat0 = DVector::from_vec(vec![0.7, -0.4, 0.0, 0.0]);
    let us = inputs(500);
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let d = design(form);
        let sim = simulate_observer(&d, &x0, &xhat0, &us).unwrap();
        let mut obs = deploy::observer::<f64, 4, 2, 2>(&d).unwrap();
        obs.reset(&[0.7, -0.4, 0.0, 0.0]);
        let mut worst = 0.0f64;
        for (k, u) in us.iter().enumerate() {
            let y = [sim.outputs[k][0], sim.outputs[k][1]];
            let uu = [u[0], u[1]];
            match form {
                ObserverForm::Predictor => {
                    worst = worst.max(max_abs_diff(&obs.estimate(), &sim.estimates[k]));
                    obs.update(&y, &uu);
                }
                ObserverForm::Current => {
                    obs.update(&y, &uu);
                    worst = worst.max(max_abs_diff(&obs.estimate(), &sim.estimates[k]));
                }
            }
        }
        // Estimates are O(1) with gains up to ~400: round-off is ~1e-13; the formulas differ only
        // in evaluation order (the runtime uses Ad − L C formed once).
        eprintln!("{form:?}: runtime vs simulation {worst:e}");
        assert!(worst < 1e-12, "{form:?}: runtime vs simulation {worst:e}");
        // And the observer converged (the simulation is not trivially equal to its start).
        assert!(sim.error_norms[0] > 0.1 && *sim.error_norms.last().unwrap() < 1e-10, "{form:?}");
    }
}

#[test]
fn f32_runtime_matches_simulation_to_f32_roundoff() {
    let x0 = DVector::from_vec(vec![0.8, -0.6, 0.1, -0.05]);
    let xhat0 = DVector::from_vec(vec![0.7, -0.4, 0.0, 0.0]);
    let us = inputs(300);
    let d = design(ObserverForm::Predictor);
    let sim = simulate_observer(&d, &x0, &xhat0, &us).unwrap();
    let mut obs = deploy::observer::<f32, 4, 2, 2>(&d).unwrap();
    obs.reset(&[0.7, -0.4, 0.0, 0.0]);
    let mut worst = 0.0f64;
    for (k, u) in us.iter().enumerate() {
        let est = obs.estimate().map(f64::from);
        worst = worst.max(max_abs_diff(&est, &sim.estimates[k]));
        obs.update(&[sim.outputs[k][0] as f32, sim.outputs[k][1] as f32], &[u[0] as f32, u[1] as f32]);
    }
    // Velocities carry the position quantization times the gain (≈ 400 · 6e-8).
    eprintln!("f32 runtime vs simulation {worst:e}");
    assert!(worst < 1e-4, "f32 runtime vs simulation {worst:e}");
}

#[test]
fn simulation_error_obeys_error_dynamics() {
    let us = inputs(20);
    let x0 = DVector::from_vec(vec![0.8, -0.6, 0.1, -0.05]);
    let xhat0 = DVector::from_vec(vec![0.7, -0.4, 0.0, 0.0]);
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let d = design(form);
        let (a, c, g) = (d.model.a().clone(), d.model.c().clone(), d.gain.clone());
        let ae = match form {
            ObserverForm::Predictor => &a - &g * &c,
            ObserverForm::Current => (DMatrix::identity(4, 4) - &g * &c) * &a,
        };
        let sim = simulate_observer(&d, &x0, &xhat0, &us).unwrap();
        for k in 1..us.len() {
            let e_prev = &sim.states[k - 1] - &sim.estimates[k - 1];
            let e = &sim.states[k] - &sim.estimates[k];
            assert!((&e - &ae * &e_prev).amax() < 1e-12, "{form:?} step {k}");
        }
    }
}

#[test]
fn controller_deploys_and_saturates() {
    let d = design(ObserverForm::Predictor);
    let fb = StateFeedbackDesign {
        gain: DMatrix::from_row_slice(2, 4, &[50.0, 0.0, 10.0, 0.0, 0.0, 50.0, 0.0, 10.0]),
        model: d.model.clone(),
        report: report(),
    };
    let limits = InputLimits { lower: [-1.0f32, -1.0], upper: [4.0, 4.0] };
    let mut ctl = deploy::observer_controller::<f32, 4, 2, 2>(&d, &fb, Some(&limits)).unwrap();
    // At the operating point the command is u0.
    let out = ctl.control();
    assert_eq!(out.u, [1.5, -0.8]);
    assert!(!out.any_saturated());
    // 0.1 rad off in q1: u1 = 1.5 − 50 · 0.1 = −3.5, clipped to −1.
    ctl.observer_mut().reset(&[0.8, -0.4, 0.0, 0.0]);
    let out = ctl.control();
    assert_eq!(out.u[0], -1.0);
    assert_eq!(out.saturated, [true, false]);
    let unlimited = deploy::observer_controller::<f64, 4, 2, 2>(&d, &fb, None).unwrap();
    assert_eq!(unlimited.control().u, [1.5, -0.8]);
}

#[test]
fn wrong_sizes_are_errors() {
    let d = design(ObserverForm::Predictor);
    let shape = |e: Error| matches!(e, Error::Shape { .. });
    assert!(shape(deploy::observer::<f64, 3, 2, 2>(&d).unwrap_err()));
    assert!(shape(deploy::observer::<f64, 4, 1, 2>(&d).unwrap_err()));
    assert!(shape(deploy::observer::<f64, 4, 2, 3>(&d).unwrap_err()));
    // A gain of the wrong shape in an otherwise fine design.
    let mut bad = d.clone();
    bad.gain = DMatrix::zeros(4, 3);
    let err = deploy::observer::<f64, 4, 2, 2>(&bad).unwrap_err();
    assert!(matches!(err, Error::Shape { what: "observer gain", actual_cols: 3, .. }), "{err:?}");
    let fb = StateFeedbackDesign { gain: DMatrix::zeros(4, 2), model: d.model.clone(), report: report() };
    let err = deploy::observer_controller::<f64, 4, 2, 2>(&d, &fb, None).unwrap_err();
    assert!(matches!(err, Error::Shape { what: "state-feedback gain K", .. }), "{err:?}");
}
