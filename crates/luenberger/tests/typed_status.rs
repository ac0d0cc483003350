//! Typed statuses and warnings (issue #11): the status follows the warnings, and the serde form of
//! a warning carries its `kind`, its data and its `message`, and reads back to the same value.

use luenberger::{
    observability, place, AnalysisOptions, AnalysisStatus, AnalysisWarning, Complex, ContinuousStateSpace,
    DMatrix, PlaceOptions, PlacementMethod, PlacementReport, PlacementStatus, PlacementWarning,
};

fn real(p: &[f64]) -> Vec<Complex<f64>> {
    p.iter().map(|&x| Complex::new(x, 0.0)).collect()
}

#[test]
fn an_iteration_limit_is_a_status_with_the_last_gain_and_round_trips_through_json() {
    // A seeded 6-state, 2-input problem stopped after one sweep with an unreachable tolerance.
    let a = DMatrix::from_fn(6, 6, |i, j| ((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.4);
    let b = DMatrix::from_fn(6, 2, |i, j| ((i + 2 * j) % 5) as f64 - 2.0);
    let opts = PlaceOptions {
        method: PlacementMethod::Robust,
        max_iterations: 1,
        relative_tolerance: 1e-300,
        ..PlaceOptions::default()
    };
    let (_, rep) = place(&a, &b, &real(&[-1.0, -2.0, -3.0, -4.0, -5.0, -6.0]), &opts).unwrap();
    let last = rep
        .warnings
        .iter()
        .find_map(|w| match w {
            PlacementWarning::IterationLimit { sweeps: 1, last_gain, .. } => Some(*last_gain),
            _ => None,
        })
        .unwrap_or_else(|| panic!("no iteration-limit warning: {:?}", rep.warnings));
    assert_eq!(rep.status, PlacementStatus::IterationLimit { last_gain: last });
    assert_eq!(rep.status.kind(), "iteration_limit");

    let json = serde_json::to_value(&rep).unwrap();
    assert_eq!(json["status"]["kind"], "iteration_limit");
    let w = json["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .find(|w| w["kind"] == "iteration_limit")
        .expect("the warning in JSON");
    assert_eq!(w["sweeps"], 1);
    assert!(w["message"].as_str().unwrap().contains("not converged within 1 sweeps"), "{w}");
    let back: PlacementReport = serde_json::from_value(json).unwrap();
    assert_eq!(back, rep);
}

#[test]
fn a_clean_placement_is_converged_and_an_unstable_request_is_not() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let (_, rep) = place(&a, &b, &real(&[-1.0, -2.0]), &PlaceOptions::default()).unwrap();
    assert!(rep.status.is_converged() && rep.warnings.is_empty(), "{rep:?}");
    let mut rep2 = rep.clone();
    rep2.warn(PlacementWarning::IllConditioned { condition: 1e13, threshold: 1e12 });
    assert_eq!(rep2.status, PlacementStatus::IllConditioned { condition: 1e13 });
    // Precedence: an iteration limit outranks ill-conditioning.
    rep2.warn(PlacementWarning::IterationLimit { sweeps: 5, last_gain: 0.5, tolerance: 1e-3 });
    assert_eq!(rep2.status.kind(), "iteration_limit");
}

#[test]
fn analysis_status_is_ambiguous_when_the_rank_tests_disagree() {
    let sys = |a: DMatrix<f64>, c: DMatrix<f64>| {
        let n = a.nrows();
        ContinuousStateSpace::new(a, DMatrix::from_element(n, 1, 1.0), c, None).unwrap()
    };
    let opts = AnalysisOptions::default();
    let clear = observability(
        &sys(
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        ),
        &opts,
    )
    .unwrap();
    assert_eq!(clear.status, AnalysisStatus::Clear);
    let huge = observability(
        &sys(
            DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![1e200, 2e200, 3e200])),
            DMatrix::from_element(1, 3, 1.0),
        ),
        &opts,
    )
    .unwrap();
    assert_eq!(huge.status, AnalysisStatus::Ambiguous, "{:?}", huge.warnings);
    assert!(huge.warnings.iter().any(|w| matches!(w, AnalysisWarning::KalmanOverflow { .. })));
    let json = serde_json::to_value(&huge).unwrap();
    assert!(json["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .all(|w| w["kind"].is_string() && w["message"].is_string()));
}

#[test]
fn an_infinite_eigenvector_condition_is_the_string_inf_in_json_not_null() {
    // A report whose κ₂(X) is infinite, as for a defective closed loop (a double pole on a
    // single-input pair is a Jordan block); set explicitly so the test does not depend on how
    // close to inf the computed estimate lands.
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
    let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
    let (_, mut report) = place(&a, &b, &real(&[-1.0, -1.0]), &PlaceOptions::default()).unwrap();
    report.eigenvector_condition = f64::INFINITY;
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["eigenvector_condition"], "inf");
    let back: PlacementReport = serde_json::from_value(json).unwrap();
    assert_eq!(back.eigenvector_condition, f64::INFINITY);
    // A finite value stays a JSON number.
    report.eigenvector_condition = 2.5;
    assert_eq!(serde_json::to_value(&report).unwrap()["eigenvector_condition"], 2.5);
}
