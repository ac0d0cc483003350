//! The one error type of code generation.

use std::path::PathBuf;

/// Why code could not be generated or written. Nothing is written when any of these is returned.
#[derive(Debug, thiserror::Error)]
pub enum CodegenError {
    /// The name cannot be made a valid identifier in every target.
    #[error("name \"{name}\" cannot be used as an identifier: {reason}")]
    InvalidName {
        /// The name given.
        name: String,
        /// Why.
        reason: String,
    },
    /// A language name that is not one of the seven targets.
    #[error("unknown language \"{given}\"; expected one of: {expected}")]
    UnknownLanguage {
        /// What was given.
        given: String,
        /// The accepted names.
        expected: &'static str,
    },
    /// The design or scalar type cannot be expressed in a target.
    #[error("cannot generate code: {what} {reason}")]
    Unsupported {
        /// What is at fault.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// A deployment option is invalid.
    #[error("invalid option `{what}`: {reason}")]
    InvalidOption {
        /// The option.
        what: &'static str,
        /// Why.
        reason: String,
    },
    /// The output directory is not empty, or a file exists, and overwriting was not allowed.
    #[error("{} already exists and is not empty; pass --force to overwrite the generated files", path.display())]
    OutputExists {
        /// The directory or file.
        path: PathBuf,
    },
    /// A file could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The path.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A template failed to render (a bug in a template, never bad input).
    #[error("template {template} failed to render: {message}")]
    Template {
        /// The template's file name.
        template: String,
        /// minijinja's message.
        message: String,
    },
}
