//! Property tests across the expression engine: random expression trees are
//! built both as a plain [`Raw`] tree (evaluated directly, no simplification) and
//! through the arena's canonicalising constructors, then compared.

use proptest::prelude::*;

use super::{Arena, ExprId, Func1, Func2, SymbolKind, Tape};

const VARS: [&str; 3] = ["x", "y", "z"];

/// A plain expression tree.
#[derive(Debug, Clone)]
enum Raw {
    Num(f64),
    Var(usize),
    Add(Box<Raw>, Box<Raw>),
    Sub(Box<Raw>, Box<Raw>),
    Mul(Box<Raw>, Box<Raw>),
    Div(Box<Raw>, Box<Raw>),
    Neg(Box<Raw>),
    /// Integer power.
    Powi(Box<Raw>, i32),
    /// `(a² + 1)^b`: a general power with a positive base.
    PowPos(Box<Raw>, Box<Raw>),
    /// Functions defined everywhere (`sqrt` and `ln` get `a² + 1`).
    F1(Func1, Box<Raw>),
    F2(Func2, Box<Raw>, Box<Raw>),
}

fn leaf() -> impl Strategy<Value = Raw> {
    prop_oneof![
        (0..VARS.len()).prop_map(Raw::Var),
        prop::sample::select(vec![0.0, 1.0, -1.0, 2.0, 0.5, 3.0, -2.5, 0.1]).prop_map(Raw::Num),
    ]
}

fn raw() -> impl Strategy<Value = Raw> {
    leaf().prop_recursive(4, 24, 2, |inner| {
        let b = |r: Raw| Box::new(r);
        let func1 = prop::sample::select(vec![
            Func1::Sin,
            Func1::Cos,
            Func1::Tan,
            Func1::Sqrt,
            Func1::Exp,
            Func1::Ln,
            Func1::Abs,
            Func1::Sign,
            Func1::Step,
        ]);
        let func2 = prop::sample::select(vec![Func2::Atan2, Func2::Min, Func2::Max]);
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::Add(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::Sub(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::Mul(b(x), b(y))),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::Div(b(x), b(y))),
            inner.clone().prop_map(move |x| Raw::Neg(b(x))),
            (inner.clone(), -3i32..=4).prop_map(move |(x, n)| Raw::Powi(b(x), n)),
            (inner.clone(), inner.clone()).prop_map(move |(x, y)| Raw::PowPos(b(x), b(y))),
            (func1, inner.clone()).prop_map(move |(f, x)| Raw::F1(f, b(x))),
            (func2, inner.clone(), inner).prop_map(move |(f, x, y)| Raw::F2(f, b(x), b(y))),
        ]
    })
}

/// Direct evaluation, tracking the largest magnitude met and whether a
/// discontinuity (or kink) lies within `margin` of the point.
struct RawEval<'a> {
    vals: &'a [f64],
    margin: f64,
    largest: f64,
    near_kink: bool,
}

impl RawEval<'_> {
    fn near(&mut self, v: f64) {
        self.near_kink |= v.abs() <= self.margin;
    }

    fn eval(&mut self, r: &Raw) -> f64 {
        let v = match r {
            Raw::Num(v) => *v,
            Raw::Var(i) => self.vals[*i],
            Raw::Add(a, b) => self.eval(a) + self.eval(b),
            Raw::Sub(a, b) => self.eval(a) - self.eval(b),
            Raw::Mul(a, b) => self.eval(a) * self.eval(b),
            Raw::Div(a, b) => {
                let (x, y) = (self.eval(a), self.eval(b));
                self.near(y);
                x / y
            }
            Raw::Neg(a) => -self.eval(a),
            Raw::Powi(a, n) => {
                let x = self.eval(a);
                if *n < 0 {
                    self.near(x);
                }
                x.powi(*n)
            }
            Raw::PowPos(a, b) => {
                let x = self.eval(a);
                (x * x + 1.0).powf(self.eval(b))
            }
            Raw::F1(f, a) => {
                let x = self.eval(a);
                match f {
                    Func1::Sqrt => (x * x + 1.0).sqrt(),
                    Func1::Ln => (x * x + 1.0).ln(),
                    Func1::Abs | Func1::Sign | Func1::Step => {
                        self.near(x);
                        super::num::apply1(*f, x)
                    }
                    Func1::Tan => {
                        self.near(x.cos());
                        x.tan()
                    }
                    _ => super::num::apply1(*f, x),
                }
            }
            Raw::F2(f, a, b) => {
                let (x, y) = (self.eval(a), self.eval(b));
                match f {
                    // atan2(x, y) jumps across x = 0 where y < 0.
                    Func2::Atan2 => {
                        self.near(x.hypot(y));
                        if y < 0.0 {
                            self.near(x);
                        }
                    }
                    Func2::Min | Func2::Max => self.near(x - y),
                }
                super::num::apply2(*f, x, y)
            }
        };
        self.largest = self.largest.max(v.abs());
        v
    }
}

/// The same tree through the arena's constructors.
fn build(a: &mut Arena, vars: &[ExprId], r: &Raw) -> ExprId {
    let go = |a: &mut Arena, r: &Raw| build(a, vars, r);
    match r {
        Raw::Num(v) => a.num(*v),
        Raw::Var(i) => vars[*i],
        Raw::Add(x, y) => {
            let (x, y) = (go(a, x), go(a, y));
            a.add(x, y)
        }
        Raw::Sub(x, y) => {
            let (x, y) = (go(a, x), go(a, y));
            a.sub(x, y)
        }
        Raw::Mul(x, y) => {
            let (x, y) = (go(a, x), go(a, y));
            a.mul(x, y)
        }
        Raw::Div(x, y) => {
            let (x, y) = (go(a, x), go(a, y));
            a.div(x, y)
        }
        Raw::Neg(x) => {
            let x = go(a, x);
            a.neg(x)
        }
        Raw::Powi(x, n) => {
            let (x, n) = (go(a, x), a.num(f64::from(*n)));
            a.pow(x, n)
        }
        Raw::PowPos(x, y) => {
            let (x, y) = (go(a, x), go(a, y));
            let base = square_plus_one(a, x);
            a.pow(base, y)
        }
        Raw::F1(f @ (Func1::Sqrt | Func1::Ln), x) => {
            let x = go(a, x);
            let arg = square_plus_one(a, x);
            a.call1(*f, arg)
        }
        Raw::F1(f, x) => {
            let x = go(a, x);
            a.call1(*f, x)
        }
        Raw::F2(f, x, y) => {
            let (x, y) = (go(a, x), go(a, y));
            a.call2(*f, x, y)
        }
    }
}

fn square_plus_one(a: &mut Arena, x: ExprId) -> ExprId {
    let (two, one) = (a.num(2.0), a.num(1.0));
    let sq = a.pow(x, two);
    a.add(sq, one)
}

struct Case {
    arena: Arena,
    vars: Vec<ExprId>,
    e: ExprId,
}

fn case(r: &Raw) -> Case {
    let mut arena = Arena::new();
    let vars: Vec<ExprId> = VARS
        .iter()
        .map(|n| arena.symbol(SymbolKind::State, n))
        .collect();
    let e = build(&mut arena, &vars, r);
    Case { arena, vars, e }
}

impl Case {
    fn eval(&self, e: ExprId, vals: &[f64]) -> f64 {
        let value = |id| self.vars.iter().position(|&v| v == id).map(|k| vals[k]);
        self.arena.eval(e, &value).expect("every leaf is bound")
    }
}

fn same_or_both_nan(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn point() -> impl Strategy<Value = [f64; 3]> {
    [-2.0..2.0f64, -2.0..2.0f64, -2.0..2.0f64]
}

proptest! {
    // Failures are reported, not stored (the tests live in `src`). About one
    // case in ten is skipped as undefined or too close to a kink.
    #![proptest_config(ProptestConfig {
        failure_persistence: None,
        max_global_rejects: 1 << 20,
        ..ProptestConfig::default()
    })]

    #[test]
    fn simplification_keeps_the_value(r in raw(), vals in point()) {
        let c = case(&r);
        let mut raw_eval = RawEval { vals: &vals, margin: 1e-6, largest: 0.0, near_kink: false };
        let want = raw_eval.eval(&r);
        prop_assume!(want.is_finite() && raw_eval.largest < 1e8 && !raw_eval.near_kink);
        let got = c.eval(c.e, &vals);
        let tol = 1e-9 * (1.0 + raw_eval.largest);
        prop_assert!((got - want).abs() <= tol, "{} = {got}, raw {want}", c.arena.to_text(c.e));
    }

    #[test]
    fn factoring_keeps_the_value(r in raw(), vals in point()) {
        let mut c = case(&r);
        // The derivative has many sums of products to factor.
        let d = c.arena.diff(c.e, c.vars[1]).expect("built-ins are differentiable");
        let mut raw_eval = RawEval { vals: &vals, margin: 1e-6, largest: 0.0, near_kink: false };
        let want = raw_eval.eval(&r);
        prop_assume!(want.is_finite() && raw_eval.largest < 1e6 && !raw_eval.near_kink);
        let factored = c.arena.factor_sums(&[c.e, d]);
        for (root, f) in [c.e, d].into_iter().zip(factored) {
            let (before, after) = (c.eval(root, &vals), c.eval(f, &vals));
            prop_assume!(before.is_finite());
            let tol = 1e-9 * (1.0 + raw_eval.largest) * (1.0 + before.abs());
            prop_assert!(
                (before - after).abs() <= tol,
                "{} = {before}, factored {} = {after}",
                c.arena.to_text(root), c.arena.to_text(f)
            );
        }
    }

    #[test]
    fn derivative_matches_finite_differences(r in raw(), vals in point(), var in 0..3usize) {
        let mut c = case(&r);
        let d = c.arena.diff(c.e, c.vars[var]).expect("built-ins are differentiable");
        let h = 1e-3 * (1.0 + vals[var].abs());
        let mut raw_eval = RawEval { vals: &vals, margin: 4.0 * h, largest: 0.0, near_kink: false };
        let f0 = raw_eval.eval(&r);
        prop_assume!(f0.is_finite() && raw_eval.largest < 1e6 && !raw_eval.near_kink);
        let f = |dx: f64| {
            let mut p = vals;
            p[var] += dx;
            c.eval(c.e, &p)
        };
        let central = |h: f64| (f(h) - f(-h)) / (2.0 * h);
        // Richardson extrapolation (error O(h⁴) instead of O(h²)) at two step
        // sizes; where they disagree the function is too rough here to tell.
        let richardson = |h: f64| (4.0 * central(h / 2.0) - central(h)) / 3.0;
        let (coarse, fd) = (richardson(h), richardson(h / 2.0));
        let noise = 1e-9 * raw_eval.largest / h;
        prop_assume!(fd.is_finite() && (coarse - fd).abs() <= 1e-6 * (1.0 + fd.abs()) + noise);
        let analytic = c.eval(d, &vals);
        let tol = 1e-5 * (1.0 + fd.abs()) + noise;
        prop_assert!(
            (analytic - fd).abs() <= tol,
            "d/d{} {} = {} = {analytic}, finite differences {fd}",
            VARS[var], c.arena.to_text(c.e), c.arena.to_text(d)
        );
    }

    #[test]
    fn gradient_matches_the_derivative_of_each_variable(r in raw(), vals in point()) {
        // The forward derivative is held to finite differences above.
        let mut c = case(&r);
        let vars = c.vars.clone();
        let gradient = c.arena.gradient(c.e, &vars).expect("built-ins are differentiable");
        for (k, (&v, g)) in vars.iter().zip(gradient).enumerate() {
            let d = c.arena.diff(c.e, v).expect("built-ins are differentiable");
            let (forward, reverse) = (c.eval(d, &vals), c.eval(g, &vals));
            prop_assume!(forward.is_finite() && forward.abs() < 1e9);
            prop_assert!(
                (forward - reverse).abs() <= 1e-9 * (1.0 + forward.abs()),
                "d/d{} {}: forward {} = {forward}, reverse {} = {reverse}",
                VARS[k], c.arena.to_text(c.e), c.arena.to_text(d), c.arena.to_text(g)
            );
        }
    }

    #[test]
    fn text_round_trips(r in raw()) {
        let mut c = case(&r);
        let text = c.arena.to_text(c.e);
        let vars = c.vars.clone();
        let back = c.arena.parse(&text, &mut |_, n| VARS.iter().position(|v| *v == n).map(|k| vars[k]));
        prop_assert_eq!(back, Ok(c.e), "{}", text);
    }

    #[test]
    fn tape_equals_tree_eval(r in raw(), vals in point()) {
        let mut c = case(&r);
        let d = c.arena.diff(c.e, c.vars[0]).expect("built-ins are differentiable");
        let tape = Tape::compile(&c.arena, &[c.e, d], &c.vars).expect("every leaf is an input");
        let mut out = [0.0; 2];
        let mut work = tape.new_work();
        tape.eval(&vals, &mut out, &mut work);
        for (k, &root) in [c.e, d].iter().enumerate() {
            let tree = c.eval(root, &vals);
            prop_assert!(same_or_both_nan(out[k], tree), "{}: tape {} tree {tree}", c.arena.to_text(root), out[k]);
        }
    }
}
