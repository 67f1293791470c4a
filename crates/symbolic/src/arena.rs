//! Node storage with hash-consing, the external-function registry, and the
//! iterative DAG traversal every other pass builds on.

use rustc_hash::FxHashSet;
use std::collections::HashMap;
use std::hash::{Hash, Hasher};

use super::{ExprId, ExternalEval, ExternalId, Node};

/// Interning equality: numbers compare by bits, so `0.0` and a NaN are keys like
/// any other (constructors normalise `-0.0` and NaN payloads).
fn same_node(a: &Node, b: &Node) -> bool {
    match (a, b) {
        (Node::Num(x), Node::Num(y)) => x.to_bits() == y.to_bits(),
        (x, y) => x == y,
    }
}

fn hash_node<H: Hasher>(node: &Node, state: &mut H) {
    std::mem::discriminant(node).hash(state);
    match node {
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
///
/// Interning keeps each node once: the table holds handles only and hashes the
/// node they point to, so a new node is stored (not copied into a key as well),
/// and the fast Fx hash replaces SipHash (keys come from this program, not from
/// an adversary). Each node's hash is kept beside it, so that growing the table
/// does not read every node (and its operands) again.
///
/// The table is split by region: a node is looked up among the nodes whose
/// newest operand lies in the same run of [`REGION`] handles (leaves have a
/// table of their own). A derivation builds each node from recent ones, so
/// its lookups stay in the few small tables of the latest regions, which stay
/// in cache; one table over a large model's nodes would cost a cache miss at
/// nearly every lookup.
#[derive(Clone, Default)]
pub(crate) struct Store {
    pub(crate) nodes: Vec<Node>,
    hashes: Vec<u64>,
    /// The interning tables: leaves, then one per region.
    index: Vec<hashbrown::HashTable<ExprId>>,
    pub(crate) externals: Vec<ExternalDef>,
    pub(crate) external_names: HashMap<String, ExternalId>,
}

fn hash_of(node: &Node) -> u64 {
    use std::hash::BuildHasher;
    rustc_hash::FxBuildHasher.hash_one(KeyRef(node))
}

/// A borrowed node, hashed the way interning hashes it.
struct KeyRef<'a>(&'a Node);

impl Hash for KeyRef<'_> {
    fn hash<H: Hasher>(&self, state: &mut H) {
        hash_node(self.0, state);
    }
}

/// Handles per region of the interning table (see [`Store`]).
const REGION: u32 = 4096;

/// The interning table of a node: 0 for leaves, else 1 + the region of its
/// newest operand.
fn table_of(node: &Node) -> usize {
    children(node)
        .map(|c| c.0 / REGION)
        .max()
        .map_or(0, |r| r as usize + 1)
}

impl Store {
    pub(crate) fn with_capacity(nodes: usize) -> Self {
        Self {
            nodes: Vec::with_capacity(nodes),
            hashes: Vec::with_capacity(nodes),
            ..Self::default()
        }
    }

    /// The handle of `node`, adding it when new. Callers pass canonical nodes only.
    pub(crate) fn intern(&mut self, node: Node) -> ExprId {
        let hash = hash_of(&node);
        let table = table_of(&node);
        if table >= self.index.len() {
            self.index.resize_with(table + 1, hashbrown::HashTable::new);
        }
        let nodes = &self.nodes;
        let same = |id: &ExprId| same_node(&nodes[id.0 as usize], &node);
        if let Some(&id) = self.index[table].find(hash, same) {
            return id;
        }
        let id = ExprId(u32::try_from(self.nodes.len()).expect("arena exceeds u32::MAX nodes"));
        self.nodes.push(node);
        self.hashes.push(hash);
        let hashes = &self.hashes;
        self.index[table].insert_unique(hash, id, |id| hashes[id.0 as usize]);
        id
    }

    pub(crate) fn reserve(&mut self, nodes: usize) {
        self.nodes.reserve(nodes);
        self.hashes.reserve(nodes);
    }

    /// The handle of `node` when it is stored, adding nothing.
    pub(crate) fn lookup(&self, node: &Node) -> Option<ExprId> {
        let table = self.index.get(table_of(node))?;
        let nodes = &self.nodes;
        table
            .find(hash_of(node), |id| same_node(&nodes[id.0 as usize], node))
            .copied()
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
    // Room for the tens of nodes of a typical law: most traversals then never
    // grow their set.
    let mut seen = FxHashSet::with_capacity_and_hasher(64, Default::default());
    let mut order = Vec::with_capacity(64);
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

#[cfg(test)]
mod tests {
    use super::super::{Arena, Func1, SymbolKind};
    use super::REGION;

    #[test]
    fn equal_nodes_share_a_handle_across_regions() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let early = a.call1(Func1::Sin, x);
        // Enough new nodes to fill several regions of handles.
        let mut last = x;
        for i in 0..3 * REGION {
            let c = a.num(f64::from(i) + 2.0);
            last = a.mul(c, last);
        }
        assert!(a.len() > 3 * REGION as usize);
        // Leaves, nodes of an early region and nodes of the latest are found
        // again, whatever region the lookup starts from.
        assert_eq!(a.symbol(SymbolKind::State, "x"), x);
        assert_eq!(a.call1(Func1::Sin, x), early);
        let two = a.num(2.0);
        let first = a.mul(two, x);
        assert!(first.0 < REGION, "made in the first region");
        let n = a.len();
        assert_eq!(a.mul(x, two), first);
        let mixed = a.add(early, last);
        assert_eq!(a.add(last, early), mixed);
        assert_eq!(a.len(), n + 1, "only the new sum was added");
    }
}
