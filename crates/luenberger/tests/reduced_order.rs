//! Reduced-order observer design (C = [I 0]) on the lesson's 2-DOF model: placed poles, the
//! deployed runtime against the design crate's (textbook-form) simulation, and rejected inputs.

mod common;

use luenberger::design::{reduced_order_observer, ReducedObserverDesign};
use luenberger::verify::simulate_reduced_observer;
use luenberger::{deploy, Complex, DiscreteStateSpace, Error, OperatingPoint, PlaceOptions, StateSpace};
use nalgebra::{dmatrix, DMatrix, DVector};
use serde_json::Value;

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn lesson_model(with_point: bool) -> StateSpace {
    let v: Value =
        serde_json::from_str(include_str!("../../luenberger-runtime/tests/data/lesson_2dof.json")).unwrap();
    let sys = DiscreteStateSpace::new(
        matrix(&v["ad"]),
        matrix(&v["bd"]),
        matrix(&v["c"]),
        None,
        v["ts"].as_f64().unwrap(),
    )
    .unwrap();
    if !with_point {
        return StateSpace::Discrete(sys);
    }
    let op = OperatingPoint {
        x: DVector::from_vec(vec![0.7, -0.4, 0.0, 0.0]),
        u: DVector::from_vec(vec![1.5, -0.8]),
        y: DVector::from_vec(vec![0.7, -0.4]),
        drift: DVector::from_vec(vec![2e-5, -1e-5, 1e-4, -2e-4]),
    };
    StateSpace::Discrete(sys.with_operating_point(op).unwrap())
}

fn poles() -> [Complex<f64>; 2] {
    [Complex::new(0.3, 0.0), Complex::new(0.35, 0.0)]
}

fn design(with_point: bool) -> ReducedObserverDesign {
    reduced_order_observer(&lesson_model(with_point), &poles(), &PlaceOptions::default()).unwrap()
}

#[test]
fn places_the_poles_of_a22_minus_g_a12() {
    let d = design(false);
    assert_eq!((d.gain.nrows(), d.gain.ncols()), (2, 2));
    assert!(d.report.max_relative_pole_error < 1e-10, "{:?}", d.report);
    assert!(d.report.warnings.is_empty(), "{:?}", d.report.warnings);
    let f = d.gopinath_form().unwrap().f;
    common::assert_poles(&f, &common::reals(&[0.3, 0.35]), 0.0, 1e-10);
}

#[test]
fn lesson_experiment_with_the_reduced_runtime() {
    // Lesson: x0 = [0.1, 0, -0.2, 0] (per-joint order) = [0.1, -0.2, 0, 0] in [q; q̇]; the
    // velocity estimate starts at 0, u = 0, 1000 steps.
    let d = design(false);
    let a = d.model.a().clone();
    let mut obs = deploy::reduced_observer::<f64, 4, 2, 2, 2>(&d).unwrap();
    let mut x = DVector::from_vec(vec![0.1, -0.2, 0.0, 0.0]);
    obs.reset(&[0.1, -0.2, 0.0, 0.0]);
    for _ in 0..1000 {
        obs.update(&[x[0], x[1]], &[0.0, 0.0]);
        x = &a * &x;
    }
    obs.correct(&[x[0], x[1]]);
    let est = obs.estimate();
    let err = (0..4).map(|i| (est[i] - x[i]).abs()).fold(0.0, f64::max);
    assert!(err < 1e-12, "final error {err:e}");
}

#[test]
fn runtime_matches_simulation_to_roundoff() {
    let d = design(true);
    let x0 = DVector::from_vec(vec![0.8, -0.6, 0.1, -0.05]);
    let x2hat0 = DVector::from_vec(vec![0.0, 0.0]);
    let us: Vec<DVector<f64>> = (0..400)
        .map(|k| DVector::from_vec(vec![1.5 + 0.2 * (0.02 * k as f64).sin(), -0.8 + 0.05 * (k % 5) as f64]))
        .collect();
    let sim = simulate_reduced_observer(&d, &x0, &x2hat0, &us).unwrap();
    let mut obs = deploy::reduced_observer::<f64, 4, 2, 2, 2>(&d).unwrap();
    obs.reset(&[sim.outputs[0][0], sim.outputs[0][1], 0.0, 0.0]);
    let mut worst = 0.0f64;
    for (k, u) in us.iter().enumerate() {
        obs.correct(&[sim.outputs[k][0], sim.outputs[k][1]]);
        let est = obs.estimate();
        worst = worst.max((0..4).map(|i| (est[i] - sim.estimates[k][i]).abs()).fold(0.0, f64::max));
        obs.predict(&[u[0], u[1]]);
    }
    assert!(worst < 1e-12, "runtime vs simulation {worst:e}");
    assert!(sim.error_norms[0] > 0.1 && *sim.error_norms.last().unwrap() < 1e-10);
    // The error of the unmeasured states obeys A22 − G A12 step by step.
    let f = d.gopinath_form().unwrap().f;
    for k in 1..30 {
        let e_prev = (&sim.states[k - 1] - &sim.estimates[k - 1]).rows(2, 2).into_owned();
        let e = (&sim.states[k] - &sim.estimates[k]).rows(2, 2).into_owned();
        assert!((&e - &f * &e_prev).amax() < 1e-12, "step {k}");
    }
    // f32 deployment agrees to f32 round-off.
    let mut o32 = deploy::reduced_observer::<f32, 4, 2, 2, 2>(&d).unwrap();
    o32.reset(&[sim.outputs[0][0] as f32, sim.outputs[0][1] as f32, 0.0, 0.0]);
    let mut worst32 = 0.0f64;
    for (k, u) in us.iter().enumerate() {
        o32.correct(&[sim.outputs[k][0] as f32, sim.outputs[k][1] as f32]);
        let est = o32.estimate();
        worst32 =
            worst32.max((0..4).map(|i| (f64::from(est[i]) - sim.estimates[k][i]).abs()).fold(0.0, f64::max));
        o32.predict(&[u[0] as f32, u[1] as f32]);
    }
    assert!(worst32 < 1e-3, "f32 runtime vs simulation {worst32:e}");
}

#[test]
fn rejected_models_and_poles() {
    let opts = PlaceOptions::default();
    let p1 = [Complex::new(0.5, 0.0)];
    let disc = |c: DMatrix<f64>, d: Option<DMatrix<f64>>| {
        StateSpace::Discrete(
            DiscreteStateSpace::new(dmatrix![1.0, 0.1; 0.0, 1.0], dmatrix![0.005; 0.1], c, d, 0.1).unwrap(),
        )
    };
    // Velocity measured instead of position: not C = [I 0].
    let e = reduced_order_observer(&disc(dmatrix![0.0, 1.0], None), &p1, &opts).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument { what: "C", .. }), "{e:?}");
    // Scaled sensor: not a selection.
    let e = reduced_order_observer(&disc(dmatrix![2.0, 0.0], None), &p1, &opts).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument { what: "C", .. }), "{e:?}");
    // Everything measured: nothing to estimate.
    let e = reduced_order_observer(&disc(dmatrix![1.0, 0.0; 0.0, 1.0], None), &p1, &opts).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument { what: "C", .. }), "{e:?}");
    // Feed-through.
    let e = reduced_order_observer(&disc(dmatrix![1.0, 0.0], Some(dmatrix![0.1])), &p1, &opts).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument { what: "D", .. }), "{e:?}");
    // Wrong number of poles (n − p = 1).
    let two = [Complex::new(0.5, 0.0), Complex::new(0.4, 0.0)];
    let e = reduced_order_observer(&disc(dmatrix![1.0, 0.0], None), &two, &opts).unwrap_err();
    assert!(matches!(e, Error::PoleCount { expected: 1, actual: 2 }), "{e:?}");
    // No unmeasured state reaches the measured one (A12 = 0).
    let blind = StateSpace::Discrete(
        DiscreteStateSpace::new(
            dmatrix![0.9, 0.0; 0.0, 1.2],
            dmatrix![1.0; 1.0],
            dmatrix![1.0, 0.0],
            None,
            0.1,
        )
        .unwrap(),
    );
    let e = reduced_order_observer(&blind, &p1, &opts).unwrap_err();
    assert!(matches!(e, Error::NotObservable { rank: 1, states: 2, .. }), "{e:?}");
    // One of two unmeasured states is hidden: its mode 1.2 (unstable) is not requested.
    let hidden = StateSpace::Discrete(
        DiscreteStateSpace::new(
            dmatrix![0.9, 0.1, 0.0; 0.0, 0.5, 0.0; 0.0, 0.0, 1.2],
            dmatrix![1.0; 1.0; 1.0],
            dmatrix![1.0, 0.0, 0.0],
            None,
            0.1,
        )
        .unwrap(),
    );
    let e = reduced_order_observer(&hidden, &[Complex::new(0.1, 0.0), Complex::new(0.2, 0.0)], &opts)
        .unwrap_err();
    assert!(matches!(e, Error::UnobservableMode { mode, .. } if (mode.re - 1.2).abs() < 1e-12), "{e:?}");
}

#[test]
fn deploy_rejects_wrong_sizes_and_continuous() {
    let d = design(false);
    assert!(matches!(deploy::reduced_observer::<f64, 4, 2, 1, 3>(&d).unwrap_err(), Error::Shape { .. }));
    assert!(matches!(deploy::reduced_observer::<f64, 4, 1, 2, 2>(&d).unwrap_err(), Error::Shape { .. }));
    let e = deploy::reduced_observer::<f64, 5, 2, 2, 3>(&d).unwrap_err();
    assert!(matches!(e, Error::Shape { .. }), "{e:?}");
    let cont = luenberger::ContinuousStateSpace::new(
        dmatrix![0.0, 1.0; 0.0, -1.0],
        dmatrix![0.0; 5.0],
        dmatrix![1.0, 0.0],
        None,
    )
    .unwrap();
    // Continuous design is fine (same G formula); deploying it is not.
    let dc = reduced_order_observer(
        &StateSpace::Continuous(cont),
        &[Complex::new(-20.0, 0.0)],
        &PlaceOptions::default(),
    )
    .unwrap();
    assert!((dc.gain[(0, 0)] - 19.0).abs() < 1e-9); // A22 − G A12 = −1 − g = −20
    assert!(matches!(
        deploy::reduced_observer::<f64, 2, 1, 1, 1>(&dc).unwrap_err(),
        Error::InvalidArgument { what: "model", .. }
    ));
    let e = simulate_reduced_observer(&d, &DVector::zeros(4), &DVector::zeros(3), &[]).unwrap_err();
    assert!(matches!(e, Error::Shape { what: "x2hat0", .. }), "{e:?}");
    // A hand-built design with a gain of the wrong shape.
    let bad = ReducedObserverDesign { gain: DMatrix::zeros(3, 2), ..design(false) };
    assert!(matches!(bad.gopinath_form().unwrap_err(), Error::Shape { .. }));
    let e = simulate_reduced_observer(&bad, &DVector::zeros(4), &DVector::zeros(2), &[]).unwrap_err();
    assert!(matches!(e, Error::Shape { what: "reduced observer gain", .. }), "{e:?}");
}
