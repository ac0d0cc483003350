//! The built `luenberger` binary on the shipped example and on small design files.

use std::path::PathBuf;
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_luenberger"))
}

fn example() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/two_dof.toml")
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("binary runs")
}

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("luenberger-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn analyze_reports_the_lesson_model_observable_and_prints_ad_bd() {
    let out = run(&["analyze", example().to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("verdict: observable; detectable"), "{text}");
    assert!(text.contains("margin: smallest PBH singular value"), "{text}");
    assert!(text.contains("Ad =") && text.contains("Bd ="), "{text}");
    // 1 - e^{-0.001} = 0.000999500166625..., printed with 12 decimals.
    assert!(text.contains("0.000999500167"), "{text}");
    assert!(text.contains("0.004997500833"), "{text}");
}

#[test]
fn analyze_json_is_machine_readable() {
    let out = run(&["analyze", example().to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["name"], "two_dof");
    assert_eq!(v["model"]["observability"]["holds"], true);
    assert_eq!(v["discretized"]["observability"]["matrix_rank"]["rank"], 4);
    let ad = &v["discretized"]["model"]["a"];
    let e = (-0.001f64).exp();
    assert!((ad[2][2].as_f64().unwrap() - e).abs() < 1e-15);
}

#[test]
fn discretize_json_matches_the_closed_form() {
    let out = run(&["discretize", example().to_str().unwrap(), "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ts = 0.001f64;
    let one_minus_em = -(-ts).exp_m1();
    let b = &v["model"]["b"];
    assert!((b[2][0].as_f64().unwrap() - 5.0 * one_minus_em).abs() < 1e-17);
    // 5 (Ts − (1 − e^{−Ts})) ≈ 2.5e-6: ZOH entries are accurate relative to ‖Bd‖ (≈ 5e-3).
    let b00 = b[0][0].as_f64().unwrap();
    let exact = 5.0 * (ts - one_minus_em);
    assert!((b00 - exact).abs() < 1e-15 * 5e-3, "{b00:e} vs {exact:e}: {:e}", (b00 - exact).abs());
    assert_eq!(v["method"], "zoh");
    assert_eq!(v["model"]["ts"], 0.001);
}

#[test]
fn discretize_overrides_and_other_model_kinds() {
    let so = temp_file(
        "second_order.toml",
        "[model]\nkind = \"second_order\"\nM0 = [[2.0, 0.0], [0.0, 1.0]]\nD0 = [[1.0, 0.0], [0.0, 1.0]]\nmeasured = [0]\n",
    );
    let out = run(&["discretize", so.to_str().unwrap(), "--ts", "0.01", "--method", "foh", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["method"], "foh");
    assert_eq!(v["model"]["c"].as_array().unwrap().len(), 1);
    // Position of joint 1 is not measured and joint 1 is decoupled: unobservable, not detectable.
    let out = run(&["analyze", so.to_str().unwrap()]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("verdict: NOT observable; NOT detectable"), "{text}");
    let m = temp_file(
        "matrices.json",
        r#"{"model": {"kind": "matrices", "A": [[0.0, 1.0], [0.0, 0.0]], "B": [[0.0], [1.0]], "C": [[1.0, 0.0]], "domain": "discrete", "ts": 0.1}}"#,
    );
    let out = run(&["analyze", m.to_str().unwrap(), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"]["model"]["domain"], "discrete");
    assert!(v["discretized"].is_null());
}

#[test]
fn interleaved_order_matches_the_lessons_python_matrices() {
    let f = temp_file("inter.toml", "[model]\nkind = \"joints\"\nd = [1.0, 1.0]\nb = [5.0, 5.0]\nstate_order = \"interleaved\"\n[discretize]\nts = 0.001\n");
    let out = run(&["discretize", f.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Lesson section 6: Bc = [[0,0],[b,0],[0,0],[0,b]], so Bd rows 1 and 3 carry the inputs.
    let b = &v["model"]["b"];
    assert!(b[1][0].as_f64().unwrap() > 0.004 && b[3][1].as_f64().unwrap() > 0.004);
    assert_eq!(b[2][0].as_f64().unwrap(), 0.0);
    assert_eq!(v["model"]["c"], serde_json::json!([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]));
}

/// A 105-joint model (210 states, above `PROGRESS_MIN_STATES`): the analysis completes with its
/// verdicts. With stderr not a terminal the progress bar stays silent; on a terminal (a
/// pseudo-terminal from util-linux's `script`, part of every Debian base system) it is drawn.
#[test]
fn large_analysis_shows_progress_only_on_a_terminal() {
    let joints = 105;
    let list = |v: f64| vec![v.to_string(); joints].join(", ");
    let path = temp_file(
        "large_joints.toml",
        &format!("[model]\nkind = \"joints\"\nd = [{}]\nb = [{}]\n", list(1.5), list(4.0)),
    );
    let out = run(&["analyze", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("verdict: observable; detectable"), "{text}");
    assert!(
        out.stderr.is_empty(),
        "progress output off a terminal: {}",
        String::from_utf8_lossy(&out.stderr)
    );

    let cmd = format!("{} analyze {} >/dev/null", env!("CARGO_BIN_EXE_luenberger"), path.display());
    let tty =
        Command::new("script").args(["-qec", &cmd, "/dev/null"]).output().expect("util-linux script runs");
    assert!(tty.status.success(), "{}", String::from_utf8_lossy(&tty.stderr));
    let drawn = String::from_utf8_lossy(&tty.stdout);
    assert!(
        drawn.contains("observability") && drawn.contains("/3"),
        "no progress bar on a terminal: {drawn:?}"
    );
}
