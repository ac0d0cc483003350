//! Times the closed-loop simulation of the nonlinear Panda (fingers locked) for
//! `tools/bench_simulate.py`: 10 s at 1 kHz, RK4 with one sub-step, the deployed observer-based
//! controller in the loop. Prints JSON: the best time of a number of runs, the designs (so the
//! Python side runs the identical loop) and the final state (so both sides can be compared).
//!
//! Run: `cargo run --release -p luenberger-robot --example time_simulate -- [--repeat N]`

use luenberger::discretize::{discretize, Method};
use luenberger::{
    observer_gain, simulate_plant, state_feedback, Complex, Mismatch, ObserverForm, PlaceOptions,
    SimulationOptions, StateSpace,
};
use luenberger_robot::{linearize, load_urdf_file, LinearizeOptions, ModelOptions, RobotPlant, Workspace};
use nalgebra::{DMatrix, DVector};
use std::time::Instant;

const TS: f64 = 0.001;
const STEPS: usize = 10_000;

fn rows(m: &DMatrix<f64>) -> Vec<Vec<f64>> {
    (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect()).collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let repeat = args
        .iter()
        .position(|a| a == "--repeat")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or(10);
    let opts = ModelOptions {
        joints: Some((1..=7).map(|i| format!("panda_joint{i}")).collect()),
        ..ModelOptions::default()
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/robots/panda.urdf");
    let model = load_urdf_file(path, &opts).expect("the Panda URDF ships with the crate");
    let q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let mut ws = Workspace::new(&model);
    let lin = linearize(&model, &mut ws, &DVector::from_column_slice(&q0), &LinearizeOptions::default())
        .expect("the ready pose linearizes");
    let sys = discretize(&lin.system, TS, Method::Zoh).expect("ZOH");
    let disc = StateSpace::Discrete(sys.clone());
    let z = |s: f64| Complex::new((s * TS).exp(), 0.0);
    let obs_poles: Vec<Complex<f64>> = (0..14).map(|i| z(-50.0 - 5.0 * i as f64)).collect();
    let ctl_poles: Vec<Complex<f64>> = (0..14).map(|i| z(-10.0 - i as f64)).collect();
    let o = PlaceOptions::default();
    let observer = observer_gain(&disc, &obs_poles, ObserverForm::Predictor, &o).expect("observer");
    let controller = state_feedback(&disc, &ctl_poles, &o).expect("controller");
    let mut x0 = DVector::zeros(14);
    for i in 0..7 {
        x0[i] = q0[i] + 0.01 * (i as f64 - 3.0);
    }
    let sim = SimulationOptions::new(STEPS, x0.clone());
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeat {
        let t = Instant::now();
        let mut plant = RobotPlant::new(&model, None, TS, 1, &Mismatch::exact()).expect("plant");
        let r = simulate_plant(&mut plant, &observer, Some(&controller), &sim, None).expect("run");
        best = best.min(t.elapsed().as_secs_f64());
        last = Some((r, plant));
    }
    let (r, plant) = last.expect("at least one run");
    use luenberger::Plant;
    let op = sys.operating_point().expect("linearized models carry their point");
    let out = serde_json::json!({
        "steps": STEPS,
        "ts": TS,
        "repeat": repeat,
        "best_s": best,
        "final_state": plant.state(),
        "final_error": r.metrics.final_error,
        "q0": q0,
        "x0": x0.as_slice(),
        "ad": rows(sys.a()),
        "bd": rows(sys.b()),
        "c": rows(sys.c()),
        "l": rows(&observer.gain),
        "k": rows(&controller.gain),
        "op_x": op.x.as_slice(),
        "op_u": op.u.as_slice(),
        "op_y": op.y.as_slice(),
        "damping": model.damping(),
    });
    println!("{out}");
}
