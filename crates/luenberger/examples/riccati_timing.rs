//! Times `dare` on the problems of a JSON file written by `tools/bench_riccati.py` and prints the
//! timings (wall and CPU), solutions and residuals as JSON on stdout, so the script can compare against
//! `scipy.linalg.solve_discrete_are` in the same run. Run in release mode:
//! `cargo run --release -p luenberger --example riccati_timing -- cases.json`.

use luenberger::design::dare;
use luenberger::DMatrix;
use serde_json::{json, Value};
use std::time::Instant;

fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("rows");
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect()
}

/// CPU time this process has run, in seconds (Linux `/proc/self/schedstat`, first field, ns);
/// `None` elsewhere. On a loaded machine it counts only the time on a core, not the waiting.
fn cpu_now() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/schedstat").ok()?;
    let ns: f64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

/// Best per-call wall time over 5 batches (each at least ~50 ms) and the mean per-call CPU time
/// over all of them (the scheduler's run-time counter is updated at ticks and switches, so a
/// per-batch minimum of it would be biased low; the total is not).
fn time<F: FnMut()>(mut f: F) -> (f64, Option<f64>) {
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64().max(1e-9);
    let reps = ((0.05 / once).ceil() as usize).clamp(1, 10_000_000);
    let mut best = f64::INFINITY;
    let c0 = cpu_now();
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() / reps as f64);
    }
    let cpu = match (c0, cpu_now()) {
        (Some(c0), Some(c1)) if c1 > c0 => Some((c1 - c0) / (5 * reps) as f64),
        _ => None,
    };
    (best, cpu)
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: riccati_timing CASES.json");
    let text = std::fs::read_to_string(&path).expect("read cases");
    let cases: Value = serde_json::from_str(&text).expect("json");
    let mut out = Vec::new();
    for case in cases.as_array().expect("list") {
        let (a, b, q, r) = (mat(&case["a"]), mat(&case["b"]), mat(&case["q"]), mat(&case["r"]));
        let sol = match dare(&a, &b, &q, &r, None) {
            Ok(s) => s,
            Err(e) => {
                out.push(json!({ "n": case["n"], "error": e.to_string() }));
                continue;
            }
        };
        let (seconds, cpu_seconds) = time(|| {
            std::hint::black_box(dare(std::hint::black_box(&a), &b, &q, &r, None).unwrap());
        });
        out.push(json!({
            "n": case["n"], "seconds": seconds, "cpu_seconds": cpu_seconds, "x": rows(&sol.x), "residual": sol.residual,
            "iterations": sol.iterations, "refinement_steps": sol.refinement_steps,
        }));
    }
    println!("{}", serde_json::to_string(&out).unwrap());
}
