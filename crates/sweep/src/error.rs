//! The one error type of the crate.

use std::path::PathBuf;

/// Everything that can go wrong while reading a sweep, running it or merging
/// its shards.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    // ----- the spec file ---------------------------------------------------------------
    /// A spec file that is not valid RON or does not fit the format.
    #[error("{line}:{column}: {message}")]
    Ron {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the RON reader said.
        message: String,
    },
    /// A name path that is malformed or names nothing in the base scenario.
    #[error("name path `{path}`: {message}")]
    BadPath {
        /// The path as written.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A value that the scenario field at a path cannot take.
    #[error("name path `{path}` cannot take the value {value}: {message}")]
    BadValue {
        /// The path as written.
        path: String,
        /// The value, as RON text.
        value: String,
        /// What the scenario format said.
        message: String,
    },
    /// An axis whose values cannot be generated (no points, a log range through 0).
    #[error("axis `{path}`: {message}")]
    BadAxis {
        /// The axis's path.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// More points than a sweep may have.
    #[error("the axes make {points} points, more than the {max} a sweep may have")]
    TooManyPoints {
        /// Points the axes make (saturated).
        points: usize,
        /// The limit.
        max: usize,
    },
    /// A `--shard` that is not `K/N` with K < N.
    #[error("shard `{text}`: {message}")]
    BadShard {
        /// The shard as written.
        text: String,
        /// What is wrong.
        message: String,
    },
    // ----- folders and files -----------------------------------------------------------
    /// Reading a file or folder failed.
    #[error("cannot read `{}`: {message}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What the system said.
        message: String,
    },
    /// Writing a file or creating a folder failed.
    #[error("cannot write `{}`: {message}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What the system said.
        message: String,
    },
    /// A results table that cannot be read back.
    #[error("{}:{line}: {message}", path.display())]
    Table {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A folder that holds the results of another sweep, or something else.
    #[error("`{}` {message}", dir.display())]
    Folder {
        /// The folder.
        dir: PathBuf,
        /// Why it cannot be used.
        message: String,
    },
    /// Shards to merge that do not make up one whole sweep.
    #[error("{message}")]
    Merge {
        /// What does not fit.
        message: String,
    },
    /// A heat map that the results cannot give.
    #[error("{message}")]
    Plot {
        /// Why.
        message: String,
    },
    /// Writing the Parquet file failed.
    #[error("cannot write `{}` as Parquet: {message}", path.display())]
    Parquet {
        /// The file.
        path: PathBuf,
        /// What the parquet crate said.
        message: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
