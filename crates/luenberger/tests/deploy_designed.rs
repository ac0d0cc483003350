//! Deploying real designs (observer_gain, state_feedback) on the lesson's 2-DOF model: the
//! lesson experiment on the deployed observer in both forms, and the closed loop of the deployed
//! observer-based controller, whose plant + observer poles are the union of the designed ones.

mod common;

use luenberger::verify::simulate_observer;
use luenberger::{
    deploy, observer_gain, state_feedback, Complex, DiscreteStateSpace, ObserverForm, PlaceOptions,
    StateSpace,
};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn lesson_model() -> StateSpace {
    let v: Value =
        serde_json::from_str(include_str!("../../luenberger-runtime/tests/data/lesson_2dof.json")).unwrap();
    StateSpace::Discrete(
        DiscreteStateSpace::new(
            matrix(&v["ad"]),
            matrix(&v["bd"]),
            matrix(&v["c"]),
            None,
            v["ts"].as_f64().unwrap(),
        )
        .unwrap(),
    )
}

fn real(p: &[f64]) -> Vec<Complex<f64>> {
    p.iter().map(|&r| Complex::new(r, 0.0)).collect()
}

#[test]
fn lesson_experiment_on_deployed_designs_both_forms() {
    let model = lesson_model();
    let poles = real(&[0.3, 0.35, 0.4, 0.45]);
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let design = observer_gain(&model, &poles, form, &PlaceOptions::default()).unwrap();
        assert!(design.report.max_relative_pole_error < 1e-9, "{form:?}: {:?}", design.report);
        let mut obs = deploy::observer::<f64, 4, 2, 2>(&design).unwrap();
        let x0 = DVector::from_vec(vec![0.1, -0.2, 0.0, 0.0]);
        let us = vec![DVector::zeros(2); 1000];
        let sim = simulate_observer(&design, &x0, &DVector::zeros(4), &us).unwrap();
        obs.reset(&[0.0; 4]);
        let mut worst = 0.0f64;
        for k in 0..us.len() {
            let y = [sim.outputs[k][0], sim.outputs[k][1]];
            if form == ObserverForm::Predictor {
                worst = worst
                    .max((0..4).map(|i| (obs.estimate()[i] - sim.estimates[k][i]).abs()).fold(0.0, f64::max));
            }
            obs.update(&y, &[0.0, 0.0]);
            if form == ObserverForm::Current {
                worst = worst
                    .max((0..4).map(|i| (obs.estimate()[i] - sim.estimates[k][i]).abs()).fold(0.0, f64::max));
            }
        }
        assert!(worst < 1e-12, "{form:?}: runtime vs simulation {worst:e}");
        let final_error = *sim.error_norms.last().unwrap();
        assert!(final_error < 1e-12, "{form:?}: final error {final_error:e}");
    }
}

#[test]
fn deployed_controller_closed_loop_has_the_designed_poles() {
    let model = lesson_model();
    let obs_design = observer_gain(
        &model,
        &real(&[0.3, 0.35, 0.4, 0.45]),
        ObserverForm::Predictor,
        &PlaceOptions::default(),
    )
    .unwrap();
    let fb = state_feedback(&model, &real(&[0.9, 0.91, 0.92, 0.93]), &PlaceOptions::default()).unwrap();
    let ctl = deploy::observer_controller::<f64, 4, 2, 2>(&obs_design, &fb, None).unwrap();
    // The loop map [x; x̂] -> [x; x̂] of one `step`, column by column from unit initial states.
    let (a, b, c) = (model.a().clone(), model.b().clone(), model.c().clone());
    let mut loop_map = DMatrix::zeros(8, 8);
    for col in 0..8 {
        let mut z = DVector::zeros(8);
        z[col] = 1.0;
        let mut x = z.rows(0, 4).into_owned();
        let mut c2 = ctl.clone();
        c2.observer_mut().reset(&[z[4], z[5], z[6], z[7]]);
        let y = &c * &x;
        let out = c2.step(&[y[0], y[1]]);
        x = &a * &x + &b * DVector::from_vec(out.u.to_vec());
        let xhat = c2.observer().estimate();
        for i in 0..4 {
            loop_map[(i, col)] = x[i];
            loop_map[(4 + i, col)] = xhat[i];
        }
    }
    // Separation: the loop's eigenvalues are the union of the two designs' poles, matched as complex
    // numbers (clustered poles 0.90–0.93: their eigenvalues are sensitive, so a loose match).
    let expected = common::reals(&[0.3, 0.35, 0.4, 0.45, 0.9, 0.91, 0.92, 0.93]);
    common::assert_poles(&loop_map, &expected, 0.0, 1e-6);
}
