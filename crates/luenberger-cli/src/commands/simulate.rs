//! `luenberger simulate FILE`: the designs of the file run by the deployed runtime against the
//! plant (the nonlinear arm for `kind = "urdf"`, else the linear model), driven by the
//! `[simulate]` section; metrics printed, optional CSV, JSON and plots.

use crate::commands::design::design;
use crate::design_file::{self, DesignFile, ModelSpec};
use crate::{plot, CliError};
use clap::Args;
use luenberger::verify::{ContinuousLinearPlant, DiscreteLinearPlant};
use luenberger::{
    analysis, mismatch_sweep, simulate_plant, Encoder, Mismatch, Plant, RunStatus, SimulationOptions,
    SimulationReport, StateSpace, SweepReport,
};
use luenberger_robot::RobotPlant;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Runs shorter than this many periods get no progress bar (they take well under a second).
pub const PROGRESS_MIN_STEPS: usize = 20_000;

/// Arguments of `luenberger simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// Design file (TOML, or JSON by extension) with a `[simulate]` section.
    pub file: PathBuf,
    /// Simulated time in seconds (overrides `[simulate] duration` / `steps`).
    #[arg(long, conflicts_with = "steps")]
    pub duration: Option<f64>,
    /// Number of control periods (overrides `[simulate] duration` / `steps`).
    #[arg(long)]
    pub steps: Option<i64>,
    /// Directory for the plots (SVG and PNG): error, velocity, poles, and sweep.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// CSV file for the trajectories.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Print JSON (status, metrics, error norm, sweep) instead of the human report.
    #[arg(long)]
    pub json: bool,
}

/// The `[simulate]` section.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SimulateSpec {
    duration: Option<f64>,
    steps: Option<i64>,
    x0: Option<Vec<f64>>,
    dx0: Option<Vec<f64>>,
    xhat0: Option<Vec<f64>>,
    controller: Option<bool>,
    counts_per_revolution: Option<f64>,
    noise_std: Option<f64>,
    delay: Option<i64>,
    seed: Option<u64>,
    substeps: Option<i64>,
    lower: Option<Vec<f64>>,
    upper: Option<Vec<f64>>,
    divergence_limit: Option<f64>,
    mismatch: Option<MismatchSpec>,
    sweep: Option<SweepSpec>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct MismatchSpec {
    mass: Option<f64>,
    damping: Option<f64>,
    payload: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepSpec {
    #[serde(default)]
    mass: Vec<f64>,
    #[serde(default)]
    damping: Vec<f64>,
    #[serde(default)]
    payload: Vec<f64>,
}

/// JSON output.
#[derive(Debug, Serialize)]
struct Output<'a> {
    name: Option<String>,
    ts: f64,
    steps_run: usize,
    controller: bool,
    status: &'a RunStatus,
    metrics: &'a luenberger::Metrics,
    #[serde(serialize_with = "luenberger::warning::serde_list::serialize")]
    warnings: &'a [luenberger::verify::RunWarning],
    error_norms: &'a [f64],
    sweep: Option<&'a SweepReport>,
    files: Vec<String>,
}

fn spec(file: &DesignFile) -> Result<SimulateSpec, CliError> {
    let Some(v) = &file.simulate else {
        return Err(CliError::File(file.error("", "simulate", "the design file needs a [simulate] section")));
    };
    v.clone().try_into().map_err(|e: toml::de::Error| {
        let msg = e.message().trim().to_string();
        let key = msg.split('`').nth(1).unwrap_or("").to_string();
        CliError::File(file.error("simulate", &key, msg))
    })
}

fn file_err(file: &DesignFile, key: &str, msg: impl Into<String>) -> CliError {
    CliError::File(file.error("simulate", key, msg))
}

fn vector(file: &DesignFile, key: &str, v: &[f64], n: usize) -> Result<DVector<f64>, CliError> {
    if v.len() != n {
        return Err(file_err(file, key, format!("needs {n} entries, got {}", v.len())));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(file_err(file, key, format!("entry {i} is not finite")));
    }
    Ok(DVector::from_column_slice(v))
}

fn mismatch_of(file: &DesignFile, m: &MismatchSpec) -> Result<Mismatch, CliError> {
    let mm = Mismatch {
        mass: m.mass.unwrap_or(1.0),
        damping: m.damping.unwrap_or(1.0),
        payload: m.payload.unwrap_or(1.0),
    };
    mm.validate().map_err(|e| {
        let key = match &e {
            luenberger::Error::InvalidArgument { what, .. } => {
                what.split(' ').next().unwrap_or("mass").to_string()
            }
            _ => "mismatch".to_string(),
        };
        file_err(file, &format!("mismatch.{key}"), e.to_string())
    })?;
    Ok(mm)
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename, so a
/// failed run never leaves a half-written file.
///
/// # Errors
/// The I/O error of writing or renaming.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    if let Err(e) = std::fs::write(&tmp, bytes) {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// Runs the subcommand.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let file = design_file::load(&args.file)?;
    let s = spec(&file)?;
    let designs = design(&file, 1e-9)?;
    let observer = designs
        .observer
        .as_ref()
        .ok_or_else(|| CliError::File(file.error("", "observer", "simulate needs an [observer] section")))?;
    let StateSpace::Discrete(dsys) = &observer.model else {
        return Err(CliError::File(file.error(
            "",
            "discretize",
            "simulate runs a discrete observer: give a [discretize] section or a discrete model",
        )));
    };
    let ts = dsys.ts();
    let use_controller = s.controller.unwrap_or(true);
    let controller = if use_controller { designs.controller.as_ref() } else { None };
    if s.controller == Some(true) && controller.is_none() {
        return Err(file_err(&file, "controller", "controller = true needs a [controller] section"));
    }

    // Steps: the command line first, then the file.
    let steps: i64 = match (args.steps, args.duration, s.steps, s.duration) {
        (Some(n), _, _, _) => {
            if n <= 0 {
                return Err(CliError::Usage(format!("--steps must be positive, got {n}")));
            }
            n
        }
        (None, Some(d), _, _) => {
            if !(d.is_finite() && d > 0.0) {
                return Err(CliError::Usage(format!("--duration must be positive and finite, got {d}")));
            }
            (d / ts).round().max(1.0) as i64
        }
        (None, None, Some(_), Some(_)) => {
            return Err(file_err(&file, "steps", "give `steps` or `duration`, not both"));
        }
        (None, None, Some(n), None) => {
            if n <= 0 {
                return Err(file_err(&file, "steps", format!("must be positive, got {n}")));
            }
            n
        }
        (None, None, None, Some(d)) => {
            if !(d.is_finite() && d > 0.0) {
                return Err(file_err(&file, "duration", format!("must be positive and finite, got {d}")));
            }
            (d / ts).round().max(1.0) as i64
        }
        (None, None, None, None) => {
            return Err(file_err(&file, "duration", "give `duration` (s) or `steps`"))
        }
    };
    let steps = usize::try_from(steps).map_err(|_| file_err(&file, "steps", "too large"))?;

    let n = dsys.states();
    let op_x = dsys.operating_point().map(|o| o.x.clone()).unwrap_or_else(|| DVector::zeros(n));
    let x0 = match (&s.x0, &s.dx0) {
        (Some(_), Some(_)) => return Err(file_err(&file, "x0", "give `x0` or `dx0`, not both")),
        (Some(v), None) => vector(&file, "x0", v, n)?,
        (None, Some(v)) => &op_x + vector(&file, "dx0", v, n)?,
        (None, None) => op_x.clone(),
    };
    let mut opts = SimulationOptions::new(steps, x0);
    if let Some(v) = &s.xhat0 {
        opts.xhat0 = Some(vector(&file, "xhat0", v, n)?);
    }
    let delay = match s.delay {
        None => 0,
        Some(d) if d < 0 => return Err(file_err(&file, "delay", format!("must be ≥ 0 samples, got {d}"))),
        Some(d) => d as usize,
    };
    if delay >= steps {
        return Err(file_err(
            &file,
            "delay",
            format!("{delay} samples is not shorter than the run ({steps} steps)"),
        ));
    }
    opts.encoder = Encoder {
        counts_per_revolution: s.counts_per_revolution,
        noise_std: s.noise_std.unwrap_or(0.0),
        delay,
        seed: s.seed.unwrap_or(0),
    };
    opts.encoder.validate().map_err(|e| {
        let key = match &e {
            luenberger::Error::InvalidArgument { what, .. } => *what,
            _ => "noise_std",
        };
        file_err(&file, key, e.to_string())
    })?;
    let m = dsys.inputs();
    match (&s.lower, &s.upper) {
        (None, None) => {}
        (Some(lo), Some(hi)) => {
            let (lo, hi) = (vector(&file, "lower", lo, m)?, vector(&file, "upper", hi, m)?);
            if let Some(i) = (0..m).find(|&i| lo[i] > hi[i]) {
                return Err(file_err(&file, "lower", format!("lower[{i}] > upper[{i}]")));
            }
            opts.input_limits = Some((lo, hi));
        }
        _ => return Err(file_err(&file, "lower", "give both `lower` and `upper` input limits")),
    }
    if let Some(d) = s.divergence_limit {
        if d.is_nan() || d <= 0.0 {
            return Err(file_err(&file, "divergence_limit", format!("must be positive, got {d}")));
        }
        opts.divergence_limit = d;
    }
    let substeps = match s.substeps {
        None => 1,
        Some(k) if k <= 0 => return Err(file_err(&file, "substeps", format!("must be positive, got {k}"))),
        Some(k) => k as usize,
    };
    let mismatch = match &s.mismatch {
        None => Mismatch::exact(),
        Some(mm) => mismatch_of(&file, mm)?,
    };
    let sweep_cases = match &s.sweep {
        None => None,
        Some(sw) => {
            let cases = Mismatch::grid(&sw.mass, &sw.damping, &sw.payload);
            for c in &cases {
                mismatch_of(
                    &file,
                    &MismatchSpec { mass: Some(c.mass), damping: Some(c.damping), payload: Some(c.payload) },
                )
                .map_err(|_| {
                    file_err(&file, "sweep", format!("every factor must be positive and finite: {c:?}"))
                })?;
            }
            Some(cases)
        }
    };

    // The plant.
    let robot = match &file.model {
        ModelSpec::Urdf(u) => Some((robot_model(&file, u)?, u.measured.clone())),
        _ => None,
    };
    if robot.is_none() && (s.mismatch.is_some() || s.sweep.is_some() || s.substeps.is_some()) {
        return Err(file_err(
            &file,
            "mismatch",
            "`mismatch`, `sweep` and `substeps` apply to `kind = \"urdf\"` models",
        ));
    }
    let make_plant = |mm: &Mismatch| -> luenberger::Result<Box<dyn Plant + Send>> {
        Ok(match &robot {
            Some((model, measured)) => {
                Box::new(RobotPlant::new(model, measured.as_deref(), ts, substeps, mm)?)
            }
            None => match file.model().map_err(|e| luenberger::Error::Plant(e.to_string()))? {
                StateSpace::Continuous(c) => Box::new(ContinuousLinearPlant::new(&c, ts)?),
                StateSpace::Discrete(d) => Box::new(DiscreteLinearPlant::new(&d)),
            },
        })
    };
    let mut plant = make_plant(&mismatch)?;

    // Progress: on a terminal, for long runs only.
    let bar = (std::io::stderr().is_terminal() && steps >= PROGRESS_MIN_STEPS).then(|| {
        let b = indicatif::ProgressBar::new(steps as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} periods ({eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let mut tick = |k: usize| {
        if let Some(b) = &bar {
            b.set_position(k as u64);
        }
    };
    let report = simulate_plant(plant.as_mut(), observer, controller, &opts, Some(&mut tick))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let sweep = match &sweep_cases {
        None => None,
        Some(cases) => {
            Some(mismatch_sweep(cases, |mm| make_plant(mm).map(BoxedPlant), observer, controller, &opts)?)
        }
    };

    // Outputs: written even for a diverged run (the partial trajectory is kept).
    let mut files = Vec::new();
    if let Some(path) = &args.csv {
        write_atomic(path, csv(&report).as_bytes())
            .map_err(|e| CliError::Internal(format!("cannot write {}: {e}", path.display())))?;
        files.push(path.display().to_string());
    }
    if let Some(dir) = &args.plot {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Internal(format!("cannot create {}: {e}", dir.display())))?;
        let names = output_names(&file, &robot, dsys.outputs());
        let ad = dsys.a();
        let open_loop = analysis::eigenvalues(ad)?;
        let ctrl_poles = match controller {
            Some(k) => analysis::eigenvalues(&(ad - dsys.b() * &k.gain))?,
            None => Vec::new(),
        };
        let obs_poles = analysis::eigenvalues(&luenberger::design::error_dynamics(observer))?;
        let plot_err = |e: Box<dyn std::error::Error>| CliError::Internal(format!("plotting failed: {e}"));
        let mut written = plot::error_norm(dir, &report).map_err(plot_err)?;
        written.extend(plot::velocities(dir, &report, &names).map_err(plot_err)?);
        written.extend(plot::pole_map(dir, &open_loop, &ctrl_poles, &obs_poles).map_err(plot_err)?);
        if let Some(sw) = &sweep {
            written.extend(plot::sweep(dir, sw).map_err(plot_err)?);
        }
        files.extend(written.iter().map(|p| p.display().to_string()));
    }
    if args.json {
        let out = Output {
            name: file.name.clone(),
            ts,
            steps_run: report.steps_run,
            controller: controller.is_some(),
            status: &report.status,
            metrics: &report.metrics,
            warnings: &report.warnings,
            error_norms: &report.error_norms,
            sweep: sweep.as_ref(),
            files,
        };
        println!("{}", serde_json::to_string_pretty(&out).map_err(|e| CliError::Internal(e.to_string()))?);
    } else {
        print_human(&file, &report, controller.is_some(), sweep.as_ref(), &files);
    }
    match report.status {
        RunStatus::Completed => Ok(()),
        RunStatus::Diverged { step, norm } => Err(CliError::Internal(format!(
            "the plant diverged after {step} periods (‖x‖∞ = {norm:e}); the partial trajectory was kept"
        ))),
    }
}

/// A boxed plant as a plant (for the sweep's generic plant type).
struct BoxedPlant(Box<dyn Plant + Send>);

impl Plant for BoxedPlant {
    fn states(&self) -> usize {
        self.0.states()
    }
    fn inputs(&self) -> usize {
        self.0.inputs()
    }
    fn outputs(&self) -> usize {
        self.0.outputs()
    }
    fn ts(&self) -> f64 {
        self.0.ts()
    }
    fn reset(&mut self, x0: &[f64]) -> luenberger::Result<()> {
        self.0.reset(x0)
    }
    fn state(&self) -> &[f64] {
        self.0.state()
    }
    fn output(&self, u: &[f64], y: &mut [f64]) {
        self.0.output(u, y)
    }
    fn advance(&mut self, u: &[f64]) -> luenberger::Result<()> {
        self.0.advance(u)
    }
    fn velocity_pairs(&self) -> Vec<(usize, usize)> {
        self.0.velocity_pairs()
    }
}

fn robot_model(file: &DesignFile, u: &design_file::UrdfSpec) -> Result<luenberger_robot::Model, CliError> {
    use luenberger_robot::{load_urdf_file, MimicMode, ModelOptions};
    // The linearization has validated every field already (design ran first).
    let base = file.source.parent().map(Path::to_path_buf).unwrap_or_default();
    let gravity = match u.gravity.as_deref() {
        Some([x, y, z]) => [*x, *y, *z],
        _ => [0.0, 0.0, -9.81],
    };
    let options = ModelOptions {
        joints: u.joints.clone(),
        lock: u.lock.iter().flatten().map(|(k, v)| (k.clone(), *v)).collect(),
        mimic: if u.mimic.as_deref() == Some("lock") { MimicMode::Lock } else { MimicMode::Follow },
        gravity,
    };
    load_urdf_file(base.join(&u.path), &options)
        .map_err(|e| CliError::File(file.error("model", "path", e.to_string())))
}

fn output_names(
    _file: &DesignFile,
    robot: &Option<(luenberger_robot::Model, Option<Vec<String>>)>,
    p: usize,
) -> Vec<String> {
    match robot {
        Some((_, Some(measured))) => measured.clone(),
        Some((m, None)) => m.coordinate_names().iter().map(|s| s.to_string()).collect(),
        None => (1..=p).map(|i| format!("output {i}")).collect(),
    }
}

fn csv(r: &SimulationReport) -> String {
    let mut out = String::new();
    let head = |prefix: &str, w: usize| (0..w).map(|i| format!("{prefix}{i}")).collect::<Vec<_>>();
    let mut cols = vec!["t".to_string()];
    cols.extend(head("x", r.states.width));
    cols.extend(head("xhat", r.estimates.width));
    cols.extend(head("y", r.measurements.width));
    cols.extend(head("u", r.inputs.width));
    cols.extend(head("v_fd", r.fd_velocity.width));
    cols.extend(head("v_lp", r.filtered_velocity.width));
    cols.push("error_norm".into());
    out.push_str(&cols.join(","));
    out.push('\n');
    for k in 0..r.steps_run {
        let mut row = vec![format!("{}", k as f64 * r.ts)];
        for t in [&r.states, &r.estimates, &r.measurements, &r.inputs, &r.fd_velocity, &r.filtered_velocity] {
            row.extend(t.row(k).iter().map(|v| format!("{v:e}")));
        }
        row.push(format!("{:e}", r.error_norms[k]));
        out.push_str(&row.join(","));
        out.push('\n');
    }
    out
}

fn print_human(
    file: &DesignFile,
    r: &SimulationReport,
    controller: bool,
    sweep: Option<&SweepReport>,
    files: &[String],
) {
    let m = &r.metrics;
    println!("simulation{}", file.name.as_deref().map(|n| format!(" of {n}")).unwrap_or_default());
    println!(
        "  {} periods at ts = {} s ({}), {}",
        r.steps_run,
        r.ts,
        if controller { "observer-based controller in the loop" } else { "observer only, input held" },
        match &r.status {
            RunStatus::Completed => "completed".to_string(),
            RunStatus::Diverged { step, norm } => format!("DIVERGED after {step} periods, ‖x‖∞ = {norm:e}"),
        }
    );
    println!(
        "  estimation error: initial {:.3e}, final {:.3e}, steady state {:.3e}",
        m.initial_error, m.final_error, m.steady_state_error
    );
    println!(
        "  fell by 1e-3 after: {}; peak amplification: {}",
        m.settling_steps.map(|k| format!("{k} periods")).unwrap_or_else(|| "never".into()),
        m.peak_amplification.map(|p| format!("{p:.3}")).unwrap_or_else(|| "-".into())
    );
    if !m.velocity_rms.is_empty() {
        println!(
            "  velocity RMS error from period {} (low-pass at {:.1} rad/s):",
            m.rms_from, m.filter_bandwidth
        );
        println!("    {:>6} {:>12} {:>12} {:>12}", "joint", "observer", "finite diff", "low-pass FD");
        for v in &m.velocity_rms {
            println!(
                "    {:>6} {:>12.3e} {:>12.3e} {:>12.3e}",
                v.output + 1,
                v.observer,
                v.finite_difference,
                v.filtered
            );
        }
    }
    if let Some(s) = sweep {
        let (name, xs) = plot::sweep_axis(s);
        println!("  mismatch sweep ({} runs, by {name}):", s.runs.len());
        for (i, (run, x)) in s.runs.iter().zip(xs).enumerate() {
            println!(
                "    {x:>8.3}  steady-state error {:.3e}{}{}",
                run.metrics.steady_state_error,
                if matches!(run.status, RunStatus::Diverged { .. }) { "  DIVERGED" } else { "" },
                if i == s.worst { "  <- worst" } else { "" }
            );
        }
    }
    for w in &r.warnings {
        println!("  warning: {w}");
    }
    for f in files {
        println!("  wrote {f}");
    }
}
