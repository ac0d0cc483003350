//! `luenberger demo`: the lesson's 2-DOF arm, built in (no file needed). Prints the design report,
//! runs the convergence experiment (the plant started away from the estimate, the observer in the
//! deployed runtime), generates the observer and controller in all seven languages into
//! `./luenberger-demo/` and writes the experiment's plots (error norm, velocities, pole map; SVG
//! and PNG) into `./luenberger-demo/plots/`.
//!
//! Conventions: `u = u0 − K (x̂ − x0)`, closed loop `A − B K`; observer error dynamics `A − L C`
//! (predictor form); state order `[q1, q2, q̇1, q̇2]`.

use crate::commands::design::design;
use crate::commands::generate;
use crate::design_file;
use crate::{plot, CliError};
use clap::Args;
use luenberger::verify::DiscreteLinearPlant;
use luenberger::{analysis, simulate_plant, DVector, SimulationOptions, StateSpace};
use luenberger_codegen::{Language, Precision};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// The built-in design: the lesson's 2-DOF manipulator (sections 4 and 6), two decoupled damped
/// double integrators sampled at 1 kHz, the lesson's observer poles 0.3 … 0.45 (predictor form),
/// a state-feedback controller and ±10 N m torque saturation.
pub const BUILT_IN: &str = r#"name = "two_dof_demo"

[model]
kind = "joints"
d = [1.0, 1.0]
b = [5.0, 5.0]
state_order = "stacked"

[discretize]
ts = 0.001
method = "zoh"

[controller]
poles = ["-20+15j", "-20-15j", -30.0, -35.0]
poles_domain = "continuous"

[observer]
poles = [0.3, 0.35, 0.4, 0.45]
form = "predictor"

[deploy]
u_min = [-10.0, -10.0]
u_max = [10.0, 10.0]
"#;

/// Samples of the convergence experiment (0.1 s at 1 kHz).
pub const DEMO_STEPS: usize = 100;

/// The folder under the output directory that receives the plots.
pub const PLOTS_DIR: &str = "plots";

/// Arguments of `luenberger demo`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Where the generated code goes (refused if not empty, unless --force).
    #[arg(long, default_value = "luenberger-demo")]
    pub out: PathBuf,
    /// Overwrite the generated files in a non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

struct Style {
    on: bool,
}

impl Style {
    fn heading(&self, text: &str) -> String {
        if self.on {
            format!("\x1b[1m{text}\x1b[0m")
        } else {
            text.to_string()
        }
    }
}

fn poles(p: &[luenberger::Complex<f64>]) -> String {
    let v: Vec<String> = p
        .iter()
        .map(|z| if z.im == 0.0 { format!("{:.4}", z.re) } else { format!("{:.4}{:+.4}j", z.re, z.im) })
        .collect();
    v.join(", ")
}

/// Runs the subcommand.
pub fn run(args: &DemoArgs) -> Result<(), CliError> {
    let style = Style { on: std::io::stdout().is_terminal() && std::env::var_os("NO_COLOR").is_none() };
    let file = design_file::parse(Path::new("built-in two_dof_demo.toml"), BUILT_IN)?;
    let out = design(&file, 1e-9)?;
    let (Some(obs), Some(ctl)) = (&out.observer, &out.controller) else {
        return Err(CliError::Internal("the built-in design lost a section".into()));
    };
    println!(
        "{}",
        style.heading("luenberger demo: the lesson's 2-DOF arm (Ts = 1 ms, x = [q1, q2, q1', q2'])")
    );
    println!("\n{}", style.heading("Design"));
    println!("  controller u = u0 - K (xhat - x0), closed loop A - B K");
    println!("    poles requested: {}", poles(&ctl.report.requested));
    println!("    poles achieved:  {}", poles(&ctl.report.achieved));
    println!("    largest relative pole error {:.1e}", ctl.report.max_relative_pole_error);
    println!("  observer (predictor form), error dynamics A - L C");
    println!("    poles requested: {}", poles(&obs.report.requested));
    println!("    poles achieved:  {}", poles(&obs.report.achieved));
    println!("    largest relative pole error {:.1e}", obs.report.max_relative_pole_error);
    for w in ctl.report.warnings.iter().chain(&obs.report.warnings) {
        println!("    warning: {w}");
    }
    if let Some(s) = &out.separation {
        println!(
            "  separation check: {} (largest relative mismatch {:.1e}, tolerance {:.0e})",
            if s.holds { "holds" } else { "DOES NOT HOLD" },
            s.max_relative_mismatch,
            s.tolerance
        );
    }

    println!("\n{}", style.heading("Convergence experiment"));
    println!("  plant starts at q = (0.1, -0.05) rad at rest, the observer at zero; no input;");
    println!("  the observer runs in the deployed runtime (luenberger-runtime) on the linear plant.");
    let StateSpace::Discrete(dsys) = &obs.model else {
        return Err(CliError::Internal("the built-in design is not discrete".into()));
    };
    let mut plant = DiscreteLinearPlant::new(dsys);
    let mut sim_opts = SimulationOptions::new(DEMO_STEPS, DVector::from_vec(vec![0.1, -0.05, 0.0, 0.0]));
    sim_opts.xhat0 = Some(DVector::zeros(4));
    sim_opts.input = Some(DVector::zeros(2));
    let sim = simulate_plant(&mut plant, obs, None, &sim_opts, None)?;
    println!("  {:>6}  {:>12}", "step", "|x - xhat|");
    for k in [0usize, 1, 2, 3, 5, 10, 20, 40, DEMO_STEPS - 1] {
        println!("  {k:>6}  {:>12.3e}", sim.error_norms[k]);
    }
    let first = sim.error_norms[0];
    let settle = sim.error_norms.iter().position(|&e| e <= 1e-6 * first);
    match settle {
        Some(k) => println!("  error below 1e-6 of its start after {k} steps ({} ms)", k),
        None => println!("  error still above 1e-6 of its start after {DEMO_STEPS} steps"),
    }

    println!("\n{}", style.heading("Generated code"));
    let spec = generate::spec(&file, &out, None)?;
    let files = generate::render(&spec, &Language::ALL, Precision::F64)?;
    let written = generate::write(&args.out, &files, args.force)?;
    println!("  {} files in {}/ (one folder per language):", written.len(), args.out.display());
    for l in Language::ALL {
        let names: Vec<String> = files
            .iter()
            .filter(|f| f.path.starts_with(&format!("{}/", l.name())))
            .map(|f| f.path.rsplit('/').next().unwrap_or("").to_string())
            .collect();
        println!("    {:<8} {}", l.name(), names.join(", "));
    }

    println!("\n  Try the C++ observer (Eigen 3, g++):");
    println!(
        "    cd {}/cpp && c++ -std=c++17 -O2 -I/usr/include/eigen3 {}_selftest.cpp -o selftest && ./selftest",
        args.out.display(),
        spec.names.snake
    );
    println!("  Every folder has a self-test; docs/deploy.md shows each language in a control loop.");

    // The plots go in after the code (the code's writer refuses a non-empty directory).
    let dir = args.out.join(PLOTS_DIR);
    std::fs::create_dir_all(&dir)
        .map_err(|e| CliError::Internal(format!("cannot create {}: {e}", dir.display())))?;
    let ad = dsys.a();
    let open_loop = analysis::eigenvalues(ad)?;
    let ctrl_poles = analysis::eigenvalues(&(ad - dsys.b() * &ctl.gain))?;
    let obs_poles = analysis::eigenvalues(&luenberger::design::error_dynamics(obs))?;
    let plot_err = |e: Box<dyn std::error::Error>| CliError::Internal(format!("plotting failed: {e}"));
    let names = vec!["q1".to_string(), "q2".to_string()];
    let mut plots = plot::error_norm(&dir, &sim).map_err(plot_err)?;
    plots.extend(plot::velocities(&dir, &sim, &names).map_err(plot_err)?);
    plots.extend(plot::pole_map(&dir, &open_loop, &ctrl_poles, &obs_poles).map_err(plot_err)?);
    let plot_names: Vec<String> =
        plots.iter().filter_map(|p| p.file_name().map(|f| f.to_string_lossy().into_owned())).collect();
    println!("\n{}", style.heading("Plots"));
    println!("  {} files in {}/: {}", plots.len(), dir.display(), plot_names.join(", "));
    println!("  (error norm on a log axis, true/estimated/finite-differenced velocities, pole map)");

    Ok(())
}
