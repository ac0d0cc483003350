//! Runs `place` on problems from a JSON file and prints, per problem, the median wall time, the
//! pole error, κ(X), the iteration count and the method as JSON lines. Used by
//! `tools/compare_place.py` (which runs scipy/python-control/slycot on the same problems in the
//! same run) and for tuning.
//!
//! Input: `[{"a": [[..]], "b": [[..]], "poles": [[re, im], ..]}, ..]`.
//! Run: `cargo run --release -p luenberger --example place_cases -- FILE [REPEATS] [METHOD] [TOL] [MAXIT]`

use luenberger::{place, Complex, DMatrix, PlaceOptions, PlacementMethod};
use std::time::Instant;

fn rows(v: &serde_json::Value) -> DMatrix<f64> {
    let r: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap_or_default();
    let nc = r.first().map_or(0, Vec::len);
    DMatrix::from_fn(r.len(), nc, |i, j| r[i][j])
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(path) = args.get(1) else {
        eprintln!("usage: place_cases FILE [REPEATS] [METHOD] [TOL] [MAXIT]");
        std::process::exit(2);
    };
    let repeats: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(5).max(1);
    let mut opts = PlaceOptions::default();
    if let Some(m) = args.get(3) {
        opts.method = m.parse::<PlacementMethod>().unwrap_or_else(|e| {
            eprintln!("{e}");
            std::process::exit(2)
        });
    }
    if let Some(t) = args.get(4).and_then(|s| s.parse().ok()) {
        opts.relative_tolerance = t;
    }
    if let Some(k) = args.get(5).and_then(|s| s.parse().ok()) {
        opts.max_iterations = k;
    }
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| {
        eprintln!("{path}: {e}");
        std::process::exit(2)
    });
    let cases: Vec<serde_json::Value> = serde_json::from_str(&text).unwrap_or_default();
    for (i, case) in cases.iter().enumerate() {
        let a = rows(&case["a"]);
        let b = rows(&case["b"]);
        let poles: Vec<Complex<f64>> = serde_json::from_value::<Vec<[f64; 2]>>(case["poles"].clone())
            .unwrap_or_default()
            .into_iter()
            .map(|[re, im]| Complex::new(re, im))
            .collect();
        let mut times = Vec::with_capacity(repeats);
        let mut last = None;
        for _ in 0..repeats {
            let t0 = Instant::now();
            let r = place(&a, &b, &poles, &opts);
            times.push(t0.elapsed().as_secs_f64());
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        let out = match last {
            Some(Ok((_, rep))) => serde_json::json!({
                "case": i, "seconds": median, "max_relative_pole_error": rep.max_relative_pole_error,
                "kappa": rep.eigenvector_condition, "iterations": rep.iterations,
                "method": format!("{:?}", rep.method), "warnings": rep.warnings,
            }),
            Some(Err(e)) => serde_json::json!({"case": i, "error": e.to_string()}),
            None => serde_json::json!({"case": i, "error": "not run"}),
        };
        println!("{out}");
    }
}
