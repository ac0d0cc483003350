//! Pole-placement timings on the comparison problems of `tools/compare_place.py`: a 14-state
//! observer-sized problem (m = 7, the 7-DOF arm with joint encoders) and n = 100 (m = 20), both
//! from the shared deterministic generator, plus the lesson's 2-DOF observer.
//!
//! Run: `cargo bench -p luenberger --bench place -- --warm-up-time 1 --measurement-time 2`

use criterion::{criterion_group, criterion_main, Criterion};
use luenberger::{place, PlaceOptions, PlacementMethod};

#[path = "../tests/common/mod.rs"]
mod common;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("place");
    g.sample_size(10);
    for &(seed, n, m) in &[(14u64, 14usize, 7usize), (100, 100, 20)] {
        let (a, b, poles) = common::make_case(seed, n, m);
        for method in [PlacementMethod::Robust, PlacementMethod::Schur] {
            let opts = PlaceOptions::with_method(method);
            g.bench_function(format!("{method:?}/n{n}_m{m}"), |bch| {
                bch.iter(|| place(&a, &b, &poles, &opts).map(|(k, r)| (k.norm(), r.eigenvector_condition)))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
