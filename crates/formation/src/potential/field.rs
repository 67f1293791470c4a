//! A solved potential with its gradient, interpolated anywhere in the workspace.

use serde::{Deserialize, Serialize};

use super::gradient::{node_derivative, node_gradients};
use super::grid::Grid;
use super::hermite::HermiteNodes;
use super::lattice::{Jet, Lattice};

/// How a [`Field`] fills the space between its nodes. Both interpolate the potential
/// and, separately, each component of the node gradient (the force laws use the
/// latter), and both clamp a point outside the workspace onto its nearest point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Interpolation {
    /// Bilinear in each cell: continuous, but its derivatives jump at every cell
    /// edge, so a force built on the interpolated gradient has a kink there (each
    /// one costs an adaptive integrator a few rejected steps).
    #[default]
    Bilinear,
    /// Bicubic Hermite: each quantity from its node values, its node derivatives
    /// and its cross derivative, all by the central differences of
    /// [`Field::node_gradient`]. C¹: values and first derivatives are continuous
    /// across cell edges, so the force's Jacobian is continuous too.
    Hermite,
}

/// A potential on its grid, the node gradients (central differences), and their
/// interpolation ([`Interpolation`]) at any point.
///
/// Outside the workspace every value is that of the nearest point of the
/// workspace (the point is clamped onto the rectangle): continuous across the
/// border, constant along its outward normal, and with a zero partial derivative
/// along a clamped axis.
///
/// Immutable and `Send + Sync`: build it once and share it behind an
/// [`Arc`](std::sync::Arc) between robots, force laws and threads.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    lattice: Lattice,
    u: Vec<f64>,
    grad: [Vec<f64>; 2],
    /// For [`Interpolation::Hermite`], each gradient component's node derivatives
    /// `[∂ₓg, ∂ᵧg, ∂ₓ∂ᵧg]`; empty for bilinear. The potential's cross derivative
    /// is `∂ᵧ` of the x component, `second[0][1]`.
    second: Vec<[Vec<f64>; 3]>,
    fixed: Vec<bool>,
    /// The lowest Dirichlet value (the goal's), `+∞` without Dirichlet nodes.
    goal_value: f64,
    /// Gradient magnitudes at or below this are round-off: a few ulps of the value
    /// range per grid spacing.
    stall_gradient: f64,
}

impl Field {
    /// The bilinear field of a grid's current values (normally after
    /// [`Grid::solve`]).
    pub fn new(grid: &Grid) -> Self {
        Self::with_interpolation(grid, Interpolation::Bilinear)
    }

    /// The field of a grid's current values, interpolated as asked.
    pub fn with_interpolation(grid: &Grid, interpolation: Interpolation) -> Self {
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
        let grad = node_gradients(&lattice, &u);
        let second = match interpolation {
            Interpolation::Bilinear => Vec::new(),
            Interpolation::Hermite => grad
                .iter()
                .map(|g| {
                    let [gx, gy] = node_gradients(&lattice, g);
                    let gxy = node_derivative(&lattice, &gx, 1);
                    [gx, gy, gxy]
                })
                .collect(),
        };
        Self {
            grad,
            second,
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

    /// How the field interpolates.
    pub fn interpolation(&self) -> Interpolation {
        if self.second.is_empty() {
            Interpolation::Bilinear
        } else {
            Interpolation::Hermite
        }
    }

    /// The interpolated potential at `p`.
    pub fn value(&self, p: [f64; 2]) -> f64 {
        self.value_jet(p).value
    }
    /// The interpolated potential with the exact partial derivatives of the
    /// interpolant (bilinear: those of the cell holding `p`; across a clamped axis,
    /// zero).
    pub fn value_jet(&self, p: [f64; 2]) -> Jet {
        match self.second.first() {
            None => self.lattice.interpolate(&self.u, p),
            Some([_, gx_y, _]) => {
                let nodes = HermiteNodes {
                    value: &self.u,
                    dx: &self.grad[0],
                    dy: &self.grad[1],
                    dxy: gx_y,
                };
                self.lattice.hermite(nodes, p)
            }
        }
    }
    /// The interpolated node gradient at `p`.
    pub fn gradient(&self, p: [f64; 2]) -> [f64; 2] {
        let [gx, gy] = self.gradient_jets(p);
        [gx.value, gy.value]
    }
    /// Each interpolated gradient component with its partial derivatives (as for
    /// [`Field::value_jet`]).
    pub fn gradient_jets(&self, p: [f64; 2]) -> [Jet; 2] {
        [0, 1].map(|c| match self.second.get(c) {
            None => self.lattice.interpolate(&self.grad[c], p),
            Some([dx, dy, dxy]) => {
                let nodes = HermiteNodes {
                    value: &self.grad[c],
                    dx,
                    dy,
                    dxy,
                };
                self.lattice.hermite(nodes, p)
            }
        })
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
