//! Verification of a design before it goes on the robot: the separation check of the linear loop
//! ([`separation()`]), the linear reference simulations ([`simulate_observer`]), and closed-loop
//! simulation of the shipped runtime against a plant ([`simulate_plant`]) with encoders
//! ([`Encoder`]), model mismatch ([`Mismatch`], [`mismatch_sweep`]) and metrics ([`Metrics`]).
//!
//! Every metric is defined in `docs/verification.md`.

mod encoder;
mod metrics;
mod plant;
mod run;
mod runtime;
mod separation;
mod simulate;
mod sweep;

pub use self::encoder::*;
pub use self::metrics::*;
pub use self::plant::*;
pub use self::run::*;
pub use self::separation::*;
pub use self::simulate::*;
pub use self::sweep::*;
