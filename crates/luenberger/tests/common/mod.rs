//! Helpers shared by the integration tests: fixture loading and matrix comparison.
#![allow(dead_code)]

use nalgebra::DMatrix;
use serde_json::Value;

/// Reads `tests/data/<name>` as JSON.
pub fn fixture(name: &str) -> Value {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path} is not JSON: {e}"))
}

/// A matrix from a JSON list of rows.
pub fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("list of rows");
    let nr = rows.len();
    let nc = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(nr, nc, |i, j| rows[i][j])
}

/// Largest absolute entry.
pub fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |acc: f64, x| acc.max(x.abs()))
}

/// `max |x − r| / max |r|` (absolute when `r = 0`).
pub fn rel_max(x: &DMatrix<f64>, r: &DMatrix<f64>) -> f64 {
    assert_eq!(x.shape(), r.shape(), "shapes differ");
    let scale = max_abs(r);
    let diff = max_abs(&(x - r));
    if scale == 0.0 {
        diff
    } else {
        diff / scale
    }
}

/// 1-norm relative error `‖x − r‖₁ / ‖r‖₁`.
pub fn rel1(x: &DMatrix<f64>, r: &DMatrix<f64>) -> f64 {
    let n1 = |m: &DMatrix<f64>| {
        m.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
    };
    n1(&(x - r)) / n1(r)
}
