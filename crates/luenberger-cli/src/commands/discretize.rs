//! `luenberger discretize FILE`: the discretized model `(Ad, Bd, Cd, Dd)`.

use crate::design_file::{self};
use crate::report;
use crate::CliError;
use clap::Args;
use luenberger::discretize::Method;
use std::path::PathBuf;

/// Arguments of `luenberger discretize`.
#[derive(Debug, Args)]
pub struct DiscretizeArgs {
    /// Design file (TOML, or JSON by extension).
    pub file: PathBuf,
    /// Sample time in seconds (overrides `[discretize] ts`).
    #[arg(long)]
    pub ts: Option<f64>,
    /// Method (overrides `[discretize] method`): zoh, foh, tustin, euler, backward_euler.
    #[arg(long)]
    pub method: Option<String>,
    /// Tustin prewarp frequency in rad/s.
    #[arg(long)]
    pub prewarp: Option<f64>,
    /// Print JSON instead of the human report.
    #[arg(long)]
    pub json: bool,
}

/// Runs the subcommand.
pub fn run(args: &DiscretizeArgs) -> Result<(), CliError> {
    let file = design_file::load(&args.file)?;
    let from_file = file.discretization()?;
    let override_settings = if args.ts.is_some() || args.method.is_some() || args.prewarp.is_some() {
        let ts = args.ts.or(from_file.map(|(ts, _)| ts)).ok_or_else(|| {
            CliError::Usage("no sample time: give --ts or a [discretize] section with ts".to_string())
        })?;
        let mut method = match &args.method {
            Some(name) => name.parse::<Method>().map_err(|e| CliError::Usage(e.to_string()))?,
            None => from_file.map_or(Method::Zoh, |(_, m)| m),
        };
        if let Some(w) = args.prewarp {
            match &mut method {
                Method::Tustin { prewarp } => *prewarp = Some(w),
                _ => return Err(CliError::Usage("--prewarp only applies to --method tustin".to_string())),
            }
        }
        Some((ts, method))
    } else {
        None
    };
    if override_settings.is_some() && file.model()?.is_discrete() {
        return Err(CliError::Usage(format!(
            "{}: the model is already discrete; --ts, --method and --prewarp apply to continuous models only",
            args.file.display()
        )));
    }
    let discrete = file.discrete_model(override_settings)?.ok_or_else(|| {
        CliError::Usage(format!(
            "{}: the model is continuous and the file has no [discretize] section; add one or pass --ts",
            args.file.display()
        ))
    })?;
    let method = override_settings.or(from_file).map(|(_, m)| m);
    if args.json {
        let out = serde_json::json!({
            "name": file.name,
            "method": method.map(|m| m.name()),
            "prewarp": method.and_then(|m| match m { Method::Tustin { prewarp } => prewarp, _ => None }),
            "model": discrete,
        });
        println!("{}", serde_json::to_string_pretty(&out).map_err(|e| CliError::Internal(e.to_string()))?);
        return Ok(());
    }
    if let Some(name) = &file.name {
        println!("design: {name}");
    }
    match method {
        Some(m) => println!("discretized with {m} at Ts = {} s", report::number(discrete.ts())),
        None => println!("discrete model from the file, Ts = {} s", report::number(discrete.ts())),
    }
    for (label, m) in [("Ad", discrete.a()), ("Bd", discrete.b()), ("Cd", discrete.c()), ("Dd", discrete.d())]
    {
        println!("{label} =");
        print!("{}", report::matrix(m, 2));
    }
    if let Some(op) = discrete.operating_point() {
        println!("operating point carried: drift_d = {:?}, y0 = {:?}", op.drift.as_slice(), op.y.as_slice());
    }
    Ok(())
}
