//! Bicubic Hermite interpolation: a C¹ interpolant from node values and node
//! derivatives.
//!
//! On a cell with fractions `t, s ∈ [0, 1]` the patch is, summed over the four
//! corners `a, b ∈ {0, 1}`,
//!
//! ```text
//! Σ_ab  v_ab·H₀ₐ(t)H₀ᵦ(s) + h_x·∂ₓv_ab·H₁ₐ(t)H₀ᵦ(s)
//!     + h_y·∂ᵧv_ab·H₀ₐ(t)H₁ᵦ(s) + h_x·h_y·∂ₓᵧv_ab·H₁ₐ(t)H₁ᵦ(s)
//! ```
//!
//! with the cubic Hermite basis `H₀₀ = 2t³ − 3t² + 1`, `H₀₁ = 3t² − 2t³`,
//! `H₁₀ = t³ − 2t² + t`, `H₁₁ = t³ − t²`. Along a cell edge the patch and its normal
//! derivative depend only on the data of that edge's two nodes, so the patches of
//! neighbouring cells meet with equal values and equal first derivatives: the
//! interpolant is C¹, and its
//! partial derivatives (returned with the value) are exact, not differenced.

use super::lattice::{Jet, Lattice};

/// A nodal quantity with the derivatives a bicubic Hermite patch needs, each stored
/// like the values (x-major).
#[derive(Clone, Copy)]
pub(crate) struct HermiteNodes<'a> {
    pub(crate) value: &'a [f64],
    pub(crate) dx: &'a [f64],
    pub(crate) dy: &'a [f64],
    pub(crate) dxy: &'a [f64],
}

/// The cubic Hermite basis at `t` (`[H₀₀, H₀₁, H₁₀, H₁₁]`) and its derivative in `t`.
fn basis(t: f64) -> ([f64; 4], [f64; 4]) {
    let (t2, t3) = (t * t, t * t * t);
    (
        [
            2.0 * t3 - 3.0 * t2 + 1.0,
            3.0 * t2 - 2.0 * t3,
            t3 - 2.0 * t2 + t,
            t3 - t2,
        ],
        [
            6.0 * t2 - 6.0 * t,
            6.0 * t - 6.0 * t2,
            3.0 * t2 - 4.0 * t + 1.0,
            3.0 * t2 - 2.0 * t,
        ],
    )
}

impl Lattice {
    /// The bicubic Hermite interpolant of `nodes` at `p` with its partial derivatives
    /// (the point clamped onto the workspace as for bilinear interpolation; the
    /// derivative across a clamped axis is zero).
    pub(crate) fn hermite(&self, nodes: HermiteNodes<'_>, p: [f64; 2]) -> Jet {
        let c = self.locate(p);
        let [hx, hy] = self.spacing();
        let (bx, dbx) = basis(c.t);
        let (by, dby) = basis(c.s);
        let (mut value, mut dt, mut ds) = (0.0, 0.0, 0.0);
        for a in 0..2 {
            for b in 0..2 {
                let k = self.index(c.i + a, c.j + b);
                // Each corner's four data with the basis products they multiply:
                // (x factor index, y factor index, datum).
                let terms = [
                    (a, b, nodes.value[k]),
                    (2 + a, b, hx * nodes.dx[k]),
                    (a, 2 + b, hy * nodes.dy[k]),
                    (2 + a, 2 + b, hx * hy * nodes.dxy[k]),
                ];
                for (fx, fy, d) in terms {
                    value += d * bx[fx] * by[fy];
                    dt += d * dbx[fx] * by[fy];
                    ds += d * bx[fx] * dby[fy];
                }
            }
        }
        let [[x0, x1], [y0, y1]] = self.bounds();
        Jet {
            value,
            dx: if (x0..=x1).contains(&p[0]) {
                dt / hx
            } else {
                0.0
            },
            dy: if (y0..=y1).contains(&p[1]) {
                ds / hy
            } else {
                0.0
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Bicubic Hermite reproduces any polynomial of degree ≤ 3 in each variable from
    /// its exact node data: check it on a random bicubic at points across cells.
    #[test]
    fn reproduces_bicubics_with_their_derivatives() {
        let l = Lattice::new([-1.0, 2.0], [0.5, 2.5], 7, 5).unwrap();
        let c: [[f64; 4]; 4] = [
            [0.3, -1.2, 0.7, 0.25],
            [1.1, 0.4, -0.6, 0.9],
            [-0.8, 0.2, 0.5, -0.35],
            [0.45, -0.15, 0.3, 0.6],
        ];
        // f = Σ c[m][n] x^m y^n and its derivatives.
        let eval = |x: f64, y: f64, dm: usize, dn: usize| {
            let mut sum = 0.0;
            for (m, row) in c.iter().enumerate() {
                for (n, &cmn) in row.iter().enumerate() {
                    if m < dm || n < dn {
                        continue;
                    }
                    let fall = |k: usize, d: usize| ((k - d + 1)..=k).product::<usize>() as f64;
                    sum += cmn
                        * fall(m, dm)
                        * fall(n, dn)
                        * x.powi((m - dm) as i32)
                        * y.powi((n - dn) as i32);
                }
            }
            sum
        };
        let sample = |dm: usize, dn: usize| -> Vec<f64> {
            (0..l.len())
                .map(|k| {
                    let [i, j] = l.node_of(k);
                    let [x, y] = l.node(i, j);
                    eval(x, y, dm, dn)
                })
                .collect()
        };
        let (v, dx, dy, dxy) = (sample(0, 0), sample(1, 0), sample(0, 1), sample(1, 1));
        let nodes = HermiteNodes {
            value: &v,
            dx: &dx,
            dy: &dy,
            dxy: &dxy,
        };
        for k in 0..97 {
            let p = [
                -1.0 + 3.0 * ((k as f64 * 0.618_034) % 1.0),
                0.5 + 2.0 * ((k as f64 * 0.414_214) % 1.0),
            ];
            let jet = l.hermite(nodes, p);
            assert!((jet.value - eval(p[0], p[1], 0, 0)).abs() < 1e-12, "{p:?}");
            assert!((jet.dx - eval(p[0], p[1], 1, 0)).abs() < 1e-11, "{p:?}");
            assert!((jet.dy - eval(p[0], p[1], 0, 1)).abs() < 1e-11, "{p:?}");
        }
    }
}
