//! Times the Rust runtime's step for `tools/bench_codegen.py`, on the deployment data that
//! `luenberger generate --json` prints (the same numbers the generated C and C++ are built from).
//!
//! The loop is the one the script's C and C++ harnesses run: `steps` periods cycling over the
//! finite rows of the generated self-test's input sequence; each period one
//! `Observer::update(y, u)` (or `ObserverController::step(y)`) and the raw estimate (or the
//! command) read back and summed, so that nothing can be optimised away. The fixed-size types
//! (the ones the generated Rust target builds) run at the sizes of the benchmarked designs, the
//! run-time-sized `DynObserver` / `DynObserverController` at any size.
//!
//! The example `time_step_mem` is this program built with `STATE_THROUGH_MEMORY`: its loop hands
//! the fixed-size observer (or controller) through `black_box(&mut ...)` every period, so the
//! state is stored before each step and read again after it, as it is when the step runs once
//! per sample from a control task and as the generated C's caller-owned struct always is (the
//! step itself still inlines). Here the step inlines into the loop and the compiler keeps the
//! estimate in registers from one period to the next. The two are separate programs because a
//! second call of `ObserverController::step` in one program changes the compiler's inlining of
//! the first. It prints the `fixed_*` keys with `_mem` added and no `dyn_*` keys.
//!
//! Run: `cargo run --release -p luenberger-codegen --example time_step -- SPEC.json [--steps N]
//! [--repeat R]`. Prints one JSON object: best ns per step of each variant and the checksums.

use luenberger_runtime::{
    DynInputLimits, DynModel, DynObserver, DynObserverController, DynOperatingPoint, InputLimits,
    LinearModel, Observer, ObserverController, ObserverForm, OperatingPoint,
};
use serde_json::{json, Value};
use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

/// The deployment data of one design, as read from the JSON.
struct Data {
    nx: usize,
    nu: usize,
    ny: usize,
    form: ObserverForm,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
    gain: Vec<Vec<f64>>,
    x0: Vec<f64>,
    u0: Vec<f64>,
    y0: Vec<f64>,
    drift: Vec<f64>,
    y_range: Option<(Vec<f64>, Vec<f64>)>,
    gate: Option<f64>,
    k: Option<Vec<Vec<f64>>>,
    lower: Vec<f64>,
    upper: Vec<f64>,
    reset: Vec<f64>,
    ys: Vec<Vec<f64>>,
    us: Vec<Vec<f64>>,
}

fn num(v: &Value, inf: f64) -> Result<f64, String> {
    match v {
        Value::Null => Ok(inf),
        other => other.as_f64().ok_or_else(|| format!("not a number: {other}")),
    }
}

fn vector(v: &Value, inf: f64) -> Result<Vec<f64>, String> {
    v.as_array().ok_or_else(|| format!("not an array: {v}"))?.iter().map(|x| num(x, inf)).collect()
}

fn matrix(v: &Value) -> Result<Vec<Vec<f64>>, String> {
    v.as_array().ok_or_else(|| format!("not a matrix: {v}"))?.iter().map(|r| vector(r, f64::NAN)).collect()
}

fn read(path: &str) -> Result<Data, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let root: Value = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    let s = root.get("spec").unwrap_or(&root);
    let size = |k: &str| s[k].as_u64().map(|v| v as usize).ok_or_else(|| format!("no `{k}`"));
    let form = match s["form"].as_str() {
        Some("predictor") => ObserverForm::Predictor,
        Some("current") => ObserverForm::Current,
        other => return Err(format!("unknown form {other:?}")),
    };
    let faults = &s["faults"];
    let y_range = match (&faults["y_min"], &faults["y_max"]) {
        (Value::Array(_), Value::Array(_)) => {
            Some((vector(&faults["y_min"], f64::NEG_INFINITY)?, vector(&faults["y_max"], f64::INFINITY)?))
        }
        _ => None,
    };
    let ctl = &s["controller"];
    let nu = size("nu")?;
    let (k, lower, upper) = if ctl.is_object() {
        (
            Some(matrix(&ctl["k"])?),
            vector(&ctl["lower"], f64::NEG_INFINITY)?,
            vector(&ctl["upper"], f64::INFINITY)?,
        )
    } else {
        (None, vec![f64::NEG_INFINITY; nu], vec![f64::INFINITY; nu])
    };
    let t = &s["selftest_f64"];
    let ys = matrix(&t["ys"])?;
    let us = matrix(&t["us"])?;
    // The finite rows only (the sequence ends with a NaN measurement for the fault policy).
    let finite = ys.iter().take_while(|r| r.iter().all(|v| v.is_finite())).count();
    if finite == 0 {
        return Err("the self-test sequence has no finite row".into());
    }
    Ok(Data {
        nx: size("nx")?,
        nu,
        ny: size("ny")?,
        form,
        a: matrix(&s["a"])?,
        b: matrix(&s["b"])?,
        c: matrix(&s["c"])?,
        d: matrix(&s["d"])?,
        gain: matrix(&s["gain"])?,
        x0: vector(&s["x0"], f64::NAN)?,
        u0: vector(&s["u0"], f64::NAN)?,
        y0: vector(&s["y0"], f64::NAN)?,
        drift: vector(&s["drift"], f64::NAN)?,
        y_range,
        gate: faults["gate"].as_f64(),
        k,
        lower,
        upper,
        reset: vector(&t["reset"], f64::NAN)?,
        ys: ys[..finite].to_vec(),
        us: us[..finite].to_vec(),
    })
}

fn flat(m: &[Vec<f64>]) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

fn arr<const R: usize, const C: usize>(m: &[Vec<f64>]) -> [[f64; C]; R] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[i][j]))
}

fn vecn<const N: usize>(v: &[f64]) -> [f64; N] {
    core::array::from_fn(|i| v[i])
}

/// Best wall time per step (ns) of `repeat` runs of `run`, which does `steps` periods and returns
/// its checksum.
fn best(repeat: usize, steps: usize, mut run: impl FnMut() -> f64) -> (f64, f64) {
    let mut best = f64::INFINITY;
    let mut sum = 0.0;
    for _ in 0..repeat {
        let t = Instant::now();
        sum = black_box(run());
        best = best.min(t.elapsed().as_secs_f64());
    }
    (best * 1e9 / steps as f64, sum)
}

/// Fixed-size observer and controller: (observer ns, checksum, controller ns, checksum).
fn fixed<const NX: usize, const NU: usize, const NY: usize, const STATE_THROUGH_MEMORY: bool>(
    d: &Data,
    steps: usize,
    repeat: usize,
) -> Result<Value, String> {
    let model = LinearModel {
        a: arr::<NX, NX>(&d.a),
        b: arr::<NX, NU>(&d.b),
        c: arr::<NY, NX>(&d.c),
        d: arr::<NY, NU>(&d.d),
    };
    let op = OperatingPoint { x: vecn(&d.x0), u: vecn(&d.u0), y: vecn(&d.y0), drift: vecn(&d.drift) };
    let mut obs = Observer::<f64, NX, NU, NY>::try_new(d.form, &model, &arr::<NX, NY>(&d.gain), &op)
        .map_err(|e| e.to_string())?;
    if let Some((lo, hi)) = &d.y_range {
        obs.set_measurement_range(&vecn(lo), &vecn(hi)).map_err(|e| e.to_string())?;
    }
    if let Some(g) = d.gate {
        obs.set_innovation_gate(g).map_err(|e| e.to_string())?;
    }
    let ys: Vec<[f64; NY]> = d.ys.iter().map(|r| vecn(r)).collect();
    let us: Vec<[f64; NU]> = d.us.iter().map(|r| vecn(r)).collect();
    let reset: [f64; NX] = vecn(&d.reset);
    let n = ys.len();
    let (obs_ns, obs_sum) = best(repeat, steps, || {
        let mut o = obs.clone();
        o.reset(&reset);
        let mut acc = 0.0;
        if STATE_THROUGH_MEMORY {
            for k in 0..steps {
                let i = k % n;
                let o = black_box(&mut o);
                let _ = o.update(black_box(&ys[i]), black_box(&us[i]));
                acc += o.estimate()[0];
            }
        } else {
            for k in 0..steps {
                let i = k % n;
                let _ = o.update(black_box(&ys[i]), black_box(&us[i]));
                acc += o.estimate()[0];
            }
        }
        acc
    });
    let mut out = json!({"fixed_observer_ns": obs_ns, "fixed_observer_checksum": obs_sum});
    if let Some(k) = &d.k {
        let limits = InputLimits { lower: vecn(&d.lower), upper: vecn(&d.upper) };
        let ctl = ObserverController::<f64, NX, NU, NY>::try_new(obs.clone(), &arr::<NU, NX>(k), &limits)
            .map_err(|e| e.to_string())?;
        let (ctl_ns, ctl_sum) = best(repeat, steps, || {
            let mut c = ctl.clone();
            c.observer_mut().reset(&reset);
            let mut acc = 0.0;
            if STATE_THROUGH_MEMORY {
                for k in 0..steps {
                    let c = black_box(&mut c);
                    let out = c.step(black_box(&ys[k % n]));
                    acc += out.u[0];
                }
            } else {
                for k in 0..steps {
                    let out = c.step(black_box(&ys[k % n]));
                    acc += out.u[0];
                }
            }
            acc
        });
        out["fixed_controller_ns"] = json!(ctl_ns);
        out["fixed_controller_checksum"] = json!(ctl_sum);
    }
    Ok(out)
}

/// The run-time-sized types on the same data.
fn dynamic(d: &Data, steps: usize, repeat: usize) -> Result<Value, String> {
    let (a, b, c, dd, gain) = (flat(&d.a), flat(&d.b), flat(&d.c), flat(&d.d), flat(&d.gain));
    let model = DynModel { nx: d.nx, nu: d.nu, ny: d.ny, a: &a, b: &b, c: &c, d: &dd };
    let op = DynOperatingPoint { x: &d.x0, u: &d.u0, y: &d.y0, drift: &d.drift };
    let mut obs = DynObserver::<f64>::try_new(d.form, &model, &gain, Some(&op)).map_err(|e| e.to_string())?;
    if let Some((lo, hi)) = &d.y_range {
        obs.set_measurement_range(lo, hi).map_err(|e| e.to_string())?;
    }
    if let Some(g) = d.gate {
        obs.set_innovation_gate(g).map_err(|e| e.to_string())?;
    }
    let n = d.ys.len();
    let (obs_ns, obs_sum) = best(repeat, steps, || {
        let mut o = obs.clone();
        let _ = o.reset(&d.reset);
        let mut acc = 0.0;
        for k in 0..steps {
            let i = k % n;
            let _ = o.update(black_box(&d.ys[i]), black_box(&d.us[i]));
            acc += o.estimate()[0];
        }
        acc
    });
    let mut out = json!({"dyn_observer_ns": obs_ns, "dyn_observer_checksum": obs_sum});
    if let Some(k) = &d.k {
        let kf = flat(k);
        let limits = DynInputLimits { lower: &d.lower, upper: &d.upper };
        let ctl =
            DynObserverController::try_new(obs.clone(), &kf, Some(&limits)).map_err(|e| e.to_string())?;
        let (ctl_ns, ctl_sum) = best(repeat, steps, || {
            let mut c = ctl.clone();
            let _ = c.observer_mut().reset(&d.reset);
            let mut acc = 0.0;
            for k in 0..steps {
                let out = c.step(black_box(&d.ys[k % n]));
                acc += out.u[0];
            }
            acc
        });
        out["dyn_controller_ns"] = json!(ctl_ns);
        out["dyn_controller_checksum"] = json!(ctl_sum);
    }
    Ok(out)
}

fn run<const STATE_THROUGH_MEMORY: bool>() -> Result<Value, String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let opt = |name: &str, default: usize| -> Result<usize, String> {
        match args.iter().position(|a| a == name) {
            None => Ok(default),
            Some(i) => args
                .get(i + 1)
                .and_then(|v| v.parse::<usize>().ok())
                .filter(|&v| v > 0)
                .ok_or_else(|| format!("{name} needs a positive integer")),
        }
    };
    let path = args
        .first()
        .filter(|a| !a.starts_with("--"))
        .ok_or("usage: time_step SPEC.json [--steps N] [--repeat R]")?;
    let steps = opt("--steps", 20_000)?;
    let repeat = opt("--repeat", 50)?;
    let d = read(path)?;
    let mut out = match (d.nx, d.nu, d.ny) {
        (4, 2, 2) => fixed::<4, 2, 2, STATE_THROUGH_MEMORY>(&d, steps, repeat)?,
        (14, 7, 7) => fixed::<14, 7, 7, STATE_THROUGH_MEMORY>(&d, steps, repeat)?,
        _ => json!({}),
    };
    if STATE_THROUGH_MEMORY {
        let fixed = std::mem::take(&mut out);
        for (k, v) in fixed.as_object().into_iter().flatten() {
            out[format!("{k}_mem")] = v.clone();
        }
    } else {
        let dy = dynamic(&d, steps, repeat)?;
        for (k, v) in dy.as_object().into_iter().flatten() {
            out[k] = v.clone();
        }
    }
    out["steps"] = json!(steps);
    out["repeat"] = json!(repeat);
    out["sizes"] = json!([d.nx, d.nu, d.ny]);
    Ok(out)
}

/// Runs the program; `time_step_mem` calls it with `STATE_THROUGH_MEMORY`.
pub fn main_with<const STATE_THROUGH_MEMORY: bool>() -> ExitCode {
    match run::<STATE_THROUGH_MEMORY>() {
        Ok(v) => {
            println!("{v}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("time_step: {e}");
            ExitCode::from(2)
        }
    }
}

#[allow(dead_code)] // `time_step_mem` includes this file as a module and has its own `main`.
fn main() -> ExitCode {
    main_with::<false>()
}
