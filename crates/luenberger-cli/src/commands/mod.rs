//! One module per subcommand; each exposes `run(args) -> Result<(), CliError>`.

pub mod analyze;
pub mod design;
pub mod discretize;
pub mod linearize;
pub mod simulate;
