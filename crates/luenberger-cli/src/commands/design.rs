//! `luenberger design FILE`: state-feedback and observer gains from the `[controller]` and
//! `[observer]` sections, with their placement reports and the separation check.
//!
//! ```toml
//! [controller]                      # optional
//! poles = [-2.0, "-2+1j", "-2-1j", [-3.0, 0.5], [-3.0, -0.5]]   # real, "a+bj", or [re, im]
//! method = "auto"                   # auto | robust | schur | ackermann (optional)
//! poles_domain = "continuous"       # optional: s-plane poles mapped by z = exp(s Ts) on a
//!                                   # discrete design
//! [observer]
//! poles = [0.3, 0.35, 0.4, 0.45]    # explicit, or:
//! speed_factor = 5.0                # N times faster than the controller poles (s → N s, z → z^N)
//! deadbeat = true                   # or: all poles at 0 (discrete only)
//! form = "predictor"                # predictor | current (discrete only)
//! method = "auto"
//! poles_domain = "continuous"
//! ```
//!
//! The design is made on the discrete model when the file has one (a discrete `[model]` or a
//! `[discretize]` section), else on the continuous model; poles are in that domain unless
//! `poles_domain = "continuous"` says they are s-plane poles. Conventions: `u = −K x`, observer
//! error dynamics `A − L C` (predictor) or `(I − M C) Ad` (current).

use crate::design_file::{self, DesignFile, FileError, Named, PoleValue};
use crate::report;
use crate::CliError;
use clap::Args;
use luenberger::verify::{separation, SeparationReport};
use luenberger::TimeDomain;
use luenberger::{
    faster_poles, observer_gain, state_feedback, Complex, ObserverDesign, ObserverForm, PlaceOptions,
    PlacementMethod, PlacementReport, StateFeedbackDesign, StateSpace,
};
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `luenberger design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// Design file (TOML, or JSON by extension).
    pub file: PathBuf,
    /// Relative tolerance of the separation check.
    #[arg(long, default_value_t = 1e-9)]
    pub separation_tolerance: f64,
    /// Print JSON (gains, achieved poles, reports) instead of the human report.
    #[arg(long)]
    pub json: bool,
}

/// The whole `design` result.
#[derive(Debug, Serialize)]
pub struct DesignOutput {
    /// Design name.
    pub name: Option<String>,
    /// `"continuous"` or `"discrete"`.
    pub domain: &'static str,
    /// Sample time of a discrete design.
    pub ts: Option<f64>,
    /// The state-feedback design, if the file has a `[controller]` section.
    pub controller: Option<StateFeedbackDesign>,
    /// The observer design, if the file has an `[observer]` section.
    pub observer: Option<ObserverDesign>,
    /// The separation check, when both are designed.
    pub separation: Option<SeparationReport>,
    /// The `[lqr]` and `[kalman]` results (commands/tune.rs), when the file has those sections.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub riccati: Option<crate::commands::tune::RiccatiSections>,
}

fn method(name: &Option<Named<PlacementMethod>>) -> PlaceOptions {
    let mut o = PlaceOptions::default();
    if let Some(Named(m)) = name {
        o.method = *m;
    }
    o
}

/// Maps s-plane poles to the design domain when `poles_domain = "continuous"` on a discrete design.
/// A pole that maps to a non-finite `z = exp(s Ts)` is the file's error.
fn map_domain(
    file: &DesignFile,
    section: &str,
    poles_domain: Option<&str>,
    p: &[PoleValue],
    ts: Option<f64>,
) -> Result<Vec<Complex<f64>>, FileError> {
    let p: Vec<Complex<f64>> = p.iter().map(|v| v.0).collect();
    match poles_domain {
        None => Ok(p),
        Some("continuous") => match ts {
            Some(ts) => p
                .into_iter()
                .map(|s| {
                    let z = (s * ts).exp();
                    if z.re.is_finite() && z.im.is_finite() {
                        Ok(z)
                    } else {
                        Err(file.error(
                            section,
                            "poles",
                            format!("the continuous pole {} maps to z = exp(s Ts) beyond the range of f64 (Ts = {ts})", report::complex(s)),
                        ))
                    }
                })
                .collect(),
            None => Ok(p),
        },
        Some("discrete") => {
            if ts.is_none() {
                return Err(file.error(section, "poles_domain", "discrete poles need a discrete model or [discretize]"));
            }
            Ok(p)
        }
        Some(other) => Err(file.error(
            section,
            "poles_domain",
            format!("unknown domain \"{other}\"; expected \"continuous\" or \"discrete\""),
        )),
    }
}

/// A library error caused by what a section asks for (the poles, the form) is the file's error
/// (exit 2, with file, line and field); anything else is a computation error (exit 1).
fn section_error(file: &DesignFile, section: &str, e: luenberger::Error) -> CliError {
    use luenberger::Error as E;
    match &e {
        E::PoleCount { .. }
        | E::NonFinitePole { .. }
        | E::UnpairedComplexPole { .. }
        | E::PoleMultiplicity { .. } => CliError::File(file.error(section, "poles", e.to_string())),
        E::InvalidArgument { what: "form", .. } => CliError::File(file.error(section, "form", e.to_string())),
        _ => CliError::Compute(e),
    }
}

/// Runs the subcommand.
pub fn run(args: &DesignArgs) -> Result<(), CliError> {
    if !(args.separation_tolerance.is_finite() && args.separation_tolerance > 0.0) {
        return Err(CliError::Usage(format!(
            "--separation-tolerance must be positive and finite, got {}",
            args.separation_tolerance
        )));
    }
    let file = design_file::load(&args.file)?;
    let out = design(&file, args.separation_tolerance)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out).map_err(|e| CliError::Internal(e.to_string()))?);
        return Ok(());
    }
    print_human(&out);
    if let Some(r) = &out.riccati {
        crate::commands::tune::print_sections(r);
    }
    Ok(())
}

/// The designs a file asks for.
///
/// # Errors
/// File errors (exit 2) for malformed sections; computation errors (exit 1) from the design.
pub fn design(file: &DesignFile, tolerance: f64) -> Result<DesignOutput, CliError> {
    let ctrl = file.controller.as_ref();
    let obs = file.observer.as_ref();
    if ctrl.is_none() && obs.is_none() && file.lqr.is_none() && file.kalman.is_none() {
        return Err(CliError::File(file.error(
            "",
            "observer",
            "the design file needs an [observer], [controller], [lqr] or [kalman] section",
        )));
    }
    let model = match file.discrete_model(None)? {
        Some(d) => StateSpace::Discrete(d),
        None => file.model()?,
    };
    let ts = match &model {
        StateSpace::Discrete(d) => Some(d.ts()),
        StateSpace::Continuous(_) => None,
    };
    let domain = if ts.is_some() { TimeDomain::Discrete } else { TimeDomain::Continuous };

    let mut controller = None;
    let mut controller_poles = None;
    if let Some(s) = ctrl {
        let p = map_domain(file, "controller", s.poles_domain.as_deref(), &s.poles, ts)?;
        let o = method(&s.method);
        controller = Some(state_feedback(&model, &p, &o).map_err(|e| section_error(file, "controller", e))?);
        controller_poles = Some(p);
    }

    let mut observer = None;
    if let Some(s) = obs {
        let form = s.form.map_or(ObserverForm::Predictor, |Named(f)| f);
        if form == ObserverForm::Current && ts.is_none() {
            return Err(CliError::File(file.error(
                "observer",
                "form",
                "the current form needs a discrete model or a [discretize] section",
            )));
        }
        let deadbeat = s.deadbeat.unwrap_or(false);
        let given = [s.poles.is_some(), s.speed_factor.is_some(), deadbeat];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(CliError::File(file.error(
                "observer",
                "poles",
                "give exactly one of `poles`, `speed_factor` (with a [controller]) or `deadbeat = true`",
            )));
        }
        let p = if let Some(p) = &s.poles {
            map_domain(file, "observer", s.poles_domain.as_deref(), p, ts)?
        } else if let Some(factor) = s.speed_factor {
            let base = controller_poles.as_ref().ok_or_else(|| {
                file.error(
                    "observer",
                    "speed_factor",
                    "needs a [controller] section with poles to be faster than",
                )
            })?;
            faster_poles(base, factor, domain)
                .map_err(|e| file.error("observer", "speed_factor", e.to_string()))?
        } else {
            if ts.is_none() {
                return Err(CliError::File(file.error(
                    "observer",
                    "deadbeat",
                    "a deadbeat observer needs a discrete model or a [discretize] section",
                )));
            }
            vec![Complex::new(0.0, 0.0); model.a().nrows()]
        };
        let o = method(&s.method);
        observer = Some(observer_gain(&model, &p, form, &o).map_err(|e| section_error(file, "observer", e))?);
    }

    let separation = match (&controller, &observer) {
        (Some(k), Some(l)) => Some(separation(k, l, tolerance)?),
        _ => None,
    };
    let riccati = crate::commands::tune::design_sections(file, &model, controller.as_ref(), tolerance)?;
    Ok(DesignOutput {
        name: file.name.clone(),
        domain: if ts.is_some() { "discrete" } else { "continuous" },
        ts,
        controller,
        observer,
        separation,
        riccati,
    })
}

fn print_report(r: &PlacementReport) {
    println!("  method: {:?}, iterations: {}, status: {}", r.method, r.iterations, r.status);
    println!("  requested -> achieved poles:");
    for (p, q) in r.requested.iter().zip(&r.achieved) {
        println!("    {:>24} -> {}", report::complex(*p), report::complex(*q));
    }
    println!("  largest relative pole error: {:.3e}", r.max_relative_pole_error);
    println!("  kappa(X) (eigenvector condition): {:.6e}", r.eigenvector_condition);
    println!("  gain norm (Frobenius): {}", report::number(r.gain_norm));
    if r.warnings.is_empty() {
        println!("  warnings: none");
    }
    for w in &r.warnings {
        println!("  warning: {w}");
    }
}

fn print_human(out: &DesignOutput) {
    if let Some(name) = &out.name {
        println!("design: {name}");
    }
    match out.ts {
        Some(ts) => println!("domain: discrete, Ts = {} s", report::number(ts)),
        None => println!("domain: continuous"),
    }
    if let Some(k) = &out.controller {
        println!("\ncontroller u = -K x, closed loop A - B K:");
        println!("K =");
        print!("{}", report::matrix(&k.gain, 2));
        print_report(&k.report);
    }
    if let Some(l) = &out.observer {
        let (name, dynamics) = match l.form {
            ObserverForm::Predictor => ("L", "A - L C"),
            ObserverForm::Current => ("M", "(I - M C) Ad"),
        };
        println!("\nobserver ({:?} form), error dynamics {dynamics}:", l.form);
        println!("{name} =");
        print!("{}", report::matrix(&l.gain, 2));
        print_report(&l.report);
    }
    if let Some(s) = &out.separation {
        println!(
            "\nseparation check of the (x, x̂) loop (tolerance {:.1e}): {}",
            s.tolerance,
            verdict(s.holds)
        );
        println!(
            "  structure: in (x, e) block triangular with blocks A - B K and the error dynamics, residual {:.3e}",
            s.structure_residual
        );
        println!(
            "  spectrum vs eig(A - B K) ∪ eig(error dynamics): largest relative mismatch {:.3e}",
            s.max_relative_mismatch
        );
        if let Some(k) = s.multiplicity.iter().copied().max().filter(|&k| k > 1) {
            let loosest = s.allowed.iter().copied().fold(0.0, f64::max);
            println!(
                "  repeated poles (multiplicity up to {k}): their computed eigenvalues move by about (eps |M|)^(1/k), allowance up to {loosest:.1e}"
            );
        }
    }
}

fn verdict(holds: bool) -> &'static str {
    if holds {
        "holds"
    } else {
        "DOES NOT HOLD"
    }
}

#[cfg(test)]
mod tests {
    use crate::design_file::parse_complex;
    use luenberger::Complex;

    #[test]
    fn complex_strings() {
        assert_eq!(parse_complex("-2+1j"), Some(Complex::new(-2.0, 1.0)));
        assert_eq!(parse_complex(" -2 - 1.5j "), Some(Complex::new(-2.0, -1.5)));
        assert_eq!(parse_complex("3j"), Some(Complex::new(0.0, 3.0)));
        assert_eq!(parse_complex("-j"), Some(Complex::new(0.0, -1.0)));
        assert_eq!(parse_complex("1e-3+2e-3i"), Some(Complex::new(1e-3, 2e-3)));
        assert_eq!(parse_complex("-0.5"), Some(Complex::new(-0.5, 0.0)));
        assert_eq!(parse_complex("abc"), None);
        assert_eq!(parse_complex("nan"), None);
        assert_eq!(parse_complex(""), None);
    }
}
