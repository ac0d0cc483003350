//! Observer gains for the reference robots (the linearize → ZOH → observer-gain path of the
//! `linearize` bench), checked against scipy's YT on the same problems: the fixture
//! `tests/data/robot_observer_scipy_yt.json` is written by `tools/gen_robot_observer_yt.py` from
//! the problems of `tests/common/observer_cases.rs`.
//!
//! Checked per problem: the error-dynamics poles `eig(Ad − L C)` (nalgebra's Schur form,
//! independently of our report) match the request, κ(X) is within 5 % of YT's, and the 12- and
//! 14-state arms take at most 4 sweeps (the start of the ascent spreads the columns over the
//! input directions, see the robust placement's module docs; the plain-sum start took 15–22).
//! Over each robot and pole set, the median κ(X) ratio to YT is at most 1.005 for the arms
//! (0.973–1.000 at the time of writing) and 1.03 for the double pendulum (0.980–1.019).

mod common;

use common::observer_cases::{extended_cases, observer_cases, ObserverCase};
use luenberger::{observer_gain, place, Complex, ObserverForm, PlaceOptions, StateSpace};
use serde_json::Value;
use std::collections::BTreeMap;

/// Largest |achieved − requested| / max(1, |requested|), each requested pole matched to the
/// nearest unused eigenvalue (the poles here are well separated).
fn pole_error(achieved: &[Complex<f64>], requested: &[Complex<f64>]) -> f64 {
    let mut free: Vec<Complex<f64>> = achieved.to_vec();
    let mut worst = 0.0_f64;
    for p in requested {
        let (k, d) = free
            .iter()
            .enumerate()
            .map(|(k, z)| (k, (z - p).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .expect("as many eigenvalues as poles");
        free.swap_remove(k);
        worst = worst.max(d / p.norm().max(1.0));
    }
    worst
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn fixture() -> Value {
    serde_json::from_str(
        &std::fs::read_to_string(common::data_dir().join("robot_observer_scipy_yt.json")).unwrap(),
    )
    .unwrap()
}

#[test]
fn robot_observer_gains_match_or_beat_scipy_yt() {
    let fixture = fixture();
    let expected = fixture["cases"].as_array().unwrap();
    let cases: Vec<ObserverCase> = observer_cases();
    assert_eq!(cases.len(), expected.len());
    let mut ratios: BTreeMap<(String, String), Vec<f64>> = BTreeMap::new();
    for (case, ex) in cases.iter().zip(expected) {
        assert_eq!(ex["label"].as_str().unwrap(), case.label);
        let n = case.model.a().nrows();
        assert_eq!(ex["n"].as_u64().unwrap() as usize, n);
        let design = observer_gain(
            &StateSpace::Discrete(case.model.clone()),
            &case.poles,
            ObserverForm::Predictor,
            &PlaceOptions::default(),
        )
        .unwrap_or_else(|e| panic!("{}: {e}", case.label));
        let closed = case.model.a() - &design.gain * case.model.c();
        let eig: Vec<Complex<f64>> = closed.complex_eigenvalues().iter().copied().collect();
        let err = pole_error(&eig, &case.poles);
        assert!(err < 1e-10, "{}: pole error {err:e}", case.label);
        let kappa = design.report.eigenvector_condition;
        let theirs = ex["kappa_x"].as_f64().unwrap();
        assert!(kappa <= 1.05 * theirs, "{}: kappa {kappa:e} against YT {theirs:e}", case.label);
        if n >= 12 {
            assert!(
                design.report.iterations <= 4,
                "{}: {} sweeps (kappa {kappa:e})",
                case.label,
                design.report.iterations
            );
        }
        let mut words = case.label.split(' ');
        let robot = words.next().unwrap().to_string();
        let set = words.next_back().unwrap().to_string();
        ratios.entry((robot, set)).or_default().push(kappa / theirs);
    }
    for ((robot, set), r) in ratios {
        let (med, worst) = (median(r.clone()), r.iter().copied().fold(0.0, f64::max));
        println!("{robot} {set}: kappa / YT median {med:.4}, worst {worst:.4}");
        let bound = if robot == "double_pendulum" { 1.03 } else { 1.005 };
        assert!(med <= bound, "{robot} {set}: median kappa ratio {med} to YT above {bound}");
    }
}

/// The other designs of `extended_cases` (continuous observers, continuous and discrete state
/// feedback, current-form observers on the Panda and the UR5) through `place`: poles within
/// 1e-10 by nalgebra's Schur form, at most 4 sweeps, κ(X) within 2 % of YT's per problem and a
/// median ratio of at most 1.005 per design (0.990–1.000 at the time of writing; the start the
/// ascent had before stopped 58–60 % above YT on the continuous designs with complex pairs).
#[test]
fn other_robot_designs_match_or_beat_scipy_yt() {
    let fixture = fixture();
    let expected = fixture["extended_cases"].as_array().unwrap();
    let cases = extended_cases();
    assert_eq!(cases.len(), expected.len());
    let mut ratios: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    for (case, ex) in cases.iter().zip(expected) {
        assert_eq!(ex["label"].as_str().unwrap(), case.label);
        let (k, report) = place(&case.a, &case.b, &case.poles, &PlaceOptions::default())
            .unwrap_or_else(|e| panic!("{}: {e}", case.label));
        let closed = &case.a - &case.b * &k;
        let eig: Vec<Complex<f64>> = closed.complex_eigenvalues().iter().copied().collect();
        let err = pole_error(&eig, &case.poles);
        assert!(err < 1e-10, "{}: pole error {err:e}", case.label);
        let kappa = report.eigenvector_condition;
        let theirs = ex["kappa_x"].as_f64().unwrap();
        assert!(kappa <= 1.02 * theirs, "{}: kappa {kappa:e} against YT {theirs:e}", case.label);
        assert!(report.iterations <= 4, "{}: {} sweeps", case.label, report.iterations);
        let design: Vec<&str> = case.label.split(' ').collect();
        let key = format!("{} {}", design[0], design[3..].join(" "));
        ratios.entry(key).or_default().push(kappa / theirs);
    }
    for (design, r) in ratios {
        let (med, worst) = (median(r.clone()), r.iter().copied().fold(0.0, f64::max));
        println!("{design}: kappa / YT median {med:.4}, worst {worst:.4}");
        assert!(med <= 1.005, "{design}: median kappa ratio {med} to YT above 1.005");
    }
}
