//! The robot placement problems shared by the `robot_observer_cases` example (which writes
//! them for `tools/gen_robot_observer_yt.py` and `place_cases`) and the `observer_design` test
//! (which checks our placement on them against the scipy YT fixture).
//!
//! The Panda (fingers locked), the UR5 and the double pendulum of `tests/data/robots/`, each
//! linearized at 8 reproducible pseudo-random configurations (every joint uniform in [−1, 1]
//! rad), discretized by ZOH, with joint-position outputs, and three pole sets:
//!
//! * `real`: 2n distinct real poles 0.80, 0.81, … at dt = 1 ms (the `linearize` bench's choice);
//! * `pairs`: n complex pairs `exp(s dt)`, `s = ω (−0.7 ± 0.714 i)`, ω = 20, 25, … rad/s, dt = 1 ms;
//! * `slow`: 2n real poles `exp(−(30 + 5k) dt)` at dt = 10 ms.
//!
//! [`extended_cases`] adds other designs (continuous observers, state feedback, current form).
#![allow(dead_code)]

use super::reference_model;
use luenberger::discretize::{discretize, Method};
use luenberger::{Complex, DiscreteStateSpace};
use luenberger_robot::{linearize, LinearizeOptions, Workspace};
use nalgebra::DMatrix;
use nalgebra::DVector;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

pub struct ObserverCase {
    /// `robot config k set`, e.g. `panda config 3 pairs`.
    pub label: String,
    pub model: DiscreteStateSpace,
    pub poles: Vec<Complex<f64>>,
}

pub const CONFIGS: usize = 8;

pub fn observer_cases() -> Vec<ObserverCase> {
    // The tests' one seeded generator (tests/README.md): reproducible configurations.
    let mut rng = ChaCha8Rng::seed_from_u64(0x9E37_79B9_7F4A_7C15);
    let mut cases = Vec::new();
    for name in ["panda", "ur5", "double_pendulum"] {
        let model = reference_model(name);
        let mut ws = Workspace::new(&model);
        let n = model.dof();
        for config in 0..CONFIGS {
            let q = DVector::from_fn(n, |_, _| rng.gen_range(-1.0..1.0));
            let lin = linearize(&model, &mut ws, &q, &LinearizeOptions::default()).expect("linearize");
            for (set, dt) in [("real", 1e-3), ("pairs", 1e-3), ("slow", 1e-2)] {
                let d = discretize(&lin.system, dt, Method::Zoh).expect("ZOH");
                let poles: Vec<Complex<f64>> = match set {
                    "real" => (0..2 * n).map(|k| Complex::new(0.80 + 0.01 * k as f64, 0.0)).collect(),
                    "pairs" => (0..n)
                        .flat_map(|k| {
                            let w = 20.0 + 5.0 * k as f64;
                            let z = Complex::new(-0.7 * w * dt, 0.714 * w * dt).exp();
                            [z, z.conj()]
                        })
                        .collect(),
                    _ => {
                        (0..2 * n).map(|k| Complex::new((-(30.0 + 5.0 * k as f64) * dt).exp(), 0.0)).collect()
                    }
                };
                cases.push(ObserverCase { label: format!("{name} config {config} {set}"), model: d, poles });
            }
        }
    }
    cases
}

/// A placement problem `A − B K` with the requested poles (for an observer: the dual pair).
pub struct PlacementCase {
    /// `robot config k design`, e.g. `ur5 config 2 continuous feedback pairs`.
    pub label: String,
    pub a: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub poles: Vec<Complex<f64>>,
}

/// Other designs on the Panda (fingers locked) and the UR5, at 4 configurations each
/// (`q_i = sin(0.37 (7 i + 3 k))`): continuous-time observers (`(Aᵀ, Cᵀ)`, real poles −20, −30, …
/// and complex pairs `ω (−0.7 ± 0.714 i)`, ω = 10, 15, …), continuous and discrete (ZOH, 1 ms)
/// state feedback with complex pairs (discrete: `exp(s dt)`, ω = 20, 25, …), and the discrete
/// current-form observer (`(Adᵀ, (C Ad)ᵀ)`, poles 0.80, 0.81, …).
pub fn extended_cases() -> Vec<PlacementCase> {
    let mut out = Vec::new();
    for name in ["panda", "ur5"] {
        let model = reference_model(name);
        let mut ws = Workspace::new(&model);
        let n = model.dof();
        for config in 0..4 {
            let q = DVector::from_fn(n, |i, _| ((i * 7 + config * 3) as f64 * 0.37).sin());
            let lin = linearize(&model, &mut ws, &q, &LinearizeOptions::default()).expect("linearize");
            let (a, b, c) = (lin.system.a(), lin.system.b(), lin.system.c());
            let real: Vec<Complex<f64>> =
                (0..2 * n).map(|k| Complex::new(-20.0 - 10.0 * k as f64, 0.0)).collect();
            let pairs = |dt: Option<f64>| -> Vec<Complex<f64>> {
                (0..n)
                    .flat_map(|k| {
                        let w = if dt.is_some() { 20.0 } else { 10.0 } + 5.0 * k as f64;
                        let s = Complex::new(-0.7 * w, 0.714 * w);
                        let p = dt.map_or(s, |h| (s * h).exp());
                        [p, p.conj()]
                    })
                    .collect()
            };
            let mut push = |what: &str, a: DMatrix<f64>, b: DMatrix<f64>, poles: Vec<Complex<f64>>| {
                out.push(PlacementCase { label: format!("{name} config {config} {what}"), a, b, poles })
            };
            push("continuous observer real", a.transpose(), c.transpose(), real);
            push("continuous observer pairs", a.transpose(), c.transpose(), pairs(None));
            push("continuous feedback pairs", a.clone(), b.clone(), pairs(None));
            let d = discretize(&lin.system, 1e-3, Method::Zoh).expect("ZOH");
            push("discrete feedback pairs", d.a().clone(), d.b().clone(), pairs(Some(1e-3)));
            let z: Vec<Complex<f64>> =
                (0..2 * n).map(|k| Complex::new(0.80 + 0.01 * k as f64, 0.0)).collect();
            push("discrete current-form observer real", d.a().transpose(), (d.c() * d.a()).transpose(), z);
        }
    }
    out
}
