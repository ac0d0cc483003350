//! Stage 1, the model: continuous and discrete state-space types with their operating point, and
//! the time domain (continuous or discrete) that decides what "stable" means.
//!
//! Everything downstream takes these types; constructors validate shapes and finiteness at the
//! door (including through serde), so later stages trust their input.

mod builders;
pub(crate) mod domain;
mod either;
pub(crate) mod state_space;

pub use self::builders::*;
pub use self::domain::*;
pub use self::either::*;
pub use self::state_space::*;
