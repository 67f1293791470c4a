//! The potential field of a scenario (strategies 2 and 3) as written in its file,
//! and its construction: the grid, its Dirichlet data, the solve, and the force
//! law handed to the bond graph as a [`FieldForce`].

use std::f64::consts::PI;
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::check::{finite_setting, positive_setting};
use crate::error::{Error, Result};
use crate::formation::{FieldForce, Targets};
use crate::potential::{
    EnergyGradient, Field, ForceLaw, Grid, Interpolation, Lattice, Multigrid, SaturatedGradient,
    Shape, SolveReport, Solver, Stop,
};

/// The most node updates (sweeps × nodes) a field solve may take: at about a
/// nanosecond each, some minutes. The paper's 100 × 100 Gauss–Seidel solve to
/// 1e-12 takes about 3·10⁸. A Gauss–Seidel or SOR solve estimated to need more
/// is refused up front; every solve, whatever its method, stops with
/// [`Error::FieldNotConverged`] after this many node updates' worth of
/// iterations (counting a cycle or CG iteration as one update per node, which
/// it exceeds by a small factor).
pub const MAX_FIELD_WORK: f64 = 1e11;

/// Fixed (Dirichlet) values on part of the grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Dirichlet {
    /// Every node of the workspace border.
    Border {
        /// The value.
        value: f64,
    },
    /// Every node inside or on an axis-aligned rectangle.
    Rect {
        /// `(x_min, x_max)`.
        x: [f64; 2],
        /// `(y_min, y_max)`.
        y: [f64; 2],
        /// The value.
        value: f64,
    },
    /// Every node inside or on a disc.
    Disc {
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
        /// The value.
        value: f64,
    },
    /// Every node outside a rectangle (an area of influence).
    OutsideRect {
        /// `(x_min, x_max)`.
        x: [f64; 2],
        /// `(y_min, y_max)`.
        y: [f64; 2],
        /// The value.
        value: f64,
    },
    /// The node nearest to a point (a goal).
    Nearest {
        /// The point.
        point: [f64; 2],
        /// The value.
        value: f64,
    },
}

impl Dirichlet {
    /// Its numbers must be finite, a range must not run backwards and a radius
    /// must not be negative. Checked before the solve, which would refuse them
    /// too but in the grid's words, so that a bad one is named by its field in
    /// the file and shown there.
    fn check(&self) -> Result<()> {
        let pair = |name, v: [f64; 2]| {
            v.into_iter()
                .try_for_each(|x| finite_setting(name, x).map(drop))
        };
        let range = |name, backwards, v: [f64; 2]| {
            pair(name, v)?;
            match v[1] < v[0] {
                true => Err(Error::BadFieldSetting {
                    name: backwards,
                    value: v[1],
                }),
                false => Ok(()),
            }
        };
        let value = match self {
            Dirichlet::Border { value } => value,
            Dirichlet::Rect { x, y, value } | Dirichlet::OutsideRect { x, y, value } => {
                let x_to = "x (x range of a fixed rectangle, which ends below its start)";
                let y_to = "y (y range of a fixed rectangle, which ends below its start)";
                range("x (x range of a fixed rectangle)", x_to, *x)?;
                range("y (y range of a fixed rectangle)", y_to, *y)?;
                value
            }
            Dirichlet::Disc {
                center,
                radius,
                value,
            } => {
                pair("center (centre of a fixed disc)", *center)?;
                finite_setting("radius (radius of a fixed disc)", *radius)?;
                if *radius < 0.0 {
                    return Err(Error::BadFieldSetting {
                        name: "radius (radius of a fixed disc, negative)",
                        value: *radius,
                    });
                }
                value
            }
            Dirichlet::Nearest { point, value } => {
                pair("point (point of a fixed node)", *point)?;
                value
            }
        };
        finite_setting("value (a fixed value)", *value).map(drop)
    }
}

/// The Laplace solver of a field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum FieldSolver {
    /// The paper's Gauss–Seidel sweeps.
    GaussSeidel,
    /// Red-black SOR with the optimal factor.
    Sor,
    /// Geometric multigrid (F-cycles).
    Multigrid,
    /// Conjugate gradients.
    ConjugateGradient,
}

/// How the field acts on a robot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum FieldLaw {
    /// Strategy 2: F = −sat(k_φ·∇φ, F_max).
    Saturated {
        /// k_φ (N·m).
        gain: f64,
        /// F_max (N).
        max_force: f64,
    },
    /// Strategy 3: F = −k_φ·φ·∇φ, the gradient of ½k_φφ².
    Energy {
        /// k_φ (N).
        gain: f64,
    },
}

/// A harmonic potential field and the force it exerts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FieldSpec {
    /// `((x_min, x_max), (y_min, y_max))`.
    pub workspace: [[f64; 2]; 2],
    /// Nodes along x and y.
    pub nodes: [usize; 2],
    /// Fixed values, applied in order (a later one overrides an earlier one).
    pub dirichlet: Vec<Dirichlet>,
    /// The value free nodes start from.
    #[serde(default)]
    pub initial_guess: f64,
    /// The Laplace solver.
    pub solver: FieldSolver,
    /// Stop when the largest scaled residual is below this.
    pub tolerance: f64,
    /// How the force law reads the field between nodes (bilinear when absent).
    #[serde(default)]
    pub interpolation: Interpolation,
    /// The force law.
    pub law: FieldLaw,
    /// The robots it acts on.
    pub on: Targets,
}

/// A solved field with what it took to solve it.
#[derive(Debug, Clone)]
pub struct SolvedField {
    /// The field.
    pub field: Arc<Field>,
    /// Iterations and final residual.
    pub report: SolveReport,
    /// The force on the robots.
    pub force: FieldForce,
}

impl FieldSpec {
    /// The settings' values, checked before anything is solved, so that a
    /// scenario with a bad one is refused at once (and at its place in the file,
    /// by [`crate::source::locate`]).
    ///
    /// # Errors
    /// [`crate::Error::BadFieldSetting`] for the workspace, the node counts, the
    /// tolerance, the initial guess, a number of the Dirichlet data that is not
    /// finite, or the law's gains.
    pub fn check(&self) -> Result<()> {
        let [x, y] = self.workspace;
        Lattice::new(x, y, self.nodes[0], self.nodes[1])?;
        positive_setting("tolerance", self.tolerance)?;
        finite_setting("initial_guess", self.initial_guess)?;
        self.dirichlet.iter().try_for_each(Dirichlet::check)?;
        self.check_work()?;
        match self.law {
            FieldLaw::Saturated { gain, max_force } => {
                positive_setting("gain", gain)?;
                positive_setting("max_force", max_force)?;
            }
            FieldLaw::Energy { gain } => {
                positive_setting("gain", gain)?;
            }
        }
        Ok(())
    }

    /// Refuses a Gauss–Seidel or SOR solve that would run for hours. Their error
    /// shrinks per sweep by the spectral radius of the iteration on an N-node
    /// side, about 1 − π²/N² for Gauss–Seidel and 1 − 2π/N for optimal SOR,
    /// so reaching `tolerance` from an error of order one takes about
    /// ln(1/tolerance) N²/π² and ln(1/tolerance) N/(2π) sweeps. Multigrid and
    /// conjugate gradients need far fewer and are not limited.
    fn check_work(&self) -> Result<()> {
        let [nx, ny] = self.nodes;
        let side = nx.max(ny) as f64;
        let log_reduction = (1.0 / self.tolerance).ln().max(1.0);
        let (solver, sweeps) = match self.solver {
            FieldSolver::GaussSeidel => ("GaussSeidel", log_reduction * side * side / PI.powi(2)),
            FieldSolver::Sor => ("Sor", log_reduction * side / (2.0 * PI)),
            FieldSolver::Multigrid | FieldSolver::ConjugateGradient => return Ok(()),
        };
        let work = sweeps * nx as f64 * ny as f64;
        if work > MAX_FIELD_WORK {
            return Err(Error::FieldTooSlow {
                solver,
                nx,
                ny,
                sweeps,
                work,
                limit: MAX_FIELD_WORK,
            });
        }
        Ok(())
    }

    /// Builds the grid, solves Laplace's equation, wraps the force law.
    ///
    /// # Errors
    /// The potential module's errors: bad settings, no convergence (within
    /// [`MAX_FIELD_WORK`]).
    pub fn solve(&self) -> Result<SolvedField> {
        self.solve_with_progress(|_| {})
    }

    /// As [`FieldSpec::solve`], calling `progress` after every sweep, cycle or
    /// iteration of the solve ([`Grid::solve_with_progress`]).
    ///
    /// # Errors
    /// As [`FieldSpec::solve`].
    pub fn solve_with_progress(&self, progress: impl FnMut(SolveReport)) -> Result<SolvedField> {
        let [x, y] = self.workspace;
        let mut grid = Grid::new(x, y, self.nodes[0], self.nodes[1])?;
        for d in &self.dirichlet {
            match d {
                Dirichlet::Border { value } => {
                    grid.fix_border(*value)?;
                }
                Dirichlet::Rect { x, y, value } => {
                    grid.fix_shape(&Shape::rect(*x, *y), *value)?;
                }
                Dirichlet::Disc {
                    center,
                    radius,
                    value,
                } => {
                    grid.fix_shape(&Shape::disc(*center, *radius), *value)?;
                }
                Dirichlet::OutsideRect { x, y, value } => {
                    grid.fix_outside(&Shape::rect(*x, *y), *value)?;
                }
                Dirichlet::Nearest { point, value } => {
                    grid.fix_nearest(*point, *value)?;
                }
            }
        }
        grid.fill_free(self.initial_guess)?;
        let solver = match self.solver {
            FieldSolver::GaussSeidel => Solver::GaussSeidel,
            FieldSolver::Sor => Solver::Sor { omega: None },
            FieldSolver::Multigrid => Solver::Multigrid(Multigrid::default()),
            FieldSolver::ConjugateGradient => Solver::ConjugateGradient,
        };
        let report = grid.solve_with_progress(solver, self.stop(), progress)?;
        let field = Arc::new(Field::with_interpolation(&grid, self.interpolation));
        let force = self.force(field.clone())?;
        Ok(SolvedField {
            field,
            report,
            force,
        })
    }

    /// The stop rule: the tolerance, and iterations enough for
    /// [`MAX_FIELD_WORK`] node updates, so that no solve runs unbounded.
    fn stop(&self) -> Stop {
        let nodes = self.nodes[0] as f64 * self.nodes[1] as f64;
        Stop::residual(self.tolerance).max_iterations((MAX_FIELD_WORK / nodes).max(1.0) as usize)
    }

    /// The force law of this field on a solved `field` (one of
    /// [`FieldSpec::solve`]'s).
    ///
    /// # Errors
    /// [`crate::Error::BadFieldSetting`] for a gain or cap that is not positive.
    pub fn force(&self, field: Arc<Field>) -> Result<FieldForce> {
        let law: Arc<dyn ForceLaw> = match self.law {
            FieldLaw::Saturated { gain, max_force } => {
                Arc::new(SaturatedGradient::new(field, gain, max_force)?)
            }
            FieldLaw::Energy { gain } => Arc::new(EnergyGradient::new(field, gain)?),
        };
        let (f, j) = (law.clone(), law);
        Ok(FieldForce {
            name: "phi".into(),
            on: self.on,
            force: Arc::new(move |p| f.eval(p).force),
            jacobian: Arc::new(move |p| j.eval(p).jacobian),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_solve_stops_at_the_work_limit() {
        let spec = |solver, nodes| FieldSpec {
            workspace: [[0.0, 1.0], [0.0, 1.0]],
            nodes,
            dirichlet: vec![Dirichlet::Border { value: 1.0 }],
            initial_guess: 0.0,
            solver,
            tolerance: 1e-12,
            interpolation: Interpolation::default(),
            law: FieldLaw::Energy { gain: 1.0 },
            on: Targets::All,
        };
        // 1e11 node updates: 1e7 sweeps of 100 × 100 nodes, 1000 iterations
        // of 10⁸, whatever the method.
        for solver in [FieldSolver::GaussSeidel, FieldSolver::ConjugateGradient] {
            let stop = spec(solver, [100, 100]).stop();
            assert_eq!((stop.tol, stop.max_iterations), (1e-12, 10_000_000));
            let stop = spec(solver, [10_000, 10_000]).stop();
            assert_eq!(stop.max_iterations, 1000);
        }
    }
}
