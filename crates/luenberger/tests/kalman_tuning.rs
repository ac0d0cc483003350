//! Kalman designs on the lesson's 2-DOF joint model: deployment round trip in both forms, the LQG
//! separation check, Van Loan noise discretization against its closed form, and the speed/noise
//! sweep (velocity RMS rises with N; the Kalman point lies on or below the pole-placed curve).

use luenberger::design::{
    kalman, lqr_design, noise_analysis, tune, velocity_states_of_joint_model, NoiseModel, TuneOptions,
};
use luenberger::discretize::{measurement_noise, process_noise};
use luenberger::verify::simulate_observer;
use luenberger::{
    deploy, separation, Complex, DiscreteStateSpace, ObserverForm, PlacementMethod, StateSpace,
};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn matrix(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn lesson() -> (StateSpace, f64) {
    let v: Value =
        serde_json::from_str(include_str!("../../luenberger-runtime/tests/data/lesson_2dof.json")).unwrap();
    let ts = v["ts"].as_f64().unwrap();
    let sys = DiscreteStateSpace::new(matrix(&v["ad"]), matrix(&v["bd"]), matrix(&v["c"]), None, ts).unwrap();
    (StateSpace::Discrete(sys), ts)
}

/// Encoder noise 1e-3 rad per sample and process noise of covariance `w` per sample on the
/// velocity states.
fn noise_with(model: &StateSpace, w: f64) -> NoiseModel {
    let n = model.a().nrows();
    let p = model.c().nrows();
    let mut g = DMatrix::zeros(n, n / 2);
    for j in 0..n / 2 {
        g[(n / 2 + j, j)] = 1.0;
    }
    NoiseModel { g: Some(g), w: DMatrix::identity(n / 2, n / 2) * w, v: DMatrix::identity(p, p) * 1e-6 }
}

/// A small process noise (1e-5 per sample on the velocities): measurement noise dominates, which
/// is where fast observers pay.
fn noise(model: &StateSpace) -> NoiseModel {
    noise_with(model, 1e-10)
}

/// A large process noise: a fast Kalman filter.
fn fast_noise(model: &StateSpace) -> NoiseModel {
    noise_with(model, 1e-4)
}

#[test]
fn kalman_gains_deploy_in_both_forms_and_match_the_textbook_simulation() {
    let (model, _) = lesson();
    let k = kalman(&model, &fast_noise(&model)).unwrap();
    let current = k.current.clone().unwrap();
    assert_eq!(k.predictor.form, ObserverForm::Predictor);
    assert_eq!(current.form, ObserverForm::Current);
    assert_eq!(k.predictor.report.method, PlacementMethod::Riccati);
    for design in [&k.predictor, &current] {
        let mut obs = deploy::observer::<f64, 4, 2, 2>(design).unwrap();
        let x0 = DVector::from_vec(vec![0.1, -0.2, 0.05, 0.0]);
        let us: Vec<DVector<f64>> =
            (0..300).map(|i| DVector::from_vec(vec![(i as f64 * 0.05).sin(), 0.3])).collect();
        let sim = simulate_observer(design, &x0, &DVector::zeros(4), &us).unwrap();
        obs.reset(&[0.0; 4]);
        let mut worst = 0.0f64;
        for kk in 0..us.len() {
            let y = [sim.outputs[kk][0], sim.outputs[kk][1]];
            let u = [us[kk][0], us[kk][1]];
            if design.form == ObserverForm::Predictor {
                worst = worst.max(
                    (0..4).map(|i| (obs.estimate()[i] - sim.estimates[kk][i]).abs()).fold(0.0, f64::max),
                );
            }
            obs.update(&y, &u);
            if design.form == ObserverForm::Current {
                worst = worst.max(
                    (0..4).map(|i| (obs.estimate()[i] - sim.estimates[kk][i]).abs()).fold(0.0, f64::max),
                );
            }
        }
        assert!(worst < 1e-12, "{:?}: runtime differs from the design by {worst:e}", design.form);
        // The Kalman estimate converges (error dynamics stable).
        assert!(*sim.error_norms.last().unwrap() < 1e-6 * sim.error_norms[0], "{:?}", design.form);
    }
}

#[test]
fn lqg_assembly_passes_the_separation_check() {
    let (model, _) = lesson();
    let (controller, sol) =
        lqr_design(&model, &DMatrix::identity(4, 4), &(DMatrix::identity(2, 2) * 0.1), None).unwrap();
    assert!(sol.residual < 1e-12);
    let k = kalman(&model, &noise(&model)).unwrap();
    for obs in [&k.predictor, k.current.as_ref().unwrap()] {
        let rep = separation(&controller, obs, 1e-9).unwrap();
        assert!(rep.holds, "{:?}: {rep:?}", obs.form);
        assert_eq!(rep.augmented.len(), 8);
    }
}

#[test]
fn van_loan_matches_the_double_integrator_closed_form() {
    // ẋ = [[0,1],[0,0]] x + [0;1] w, E[w wᵀ] = q δ: Qd = q [[T³/3, T²/2], [T²/2, T]].
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let g = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let (q, t) = (3.0, 0.2);
    let (ad, qd) = process_noise(&a, &g, &DMatrix::from_element(1, 1, q), t).unwrap();
    let expected =
        DMatrix::from_row_slice(2, 2, &[q * t.powi(3) / 3.0, q * t * t / 2.0, q * t * t / 2.0, q * t]);
    assert!((&qd - &expected).amax() < 1e-15, "{qd}");
    assert!((ad - DMatrix::from_row_slice(2, 2, &[1.0, t, 0.0, 1.0])).amax() < 1e-15);
    // A stable scalar mode: Qd = q (1 − e^{−2 a T}) / (2 a).
    let (ad, qd) = process_noise(
        &DMatrix::from_element(1, 1, -2.0),
        &DMatrix::from_element(1, 1, 1.0),
        &DMatrix::from_element(1, 1, 1.0),
        0.3,
    )
    .unwrap();
    assert!((qd[(0, 0)] - (1.0 - (-1.2f64).exp()) / 4.0).abs() < 1e-15);
    assert!((ad[(0, 0)] - (-0.6f64).exp()).abs() < 1e-15);
    assert_eq!(measurement_noise(&DMatrix::from_element(1, 1, 2e-4), 0.01).unwrap()[(0, 0)], 2e-2);
    assert!(process_noise(&a, &g, &DMatrix::from_element(1, 1, q), 0.0).is_err());
    assert!(process_noise(&a, &g, &DMatrix::from_element(2, 2, q), 0.1).is_err());
}

#[test]
fn noise_analysis_of_the_kalman_gain_is_its_own_covariance() {
    // Noise analysis of the Kalman predictor gain reproduces the Riccati a-priori covariance, and
    // of the filter gain the a-posteriori one: two independent computations of the same matrix.
    let (model, _) = lesson();
    let nz = noise(&model);
    let k = kalman(&model, &nz).unwrap();
    let vel = velocity_states_of_joint_model(4).unwrap();
    let pa = noise_analysis(&k.predictor, &nz, &vel).unwrap();
    let scale = k.a_priori.amax();
    assert!((&pa.covariance - &k.a_priori).amax() < 1e-9 * scale, "{} vs {}", pa.covariance, k.a_priori);
    let ca = noise_analysis(k.current.as_ref().unwrap(), &nz, &vel).unwrap();
    let z = k.a_posteriori.clone().unwrap();
    assert!((&ca.covariance - &z).amax() < 1e-9 * z.amax());
    assert_eq!(pa.velocity_states, vec![2, 3]);
    assert!(pa.velocity_rms.unwrap() > ca.velocity_rms.unwrap(), "filtering with y[k] must help");
}

#[test]
fn sweep_velocity_rms_rises_with_n_and_kalman_lies_below_the_curve() {
    let (model, _) = lesson();
    let (controller, _) =
        lqr_design(&model, &DMatrix::identity(4, 4), &(DMatrix::identity(2, 2) * 0.1), None).unwrap();
    let poles: Vec<Complex<f64>> = controller.report.achieved.clone();
    let nz = noise(&model);
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let options = TuneOptions {
            factors: vec![2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0],
            tolerance: 1e-3,
            max_steps: 10_000,
            target_steps: Some(60),
            form,
            velocity_states: vec![2, 3],
        };
        let rep = tune(&model, &poles, &nz, &options).unwrap();
        assert_eq!(rep.points.len(), 7, "{:?}", rep.warnings);
        let rms: Vec<f64> = rep.points.iter().map(|p| p.velocity_rms.unwrap()).collect();
        for w in rms.windows(2) {
            assert!(w[1] > w[0], "{form:?}: velocity RMS not rising with N: {rms:?}");
        }
        let steps: Vec<usize> = rep.points.iter().map(|p| p.steps_to_converge.unwrap()).collect();
        for w in steps.windows(2) {
            assert!(w[1] <= w[0], "{form:?}: faster poles converge slower? {steps:?}");
        }
        // Kalman: no pole-placed gain has a smaller error covariance, state by state.
        let kal = &rep.kalman;
        for p in &rep.points {
            assert!(
                kal.velocity_rms.unwrap() <= p.velocity_rms.unwrap() * (1.0 + 1e-9),
                "{form:?} N={:?}",
                p.factor
            );
            for (a, b) in kal.rms.iter().zip(&p.rms) {
                assert!(*a <= b * (1.0 + 1e-9));
            }
        }
        // The recommendation is the smallest factor meeting the target.
        if let Some(best) = rep.recommended {
            let ok: Vec<f64> = rep
                .points
                .iter()
                .filter(|p| p.steps_to_converge.unwrap() <= 60)
                .map(|p| p.factor.unwrap())
                .collect();
            assert_eq!(best, ok.iter().copied().fold(f64::INFINITY, f64::min));
        }
    }
    // A target no factor meets: no recommendation, and a typed warning that says so.
    let options = TuneOptions {
        factors: vec![2.0, 3.0],
        tolerance: 1e-3,
        max_steps: 10_000,
        target_steps: Some(1),
        form: ObserverForm::Predictor,
        velocity_states: vec![2, 3],
    };
    let rep = tune(&model, &poles, &nz, &options).unwrap();
    assert_eq!(rep.recommended, None);
    assert_eq!(rep.warnings, vec![luenberger::design::TuneWarning::TargetNotMet { target_steps: 1 }]);
    assert_eq!(rep.warnings[0].kind(), "target_not_met");
    let json = serde_json::to_value(&rep).unwrap();
    assert_eq!(json["warnings"][0]["kind"], "target_not_met");
    assert_eq!(json["warnings"][0]["target_steps"], 1);
    assert!(json["warnings"][0]["message"].as_str().unwrap().contains("within 1 steps"));
}
