//! Writes robot placement problems in the JSON format of `luenberger`'s `place_cases` example
//! (`[{"label", "a", "b", "poles"}, ..]`).
//!
//! * Default: the observer-gain problems of `tests/common/observer_cases.rs` (Panda, UR5, double
//!   pendulum; 8 configurations; real, complex-pair and slow real poles; ZOH), as dual problems
//!   `(Adᵀ, Cᵀ, poles)`. `tools/gen_robot_observer_yt.py` runs scipy's YT on them for the
//!   `observer_design` test's fixture.
//! * `--extended`: other designs on the Panda (fingers locked) and the UR5 at 4 configurations
//!   each: continuous-time observers (`(Aᵀ, Cᵀ)`, real poles −20, −30, … and complex pairs
//!   `ω (−0.7 ± 0.714 i)`, ω = 10, 15, …), continuous and discrete (ZOH, 1 ms) state feedback
//!   with complex pairs, and the discrete current-form observer (`(Adᵀ, (C Ad)ᵀ)`, poles 0.80..).
//!
//! `place_cases OUT.json 21` then times our placement on them and prints κ(X) and the sweeps.
//!
//! Usage: `robot_observer_cases OUT.json [--extended]`

#[path = "../tests/common/observer_cases.rs"]
mod observer_cases;

use luenberger::discretize::{discretize, Method};
use luenberger::Complex;
use luenberger_robot::{linearize, load_urdf_file, LinearizeOptions, ModelOptions, Workspace};
use nalgebra::{DMatrix, DVector};
use serde_json::{json, Value};
use std::path::Path;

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

fn extended(dir: &Path) -> Result<Vec<Value>, Box<dyn std::error::Error>> {
    let mut out = Vec::new();
    let robots: [(&str, Option<Vec<String>>); 2] =
        [("panda", Some((1..=7).map(|i| format!("panda_joint{i}")).collect())), ("ur5", None)];
    for (name, joints) in robots {
        let model = load_urdf_file(
            dir.join(format!("{name}.urdf")),
            &ModelOptions { joints, ..ModelOptions::default() },
        )?;
        let mut ws = Workspace::new(&model);
        let n = model.dof();
        for config in 0..4 {
            let q = DVector::from_fn(n, |i, _| ((i * 7 + config * 3) as f64 * 0.37).sin());
            let lin = linearize(&model, &mut ws, &q, &LinearizeOptions::default())?;
            let (a, b, c) = (lin.system.a(), lin.system.b(), lin.system.c());
            let real: Vec<Complex<f64>> =
                (0..2 * n).map(|k| Complex::new(-20.0 - 10.0 * k as f64, 0.0)).collect();
            let pairs = |dt: Option<f64>| -> Vec<Complex<f64>> {
                (0..n)
                    .flat_map(|k| {
                        let w = if dt.is_some() { 20.0 } else { 10.0 } + 5.0 * k as f64;
                        let s = Complex::new(-0.7 * w, 0.714 * w);
                        let p = dt.map_or(s, |h| (s * h).exp());
                        [p, p.conj()]
                    })
                    .collect()
            };
            let tag = |what: &str| format!("{name} config {config} {what}");
            out.push(case(tag("continuous observer real"), &a.transpose(), &c.transpose(), &real));
            out.push(case(tag("continuous observer pairs"), &a.transpose(), &c.transpose(), &pairs(None)));
            out.push(case(tag("continuous feedback pairs"), a, b, &pairs(None)));
            let d = discretize(&lin.system, 1e-3, Method::Zoh)?;
            out.push(case(tag("discrete feedback pairs"), d.a(), d.b(), &pairs(Some(1e-3))));
            let z: Vec<Complex<f64>> =
                (0..2 * n).map(|k| Complex::new(0.80 + 0.01 * k as f64, 0.0)).collect();
            out.push(case(
                tag("discrete current-form observer real"),
                &d.a().transpose(),
                &(d.c() * d.a()).transpose(),
                &z,
            ));
        }
    }
    Ok(out)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let out = args.get(1).ok_or("usage: robot_observer_cases OUT.json [--extended]")?;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/robots");
    let cases: Vec<Value> = if args.iter().any(|a| a == "--extended") {
        extended(&dir)?
    } else {
        observer_cases::observer_cases(&dir)
            .iter()
            .map(|c| case(c.label.clone(), &c.model.a().transpose(), &c.model.c().transpose(), &c.poles))
            .collect()
    };
    std::fs::write(out, serde_json::to_string(&cases)?)?;
    println!("{} problems written to {out}", cases.len());
    Ok(())
}
