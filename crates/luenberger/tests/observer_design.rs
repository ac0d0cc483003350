//! Observer and state-feedback designs: form pinning, duality invariants on seeded random models,
//! the lesson's faster-poles rule in both domains, and the separation check.
mod common;

use common::{assert_poles, c, reals, SplitMix64};
use luenberger::design::error_dynamics;
use luenberger::{
    faster_poles, observer_gain, separation, state_feedback, Complex, ContinuousStateSpace, DMatrix,
    DiscreteStateSpace, ObserverForm, PlaceOptions, StateSpace, TimeDomain,
};

fn scalar(ad: f64) -> StateSpace {
    StateSpace::Discrete(
        DiscreteStateSpace::new(
            DMatrix::from_element(1, 1, ad),
            DMatrix::from_element(1, 1, 1.0),
            DMatrix::from_element(1, 1, 1.0),
            None,
            0.1,
        )
        .unwrap(),
    )
}

#[test]
fn forms_are_pinned_by_a_scalar_hand_case() {
    // Ad = 0.5, C = 1, pole 0.2: predictor 0.5 − L = 0.2 → L = 0.3; current (1 − M)·0.5 = 0.2 → M = 0.6.
    let o = PlaceOptions::default();
    let l = observer_gain(&scalar(0.5), &reals(&[0.2]), ObserverForm::Predictor, &o).unwrap();
    assert!((l.gain[(0, 0)] - 0.3).abs() < 1e-15);
    let mm = observer_gain(&scalar(0.5), &reals(&[0.2]), ObserverForm::Current, &o).unwrap();
    assert!((mm.gain[(0, 0)] - 0.6).abs() < 1e-15);
    assert_eq!(mm.form, ObserverForm::Current);
}

fn random_discrete(seed: u64, n: usize, p: usize, m: usize) -> DiscreteStateSpace {
    let mut r = SplitMix64::new(seed);
    let a = DMatrix::from_fn(n, n, |_, _| r.range(-0.6, 0.6));
    let b = DMatrix::from_fn(n, m, |_, _| r.range(-1.0, 1.0));
    let cm = DMatrix::from_fn(p, n, |_, _| r.range(-1.0, 1.0));
    DiscreteStateSpace::new(a, b, cm, None, 0.01).unwrap()
}

#[test]
fn duality_on_seeded_random_models_both_forms() {
    let o = PlaceOptions::default();
    for seed in 0..40u64 {
        let n = 3 + (seed as usize % 6);
        let p = 1 + (seed as usize % 3).min(n - 1);
        let sys = random_discrete(seed, n, p, 2);
        let mut rng = SplitMix64::new(1000 + seed);
        let mut poles = Vec::new();
        while poles.len() < n {
            if n - poles.len() >= 2 && rng.uniform() < 0.5 {
                let z = Complex::from_polar(rng.range(0.05, 0.9), rng.range(0.1, 2.5));
                poles.push(z);
                poles.push(z.conj());
            } else {
                poles.push(c(rng.range(-0.9, 0.9), 0.0));
            }
        }
        let model = StateSpace::Discrete(sys.clone());
        for form in [ObserverForm::Predictor, ObserverForm::Current] {
            let d = observer_gain(&model, &poles, form, &o).unwrap();
            if d.report.eigenvector_condition < 1e6 {
                assert_poles(&error_dynamics(&d), &poles, 1e-8, 1e-8);
            }
            assert_eq!(d.gain.shape(), (n, p));
        }
    }
}

#[test]
fn faster_poles_map_s_to_ns_and_z_to_z_pow_n() {
    let s = [c(-2.0, 3.0), c(-2.0, -3.0), c(-1.0, 0.0)];
    let fast = faster_poles(&s, 4.0, TimeDomain::Continuous).unwrap();
    assert_eq!(fast[0], c(-8.0, 12.0));
    // z = exp(s Ts) ⇒ z^N = exp(N s Ts): the discrete map matches the continuous one.
    let ts = 0.01;
    let z: Vec<Complex<f64>> = s.iter().map(|p| (p * ts).exp()).collect();
    let zf = faster_poles(&z, 4.0, TimeDomain::Discrete).unwrap();
    for (a, b) in zf.iter().zip(&fast) {
        assert!((a - (b * ts).exp()).norm() < 1e-14);
    }
    assert!((zf[0] - zf[1].conj()).norm() < 1e-15);
    assert_eq!(zf[2].im, 0.0);
    // Negative real pole, integer N: (−0.5)^3 = −0.125, (−0.5)^2 = 0.25.
    assert_eq!(faster_poles(&reals(&[-0.5]), 3.0, TimeDomain::Discrete).unwrap()[0], c(-0.125, 0.0));
    assert_eq!(faster_poles(&reals(&[-0.5]), 2.0, TimeDomain::Discrete).unwrap()[0], c(0.25, 0.0));
}

#[test]
fn separation_holds_continuous_and_both_discrete_forms() {
    let o = PlaceOptions::default();
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, -2.0, 1.0, -0.5, 0.0, 1.0, -3.0, 0.0, -0.4],
    );
    let b = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 0.0, 0.0, 1.0, 0.2, 0.0, 0.8]);
    let cm = DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
    let sys =
        StateSpace::Continuous(ContinuousStateSpace::new(a.clone(), b.clone(), cm.clone(), None).unwrap());
    let kp = [c(-2.0, 1.0), c(-2.0, -1.0), c(-3.0, 0.0), c(-4.0, 0.0)];
    let k = state_feedback(&sys, &kp, &o).unwrap();
    let lp = faster_poles(&kp, 5.0, TimeDomain::Continuous).unwrap();
    let l = observer_gain(&sys, &lp, ObserverForm::Predictor, &o).unwrap();
    let r = separation(&k, &l, 1e-9).unwrap();
    assert!(r.holds, "{r:?}");
    assert_eq!(r.augmented.len(), 8);

    // Discrete twin by ZOH (block exponential), Ts = 0.05.
    let ts = 0.05;
    let mut blk = DMatrix::zeros(6, 6);
    blk.view_mut((0, 0), (4, 4)).copy_from(&(&a * ts));
    blk.view_mut((0, 4), (4, 2)).copy_from(&(&b * ts));
    let e = blk.exp();
    let ad = e.view((0, 0), (4, 4)).into_owned();
    let bd = e.view((0, 4), (4, 2)).into_owned();
    let dsys = StateSpace::Discrete(DiscreteStateSpace::new(ad, bd, cm, None, ts).unwrap());
    let zk: Vec<Complex<f64>> = kp.iter().map(|p| (p * ts).exp()).collect();
    let kd = state_feedback(&dsys, &zk, &o).unwrap();
    let zl = faster_poles(&zk, 5.0, TimeDomain::Discrete).unwrap();
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let ld = observer_gain(&dsys, &zl, form, &o).unwrap();
        let r = separation(&kd, &ld, 1e-9).unwrap();
        assert!(r.holds, "{form:?}: {r:?}");
        assert_eq!(r.domain, TimeDomain::Discrete);
    }
}

#[test]
fn separation_of_deadbeat_designs_allows_for_the_jordan_blocks_and_says_so() {
    // Discrete double integrator (Ts = 0.1): deadbeat controller and deadbeat observer, so the
    // loop has the eigenvalue 0 four times, in Jordan blocks; computed eigenvalues of such a
    // matrix scatter by about (eps‖M‖)^(1/4), far beyond a 1e-9 tolerance.
    let o = PlaceOptions::default();
    let ad = DMatrix::from_row_slice(2, 2, &[1.0, 0.1, 0.0, 1.0]);
    let bd = DMatrix::from_row_slice(2, 1, &[0.005, 0.1]);
    let cm = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
    let sys = StateSpace::Discrete(DiscreteStateSpace::new(ad, bd, cm, None, 0.1).unwrap());
    let k = state_feedback(&sys, &[c(0.0, 0.0), c(0.0, 0.0)], &o).unwrap();
    let l = luenberger::deadbeat_observer(&sys, ObserverForm::Predictor, &o).unwrap();
    let r = separation(&k, &l, 1e-9).unwrap();
    assert!(r.holds, "{r:?}");
    assert_eq!(r.multiplicity, vec![4; 4]);
    assert!(r.allowed.iter().all(|&a| a > 1e-9 && a < 1e-2), "{:?}", r.allowed);
    assert!(r.structure_residual < 1e-15, "{}", r.structure_residual);
    // The same designs with simple poles keep the tight tolerance.
    let k = state_feedback(&sys, &[c(0.5, 0.0), c(0.6, 0.0)], &o).unwrap();
    let l = observer_gain(&sys, &[c(0.2, 0.0), c(0.3, 0.0)], ObserverForm::Current, &o).unwrap();
    let r = separation(&k, &l, 1e-9).unwrap();
    assert!(r.holds, "{r:?}");
    assert_eq!(r.multiplicity, vec![1; 4]);
    assert_eq!(r.allowed, vec![1e-9; 4]);
}

#[test]
fn loop_matrix_matches_a_direct_simulation_of_the_observer_equations() {
    // One step of plant + observer + u = −K x̂, written from the form equations (DESIGN.md),
    // with a nonzero D that must cancel in the innovation.
    let o = PlaceOptions::default();
    let base = random_discrete(11, 4, 2, 2);
    let d = DMatrix::from_row_slice(2, 2, &[0.3, -0.1, 0.2, 0.5]);
    let sys =
        DiscreteStateSpace::new(base.a().clone(), base.b().clone(), base.c().clone(), Some(d.clone()), 0.01)
            .unwrap();
    let model = StateSpace::Discrete(sys.clone());
    let k = state_feedback(&model, &reals(&[0.5, 0.45, 0.4, 0.35]), &o).unwrap();
    let (ad, bd, cm) = (sys.a(), sys.b(), sys.c());
    let x = DMatrix::from_column_slice(4, 1, &[0.3, -1.0, 0.7, 0.2]);
    let xh = DMatrix::from_column_slice(4, 1, &[-0.4, 0.1, 0.5, -0.9]);
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let l = observer_gain(&model, &reals(&[0.1, 0.12, 0.14, 0.16]), form, &o).unwrap();
        let m = luenberger::verify::augmented_matrix(&k, &l).unwrap();
        let u = -(&k.gain * &xh);
        let x1 = ad * &x + bd * &u;
        let xh1 = match form {
            // x̂[k+1] = Ad x̂ + Bd u + L (y − C x̂ − D u), y = C x + D u.
            ObserverForm::Predictor => {
                let y = cm * &x + &d * &u;
                ad * &xh + bd * &u + &l.gain * (y - cm * &xh - &d * &u)
            }
            // x̄ = Ad x̂ + Bd u; x̂[k+1] = x̄ + M (y[k+1] − C x̄ − D u[k+1]) with u[k+1] = −K x̂[k+1]:
            // the D terms cancel, so x̂[k+1] = x̄ + M C (x[k+1] − x̄).
            ObserverForm::Current => {
                let xbar = ad * &xh + bd * &u;
                &xbar + &l.gain * (cm * &x1 - cm * &xbar)
            }
        };
        let mut z = DMatrix::zeros(8, 1);
        z.view_mut((0, 0), (4, 1)).copy_from(&x);
        z.view_mut((4, 0), (4, 1)).copy_from(&xh);
        let z1 = &m * z;
        assert!((z1.view((0, 0), (4, 1)) - &x1).norm() < 1e-12, "{form:?}");
        assert!((z1.view((4, 0), (4, 1)) - &xh1).norm() < 1e-12, "{form:?}");
        let r = separation(&k, &l, 1e-9).unwrap();
        assert!(r.holds, "{form:?}: {r:?}");
    }
}
