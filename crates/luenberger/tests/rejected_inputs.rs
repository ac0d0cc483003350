//! Every kind of bad input gets a typed error naming the culprit, never a panic.

use luenberger::analysis::{
    ctrb, observability, obsv, pbh_modes, staircase_controllability, AnalysisOptions,
};
use luenberger::analysis::{lyapunov, stein};
use luenberger::discretize::expm;
use luenberger::discretize::{discretize, Method};
use luenberger::{ContinuousStateSpace, DMatrix, DiscreteStateSpace, Error, TimeDomain};
use nalgebra::dmatrix;

fn joint() -> ContinuousStateSpace {
    ContinuousStateSpace::new(dmatrix![0.0, 1.0; 0.0, -1.0], dmatrix![0.0; 5.0], dmatrix![1.0, 0.0], None)
        .unwrap()
}

fn shape_of(e: Error) -> (&'static str, usize, usize) {
    match e {
        Error::Shape { what, actual_rows, actual_cols, .. } => (what, actual_rows, actual_cols),
        other => panic!("expected a shape error, got {other}"),
    }
}

#[test]
fn non_square_a() {
    let e =
        ContinuousStateSpace::new(dmatrix![1.0, 2.0], dmatrix![1.0], dmatrix![1.0, 0.0], None).unwrap_err();
    assert_eq!(shape_of(e.clone()), ("A", 1, 2));
    assert!(e.to_string().contains("expected square"), "{e}");
    assert_eq!(shape_of(expm(&dmatrix![1.0, 2.0]).unwrap_err()).0, "A");
    assert_eq!(shape_of(ctrb(&dmatrix![1.0, 2.0], &dmatrix![1.0]).unwrap_err()).0, "A");
    assert_eq!(shape_of(lyapunov(&dmatrix![1.0, 2.0], &dmatrix![1.0]).unwrap_err()).0, "A");
}

#[test]
fn mismatched_b_c_d() {
    let a = dmatrix![0.0, 1.0; 0.0, -1.0];
    let e =
        ContinuousStateSpace::new(a.clone(), dmatrix![1.0; 2.0; 3.0], dmatrix![1.0, 0.0], None).unwrap_err();
    assert_eq!(shape_of(e), ("B", 3, 1));
    let e =
        ContinuousStateSpace::new(a.clone(), dmatrix![0.0; 1.0], dmatrix![1.0, 0.0, 0.0], None).unwrap_err();
    assert_eq!(shape_of(e), ("C", 1, 3));
    let e = ContinuousStateSpace::new(
        a.clone(),
        dmatrix![0.0; 1.0],
        dmatrix![1.0, 0.0],
        Some(dmatrix![1.0, 2.0]),
    )
    .unwrap_err();
    assert_eq!(shape_of(e), ("D", 1, 2));
    assert_eq!(shape_of(ctrb(&a, &dmatrix![1.0, 2.0]).unwrap_err()), ("B", 1, 2));
    assert_eq!(shape_of(obsv(&a, &dmatrix![1.0; 2.0]).unwrap_err()), ("C", 2, 1));
    assert_eq!(shape_of(staircase_controllability(&a, &dmatrix![1.0], None).unwrap_err()), ("B", 1, 1));
    assert_eq!(
        shape_of(pbh_modes(&a, &dmatrix![1.0], TimeDomain::Continuous, None, 0.0).unwrap_err()),
        ("C", 1, 1)
    );
    assert_eq!(shape_of(stein(&a, &dmatrix![1.0]).unwrap_err()), ("Q", 1, 1));
}

#[test]
fn nan_and_inf_anywhere() {
    let a = dmatrix![0.0, 1.0; 0.0, -1.0];
    let b = dmatrix![0.0; 1.0];
    let c = dmatrix![1.0, 0.0];
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut a2 = a.clone();
        a2[(1, 0)] = bad;
        let e = ContinuousStateSpace::new(a2.clone(), b.clone(), c.clone(), None).unwrap_err();
        assert!(matches!(e, Error::NonFinite { what: "A", row: 1, col: 0, .. }), "{e}");
        let mut b2 = b.clone();
        b2[(0, 0)] = bad;
        assert!(matches!(
            ContinuousStateSpace::new(a.clone(), b2, c.clone(), None),
            Err(Error::NonFinite { what: "B", .. })
        ));
        let mut c2 = c.clone();
        c2[(0, 1)] = bad;
        assert!(matches!(
            DiscreteStateSpace::new(a.clone(), b.clone(), c2, None, 0.1),
            Err(Error::NonFinite { what: "C", .. })
        ));
        let d = dmatrix![bad];
        assert!(matches!(
            ContinuousStateSpace::new(a.clone(), b.clone(), c.clone(), Some(d)),
            Err(Error::NonFinite { what: "D", .. })
        ));
        assert!(matches!(expm(&a2), Err(Error::NonFinite { .. })));
        assert!(matches!(obsv(&a2, &c), Err(Error::NonFinite { .. })));
        assert!(matches!(lyapunov(&a2, &DMatrix::identity(2, 2)), Err(Error::NonFinite { .. })));
    }
}

#[test]
fn bad_sample_times() {
    let sys = joint();
    for ts in [0.0, -1e-3, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = discretize(&sys, ts, Method::Zoh).unwrap_err();
        assert!(matches!(e, Error::SampleTime(_)), "{ts}: {e}");
        let e = DiscreteStateSpace::new(dmatrix![1.0], dmatrix![1.0], dmatrix![1.0], None, ts).unwrap_err();
        assert!(matches!(e, Error::SampleTime(_)), "{ts}: {e}");
    }
}

#[test]
fn bad_prewarp_frequencies() {
    let sys = joint();
    for w in [0.0, -1.0, f64::NAN, f64::INFINITY, 4000.0] {
        let e = discretize(&sys, 1e-3, Method::Tustin { prewarp: Some(w) }).unwrap_err();
        assert!(matches!(e, Error::InvalidArgument { what: "prewarp frequency", .. }), "{w}: {e}");
    }
}

#[test]
fn empty_matrices() {
    let e = ContinuousStateSpace::new(DMatrix::zeros(0, 0), DMatrix::zeros(0, 1), DMatrix::zeros(1, 0), None)
        .unwrap_err();
    assert!(matches!(e, Error::Empty { what: "A" }), "{e}");
    let e = ContinuousStateSpace::new(dmatrix![1.0], DMatrix::zeros(1, 0), dmatrix![1.0], None).unwrap_err();
    assert!(matches!(e, Error::Empty { what: "B" }), "{e}");
    let e = ContinuousStateSpace::new(dmatrix![1.0], dmatrix![1.0], DMatrix::zeros(0, 1), None).unwrap_err();
    assert!(matches!(e, Error::Empty { what: "C" }), "{e}");
    assert!(matches!(expm(&DMatrix::zeros(0, 0)), Err(Error::Empty { .. })));
    assert!(matches!(ctrb(&dmatrix![1.0], &DMatrix::zeros(1, 0)), Err(Error::Empty { .. })));
}

#[test]
fn unknown_method_names() {
    for name in ["", "zero", "matched", "impulse", "tustin2"] {
        let e = name.parse::<Method>().unwrap_err();
        match &e {
            Error::UnknownMethod { name: n, expected, .. } => {
                assert_eq!(n, name);
                assert!(expected.contains("zoh") && expected.contains("backward_euler"));
            }
            other => panic!("{other}"),
        }
    }
}

#[test]
fn bad_analysis_options() {
    let sys = joint();
    for margin in [-0.1, f64::NAN, f64::INFINITY] {
        let opts = AnalysisOptions { stability_margin: margin, ..Default::default() };
        assert!(matches!(observability(&sys, &opts), Err(Error::InvalidArgument { .. })));
    }
    let opts = AnalysisOptions { rank_tolerance: Some(-1.0), ..Default::default() };
    assert!(matches!(observability(&sys, &opts), Err(Error::InvalidArgument { what: "rank tolerance", .. })));
}

#[test]
fn unstable_gramian_and_singular_implicit_step() {
    assert!(matches!(lyapunov(&dmatrix![0.0], &dmatrix![1.0]), Err(Error::Unstable { .. })));
    // Backward Euler with an eigenvalue at exactly 1/Ts: I - A Ts is singular.
    let sys = ContinuousStateSpace::new(dmatrix![10.0], dmatrix![1.0], dmatrix![1.0], None).unwrap();
    assert!(matches!(discretize(&sys, 0.1, Method::BackwardEuler), Err(Error::Singular { .. })));
}

#[test]
fn malformed_serialized_models() {
    for (text, needle) in [
        (r#"{"a": [[1.0, 2.0], [3.0]], "b": [[1.0], [1.0]], "c": [[1.0, 0.0]]}"#, "row 1 has 1 entries"),
        (r#"{"a": [[1.0]], "b": [[1.0]], "c": [[1.0, 0.0]]}"#, "matrix C has shape 1x2"),
        (r#"{"a": [], "b": [[1.0]], "c": [[1.0]]}"#, "matrix A is empty"),
        (r#"{"a": [[1.0]], "b": [[1.0]]}"#, "missing field `c`"),
        (r#"{"a": [["x"]], "b": [[1.0]], "c": [[1.0]]}"#, "invalid type"),
    ] {
        let e = serde_json::from_str::<ContinuousStateSpace>(text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text}: {e}");
    }
    let e = serde_json::from_str::<DiscreteStateSpace>(
        r#"{"a": [[1.0]], "b": [[1.0]], "c": [[1.0]], "ts": -1.0}"#,
    )
    .unwrap_err();
    assert!(e.to_string().contains("sample time"), "{e}");
}

#[test]
fn huge_entries_overflow_cleanly() {
    for big in [1e30, 1e200, f64::MAX] {
        let a = dmatrix![big, big; 0.0, big];
        let r = expm(&a);
        assert!(matches!(r, Err(Error::Overflow { .. })), "{big}: {r:?}");
    }
    // Large but representable: e^{-1e6} underflows to 0, which is a valid answer.
    let e = expm(&dmatrix![-1e6, 0.0; 0.0, -1.0]).unwrap();
    assert_eq!(e[(0, 0)], 0.0);
    assert!((e[(1, 1)] - (-1f64).exp()).abs() < 1e-15);
    let e = expm(&dmatrix![-1e6, 1.0; 0.0, -1.0]).unwrap();
    assert!(e.iter().all(|x| x.is_finite()) && e[(0, 0)] == 0.0);
}

#[test]
fn model_builders_name_the_offending_argument() {
    use luenberger::{joint_model, second_order_model, StateOrder};
    assert!(matches!(joint_model(&[], &[], StateOrder::Stacked), Err(Error::Empty { what: "d" })));
    assert!(matches!(
        joint_model(&[1.0], &[1.0, 2.0], StateOrder::Stacked),
        Err(Error::Shape { what: "b", .. })
    ));
    assert!(matches!(
        joint_model(&[1.0, f64::INFINITY], &[1.0, 1.0], StateOrder::Stacked),
        Err(Error::NonFinite { what: "d", row: 1, .. })
    ));
    assert!(matches!("zigzag".parse::<StateOrder>(), Err(Error::UnknownMethod { what: "state order", .. })));
    let eye = DMatrix::<f64>::identity(2, 2);
    let nonsym = dmatrix![1.0, 0.5; 0.0, 1.0];
    assert!(matches!(
        second_order_model(&nonsym, &eye, None, None),
        Err(Error::InvalidArgument { what: "M0", .. })
    ));
    let indefinite = dmatrix![1.0, 0.0; 0.0, -1.0];
    assert!(matches!(
        second_order_model(&indefinite, &eye, None, None),
        Err(Error::NotPositiveDefinite { what: "M0", .. })
    ));
    let singular = dmatrix![1.0, 1.0; 1.0, 1.0];
    assert!(matches!(
        second_order_model(&singular, &eye, None, None),
        Err(Error::Singular { what: "M0", .. })
    ));
    assert!(matches!(
        second_order_model(&eye, &DMatrix::identity(3, 3), None, None),
        Err(Error::Shape { what: "D0", .. })
    ));
    assert!(matches!(
        second_order_model(&eye, &eye, None, Some(&[2])),
        Err(Error::InvalidArgument { what: "measured", .. })
    ));
    assert!(matches!(
        second_order_model(&eye, &eye, None, Some(&[0, 0])),
        Err(Error::InvalidArgument { what: "measured", .. })
    ));
    assert!(matches!(
        second_order_model(&eye, &eye, None, Some(&[])),
        Err(Error::InvalidArgument { what: "measured", .. })
    ));
    // The lesson's arm, both orders: the same system up to the permutation of the states.
    let s = joint_model(&[1.0, 1.5], &[2.0, 1.25], StateOrder::Stacked).unwrap();
    let i = joint_model(&[1.0, 1.5], &[2.0, 1.25], StateOrder::Interleaved).unwrap();
    let perm = [0usize, 2, 1, 3]; // stacked index -> interleaved index
    for r in 0..4 {
        for c in 0..4 {
            assert_eq!(s.a()[(r, c)], i.a()[(perm[r], perm[c])]);
        }
    }
}
