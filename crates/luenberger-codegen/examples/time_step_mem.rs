//! `time_step` with the fixed-size step's state through memory every period: see the
//! documentation of `time_step.rs`, which this program includes.
//!
//! Run: `cargo run --release -p luenberger-codegen --example time_step_mem -- SPEC.json
//! [--steps N] [--repeat R]`.

#[allow(dead_code)]
#[path = "time_step.rs"]
mod time_step;

fn main() -> std::process::ExitCode {
    time_step::main_with::<true>()
}
