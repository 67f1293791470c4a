//! The [`System`] trait: what a model must tell an integrator.

use nalgebra::DMatrix;

use crate::Stats;

/// Shape of the mass matrix `M` in `M · x' = f(t, x)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Mass {
    /// `M = I`: an ordinary ODE `x' = f(t, x)`.
    #[default]
    Identity,
    /// `M` never changes; [`System::mass_matrix`] is called once per integration.
    Constant,
    /// `M` depends on `t` and/or `x`; [`System::mass_matrix`] is called at the
    /// start of every step and held fixed over that step. That costs accuracy:
    /// the result is only first-order in the variation of `M` over a step, an
    /// error the step-size control does not see, so bound the step with
    /// [`Options::max_step`](crate::Options), or rewrite `M(x) x' = f(x)` as
    /// `x' = z, 0 = M(x) z − f(x)` (a constant mass matrix) for full order.
    StateDependent,
}

/// A system `M(t, x) · x' = f(t, x)` of dimension [`dim`](System::dim).
///
/// Only [`dim`](System::dim) and [`rhs`](System::rhs) are required. A singular
/// `M` turns the system into a DAE; the integrators handle index-1 DAEs
/// (algebraic equations that can be solved for the algebraic variables), given
/// consistent initial values.
pub trait System {
    /// Number of states.
    fn dim(&self) -> usize;

    /// Right-hand side: write `f(t, x)` into `dx` (both of length `dim()`).
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]);

    /// Analytic Jacobian `∂f/∂x` written into `jac` (`dim × dim`, entries
    /// preset to zero). Return `false` (the default) to have the stiff solver
    /// use finite differences instead.
    fn jacobian(&self, t: f64, x: &[f64], jac: &mut DMatrix<f64>) -> bool {
        let _ = (t, x, jac);
        false
    }

    /// Where `∂f/∂x` can be non-zero: its `(row, column)` entries, in the order
    /// [`sparse_jacobian`](System::sparse_jacobian) writes their values, or
    /// `None` (the default) when the system does not know. Asked once per
    /// integration. With it, Rodas4 keeps its matrices in this pattern and
    /// factorises them by a sparse LU from
    /// [`SPARSE_FROM_STATES`](crate::SPARSE_FROM_STATES) states on (an ordinary
    /// ODE only: a system with a mass matrix stays dense).
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        None
    }

    /// The values of `∂f/∂x` at the entries of
    /// [`jacobian_pattern`](System::jacobian_pattern), in its order, into
    /// `values`. Return `false` (the default) to have Rodas4 form them by
    /// finite differences, one right-hand side per state.
    fn sparse_jacobian(&self, t: f64, x: &[f64], values: &mut [f64]) -> bool {
        let _ = (t, x, values);
        false
    }

    /// Analytic time derivative `∂f/∂t` written into `dfdt` (length `dim()`,
    /// preset to zero; all zero for an autonomous system). Return `false` (the
    /// default) to have Rosenbrock methods use a forward difference instead, one
    /// more right-hand side every step.
    fn time_derivative(&self, t: f64, x: &[f64], dfdt: &mut [f64]) -> bool {
        let _ = (t, x, dfdt);
        false
    }

    /// Run `half(0)` and `half(1)`, which touch disjoint data, and return
    /// when both are done. The explicit integrators hand their vector work
    /// over large states (tens of thousands) to this in two halves. A system
    /// that owns a second thread can run the halves at the same time, each
    /// half on the same thread every time (so that its data stay in that
    /// core's cache); the default runs them one after the other. Either way
    /// the results are the same, bit for bit. A half left unrun is run by
    /// the integrator afterwards.
    fn in_halves(&self, half: &(dyn Fn(usize) + Sync)) {
        half(0);
        half(1);
    }

    /// Which kind of mass matrix the system has; [`Mass::Identity`] by default.
    fn mass(&self) -> Mass {
        Mass::Identity
    }

    /// Write `M(t, x)` into `m` (`dim × dim`, entries preset to zero). Called
    /// only when [`mass`](System::mass) is not [`Mass::Identity`].
    fn mass_matrix(&self, t: f64, x: &[f64], m: &mut DMatrix<f64>) {
        let _ = (t, x, m);
    }
}

/// Evaluate the right-hand side and count it.
pub(crate) fn eval_rhs<S: System + ?Sized>(
    sys: &S,
    stats: &mut Stats,
    t: f64,
    x: &[f64],
    dx: &mut [f64],
) {
    stats.rhs_evals += 1;
    sys.rhs(t, x, dx);
}

pub(crate) fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}
