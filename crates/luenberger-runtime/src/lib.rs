//! # luenberger-runtime
//!
//! What runs in the real-time loop: a Luenberger observer, an observer-based state-feedback
//! controller and a reduced-order observer, with sizes fixed by const generics, in `f32` or `f64`.
//!
//! * `#![no_std]`, no `alloc`, `#![forbid(unsafe_code)]`, no dependencies; built for
//!   `thumbv7em-none-eabihf` in CI.
//! * The step never allocates, never fails and never panics: all checks happen at construction.
//! * The operating point `(x0, u0, y0)` is built in: feed raw encoder readings and raw torques.
//! * Conventions: state feedback `u = u0 − K (x̂ − x0)` (closed loop `A − B K`); observer error
//!   dynamics `Ad − L C` (predictor form) or `(I − M C) Ad` (current form); joint-space state
//!   order `[q; q̇]`.
//!
//! Build objects with the `const fn` constructors ([`Observer::try_new`],
//! [`ObserverController::try_new`], [`ReducedObserver::try_new`]) from literal arrays (generated
//! code), or with the design crate's checked conversion (`luenberger::deploy`).
//!
//! ```
//! use luenberger_runtime::{Form, LinearModel, Observer, OperatingPoint};
//! // Drake's LuenbergerObserver test data: one step is A x̂ + B u + L (y − C x̂ − D u).
//! let model = LinearModel {
//!     a: [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]],
//!     b: [[10.0], [11.0], [12.0]],
//!     c: [[16.0, 17.0, 18.0], [19.0, 20.0, 21.0]],
//!     d: [[22.0], [23.0]],
//! };
//! let l = [[24.0, 25.0], [26.0, 27.0], [28.0, 29.0]];
//! let mut obs = Observer::<f64, 3, 1, 2>::try_new(Form::Predictor, &model, &l, &OperatingPoint::origin())?;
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
pub use observer::{Form, LinearModel, Observer, OperatingPoint};
pub use reduced::ReducedObserver;
pub use scalar::Scalar;
