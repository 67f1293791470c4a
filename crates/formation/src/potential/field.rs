//! A solved potential with its gradient, interpolated anywhere in the workspace.

use super::gradient::node_gradients;
use super::grid::Grid;
use super::lattice::{Jet, Lattice};

/// A potential on its grid, the node gradients (central differences), and bilinear
/// interpolation of both at any point (points outside the workspace are clamped onto
/// it).
///
/// Immutable and `Send + Sync`: build it once and share it behind an
/// [`Arc`](std::sync::Arc) between robots, force laws and threads.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    lattice: Lattice,
    u: Vec<f64>,
    grad: [Vec<f64>; 2],
    fixed: Vec<bool>,
    /// The lowest Dirichlet value (the goal's), `+∞` without Dirichlet nodes.
    goal_value: f64,
    /// Gradient magnitudes at or below this are round-off: a few ulps of the value
    /// range per grid spacing.
    stall_gradient: f64,
}

impl Field {
    /// The field of a grid's current values (normally after [`Grid::solve`]).
    pub fn new(grid: &Grid) -> Self {
        let lattice = *grid.lattice();
        let u = grid.values().to_vec();
        let fixed = grid.fixed_mask().to_vec();
        let goal_value = u
            .iter()
            .zip(&fixed)
            .filter(|(_, f)| **f)
            .map(|(v, _)| *v)
            .fold(f64::INFINITY, f64::min);
        let (lo, hi) = u
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(*v), hi.max(*v))
            });
        let [hx, hy] = lattice.spacing();
        Self {
            grad: node_gradients(&lattice, &u),
            lattice,
            u,
            fixed,
            goal_value,
            stall_gradient: 64.0 * f64::EPSILON * (hi - lo).max(f64::MIN_POSITIVE) / hx.min(hy),
        }
    }

    /// The node geometry.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }
    /// Node values, x-major.
    pub fn values(&self) -> &[f64] {
        &self.u
    }
    /// Whether node `(i, j)` is a Dirichlet node.
    ///
    /// # Panics
    /// When the node is outside the grid.
    pub fn is_fixed(&self, i: usize, j: usize) -> bool {
        self.fixed[self.lattice.index(i, j)]
    }
    /// The lowest Dirichlet value: the goal's on a navigation field.
    pub fn goal_value(&self) -> f64 {
        self.goal_value
    }
    /// The finite-difference gradient at node `(i, j)`.
    ///
    /// # Panics
    /// When the node is outside the grid.
    pub fn node_gradient(&self, i: usize, j: usize) -> [f64; 2] {
        let k = self.lattice.index(i, j);
        [self.grad[0][k], self.grad[1][k]]
    }

    /// The bilinearly interpolated potential at `p`.
    pub fn value(&self, p: [f64; 2]) -> f64 {
        self.value_jet(p).value
    }
    /// The interpolated potential with the partial derivatives of the interpolant
    /// (piecewise: those of the cell holding `p`; across a clamped axis, zero).
    pub fn value_jet(&self, p: [f64; 2]) -> Jet {
        self.lattice.interpolate(&self.u, p)
    }
    /// The bilinearly interpolated node gradient at `p`.
    pub fn gradient(&self, p: [f64; 2]) -> [f64; 2] {
        let [gx, gy] = self.gradient_jets(p);
        [gx.value, gy.value]
    }
    /// Each interpolated gradient component with its partial derivatives (piecewise,
    /// as for [`Field::value_jet`]).
    pub fn gradient_jets(&self, p: [f64; 2]) -> [Jet; 2] {
        [
            self.lattice.interpolate(&self.grad[0], p),
            self.lattice.interpolate(&self.grad[1], p),
        ]
    }

    /// The gradient magnitude below which a direction is round-off noise.
    pub(crate) fn stall_gradient(&self) -> f64 {
        self.stall_gradient
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync<T: Send + Sync>() {}

    #[test]
    fn field_is_shareable() {
        assert_send_sync::<Field>();
    }
}
