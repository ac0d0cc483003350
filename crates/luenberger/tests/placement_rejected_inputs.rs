//! Rejected inputs of pole placement and observer/state-feedback design (issue 3, scipy T1.7):
//! every bad input gives a typed error, never a panic.
mod common;

use common::{c, reals};
use luenberger::design::PartialPlacement;
use luenberger::TimeDomain;
use luenberger::{
    observer_gain, place, state_feedback, Complex, ContinuousStateSpace, DMatrix, Error, ObserverForm,
    PlaceOptions, PlacementMethod, StateSpace,
};

fn car() -> (DMatrix<f64>, DMatrix<f64>) {
    let a = DMatrix::from_row_slice(
        4,
        4,
        &[0.0, 7.0, 0.0, 0.0, 0.0, 0.0, 0.0, 7.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    );
    let b = DMatrix::from_row_slice(4, 2, &[0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0]);
    (a, b)
}

fn p4() -> Vec<Complex<f64>> {
    reals(&[-1.0, -2.0, -3.0, -4.0])
}

#[test]
fn unknown_method_name() {
    let err = "KNV9".parse::<PlacementMethod>().unwrap_err();
    assert!(matches!(err, Error::UnknownMethod { .. }));
    assert!(err.to_string().contains("auto, robust, schur (varga), ackermann (acker)"));
}

#[test]
fn a_not_square_and_b_row_mismatch_and_empty() {
    let (a, b) = car();
    let rect = a.columns(0, 3).into_owned();
    assert!(matches!(place(&rect, &b, &p4(), &PlaceOptions::default()), Err(Error::Shape { what: "A", .. })));
    let b3 = b.rows(0, 3).into_owned();
    assert!(matches!(place(&a, &b3, &p4(), &PlaceOptions::default()), Err(Error::Shape { what: "B", .. })));
    let b0 = DMatrix::<f64>::zeros(4, 0);
    assert!(matches!(place(&a, &b0, &p4(), &PlaceOptions::default()), Err(Error::Empty { what: "B" })));
    let a0 = DMatrix::<f64>::zeros(0, 0);
    assert!(matches!(place(&a0, &b, &[], &PlaceOptions::default()), Err(Error::Empty { what: "A" })));
}

#[test]
fn non_finite_matrices() {
    let (mut a, mut b) = car();
    a[(1, 2)] = f64::NAN;
    assert!(matches!(
        place(&a, &b, &p4(), &PlaceOptions::default()),
        Err(Error::NonFinite { what: "A", row: 1, col: 2, .. })
    ));
    let (a, _) = car();
    b[(3, 1)] = f64::INFINITY;
    assert!(matches!(
        place(&a, &b, &p4(), &PlaceOptions::default()),
        Err(Error::NonFinite { what: "B", .. })
    ));
}

#[test]
fn too_many_and_too_few_poles() {
    let (a, b) = car();
    let five = reals(&[-1.0, -2.0, -3.0, -4.0, -5.0]);
    assert!(matches!(
        place(&a, &b, &five, &PlaceOptions::default()),
        Err(Error::PoleCount { expected: 4, actual: 5 })
    ));
    assert!(matches!(
        place(&a, &b, &five[..3], &PlaceOptions::default()),
        Err(Error::PoleCount { expected: 4, actual: 3 })
    ));
}

#[test]
fn nan_and_infinite_poles() {
    let (a, b) = car();
    let mut p = p4();
    p[2] = c(f64::NAN, 0.0);
    assert!(matches!(
        place(&a, &b, &p, &PlaceOptions::default()),
        Err(Error::NonFinitePole { index: 2, .. })
    ));
    p[2] = c(-1.0, f64::INFINITY);
    assert!(matches!(
        place(&a, &b, &p, &PlaceOptions::default()),
        Err(Error::NonFinitePole { index: 2, .. })
    ));
}

#[test]
fn complex_pole_without_conjugate() {
    let (a, b) = car();
    let p = [c(-2.0, 1.0), c(-2.0, -1.0), c(-2.0, 3.0), c(-2.0, 0.0)];
    assert!(matches!(place(&a, &b, &p, &PlaceOptions::default()), Err(Error::UnpairedComplexPole { .. })));
}

#[test]
fn multiplicity_above_rank_b_with_robust_forced() {
    let (a, b) = car();
    let p = reals(&[-2.0; 4]);
    let err = place(&a, &b, &p, &PlaceOptions::with_method(PlacementMethod::Robust)).unwrap_err();
    assert!(matches!(err, Error::PoleMultiplicity { multiplicity: 4, inputs: 2, .. }), "{err}");
}

#[test]
fn uncontrollable_mode_not_requested_is_named() {
    // scipy's case: ones(4,4), ones(4,2), poles (1, 2, 3, 4): modes at 0 (x3) cannot move.
    let a = DMatrix::from_element(4, 4, 1.0);
    let b = DMatrix::from_element(4, 2, 1.0);
    let p = reals(&[1.0, 2.0, 3.0, 4.0]);
    for method in [PlacementMethod::Auto, PlacementMethod::Robust, PlacementMethod::Schur] {
        let err = place(&a, &b, &p, &PlaceOptions::with_method(method)).unwrap_err();
        match err {
            Error::UncontrollableMode { mode, .. } => assert!(mode.norm() < 1e-8, "{method:?}: {mode}"),
            other => panic!("{method:?}: {other}"),
        }
    }
}

#[test]
fn uncontrollable_mode_that_is_requested_is_accepted() {
    // SLICOT AB01ND: the mode at −2 is uncontrollable; requesting it places the rest.
    let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.0, 0.0, -2.0, -2.0, -2.0, -1.0, 0.0, -3.0]);
    let b = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 2.0, 0.0, 1.0]);
    let p = reals(&[-2.0, -5.0, -6.0]);
    for method in [PlacementMethod::Auto, PlacementMethod::Schur] {
        let (k, rep) = place(&a, &b, &p, &PlaceOptions::with_method(method)).unwrap();
        common::assert_poles(&(&a - &b * &k), &p, 1e-8, 1e-8);
        assert!(rep.max_relative_pole_error < 1e-8, "{method:?} {rep:?}");
    }
    let err = place(&a, &b, &reals(&[-4.0, -5.0, -6.0]), &PlaceOptions::default()).unwrap_err();
    assert!(matches!(err, Error::UncontrollableMode { mode, .. } if (mode.re + 2.0).abs() < 1e-8), "{err}");
}

#[test]
fn unobservable_pair_is_named_for_observers() {
    // Dual of AB01ND: (Aᵀ, Bᵀ) hides the mode at −2.
    let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.0, 0.0, -2.0, -2.0, -2.0, -1.0, 0.0, -3.0]).transpose();
    let cm = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 2.0, 0.0, 1.0]).transpose();
    let sys = ContinuousStateSpace::new(a, DMatrix::zeros(3, 1), cm, None).unwrap();
    let err = observer_gain(
        &StateSpace::Continuous(sys),
        &reals(&[-4.0, -5.0, -6.0]),
        ObserverForm::Predictor,
        &PlaceOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::UnobservableMode { .. }), "{err}");
}

#[test]
fn bad_options() {
    let (a, b) = car();
    let o = PlaceOptions { max_iterations: 0, ..PlaceOptions::default() };
    assert!(matches!(place(&a, &b, &p4(), &o), Err(Error::InvalidArgument { what: "max_iterations", .. })));
    let o = PlaceOptions { relative_tolerance: 2.0, ..PlaceOptions::default() }; // scipy: rtol > 1
    assert!(matches!(
        place(&a, &b, &p4(), &o),
        Err(Error::InvalidArgument { what: "relative_tolerance", .. })
    ));
    let o = PlaceOptions { relative_tolerance: f64::NAN, ..PlaceOptions::default() };
    assert!(matches!(place(&a, &b, &p4(), &o), Err(Error::InvalidArgument { .. })));
    let o = PlaceOptions {
        partial: Some(PartialPlacement { domain: TimeDomain::Continuous, alpha: 0.0 }),
        ..PlaceOptions::default()
    };
    assert!(matches!(place(&a, &b, &p4(), &o), Err(Error::InvalidArgument { what: "partial", .. })));
    let mut o = PlaceOptions::with_method(PlacementMethod::Schur);
    o.partial = Some(PartialPlacement { domain: TimeDomain::Continuous, alpha: f64::NAN });
    assert!(matches!(place(&a, &b, &p4(), &o), Err(Error::InvalidArgument { what: "partial.alpha", .. })));
}

#[test]
fn ackermann_needs_a_single_input() {
    let (a, b) = car();
    let err = place(&a, &b, &p4(), &PlaceOptions::with_method(PlacementMethod::Ackermann)).unwrap_err();
    assert!(matches!(err, Error::InvalidArgument { what: "method", .. }));
}

#[test]
fn current_form_needs_a_discrete_model() {
    let (a, b) = car();
    let sys = ContinuousStateSpace::new(a, b, DMatrix::identity(4, 4), None).unwrap();
    let err = observer_gain(
        &StateSpace::Continuous(sys.clone()),
        &p4(),
        ObserverForm::Current,
        &PlaceOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::InvalidArgument { what: "form", .. }));
    let err = luenberger::deadbeat_observer(
        &StateSpace::Continuous(sys),
        ObserverForm::Predictor,
        &PlaceOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, Error::InvalidArgument { what: "model", .. }));
}

#[test]
fn unstable_observer_poles_are_allowed_but_warned() {
    let (a, b) = car();
    let sys = StateSpace::Continuous(ContinuousStateSpace::new(a, b, DMatrix::identity(4, 4), None).unwrap());
    let p = reals(&[-1.0, -2.0, 3.0, -4.0]);
    let obs = observer_gain(&sys, &p, ObserverForm::Predictor, &PlaceOptions::default()).unwrap();
    assert!(
        obs.report
            .warnings
            .iter()
            .any(|w| matches!(w, luenberger::PlacementWarning::UnstableObserverPoles { .. })),
        "{:?}",
        obs.report.warnings
    );
    assert_eq!(obs.report.status, luenberger::PlacementStatus::UnstablePoles);
    assert!(obs.report.warnings.iter().any(|w| w.to_string().contains("not stable")));
    let k = state_feedback(&sys, &p, &PlaceOptions::default()).unwrap();
    assert!(k
        .report
        .warnings
        .iter()
        .any(|w| matches!(w, luenberger::PlacementWarning::UnstableControllerPoles { .. })));
    assert!(k.report.warnings.iter().any(|w| w.to_string().contains("not stable")));
}

#[test]
fn faster_poles_rejects_bad_factors() {
    use luenberger::faster_poles;
    assert!(matches!(faster_poles(&p4(), 0.0, TimeDomain::Continuous), Err(Error::InvalidArgument { .. })));
    assert!(matches!(
        faster_poles(&p4(), f64::NAN, TimeDomain::Discrete),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        faster_poles(&reals(&[-0.5]), 2.5, TimeDomain::Discrete),
        Err(Error::InvalidArgument { .. })
    ));
    assert!(matches!(
        faster_poles(&[c(f64::NAN, 0.0)], 2.0, TimeDomain::Discrete),
        Err(Error::NonFinitePole { .. })
    ));
}

#[test]
fn separation_rejects_mismatched_designs() {
    let (a, b) = car();
    let s1 = StateSpace::Continuous(
        ContinuousStateSpace::new(a.clone(), b.clone(), DMatrix::identity(4, 4), None).unwrap(),
    );
    let s2 =
        StateSpace::Continuous(ContinuousStateSpace::new(a * 2.0, b, DMatrix::identity(4, 4), None).unwrap());
    let k = state_feedback(&s1, &p4(), &PlaceOptions::default()).unwrap();
    let l = observer_gain(&s2, &p4(), ObserverForm::Predictor, &PlaceOptions::default()).unwrap();
    assert!(matches!(luenberger::separation(&k, &l, 1e-9), Err(Error::InvalidArgument { .. })));
    let l1 = observer_gain(&s1, &p4(), ObserverForm::Predictor, &PlaceOptions::default()).unwrap();
    assert!(matches!(
        luenberger::separation(&k, &l1, -1.0),
        Err(Error::InvalidArgument { what: "tolerance", .. })
    ));
}
