//! The observer designed on the linearized Panda (as `luenberger design examples/panda_urdf.toml`
//! does: exact linearization at the gravity-compensated ready pose, ZOH at 1 kHz, s-plane poles
//! −50 … −115 rad/s mapped by z = exp(s Ts)) run by the deployed runtime against the nonlinear
//! arm (ABA + RK4), with encoders, the controller in the loop and model mismatch.

mod common;

use luenberger::discretize::{discretize, Method};
use luenberger::{
    mismatch_sweep, observer_gain, simulate_plant, state_feedback, Complex, Encoder, Mismatch,
    ObserverDesign, ObserverForm, PlaceOptions, RunStatus, SimulationOptions, SimulationReport,
    StateFeedbackDesign, StateSpace,
};
use luenberger_robot::{linearize, LinearizeOptions, RobotPlant, Workspace};
use nalgebra::DVector;

const TS: f64 = 0.001;
const Q0: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// The example file's observer poles (rad/s).
const OBSERVER_POLES: [f64; 14] =
    [-50.0, -55.0, -60.0, -65.0, -70.0, -75.0, -80.0, -85.0, -90.0, -95.0, -100.0, -105.0, -110.0, -115.0];
/// A controller five times slower than the observer (rad/s).
const CONTROLLER_POLES: [f64; 14] =
    [-10.0, -11.0, -12.0, -13.0, -14.0, -15.0, -16.0, -17.0, -18.0, -19.0, -20.0, -21.0, -22.0, -23.0];

fn z_poles(s: &[f64]) -> Vec<Complex<f64>> {
    s.iter().map(|&p| Complex::new((p * TS).exp(), 0.0)).collect()
}

struct Setup {
    model: luenberger_robot::Model,
    observer: ObserverDesign,
    controller: StateFeedbackDesign,
}

fn setup() -> Setup {
    let model = common::reference_model("panda");
    let mut ws = Workspace::new(&model);
    let q0 = DVector::from_column_slice(&Q0);
    let lin = linearize(&model, &mut ws, &q0, &LinearizeOptions::default()).unwrap();
    assert!(lin.equilibrium);
    let disc = StateSpace::Discrete(discretize(&lin.system, TS, Method::Zoh).unwrap());
    let o = PlaceOptions::default();
    let observer = observer_gain(&disc, &z_poles(&OBSERVER_POLES), ObserverForm::Predictor, &o).unwrap();
    let controller = state_feedback(&disc, &z_poles(&CONTROLLER_POLES), &o).unwrap();
    Setup { model, observer, controller }
}

/// `[q0 + δ; 0]` with a fixed pattern of joint deviations of size `size` (rad).
fn perturbed(size: f64) -> DVector<f64> {
    let pattern = [1.0, -0.8, 0.6, 1.0, -0.5, 0.7, -1.0];
    let mut x = DVector::zeros(14);
    for i in 0..7 {
        x[i] = Q0[i] + size * pattern[i];
    }
    x
}

fn run(s: &Setup, controller: bool, opts: &SimulationOptions, mismatch: &Mismatch) -> SimulationReport {
    let mut plant = RobotPlant::new(&s.model, None, TS, 1, mismatch).unwrap();
    simulate_plant(&mut plant, &s.observer, controller.then_some(&s.controller), opts, None).unwrap()
}

/// Observer only, torques held at gravity compensation g(q0): the estimation error first grows
/// (the velocity estimate starts wrong by about ω·δ; peak amplification ~30) and then falls by
/// more than 10³ from its peak within 0.3 s from a 0.001 rad deviation. What remains is the
/// linearization's error, second order in the deviation: ten times smaller deviations leave a
/// remaining error at least five times smaller relative to the initial error.
#[test]
fn observer_converges_on_the_nonlinear_panda() {
    let s = setup();
    let relative_final = |size: f64| {
        let opts = SimulationOptions::new(300, perturbed(size));
        let r = run(&s, false, &opts, &Mismatch::exact());
        assert_eq!(r.status, RunStatus::Completed);
        let m = &r.metrics;
        let peak = m.peak_amplification.unwrap() * m.initial_error;
        println!(
            "observer only, deviation {size}: e0 {:e}, peak {peak:e}, final {:e}, settling {:?}",
            m.initial_error, m.final_error, m.settling_steps
        );
        (m.final_error / peak, m.final_error / m.initial_error)
    };
    let (small_vs_peak, small) = relative_final(1e-3);
    let (_, large) = relative_final(1e-2);
    assert!(small_vs_peak < 1e-3, "final / peak {small_vs_peak:e}");
    assert!(small * 5.0 < large, "relative final error {small:e} (0.001 rad) vs {large:e} (0.01 rad)");
}

/// Under 2¹⁶ counts per revolution and Gaussian noise (σ = 5e-5 rad, half a count), with the
/// controller in the loop: the observer's velocity RMS error beats the raw finite difference of
/// the encoder on every joint, by a factor of at least 3 here. The low-pass-filtered finite
/// difference (first order at the observer's 50 rad/s) is also printed: the trade-off is in
/// docs/verification.md.
#[test]
fn observer_beats_the_finite_difference_under_quantization_and_noise() {
    let s = setup();
    let mut opts = SimulationOptions::new(2000, perturbed(0.05));
    opts.encoder = Encoder { counts_per_revolution: Some(65536.0), noise_std: 5e-5, delay: 0, seed: 12 };
    let r = run(&s, true, &opts, &Mismatch::exact());
    assert_eq!(r.status, RunStatus::Completed);
    assert_eq!(r.metrics.velocity_rms.len(), 7);
    assert!((r.metrics.filter_bandwidth - 50.0).abs() < 1e-6, "{}", r.metrics.filter_bandwidth);
    for v in &r.metrics.velocity_rms {
        println!(
            "joint {}: observer {:.3e}, finite difference {:.3e}, filtered {:.3e} rad/s",
            v.output + 1,
            v.observer,
            v.finite_difference,
            v.filtered
        );
        assert!(v.observer * 3.0 < v.finite_difference, "{v:?}");
    }
}

/// The separation principle on the nonlinear arm: with the controller in the loop the
/// estimation error decays at the observer's rate (slowest pole 50 rad/s), not the controller's
/// (10 rad/s). Fitted over steps 20 … 120 the rate is within [40, 70] rad/s.
#[test]
fn separation_holds_with_the_controller_on_the_nonlinear_arm() {
    let s = setup();
    let opts = SimulationOptions::new(600, perturbed(0.01));
    let r = run(&s, true, &opts, &Mismatch::exact());
    assert_eq!(r.status, RunStatus::Completed);
    let e = &r.error_norms;
    let rate = -(e[120] / e[20]).ln() / (100.0 * TS);
    println!("decay rate {rate:.2} rad/s; e[20] {:e}, e[120] {:e}, e[599] {:e}", e[20], e[120], e[599]);
    assert!((40.0..70.0).contains(&rate), "estimation error decays at {rate} rad/s");
    // And the plant is regulated back to the pose.
    let last = r.states.row(599);
    let dev = (0..7).map(|i| (last[i] - Q0[i]).abs()).fold(0.0, f64::max);
    assert!(dev < 1e-3, "joint deviation after 0.6 s: {dev:e}");
}

/// A mismatch sweep over the link masses: the worst steady-state estimation error grows with the
/// mismatch, and the sweep reports the largest mismatch as the worst case.
#[test]
fn mismatch_sweep_worst_case_grows_with_the_mismatch() {
    let s = setup();
    let opts = SimulationOptions::new(800, perturbed(0.01));
    let cases = Mismatch::grid(&[1.0, 1.1, 1.2, 1.4], &[], &[]);
    let sweep = mismatch_sweep(
        &cases,
        |m: &Mismatch| RobotPlant::new(&s.model, None, TS, 1, m),
        &s.observer,
        Some(&s.controller),
        &opts,
    )
    .unwrap();
    let errs: Vec<f64> = sweep.runs.iter().map(|r| r.metrics.steady_state_error).collect();
    println!("steady-state errors {errs:?}");
    assert!(sweep.runs.iter().all(|r| r.status == RunStatus::Completed));
    for w in errs.windows(2) {
        assert!(w[1] > w[0], "{errs:?}");
    }
    assert_eq!(sweep.worst, 3);
    assert_eq!(sweep.worst_run().mismatch.mass, 1.4);
    // A bad factor is rejected before any run.
    let bad = [Mismatch { payload: 0.0, ..Mismatch::exact() }];
    assert!(mismatch_sweep(
        &bad,
        |m: &Mismatch| RobotPlant::new(&s.model, None, TS, 1, m),
        &s.observer,
        None,
        &opts
    )
    .is_err());
}

/// The plant's own bad input.
#[test]
fn robot_plant_rejects_bad_settings() {
    let s = setup();
    assert!(RobotPlant::new(&s.model, None, TS, 0, &Mismatch::exact()).is_err());
    assert!(RobotPlant::new(&s.model, None, 0.0, 1, &Mismatch::exact()).is_err());
    assert!(RobotPlant::new(&s.model, None, f64::NAN, 1, &Mismatch::exact()).is_err());
    assert!(RobotPlant::new(&s.model, None, TS, 1, &Mismatch { damping: -1.0, ..Mismatch::exact() }).is_err());
    let names = vec!["panda_finger_joint1".to_string()];
    assert!(RobotPlant::new(&s.model, Some(&names), TS, 1, &Mismatch::exact()).is_err());
}
