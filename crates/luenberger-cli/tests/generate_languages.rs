//! Issue #13: every generated language, compiled and run on the fixed input sequence, against
//! `luenberger-runtime`.
//!
//! For the lesson's 2-DOF designs (observer; observer and controller) and the 14-state Panda
//! (observer; observer and controller with torque saturation), `luenberger generate --json`
//! writes each language and prints the deployment data. The runtime observer/controller is built
//! from that data with the runtime's own constructors, run on the finite part of the sequence, and
//! each language's printed estimates and commands must match it to 1e-12 relative (norm-wise per
//! vector, f64). The generated self-test must also print `selftest: PASS`: it checks the NaN
//! measurement (rejected, counted, prediction kept), the health counters and `reinitialize`
//! against the design tool's mirror of the fault policy; the test reads the NaN step's status and
//! the health line itself too, for every language, the generated Rust (on the runtime) included.
//!
//! A language whose toolchain is missing is skipped with a message, unless the environment
//! variable `CI` is set: then it is a failure.

use luenberger_runtime::{
    InputLimits, LinearModel, Observer, ObserverController, ObserverForm, OperatingPoint,
};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Norm-wise relative tolerance of the f64 comparison (issue #13).
const TOL_F64: f64 = 1e-12;
/// Norm-wise relative tolerance of the f32 comparison (issue #13).
const TOL_F32: f64 = 1e-5;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[derive(Debug, Deserialize)]
struct Out {
    spec: Spec,
}

#[derive(Debug, Deserialize)]
struct Spec {
    names: Names,
    nx: usize,
    form: String,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
    gain: Vec<Vec<f64>>,
    x0: Vec<f64>,
    u0: Vec<f64>,
    y0: Vec<f64>,
    drift: Vec<f64>,
    controller: Option<Ctl>,
    selftest_f64: Test,
    selftest_f32: Test,
}

#[derive(Debug, Deserialize)]
struct Names {
    snake: String,
    camel: String,
}

#[derive(Debug, Deserialize)]
struct Ctl {
    k: Vec<Vec<f64>>,
    lower: Vec<Option<f64>>,
    upper: Vec<Option<f64>>,
}

#[derive(Debug, Deserialize)]
struct Test {
    reset: Vec<f64>,
    ys: Vec<Vec<Option<f64>>>,
    us: Vec<Vec<f64>>,
}

fn arr<const R: usize, const C: usize>(m: &[Vec<f64>]) -> [[f64; C]; R] {
    assert_eq!(m.len(), R);
    core::array::from_fn(|i| core::array::from_fn(|j| m[i][j]))
}

fn vecn<const N: usize>(v: &[f64]) -> [f64; N] {
    assert_eq!(v.len(), N);
    core::array::from_fn(|i| v[i])
}

/// Runtime trajectories, tag → step → values: `x` observer estimates, `u` commands, `c`
/// controller estimates, over the finite steps.
type Trajectories = BTreeMap<String, Vec<Vec<f64>>>;

fn runtime<const NX: usize, const NU: usize, const NY: usize>(s: &Spec, single: bool) -> Trajectories {
    let model = LinearModel {
        a: arr::<NX, NX>(&s.a),
        b: arr::<NX, NU>(&s.b),
        c: arr::<NY, NX>(&s.c),
        d: arr::<NY, NU>(&s.d),
    };
    let op = OperatingPoint {
        x: vecn::<NX>(&s.x0),
        u: vecn::<NU>(&s.u0),
        y: vecn::<NY>(&s.y0),
        drift: vecn::<NX>(&s.drift),
    };
    let form = if s.form == "predictor" { ObserverForm::Predictor } else { ObserverForm::Current };
    let obs = Observer::<f64, NX, NU, NY>::try_new(form, &model, &arr::<NX, NY>(&s.gain), &op).unwrap();
    let t = if single { &s.selftest_f32 } else { &s.selftest_f64 };
    let finite = t.ys.len() - 1;
    let y = |k: usize| -> [f64; NY] { core::array::from_fn(|i| t.ys[k][i].unwrap()) };
    let mut out = Trajectories::new();
    macro_rules! run {
        ($ty:ty) => {{
            let mut o = obs.cast::<$ty>();
            o.reset(&vecn::<NX>(&t.reset).map(|v| v as $ty));
            let xs = out.entry("x".into()).or_default();
            for k in 0..finite {
                o.update(&y(k).map(|v| v as $ty), &vecn::<NU>(&t.us[k]).map(|v| v as $ty));
                xs.push(o.estimate().iter().map(|&v| v as f64).collect());
            }
            if let Some(c) = &s.controller {
                let lower = core::array::from_fn(|i| c.lower[i].unwrap_or(f64::NEG_INFINITY));
                let upper = core::array::from_fn(|i| c.upper[i].unwrap_or(f64::INFINITY));
                let ctl = ObserverController::<f64, NX, NU, NY>::try_new(
                    obs.clone(),
                    &arr::<NU, NX>(&c.k),
                    &InputLimits { lower, upper },
                )
                .unwrap();
                let mut ctl = ctl.cast::<$ty>();
                ctl.observer_mut().reset(&vecn::<NX>(&t.reset).map(|v| v as $ty));
                for k in 0..finite {
                    let cmd = ctl.step(&y(k).map(|v| v as $ty));
                    out.entry("u".into()).or_default().push(cmd.u.iter().map(|&v| v as f64).collect());
                    out.entry("c".into())
                        .or_default()
                        .push(ctl.observer().estimate().iter().map(|&v| v as f64).collect());
                }
            }
        }};
    }
    if single {
        run!(f32)
    } else {
        run!(f64)
    }
    out
}

/// The printed lines of a self-test: tag → step → values (the `x`, `u`, `c` lines, and the
/// plain-array Java variant's `ax`, `au`, `ac`).
fn parse(text: &str, nu: usize) -> Trajectories {
    let mut out = Trajectories::new();
    for line in text.lines() {
        let mut it = line.split_whitespace();
        let Some(tag) = it.next() else { continue };
        let base = tag.trim_start_matches('a');
        if !matches!(base, "x" | "u" | "c") || tag.len() > 2 {
            continue;
        }
        let fields: Vec<&str> = it.collect();
        // x k status v..., u k status sat... v..., c k v...
        let skip = match base {
            "x" => 2,
            "u" => 2 + nu,
            _ => 1,
        };
        let values: Vec<f64> = fields[skip..]
            .iter()
            .map(|f| {
                let t = f.replace('`', "").replace("*^", "e").replace("×10^", "e");
                t.parse::<f64>().unwrap_or_else(|_| panic!("cannot read {f:?} in {line:?}"))
            })
            .collect();
        out.entry(tag.to_string()).or_default().push(values);
    }
    out
}

fn compare(lang: &str, case: &str, got: &Trajectories, want: &Trajectories, tol: f64) {
    for (tag, rows) in got {
        let base = tag.trim_start_matches('a');
        let expected = want.get(base).unwrap_or_else(|| panic!("{lang} {case}: unexpected lines {tag}"));
        for (k, e) in expected.iter().enumerate() {
            let g = rows.get(k).unwrap_or_else(|| panic!("{lang} {case}: {tag} step {k} missing"));
            let num = g.iter().zip(e).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            let den = e.iter().map(|b| b.abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
            assert!(
                num <= tol * den,
                "{lang} {case}: {tag} step {k}: relative error {:.3e} > {tol:e}\n got  {g:?}\n want {e:?}",
                num / den
            );
        }
    }
    for tag in want.keys() {
        assert!(got.contains_key(tag.as_str()), "{lang} {case}: no `{tag}` lines printed");
    }
}

fn have(program: &str, args: &[&str]) -> bool {
    Command::new(program).args(args).output().map(|o| o.status.success()).unwrap_or(false)
}

/// `Some(reason)` when the toolchain of `lang` is missing.
fn missing(lang: &str) -> Option<String> {
    let ok = match lang {
        "c" => have("cc", &["--version"]),
        "cpp" => have("c++", &["--version"]) && Path::new("/usr/include/eigen3/Eigen/Dense").exists(),
        "java" => have("javac", &["-version"]) && Path::new(EJML_CORE).exists(),
        "python" => have(&python(), &["-c", "import numpy"]),
        "matlab" => have("octave", &["--version"]),
        "wolfram" => have(&mathics(), &["--version"]),
        "rust" => have("cargo", &["--version"]),
        _ => false,
    };
    (!ok).then(|| format!("toolchain for {lang} not found"))
}

const EJML_CORE: &str = "/usr/share/java/ejml-core.jar";
const EJML_CP: &str =
    "/usr/share/java/ejml-core.jar:/usr/share/java/ejml-ddense.jar:/usr/share/java/ejml-fdense.jar";

/// The Python with numpy: `$LUENBERGER_PYTHON`, else `python3` on the PATH.
fn python() -> String {
    std::env::var("LUENBERGER_PYTHON").unwrap_or_else(|_| "python3".to_string())
}

/// The Mathics3 interpreter: `$LUENBERGER_MATHICS`, else `mathics` on the PATH.
fn mathics() -> String {
    std::env::var("LUENBERGER_MATHICS").unwrap_or_else(|_| "mathics".to_string())
}

fn sh(dir: &Path, program: &str, args: &[&str]) -> String {
    let out = Command::new(program)
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .unwrap_or_else(|e| panic!("{program} in {}: {e}", dir.display()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{program} {args:?} in {} failed:\n{stdout}\n{}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// Compiles (where needed) and runs the self-test of `lang` in `dir`; returns what it printed.
fn run_language(lang: &str, dir: &Path, s: &Spec) -> String {
    let n = &s.names.snake;
    match lang {
        "c" => {
            let obs = format!("{n}_observer.c");
            let st = format!("{n}_selftest.c");
            sh(
                dir,
                "cc",
                &[
                    "-std=c99",
                    "-O2",
                    "-Wall",
                    "-Werror",
                    "-ffp-contract=off",
                    &obs,
                    &st,
                    "-lm",
                    "-o",
                    "selftest",
                ],
            );
            sh(dir, "./selftest", &[])
        }
        "cpp" => {
            let st = format!("{n}_selftest.cpp");
            sh(
                dir,
                "c++",
                &["-std=c++17", "-O2", "-Wall", "-Werror", "-I/usr/include/eigen3", &st, "-o", "selftest"],
            );
            sh(dir, "./selftest", &[])
        }
        "java" => {
            let files: Vec<String> = std::fs::read_dir(dir)
                .unwrap()
                .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
                .filter(|f| f.ends_with(".java"))
                .collect();
            let mut args = vec!["-cp", EJML_CP, "-d", "."];
            args.extend(files.iter().map(String::as_str));
            sh(dir, "javac", &args);
            let cp = format!("{EJML_CP}:.");
            sh(dir, "java", &["-cp", &cp, &format!("{}SelfTest", s.names.camel)])
        }
        "python" => sh(dir, &python(), &[&format!("{n}_observer.py")]),
        "matlab" => sh(
            dir,
            "octave",
            &["--traditional", "-q", "--no-gui", "--eval", &format!("exit(~{n}_selftest())")],
        ),
        "wolfram" => sh(dir, &mathics(), &["-f", &format!("{n}_selftest.wl")]),
        "rust" => {
            let src = dir.join("crate/src");
            std::fs::create_dir_all(&src).unwrap();
            std::fs::copy(dir.join(format!("{n}_observer.rs")), src.join(format!("{n}_observer.rs")))
                .unwrap();
            std::fs::copy(dir.join(format!("{n}_selftest.rs")), src.join("main.rs")).unwrap();
            let runtime = repo().join("crates/luenberger-runtime").canonicalize().unwrap();
            // One package name per case: the cases share the target directory (the runtime is
            // built once), and with one name a case running in parallel could rebuild the binary
            // between another's build and its run, which then ran the wrong self-test.
            // The output directory is `luenberger-generate-<pid>-<case>`: keep the case only.
            let dir_name = dir.parent().and_then(|d| d.file_name()).map(|f| f.to_string_lossy().into_owned());
            let dir_name = dir_name.unwrap_or_default();
            let case = dir_name.splitn(4, '-').nth(3).unwrap_or("case");
            let case = case.replace(|c: char| !c.is_ascii_alphanumeric(), "_");
            let package = format!("selftest_{case}");
            std::fs::write(
                dir.join("crate/Cargo.toml"),
                format!(
                    "[package]\nname = \"{}\"\nversion = \"0.0.0\"\nedition = \"2021\"\n\n[dependencies]\n\
                     luenberger-runtime = {{ path = {:?} }}\n\n[workspace]\n",
                    package,
                    runtime.display().to_string()
                ),
            )
            .unwrap();
            let target = repo().join("target/codegen-selftest");
            let target = target.to_string_lossy().into_owned();
            sh(&dir.join("crate"), "cargo", &["run", "-q", "--offline", "--target-dir", &target])
        }
        other => panic!("unknown language {other}"),
    }
}

fn generate(file: &Path, out: &Path, extra: &[&str]) -> Spec {
    let _ = std::fs::remove_dir_all(out);
    let mut args = vec!["generate", file.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    let o = Command::new(env!("CARGO_BIN_EXE_luenberger")).args(&args).output().unwrap();
    assert!(o.status.success(), "generate {file:?}: {}", String::from_utf8_lossy(&o.stderr));
    let out: Out = serde_json::from_slice(&o.stdout).expect("generate --json output");
    out.spec
}

fn check_case(example: &str, sizes: (usize, usize, usize), langs: &[&str], single: bool) {
    let ci = std::env::var_os("CI").is_some();
    let file = repo().join("examples").join(example);
    let case = format!("{example}{}", if single { " f32" } else { "" });
    let out = std::env::temp_dir().join(format!(
        "luenberger-generate-{}-{}{}",
        std::process::id(),
        example.trim_end_matches(".toml"),
        if single { "-f32" } else { "" }
    ));
    let mut extra = vec!["--lang".to_string(), langs.join(",")];
    if single {
        extra.extend(["--scalar".to_string(), "f32".to_string()]);
    }
    let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
    let spec = generate(&file, &out, &extra);
    let want = match sizes {
        (4, 2, 2) => runtime::<4, 2, 2>(&spec, single),
        (14, 7, 7) => runtime::<14, 7, 7>(&spec, single),
        other => panic!("no runtime instance for sizes {other:?}"),
    };
    assert_eq!(spec.nx, sizes.0);
    for &lang in langs {
        if let Some(reason) = missing(lang) {
            assert!(!ci, "{case}: {reason} (CI is set: every toolchain must be installed)");
            eprintln!("SKIPPED {lang} for {case}: {reason}");
            continue;
        }
        let text = run_language(lang, &out.join(lang), &spec);
        // Every target's self-test covers the NaN step, the health counters and reinitialize
        // (the Rust target's on luenberger-runtime's step, where its fault policy lives).
        assert!(text.contains("selftest: PASS"), "{lang} {case}: self-test failed:\n{text}");
        check_nan_step(lang, &case, &text, &spec);
        let mut got = parse(&text, sizes.1);
        // Compare the finite steps with the runtime; the NaN step was checked by the self-test.
        let finite = want["x"].len();
        for rows in got.values_mut() {
            rows.truncate(finite);
        }
        compare(lang, &case, &got, &want, if single { TOL_F32 } else { TOL_F64 });
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// The NaN measurement of the sequence's last step, as each target printed it: rejected with
/// status 1 (non-finite measurement) on the observer (and the controller), and counted by the
/// health line `h accepted rejected consecutive last_fault` as `steps − 1` accepted, 1 rejected,
/// 1 consecutive, last fault 1. This is checked here as well as inside the self-test, so a
/// self-test that skipped the step could not pass.
fn check_nan_step(lang: &str, case: &str, text: &str, s: &Spec) {
    let steps = s.selftest_f64.ys.len();
    let last = steps - 1;
    assert!(
        s.selftest_f64.ys[last].iter().any(Option::is_none)
            && s.selftest_f32.ys[last].iter().any(Option::is_none),
        "{case}: the sequence's last measurement is NaN"
    );
    let status = |tag: &str| -> Option<String> {
        text.lines()
            .find(|l| l.split_whitespace().take(2).eq([tag, &last.to_string()].iter().map(|x| &**x)))
            .and_then(|l| l.split_whitespace().nth(2).map(str::to_string))
    };
    assert_eq!(status("x").as_deref(), Some("1"), "{lang} {case}: status of the NaN step\n{text}");
    if s.controller.is_some() {
        assert_eq!(
            status("u").as_deref(),
            Some("1"),
            "{lang} {case}: controller status of the NaN step\n{text}"
        );
    }
    let want = format!("h {} 1 1 1", steps - 1);
    assert!(
        text.lines().any(|l| l.split_whitespace().collect::<Vec<_>>().join(" ") == want),
        "{lang} {case}: health line `{want}` not printed\n{text}"
    );
}

const ALL: &[&str] = &["c", "cpp", "java", "python", "matlab", "wolfram", "rust"];

#[test]
fn two_dof_observer_in_every_language_matches_the_runtime() {
    check_case("two_dof.toml", (4, 2, 2), ALL, false);
}

#[test]
fn two_dof_observer_controller_in_every_language_matches_the_runtime() {
    check_case("two_dof_observer_controller.toml", (4, 2, 2), ALL, false);
}

#[test]
fn panda_observer_in_every_language_matches_the_runtime() {
    check_case("panda_urdf.toml", (14, 7, 7), ALL, false);
}

#[test]
fn panda_observer_controller_in_every_language_matches_the_runtime() {
    check_case("panda_observer_controller.toml", (14, 7, 7), ALL, false);
}

#[test]
fn f32_c_and_rust_match_the_f32_runtime() {
    check_case("two_dof_observer_controller.toml", (4, 2, 2), &["c", "rust", "cpp", "java"], true);
    check_case("panda_observer_controller.toml", (14, 7, 7), &["c", "rust"], true);
}

/// `luenberger generate`'s bad input (issue #13): an unknown language, a non-empty output
/// directory without `--force` (the existing file untouched), a name that cannot be an
/// identifier, a scalar a target cannot handle, and a missing design file are each exit 2 with a
/// message naming the problem; `--force` then overwrites, and no temporary file is left.
#[test]
fn generate_rejects_bad_input_with_exit_2_and_never_clobbers() {
    let out = std::env::temp_dir().join(format!("luenberger-generate-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let design = repo().join("examples/two_dof.toml");
    let (design, out_s) = (design.to_str().unwrap(), out.to_str().unwrap());
    let gen = |extra: &[&str]| {
        let mut args = vec!["generate", design, "--out", out_s];
        args.extend_from_slice(extra);
        let o = Command::new(env!("CARGO_BIN_EXE_luenberger")).args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        (o.status.code().unwrap_or(-1), err)
    };
    for (extra, needle) in [
        (&["--lang", "fortran"][..], "fortran"),
        (&["--lang", "c", "--name", "class"][..], "class"),
        (&["--lang", "c", "--name", "2dof"][..], "2dof"),
        (&["--lang", "wolfram", "--scalar", "f32"][..], "f32"),
        (&["--lang", "c", "--scalar", "f16"][..], "f16"),
    ] {
        let (code, err) = gen(extra);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(needle), "{extra:?}: {err}");
        assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none(), "{extra:?} wrote files");
    }
    let o = Command::new(env!("CARGO_BIN_EXE_luenberger"))
        .args(["generate", "no/such/design.toml", "--out", out_s, "--lang", "c"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2), "missing design file");
    std::fs::create_dir_all(out.join("c")).unwrap();
    let mine = out.join("c/two_dof_observer.c");
    std::fs::write(&mine, "/* mine */").unwrap();
    let (code, err) = gen(&["--lang", "c"]);
    assert_eq!(code, 2, "non-empty directory without --force: {err}");
    assert_eq!(std::fs::read_to_string(&mine).unwrap(), "/* mine */", "clobbered without --force");
    let (code, err) = gen(&["--lang", "c", "--force"]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&mine).unwrap().contains("two_dof_observer_update"));
    let tmp: Vec<_> = std::fs::read_dir(out.join("c"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(tmp.is_empty(), "{tmp:?}");
    let _ = std::fs::remove_dir_all(&out);
}
