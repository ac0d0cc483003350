//! Reference cases from public test suites (see `reference-cases.md` in the shared folder beside the checkout for the data and
//! sources): scipy `place_poles` (T1), python-control `place_varga` (T3.3), ControlSystems.jl
//! `place` (T4.1–T4.4), SLICOT SB01BD/SB01DD/SB01MD (T6.1–T6.3), issue/doc cases (T7.1–T7.5).
//! Poles are checked on eigenvalues at the source's tolerance (scipy: rtol = atol = 1e-8) or, for
//! poles repeated beyond rank(B), on the characteristic polynomial / nilpotency. MIMO gains are
//! never compared entry by entry; SISO gains are unique and are.
mod common;

use common::*;
use luenberger::design::PartialPlacement;
use luenberger::TimeDomain;
use luenberger::{
    observer_gain, place, Complex, ContinuousStateSpace, DMatrix, ObserverForm, PlaceOptions,
    PlacementMethod, StateSpace,
};
use luenberger::{PlacementStatus, PlacementWarning};

fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
    DMatrix::from_row_slice(r, c, v)
}

fn knv_a() -> DMatrix<f64> {
    m(
        4,
        4,
        &[
            1.380, -0.2077, 6.715, -5.676, -0.5814, -4.290, 0.0, 0.6750, 1.067, 4.273, -6.654, 5.893, 0.0480,
            4.273, 1.343, -2.104,
        ],
    )
}

fn knv_b() -> DMatrix<f64> {
    m(4, 2, &[0.0, 5.679, 1.136, 1.136, 0.0, 0.0, -3.146, 0.0])
}

fn check(a: &DMatrix<f64>, b: &DMatrix<f64>, p: &[Complex<f64>], opts: &PlaceOptions) -> DMatrix<f64> {
    let (k, rep) = place(a, b, p, opts).unwrap();
    assert_poles(&(a - b * &k), p, 1e-8, 1e-8);
    assert!(rep.max_relative_pole_error <= 1e-8, "{rep:?}");
    k
}

fn robust() -> PlaceOptions {
    PlaceOptions::with_method(PlacementMethod::Robust)
}

fn schur() -> PlaceOptions {
    PlaceOptions::with_method(PlacementMethod::Schur)
}

/// Coefficients of det(sI − M) close to those of Π(s − p), relative to the coefficient scale.
fn assert_char_poly(mat: &DMatrix<f64>, roots: &[Complex<f64>], rtol: f64) {
    let got = char_poly(mat);
    let want = poly_from_roots(roots);
    let scale = want.iter().fold(1.0_f64, |s, c| s.max(c.abs()));
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() <= rtol * scale, "char poly {got:?} vs {want:?}");
    }
}

// ---- T1 scipy place_poles ----

#[test]
fn t1_1_knv_example_real_poles_robust_and_auto() {
    let p = reals(&[-0.2, -0.5, -5.0566, -8.6659]);
    check(&knv_a(), &knv_b(), &p, &robust());
    let (_, rep) = place(&knv_a(), &knv_b(), &p, &PlaceOptions::default()).unwrap();
    assert_eq!(rep.method, PlacementMethod::Robust);
    // scipy YT on the same data: |det X| = 0.66013 (unit columns), i.e. a well-conditioned X.
    assert!(rep.eigenvector_condition < 3.0, "{}", rep.eigenvector_condition);
}

#[test]
fn t1_1_repeated_poles_at_multiplicity_rank_b() {
    let p = reals(&[2.0, 2.0, 3.0, 3.0]);
    check(&knv_a(), &knv_b(), &p, &robust());
}

#[test]
fn t1_1_python_control_complex_variant_and_observer_dual() {
    let p = vec![c(-0.5, 1.0), c(-0.5, -1.0), c(-5.0566, 0.0), c(-8.6659, 0.0)];
    check(&knv_a(), &knv_b(), &p, &PlaceOptions::default());
    // Observer on (A, C = Bᵀ): eig(A − L C) = P.
    let a = knv_a();
    let cmat = knv_b().transpose();
    let sys = ContinuousStateSpace::new(a.clone(), DMatrix::zeros(4, 1), cmat.clone(), None).unwrap();
    let obs =
        observer_gain(&StateSpace::Continuous(sys), &p, ObserverForm::Predictor, &PlaceOptions::default())
            .unwrap();
    assert_poles(&(&a - &obs.gain * &cmat), &p, 1e-8, 1e-8);
}

#[test]
fn t1_1_triple_pole_is_refused_by_robust_but_placed_by_auto() {
    let p = reals(&[-0.5, -0.5, -0.5, -8.6659]);
    let err = place(&knv_a(), &knv_b(), &p, &robust()).unwrap_err();
    assert!(matches!(err, luenberger::Error::PoleMultiplicity { multiplicity: 3, inputs: 2, .. }), "{err}");
    let (k, rep) = place(&knv_a(), &knv_b(), &p, &PlaceOptions::default()).unwrap();
    assert_eq!(rep.method, PlacementMethod::Schur);
    assert_char_poly(&(knv_a() - knv_b() * k), &p, 1e-10);
}

#[test]
fn t1_2_linearized_car() {
    let a = m(4, 4, &[0.0, 7.0, 0.0, 0.0, 0.0, 0.0, 0.0, 7.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let b = m(4, 2, &[0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    check(&a, &b, &[c(-3.0, 0.0), c(-1.0, 0.0), c(-2.0, -1.0), c(-2.0, 1.0)], &robust());
    let mut o = robust();
    o.max_iterations = 1000;
    check(&a, &b, &[c(0.0, -1e-6), c(0.0, 1e-6), c(-10.0, 0.0), c(10.0, 0.0)], &o);
}

fn mc_a() -> DMatrix<f64> {
    m(
        6,
        6,
        &[
            -2148.0, -2902.0, -2267.0, -598.0, -1722.0, -1829.0, -165.0, -283.0, -2546.0, -167.0, -754.0,
            -2285.0, -543.0, -1700.0, -584.0, -2978.0, -925.0, -1300.0, -1583.0, -984.0, -386.0, -2650.0,
            -764.0, -897.0, -517.0, -1598.0, 2.0, -1709.0, -291.0, -338.0, -153.0, -1804.0, -1106.0, -1168.0,
            -867.0, -2297.0,
        ],
    )
}

fn mc_b() -> DMatrix<f64> {
    m(
        6,
        5,
        &[
            -108.0, -374.0, -524.0, -1285.0, -1232.0, -161.0, -1204.0, -672.0, -637.0, -15.0, -483.0, -23.0,
            -931.0, -780.0, -1245.0, -1129.0, -1290.0, -1502.0, -952.0, -1374.0, -62.0, -964.0, -930.0,
            -939.0, -792.0, -756.0, -1437.0, -491.0, -1543.0, -686.0,
        ],
    )
}

#[test]
fn t1_3_monte_carlo_6x6_unstable_poles() {
    let p = [c(-25.0, -29.0), c(-25.0, 29.0), c(31.0, -42.0), c(31.0, 42.0), c(33.0, -41.0), c(33.0, 41.0)];
    check(&mc_a(), &mc_b(), &p, &robust());
}

#[test]
fn t1_4_eleven_by_eleven_and_ten_by_ten() {
    let mut big_a = DMatrix::from_element(11, 11, 1.0) - DMatrix::<f64>::identity(11, 11);
    // ones(11,10) − diag([1]*10, 1)[:, 1:]: zero at (i, i) for i < 10.
    let mut big_b = DMatrix::from_fn(11, 10, |i, j| if i == j { 0.0 } else { 1.0 });
    big_a.view_mut((0, 0), (6, 6)).copy_from(&mc_a());
    big_b.view_mut((0, 0), (6, 5)).copy_from(&mc_b());
    let p = [
        c(-10.0, 0.0),
        c(-20.0, 0.0),
        c(-30.0, 0.0),
        c(40.0, 0.0),
        c(50.0, 0.0),
        c(60.0, 0.0),
        c(70.0, 0.0),
        c(-20.0, -5.0),
        c(-20.0, 5.0),
        c(5.0, 3.0),
        c(5.0, -3.0),
    ];
    check(&big_a, &big_b, &p, &robust());
    let a10 = big_a.view((0, 0), (10, 10)).into_owned();
    let b10 = big_b.view((0, 0), (10, 9)).into_owned();
    let p10: Vec<Complex<f64>> = (1..=10).map(|i| c(-10.0 * i as f64, 0.0)).collect();
    check(&a10, &b10, &p10, &robust());
    let mut pc = Vec::new();
    for i in 1..=5 {
        let x = -10.0 * i as f64;
        pc.push(c(x, -x));
        pc.push(c(x, x));
    }
    check(&a10, &b10, &pc, &robust());
}

#[test]
fn t1_5_five_by_five() {
    let a = m(
        5,
        5,
        &[
            0.,
            7.,
            0.,
            0.,
            0.,
            0.,
            0.,
            7. / 3.,
            0.,
            0.,
            0.,
            0.,
            0.,
            0.,
            0.,
            0.,
            0.,
            0.,
            5.,
            0.,
            0.,
            0.,
            0.,
            0.,
            9.,
        ],
    );
    let b = m(5, 2, &[0., 0., 0., 0., 1., 0., 0., 1., 2., 3.]);
    check(&a, &b, &[c(-2.0, 0.0), c(-3.0, 0.0), c(-4.0, 0.0), c(-1.0, 1.0), c(-1.0, -1.0)], &robust());
    // scipy only calls this one; we place it to the same tolerance.
    check(&a, &b, &[c(-2.0, 0.0), c(-3.0, 1.0), c(-3.0, -1.0), c(-1.0, 1.0), c(-1.0, -1.0)], &robust());
}

#[test]
fn t1_6_tricky_b_square_and_single_column() {
    let b =
        m(4, 4, &[0.0, 5.679, 1.136, 1.136, 0.0, 0.0, -3.146, 0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
    let (_, rep) = place(&knv_a(), &b, &reals(&[-0.2, -0.5, -5.0566, -8.6659]), &robust()).unwrap();
    // Square full-rank B: any X works, X = I, no iteration (scipy: rtol and nb_iter NaN).
    assert_eq!(rep.iterations, 0);
    assert!((rep.eigenvector_condition - 1.0).abs() < 1e-12);
    check(&knv_a(), &b, &reals(&[-0.2, -0.5, -5.0566, -8.6659]), &robust());
    let p = [c(-2.0, 1.0), c(-2.0, -1.0), c(-3.0, 0.0), c(-2.0, 0.0)];
    check(&knv_a(), &b, &p, &robust());
    // Single column: the eigenvectors are determined, no iteration (scipy: nb_iter == 0).
    let b1 = b.columns(0, 1).into_owned();
    let (_, rep) = place(&knv_a(), &b1, &p, &robust()).unwrap();
    assert_eq!(rep.iterations, 0);
    check(&knv_a(), &b1, &p, &robust());
}

#[test]
fn t1_7_convergence_bound_is_reported_not_an_error() {
    let a = m(4, 4, &[0.0, 7.0, 0.0, 0.0, 0.0, 0.0, 0.0, 7.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let b = m(4, 2, &[0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    let mut o = robust();
    // Three sweeps: too few for either stopping test (the κ stall test needs 4 stale sweeps).
    o.relative_tolerance = 1e-16;
    o.max_iterations = 3;
    let (k, rep) = place(&a, &b, &reals(&[-1.0, -2.0, -3.0, -4.0]), &o).unwrap();
    assert_eq!(rep.iterations, 3);
    assert!(
        rep.warnings.iter().any(|w| matches!(w, PlacementWarning::IterationLimit { sweeps: 3, .. })),
        "{:?}",
        rep.warnings
    );
    assert_eq!(rep.status.kind(), "iteration_limit");
    assert!(rep.warnings.iter().any(|w| w.to_string().contains("not converged within 3")));
    assert_poles(&(&a - &b * &k), &reals(&[-1.0, -2.0, -3.0, -4.0]), 1e-8, 1e-8);
}

// ---- T3.3 python-control place_varga (SB01BD) ----

#[test]
fn t3_3_place_varga_cases() {
    let a = m(2, 2, &[1.0, -2.0, 3.0, -4.0]);
    let b = m(2, 1, &[5.0, 7.0]);
    let p = reals(&[-2.0, -2.0]);
    let (k, rep) = place(&a, &b, &p, &PlaceOptions::default()).unwrap();
    assert_eq!(rep.method, PlacementMethod::Schur);
    assert_char_poly(&(&a - &b * &k), &p, 1e-12);
    // Regression #177.
    let a = m(2, 2, &[0.0, 1.0, 100.0, 0.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    check(&a, &b, &[c(-20.0, 10.0), c(-20.0, -10.0)], &schur());
    check(&a, &b, &[c(-20.0, 10.0), c(-20.0, -10.0)], &PlaceOptions::default());
}

#[test]
fn t3_3_partial_placement_continuous_and_discrete() {
    let a = m(2, 2, &[1.0, -2.0, 3.0, -4.0]); // eig −1, −2
    let b = m(2, 1, &[5.0, 7.0]);
    let mut o = schur();
    o.partial = Some(PartialPlacement { domain: TimeDomain::Continuous, alpha: -1.5 });
    let (k, rep) = place(&a, &b, &reals(&[-3.0]), &o).unwrap();
    assert_poles(&(&a - &b * &k), &reals(&[-2.0, -3.0]), 1e-8, 1e-8);
    assert!(rep.warnings.iter().any(|w| matches!(w, PlacementWarning::PartialPlacement { .. })));
    assert!(rep.warnings.iter().any(|w| w.to_string().contains("left untouched")));
    // Discrete: eig {1, 0.5}.
    let a = m(2, 2, &[1.0, 0.0, 0.0, 0.5]);
    let (k, _) = place(&a, &b, &reals(&[0.5, 0.5]), &schur()).unwrap();
    assert_char_poly(&(&a - &b * &k), &reals(&[0.5, 0.5]), 1e-12);
    // SB01BD is given [0.2, 0.6] and uses 0.6 for the one eigenvalue outside |λ| < 0.51; our API
    // takes exactly the poles to place.
    let mut o = schur();
    o.partial = Some(PartialPlacement { domain: TimeDomain::Discrete, alpha: 0.51 });
    let (k, _) = place(&a, &b, &reals(&[0.6]), &o).unwrap();
    assert_poles(&(&a - &b * &k), &reals(&[0.5, 0.6]), 1e-8, 1e-8);
    assert!(matches!(
        place(&a, &b, &reals(&[0.2, 0.6]), &o),
        Err(luenberger::Error::PoleCount { expected: 1, actual: 2 })
    ));
}

// ---- T4 ControlSystems.jl ----

fn obs_gain(a: &DMatrix<f64>, cm: &DMatrix<f64>, p: &[Complex<f64>]) -> DMatrix<f64> {
    let sys = ContinuousStateSpace::new(a.clone(), DMatrix::zeros(a.nrows(), 1), cm.clone(), None).unwrap();
    observer_gain(&StateSpace::Continuous(sys), p, ObserverForm::Predictor, &PlaceOptions::default())
        .unwrap()
        .gain
}

fn assert_gain(k: &DMatrix<f64>, want: &[f64], tol: f64) {
    let got: Vec<f64> = k.iter().copied().collect();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= tol * w.abs().max(1.0), "{got:?} vs {want:?}");
    }
}

#[test]
fn t4_1_exact_siso_placements() {
    let (k, _) =
        place(&m(1, 1, &[-4.0]), &m(1, 1, &[2.0]), &reals(&[-10.0]), &PlaceOptions::default()).unwrap();
    assert_gain(&k, &[3.0], 1e-12);
    assert_gain(&obs_gain(&m(1, 1, &[-4.0]), &m(1, 1, &[3.0]), &reals(&[-10.0])), &[2.0], 1e-12);
    let a = m(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    let cm = m(1, 2, &[1.0, 0.0]);
    let (k, _) = place(&a, &b, &reals(&[-1.0, -1.0]), &PlaceOptions::default()).unwrap();
    assert_gain(&k, &[1.0, 2.0], 1e-10);
    assert_gain(&obs_gain(&a, &cm, &reals(&[-2.0, -2.0])), &[4.0, 4.0], 1e-10);
    let (k, _) = place(&a, &b, &[c(-2.0, 1.0), c(-2.0, -1.0)], &PlaceOptions::default()).unwrap();
    assert_gain(&k, &[5.0, 4.0], 1e-10);
    assert_gain(&obs_gain(&a, &cm, &[c(-4.0, 2.0), c(-4.0, -2.0)]), &[8.0, 20.0], 1e-10);
    let a = m(3, 3, &[-2.0, 1.0, 1.0, 1.0, -3.0, 1.0, 1.0, 1.0, -4.0]);
    let b = m(3, 1, &[1.0, 0.0, 2.0]);
    let cm = m(1, 3, &[1.0, 1.0, 0.0]);
    let (k, _) =
        place(&a, &b, &[c(-2.0, 2.0), c(-2.0, -2.0), c(-4.0, 0.0)], &PlaceOptions::default()).unwrap();
    // K is a row: iter() walks it column-major, i.e. in order.
    assert_gain(&k, &[-2.6, 5.2, 0.8], 1e-10);
    assert_gain(&obs_gain(&a, &cm, &[c(-2.0, 3.0), c(-2.0, -3.0), c(-4.0, 0.0)]), &[11.0, -12.0, 1.0], 1e-10);
}

#[test]
fn t4_1_ackermann_property_on_seeded_systems() {
    let mut rng = SplitMix64::new(91);
    for p in [reals(&[3.0, 2.0, 1.0]), vec![c(-1.0, 1.0), c(-1.0, -1.0), c(-1.0, 0.0)]] {
        let a = DMatrix::from_fn(3, 3, |_, _| rng.range(-1.0, 1.0));
        let b = DMatrix::from_fn(3, 1, |_, _| rng.range(-1.0, 1.0));
        let (ka, _) = place(&a, &b, &p, &PlaceOptions::with_method(PlacementMethod::Ackermann)).unwrap();
        assert_poles(&(&a - &b * &ka), &p, 1e-8, 1e-8);
        // SISO gains are unique: Ackermann, Robust and Schur agree.
        let (kr, _) = place(&a, &b, &p, &robust()).unwrap();
        let (ks, _) = place(&a, &b, &p, &schur()).unwrap();
        assert!((&ka - &kr).norm() <= 1e-8 * ka.norm().max(1.0));
        assert!((&ka - &ks).norm() <= 1e-8 * ka.norm().max(1.0));
    }
}

#[test]
fn t4_2_mimo_paper_example() {
    let a = m(
        5,
        5,
        &[
            -0.1094, 0.0628, 0.0, 0.0, 0.0, 1.306, -2.132, 0.9807, 0.0, 0.0, 0.0, 1.595, -3.149, 1.547, 0.0,
            0.0, 0.0355, 2.632, -4.257, 1.855, 0.0, 0.00227, 0.0, 0.1636, -0.1625,
        ],
    );
    let b = m(5, 2, &[0.0, 0.0, 0.0638, 0.0, 0.0838, -0.1396, 0.1004, -0.206, 0.0063, -0.0128]);
    let p = [c(-0.2, 0.0), c(-0.5, 0.0), c(-1.0, 0.0), c(-1.0, 1.0), c(-1.0, -1.0)];
    check(&a, &b, &p, &PlaceOptions::default());
    let (_, rep) = place(&a, &b, &p, &PlaceOptions::default()).unwrap();
    // ControlSystems.jl prints cond(X) ≈ 39.4; scipy YT (defaults) gives 39.823 with unit
    // columns, and 39.854 when iterated to convergence (rtol 1e-10): maximal |det X| is not
    // exactly minimal κ. We return the better (by κ₂) of the last iterate and the iterate of
    // least κ_F seen on the way.
    assert!(rep.eigenvector_condition <= 39.823 * 1.001, "kappa {}", rep.eigenvector_condition);
}

#[test]
fn t4_3_rank_deficient_b() {
    let a = m(2, 2, &[0.0, 1.0, -4.0, -1.2]);
    let b = m(2, 2, &[0.0, 0.0, 4.0, 4.0]);
    let p = reals(&[-2.0, -2.0]);
    let (k, rep) = place(&a, &b, &p, &PlaceOptions::default()).unwrap();
    assert_eq!(rep.method, PlacementMethod::Schur);
    assert_char_poly(&(&a - &b * &k), &p, 1e-12);
    // B = u vᵀ with 10 columns (fixed numbers in place of Julia's randn).
    let u = [0.7, -1.3];
    let v = [0.2, -0.5, 1.1, 0.3, -0.9, 0.4, 1.7, -0.2, 0.6, -1.0];
    let b = DMatrix::from_fn(2, 10, |i, j| u[i] * v[j]);
    let (k, _) = place(&a, &b, &p, &PlaceOptions::default()).unwrap();
    assert_char_poly(&(&a - &b * &k), &p, 1e-12);
    let p2 = reals(&[-2.0, -3.0]);
    check(&a, &b, &p2, &PlaceOptions::default());
}

/// ZOH by the block exponential exp([[A, B], [0, 0]] Ts).
fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, ts: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let k = b.ncols();
    let mut blk = DMatrix::zeros(n + k, n + k);
    blk.view_mut((0, 0), (n, n)).copy_from(&(a * ts));
    blk.view_mut((0, n), (n, k)).copy_from(&(b * ts));
    let e = blk.exp();
    (e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, k)).into_owned())
}

#[test]
fn t4_4_deadbeat() {
    let (ad, bd) = zoh(&m(2, 2, &[0.0, 1.0, 0.0, 0.0]), &DMatrix::identity(2, 2), 0.1);
    let p = reals(&[0.0, 0.0]);
    let (k, _) = place(&ad, &bd, &p, &PlaceOptions::default()).unwrap();
    let acl = &ad - &bd * &k;
    assert!((&acl * &acl).norm() <= 1e-12, "{acl}");
    // Observer with C = I, both forms: error matrix nilpotent.
    let sys =
        luenberger::DiscreteStateSpace::new(ad.clone(), bd, DMatrix::identity(2, 2), None, 0.1).unwrap();
    for form in [ObserverForm::Predictor, ObserverForm::Current] {
        let o =
            luenberger::deadbeat_observer(&StateSpace::Discrete(sys.clone()), form, &PlaceOptions::default())
                .unwrap();
        let e = luenberger::design::error_dynamics(&o);
        assert!((&e * &e).norm() <= 1e-12, "{form:?}: {e}");
    }
}

// ---- T6 SLICOT ----

#[test]
fn t6_1_sb01bd_partial_placement() {
    let a = m(4, 4, &[-6.8, 0.0, -207.0, 0.0, 1.0, 0.0, 0.0, 0.0, 43.2, 0.0, 0.0, -4.2, 0.0, 0.0, 1.0, 0.0]);
    let b = m(4, 2, &[5.64, 0.0, 0.0, 0.0, 0.0, 1.18, 0.0, 0.0]);
    let mut o = schur();
    o.partial = Some(PartialPlacement { domain: TimeDomain::Continuous, alpha: -0.4 });
    let p = [c(-0.5, 0.15), c(-0.5, -0.15)];
    let (k, rep) = place(&a, &b, &p, &o).unwrap();
    assert!(rep.max_relative_pole_error <= 1e-8);
    let open: Vec<Complex<f64>> =
        luenberger::analysis::eigenvalues(&a).unwrap().into_iter().filter(|l| l.re < -0.4).collect();
    assert_eq!(open.len(), 2);
    let mut all = p.to_vec();
    all.extend(open.iter().copied());
    assert_poles(&(&a - &b * &k), &all, 1e-8, 1e-8);
    // SLICOT prints −3.3984 ± 94.5253j for the kept pair.
    assert!((open[0].re + 3.3984).abs() < 5e-5 && (open[0].im.abs() - 94.5253).abs() < 5e-5);
    // Sign convention: SB01BD's F (A + B F) is −K. Their F places the same poles to 4 digits.
    let f = m(4, 2, &[-0.0876, -0.0233, -4.2138, 18.2483, 0.0837, -0.4259, -18.1412, -4.8120]).transpose();
    let mut all4 = p.to_vec();
    all4.extend(open);
    assert_poles(&(&a + &b * &f), &all4, 1e-3, 1e-3);
}

#[test]
fn t6_2_sb01dd_fourfold_pole_with_two_inputs() {
    let a = m(4, 4, &[-1.0, 0.0, 2.0, -3.0, 1.0, -4.0, 3.0, -1.0, 0.0, 2.0, 4.0, -5.0, 0.0, 0.0, -1.0, -2.0]);
    let b = m(4, 2, &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    let p = reals(&[-1.0; 4]);
    let (k, rep) = place(&a, &b, &p, &PlaceOptions::default()).unwrap();
    assert_eq!(rep.method, PlacementMethod::Schur);
    let acl = &a - &b * &k;
    assert_char_poly(&acl, &p, 1e-10);
    // Nilpotency of (A − B K + I): its 4th power vanishes relative to its norm.
    let e = &acl + DMatrix::<f64>::identity(4, 4);
    let e4 = &e * &e * &e * &e;
    assert!(e4.norm() <= 1e-9 * e.norm().powi(4).max(1.0), "{e4}");
    // SLICOT's 4-decimal G: char poly [1, 4, 5.9988, 3.9943, 1.0129] — off by the rounding.
    let g = m(2, 4, &[-5.2339, 3.1725, -15.7885, 21.7043, -1.6022, 0.8504, -5.1914, 6.2339]);
    let cp = char_poly(&(&a - &b * &g));
    assert!((cp[2] - 5.9988).abs() < 1e-3 && (cp[4] - 1.0129).abs() < 1e-3, "{cp:?}");
}

#[test]
fn t6_3_sb01md_siso_gain_equals_ackermann() {
    let a = m(4, 4, &[-1.0, 0.0, 2.0, -3.0, 1.0, -4.0, 3.0, -1.0, 0.0, 2.0, 4.0, -5.0, 0.0, 0.0, -1.0, -2.0]);
    let b = m(4, 1, &[1.0, 0.0, 0.0, 0.0]);
    let p = reals(&[-1.0; 4]);
    for method in [PlacementMethod::Auto, PlacementMethod::Schur, PlacementMethod::Ackermann] {
        let (k, _) = place(&a, &b, &p, &PlaceOptions::with_method(method)).unwrap();
        assert_gain(&k, &[1.0, 29.0, 93.0, -76.0], 1e-9);
    }
}

// ---- T7 issue- and doc-derived ----

#[test]
fn t7_1_observer_with_identity_output() {
    let a = m(
        4,
        4,
        &[
            0.0,
            0.0,
            0.0,
            1.0,
            -42.7207306947135,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            0.0,
            47.0334901743703,
            0.0,
            0.0,
            0.0,
        ],
    );
    let cm = DMatrix::<f64>::identity(4, 4);
    for p in [reals(&[-31.0, -21.0, -20.0, -30.0]), reals(&[-1.0, -0.5, -0.4, -1.5])] {
        let l = obs_gain(&a, &cm, &p);
        let e = &a - &l * &cm;
        assert_poles(&e, &p, 1e-8, 1e-8);
        // C square and invertible: our L makes A − L C diagonal, as MATLAB's answer does.
        let off: f64 = (0..4)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .filter(|(i, j)| i != j)
            .map(|(i, j)| e[(i, j)].abs())
            .sum();
        assert!(off < 1e-12, "{e}");
    }
}

#[test]
fn t7_2_mimo_observer_two_outputs() {
    let a = m(3, 3, &[0.0, 1.0, 0.0, 0.0, -1.0, 1.0, 0.0, 0.0, -20.0]);
    let cm = m(2, 3, &[1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let p = reals(&[-40.0, -40.1, -39.0]);
    let l = obs_gain(&a, &cm, &p);
    assert_poles(&(&a - &l * &cm), &p, 1e-8, 1e-8);
}

#[test]
fn t7_3_ill_conditioned_placement_is_flagged() {
    let a = m(
        6,
        6,
        &[
            -955.275266792,
            -5410.04705776,
            -7987.4250008,
            -5152.35629815,
            -6846.78007198,
            -7512.40629899,
            -7926.1586565,
            -2960.04334009,
            -7169.74557461,
            -1465.29734122,
            -3024.57243469,
            -5083.60842099,
            -7097.39193072,
            -270.553897284,
            -1915.47501822,
            -3292.10770714,
            -5312.86824842,
            -314.773982308,
            -5552.02404626,
            -6004.52832108,
            -5881.23925895,
            -7321.50585424,
            -3808.26486381,
            -7373.80551771,
            -7863.02912133,
            -5367.7205168,
            -602.016828725,
            -7300.86506354,
            -6408.68969684,
            -4847.58006348,
            -402.239329156,
            -4361.68357818,
            -7030.03579042,
            -1121.33721175,
            -1310.78202635,
            -1658.0548515,
        ],
    );
    let b = m(
        6,
        2,
        &[
            -586.480052403,
            -406.24290124,
            -3825.18876717,
            -1356.97384825,
            -712.532109668,
            -1529.92451301,
            -261.707431586,
            -3824.69863841,
            -1783.99306556,
            -626.761600233,
            -3686.13572139,
            -3594.56279513,
        ],
    );
    let p = reals(&[-37.0, -35.0, -31.0, -22.0, 10.0, 38.0]);
    let (_, rep) = place(&a, &b, &p, &PlaceOptions::default()).unwrap();
    println!(
        "T7.3: kappa {:e}, pole error {:e}, warnings {:?}",
        rep.eigenvector_condition, rep.max_relative_pole_error, rep.warnings
    );
    // The report must say this is fragile (scipy 1.17 misses poles by 3.6e-4 here).
    assert!(!rep.warnings.is_empty());
    assert!(rep.eigenvector_condition > 1e8 || rep.max_relative_pole_error > 1e-8);
}

#[test]
fn t7_4_maglev_ackermann() {
    let a = m(2, 2, &[0.0, 1.0, 20.6, 0.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    let p = [c(-1.8, 2.4), c(-1.8, -2.4)];
    for method in [PlacementMethod::Ackermann, PlacementMethod::Auto] {
        let (k, _) = place(&a, &b, &p, &PlaceOptions::with_method(method)).unwrap();
        assert_gain(&k, &[29.6, 3.6], 1e-12);
    }
}

#[test]
fn t7_5_discrete_double_integrator() {
    let (ad, bd) = zoh(&m(2, 2, &[0.0, 1.0, 0.0, 0.0]), &m(2, 1, &[0.0, 1.0]), 1.0);
    assert!((&ad - m(2, 2, &[1.0, 1.0, 0.0, 1.0])).norm() < 1e-14);
    assert!((&bd - m(2, 1, &[0.5, 1.0])).norm() < 1e-14);
    let (k, _) = place(&ad, &bd, &[c(0.78, 0.18), c(0.78, -0.18)], &PlaceOptions::default()).unwrap();
    // MATLAB: K = [0.0808, 0.3996] (exact for these poles); the R package's sign-flipped answer is wrong.
    assert_gain(&k, &[0.0808, 0.3996], 1e-12);
}

// ---- Repeated poles: the error of a cluster is measured on its polynomial ----

#[test]
fn repeated_poles_report_the_cluster_polynomial_error() {
    // Double integrator, one input, [-2, -2]: the closed loop is a 2x2 Jordan block, whose
    // computed eigenvalues are off by ~sqrt(eps); the cluster polynomial (z + 2)^2 is exact.
    let a = m(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = m(2, 1, &[0.0, 1.0]);
    let p = reals(&[-2.0, -2.0]);
    let (k, rep) = place(&a, &b, &p, &PlaceOptions::default()).unwrap();
    assert!((k[(0, 0)] - 4.0).abs() < 1e-12 && (k[(0, 1)] - 4.0).abs() < 1e-12, "{k}");
    assert!(rep.max_relative_pole_error < 1e-14, "{}", rep.max_relative_pole_error);
    assert!(
        !rep.warnings.iter().any(|w| matches!(w, PlacementWarning::PoleError { .. })),
        "{:?}",
        rep.warnings
    );
    // The defective closed loop is still named, with what it means.
    assert!(
        rep.warnings
            .iter()
            .any(|w| matches!(w, PlacementWarning::Defective { multiplicity: 2, rank: 1, .. })),
        "{:?}",
        rep.warnings
    );
    assert!(matches!(rep.status, PlacementStatus::Defective { .. }), "{:?}", rep.status);
    assert!(rep.warnings.iter().any(|w| w.to_string().contains("Jordan block")));
    // A triple pole on a triple integrator (z + 1)^3.
    let a3 = m(3, 3, &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    let b3 = m(3, 1, &[0.0, 0.0, 1.0]);
    let (_, rep) = place(&a3, &b3, &reals(&[-1.0, -1.0, -1.0]), &PlaceOptions::default()).unwrap();
    assert!(rep.max_relative_pole_error < 1e-13, "{}", rep.max_relative_pole_error);
}
