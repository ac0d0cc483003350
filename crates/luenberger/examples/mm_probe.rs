//! Profiling aid: repeated `expm` at one size (`cargo run --release --example mm_probe -- N`).
use luenberger::DMatrix;
use std::time::Instant;
fn main() {
    let n: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(14);
    let a = DMatrix::<f64>::from_fn(n, n, |i, j| {
        (((i * 7 + j * 3) % 11) as f64 / 11.0 - 0.5) / (n as f64).sqrt()
    });
    let reps = 200_000_000 / (n * n * n) + 10;
    let t = Instant::now();
    let mut acc = 0.0;
    for _ in 0..reps {
        acc += luenberger::expm::expm(&a).unwrap()[(0, 0)];
    }
    println!("n={n} expm {:.2} us ({acc})", t.elapsed().as_secs_f64() / reps as f64 * 1e6);
}
