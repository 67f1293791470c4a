//! Bond graphs: model, expressions, causality and automatic state equations.
//! (Crate documentation is written as the modules land.)

pub mod error;
pub mod expr;

pub use error::{Error, Result};
