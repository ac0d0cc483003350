//! The error type of the design library.
//!
//! Errors carry the numbers that explain them (shapes, ranks, singular values, the offending pole),
//! so a caller can print a useful message or act on the values. A *status* (converged or not, how
//! well conditioned) is not an error: it travels in the reports next to the answer.

use nalgebra::Complex;
use thiserror::Error;

/// Everything that can go wrong in the design library.
///
/// Each variant names the input at fault. Nothing here is produced by a panic path: invalid input is
/// rejected at the door with one of these.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum Error {
    /// A matrix has the wrong shape.
    #[error("matrix {what} has shape {actual_rows}x{actual_cols}, expected {expected}")]
    Shape {
        /// Which matrix or vector (e.g. `"B"`).
        what: &'static str,
        /// The expected shape in words, e.g. `"4x? (rows = states of A)"`.
        expected: String,
        /// Rows found.
        actual_rows: usize,
        /// Columns found.
        actual_cols: usize,
    },
    /// A matrix or vector that must not be empty is empty.
    #[error("matrix {what} is empty")]
    Empty {
        /// Which matrix or vector.
        what: &'static str,
    },
    /// A matrix entry is NaN or infinite.
    #[error("matrix {what} has a non-finite entry {value} at ({row}, {col})")]
    NonFinite {
        /// Which matrix or vector.
        what: &'static str,
        /// Row of the first non-finite entry.
        row: usize,
        /// Column of the first non-finite entry.
        col: usize,
        /// The entry itself.
        value: f64,
    },
    /// A sample time that is not a positive finite number.
    #[error("sample time must be positive and finite, got {0}")]
    SampleTime(f64),
    /// A scalar argument outside its allowed range.
    #[error("argument {what} = {value} is invalid: {reason}")]
    InvalidArgument {
        /// The argument's name.
        what: &'static str,
        /// The value given, printed.
        value: String,
        /// What is allowed.
        reason: String,
    },
    /// A method name that is not known (from files, the CLI or Python).
    #[error("unknown {what} `{name}`; expected one of: {expected}")]
    UnknownMethod {
        /// What kind of method (e.g. `"discretization method"`).
        what: &'static str,
        /// The name given.
        name: String,
        /// The accepted names, comma separated.
        expected: String,
    },
    /// The number of requested poles differs from the number of states.
    #[error("{actual} poles given for a system with {expected} states")]
    PoleCount {
        /// Number of states.
        expected: usize,
        /// Number of poles given.
        actual: usize,
    },
    /// A pole is NaN or infinite.
    #[error("pole {index} is not finite: {pole}")]
    NonFinitePole {
        /// Position in the given list.
        index: usize,
        /// The pole.
        pole: Complex<f64>,
    },
    /// A complex pole whose conjugate is missing from the set (a real gain needs conjugate pairs).
    #[error("complex pole {pole} has no conjugate partner in the requested set")]
    UnpairedComplexPole {
        /// The unpaired pole.
        pole: Complex<f64>,
    },
    /// A pole repeated more often than the method can place it.
    #[error(
        "pole {pole} is requested {multiplicity} times but {method} can place a pole at most rank(B) = {inputs} times"
    )]
    PoleMultiplicity {
        /// The repeated pole.
        pole: Complex<f64>,
        /// How often it is requested.
        multiplicity: usize,
        /// rank(B).
        inputs: usize,
        /// The method that refused.
        method: &'static str,
    },
    /// A mode that the input cannot move is not among the requested poles.
    #[error(
        "mode {mode} is uncontrollable (smallest singular value of [A - λI, B] is {sigma_min:e}) and is not among the requested poles"
    )]
    UncontrollableMode {
        /// The uncontrollable eigenvalue of A.
        mode: Complex<f64>,
        /// The PBH singular value.
        sigma_min: f64,
    },
    /// A placement whose poles are so far from the model's scale that rounding erases the input's
    /// influence on the modes still to be placed: the method would report an uncontrollable mode
    /// that `(A, B)` does not have (issue 15 item 12). Not a property of the model.
    #[error(
        "the requested poles cannot be placed at working precision: after placing poles up to |p| = {largest:e} on a model of scale {model_scale:e} (|A| + |B|), rounding erases the input's influence on the remaining modes, although (A, B) has no such mode; request poles closer to the model's scale"
    )]
    PoleRange {
        /// The largest requested pole magnitude.
        largest: f64,
        /// `‖A‖_F + ‖B‖_F` of the model.
        model_scale: f64,
    },
    /// A mode the output cannot see is not among the requested observer poles.
    #[error(
        "mode {mode} is unobservable (smallest singular value of [A - λI; C] is {sigma_min:e}) and is not among the requested observer poles"
    )]
    UnobservableMode {
        /// The unobservable eigenvalue of A (of Ad for the current form's pair (Ad, C Ad)).
        mode: Complex<f64>,
        /// The PBH singular value.
        sigma_min: f64,
    },
    /// The pair (A, C) is not observable where observability is required.
    #[error(
        "(A, C) is not observable: rank {rank} of {states} states (smallest singular value {sigma_min:e}, tolerance {tolerance:e})"
    )]
    NotObservable {
        /// Numerical rank of the observability matrix.
        rank: usize,
        /// Number of states.
        states: usize,
        /// Smallest singular value of the observability matrix.
        sigma_min: f64,
        /// The rank tolerance used.
        tolerance: f64,
    },
    /// The pair (A, B) is not controllable where controllability is required.
    #[error(
        "(A, B) is not controllable: rank {rank} of {states} states (smallest singular value {sigma_min:e}, tolerance {tolerance:e})"
    )]
    NotControllable {
        /// Numerical rank of the controllability matrix.
        rank: usize,
        /// Number of states.
        states: usize,
        /// Smallest singular value of the controllability matrix.
        sigma_min: f64,
        /// The rank tolerance used.
        tolerance: f64,
    },
    /// A computation needs a stable system (e.g. Gramians) and this one is not.
    #[error("the system is unstable: eigenvalue {eigenvalue} (need {requirement})")]
    Unstable {
        /// The first offending eigenvalue.
        eigenvalue: Complex<f64>,
        /// The stability requirement, e.g. `"Re λ < 0"`.
        requirement: &'static str,
    },
    /// A matrix that must be invertible is singular to working precision.
    #[error("{what} is singular to working precision (reciprocal condition estimate {rcond:e})")]
    Singular {
        /// Which matrix.
        what: &'static str,
        /// Reciprocal condition number estimate.
        rcond: f64,
    },
    /// An iterative kernel (e.g. the Schur decomposition) did not converge within its bound.
    #[error("{algorithm} did not converge within {iterations} iterations")]
    NoConvergence {
        /// The algorithm.
        algorithm: &'static str,
        /// The iteration bound.
        iterations: usize,
    },
    /// A computation overflowed `f64` (e.g. `e^A` of a matrix with huge positive eigenvalues).
    #[error("{what} overflowed: the result has entries beyond the range of f64")]
    Overflow {
        /// What was being computed.
        what: &'static str,
    },
    /// An intermediate result inside a decomposition is NaN or infinite although the inputs were
    /// finite: the problem's scale overflows `f64` somewhere (e.g. powers of a huge `A`). Not the
    /// user's invalid argument, and never a panic or a hang.
    #[error("an intermediate result of {stage} is not finite (NaN or beyond the range of f64); the problem's scale is out of range")]
    NonFiniteIntermediate {
        /// The computation that met the non-finite value.
        stage: &'static str,
    },
    /// An input or an intermediate array exceeds a documented size limit (see `docs/reliability.md`);
    /// refused before allocating.
    #[error("{what} would need {size} {unit}, above the limit of {limit}")]
    TooLarge {
        /// What would be formed or read.
        what: &'static str,
        /// The size asked for.
        size: u128,
        /// The limit.
        limit: u128,
        /// The unit of `size` and `limit` (e.g. `"matrix entries"`, `"states"`).
        unit: &'static str,
    },
    /// A weight or covariance that must be symmetric positive definite is not (e.g. the input
    /// weight `R` of an LQR or the measurement-noise covariance `V` of a Kalman filter).
    #[error("{what} must be symmetric positive definite; its smallest eigenvalue is {min_eigenvalue:e} (largest {max_eigenvalue:e})")]
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
        /// Its smallest eigenvalue (≤ the singularity threshold, or negative).
        min_eigenvalue: f64,
        /// Its largest eigenvalue, for scale.
        max_eigenvalue: f64,
    },
    /// A Riccati equation has no stabilizing solution because of one mode of `A`.
    #[error("{equation} has no stabilizing solution: mode {mode} {reason} (PBH smallest singular value {sigma_min:e})")]
    RiccatiMode {
        /// The equation, e.g. `"DARE (discrete LQR)"`.
        equation: &'static str,
        /// The offending eigenvalue of `A` (after removing the cross term).
        mode: Complex<f64>,
        /// Why this mode prevents a stabilizing solution, in words.
        reason: &'static str,
        /// The PBH singular value that shows it.
        sigma_min: f64,
    },
    /// A Riccati equation has no stabilizing solution and no single mode explains it (e.g. a
    /// Hamiltonian eigenvalue on the stability boundary).
    #[error("{equation} has no stabilizing solution: {detail}")]
    NoStabilizingSolution {
        /// The equation.
        equation: &'static str,
        /// What was observed.
        detail: String,
    },
    /// A simulated plant failed (e.g. a robot plant hit a singular inertia); see `verify`.
    #[error("the simulated plant failed: {0}")]
    Plant(String),
    /// The no_std runtime refused the deployed data (see `deploy`).
    #[error("runtime construction failed: {0}")]
    Runtime(luenberger_runtime::RuntimeError),
}

/// Result alias of the design library.
pub type Result<T> = core::result::Result<T, Error>;
