//! # luenberger-codegen
//!
//! Turns a discrete observer design (and optionally a state-feedback design on the same model)
//! into complete source code in seven languages: C++17/Eigen, C99, Java (EJML and plain arrays),
//! Python/numpy, MATLAB/Octave, Wolfram Language and Rust (`const` data for
//! `luenberger-runtime`). Templates are files under `templates/`, rendered with minijinja.
//!
//! Every target mirrors the runtime: construct, `reset(x̂0)`, `update(y, u)`,
//! `correct(y)`/`predict(u)`, `estimate()`, `reinitialize(y)`, health counters, and the
//! controller's `step(y) → u` with saturation flags, with the operating point built in (raw
//! encoder readings and raw torques go in). The products the runtime precomputes (`Ad − L C`,
//! `Bd − L D`, `I − M C`, `M D`) are formed here in `f64` and rounded once, and the C and Rust
//! steps keep the runtime's order of operations.
//!
//! Conventions: state feedback `u = u0 − K (x̂ − x0)`, closed loop `A − B K`; observer error
//! dynamics `Ad − L C` (predictor form) or `(I − M C) Ad` (current form); state order `[q; q̇]`.
//!
//! When to use: to put a designed observer into a controller written in another language, or to
//! ship the Rust runtime's data as a source file. Each target comes with a self-test (a fixed input
//! sequence and the expected estimates) the user can run.
//!
//! ```
//! use luenberger::{observer_gain, Complex, DiscreteStateSpace, StateSpace, ObserverForm, PlaceOptions};
//! use luenberger_codegen::{generate, DeployOptions, Language, Names, Precision, Source};
//! use nalgebra::dmatrix;
//! let sys = DiscreteStateSpace::new(dmatrix![1.0, 0.01; 0.0, 1.0], dmatrix![0.0; 0.01], dmatrix![1.0, 0.0], None, 0.01)?;
//! let poles = [Complex::new(0.5, 0.0), Complex::new(0.6, 0.0)];
//! let design = observer_gain(&StateSpace::Discrete(sys), &poles, ObserverForm::Predictor, &PlaceOptions::default())?;
//! let spec = luenberger_codegen::build(Names::new("axis").unwrap(), Source::new("example", ""), &design, None,
//!     &DeployOptions::default()).unwrap();
//! let files = generate(&spec, Language::C, Precision::F64).unwrap();
//! assert!(files.iter().any(|f| f.path == "axis_observer.h"));
//! # Ok::<(), luenberger::Error>(())
//! ```
#![deny(missing_docs)]

mod error;
mod literal;
mod names;
pub mod reference;
mod render;
mod spec;
mod write;

pub use error::CodegenError;
pub use literal::literal;
/// The observer equations of a generated target: the design library's own enum.
pub use luenberger::ObserverForm;
pub use names::{Names, MAX_NAME_LEN};
pub use render::{generate, GeneratedFile};
pub use spec::{
    build, sequence, ControllerSpec, DeployOptions, Faults, Header, SelfTest, Source, Spec, MAX_STATES,
    PINV_RELATIVE_CUTOFF, SELFTEST_STEPS, SELFTEST_TOLERANCE_F32, SELFTEST_TOLERANCE_F64,
};
pub use write::write_all;

/// The seven targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Language {
    /// C++17, header-only, Eigen fixed-size types.
    Cpp,
    /// C99, one `.h`/`.c` pair, plain arrays.
    C,
    /// Java: EJML, and a plain-array variant that does not allocate in the step.
    Java,
    /// Python with numpy.
    Python,
    /// MATLAB / GNU Octave (`--traditional`) classdef files.
    Matlab,
    /// Wolfram Language (Mathematica, Mathics3): plain lists and `Dot`.
    Wolfram,
    /// Rust: `const` data for `luenberger-runtime`.
    Rust,
}

/// The accepted language names.
pub const LANGUAGE_NAMES: &str = "cpp, c, java, python, matlab, wolfram, rust";

impl Language {
    /// All seven, in the order of [`LANGUAGE_NAMES`].
    pub const ALL: [Language; 7] = [
        Language::Cpp,
        Language::C,
        Language::Java,
        Language::Python,
        Language::Matlab,
        Language::Wolfram,
        Language::Rust,
    ];

    /// The language's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Language::Cpp => "cpp",
            Language::C => "c",
            Language::Java => "java",
            Language::Python => "python",
            Language::Matlab => "matlab",
            Language::Wolfram => "wolfram",
            Language::Rust => "rust",
        }
    }
}

impl std::str::FromStr for Language {
    type Err = CodegenError;
    fn from_str(s: &str) -> Result<Self, CodegenError> {
        Ok(match s.trim().to_ascii_lowercase().as_str() {
            "cpp" | "c++" => Language::Cpp,
            "c" => Language::C,
            "java" => Language::Java,
            "python" | "py" => Language::Python,
            "matlab" | "octave" => Language::Matlab,
            "wolfram" | "mathematica" | "wl" => Language::Wolfram,
            "rust" | "rs" => Language::Rust,
            _ => {
                return Err(CodegenError::UnknownLanguage { given: s.to_string(), expected: LANGUAGE_NAMES })
            }
        })
    }
}

/// The scalar type of the generated step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Precision {
    /// `double` / `f64`.
    F64,
    /// `float` / `f32`; the stored matrices are the `f64` products rounded once.
    F32,
}

impl std::str::FromStr for Precision {
    type Err = CodegenError;
    fn from_str(s: &str) -> Result<Self, CodegenError> {
        match s {
            "f64" | "double" => Ok(Precision::F64),
            "f32" | "float" | "single" => Ok(Precision::F32),
            _ => Err(CodegenError::InvalidOption {
                what: "scalar",
                reason: format!("\"{s}\": expected f64 or f32"),
            }),
        }
    }
}
