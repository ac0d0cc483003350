//! The `luenberger` command line: `luenberger <command> <design-file>`.
//!
//! Exit status: 0 on success, 2 for a bad design file or bad arguments (the message names the
//! file, line and field), 1 when a computation fails on a valid file.
#![deny(missing_docs)]

// Standard output goes through `output` (write errors and closed pipes are handled, see there).
// These two definitions shadow the std macros in every module declared below them.
macro_rules! println {
    () => {
        $crate::output::push(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::output::push(format_args!("{}\n", format_args!($($arg)*)))
    };
}
macro_rules! print {
    ($($arg:tt)*) => {
        $crate::output::push(format_args!($($arg)*))
    };
}

mod output;

mod commands;
mod design_file;
mod plot;
mod report;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// From a robot model to a verified state observer.
#[derive(Debug, Parser)]
#[command(name = "luenberger", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Stability, observability (PBH per mode, detectability) and controllability of the model and
    /// of its discretization.
    Analyze(commands::analyze::AnalyzeArgs),
    /// The discretized model (Ad, Bd, Cd, Dd).
    Discretize(commands::discretize::DiscretizeArgs),
    /// State-feedback and observer gains from the [controller]/[observer] sections, with
    /// placement reports and the separation check.
    Design(commands::design::DesignArgs),
    /// Linearize a URDF robot at an operating point: A, B, C in deviation coordinates.
    Linearize(commands::linearize::LinearizeArgs),
    /// Sweep the observer speed factor N: steps to converge and velocity noise per N, next to the
    /// Kalman gain, from the [kalman], [controller]/[lqr] and [tune] sections.
    Tune(commands::tune::TuneArgs),
    /// Observer (and controller) source code in C++, C, Java, Python, MATLAB/Octave, Wolfram
    /// Language and Rust, each with a self-test.
    Generate(commands::generate::GenerateArgs),
    /// The lesson's 2-DOF arm, built in: design report, convergence experiment, and the generated
    /// code in all seven languages in ./luenberger-demo/.
    Demo(commands::demo::DemoArgs),
    /// Run the designs in the deployed runtime against the plant (the nonlinear arm for URDF
    /// models) from the [simulate] section: metrics, CSV, JSON and plots.
    Simulate(commands::simulate::SimulateArgs),
}

/// Everything a subcommand can fail with, mapped to an exit status.
#[derive(Debug)]
pub enum CliError {
    /// A design-file problem (exit 2).
    File(design_file::FileError),
    /// Bad command-line arguments (exit 2).
    Usage(String),
    /// A computation failed on valid input (exit 1).
    Compute(luenberger::Error),
    /// Output could not be produced (exit 1).
    Internal(String),
}

impl From<design_file::FileError> for CliError {
    fn from(e: design_file::FileError) -> Self {
        CliError::File(e)
    }
}

impl From<luenberger::Error> for CliError {
    fn from(e: luenberger::Error) -> Self {
        CliError::Compute(e)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Analyze(args) => commands::analyze::run(args),
        Command::Discretize(args) => commands::discretize::run(args),
        Command::Design(args) => commands::design::run(args),
        Command::Linearize(args) => commands::linearize::run(args),
        Command::Tune(args) => commands::tune::run(args),
        Command::Generate(args) => commands::generate::run(args),
        Command::Demo(args) => commands::demo::run(args),
        Command::Simulate(args) => commands::simulate::run(args),
    };
    match output::finish() {
        Ok(()) => {}
        // The reader went away (`| head`): nothing more to say, and no one to say it to.
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            return if result.is_ok() { ExitCode::SUCCESS } else { ExitCode::from(1) };
        }
        Err(e) => {
            eprintln!("error: cannot write the output: {e}");
            return ExitCode::from(1);
        }
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(CliError::File(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(CliError::Usage(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(2)
        }
        Err(CliError::Compute(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
        Err(CliError::Internal(msg)) => {
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
    }
}
