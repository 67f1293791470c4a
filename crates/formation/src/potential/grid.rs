//! The grid of node values with its Dirichlet nodes, and the entry point of the solvers.

use super::lattice::Lattice;
use super::shape::Shape;
use super::solve::{self, SolveReport, Solver, Stop};
use super::stencil::{Laplace, Mesh, Zero, max_residual};
use crate::check::finite_setting;
use crate::{Error, Result};

/// Node values on a rectangular workspace, with a per-node Dirichlet mask.
///
/// A new grid has every node free and `u = 0`. Fix nodes with the `fix_*` methods
/// (a later call overrides an earlier one on the nodes they share), set an initial
/// guess on the free nodes with [`Grid::fill_free`], then [`Grid::solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    lattice: Lattice,
    u: Vec<f64>,
    fixed: Vec<bool>,
}

impl Grid {
    /// A grid of `nx × ny` nodes on `[x[0], x[1]] × [y[0], y[1]]`.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] as for [`Lattice::new`].
    pub fn new(x: [f64; 2], y: [f64; 2], nx: usize, ny: usize) -> Result<Self> {
        let lattice = Lattice::new(x, y, nx, ny)?;
        Ok(Self {
            lattice,
            u: vec![0.0; lattice.len()],
            fixed: vec![false; lattice.len()],
        })
    }

    /// The node geometry.
    pub fn lattice(&self) -> &Lattice {
        &self.lattice
    }
    /// All node values, x-major (`u[i·ny + j]`).
    pub fn values(&self) -> &[f64] {
        &self.u
    }
    /// Value of node `(i, j)`.
    ///
    /// # Panics
    /// When the node is outside the grid, like slice indexing.
    pub fn value(&self, i: usize, j: usize) -> f64 {
        self.u[self.lattice.index(i, j)]
    }
    /// Whether node `(i, j)` is a Dirichlet node.
    ///
    /// # Panics
    /// When the node is outside the grid.
    pub fn is_fixed(&self, i: usize, j: usize) -> bool {
        self.fixed[self.lattice.index(i, j)]
    }
    /// The Dirichlet mask, x-major.
    pub fn fixed_mask(&self) -> &[bool] {
        &self.fixed
    }
    /// Number of free nodes.
    pub fn free_count(&self) -> usize {
        self.fixed.iter().filter(|f| !**f).count()
    }

    /// Sets every free node to `value` (the initial guess).
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] when `value` is not finite.
    pub fn fill_free(&mut self, value: f64) -> Result<()> {
        self.fill_free_with(|_| value)
    }
    /// Sets every free node to `guess(position)`.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] when a value is not finite (the grid is unchanged).
    pub fn fill_free_with(&mut self, guess: impl FnMut([f64; 2]) -> f64) -> Result<()> {
        let (fixed, ny) = (&self.fixed, self.lattice.ny());
        let values = self.evaluate(|[i, j], _| !fixed[i * ny + j], guess, "initial guess")?;
        for (k, v) in values {
            self.u[k] = v;
        }
        Ok(())
    }

    /// Fixes node `(i, j)` at `value`.
    ///
    /// # Errors
    /// [`Error::NodeOutsideGrid`], or [`Error::BadFieldSetting`] for a non-finite value.
    pub fn fix_node(&mut self, i: usize, j: usize, value: f64) -> Result<()> {
        let (nx, ny) = (self.lattice.nx(), self.lattice.ny());
        if i >= nx || j >= ny {
            return Err(Error::NodeOutsideGrid { i, j, nx, ny });
        }
        self.fix_where(|node, _| node == [i, j], |_| value)?;
        Ok(())
    }
    /// Fixes every node inside or on the boundary of `shape` at `value`; returns how
    /// many nodes that is.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] for an invalid shape ([`Shape::validate`]) or a
    /// non-finite value.
    pub fn fix_shape(&mut self, shape: &Shape, value: f64) -> Result<usize> {
        shape.validate()?;
        self.fix_where(|_, p| shape.contains(p), |_| value)
    }
    /// Fixes every node outside `shape` (not inside, not on its boundary) at `value`.
    ///
    /// # Errors
    /// As [`Grid::fix_shape`].
    pub fn fix_outside(&mut self, shape: &Shape, value: f64) -> Result<usize> {
        shape.validate()?;
        self.fix_where(|_, p| !shape.contains(p), |_| value)
    }
    /// Fixes every border node at `value`.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] for a non-finite value.
    pub fn fix_border(&mut self, value: f64) -> Result<usize> {
        self.fix_border_with(|_| value)
    }
    /// Fixes every border node at `value(position)`.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] when a value is not finite (the grid is unchanged).
    pub fn fix_border_with(&mut self, value: impl FnMut([f64; 2]) -> f64) -> Result<usize> {
        let l = self.lattice;
        self.fix_where(|[i, j], _| l.on_border(i, j), value)
    }
    /// Fixes the node nearest to `p` at `value` (a goal point); returns that node.
    ///
    /// # Errors
    /// [`Error::PointOutsideWorkspace`], or [`Error::BadFieldSetting`] for a non-finite
    /// value.
    pub fn fix_nearest(&mut self, p: [f64; 2], value: f64) -> Result<[usize; 2]> {
        let [i, j] = self
            .lattice
            .nearest(p)
            .ok_or(Error::PointOutsideWorkspace { x: p[0], y: p[1] })?;
        self.fix_node(i, j, value)?;
        Ok([i, j])
    }
    /// Fixes every node `(i, j)` for which `select([i, j], position)` holds at
    /// `value(position)`; returns how many.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] when a value is not finite (the grid is unchanged).
    pub fn fix_where(
        &mut self,
        select: impl Fn([usize; 2], [f64; 2]) -> bool,
        value: impl FnMut([f64; 2]) -> f64,
    ) -> Result<usize> {
        let values = self.evaluate(select, value, "Dirichlet value")?;
        for &(k, v) in &values {
            self.u[k] = v;
            self.fixed[k] = true;
        }
        Ok(values.len())
    }

    /// `(index, value(position))` of the selected nodes, all values checked finite.
    fn evaluate(
        &self,
        select: impl Fn([usize; 2], [f64; 2]) -> bool,
        mut value: impl FnMut([f64; 2]) -> f64,
        name: &'static str,
    ) -> Result<Vec<(usize, f64)>> {
        let mut out = Vec::new();
        for i in 0..self.lattice.nx() {
            for j in 0..self.lattice.ny() {
                let (k, p) = (self.lattice.index(i, j), self.lattice.node(i, j));
                if select([i, j], p) {
                    out.push((k, finite_setting(name, value(p))?));
                }
            }
        }
        Ok(out)
    }

    /// The operator on the free nodes, after checking that the border is fixed.
    fn operator(&self) -> Result<Laplace> {
        let l = &self.lattice;
        let (nx, ny) = (l.nx(), l.ny());
        let border = (0..nx)
            .flat_map(|i| [[i, 0], [i, ny - 1]])
            .chain((1..ny - 1).flat_map(|j| [[0, j], [nx - 1, j]]));
        if let Some([i, j]) = border.into_iter().find(|&[i, j]| !self.is_fixed(i, j)) {
            return Err(Error::FreeBorderNode { i, j });
        }
        let mesh = Mesh::new(nx, ny, |i, j| !self.fixed[i * ny + j]);
        Ok(Laplace::new(mesh, l.spacing()))
    }

    /// Solves Laplace's equation on the free nodes in place, from the current values.
    ///
    /// # Errors
    /// [`Error::FreeBorderNode`] when a border node is free; [`Error::BadFieldSetting`]
    /// for bad solver or stop settings; [`Error::FieldNotConverged`] when the budget runs
    /// out and [`Error::FieldStalled`] when progress stops (the grid then holds the last
    /// iterate).
    ///
    /// # Complexity
    /// Per sweep, cycle or CG iteration: linear in the number of nodes. Gauss–Seidel
    /// needs `O(n²)` sweeps on an `n × n` grid, SOR `O(n)`, multigrid `O(1)` cycles and
    /// CG `O(n)` iterations.
    pub fn solve(&mut self, solver: Solver, stop: Stop) -> Result<SolveReport> {
        self.solve_with_progress(solver, stop, |_| {})
    }

    /// As [`Grid::solve`], calling `progress` after every sweep, cycle or CG
    /// iteration with the iterations made so far and the residual they reached
    /// (for CG, that of its recurrence), so that a long solve can show it is alive.
    ///
    /// # Errors
    /// As [`Grid::solve`].
    pub fn solve_with_progress(
        &mut self,
        solver: Solver,
        stop: Stop,
        mut progress: impl FnMut(SolveReport),
    ) -> Result<SolveReport> {
        let op = self.operator()?;
        solve::run(&solver, &stop, &op, &mut self.u, &mut progress)
    }

    /// Largest scaled residual |mean(neighbours) − u| over the free nodes.
    ///
    /// # Errors
    /// [`Error::FreeBorderNode`] when a border node is free.
    pub fn max_residual(&self) -> Result<f64> {
        Ok(max_residual(&self.operator()?, &self.u, Zero))
    }
}
