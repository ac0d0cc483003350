//! `luenberger analyze FILE`: stability, observability and controllability of the model (and of
//! its discretization when the file has a `[discretize]` section), with margins.

use crate::design_file;
use crate::report;
use crate::CliError;
use clap::Args;
use luenberger::analysis::{controllability, observability, AnalysisOptions, PairReport};
use luenberger::{analysis, StateSpace};
use serde::Serialize;
use std::path::PathBuf;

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

fn analyse(model: StateSpace, opts: &AnalysisOptions) -> Result<ModelAnalysis, CliError> {
    let eigenvalues = analysis::eigenvalues(model.a())?;
    let observability = observability(&model, opts)?;
    let controllability = controllability(&model, opts)?;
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
    let out = AnalyzeOutput {
        name: file.name.clone(),
        model: analyse(model, &opts)?,
        discretized: discretized.map(|d| analyse(d, &opts)).transpose()?,
        method,
    };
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
