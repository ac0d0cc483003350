//! Matrix exponential and ZOH discretization at n = 4, 14, 50, 200 (m = n/2 inputs for ZOH).
//! Matrices: seeded Gaussian / sqrt(n) (‖A‖₂ ≈ 2), Ts = 0.05 for ZOH. The scipy comparison on the
//! same matrices is `tools/bench_expm_vs_scipy.py`.

use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion};
use luenberger::discretize::expm;
use luenberger::discretize::{discretize, Method};
use luenberger::{ContinuousStateSpace, DMatrix};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr_free::gaussian;

mod rand_distr_free {
    use rand::Rng;
    /// Box–Muller; avoids a rand_distr dependency for the benches.
    pub fn gaussian(rng: &mut impl Rng) -> f64 {
        let u1: f64 = rng.gen_range(f64::EPSILON..1.0);
        let u2: f64 = rng.gen();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

fn random(rng: &mut ChaCha8Rng, r: usize, c: usize, scale: f64) -> DMatrix<f64> {
    DMatrix::from_fn(r, c, |_, _| gaussian(rng) * scale)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("expm");
    for n in [4usize, 14, 50, 200] {
        let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
        let a = random(&mut rng, n, n, 1.0 / (n as f64).sqrt());
        group.bench_with_input(BenchmarkId::from_parameter(n), &a, |bch, a| {
            bch.iter(|| expm(black_box(a)).unwrap())
        });
    }
    group.finish();
    let mut group = c.benchmark_group("zoh");
    for n in [4usize, 14, 50, 200] {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + n as u64);
        let m = (n / 2).max(1);
        let a = random(&mut rng, n, n, 1.0 / (n as f64).sqrt());
        let b = random(&mut rng, n, m, 1.0);
        let cm = random(&mut rng, 2, n, 1.0);
        let sys = ContinuousStateSpace::new(a, b, cm, None).unwrap();
        group.bench_with_input(BenchmarkId::from_parameter(n), &sys, |bch, s| {
            bch.iter(|| discretize(black_box(s), 0.05, Method::Zoh).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
