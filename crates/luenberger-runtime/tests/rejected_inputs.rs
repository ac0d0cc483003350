//! Every constructor rejects non-finite values and bad limits with a typed error naming the
//! entry; wrong sizes do not compile (const generics) and the reduced partition is checked.

use luenberger_runtime::{
    InputLimits, LinearModel, Observer, ObserverController, ObserverForm, OperatingPoint, ReducedObserver,
    RuntimeError,
};

fn model() -> LinearModel<f64, 2, 1, 1> {
    LinearModel { a: [[1.0, 0.1], [0.0, 1.0]], b: [[0.0], [0.1]], c: [[1.0, 0.0]], d: [[0.0]] }
}

fn build(
    m: &LinearModel<f64, 2, 1, 1>,
    l: &[[f64; 1]; 2],
    op: &OperatingPoint<f64, 2, 1, 1>,
) -> RuntimeError {
    Observer::<f64, 2, 1, 1>::try_new(ObserverForm::Predictor, m, l, op).unwrap_err()
}

#[test]
fn nan_and_inf_in_each_matrix() {
    let l = [[0.5], [1.0]];
    let op = OperatingPoint::origin();
    for (what, bad) in
        [(f64::NAN, "nan"), (f64::INFINITY, "inf"), (f64::NEG_INFINITY, "-inf")].map(|(v, n)| (n, v))
    {
        let mut m = model();
        m.a[1][0] = bad;
        assert_eq!(build(&m, &l, &op), RuntimeError::NonFinite { what: "A", row: 1, col: 0 }, "{what}");
        let mut m = model();
        m.b[1][0] = bad;
        assert_eq!(build(&m, &l, &op), RuntimeError::NonFinite { what: "B", row: 1, col: 0 }, "{what}");
        let mut m = model();
        m.c[0][1] = bad;
        assert_eq!(build(&m, &l, &op), RuntimeError::NonFinite { what: "C", row: 0, col: 1 }, "{what}");
        let mut m = model();
        m.d[0][0] = bad;
        assert_eq!(build(&m, &l, &op), RuntimeError::NonFinite { what: "D", row: 0, col: 0 }, "{what}");
        let bad_l = [[0.5], [bad]];
        assert_eq!(
            build(&model(), &bad_l, &op),
            RuntimeError::NonFinite { what: "observer gain", row: 1, col: 0 },
            "{what}"
        );
    }
}

#[test]
fn non_finite_operating_point() {
    let l = [[0.5], [1.0]];
    let mut op = OperatingPoint::origin();
    op.x[1] = f64::NAN;
    assert_eq!(
        build(&model(), &l, &op),
        RuntimeError::NonFinite { what: "operating point x0", row: 1, col: 0 }
    );
    let mut op = OperatingPoint::origin();
    op.u[0] = f64::INFINITY;
    assert_eq!(
        build(&model(), &l, &op),
        RuntimeError::NonFinite { what: "operating point u0", row: 0, col: 0 }
    );
    let mut op = OperatingPoint::origin();
    op.y[0] = f64::NAN;
    assert_eq!(
        build(&model(), &l, &op),
        RuntimeError::NonFinite { what: "operating point y0", row: 0, col: 0 }
    );
    let mut op = OperatingPoint::origin();
    op.drift[1] = f64::NAN;
    assert_eq!(
        build(&model(), &l, &op),
        RuntimeError::NonFinite { what: "operating point drift", row: 1, col: 0 }
    );
}

#[test]
fn f32_rejects_too() {
    let m = LinearModel::<f32, 1, 1, 1> { a: [[f32::NAN]], b: [[0.0]], c: [[1.0]], d: [[0.0]] };
    let err =
        Observer::<f32, 1, 1, 1>::try_new(ObserverForm::Current, &m, &[[1.0]], &OperatingPoint::origin())
            .unwrap_err();
    assert_eq!(err, RuntimeError::NonFinite { what: "A", row: 0, col: 0 });
}

#[test]
fn controller_gain_and_limits() {
    let obs = Observer::<f64, 2, 1, 1>::try_new(
        ObserverForm::Predictor,
        &model(),
        &[[0.5], [1.0]],
        &OperatingPoint::origin(),
    )
    .unwrap();
    let err =
        ObserverController::<f64, 2, 1, 1>::try_new(obs.clone(), &[[1.0, f64::NAN]], &InputLimits::none())
            .unwrap_err();
    assert_eq!(err, RuntimeError::NonFinite { what: "state-feedback gain K", row: 0, col: 1 });
    for (lo, hi) in [(1.0, -1.0), (f64::NAN, 1.0), (-1.0, f64::NAN)] {
        let err = ObserverController::<f64, 2, 1, 1>::try_new(
            obs.clone(),
            &[[1.0, 1.0]],
            &InputLimits { lower: [lo], upper: [hi] },
        )
        .unwrap_err();
        assert_eq!(err, RuntimeError::InvalidLimits { input: 0 }, "({lo}, {hi})");
    }
    // Equal bounds (a locked input) and one-sided bounds are valid.
    for (lo, hi) in [(0.5, 0.5), (f64::NEG_INFINITY, 2.0), (-2.0, f64::INFINITY)] {
        ObserverController::<f64, 2, 1, 1>::try_new(
            obs.clone(),
            &[[1.0, 1.0]],
            &InputLimits { lower: [lo], upper: [hi] },
        )
        .unwrap();
    }
}

#[test]
fn reduced_rejects_non_finite() {
    let a = [[1.0, 0.1], [0.0, 1.0]];
    let b = [[0.0], [0.1]];
    let err = ReducedObserver::<f64, 2, 1, 1, 1>::try_new(&a, &b, &[[f64::NAN]], &OperatingPoint::origin())
        .unwrap_err();
    assert_eq!(err, RuntimeError::NonFinite { what: "reduced observer gain G", row: 0, col: 0 });
    let mut bad_a = a;
    bad_a[0][1] = f64::INFINITY;
    let err = ReducedObserver::<f64, 2, 1, 1, 1>::try_new(&bad_a, &b, &[[1.0]], &OperatingPoint::origin())
        .unwrap_err();
    assert_eq!(err, RuntimeError::NonFinite { what: "A", row: 0, col: 1 });
}

#[test]
fn errors_display_their_numbers() {
    let e = RuntimeError::NonFinite { what: "A", row: 1, col: 2 };
    assert_eq!(e.to_string(), "A has a non-finite entry at (1, 2)");
    let e = RuntimeError::InvalidLimits { input: 3 };
    assert!(e.to_string().contains("input 3"));
}
