//! Criterion benches of one observer step (`Observer::update`, predictor form) for the 2-DOF
//! (4 states, 2 inputs, 2 outputs) and 7-DOF (14, 7, 7) systems in f64 and f32, beside the same
//! fused step written with nalgebra `SMatrix` (the storage alternative the crate did not pick).
//!
//! `cargo bench -p luenberger-runtime --bench step -- --warm-up-time 1 --measurement-time 2`

mod fixtures;

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use fixtures::{samples, SAMPLES};
use luenberger_runtime::{Observer, Scalar};
use nalgebra::{SMatrix, SVector};

fn bench_ours<T: Scalar, const NX: usize, const NU: usize, const NY: usize>(
    c: &mut Criterion,
    name: &str,
    obs: Observer<T, NX, NU, NY>,
) {
    let ys = samples::<NY>(5).map(|r| r.map(T::from_f64));
    let us = samples::<NU>(9).map(|r| r.map(T::from_f64));
    let mut obs = obs;
    let mut k = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) % SAMPLES;
            obs.update(black_box(&ys[k]), black_box(&us[k]));
        })
    });
    black_box(obs.estimate());
}

fn bench_nalgebra<const NX: usize, const NU: usize, const NY: usize>(c: &mut Criterion, name: &str) {
    let (m, l, op) = fixtures::system::<NX, NU, NY>();
    let a = SMatrix::<f64, NX, NX>::from_fn(|i, j| m.a[i][j]);
    let bm = SMatrix::<f64, NX, NU>::from_fn(|i, j| m.b[i][j]);
    let cm = SMatrix::<f64, NY, NX>::from_fn(|i, j| m.c[i][j]);
    let ln = SMatrix::<f64, NX, NY>::from_fn(|i, j| l[i][j]);
    let f = a - ln * cm;
    let u0 = SVector::<f64, NU>::from_fn(|i, _| op.u[i]);
    let y0 = SVector::<f64, NY>::from_fn(|i, _| op.y[i]);
    let ys = samples::<NY>(5).map(|r| SVector::<f64, NY>::from_fn(|i, _| r[i]));
    let us = samples::<NU>(9).map(|r| SVector::<f64, NU>::from_fn(|i, _| r[i]));
    let mut x = SVector::<f64, NX>::zeros();
    let mut k = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) % SAMPLES;
            let y = black_box(&ys[k]);
            let u = black_box(&us[k]);
            x = f * x + bm * (u - u0) + ln * (y - y0);
        })
    });
    black_box(x);
}

fn steps(c: &mut Criterion) {
    let o2 = fixtures::observer::<4, 2, 2>();
    let o7 = fixtures::observer::<14, 7, 7>();
    bench_ours(c, "update_2dof_4x2x2_f64", o2.clone());
    bench_ours(c, "update_2dof_4x2x2_f32", o2.cast::<f32>());
    bench_ours(c, "update_7dof_14x7x7_f64", o7.clone());
    bench_ours(c, "update_7dof_14x7x7_f32", o7.cast::<f32>());
    bench_nalgebra::<4, 2, 2>(c, "nalgebra_smatrix_2dof_4x2x2_f64");
    bench_nalgebra::<14, 7, 7>(c, "nalgebra_smatrix_7dof_14x7x7_f64");
}

criterion_group!(benches, steps);
criterion_main!(benches);
