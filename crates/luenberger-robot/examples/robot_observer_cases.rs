//! Writes the robot observer-gain problems of `tests/common/observer_cases.rs` (Panda, UR5,
//! double pendulum; 8 configurations; real, complex-pair and slow real poles) as dual placement
//! problems `(Adᵀ, Cᵀ, poles)` with a `label`, in the JSON format of `luenberger`'s
//! `place_cases` example. `tools/gen_robot_observer_yt.py` runs scipy's YT on them for the
//! `observer_design` test's fixture; `place_cases OUT.json 21` times our placement on them.
//!
//! Usage: `robot_observer_cases OUT.json`

#[path = "../tests/common/observer_cases.rs"]
mod observer_cases;

use nalgebra::DMatrix;

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).ok_or("usage: robot_observer_cases OUT.json")?;
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/robots");
    let cases: Vec<serde_json::Value> = observer_cases::observer_cases(&dir)
        .iter()
        .map(|c| {
            serde_json::json!({
                "label": c.label,
                "a": rows(&c.model.a().transpose()),
                "b": rows(&c.model.c().transpose()),
                "poles": c.poles.iter().map(|p| [p.re, p.im]).collect::<Vec<_>>(),
            })
        })
        .collect();
    std::fs::write(&out, serde_json::to_string(&cases)?)?;
    println!("{} problems written to {out}", cases.len());
    Ok(())
}
