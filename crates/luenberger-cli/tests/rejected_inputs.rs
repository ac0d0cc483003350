//! Bad design files and arguments: a message naming the file, line and field, exit status 2, never
//! a panic.

use std::path::PathBuf;
use std::process::Command;

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("luenberger-cli-rejected-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Runs `luenberger <cmd> <file> [extra]` and returns (exit code, stderr).
fn fails(cmd: &str, file: &PathBuf, extra: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_luenberger")).arg(cmd).arg(file).args(extra).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!err.contains("panicked"), "panic: {err}");
    (out.status.code().unwrap_or(-1), err)
}

fn check(name: &str, text: &str, line: Option<usize>, field: &str, needle: &str) {
    let path = temp_file(name, text);
    for cmd in ["analyze", "discretize"] {
        let (code, err) = fails(cmd, &path, &[]);
        assert_eq!(code, 2, "{name} ({cmd}): {err}");
        let p = path.display().to_string();
        assert!(err.contains(&p), "{name}: no file name in {err}");
        if let Some(line) = line {
            assert!(err.contains(&format!("{p}:{line}")), "{name}: no line {line} in {err}");
        }
        assert!(err.contains(field), "{name}: no field {field} in {err}");
        assert!(err.contains(needle), "{name}: no `{needle}` in {err}");
    }
}

const HEAD: &str = "[model]\nkind = \"matrices\"\n";

#[test]
fn non_square_a() {
    check(
        "nonsquare.toml",
        &format!("{HEAD}A = [[1.0, 2.0]]\nB = [[1.0]]\nC = [[1.0, 0.0]]\n[discretize]\nts = 0.1\n"),
        Some(3),
        "model.A",
        "expected square",
    );
}

#[test]
fn mismatched_b_c_d() {
    check(
        "b.toml",
        &format!(
            "{HEAD}A = [[0.0, 1.0], [0.0, 0.0]]\nB = [[1.0]]\nC = [[1.0, 0.0]]\n[discretize]\nts = 0.1\n"
        ),
        Some(4),
        "model.B",
        "shape 1x1",
    );
    check(
        "c.toml",
        &format!(
            "{HEAD}A = [[0.0, 1.0], [0.0, 0.0]]\nB = [[0.0], [1.0]]\nC = [[1.0]]\n[discretize]\nts = 0.1\n"
        ),
        Some(5),
        "model.C",
        "shape 1x1",
    );
    check("d.toml", &format!("{HEAD}A = [[0.0, 1.0], [0.0, 0.0]]\nB = [[0.0], [1.0]]\nC = [[1.0, 0.0]]\nD = [[0.0, 1.0]]\n[discretize]\nts = 0.1\n"), Some(6), "model.D", "shape 1x2");
    check(
        "ragged.toml",
        &format!(
            "{HEAD}A = [[0.0, 1.0], [0.0]]\nB = [[0.0], [1.0]]\nC = [[1.0, 0.0]]\n[discretize]\nts = 0.1\n"
        ),
        Some(3),
        "model.A",
        "row 1 has 1 entries",
    );
    check(
        "joints.toml",
        "[model]\nkind = \"joints\"\nd = [1.0, 1.0]\nb = [5.0]\n[discretize]\nts = 0.1\n",
        Some(4),
        "model.b",
        "one per joint",
    );
}

#[test]
fn nan_and_inf() {
    check("nan.toml", &format!("{HEAD}A = [[0.0, nan], [0.0, 0.0]]\nB = [[0.0], [1.0]]\nC = [[1.0, 0.0]]\n[discretize]\nts = 0.1\n"), Some(3), "model.A", "non-finite");
    check(
        "inf.toml",
        "[model]\nkind = \"joints\"\nd = [1.0, inf]\nb = [5.0, 5.0]\n[discretize]\nts = 0.1\n",
        Some(3),
        "model.d",
        "non-finite entry inf",
    );
    check(
        "inf_m0.toml",
        "[model]\nkind = \"second_order\"\nM0 = [[-inf]]\nD0 = [[1.0]]\n[discretize]\nts = 0.1\n",
        Some(3),
        "model.M0",
        "non-finite",
    );
}

#[test]
fn bad_sample_times() {
    for (i, ts) in ["0.0", "-0.001", "nan", "inf"].iter().enumerate() {
        check(
            &format!("ts{i}.toml"),
            &format!("[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n[discretize]\nts = {ts}\n"),
            Some(6),
            "discretize.ts",
            "sample time",
        );
    }
    // Finite but so long that exp(A ts) overflows: the sample time is the field to change.
    check(
        "ts_overflow.toml",
        "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n[discretize]\nts = 1e300\n",
        Some(6),
        "discretize.ts",
        "overflow",
    );
    check(
        "dts.toml",
        &format!("{HEAD}A = [[1.0]]\nB = [[1.0]]\nC = [[1.0]]\ndomain = \"discrete\"\nts = -1.0\n"),
        Some(7),
        "model.ts",
        "sample time",
    );
    check(
        "dts_missing.toml",
        &format!("{HEAD}A = [[1.0]]\nB = [[1.0]]\nC = [[1.0]]\ndomain = \"discrete\"\n"),
        None,
        "model.ts",
        "needs its sample time",
    );
}

#[test]
fn empty_matrices() {
    check("empty.toml", &format!("{HEAD}A = []\nB = [[1.0]]\nC = [[1.0]]\n"), Some(3), "model.A", "empty");
    check(
        "empty_joints.toml",
        "[model]\nkind = \"joints\"\nd = []\nb = []\n",
        Some(3),
        "model.d",
        "is empty",
    );
}

#[test]
fn unknown_methods_kinds_and_keys() {
    check(
        "method.toml",
        "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n[discretize]\nts = 0.1\nmethod = \"matched\"\n",
        Some(7),
        "discretize.method",
        "unknown discretization method `matched`",
    );
    check(
        "kind.toml",
        "[model]\nkind = \"spline\"\nd = [1.0]\n",
        Some(2),
        "model.kind",
        "unknown model kind \"spline\"",
    );
    check("nokind.toml", "[model]\nd = [1.0]\n", None, "model.kind", "missing field `kind`");
    check("nomodel.toml", "name = \"x\"\n", None, "model", "missing field `model`");
    check(
        "key.toml",
        "name = \"x\"\ncolour = \"red\"\n[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n",
        Some(2),
        "colour",
        "unknown field",
    );
    check(
        "modelkey.toml",
        "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\nmass = 3.0\n",
        None,
        "mass",
        "unknown field",
    );
    check(
        "form.toml",
        "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n[discretize]\nts = 0.1\n[observer]\npoles = [0.5, 0.4]\nform = \"kalman\"\n",
        Some(9),
        "observer.form",
        "unknown observer form `kalman`; expected one of: predictor, current (filter)",
    );
    check(
        "order.toml",
        "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\nstate_order = \"zigzag\"\n",
        Some(5),
        "model.state_order",
        "unknown state order",
    );
    check("prewarp.toml", "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n[discretize]\nts = 0.1\nmethod = \"zoh\"\nprewarp = 3.0\n", Some(8), "discretize.prewarp", "only applies");
    check(
        "measured.toml",
        "[model]\nkind = \"second_order\"\nM0 = [[1.0]]\nD0 = [[1.0]]\nmeasured = [3]\n",
        Some(5),
        "model.measured",
        "out of range",
    );
    check(
        "singular.toml",
        "[model]\nkind = \"second_order\"\nM0 = [[1.0, 1.0], [1.0, 1.0]]\nD0 = [[1.0, 0.0], [0.0, 1.0]]\n",
        Some(3),
        "model.M0",
        "singular",
    );
}

#[test]
fn malformed_files() {
    check("syntax.toml", "[model\nkind = \"joints\"\n", Some(1), "syntax.toml", "");
    check("missing.toml", "[model]\nkind = \"joints\"\nd = [1.0]\n", None, "`b`", "missing field");
    check(
        "type.toml",
        "[model]\nkind = \"joints\"\nd = \"fast\"\nb = [1.0]\n",
        Some(3),
        "model.d",
        "invalid type",
    );
    check("bad.json", "{\"model\": {\"kind\": \"joints\", \"d\": [1.0],}}", Some(1), "bad.json", "");
    let missing = PathBuf::from("/nonexistent/luenberger/design.toml");
    let (code, err) = fails("analyze", &missing, &[]);
    assert_eq!(code, 2);
    assert!(err.contains("/nonexistent/luenberger/design.toml") && err.contains("cannot read"), "{err}");
}

#[test]
fn bad_arguments() {
    let f = temp_file("ok.toml", "[model]\nkind = \"joints\"\nd = [1.0]\nb = [5.0]\n");
    let (code, err) = fails("discretize", &f, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no [discretize] section"), "{err}");
    let (code, err) = fails("discretize", &f, &["--ts", "0.1", "--method", "warp"]);
    assert_eq!(code, 2);
    assert!(err.contains("unknown discretization method"), "{err}");
    let (code, err) = fails("analyze", &f, &["--margin=-1"]);
    assert_eq!(code, 2);
    assert!(err.contains("--margin"), "{err}");
    let (code, _) = fails("discretize", &f, &["--ts", "abc"]);
    assert_eq!(code, 2);
}
