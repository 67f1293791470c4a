//! Node gradients by finite differences.

use super::lattice::Lattice;

/// `(∂u/∂x, ∂u/∂y)` at every node: central differences at interior nodes, the
/// second-order one-sided formula `(∓3u₀ ± 4u₁ ∓ u₂)/(2h)` on the border, so that the
/// gradient of any quadratic is exact everywhere.
pub(crate) fn node_gradients(l: &Lattice, u: &[f64]) -> [Vec<f64>; 2] {
    [node_derivative(l, u, 0), node_derivative(l, u, 1)]
}

/// The derivative along `axis` (0: x, 1: y) at every node, by the differences of
/// [`node_gradients`].
pub(crate) fn node_derivative(l: &Lattice, u: &[f64], axis: usize) -> Vec<f64> {
    let (nx, ny) = (l.nx(), l.ny());
    let h = l.spacing()[axis];
    let mut d = vec![0.0; u.len()];
    for i in 0..nx {
        for j in 0..ny {
            let k = l.index(i, j);
            d[k] = match axis {
                0 => derivative(u, k, ny, i, nx, h),
                _ => derivative(u, k, 1, j, ny, h),
            };
        }
    }
    d
}

/// Derivative along an axis at node `k`, position `pos` of `n` along it, neighbours
/// `stride` apart, spacing `h` (`n ≥ 3`).
fn derivative(u: &[f64], k: usize, stride: usize, pos: usize, n: usize, h: f64) -> f64 {
    if pos == 0 {
        (-3.0 * u[k] + 4.0 * u[k + stride] - u[k + 2 * stride]) / (2.0 * h)
    } else if pos == n - 1 {
        (3.0 * u[k] - 4.0 * u[k - stride] + u[k - 2 * stride]) / (2.0 * h)
    } else {
        (u[k + stride] - u[k - stride]) / (2.0 * h)
    }
}
