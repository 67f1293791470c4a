//! Bond graphs: model, expressions, causality and automatic state equations.
//! (Crate documentation is written as the modules land.)

pub mod causality;
pub mod dot;
pub mod equations;
pub mod error;
pub mod expr;
pub mod model;
#[cfg(feature = "solver")]
pub mod simulation;

pub use error::{Error, Result};
