//! The one error type of the crate.

/// Everything that can go wrong while building formations, fields and scenarios.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    // ----- potential fields ----------------------------------------------------------
    /// A grid, tolerance or solver setting that is out of range.
    #[error("bad potential-field setting `{name}` = {value}")]
    BadFieldSetting {
        /// Which setting.
        name: &'static str,
        /// Its value.
        value: f64,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
