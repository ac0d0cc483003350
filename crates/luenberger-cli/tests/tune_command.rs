//! `[lqr]` / `[kalman]` in `luenberger design` and `luenberger tune` through the binary: table,
//! JSON and CSV output, the recommendation, and rejected sections.

mod common;
use common::{root, run};

use std::path::PathBuf;

fn write(name: &str, text: &str) -> PathBuf {
    common::write_temp("tune-test", name, text)
}

#[test]
fn design_reports_lqr_kalman_and_the_lqg_separation() {
    let (code, out, err) = run(&["design", "examples/two_dof_kalman.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let r = &v["riccati"];
    assert_eq!(r["lqr"]["gain"].as_array().unwrap().len(), 2);
    assert_eq!(r["lqr"]["riccati"]["status"], "converged");
    let k = &r["kalman"];
    assert_eq!(k["predictor_gain"].as_array().unwrap().len(), 4);
    assert_eq!(k["filter_gain"].as_array().unwrap().len(), 4);
    let seps = r["lqg_separation"].as_array().unwrap();
    assert_eq!(seps.len(), 2);
    assert!(seps.iter().all(|s| s["holds"] == true));
    let (code, out, err) = run(&["design", "examples/two_dof_kalman.toml"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("predictor gain L") && out.contains("filter gain M") && out.contains("LQG separation"),
        "{out}"
    );
}

#[test]
fn tune_table_json_and_csv_agree() {
    let (code, table, err) = run(&["tune", "examples/two_dof_kalman.toml"]);
    assert_eq!(code, 0, "{err}");
    assert!(table.contains("Kalman") && table.contains("recommended"), "{table}");
    let (code, out, err) = run(&["tune", "examples/two_dof_kalman.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 9);
    let rms: Vec<f64> = points.iter().map(|p| p["velocity_rms"].as_f64().unwrap()).collect();
    let kal = v["kalman"]["velocity_rms"].as_f64().unwrap();
    assert!(rms.iter().all(|&r| kal <= r * (1.0 + 1e-9)), "kalman {kal} vs {rms:?}");
    // The recommendation is the smallest N converging within the target (150 steps).
    let rec = v["recommended"].as_f64().unwrap();
    let first_ok = points
        .iter()
        .find(|p| p["steps_to_converge"].as_u64().is_some_and(|s| s <= 150))
        .map(|p| p["factor"].as_f64().unwrap())
        .unwrap();
    assert_eq!(rec, first_ok);
    let (code, csv, err) = run(&["tune", "examples/two_dof_kalman.toml", "--csv"]);
    assert_eq!(code, 0, "{err}");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 9 + 1);
    assert!(lines[0].starts_with("label,factor,steps_to_converge,velocity_rms"));
    assert!(lines[10].starts_with("kalman,"));
}

#[test]
fn bad_sections_are_file_errors() {
    let base = std::fs::read_to_string(root().join("examples/two_dof_kalman.toml")).unwrap();
    let cases = [
        (
            "unknown_key.toml",
            base.replace("noise = \"continuous\"", "noise = \"continuous\"\nbogus = 1"),
            "bogus",
        ),
        ("bad_diag.toml", base.replace("q = [100.0, 100.0, 1.0, 1.0]", "q = [1.0, 2.0]"), "lqr.q"),
        ("bad_noise.toml", base.replace("noise = \"continuous\"", "noise = \"pink\""), "kalman.noise"),
        (
            "bad_form.toml",
            base.replace("target_steps = 150", "target_steps = 150\nform = \"sideways\""),
            "tune.form",
        ),
        (
            "bad_factor.toml",
            base.replace("factors = [1, 2, 3, 4, 5, 6, 8, 10, 15]", "factors = [-1.0]"),
            "tune.factors",
        ),
    ];
    for (name, text, needle) in cases {
        let p = write(name, &text);
        let (code, _, err) = run(&["tune", p.to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(needle), "{name}: {err}");
    }
    // Singular measurement noise is a computation error naming V.
    let p = write("zero_v.toml", &base.replace("v = 1e-9", "v = 0.0"));
    let (code, _, err) = run(&["design", p.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("positive definite"), "{err}");
}

#[test]
fn tune_plot_draws_the_tradeoff_with_the_kalman_point() {
    let dir = std::env::temp_dir().join(format!("luenberger-tune-plot-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.display().to_string();
    let (code, out, err) = run(&["tune", "examples/two_dof_kalman.toml", "--plot", &d]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("tune.svg") && out.contains("tune.png"), "{out}");
    let svg = std::fs::read_to_string(dir.join("tune.svg")).unwrap();
    assert!(svg.contains("Kalman gain") && svg.contains("N = 3") && svg.contains("recommended"), "{svg}");
    let png = std::fs::read(dir.join("tune.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "{} bytes", png.len());
    // No temporary file is left behind.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // With --json the stdout stays one JSON document; the files are named on stderr.
    let (code, out, err) = run(&["tune", "examples/two_dof_kalman.toml", "--json", "--plot", &d]);
    assert_eq!(code, 0, "{err}");
    assert!(serde_json::from_str::<serde_json::Value>(&out).is_ok());
    assert!(err.contains("tune.svg"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
