//! Criterion bench of the closed-loop simulation on the nonlinear Panda (fingers locked): 10 s at
//! 1 kHz (10 000 periods), RK4 with one sub-step per period (four ABA calls), the deployed
//! observer-based controller (14 states, 7 inputs, 7 measured positions) in the loop, through
//! `luenberger::simulate_plant`. `tools/bench_simulate.py` runs the same loop with Pinocchio's
//! `aba` and numpy in the same run and prints the ratio.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use luenberger::discretize::{discretize, Method};
use luenberger::{
    observer_gain, simulate_plant, state_feedback, Complex, Mismatch, ObserverForm, PlaceOptions,
    SimulationOptions, StateSpace,
};
use luenberger_robot::{linearize, load_urdf_file, LinearizeOptions, ModelOptions, RobotPlant, Workspace};
use nalgebra::DVector;

const TS: f64 = 0.001;
const STEPS: usize = 10_000;

fn bench(c: &mut Criterion) {
    let opts = ModelOptions {
        joints: Some((1..=7).map(|i| format!("panda_joint{i}")).collect()),
        ..ModelOptions::default()
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/robots/panda.urdf");
    let model = load_urdf_file(path, &opts).expect("the Panda URDF ships with the crate");
    let q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let mut ws = Workspace::new(&model);
    let lin =
        linearize(&model, &mut ws, &DVector::from_column_slice(&q0), &LinearizeOptions::default()).unwrap();
    let disc = StateSpace::Discrete(discretize(&lin.system, TS, Method::Zoh).unwrap());
    let z = |s: f64| Complex::new((s * TS).exp(), 0.0);
    let obs_poles: Vec<Complex<f64>> = (0..14).map(|i| z(-50.0 - 5.0 * i as f64)).collect();
    let ctl_poles: Vec<Complex<f64>> = (0..14).map(|i| z(-10.0 - i as f64)).collect();
    let o = PlaceOptions::default();
    let observer = observer_gain(&disc, &obs_poles, ObserverForm::Predictor, &o).unwrap();
    let controller = state_feedback(&disc, &ctl_poles, &o).unwrap();
    let mut x0 = DVector::zeros(14);
    for i in 0..7 {
        x0[i] = q0[i] + 0.01 * (i as f64 - 3.0);
    }
    let sim = SimulationOptions::new(STEPS, x0);
    let mut group = c.benchmark_group("simulate");
    group.sample_size(10);
    group.bench_function("panda_10s_1khz_rk4_observer_controller", |b| {
        b.iter(|| {
            let mut plant = RobotPlant::new(&model, None, TS, 1, &Mismatch::exact()).unwrap();
            let r = simulate_plant(&mut plant, &observer, Some(&controller), &sim, None).unwrap();
            black_box(r.metrics.final_error)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
