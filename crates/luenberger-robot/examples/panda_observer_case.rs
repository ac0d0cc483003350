//! Writes the Panda observer-gain problem of the `linearize` bench (fingers locked, ZOH at 1 ms,
//! joint-position outputs, 14 distinct real poles 0.80..0.93) as the dual placement problem
//! `(Adᵀ, Cᵀ, poles)` in the JSON format of `luenberger`'s `place_cases` example, so that the
//! placement can be timed and profiled on its own.
//!
//! Usage: `panda_observer_case OUT.json` (also prints the median time of `observer_gain` on it,
//! and the minimum and median time of the whole linearize → ZOH → observer gain pipeline)

use luenberger::discretize::{discretize, Method};
use luenberger_robot::{linearize, load_urdf, LinearizeOptions, ModelOptions, Workspace};
use nalgebra::{DMatrix, DVector};

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).ok_or("usage: panda_observer_case OUT.json")?;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/robots/panda.urdf");
    let text = std::fs::read_to_string(path)?;
    let opts = ModelOptions {
        joints: Some((1..=7).map(|i| format!("panda_joint{i}")).collect()),
        ..ModelOptions::default()
    };
    let model_urdf = load_urdf(&text, &opts)?;
    let model = &model_urdf;
    let mut ws = Workspace::new(model);
    let q = DVector::from_vec(vec![0.1, -0.6, 0.2, -2.2, 0.3, 1.6, 0.7]);
    let n = model.dof();
    let lin = linearize(model, &mut ws, &q, &LinearizeOptions::default())?;
    let d = discretize(&lin.system, 1e-3, Method::Zoh)?;
    let poles: Vec<[f64; 2]> = (0..2 * n).map(|k| [0.80 + 0.01 * k as f64, 0.0]).collect();
    let case = serde_json::json!([{
        "a": rows(&d.a().transpose()),
        "b": rows(&d.c().transpose()),
        "poles": poles,
    }]);
    std::fs::write(&out, serde_json::to_string(&case)?)?;
    // The same design through `observer_gain`, timed (median of 201) for comparison with
    // `place_cases` on the written file.
    let model = luenberger::StateSpace::Discrete(d);
    let cpoles: Vec<luenberger::Complex<f64>> =
        poles.iter().map(|p| luenberger::Complex::new(p[0], p[1])).collect();
    let mut times = Vec::new();
    let mut design = None;
    for _ in 0..201 {
        let t0 = std::time::Instant::now();
        let r = luenberger::observer_gain(
            &model,
            &cpoles,
            luenberger::ObserverForm::Predictor,
            &luenberger::PlaceOptions::default(),
        )?;
        times.push(t0.elapsed().as_secs_f64());
        design = Some(r);
    }
    times.sort_by(f64::total_cmp);
    if let Some(d) = design {
        println!(
            "observer_gain: median {:.1} us, {} sweeps, kappa {:.4e}, pole error {:.2e}, warnings {:?}",
            times[times.len() / 2] * 1e6,
            d.report.iterations,
            d.report.eigenvector_condition,
            d.report.max_relative_pole_error,
            d.report.warnings
        );
    }
    // The whole per-operating-point pipeline (linearize → ZOH → observer gain), as in the
    // `linearize` bench; minimum and median of 2001 calls (the minimum is the figure least
    // disturbed by other load on a shared machine).
    let mut times = Vec::new();
    for _ in 0..2001 {
        let t0 = std::time::Instant::now();
        let lin = linearize(&model_urdf, &mut ws, &q, &LinearizeOptions::default())?;
        let d = luenberger::StateSpace::Discrete(discretize(&lin.system, 1e-3, Method::Zoh)?);
        let r = luenberger::observer_gain(
            &d,
            &cpoles,
            luenberger::ObserverForm::Predictor,
            &luenberger::PlaceOptions::default(),
        )?;
        times.push(t0.elapsed().as_secs_f64());
        std::hint::black_box(r);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "pipeline linearize -> ZOH -> observer_gain: min {:.1} us, median {:.1} us",
        times[0] * 1e6,
        times[times.len() / 2] * 1e6
    );
    Ok(())
}
