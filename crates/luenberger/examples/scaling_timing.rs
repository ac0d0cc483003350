//! Times the analyses and placements on the problems of a JSON file written by
//! `tools/bench_scaling.py` and prints one JSON record per problem on stdout (wall and CPU
//! seconds, the verdict or the placement accuracy), so that the script can compare against SLICOT
//! and scipy in the same run. Run in release mode:
//! `cargo run --release -p luenberger --example scaling_timing -- cases.json`.
//!
//! Each case: `{"n", "kind", "a", "b", "c", "poles"}` with `kind` one of `observability`,
//! `controllability`, `place_robust`, `place_schur`; `poles` as `[[re, im], …]`.

use luenberger::analysis::{controllability, observability, AnalysisOptions};
use luenberger::design::{place, PlaceOptions, PlacementMethod};
use luenberger::{Complex, ContinuousStateSpace, DMatrix};
use serde_json::{json, Value};
use std::time::Instant;

fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("rows");
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// CPU time of this process (user + system), seconds, from `/proc/self/stat` where there is one.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else { return f64::NAN };
    let Some(rest) = stat.rsplit(')').next() else { return f64::NAN };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // Fields 14 and 15 of stat (utime, stime) are the 12th and 13th after the command name.
    let ticks: f64 =
        fields.get(11..13).map_or(f64::NAN, |f| f.iter().filter_map(|x| x.parse::<f64>().ok()).sum());
    ticks / 100.0
}

fn main() {
    let path = std::env::args().nth(1).expect("usage: scaling_timing CASES.json");
    let text = std::fs::read_to_string(&path).expect("read cases");
    let cases: Value = serde_json::from_str(&text).expect("json");
    let mut out = Vec::new();
    for case in cases.as_array().expect("list") {
        let (a, b, c) = (mat(&case["a"]), mat(&case["b"]), mat(&case["c"]));
        let kind = case["kind"].as_str().expect("kind").to_string();
        let sys = ContinuousStateSpace::new(a.clone(), b.clone(), c, None).expect("model");
        let poles: Vec<Complex<f64>> = case["poles"]
            .as_array()
            .map(|p| p.iter().map(|z| Complex::new(z[0].as_f64().unwrap(), z[1].as_f64().unwrap())).collect())
            .unwrap_or_default();
        let (cpu0, t0) = (cpu_seconds(), Instant::now());
        let record = match kind.as_str() {
            "observability" | "controllability" => {
                let r = if kind == "observability" {
                    observability(&sys, &AnalysisOptions::default())
                } else {
                    controllability(&sys, &AnalysisOptions::default())
                };
                match r {
                    Ok(r) => json!({ "holds": r.holds, "min_mode_sigma": r.min_mode_sigma,
                                     "staircase_order": r.staircase_order, "status": format!("{:?}", r.status) }),
                    Err(e) => json!({ "error": e.to_string() }),
                }
            }
            "place_robust" | "place_schur" => {
                let method =
                    if kind == "place_robust" { PlacementMethod::Robust } else { PlacementMethod::Schur };
                match place(&a, &b, &poles, &PlaceOptions::with_method(method)) {
                    Ok((_, r)) => json!({ "pole_error": r.max_relative_pole_error,
                                          "condition": r.eigenvector_condition,
                                          "status": format!("{:?}", r.status) }),
                    Err(e) => json!({ "error": e.to_string() }),
                }
            }
            other => json!({ "error": format!("unknown kind {other}") }),
        };
        let (seconds, cpu) = (t0.elapsed().as_secs_f64(), cpu_seconds() - cpu0);
        let mut record = record;
        record["n"] = case["n"].clone();
        record["kind"] = json!(kind);
        record["seconds"] = json!(seconds);
        record["cpu_seconds"] = json!(cpu);
        eprintln!("{kind} n={} {seconds:.3} s", case["n"]);
        out.push(record);
    }
    println!("{}", serde_json::to_string(&out).unwrap());
}
