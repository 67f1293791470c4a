//! Lowering of arena nodes to the tape's IR.
//!
//! The IR is hash-consed again, so a common sub-expression is computed once even
//! when it only appears *inside* different nodes (the `p / m` of both `p / m` and
//! `-p / m`). Sums and products are lowered in exactly the order tree evaluation
//! uses (see `eval`), with `Mul[-1, b]` terms as subtraction and `b^-n` factors as
//! division, so the tape reproduces tree evaluation bit for bit.

use rustc_hash::FxHashMap as HashMap;

use super::super::arena::post_order;
use super::super::eval::{ProductPlan, Term, product_plan, sum_plan};
use super::super::num;
use super::super::{Arena, ExprId, ExternalId, Func1, Func2, Node};
use crate::error::{Error, Result};

/// Handle of an IR value.
pub(crate) type Ir = u32;

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Un {
    Neg,
    Square,
    Recip,
    Powi(i32),
    F1(Func1),
}

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub(crate) enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    /// `powf` with an exponent known not to be an integer.
    Powf,
    /// `num::pow`, deciding at run time.
    Pow,
    F2(Func2),
}

/// An IR operation; numbers are keyed by bits.
#[derive(Clone, PartialEq, Eq, Hash)]
pub(crate) enum Op {
    Input(u32),
    Const(u64),
    Un(Un, [Ir; 1]),
    Bin(Bin, [Ir; 2]),
    Sum(Box<[Ir]>),
    Prod(Box<[Ir]>),
    /// External function (index into the tape's function table) and arguments.
    Ext(u32, Box<[Ir]>),
}

impl Op {
    pub(crate) fn operands(&self) -> &[Ir] {
        match self {
            Op::Input(_) | Op::Const(_) => &[],
            Op::Un(_, a) => a,
            Op::Bin(_, ab) => ab,
            Op::Sum(v) | Op::Prod(v) | Op::Ext(_, v) => v,
        }
    }
}

/// Lowering from arena nodes to IR.
struct Lower<'a> {
    arena: &'a Arena,
    ops: Vec<Op>,
    index: HashMap<Op, Ir>,
    /// External ids of the functions used, in table order.
    funcs: Vec<ExternalId>,
}

impl Lower<'_> {
    fn op(&mut self, op: Op) -> Ir {
        if let Some(&i) = self.index.get(&op) {
            return i;
        }
        let i = Ir::try_from(self.ops.len()).expect("tape exceeds u32::MAX values");
        self.ops.push(op.clone());
        self.index.insert(op, i);
        i
    }

    fn constant(&mut self, v: f64) -> Ir {
        self.op(Op::Const(v.to_bits()))
    }

    fn bin(&mut self, b: Bin, x: Ir, y: Ir) -> Ir {
        self.op(Op::Bin(b, [x, y]))
    }

    fn un(&mut self, u: Un, x: Ir) -> Ir {
        self.op(Op::Un(u, [x]))
    }

    /// `b^n` for a positive integer `n`, as evaluation computes it.
    fn int_power(&mut self, b: Ir, n: i32) -> Ir {
        match n {
            1 => b,
            2 => self.un(Un::Square, b),
            _ => self.un(Un::Powi(n), b),
        }
    }

    fn product(&mut self, plan: &ProductPlan, ir: &HashMap<ExprId, Ir>) -> Ir {
        let numer: Vec<Ir> = plan.numer.iter().map(|e| ir[e]).collect();
        let mut acc = match numer[..] {
            [] => self.constant(plan.coef),
            [a] => a,
            [a, b] => self.bin(Bin::Mul, a, b),
            _ => self.op(Op::Prod(numer.into())),
        };
        if !plan.numer.is_empty() {
            // Mirrors `eval::apply_coef`.
            if num::same(plan.coef, -1.0) {
                acc = self.un(Un::Neg, acc);
            } else if !num::same(plan.coef, 1.0) {
                let c = self.constant(plan.coef);
                acc = self.bin(Bin::Mul, acc, c);
            }
        }
        for &(b, n) in &plan.denom {
            let d = self.int_power(ir[&b], n);
            acc = self.bin(Bin::Div, acc, d);
        }
        acc
    }

    fn node(&mut self, id: ExprId, ir: &HashMap<ExprId, Ir>) -> Result<Ir> {
        let arena = self.arena;
        Ok(match arena.node(id) {
            Node::Num(v) => self.constant(*v),
            Node::Time | Node::Symbol(..) => {
                return Err(Error::UnboundSymbol {
                    name: arena.leaf_name(id).to_owned(),
                });
            }
            Node::Add(ops) => {
                let plan = sum_plan(arena, ops);
                let mut terms = Vec::with_capacity(plan.terms.len());
                for t in &plan.terms {
                    terms.push(match *t {
                        Term::Plus(e) => (false, ir[&e]),
                        Term::Minus(fs) => (true, self.product(&product_plan(arena, fs), ir)),
                    });
                }
                let mut acc = if terms.len() >= 3 && terms.iter().all(|&(neg, _)| !neg) {
                    let all: Box<[Ir]> = terms.iter().map(|&(_, v)| v).collect();
                    self.op(Op::Sum(all))
                } else {
                    let (mut acc, rest) = match terms[..] {
                        // `-a + b` is exactly `b - a` (IEEE addition commutes).
                        [(true, a), (false, b), ..] => (self.bin(Bin::Sub, b, a), &terms[2..]),
                        [(true, a), ..] => (self.un(Un::Neg, a), &terms[1..]),
                        _ => (terms[0].1, &terms[1..]),
                    };
                    for &(neg, v) in rest {
                        acc = self.bin(if neg { Bin::Sub } else { Bin::Add }, acc, v);
                    }
                    acc
                };
                if let Some(c) = plan.constant {
                    let c = self.constant(c);
                    acc = self.bin(Bin::Add, acc, c);
                }
                acc
            }
            Node::Mul(ops) => self.product(&product_plan(arena, ops), ir),
            Node::Pow(a, b) => {
                let x = ir[a];
                match arena.as_num(*b) {
                    Some(e) => match num::as_int(e) {
                        Some(-1) => self.un(Un::Recip, x),
                        Some(n) if n > 0 => self.int_power(x, n),
                        Some(n) => self.un(Un::Powi(n), x),
                        None => {
                            let e = self.constant(e);
                            self.bin(Bin::Powf, x, e)
                        }
                    },
                    None => self.bin(Bin::Pow, x, ir[b]),
                }
            }
            Node::Call1(f, a) => self.un(Un::F1(*f), ir[a]),
            Node::Call2(f, a, b) => self.bin(Bin::F2(*f), ir[a], ir[b]),
            Node::External(f, args) => {
                let func = match self.funcs.iter().position(|g| g == f) {
                    Some(i) => i,
                    None => {
                        self.funcs.push(*f);
                        self.funcs.len() - 1
                    }
                };
                let args: Box<[Ir]> = args.iter().map(|a| ir[a]).collect();
                self.op(Op::Ext(func as u32, args))
            }
        })
    }
}

/// The IR of some roots.
pub(crate) struct Lowered {
    /// In dependency order: operands come before their users.
    pub(crate) ops: Vec<Op>,
    pub(crate) roots: Vec<Ir>,
    /// The external functions `Op::Ext` refers to, by table index.
    pub(crate) funcs: Vec<ExternalId>,
}

pub(crate) fn lower(arena: &Arena, roots: &[ExprId], inputs: &[ExprId]) -> Result<Lowered> {
    let mut lower = Lower {
        arena,
        ops: Vec::new(),
        index: HashMap::default(),
        funcs: Vec::new(),
    };
    let mut slot: HashMap<ExprId, u32> = HashMap::default();
    for (i, &e) in inputs.iter().enumerate() {
        slot.entry(e).or_insert(i as u32);
    }
    let mut ir: HashMap<ExprId, Ir> = HashMap::default();
    // Inputs need not be leaves: whatever is listed is taken as given.
    for id in post_order(&arena.store, roots, |id| !slot.contains_key(&id)) {
        let v = match slot.get(&id) {
            Some(&s) => lower.op(Op::Input(s)),
            None => lower.node(id, &ir)?,
        };
        ir.insert(id, v);
    }
    Ok(Lowered {
        roots: roots.iter().map(|r| ir[r]).collect(),
        ops: lower.ops,
        funcs: lower.funcs,
    })
}
