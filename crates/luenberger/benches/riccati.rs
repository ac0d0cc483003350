//! DARE and CARE timings at n = 4, 8, 14 and 50 on the seeded random cases of the committed
//! fixture `tests/data/riccati_cases.json` (without cross term; written by
//! `tools/gen_riccati_fixtures.py`). The comparison against `scipy.linalg.solve_discrete_are` in
//! the same run is `tools/bench_riccati.py`; this bench tracks our own times.
//!
//! Run: `cargo bench -p luenberger --bench riccati -- --warm-up-time 1 --measurement-time 3`

use criterion::{criterion_group, criterion_main, Criterion};
use luenberger::design::{care, dare, RiccatiSolution};
use luenberger::DMatrix;

#[path = "../tests/common/mod.rs"]
mod common;

type Solver = fn(
    &DMatrix<f64>,
    &DMatrix<f64>,
    &DMatrix<f64>,
    &DMatrix<f64>,
    Option<&DMatrix<f64>>,
) -> luenberger::Result<RiccatiSolution>;

/// State dimensions benchmarked, each in both domains.
const SIZES: [usize; 4] = [4, 8, 14, 50];

fn bench(c: &mut Criterion) {
    let data = common::fixture("riccati_cases.json");
    let cases = data["cases"].as_array().expect("cases");
    let mut g = c.benchmark_group("riccati");
    g.sample_size(10);
    for (tag, solve) in [("d", dare as Solver), ("c", care as Solver)] {
        for n in SIZES {
            let prefix = format!("random_{tag}_n{n}_");
            let case = cases
                .iter()
                .find(|c| c["name"].as_str().is_some_and(|s| s.starts_with(&prefix)) && c.get("s").is_none())
                .unwrap_or_else(|| panic!("the fixture has no case {prefix}*"));
            let (a, b, q, r) = (
                common::mat(&case["a"]),
                common::mat(&case["b"]),
                common::mat(&case["q"]),
                common::mat(&case["r"]),
            );
            let name = format!(
                "{}/{}",
                if tag == "d" { "dare" } else { "care" },
                case["name"].as_str().unwrap_or("")
            );
            // Solve once outside the timing: a failing case is a broken bench, not a fast one.
            solve(&a, &b, &q, &r, None).unwrap_or_else(|e| panic!("{name}: {e}"));
            g.bench_function(name, |bch| bch.iter(|| solve(&a, &b, &q, &r, None).map(|s| s.residual)));
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
