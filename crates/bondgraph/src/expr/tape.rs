//! Compilation of expressions to a flat register program.
//!
//! Compilation lowers arena nodes to a small IR, hash-consed again so that a
//! common sub-expression is computed once even when it only appears *inside*
//! different nodes (the `p / m` of both `p / m` and `-p / m`). Sums and products
//! are lowered in exactly the order tree evaluation uses (see `eval`), with
//! `Mul[-1, b]` terms as subtraction and `b^-n` factors as division, so the tape
//! reproduces tree evaluation bit for bit. Registers are then allocated by a
//! linear scan that recycles a register after its last use, which keeps the work
//! buffer small and cache-hot.
//!
//! Work buffer layout: `[inputs | constants | temporaries | external arguments]`.

use std::collections::HashMap;

use super::arena::post_order;
use super::eval::{ProductPlan, Term, product_plan, sum_plan};
use super::num;
use super::{Arena, ExprId, ExternalEval, Func1, Func2, Node};
use crate::error::{Error, Result};

/// Handle of an IR value.
type Ir = u32;

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Un {
    Neg,
    Square,
    Recip,
    Powi(i32),
    F1(Func1),
}

#[derive(Clone, Copy, PartialEq, Eq, Hash)]
enum Bin {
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
enum Op {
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
    fn operands(&self) -> &[Ir] {
        match self {
            Op::Input(_) | Op::Const(_) => &[],
            Op::Un(_, a) => a,
            Op::Bin(_, ab) => ab,
            Op::Sum(v) | Op::Prod(v) | Op::Ext(_, v) => v,
        }
    }
}

/// One instruction; `d` is the destination register, the others are operand
/// registers. Kept at 16 bytes.
#[derive(Clone, Copy, Debug)]
enum Ins {
    Add {
        d: u32,
        a: u32,
        b: u32,
    },
    Sub {
        d: u32,
        a: u32,
        b: u32,
    },
    Mul {
        d: u32,
        a: u32,
        b: u32,
    },
    Div {
        d: u32,
        a: u32,
        b: u32,
    },
    Neg {
        d: u32,
        a: u32,
    },
    Square {
        d: u32,
        a: u32,
    },
    Recip {
        d: u32,
        a: u32,
    },
    Powi {
        d: u32,
        a: u32,
        n: i32,
    },
    Powf {
        d: u32,
        a: u32,
        b: u32,
    },
    Pow {
        d: u32,
        a: u32,
        b: u32,
    },
    F1 {
        f: Func1,
        d: u32,
        a: u32,
    },
    F2 {
        f: Func2,
        d: u32,
        a: u32,
        b: u32,
    },
    /// Left-to-right sum of `args[start..start + len]`.
    Sum {
        d: u32,
        start: u32,
        len: u32,
    },
    /// Left-to-right product of `args[start..start + len]`.
    Prod {
        d: u32,
        start: u32,
        len: u32,
    },
    /// External call `calls[call]`.
    Ext {
        d: u32,
        call: u32,
    },
}

#[derive(Clone, Copy)]
struct ExtCall {
    func: u32,
    start: u32,
    len: u32,
}

/// The compiled program behind [`super::Tape`].
#[derive(Clone)]
pub(crate) struct Program {
    code: Vec<Ins>,
    /// Operand registers of `Sum`, `Prod` and `Ext` instructions.
    args: Vec<u32>,
    calls: Vec<ExtCall>,
    funcs: Vec<ExternalEval>,
    consts: Vec<f64>,
    n_inputs: usize,
    outputs: Vec<u32>,
    /// First register of the external-argument area.
    scratch: usize,
    work_len: usize,
}

/// Lowering from arena nodes to IR.
struct Lower<'a> {
    arena: &'a Arena,
    ops: Vec<Op>,
    index: HashMap<Op, Ir>,
    /// External ids of the functions used, in table order.
    funcs: Vec<super::ExternalId>,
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
                    let (neg, first) = terms[0];
                    let mut acc = if neg { self.un(Un::Neg, first) } else { first };
                    for &(neg, v) in &terms[1..] {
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

impl Program {
    pub(crate) fn compile(arena: &Arena, roots: &[ExprId], inputs: &[ExprId]) -> Result<Self> {
        let mut lower = Lower {
            arena,
            ops: Vec::new(),
            index: HashMap::new(),
            funcs: Vec::new(),
        };
        let mut slot: HashMap<ExprId, u32> = HashMap::new();
        for (i, &e) in inputs.iter().enumerate() {
            slot.entry(e).or_insert(i as u32);
        }
        let mut ir: HashMap<ExprId, Ir> = HashMap::new();
        for id in post_order(&arena.store, roots, |id| !slot.contains_key(&id)) {
            let v = match slot.get(&id) {
                Some(&s) => lower.op(Op::Input(s)),
                None => lower.node(id, &ir)?,
            };
            ir.insert(id, v);
        }
        let outputs: Vec<Ir> = roots.iter().map(|r| ir[r]).collect();
        let funcs = lower
            .funcs
            .iter()
            .map(|&f| arena.store.external(f).eval.clone())
            .collect();
        Ok(allocate(&lower.ops, &outputs, inputs.len(), funcs))
    }

    pub(crate) fn n_inputs(&self) -> usize {
        self.n_inputs
    }

    pub(crate) fn n_outputs(&self) -> usize {
        self.outputs.len()
    }

    pub(crate) fn work_len(&self) -> usize {
        self.work_len
    }

    pub(crate) fn instruction_count(&self) -> usize {
        self.code.len()
    }

    pub(crate) fn eval(&self, inputs: &[f64], outputs: &mut [f64], w: &mut [f64]) {
        assert_eq!(
            inputs.len(),
            self.n_inputs,
            "Tape::eval: wrong number of inputs"
        );
        assert_eq!(
            outputs.len(),
            self.outputs.len(),
            "Tape::eval: wrong number of outputs"
        );
        assert_eq!(
            w.len(),
            self.work_len,
            "Tape::eval: work buffer of wrong length"
        );
        let n = self.n_inputs;
        w[..n].copy_from_slice(inputs);
        w[n..n + self.consts.len()].copy_from_slice(&self.consts);
        for ins in &self.code {
            match *ins {
                Ins::Add { d, a, b } => w[d as usize] = w[a as usize] + w[b as usize],
                Ins::Sub { d, a, b } => w[d as usize] = w[a as usize] - w[b as usize],
                Ins::Mul { d, a, b } => w[d as usize] = w[a as usize] * w[b as usize],
                Ins::Div { d, a, b } => w[d as usize] = w[a as usize] / w[b as usize],
                Ins::Neg { d, a } => w[d as usize] = -w[a as usize],
                Ins::Square { d, a } => {
                    let x = w[a as usize];
                    w[d as usize] = x * x;
                }
                Ins::Recip { d, a } => w[d as usize] = 1.0 / w[a as usize],
                Ins::Powi { d, a, n } => w[d as usize] = num::powi(w[a as usize], n),
                Ins::Powf { d, a, b } => w[d as usize] = w[a as usize].powf(w[b as usize]),
                Ins::Pow { d, a, b } => w[d as usize] = num::pow(w[a as usize], w[b as usize]),
                Ins::F1 { f, d, a } => w[d as usize] = num::apply1(f, w[a as usize]),
                Ins::F2 { f, d, a, b } => {
                    w[d as usize] = num::apply2(f, w[a as usize], w[b as usize]);
                }
                Ins::Sum { d, start, len } => {
                    let args = &self.args[start as usize..(start + len) as usize];
                    let acc = args[1..]
                        .iter()
                        .fold(w[args[0] as usize], |acc, &r| acc + w[r as usize]);
                    w[d as usize] = acc;
                }
                Ins::Prod { d, start, len } => {
                    let args = &self.args[start as usize..(start + len) as usize];
                    let acc = args[1..]
                        .iter()
                        .fold(w[args[0] as usize], |acc, &r| acc * w[r as usize]);
                    w[d as usize] = acc;
                }
                Ins::Ext { d, call } => {
                    let c = self.calls[call as usize];
                    let args = &self.args[c.start as usize..(c.start + c.len) as usize];
                    let s = self.scratch;
                    for (k, &r) in args.iter().enumerate() {
                        w[s + k] = w[r as usize];
                    }
                    let v = (self.funcs[c.func as usize])(&w[s..s + args.len()]);
                    w[d as usize] = v;
                }
            }
        }
        for (o, &r) in outputs.iter_mut().zip(&self.outputs) {
            *o = w[r as usize];
        }
    }
}

/// Register allocation and instruction selection for lowered `ops`.
fn allocate(ops: &[Op], outputs: &[Ir], n_inputs: usize, funcs: Vec<ExternalEval>) -> Program {
    // Liveness: a value is needed when a root or a needed value uses it. `last[i]`
    // is the position of its last use (`usize::MAX` for roots: kept to the end).
    let mut needed = vec![false; ops.len()];
    let mut last = vec![0usize; ops.len()];
    for &r in outputs {
        needed[r as usize] = true;
        last[r as usize] = usize::MAX;
    }
    for i in (0..ops.len()).rev() {
        if needed[i] {
            for &o in ops[i].operands() {
                needed[o as usize] = true;
                last[o as usize] = last[o as usize].max(i);
            }
        }
    }
    // Leaves live in fixed registers.
    let mut reg = vec![u32::MAX; ops.len()];
    let mut consts = Vec::new();
    for (i, op) in ops.iter().enumerate() {
        match op {
            Op::Input(s) => reg[i] = *s,
            Op::Const(bits) if needed[i] => {
                reg[i] = (n_inputs + consts.len()) as u32;
                consts.push(f64::from_bits(*bits));
            }
            _ => {}
        }
    }
    let mut next = (n_inputs + consts.len()) as u32;
    let mut free: Vec<u32> = Vec::new();
    let mut code = Vec::new();
    let mut args = Vec::new();
    let mut calls = Vec::new();
    let mut max_arity = 0;
    for (i, op) in ops.iter().enumerate() {
        if !needed[i] || matches!(op, Op::Input(_) | Op::Const(_)) {
            continue;
        }
        let r = |o: Ir| reg[o as usize];
        let mut list = |v: &[Ir]| {
            let start = args.len() as u32;
            args.extend(v.iter().map(|&o| r(o)));
            (start, v.len() as u32)
        };
        // Operands are read before the destination is written, so a register
        // freed here may be the destination of this very instruction.
        let operands = op.operands();
        for (k, &o) in operands.iter().enumerate() {
            let is_temp = !matches!(ops[o as usize], Op::Input(_) | Op::Const(_));
            if is_temp && last[o as usize] == i && !operands[..k].contains(&o) {
                free.push(reg[o as usize]);
            }
        }
        let d = free.pop().unwrap_or_else(|| {
            next += 1;
            next - 1
        });
        let ins = match op {
            Op::Un(u, [a]) => {
                let a = r(*a);
                match *u {
                    Un::Neg => Ins::Neg { d, a },
                    Un::Square => Ins::Square { d, a },
                    Un::Recip => Ins::Recip { d, a },
                    Un::Powi(n) => Ins::Powi { d, a, n },
                    Un::F1(f) => Ins::F1 { f, d, a },
                }
            }
            Op::Bin(bin, [a, b]) => {
                let (a, b) = (r(*a), r(*b));
                match *bin {
                    Bin::Add => Ins::Add { d, a, b },
                    Bin::Sub => Ins::Sub { d, a, b },
                    Bin::Mul => Ins::Mul { d, a, b },
                    Bin::Div => Ins::Div { d, a, b },
                    Bin::Powf => Ins::Powf { d, a, b },
                    Bin::Pow => Ins::Pow { d, a, b },
                    Bin::F2(f) => Ins::F2 { f, d, a, b },
                }
            }
            Op::Sum(v) => {
                let (start, len) = list(v);
                Ins::Sum { d, start, len }
            }
            Op::Prod(v) => {
                let (start, len) = list(v);
                Ins::Prod { d, start, len }
            }
            Op::Ext(func, v) => {
                let (start, len) = list(v);
                max_arity = max_arity.max(v.len());
                calls.push(ExtCall {
                    func: *func,
                    start,
                    len,
                });
                Ins::Ext {
                    d,
                    call: (calls.len() - 1) as u32,
                }
            }
            Op::Input(_) | Op::Const(_) => continue,
        };
        reg[i] = d;
        code.push(ins);
    }
    let scratch = next as usize;
    Program {
        code,
        args,
        calls,
        funcs,
        consts,
        n_inputs,
        outputs: outputs.iter().map(|&o| reg[o as usize]).collect(),
        scratch,
        work_len: scratch + max_arity,
    }
}
