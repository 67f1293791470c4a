//! Virtual bond graphs of multi-robot formations (crate docs being written).

pub mod error;
pub mod field_spec;
pub mod formation;
pub mod metrics;
pub mod obstacle;
pub mod paper;
pub mod potential;
pub mod report;
pub mod run;
pub mod scenario;
pub mod topology;
pub mod trajectory;
pub mod virtual_graph;

pub use error::{Error, Result};
