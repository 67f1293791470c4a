//! Harmonic potential fields on a grid: the navigation fields of the paper's
//! section 4.2 and its strategies 2 and 3.
//!
//! # What a harmonic navigation field is
//!
//! Give the workspace border and the obstacles a high potential (φ = 1), the goal a
//! low one (φ = 0), and fill the rest with a solution of Laplace's equation
//! `∂²φ/∂x² + ∂²φ/∂y² = 0`. A robot that descends −∇φ then avoids the obstacles and
//! reaches the goal (Connolly, Burns & Weiss, 1990), because a harmonic function obeys
//! the **maximum principle**: on any region, its maximum and minimum lie on the
//! region's boundary. So φ has no local minimum (and no maximum) in the free space: the
//! only place where descent can end is a Dirichlet region, and from almost every start
//! that is the goal. Saddle points do exist (in front of an obstacle, on a symmetry
//! axis), and a start exactly on the stable line of one stalls there.
//!
//! On a grid of spacing `h` the 5-point stencil turns Laplace's equation into "every
//! free node is the mean of its four neighbours" (eq. 18; the means are weighted when
//! `h_x ≠ h_y`). The discrete solution keeps the maximum principle: no free node is
//! below all of its neighbours. [`Grid`] holds the node values and the Dirichlet mask;
//! [`Grid::solve`] solves; [`Field`] bundles the result with its gradient and
//! interpolates both anywhere; [`SaturatedGradient`] and [`EnergyGradient`] turn it
//! into the forces of strategies 2 and 3; [`contour`] traces the level lines of any
//! values on the nodes.
//!
//! # Why the far field is flat, and why the residual is a trap
//!
//! The potential drops from 1 to 0 across a small goal, which in two dimensions looks
//! like a point sink: `φ ≈ 1 − c·ln(R/r)`, with a gradient that decays with the
//! distance to the goal and is squeezed further by every obstacle in the way. On the
//! paper's 10 m workspace `|∇φ|` is about 1e-4 per metre at the robots' start; on a
//! 500² grid of the unit square, a tenth of the free nodes see less than about 1e-7
//! per cell. An iterative solve stopped at a residual of 1e-6 has errors larger than
//! those differences, so its descent direction there is noise: on that 500² grid, at
//! that rule, −∇u is more than 10° off the exact solution's on 19 % of the free nodes
//! after SOR and 10 % after Gauss–Seidel (whose error is still 1.4e-2), though both
//! meet the rule. Multigrid's error at the same rule is smooth (6.7e-7) and no node is
//! 10° off, but that is luck of the method, not a property of the rule. Judge a solve
//! by the direction of −∇u against a tight reference, not by its residual alone; for
//! navigation ask for 1e-10 to 1e-12 (the paper runs use 1e-12), which multigrid
//! reaches in a few more cycles (10 instead of 5 on the bench). Gains compensate the
//! flatness in the force laws (strategy 2's `k_φ = 1e5`, capped by a saturation).
//!
//! # Which solver
//!
//! | solver | cost on `n × n` | use |
//! |---|---|---|
//! | [`Solver::Multigrid`] | a handful of cycles, linear in nodes (1000² to 1e-6 in about 80 ms) | the default, any size |
//! | [`Solver::ConjugateGradient`] | `O(n)` iterations | the reference ("direct") solve at 1e-14 |
//! | [`Solver::Sor`] | `O(n)` sweeps (876 at 500² to 1e-6) | small grids, comparisons |
//! | [`Solver::GaussSeidel`] | `O(n²)` sweeps | the paper's method, for reproduction only |
//!
//! All four stop on the same rule ([`Stop`]): the largest scaled residual
//! |mean(neighbours) − u| over the free nodes of the current iterate below a tolerance
//! (the sweeps compute it for each row as soon as the row is final, at no extra pass
//! over memory), and return a [`SolveReport`]. They share one operator, residual and
//! sweep implementation; multigrid's coarse levels are Galerkin products, which see
//! every obstacle and goal however small (rediscretised 5-point coarse levels make
//! V-cycles diverge on the bench problem).
//!
//! # Conventions
//!
//! Node `(i, j)` sits at `(x0 + i·h_x, y0 + j·h_y)` and is stored at `i·ny + j`. Every
//! border node must be a Dirichlet node ([`Grid::fix_border`]); shapes are closed (a
//! node on a shape's boundary belongs to it). Gradients are central differences at
//! interior nodes and second-order one-sided on the border; interpolation is bilinear
//! or bicubic Hermite ([`Interpolation`]), and a point outside the workspace takes the
//! values of its nearest point on the border (it is clamped onto the workspace).
//!
//! # Example
//!
//! The paper's strategy-2 field: border and obstacle high, the goal low.
//!
//! ```
//! use std::sync::Arc;
//! use formation::potential::{
//!     Field, ForceLaw, Grid, LineEnd, Multigrid, SaturatedGradient, Shape, Solver, Stop,
//! };
//!
//! let mut grid = Grid::new([0.0, 10.0], [0.0, 10.0], 100, 100)?;
//! grid.fix_border(1.0)?;
//! grid.fix_shape(&Shape::rect([3.0, 4.0], [3.0, 4.0]), 1.0)?;
//! let goal = grid.fix_nearest([9.0, 9.0], 0.0)?;
//! grid.fill_free(1.0)?;
//! let report = grid.solve(Solver::Multigrid(Multigrid::default()), Stop::residual(1e-12))?;
//! assert!(report.residual < 1e-12 && report.iterations < 40);
//!
//! let field = Arc::new(Field::new(&grid));
//! let line = field.field_line([1.0, 8.0], 0.05, 50.0)?;
//! assert_eq!(line.end, LineEnd::Goal { node: goal });
//!
//! let law = SaturatedGradient::new(Arc::clone(&field), 1e5, 10.0)?;
//! let f = law.eval([4.0, 2.3]);
//! assert!(f.force[0].hypot(f.force[1]) <= 10.0 + 1e-12);
//! # Ok::<(), formation::Error>(())
//! ```
//!
//! # References
//!
//! C. I. Connolly, J. B. Burns, R. Weiss, "Path planning using Laplace's equation",
//! ICRA 1990. W. L. Briggs, V. E. Henson, S. F. McCormick, *A Multigrid Tutorial*,
//! SIAM 2000 (cycles, full weighting, red-black smoothing).

mod cg;
mod contour;
mod field;
mod force;
mod galerkin;
mod gradient;
mod grid;
mod hermite;
mod lattice;
mod multigrid;
mod shape;
mod solve;
mod stencil;
mod streamline;

pub use contour::contour;
pub use field::{Field, Interpolation};
pub use force::{EnergyGradient, ForceJet, ForceLaw, SaturatedGradient};
pub use grid::Grid;
pub use lattice::{Jet, Lattice, MAX_NODES};
pub use multigrid::{Cycle, Multigrid};
pub use shape::Shape;
pub use solve::{SolveReport, Solver, Stop};
pub use streamline::{FieldLine, LineEnd};
