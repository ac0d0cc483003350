//! Issue #15 item 4: the separation verdict's tolerance follows the eigenvalue condition numbers.
//! Random n = 4 controller + observer designs with the observer three times faster (the case of
//! the issue, where a fixed 1e-9 called 33 of 65 designs a violation) now all hold, and some of
//! them do have a mismatch above 1e-9 (so the old verdict would have been false). A real
//! violation — the loop run on a plant whose B differs from the model's — is still detected.

use luenberger::verify::separation_on_plant;
use luenberger::{
    faster_poles, observer_gain, separation, state_feedback, Complex, ContinuousStateSpace, ObserverForm,
    PlaceOptions, StateSpace, TimeDomain,
};
use nalgebra::DMatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>();
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn random_model(rng: &mut ChaCha8Rng, m: usize, p: usize) -> StateSpace {
    let a = DMatrix::from_fn(4, 4, |_, _| normal(rng));
    let b = DMatrix::from_fn(4, m, |_, _| normal(rng));
    let c = DMatrix::from_fn(p, 4, |_, _| normal(rng));
    StateSpace::Continuous(ContinuousStateSpace::new(a, b, c, None).unwrap())
}

fn random_poles(rng: &mut ChaCha8Rng) -> Vec<Complex<f64>> {
    // One complex pair and two real poles, all in the left half plane.
    let (re, im) = (-rng.gen_range(0.5..3.0), rng.gen_range(0.2..2.0));
    vec![
        Complex::new(re, im),
        Complex::new(re, -im),
        Complex::new(-rng.gen_range(0.5..4.0), 0.0),
        Complex::new(-rng.gen_range(0.5..4.0), 0.0),
    ]
}

#[test]
fn random_designs_at_speed_factor_3_hold() {
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let o = PlaceOptions::default();
    let (mut designs, mut above_fixed) = (0, 0);
    let mut worst_ratio = 0.0f64;
    while designs < 65 {
        let (m, p) = if designs % 2 == 0 { (1, 1) } else { (2, 1) };
        let model = random_model(&mut rng, m, p);
        let ctrl_poles = random_poles(&mut rng);
        let obs_poles = faster_poles(&ctrl_poles, 3.0, TimeDomain::Continuous).unwrap();
        let (Ok(k), Ok(l)) = (
            state_feedback(&model, &ctrl_poles, &o),
            observer_gain(&model, &obs_poles, ObserverForm::Predictor, &o),
        ) else {
            continue; // a random pair that is (numerically) not controllable or observable
        };
        designs += 1;
        let r = separation(&k, &l, 1e-9).unwrap();
        assert!(r.structure_residual < 1e-13, "structure {:e}", r.structure_residual);
        assert!(
            r.holds,
            "design {designs}: mismatch {:e}, allowed {:?}, κ {:?}",
            r.max_relative_mismatch, r.allowed, r.condition
        );
        if r.max_relative_mismatch > 1e-9 {
            above_fixed += 1;
        }
        for (i, d) in
            r.expected.iter().zip(&r.augmented).map(|(e, g)| (e - g).norm() / e.norm().max(1.0)).enumerate()
        {
            worst_ratio = worst_ratio.max(d / r.allowed[i]);
        }
    }
    println!(
        "{above_fixed} of 65 designs have a mismatch above 1e-9; worst mismatch / allowance {worst_ratio:.3}"
    );
    assert!(above_fixed >= 1, "the sample does not contain the issue's ill-conditioned designs");
}

#[test]
fn a_real_violation_is_still_detected() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let o = PlaceOptions::default();
    let model = random_model(&mut rng, 1, 1);
    let ctrl_poles = random_poles(&mut rng);
    let obs_poles = faster_poles(&ctrl_poles, 3.0, TimeDomain::Continuous).unwrap();
    let k = state_feedback(&model, &ctrl_poles, &o).unwrap();
    let l = observer_gain(&model, &obs_poles, ObserverForm::Predictor, &o).unwrap();
    // The same loop on the plant it was designed for holds.
    assert!(separation_on_plant(&model, &k, &l, 1e-9).unwrap().holds);
    // The plant's B is 30 % larger than the model's: the spectrum is no longer the union.
    let plant = StateSpace::Continuous(
        ContinuousStateSpace::new(model.a().clone(), model.b() * 1.3, model.c().clone(), None).unwrap(),
    );
    let r = separation_on_plant(&plant, &k, &l, 1e-9).unwrap();
    assert!(!r.holds, "{r:?}");
    assert!(r.max_relative_mismatch > 1e-3, "{:e}", r.max_relative_mismatch);
    assert!(r.structure_residual > 1e-3, "{:e}", r.structure_residual);
}
