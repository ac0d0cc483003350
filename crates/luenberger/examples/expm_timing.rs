//! Times `expm` and ZOH `discretize` on the matrices of a JSON file written by
//! `tools/bench_expm_vs_scipy.py`, and prints the timings and results as JSON on stdout, so the
//! script can compare against scipy in the same run. Run in release mode:
//! `cargo run --release -p luenberger --example expm_timing -- cases.json`.

use luenberger::discretize::expm;
use luenberger::discretize::{discretize, Method};
use luenberger::{ContinuousStateSpace, DMatrix};
use serde_json::{json, Value};
use std::time::Instant;

fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("rows");
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| m.row(i).iter().copied().collect()).collect()
}

/// Best per-call time (seconds) over 7 batches, each batch at least ~20 ms.
fn time<F: FnMut()>(mut f: F) -> f64 {
    let start = Instant::now();
    f();
    let once = start.elapsed().as_secs_f64().max(1e-9);
    let reps = ((0.02 / once).ceil() as usize).clamp(1, 1_000_000);
    let mut best = f64::INFINITY;
    for _ in 0..7 {
        let t = Instant::now();
        for _ in 0..reps {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64() / reps as f64);
    }
    best
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: expm_timing CASES.json");
    let text = std::fs::read_to_string(&path).expect("read cases");
    let cases: Value = serde_json::from_str(&text).expect("json");
    let mut out = Vec::new();
    for case in cases.as_array().expect("list") {
        let a = mat(&case["a"]);
        let e = expm(&a).expect("expm");
        let t_expm = time(|| {
            std::hint::black_box(expm(std::hint::black_box(&a)).unwrap());
        });
        let b = mat(&case["b"]);
        let c = mat(&case["c"]);
        let ts = case["ts"].as_f64().unwrap();
        let sys = ContinuousStateSpace::new(a.clone(), b, c, None).unwrap();
        let d = discretize(&sys, ts, Method::Zoh).unwrap();
        let t_zoh = time(|| {
            std::hint::black_box(discretize(std::hint::black_box(&sys), ts, Method::Zoh).unwrap());
        });
        out.push(json!({
            "n": case["n"], "expm_seconds": t_expm, "zoh_seconds": t_zoh,
            "expm": rows(&e), "ad": rows(d.a()), "bd": rows(d.b()),
        }));
    }
    println!("{}", serde_json::to_string(&out).unwrap());
}
