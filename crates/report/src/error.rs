//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong while writing a report.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading a folder or file failed.
    #[error("cannot read `{}`: {source}", path.display())]
    Read {
        /// The folder or file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// Writing a file, or creating a folder, failed.
    #[error("cannot write `{}`: {source}", path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// Drawing a figure or an animation failed (its file could not be created or
    /// encoded, or the embedded font could not be read).
    #[error("cannot draw `{}`: {message}", path.display())]
    Draw {
        /// The figure's file.
        path: PathBuf,
        /// What the plotting library said.
        message: String,
    },
    /// The run's scenario or formation could not be rebuilt (its topology, its
    /// linearisation).
    #[error(transparent)]
    Formation(#[from] formation::Error),
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
