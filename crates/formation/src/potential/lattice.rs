//! Node geometry of a rectangular workspace: coordinates, indexing, cell lookup and
//! bilinear interpolation.

use crate::check::{finite_setting, positive_setting};
use crate::{Error, Result};

/// The most nodes a grid may have: 10⁸ values take 0.8 GB per field, and a
/// solver keeps a few; far larger grids would exhaust the machine, not solve.
pub const MAX_NODES: usize = 100_000_000;

/// The nodes of a rectangular workspace `[x0, x1] × [y0, y1]`: `nx × ny` equally spaced
/// nodes per axis, node `(i, j)` at `(x0 + i·h_x, y0 + j·h_y)` with
/// `h_x = (x1 − x0)/(nx − 1)`, `h_y = (y1 − y0)/(ny − 1)`.
///
/// Values on the nodes are stored x-major: node `(i, j)` at index `i·ny + j`
/// (the layout of a numpy array `u[i, j]` built with `indexing="ij"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    hx: f64,
    hy: f64,
    nx: usize,
    ny: usize,
}

/// Where a point falls: the cell's lower-left node and the point's fractional position
/// inside the cell, after clamping the point to the workspace.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cell {
    /// Lower-left node, `i ≤ nx − 2`, `j ≤ ny − 2`.
    pub(crate) i: usize,
    pub(crate) j: usize,
    /// Fractions in `[0, 1]` along x and y.
    pub(crate) t: f64,
    pub(crate) s: f64,
}

/// A value and its two partial derivatives at a point.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Jet {
    /// The value.
    pub value: f64,
    /// ∂/∂x.
    pub dx: f64,
    /// ∂/∂y.
    pub dy: f64,
}

impl Lattice {
    /// Nodes on `[x[0], x[1]] × [y[0], y[1]]`, `nx × ny` of them.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] when a bound is not finite, a range is empty
    /// (`x[1] ≤ x[0]`), there are fewer than 3 nodes on an axis (a grid needs an
    /// interior node to hold a free value), or more than [`MAX_NODES`] in all.
    pub fn new(x: [f64; 2], y: [f64; 2], nx: usize, ny: usize) -> Result<Self> {
        // Named as a scenario writes them: `nodes: (nx, ny)`,
        // `workspace: ((x0, x1), (y0, y1))`.
        for (name, n) in [
            ("nodes.0 (nodes along x)", nx),
            ("nodes.1 (nodes along y)", ny),
        ] {
            if n < 3 {
                return Err(Error::BadFieldSetting {
                    name,
                    value: n as f64,
                });
            }
        }
        if nx.checked_mul(ny).is_none_or(|n| n > MAX_NODES) {
            return Err(Error::BadFieldSetting {
                name: "nodes (nx · ny, at most 10⁸)",
                value: nx as f64 * ny as f64,
            });
        }
        let bounds = [
            ("workspace.0.0 (x from)", x[0]),
            ("workspace.0.1 (x to)", x[1]),
            ("workspace.1.0 (y from)", y[0]),
            ("workspace.1.1 (y to)", y[1]),
        ];
        for (name, v) in bounds {
            finite_setting(name, v)?;
        }
        positive_setting("workspace width", x[1] - x[0])?;
        positive_setting("workspace height", y[1] - y[0])?;
        Ok(Self {
            x0: x[0],
            y0: y[0],
            x1: x[1],
            y1: y[1],
            hx: (x[1] - x[0]) / (nx - 1) as f64,
            hy: (y[1] - y[0]) / (ny - 1) as f64,
            nx,
            ny,
        })
    }

    /// Nodes along x.
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Nodes along y.
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Total number of nodes.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }
    /// Always false: a lattice has at least 3 × 3 nodes.
    pub fn is_empty(&self) -> bool {
        false
    }
    /// Node spacing `[h_x, h_y]`.
    pub fn spacing(&self) -> [f64; 2] {
        [self.hx, self.hy]
    }
    /// The workspace `[[x0, x1], [y0, y1]]`.
    pub fn bounds(&self) -> [[f64; 2]; 2] {
        [[self.x0, self.x1], [self.y0, self.y1]]
    }
    /// Storage index of node `(i, j)`: `i·ny + j`.
    ///
    /// # Panics
    /// When the node is outside the lattice.
    pub fn index(&self, i: usize, j: usize) -> usize {
        assert!(
            i < self.nx && j < self.ny,
            "node ({i}, {j}) outside the {}×{} lattice",
            self.nx,
            self.ny
        );
        i * self.ny + j
    }
    /// Node `(i, j)` of storage index `k`.
    pub fn node_of(&self, k: usize) -> [usize; 2] {
        [k / self.ny, k % self.ny]
    }
    /// Position of node `(i, j)`.
    pub fn node(&self, i: usize, j: usize) -> [f64; 2] {
        [self.x0 + i as f64 * self.hx, self.y0 + j as f64 * self.hy]
    }
    /// Whether a node lies on the workspace border.
    pub fn on_border(&self, i: usize, j: usize) -> bool {
        i == 0 || j == 0 || i == self.nx - 1 || j == self.ny - 1
    }
    /// Whether the point lies in the closed workspace.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (self.x0..=self.x1).contains(&p[0]) && (self.y0..=self.y1).contains(&p[1])
    }
    /// The node nearest to `p`, or `None` when `p` is outside the workspace or not
    /// finite.
    pub fn nearest(&self, p: [f64; 2]) -> Option<[usize; 2]> {
        if !self.contains(p) {
            return None;
        }
        let i = ((p[0] - self.x0) / self.hx).round() as usize;
        let j = ((p[1] - self.y0) / self.hy).round() as usize;
        Some([i.min(self.nx - 1), j.min(self.ny - 1)])
    }

    /// The cell holding `p` (clamped to the workspace; NaN coordinates go to the lower
    /// edge). Points on a cell edge belong to the cell above/right of it, except on the
    /// upper workspace edge.
    pub(crate) fn locate(&self, p: [f64; 2]) -> Cell {
        let (i, t) = locate_axis(p[0], self.x0, self.hx, self.nx);
        let (j, s) = locate_axis(p[1], self.y0, self.hy, self.ny);
        Cell { i, j, t, s }
    }

    /// Bilinear interpolation of node values `v` at `p` with the interpolant's partial
    /// derivatives (piecewise: those of the cell holding `p`; zero across a clamped
    /// axis outside the workspace).
    pub(crate) fn interpolate(&self, v: &[f64], p: [f64; 2]) -> Jet {
        let c = self.locate(p);
        let k = self.index(c.i, c.j);
        let (v00, v01, v10, v11) = (v[k], v[k + 1], v[k + self.ny], v[k + self.ny + 1]);
        let (t, s) = (c.t, c.s);
        let along_x0 = v00 + t * (v10 - v00);
        let along_x1 = v01 + t * (v11 - v01);
        let inside_x = (self.x0..=self.x1).contains(&p[0]);
        let inside_y = (self.y0..=self.y1).contains(&p[1]);
        Jet {
            value: along_x0 + s * (along_x1 - along_x0),
            dx: if inside_x {
                ((1.0 - s) * (v10 - v00) + s * (v11 - v01)) / self.hx
            } else {
                0.0
            },
            dy: if inside_y {
                (along_x1 - along_x0) / self.hy
            } else {
                0.0
            },
        }
    }
}

/// Cell index and fraction along one axis of `n` nodes from `origin` with spacing `h`.
fn locate_axis(x: f64, origin: f64, h: f64, n: usize) -> (usize, f64) {
    let last = (n - 2) as f64;
    // `max` first so that NaN maps to 0; then clamp to the last cell.
    let q = ((x - origin) / h).max(0.0).min((n - 1) as f64);
    let cell = q.floor().min(last);
    (cell as usize, q - cell)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_degenerate_workspaces() {
        assert!(Lattice::new([0.0, 1.0], [0.0, 1.0], 2, 5).is_err());
        assert!(Lattice::new([0.0, 1.0], [0.0, 1.0], 5, 0).is_err());
        assert!(Lattice::new([1.0, 1.0], [0.0, 1.0], 5, 5).is_err());
        assert!(Lattice::new([0.0, f64::NAN], [0.0, 1.0], 5, 5).is_err());
        assert!(Lattice::new([0.0, 1.0], [0.0, f64::INFINITY], 5, 5).is_err());
        // Grids too large to hold, and node counts whose product overflows.
        assert!(Lattice::new([0.0, 1.0], [0.0, 1.0], 10_000, 10_000).is_ok());
        assert!(Lattice::new([0.0, 1.0], [0.0, 1.0], 10_000, 10_001).is_err());
        assert!(Lattice::new([0.0, 1.0], [0.0, 1.0], usize::MAX, 3).is_err());
    }

    #[test]
    fn errors_name_the_settings_as_a_scenario_writes_them() {
        let message = |r: Result<Lattice>| r.unwrap_err().to_string();
        let few = message(Lattice::new([0.0, 1.0], [0.0, 1.0], 5, 2));
        assert_eq!(
            few,
            "bad potential-field setting `nodes.1 (nodes along y)` = 2"
        );
        let open = message(Lattice::new([0.0, f64::NAN], [0.0, 1.0], 5, 5));
        assert!(open.contains("`workspace.0.1 (x to)` = NaN"), "{open}");
    }

    #[test]
    fn nodes_and_cells() {
        let l = Lattice::new([0.0, 10.0], [-1.0, 1.0], 11, 5).unwrap();
        let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() + (a[1] - b[1]).abs() < 1e-15;
        assert!(close(l.spacing(), [1.0, 0.5]));
        assert!(close(l.node(3, 4), [3.0, 1.0]));
        assert_eq!(l.node_of(l.index(7, 2)), [7, 2]);
        assert_eq!(l.nearest([2.6, 0.2]), Some([3, 2]));
        assert_eq!(l.nearest([10.1, 0.0]), None);
        let c = l.locate([10.0, 1.0]);
        assert_eq!((c.i, c.j), (9, 3));
        assert!((c.t - 1.0).abs() < 1e-15 && (c.s - 1.0).abs() < 1e-15);
        let c = l.locate([f64::NAN, -7.0]);
        assert_eq!((c.i, c.j), (0, 0));
        assert!(c.t.abs() < 1e-15 && c.s.abs() < 1e-15);
    }
}
