//! URDF linearization from Python: the typed [`Linearization`] with numpy arrays, no serialization.

use crate::results::Linearization;
use crate::LuenbergerError;
use pyo3::prelude::*;

/// Linearizes a URDF robot at (q0, qd0, tau0).
#[pyfunction]
#[pyo3(signature = (path, q0, qd0, tau0, joints, lock, measured, mimic, gravity, damping))]
#[allow(clippy::too_many_arguments)]
pub fn linearize_urdf(
    py: Python<'_>,
    path: std::path::PathBuf,
    q0: Vec<f64>,
    qd0: Option<Vec<f64>>,
    tau0: Option<Vec<f64>>,
    joints: Option<Vec<String>>,
    lock: Option<Vec<(String, f64)>>,
    measured: Option<Vec<String>>,
    mimic: &str,
    gravity: Option<[f64; 3]>,
    damping: &str,
) -> PyResult<Linearization> {
    use luenberger_robot::{Damping, LinearizeOptions, MimicMode, ModelOptions, Workspace};
    let mimic = match mimic {
        "follow" => MimicMode::Follow,
        "lock" => MimicMode::Lock,
        other => {
            return Err(LuenbergerError::new_err(format!(
                "unknown mimic mode `{other}`; expected follow or lock"
            )))
        }
    };
    let damping = match damping {
        "viscous" => Damping::Viscous,
        "rigid_body" | "none" => Damping::RigidBody,
        other => {
            return Err(LuenbergerError::new_err(format!(
                "unknown damping `{other}`; expected viscous or rigid_body"
            )))
        }
    };
    let mut model_opts =
        ModelOptions { joints, lock: lock.unwrap_or_default(), mimic, ..ModelOptions::default() };
    if let Some(g) = gravity {
        model_opts.gravity = g;
    }
    let lin = py.detach(|| {
        let model = luenberger_robot::load_urdf_file(&path, &model_opts)?;
        let mut ws = Workspace::new(&model);
        let opts = LinearizeOptions {
            qd0: qd0.map(luenberger::DVector::from_vec),
            tau0: tau0.map(luenberger::DVector::from_vec),
            measured,
            damping,
        };
        luenberger_robot::linearize(&model, &mut ws, &luenberger::DVector::from_vec(q0), &opts)
    });
    let lin = lin.map_err(|e| LuenbergerError::new_err(e.to_string()))?;
    Linearization::new(py, lin)
}

/// For `tools/bench_python.py`: seconds per call of what `linearize_urdf` runs in Rust (load the
/// URDF file, then linearize at `q0` with default options) over `reps` calls, timed inside Rust.
/// The binding's overhead is `linearize_urdf`'s per-call time minus this, in the same process.
#[pyfunction]
pub fn _bench_linearize_rust(path: std::path::PathBuf, q0: Vec<f64>, reps: usize) -> PyResult<f64> {
    use luenberger_robot::{LinearizeOptions, ModelOptions, Workspace};
    let q0 = luenberger::DVector::from_vec(q0);
    let reps = reps.max(1);
    let start = std::time::Instant::now();
    for _ in 0..reps {
        let model = luenberger_robot::load_urdf_file(&path, &ModelOptions::default())
            .map_err(|e| LuenbergerError::new_err(e.to_string()))?;
        let mut ws = Workspace::new(&model);
        let lin = luenberger_robot::linearize(&model, &mut ws, &q0, &LinearizeOptions::default())
            .map_err(|e| LuenbergerError::new_err(e.to_string()))?;
        std::hint::black_box(lin);
    }
    Ok(start.elapsed().as_secs_f64() / reps as f64)
}
