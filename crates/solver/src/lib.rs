//! ODE and index-1 DAE integrators for systems `M(t, x) · x' = f(t, x)`.
//!
//! The crate knows nothing of where a system comes from: implement [`System`]
//! (dimension and right-hand side, optionally an analytic Jacobian and a mass
//! matrix), pick [`Options`], and either drive an [`Integrator`] step by step
//! or call one of the drivers [`solve`] (every accepted step) and
//! [`solve_at`] (states at requested times, from the dense output).
//!
//! ```
//! use solver::{Method, Options, System, solve_at};
//!
//! /// x'' = -ω² x as a first-order system.
//! struct Oscillator { omega: f64 }
//!
//! impl System for Oscillator {
//!     fn dim(&self) -> usize { 2 }
//!     fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
//!         dx[0] = x[1];
//!         dx[1] = -self.omega * self.omega * x[0];
//!     }
//! }
//!
//! let sys = Oscillator { omega: 2.0 };
//! let opts = Options::new(Method::Dopri5).rtol(1e-9).atol(1e-12);
//! let times = [0.0, 0.5, 1.0, 10.0];
//! let sol = solve_at(&sys, 0.0, &[1.0, 0.0], &times, opts)?;
//! for (t, x) in sol.t.iter().zip(&sol.x) {
//!     assert!((x[0] - (2.0 * t).cos()).abs() < 1e-7);
//! }
//! assert!(sol.stats.steps > 0);
//! # Ok::<(), solver::Error>(())
//! ```
//!
//! # Picking a method
//!
//! * [`Method::Dopri5`] (the default): Dormand–Prince 5(4), adaptive. The
//!   choice for non-stiff problems; it needs no Jacobian.
//! * [`Method::Rodas4`]: a stiffly accurate Rosenbrock method of order 4.
//!   Use it when Dormand–Prince takes many rejected or tiny steps (widely
//!   separated time constants: chemistry, stiff springs, electrical
//!   networks with small parasitics), and for DAEs. Each step factorises a
//!   `dim × dim` matrix, so provide [`System::jacobian`] for speed on larger
//!   systems; otherwise it is formed by finite differences (`dim` extra
//!   right-hand-side evaluations per step). A large system that gives its
//!   Jacobian's pattern ([`System::jacobian_pattern`]) is factorised sparse,
//!   in memory linear in the pattern's entries; without one Rodas4 takes at
//!   most [`MAX_DENSE_STATES`] states. The sparse factorisation's time grows
//!   with the pattern's fill: for a chain about linearly, for a
//!   two-dimensional mesh of `n` states (a deep formation) about as `n^1.5`
//!   per step, so a large model that is not stiff runs far faster with
//!   Dormand–Prince. [`Stats::lu_entries`] shows the factors' size.
//! * [`Method::Rk4`]: classical Runge–Kutta on fixed steps
//!   ([`Options::fixed_step`]), for reproducible fixed-rate simulation.
//!
//! All three give dense output, used for [`solve_at`] and for locating
//! [`Event`]s (zero crossings of `g(t, x)`, optionally terminal).
//!
//! # Mass matrices
//!
//! The system is `M · x' = f(t, x)`; [`System::mass`] says whether `M` is the
//! identity (the default), constant, or state-dependent, and
//! [`System::mass_matrix`] fills it in. A singular `M` makes zero rows
//! algebraic equations `0 = f_i(t, x)`: an index-1 DAE, which only
//! [`Method::Rodas4`] accepts. The initial state must be consistent (satisfy
//! the algebraic equations). A state-dependent `M` is evaluated at the start
//! of each step and held fixed over it, which is only first-order accurate in
//! the variation of `M` (see [`Mass::StateDependent`]).
//!
//! # Large systems
//!
//! The explicit methods work on blocks of states (the constant `BLOCK` of
//! `scheme.rs`, 256) that stay in the processor's first-level cache across a
//! step's stages, and form dense output only when it is asked for. From
//! `HALVES_MIN` states (same file, 2¹⁵ = 32 768) they hand their vector
//! work to [`System::in_halves`] in two halves: a system that owns a second
//! thread runs them at once (bondgraph's compiled formation models do), with
//! the same bits as one after the other.
//!
//! Integration runs forward in time (`t_end > t0`). Failures are reported as
//! an [`Error`] carrying the time at which they occurred; nothing panics on
//! bad input.

mod any_scheme;
mod control;
mod dopri5;
mod error;
mod event;
mod integrator;
mod options;
mod rk4;
mod rodas;
mod scheme;
mod solution;
mod stats;
mod system;

pub use error::{Error, Time};
pub use event::{Direction, Event};
pub use integrator::{Integrator, StepOutcome};
pub use options::{Atol, Method, Options};
pub use rodas::{MAX_DENSE_STATES, SPARSE_FROM_STATES};
pub use solution::{
    DECIMALS, EventRecord, MAX_OUTPUT_TIMES, Solution, output_times, solve, solve_at,
};
pub use stats::Stats;
pub use system::{Mass, System};
