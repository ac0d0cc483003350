//! `luenberger analyze FILE`: stability, observability and controllability of the model (and of
//! its discretization when the file has a `[discretize]` section), with margins.

use crate::design_file;
use crate::report;
use crate::CliError;
use clap::Args;
use luenberger::analysis::{controllability, observability, AnalysisOptions, PairReport};
use luenberger::{analysis, StateSpace};
use serde::Serialize;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Duration;

/// Models from this many states on get a progress bar on a terminal (stderr): from here one
/// analysis takes a noticeable time (see "Scaling" in `docs/performance.md`).
pub const PROGRESS_MIN_STATES: usize = 200;

/// A progress bar over the stages of `analyze` (eigenvalues, observability, controllability of
/// each model), with a spinner and the elapsed time while a stage runs. Drawn only on a
/// terminal and for large models; otherwise every call is a no-op.
struct Stages(Option<indicatif::ProgressBar>);

impl Stages {
    fn new(states: usize, total: u64) -> Self {
        let show = std::io::stderr().is_terminal() && states >= PROGRESS_MIN_STATES;
        Stages(show.then(|| {
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{spinner} [{bar:20}] {pos}/{len} {msg} ({elapsed})")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar.enable_steady_tick(Duration::from_millis(120));
            bar
        }))
    }
    /// Runs one stage under `label`.
    fn run<T>(&self, label: &str, stage: impl FnOnce() -> T) -> T {
        if let Some(bar) = &self.0 {
            bar.set_message(label.to_string());
        }
        let out = stage();
        if let Some(bar) = &self.0 {
            bar.inc(1);
        }
        out
    }
    fn finish(&self) {
        if let Some(bar) = &self.0 {
            bar.finish_and_clear();
        }
    }
}

/// Arguments of `luenberger analyze`.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    /// Design file (TOML, or JSON by extension).
    pub file: PathBuf,
    /// Stability margin for detectability/stabilizability (Re λ < -margin, |λ| < 1 - margin).
    #[arg(long, default_value_t = 0.0)]
    pub margin: f64,
    /// Print JSON instead of the human report.
    #[arg(long)]
    pub json: bool,
}

/// The analysis of one model (continuous or discrete).
#[derive(Debug, Serialize)]
pub struct ModelAnalysis {
    /// The model analysed.
    pub model: StateSpace,
    /// Eigenvalues of A.
    pub eigenvalues: Vec<luenberger::Complex<f64>>,
    /// Observability of (A, C).
    pub observability: PairReport,
    /// Controllability of (A, B).
    pub controllability: PairReport,
}

/// The whole `analyze` result.
#[derive(Debug, Serialize)]
pub struct AnalyzeOutput {
    /// Design name.
    pub name: Option<String>,
    /// The model as given (continuous, or discrete from the file).
    pub model: ModelAnalysis,
    /// The discretized model, when the file asks for one.
    pub discretized: Option<ModelAnalysis>,
    /// Discretization method used.
    pub method: Option<String>,
}

fn analyse(
    model: StateSpace,
    opts: &AnalysisOptions,
    stages: &Stages,
    which: &str,
) -> Result<ModelAnalysis, CliError> {
    let eigenvalues = stages.run(&format!("{which}: eigenvalues"), || analysis::eigenvalues(model.a()))?;
    let observability = stages.run(&format!("{which}: observability"), || observability(&model, opts))?;
    let controllability =
        stages.run(&format!("{which}: controllability"), || controllability(&model, opts))?;
    Ok(ModelAnalysis { model, eigenvalues, observability, controllability })
}

/// Runs the subcommand.
pub fn run(args: &AnalyzeArgs) -> Result<(), CliError> {
    if !(args.margin.is_finite() && args.margin >= 0.0) {
        return Err(CliError::Usage(format!(
            "--margin must be finite and non-negative, got {}",
            args.margin
        )));
    }
    let file = design_file::load(&args.file)?;
    let opts = AnalysisOptions { stability_margin: args.margin, ..Default::default() };
    let model = file.model()?;
    let discretized = match &model {
        StateSpace::Continuous(_) => file.discrete_model(None)?.map(StateSpace::Discrete),
        StateSpace::Discrete(_) => None,
    };
    let method = file.discretization()?.map(|(_, m)| m.to_string()).filter(|_| discretized.is_some());
    let stages = Stages::new(model.a().nrows(), if discretized.is_some() { 6 } else { 3 });
    let analysed = (|| {
        Ok::<_, CliError>(AnalyzeOutput {
            name: file.name.clone(),
            model: analyse(model, &opts, &stages, "model")?,
            discretized: discretized.map(|d| analyse(d, &opts, &stages, "discretized")).transpose()?,
            method,
        })
    })();
    stages.finish();
    let out = analysed?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out).map_err(|e| CliError::Internal(e.to_string()))?);
        return Ok(());
    }
    if let Some(name) = &out.name {
        println!("design: {name}");
    }
    print_model("model", &out.model);
    if let Some(d) = &out.discretized {
        println!();
        let ts = match &d.model {
            StateSpace::Discrete(s) => s.ts(),
            StateSpace::Continuous(_) => f64::NAN,
        };
        print_model(
            &format!("discretized ({}, Ts = {} s)", out.method.as_deref().unwrap_or("?"), report::number(ts)),
            d,
        );
        println!("Ad =");
        print!("{}", report::matrix(d.model.a(), 2));
        println!("Bd =");
        print!("{}", report::matrix(d.model.b(), 2));
    }
    Ok(())
}

fn print_model(title: &str, m: &ModelAnalysis) {
    let domain = if m.model.is_discrete() { "discrete" } else { "continuous" };
    println!(
        "{title}: {domain}, {} states, {} inputs, {} outputs",
        m.model.a().nrows(),
        m.model.b().ncols(),
        m.model.c().nrows()
    );
    let ev: Vec<String> = m.eigenvalues.iter().map(|z| report::complex(*z)).collect();
    println!("  eigenvalues of A: {}", ev.join(", "));
    println!("observability of (A, C):");
    print!("{}", report::pair(&m.observability));
    println!("controllability of (A, B):");
    print!("{}", report::pair(&m.controllability));
}
