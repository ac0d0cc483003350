//! Helpers shared by the integration tests: fixture loading, matrix comparison, the deterministic
//! case generator mirrored from `tools/placement_cases.py`, and pole checks.
#![allow(dead_code)]

use luenberger::{Complex, DMatrix};
use serde_json::Value;

/// Reads `tests/data/<name>` as JSON.
pub fn fixture(name: &str) -> Value {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path} is not JSON: {e}"))
}

/// A matrix from a JSON list of rows.
pub fn mat(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("list of rows");
    let nr = rows.len();
    let nc = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(nr, nc, |i, j| rows[i][j])
}

/// Largest absolute entry.
pub fn max_abs(m: &DMatrix<f64>) -> f64 {
    m.iter().fold(0.0, |acc: f64, x| acc.max(x.abs()))
}

/// `max |x − r| / max |r|` (absolute when `r = 0`).
pub fn rel_max(x: &DMatrix<f64>, r: &DMatrix<f64>) -> f64 {
    assert_eq!(x.shape(), r.shape(), "shapes differ");
    let scale = max_abs(r);
    let diff = max_abs(&(x - r));
    if scale == 0.0 {
        diff
    } else {
        diff / scale
    }
}

/// 1-norm relative error `‖x − r‖₁ / ‖r‖₁`.
pub fn rel1(x: &DMatrix<f64>, r: &DMatrix<f64>) -> f64 {
    let n1 = |m: &DMatrix<f64>| {
        m.column_iter().map(|c| c.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max)
    };
    n1(&(x - r)) / n1(r)
}

/// splitmix64, bit-identical to `tools/placement_cases.py`.
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
}

/// The case `(A, B, poles)` of `tools/placement_cases.py::make_case`.
pub fn make_case(seed: u64, n: usize, m: usize) -> (DMatrix<f64>, DMatrix<f64>, Vec<Complex<f64>>) {
    let mut rng = SplitMix64::new(seed);
    let av: Vec<f64> = (0..n * n).map(|_| rng.range(-1.0, 1.0)).collect();
    let bv: Vec<f64> = (0..n * m).map(|_| rng.range(-1.0, 1.0)).collect();
    let a = DMatrix::from_row_slice(n, n, &av);
    let b = DMatrix::from_row_slice(n, m, &bv);
    let rho = (n as f64 / 3.0).sqrt();
    let mut poles = Vec::with_capacity(n);
    while poles.len() < n {
        let pair = n - poles.len() >= 2 && rng.uniform() < 0.5;
        let re = -rho * (0.1 + 0.9 * rng.uniform());
        if pair {
            let im = rho * (0.1 + 0.9 * rng.uniform());
            poles.push(Complex::new(re, im));
            poles.push(Complex::new(re, -im));
        } else {
            poles.push(Complex::new(re, 0.0));
        }
    }
    (a, b, poles)
}

/// `(seed, n, m)` of the small (500) and large (20) sweeps, as in the Python tool.
/// `(seed, n, m)`.
pub type CaseId = (u64, usize, usize);

pub fn sweep_cases() -> (Vec<CaseId>, Vec<CaseId>) {
    let small = (0..500)
        .map(|i: usize| {
            let n = 4 + i % 27;
            (1000 + i as u64, n, 1 + (i * 7) % (n / 2))
        })
        .collect();
    let large = (0..20)
        .map(|j: usize| {
            let n = 50 + (j * 50) / 19;
            (5000 + j as u64, n, 1 + (j * 11) % (n / 2))
        })
        .collect();
    (small, large)
}

pub fn c(re: f64, im: f64) -> Complex<f64> {
    Complex::new(re, im)
}

pub fn reals(v: &[f64]) -> Vec<Complex<f64>> {
    v.iter().map(|&x| Complex::new(x, 0.0)).collect()
}

/// Every requested pole has a distinct eigenvalue of `m` within `rtol·|p| + atol` (scipy's check).
pub fn assert_poles(m: &DMatrix<f64>, poles: &[Complex<f64>], rtol: f64, atol: f64) {
    let eig = luenberger::analysis::eigenvalues(m).unwrap();
    assert_eq!(eig.len(), poles.len());
    let mut used = vec![false; eig.len()];
    // Greedy on sorted distances is enough for the well-separated sets used here.
    for p in poles {
        let best = (0..eig.len())
            .filter(|&i| !used[i])
            .min_by(|&i, &j| (eig[i] - p).norm().total_cmp(&(eig[j] - p).norm()))
            .unwrap();
        let d = (eig[best] - p).norm();
        assert!(
            d <= rtol * p.norm() + atol,
            "pole {p} missed: nearest eigenvalue {} (|d| = {d:e}); all {eig:?}",
            eig[best]
        );
        used[best] = true;
    }
}

/// Coefficients of `det(sI − m)` (monic, highest power first) by Faddeev–LeVerrier-free means:
/// the product over the requested roots is compared with the characteristic polynomial computed
/// from the Hessenberg-free recursion `c = poly(eig)` would be circular, so use the
/// Samuelson–Berkowitz-free route: power sums of traces (exact enough for n ≤ 6).
pub fn char_poly(m: &DMatrix<f64>) -> Vec<f64> {
    let n = m.nrows();
    // Newton's identities on traces of powers (fine for the small n of the repeated-pole cases).
    let mut p = vec![0.0; n + 1];
    let mut pw = DMatrix::<f64>::identity(n, n);
    for k in 1..=n {
        pw = &pw * m;
        p[k] = pw.trace();
    }
    let mut c = vec![0.0; n + 1];
    c[0] = 1.0;
    for k in 1..=n {
        let mut s = 0.0;
        for i in 1..=k {
            s += c[k - i] * p[i];
        }
        c[k] = -s / k as f64;
    }
    c
}

/// Monic polynomial with the given roots (real coefficients), highest power first.
pub fn poly_from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut c = vec![Complex::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex::new(0.0, 0.0); c.len() + 1];
        for (i, ci) in c.iter().enumerate() {
            next[i] += ci;
            next[i + 1] -= ci * r;
        }
        c = next;
    }
    c.iter().map(|z| z.re).collect()
}
