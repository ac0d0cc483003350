//! `luenberger linearize` and design files with `kind = "urdf"`.

mod common;
use common::{root, run};

use std::path::PathBuf;

fn robot(file: &str) -> PathBuf {
    root().join("crates/luenberger-robot/tests/data/robots").join(file)
}

const ARM: &str =
    "panda_joint1,panda_joint2,panda_joint3,panda_joint4,panda_joint5,panda_joint6,panda_joint7";
const READY: &str = "0,-0.785,0,-2.356,0,1.571,0.785";

#[test]
fn linearize_json_matches_the_library() {
    let urdf = robot("panda.urdf");
    let (code, out, err) =
        run(&["linearize", urdf.to_str().unwrap(), "--joints", ARM, "--q0", READY, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["equilibrium"], true);
    assert_eq!(v["tau0_source"], "gravity_compensation");
    assert_eq!(v["locked"].as_array().unwrap().len(), 2);
    let sys: luenberger::ContinuousStateSpace = serde_json::from_value(v["model"].clone()).unwrap();
    let opts = luenberger_robot::ModelOptions {
        joints: Some(ARM.split(',').map(str::to_string).collect()),
        ..Default::default()
    };
    let model = luenberger_robot::load_urdf_file(&urdf, &opts).unwrap();
    let mut ws = luenberger_robot::Workspace::new(&model);
    let q0 = luenberger::DVector::from_vec(READY.split(',').map(|x| x.parse().unwrap()).collect());
    let lin = luenberger_robot::linearize(&model, &mut ws, &q0, &Default::default()).unwrap();
    // serde_json's default float parsing may differ from the printed value by one ulp.
    for (ours, lib) in [(sys.a(), lin.system.a()), (sys.b(), lin.system.b()), (sys.c(), lin.system.c())] {
        assert_eq!(ours.shape(), lib.shape());
        assert!((ours - lib).amax() <= 1e-14 * lib.amax(), "CLI and library differ");
    }
    let (op, lop) = (sys.operating_point().unwrap(), lin.system.operating_point().unwrap());
    assert!(op.is_equilibrium());
    assert!((&op.u - &lop.u).amax() <= 1e-14 * lop.u.amax());
}

#[test]
fn linearize_reports_a_non_equilibrium_point() {
    let urdf = robot("double_pendulum.urdf");
    let (code, out, err) = run(&["linearize", urdf.to_str().unwrap(), "--q0", "0.1,-0.2", "--tau0", "0,0"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("NOT an equilibrium"), "{out}");
}

#[test]
fn linearize_rejects_bad_arguments_with_the_joint_named() {
    let urdf = robot("ur5.urdf");
    let u = urdf.to_str().unwrap();
    let (code, _, err) = run(&["linearize", u, "--q0", "0,0"]);
    assert_eq!(code, 2);
    assert!(err.contains("q0 has length 2, expected 6"), "{err}");
    let (code, _, err) = run(&["linearize", u, "--q0", "0,0,0,0,0,0", "--lock", "elbow=1"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown joint `elbow`"), "{err}");
    let (code, _, err) = run(&["linearize", u, "--q0", "0,0,0,0,0,0", "--lock", "elbow_joint"]);
    assert_eq!(code, 2);
    assert!(err.contains("name=value"), "{err}");
    let (code, _, err) = run(&["linearize", u, "--q0", "0,0,0,0,0,0", "--mimic", "sometimes"]);
    assert_eq!(code, 2);
    assert!(err.contains("mimic"), "{err}");
    let (code, _, err) = run(&["linearize", "/nonexistent.urdf", "--q0", "0"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot read"), "{err}");
}

#[test]
fn design_file_with_a_urdf_model_discretizes() {
    let file = root().join("examples/panda_urdf.toml");
    let (code, out, err) = run(&["discretize", file.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let sys: luenberger::DiscreteStateSpace = serde_json::from_value(v["model"].clone()).unwrap();
    assert_eq!(sys.states(), 14);
    assert_eq!(sys.ts(), 0.001);
}

#[test]
fn design_goes_from_the_urdf_to_observer_gains_in_one_command() {
    let file = root().join("examples/panda_urdf.toml");
    let (code, out, err) = run(&["design", file.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let obs: luenberger::ObserverDesign = serde_json::from_value(v["observer"].clone()).unwrap();
    assert_eq!((obs.gain.nrows(), obs.gain.ncols()), (14, 7));
    // The error dynamics Ad − L C have the requested poles z = exp(s Ts), s = −50 … −115 rad/s.
    let model = obs.model.clone();
    let err_dyn = model.a() - &obs.gain * model.c();
    let got = luenberger::analysis::eigenvalues(&err_dyn).unwrap();
    let want: Vec<f64> = (0..14).map(|k| (-(50.0 + 5.0 * k as f64) * 1e-3).exp()).collect();
    // Matched as complex numbers: each requested pole takes its own nearest eigenvalue.
    assert_eq!(got.len(), want.len());
    let mut used = vec![false; got.len()];
    for &w in &want {
        let w = luenberger::Complex::new(w, 0.0);
        let best = (0..got.len())
            .filter(|&i| !used[i])
            .min_by(|&i, &j| (got[i] - w).norm().total_cmp(&(got[j] - w).norm()))
            .unwrap();
        assert!((got[best] - w).norm() < 1e-9, "pole {w} missed: nearest {}; all {got:?}", got[best]);
        used[best] = true;
    }
    assert!(obs.report.max_relative_pole_error < 1e-10);
}

#[test]
fn design_file_errors_name_the_field_and_line() {
    let dir = std::env::temp_dir().join(format!("luenberger-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(robot("ur5.urdf"), dir.join("ur5.urdf")).unwrap();
    let cases = [
        ("lock = { elbow = 0.0 }\nq0 = [0, 0, 0, 0, 0, 0]", "model.lock"),
        ("q0 = [0, 0]", "model.q0"),
        ("joints = [\"shoulder_pan_joint\", \"tool\"]\nq0 = [0]", "model.joints"),
        ("q0 = [0, 0, 0, 0, 0, 0]\nmeasured = [\"wrist\"]", "model.measured"),
        ("q0 = [0, 0, 0, 0, 0, 0]\ngravity = [0, 0]", "model.gravity"),
        ("q0 = { elbow = 1.0 }", "model.q0"),
        ("q0 = [0, 0, 0, 0, 0, 0]\ntau0 = { elbow_joint = 1.0, elbow_joint2 = 0.0 }", "model.tau0"),
    ];
    for (body, field) in cases {
        let path = dir.join("design.toml");
        std::fs::write(&path, format!("[model]\nkind = \"urdf\"\npath = \"ur5.urdf\"\n{body}\n")).unwrap();
        let (code, _, err) = run(&["analyze", path.to_str().unwrap()]);
        assert_eq!(code, 2, "{body}: {err}");
        assert!(err.contains(&format!("field `{field}`")), "{body}: {err}");
    }
    let path = dir.join("design.toml");
    std::fs::write(&path, "[model]\nkind = \"urdf\"\npath = \"ur5.urdf\"\nq0 = { elbow_joint = 1.0 }\n")
        .unwrap();
    let (code, out, err) = run(&["analyze", path.to_str().unwrap()]);
    assert_eq!(code, 0, "named q0: {err}");
    assert!(out.contains("12 states"), "{out}");
    std::fs::write(&path, "[model]\nkind = \"urdf\"\npath = \"missing.urdf\"\nq0 = [0]\n").unwrap();
    let (code, _, err) = run(&["analyze", path.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("field `model.path`"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
