//! Tree evaluation, and the evaluation order of sums and products that the tape
//! reproduces exactly.
//!
//! A sum is a left fold of its non-constant terms, a term `-1 · r` being subtracted
//! as `r`, with the constant added last. A product multiplies its numerator
//! factors, then the coefficient, then divides by each `b^n` of a factor `b^(-n)`
//! (`n` a positive integer). Division and subtraction keep the rounding of what
//! the user wrote (`x / y` rather than `x · (1 / y)`).

use std::collections::HashMap;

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
    let mut memo: HashMap<ExprId, f64> = HashMap::new();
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
