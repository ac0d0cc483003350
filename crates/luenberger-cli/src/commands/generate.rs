//! `luenberger generate FILE --lang cpp,c,java,python,matlab,wolfram,rust --out DIR`: the observer
//! (and, with a `[controller]`, the observer-based controller) as source code, one folder per
//! language, each with a self-test.
//!
//! An optional `[deploy]` section of the design file sets the saturation of the controller and
//! the measurement checks of the fault policy (raw units):
//!
//! ```toml
//! [deploy]
//! u_min = [-10.0, -10.0]   # per input; needs a [controller]
//! u_max = [10.0, 10.0]
//! y_min = [-3.0, -3.0]     # measurement range, both or neither
//! y_max = [3.0, 3.0]
//! gate = 0.5               # innovation gate |y − y0 − C x̂ − D u| <= gate
//! ```
//!
//! Conventions: `u = u0 − K (x̂ − x0)`, closed loop `A − B K`; observer error dynamics `A − L C`
//! (predictor) or `(I − M C) Ad` (current).

use crate::commands::design::{design, DesignOutput};
use crate::design_file::{self, DesignFile, FileError};
use crate::CliError;
use clap::Args;
use luenberger_codegen::{
    CodegenError, DeployOptions, GeneratedFile, Language, Names, Precision, Source, Spec,
};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Arguments of `luenberger generate`.
#[derive(Debug, Args)]
pub struct GenerateArgs {
    /// Design file (TOML, or JSON by extension) with an [observer] and optionally a [controller].
    pub file: PathBuf,
    /// Comma-separated targets: cpp, c, java, python, matlab, wolfram, rust.
    #[arg(long, value_delimiter = ',', default_value = "cpp,c,java,python,matlab,wolfram,rust")]
    pub lang: Vec<String>,
    /// Output directory (one sub-folder per language). Refused if not empty, unless --force.
    #[arg(long)]
    pub out: PathBuf,
    /// Scalar type of the step: f64 or f32 (f32 for cpp, c, java, rust).
    #[arg(long, default_value = "f64")]
    pub scalar: String,
    /// Base name of the generated identifiers (default: the design file's `name`).
    #[arg(long)]
    pub name: Option<String>,
    /// Overwrite the generated files in a non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// Print the written files and the deployment data (matrices, self-test sequence) as JSON.
    #[arg(long)]
    pub json: bool,
}

/// The `[deploy]` section.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct DeploySection {
    u_min: Option<Vec<f64>>,
    u_max: Option<Vec<f64>>,
    y_min: Option<Vec<f64>>,
    y_max: Option<Vec<f64>>,
    gate: Option<f64>,
}

/// The `[deploy]` options of `file` (defaults when absent).
///
/// # Errors
/// A [`FileError`] naming the key for an unknown key or a value of the wrong type.
pub fn deploy_options(file: &DesignFile) -> Result<DeployOptions, FileError> {
    let Some(v) = &file.deploy else { return Ok(DeployOptions::default()) };
    let section: DeploySection = v.clone().try_into().map_err(|e: toml::de::Error| {
        let msg = e.message().trim().to_string();
        let key = msg.split('`').nth(1).unwrap_or("").to_string();
        file.error("deploy", &key, msg)
    })?;
    Ok(DeployOptions {
        u_min: section.u_min,
        u_max: section.u_max,
        y_min: section.y_min,
        y_max: section.y_max,
        gate: section.gate,
    })
}

/// Exit 2 for anything the user gave (name, language, options, output directory), 1 for a
/// template failure (a bug).
pub fn codegen_error(e: CodegenError) -> CliError {
    match e {
        CodegenError::Template { .. } => CliError::Internal(e.to_string()),
        _ => CliError::Usage(e.to_string()),
    }
}

/// The languages of `--lang`, in the order given, without repeats.
///
/// # Errors
/// Exit 2 for an unknown name or an empty list.
pub fn languages(names: &[String]) -> Result<Vec<Language>, CliError> {
    let mut out = Vec::new();
    for n in names {
        let l: Language = n.parse().map_err(codegen_error)?;
        if !out.contains(&l) {
            out.push(l);
        }
    }
    if out.is_empty() {
        return Err(CliError::Usage("--lang needs at least one language".into()));
    }
    Ok(out)
}

/// The deployment of a designed file, under `name` (or the file's `name`).
///
/// # Errors
/// Exit 2 when the file has no `[observer]`, a bad `[deploy]` section or name; exit 1 when the
/// design fails.
pub fn spec(file: &DesignFile, out: &DesignOutput, name: Option<&str>) -> Result<Spec, CliError> {
    let observer = out.observer.as_ref().ok_or_else(|| {
        CliError::File(file.error("", "observer", "code generation needs an [observer] section"))
    })?;
    let options = deploy_options(file)?;
    let name = match name.or(file.name.as_deref()) {
        Some(n) => n.to_string(),
        None => file.source.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
    };
    let names = Names::new(&name).map_err(codegen_error)?;
    let source = Source::new(file.source.display().to_string(), &file.text);
    luenberger_codegen::build(names, source, observer, out.controller.as_ref(), &options).map_err(|e| match e
    {
        CodegenError::InvalidOption { what, reason } => {
            CliError::File(file.error("deploy", what.split('/').next().unwrap_or(what), reason))
        }
        other => codegen_error(other),
    })
}

/// Every file of `languages`, each under the language's folder.
///
/// # Errors
/// Exit 2 for a scalar type a target does not support.
pub fn render(
    spec: &Spec,
    languages: &[Language],
    precision: Precision,
) -> Result<Vec<GeneratedFile>, CliError> {
    let mut files = Vec::new();
    for &l in languages {
        for f in luenberger_codegen::generate(spec, l, precision).map_err(codegen_error)? {
            files.push(GeneratedFile { path: format!("{}/{}", l.name(), f.path), contents: f.contents });
        }
    }
    Ok(files)
}

/// Writes the files atomically under `dir`.
///
/// # Errors
/// Exit 2 for a non-empty directory without `force` or an unwritable path.
pub fn write(dir: &Path, files: &[GeneratedFile], force: bool) -> Result<Vec<PathBuf>, CliError> {
    luenberger_codegen::write_all(dir, files, force).map_err(codegen_error)
}

/// Runs the subcommand.
pub fn run(args: &GenerateArgs) -> Result<(), CliError> {
    let langs = languages(&args.lang)?;
    let precision: Precision = args.scalar.parse().map_err(codegen_error)?;
    let file = design_file::load(&args.file)?;
    let out = design(&file, 1e-9)?;
    let spec = spec(&file, &out, args.name.as_deref())?;
    let files = render(&spec, &langs, precision)?;
    let written = write(&args.out, &files, args.force)?;
    if args.json {
        let v = serde_json::json!({
            "files": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "spec": spec,
        });
        println!("{}", serde_json::to_string(&v).map_err(|e| CliError::Internal(e.to_string()))?);
        return Ok(());
    }
    println!(
        "{} observer{} ({} states, {} inputs, {} outputs, {:?} form) in {} language{}:",
        spec.names.snake,
        if spec.controller.is_some() { " and controller" } else { "" },
        spec.nx,
        spec.nu,
        spec.ny,
        spec.form,
        langs.len(),
        if langs.len() == 1 { "" } else { "s" }
    );
    for p in &written {
        println!("  {}", p.display());
    }
    println!("Each folder has a self-test; see docs/deploy.md for how to build and run it.");
    Ok(())
}
