//! Discretization: golden values (published test suites and scipy/python-control, see
//! `tests/data/discretize_cases.json` and `tools/gen_discretize_fixtures.py`), hand-checkable
//! cases, and the invariant "ZOH equals a fine RK4 simulation with the input held".

mod common;

use common::{fixture, mat, rel_max};
use luenberger::discretize::{discretize, Method};
use luenberger::{ContinuousStateSpace, DMatrix, DVector, OperatingPoint};
use nalgebra::dmatrix;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn method_of(case: &serde_json::Value) -> Method {
    let mut m: Method = case["method"].as_str().unwrap().parse().unwrap();
    if let (Method::Tustin { prewarp }, Some(w)) = (&mut m, case.get("prewarp").and_then(|w| w.as_f64())) {
        *prewarp = Some(w);
    }
    m
}

fn system_of(case: &serde_json::Value) -> ContinuousStateSpace {
    ContinuousStateSpace::new(mat(&case["a"]), mat(&case["b"]), mat(&case["c"]), Some(mat(&case["d"])))
        .unwrap()
}

#[test]
fn golden_cases_match_published_and_scipy_values() {
    let data = fixture("discretize_cases.json");
    let cases = data["cases"].as_array().unwrap();
    let published = cases.iter().filter(|c| c["origin"] == "published").count();
    assert!(published >= 12 && cases.len() >= 30);
    for case in cases {
        let name = case["name"].as_str().unwrap();
        let d = discretize(&system_of(case), case["ts"].as_f64().unwrap(), method_of(case)).unwrap();
        let tol = case["tolerance"].as_f64().unwrap();
        let absolute = case["tolerance_kind"].as_str().unwrap().starts_with("absolute");
        for (label, ours, key) in
            [("Ad", d.a(), "ad"), ("Bd", d.b(), "bd"), ("Cd", d.c(), "cd"), ("Dd", d.d(), "dd")]
        {
            let reference = mat(&case[key]);
            let err = if absolute { (ours - &reference).amax() } else { rel_max(ours, &reference) };
            assert!(
                err <= tol,
                "{name}: {label} differs by {err:e} (tolerance {tol:e})\nours {ours}\nref {reference}"
            );
        }
        assert_eq!(d.ts(), case["ts"].as_f64().unwrap());
    }
}

#[test]
fn drift_is_discretized_as_a_constant_input() {
    let data = fixture("discretize_cases.json");
    for case in data["drift_cases"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let sys = system_of(case);
        let f: Vec<f64> = serde_json::from_value(case["drift"].clone()).unwrap();
        let (n, m, p) = (sys.states(), sys.inputs(), sys.outputs());
        let y0 = DVector::from_element(p, 0.25);
        let op = OperatingPoint {
            x: DVector::from_element(n, 1.0),
            u: DVector::zeros(m),
            y: y0.clone(),
            drift: DVector::from_vec(f),
        };
        let sys = sys.with_operating_point(op).unwrap();
        let d = discretize(&sys, case["ts"].as_f64().unwrap(), method_of(case)).unwrap();
        let op_d = d.operating_point().unwrap();
        let fd = DMatrix::from_column_slice(n, 1, op_d.drift.as_slice());
        let want: Vec<f64> = serde_json::from_value(case["drift_d"].clone()).unwrap();
        assert!(rel_max(&fd, &DMatrix::from_column_slice(n, 1, &want)) < 1e-12, "{name}");
        let off: Vec<f64> = serde_json::from_value(case["y_offset"].clone()).unwrap();
        let y_want = &y0 + DVector::from_vec(off);
        assert!((&op_d.y - y_want).amax() < 1e-12, "{name}");
        assert_eq!(op_d.x, DVector::from_element(n, 1.0));
    }
}

#[test]
fn equilibrium_operating_point_is_carried_unchanged() {
    let op = OperatingPoint::equilibrium(
        DVector::from_vec(vec![0.3, 0.0]),
        DVector::from_vec(vec![1.5]),
        DVector::from_vec(vec![0.3]),
    );
    let sys = ContinuousStateSpace::new(
        dmatrix![0.0, 1.0; 0.0, -1.0],
        dmatrix![0.0; 5.0],
        dmatrix![1.0, 0.0],
        None,
    )
    .unwrap()
    .with_operating_point(op.clone())
    .unwrap();
    for method in [Method::Zoh, Method::Foh, Method::Tustin { prewarp: None }, Method::BackwardEuler] {
        assert_eq!(discretize(&sys, 0.01, method).unwrap().operating_point(), Some(&op));
    }
}

#[test]
fn hand_checked_double_integrator() {
    // ZOH of 1/s² at Ts = h: Ad = [[1, h], [0, 1]], Bd = [h²/2, h] (Franklin, Powell & Workman).
    let sys =
        ContinuousStateSpace::new(dmatrix![0.0, 1.0; 0.0, 0.0], dmatrix![0.0; 1.0], dmatrix![1.0, 0.0], None)
            .unwrap();
    let h = 0.1;
    let d = discretize(&sys, h, Method::Zoh).unwrap();
    assert!((d.a() - dmatrix![1.0, h; 0.0, 1.0]).amax() < 1e-16);
    assert!((d.b() - dmatrix![h * h / 2.0; h]).amax() < 1e-17);
    // Forward Euler: Ad = I + A h, Bd = B h.
    let e = discretize(&sys, h, Method::ForwardEuler).unwrap();
    assert_eq!(e.a(), &dmatrix![1.0, h; 0.0, 1.0]);
    assert_eq!(e.b(), &dmatrix![0.0; h]);
}

#[test]
fn lesson_two_dof_model_at_one_millisecond() {
    // Lesson section 6: per joint d = 1, b = 5; Ad = [[1, 1 - e^{-Ts}], [0, e^{-Ts}]],
    // Bd = 5 [Ts - (1 - e^{-Ts}), 1 - e^{-Ts}] (closed form of the damped double integrator).
    let a = dmatrix![0.0, 1.0; 0.0, -1.0];
    let sys = ContinuousStateSpace::new(a, dmatrix![0.0; 5.0], dmatrix![1.0, 0.0], None).unwrap();
    let ts: f64 = 1e-3;
    let d = discretize(&sys, ts, Method::Zoh).unwrap();
    let em = (-ts).exp();
    let ad = dmatrix![1.0, 1.0 - em; 0.0, em];
    let bd = dmatrix![5.0 * (ts - (1.0 - em)); 5.0 * (1.0 - em)];
    assert!(rel_max(d.a(), &ad) < 1e-14);
    assert!(rel_max(d.b(), &bd) < 1e-12);
}

/// Classic RK4 on ẋ = A x + B u with u held, `steps` sub-steps over `ts`.
fn rk4(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    x0: &DVector<f64>,
    u: &DVector<f64>,
    ts: f64,
    steps: usize,
) -> DVector<f64> {
    let f = |x: &DVector<f64>| a * x + b * u;
    let h = ts / steps as f64;
    let mut x = x0.clone();
    for _ in 0..steps {
        let k1 = f(&x);
        let k2 = f(&(&x + &k1 * (h / 2.0)));
        let k3 = f(&(&x + &k2 * (h / 2.0)));
        let k4 = f(&(&x + &k3 * h));
        x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    x
}

#[test]
fn zoh_matches_a_fine_rk4_simulation_on_random_systems() {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    for trial in 0..20 {
        let n = rng.gen_range(1..7);
        let m = rng.gen_range(1..4);
        let a = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-2.0..2.0));
        let b = DMatrix::from_fn(n, m, |_, _| rng.gen_range(-1.0..1.0));
        let c = DMatrix::identity(n, n);
        let sys = ContinuousStateSpace::new(a.clone(), b.clone(), c, None).unwrap();
        let ts = rng.gen_range(0.01..0.5);
        let d = discretize(&sys, ts, Method::Zoh).unwrap();
        let x0 = DVector::from_fn(n, |_, _| rng.gen_range(-1.0..1.0));
        let u = DVector::from_fn(m, |_, _| rng.gen_range(-1.0..1.0));
        let exact = d.a() * &x0 + d.b() * &u;
        let sim = rk4(&a, &b, &x0, &u, ts, 400);
        let err = (&exact - &sim).amax() / sim.amax().max(1.0);
        assert!(err < 1e-11, "trial {trial}: n = {n}, ts = {ts}: ZOH vs RK4 differ by {err:e}");
    }
}

#[test]
fn prewarped_tustin_matches_the_frequency_response_at_the_prewarp_frequency() {
    // SISO lightly damped oscillator; H_d(e^{jωTs}) = H_c(jω) exactly at ω = prewarp.
    use nalgebra::Complex;
    let a = dmatrix![0.0, 1.0; -400.0, -4.0];
    let sys = ContinuousStateSpace::new(a.clone(), dmatrix![0.0; 1.0], dmatrix![1.0, 0.0], None).unwrap();
    let (ts, w) = (0.01, 20.0);
    let d = discretize(&sys, ts, Method::Tustin { prewarp: Some(w) }).unwrap();
    let resp = |a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>, dd: f64, s: Complex<f64>| {
        let n = a.nrows();
        let m = DMatrix::<Complex<f64>>::from_fn(
            n,
            n,
            |i, j| if i == j { s } else { Complex::new(0.0, 0.0) } - Complex::new(a[(i, j)], 0.0),
        );
        let bc = b.map(|x| Complex::new(x, 0.0));
        let x = m.lu().solve(&bc).unwrap();
        (c.map(|x| Complex::new(x, 0.0)) * x)[(0, 0)] + dd
    };
    let hc = resp(&a, sys.b(), sys.c(), 0.0, Complex::new(0.0, w));
    let z = Complex::new(0.0, w * ts).exp();
    let hd = resp(d.a(), d.b(), d.c(), d.d()[(0, 0)], z);
    assert!((hc - hd).norm() < 1e-12 * hc.norm(), "{hc} vs {hd}");
}

#[test]
fn method_names_parse_and_round_trip() {
    for (name, m) in [
        ("zoh", Method::Zoh),
        ("FOH", Method::Foh),
        ("bilinear", Method::Tustin { prewarp: None }),
        ("tustin", Method::Tustin { prewarp: None }),
        ("euler", Method::ForwardEuler),
        ("forward-euler", Method::ForwardEuler),
        ("backward_euler", Method::BackwardEuler),
        ("backward_diff", Method::BackwardEuler),
    ] {
        assert_eq!(name.parse::<Method>().unwrap(), m, "{name}");
        assert_eq!(m.name().parse::<Method>().unwrap(), m);
    }
}
