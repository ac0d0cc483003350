//! Criterion benches of the Panda (fingers locked) linearization: the analytic ABA derivatives
//! alone, the full `linearize` (state-space model with operating point), that plus a zero-order-
//! hold discretization by nalgebra's `exp()` of the (3n x 3n) block matrix, the pipeline
//! linearize -> `luenberger::discretize` (ZOH) -> `luenberger::observer_gain`, and URDF loading.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use luenberger::discretize::{discretize, Method};
use luenberger::{observer_gain, Complex, ObserverForm, PlaceOptions, StateSpace};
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
    // The pipeline after loading: linearize -> ZOH discretization (luenberger::discretize) ->
    // observer gain by robust pole placement (luenberger::observer_gain), 14 distinct poles.
    let poles: Vec<Complex<f64>> = (0..2 * n).map(|k| Complex::new(0.80 + 0.01 * k as f64, 0.0)).collect();
    let pipeline = |ws: &mut Workspace| {
        let lin = linearize(&model, ws, black_box(&q), &LinearizeOptions::default()).expect("linearizes");
        let d = discretize(&lin.system, ts, Method::Zoh).expect("discretizes");
        observer_gain(&StateSpace::Discrete(d), &poles, ObserverForm::Predictor, &PlaceOptions::default())
            .expect("places")
    };
    let check = pipeline(&mut ws);
    assert_eq!(check.gain.shape(), (2 * n, n));
    c.bench_function("panda/pipeline_linearize_discretize_observer_gain", |b| b.iter(|| pipeline(&mut ws)));
    // The two design steps alone, to show where the pipeline's time goes.
    let lin = linearize(&model, &mut ws, &q, &LinearizeOptions::default()).expect("linearizes");
    c.bench_function("panda/discretize_zoh_only", |b| {
        b.iter(|| discretize(black_box(&lin.system), ts, Method::Zoh).expect("discretizes"))
    });
    let disc = StateSpace::Discrete(discretize(&lin.system, ts, Method::Zoh).expect("discretizes"));
    c.bench_function("panda/observer_gain_only", |b| {
        b.iter(|| {
            observer_gain(black_box(&disc), &poles, ObserverForm::Predictor, &PlaceOptions::default())
                .expect("places")
        })
    });
    c.bench_function("panda/load_urdf", |b| b.iter(|| load_urdf(black_box(&text), &panda_options())));
    // The share of load_urdf that is urdf-rs's own parse (the rest: our roxmltree pass for the
    // `<inertial>` check, validation and the model build).
    c.bench_function("panda/urdf_rs_parse_only", |b| b.iter(|| urdf_rs::read_from_string(black_box(&text))));
    c.bench_function("panda/roxmltree_parse_only", |b| {
        b.iter(|| roxmltree::Document::parse(black_box(&text)).map(|d| d.root().children().count()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2)).sample_size(30);
    targets = bench
}
criterion_main!(benches);
