//! Multi-robot formations as virtual bond graphs.
//!
//! A formation is a set of point robots (m·q̈ = u) held together by virtual springs
//! and dampers: a follower feels a spring-damper towards each partner, either alone
//! (unidirectional: the partner feels nothing) or shared with it (power-coupled:
//! one force, equal and opposite). A leader tracks a desired path; obstacles push
//! the robots away, through a virtual spring-damper or a harmonic potential field.
//! This crate builds one bond graph for all of it and lets the `bondgraph` core
//! derive the equations, so the control laws are *derived*, not written — and the
//! tests check them against the paper's equations.
//!
//! ```
//! use formation::metrics::Metrics;
//! use formation::scenario::Scenario;
//!
//! // The paper's strategy 1, shortened to 2 s.
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
//! let mut scenario = Scenario::from_ron(&std::fs::read_to_string(path).unwrap())?;
//! scenario.horizon = 2.0;
//! let run = formation::run::run(&scenario)?;
//! let metrics = Metrics::of(&run)?;
//! assert!(metrics.min_clearance.unwrap() > 0.0); // nobody in the square
//! assert_eq!(run.robots.len(), 6);
//! # Ok::<(), formation::Error>(())
//! ```
//!
//! # Modules
//!
//! - [`topology`]: robots, levels, links; the paper's pyramid (scheme A on the
//!   periphery and B inside, found from the links), lines, V, diamond.
//! - [`cascade`]: how much a unidirectional link amplifies its partner's motion,
//!   and the friction that keeps a deep pyramid whole.
//! - [`formation`]: a topology with masses, friction, the leader's control,
//!   obstacles, expression force laws and field forces.
//! - [`virtual_graph`]: the bond graph of a formation (the heart of the crate),
//!   composed of the component library's robots and virtual links and parts of
//!   its own (tracking, obstacle springs, force laws, fields).
//! - [`laws`]: each robot's derived control force read back in what it senses
//!   (distances, directions, velocities, the desired point), term by term with
//!   the paper's equation numbers.
//! - [`trajectory`], [`obstacle`]: desired paths; obstacle shapes, motion and the
//!   spring-damper of the paper's section 4.1.
//! - [`potential`], [`field_spec`]: harmonic potential fields on grids (Gauss–Seidel,
//!   SOR, multigrid), gradients, field lines, contours, the force laws of strategies
//!   2 and 3.
//! - [`scenario`], [`run`](mod@run), [`metrics`]: scenario files, runs, and what a run is
//!   judged by; [`energy`]: a run's virtual energy, part by part, and its
//!   power balance; [`source`]: the line and column in a scenario file that an error is
//!   about.
//!
//! A run's files — its CSV and JSON, figures, animation — and the paper's report
//! are the `report` crate's, so that this one needs no plotting library.
//!
//! # Conventions
//!
//! SI units; positions in the plane as `[x, y]`; a link is written follower ←
//! partner, its direction (cos α, sin α) points from the follower to the partner; an
//! obstacle's direction β points from the obstacle to the robot. Robot `R` has
//! states `q_R_x`, `q_R_y` (positions, from displacement sensors) and `p_R_mx`,
//! `p_R_my` (momenta); a link's spring state `q_L_F_P_k` is its elongation l − l₀.

pub mod cascade;
mod check;
pub mod energy;
pub mod error;
pub mod field_spec;
pub mod formation;
pub mod laws;
pub mod metrics;
pub mod obstacle;
pub mod potential;
pub mod run;
pub mod scenario;
pub mod source;
pub mod topology;
pub mod trajectory;
pub mod virtual_graph;

pub use error::{Error, Result};

/// A tutorial: bondkit from Rust, from a mass on a spring to a formation whose
/// derived control law is checked by hand (`docs/rust-tutorial.md`, whose code
/// runs as this module's doc tests).
#[doc = include_str!("../../../docs/rust-tutorial.md")]
pub mod tutorial {}
pub use formation::Formation;
pub use metrics::Metrics;
pub use run::{Run, run};
pub use scenario::Scenario;
pub use topology::Topology;

/// The types a formation program starts with: `use formation::prelude::*;`.
pub mod prelude {
    #[doc(no_inline)]
    pub use crate::error::{Error, Result};
    #[doc(no_inline)]
    pub use crate::formation::{ForceLaw, Formation, LeaderControl, Targets};
    #[doc(no_inline)]
    pub use crate::metrics::Metrics;
    #[doc(no_inline)]
    pub use crate::obstacle::{Motion, Obstacle, Shape, SpringDamper};
    #[doc(no_inline)]
    pub use crate::run::{Run, run};
    #[doc(no_inline)]
    pub use crate::scenario::Scenario;
    #[doc(no_inline)]
    pub use crate::topology::{self, Gains, Topology};
}
