//! Issue 15 through the binary: pole errors and error locations (items 9, 10), conflicting
//! settings (6), output errors (3), input limits (2), huge entries (1).

mod common;
use common::{root, run};

use std::io::Read as _;
use std::path::PathBuf;
use std::process::{Command, Stdio};

fn write(name: &str, text: &str) -> PathBuf {
    common::write_temp("issue15", name, text)
}

const JOINT: &str = "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n";
const DISCRETE: &str = "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n[discretize]\nts = 0.001\n";

fn assert_file_error(name: &str, text: &str, location: &str) {
    let p = write(name, text);
    let (code, _, err) = run(&["design", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{name}: {err}");
    assert!(err.contains(location), "{name}: expected `{location}` in: {err}");
    assert!(!err.contains("panicked"), "{name}: {err}");
}

#[test]
fn pole_errors_are_status_2_with_file_line_and_field() {
    // Line 7 holds the poles (after the 6 lines of DISCRETE's header and [observer]).
    assert_file_error(
        "empty.toml",
        &format!("{DISCRETE}[observer]\npoles = []\n"),
        ":8: field `observer.poles`",
    );
    assert_file_error(
        "long.toml",
        &format!("{DISCRETE}[observer]\npoles = [0.1, 0.2, 0.3]\n"),
        ":8: field `observer.poles`",
    );
    assert_file_error("nan.toml", &format!("{DISCRETE}[observer]\npoles = [nan, 0.2]\n"), ":8:");
    assert_file_error("inf.toml", &format!("{DISCRETE}[observer]\npoles = [0.1, -inf]\n"), ":8:");
    assert_file_error("nan_str.toml", &format!("{DISCRETE}[observer]\npoles = [\"nan\", 0.2]\n"), ":8:");
    assert_file_error(
        "unpaired.toml",
        &format!("{DISCRETE}[observer]\npoles = [\"0.5+0.1j\", 0.2]\n"),
        ":8: field `observer.poles`",
    );
    assert_file_error(
        "current_continuous.toml",
        &format!("{JOINT}[observer]\npoles = [-1.0, -2.0]\nform = \"current\"\n"),
        ":7: field `observer.form`",
    );
    // s = 1e6 with Ts = 0.001: z = e^1000 = inf.
    assert_file_error(
        "maps_to_inf.toml",
        &format!("{DISCRETE}[controller]\npoles = [1e6, -2.0]\npoles_domain = \"continuous\"\n"),
        ":8: field `controller.poles`",
    );
}

#[test]
fn errors_name_the_field_and_its_line() {
    // A type error names the field, not the value ("`0.0`", "`true`").
    let p = write("type.toml", &format!("{DISCRETE}[observer]\npoles = [0.1, 0.2]\nform = 0.0\n"));
    let (code, _, err) = run(&["design", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(":9:") && err.contains("observer.form"), "{err}");
    assert!(!err.contains("field `0.0`"), "{err}");
    let p = write("bool.toml", &format!("{DISCRETE}[observer]\npoles = true\n"));
    let (_, _, err) = run(&["design", p.to_str().unwrap()]);
    assert!(err.contains(":8:") && err.contains("observer.poles") && !err.contains("field `true`"), "{err}");
    // A syntax error names the key of its line, not a token ("field `]`").
    let p = write("syntax.toml", &format!("{DISCRETE}[observer]\npoles = [0.1, 0.2\n"));
    let (code, _, err) = run(&["design", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(!err.contains("field `]`"), "{err}");
    // `[observer]  # comment` keeps its line.
    let p =
        write("comment.toml", &format!("{DISCRETE}[observer]  # the estimator\npoles = [0.1, 0.2, 0.3]\n"));
    let (_, _, err) = run(&["design", p.to_str().unwrap()]);
    assert!(err.contains(":8: field `observer.poles`"), "{err}");
    // JSON: the offending `poles`, in [observer], not the first `poles` of the file (controller's).
    let json = r#"{
  "model": {"kind": "joints", "d": [1.0], "b": [5.0]},
  "discretize": {"ts": 0.001},
  "controller": {
    "poles": [0.9, 0.8]
  },
  "observer": {
    "poles": [0.5]
  }
}
"#;
    let p = write("second.json", json);
    let (code, _, err) = run(&["design", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains(":8: field `observer.poles`"), "{err}");
}

#[test]
fn conflicting_settings_are_errors() {
    let discrete_model = "[model]\nkind = \"matrices\"\ndomain = \"discrete\"\nts = 0.01\nA = [[1.0]]\nB = [[1.0]]\nC = [[1.0]]\n";
    let p = write("both.toml", &format!("{discrete_model}[discretize]\nts = 0.5\nmethod = \"tustin\"\n"));
    for cmd in ["analyze", "discretize"] {
        let (code, _, err) = run(&[cmd, p.to_str().unwrap()]);
        assert_eq!(code, 2, "{cmd}: {err}");
        assert!(err.contains("discretize.ts") && err.contains("already discrete"), "{cmd}: {err}");
    }
    let p = write("discrete.toml", discrete_model);
    let (code, _, err) = run(&["discretize", p.to_str().unwrap(), "--ts", "0.5", "--method", "tustin"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("already discrete") && err.contains("--ts"), "{err}");
    // A command-line override is not blamed on a line of the file.
    let blamed_line = err
        .match_indices("discrete.toml:")
        .any(|(i, m)| err[i + m.len()..].starts_with(|c: char| c.is_ascii_digit()));
    assert!(!blamed_line, "{err}");
    let (code, _, err) = run(&["discretize", p.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn write_errors_and_closed_pipes() {
    // `> /dev/full`: an error naming the write, status 1, no panic.
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_luenberger"))
        .args(["analyze", "examples/two_dof.toml", "--json"])
        .current_dir(root())
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot write the output") && !err.contains("panicked"), "{err}");
    // `| head -1`: the reader leaves after one line; the program ends quietly.
    let mut child = Command::new(env!("CARGO_BIN_EXE_luenberger"))
        .args(["analyze", "examples/two_dof.toml"])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
}

#[test]
fn input_limits() {
    // /dev/zero never ends: the read stops at the limit.
    let (code, _, err) = run(&["design", "/dev/zero"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("larger than the limit"), "{err}");
    // Entries of 1e155 (nalgebra's SVD panicked on them): an answer or a typed error, never 101.
    let big = "[model]\nkind = \"matrices\"\nA = [[1e155, 1e155], [1e155, 1e155]]\nB = [[1e155], [1e155]]\nC = [[1e155, 1e155]]\n[observer]\npoles = [-1.0, -2.0]\n";
    let p = write("big.toml", big);
    for cmd in ["analyze", "design"] {
        let (code, _, err) = run(&[cmd, p.to_str().unwrap()]);
        assert!(code == 0 || code == 1 || code == 2, "{cmd}: status {code}: {err}");
        assert!(!err.contains("panicked"), "{cmd}: {err}");
    }
}

#[test]
fn misleading_messages() {
    // second_order accepts only a symmetric positive definite M0.
    for (name, m0) in [("nonsym", "[[1.0, 0.5], [0.0, 1.0]]"), ("indef", "[[1.0, 0.0], [0.0, -1.0]]")] {
        let text = format!("[model]\nkind = \"second_order\"\nM0 = {m0}\nD0 = [[1.0, 0.0], [0.0, 1.0]]\n");
        let p = write(&format!("{name}.toml"), &text);
        let (code, _, err) = run(&["analyze", p.to_str().unwrap()]);
        assert_eq!(code, 2, "{name}: {err}");
        assert!(err.contains("model.M0"), "{name}: {err}");
    }
    // C = 0: said in the observer's terms, not "rank(B) = 0".
    let text = "[model]\nkind = \"matrices\"\nA = [[0.0, 1.0], [0.0, 0.0]]\nB = [[0.0], [1.0]]\nC = [[0.0, 0.0]]\n[observer]\npoles = [-1.0, -2.0]\n";
    let p = write("c_zero.toml", text);
    let (_, _, err) = run(&["design", p.to_str().unwrap()]);
    assert!(err.contains("output matrix is zero") && !err.contains("rank(B)"), "{err}");
}

#[test]
fn overflowing_operating_points_and_discretizations_name_their_cause() {
    // qd0 = [1e200]*7 on the Panda: the Coriolis terms overflow. The error names qd0, not
    // "matrix A ... NaN at (7, 0)".
    let panda = root().join("crates/luenberger-robot/tests/data/robots/panda.urdf");
    let text = format!(
        "[model]\nkind = \"urdf\"\npath = \"{}\"\njoints = [\"panda_joint1\", \"panda_joint2\", \"panda_joint3\", \"panda_joint4\", \"panda_joint5\", \"panda_joint6\", \"panda_joint7\"]\nlock = {{ panda_finger_joint1 = 0.0 }}\nq0 = [0.0, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0]\nqd0 = [1e200, 1e200, 1e200, 1e200, 1e200, 1e200, 1e200]\n",
        panda.display()
    );
    let p = write("qd0_overflow.toml", &text);
    let (code, _, err) = run(&["analyze", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("field `model.qd0`") && err.contains("overflow"), "{err}");
    assert!(!err.contains("matrix A") && !err.contains("NaN"), "{err}");
    // Forward Euler with A·Ts beyond f64: the discretization overflowed, not "matrix A has a
    // non-finite entry".
    let text = "[model]\nkind = \"matrices\"\nA = [[1e300]]\nB = [[1.0]]\nC = [[1.0]]\n[discretize]\nts = 1e10\nmethod = \"euler\"\n";
    let p = write("euler_overflow.toml", text);
    let (code, _, err) = run(&["discretize", p.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("forward Euler") && err.contains("overflowed") && err.contains("discretize.ts"),
        "{err}"
    );
    assert!(!err.contains("non-finite entry"), "{err}");
}
