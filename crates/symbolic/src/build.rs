//! Canonicalising constructors. Every node enters the arena through here, so the
//! rules below hold for every node and equal handles mean equal canonical forms.
//!
//! Folding policy: sums and products of numbers follow IEEE arithmetic (as their
//! evaluation would). Powers and function calls of numbers are folded only when the
//! result is finite, so `1 / 0`, `ln(-1)` or `sqrt(-1)` stay symbolic and keep
//! printing as written.

use rustc_hash::FxHashMap;

use super::num::{self, same};
use super::{Arena, ExprId, Func1, Func2, Node, Operands};

/// Largest hash map [`Scratch`] keeps between calls.
const KEPT_CAPACITY: usize = 1024;

/// Buffers the constructors reuse from one call to the next. Once an arena
/// outgrows the processor's caches, every fresh allocation costs a cache miss
/// on first touch, and sums and products are built by the hundred thousand.
/// A constructor takes a buffer (leaving an empty one for a nested call) and
/// gives it back when done.
#[derive(Clone, Default)]
pub(super) struct Scratch {
    coefs: FxHashMap<ExprId, f64>,
    terms: Vec<(ExprId, f64)>,
    ids: Vec<ExprId>,
}

impl Scratch {
    fn take_coefs(&mut self) -> FxHashMap<ExprId, f64> {
        let mut c = std::mem::take(&mut self.coefs);
        c.clear();
        c
    }

    /// Keeps `coefs` for the next call unless one large sum made it large:
    /// clearing a hash map costs time in its capacity, not its length.
    fn keep_coefs(&mut self, coefs: FxHashMap<ExprId, f64>) {
        if coefs.capacity() <= KEPT_CAPACITY {
            self.coefs = coefs;
        }
    }

    fn take_ids(&mut self) -> Vec<ExprId> {
        let mut ids = std::mem::take(&mut self.ids);
        ids.clear();
        ids
    }

    fn take_terms(&mut self) -> Vec<(ExprId, f64)> {
        let mut t = std::mem::take(&mut self.terms);
        t.clear();
        t
    }
}

impl Arena {
    pub(super) fn make_num(&mut self, v: f64) -> ExprId {
        self.store.intern(Node::Num(super::num::canonical(v)))
    }

    /// Splits a term into coefficient × rest (`rest` is never a number).
    fn split_term(&mut self, t: ExprId) -> (f64, ExprId) {
        if let Node::Mul(ops) = self.node(t)
            && let Some(c) = self.as_num(ops[0])
        {
            let rest = if ops.len() == 2 {
                ops[1]
            } else {
                let rest = ops[1..].into();
                self.store.intern(Node::Mul(rest))
            };
            return (c, rest);
        }
        (1.0, t)
    }

    /// `c · rest` for a non-number `rest` that is not scaled already; built directly
    /// because putting the number in front of `rest`'s factors is canonical.
    fn scale(&mut self, c: f64, rest: ExprId) -> ExprId {
        if same(c, 1.0) {
            return rest;
        }
        let c = self.make_num(c);
        let ops: Operands = match self.node(rest) {
            Node::Mul(fs) => std::iter::once(c).chain(fs.iter().copied()).collect(),
            _ => Operands::from_slice(&[c, rest]),
        };
        self.store.intern(Node::Mul(ops))
    }

    /// `(c, sum)` when a product's operands are `[c, sum]`.
    fn scaled_sum(&self, ops: &[ExprId]) -> Option<(f64, ExprId)> {
        match ops {
            [c, sum] if matches!(self.node(*sum), Node::Add(_)) => Some((self.as_num(*c)?, *sum)),
            _ => None,
        }
    }

    pub(super) fn make_sum(&mut self, terms: &[ExprId]) -> ExprId {
        let mut constant = 0.0;
        let mut coef = self.scratch.take_coefs();
        // (term, scale): nested sums are flattened, and so are negated sums
        // (`a - (b + c)`), so that like terms inside them combine. A sum scaled by
        // any other number stays one term: distributing it would copy every term
        // of a shared sum (a junction's flow, say) into each place it is used.
        let mut work = self.scratch.take_terms();
        work.extend(terms.iter().rev().map(|&t| (t, 1.0)));
        while let Some((t, s)) = work.pop() {
            match self.node(t) {
                Node::Num(v) => {
                    constant += s * v;
                    continue;
                }
                Node::Add(ops) => {
                    work.extend(ops.iter().rev().map(|&o| (o, s)));
                    continue;
                }
                Node::Mul(ops) => {
                    if let Some((c, sum)) = self
                        .scaled_sum(ops)
                        .filter(|(c, _)| c.abs().to_bits() == 1f64.to_bits())
                    {
                        work.push((sum, s * c));
                        continue;
                    }
                }
                _ => {}
            }
            let (c, rest) = self.split_term(t);
            *coef.entry(rest).or_insert(0.0) += s * c;
        }
        // `work` is empty again: it takes the distinct terms.
        let mut rests = work;
        rests.extend(coef.drain().filter(|&(_, c)| c != 0.0));
        rests.sort_unstable_by_key(|&(r, _)| r);
        self.scratch.keep_coefs(coef);
        let mut ops = Operands::new();
        if constant != 0.0 {
            ops.push(self.make_num(constant));
        }
        for &(rest, c) in &rests {
            ops.push(self.scale(c, rest));
        }
        self.scratch.terms = rests;
        match ops.len() {
            0 => self.make_num(0.0),
            1 => ops[0],
            _ => self.store.intern(Node::Add(ops)),
        }
    }

    pub(super) fn make_product(&mut self, factors: &[ExprId]) -> ExprId {
        let mut coef = 1.0;
        // base -> summed numeric exponent; a power with a symbolic exponent is its
        // own base (`x^a · x^a = (x^a)^2`).
        let mut exps = self.scratch.take_coefs();
        let mut work = self.scratch.take_ids();
        work.extend_from_slice(factors);
        while let Some(f) = work.pop() {
            let (base, e) = match self.node(f) {
                Node::Num(v) => {
                    coef *= v;
                    continue;
                }
                Node::Mul(ops) => {
                    work.extend_from_slice(ops);
                    continue;
                }
                Node::Pow(b, e) => match self.as_num(*e) {
                    Some(e) => (*b, e),
                    None => (f, 1.0),
                },
                _ => (f, 1.0),
            };
            *exps.entry(base).or_insert(0.0) += e;
        }
        self.scratch.ids = work;
        let mut bases = self.scratch.take_terms();
        bases.extend(exps.drain().filter(|&(_, e)| e != 0.0));
        self.scratch.keep_coefs(exps);
        if coef == 0.0 {
            self.scratch.terms = bases;
            return self.make_num(0.0);
        }
        bases.sort_unstable_by_key(|&(b, _)| b);
        let mut ops = Operands::new();
        let mut reflatten = false;
        for &(base, e) in &bases {
            let f = if same(e, 1.0) {
                base
            } else {
                let e = self.make_num(e);
                self.make_pow(base, e)
            };
            // A combined power can open up (`(xy)^0.5 · (xy)^0.5 = xy`) and must
            // then merge with the other factors.
            reflatten |= matches!(self.node(f), Node::Num(_) | Node::Mul(_));
            ops.push(f);
        }
        self.scratch.terms = bases;
        if reflatten {
            ops.push(self.make_num(coef));
            return self.make_product(&ops);
        }
        if !same(coef, 1.0) {
            ops.insert(0, self.make_num(coef));
        }
        match ops.len() {
            0 => self.make_num(coef),
            1 => ops[0],
            _ => self.store.intern(Node::Mul(ops)),
        }
    }

    pub(super) fn make_pow(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let (na, nb) = (self.as_num(a), self.as_num(b));
        match (na, nb) {
            // Numbers are normalised, so 0 has one bit pattern.
            (_, Some(e)) if same(e, 0.0) => return self.make_num(1.0),
            (_, Some(e)) if same(e, 1.0) => return a,
            (Some(x), _) if same(x, 1.0) => return a,
            (Some(x), Some(e)) => {
                let r = num::pow(x, e);
                if r.is_finite() {
                    return self.make_num(r);
                }
            }
            _ => {}
        }
        if let Some(n) = nb.filter(|&e| num::as_int(e).is_some()) {
            match self.node(a) {
                // (x^d)^n = x^(d·n) holds for integer n.
                Node::Pow(c, d) => {
                    if let Some(d) = self.as_num(*d) {
                        let c = *c;
                        let e = self.make_num(d * n);
                        return self.make_pow(c, e);
                    }
                }
                // (x·y)^n = x^n · y^n for integer n; this lets x·y / (x·y) cancel.
                Node::Mul(ops) => {
                    let ops = ops.clone();
                    let pows: Vec<ExprId> = ops.iter().map(|&f| self.make_pow(f, b)).collect();
                    return self.make_product(&pows);
                }
                _ => {}
            }
        }
        self.store.intern(Node::Pow(a, b))
    }

    pub(super) fn make_call1(&mut self, f: Func1, a: ExprId) -> ExprId {
        if let Some(x) = self.as_num(a) {
            let r = num::apply1(f, x);
            if r.is_finite() {
                return self.make_num(r);
            }
        }
        self.store.intern(Node::Call1(f, a))
    }

    pub(super) fn make_call2(&mut self, f: Func2, a: ExprId, b: ExprId) -> ExprId {
        if let (Some(x), Some(y)) = (self.as_num(a), self.as_num(b)) {
            let r = num::apply2(f, x, y);
            if r.is_finite() {
                return self.make_num(r);
            }
        }
        if a == b && matches!(f, Func2::Min | Func2::Max) {
            return a;
        }
        self.store.intern(Node::Call2(f, a, b))
    }
}

#[cfg(test)]
mod tests {
    use super::super::SymbolKind;
    use super::*;

    fn setup() -> (Arena, ExprId, ExprId) {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let y = a.symbol(SymbolKind::State, "y");
        (a, x, y)
    }

    #[test]
    fn identities() {
        let (mut a, x, _) = setup();
        let (zero, one) = (a.num(0.0), a.num(1.0));
        assert_eq!(a.add(x, zero), x);
        assert_eq!(a.mul(x, one), x);
        assert_eq!(a.mul(x, zero), zero);
        assert_eq!(a.pow(x, one), x);
        assert_eq!(a.pow(x, zero), one);
        assert_eq!(a.pow(one, x), one);
        assert_eq!(a.sum(&[]), zero);
        assert_eq!(a.product(&[]), one);
        assert_eq!(a.sum(&[x]), x);
    }

    #[test]
    fn like_terms_and_factors() {
        let (mut a, x, y) = setup();
        let (two, three, five) = (a.num(2.0), a.num(3.0), a.num(5.0));
        let (tx, hx) = (a.mul(two, x), a.mul(three, x));
        let fx = a.mul(five, x);
        assert_eq!(a.add(tx, hx), fx);
        assert_eq!(a.sub(x, x), a.num(0.0));
        assert_eq!(a.mul(x, x), a.pow(x, two));
        assert_eq!(a.div(x, x), a.num(1.0));
        let (x2, x3) = (a.pow(x, two), a.pow(x, three));
        assert_eq!(a.mul(x2, x3), a.pow(x, five));
        // x^2 / x = x
        assert_eq!(a.div(x2, x), x);
        // (x^2)^3 = x^6, but (x^2)^0.5 is |x| and stays.
        let six = a.num(6.0);
        assert_eq!(a.pow(x2, three), a.pow(x, six));
        let half = a.num(0.5);
        let root = a.pow(x2, half);
        assert_eq!(a.node(root), &Node::Pow(x2, half));
        // x·y / (x·y) = 1 because integer powers distribute over products.
        let xy = a.mul(x, y);
        assert_eq!(a.div(xy, xy), a.num(1.0));
        // (x + y) − (x + y) = 0: scaled sums flatten into sums.
        let s = a.add(x, y);
        assert_eq!(a.sub(s, s), a.num(0.0));
        // 2x + y − 2x = y
        let t = a.add(tx, y);
        assert_eq!(a.sub(t, tx), y);
    }

    #[test]
    fn folding() {
        let (mut a, _, _) = setup();
        let n = |a: &mut Arena, v: f64| a.num(v);
        let (two, three) = (n(&mut a, 2.0), n(&mut a, 3.0));
        assert_eq!(a.add(two, three), n(&mut a, 5.0));
        assert_eq!(a.mul(two, three), n(&mut a, 6.0));
        assert_eq!(a.sub(two, three), n(&mut a, -1.0));
        assert_eq!(a.div(three, two), n(&mut a, 1.5));
        let ten = n(&mut a, 10.0);
        assert_eq!(a.pow(two, ten), n(&mut a, 1024.0));
        let zero = n(&mut a, 0.0);
        assert_eq!(a.call1(Func1::Sin, zero), zero);
        let four = n(&mut a, 4.0);
        assert_eq!(a.call1(Func1::Sqrt, four), two);
        assert_eq!(a.call2(Func2::Max, two, three), three);
        assert_eq!(a.call1(Func1::Step, zero), n(&mut a, 1.0));
        // Domain errors stay symbolic.
        let m1 = n(&mut a, -1.0);
        let ln = a.call1(Func1::Ln, m1);
        assert_eq!(a.node(ln), &Node::Call1(Func1::Ln, m1));
        let one = n(&mut a, 1.0);
        let inv0 = a.div(one, zero);
        assert_eq!(a.node(inv0), &Node::Pow(zero, m1));
        assert_eq!(a.num(-0.0), zero);
        assert_eq!(a.num(f64::NAN), a.num(-f64::NAN));
    }

    #[test]
    fn canonical_shapes() {
        let (mut a, x, y) = setup();
        let z = a.symbol(SymbolKind::State, "z");
        let m1 = a.num(-1.0);
        // add(x, y) == add(y, x), mul likewise.
        assert_eq!(a.add(x, y), a.add(y, x));
        assert_eq!(a.mul(x, y), a.mul(y, x));
        // Sub, Div and neg forms.
        let d = a.sub(x, y);
        let ny = a.neg(y);
        assert_eq!(a.node(ny), &Node::Mul(Operands::from_slice(&[m1, y])));
        assert_eq!(a.node(d), &Node::Add(Operands::from_slice(&[x, ny])));
        let q = a.div(x, y);
        let ry = a.pow(y, m1);
        assert_eq!(a.node(q), &Node::Mul(Operands::from_slice(&[x, ry])));
        // Flattening, number first.
        let (xy, yz) = (a.add(x, y), a.add(y, z));
        let s1 = a.add(xy, z);
        let s2 = a.add(x, yz);
        assert_eq!(s1, s2);
        assert_eq!(a.node(s1), &Node::Add(Operands::from_slice(&[x, y, z])));
        let two = a.num(2.0);
        let p = a.mul(x, y);
        let p = a.mul(p, z);
        let p = a.mul(p, two);
        assert_eq!(a.node(p), &Node::Mul(Operands::from_slice(&[two, x, y, z])));
        // A number times a sum is not expanded.
        let scaled = a.mul(two, xy);
        assert_eq!(a.node(scaled), &Node::Mul(Operands::from_slice(&[two, xy])));
        assert_eq!(a.call2(Func2::Min, x, x), x);
        // Interning: the same name with another kind is another symbol.
        assert_ne!(a.symbol(SymbolKind::Parameter, "x"), x);
        assert_eq!(a.symbol(SymbolKind::State, "x"), x);
    }
}
