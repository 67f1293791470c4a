//! Bond graphs: build a model, assign causality, derive its state equations.
//!
//! A bond graph describes a physical system by the power it exchanges. Elements
//! store energy (C, I), dissipate it (R), supply it (Se, Sf), convert it (TF, GY)
//! or distribute it (0- and 1-junctions); bonds between them carry an effort `e`
//! and a flow `f` whose product is power. This crate takes such a graph, decides
//! which end of each bond computes which variable (causality), and from that
//! writes every variable as an expression of the states: the state equations
//! come out with no hand derivation.
//!
//! ```
//! use bondgraph::prelude::*;
//!
//! // A series RLC circuit: one current, so one 1-junction.
//! let mut g = BondGraph::new("rlc");
//! g.parameter("R", 10.0)?;
//! g.parameter("L", 0.1)?;
//! g.parameter("C", 1e-3)?;
//! g.input("V", Some("sin(t)"))?;
//! g.add("source", ElementKind::se("V"))?;
//! g.add("loop", ElementKind::One)?;
//! g.add("resistor", ElementKind::resistance("R"))?;
//! g.add("inductor", ElementKind::inertance("L"))?;
//! g.add("capacitor", ElementKind::compliance("C"))?;
//! g.bond("source", "loop")?;
//! for element in ["resistor", "inductor", "capacitor"] {
//!     g.bond("loop", element)?;
//! }
//!
//! let mut eq = Equations::derive(&g)?;
//! let text = eq.to_text();
//! assert!(text.contains("d/dt q_capacitor = p_inductor / L"));
//! assert!(text.contains("d/dt p_inductor = V - q_capacitor / C - R * p_inductor / L"));
//!
//! // Simulated, and read by name. Driven far below its resonance (100 rad/s),
//! // the capacitor follows the source: q ≈ C·V = 1e-3·sin(t).
//! let run = eq.simulate(1.0).run()?;
//! let q = *run.state("q_capacitor").unwrap().last().unwrap();
//! assert!((q - 1e-3 * 1f64.sin()).abs() < 0.02e-3);
//! # Ok::<(), bondgraph::Error>(())
//! ```
//!
//! `docs/rust-tutorial.md` (run as the doc tests of `formation::tutorial`)
//! goes further: energy, laws composed as expressions, a formation.
//!
//! # Conventions
//!
//! - A bond points in the direction of positive power: from a source, into
//!   storage, resistors and sensors. Two-ports take port 1 as the bond pointing in
//!   and port 2 as the bond pointing out.
//! - C: q̇ = f, e = Φ(q) (linear: q/C or k·q). I: ṗ = e, f = Φ(p) (linear: p/I).
//!   R: e = Φ(f) or f = Φ⁻¹(e) (linear: e = R·f).
//! - TF with modulus m: e₁ = m·e₂ and f₂ = m·f₁. GY with modulus r: e₁ = r·f₂
//!   and e₂ = r·f₁. Both conserve power: e₁f₁ = e₂f₂.
//! - 0-junction: one effort on all bonds, Σ σ·f = 0; 1-junction: one flow, Σ σ·e = 0,
//!   with σ = +1 for bonds pointing into the junction and −1 for bonds out.
//! - Causality: a bond's *effort-setting end* computes its effort; the causal
//!   stroke is drawn at the other end. States are named `q_NAME` and `p_NAME`.
//!
//! Everything is written in the expressions of the [`symbolic`] crate (re-exported
//! here as [`symbolic`]): laws, efforts, flows and the derived right-hand sides
//! share one hash-consed arena, and compile to native machine code (feature
//! `native`, on by default) or to a register interpreter, bit-identical to each
//! other and to tree evaluation.
//!
//! # Modules
//!
//! - [`model`]: the graph, its builder API, RON model files ([`model::file`]),
//!   and components with ports, flattened into one graph, with a library of
//!   them reached by name ([`model::compose`]).
//! - [`causality`]: SCAP, with conflicts, derivative causality and algebraic loops
//!   reported as data.
//! - [`equations`]: derivation, printing (text, LaTeX), linear and affine
//!   state-space models, static equilibrium, energy, and compilation to tapes
//!   for fast evaluation.
//! - [`codegen`]: the equations as self-contained C or Rust source (the layout
//!   `bondkit derive --format c|rust` and the FMUs use).
//! - [`dot`]: Graphviz output with causal strokes.
//! - [`simulation`] (feature `solver`, on by default): `Equations::simulate`,
//!   a builder with defaults, returning a [`simulation::Trajectory`] read by name;
//!   and the derived equations as a system for the `solver` crate's integrators.
//! - [`prelude`]: the few types a program starts with.

pub mod causality;
pub mod codegen;
pub mod dot;
pub mod equations;
pub mod error;
pub mod model;
#[cfg(feature = "solver")]
pub mod simulation;

pub use error::{Error, Result};
pub use symbolic;

/// The handful of types a model-building program starts with:
/// `use bondgraph::prelude::*;`.
pub mod prelude {
    #[doc(no_inline)]
    pub use crate::equations::Equations;
    #[doc(no_inline)]
    pub use crate::error::{Error, Result};
    #[doc(no_inline)]
    pub use crate::model::{BondGraph, ElementKind};
    #[cfg(feature = "solver")]
    #[doc(no_inline)]
    pub use crate::simulation::{Method, Trajectory};
    #[doc(no_inline)]
    pub use symbolic::{Arena, ExprId};
}
