//! `luenberger simulate`: the lesson's experiment and the Panda example through the binary, the
//! plots (SVG and PNG) and CSV written, a blow-up that keeps its partial trajectory, and bad
//! `[simulate]` values rejected with file, line and field.

mod common;
use common::{root, run};

use std::path::PathBuf;

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("luenberger-simulate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn lesson_experiment_through_the_cli() {
    let (code, out, err) = run(&["simulate", "examples/two_dof_simulate.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["steps_run"], 1000);
    assert_eq!(v["status"], "Completed");
    let final_error = v["metrics"]["final_error"].as_f64().unwrap();
    assert!(final_error < 1e-12, "final error {final_error:e}");
    assert_eq!(v["error_norms"].as_array().unwrap().len(), 1000);
    // The human report says the same.
    let (code, out, _) = run(&["simulate", "examples/two_dof_simulate.toml"]);
    assert_eq!(code, 0);
    assert!(out.contains("1000 periods") && out.contains("final"), "{out}");
}

/// The Panda example, shortened, with plots and CSV: every file is complete (PNG signature, SVG
/// closing tag, one CSV row per period) and no temporary file is left behind.
#[test]
fn panda_example_writes_plots_and_csv() {
    let dir = temp_dir("panda");
    let csv = dir.join("run.csv");
    let (code, out, err) = run(&[
        "simulate",
        "examples/panda_simulate.toml",
        "--steps",
        "400",
        "--plot",
        dir.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["steps_run"], 400);
    let sweep = v["sweep"]["runs"].as_array().unwrap();
    assert_eq!(sweep.len(), 6);
    assert_eq!(v["sweep"]["worst"], 5, "the 1.4 mass scale is the worst case");
    for name in ["error", "velocity", "poles", "sweep"] {
        let png = std::fs::read(dir.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        let svg = std::fs::read_to_string(dir.join(format!("{name}.svg"))).unwrap();
        assert!(svg.trim_end().ends_with("</svg>"), "{name}.svg");
        assert!(svg.contains("<text"), "{name}.svg has no text");
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 401);
    assert!(lines[0].starts_with("t,x0,"));
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // Kept for a look at the rendered plots (docs/verification.md describes them).
    if let Ok(keep) = std::env::var("LUENBERGER_KEEP_PLOTS") {
        for name in ["error", "velocity", "poles", "sweep"] {
            std::fs::copy(dir.join(format!("{name}.png")), PathBuf::from(&keep).join(format!("{name}.png")))
                .unwrap();
        }
    }
}

const UNSTABLE: &str = r#"
[model]
kind = "matrices"
domain = "discrete"
ts = 0.01
A = [[1.5, 0.0], [0.0, 1.2]]
B = [[1.0], [1.0]]
C = [[1.0, 1.0]]

[observer]
poles = [0.1, 0.2]

[simulate]
steps = 1000
x0 = [1.0, 1.0]
"#;

/// A plant that blows up: the run stops at the bound, exits 1 with the step and the norm, and the
/// CSV holds the 35 periods before — complete, not truncated.
#[test]
fn blow_up_keeps_the_partial_trajectory() {
    let dir = temp_dir("blowup");
    let file = dir.join("unstable.toml");
    std::fs::write(&file, UNSTABLE).unwrap();
    let csv = dir.join("partial.csv");
    let (code, _, err) = run(&["simulate", file.to_str().unwrap(), "--csv", csv.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("diverged after 35 periods"), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 36);
}

/// Each bad `[simulate]` value: exit 2, the file, the line and the field in the message.
#[test]
fn bad_simulate_values_are_rejected_with_their_location() {
    let dir = temp_dir("bad");
    let base = std::fs::read_to_string(root().join("examples/two_dof_simulate.toml")).unwrap();
    let cases: [(&str, &str, &str); 8] = [
        ("steps = 1000", "duration = -1.0", "simulate.duration"),
        ("steps = 1000", "steps = 0", "simulate.steps"),
        ("steps = 1000", "steps = 10\nnoise_std = -0.1", "simulate.noise_std"),
        ("steps = 1000", "steps = 10\nnoise_std = nan", "simulate.noise_std"),
        ("steps = 1000", "steps = 10\ncounts_per_revolution = -5.0", "simulate.counts_per_revolution"),
        ("steps = 1000", "steps = 10\ndelay = 10", "simulate.delay"),
        ("steps = 1000", "steps = 10\nsubsteps = 0", "simulate.substeps"),
        ("steps = 1000", "steps = 10\ncolour = 3", "simulate"),
    ];
    for (i, (from, to, field)) in cases.iter().enumerate() {
        let path = dir.join(format!("bad{i}.toml"));
        std::fs::write(&path, base.replace(from, to)).unwrap();
        let (code, _, err) = run(&["simulate", path.to_str().unwrap()]);
        assert_eq!(code, 2, "{to}: {err}");
        assert!(err.contains(&path.display().to_string()), "{to}: {err}");
        assert!(err.contains(field), "{to}: no {field} in {err}");
        if *field != "simulate" {
            assert!(err.contains(&format!("{}:", path.display())), "{to}: no line in {err}");
        }
    }
    // Mismatch factors ≤ 0 (on the Panda file).
    let panda = std::fs::read_to_string(root().join("examples/panda_simulate.toml"))
        .unwrap()
        .replace("../crates", &root().join("crates").display().to_string());
    let path = dir.join("bad_sweep.toml");
    std::fs::write(&path, panda.replace("mass = [0.8,", "mass = [0.0,")).unwrap();
    let (code, _, err) = run(&["simulate", path.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("simulate.sweep"), "{err}");
    // Command-line values.
    let (code, _, err) = run(&["simulate", "examples/two_dof_simulate.toml", "--duration", "0"]);
    assert_eq!(code, 2, "{err}");
    let (code, _, err) = run(&["simulate", "examples/two_dof_simulate.toml", "--steps", "-3"]);
    assert_eq!(code, 2, "{err}");
}

/// `luenberger demo` (issue #13 with #12): the convergence experiment's plots are written into
/// `OUT/plots/` (error norm, velocities, pole map; complete SVG with text and PNG each), the
/// output says where, the experiment still converges, and a second run without `--force` is
/// refused (exit 2) without touching the plots.
#[test]
fn demo_writes_the_experiment_plots_and_says_so() {
    let dir = temp_dir("demo");
    let out_dir = dir.join("luenberger-demo");
    let out_arg = out_dir.to_str().unwrap();
    let (code, out, err) = run(&["demo", "--out", out_arg]);
    assert_eq!(code, 0, "{err}\n{out}");
    let plots = out_dir.join("plots");
    assert!(out.contains("Plots") && out.contains(&format!("6 files in {}/", plots.display())), "{out}");
    for name in ["error", "velocity", "poles"] {
        assert!(out.contains(&format!("{name}.png")), "{name}.png not named in\n{out}");
        let png = std::fs::read(plots.join(format!("{name}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{name}.png");
        let svg = std::fs::read_to_string(plots.join(format!("{name}.svg"))).unwrap();
        assert!(svg.trim_end().ends_with("</svg>") && svg.contains("<text"), "{name}.svg");
    }
    assert!(out.contains("error below 1e-6 of its start after"), "{out}");
    assert!(out_dir.join("cpp").is_dir() && out_dir.join("rust").is_dir());
    let leftovers: Vec<_> = std::fs::read_dir(&plots)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    let before = std::fs::read(plots.join("error.svg")).unwrap();
    let (code, _, err) = run(&["demo", "--out", out_arg]);
    assert_eq!(code, 2, "a non-empty output directory without --force: {err}");
    assert_eq!(std::fs::read(plots.join("error.svg")).unwrap(), before);
    let (code, _, err) = run(&["demo", "--out", out_arg, "--force"]);
    assert_eq!(code, 0, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
