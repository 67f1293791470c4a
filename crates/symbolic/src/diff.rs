//! Symbolic differentiation. Forward (one variable): one bottom-up pass over
//! the DAG, so every shared sub-expression is differentiated once. Reverse (a
//! gradient): one top-down pass that hands each node's sensitivity to the
//! operands it depends through, so all partials of one expression cost one
//! pass, not one pass per variable: a sum over every state (an energy, a
//! power) has its whole gradient in time linear in its size.

use rustc_hash::{FxHashMap, FxHashSet};

use super::arena::children;
use super::{Arena, ExprId, Func1, Func2, Node, Operands};
use crate::error::{Error, Result};

impl Arena {
    pub(super) fn derivative(&mut self, e: ExprId, var: ExprId) -> Result<ExprId> {
        let zero = self.num(0.0);
        let one = self.num(1.0);
        let mut d: FxHashMap<ExprId, ExprId> = FxHashMap::default();
        for id in self.post_order(&[e]) {
            let r = if id == var {
                one
            } else if children(self.node(id)).all(|c| d[&c] == zero) {
                // Also covers leaves and numbers.
                zero
            } else {
                let kids: Operands = children(self.node(id)).map(|c| d[&c]).collect();
                self.derive_node(id, &kids)?
            };
            d.insert(id, r);
        }
        Ok(d[&e])
    }

    pub(super) fn gradient_of(&mut self, e: ExprId, vars: &[ExprId]) -> Result<Vec<ExprId>> {
        let zero = self.num(0.0);
        let one = self.num(1.0);
        let wanted: FxHashSet<ExprId> = vars.iter().copied().collect();
        let order = self.post_order(&[e]);
        // The nodes some wanted variable is reached through: only they pass a
        // sensitivity on.
        let mut leads = FxHashSet::default();
        for &id in &order {
            if wanted.contains(&id) || children(self.node(id)).any(|c| leads.contains(&c)) {
                leads.insert(id);
            }
        }
        // ∂e/∂node as terms, one per path into it, summed when the node comes
        // up: in reverse post-order every node's users come before it.
        let mut terms: FxHashMap<ExprId, Vec<ExprId>> = FxHashMap::default();
        terms.insert(e, vec![one]);
        let mut sensitivity: FxHashMap<ExprId, ExprId> = FxHashMap::default();
        for &id in order.iter().rev().filter(|id| leads.contains(id)) {
            let Some(paths) = terms.remove(&id) else {
                continue;
            };
            let s = self.sum(&paths);
            if wanted.contains(&id) {
                sensitivity.insert(id, s);
            }
            if s == zero {
                continue;
            }
            let operands: Operands = children(self.node(id)).collect();
            for (i, &c) in operands.iter().enumerate() {
                if leads.contains(&c) {
                    let partial = self.partial(id, i, operands.len())?;
                    let term = self.mul(s, partial);
                    terms.entry(c).or_default().push(term);
                }
            }
        }
        Ok(vars
            .iter()
            .map(|v| sensitivity.get(v).copied().unwrap_or(zero))
            .collect())
    }

    /// ∂node/∂(its operand `i` of `arity`): the forward rule with that
    /// operand's derivative one and the others' zero (a sum's directly, so that
    /// a wide sum costs its width, not its width squared).
    fn partial(&mut self, id: ExprId, i: usize, arity: usize) -> Result<ExprId> {
        let (zero, one) = (self.num(0.0), self.num(1.0));
        if let Node::Add(_) = self.node(id) {
            return Ok(one);
        }
        let unit: Operands = (0..arity)
            .map(|k| if k == i { one } else { zero })
            .collect();
        self.derive_node(id, &unit)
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::super::SymbolKind;
    use super::*;

    /// Parses `src` over `x`, `y` and `t`.
    fn parse(a: &mut Arena, src: &str) -> ExprId {
        a.parse(src, &mut |a, n| match n {
            "x" => Some(a.symbol(SymbolKind::State, "x")),
            "y" => Some(a.symbol(SymbolKind::State, "y")),
            "t" => Some(a.time()),
            _ => None,
        })
        .expect(src)
    }

    fn at(a: &Arena, e: ExprId, x: f64, y: f64) -> f64 {
        a.eval(e, &|id| match a.node(id) {
            Node::Symbol(_, n) if n == "x" => Some(x),
            Node::Symbol(_, n) if n == "y" => Some(y),
            Node::Time => Some(0.25),
            _ => None,
        })
        .expect("bound")
    }

    /// d(src)/dx agrees with the hand-written `want` at a few points.
    fn check(src: &str, want: impl Fn(f64, f64) -> f64) {
        let mut a = Arena::new();
        let e = parse(&mut a, src);
        let x = a.symbol(SymbolKind::State, "x");
        let d = a.diff(e, x).expect("differentiable");
        for (px, py) in [(0.3, 1.7), (1.25, 0.6), (2.5, 0.4)] {
            let (got, want) = (at(&a, d, px, py), want(px, py));
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "d/dx {src} at ({px}, {py}): {got} vs {want}"
            );
        }
    }

    #[test]
    fn the_gradient_of_a_wide_sum_is_each_terms_derivative() {
        // Σ c_i x_i² + x_0 x_1: ∂/∂x_i = 2 c_i x_i (+ the cross term's).
        let mut a = Arena::new();
        let n = 2_000;
        let xs: Vec<ExprId> = (0..n)
            .map(|i| a.symbol(SymbolKind::State, &format!("x{i}")))
            .collect();
        let mut terms: Vec<ExprId> = xs
            .iter()
            .enumerate()
            .map(|(i, &x)| {
                let c = a.num(1.0 + i as f64);
                let two = a.num(2.0);
                let square = a.pow(x, two);
                a.mul(c, square)
            })
            .collect();
        terms.push(a.mul(xs[0], xs[1]));
        let e = a.sum(&terms);
        let t = a.time();
        let mut vars = xs.clone();
        vars.push(t);
        let gradient = a.gradient(e, &vars).expect("differentiable");
        let value = |i: usize| 0.5 - (i as f64) * 1e-3;
        let at = |id: ExprId| xs.iter().position(|&x| x == id).map(value);
        for (i, &g) in gradient[..n].iter().enumerate() {
            let cross = match i {
                0 => value(1),
                1 => value(0),
                _ => 0.0,
            };
            let want = 2.0 * (1.0 + i as f64) * value(i) + cross;
            let got = a.eval(g, &at).expect("bound");
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "x{i}: {got} vs {want}"
            );
        }
        assert_eq!(gradient[n], a.num(0.0), "e does not depend on t");
    }

    #[test]
    fn every_function() {
        check("sin(x)", |x, _| x.cos());
        check("cos(x)", |x, _| -x.sin());
        check("tan(x)", |x, _| 1.0 / x.cos().powi(2));
        check("sqrt(x)", |x, _| 0.5 / x.sqrt());
        check("exp(x)", |x, _| x.exp());
        check("ln(x)", |x, _| 1.0 / x);
        check("abs(x - 1)", |x, _| (x - 1.0).signum());
        check("sign(x) + step(x)", |_, _| 0.0);
        check("atan2(y, x)", |x, y| -y / (x * x + y * y));
        check("atan2(x, y)", |x, y| y / (x * x + y * y));
        check("min(x, y)", |x, y| if x <= y { 1.0 } else { 0.0 });
        check("max(x, y)", |x, y| if x >= y { 1.0 } else { 0.0 });
        check("x^3", |x, _| 3.0 * x * x);
        check("x^y", |x, y| y * x.powf(y - 1.0));
        check("y^x", |x, y| y.powf(x) * y.ln());
        check("x^x", |x, _| x.powf(x) * (x.ln() + 1.0));
        check("1 / x", |x, _| -1.0 / (x * x));
        check("x * y * sin(x)", |x, y| y * x.sin() + x * y * x.cos());
        check("t * x + y", |_, _| 0.25);
    }

    #[test]
    fn chain_rule() {
        check("sin(x^2 * y)", |x, y| (x * x * y).cos() * 2.0 * x * y);
        check("exp(sin(3 * x))", |x, _| {
            (3.0 * x).sin().exp() * (3.0 * x).cos() * 3.0
        });
        check("ln(x^2 + 1)^2", |x, _| {
            2.0 * (x * x + 1.0).ln() * 2.0 * x / (x * x + 1.0)
        });
    }

    #[test]
    fn exact_forms() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let t = a.time();
        let e = parse(&mut a, "3 * x^2 + 2 * x + 7");
        let d = a.diff(e, x).expect("polynomial");
        assert_eq!(d, parse(&mut a, "6 * x + 2"));
        let e = parse(&mut a, "x * t");
        assert_eq!(a.diff(e, t).expect("product"), x);
        let e = parse(&mut a, "y");
        assert_eq!(a.diff(e, x).expect("constant"), a.num(0.0));
        // Ties pick the first argument only, never both.
        for (src, want) in [("min(x, 2 - x)", 1.0), ("max(2 - x, x)", -1.0)] {
            let e = parse(&mut a, src);
            let d = a.diff(e, x).expect("min/max");
            assert!((at(&a, d, 1.0, 0.0) - want).abs() < 1e-15, "{src}");
        }
    }

    #[test]
    fn externals() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let y = a.symbol(SymbolKind::State, "y");
        let f = a
            .register_external("f", 2, Arc::new(|v: &[f64]| v[0] * v[0] * v[1]))
            .expect("new");
        let fx = a
            .register_external("f_x", 2, Arc::new(|v: &[f64]| 2.0 * v[0] * v[1]))
            .expect("new");
        let call = {
            let x2 = a.mul(x, x);
            a.external(f, &[x2, y]).expect("arity 2")
        };
        // Not known yet.
        assert_eq!(
            a.diff(call, x),
            Err(Error::NotDifferentiable {
                function: "f".into(),
                argument: 0
            })
        );
        a.set_partial(f, 0, fx).expect("same arity");
        // ∂/∂x f(x², y) = f_x(x², y) · 2x
        let d = a.diff(call, x).expect("partial known");
        let v = a
            .eval(d, &|id| Some(if id == x { 1.5 } else { 0.5 }))
            .expect("bound");
        assert!((v - 2.0 * 1.5f64.powi(2) * 0.5 * 2.0 * 1.5).abs() < 1e-12);
        // ∂/∂y needs the unknown second partial.
        assert!(matches!(
            a.diff(call, y),
            Err(Error::NotDifferentiable { argument: 1, .. })
        ));
        let one_arg = a
            .register_external("g", 1, Arc::new(|v: &[f64]| v[0]))
            .expect("new");
        assert!(matches!(
            a.set_partial(f, 1, one_arg),
            Err(Error::Arity { .. })
        ));
        assert!(matches!(a.set_partial(f, 2, fx), Err(Error::Arity { .. })));
        assert!(matches!(
            a.register_external("sin", 1, Arc::new(|v: &[f64]| v[0])),
            Err(Error::DuplicateFunction { .. })
        ));
    }
}
