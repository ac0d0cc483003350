//! `linearize(model, q0, options)` on the shared robots with structured random operating points
//! (NaN, ±inf, 1e200, wrong lengths), gravity vectors and measured-joint lists: `Ok` means a
//! finite `(A, B, C)` and operating point; otherwise a typed error.
#![no_main]
use libfuzzer_sys::fuzz_target;
use luenberger::DVector;
use luenberger_fuzz::Entry;
use luenberger_robot::{linearize, load_urdf, Damping, LinearizeOptions, Model, ModelOptions, Workspace};
use std::sync::OnceLock;

const ROBOTS: [&str; 3] = [
    include_str!("../../crates/luenberger-robot/tests/data/robots/double_pendulum.urdf"),
    include_str!("../../crates/luenberger-robot/tests/data/robots/ur5.urdf"),
    include_str!("../../crates/luenberger-robot/tests/data/robots/panda.urdf"),
];

#[derive(Debug, arbitrary::Arbitrary)]
struct Input {
    robot: u8,
    q0: Vec<Entry>,
    qd0: Option<Vec<Entry>>,
    tau0: Option<Vec<Entry>>,
    measured: Option<Vec<u8>>,
    gravity: Option<[Entry; 3]>,
    rigid: bool,
    wrong_length: bool,
}

fn vector(entries: &[Entry], n: usize, exact: bool) -> DVector<f64> {
    let len = if exact { n } else { entries.len() };
    DVector::from_fn(len, |i, _| entries.get(i % entries.len().max(1)).map_or(0.0, |e| e.value()))
}

fuzz_target!(|input: Input| {
    static DEFAULT: OnceLock<Vec<Model>> = OnceLock::new();
    let gravity = input.gravity.map(|g| g.map(Entry::value));
    let model = match gravity {
        None => DEFAULT
            .get_or_init(|| ROBOTS.iter().map(|t| load_urdf(t, &ModelOptions::default()).unwrap()).collect())
            [usize::from(input.robot) % ROBOTS.len()]
        .clone(),
        Some(g) => {
            let options = ModelOptions { gravity: g, ..ModelOptions::default() };
            match load_urdf(ROBOTS[usize::from(input.robot) % ROBOTS.len()], &options) {
                Ok(m) => m,
                Err(_) => return,
            }
        }
    };
    let n = model.dof();
    let exact = !input.wrong_length;
    let names: Vec<String> = model.coordinate_names().into_iter().map(str::to_string).collect();
    let options = LinearizeOptions {
        qd0: input.qd0.as_deref().map(|v| vector(v, n, exact)),
        tau0: input.tau0.as_deref().map(|v| vector(v, n, exact)),
        measured: input.measured.as_ref().map(|idx| {
            idx.iter()
                .map(|&i| names.get(usize::from(i) % (n + 1)).cloned().unwrap_or_else(|| "nope".into()))
                .collect()
        }),
        damping: if input.rigid { Damping::RigidBody } else { Damping::Viscous },
    };
    let mut ws = Workspace::new(&model);
    if let Ok(lin) = linearize(&model, &mut ws, &vector(&input.q0, n, exact), &options) {
        let s = &lin.system;
        luenberger_fuzz::assert_finite("A", s.a());
        luenberger_fuzz::assert_finite("B", s.b());
        luenberger_fuzz::assert_finite("C", s.c());
        if let Some(op) = s.operating_point() {
            for (what, v) in [("x0", &op.x), ("u0", &op.u), ("y0", &op.y), ("drift", &op.drift)] {
                assert!(v.iter().all(|x| x.is_finite()), "Ok linearization with a non-finite {what}: {v}");
            }
        }
    }
});
