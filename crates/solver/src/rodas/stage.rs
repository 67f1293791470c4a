//! The matrix `W = M/(γh) − J` of Rodas4's stage equations, dense or sparse,
//! and the choice between the two.

use super::dense::DenseStage;
use super::sparse::SparseStage;
use crate::system::Mass;
use crate::{Error, Stats, System};

/// From this many states on, Rodas4 factorises in the system's sparsity
/// pattern when the system gives one
/// ([`System::jacobian_pattern`]) and has no mass matrix. Below it a dense LU
/// is as fast and the pattern is not worth its bookkeeping.
pub const SPARSE_FROM_STATES: usize = 64;

/// The most states Rodas4 takes with dense matrices: the Jacobian and its LU
/// factors are then 1.6 GB. A system beyond it without a sparse path is
/// refused before the integration starts ([`Error::DenseTooLarge`]).
pub const MAX_DENSE_STATES: usize = 10_000;

#[derive(Debug)]
pub(crate) enum StageMatrix {
    Dense(DenseStage),
    Sparse(Box<SparseStage>),
}

impl StageMatrix {
    /// Sparse when the system allows and is large enough, dense otherwise.
    ///
    /// # Errors
    /// [`Error::DenseTooLarge`] for a dense system over [`MAX_DENSE_STATES`];
    /// a bad pattern entry; no memory for the sparse analysis.
    pub(crate) fn for_system<S: System + ?Sized>(sys: &S) -> Result<Self, Error> {
        let n = sys.dim();
        let pattern = match sys.mass() == Mass::Identity && n >= SPARSE_FROM_STATES {
            true => sys.jacobian_pattern(),
            false => None,
        };
        match pattern {
            Some(entries) => Ok(Self::Sparse(Box::new(SparseStage::new(n, &entries)?))),
            None if n > MAX_DENSE_STATES => Err(Error::DenseTooLarge {
                states: n,
                bytes: n.saturating_mul(n).saturating_mul(16),
            }),
            None => Ok(Self::Dense(DenseStage::new(n))),
        }
    }

    /// `J` (and `M`) at `(t, x)`, where `f(t, x) = f0`; `u` and `fu` are
    /// scratch. Returns whether every entry is finite.
    pub(crate) fn refresh<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        t: f64,
        x: &[f64],
        vectors: [&mut [f64]; 3],
    ) -> bool {
        stats.jacobian_evals += 1;
        match self {
            Self::Dense(d) => d.refresh(sys, stats, t, x, vectors),
            Self::Sparse(s) => s.refresh(sys, stats, t, x, vectors),
        }
    }

    /// Factorises `W = M·diag − J` for the stage solves; `false` when it is
    /// singular.
    ///
    /// # Errors
    /// No memory for sparse factors.
    pub(crate) fn factor(&mut self, diag: f64) -> Result<bool, Error> {
        match self {
            Self::Dense(d) => Ok(d.factor(diag)),
            Self::Sparse(s) => s.factor(diag),
        }
    }

    /// The entries of the last factorisation's `L` and `U`.
    pub(crate) fn factor_entries(&self) -> usize {
        match self {
            Self::Dense(d) => d.factor_entries(),
            Self::Sparse(s) => s.factor_entries(),
        }
    }

    /// Solves `W·y = b` in place with the last factorisation.
    pub(crate) fn solve(&mut self, b: &mut [f64]) {
        match self {
            Self::Dense(d) => d.solve(b),
            Self::Sparse(s) => s.solve(b),
        }
    }

    /// `out = M·v`.
    pub(crate) fn apply_mass(&self, v: &[f64], out: &mut [f64]) {
        match self {
            Self::Dense(d) => d.apply_mass(v, out),
            Self::Sparse(_) => out.copy_from_slice(v),
        }
    }
}
