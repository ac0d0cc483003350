//! `simulate_plant` on linear plants: the lesson's experiment through the deployed runtime
//! (anchored to the scipy fixture of tools/lesson_observer_fixture.py), the continuous plant
//! against the discrete one, the encoder model, the metrics, blow-up and bad input.

use luenberger::verify::{ContinuousLinearPlant, DiscreteLinearPlant};
use luenberger::{
    observer_gain, simulate_plant, state_feedback, Complex, ContinuousStateSpace, DiscreteStateSpace,
    Encoder, Error, ObserverDesign, ObserverForm, PlaceOptions, Plant, RunStatus, SimulationOptions,
    StateSpace,
};
use nalgebra::{dmatrix, dvector, DMatrix, DVector};
use serde_json::Value;

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn fixture() -> Value {
    serde_json::from_str(include_str!("../../luenberger-runtime/tests/data/lesson_2dof.json")).unwrap()
}

fn lesson_model() -> DiscreteStateSpace {
    let v = fixture();
    DiscreteStateSpace::new(
        matrix(&v["ad"]),
        matrix(&v["bd"]),
        matrix(&v["c"]),
        None,
        v["ts"].as_f64().unwrap(),
    )
    .unwrap()
}

fn real(p: &[f64]) -> Vec<Complex<f64>> {
    p.iter().map(|&r| Complex::new(r, 0.0)).collect()
}

fn lesson_observer(form: ObserverForm) -> ObserverDesign {
    observer_gain(
        &StateSpace::Discrete(lesson_model()),
        &real(&[0.3, 0.35, 0.4, 0.45]),
        form,
        &PlaceOptions::default(),
    )
    .unwrap()
}

/// The lesson's experiment: 2-DOF, x0 = [0.1, 0, −0.2, 0] (lesson order; [0.1, −0.2, 0, 0] in
/// ours), x̂0 = 0, u = 0, 1000 steps at 1 ms: the final error is below 1e-12 in both forms, and
/// the plant ends where scipy's run ends.
#[test]
fn lesson_experiment_final_error_below_1e_12() {
    let v = fixture();
    let x0 = DVector::from_vec(serde_json::from_value(v["x0"].clone()).unwrap());
    let scipy_final: Vec<f64> = serde_json::from_value(v["scipy_final_x_true"].clone()).unwrap();
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let design = lesson_observer(form);
        let mut plant = DiscreteLinearPlant::new(&lesson_model());
        let mut opts = SimulationOptions::new(1000, x0.clone());
        opts.xhat0 = Some(DVector::zeros(4));
        opts.input = Some(DVector::zeros(2));
        let r = simulate_plant(&mut plant, &design, None, &opts, None).unwrap();
        assert_eq!(r.status, RunStatus::Completed);
        assert_eq!(r.steps_run, 1000);
        assert!(r.metrics.final_error < 1e-12, "{form:?}: final error {:e}", r.metrics.final_error);
        // Predictor: the first estimate is x̂0. Current: the filtered x̂[0|0] = M y[0], whose
        // velocity entries take the gain's large second block (hundreds) times the position.
        match form {
            ObserverForm::Predictor => assert!((r.metrics.initial_error - x0.norm()).abs() < 1e-15),
            ObserverForm::Current => {
                let m = &design.gain;
                let y0 = dvector![x0[0], x0[1]];
                let xhat00 = m * y0;
                assert!((r.metrics.initial_error - (&x0 - xhat00).norm()).abs() < 1e-12);
            }
        }
        // With u = 0 and no damping of positions the plant keeps its state (scipy: exactly).
        for (a, b) in plant.state().iter().zip(&scipy_final) {
            assert!((a - b).abs() < 1e-15, "{form:?}: plant {a} vs scipy {b}");
        }
        // Error obeys Ad − L C: the poles are ≤ 0.45, so 1e-3 is reached within ~30 steps.
        let settle = r.metrics.settling_steps.unwrap();
        assert!(settle > 3 && settle < 40, "{form:?}: settling {settle}");
        assert!(r.metrics.peak_amplification.unwrap() >= 1.0);
    }
}

/// The continuous plant with ZOH at the design's period is the discrete plant; at a
/// ZOH discretized by the library it agrees to round-off over a run with a controller.
#[test]
fn continuous_plant_with_zoh_matches_the_discrete_model() {
    let cont = ContinuousStateSpace::new(
        dmatrix![0.0, 0.0, 1.0, 0.0; 0.0, 0.0, 0.0, 1.0; 0.0, 0.0, -1.0, 0.0; 0.0, 0.0, 0.0, -1.0],
        dmatrix![0.0, 0.0; 0.0, 0.0; 5.0, 0.0; 0.0, 5.0],
        dmatrix![1.0, 0.0, 0.0, 0.0; 0.0, 1.0, 0.0, 0.0],
        None,
    )
    .unwrap();
    let disc = luenberger::discretize::discretize(&cont, 0.001, luenberger::discretize::Method::Zoh).unwrap();
    let model = StateSpace::Discrete(disc.clone());
    let ctrl = state_feedback(&model, &real(&[0.98, 0.97, 0.96, 0.95]), &PlaceOptions::default()).unwrap();
    let obs = observer_gain(
        &model,
        &real(&[0.9, 0.88, 0.86, 0.84]),
        ObserverForm::Current,
        &PlaceOptions::default(),
    )
    .unwrap();
    let opts = SimulationOptions::new(500, dvector![0.1, -0.2, 0.3, 0.0]);
    let mut p1 = DiscreteLinearPlant::new(&disc);
    let mut p2 = ContinuousLinearPlant::new(&cont, 0.001).unwrap();
    let r1 = simulate_plant(&mut p1, &obs, Some(&ctrl), &opts, None).unwrap();
    let r2 = simulate_plant(&mut p2, &obs, Some(&ctrl), &opts, None).unwrap();
    let worst = r1.states.data.iter().zip(&r2.states.data).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-13, "continuous vs discrete plant {worst:e}");
    // The controller regulates: the state falls from 0.37 to below 1e-2 in 0.5 s (poles ≤ 0.98).
    let last = r1.states.row(499);
    assert!(last.iter().map(|v| v * v).sum::<f64>().sqrt() < 2e-2, "{last:?}");
    // At another period the continuous plant is a different discrete plant: the run differs.
    let mut p3 = ContinuousLinearPlant::new(&cont, 0.002).unwrap();
    let e = simulate_plant(&mut p3, &obs, Some(&ctrl), &opts, None).unwrap_err();
    assert!(matches!(e, Error::InvalidArgument { what: "plant period", .. }), "{e}");
}

/// Quantization rounds to 2π / counts, noise is seeded (same seed, same run), delay shifts by
/// whole samples.
#[test]
fn encoder_quantizes_adds_seeded_noise_and_delays() {
    let enc = Encoder { counts_per_revolution: Some(1024.0), ..Encoder::ideal() };
    let step = std::f64::consts::TAU / 1024.0;
    let mut s = enc.start(2).unwrap();
    let mut y = [0.1, -0.2];
    s.measure(&mut y);
    for (m, t) in y.iter().zip([0.1f64, -0.2]) {
        assert!((m - t).abs() <= step / 2.0 + 1e-15);
        assert!(((m / step) - (m / step).round()).abs() < 1e-9);
    }
    let noisy = Encoder { noise_std: 0.01, seed: 7, ..Encoder::ideal() };
    let draw = |e: &Encoder| -> Vec<f64> {
        let mut s = e.start(1).unwrap();
        (0..2000)
            .map(|_| {
                let mut y = [0.0];
                s.measure(&mut y);
                y[0]
            })
            .collect()
    };
    let a = draw(&noisy);
    assert_eq!(a, draw(&noisy));
    assert_ne!(a, draw(&Encoder { seed: 8, ..noisy.clone() }));
    let sd = (a.iter().map(|v| v * v).sum::<f64>() / a.len() as f64).sqrt();
    assert!((sd - 0.01).abs() < 0.001, "sample std {sd}");
    let delayed = Encoder { delay: 3, ..Encoder::ideal() };
    let mut s = delayed.start(1).unwrap();
    let out: Vec<f64> = (0..6)
        .map(|k| {
            let mut y = [k as f64];
            s.measure(&mut y);
            y[0]
        })
        .collect();
    assert_eq!(out, vec![0.0, 0.0, 0.0, 0.0, 1.0, 2.0]);
}

/// A delayed measurement on the linear plant: the observer no longer converges exactly (its
/// model has no delay); the run says so with a larger steady-state error.
#[test]
fn delay_degrades_the_estimate() {
    let design = lesson_observer(ObserverForm::Predictor);
    let run = |delay: usize| {
        let mut plant = DiscreteLinearPlant::new(&lesson_model());
        let mut opts = SimulationOptions::new(400, dvector![0.1, -0.2, 0.5, -0.3]);
        opts.encoder.delay = delay;
        simulate_plant(&mut plant, &design, None, &opts, None).unwrap()
    };
    let (exact, late) = (run(0), run(2));
    assert!(exact.metrics.steady_state_error < 1e-12);
    assert!(late.metrics.steady_state_error > 1e-6, "{:e}", late.metrics.steady_state_error);
}

/// An unstable plant with an observer only: the run stops cleanly at the bound with the step
/// and the norm; the trajectory before is kept.
#[test]
fn blow_up_stops_cleanly_and_keeps_the_trajectory() {
    let sys = DiscreteStateSpace::new(
        dmatrix![1.5, 0.0; 0.0, 1.2],
        dmatrix![1.0; 1.0],
        dmatrix![1.0, 1.0],
        None,
        0.01,
    )
    .unwrap();
    let design = observer_gain(
        &StateSpace::Discrete(sys.clone()),
        &real(&[0.1, 0.2]),
        ObserverForm::Predictor,
        &PlaceOptions::default(),
    )
    .unwrap();
    let mut plant = DiscreteLinearPlant::new(&sys);
    let mut opts = SimulationOptions::new(1000, dvector![1.0, 1.0]);
    opts.divergence_limit = 1e6;
    let r = simulate_plant(&mut plant, &design, None, &opts, None).unwrap();
    // 1.5^k > 1e6 from k = 35.
    assert_eq!(r.status, RunStatus::Diverged { step: 35, norm: 1.5f64.powi(35) });
    assert_eq!(r.steps_run, 35);
    assert_eq!(r.states.rows(), 35);
    assert_eq!(r.error_norms.len(), 35);
    assert!(r
        .warnings
        .iter()
        .any(|w| matches!(w, luenberger::verify::RunWarning::Diverged { step: 35, .. })
            && w.to_string().contains("diverged after 35")));
}

/// Each bad input of the issue gets a typed error naming it.
#[test]
fn bad_input_is_rejected() {
    let design = lesson_observer(ObserverForm::Predictor);
    let sys = lesson_model();
    let x0 = DVector::zeros(4);
    let run = |opts: &SimulationOptions| {
        let mut plant = DiscreteLinearPlant::new(&sys);
        simulate_plant(&mut plant, &design, None, opts, None).unwrap_err()
    };
    let what = |e: Error| match e {
        Error::InvalidArgument { what, .. } | Error::Shape { what, .. } | Error::NonFinite { what, .. } => {
            what
        }
        other => panic!("unexpected {other}"),
    };
    assert_eq!(what(run(&SimulationOptions::new(0, x0.clone()))), "steps");
    let mut o = SimulationOptions::new(10, x0.clone());
    o.encoder.noise_std = -1.0;
    assert_eq!(what(run(&o)), "noise_std");
    o.encoder.noise_std = f64::NAN;
    assert_eq!(what(run(&o)), "noise_std");
    o.encoder = Encoder { counts_per_revolution: Some(-4.0), ..Encoder::ideal() };
    assert_eq!(what(run(&o)), "counts_per_revolution");
    o.encoder = Encoder { counts_per_revolution: Some(f64::NAN), ..Encoder::ideal() };
    assert_eq!(what(run(&o)), "counts_per_revolution");
    o.encoder = Encoder { delay: 10, ..Encoder::ideal() };
    assert_eq!(what(run(&o)), "delay");
    o.encoder = Encoder::ideal();
    o.x0 = dvector![0.0, f64::INFINITY, 0.0, 0.0];
    assert_eq!(what(run(&o)), "x0");
    o.x0 = DVector::zeros(3);
    assert_eq!(what(run(&o)), "x0");
    o.x0 = x0.clone();
    o.divergence_limit = f64::NAN;
    assert_eq!(what(run(&o)), "divergence_limit");
    o.divergence_limit = 1e6;
    o.input = Some(dvector![1.0]);
    assert_eq!(what(run(&o)), "input");
    o.input = None;
    o.xhat0 = Some(dvector![0.0, f64::NAN, 0.0, 0.0]);
    assert_eq!(what(run(&o)), "xhat0");
    // A plant of other sizes.
    let small = DiscreteStateSpace::new(dmatrix![1.0], dmatrix![1.0], dmatrix![1.0], None, 0.001).unwrap();
    let mut plant = DiscreteLinearPlant::new(&small);
    let e =
        simulate_plant(&mut plant, &design, None, &SimulationOptions::new(10, x0.clone()), None).unwrap_err();
    assert_eq!(what(e), "plant");
    // A continuous design.
    let cont =
        ContinuousStateSpace::new(dmatrix![0.0, 1.0; 0.0, 0.0], dmatrix![0.0; 1.0], dmatrix![1.0, 0.0], None)
            .unwrap();
    let cd = observer_gain(
        &StateSpace::Continuous(cont.clone()),
        &real(&[-1.0, -2.0]),
        ObserverForm::Predictor,
        &PlaceOptions::default(),
    )
    .unwrap();
    let mut plant = ContinuousLinearPlant::new(&cont, 0.01).unwrap();
    let e = simulate_plant(&mut plant, &cd, None, &SimulationOptions::new(10, DVector::zeros(2)), None)
        .unwrap_err();
    assert_eq!(what(e), "model");
    // A plant period that is not positive.
    assert!(matches!(ContinuousLinearPlant::new(&cont, -0.1), Err(Error::SampleTime(_))));
    // Mismatch factors ≤ 0.
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let m = luenberger::Mismatch { mass: bad, ..luenberger::Mismatch::exact() };
        assert!(matches!(m.validate(), Err(Error::InvalidArgument { what: "mass scale", .. })));
    }
}
