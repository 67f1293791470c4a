//! Geometric multigrid for the free-node system: red-black Gauss–Seidel smoothing,
//! full-weighting restriction, bilinear prolongation, conjugate gradients on the
//! coarsest level.
//!
//! Level `l + 1` keeps every other node of level `l`: `n ↦ ⌊n/2⌋ + 1` nodes per axis,
//! coarse node `(I, J)` on fine node `(2I, 2J)`. For even `n` the last coarse node
//! lies one fine spacing beyond the fine border, on a virtual node that is fixed; that
//! leaves the fine problem unchanged (its border is fixed) and keeps every coarse
//! spacing exactly twice the fine one, so the stencil weights are those of the fine
//! level. A coarse node is fixed when the fine node under it is fixed (or virtual).
//! The coarse unknown is the correction, zero on fixed nodes; its operator is the
//! Galerkin product `Pᵀ·A·P` ([`super::galerkin`]) and its right-hand side `Pᵀ·r`,
//! which is 4 × the full-weighted fine residual.

use super::cg;
use super::galerkin::Galerkin;
use super::stencil::{
    Laplace, Mesh, Operator, Rhs, Zero, max_residual, residual_into, sweep_red_black,
};
use crate::{Error, Result};

/// The recursion of a multigrid cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Cycle {
    /// One coarse-grid correction per level.
    V,
    /// The coarse problem corrected by an F-cycle then a V-cycle: about 1.3× the work
    /// of a V-cycle with the same smoothing, and on fields with obstacles and a small
    /// goal a much better convergence factor (on the bench problem at 1000², the
    /// residual shrinks by about 0.06 per F(1, 1) cycle and 0.02 per F(2, 2), against
    /// 0.2 per V(2, 2)).
    #[default]
    F,
}

/// Multigrid settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Multigrid {
    /// Cycle type.
    pub cycle: Cycle,
    /// Red-black Gauss–Seidel sweeps before the coarse-grid correction.
    pub pre_smooth: usize,
    /// Red-black Gauss–Seidel sweeps after it.
    pub post_smooth: usize,
}

impl Default for Multigrid {
    /// F(1, 1): one red-black sweep before and one after each coarse-grid correction,
    /// the cheapest to reach both the bench's 1e-6 and the 1e-12 of the paper runs.
    fn default() -> Self {
        Self {
            cycle: Cycle::F,
            pre_smooth: 1,
            post_smooth: 1,
        }
    }
}

/// Most smoothing sweeps per side accepted (more only wastes work).
const MAX_SMOOTH: usize = 64;
/// A level is coarsened while both of its dimensions are at least this.
const MIN_COARSENED: usize = 9;
/// Relative residual reduction of the coarsest-level solve.
const COARSEST_REDUCTION: f64 = 1e-10;

impl Multigrid {
    pub(crate) fn validate(&self) -> Result<()> {
        let total = self.pre_smooth + self.post_smooth;
        for (name, v) in [
            ("pre_smooth", self.pre_smooth),
            ("post_smooth", self.post_smooth),
        ] {
            if v > MAX_SMOOTH {
                return Err(Error::BadFieldSetting {
                    name,
                    value: v as f64,
                });
            }
        }
        if total == 0 {
            return Err(Error::BadFieldSetting {
                name: "pre_smooth + post_smooth",
                value: 0.0,
            });
        }
        Ok(())
    }
}

/// One coarse level: its operator, correction, right-hand side, residual, and one row
/// of scratch for the prolongation.
#[derive(Debug)]
struct Level {
    op: Galerkin,
    u: Vec<f64>,
    f: Vec<f64>,
    r: Vec<f64>,
    line: Vec<f64>,
}

/// The state of a multigrid solve on a fine operator.
#[derive(Debug)]
pub(crate) struct Hierarchy {
    settings: Multigrid,
    /// Residual of the fine level.
    fine_r: Vec<f64>,
    coarse: Vec<Level>,
    /// Conjugate-gradient work vectors for the coarsest level.
    cg: cg::Scratch,
}

/// The level being cycled on.
struct Current<'a, A, R> {
    op: &'a A,
    u: &'a mut [f64],
    f: R,
    r: &'a mut [f64],
}

/// The next coarser level of `fine`, `None` when `fine` is small enough to be the
/// coarsest or the coarse lattice would have no free node.
fn coarsen<A: Operator>(fine: &A) -> Option<Level> {
    let fm = fine.mesh();
    if fm.nx.min(fm.ny) < MIN_COARSENED {
        return None;
    }
    let (nx, ny) = (fm.nx / 2 + 1, fm.ny / 2 + 1);
    let free = fm.free_mask();
    let mesh = Mesh::new(nx, ny, |i, j| {
        let on_border = i == 0 || j == 0 || i == nx - 1 || j == ny - 1;
        // Coarse interior nodes lie on fine nodes (2i, 2j) inside the fine lattice.
        !on_border && free[2 * i * fm.ny + 2 * j]
    });
    if mesh.free() == 0 {
        return None;
    }
    let len = mesh.len();
    Some(Level {
        op: Galerkin::new(fine, &free, mesh),
        u: vec![0.0; len],
        f: vec![0.0; len],
        r: vec![0.0; len],
        line: vec![0.0; ny],
    })
}

impl Hierarchy {
    /// Builds the coarse levels of `fine`.
    pub(crate) fn new(settings: Multigrid, fine: &Laplace) -> Self {
        let mut coarse: Vec<Level> = Vec::new();
        while let Some(level) = match coarse.last() {
            None => coarsen(fine),
            Some(l) => coarsen(&l.op),
        } {
            coarse.push(level);
        }
        let coarsest = coarse
            .last()
            .map_or(fine.mesh().len(), |l| l.op.mesh().len());
        Self {
            settings,
            fine_r: vec![0.0; fine.mesh().len()],
            coarse,
            cg: cg::Scratch::new(coarsest),
        }
    }

    /// Number of levels, the fine one included.
    pub(crate) fn levels(&self) -> usize {
        self.coarse.len() + 1
    }

    /// One cycle on the fine level (zero right-hand side); returns the largest
    /// |scaled residual| after it.
    pub(crate) fn cycle(&mut self, fine: &Laplace, u: &mut [f64]) -> f64 {
        let Self {
            settings,
            fine_r,
            coarse,
            cg,
        } = self;
        let level = Current {
            op: fine,
            u,
            f: Zero,
            r: fine_r,
        };
        cycle(settings, settings.cycle, level, coarse, cg, true)
    }
}

/// One cycle of type `kind` on `level` with `coarse` its coarser levels. Returns the
/// largest |residual| after it when `residual` (computed in the last smoothing sweep),
/// else 0.
fn cycle<A: Operator, R: Rhs>(
    settings: &Multigrid,
    kind: Cycle,
    level: Current<'_, A, R>,
    coarse: &mut [Level],
    cg: &mut cg::Scratch,
    residual: bool,
) -> f64 {
    let Current { op, u, f, r } = level;
    let Some((next, rest)) = coarse.split_first_mut() else {
        let limits = cg::Limits {
            tol: 0.0,
            rel: COARSEST_REDUCTION,
            max_iterations: 4 * op.mesh().free() + 16,
        };
        return cg::solve(op, u, f, limits, cg, &mut |_, _| {}).residual;
    };
    for _ in 0..settings.pre_smooth {
        sweep_red_black::<_, _, false>(op, u, f, 1.0);
    }
    residual_into(op, u, f, r);
    restrict(op.mesh(), r, next);
    let Level {
        op: cop,
        u: cu,
        f: cf,
        r: cr,
        line,
    } = next;
    let passes: &[Cycle] = match kind {
        Cycle::V => &[Cycle::V],
        Cycle::F => &[Cycle::F, Cycle::V],
    };
    for &pass in passes {
        let coarse_level = Current {
            op: &*cop,
            u: cu,
            f: cf.as_slice(),
            r: cr,
        };
        cycle(settings, pass, coarse_level, rest, cg, false);
    }
    prolong_add(cop.mesh(), cu, op.mesh(), u, line);
    for _ in 1..settings.post_smooth {
        sweep_red_black::<_, _, false>(op, u, f, 1.0);
    }
    match (settings.post_smooth > 0, residual) {
        (true, true) => sweep_red_black::<_, _, true>(op, u, f, 1.0),
        (true, false) => sweep_red_black::<_, _, false>(op, u, f, 1.0),
        (false, true) => max_residual(op, u, f),
        (false, false) => 0.0,
    }
}

/// Coarse right-hand side `Pᵀ·r = 4 · FW(r)` on the free coarse nodes (full weighting
/// `[1 2 1; 2 4 2; 1 2 1]/16`), and a zero initial correction.
fn restrict(fine: &Mesh, r: &[f64], coarse: &mut Level) {
    let ny = fine.ny;
    let cmesh = coarse.op.mesh();
    let cny = cmesh.ny;
    for ci in 1..cmesh.nx - 1 {
        for &[a, b] in cmesh.row(ci) {
            for cj in a..b {
                let k = 2 * ci * ny + 2 * cj;
                let edges = r[k - 1] + r[k + 1] + r[k - ny] + r[k + ny];
                let corners = r[k - ny - 1] + r[k - ny + 1] + r[k + ny - 1] + r[k + ny + 1];
                coarse.f[ci * cny + cj] = 0.25 * (4.0 * r[k] + 2.0 * edges + corners);
            }
        }
    }
    coarse.u.fill(0.0);
}

/// Adds the bilinear interpolation of the coarse correction `e` to the free fine
/// nodes; `line` is scratch for one coarse row.
fn prolong_add(coarse: &Mesh, e: &[f64], fine: &Mesh, u: &mut [f64], line: &mut [f64]) {
    let (ny, cny) = (fine.ny, coarse.ny);
    for i in 1..fine.nx - 1 {
        let row0 = &e[(i / 2) * cny..(i / 2 + 1) * cny];
        // Even fine rows lie on a coarse row; odd ones halfway between two (the second
        // exists since i + 1 < nx).
        let row: &[f64] = if i & 1 == 0 {
            row0
        } else {
            let row1 = &e[(i / 2 + 1) * cny..(i / 2 + 2) * cny];
            for ((l, a), b) in line.iter_mut().zip(row0).zip(row1) {
                *l = 0.5 * (a + b);
            }
            line
        };
        let dst = &mut u[i * ny..(i + 1) * ny];
        for &[j0, j1] in fine.row(i) {
            // Even j on a coarse node, odd j halfway: handled in (even, odd) pairs.
            let mut j = j0;
            if j & 1 == 1 {
                dst[j] += 0.5 * (row[j / 2] + row[j / 2 + 1]);
                j += 1;
            }
            while j + 1 < j1 {
                let c = j / 2;
                dst[j] += row[c];
                dst[j + 1] += 0.5 * (row[c] + row[c + 1]);
                j += 2;
            }
            if j < j1 {
                dst[j] += row[j / 2];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_sizes_odd_and_even() {
        for (n, want) in [
            (9, vec![9, 5]),
            (10, vec![10, 6]),
            (17, vec![17, 9, 5]),
            (18, vec![18, 10, 6]),
        ] {
            let mesh = Mesh::new(n, n, |i, j| i > 0 && j > 0 && i < n - 1 && j < n - 1);
            let h = Hierarchy::new(Multigrid::default(), &Laplace::new(mesh, [1.0, 1.0]));
            let mut sizes = vec![n];
            sizes.extend(h.coarse.iter().map(|l| l.op.mesh().nx));
            assert_eq!(sizes, want, "n = {n}");
            assert_eq!(h.levels(), want.len());
        }
    }

    #[test]
    fn bad_settings() {
        let mut m = Multigrid {
            pre_smooth: 0,
            post_smooth: 0,
            ..Multigrid::default()
        };
        assert!(m.validate().is_err());
        m.post_smooth = 1;
        assert!(m.validate().is_ok());
        m.pre_smooth = 1000;
        assert!(m.validate().is_err());
    }
}
