//! Reading the committed lesson fixture (tools/lesson_observer_fixture.py).
#![allow(dead_code)]

use serde_json::Value;

pub struct Lesson {
    pub ad: [[f64; 4]; 4],
    pub bd: [[f64; 2]; 4],
    pub c: [[f64; 4]; 2],
    pub l: [[f64; 2]; 4],
    pub x0: [f64; 4],
    pub steps: usize,
    pub scipy_final_x_true: [f64; 4],
    pub requested_poles: [f64; 4],
}

fn matrix<const R: usize, const C: usize>(v: &Value) -> [[f64; C]; R] {
    let mut out = [[0.0; C]; R];
    let rows = v.as_array().expect("rows");
    assert_eq!(rows.len(), R);
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_array().expect("row");
        assert_eq!(row.len(), C);
        for (j, x) in row.iter().enumerate() {
            out[i][j] = x.as_f64().expect("number");
        }
    }
    out
}

fn vector<const N: usize>(v: &Value) -> [f64; N] {
    let items = v.as_array().expect("vector");
    assert_eq!(items.len(), N);
    let mut out = [0.0; N];
    for (i, x) in items.iter().enumerate() {
        out[i] = x.as_f64().expect("number");
    }
    out
}

pub fn lesson() -> Lesson {
    let text = include_str!("../data/lesson_2dof.json");
    let v: Value = serde_json::from_str(text).expect("fixture parses");
    Lesson {
        ad: matrix(&v["ad"]),
        bd: matrix(&v["bd"]),
        c: matrix(&v["c"]),
        l: matrix(&v["observer_gain"]),
        x0: vector(&v["x0"]),
        steps: v["steps"].as_u64().expect("steps") as usize,
        scipy_final_x_true: vector(&v["scipy_final_x_true"]),
        requested_poles: vector(&v["requested_poles"]),
    }
}

/// Dense row-major `m x`.
pub fn mat_vec<const R: usize, const C: usize>(m: &[[f64; C]; R], x: &[f64; C]) -> [f64; R] {
    let mut out = [0.0; R];
    for i in 0..R {
        for j in 0..C {
            out[i] += m[i][j] * x[j];
        }
    }
    out
}
