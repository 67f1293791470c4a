//! Galerkin coarse operators `A_c = Pᵀ·A·P` for multigrid: 9-point rows on the coarse
//! lattice, computed exactly from the fine operator and the Dirichlet masks.
//!
//! `P` is bilinear interpolation of the correction from the free coarse nodes onto the
//! free fine nodes (weights 1, ½, ¼; fixed nodes receive nothing). Built this way the
//! coarse operator sees every obstacle and goal through the fine rows, even one
//! smaller than a coarse cell, and a border that falls between coarse nodes (even grid
//! sizes) is represented exactly; a rediscretised 5-point coarse operator loses both,
//! and its cycles converge slowly or diverge on the bench problem.
//!
//! Away from fixed nodes every row is the same; those rows share one table entry and
//! are computed once per level.

use super::stencil::{Mesh, NINE, Operator};

/// One 9-point row and the inverse of its diagonal.
#[derive(Debug, Clone, Copy)]
struct Row {
    a: [f64; 9],
    inv_diag: f64,
}

/// A 9-point operator with rows from a table: entry 0 is the regular row.
#[derive(Debug, Clone)]
pub(crate) struct Galerkin {
    mesh: Mesh,
    /// Table entry of each node (0 for regular and fixed nodes).
    index: Vec<u32>,
    rows: Vec<Row>,
}

impl Operator for Galerkin {
    #[inline(always)]
    fn mesh(&self) -> &Mesh {
        &self.mesh
    }
    #[inline(always)]
    fn apply(&self, [p, c, n]: [&[f64]; 3], i: usize, j: usize) -> f64 {
        let a = &self.rows[self.index[i * self.mesh.ny + j] as usize].a;
        a[0] * p[j - 1]
            + a[1] * p[j]
            + a[2] * p[j + 1]
            + a[3] * c[j - 1]
            + a[4] * c[j]
            + a[5] * c[j + 1]
            + a[6] * n[j - 1]
            + a[7] * n[j]
            + a[8] * n[j + 1]
    }
    #[inline(always)]
    fn inv_diag(&self, i: usize, j: usize) -> f64 {
        self.rows[self.index[i * self.mesh.ny + j] as usize].inv_diag
    }
    fn row(&self, k: usize) -> &[f64; 9] {
        &self.rows[self.index[k] as usize].a
    }
    fn regular_row(&self) -> &[f64; 9] {
        &self.rows[0].a
    }
    fn is_regular(&self, k: usize) -> bool {
        self.index[k] == 0
    }
}

/// Interpolation weights along one axis: a fine offset `r` from a coarse node's fine
/// position reaches coarse offsets `r/2` (weight 1, `r` even) or `(r ± 1)/2`
/// (weight ½ each, `r` odd).
fn coarse_targets(r: isize) -> [(isize, f64); 2] {
    if r % 2 == 0 {
        [(r / 2, 1.0), (0, 0.0)]
    } else {
        [((r - 1) / 2, 0.5), ((r + 1) / 2, 0.5)]
    }
}

/// Weight of `P` from a coarse node to the fine node at offset `a ∈ {−1, 0, 1}`.
fn weight(a: isize) -> f64 {
    if a == 0 { 1.0 } else { 0.5 }
}

/// Row of `Pᵀ·A·P` at a coarse node whose fine node is `k` (fine row length `ny`).
/// `free(offset)` says whether the fine node at a storage offset from `k` is free,
/// `coarse_free(di, dj)` whether the coarse node at that offset is, and `fine_row(k)`
/// gives fine rows.
fn product_row<'a>(
    ny: usize,
    k: usize,
    free: impl Fn(usize) -> bool,
    coarse_free: impl Fn(isize, isize) -> bool,
    fine_row: impl Fn(usize) -> &'a [f64; 9],
) -> [f64; 9] {
    let ny = ny as isize;
    let mut out = [0.0; 9];
    for &(a, b) in &NINE {
        let kf = k.wrapping_add_signed(a * ny + b);
        if !free(kf) {
            continue;
        }
        let w = weight(a) * weight(b);
        for (&c, &(da, db)) in fine_row(kf).iter().zip(&NINE) {
            let l = kf.wrapping_add_signed(da * ny + db);
            if c == 0.0 || !free(l) {
                continue;
            }
            let (ri, rj) = (a + da, b + db);
            for (ci, wi) in coarse_targets(ri) {
                for (cj, wj) in coarse_targets(rj) {
                    if wi * wj > 0.0 && coarse_free(ci, cj) {
                        out[(3 * (ci + 1) + (cj + 1)) as usize] += w * c * wi * wj;
                    }
                }
            }
        }
    }
    out
}

/// Counts of "irregular" nodes (fixed, or with a non-regular row) over rectangles, by
/// a summed-area table.
struct Irregular {
    ny: usize,
    sums: Vec<u32>,
}

impl Irregular {
    fn new<A: Operator>(fine: &A, free: &[bool]) -> Self {
        let (nx, ny) = (fine.mesh().nx, fine.mesh().ny);
        let mut sums = vec![0u32; (nx + 1) * (ny + 1)];
        for i in 0..nx {
            for j in 0..ny {
                let k = i * ny + j;
                let bad = u32::from(!free[k] || !fine.is_regular(k));
                sums[(i + 1) * (ny + 1) + j + 1] =
                    bad + sums[i * (ny + 1) + j + 1] + sums[(i + 1) * (ny + 1) + j]
                        - sums[i * (ny + 1) + j];
            }
        }
        Self { ny, sums }
    }
    /// Whether the block of nodes `i0..i1 × j0..j1` holds no irregular node.
    fn clear(&self, i0: usize, i1: usize, j0: usize, j1: usize) -> bool {
        let w = self.ny + 1;
        self.sums[i1 * w + j1] + self.sums[i0 * w + j0]
            == self.sums[i0 * w + j1] + self.sums[i1 * w + j0]
    }
}

impl Galerkin {
    /// The coarse operator of `fine` (free nodes `free_f`) on the coarse `mesh` (coarse
    /// node `(I, J)` on fine node `(2I, 2J)`).
    pub(crate) fn new<A: Operator>(fine: &A, free_f: &[bool], mesh: Mesh) -> Self {
        let (fnx, fny) = (fine.mesh().nx, fine.mesh().ny);
        let (nx, ny) = (mesh.nx, mesh.ny);
        let free_c = mesh.free_mask();
        let irregular = Irregular::new(fine, free_f);
        // The regular row: every node free, every fine row regular (the node index is
        // only used for offsets then).
        let regular_fine = fine.regular_row();
        let regular = product_row(fny, 0, |_| true, |_, _| true, |_| regular_fine);
        let mut rows = vec![row(regular)];
        let mut index = vec![0u32; nx * ny];
        for ci in 1..nx - 1 {
            for &[j0, j1] in mesh.row(ci) {
                for cj in j0..j1 {
                    let (fi, fj) = (2 * ci, 2 * cj);
                    let coarse_clear = NINE.iter().all(|&(a, b)| {
                        free_c[(ci as isize + a) as usize * ny + (cj as isize + b) as usize]
                    });
                    // Fine nodes reached: offsets up to ±2 from (fi, fj).
                    let fine_clear = fi >= 2
                        && fj >= 2
                        && fi + 3 <= fnx
                        && fj + 3 <= fny
                        && irregular.clear(fi - 2, fi + 3, fj - 2, fj + 3);
                    if coarse_clear && fine_clear {
                        continue;
                    }
                    let a = product_row(
                        fny,
                        fi * fny + fj,
                        |k| free_f[k],
                        |a, b| free_c[(ci as isize + a) as usize * ny + (cj as isize + b) as usize],
                        |k| fine.row(k),
                    );
                    index[ci * ny + cj] =
                        u32::try_from(rows.len()).expect("coarse rows fit in u32");
                    rows.push(row(a));
                }
            }
        }
        Self { mesh, index, rows }
    }
}

fn row(a: [f64; 9]) -> Row {
    Row {
        a,
        inv_diag: 1.0 / a[4],
    }
}
