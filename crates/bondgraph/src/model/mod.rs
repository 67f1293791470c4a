//! The bond graph itself: elements, bonds, parameters, inputs and initial values,
//! with a builder API that reports mistakes as errors.

pub mod compose;
mod element;
pub mod file;

pub(crate) use element::CausalRole;
pub use element::Element;

pub use element::{CLaw, ElementKind, End, ILaw, Law, RLaw};

use petgraph::graph::{DiGraph, EdgeIndex, NodeIndex};

use crate::error::{Error, Result};
use symbolic::{Arena, ExprId, SymbolKind};

/// Handle of an element in a [`BondGraph`].
pub type ElementId = NodeIndex<u32>;
/// Handle of a bond in a [`BondGraph`].
pub type BondId = EdgeIndex<u32>;

/// A bond: carries one effort and one flow; it points in the direction of positive
/// power (from `source` to `target` in the graph).
#[derive(Debug, Clone, PartialEq)]
pub struct Bond {
    /// Name, `b1`, `b2`, … unless given.
    pub name: String,
    /// Causality fixed by the user: which end sets the effort.
    pub effort_by: Option<End>,
}

/// A function of numbers that laws may call by name (a field lookup, a table),
/// with the names of its partial derivatives (functions registered too) so that
/// Jacobians can be formed. Registered with [`BondGraph::function`].
#[derive(Clone)]
pub struct ExternalFunction {
    /// Name used in expressions.
    pub name: String,
    /// Number of arguments.
    pub arity: usize,
    /// The numeric body.
    pub eval: symbolic::ExternalEval,
    /// For each argument, the name of the function giving the partial derivative
    /// with respect to it (`None`: not differentiable there).
    pub partials: Vec<Option<String>>,
}

impl std::fmt::Debug for ExternalFunction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExternalFunction")
            .field("name", &self.name)
            .field("arity", &self.arity)
            .field("partials", &self.partials)
            .finish_non_exhaustive()
    }
}

/// A bond graph model.
///
/// # Example
/// ```
/// use bondgraph::model::{BondGraph, ElementKind};
/// let mut g = BondGraph::new("mass-spring-damper");
/// g.parameter("m", 2.0)?;
/// g.parameter("k", 50.0)?;
/// g.parameter("b", 3.0)?;
/// g.input("F", Some("sin(t)"))?;
/// g.add("force", ElementKind::se("F"))?;
/// g.add("v", ElementKind::One)?;
/// g.add("mass", ElementKind::inertance("m"))?;
/// g.add("spring", ElementKind::stiffness("k"))?;
/// g.add("damper", ElementKind::resistance("b"))?;
/// g.bond("force", "v")?;
/// g.bond("v", "mass")?;
/// g.bond("v", "spring")?;
/// g.bond("v", "damper")?;
/// assert_eq!(g.bond_count(), 4);
/// # Ok::<(), bondgraph::Error>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct BondGraph {
    name: String,
    graph: DiGraph<Element, Bond>,
    by_name: NameIndex<ElementId>,
    bond_by_name: NameIndex<BondId>,
    /// Per element (by index): its bonds, kept as they are added because
    /// causality and derivation ask for them at every step.
    adjacency: Vec<Bonds>,
    parameters: Vec<(String, f64)>,
    inputs: Vec<(String, Option<String>)>,
    initial: Vec<(String, f64)>,
    /// The states given initial values, to refuse a second value quickly.
    initial_names: rustc_hash::FxHashSet<String>,
    functions: Vec<ExternalFunction>,
    /// Where laws given as expressions ([`Law::Expr`]) live; the derivation
    /// starts from a copy of it, so their handles stay valid there.
    arena: Arena,
    /// Where the instances of a flattened model are ([`compose`]).
    spans: Vec<compose::InstanceSpan>,
}

/// The bonds at an element, with the end the element is at, in the order
/// added: kept inline for up to four bonds (most elements have one, two or
/// three).
type Bonds = smallvec::SmallVec<[(BondId, End); 4]>;

/// Handles by name, where the names live in the graph itself: the index holds
/// only handles, so a name is stored (and allocated) once. Each handle carries
/// 32 bits of its name's hash, so that growing the table and passing over
/// entries that merely share a bucket read no names.
#[derive(Debug, Clone)]
struct NameIndex<Id> {
    table: hashbrown::HashTable<(Id, u32)>,
}

impl<Id> Default for NameIndex<Id> {
    fn default() -> Self {
        Self {
            table: hashbrown::HashTable::new(),
        }
    }
}

/// The 32 bits of a name's hash that the index keeps.
fn name_key(name: &str) -> u32 {
    use std::hash::BuildHasher;
    (rustc_hash::FxBuildHasher.hash_one(name) >> 32) as u32
}

/// The table's hash of a kept key, spread over all 64 bits (the table takes
/// its buckets from the low bits and its tags from the high ones).
fn spread(key: u32) -> u64 {
    u64::from(key).wrapping_mul(0x9e37_79b9_7f4a_7c15)
}

impl<Id: Copy> NameIndex<Id> {
    fn get<'a>(&self, name: &str, name_of: impl Fn(Id) -> &'a String) -> Option<Id> {
        let key = name_key(name);
        self.table
            .find(spread(key), |&(id, k)| k == key && name_of(id) == name)
            .map(|&(id, _)| id)
    }

    /// Adds `id`, whose name is not in the index yet.
    fn insert(&mut self, id: Id, name: &str) {
        let key = name_key(name);
        self.table
            .insert_unique(spread(key), (id, key), |&(_, k)| spread(k));
    }
}

impl BondGraph {
    /// An empty model.
    pub fn new(name: &str) -> Self {
        BondGraph {
            name: name.to_string(),
            ..Default::default()
        }
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The arena of the model's expression laws.
    pub fn arena(&self) -> &Arena {
        &self.arena
    }

    /// The arena to build expression laws in, from [`BondGraph::symbol`],
    /// [`BondGraph::local`], `t` and numbers:
    ///
    /// ```
    /// use bondgraph::prelude::*;
    ///
    /// let mut g = BondGraph::new("hardening spring");
    /// g.parameter("k", 4.0)?;
    /// g.add("v", ElementKind::One)?;
    /// g.add("mass", ElementKind::inertance("1"))?;
    /// // e = k·q³, composed rather than written.
    /// let (k, q) = (g.symbol("k")?, g.local("q")?);
    /// let a = g.arena_mut();
    /// let three = a.num(3.0);
    /// let cube = a.pow(q, three);
    /// let law = a.mul(k, cube);
    /// g.add("spring", ElementKind::C(bondgraph::model::CLaw::Effort(law.into())))?;
    /// g.bond("v", "mass")?;
    /// g.bond("v", "spring")?;
    ///
    /// let eq = Equations::derive(&g)?;
    /// let rhs = eq.rhs_of("p_mass").unwrap();
    /// assert_eq!(eq.arena.to_text(rhs), "-k * q_spring^3");
    /// # Ok::<(), bondgraph::Error>(())
    /// ```
    pub fn arena_mut(&mut self) -> &mut Arena {
        &mut self.arena
    }

    /// The symbol a law uses for `name`: a parameter or input declared so far,
    /// the signal of a sensor, or the state `q_NAME` / `p_NAME` of a storage
    /// element added so far (a state the element loses to derivative
    /// causality is reported when the model is derived).
    ///
    /// # Errors
    /// [`Error::UnknownName`] for any other name.
    pub fn symbol(&mut self, name: &str) -> Result<ExprId> {
        let kind = if self.parameters.iter().any(|(p, _)| p == name) {
            SymbolKind::Parameter
        } else if self.inputs.iter().any(|(u, _)| u == name) {
            SymbolKind::Input
        } else if self
            .element_id(name)
            .is_ok_and(|id| self.element(id).kind.is_sensor())
        {
            SymbolKind::Signal
        } else if self.is_state_name(name) {
            SymbolKind::State
        } else {
            return Err(Error::UnknownName {
                what: "parameter, input, signal or state",
                name: name.to_string(),
            });
        };
        Ok(self.arena.symbol(kind, name))
    }

    /// True when `name` is `q_X` or `p_X` for an element `X` that has such a
    /// state.
    fn is_state_name(&self, name: &str) -> bool {
        let Some((prefix, element)) = name.split_once('_') else {
            return false;
        };
        self.element_id(element)
            .is_ok_and(|id| self.element(id).kind.state_prefix() == Some(prefix))
    }

    /// An element's own variable in an expression law: `q` (a C's
    /// displacement), `p` (an I's momentum), `e` and `f` (an R's effort and
    /// flow).
    ///
    /// # Errors
    /// [`Error::UnknownName`] for any other name.
    pub fn local(&mut self, name: &str) -> Result<ExprId> {
        match name {
            "q" | "p" | "e" | "f" => Ok(self.arena.placeholder(name)),
            _ => Err(Error::UnknownName {
                what: "local variable (q, p, e or f)",
                name: name.to_string(),
            }),
        }
    }

    /// Adds an element.
    ///
    /// # Errors
    /// [`Error::InvalidName`] unless the name is an identifier (letters, digits,
    /// `_`, not starting with a digit), [`Error::ReservedName`] for `t` (time),
    /// [`Error::DuplicateName`] when taken.
    pub fn add(&mut self, name: &str, kind: ElementKind) -> Result<ElementId> {
        check_identifier(name)?;
        if self.element_id(name).is_ok() {
            return Err(Error::DuplicateName {
                what: "element",
                name: name.to_string(),
            });
        }
        let id = self.graph.add_node(Element {
            name: name.to_string(),
            kind,
        });
        self.by_name.insert(id, name);
        self.adjacency.push(Bonds::new());
        Ok(id)
    }

    /// Adds a bond pointing from `from` to `to` (the direction of positive power).
    ///
    /// # Errors
    /// [`Error::UnknownElement`] for a name not added yet, [`Error::SelfBond`] for a
    /// bond from an element to itself.
    pub fn bond(&mut self, from: &str, to: &str) -> Result<BondId> {
        let name = format!("b{}", self.graph.edge_count() + 1);
        self.bond_named(&name, from, to)
    }

    /// Adds a bond with a name of your choice.
    ///
    /// # Errors
    /// As [`BondGraph::bond`], and [`Error::DuplicateName`] when a bond has that name.
    pub fn bond_named(&mut self, name: &str, from: &str, to: &str) -> Result<BondId> {
        let a = self.element_id(from)?;
        let b = self.element_id(to)?;
        if a == b {
            return Err(Error::SelfBond {
                element: from.to_string(),
            });
        }
        let graph = &self.graph;
        if self.bond_by_name.get(name, |b| &graph[b].name).is_some() {
            return Err(Error::DuplicateName {
                what: "bond",
                name: name.to_string(),
            });
        }
        let id = self.graph.add_edge(
            a,
            b,
            Bond {
                name: name.to_string(),
                effort_by: None,
            },
        );
        self.bond_by_name.insert(id, name);
        self.adjacency[a.index()].push((id, End::From));
        self.adjacency[b.index()].push((id, End::To));
        Ok(id)
    }

    /// Fixes the causality of a bond: `end` is the end that sets its effort.
    pub fn fix_causality(&mut self, bond: BondId, end: End) -> Result<()> {
        match self.graph.edge_weight_mut(bond) {
            Some(b) => {
                b.effort_by = Some(end);
                Ok(())
            }
            None => Err(Error::UnknownBond {
                name: format!("#{}", bond.index()),
            }),
        }
    }

    /// Declares a parameter with its value.
    ///
    /// # Errors
    /// [`Error::InvalidName`] or [`Error::ReservedName`], [`Error::DuplicateName`], or [`Error::NonFinite`] for
    /// a NaN or infinite value.
    pub fn parameter(&mut self, name: &str, value: f64) -> Result<()> {
        check_identifier(name)?;
        if !value.is_finite() {
            return Err(Error::NonFinite {
                name: name.to_string(),
            });
        }
        if self.parameters.iter().any(|(n, _)| n == name) {
            return Err(Error::DuplicateName {
                what: "parameter",
                name: name.to_string(),
            });
        }
        self.parameters.push((name.to_string(), value));
        Ok(())
    }

    /// Changes the value of a declared parameter.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<()> {
        if !value.is_finite() {
            return Err(Error::NonFinite {
                name: name.to_string(),
            });
        }
        match self.parameters.iter_mut().find(|(n, _)| n == name) {
            Some(slot) => {
                slot.1 = value;
                Ok(())
            }
            None => Err(Error::UnknownName {
                what: "parameter",
                name: name.to_string(),
            }),
        }
    }

    /// Declares an input, optionally with its value as an expression of `t` (so that
    /// the model alone can be simulated).
    pub fn input(&mut self, name: &str, value: Option<&str>) -> Result<()> {
        check_identifier(name)?;
        if self.inputs.iter().any(|(n, _)| n == name) {
            return Err(Error::DuplicateName {
                what: "input",
                name: name.to_string(),
            });
        }
        self.inputs
            .push((name.to_string(), value.map(str::to_string)));
        Ok(())
    }

    /// Registers a function that laws may call. Partials name other registered
    /// functions (registered before or after); they are checked when the model
    /// is derived.
    ///
    /// # Errors
    /// [`Error::InvalidName`] or [`Error::ReservedName`], [`Error::DuplicateName`], or [`Error::WrongLength`] when
    /// `partials` does not have one entry per argument.
    pub fn function(&mut self, function: ExternalFunction) -> Result<()> {
        check_identifier(&function.name)?;
        if self.functions.iter().any(|f| f.name == function.name) {
            return Err(Error::DuplicateName {
                what: "function",
                name: function.name,
            });
        }
        if function.partials.len() != function.arity {
            return Err(Error::WrongLength {
                what: format!("partial derivatives of `{}`", function.name),
                expected: function.arity,
                found: function.partials.len(),
            });
        }
        self.functions.push(function);
        Ok(())
    }

    /// Registered functions, in the order registered.
    pub fn functions(&self) -> &[ExternalFunction] {
        &self.functions
    }

    /// Sets the initial value of a state (`q_spring`, `p_mass`); states not set
    /// start at zero. The name is checked when the equations are derived.
    pub fn initial(&mut self, state: &str, value: f64) -> Result<()> {
        if !value.is_finite() {
            return Err(Error::NonFinite {
                name: state.to_string(),
            });
        }
        if !self.initial_names.insert(state.to_string()) {
            return Err(Error::DuplicateName {
                what: "initial value",
                name: state.to_string(),
            });
        }
        self.initial.push((state.to_string(), value));
        Ok(())
    }

    /// The same model with no initial values given.
    pub(crate) fn without_initial_values(&self) -> BondGraph {
        BondGraph {
            initial: Vec::new(),
            initial_names: Default::default(),
            ..self.clone()
        }
    }

    /// The element with this name.
    pub fn element_id(&self, name: &str) -> Result<ElementId> {
        self.by_name
            .get(name, |id| &self.graph[id].name)
            .ok_or_else(|| Error::UnknownElement {
                name: name.to_string(),
            })
    }

    /// The element behind a handle.
    pub fn element(&self, id: ElementId) -> &Element {
        &self.graph[id]
    }

    /// The bond behind a handle.
    pub fn bond_data(&self, id: BondId) -> &Bond {
        &self.graph[id]
    }

    /// The elements a bond goes from and to.
    pub fn bond_ends(&self, id: BondId) -> (ElementId, ElementId) {
        self.graph
            .edge_endpoints(id)
            .expect("bond handles come from this graph")
    }

    /// The element at one end of a bond.
    pub fn bond_end(&self, id: BondId, end: End) -> ElementId {
        let (a, b) = self.bond_ends(id);
        match end {
            End::From => a,
            End::To => b,
        }
    }

    /// Every element, in the order added.
    pub fn elements(&self) -> impl Iterator<Item = (ElementId, &Element)> {
        self.graph
            .node_indices()
            .map(move |id| (id, &self.graph[id]))
    }

    /// Every bond, in the order added.
    pub fn bonds(&self) -> impl Iterator<Item = (BondId, &Bond)> {
        self.graph
            .edge_indices()
            .map(move |id| (id, &self.graph[id]))
    }

    /// Bonds at an element with the end the element is at, in the order added.
    ///
    /// # Panics
    /// On a handle that is not of this model.
    pub fn bonds_at(&self, id: ElementId) -> &[(BondId, End)] {
        &self.adjacency[id.index()]
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.graph.node_count()
    }

    /// Number of bonds.
    pub fn bond_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// Parameters with their values, in the order declared.
    pub fn parameters(&self) -> &[(String, f64)] {
        &self.parameters
    }

    /// Inputs with their optional expressions of `t`, in the order declared.
    pub fn inputs(&self) -> &[(String, Option<String>)] {
        &self.inputs
    }

    /// Initial values given for states.
    pub fn initial_values(&self) -> &[(String, f64)] {
        &self.initial
    }

    /// The instances a flattened model was built of, outer ones before the
    /// parts inside them; empty for a model written flat.
    pub fn instance_spans(&self) -> &[compose::InstanceSpan] {
        &self.spans
    }

    /// The underlying petgraph graph (nodes are elements, edges bonds).
    pub fn graph(&self) -> &DiGraph<Element, Bond> {
        &self.graph
    }

    /// Checks the structure: bond counts per element, bond directions at one-ports
    /// and two-ports.
    ///
    /// # Errors
    /// [`Error::PortCount`] for an element with the wrong number of bonds (a
    /// junction needs two or more), [`Error::BondDirection`] for a source whose bond
    /// points into it, a storage, resistor or sensor whose bond points away, or a
    /// two-port without exactly one bond in (port 1) and one out (port 2).
    pub fn validate(&self) -> Result<()> {
        for (id, el) in self.elements() {
            let bonds = self.bonds_at(id);
            let ok = match el.kind.ports() {
                Some(n) => bonds.len() == n,
                None => bonds.len() >= 2,
            };
            if !ok {
                return Err(Error::PortCount {
                    element: el.name.clone(),
                    kind: el.kind.type_name(),
                    expected: match el.kind.ports() {
                        Some(n) => n.to_string(),
                        None => "at least 2".to_string(),
                    },
                    found: bonds.len(),
                });
            }
            let direction_error = |bond: BondId, points: &'static str| Error::BondDirection {
                element: el.name.clone(),
                bond: self.graph[bond].name.clone(),
                expected: points,
            };
            match el.kind.ports() {
                Some(1) => {
                    let (bond, end) = bonds[0];
                    if el.kind.is_source() && end != End::From {
                        return Err(direction_error(bond, "away from the source"));
                    }
                    if !el.kind.is_source() && end != End::To {
                        return Err(direction_error(bond, "into the element"));
                    }
                }
                Some(2) => {
                    let ins = bonds.iter().filter(|(_, e)| *e == End::To).count();
                    if ins != 1 {
                        return Err(direction_error(
                            bonds[0].0,
                            "one bond in (port 1) and one out (port 2)",
                        ));
                    }
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// The two bonds of a two-port, as (port 1 = the bond in, port 2 = the bond out).
    pub(crate) fn two_port_bonds(&self, id: ElementId) -> (BondId, BondId) {
        let bonds = self.bonds_at(id);
        let p1 = bonds.iter().find(|(_, e)| *e == End::To).map(|(b, _)| *b);
        let p2 = bonds.iter().find(|(_, e)| *e == End::From).map(|(b, _)| *b);
        (
            p1.expect("validated two-port has a bond in"),
            p2.expect("validated two-port has a bond out"),
        )
    }
}

/// Names become parts of state names and expressions, so they must be identifiers.
pub(crate) fn check_identifier(name: &str) -> Result<()> {
    let mut chars = name.chars();
    let ok = match chars.next() {
        Some(c) if c.is_ascii_alphabetic() || c == '_' => {
            chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        }
        _ => false,
    };
    match (ok, name) {
        (true, "t") => Err(Error::ReservedName {
            name: name.to_string(),
        }),
        (true, _) => Ok(()),
        (false, _) => Err(Error::InvalidName {
            name: name.to_string(),
        }),
    }
}

impl ElementKind {
    /// Effort source with this effort.
    pub fn se(effort: impl Into<Law>) -> Self {
        ElementKind::Se {
            effort: effort.into(),
        }
    }
    /// Flow source with this flow.
    pub fn sf(flow: impl Into<Law>) -> Self {
        ElementKind::Sf { flow: flow.into() }
    }
    /// Modulated effort source.
    pub fn mse(effort: impl Into<Law>) -> Self {
        ElementKind::MSe {
            effort: effort.into(),
        }
    }
    /// Modulated flow source.
    pub fn msf(flow: impl Into<Law>) -> Self {
        ElementKind::MSf { flow: flow.into() }
    }
    /// Linear C with compliance C (e = q/C).
    pub fn compliance(c: impl Into<Law>) -> Self {
        ElementKind::C(CLaw::Compliance(c.into()))
    }
    /// Linear C with stiffness k (e = k·q).
    pub fn stiffness(k: impl Into<Law>) -> Self {
        ElementKind::C(CLaw::Stiffness(k.into()))
    }
    /// Linear I with inertance I (f = p/I).
    pub fn inertance(i: impl Into<Law>) -> Self {
        ElementKind::I(ILaw::Inertance(i.into()))
    }
    /// Linear R with resistance R (e = R·f).
    pub fn resistance(r: impl Into<Law>) -> Self {
        ElementKind::R(RLaw::Resistance(r.into()))
    }
    /// Transformer with modulus m.
    pub fn tf(m: impl Into<Law>) -> Self {
        ElementKind::TF { modulus: m.into() }
    }
    /// Modulated transformer.
    pub fn mtf(m: impl Into<Law>) -> Self {
        ElementKind::MTF { modulus: m.into() }
    }
    /// Gyrator with modulus r.
    pub fn gy(r: impl Into<Law>) -> Self {
        ElementKind::GY { modulus: r.into() }
    }
    /// Modulated gyrator.
    pub fn mgy(r: impl Into<Law>) -> Self {
        ElementKind::MGY { modulus: r.into() }
    }
}
