//! The `[lqr]`, `[kalman]` and `[tune]` design-file sections, their report in `luenberger design`,
//! and `luenberger tune FILE`: the lesson's "observer 3–10× faster than the controller, but not
//! so fast that noise is amplified" as a table of numbers.
//!
//! ```toml
//! [lqr]
//! q = [1.0, 1.0, 0.1, 0.1]          # state weight: list = diagonal, list of rows = full, number = c·I
//! r = 0.1                           # input weight (same forms)
//! s = [[0.0], [0.0], [0.0], [0.0]]  # optional cross weight (rows), states x inputs
//! [kalman]
//! w = 1e-4                          # process-noise covariance (per sample) on G's columns
//! v = 1e-6                          # measurement-noise covariance (per sample)
//! g = [[0, 0], [0, 0], [1, 0], [0, 1]]   # optional, states x noises, default I
//! noise = "discrete"                # or "continuous": w, v are spectral densities on the
//!                                   # continuous model; Van Loan gives Qd, and Vd = V / Ts
//! [tune]
//! factors = [1, 2, 3, 4, 5, 6, 8, 10]    # observer speed factors N
//! target_steps = 50                 # recommend the smallest N converging (1e-3) within this
//! tolerance = 1e-3                  # optional
//! max_steps = 10000                 # optional
//! form = "predictor"                # predictor | current
//! velocity_states = [2, 3]          # optional; default the second half for joint models
//! ```
//!
//! The controller poles that `N` multiplies come from `[controller]` poles when given, else from
//! the LQR closed loop. Conventions: `u = −K x`; observer error dynamics `A − L C` (predictor) or
//! `(I − M C) Ad` (current).

use crate::design_file::{self, DesignFile, FileError};
use crate::report;
use crate::CliError;
use clap::Args;
use luenberger::design::{
    kalman, lqr_design, tune, velocity_states_of_joint_model, KalmanDesign, NoiseModel, RiccatiSolution,
    TuneOptions, TuneReport, DEFAULT_CONVERGENCE_TOLERANCE, DEFAULT_MAX_STEPS,
};
use luenberger::discretize::{measurement_noise, process_noise};
use luenberger::serde_rows::to_rows;
use luenberger::{
    separation, Complex, DMatrix, ObserverForm, SeparationReport, StateFeedbackDesign, StateSpace,
};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Default speed factors swept when `[tune]` gives none.
pub const DEFAULT_FACTORS: [f64; 9] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 15.0];

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LqrSection {
    q: toml::Value,
    r: toml::Value,
    #[serde(default)]
    s: Option<toml::Value>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct KalmanSection {
    w: toml::Value,
    v: toml::Value,
    #[serde(default)]
    g: Option<toml::Value>,
    #[serde(default)]
    noise: Option<String>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct TuneSection {
    #[serde(default)]
    factors: Option<Vec<f64>>,
    #[serde(default)]
    target_steps: Option<usize>,
    #[serde(default)]
    tolerance: Option<f64>,
    #[serde(default)]
    max_steps: Option<usize>,
    #[serde(default)]
    form: Option<String>,
    #[serde(default)]
    velocity_states: Option<Vec<usize>>,
}

fn typed<T: for<'de> Deserialize<'de>>(
    file: &DesignFile,
    name: &str,
    v: &toml::Value,
) -> Result<T, FileError> {
    v.clone().try_into::<T>().map_err(|e| {
        let msg = e.to_string();
        let key = msg.split('`').nth(1).unwrap_or("").to_string();
        file.error(name, &key, msg.trim().to_string())
    })
}

/// A weight from a number (`c·I`), a list (diagonal) or a list of rows.
fn weight(
    file: &DesignFile,
    section: &str,
    key: &str,
    v: &toml::Value,
    size: usize,
) -> Result<DMatrix<f64>, FileError> {
    let bad = |msg: String| file.error(section, key, msg);
    let num = |x: &toml::Value| -> Option<f64> { x.as_float().or_else(|| x.as_integer().map(|i| i as f64)) };
    let m = match v {
        x if num(x).is_some() => DMatrix::identity(size, size) * num(x).unwrap_or(0.0),
        toml::Value::Array(items) if items.iter().all(|x| num(x).is_some()) => {
            if items.len() != size {
                return Err(bad(format!("diagonal has {} entries, expected {size}", items.len())));
            }
            DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(size, items.iter().filter_map(num)))
        }
        toml::Value::Array(_) => matrix(file, section, key, v)?,
        _ => return Err(bad("expected a number, a list (diagonal) or a list of rows".to_string())),
    };
    if m.shape() != (size, size) {
        return Err(bad(format!("has shape {}x{}, expected {size}x{size}", m.nrows(), m.ncols())));
    }
    if let Some(x) = m.iter().find(|x| !x.is_finite()) {
        return Err(bad(format!("entry {x} is not finite")));
    }
    Ok(m)
}

fn matrix(file: &DesignFile, section: &str, key: &str, v: &toml::Value) -> Result<DMatrix<f64>, FileError> {
    let rows: Vec<Vec<f64>> =
        v.clone().try_into().map_err(|_| file.error(section, key, "expected a list of rows of numbers"))?;
    luenberger::serde_rows::from_rows(&rows).map_err(|e| file.error(section, key, e))
}

fn table<'a>(
    file: &DesignFile,
    name: &str,
    v: &'a Option<toml::Value>,
) -> Result<Option<&'a toml::Value>, FileError> {
    match v {
        None => Ok(None),
        Some(t @ toml::Value::Table(_)) => Ok(Some(t)),
        Some(_) => Err(file.error("", name, "must be a table (a [section])")),
    }
}

/// The noise model of `[kalman]` for the design model.
fn noise_model(file: &DesignFile, model: &StateSpace) -> Result<Option<NoiseModel>, CliError> {
    let Some(v) = table(file, "kalman", &file.kalman)? else { return Ok(None) };
    let k: KalmanSection = typed(file, "kalman", v)?;
    let n = model.a().nrows();
    let p = model.c().nrows();
    let g = match &k.g {
        Some(g) => {
            let g = matrix(file, "kalman", "g", g)?;
            if g.nrows() != n {
                return Err(file
                    .error("kalman", "g", format!("has {} rows, expected {n} (states)", g.nrows()))
                    .into());
            }
            g
        }
        None => DMatrix::identity(n, n),
    };
    let w = weight(file, "kalman", "w", &k.w, g.ncols())?;
    let vv = weight(file, "kalman", "v", &k.v, p)?;
    match k.noise.as_deref().unwrap_or("discrete") {
        "discrete" => Ok(Some(NoiseModel { g: Some(g), w, v: vv })),
        "continuous" => {
            let StateSpace::Discrete(d) = model else {
                return Ok(Some(NoiseModel { g: Some(g), w, v: vv }));
            };
            let StateSpace::Continuous(c) = file.model()? else {
                return Err(file
                    .error(
                        "kalman",
                        "noise",
                        "\"continuous\" noise needs a continuous [model] with [discretize]",
                    )
                    .into());
            };
            let (_, qd) = process_noise(c.a(), &g, &w, d.ts())?;
            let vd = measurement_noise(&vv, d.ts())?;
            Ok(Some(NoiseModel { g: None, w: qd, v: vd }))
        }
        other => Err(file
            .error(
                "kalman",
                "noise",
                format!("unknown noise kind `{other}`; expected \"discrete\" or \"continuous\""),
            )
            .into()),
    }
}

fn lqr_of(
    file: &DesignFile,
    model: &StateSpace,
) -> Result<Option<(StateFeedbackDesign, RiccatiSolution)>, CliError> {
    let Some(v) = table(file, "lqr", &file.lqr)? else { return Ok(None) };
    let l: LqrSection = typed(file, "lqr", v)?;
    let n = model.a().nrows();
    let m = model.b().ncols();
    let q = weight(file, "lqr", "q", &l.q, n)?;
    let r = weight(file, "lqr", "r", &l.r, m)?;
    let s = match &l.s {
        Some(s) => {
            let s = matrix(file, "lqr", "s", s)?;
            if s.shape() != (n, m) {
                return Err(file
                    .error("lqr", "s", format!("has shape {}x{}, expected {n}x{m}", s.nrows(), s.ncols()))
                    .into());
            }
            Some(s)
        }
        None => None,
    };
    Ok(Some(lqr_design(model, &q, &r, s.as_ref())?))
}

/// What `[lqr]` and `[kalman]` add to `luenberger design`.
#[derive(Debug, Serialize)]
pub struct RiccatiSections {
    /// The LQR gain and Riccati report.
    pub lqr: Option<LqrOutput>,
    /// The Kalman gains and covariances.
    pub kalman: Option<KalmanOutput>,
    /// Separation check of the controller (LQR, else `[controller]`) with the Kalman predictor
    /// (and, discrete, current) observer.
    pub lqg_separation: Vec<SeparationReport>,
}

/// `[lqr]` result.
#[derive(Debug, Serialize)]
pub struct LqrOutput {
    /// K (rows), `u = −K x`.
    pub gain: Vec<Vec<f64>>,
    /// The Riccati solution and its report.
    pub riccati: RiccatiSolution,
}

/// `[kalman]` result.
#[derive(Debug, Serialize)]
pub struct KalmanOutput {
    /// Predictor gain L (rows).
    pub predictor_gain: Vec<Vec<f64>>,
    /// Filter (current) gain M (rows), discrete only.
    pub filter_gain: Option<Vec<Vec<f64>>>,
    /// A-priori covariance P (continuous: the error covariance).
    pub a_priori: Vec<Vec<f64>>,
    /// A-posteriori covariance Z, discrete only.
    pub a_posteriori: Option<Vec<Vec<f64>>>,
    /// eig(A − L C).
    pub eigenvalues: Vec<Complex<f64>>,
    /// The dual Riccati report.
    pub riccati: RiccatiSolution,
}

fn kalman_output(k: &KalmanDesign) -> KalmanOutput {
    KalmanOutput {
        predictor_gain: to_rows(&k.predictor.gain),
        filter_gain: k.current.as_ref().map(|c| to_rows(&c.gain)),
        a_priori: to_rows(&k.a_priori),
        a_posteriori: k.a_posteriori.as_ref().map(to_rows),
        eigenvalues: k.riccati.closed_loop_eigenvalues.clone(),
        riccati: k.riccati.clone(),
    }
}

/// The `[lqr]`/`[kalman]` part of `luenberger design` (None when the file has neither).
///
/// # Errors
/// File errors for malformed sections, computation errors from the solvers.
pub fn design_sections(
    file: &DesignFile,
    model: &StateSpace,
    controller: Option<&StateFeedbackDesign>,
    tolerance: f64,
) -> Result<Option<RiccatiSections>, CliError> {
    if file.lqr.is_none() && file.kalman.is_none() {
        return Ok(None);
    }
    let lqr = lqr_of(file, model)?;
    let noise = noise_model(file, model)?;
    let k = noise.as_ref().map(|nz| kalman(model, nz)).transpose()?;
    let mut lqg_separation = Vec::new();
    if let Some(k) = &k {
        if let Some(ctrl) = lqr.as_ref().map(|l| &l.0).or(controller) {
            lqg_separation.push(separation(ctrl, &k.predictor, tolerance)?);
            if let Some(c) = &k.current {
                lqg_separation.push(separation(ctrl, c, tolerance)?);
            }
        }
    }
    Ok(Some(RiccatiSections {
        lqr: lqr.map(|(d, sol)| LqrOutput { gain: to_rows(&d.gain), riccati: sol }),
        kalman: k.as_ref().map(kalman_output),
        lqg_separation,
    }))
}

/// Rows back to a matrix for printing (the rows came from a matrix, so they are rectangular).
fn dm(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let cols = rows.first().map_or(0, Vec::len);
    DMatrix::from_fn(rows.len(), cols, |i, j| rows[i][j])
}

fn print_riccati(sol: &RiccatiSolution) {
    println!(
        "  status: {:?}, scaled residual {:.3e}, condition estimate {:.3e}, {} doubling steps + {} Newton steps",
        sol.status, sol.residual, sol.condition, sol.iterations, sol.refinement_steps
    );
    for w in &sol.warnings {
        println!("  warning: {w}");
    }
}

/// Human report of [`design_sections`].
pub fn print_sections(r: &RiccatiSections) {
    if let Some(l) = &r.lqr {
        println!("\nLQR u = -K x (closed loop A - B K):");
        println!("K =");
        print!("{}", report::matrix(&dm(&l.gain), 2));
        println!("  closed-loop poles:");
        for z in &l.riccati.closed_loop_eigenvalues {
            println!("    {}", report::complex(*z));
        }
        print_riccati(&l.riccati);
    }
    if let Some(k) = &r.kalman {
        println!("\nsteady-state Kalman gains:");
        println!("predictor gain L (x̂[k+1|k], error dynamics A - L C) =");
        print!("{}", report::matrix(&dm(&k.predictor_gain), 2));
        if let Some(m) = &k.filter_gain {
            println!("filter gain M (x̂[k|k], error dynamics (I - M C) Ad) =");
            print!("{}", report::matrix(&dm(m), 2));
        }
        let rms = |p: &Vec<Vec<f64>>| {
            p.iter().enumerate().map(|(i, r)| report::number(r[i].max(0.0).sqrt())).collect::<Vec<_>>()
        };
        println!("  a-priori error RMS per state: {}", rms(&k.a_priori).join(", "));
        if let Some(z) = &k.a_posteriori {
            println!("  a-posteriori error RMS per state: {}", rms(z).join(", "));
        }
        println!("  observer poles:");
        for z in &k.eigenvalues {
            println!("    {}", report::complex(*z));
        }
        print_riccati(&k.riccati);
    }
    for s in &r.lqg_separation {
        println!(
            "\nLQG separation check ({:?} form, tolerance {:.1e}): {}, structure residual {:.3e}, spectrum mismatch {:.3e}",
            s.form,
            s.tolerance,
            if s.holds { "holds" } else { "DOES NOT HOLD" },
            s.structure_residual,
            s.max_relative_mismatch
        );
    }
}

/// Arguments of `luenberger tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// Design file with `[kalman]` (the noise), `[controller]` poles or `[lqr]`, and optionally `[tune]`.
    pub file: PathBuf,
    /// Print the sweep as JSON.
    #[arg(long, conflicts_with = "csv")]
    pub json: bool,
    /// Print the sweep as CSV (one row per N, then the Kalman row).
    #[arg(long)]
    pub csv: bool,
    /// Write the speed/noise trade-off plot (`tune.svg`, `tune.png`) into this directory.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
}

/// `luenberger tune FILE`.
///
/// # Errors
/// File errors (exit 2) for missing or malformed sections; computation errors (exit 1).
pub fn run(args: &TuneArgs) -> Result<(), CliError> {
    let file = design_file::load(&args.file)?;
    let rep = sweep(&file)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&rep).map_err(|e| CliError::Internal(e.to_string()))?);
    } else if args.csv {
        print_csv(&rep);
    } else {
        print_table(&rep);
    }
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Internal(format!("cannot create {}: {e}", dir.display())))?;
        let written =
            crate::plot::tune(dir, &rep).map_err(|e| CliError::Internal(format!("plotting failed: {e}")))?;
        for path in written {
            // stdout stays one document with --json / --csv.
            if args.json || args.csv {
                eprintln!("plot: {}", path.display());
            } else {
                println!("plot: {}", path.display());
            }
        }
    }
    Ok(())
}

/// Runs the sweep a design file describes.
///
/// # Errors
/// As [`run`].
pub fn sweep(file: &DesignFile) -> Result<TuneReport, CliError> {
    let Some(d) = file.discrete_model(None)? else {
        return Err(file
            .error("", "discretize", "luenberger tune needs a discrete model or a [discretize] section")
            .into());
    };
    let model = StateSpace::Discrete(d);
    let n = model.a().nrows();
    let Some(noise) = noise_model(file, &model)? else {
        return Err(file.error("", "kalman", "luenberger tune needs a [kalman] section (the noise)").into());
    };
    let t: TuneSection = match table(file, "tune", &file.tune)? {
        Some(v) => typed(file, "tune", v)?,
        None => TuneSection::default(),
    };
    let poles: Vec<Complex<f64>> = match lqr_of(file, &model)? {
        Some((k, _)) => k.report.achieved,
        None => match crate::commands::design::design(file, 1e-9) {
            Ok(out) => match out.controller {
                Some(k) => k.report.achieved,
                None => {
                    return Err(file
                        .error(
                            "",
                            "controller",
                            "luenberger tune needs [controller] poles or an [lqr] section",
                        )
                        .into())
                }
            },
            Err(e) => return Err(e),
        },
    };
    let form: ObserverForm = match t.form.as_deref() {
        None => ObserverForm::Predictor,
        Some(name) => name
            .parse()
            .map_err(|e: luenberger::Error| CliError::from(file.error("tune", "form", e.to_string())))?,
    };
    let velocity_states = match t.velocity_states {
        Some(v) => {
            if let Some(i) = v.iter().find(|&&i| i >= n) {
                return Err(file
                    .error("tune", "velocity_states", format!("state index {i} ≥ {n} states"))
                    .into());
            }
            v
        }
        None => velocity_states_of_joint_model(n).unwrap_or_default(),
    };
    let options = TuneOptions {
        factors: t.factors.unwrap_or_else(|| DEFAULT_FACTORS.to_vec()),
        tolerance: t.tolerance.unwrap_or(DEFAULT_CONVERGENCE_TOLERANCE),
        max_steps: t.max_steps.unwrap_or(DEFAULT_MAX_STEPS),
        target_steps: t.target_steps,
        form,
        velocity_states,
    };
    if options.factors.is_empty() || options.factors.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(file.error("tune", "factors", "need at least one positive finite factor").into());
    }
    if !(options.tolerance > 0.0 && options.tolerance < 1.0) {
        return Err(file.error("tune", "tolerance", "must be in (0, 1)").into());
    }
    Ok(tune(&model, &poles, &noise, &options)?)
}

fn opt_steps(s: Option<usize>) -> String {
    s.map_or(">max".to_string(), |s| s.to_string())
}

fn opt_num(x: Option<f64>) -> String {
    x.map_or("-".to_string(), report::number)
}

fn print_table(rep: &TuneReport) {
    println!("observer speed sweep: poles = controller poles mapped z -> z^N");
    println!(
        "{:>8} {:>18} {:>16} {:>16} {:>12}",
        "N", "steps to 1e-3", "velocity RMS", "max state RMS", "|gain|_F"
    );
    let row = |label: String, p: &luenberger::design::TunePoint| {
        let max_rms = p.rms.iter().copied().fold(0.0, f64::max);
        println!(
            "{:>8} {:>18} {:>16} {:>16} {:>12}",
            label,
            opt_steps(p.steps_to_converge),
            opt_num(p.velocity_rms),
            report::number(max_rms),
            report::number(p.gain_norm)
        );
    };
    for p in &rep.points {
        row(p.factor.map_or("-".to_string(), report::number), p);
    }
    row("Kalman".to_string(), &rep.kalman);
    match rep.recommended {
        Some(n) => {
            println!("recommended: N = {} (smallest N meeting the convergence target)", report::number(n))
        }
        None => println!("recommended: none (no target given, or none met)"),
    }
    for w in &rep.warnings {
        println!("warning: {w}");
    }
}

fn print_csv(rep: &TuneReport) {
    println!("label,factor,steps_to_converge,velocity_rms,max_state_rms,gain_norm");
    let row = |label: &str, p: &luenberger::design::TunePoint| {
        let max_rms = p.rms.iter().copied().fold(0.0, f64::max);
        println!(
            "{label},{},{},{},{max_rms:e},{:e}",
            p.factor.map_or(String::new(), |f| f.to_string()),
            p.steps_to_converge.map_or(String::new(), |s| s.to_string()),
            p.velocity_rms.map_or(String::new(), |v| format!("{v:e}")),
            p.gain_norm
        );
    };
    for p in &rep.points {
        row("sweep", p);
    }
    row("kalman", &rep.kalman);
}
