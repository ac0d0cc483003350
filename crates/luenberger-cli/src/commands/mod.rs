//! One module per subcommand; each exposes `run(args) -> Result<(), CliError>`.

pub mod analyze;
pub mod demo;
pub mod design;
pub mod discretize;
pub mod generate;
pub mod linearize;
pub mod simulate;
pub mod tune;
