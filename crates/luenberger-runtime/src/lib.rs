//! # luenberger-runtime
//!
//! What runs in the real-time loop: a Luenberger observer, an observer-based state-feedback
//! controller and a reduced-order observer, with sizes fixed by const generics, in `f32` or `f64`.
//!
//! * `#![no_std]`, no `alloc`, `#![forbid(unsafe_code)]`, no dependencies; built for
//!   `thumbv7em-none-eabihf` in CI.
//! * The step never allocates and never panics; construction checks the data, and the step follows
//!   the fault policy below and returns a [`StepStatus`].
//! * Feature `alloc` (off by default): run-time-sized twins `DynObserver` and
//!   `DynObserverController` that allocate once in `try_new` and run the same step, bit for bit.
//! * The operating point `(x0, u0, y0)` is built in: feed raw encoder readings and raw torques.
//! * Conventions: state feedback `u = u0 − K (x̂ − x0)` (closed loop `A − B K`); observer error
//!   dynamics `Ad − L C` (predictor form) or `(I − M C) Ad` (current form); joint-space state
//!   order `[q; q̇]`.
//!
//! Build objects with the `const fn` constructors ([`Observer::try_new`],
//! [`ObserverController::try_new`], [`ReducedObserver::try_new`]) from literal arrays (generated
//! code), or with the design crate's checked conversion (`luenberger::deploy`).
//!
//! # Fault policy
//!
//! Every observer step (`update`, `correct`, `predict`, the controller's `step`), fixed-size and
//! run-time-sized, both forms:
//!
//! 1. The raw measurement `y` is checked before it is used, in this order: every entry finite
//!    ([`Fault::NonFiniteMeasurement`]); inside the measurement range if one is configured
//!    (`set_measurement_range`, raw units, [`Fault::OutOfRange`]); every entry of the innovation
//!    the step computes (`ỹ − C x̂ − D ũ` in the predictor form, `x̄` in place of `x̂` in the
//!    current form) within the gate if one is configured (`set_innovation_gate`, `|e_i| <= g`,
//!    [`Fault::InnovationGate`]). By default there is no range and no gate.
//! 2. A rejected measurement is not used: the correction is skipped and the prediction kept
//!    (predictor: `x̂ ← Ad x̂ + Bd ũ + w`; current: `x̂ ← x̄`).
//! 3. A non-finite input `u` leaves the estimate unchanged ([`Fault::NonFiniteInput`]); it takes
//!    precedence over a bad measurement in the same call.
//! 4. A step whose new estimate would have a non-finite entry keeps the previous estimate
//!    ([`Fault::Diverged`]).
//! 5. [`Health`]: saturating `u32` counters `accepted`, `rejected`, `consecutive_rejected` and
//!    `last_fault`, read with `health()`, zeroed with `clear_health()`.
//! 6. `reinitialize(y)` sets `x̂ − x0 = R (y − y0)` with `R` given by `with_reinit` (the design
//!    crate passes `C⁺`); a non-finite `y` is refused; it resets `consecutive_rejected`.
//! 7. Each step returns [`StepStatus`]: accepted, or rejected with its [`Fault`].
//!
//! Choices the shared spec leaves open: in the predictor form's split step, `correct` checks 1a
//! and 1b and `predict` applies the gate (it needs `u`) and decides, so the measurement is counted
//! there; the run-time-sized types report a slice of the wrong length as [`Fault::Shape`] (nothing
//! changes); `reinitialize` without a matrix is [`Fault::NoReinitMatrix`]. On finite data without
//! range and gate the arithmetic is exactly that of the step without the policy: the checks are
//! comparisons, and the new estimate is formed in scratch and committed when finite.
//!
//! ```
//! use luenberger_runtime::{ObserverForm, LinearModel, Observer, OperatingPoint};
//! // Drake's LuenbergerObserver test data: one step is A x̂ + B u + L (y − C x̂ − D u).
//! let model = LinearModel {
//!     a: [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]],
//!     b: [[10.0], [11.0], [12.0]],
//!     c: [[16.0, 17.0, 18.0], [19.0, 20.0, 21.0]],
//!     d: [[22.0], [23.0]],
//! };
//! let l = [[24.0, 25.0], [26.0, 27.0], [28.0, 29.0]];
//! let mut obs = Observer::<f64, 3, 1, 2>::try_new(ObserverForm::Predictor, &model, &l, &OperatingPoint::origin())?;
//! obs.reset(&[1.0, 2.0, 3.0]);
//! obs.update(&[5.0, 6.0], &[4.0]);
//! assert_eq!(obs.estimate(), [-9634.0, -10402.0, -11170.0]);
//! # Ok::<(), luenberger_runtime::RuntimeError>(())
//! ```
#![no_std]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

#[cfg(feature = "alloc")]
extern crate alloc;

mod construct;
mod controller;
#[cfg(feature = "alloc")]
mod dynamic;
mod error;
mod fault;
mod kernels;
mod observer;
mod reduced;
mod scalar;
mod step;

pub use controller::{ControlOutput, InputLimits, ObserverController};
#[cfg(feature = "alloc")]
pub use dynamic::{
    DynControlOutput, DynInputLimits, DynModel, DynObserver, DynObserverController, DynOperatingPoint,
};
pub use error::RuntimeError;
pub use fault::{Fault, Health, StepStatus};
pub use observer::{LinearModel, Observer, ObserverForm, OperatingPoint};

/// The former name of [`ObserverForm`].
#[deprecated(since = "0.1.0", note = "renamed to ObserverForm (one name across the workspace)")]
pub type Form = ObserverForm;
pub use reduced::ReducedObserver;
pub use scalar::Scalar;
