//! Stage 5, verification: the separation check of an observer-based controller, and simulation of
//! a plant with its observer (the reference the deployed runtime is checked against).

pub(crate) mod separation;
pub(crate) mod simulate;

pub use self::separation::*;
pub use self::simulate::*;
