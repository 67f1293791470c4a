//! Symbolic differentiation: one bottom-up pass over the DAG, so every shared
//! sub-expression is differentiated once.

use std::collections::HashMap;

use super::arena::children;
use super::{Arena, ExprId, Func1, Func2, Node};
use crate::error::{Error, Result};

impl Arena {
    pub(super) fn derivative(&mut self, e: ExprId, var: ExprId) -> Result<ExprId> {
        let zero = self.num(0.0);
        let one = self.num(1.0);
        let mut d: HashMap<ExprId, ExprId> = HashMap::new();
        for id in self.post_order(&[e]) {
            let r = if id == var {
                one
            } else if children(self.node(id)).all(|c| d[&c] == zero) {
                // Also covers leaves and numbers.
                zero
            } else {
                let kids: Vec<ExprId> = children(self.node(id)).map(|c| d[&c]).collect();
                self.derive_node(id, &kids)?
            };
            d.insert(id, r);
        }
        Ok(d[&e])
    }

    /// The derivative of node `id` given the derivatives `dk` of its operands.
    fn derive_node(&mut self, id: ExprId, dk: &[ExprId]) -> Result<ExprId> {
        let zero = self.num(0.0);
        Ok(match self.node(id).clone() {
            Node::Num(_) | Node::Time | Node::Symbol(..) => zero,
            Node::Add(_) => self.sum(dk),
            Node::Mul(ops) => {
                // Product rule: Σ_i f_i' Π_{j≠i} f_j.
                let mut terms = Vec::new();
                for (i, &di) in dk.iter().enumerate() {
                    if di != zero {
                        let mut fs: Vec<ExprId> = ops.to_vec();
                        fs[i] = di;
                        terms.push(self.product(&fs));
                    }
                }
                self.sum(&terms)
            }
            Node::Pow(a, b) => self.derive_pow(id, a, b, dk[0], dk[1]),
            Node::Call1(f, a) => {
                let g = self.derive_call1(id, f, a);
                self.mul(g, dk[0])
            }
            Node::Call2(f, a, b) => self.derive_call2(f, a, b, dk[0], dk[1]),
            Node::External(f, args) => {
                let mut terms = Vec::new();
                for (i, &di) in dk.iter().enumerate() {
                    if di == zero {
                        continue;
                    }
                    let def = self.store.external(f);
                    let partial = def.partials[i].ok_or_else(|| Error::NotDifferentiable {
                        function: def.name.clone(),
                        argument: i,
                    })?;
                    let p = self.store.intern(Node::External(partial, args.clone()));
                    terms.push(self.mul(p, di));
                }
                self.sum(&terms)
            }
        })
    }

    /// d(a^b) for node `id = a^b`.
    fn derive_pow(&mut self, id: ExprId, a: ExprId, b: ExprId, da: ExprId, db: ExprId) -> ExprId {
        let zero = self.num(0.0);
        let minus_one = self.num(-1.0);
        if db == zero {
            // b · a^(b−1) · a'
            let bm1 = self.add(b, minus_one);
            let p = self.pow(a, bm1);
            return self.product(&[b, p, da]);
        }
        // a^b · (b' ln a + b a' / a)
        let ln_a = self.call1(Func1::Ln, a);
        let t1 = self.mul(db, ln_a);
        let inv_a = self.pow(a, minus_one);
        let t2 = self.product(&[b, da, inv_a]);
        let s = self.add(t1, t2);
        self.mul(id, s)
    }

    /// f'(a) for node `id = f(a)` (the chain factor a' is applied by the caller).
    fn derive_call1(&mut self, id: ExprId, f: Func1, a: ExprId) -> ExprId {
        match f {
            Func1::Sin => self.call1(Func1::Cos, a),
            Func1::Cos => {
                let s = self.call1(Func1::Sin, a);
                self.neg(s)
            }
            Func1::Tan => {
                let c = self.call1(Func1::Cos, a);
                let m2 = self.num(-2.0);
                self.pow(c, m2)
            }
            Func1::Sqrt => {
                let half = self.num(0.5);
                let m1 = self.num(-1.0);
                let inv = self.pow(id, m1);
                self.mul(half, inv)
            }
            Func1::Exp => id,
            Func1::Ln => {
                let m1 = self.num(-1.0);
                self.pow(a, m1)
            }
            Func1::Abs => self.call1(Func1::Sign, a),
            Func1::Sign | Func1::Step => self.num(0.0),
        }
    }

    fn derive_call2(&mut self, f: Func2, a: ExprId, b: ExprId, da: ExprId, db: ExprId) -> ExprId {
        match f {
            Func2::Atan2 => {
                // atan2(y, x)' = (x y' − y x') / (x² + y²)
                let (y, x, dy, dx) = (a, b, da, db);
                let xdy = self.mul(x, dy);
                let ydx = self.mul(y, dx);
                let num = self.sub(xdy, ydx);
                let two = self.num(2.0);
                let x2 = self.pow(x, two);
                let y2 = self.pow(y, two);
                let den = self.add(x2, y2);
                self.div(num, den)
            }
            Func2::Min | Func2::Max => {
                // The first argument wins ties (as in evaluation): min picks `a` when
                // b − a ≥ 0, max when a − b ≥ 0. Using step(s) and 1 − step(s) keeps
                // exactly one branch active even on a tie.
                let s = if f == Func2::Min {
                    self.sub(b, a)
                } else {
                    self.sub(a, b)
                };
                let pick_a = self.call1(Func1::Step, s);
                let one = self.num(1.0);
                let pick_b = self.sub(one, pick_a);
                let ta = self.mul(pick_a, da);
                let tb = self.mul(pick_b, db);
                self.add(ta, tb)
            }
        }
    }
}
