//! Tree evaluation, and the evaluation order of sums and products that the tape
//! reproduces exactly.
//!
//! A sum is a left fold of its non-constant terms, a term `-1 · r` being subtracted
//! as `r`, with the constant added last. A product multiplies its numerator
//! factors, then the coefficient, then divides by each `b^n` of a factor `b^(-n)`
//! (`n` a positive integer). Division and subtraction keep the rounding of what
//! the user wrote (`x / y` rather than `x · (1 / y)`).

use rustc_hash::FxHashMap;

use super::num::{self, same};
use super::{Arena, ExprId, Node};
use crate::error::{Error, Result};

/// One term of a sum.
pub(crate) enum Term<'a> {
    /// Added as it is.
    Plus(ExprId),
    /// Subtracted: the factors of a `Mul[-1, ..]` without the `-1`.
    Minus(&'a [ExprId]),
}

/// How a sum is evaluated.
pub(crate) struct SumPlan<'a> {
    pub(crate) terms: Vec<Term<'a>>,
    pub(crate) constant: Option<f64>,
}

/// How a product is evaluated.
pub(crate) struct ProductPlan {
    pub(crate) coef: f64,
    pub(crate) numer: Vec<ExprId>,
    /// `(b, n)` for a factor `b^(-n)`.
    pub(crate) denom: Vec<(ExprId, i32)>,
}

pub(crate) fn sum_plan<'a>(arena: &'a Arena, ops: &'a [ExprId]) -> SumPlan<'a> {
    let (constant, rest) = match arena.as_num(ops[0]) {
        Some(c) => (Some(c), &ops[1..]),
        None => (None, ops),
    };
    let terms = rest
        .iter()
        .map(|&t| match arena.node(t) {
            Node::Mul(fs) if arena.as_num(fs[0]).is_some_and(|c| same(c, -1.0)) => {
                Term::Minus(&fs[1..])
            }
            _ => Term::Plus(t),
        })
        .collect();
    SumPlan { terms, constant }
}

/// The plan of a product's operands; they may lack a leading number.
pub(crate) fn product_plan(arena: &Arena, ops: &[ExprId]) -> ProductPlan {
    let (coef, factors) = match arena.as_num(ops[0]) {
        Some(c) => (c, &ops[1..]),
        None => (1.0, ops),
    };
    let mut numer = Vec::new();
    let mut denom = Vec::new();
    for &f in factors {
        match reciprocal_power(arena, f) {
            Some(d) => denom.push(d),
            None => numer.push(f),
        }
    }
    ProductPlan { coef, numer, denom }
}

/// `(b, n)` when `f` is `b^(-n)` for a positive integer `n`.
pub(crate) fn reciprocal_power(arena: &Arena, f: ExprId) -> Option<(ExprId, i32)> {
    match arena.node(f) {
        Node::Pow(b, e) => {
            let n = num::as_int(arena.as_num(*e)?)?;
            (n < 0).then_some((*b, -n))
        }
        _ => None,
    }
}

/// Evaluates a product plan given the value of each factor and base.
fn product_value(plan: &ProductPlan, v: &impl Fn(ExprId) -> f64) -> f64 {
    let mut acc = match plan.numer.split_first() {
        Some((&first, rest)) => {
            let p = rest.iter().fold(v(first), |acc, &f| acc * v(f));
            apply_coef(p, plan.coef)
        }
        None => plan.coef,
    };
    for &(b, n) in &plan.denom {
        acc /= if n == 1 { v(b) } else { num::powi(v(b), n) };
    }
    acc
}

/// `p · c`, with the exact shortcuts the tape takes.
pub(crate) fn apply_coef(p: f64, c: f64) -> f64 {
    if same(c, 1.0) {
        p
    } else if same(c, -1.0) {
        -p
    } else {
        p * c
    }
}

/// Evaluates a sum plan given the value of each operand.
fn sum_value(arena: &Arena, plan: &SumPlan<'_>, v: &impl Fn(ExprId) -> f64) -> f64 {
    let term = |t: &Term<'_>| match *t {
        Term::Plus(e) => (false, v(e)),
        Term::Minus(fs) => (true, product_value(&product_plan(arena, fs), v)),
    };
    let mut terms = plan.terms.iter();
    let mut acc = match terms.next().map(term) {
        Some((neg, x)) => {
            if neg {
                -x
            } else {
                x
            }
        }
        None => 0.0,
    };
    for t in terms {
        let (neg, x) = term(t);
        acc = if neg { acc - x } else { acc + x };
    }
    match plan.constant {
        Some(c) => acc + c,
        None => acc,
    }
}

/// Evaluates `e` bottom-up (iteratively, each shared node once).
pub(crate) fn tree(arena: &Arena, e: ExprId, value: &dyn Fn(ExprId) -> Option<f64>) -> Result<f64> {
    let mut memo: FxHashMap<ExprId, f64> = FxHashMap::default();
    for id in arena.post_order(&[e]) {
        let x = {
            let v = |c: ExprId| memo[&c];
            match arena.node(id) {
                Node::Num(x) => *x,
                Node::Time | Node::Symbol(..) => value(id).ok_or_else(|| Error::UnboundSymbol {
                    name: arena.leaf_name(id).to_owned(),
                })?,
                Node::Add(ops) => sum_value(arena, &sum_plan(arena, ops), &v),
                Node::Mul(ops) => product_value(&product_plan(arena, ops), &v),
                Node::Pow(a, b) => num::pow(v(*a), v(*b)),
                Node::Call1(f, a) => num::apply1(*f, v(*a)),
                Node::Call2(f, a, b) => num::apply2(*f, v(*a), v(*b)),
                Node::External(f, args) => {
                    let args: Vec<f64> = args.iter().map(|&a| v(a)).collect();
                    (arena.store.external(*f).eval)(&args)
                }
            }
        };
        memo.insert(id, x);
    }
    Ok(memo[&e])
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::super::{Func1, SymbolKind, Tape};
    use super::*;

    #[test]
    fn sums_and_products_in_evaluation_order() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let y = a.symbol(SymbolKind::State, "y");
        let e = a
            .parse("3 - x / y + 2 * x * y", &mut |_, n| match n {
                "x" => Some(x),
                "y" => Some(y),
                _ => None,
            })
            .expect("parses");
        let v = |id| Some(if id == x { 0.7 } else { 0.3 });
        let want: f64 = 0.7 * 0.3 * 2.0 - 0.7 / 0.3 + 3.0;
        assert_eq!(tree(&a, e, &v).map(f64::to_bits), Ok(want.to_bits()));
        let err = tree(&a, e, &|id| (id == x).then_some(1.0));
        assert_eq!(err, Err(Error::UnboundSymbol { name: "y".into() }));
    }

    /// Every pass over 100 000 nested calls, none recursing.
    #[test]
    fn deep_expressions() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let mut e = x;
        for _ in 0..100_000 {
            e = a.call1(Func1::Sin, e);
        }
        let v = a.eval(e, &|_| Some(0.5)).expect("bound");
        assert!(v > 0.0 && v < 0.01);
        // The derivative of a chain is one product of all its links, which is
        // built link by link (quadratic), so differentiate a shorter chain.
        let mut short = x;
        for _ in 0..2_000 {
            short = a.call1(Func1::Sin, short);
        }
        let d = a.diff(short, x).expect("differentiable");
        assert!(a.eval(d, &|_| Some(0.5)).expect("bound").is_finite());
        assert_eq!(a.free_symbols(e), vec![x]);
        assert!(a.depends_on(e, x));
        let y = a.symbol(SymbolKind::State, "y");
        let swapped = a.substitute(e, &HashMap::from([(x, y)]));
        assert_eq!(a.free_symbols(swapped), vec![y]);
        assert_eq!(a.simplify(e), e);
        let tape = Tape::compile(&a, &[e], &[x]).expect("bound");
        let mut out = [0.0];
        tape.eval(&[0.5], &mut out, &mut tape.new_work());
        assert_eq!(out[0].to_bits(), v.to_bits());
    }
}
