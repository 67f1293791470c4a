//! Work counters.

/// What an integration cost. Counters accumulate over the life of an
/// [`Integrator`](crate::Integrator), restarts included.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts (error too large, non-finite values, singular matrix).
    pub rejected: usize,
    /// Evaluations of [`System::rhs`](crate::System::rhs), including those spent
    /// on finite-difference Jacobians and on the initial step heuristic.
    pub rhs_evals: usize,
    /// Jacobians formed, analytic or by finite differences.
    pub jacobian_evals: usize,
    /// LU factorisations of the iteration matrix.
    pub lu_decompositions: usize,
    /// The most entries the LU factors of the iteration matrix held (`n²` for
    /// dense factors): their memory, and a measure of the fill of a sparse
    /// factorisation against the matrix's own entries.
    pub lu_entries: usize,
}
