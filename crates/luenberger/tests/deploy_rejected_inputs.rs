//! Rejected inputs of `deploy` and `simulate`: continuous models, NaN gains, bad limits,
//! mismatched designs, wrong vector lengths. Each an error, none a panic.

use luenberger::verify::simulate_observer;
use luenberger::{
    deploy, ContinuousStateSpace, DiscreteStateSpace, Error, ObserverDesign, ObserverForm, PlacementMethod,
    PlacementReport, StateFeedbackDesign, StateSpace,
};
use luenberger_runtime::{InputLimits, RuntimeError};
use nalgebra::{dmatrix, dvector};

fn report() -> PlacementReport {
    PlacementReport {
        requested: vec![],
        achieved: vec![],
        max_relative_pole_error: 0.0,
        eigenvector_condition: 1.0,
        gain_norm: 0.0,
        iterations: 0,
        method: PlacementMethod::Auto,
        status: luenberger::PlacementStatus::Converged,
        warnings: vec![],
    }
}

fn discrete(ts: f64) -> DiscreteStateSpace {
    DiscreteStateSpace::new(dmatrix![1.0, ts; 0.0, 1.0], dmatrix![0.0; ts], dmatrix![1.0, 0.0], None, ts)
        .unwrap()
}

fn design() -> ObserverDesign {
    ObserverDesign {
        gain: dmatrix![1.0; 5.0],
        form: ObserverForm::Predictor,
        model: StateSpace::Discrete(discrete(0.1)),
        report: report(),
    }
}

#[test]
fn continuous_model_is_rejected() {
    let sys =
        ContinuousStateSpace::new(dmatrix![0.0, 1.0; 0.0, 0.0], dmatrix![0.0; 1.0], dmatrix![1.0, 0.0], None)
            .unwrap();
    let d = ObserverDesign { model: StateSpace::Continuous(sys), ..design() };
    assert!(matches!(
        deploy::observer::<f64, 2, 1, 1>(&d).unwrap_err(),
        Error::InvalidArgument { what: "model", .. }
    ));
    let err = simulate_observer(&d, &dvector![0.0, 0.0], &dvector![0.0, 0.0], &[dvector![0.0]]).unwrap_err();
    assert!(matches!(err, Error::InvalidArgument { what: "model", .. }));
}

#[test]
fn non_finite_gain_is_rejected() {
    let d = ObserverDesign { gain: dmatrix![1.0; f64::NAN], ..design() };
    let err = deploy::observer::<f64, 2, 1, 1>(&d).unwrap_err();
    assert_eq!(err, Error::Runtime(RuntimeError::NonFinite { what: "observer gain", row: 1, col: 0 }));
    let err = simulate_observer(&d, &dvector![0.0, 0.0], &dvector![0.0, 0.0], &[dvector![0.0]]).unwrap_err();
    assert!(matches!(err, Error::NonFinite { what: "observer gain", row: 1, .. }));
    let fb =
        StateFeedbackDesign { gain: dmatrix![f64::INFINITY, 1.0], model: design().model, report: report() };
    let err = deploy::observer_controller::<f64, 2, 1, 1>(&design(), &fb, None).unwrap_err();
    assert!(matches!(err, Error::Runtime(RuntimeError::NonFinite { what: "state-feedback gain K", .. })));
}

#[test]
fn bad_limits_are_rejected() {
    let fb = StateFeedbackDesign { gain: dmatrix![1.0, 1.0], model: design().model, report: report() };
    let limits = InputLimits { lower: [1.0f32], upper: [-1.0] };
    let err = deploy::observer_controller::<f32, 2, 1, 1>(&design(), &fb, Some(&limits)).unwrap_err();
    assert_eq!(err, Error::Runtime(RuntimeError::InvalidLimits { input: 0 }));
}

#[test]
fn mismatched_feedback_model_is_rejected() {
    let fb = StateFeedbackDesign {
        gain: dmatrix![1.0, 1.0],
        model: StateSpace::Discrete(discrete(0.01)),
        report: report(),
    };
    let err = deploy::observer_controller::<f64, 2, 1, 1>(&design(), &fb, None).unwrap_err();
    assert!(matches!(err, Error::InvalidArgument { what: "feedback design model", .. }), "{err:?}");
}

#[test]
fn simulate_rejects_wrong_lengths_and_nan() {
    let d = design();
    let ok = [dvector![0.0]];
    let e = simulate_observer(&d, &dvector![0.0], &dvector![0.0, 0.0], &ok).unwrap_err();
    assert!(matches!(e, Error::Shape { what: "x0", .. }));
    let e = simulate_observer(&d, &dvector![0.0, 0.0], &dvector![0.0, 0.0, 0.0], &ok).unwrap_err();
    assert!(matches!(e, Error::Shape { what: "xhat0", .. }));
    let e =
        simulate_observer(&d, &dvector![0.0, 0.0], &dvector![0.0, 0.0], &[dvector![0.0, 1.0]]).unwrap_err();
    assert!(matches!(e, Error::Shape { what: "input", .. }));
    let e = simulate_observer(&d, &dvector![f64::NAN, 0.0], &dvector![0.0, 0.0], &ok).unwrap_err();
    assert!(matches!(e, Error::NonFinite { what: "x0", .. }));
    let e = simulate_observer(&d, &dvector![0.0, 0.0], &dvector![0.0, 0.0], &[dvector![f64::INFINITY]])
        .unwrap_err();
    assert!(matches!(e, Error::NonFinite { what: "input", .. }));
    let wrong_gain = ObserverDesign { gain: dmatrix![1.0, 2.0], ..design() };
    let e = simulate_observer(&wrong_gain, &dvector![0.0, 0.0], &dvector![0.0, 0.0], &ok).unwrap_err();
    assert!(matches!(e, Error::Shape { what: "observer gain", .. }));
    // No inputs: just the initial state.
    let sim = simulate_observer(&d, &dvector![1.0, 0.0], &dvector![0.0, 0.0], &[]).unwrap();
    assert_eq!((sim.states.len(), sim.estimates.len()), (1, 0));
}
