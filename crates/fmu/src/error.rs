//! What can go wrong while exporting an FMU.

use std::path::PathBuf;

/// Everything [`crate::export`] can fail with.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The model's equations cannot be generated as code (implicit equations,
    /// a Jacobian that cannot be formed).
    #[error(transparent)]
    Model(#[from] bondgraph::Error),
    /// An expression could not be written as C.
    #[error(transparent)]
    Code(#[from] bondgraph::symbolic::Error),
    /// Two variables of the FMU would have one name.
    #[error("two variables of the FMU are named `{name}`; FMI needs unique names")]
    DuplicateName {
        /// The name.
        name: String,
    },
    /// The C compiler could not be started.
    #[error("no C compiler: `{compiler}` could not be run ({reason}); install one or set CC")]
    NoCompiler {
        /// The command tried.
        compiler: String,
        /// Why it did not start.
        reason: String,
    },
    /// The C compiler rejected the sources.
    #[error("`{compiler}` failed to build the FMU's library:\n{stderr}")]
    CompilerFailed {
        /// The command run.
        compiler: String,
        /// What it printed.
        stderr: String,
    },
    /// A file of the build could not be written or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
