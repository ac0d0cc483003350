//! Criterion benches of the Panda (fingers locked) linearization: the analytic ABA derivatives
//! alone, the full `linearize` (state-space model with operating point), that plus a zero-order-
//! hold discretization by nalgebra's `exp()` of the (3n x 3n) block matrix, and URDF loading.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use luenberger_robot::dynamics::derivatives::aba_derivatives;
use luenberger_robot::{linearize, load_urdf, Damping, LinearizeOptions, ModelOptions, Workspace};
use nalgebra::{DMatrix, DVector};

fn panda_options() -> ModelOptions {
    ModelOptions {
        joints: Some((1..=7).map(|i| format!("panda_joint{i}")).collect()),
        ..ModelOptions::default()
    }
}

fn panda_text() -> String {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/robots/panda.urdf");
    std::fs::read_to_string(path).expect("the Panda URDF ships with the crate")
}

fn bench(c: &mut Criterion) {
    let text = panda_text();
    let model = load_urdf(&text, &panda_options()).expect("Panda loads");
    let mut ws = Workspace::new(&model);
    let q = DVector::from_vec(vec![0.1, -0.6, 0.2, -2.2, 0.3, 1.6, 0.7]);
    let v = DVector::from_vec(vec![0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6]);
    let tau = DVector::from_vec(vec![1.0, -2.0, 0.5, 3.0, -0.2, 0.4, 0.1]);
    let n = model.dof();

    c.bench_function("panda/aba_derivatives", |b| {
        b.iter(|| {
            aba_derivatives(
                &model,
                &mut ws,
                black_box(&q),
                black_box(&v),
                black_box(&tau),
                Damping::RigidBody,
            )
        })
    });
    c.bench_function("panda/linearize_equilibrium", |b| {
        b.iter(|| linearize(&model, &mut ws, black_box(&q), &LinearizeOptions::default()))
    });
    let ts = 1e-3;
    c.bench_function("panda/linearize+zoh_expm", |b| {
        b.iter(|| {
            let lin =
                linearize(&model, &mut ws, black_box(&q), &LinearizeOptions::default()).expect("linearizes");
            let mut blk = DMatrix::zeros(3 * n, 3 * n);
            blk.view_mut((0, 0), (2 * n, 2 * n)).copy_from(&(lin.system.a() * ts));
            blk.view_mut((0, 2 * n), (2 * n, n)).copy_from(&(lin.system.b() * ts));
            let e = blk.exp();
            (e.view((0, 0), (2 * n, 2 * n)).into_owned(), e.view((0, 2 * n), (2 * n, n)).into_owned())
        })
    });
    c.bench_function("panda/load_urdf", |b| b.iter(|| load_urdf(black_box(&text), &panda_options())));
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2)).sample_size(30);
    targets = bench
}
criterion_main!(benches);
