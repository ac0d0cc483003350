//! `luenberger design`: the lesson's 2-DOF observer through the binary (human and JSON output),
//! the controller + faster observer file with the separation check, and rejected design files.

mod common;
use common::run;

use std::path::PathBuf;

fn write(name: &str, text: &str) -> PathBuf {
    common::write_temp("design-test", name, text)
}

#[test]
fn lesson_observer_json_places_the_four_poles() {
    let (code, out, err) = run(&["design", "examples/two_dof.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["domain"], "discrete");
    let obs = &v["observer"];
    assert_eq!(obs["form"], "predictor");
    let gain = obs["gain"].as_array().unwrap();
    assert_eq!((gain.len(), gain[0].as_array().unwrap().len()), (4, 2));
    let achieved = obs["report"]["achieved"].as_array().unwrap();
    let want = [0.3, 0.35, 0.4, 0.45];
    for (a, w) in achieved.iter().zip(want) {
        let re = a[0].as_f64().or_else(|| a["re"].as_f64()).unwrap();
        assert!((re - w).abs() < 1e-10, "{a} vs {w}");
    }
    assert!(obs["report"]["max_relative_pole_error"].as_f64().unwrap() < 1e-10);
}

#[test]
fn lesson_observer_human_report() {
    let (code, out, err) = run(&["design", "examples/two_dof.toml"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("observer (Predictor form)"), "{out}");
    assert!(out.contains("kappa(X)"));
    assert!(out.contains("0.45 -> 0.45"), "{out}");
}

#[test]
fn controller_with_faster_current_observer_and_separation() {
    let (code, out, err) = run(&["design", "examples/two_dof_observer_controller.toml", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["observer"]["form"], "current");
    assert_eq!(v["separation"]["holds"], true);
    assert!(v["controller"]["report"]["max_relative_pole_error"].as_f64().unwrap() < 1e-10);
}

const MODEL: &str = "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n[discretize]\nts = 0.001\n";

#[test]
fn rejected_design_files_name_the_field() {
    let cases = [
        ("bad_pole.toml", "[observer]\npoles = [\"-2+xj\", 0.5]\n", "observer.poles"),
        ("bad_form.toml", "[observer]\npoles = [0.5, 0.6]\nform = \"kalman\"\n", "observer.form"),
        ("bad_method.toml", "[observer]\npoles = [0.5, 0.6]\nmethod = \"knv9\"\n", "observer.method"),
        ("both.toml", "[observer]\npoles = [0.5, 0.6]\nspeed_factor = 3.0\n", "observer.poles"),
        ("no_ctrl.toml", "[observer]\nspeed_factor = 3.0\n", "observer.speed_factor"),
        ("unknown_key.toml", "[observer]\npoles = [0.5, 0.6]\ngain = 3\n", "observer.gain"),
        ("nothing.toml", "", "observer"),
    ];
    for (name, extra, field) in cases {
        let p = write(name, &format!("{MODEL}{extra}"));
        let (code, _, err) = run(&["design", p.to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains(field), "{name}: {err}");
    }
}

#[test]
fn pole_errors_are_file_errors_and_computation_errors_exit_with_status_1() {
    // Three poles for a two-state model, or an unpaired complex pole: the file is wrong (issue 15
    // item 9), status 2 with the field.
    let p = write("count.toml", &format!("{MODEL}[observer]\npoles = [0.5, 0.6, 0.7]\n"));
    let (code, _, err) = run(&["design", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(":8: field `observer.poles`"), "{err}");
    let p = write("unpaired.toml", &format!("{MODEL}[observer]\npoles = [\"0.5+0.1j\", 0.6]\n"));
    let (code, _, err) = run(&["design", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("conjugate") && err.contains("observer.poles"), "{err}");
    // A valid file whose pair has a mode the output cannot see: the computation refuses (status 1).
    let text = "[model]\nkind = \"matrices\"\nA = [[-1.0, 0.0], [0.0, -2.0]]\nB = [[1.0], [1.0]]\nC = [[1.0, 0.0]]\n[observer]\npoles = [-3.0, -4.0]\n";
    let p = write("unobservable.toml", text);
    let (code, _, err) = run(&["design", p.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("unobservable"), "{err}");
}
