//! Times one predictor-form observer step (`Observer::update`) for the benchmark systems and
//! prints `name ns_per_step` lines, for tools/eigen_bench/run.sh to set beside Eigen's figures.
//! Also times the same fused step written with nalgebra `SMatrix` (the storage alternative).
//!
//! Run: `cargo run --release -p luenberger-runtime --example step_timing` (the script adds
//! `RUSTFLAGS="-C target-cpu=native"` to match Eigen's `-march=native`).

#[path = "../benches/fixtures.rs"]
mod fixtures;

use std::hint::black_box;
use std::time::Instant;

use fixtures::{samples, SAMPLES};
use luenberger_runtime::{Observer, Scalar};
use nalgebra::{SMatrix, SVector};

/// Chunks of `steps` steps, timed `CHUNKS` times; the minimum is reported. On a machine shared
/// with other jobs a short chunk often runs undisturbed, so the minimum is the figure that is
/// reproducible (tools/eigen_bench/eigen_step.cpp times Eigen the same way).
const CHUNKS: usize = 300;

fn time_steps(steps: usize, mut step: impl FnMut(usize)) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..CHUNKS {
        let t = Instant::now();
        for k in 0..steps {
            step(k);
        }
        best = best.min(t.elapsed().as_secs_f64() * 1e9 / steps as f64);
    }
    best
}

fn ours<T: Scalar, const NX: usize, const NU: usize, const NY: usize>(
    obs: Observer<T, NX, NU, NY>,
    steps: usize,
) -> (f64, f64) {
    let ys = samples::<NY>(5).map(|r| r.map(T::from_f64));
    let us = samples::<NU>(9).map(|r| r.map(T::from_f64));
    let mut timed = obs.clone();
    let ns = time_steps(steps, |k| {
        let i = k % SAMPLES;
        timed.update(black_box(&ys[i]), black_box(&us[i]));
    });
    black_box(timed.estimate());
    // Check value: the sum of the deviation estimate after 1000 steps from zero, to compare with
    // the Eigen program's.
    let mut check = obs;
    for k in 0..1000 {
        check.update(&ys[k % SAMPLES], &us[k % SAMPLES]);
    }
    let sum = check.estimate_deviation().iter().fold(0.0, |s, v| s + v.to_f64());
    (ns, sum)
}

/// The same fused step `x ← F x + G (u − u0) + L (y − y0) + w` with nalgebra fixed-size types.
fn nalgebra_fused<const NX: usize, const NU: usize, const NY: usize>(steps: usize) -> f64 {
    let (m, l, op) = fixtures::system::<NX, NU, NY>();
    let a = SMatrix::<f64, NX, NX>::from_fn(|i, j| m.a[i][j]);
    let b = SMatrix::<f64, NX, NU>::from_fn(|i, j| m.b[i][j]);
    let c = SMatrix::<f64, NY, NX>::from_fn(|i, j| m.c[i][j]);
    let ln = SMatrix::<f64, NX, NY>::from_fn(|i, j| l[i][j]);
    let f = a - ln * c;
    let g = b; // D = 0
    let u0 = SVector::<f64, NU>::from_fn(|i, _| op.u[i]);
    let y0 = SVector::<f64, NY>::from_fn(|i, _| op.y[i]);
    let w = SVector::<f64, NX>::zeros();
    let ys = samples::<NY>(5).map(|r| SVector::<f64, NY>::from_fn(|i, _| r[i]));
    let us = samples::<NU>(9).map(|r| SVector::<f64, NU>::from_fn(|i, _| r[i]));
    let mut x = SVector::<f64, NX>::zeros();
    let ns = time_steps(steps, |k| {
        let i = k % SAMPLES;
        let y = black_box(&ys[i]);
        let u = black_box(&us[i]);
        x = f * x + g * (u - u0) + ln * (y - y0) + w;
    });
    black_box(x);
    ns
}

fn main() {
    let small = 50_000;
    let large = 10_000;
    let o2 = fixtures::observer::<4, 2, 2>();
    let o7 = fixtures::observer::<14, 7, 7>();
    for (name, (ns, check)) in [
        ("2dof_f64", ours(o2.clone(), small)),
        ("2dof_f32", ours(o2.cast::<f32>(), small)),
        ("7dof_f64", ours(o7.clone(), large)),
        ("7dof_f32", ours(o7.cast::<f32>(), large)),
    ] {
        println!("ours_{name} {ns:.3}");
        println!("check_ours_{name} {check:.12e}");
    }
    println!("nalgebra_2dof_f64 {:.3}", nalgebra_fused::<4, 2, 2>(small));
    println!("nalgebra_7dof_f64 {:.3}", nalgebra_fused::<14, 7, 7>(large));
}
