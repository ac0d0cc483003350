//! Writes robot placement problems in the JSON format of `luenberger`'s `place_cases` example
//! (`[{"label", "a", "b", "poles"}, ..]`).
//!
//! * Default: the observer-gain problems of `tests/common/observer_cases.rs` (Panda, UR5, double
//!   pendulum; 8 configurations; real, complex-pair and slow real poles; ZOH), as dual problems
//!   `(Adᵀ, Cᵀ, poles)`. `tools/gen_robot_observer_yt.py` runs scipy's YT on them for the
//!   `observer_design` test's fixture.
//! * `--extended`: the other designs of `extended_cases` in the same file (continuous observers,
//!   continuous and discrete state feedback, current-form observers on the Panda and the UR5),
//!   as placement problems `(A, B, poles)`; the same script runs YT on them too.
//!
//! `place_cases OUT.json 21` then times our placement on them and prints κ(X) and the sweeps.
//!
//! Usage: `robot_observer_cases OUT.json [--extended]`

#[path = "../tests/common/mod.rs"]
mod common;

use common::observer_cases;

use luenberger::Complex;
use nalgebra::DMatrix;
use serde_json::{json, Value};

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
}

fn case(label: String, a: &DMatrix<f64>, b: &DMatrix<f64>, poles: &[Complex<f64>]) -> Value {
    json!({
        "label": label,
        "a": rows(a),
        "b": rows(b),
        "poles": poles.iter().map(|p| [p.re, p.im]).collect::<Vec<_>>(),
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).ok_or("usage: robot_observer_cases OUT.json [--extended]")?;
    let cases: Vec<Value> = if args.iter().any(|a| a == "--extended") {
        observer_cases::extended_cases().iter().map(|c| case(c.label.clone(), &c.a, &c.b, &c.poles)).collect()
    } else {
        observer_cases::observer_cases()
            .iter()
            .map(|c| case(c.label.clone(), &c.model.a().transpose(), &c.model.c().transpose(), &c.poles))
            .collect()
    };
    std::fs::write(out, serde_json::to_string(&cases)?)?;
    println!("{} problems written to {out}", cases.len());
    Ok(())
}
