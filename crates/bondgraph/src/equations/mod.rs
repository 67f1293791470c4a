//! State equations derived from a causal bond graph.
//!
//! Every bond variable becomes an expression in states, inputs, parameters and `t`,
//! computed in causal order (a topological order of the zero-order dependencies).
//! What does not come out explicitly is handled as follows:
//! - **algebraic loops** are torn: a few loop variables become unknowns `z`, the
//!   rest of the loop is expressed in them, and the loop closes in residuals
//!   `r(z) = 0`. Linear and small (up to four unknowns) loops are solved
//!   symbolically; the others stay as [`Equations::algebraic`] equations, solved
//!   numerically at evaluation;
//! - **derivative causality**: a storage element whose bond is forced has no state;
//!   its output is the time derivative of its (linear) law of the input,
//!   `e = I·ḟ` or `f = C·ė`, which brings state derivatives to the right-hand side.
//!   That gives `E(x)·ẋ = f(x, u, t)`; when the coupled block is small it is solved
//!   symbolically (two rigidly coupled masses become one state with their masses
//!   summed), otherwise `E` is kept in [`Equations::mass`].
//!
//! From the equations: the state-space matrices of linear and affine models
//! ([`Equations::affine_model`]) or of a linearisation ([`Equations::linearize`]),
//! the state at rest ([`Equations::equilibrium`]), the stored energy
//! ([`Equations::energy`]), and tapes for evaluation ([`Equations::compile`]).

mod compiled;
mod derive;
mod energy;
mod equilibrium;
pub mod integrate;
mod linear;
mod names;
mod port_hamiltonian;
mod print;
mod root;

pub use compiled::{CompileOptions, Compiled};
pub use energy::{Energy, Share};
pub use linear::{Form, LinearModel};
pub use names::Names;
pub use port_hamiltonian::{Dissipation, PortHamiltonian, PortVariable, ResistivePort, SourcePort};

use crate::causality::{Causality, Var};
use crate::error::Error;
use crate::model::{BondGraph, ElementId};
use symbolic::{Arena, ExprId};

/// Whether a state is a displacement (C, displacement sensor) or a momentum (I,
/// momentum sensor).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum StateKind {
    /// Generalised displacement `q`.
    Q,
    /// Generalised momentum `p`.
    P,
}

/// One state variable.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// `q_NAME` or `p_NAME`.
    pub name: String,
    /// The element that stores it.
    pub element: ElementId,
    /// Displacement or momentum.
    pub kind: StateKind,
    /// Its symbol.
    pub symbol: ExprId,
    /// Initial value (from the model, zero by default).
    pub initial: f64,
}

/// A named value with its symbol (parameters and inputs).
#[derive(Debug, Clone, PartialEq)]
pub struct Named {
    /// Name.
    pub name: String,
    /// Its symbol.
    pub symbol: ExprId,
}

/// An input: a symbol, and its value as an expression of `t` when the model has one.
#[derive(Debug, Clone, PartialEq)]
pub struct Input {
    /// Name.
    pub name: String,
    /// Its symbol.
    pub symbol: ExprId,
    /// Its value as an expression of `t` and parameters.
    pub value: Option<ExprId>,
}

/// An implicit algebraic equation `0 = residual`, for the unknown `unknown`.
#[derive(Debug, Clone, PartialEq)]
pub struct Algebraic {
    /// The unknown's symbol (`z_…`), a torn loop variable.
    pub unknown: ExprId,
    /// Name of the unknown.
    pub name: String,
    /// The residual, zero at the solution.
    pub residual: ExprId,
}

/// An output: a sensor's signal.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// The sensor's name.
    pub name: String,
    /// The signal as an expression.
    pub value: ExprId,
}

/// The derived equations of a bond graph.
#[derive(Debug, Clone)]
pub struct Equations {
    /// The arena every expression here lives in.
    pub arena: Arena,
    /// The model's name.
    pub name: String,
    /// The causality the equations come from.
    pub causality: Causality,
    /// Names of elements, by element index (for reports).
    pub element_names: Names,
    /// Names of bonds, by bond index.
    pub bond_names: Names,
    /// States, in element order.
    pub states: Vec<State>,
    /// Inputs, in the order declared.
    pub inputs: Vec<Input>,
    /// Parameters with their values, in the order declared.
    pub parameters: Vec<(Named, f64)>,
    /// Right-hand sides: `ẋᵢ = rhs[i]` (or `E·ẋ = rhs` when `mass` is set).
    pub rhs: Vec<ExprId>,
    /// `E(x)` as (row, column, entry), for `E·ẋ = rhs`; `None` when explicit.
    pub mass: Option<Vec<(usize, usize, ExprId)>>,
    /// Implicit algebraic equations left from loops that were not solved
    /// symbolically; `rhs` may depend on their unknowns.
    pub algebraic: Vec<Algebraic>,
    /// Sensor outputs.
    pub outputs: Vec<Output>,
    /// Effort of every bond, by bond index.
    pub efforts: Vec<ExprId>,
    /// Flow of every bond, by bond index.
    pub flows: Vec<ExprId>,
    /// What [`Equations::energy`] is built from, element by element.
    energy_terms: Vec<energy::EnergyTerm>,
    /// The energy expressions once built.
    energy: Option<Energy>,
}

impl Equations {
    /// True when `ẋ = f(x, u, t)` is explicit: no mass matrix, no implicit equation.
    pub fn is_explicit(&self) -> bool {
        self.mass.is_none() && self.algebraic.is_empty()
    }

    /// Names of the storage elements in derivative causality.
    pub fn derivative_elements(&self) -> Vec<&str> {
        self.names(&self.causality.derivative)
    }

    /// Each algebraic loop as the names of its elements.
    pub fn algebraic_loop_elements(&self) -> Vec<Vec<&str>> {
        self.causality
            .algebraic_loops
            .iter()
            .map(|l| self.names(&l.elements))
            .collect()
    }

    fn names(&self, ids: &[ElementId]) -> Vec<&str> {
        ids.iter()
            .map(|id| &self.element_names[id.index()])
            .collect()
    }

    /// The parameter values as a substitution map (symbol → number).
    pub fn parameter_values(&mut self) -> std::collections::HashMap<ExprId, ExprId> {
        let pairs: Vec<(ExprId, f64)> = self
            .parameters
            .iter()
            .map(|(p, v)| (p.symbol, *v))
            .collect();
        pairs
            .into_iter()
            .map(|(s, v)| (s, self.arena.num(v)))
            .collect()
    }

    /// Why `name`, given an initial value, is not one of these equations'
    /// states: [`Error::DerivativeState`] when it names a storage element in
    /// derivative causality (with the states its imposed variable is computed
    /// from, the states of the storage it is rigidly tied to), else
    /// [`Error::UnknownName`].
    pub fn not_a_state(&self, name: &str) -> Error {
        let element_of = |id: &ElementId| &self.element_names[id.index()];
        let own = name.strip_prefix("p_").or_else(|| name.strip_prefix("q_"));
        let derivative = self
            .causality
            .derivative
            .iter()
            .zip(&self.causality.derivative_inputs)
            .find(|(id, _)| own == Some(element_of(id)));
        let Some((id, imposed)) = derivative else {
            return Error::UnknownName {
                what: "state",
                name: name.to_string(),
            };
        };
        let value = match *imposed {
            Var::Effort(b) => self.efforts[b.index()],
            Var::Flow(b) => self.flows[b.index()],
        };
        let free = self.arena.free_symbols(value);
        Error::DerivativeState {
            state: name.to_string(),
            element: element_of(id).to_string(),
            tied_to: self
                .states
                .iter()
                .filter(|s| free.contains(&s.symbol))
                .map(|s| s.name.clone())
                .collect(),
            states: self.states.iter().map(|s| s.name.clone()).collect(),
        }
    }

    /// Initial values of the states, in order.
    pub fn initial_state(&self) -> Vec<f64> {
        self.states.iter().map(|s| s.initial).collect()
    }

    /// The state with this name.
    pub fn state(&self, name: &str) -> Option<&State> {
        self.states.iter().find(|s| s.name == name)
    }

    /// The position of the state with this name in [`Equations::states`] (and
    /// in every state vector).
    pub fn state_index(&self, name: &str) -> Option<usize> {
        self.states.iter().position(|s| s.name == name)
    }

    /// The value of `e` with the parameters at their values, the states at `x`
    /// and the inputs at `u` (both in the equations' order), at time `t`.
    ///
    /// # Errors
    /// [`crate::Error::WrongLength`] when `x` or `u` has the wrong length;
    /// [`symbolic::Error::UnboundSymbol`] (wrapped) when `e` holds another symbol
    /// (an algebraic unknown, a placeholder).
    pub fn evaluate(&self, e: ExprId, x: &[f64], u: &[f64], t: f64) -> crate::Result<f64> {
        for (what, given, expected) in [
            ("states", x.len(), self.states.len()),
            ("inputs", u.len(), self.inputs.len()),
        ] {
            if given != expected {
                return Err(crate::Error::WrongLength {
                    what: what.to_string(),
                    expected,
                    found: given,
                });
            }
        }
        let values: std::collections::HashMap<ExprId, f64> = self
            .states
            .iter()
            .map(|s| s.symbol)
            .zip(x.iter().copied())
            .chain(self.inputs.iter().map(|i| i.symbol).zip(u.iter().copied()))
            .chain(self.parameters.iter().map(|(p, v)| (p.symbol, *v)))
            .collect();
        let time = self.arena.lookup_time();
        let value = self.arena.eval(e, &|s| {
            if Some(s) == time {
                Some(t)
            } else {
                values.get(&s).copied()
            }
        })?;
        Ok(value)
    }

    /// The right-hand side of the state with this name: `d/dt name = rhs`
    /// (the row of `E·ẋ = rhs` when [`Equations::mass`] is set).
    pub fn rhs_of(&self, state: &str) -> Option<ExprId> {
        Some(self.rhs[self.state_index(state)?])
    }

    /// Parses `text`, an expression of `t` and the parameters, into the
    /// equations' arena: the value of input `input` for a simulation.
    ///
    /// # Errors
    /// [`crate::Error::InExpression`] (field `value` of `input`) when it does not
    /// parse or names anything else.
    pub fn parse_law_of_time(&mut self, input: &str, text: &str) -> crate::Result<ExprId> {
        let parameters = &self.parameters;
        self.arena
            .parse(text, &mut |a, n| {
                if n == "t" {
                    return Some(a.time());
                }
                parameters
                    .iter()
                    .find(|(p, _)| p.name == n)
                    .map(|(p, _)| p.symbol)
            })
            .map_err(|error| crate::Error::InExpression {
                element: input.to_string(),
                field: "value",
                text: text.to_string(),
                error: Box::new(error),
            })
    }
}

/// An error of the derivation of `model`, explained (what
/// [`Equations::derive`] returns): an initial value
/// the model gives to a storage element in derivative causality becomes
/// [`Error::DerivativeState`] (see [`Equations::not_a_state`]) rather than an
/// unknown state; any other error is returned as it is.
///
/// The derivation meets initial values before it has the equations that tell
/// what ties such an element, so the explanation derives the model again
/// without them, on this error's path only.
pub(crate) fn explain_initial(model: &BondGraph, error: Error) -> Error {
    match &error {
        Error::UnknownName {
            what: "state",
            name,
        } => match Equations::derive(&model.without_initial_values()) {
            Ok(eq) => eq.not_a_state(name),
            Err(_) => error,
        },
        _ => error,
    }
}
