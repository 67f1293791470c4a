//! The derivation: from a causal bond graph to [`Equations`].

use rustc_hash::FxHashMap as HashMap;

use petgraph::algo::{TarjanScc, tarjan_scc};
use petgraph::graph::{DiGraph, NodeIndex};

use super::energy::{EnergyTerm, StorageLaw};
use super::{Algebraic, Equations, Input, Named, Output, State, StateKind};
use crate::causality::{Causality, Var};
use crate::error::{ConflictReport, Error, Result};
use crate::model::{BondGraph, CLaw, ElementId, ElementKind, End, ILaw, RLaw};
use symbolic::linsolve::{self, MAX_SYMBOLIC};
use symbolic::{Arena, ExprId, SymbolKind};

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
        let mut d = Deriver::new(model, causality)?;
        d.compute_variables()?;
        d.finish()
    }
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

/// The parsed expressions of the elements' fields (signals still symbolic),
/// element after element in one vector.
#[derive(Default)]
struct Parsed {
    /// Where each element's fields begin, by element index.
    starts: Vec<usize>,
    fields: Vec<(&'static str, ExprId)>,
}

impl Parsed {
    /// Begins the fields of `id`, the next element in index order.
    fn start(&mut self, id: ElementId) {
        debug_assert_eq!(id.index(), self.starts.len());
        self.starts.push(self.fields.len());
    }

    fn push(&mut self, field: &'static str, e: ExprId) {
        self.fields.push((field, e));
    }

    fn get(&self, id: ElementId, field: &str) -> ExprId {
        let i = id.index();
        let end = self.starts.get(i + 1).copied().unwrap_or(self.fields.len());
        self.fields[self.starts[i]..end]
            .iter()
            .find(|(f, _)| *f == field)
            .map(|&(_, e)| e)
            .expect("every field of an element is parsed")
    }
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
}

impl<'m> Deriver<'m> {
    fn new(model: &'m BondGraph, causality: Causality) -> Result<Self> {
        // A mass–spring chain derives to 1.7 nodes per element and bond; room
        // for twice that spares most models the growing of the arena.
        let mut arena = Arena::with_capacity(2 * (model.element_count() + model.bond_count()));
        register_functions(&mut arena, model)?;
        let mut parameters = Vec::new();
        for (name, value) in model.parameters() {
            let symbol = arena.symbol(SymbolKind::Parameter, name);
            parameters.push((
                Named {
                    name: name.clone(),
                    symbol,
                },
                *value,
            ));
        }
        // States: storage in integral causality, and integrating sensors.
        let mut states = Vec::new();
        let mut state_of = vec![None; model.element_count()];
        let mut signal_symbol = HashMap::default();
        for (id, el) in model.elements() {
            if let Some(prefix) = el.kind.state_prefix()
                && !causality.derivative.contains(&id)
            {
                let name = format!("{prefix}_{}", el.name);
                let symbol = arena.symbol(SymbolKind::State, &name);
                state_of[id.index()] = Some(states.len());
                states.push(State {
                    name,
                    element: id,
                    kind: if prefix == "q" {
                        StateKind::Q
                    } else {
                        StateKind::P
                    },
                    symbol,
                    initial: 0.0,
                });
            }
            if el.kind.is_sensor() {
                let symbol = arena.symbol(SymbolKind::Signal, &el.name);
                signal_symbol.insert(id, symbol);
            }
        }
        set_initial_values(model, &mut states)?;
        // Inputs: their values may use parameters and `t` only.
        let param_names: HashMap<&str, ExprId> = parameters
            .iter()
            .map(|(p, _): &(Named, f64)| (p.name.as_str(), p.symbol))
            .collect();
        let mut inputs = Vec::new();
        for (name, value) in model.inputs() {
            let symbol = arena.symbol(SymbolKind::Input, name);
            let value = match value {
                Some(text) => Some(parse_in(
                    &mut arena,
                    text,
                    &|n| param_names.get(n).copied(),
                    name,
                    "value",
                )?),
                None => None,
            };
            inputs.push(Input {
                name: name.clone(),
                symbol,
                value,
            });
        }
        drop(param_names);
        let globals = global_names(
            model,
            &parameters,
            &states,
            &state_of,
            &signal_symbol,
            &inputs,
        )?;
        // Locals of element laws: `q`/`p` are the element's own state, `e`/`f` its
        // bond's effort and flow (placeholders, substituted at use).
        let local_e = arena.placeholder("e");
        let local_f = arena.placeholder("f");
        let mut parsed = Parsed::default();
        for (id, el) in model.elements() {
            parsed.start(id);
            let own_state = state_of[id.index()].map(|i| states[i].symbol);
            for (field, text) in el.kind.expressions() {
                let lookup = |n: &str| match n {
                    "q" if matches!(el.kind, ElementKind::C(_)) => own_state,
                    "p" if matches!(el.kind, ElementKind::I(_)) => own_state,
                    "e" if matches!(el.kind, ElementKind::R(_)) => Some(local_e),
                    "f" if matches!(el.kind, ElementKind::R(_)) => Some(local_f),
                    _ => globals.get(n).copied(),
                };
                let e = parse_in(&mut arena, text, &lookup, &el.name, field)?;
                parsed.push(field, e);
            }
        }
        Ok(Deriver {
            model,
            causality,
            arena,
            states,
            state_of,
            parameters,
            inputs,
            signal_symbol,
            parsed,
            value: PerNode::new(model),
            signal_value: HashMap::default(),
            state_derivative: Vec::new(),
            algebraic: Vec::new(),
            local_e,
            local_f,
        })
    }

    /// Computes every bond variable and signal in causal order.
    fn compute_variables(&mut self) -> Result<()> {
        let (deps, nodes) = self.dependency_graph();
        // Tarjan yields components in reverse topological order. Kept in one
        // buffer (most components are single nodes), then taken inputs first.
        let (mut flat, mut ends) = (Vec::new(), Vec::new());
        TarjanScc::new().run(&deps, |scc| {
            flat.extend_from_slice(scc);
            ends.push(flat.len());
        });
        for c in (0..ends.len()).rev() {
            let scc = &flat[if c == 0 { 0 } else { ends[c - 1] }..ends[c]];
            if scc.len() == 1 {
                let node = nodes[scc[0].index()];
                let v = self.formula(node)?;
                self.store(node, v);
            } else {
                let members: Vec<Node> = scc.iter().map(|i| nodes[i.index()]).collect();
                self.solve_loop(&deps, &nodes, scc, &members)?;
            }
        }
        Ok(())
    }

    /// Edges point from what a node is computed from to the node.
    fn dependency_graph(&self) -> (DiGraph<(), ()>, Vec<Node>) {
        let model = self.model;
        let mut nodes: Vec<Node> = Vec::new();
        let mut index: PerNode<NodeIndex> = PerNode::new(model);
        let mut g: DiGraph<(), ()> = DiGraph::new();
        let mut node = |g: &mut DiGraph<(), ()>, n: Node| {
            index.get(n).unwrap_or_else(|| {
                nodes.push(n);
                let i = g.add_node(());
                index.insert(n, i);
                i
            })
        };
        for (b, _) in model.bonds() {
            node(&mut g, Node::Var(Var::Effort(b)));
            node(&mut g, Node::Var(Var::Flow(b)));
        }
        let sensor_of: HashMap<ExprId, ElementId> =
            self.signal_symbol.iter().map(|(&e, &s)| (s, e)).collect();
        for (id, el) in model.elements() {
            // Without sensors there is no signal to look for.
            let fields = if sensor_of.is_empty() {
                Vec::new()
            } else {
                el.kind.expressions()
            };
            let signals_used: Vec<ElementId> = fields
                .iter()
                .flat_map(|(field, _)| {
                    let e = self.parsed.get(id, field);
                    self.arena.free_symbols(e)
                })
                .filter_map(|s| sensor_of.get(&s).copied())
                .collect();
            for (out, ins) in self.causality.dependencies(model, id) {
                let o = node(&mut g, Node::Var(out));
                for i in ins {
                    let i = node(&mut g, Node::Var(i));
                    g.add_edge(i, o, ());
                }
                for &s in &signals_used {
                    let s = node(&mut g, Node::Signal(s));
                    g.add_edge(s, o, ());
                }
            }
            if el.kind.is_sensor() {
                let s = node(&mut g, Node::Signal(id));
                if let Some(var) = self.measured(id) {
                    let v = node(&mut g, Node::Var(var));
                    g.add_edge(v, s, ());
                }
            }
        }
        (g, nodes)
    }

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

    /// The value of one node from the values of the nodes it depends on.
    fn formula(&mut self, node: Node) -> Result<ExprId> {
        let var = match node {
            Node::Signal(s) => {
                return Ok(match self.measured(s) {
                    Some(var) => self.get(var),
                    None => self.states[self.state_of[s.index()].expect("a state")].symbol,
                });
            }
            Node::Var(var) => var,
        };
        let model = self.model;
        let id = self.causality.computed_by(model, var);
        let kind = &model.element(id).kind;
        let a = &mut self.arena;
        let own_state = self.state_of[id.index()].map(|i| self.states[i].symbol);
        Ok(match kind {
            ElementKind::Se { .. } | ElementKind::MSe { .. } => self.expression(id, "effort"),
            ElementKind::Sf { .. } | ElementKind::MSf { .. } => self.expression(id, "flow"),
            ElementKind::EffortSensor
            | ElementKind::FlowSensor
            | ElementKind::DisplacementSensor
            | ElementKind::MomentumSensor => a.num(0.0),
            ElementKind::C(law) => match own_state {
                Some(q) => match law {
                    CLaw::Compliance(_) => {
                        let c = self.expression(id, "compliance");
                        self.arena.div(q, c)
                    }
                    CLaw::Stiffness(_) => {
                        let k = self.expression(id, "stiffness");
                        self.arena.mul(k, q)
                    }
                    CLaw::Effort(_) => self.expression(id, "effort"),
                },
                None => {
                    // Derivative causality: q = C·e, f = d/dt (C·e).
                    let e = self.get(Var::Effort(var.bond()));
                    let q = match law {
                        CLaw::Compliance(_) => {
                            let c = self.expression(id, "compliance");
                            self.arena.mul(c, e)
                        }
                        CLaw::Stiffness(_) => {
                            let k = self.expression(id, "stiffness");
                            self.arena.div(e, k)
                        }
                        CLaw::Effort(_) => return Err(self.nonlinear_derivative(id)),
                    };
                    self.time_derivative(q, id)?
                }
            },
            ElementKind::I(law) => match own_state {
                Some(p) => match law {
                    ILaw::Inertance(_) => {
                        let m = self.expression(id, "inertance");
                        self.arena.div(p, m)
                    }
                    ILaw::Flow(_) => self.expression(id, "flow"),
                },
                None => {
                    // Derivative causality: p = I·f, e = d/dt (I·f).
                    let f = self.get(Var::Flow(var.bond()));
                    let p = match law {
                        ILaw::Inertance(_) => {
                            let m = self.expression(id, "inertance");
                            self.arena.mul(m, f)
                        }
                        ILaw::Flow(_) => return Err(self.nonlinear_derivative(id)),
                    };
                    self.time_derivative(p, id)?
                }
            },
            ElementKind::R(law) => self.resistor(id, law, var)?,
            ElementKind::TF { .. } | ElementKind::MTF { .. } => {
                let m = self.expression(id, "modulus");
                let (p1, p2) = model.two_port_bonds(id);
                match var {
                    // e₁ = m·e₂, f₂ = m·f₁, or their inverses.
                    Var::Effort(b) if b == p1 => {
                        let e2 = self.get(Var::Effort(p2));
                        self.arena.mul(m, e2)
                    }
                    Var::Effort(_) => {
                        let e1 = self.get(Var::Effort(p1));
                        self.arena.div(e1, m)
                    }
                    Var::Flow(b) if b == p2 => {
                        let f1 = self.get(Var::Flow(p1));
                        self.arena.mul(m, f1)
                    }
                    Var::Flow(_) => {
                        let f2 = self.get(Var::Flow(p2));
                        self.arena.div(f2, m)
                    }
                }
            }
            ElementKind::GY { .. } | ElementKind::MGY { .. } => {
                let r = self.expression(id, "modulus");
                let (p1, p2) = model.two_port_bonds(id);
                match var {
                    // e₁ = r·f₂, e₂ = r·f₁, or their inverses.
                    Var::Effort(b) if b == p1 => {
                        let f2 = self.get(Var::Flow(p2));
                        self.arena.mul(r, f2)
                    }
                    Var::Effort(_) => {
                        let f1 = self.get(Var::Flow(p1));
                        self.arena.mul(r, f1)
                    }
                    Var::Flow(b) if b == p2 => {
                        let e1 = self.get(Var::Effort(p1));
                        self.arena.div(e1, r)
                    }
                    Var::Flow(_) => {
                        let e2 = self.get(Var::Effort(p2));
                        self.arena.div(e2, r)
                    }
                }
            }
            ElementKind::Zero | ElementKind::One => self.junction(id, var),
        })
    }

    /// A junction's output: the common variable, or the signed sum on the strong bond.
    fn junction(&mut self, id: ElementId, var: Var) -> ExprId {
        let model = self.model;
        let zero = matches!(model.element(id).kind, ElementKind::Zero);
        let bonds = model.bonds_at(id);
        // The strong bond imposes the common variable (effort at 0, flow at 1).
        let strong = bonds
            .iter()
            .copied()
            .find(|&(b, end)| (self.causality.effort_by(b) == end) != zero)
            .expect("a causal junction has a strong bond");
        let common = |b| if zero { Var::Effort(b) } else { Var::Flow(b) };
        let summed = |b| if zero { Var::Flow(b) } else { Var::Effort(b) };
        if var != summed(strong.0) {
            return self.get(common(strong.0));
        }
        // Σ σ_b x_b = 0 with σ = +1 for bonds pointing in; solve for the strong one.
        let sign = |end: End| if end == End::To { 1.0 } else { -1.0 };
        let mut terms = Vec::with_capacity(bonds.len() - 1);
        for &(b, end) in bonds.iter().filter(|(b, _)| *b != strong.0) {
            let s = self.arena.num(-sign(strong.1) * sign(end));
            let x = self.get(summed(b));
            terms.push(self.arena.mul(s, x));
        }
        self.arena.sum(&terms)
    }

    /// A resistor's output in its causality; a law given only the other way round
    /// becomes an implicit equation.
    fn resistor(&mut self, id: ElementId, law: &RLaw, var: Var) -> Result<ExprId> {
        let b = var.bond();
        let (explicit, implicit) = match var {
            Var::Effort(_) => (
                match law {
                    RLaw::Resistance(_) => None,
                    RLaw::Effort(_) | RLaw::Both { .. } => Some("effort"),
                    RLaw::Flow(_) => None,
                },
                matches!(law, RLaw::Flow(_)).then_some("flow"),
            ),
            Var::Flow(_) => (
                match law {
                    RLaw::Resistance(_) => None,
                    RLaw::Flow(_) | RLaw::Both { .. } => Some("flow"),
                    RLaw::Effort(_) => None,
                },
                matches!(law, RLaw::Effort(_)).then_some("effort"),
            ),
        };
        if let RLaw::Resistance(_) = law {
            let r = self.expression(id, "resistance");
            return Ok(match var {
                Var::Effort(_) => {
                    let f = self.get(Var::Flow(b));
                    self.arena.mul(r, f)
                }
                Var::Flow(_) => {
                    let e = self.get(Var::Effort(b));
                    self.arena.div(e, r)
                }
            });
        }
        let (input, local_in, local_out) = match var {
            Var::Effort(_) => (self.get(Var::Flow(b)), self.local_f, self.local_e),
            Var::Flow(_) => (self.get(Var::Effort(b)), self.local_e, self.local_f),
        };
        if let Some(field) = explicit {
            let law = self.expression(id, field);
            return Ok(self.with_local(law, local_in, input));
        }
        // Only the inverse law is known: the output is an unknown z with
        // 0 = input − law(z).
        let field = implicit.expect("a resistor law is one of the forms");
        let name = format!(
            "z_{}_{}",
            if matches!(var, Var::Effort(_)) {
                "e"
            } else {
                "f"
            },
            self.model.element(id).name
        );
        let z = self.arena.symbol(SymbolKind::Signal, &name);
        let law = self.expression(id, field);
        let law_at_z = self.with_local(law, local_out, z);
        let residual = self.arena.sub(input, law_at_z);
        self.algebraic.push(Algebraic {
            unknown: z,
            name,
            residual,
        });
        Ok(z)
    }

    fn nonlinear_derivative(&self, id: ElementId) -> Error {
        Error::NonlinearDerivative {
            element: self.model.element(id).name.clone(),
        }
    }

    /// d/dt of an expression of states, inputs and `t`: Σ ∂e/∂xⱼ·ẋⱼ + ∂e/∂t +
    /// Σ ∂e/∂u·u̇, with ẋⱼ as symbols to be solved for later.
    fn time_derivative(&mut self, e: ExprId, element: ElementId) -> Result<ExprId> {
        if self.state_derivative.is_empty() {
            let syms: Vec<ExprId> = self
                .states
                .iter()
                .map(|s| format!("d_{}", s.name))
                .collect::<Vec<_>>()
                .iter()
                .map(|n| self.arena.placeholder(n))
                .collect();
            self.state_derivative = syms;
        }
        let mut terms = Vec::new();
        let free = self.arena.free_symbols(e);
        for j in 0..self.states.len() {
            let x = self.states[j].symbol;
            if free.binary_search(&x).is_ok() {
                let d = self.arena.diff(e, x)?;
                terms.push(self.arena.mul(d, self.state_derivative[j]));
            }
        }
        let t = self.arena.time();
        terms.push(self.arena.diff(e, t)?);
        for k in 0..self.inputs.len() {
            let u = self.inputs[k].symbol;
            if free.binary_search(&u).is_err() {
                continue;
            }
            let Some(value) = self.inputs[k].value else {
                return Err(Error::NoInputDerivative {
                    input: self.inputs[k].name.clone(),
                    element: self.model.element(element).name.clone(),
                });
            };
            let du = self.arena.diff(value, t)?;
            let d = self.arena.diff(e, u)?;
            terms.push(self.arena.mul(d, du));
        }
        if let Some(z) = self
            .algebraic
            .iter()
            .find(|z| free.binary_search(&z.unknown).is_ok())
        {
            return Err(Error::NonlinearDerivative {
                element: format!("{} (through {})", self.model.element(element).name, z.name),
            });
        }
        Ok(self.arena.sum(&terms))
    }

    /// Tears an algebraic loop, expresses it in the torn variables and solves it
    /// symbolically when linear and small; otherwise leaves implicit equations.
    fn solve_loop(
        &mut self,
        deps: &DiGraph<(), ()>,
        nodes: &[Node],
        scc: &[NodeIndex],
        members: &[Node],
    ) -> Result<()> {
        let torn = self.choose_tears(deps, scc, members);
        let mut unknowns = Vec::new();
        for &t in &torn {
            let name = format!("z_{}", self.node_name(t));
            let z = self.arena.symbol(SymbolKind::Signal, &name);
            unknowns.push((z, name));
            self.store(t, z);
        }
        // With the tears cut, the rest of the loop is acyclic.
        let order = acyclic_order(deps, nodes, scc, &torn);
        for n in &order {
            let v = self.formula(*n)?;
            self.store(*n, v);
        }
        let mut residuals = Vec::new();
        for (&t, (z, _)) in torn.iter().zip(&unknowns) {
            let v = self.formula(t)?;
            residuals.push(self.arena.sub(v, *z));
        }
        let zs: Vec<ExprId> = unknowns.iter().map(|(z, _)| *z).collect();
        let solved = if zs.len() <= MAX_SYMBOLIC {
            match linsolve::linear_form(&mut self.arena, &residuals, &zs)? {
                Some((jac, r0)) => {
                    let rhs: Vec<ExprId> = r0.iter().map(|&r| self.arena.neg(r)).collect();
                    linsolve::solve(&mut self.arena, jac, rhs)
                }
                None => None,
            }
        } else {
            None
        };
        match solved {
            Some(values) => {
                let map: HashMap<ExprId, ExprId> = zs.iter().copied().zip(values).collect();
                for n in order.iter().chain(&torn) {
                    let v = self.value.get(*n).expect("solved by the loop");
                    let v = self.arena.substitute(v, &map);
                    self.store(*n, v);
                }
            }
            None => {
                for ((z, name), residual) in unknowns.into_iter().zip(residuals) {
                    self.algebraic.push(Algebraic {
                        unknown: z,
                        name,
                        residual,
                    });
                }
            }
        }
        Ok(())
    }

    /// Greedy tearing: cut the member with the most loop edges until no cycle is left.
    fn choose_tears(
        &self,
        deps: &DiGraph<(), ()>,
        scc: &[NodeIndex],
        members: &[Node],
    ) -> Vec<Node> {
        let members_set: std::collections::HashSet<NodeIndex> = scc.iter().copied().collect();
        let mut torn: Vec<NodeIndex> = Vec::new();
        loop {
            let inside = |i: &NodeIndex| members_set.contains(i) && !torn.contains(i);
            let sub = deps.filter_map(
                |i, _| inside(&i).then_some(i),
                |e, _| {
                    let (a, b) = deps.edge_endpoints(e)?;
                    (inside(&a) && inside(&b)).then_some(())
                },
            );
            let Some(cycle) = tarjan_scc(&sub).into_iter().find(|c| c.len() > 1) else {
                break;
            };
            let best = cycle
                .iter()
                .max_by_key(|&&i| {
                    let deg = |d| sub.neighbors_directed(i, d).count();
                    (
                        deg(petgraph::Direction::Incoming) * deg(petgraph::Direction::Outgoing),
                        std::cmp::Reverse(i.index()),
                    )
                })
                .expect("a cycle has members");
            torn.push(sub[*best]);
        }
        torn.iter()
            .map(|t| {
                members[scc
                    .iter()
                    .position(|s| s == t)
                    .expect("torn nodes are members")]
            })
            .collect()
    }

    fn node_name(&self, node: Node) -> String {
        match node {
            Node::Var(Var::Effort(b)) => format!("e_{}", self.model.bond_data(b).name),
            Node::Var(Var::Flow(b)) => format!("f_{}", self.model.bond_data(b).name),
            Node::Signal(s) => self.model.element(s).name.clone(),
        }
    }

    /// State derivatives, derivative causality solved, outputs collected.
    fn finish(mut self) -> Result<Equations> {
        let model = self.model;
        let mut rhs: Vec<ExprId> = self
            .states
            .iter()
            .map(|s| {
                let (b, _) = model.bonds_at(s.element)[0];
                match s.kind {
                    StateKind::Q => self.get(Var::Flow(b)),
                    StateKind::P => self.get(Var::Effort(b)),
                }
            })
            .collect();
        let (mass, solved) = self.eliminate_state_derivatives(&mut rhs)?;
        // Where derivative causality was solved, bond variables and signals lose
        // their ẋ placeholders too.
        let resolved = |d: &mut Self, e: ExprId| match &solved {
            Some(map) => d.arena.substitute(e, map),
            None => e,
        };
        let mut outputs = Vec::new();
        for (id, el) in model.elements() {
            if el.kind.is_sensor() {
                let signal = self
                    .value
                    .get(Node::Signal(id))
                    .expect("every signal is computed");
                let value = resolved(&mut self, signal);
                outputs.push(Output {
                    name: el.name.clone(),
                    value,
                });
            }
        }
        let mut efforts = Vec::with_capacity(model.bond_count());
        let mut flows = Vec::with_capacity(model.bond_count());
        for (b, _) in model.bonds() {
            let e = self.get(Var::Effort(b));
            efforts.push(resolved(&mut self, e));
            let f = self.get(Var::Flow(b));
            flows.push(resolved(&mut self, f));
        }
        let energy_terms = self.energy_terms();
        Ok(Equations {
            name: model.name().to_string(),
            element_names: model.elements().map(|(_, e)| e.name.as_str()).collect(),
            bond_names: model.bonds().map(|(_, b)| b.name.as_str()).collect(),
            arena: self.arena,
            causality: self.causality,
            states: self.states,
            inputs: self.inputs,
            parameters: self.parameters,
            rhs,
            mass,
            algebraic: self.algebraic,
            outputs,
            efforts,
            flows,
            energy_terms,
            energy: None,
        })
    }

    /// What the energy bookkeeping needs of each element: its bond, and for
    /// linear storage its parameter and own state. The expressions are built
    /// only when asked for ([`Equations::energy`]).
    fn energy_terms(&mut self) -> Vec<EnergyTerm> {
        let model = self.model;
        let mut terms = Vec::new();
        for (id, el) in model.elements() {
            let Some(&(b, _)) = model.bonds_at(id).first() else {
                continue;
            };
            let bond = b.index();
            let own = self.state_of[id.index()].map(|i| self.states[i].symbol);
            let (law, field) = match &el.kind {
                ElementKind::C(CLaw::Compliance(_)) => (StorageLaw::Compliance, "compliance"),
                ElementKind::C(CLaw::Stiffness(_)) => (StorageLaw::Stiffness, "stiffness"),
                ElementKind::I(ILaw::Inertance(_)) => (StorageLaw::Inertance, "inertance"),
                ElementKind::C(_) | ElementKind::I(_) => {
                    terms.push(EnergyTerm::NonlinearStorage);
                    continue;
                }
                ElementKind::R(_) => {
                    terms.push(EnergyTerm::Resistor { bond });
                    continue;
                }
                kind if kind.is_source() => {
                    terms.push(EnergyTerm::Source { bond });
                    continue;
                }
                _ => continue,
            };
            let parameter = self.expression(id, field);
            terms.push(EnergyTerm::Storage {
                law,
                parameter,
                own,
                bond,
            });
        }
        terms
    }

    /// `ẋ = F(x, ẋ)` is linear in the ẋ symbols: `(1 − ∂F/∂ẋ)·ẋ = F(x, 0)`.
    /// Solved symbolically when the coupled block is small (then the map from
    /// each ẋ symbol to its solution is returned); otherwise `E` is returned.
    #[allow(clippy::type_complexity)]
    fn eliminate_state_derivatives(
        &mut self,
        rhs: &mut [ExprId],
    ) -> Result<(
        Option<Vec<(usize, usize, ExprId)>>,
        Option<HashMap<ExprId, ExprId>>,
    )> {
        let dx = self.state_derivative.clone();
        if dx.is_empty() {
            return Ok((None, None));
        }
        let n = rhs.len();
        let zero = self.arena.num(0.0);
        let at_zero: HashMap<ExprId, ExprId> = dx.iter().map(|&d| (d, zero)).collect();
        // Coupled block: rows with ẋ terms and the states they name.
        let dx_index: HashMap<ExprId, usize> =
            dx.iter().enumerate().map(|(j, &d)| (d, j)).collect();
        let mut block: Vec<usize> = Vec::new();
        let mut coupling: HashMap<(usize, usize), ExprId> = HashMap::default();
        for (i, &f) in rhs.iter().enumerate() {
            let free = self.arena.free_symbols(f);
            for j in free.iter().filter_map(|s| dx_index.get(s).copied()) {
                let c = self.arena.diff(f, dx[j])?;
                coupling.insert((i, j), c);
                block.extend([i, j]);
            }
        }
        block.sort_unstable();
        block.dedup();
        for r in rhs.iter_mut() {
            *r = self.arena.substitute(*r, &at_zero);
        }
        // E = 1 − ∂F/∂ẋ, entry by entry.
        let one = self.arena.num(1.0);
        let entry = |arena: &mut Arena, i: usize, j: usize| {
            let diagonal = if i == j { one } else { zero };
            match coupling.get(&(i, j)) {
                Some(&c) => arena.sub(diagonal, c),
                None => diagonal,
            }
        };
        if block.len() <= MAX_SYMBOLIC {
            let a: Vec<Vec<ExprId>> = block
                .iter()
                .map(|&i| {
                    block
                        .iter()
                        .map(|&j| entry(&mut self.arena, i, j))
                        .collect()
                })
                .collect();
            let b: Vec<ExprId> = block.iter().map(|&i| rhs[i]).collect();
            if let Some(x) = linsolve::solve(&mut self.arena, a, b) {
                for (k, &i) in block.iter().enumerate() {
                    rhs[i] = x[k];
                }
                let solved = dx.iter().copied().zip(rhs.iter().copied()).collect();
                return Ok((None, Some(solved)));
            }
        }
        let mut positions: Vec<(usize, usize)> = (0..n)
            .map(|i| (i, i))
            .chain(coupling.keys().copied())
            .collect();
        positions.sort_unstable();
        positions.dedup();
        let entries = positions
            .into_iter()
            .map(|(i, j)| (i, j, entry(&mut self.arena, i, j)))
            .collect();
        Ok((Some(entries), None))
    }
}

/// Topological order of the loop's members other than the torn ones.
fn acyclic_order(
    deps: &DiGraph<(), ()>,
    nodes: &[Node],
    scc: &[NodeIndex],
    torn: &[Node],
) -> Vec<Node> {
    let members: std::collections::HashSet<NodeIndex> = scc.iter().copied().collect();
    let is_torn = |i: NodeIndex| torn.contains(&nodes[i.index()]);
    let inside = |i: NodeIndex| members.contains(&i) && !is_torn(i);
    let sub = deps.filter_map(
        |i, _| inside(i).then_some(i),
        |e, _| {
            let (a, b) = deps.edge_endpoints(e)?;
            (inside(a) && inside(b)).then_some(())
        },
    );
    let order = petgraph::algo::toposort(&sub, None).expect("tearing leaves no cycle");
    order.into_iter().map(|i| nodes[sub[i].index()]).collect()
}

/// Registers the model's external functions, then links each to its partials.
fn register_functions(arena: &mut Arena, model: &BondGraph) -> Result<()> {
    for f in model.functions() {
        arena.register_external(&f.name, f.arity, f.eval.clone())?;
    }
    for f in model.functions() {
        let id = arena.external_by_name(&f.name).expect("registered above");
        for (arg, partial) in f.partials.iter().enumerate() {
            let Some(partial) = partial else { continue };
            let p = arena
                .external_by_name(partial)
                .ok_or_else(|| Error::UnknownName {
                    what: "function",
                    name: partial.clone(),
                })?;
            arena.set_partial(id, arg, p)?;
        }
    }
    Ok(())
}

/// Parses an element's expression, wrapping errors with the element and field.
/// The initial values the model gives, by state name.
fn set_initial_values(model: &BondGraph, states: &mut [State]) -> Result<()> {
    if model.initial_values().is_empty() {
        return Ok(());
    }
    let index: HashMap<&str, usize> = states
        .iter()
        .enumerate()
        .map(|(i, s)| (s.name.as_str(), i))
        .collect();
    let mut initial = vec![0.0; states.len()];
    for (name, value) in model.initial_values() {
        match index.get(name.as_str()) {
            Some(&i) => initial[i] = *value,
            None => {
                return Err(Error::UnknownName {
                    what: "state",
                    name: name.clone(),
                });
            }
        }
    }
    for (s, v) in states.iter_mut().zip(initial) {
        s.initial = v;
    }
    Ok(())
}

/// Every name an element law may use (parameters, states, signals, inputs),
/// with its symbol; the first name given twice is an error.
fn global_names<'a>(
    model: &'a BondGraph,
    parameters: &'a [(Named, f64)],
    states: &'a [State],
    state_of: &[Option<usize>],
    signal_symbol: &HashMap<ElementId, ExprId>,
    inputs: &'a [Input],
) -> Result<HashMap<&'a str, ExprId>> {
    let mut globals = HashMap::default();
    globals.reserve(parameters.len() + states.len() + signal_symbol.len() + inputs.len());
    let params = parameters.iter().map(|(p, _)| (p.name.as_str(), p.symbol));
    let elements = model.elements().flat_map(|(id, el)| {
        let state = state_of[id.index()].map(|i| (states[i].name.as_str(), states[i].symbol));
        let signal = signal_symbol.get(&id).map(|&s| (el.name.as_str(), s));
        state.into_iter().chain(signal)
    });
    let ins = inputs.iter().map(|u| (u.name.as_str(), u.symbol));
    for (name, symbol) in params.chain(elements).chain(ins) {
        if globals.insert(name, symbol).is_some() {
            return Err(Error::DuplicateName {
                what: "name",
                name: name.to_string(),
            });
        }
    }
    Ok(globals)
}

fn parse_in(
    arena: &mut Arena,
    text: &str,
    lookup: &dyn Fn(&str) -> Option<ExprId>,
    element: &str,
    field: &'static str,
) -> Result<ExprId> {
    arena
        .parse(text, &mut |a: &mut Arena, name: &str| {
            if name == "t" {
                Some(a.time())
            } else {
                lookup(name)
            }
        })
        .map_err(|error| Error::InExpression {
            element: element.to_string(),
            field,
            text: text.to_string(),
            error: Box::new(error),
        })
}
