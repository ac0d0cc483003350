//! Issue 15's reproducers (hostile input): every one returns a finite answer or a typed error,
//! never a panic, an abort or a hang.

use luenberger::analysis::{
    controllability, ctrb, observability, obsv, AnalysisOptions, MAX_ANALYSIS_STATES, MAX_KALMAN_ENTRIES,
};
use luenberger::AnalysisWarning;
use luenberger::TimeDomain;
use luenberger::{
    faster_poles, observer_gain, place, Complex, ContinuousStateSpace, DMatrix, DiscreteStateSpace, Error,
    ObserverForm, PlaceOptions, StateSpace,
};
use nalgebra::dmatrix;

fn sys(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>) -> ContinuousStateSpace {
    ContinuousStateSpace::new(a, b, c, None).unwrap()
}

fn real(p: &[f64]) -> Vec<Complex<f64>> {
    p.iter().map(|&x| Complex::new(x, 0.0)).collect()
}

/// `Ok` results must be finite; errors must be one of the typed "out of range" answers.
fn finite_or_typed<T>(what: &str, r: luenberger::Result<T>, finite: impl Fn(&T) -> bool) {
    match r {
        Ok(v) => assert!(finite(&v), "{what}: Ok with non-finite content"),
        Err(e) => {
            // Whatever variant, it must print a message (no panic path) and not blame "A" for an
            // overflow that happened inside.
            let msg = e.to_string();
            assert!(!msg.is_empty(), "{what}");
            assert!(!matches!(e, Error::NonFinite { .. }), "{what}: input was finite, got {msg}");
        }
    }
}

#[test]
fn svd_on_entries_near_1e155_does_not_panic() {
    // controllability([[0, 1e155], [0, 0]], [0, 1e155])
    let s = sys(dmatrix![0.0, 1e155; 0.0, 0.0], dmatrix![0.0; 1e155], dmatrix![1.0, 0.0]);
    let r = controllability(&s, &AnalysisOptions::default()).unwrap();
    // x2 is driven, x1 through A: controllable, whatever the scale.
    assert!(r.holds, "{r:?}");
    assert!(r.matrix_rank.singular_values.iter().all(|x| x.is_finite()));
    // place, observer_gain and observability on 1e155·ones((2, 2)).
    let big = DMatrix::from_element(2, 2, 1e155);
    let poles = real(&[-1.0, -2.0]);
    finite_or_typed("place", place(&big, &big, &poles, &PlaceOptions::default()), |(k, rep)| {
        k.iter().all(|x| x.is_finite()) && rep.achieved.iter().all(|z| z.re.is_finite())
    });
    let m = StateSpace::Continuous(sys(big.clone(), big.clone(), big.clone()));
    finite_or_typed(
        "observer_gain",
        observer_gain(&m, &poles, ObserverForm::Predictor, &PlaceOptions::default()),
        |d| d.gain.iter().all(|x| x.is_finite()),
    );
    finite_or_typed("observability", observability(&m, &AnalysisOptions::default()), |r| {
        r.modes.iter().all(|m| m.sigma_min.is_finite())
    });
}

#[test]
fn overflowing_kalman_matrices_do_not_hang() {
    // observability(diag([1e200, 2e200, 3e200]), ones((1, 3))): A² overflows.
    let a = DMatrix::from_diagonal(&nalgebra::dvector![1e200, 2e200, 3e200]);
    let s = sys(a, DMatrix::from_element(3, 1, 1.0), DMatrix::from_element(1, 3, 1.0));
    let r = observability(&s, &AnalysisOptions::default()).unwrap();
    assert!(r.kalman_time_scale > 1.0, "{r:?}");
    assert!(r.matrix_rank.singular_values.iter().all(|x| x.is_finite()));
    // Distinct eigenvalues, every state seen: observable. The (time-scaled) Kalman matrix has full
    // rank and the staircase, deciding on A and C scaled to unit size, agrees. PBH compares C
    // (entries 1) with λI − A (entries 1e200) and calls every mode unobservable at working
    // precision: the report says why the tests disagree instead of choosing silently.
    assert_eq!(r.matrix_rank.rank, 3);
    assert!(r.holds && r.staircase_order == 3, "{r:?}");
    assert!(
        r.warnings.iter().any(|w| matches!(w, AnalysisWarning::KalmanOverflow { .. })),
        "{:?}",
        r.warnings
    );
    assert!(
        r.warnings
            .iter()
            .any(|w| matches!(w, AnalysisWarning::PbhDisagreement { output_scale: Some(_), .. })
                && w.to_string().contains("units of the output")),
        "{:?}",
        r.warnings
    );
    assert!(
        !r.warnings.iter().any(|w| matches!(w, AnalysisWarning::RankDisagreement { .. })),
        "{:?}",
        r.warnings
    );
    // PBH and the staircase still disagree on the count: the staircase verdict is reported as
    // ambiguous rather than clear.
    assert_eq!(r.status, luenberger::AnalysisStatus::Ambiguous);
    assert!(r.modes.iter().all(|m| m.sigma_min.is_finite() && m.tolerance.is_finite()));
    let r = controllability(&s, &AnalysisOptions::default()).unwrap();
    assert!(r.matrix_rank.singular_values.iter().all(|x| x.is_finite()));
    // A 100-state diagonal model with modes −1 … −2000: A^99 overflows.
    let n = 100;
    let modes = nalgebra::DVector::from_fn(n, |i, _| -1.0 - 1999.0 * i as f64 / (n - 1) as f64);
    let s = sys(
        DMatrix::from_diagonal(&modes),
        DMatrix::from_element(n, 1, 1.0),
        DMatrix::from_element(1, n, 1.0),
    );
    let r = observability(&s, &AnalysisOptions::default()).unwrap();
    assert!(r.matrix_rank.singular_values.iter().all(|x| x.is_finite()));
    assert_eq!(r.states, n);
}

#[test]
fn kalman_matrices_above_the_size_limit_are_refused_before_allocating() {
    // ctrb(eye(2000), ones((2000, 1000))) would be 2000 x 2,000,000 (32 GB).
    let a = DMatrix::<f64>::identity(2000, 2000);
    let b = DMatrix::from_element(2000, 1000, 1.0);
    match ctrb(&a, &b).unwrap_err() {
        Error::TooLarge { size, limit, .. } => {
            assert_eq!(size, 2000 * 2000 * 1000);
            assert_eq!(limit, MAX_KALMAN_ENTRIES as u128);
        }
        e => panic!("expected TooLarge, got {e}"),
    }
    assert!(matches!(obsv(&a, &b.transpose()), Err(Error::TooLarge { .. })));
    // The analysis refuses models beyond its state limit instead of running for hours.
    let n = MAX_ANALYSIS_STATES + 1;
    let s = sys(DMatrix::identity(n, n), DMatrix::from_element(n, 1, 1.0), DMatrix::from_element(1, n, 1.0));
    let e = observability(&s, &AnalysisOptions::default()).unwrap_err();
    assert!(matches!(e, Error::TooLarge { unit: "states", .. }), "{e}");
}

/// A model given without `D` whose implied zero `D` dwarfs everything given (one state, 10⁵
/// inputs and 10⁵ outputs: a 10¹⁰-entry, 80 GB `D`) is refused before allocating, in both
/// domains; the Panda-sized and 1000-link models stay far inside the limit.
#[test]
fn an_implied_zero_d_far_larger_than_the_model_is_refused() {
    use luenberger::model::{IMPLIED_D_FACTOR, MIN_IMPLIED_D_LIMIT};
    let (a, b, c) = (
        DMatrix::from_element(1, 1, -1.0),
        DMatrix::from_element(1, 100_000, 1.0),
        DMatrix::from_element(100_000, 1, 1.0),
    );
    let e = ContinuousStateSpace::new(a.clone(), b.clone(), c.clone(), None).unwrap_err();
    match e {
        Error::TooLarge { size, limit, unit: "matrix entries", .. } => {
            assert_eq!(size, 10_000_000_000);
            assert_eq!(limit, MIN_IMPLIED_D_LIMIT as u128);
        }
        e => panic!("expected TooLarge, got {e}"),
    }
    assert!(matches!(DiscreteStateSpace::new(a, b, c, None, 0.01), Err(Error::TooLarge { .. })));
    // A square 2000-state model with 1000 inputs and outputs: D is 10⁶ entries, allowed.
    let limit = MIN_IMPLIED_D_LIMIT.max(IMPLIED_D_FACTOR * (2000 * 2000 + 2 * 2000 * 1000));
    assert!(1000 * 1000 <= limit);
}

#[test]
fn non_finite_results_are_errors() {
    // ctrb with entries near 1e200 overflows: an error naming the matrix, not a matrix of inf.
    let e = ctrb(&dmatrix![1e200, 0.0; 0.0, 1e200], &dmatrix![1e200; 1e200]).unwrap_err();
    assert!(matches!(e, Error::Overflow { .. }), "{e}");
    assert!(e.to_string().contains("controllability matrix"), "{e}");
    let e = obsv(&dmatrix![1e200, 0.0; 0.0, 1e200], &dmatrix![1e200, 1e200]).unwrap_err();
    assert!(e.to_string().contains("observability matrix"), "{e}");
    // faster_poles([-10], 1e308) = -1e309 = -inf.
    for domain in [TimeDomain::Continuous, TimeDomain::Discrete] {
        let e = faster_poles(&real(&[-10.0]), 1e308, domain).unwrap_err();
        assert!(matches!(e, Error::Overflow { .. }), "{domain:?}: {e}");
    }
    let e = faster_poles(&real(&[2.0]), 1100.0, TimeDomain::Discrete).unwrap_err();
    assert!(matches!(e, Error::Overflow { .. }), "{e}");
}

#[test]
fn rank_verdicts_do_not_depend_on_the_state_scaling() {
    // observability([[0, 1e16], [0, 0]], [1, 0]): x2 = 1e-16 · (velocity) is seen through A.
    let s = sys(dmatrix![0.0, 1e16; 0.0, 0.0], dmatrix![0.0; 1.0], dmatrix![1.0, 0.0]);
    let r = observability(&s, &AnalysisOptions::default()).unwrap();
    assert!(r.holds && r.weakly_holds, "{r:?}");
    assert_eq!(r.matrix_rank.rank, 2);
    assert!(r.state_scaling.is_some());
    assert!(r.warnings.iter().any(|w| matches!(w, AnalysisWarning::BadlyScaled { .. })), "{:?}", r.warnings);
    assert!(r.warnings.iter().any(|w| w.to_string().contains("badly scaled")));
    // observer_gain places [-1, -2] on the same pair.
    let d = observer_gain(
        &StateSpace::Continuous(s),
        &real(&[-1.0, -2.0]),
        ObserverForm::Predictor,
        &PlaceOptions::default(),
    )
    .unwrap();
    assert!(d.report.max_relative_pole_error < 1e-8);
    // A well-scaled pair is analysed as given.
    let s = sys(dmatrix![0.0, 1.0; 0.0, -1.0], dmatrix![0.0; 5.0], dmatrix![1.0, 0.0]);
    let r = observability(&s, &AnalysisOptions::default()).unwrap();
    assert!(r.state_scaling.is_none() && r.kalman_time_scale == 1.0);
}

#[test]
fn euler_overflow_is_the_discretization_not_a_non_finite_a() {
    // Item 12: I + A·Ts overflows although A and Ts are finite.
    let s = sys(dmatrix![1e300], dmatrix![1.0], dmatrix![1.0]);
    for method in
        [luenberger::Method::ForwardEuler, luenberger::Method::BackwardEuler, luenberger::Method::Zoh]
    {
        match luenberger::discretize(&s, 1e10, method) {
            Err(Error::Overflow { what }) => assert!(what.contains("discretization"), "{method:?}: {what}"),
            other => panic!("{method:?}: {other:?}"),
        }
    }
    let e = luenberger::discretize(&s, 1e10, luenberger::Method::ForwardEuler).unwrap_err();
    assert!(e.to_string().contains("forward Euler") && !e.to_string().contains("non-finite entry"), "{e}");
}

#[test]
fn poles_far_beyond_the_model_name_no_uncontrollable_mode() {
    // Item 12: poles [−1e160, −1] on a double integrator. The pair is controllable; whatever the
    // outcome, no message may name an uncontrollable mode.
    let a = dmatrix![0.0, 1.0; 0.0, 0.0];
    let b = dmatrix![0.0; 1.0];
    assert!(
        controllability(&sys(a.clone(), b.clone(), dmatrix![1.0, 0.0]), &AnalysisOptions::default())
            .unwrap()
            .holds
    );
    match place(&a, &b, &real(&[-1e160, -1.0]), &PlaceOptions::default()) {
        Ok((k, report)) => {
            assert!(k.iter().all(|x| x.is_finite()), "{k}");
            for w in &report.warnings {
                assert!(!w.to_string().contains("uncontrollable"), "{w}");
            }
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(
                !msg.contains("uncontrollable") && !matches!(e, Error::UncontrollableMode { .. }),
                "{msg}"
            );
        }
    }
}

#[test]
fn infinite_report_numbers_are_explicit_in_json() {
    // Item 7: a rank-deficient Kalman matrix has condition = inf; JSON says "inf", not null, and
    // reads back as inf.
    let s = sys(dmatrix![-1.0, 0.0; 0.0, -2.0], dmatrix![1.0; 1.0], dmatrix![1.0, 0.0]);
    let r = observability(&s, &AnalysisOptions::default()).unwrap();
    assert!(!r.holds);
    assert_eq!(r.matrix_rank.condition, f64::INFINITY, "{r:?}");
    let json = serde_json::to_string(&r).unwrap();
    assert!(json.contains("\"condition\":\"inf\""), "{json}");
    assert!(!json.contains("\"condition\":null") && !json.contains("\"min_mode_sigma\":null"), "{json}");
    let back: luenberger::PairReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back.matrix_rank.condition, f64::INFINITY);
    assert_eq!(back.min_mode_sigma, r.min_mode_sigma);
}

/// Inputs the fuzz targets found (`fuzz/`, issue 15), each reduced to its matrices.
#[test]
fn fuzz_findings_are_finite_or_typed() {
    let max = f64::MAX;
    let opts = AnalysisOptions::default();
    // `place` (fuzz/artifacts, CI fuzz run of session 12): B with entries 1.25e-243 next to
    // 3.0e296. After the power-of-two scaling the small entries' squares underflow and nalgebra's
    // SVD panicked ("Singular value was NaN"). Negligible entries are now zeroed first.
    let t = 1.2499999999999994e-243;
    let h = 3.0135153699541016e296;
    #[rustfmt::skip]
    let b = DMatrix::from_row_slice(6, 5, &[
        t, h, t, t, t,
        0.0, t, t, t, t,
        0.0, 0.0, t, t, 1.2500000000000003e136,
        0.0, 0.0, 0.0, t, h,
        0.0, 0.0, 0.0, 0.0, t,
        0.0, 0.0, 0.0, 0.0, 0.0,
    ]);
    let a = DMatrix::from_diagonal_element(6, 6, 19.25);
    let poles: Vec<Complex<f64>> = (1..=6).map(|k| Complex::new(-1e-23 * f64::from(k), 0.0)).collect();
    match place(&a, &b, &poles, &PlaceOptions::default()) {
        Ok((k, r)) => {
            assert!(k.iter().all(|x| x.is_finite()) && r.max_relative_pole_error.is_finite(), "{r:?}")
        }
        Err(e) => assert!(
            !matches!(e, Error::InvalidArgument { .. }) || e.to_string().contains("uncontrollable"),
            "{e}"
        ),
    }
    // `controllability` (same run, later): A = 0, B = s·I with s near f64::MAX. ‖B‖_F is beyond
    // f64, so the staircase's unit scaling was skipped and it decided every rank against an
    // infinite tolerance: "not controllable", a wrong verdict. With s = f64::MAX the PBH margin
    // itself overflows (an error); with s = 1.5e308 the margins are finite and the verdict is
    // controllable.
    for (s, must_answer) in [(max, false), (1.5e308, true)] {
        let m = StateSpace::Continuous(sys(
            DMatrix::zeros(3, 3),
            DMatrix::from_diagonal_element(3, 3, s),
            DMatrix::zeros(1, 3),
        ));
        match controllability(&m, &opts) {
            Ok(r) => assert!(r.holds && r.modes.iter().all(|m| m.sigma_min.is_finite()), "{r:?}"),
            Err(e) => {
                assert!(!must_answer, "{e}");
                assert!(matches!(e, Error::Overflow { .. }), "{e}")
            }
        }
    }
    // `controllability` (same run): a companion-like A whose last column is f64::MAX has an
    // eigenvalue that overflows to inf; the report listed a mode at infinity as a success.
    let mut a = DMatrix::zeros(4, 4);
    for i in 1..4 {
        a[(i, i - 1)] = 1.0;
    }
    for i in 0..4 {
        a[(i, 3)] = max;
    }
    let m = StateSpace::Continuous(sys(a, DMatrix::zeros(4, 3), DMatrix::zeros(3, 4)));
    // The same pair in the observability form (C = 0): the staircase's hidden modes, scaled back
    // from the unit-size pair, overflowed to inf.
    for r in [controllability(&m, &opts), observability(&m, &opts)] {
        match r {
            Ok(r) => assert!(
                r.modes.iter().all(|m| m.eigenvalue.re.is_finite() && m.tolerance.is_finite())
                    && r.hidden_modes.iter().all(|z| z.re.is_finite() && z.im.is_finite()),
                "{r:?}"
            ),
            Err(e) => {
                assert!(matches!(e, Error::Overflow { .. } | Error::NonFiniteIntermediate { .. }), "{e}")
            }
        }
    }
    // `observability`: A = f64::MAX·I. ‖A‖_F is beyond f64 while A's entries are not; the PBH and
    // stability tolerances were `rel · ‖A‖_F` = inf. Now the report's numbers are finite, or the
    // overflow is an error.
    let a = DMatrix::from_diagonal_element(7, 7, max);
    for c in [DMatrix::zeros(1, 7), DMatrix::from_element(1, 7, 1.0)] {
        let m = StateSpace::Continuous(sys(a.clone(), DMatrix::from_element(7, 1, 1.0), c));
        match observability(&m, &opts) {
            Ok(r) => {
                assert!(r.modes.iter().all(|m| m.tolerance.is_finite() && m.sigma_min.is_finite()), "{r:?}");
                assert!(r.stability_tolerance.is_finite(), "{r:?}");
            }
            Err(e) => {
                assert!(matches!(e, Error::Overflow { .. } | Error::NonFiniteIntermediate { .. }), "{e}")
            }
        }
    }
    // `observability`: controllability of (ones(2, 2), B) with an entry f64::MAX in B. The Kalman
    // matrix's σ_max is beyond f64; its rank was decided against tolerance = inf (rank 0).
    let b = dmatrix![1.0, 1.0, 1.0, -2.7884744622880273e183, -1.0; 5e-324, max, 1.0, 1.0, 1.0];
    let s = DiscreteStateSpace::new(DMatrix::from_element(2, 2, 1.0), b, DMatrix::zeros(5, 2), None, 0.01)
        .unwrap();
    let e = controllability(&StateSpace::Discrete(s), &opts).unwrap_err();
    assert!(matches!(e, Error::Overflow { .. }) && e.to_string().contains("Kalman matrix"), "{e}");
    // `observability`: ‖A‖_F beyond f64 made the Kalman time scale inf (reported as a number).
    let a = dmatrix![max, -1.0; 1.0, max];
    let s = sys(a, DMatrix::zeros(2, 1), dmatrix![6.530191663593343e134, 3.928362310600826e-220]);
    match observability(&s, &opts) {
        Ok(r) => assert!(r.kalman_time_scale.is_finite(), "{r:?}"),
        Err(e) => assert!(matches!(e, Error::Overflow { .. }), "{e}"),
    }
    // `observer_gain`: poles −1.55e41 (triple) with C ≈ −1e-155: every gain entry is finite but the
    // gain's norm was inf in the report. A gain beyond f64 is an overflow error.
    let c = DMatrix::from_fn(3, 3, |i, j| if i <= j { -9.645000023212454e-156 } else { 0.0 });
    let m = StateSpace::Continuous(sys(DMatrix::zeros(3, 3), DMatrix::from_element(3, 1, 1.0), c));
    let poles = real(&[-1.5516875931594794e41; 3]);
    match observer_gain(&m, &poles, ObserverForm::Predictor, &PlaceOptions::default()) {
        Ok(d) => assert!(d.report.gain_norm.is_finite() && d.gain.iter().all(|x| x.is_finite()), "{d:?}"),
        Err(e) => assert!(matches!(e, Error::Overflow { .. } | Error::NonFiniteIntermediate { .. }), "{e}"),
    }
}
