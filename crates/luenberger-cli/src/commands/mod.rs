//! One module per subcommand; each exposes `run(args) -> Result<(), CliError>`.

pub mod analyze;
pub mod discretize;
