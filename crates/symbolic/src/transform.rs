//! Structural passes: traversal, substitution, re-canonicalisation and queries.

use rustc_hash::{FxHashMap, FxHashSet};
use std::collections::HashMap;

use super::arena::{children, post_order};
use super::{Arena, ExprId, Func1, Node, Operands};

impl Arena {
    /// Every node below (and including) `roots`, children first.
    pub(super) fn post_order(&self, roots: &[ExprId]) -> Vec<ExprId> {
        post_order(&self.store, roots, |_| true)
    }

    /// Name of a symbol, or `t` for time (used in error messages).
    pub(super) fn leaf_name(&self, e: ExprId) -> &str {
        match self.node(e) {
            Node::Symbol(_, name) => name,
            _ => "t",
        }
    }

    /// `id` rebuilt through the constructors from new operands `kids` (in the order
    /// of [`children`]).
    pub(super) fn rebuild(&mut self, id: ExprId, kids: &[ExprId]) -> ExprId {
        match self.node(id).clone() {
            Node::Num(v) => self.make_num(v),
            Node::Time | Node::Symbol(..) => id,
            Node::Add(_) => self.make_sum(kids),
            Node::Mul(_) => self.make_product(kids),
            Node::Pow(..) => self.make_pow(kids[0], kids[1]),
            Node::Call1(f, _) => self.make_call1(f, kids[0]),
            Node::Call2(f, ..) => self.make_call2(f, kids[0], kids[1]),
            // Same function, same arity: no check needed, and externals never fold.
            Node::External(f, _) => self.store.intern(Node::External(f, kids.into())),
        }
    }

    pub(super) fn replace<S: std::hash::BuildHasher>(
        &mut self,
        roots: &[ExprId],
        map: &HashMap<ExprId, ExprId, S>,
    ) -> Vec<ExprId> {
        if map.is_empty() {
            return roots.to_vec();
        }
        // One pass for all roots, so what they share is rebuilt once.
        let order = post_order(&self.store, roots, |id| !map.contains_key(&id));
        let mut new: FxHashMap<ExprId, ExprId> =
            FxHashMap::with_capacity_and_hasher(order.len(), Default::default());
        for id in order {
            let r = if let Some(&r) = map.get(&id) {
                r
            } else {
                let kids: Operands = children(self.node(id)).map(|c| new[&c]).collect();
                let changed = children(self.node(id)).zip(&kids).any(|(a, &b)| a != b);
                if changed { self.rebuild(id, &kids) } else { id }
            };
            new.insert(id, r);
        }
        roots.iter().map(|r| new[r]).collect()
    }

    pub(super) fn rebuild_all(&mut self, e: ExprId) -> ExprId {
        let mut new: FxHashMap<ExprId, ExprId> = FxHashMap::default();
        for id in self.post_order(&[e]) {
            let kids: Operands = children(self.node(id)).map(|c| new[&c]).collect();
            let r = self.rebuild(id, &kids);
            new.insert(id, r);
        }
        new[&e]
    }

    pub(super) fn leaves(&self, e: ExprId) -> Vec<ExprId> {
        let mut out: Vec<ExprId> = self
            .post_order(&[e])
            .into_iter()
            .filter(|&id| matches!(self.node(id), Node::Time | Node::Symbol(..)))
            .collect();
        out.sort_unstable();
        out
    }

    pub(super) fn has_jump(&self, roots: &[ExprId], vars: &[ExprId]) -> bool {
        let vars: FxHashSet<ExprId> = vars.iter().copied().collect();
        self.post_order(roots)
            .into_iter()
            .any(|id| match self.node(id) {
                Node::Call1(Func1::Sign | Func1::Step, a) => {
                    self.leaves(*a).iter().any(|s| vars.contains(s))
                }
                _ => false,
            })
    }

    pub(super) fn contains(&self, e: ExprId, var: ExprId) -> bool {
        let mut seen = FxHashSet::default();
        let mut stack = vec![e];
        while let Some(id) = stack.pop() {
            if id == var {
                return true;
            }
            if seen.insert(id) {
                stack.extend(children(self.node(id)));
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Func2, SymbolKind};
    use super::*;

    #[test]
    fn substitute_recanonicalises() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let y = a.symbol(SymbolKind::State, "y");
        let s = a.call1(Func1::Sin, x);
        let e = a.add(s, y); // sin(x) + y
        let zero = a.num(0.0);
        let map = HashMap::from([(x, zero)]);
        assert_eq!(a.substitute(e, &map), y);
        let map = HashMap::from([(y, s)]);
        let two = a.num(2.0);
        let twice = a.mul(two, s);
        assert_eq!(a.substitute(e, &map), twice);
        // A key that is not a leaf is replaced as a whole.
        let map = HashMap::from([(s, y)]);
        let y2 = a.mul(two, y);
        assert_eq!(a.substitute(e, &map), y2);
    }

    #[test]
    fn queries() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let k = a.symbol(SymbolKind::Parameter, "k");
        let t = a.time();
        let kx = a.mul(k, x);
        let e = a.add(kx, t);
        let mut expect = vec![x, k, t];
        expect.sort();
        assert_eq!(a.free_symbols(e), expect);
        assert!(a.depends_on(e, t));
        assert!(a.depends_on(e, kx));
        let other = a.symbol(SymbolKind::Input, "x");
        assert!(!a.depends_on(e, other));
        assert_eq!(a.simplify(e), e);
    }

    #[test]
    fn jumps_are_found_in_the_variables_only() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let k = a.symbol(SymbolKind::Parameter, "k");
        let sx = a.call1(Func1::Sign, x);
        let ksx = a.mul(k, sx);
        let e = a.add(ksx, x);
        assert!(a.jumps_in(&[e], &[x]));
        assert!(!a.jumps_in(&[e], &[k]), "the jump is in x, not in k");
        let sk = a.call1(Func1::Step, k);
        let e = a.mul(sk, x);
        assert!(!a.jumps_in(&[e], &[x]), "step(k)·x is linear in x");
        // abs and min have non-constant derivatives: no jump to report.
        let ax = a.call1(Func1::Abs, x);
        let m = a.call2(Func2::Min, x, k);
        let e = a.add(ax, m);
        assert!(!a.jumps_in(&[e], &[x]));
        assert!(a.jumps_in(&[e, sx], &[x]), "any of the roots");
    }
}
