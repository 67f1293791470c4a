//! Virtual bond graphs of multi-robot formations (being written).

pub mod error;
pub mod potential;

pub use error::{Error, Result};
