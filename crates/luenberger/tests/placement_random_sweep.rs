//! Random-system sweep (issue 3): 500 controllable systems with n = 4..30 and 20 with
//! n = 50..100, m from 1 to n/2, fixed seeds (generator shared with `tools/placement_cases.py`).
//! Checks every pole within 1e-8·max(1, |λ|) where the problem is well conditioned, and the
//! median κ(X) against scipy's YT numbers committed in `tests/data/random_sweep_scipy_yt_*.json`
//! (generated once by `tools/scipy_yt_sweep.py`; CI does not run Python).
mod common;

use common::{make_case, sweep_cases};
use luenberger::{place, PlaceOptions};
use serde_json::Value;

struct Row {
    kappa_ours: f64,
    kappa_scipy: f64,
    err: f64,
    sweeps: usize,
}

fn load(name: &str) -> Value {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

fn run(cases: &[(u64, usize, usize)], fixture: &Value) -> Vec<Row> {
    let expected = fixture["cases"].as_array().unwrap();
    assert_eq!(expected.len(), cases.len());
    let mut rows = Vec::new();
    for (&(seed, n, m), ex) in cases.iter().zip(expected) {
        assert_eq!(ex["seed"].as_u64().unwrap(), seed);
        let (a, b, poles) = make_case(seed, n, m);
        // Same matrices as the Python side (the sums differ only by summation order).
        assert!(
            (a.sum() - ex["a_sum"].as_f64().unwrap()).abs() < 1e-12 * (n * n) as f64,
            "seed {seed}: generator out of sync"
        );
        assert!(
            (b.sum() - ex["b_sum"].as_f64().unwrap()).abs() < 1e-12 * (n * m) as f64,
            "seed {seed}: generator out of sync"
        );
        let (_, rep) = place(&a, &b, &poles, &PlaceOptions::default()).unwrap();
        let kappa = rep.eigenvector_condition;
        // Well conditioned: the pole error bound eps·κ·‖A−BK‖ stays far below 1e-8.
        if kappa < 1e5 {
            assert!(
                rep.max_relative_pole_error <= 1e-8,
                "seed {seed} (n={n}, m={m}): pole error {:e} with kappa {kappa:e}",
                rep.max_relative_pole_error
            );
        }
        rows.push(Row {
            kappa_ours: kappa,
            kappa_scipy: ex["kappa_x"].as_f64().unwrap(),
            err: rep.max_relative_pole_error,
            sweeps: rep.iterations,
        });
    }
    rows
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let k = v.len();
    if k % 2 == 1 {
        v[k / 2]
    } else {
        0.5 * (v[k / 2 - 1] + v[k / 2])
    }
}

fn summarize(label: &str, rows: &[Row]) {
    let ours = median(rows.iter().map(|r| r.kappa_ours).collect());
    let theirs = median(rows.iter().map(|r| r.kappa_scipy).collect());
    let ratio = median(rows.iter().map(|r| r.kappa_ours / r.kappa_scipy).collect());
    let better = rows.iter().filter(|r| r.kappa_ours <= r.kappa_scipy * (1.0 + 1e-9)).count();
    let worst_err = rows.iter().filter(|r| r.kappa_ours < 1e5).map(|r| r.err).fold(0.0, f64::max);
    let sweeps = rows.iter().map(|r| r.sweeps).sum::<usize>() as f64 / rows.len().max(1) as f64;
    println!(
        "{label}: {} cases, median kappa ours {ours:.4e}, scipy YT {theirs:.4e}, median ratio {ratio:.4}, ours <= scipy in {better}, worst well-conditioned pole error {worst_err:.2e}, mean sweeps {sweeps:.2}",
        rows.len()
    );
    assert!(ours <= theirs, "{label}: median kappa {ours:e} worse than scipy YT {theirs:e}");
}

#[test]
fn random_sweep_n4_to_30_matches_or_beats_scipy_yt() {
    let (small, _) = sweep_cases();
    let rows = run(&small, &load("random_sweep_scipy_yt_small.json"));
    summarize("n = 4..30", &rows);
}

/// About 0.1 s per case at the test profile (2.3 s for the 20 cases on the shared machine).
#[test]
fn random_sweep_n50_to_100_matches_or_beats_scipy_yt() {
    let (_, large) = sweep_cases();
    let rows = run(&large, &load("random_sweep_scipy_yt_large.json"));
    summarize("n = 50..100", &rows);
}
