//! The discrete operators and the loops every solver shares: residuals and
//! Gauss–Seidel relaxation (lexicographic or red-black, with over-relaxation).
//!
//! Equation at a free node `k` of the fine grid (eq. 18 of the paper, unequal spacings
//! allowed):
//!
//! ```text
//! u_k − w_x·(u_west + u_east) − w_y·(u_south + u_north) = f_k,
//! w_x = h_y² / (2(h_x² + h_y²)),  w_y = h_x² / (2(h_x² + h_y²))   (both 1/4 when h_x = h_y)
//! ```
//!
//! with `f = 0` (Laplace). In this scaled form the residual `f − A·u` is the correction
//! one Gauss–Seidel update would make, |mean(neighbours) − u|. Multigrid's coarse levels
//! carry 9-point operators ([`super::galerkin`]) behind the same [`Operator`] trait, so
//! one implementation of each loop serves every level and solver.
//!
//! Free nodes are stored as runs of consecutive nodes along each row of constant `i`
//! (contiguous in memory), so the loops never test a mask.

/// Lattice dimensions and the free nodes as half-open runs `[j0, j1)` along each row.
/// Storage is x-major: `k = i·ny + j`.
#[derive(Debug, Clone)]
pub(crate) struct Mesh {
    pub(crate) nx: usize,
    pub(crate) ny: usize,
    /// Runs of row `i` are `spans[start[i]..start[i + 1]]`.
    start: Vec<usize>,
    spans: Vec<[usize; 2]>,
    free: usize,
}

impl Mesh {
    /// The nodes `(i, j)` with `free(i, j)` of an `nx × ny` lattice; border nodes must
    /// not be free.
    pub(crate) fn new(nx: usize, ny: usize, free: impl Fn(usize, usize) -> bool) -> Self {
        let mut start = Vec::with_capacity(nx + 1);
        let mut spans = Vec::new();
        let mut count = 0;
        for i in 0..nx {
            start.push(spans.len());
            let mut j = 0;
            while j < ny {
                if free(i, j) {
                    let j0 = j;
                    while j < ny && free(i, j) {
                        j += 1;
                    }
                    debug_assert!(i > 0 && i < nx - 1 && j0 > 0 && j < ny, "free border node");
                    spans.push([j0, j]);
                    count += j - j0;
                } else {
                    j += 1;
                }
            }
        }
        start.push(spans.len());
        Self {
            nx,
            ny,
            start,
            spans,
            free: count,
        }
    }
    /// Runs of row `i`.
    #[inline]
    pub(crate) fn row(&self, i: usize) -> &[[usize; 2]] {
        &self.spans[self.start[i]..self.start[i + 1]]
    }
    /// Number of free nodes.
    pub(crate) fn free(&self) -> usize {
        self.free
    }
    /// Number of nodes.
    pub(crate) fn len(&self) -> usize {
        self.nx * self.ny
    }
    /// The free nodes as a mask.
    pub(crate) fn free_mask(&self) -> Vec<bool> {
        let mut m = vec![false; self.len()];
        for i in 0..self.nx {
            for &[a, b] in self.row(i) {
                m[i * self.ny + a..i * self.ny + b].fill(true);
            }
        }
        m
    }
}

/// Offsets `(di, dj)` of a 9-point row, in the order of [`Operator::row`]:
/// index `3·(di + 1) + (dj + 1)`.
pub(crate) const NINE: [(isize, isize); 9] = [
    (-1, -1),
    (-1, 0),
    (-1, 1),
    (0, -1),
    (0, 0),
    (0, 1),
    (1, -1),
    (1, 0),
    (1, 1),
];

/// A symmetric positive definite operator on a mesh's free nodes, applied to vectors
/// whose entries at fixed nodes hold the Dirichlet data (fine level) or zero (coarse
/// corrections).
///
/// The loops hand an operator the three rows `i − 1`, `i`, `i + 1` of `u` around a
/// free node `(i, j)` (`1 ≤ j < ny − 1`), which keeps every access in bounds the
/// compiler can see.
pub(crate) trait Operator {
    /// The lattice and free nodes.
    fn mesh(&self) -> &Mesh;
    /// `(A·u)` at free node `(i, j)` from rows `i − 1`, `i`, `i + 1` of `u`.
    fn apply(&self, rows: [&[f64]; 3], i: usize, j: usize) -> f64;
    /// `1 / A_kk` of node `(i, j)`.
    fn inv_diag(&self, i: usize, j: usize) -> f64;
    /// Row `k` as 9-point coefficients (order of [`NINE`]; entries towards fixed nodes
    /// may be non-zero: they multiply Dirichlet data).
    fn row(&self, k: usize) -> &[f64; 9];
    /// The row of nodes away from fixed ones.
    fn regular_row(&self) -> &[f64; 9];
    /// Whether row `k` is the regular row.
    fn is_regular(&self, k: usize) -> bool;
}

/// The fine-grid 5-point operator of the module documentation.
#[derive(Debug, Clone)]
pub(crate) struct Laplace {
    mesh: Mesh,
    wx: f64,
    wy: f64,
    nine: [f64; 9],
}

impl Laplace {
    /// The operator on `mesh` with node spacings `h`.
    pub(crate) fn new(mesh: Mesh, h: [f64; 2]) -> Self {
        let (hx2, hy2) = (h[0] * h[0], h[1] * h[1]);
        let den = 2.0 * (hx2 + hy2);
        let (wx, wy) = (hy2 / den, hx2 / den);
        Self {
            mesh,
            wx,
            wy,
            nine: [0.0, -wx, 0.0, -wy, 1.0, -wy, 0.0, -wx, 0.0],
        }
    }
    /// Spectral radius of the Jacobi iteration of the model problem (the whole
    /// rectangle free): `2w_x·cos(π/(nx−1)) + 2w_y·cos(π/(ny−1))`.
    pub(crate) fn jacobi_radius(&self) -> f64 {
        use std::f64::consts::PI;
        2.0 * self.wx * (PI / (self.mesh.nx - 1) as f64).cos()
            + 2.0 * self.wy * (PI / (self.mesh.ny - 1) as f64).cos()
    }
}

impl Operator for Laplace {
    #[inline(always)]
    fn mesh(&self) -> &Mesh {
        &self.mesh
    }
    #[inline(always)]
    fn apply(&self, [prev, cur, next]: [&[f64]; 3], _: usize, j: usize) -> f64 {
        cur[j] - self.wx * (prev[j] + next[j]) - self.wy * (cur[j - 1] + cur[j + 1])
    }
    #[inline(always)]
    fn inv_diag(&self, _: usize, _: usize) -> f64 {
        1.0
    }
    fn row(&self, _: usize) -> &[f64; 9] {
        &self.nine
    }
    fn regular_row(&self) -> &[f64; 9] {
        &self.nine
    }
    fn is_regular(&self, _: usize) -> bool {
        true
    }
}

/// A right-hand side: zero on the fine level (Laplace), a stored array on coarse levels.
pub(crate) trait Rhs: Copy {
    /// `f_k`.
    fn at(self, k: usize) -> f64;
}

/// The zero right-hand side.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Zero;

impl Rhs for Zero {
    #[inline(always)]
    fn at(self, _: usize) -> f64 {
        0.0
    }
}

impl Rhs for &[f64] {
    #[inline(always)]
    fn at(self, k: usize) -> f64 {
        self[k]
    }
}

/// Rows `i − 1`, `i`, `i + 1` of `u` (`ny` nodes each).
#[inline(always)]
fn rows(u: &[f64], i: usize, ny: usize) -> [&[f64]; 3] {
    let around = &u[(i - 1) * ny..(i + 2) * ny];
    let (prev, rest) = around.split_at(ny);
    let (cur, next) = rest.split_at(ny);
    [prev, cur, next]
}

/// Calls `visit(k, r_k)` with the residual `r = f − A·u` of every free node `k` of
/// row `i`.
#[inline(always)]
fn row_residuals<A: Operator, R: Rhs>(
    a: &A,
    u: &[f64],
    f: R,
    i: usize,
    mut visit: impl FnMut(usize, f64),
) {
    let mesh = a.mesh();
    let ny = mesh.ny;
    let rows = rows(u, i, ny);
    for &[j0, j1] in mesh.row(i) {
        assert!(j0 >= 1 && j1 < ny, "free node on the border");
        for j in j0..j1 {
            visit(i * ny + j, f.at(i * ny + j) - a.apply(rows, i, j));
        }
    }
}

/// Largest |residual| over the free nodes of row `i`.
#[inline(always)]
fn row_max_residual<A: Operator, R: Rhs>(a: &A, u: &[f64], f: R, i: usize) -> f64 {
    let mut m = 0.0f64;
    row_residuals(a, u, f, i, |_, d| m = m.max(d.abs()));
    m
}

/// Largest |residual| over the free nodes (on the fine level: the largest scaled
/// residual |mean(neighbours) − u|).
pub(crate) fn max_residual<A: Operator, R: Rhs>(a: &A, u: &[f64], f: R) -> f64 {
    (1..a.mesh().nx - 1).fold(0.0, |m, i| m.max(row_max_residual(a, u, f, i)))
}

/// Writes the residual at every free node into `r` (other entries untouched).
pub(crate) fn residual_into<A: Operator, R: Rhs>(a: &A, u: &[f64], f: R, r: &mut [f64]) {
    for i in 1..a.mesh().nx - 1 {
        row_residuals(a, u, f, i, |k, d| r[k] = d);
    }
}

/// Gauss–Seidel-relaxes the free nodes of row `i` with `j ≡ parity (mod 2)`
/// (`STEP = 2`) or all of them (`STEP = 1`), over-relaxed by `omega`.
#[inline(always)]
fn relax_row<A: Operator, R: Rhs, const STEP: usize>(
    a: &A,
    u: &mut [f64],
    f: R,
    omega: f64,
    i: usize,
    parity: usize,
) {
    let mesh = a.mesh();
    let ny = mesh.ny;
    let (before, from_row) = u.split_at_mut(i * ny);
    let prev = &before[(i - 1) * ny..];
    let (cur, after) = from_row.split_at_mut(ny);
    let next = &after[..ny];
    for &[j0, j1] in mesh.row(i) {
        assert!(j0 >= 1 && j1 < ny, "free node on the border");
        let mut j = if STEP == 2 {
            j0 + ((j0 ^ parity) & 1)
        } else {
            j0
        };
        while j < j1 {
            let d = (f.at(i * ny + j) - a.apply([prev, cur, next], i, j)) * a.inv_diag(i, j);
            cur[j] += omega * d;
            j += STEP;
        }
    }
}

/// Largest |residual| of the rows `*done..=upto` (when `RESIDUAL`), advancing `*done`:
/// a sweep calls it for the rows it has finished, so that the residual after the sweep
/// comes without another pass over memory.
#[inline(always)]
fn finished_rows<A: Operator, R: Rhs, const RESIDUAL: bool>(
    a: &A,
    u: &[f64],
    f: R,
    done: &mut usize,
    upto: usize,
) -> f64 {
    let mut m = 0.0f64;
    if RESIDUAL {
        while *done <= upto {
            m = m.max(row_max_residual(a, u, f, *done));
            *done += 1;
        }
    }
    m
}

/// One lexicographic Gauss–Seidel sweep (rows in increasing `i`, nodes in increasing
/// `j`, the paper's order). Returns the largest |residual| after the sweep when
/// `RESIDUAL` (row `i − 1` is final once row `i` is relaxed), else 0.
pub(crate) fn sweep_lexicographic<A: Operator, R: Rhs, const RESIDUAL: bool>(
    a: &A,
    u: &mut [f64],
    f: R,
) -> f64 {
    let (last, mut done, mut m) = (a.mesh().nx - 2, 1, 0.0f64);
    for i in 1..=last {
        relax_row::<A, R, 1>(a, u, f, 1.0, i, 0);
        m = m.max(finished_rows::<A, R, RESIDUAL>(a, u, f, &mut done, i - 1));
    }
    m.max(finished_rows::<A, R, RESIDUAL>(a, u, f, &mut done, last))
}

/// One red-black sweep: every red node (`i + j` even), then every black node, each
/// over-relaxed by `omega`. The two half-sweeps run in one pass over memory: black row
/// `i − 1` is relaxed right after red row `i`, when all of its red neighbours are final
/// (for a 9-point operator, red rows are then relaxed in increasing `i`, black rows
/// too), which gives exactly the red-then-black result; row `i − 2` is then final.
/// Returns the largest |residual| after the sweep when `RESIDUAL`, else 0.
pub(crate) fn sweep_red_black<A: Operator, R: Rhs, const RESIDUAL: bool>(
    a: &A,
    u: &mut [f64],
    f: R,
    omega: f64,
) -> f64 {
    // Red nodes of row `i` have `j ≡ i`, black ones `j ≡ i + 1` (mod 2).
    let (last, mut done, mut m) = (a.mesh().nx - 2, 1, 0.0f64);
    for i in 1..=last {
        relax_row::<A, R, 2>(a, u, f, omega, i, i & 1);
        if i > 1 {
            relax_row::<A, R, 2>(a, u, f, omega, i - 1, i & 1);
            m = m.max(finished_rows::<A, R, RESIDUAL>(a, u, f, &mut done, i - 2));
        }
    }
    relax_row::<A, R, 2>(a, u, f, omega, last, (last + 1) & 1);
    m.max(finished_rows::<A, R, RESIDUAL>(a, u, f, &mut done, last))
}
