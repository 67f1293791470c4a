//! Node storage with hash-consing, the external-function registry, and the
//! iterative DAG traversal every other pass builds on.

use std::collections::{HashMap, HashSet};
use std::hash::{Hash, Hasher};

use super::{ExprId, ExternalEval, ExternalId, Node};

/// A node as an interning key: numbers compare and hash by bits, so `0.0` and a
/// NaN are keys like any other (constructors normalise `-0.0` and NaN payloads).
#[derive(Clone)]
pub(crate) struct Key(pub(crate) Node);

impl PartialEq for Key {
    fn eq(&self, other: &Self) -> bool {
        match (&self.0, &other.0) {
            (Node::Num(a), Node::Num(b)) => a.to_bits() == b.to_bits(),
            (a, b) => a == b,
        }
    }
}

impl Eq for Key {}

impl Hash for Key {
    fn hash<H: Hasher>(&self, state: &mut H) {
        std::mem::discriminant(&self.0).hash(state);
        match &self.0 {
            Node::Num(v) => v.to_bits().hash(state),
            Node::Time => {}
            Node::Symbol(kind, name) => (kind, name).hash(state),
            Node::Add(ops) | Node::Mul(ops) => ops.hash(state),
            Node::Pow(a, b) => (a, b).hash(state),
            Node::Call1(f, a) => (f, a).hash(state),
            Node::Call2(f, a, b) => (f, a, b).hash(state),
            Node::External(f, args) => (f, args).hash(state),
        }
    }
}

/// A registered external function.
#[derive(Clone)]
pub(crate) struct ExternalDef {
    pub(crate) name: String,
    pub(crate) arity: usize,
    pub(crate) eval: ExternalEval,
    /// `partials[i]` is ∂f/∂(argument i) when known.
    pub(crate) partials: Vec<Option<ExternalId>>,
}

/// The arena's private state.
#[derive(Clone, Default)]
pub(crate) struct Store {
    pub(crate) nodes: Vec<Node>,
    pub(crate) index: HashMap<Key, ExprId>,
    pub(crate) externals: Vec<ExternalDef>,
    pub(crate) external_names: HashMap<String, ExternalId>,
}

impl Store {
    /// The handle of `node`, adding it when new. Callers pass canonical nodes only.
    pub(crate) fn intern(&mut self, node: Node) -> ExprId {
        let key = Key(node);
        if let Some(&id) = self.index.get(&key) {
            return id;
        }
        let id = ExprId(u32::try_from(self.nodes.len()).expect("arena exceeds u32::MAX nodes"));
        self.nodes.push(key.0.clone());
        self.index.insert(key, id);
        id
    }

    pub(crate) fn node(&self, e: ExprId) -> &Node {
        &self.nodes[e.0 as usize]
    }

    pub(crate) fn external(&self, f: ExternalId) -> &ExternalDef {
        &self.externals[f.0 as usize]
    }
}

/// The operands of a node, in order.
pub(crate) fn children(node: &Node) -> impl DoubleEndedIterator<Item = ExprId> + '_ {
    let (ops, a, b): (&[ExprId], _, _) = match node {
        Node::Num(_) | Node::Time | Node::Symbol(..) => (&[], None, None),
        Node::Add(ops) | Node::Mul(ops) | Node::External(_, ops) => (ops, None, None),
        Node::Pow(a, b) | Node::Call2(_, a, b) => (&[], Some(*a), Some(*b)),
        Node::Call1(_, a) => (&[], Some(*a), None),
    };
    ops.iter().copied().chain(a).chain(b)
}

/// Every node reachable from `roots`, each once, children before parents. The
/// children of a node for which `descend` is false are not visited (unless reached
/// another way). Iterative, so deep expressions cannot overflow the stack.
pub(crate) fn post_order(
    store: &Store,
    roots: &[ExprId],
    mut descend: impl FnMut(ExprId) -> bool,
) -> Vec<ExprId> {
    let mut seen = HashSet::new();
    let mut order = Vec::new();
    // (node, children already pushed)
    let mut stack: Vec<(ExprId, bool)> = roots.iter().rev().map(|&r| (r, false)).collect();
    while let Some((id, expanded)) = stack.pop() {
        if expanded {
            order.push(id);
            continue;
        }
        if !seen.insert(id) {
            continue;
        }
        stack.push((id, true));
        if descend(id) {
            // In a DAG a child seen before is finished already, so skipping it keeps
            // the children-first order.
            let kids = children(store.node(id)).rev().filter(|c| !seen.contains(c));
            stack.extend(kids.map(|c| (c, false)));
        }
    }
    order
}
