//! Causality assignment by the sequential causality assignment procedure (SCAP).
//!
//! Every bond carries an effort and a flow; causality says which end computes which.
//! A bond's *effort-setting end* computes its effort and receives its flow; the
//! causal stroke is drawn at the other end (the end the effort acts on).
//!
//! The procedure, one step at a time, propagating each choice through junctions and
//! two-ports before the next:
//! 1. bonds whose causality the user fixed;
//! 2. sources and sensors (fixed causality);
//! 3. storage, one element at a time, in preferred (integral) causality: a C sets
//!    the effort, an I the flow;
//! 4. resistors not yet reached (they set the flow: e = R·f becomes the input side);
//! 5. any bond still open, arbitrarily.
//!
//! What comes out is data ([`Causality`]): the effort-setting end of every bond,
//! storage left in derivative causality, conflicts with the elements involved, and
//! algebraic loops (zero-order causal paths) with their bonds and elements.
//!
//! # Complexity
//! Linear in the number of bonds for assignment (each bond is set once and each
//! element is revisited only when one of its bonds is set); loop detection is one
//! Tarjan pass over the variable dependency graph.

use std::collections::VecDeque;

use petgraph::algo::tarjan_scc;
use petgraph::graph::DiGraph;

use crate::model::{BondGraph, BondId, CausalRole, ElementId, End};

/// A bond variable: the effort or the flow of one bond.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Var {
    /// The effort of a bond.
    Effort(BondId),
    /// The flow of a bond.
    Flow(BondId),
}

impl Var {
    /// The bond the variable belongs to.
    pub fn bond(self) -> BondId {
        match self {
            Var::Effort(b) | Var::Flow(b) => b,
        }
    }
}

pub use crate::error::ConflictKind;

/// One causal conflict.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Conflict {
    /// What went wrong.
    pub kind: ConflictKind,
    /// The element where the two demands met.
    pub at: ElementId,
    /// The bond on which they met.
    pub bond: BondId,
    /// The elements whose demands collided (sources, storage, or the junction
    /// itself), without repeats.
    pub involved: Vec<ElementId>,
}

/// A zero-order causal path closing on itself: variables that depend on each other
/// algebraically, with no storage in between.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AlgebraicLoop {
    /// The variables on the loop, sorted.
    pub variables: Vec<Var>,
    /// The bonds on the loop, sorted, without repeats.
    pub bonds: Vec<BondId>,
    /// The elements that compute those variables, sorted, without repeats.
    pub elements: Vec<ElementId>,
}

/// The result of causality assignment.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Causality {
    effort_by: Vec<End>,
    /// Storage elements (C, I) left in derivative causality, in the order added.
    pub derivative: Vec<ElementId>,
    /// For each element of `derivative`, in the same order, the variable its
    /// bond imposes on it (the flow of an I, the effort of a C): what its
    /// would-be state follows from.
    pub derivative_inputs: Vec<Var>,
    /// Bonds whose causality was an arbitrary choice (steps 4 and 5).
    pub arbitrary: Vec<BondId>,
    /// Conflicts; empty for a well-posed model.
    pub conflicts: Vec<Conflict>,
    /// Algebraic loops.
    pub algebraic_loops: Vec<AlgebraicLoop>,
}

impl Causality {
    /// Runs SCAP on a validated model (see [`BondGraph::validate`]).
    pub fn assign(graph: &BondGraph) -> Causality {
        let mut scap = Scap::new(graph);
        scap.run();
        let effort_by: Vec<End> = scap
            .assigned
            .iter()
            .map(|a| a.unwrap_or(End::From))
            .collect();
        let mut causality = Causality {
            effort_by,
            derivative: Vec::new(),
            derivative_inputs: Vec::new(),
            arbitrary: scap.arbitrary,
            conflicts: scap.conflicts,
            algebraic_loops: Vec::new(),
        };
        for (id, el) in graph.elements() {
            let Some(&at) = graph.bonds_at(id).first() else {
                continue;
            };
            let sets_effort = causality.effort_by(at.0) == at.1;
            let derivative = match el.kind.causal_role() {
                CausalRole::PrefersEffort => !sets_effort,
                CausalRole::PrefersFlow => sets_effort,
                _ => false,
            };
            if derivative {
                causality.derivative.push(id);
                causality.derivative_inputs.push(causality.received(at));
            }
        }
        if causality.conflicts.is_empty() {
            causality.algebraic_loops = find_loops(graph, &causality);
        }
        causality
    }

    /// The end that sets the effort of `bond`.
    pub fn effort_by(&self, bond: BondId) -> End {
        self.effort_by[bond.index()]
    }

    /// The element that computes `var`.
    pub fn computed_by(&self, graph: &BondGraph, var: Var) -> ElementId {
        match var {
            Var::Effort(b) => graph.bond_end(b, self.effort_by(b)),
            Var::Flow(b) => graph.bond_end(b, self.effort_by(b).other()),
        }
    }

    /// What the element at `end` of bond `b` computes there: the effort when
    /// it sets it, else the flow.
    fn computed(&self, (b, end): (BondId, End)) -> Var {
        if self.effort_by(b) == end {
            Var::Effort(b)
        } else {
            Var::Flow(b)
        }
    }

    /// What the element at `end` of bond `b` receives there: the other one.
    fn received(&self, (b, end): (BondId, End)) -> Var {
        if self.effort_by(b) == end {
            Var::Flow(b)
        } else {
            Var::Effort(b)
        }
    }

    /// True when the model is well posed: no conflict.
    pub fn is_well_posed(&self) -> bool {
        self.conflicts.is_empty()
    }

    /// The variables an element computes, each with the variables it is computed
    /// from (zero-order dependencies only: storage in integral causality and
    /// sources depend on nothing here).
    pub fn dependencies(&self, graph: &BondGraph, element: ElementId) -> Vec<(Var, Vec<Var>)> {
        let bonds = graph.bonds_at(element);
        let out = |at| self.computed(at);
        let inp = |at| self.received(at);
        match graph.element(element).kind.causal_role() {
            CausalRole::SetsEffort | CausalRole::SetsFlow => vec![(out(bonds[0]), vec![])],
            CausalRole::PrefersEffort | CausalRole::PrefersFlow => {
                let derivative = self.derivative.contains(&element);
                let deps = if derivative {
                    vec![inp(bonds[0])]
                } else {
                    vec![]
                };
                vec![(out(bonds[0]), deps)]
            }
            CausalRole::Free => vec![(out(bonds[0]), vec![inp(bonds[0])])],
            CausalRole::Transformer | CausalRole::Gyrator => {
                let (a, b) = (bonds[0], bonds[1]);
                vec![(out(a), vec![inp(b)]), (out(b), vec![inp(a)])]
            }
            CausalRole::ZeroJunction | CausalRole::OneJunction => {
                // The strong bond is the one whose output is the sum; its input is
                // the common variable every other bond outputs.
                let strong = bonds
                    .iter()
                    .copied()
                    .find(|&(b, end)| {
                        let sets_effort = self.effort_by(b) == end;
                        match graph.element(element).kind.causal_role() {
                            CausalRole::ZeroJunction => !sets_effort,
                            _ => sets_effort,
                        }
                    })
                    .unwrap_or(bonds[0]);
                let others: Vec<_> = bonds.iter().copied().filter(|&x| x != strong).collect();
                let mut v = vec![(out(strong), others.iter().map(|&x| inp(x)).collect())];
                v.extend(others.iter().map(|&x| (out(x), vec![inp(strong)])));
                v
            }
        }
    }
}

/// Working state of one SCAP run.
struct Scap<'g> {
    graph: &'g BondGraph,
    assigned: Vec<Option<End>>,
    /// Which element's choice (or `None`: the user's) set each bond.
    origin: Vec<Option<ElementId>>,
    arbitrary: Vec<BondId>,
    conflicts: Vec<Conflict>,
    queue: VecDeque<ElementId>,
    /// Per junction, its bonds with no causality yet and those that are its
    /// special bond (the one imposing the common variable): kept as bonds are
    /// set, so that a junction of degree D is not rescanned at each of its D
    /// assignments.
    open: Vec<usize>,
    specials: Vec<usize>,
    /// Junctions whose two-special conflict is already reported.
    reported: Vec<bool>,
}

impl<'g> Scap<'g> {
    fn new(graph: &'g BondGraph) -> Self {
        Scap {
            graph,
            assigned: vec![None; graph.bond_count()],
            origin: vec![None; graph.bond_count()],
            arbitrary: Vec::new(),
            conflicts: Vec::new(),
            queue: VecDeque::new(),
            open: graph
                .elements()
                .map(|(id, _)| graph.bonds_at(id).len())
                .collect(),
            specials: vec![0; graph.element_count()],
            reported: vec![false; graph.element_count()],
        }
    }

    /// Whether the bond end `(b, end)` at junction `id` is its special bond;
    /// `None` while the bond has no causality (or `id` is not a junction).
    fn is_special(&self, id: ElementId, (b, end): (BondId, End)) -> Option<bool> {
        let effort_end = self.assigned[b.index()]?;
        match self.graph.element(id).kind.causal_role() {
            CausalRole::ZeroJunction => Some(effort_end != end),
            CausalRole::OneJunction => Some(effort_end == end),
            _ => None,
        }
    }

    fn run(&mut self) {
        let g = self.graph;
        for (b, bond) in g.bonds() {
            if let Some(end) = bond.effort_by {
                self.set(b, end, None, g.bond_end(b, end), ConflictKind::Forced);
            }
        }
        self.propagate();
        let elements: Vec<ElementId> = g.elements().map(|(id, _)| id).collect();
        // Sources and sensors.
        for &id in &elements {
            let role = g.element(id).kind.causal_role();
            if let CausalRole::SetsEffort | CausalRole::SetsFlow = role {
                let (b, end) = g.bonds_at(id)[0];
                let sets_effort = role == CausalRole::SetsEffort;
                let effort_end = if sets_effort { end } else { end.other() };
                // A clash here means propagation from another source reached this
                // bond first: report it at the element on the far end.
                let far = g.bond_end(b, end.other());
                let kind = match (g.element(far).kind.causal_role(), sets_effort) {
                    (CausalRole::ZeroJunction, true) => ConflictKind::TwoEfforts,
                    (CausalRole::ZeroJunction, false) => ConflictKind::NoEffort,
                    (CausalRole::OneJunction, false) => ConflictKind::TwoFlows,
                    (CausalRole::OneJunction, true) => ConflictKind::NoFlow,
                    (CausalRole::Transformer | CausalRole::Gyrator, _) => ConflictKind::TwoPort,
                    _ => ConflictKind::Forced,
                };
                self.set(b, effort_end, Some(id), far, kind);
                self.propagate();
            }
        }
        // Storage in integral causality, then resistors, one at a time.
        for wanted in [CausalRole::PrefersEffort, CausalRole::Free] {
            for &id in &elements {
                let role = g.element(id).kind.causal_role();
                let matches = match wanted {
                    CausalRole::Free => role == CausalRole::Free,
                    _ => matches!(role, CausalRole::PrefersEffort | CausalRole::PrefersFlow),
                };
                let (b, end) = match g.bonds_at(id).first() {
                    Some(&first) if matches => first,
                    _ => continue,
                };
                if self.assigned[b.index()].is_some() {
                    continue;
                }
                let effort_end = if role == CausalRole::PrefersEffort {
                    end
                } else {
                    end.other()
                };
                if role == CausalRole::Free {
                    self.arbitrary.push(b);
                }
                self.set(b, effort_end, Some(id), id, ConflictKind::Forced);
                self.propagate();
            }
        }
        // Whatever is left (bonds between junctions and two-ports in loops).
        for (b, _) in g.bonds() {
            if self.assigned[b.index()].is_none() {
                self.arbitrary.push(b);
                let from = g.bond_end(b, End::From);
                self.set(b, End::From, Some(from), from, ConflictKind::Forced);
                self.propagate();
            }
        }
    }

    /// Sets the causality of a bond, or records a conflict at `at` if it was set
    /// the other way.
    fn set(
        &mut self,
        bond: BondId,
        effort_end: End,
        origin: Option<ElementId>,
        at: ElementId,
        kind: ConflictKind,
    ) {
        let i = bond.index();
        match self.assigned[i] {
            Some(e) if e == effort_end => {}
            Some(_) => {
                self.conflicts.push(Conflict {
                    kind,
                    at,
                    bond,
                    involved: unique([self.origin[i], origin, Some(at)].into_iter().flatten()),
                });
            }
            None => {
                self.assigned[i] = Some(effort_end);
                self.origin[i] = origin;
                let (a, b) = self.graph.bond_ends(bond);
                for (id, end) in [(a, End::From), (b, End::To)] {
                    self.open[id.index()] -= 1;
                    if self.is_special(id, (bond, end)) == Some(true) {
                        self.specials[id.index()] += 1;
                    }
                }
                self.queue.push_back(a);
                self.queue.push_back(b);
            }
        }
    }

    fn propagate(&mut self) {
        while let Some(id) = self.queue.pop_front() {
            self.propagate_at(id);
        }
    }

    /// Applies the causal rule of one element to its bonds.
    fn propagate_at(&mut self, id: ElementId) {
        let g = self.graph;
        let role = g.element(id).kind.causal_role();
        let bonds = g.bonds_at(id);
        match role {
            CausalRole::ZeroJunction | CausalRole::OneJunction => {
                // At a 0-junction the special bond imposes the effort (its other
                // end sets it); at a 1-junction it imposes the flow (the junction
                // sets its effort). Exactly one bond is special. The counts decide
                // what to do; the bonds are scanned only when something is done,
                // which happens a bounded number of times per junction.
                let (specials, open) = (self.specials[id.index()], self.open[id.index()]);
                let (two, none) = match role {
                    CausalRole::ZeroJunction => (ConflictKind::TwoEfforts, ConflictKind::NoEffort),
                    _ => (ConflictKind::TwoFlows, ConflictKind::NoFlow),
                };
                // The causality a bond gets when it is (or is not) the special one.
                let as_special = |end: End| match role {
                    CausalRole::ZeroJunction => end.other(),
                    _ => end,
                };
                let with = |s: &Self, want: Option<bool>| -> Vec<(BondId, End)> {
                    bonds
                        .iter()
                        .copied()
                        .filter(|&x| s.is_special(id, x) == want)
                        .collect()
                };
                if specials >= 2 {
                    if !std::mem::replace(&mut self.reported[id.index()], true) {
                        let specials = with(self, Some(true));
                        let origins = specials.iter().map(|(b, _)| self.origin[b.index()]);
                        self.conflicts.push(Conflict {
                            kind: two,
                            at: id,
                            bond: specials[1].0,
                            involved: unique(origins.chain([Some(id)]).flatten()),
                        });
                    }
                } else if specials == 1 && open > 0 {
                    let special = with(self, Some(true))[0];
                    let origin = self.origin[special.0.index()];
                    for (b, end) in with(self, None) {
                        self.set(b, as_special(end).other(), origin, id, two);
                    }
                } else if specials == 0 && open == 1 {
                    let (b, end) = with(self, None)[0];
                    let origin = bonds
                        .iter()
                        .find(|(x, _)| *x != b)
                        .and_then(|(x, _)| self.origin[x.index()]);
                    self.set(b, as_special(end), origin, id, none);
                } else if specials == 0 && open == 0 {
                    let origins = bonds.iter().map(|(b, _)| self.origin[b.index()]);
                    self.conflicts.push(Conflict {
                        kind: none,
                        at: id,
                        bond: bonds[0].0,
                        involved: unique(origins.chain([Some(id)]).flatten()),
                    });
                }
            }
            CausalRole::Transformer | CausalRole::Gyrator => {
                let (p1, p2) = g.two_port_bonds(id);
                // Port 1 points in (the two-port is its `To` end), port 2 out.
                let sets1 = self.assigned[p1.index()].map(|e| e == End::To);
                let sets2 = self.assigned[p2.index()].map(|e| e == End::From);
                let same = role == CausalRole::Gyrator;
                let want = |s: bool| if same { s } else { !s };
                match (sets1, sets2) {
                    (Some(s1), None) => {
                        let end = if want(s1) { End::From } else { End::To };
                        let origin = self.origin[p1.index()];
                        self.set(p2, end, origin, id, ConflictKind::TwoPort);
                    }
                    (None, Some(s2)) => {
                        let end = if want(s2) { End::To } else { End::From };
                        let origin = self.origin[p2.index()];
                        self.set(p1, end, origin, id, ConflictKind::TwoPort);
                    }
                    (Some(s1), Some(s2)) if want(s1) != s2 => {
                        let origins = [self.origin[p1.index()], self.origin[p2.index()]];
                        self.conflicts.push(Conflict {
                            kind: ConflictKind::TwoPort,
                            at: id,
                            bond: p2,
                            involved: unique(origins.into_iter().chain([Some(id)]).flatten()),
                        });
                    }
                    _ => {}
                }
            }
            _ => {}
        }
    }
}

/// The elements in first-seen order, without repeats.
fn unique(elements: impl IntoIterator<Item = ElementId>) -> Vec<ElementId> {
    let mut out: Vec<ElementId> = Vec::new();
    for e in elements {
        if !out.contains(&e) {
            out.push(e);
        }
    }
    out
}

/// Finds the strongly connected components of the zero-order dependency graph.
fn find_loops(graph: &BondGraph, causality: &Causality) -> Vec<AlgebraicLoop> {
    let n = graph.bond_count();
    let node_of = |v: Var| match v {
        Var::Effort(b) => 2 * b.index(),
        Var::Flow(b) => 2 * b.index() + 1,
    };
    let var_of = |i: usize| {
        let b = BondId::new(i / 2);
        if i.is_multiple_of(2) {
            Var::Effort(b)
        } else {
            Var::Flow(b)
        }
    };
    let mut deps: DiGraph<(), ()> = DiGraph::with_capacity(2 * n, 4 * n);
    for _ in 0..2 * n {
        deps.add_node(());
    }
    for (id, _) in graph.elements() {
        for (out, ins) in causality.dependencies(graph, id) {
            for i in ins {
                deps.add_edge(
                    petgraph::graph::NodeIndex::new(node_of(i)),
                    petgraph::graph::NodeIndex::new(node_of(out)),
                    (),
                );
            }
        }
    }
    let mut loops: Vec<AlgebraicLoop> = tarjan_scc(&deps)
        .into_iter()
        .filter(|scc| scc.len() > 1)
        .map(|scc| {
            let mut variables: Vec<Var> = scc.iter().map(|v| var_of(v.index())).collect();
            variables.sort();
            let mut bonds: Vec<BondId> = variables.iter().map(|v| v.bond()).collect();
            bonds.dedup();
            let mut elements: Vec<ElementId> = variables
                .iter()
                .map(|&v| causality.computed_by(graph, v))
                .collect();
            elements.sort();
            elements.dedup();
            AlgebraicLoop {
                variables,
                bonds,
                elements,
            }
        })
        .collect();
    loops.sort_by(|a, b| a.variables.cmp(&b.variables));
    loops
}
