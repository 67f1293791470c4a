//! The derivation: from a causal bond graph to [`Equations`].
//!
//! A [`Deriver`] holds the state of one derivation, and each idea of it lives
//! in a file of its own:
//! - [`setup`]: symbols for parameters, states, inputs and signals, and every
//!   element expression parsed;
//! - [`order`]: the dependency graph of the bond variables and signals, walked
//!   in causal order;
//! - [`laws`]: the value of one variable from its element's constitutive law;
//! - [`derivative`]: storage elements in derivative causality, their time
//!   derivatives and the elimination of the ẋ symbols;
//! - [`tearing`]: algebraic loops torn, and solved when linear and small;
//! - [`assemble`]: the [`Equations`] put together from the computed values.

use rustc_hash::FxHashMap as HashMap;

use super::{Algebraic, Equations, Input, Named, State};
use crate::causality::{Causality, Var};
use crate::error::{ConflictReport, Error, Result};
use crate::model::{BondGraph, BondId, ElementId, ElementKind, End};
use symbolic::{Arena, ExprId};

mod assemble;
mod derivative;
mod laws;
mod order;
mod setup;
mod tearing;

use setup::Parsed;

impl Equations {
    /// Assigns causality and derives the equations of a model.
    ///
    /// # Errors
    /// Structural errors of [`BondGraph::validate`]; [`Error::CausalConflict`]
    /// naming the elements of every conflict; [`Error::InExpression`] for an
    /// expression that does not parse or names something unknown;
    /// [`Error::NonlinearDerivative`] for a nonlinear storage element in
    /// derivative causality; [`Error::NoInputDerivative`] when derivative
    /// causality needs the derivative of an input that has no expression of `t`.
    pub fn derive(model: &BondGraph) -> Result<Equations> {
        model.validate()?;
        let causality = Causality::assign(model);
        if !causality.conflicts.is_empty() {
            return Err(conflict_error(model, &causality));
        }
        let mut d =
            Deriver::new(model, causality, None).map_err(|e| super::explain_initial(model, e))?;
        d.compute_variables()?;
        d.finish()
    }
}

/// Symbols that a port derivation puts in place of element outputs, so that
/// the junction structure can be read off the derived expressions as
/// coefficients (see [`crate::equations::PortHamiltonian`]).
pub(crate) struct PortSymbols {
    /// Per element index: the symbol its output becomes (a storage element's
    /// co-energy, a source's port value, a resistor's output), or `None` to
    /// keep its law.
    pub outputs: Vec<Option<ExprId>>,
    /// Per sensor: its signal from the ordinary derivation, so that modulations
    /// stay functions of the state and do not see the port symbols.
    pub signals: HashMap<ElementId, ExprId>,
}

/// What a port derivation yields: every expression in the arena it was given.
pub(crate) struct PortDerivation {
    pub arena: Arena,
    /// `ẋ`, explicit in the port symbols, the states and `t` (derivative
    /// causality eliminated).
    pub rhs: Vec<ExprId>,
    pub efforts: Vec<ExprId>,
    pub flows: Vec<ExprId>,
    /// Unknowns of loops left implicit; `mass` when derivative causality was not
    /// eliminated symbolically. Either means there is no explicit form.
    pub algebraic: Vec<Algebraic>,
    pub mass: bool,
}

/// Derives `model` again, in `arena` (the arena of its [`Equations`], which
/// holds every symbol and registered function already), with the outputs of
/// the elements `ports` names replaced by their symbols.
pub(crate) fn derive_ports(
    model: &BondGraph,
    causality: Causality,
    arena: Arena,
    ports: PortSymbols,
) -> Result<PortDerivation> {
    let mut d = Deriver::new(model, causality, Some(arena))?;
    d.ports = Some(ports);
    d.compute_variables()?;
    let eq = d.finish()?;
    Ok(PortDerivation {
        arena: eq.arena,
        rhs: eq.rhs,
        efforts: eq.efforts,
        flows: eq.flows,
        algebraic: eq.algebraic,
        mass: eq.mass.is_some(),
    })
}

fn conflict_error(model: &BondGraph, causality: &Causality) -> Error {
    let name = |id: ElementId| model.element(id).name.clone();
    Error::CausalConflict {
        conflicts: causality
            .conflicts
            .iter()
            .map(|c| ConflictReport {
                kind: c.kind,
                at: name(c.at),
                at_type: model.element(c.at).kind.type_name(),
                bond: model.bond_data(c.bond).name.clone(),
                involved: c.involved.iter().map(|&e| name(e)).collect(),
            })
            .collect(),
    }
}

/// A node of the dependency graph: a bond variable or a sensor's signal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Node {
    Var(Var),
    Signal(ElementId),
}

/// Something per node, in one vector: each bond's effort and flow, then each
/// element's signal. Bonds and elements are numbered densely, and values are
/// looked up far more often than anything else during a derivation.
struct PerNode<T> {
    bonds: usize,
    slots: Vec<Option<T>>,
}

impl<T: Copy> PerNode<T> {
    fn new(model: &BondGraph) -> Self {
        let bonds = model.bond_count();
        Self {
            bonds,
            slots: vec![None; 2 * bonds + model.element_count()],
        }
    }

    fn slot(&self, node: Node) -> usize {
        match node {
            Node::Var(Var::Effort(b)) => 2 * b.index(),
            Node::Var(Var::Flow(b)) => 2 * b.index() + 1,
            Node::Signal(e) => 2 * self.bonds + e.index(),
        }
    }

    fn get(&self, node: Node) -> Option<T> {
        self.slots[self.slot(node)]
    }

    fn insert(&mut self, node: Node, value: T) {
        let i = self.slot(node);
        self.slots[i] = Some(value);
    }
}

/// One derivation under way: the model, its causality, and what has been
/// computed so far.
struct Deriver<'m> {
    model: &'m BondGraph,
    causality: Causality,
    arena: Arena,
    states: Vec<State>,
    /// Per element (by index): its state, if it has one.
    state_of: Vec<Option<usize>>,
    parameters: Vec<(Named, f64)>,
    inputs: Vec<Input>,
    signal_symbol: HashMap<ElementId, ExprId>,
    /// Parsed expressions of each element, by field; signals still symbolic.
    parsed: Parsed,
    /// Computed value of every node.
    value: PerNode<ExprId>,
    /// Signal symbol → its value, for substitution into element expressions.
    signal_value: HashMap<ExprId, ExprId>,
    /// Symbols standing for state derivatives (derivative causality).
    state_derivative: Vec<ExprId>,
    algebraic: Vec<Algebraic>,
    local_e: ExprId,
    local_f: ExprId,
    local_q: ExprId,
    local_p: ExprId,
    /// Each junction's strong bond, once looked up.
    strong_bond: HashMap<ElementId, (BondId, End)>,
    /// Set for a port derivation only.
    ports: Option<PortSymbols>,
}

impl Deriver<'_> {
    /// The bond variable an effort or flow sensor reads (integrating sensors read
    /// their own state).
    fn measured(&self, sensor: ElementId) -> Option<Var> {
        let (b, _) = self.model.bonds_at(sensor)[0];
        match self.model.element(sensor).kind {
            ElementKind::EffortSensor => Some(Var::Effort(b)),
            ElementKind::FlowSensor => Some(Var::Flow(b)),
            _ => None,
        }
    }

    fn store(&mut self, node: Node, v: ExprId) {
        self.value.insert(node, v);
        if let Node::Signal(s) = node {
            self.signal_value.insert(self.signal_symbol[&s], v);
        }
    }

    fn get(&self, var: Var) -> ExprId {
        self.value
            .get(Node::Var(var))
            .expect("computed before it is read")
    }

    /// An element expression with the signals it uses replaced by their values.
    fn expression(&mut self, id: ElementId, field: &'static str) -> ExprId {
        let e = self.parsed.get(id, field);
        self.arena.substitute(e, &self.signal_value)
    }

    fn with_local(&mut self, e: ExprId, local: ExprId, value: ExprId) -> ExprId {
        let map = HashMap::from_iter([(local, value)]);
        self.arena.substitute(e, &map)
    }
}
