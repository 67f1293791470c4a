//! The solvers' common driver: settings, stop rule, report, and the iteration loop,
//! which tells a caller how far it has got after every sweep, cycle or iteration.

use super::cg;
use super::multigrid::{Hierarchy, Multigrid};
use super::stencil::{Laplace, Operator, Zero, max_residual, sweep_lexicographic, sweep_red_black};
use crate::check::positive_setting;
use crate::{Error, Result};

/// A solver for Laplace's equation on the free nodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solver {
    /// Lexicographic Gauss–Seidel, the paper's method (appendix): each free node
    /// replaced by the mean of its neighbours, rows in increasing `i`, nodes in
    /// increasing `j`. `O(n²)` sweeps on an `n × n` grid (the bench problem at 1e-6:
    /// 1 674 sweeps at 100², 19 891 at 500²).
    GaussSeidel,
    /// Red-black successive over-relaxation. `omega: None` takes the optimum of the
    /// model problem, `2/(1 + sin(π h))` on a square grid with `h = 1/(n − 1)` (in
    /// general `2/(1 + √(1 − ρ²))`, `ρ` the Jacobi spectral radius of the whole
    /// rectangle). `O(n)` sweeps (the bench problem at 1e-6: 180 at 100², 876 at 500²,
    /// 1 786 at 1000²).
    Sor {
        /// Relaxation factor in `(0, 2)`, or `None` for the optimum.
        omega: Option<f64>,
    },
    /// Geometric multigrid: a handful of cycles at linear cost per cycle.
    Multigrid(Multigrid),
    /// Conjugate gradients on the free-node system: the reference solve (ask for a
    /// tolerance of 1e-14 to use it as a direct solve).
    ConjugateGradient,
}

impl Solver {
    /// A short name, as used in errors.
    pub fn name(&self) -> &'static str {
        match self {
            Self::GaussSeidel => "Gauss-Seidel",
            Self::Sor { .. } => "SOR",
            Self::Multigrid(_) => "multigrid",
            Self::ConjugateGradient => "conjugate gradients",
        }
    }
}

/// The stop rule: the largest scaled residual |mean(neighbours) − u| over the free nodes
/// below `tol`, at most `max_iterations` sweeps, cycles or CG iterations.
///
/// The residual is a trap when used alone: the field far from the goal is so flat that
/// a residual of 1e-6 still leaves the descent direction wrong on many nodes (see the
/// module documentation). Ask for 1e-10 to 1e-12 for navigation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Residual tolerance, finite and positive. Below about 1e-15 it is out of reach of
    /// double precision and the solve ends in [`Error::FieldStalled`].
    pub tol: f64,
    /// Iteration budget (sweeps, cycles or CG iterations).
    pub max_iterations: usize,
}

impl Stop {
    /// Stop at a residual below `tol`, with no iteration budget beyond the stall
    /// detection.
    pub fn residual(tol: f64) -> Self {
        Self {
            tol,
            max_iterations: usize::MAX,
        }
    }
    /// The same rule with an iteration budget.
    pub fn max_iterations(self, max_iterations: usize) -> Self {
        Self {
            max_iterations,
            ..self
        }
    }
    fn validate(&self) -> Result<()> {
        positive_setting("tolerance", self.tol)?;
        if self.max_iterations == 0 {
            return Err(Error::BadFieldSetting {
                name: "max_iterations",
                value: 0.0,
            });
        }
        Ok(())
    }
}

/// What a solve did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolveReport {
    /// Sweeps (Gauss–Seidel, SOR), cycles (multigrid) or iterations (CG).
    pub iterations: usize,
    /// Largest scaled residual |mean(neighbours) − u| over the free nodes at the end.
    pub residual: f64,
    /// Multigrid levels used (1 for the other solvers).
    pub levels: usize,
}

/// One iterative method as the driver sees it.
trait Iteration {
    /// One sweep or cycle; returns the largest scaled residual after it (computed
    /// while the sweep finishes each row, with no extra pass over memory).
    fn step(&mut self, u: &mut [f64]) -> f64;
    /// Steps without a new smallest residual before the method counts as stalled.
    fn patience(&self) -> usize;
}

struct Sweeps<'a> {
    op: &'a Laplace,
    /// `None` for lexicographic Gauss–Seidel, else the red-black SOR factor.
    omega: Option<f64>,
}

impl Iteration for Sweeps<'_> {
    fn step(&mut self, u: &mut [f64]) -> f64 {
        match self.omega {
            None => sweep_lexicographic::<_, _, true>(self.op, u, Zero),
            Some(w) => sweep_red_black::<_, _, true>(self.op, u, Zero, w),
        }
    }
    fn patience(&self) -> usize {
        // SOR's residual can grow for about n sweeps before it decays.
        10 * self.op.mesh().nx.max(self.op.mesh().ny) + 100
    }
}

struct Cycles<'a> {
    op: &'a Laplace,
    hierarchy: Hierarchy,
}

impl Iteration for Cycles<'_> {
    fn step(&mut self, u: &mut [f64]) -> f64 {
        self.hierarchy.cycle(self.op, u)
    }
    fn patience(&self) -> usize {
        4
    }
}

/// Solves on `mesh` in place, calling `progress` with the iterations made and the
/// residual reached after each one.
pub(crate) fn run(
    solver: &Solver,
    stop: &Stop,
    op: &Laplace,
    u: &mut [f64],
    progress: &mut dyn FnMut(SolveReport),
) -> Result<SolveReport> {
    stop.validate()?;
    let sweeps = |omega| Sweeps { op, omega };
    match *solver {
        Solver::GaussSeidel => iterate(solver, stop, op, u, sweeps(None), 1, progress),
        Solver::Sor { omega } => {
            let omega = match omega {
                None => {
                    let rho = op.jacobi_radius();
                    2.0 / (1.0 + (1.0 - rho * rho).sqrt())
                }
                Some(w) if w > 0.0 && w < 2.0 => w,
                Some(w) => {
                    return Err(Error::BadFieldSetting {
                        name: "omega",
                        value: w,
                    });
                }
            };
            iterate(solver, stop, op, u, sweeps(Some(omega)), 1, progress)
        }
        Solver::Multigrid(settings) => {
            settings.validate()?;
            let hierarchy = Hierarchy::new(settings, op);
            let levels = hierarchy.levels();
            let cycles = Cycles { op, hierarchy };
            iterate(solver, stop, op, u, cycles, levels, progress)
        }
        Solver::ConjugateGradient => {
            let limits = cg::Limits {
                tol: stop.tol,
                rel: 0.0,
                max_iterations: stop.max_iterations,
            };
            let mut scratch = cg::Scratch::new(op.mesh().len());
            let mut each = |iterations, residual| {
                progress(SolveReport {
                    iterations,
                    residual,
                    levels: 1,
                });
            };
            let out = cg::solve(op, u, Zero, limits, &mut scratch, &mut each);
            let report = SolveReport {
                iterations: out.iterations,
                residual: out.residual,
                levels: 1,
            };
            if out.converged {
                Ok(report)
            } else if out.iterations >= stop.max_iterations {
                Err(not_converged(solver, stop, report))
            } else {
                Err(stalled(solver, report))
            }
        }
    }
}

/// Steps until the residual drops below the tolerance, the budget is spent, or no
/// progress is made for `patience` steps.
fn iterate(
    solver: &Solver,
    stop: &Stop,
    op: &Laplace,
    u: &mut [f64],
    mut method: impl Iteration,
    levels: usize,
    progress: &mut dyn FnMut(SolveReport),
) -> Result<SolveReport> {
    let report = |iterations, residual| SolveReport {
        iterations,
        residual,
        levels,
    };
    let mut residual = max_residual(op, u, Zero);
    let (mut best, mut since_best, mut iterations) = (residual, 0, 0);
    loop {
        if residual < stop.tol {
            return Ok(report(iterations, residual));
        }
        if iterations == stop.max_iterations {
            return Err(not_converged(solver, stop, report(iterations, residual)));
        }
        iterations += 1;
        residual = method.step(u);
        progress(report(iterations, residual));
        if residual < best {
            (best, since_best) = (residual, 0);
        } else {
            since_best += 1;
            if since_best >= method.patience() || !residual.is_finite() {
                return Err(stalled(solver, report(iterations, residual)));
            }
        }
    }
}

fn not_converged(solver: &Solver, stop: &Stop, r: SolveReport) -> Error {
    Error::FieldNotConverged {
        solver: solver.name(),
        iterations: r.iterations,
        residual: r.residual,
        tol: stop.tol,
    }
}

fn stalled(solver: &Solver, r: SolveReport) -> Error {
    Error::FieldStalled {
        solver: solver.name(),
        iterations: r.iterations,
        residual: r.residual,
    }
}
