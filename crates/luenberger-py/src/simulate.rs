//! Closed-loop simulation from Python (issue #12): an observer designed on a discrete linear
//! model runs in the deployed runtime (`luenberger::simulate_plant`) against the design model
//! itself or a continuous linear plant integrated with ZOH inputs, through an encoder model
//! (quantization, seeded noise, delay). Trajectories go out as numpy arrays, the metrics as a
//! dict; the Python layer (`luenberger.simulate`) wraps them in `SimulationResult`.

use crate::design::{dmat, In2};
use crate::{err, LuenbergerError};
use luenberger::verify::{ContinuousLinearPlant, DiscreteLinearPlant, Plant, RunStatus, Trajectory};
use luenberger::{
    observer_gain, simulate_plant, Complex, ContinuousStateSpace, DVector, DiscreteStateSpace, Encoder,
    ObserverForm, PlaceOptions, SimulationOptions, StateSpace,
};
use numpy::ndarray::Array2;
use numpy::{Complex64, IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn traj<'py>(py: Python<'py>, t: &Trajectory) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let a = Array2::from_shape_vec((t.rows(), t.width), t.data.clone())
        .map_err(|e| LuenbergerError::new_err(format!("internal: trajectory shape: {e}")))?;
    Ok(a.into_pyarray(py))
}

fn vector(what: &str, v: Option<Vec<f64>>) -> PyResult<Option<DVector<f64>>> {
    match v {
        None => Ok(None),
        Some(v) => {
            if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
                return Err(LuenbergerError::new_err(format!("{what} has a non-finite entry {x} at {i}")));
            }
            Ok(Some(DVector::from_vec(v)))
        }
    }
}

/// Designs the observer for `poles` on the discrete model `(a, b, c, d, dt)` and runs it in the
/// deployed runtime against the plant for `steps` periods; see `luenberger.simulate`.
#[pyfunction]
#[pyo3(signature = (a, b, c, d, dt, poles, form, method, x0, steps, xhat0, u, plant, counts_per_revolution, noise_std, seed, delay))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    a: In2<'py>,
    b: In2<'py>,
    c: In2<'py>,
    d: In2<'py>,
    dt: f64,
    poles: Bound<'py, PyArray1<Complex64>>,
    form: &str,
    method: &str,
    x0: Vec<f64>,
    steps: usize,
    xhat0: Option<Vec<f64>>,
    u: Option<Vec<f64>>,
    plant: Option<(In2<'py>, In2<'py>, In2<'py>, In2<'py>)>,
    counts_per_revolution: Option<f64>,
    noise_std: f64,
    seed: u64,
    delay: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let sys = DiscreteStateSpace::new(dmat(&a), dmat(&b), dmat(&c), Some(dmat(&d)), dt).map_err(err)?;
    let form = match form {
        "predictor" => ObserverForm::Predictor,
        "current" => ObserverForm::Current,
        other => {
            return Err(LuenbergerError::new_err(format!(
                "form must be predictor or current, got {other:?}"
            )));
        }
    };
    let method: luenberger::PlacementMethod = method.parse().map_err(err)?;
    let p: Vec<Complex<f64>> = poles.to_owned_array().iter().map(|z| Complex::new(z.re, z.im)).collect();
    let options = PlaceOptions::with_method(method);
    let observer = observer_gain(&StateSpace::Discrete(sys.clone()), &p, form, &options).map_err(err)?;
    let x0 = vector("x0", Some(x0))?.unwrap_or_default();
    let mut sim = SimulationOptions::new(steps, x0);
    sim.xhat0 = vector("xhat0", xhat0)?;
    sim.input = vector("u", u)?;
    sim.encoder = Encoder { counts_per_revolution, noise_std, delay, seed };
    let mut plant: Box<dyn Plant> = match plant {
        None => Box::new(DiscreteLinearPlant::new(&sys)),
        Some((pa, pb, pc, pd)) => {
            let cont =
                ContinuousStateSpace::new(dmat(&pa), dmat(&pb), dmat(&pc), Some(dmat(&pd))).map_err(err)?;
            Box::new(ContinuousLinearPlant::new(&cont, dt).map_err(err)?)
        }
    };
    let r = simulate_plant(plant.as_mut(), &observer, None, &sim, None).map_err(err)?;

    let out = PyDict::new(py);
    let times: Vec<f64> = (0..r.steps_run).map(|k| k as f64 * r.ts).collect();
    out.set_item("times", times.into_pyarray(py))?;
    out.set_item("states", traj(py, &r.states)?)?;
    out.set_item("estimates", traj(py, &r.estimates)?)?;
    out.set_item("measurements", traj(py, &r.measurements)?)?;
    out.set_item("inputs", traj(py, &r.inputs)?)?;
    out.set_item("fd_velocity", traj(py, &r.fd_velocity)?)?;
    out.set_item("filtered_velocity", traj(py, &r.filtered_velocity)?)?;
    out.set_item("error_norms", r.error_norms.clone().into_pyarray(py))?;
    out.set_item("gain", crate::to_py(py, &observer.gain))?;
    out.set_item("dt", r.ts)?;
    out.set_item("steps_run", r.steps_run)?;
    match r.status {
        RunStatus::Completed => out.set_item("status", "completed")?,
        RunStatus::Diverged { step, norm } => {
            out.set_item("status", "diverged")?;
            out.set_item("diverged_step", step)?;
            out.set_item("diverged_norm", norm)?;
        }
    }
    let m = PyDict::new(py);
    let mt = &r.metrics;
    m.set_item("initial_error", mt.initial_error)?;
    m.set_item("final_error", mt.final_error)?;
    m.set_item("settling_steps", mt.settling_steps)?;
    m.set_item("peak_amplification", mt.peak_amplification)?;
    m.set_item("steady_state_error", mt.steady_state_error)?;
    m.set_item("filter_bandwidth", mt.filter_bandwidth)?;
    m.set_item("rms_from", mt.rms_from)?;
    let rows = pyo3::types::PyList::empty(py);
    for v in &mt.velocity_rms {
        let row = PyDict::new(py);
        row.set_item("output", v.output)?;
        row.set_item("state", v.state)?;
        row.set_item("observer", v.observer)?;
        row.set_item("finite_difference", v.finite_difference)?;
        row.set_item("filtered", v.filtered)?;
        rows.append(row)?;
    }
    m.set_item("velocity_rms", rows)?;
    out.set_item("metrics", m)?;
    out.set_item("warnings", r.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>())?;
    Ok(out)
}
