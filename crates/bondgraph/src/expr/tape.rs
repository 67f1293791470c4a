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

/// One instruction; `d` is the destination register, `a`, `b` operand registers
/// and `k` an index into the immediate constants. Kept at 16 bytes.
#[derive(Clone, Copy, Debug)]
enum Ins {
    Add { d: u32, a: u32, b: u32 },
    Sub { d: u32, a: u32, b: u32 },
    Mul { d: u32, a: u32, b: u32 },
    Div { d: u32, a: u32, b: u32 },
    AddC { d: u32, a: u32, k: u32 },
    MulC { d: u32, a: u32, k: u32 },
    /// `a / c`
    DivC { d: u32, a: u32, k: u32 },
    /// `c / a`
    CDiv { d: u32, a: u32, k: u32 },
    /// `a.powf(c)` for a non-integer constant `c`.
    PowfC { d: u32, a: u32, k: u32 },
    Neg { d: u32, a: u32 },
    Square { d: u32, a: u32 },
    Recip { d: u32, a: u32 },
    Powi { d: u32, a: u32, n: i32 },
    Pow { d: u32, a: u32, b: u32 },
    F1 { f: Func1, d: u32, a: u32 },
    F2 { f: Func2, d: u32, a: u32, b: u32 },
    /// Left-to-right sum of `args[start..start + len]`.
    Sum { d: u32, start: u32, len: u32 },
    /// Left-to-right product of `args[start..start + len]`.
    Prod { d: u32, start: u32, len: u32 },
    /// External call `calls[call]`.
    Ext { d: u32, call: u32 },
}

#[derive(Clone, Copy)]
struct ExtCall {
    func: u32,
    start: u32,
    len: u32,
}

/// The compiled program behind [`super::Tape`].
///
/// Work buffer layout: `[inputs | register constants | outputs | temporaries |
/// external arguments]`. Roots write straight into the output area, so the
/// outputs leave with one copy.
#[derive(Clone)]
pub(crate) struct Program {
    code: Vec<Ins>,
    /// Constants read by the `…C` instructions.
    imms: Vec<f64>,
    /// Constants needed in registers, copied in on every evaluation.
    consts: Vec<f64>,
    /// Operand registers of `Sum`, `Prod` and `Ext` instructions.
    args: Vec<u32>,
    calls: Vec<ExtCall>,
    funcs: Vec<ExternalEval>,
    n_inputs: usize,
    n_outputs: usize,
    /// First register of the output area.
    out_base: usize,
    /// `(output, register)` for outputs that are not computed into the output area
    /// (inputs, constants, repeated roots).
    out_copies: Vec<(u32, u32)>,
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
        self.n_outputs
    }

    pub(crate) fn work_len(&self) -> usize {
        self.work_len
    }

    pub(crate) fn instruction_count(&self) -> usize {
        self.code.len()
    }

    pub(crate) fn eval(&self, inputs: &[f64], outputs: &mut [f64], w: &mut [f64]) {
        assert_eq!(inputs.len(), self.n_inputs, "Tape::eval: wrong number of inputs");
        assert_eq!(outputs.len(), self.n_outputs, "Tape::eval: wrong number of outputs");
        assert_eq!(w.len(), self.work_len, "Tape::eval: work buffer of wrong length");
        let n = self.n_inputs;
        w[..n].copy_from_slice(inputs);
        w[n..n + self.consts.len()].copy_from_slice(&self.consts);
        let k = &self.imms;
        for ins in &self.code {
            match *ins {
                Ins::Add { d, a, b } => w[d as usize] = w[a as usize] + w[b as usize],
                Ins::Sub { d, a, b } => w[d as usize] = w[a as usize] - w[b as usize],
                Ins::Mul { d, a, b } => w[d as usize] = w[a as usize] * w[b as usize],
                Ins::Div { d, a, b } => w[d as usize] = w[a as usize] / w[b as usize],
                Ins::AddC { d, a, k: c } => w[d as usize] = w[a as usize] + k[c as usize],
                Ins::MulC { d, a, k: c } => w[d as usize] = w[a as usize] * k[c as usize],
                Ins::DivC { d, a, k: c } => w[d as usize] = w[a as usize] / k[c as usize],
                Ins::CDiv { d, a, k: c } => w[d as usize] = k[c as usize] / w[a as usize],
                Ins::PowfC { d, a, k: c } => w[d as usize] = w[a as usize].powf(k[c as usize]),
                Ins::Neg { d, a } => w[d as usize] = -w[a as usize],
                Ins::Square { d, a } => {
                    let x = w[a as usize];
                    w[d as usize] = x * x;
                }
                Ins::Recip { d, a } => w[d as usize] = 1.0 / w[a as usize],
                Ins::Powi { d, a, n } => w[d as usize] = num::powi(w[a as usize], n),
                Ins::Pow { d, a, b } => w[d as usize] = num::pow(w[a as usize], w[b as usize]),
                Ins::F1 { f, d, a } => w[d as usize] = num::apply1(f, w[a as usize]),
                Ins::F2 { f, d, a, b } => {
                    w[d as usize] = num::apply2(f, w[a as usize], w[b as usize]);
                }
                Ins::Sum { d, start, len } => {
                    let args = &self.args[start as usize..(start + len) as usize];
                    let first = w[args[0] as usize];
                    w[d as usize] = args[1..].iter().fold(first, |acc, &r| acc + w[r as usize]);
                }
                Ins::Prod { d, start, len } => {
                    let args = &self.args[start as usize..(start + len) as usize];
                    let first = w[args[0] as usize];
                    w[d as usize] = args[1..].iter().fold(first, |acc, &r| acc * w[r as usize]);
                }
                Ins::Ext { d, call } => {
                    let c = self.calls[call as usize];
                    let args = &self.args[c.start as usize..(c.start + c.len) as usize];
                    let s = self.scratch;
                    for (i, &r) in args.iter().enumerate() {
                        w[s + i] = w[r as usize];
                    }
                    w[d as usize] = (self.funcs[c.func as usize])(&w[s..s + args.len()]);
                }
            }
        }
        outputs.copy_from_slice(&w[self.out_base..self.out_base + self.n_outputs]);
        for &(o, r) in &self.out_copies {
            outputs[o as usize] = w[r as usize];
        }
    }
}

/// Which operand of `op`, a constant, becomes an immediate.
fn immediate(op: &Op, ops: &[Op]) -> Option<usize> {
    let is_const = |o: Ir| matches!(ops[o as usize], Op::Const(_));
    match op {
        Op::Bin(Bin::Add | Bin::Mul | Bin::Div, [a, b]) => {
            if is_const(*b) {
                Some(1)
            } else if is_const(*a) {
                Some(0)
            } else {
                None
            }
        }
        Op::Bin(Bin::Powf, _) => Some(1),
        _ => None,
    }
}

/// Register allocation and instruction selection for lowered `ops`.
fn allocate(ops: &[Op], roots: &[Ir], n_inputs: usize, funcs: Vec<ExternalEval>) -> Program {
    let is_leaf = |i: usize| matches!(ops[i], Op::Input(_) | Op::Const(_));
    // Liveness: a value is needed when a root or a needed value uses it. `last[i]`
    // is the position of its last use (`usize::MAX` for roots: kept to the end).
    // A constant needs a register unless it is only ever an immediate.
    let mut needed = vec![false; ops.len()];
    let mut in_reg = vec![false; ops.len()];
    let mut last = vec![0usize; ops.len()];
    for &r in roots {
        needed[r as usize] = true;
        in_reg[r as usize] = true;
        last[r as usize] = usize::MAX;
    }
    for i in (0..ops.len()).rev() {
        if needed[i] {
            let imm = immediate(&ops[i], ops);
            for (pos, &o) in ops[i].operands().iter().enumerate() {
                needed[o as usize] = true;
                in_reg[o as usize] |= imm != Some(pos);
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
            Op::Const(bits) if in_reg[i] => {
                reg[i] = (n_inputs + consts.len()) as u32;
                consts.push(f64::from_bits(*bits));
            }
            _ => {}
        }
    }
    // Each computed root gets its slot of the output area.
    let out_base = n_inputs + consts.len();
    let mut out_slot: HashMap<Ir, u32> = HashMap::new();
    let mut copies = Vec::new();
    for (j, &r) in roots.iter().enumerate() {
        if is_leaf(r as usize) || out_slot.contains_key(&r) {
            copies.push((j as u32, r));
        } else {
            out_slot.insert(r, (out_base + j) as u32);
        }
    }
    let mut next = (out_base + roots.len()) as u32;
    let mut free: Vec<u32> = Vec::new();
    let mut code = Vec::new();
    let mut imms: Vec<f64> = Vec::new();
    let mut imm_index: HashMap<u64, u32> = HashMap::new();
    let mut args = Vec::new();
    let mut calls = Vec::new();
    let mut max_arity = 0;
    for (i, op) in ops.iter().enumerate() {
        if !needed[i] || is_leaf(i) {
            continue;
        }
        // Operands are read before the destination is written, so a register
        // freed here may be the destination of this very instruction.
        let operands = op.operands();
        for (k, &o) in operands.iter().enumerate() {
            let o = o as usize;
            if !is_leaf(o) && last[o] == i && !operands[..k].contains(&(o as Ir)) {
                free.push(reg[o]);
            }
        }
        let d = match out_slot.get(&(i as Ir)) {
            Some(&slot) => slot,
            None => free.pop().unwrap_or_else(|| {
                next += 1;
                next - 1
            }),
        };
        let r = |o: Ir| reg[o as usize];
        let mut imm = |o: Ir| {
            let Op::Const(bits) = ops[o as usize] else {
                unreachable!("immediates are constants")
            };
            *imm_index.entry(bits).or_insert_with(|| {
                imms.push(f64::from_bits(bits));
                (imms.len() - 1) as u32
            })
        };
        let mut list = |v: &[Ir]| {
            let start = args.len() as u32;
            args.extend(v.iter().map(|&o| r(o)));
            (start, v.len() as u32)
        };
        let ins = match (op, immediate(op, ops)) {
            (Op::Bin(Bin::Add, [a, b]), Some(1)) => Ins::AddC { d, a: r(*a), k: imm(*b) },
            (Op::Bin(Bin::Add, [a, b]), Some(_)) => Ins::AddC { d, a: r(*b), k: imm(*a) },
            (Op::Bin(Bin::Mul, [a, b]), Some(1)) => Ins::MulC { d, a: r(*a), k: imm(*b) },
            (Op::Bin(Bin::Mul, [a, b]), Some(_)) => Ins::MulC { d, a: r(*b), k: imm(*a) },
            (Op::Bin(Bin::Div, [a, b]), Some(1)) => Ins::DivC { d, a: r(*a), k: imm(*b) },
            (Op::Bin(Bin::Div, [a, b]), Some(_)) => Ins::CDiv { d, a: r(*b), k: imm(*a) },
            (Op::Bin(Bin::Powf, [a, b]), _) => Ins::PowfC { d, a: r(*a), k: imm(*b) },
            (Op::Bin(bin, [a, b]), _) => {
                let (a, b) = (r(*a), r(*b));
                match *bin {
                    Bin::Add => Ins::Add { d, a, b },
                    Bin::Sub => Ins::Sub { d, a, b },
                    Bin::Mul => Ins::Mul { d, a, b },
                    Bin::Div => Ins::Div { d, a, b },
                    Bin::Pow | Bin::Powf => Ins::Pow { d, a, b },
                    Bin::F2(f) => Ins::F2 { f, d, a, b },
                }
            }
            (Op::Un(u, [a]), _) => {
                let a = r(*a);
                match *u {
                    Un::Neg => Ins::Neg { d, a },
                    Un::Square => Ins::Square { d, a },
                    Un::Recip => Ins::Recip { d, a },
                    Un::Powi(n) => Ins::Powi { d, a, n },
                    Un::F1(f) => Ins::F1 { f, d, a },
                }
            }
            (Op::Sum(v), _) => {
                let (start, len) = list(v);
                Ins::Sum { d, start, len }
            }
            (Op::Prod(v), _) => {
                let (start, len) = list(v);
                Ins::Prod { d, start, len }
            }
            (Op::Ext(func, v), _) => {
                let (start, len) = list(v);
                max_arity = max_arity.max(v.len());
                calls.push(ExtCall { func: *func, start, len });
                Ins::Ext {
                    d,
                    call: (calls.len() - 1) as u32,
                }
            }
            (Op::Input(_) | Op::Const(_), _) => continue,
        };
        reg[i] = d;
        code.push(ins);
    }
    let scratch = next as usize;
    Program {
        code,
        imms,
        consts,
        args,
        calls,
        funcs,
        n_inputs,
        n_outputs: roots.len(),
        out_base,
        out_copies: copies.into_iter().map(|(j, r)| (j, reg[r as usize])).collect(),
        scratch,
        work_len: scratch + max_arity,
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::super::{SymbolKind, Tape};
    use super::*;

    fn arena() -> (Arena, Vec<ExprId>) {
        let mut a = Arena::new();
        let leaves = vec![
            a.symbol(SymbolKind::State, "x"),
            a.symbol(SymbolKind::State, "y"),
            a.symbol(SymbolKind::Parameter, "k"),
            a.time(),
        ];
        a.register_external("f", 3, Arc::new(|v: &[f64]| v[0] * v[1] - v[2]))
            .expect("new");
        (a, leaves)
    }

    fn parse(a: &mut Arena, leaves: &[ExprId], src: &str) -> ExprId {
        let l = leaves.to_vec();
        a.parse(src, &mut |_, n| match n {
            "x" => Some(l[0]),
            "y" => Some(l[1]),
            "k" => Some(l[2]),
            "t" => Some(l[3]),
            _ => None,
        })
        .expect(src)
    }

    fn run(tape: &Tape, inputs: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; tape.n_outputs()];
        let mut work = tape.new_work();
        tape.eval(inputs, &mut out, &mut work);
        out
    }

    #[test]
    fn agrees_bitwise_with_tree_eval() {
        let (mut a, leaves) = arena();
        let srcs = [
            "x + y",
            "x - y",
            "-x - y + 3",
            "-x + y",
            "x * y * k * t",
            "-x * y / k",
            "x / y / k",
            "2 * x / 3",
            "1 / x",
            "3 / x",
            "1 / x^2 + 1 / y^3",
            "x^-3",
            "x^2 + y^2 + k^2 + t^2",
            "x^0.3 * y^x",
            "(x + y)^2 - (x - y)^2 * k",
            "sin(x) + cos(y) + tan(k) + sqrt(t) + exp(-x) + ln(y)",
            "abs(x - y) + sign(x - 1) + step(y - 1)",
            "atan2(y, x) * min(x, k) - max(y, t)",
            "atan2(2, x) + min(x, 1)",
            "f(x, y^2, sin(k)) / f(1, 2, 3)",
            "k * (x - y) - 0.5 * (y - t)",
            "x^y^k",
            "3",
            "x",
            "x + y",
            "1 / 0 + x",
        ];
        let roots: Vec<ExprId> = srcs.iter().map(|s| parse(&mut a, &leaves, s)).collect();
        let tape = Tape::compile(&a, &roots, &leaves).expect("all bound");
        assert_eq!((tape.n_inputs(), tape.n_outputs()), (4, srcs.len()));
        for point in [[1.3, 0.7, 2.1, 0.25], [-0.4, 1.9, 0.6, 3.5], [2.0, 2.0, 2.0, 2.0]] {
            let out = run(&tape, &point);
            for (i, &r) in roots.iter().enumerate() {
                let tree = a.eval(r, &|id| leaves.iter().position(|&l| l == id).map(|k| point[k]));
                let tree = tree.expect("bound");
                assert!(
                    tree.to_bits() == out[i].to_bits() || (tree.is_nan() && out[i].is_nan()),
                    "{}: tape {} vs tree {tree}",
                    srcs[i],
                    out[i]
                );
            }
        }
    }

    #[test]
    fn shared_work_is_done_once() {
        let (mut a, leaves) = arena();
        // sin(x) appears in both roots: sin, add, mul.
        let r1 = parse(&mut a, &leaves, "sin(x) + y");
        let r2 = parse(&mut a, &leaves, "sin(x) * y");
        let tape = Tape::compile(&a, &[r1, r2], &leaves).expect("bound");
        assert_eq!(tape.instruction_count(), 3);
        // `x / k` is shared by `x / k` and the subtracted term of `y - x / k`: one
        // division and one subtraction, no negation.
        let r1 = parse(&mut a, &leaves, "x / k");
        let r2 = parse(&mut a, &leaves, "y - x / k");
        let tape = Tape::compile(&a, &[r1, r2], &leaves).expect("bound");
        assert_eq!(tape.instruction_count(), 2);
        assert_eq!(run(&tape, &[3.0, 1.0, 2.0, 0.0]), vec![1.5, -0.5]);
        // `-x + y` is one subtraction.
        let r = parse(&mut a, &leaves, "-x + y");
        let tape = Tape::compile(&a, &[r], &leaves).expect("bound");
        assert_eq!(tape.instruction_count(), 1);
        // Leaves, numbers and repeated roots need no instruction.
        let three = a.num(3.0);
        let tape = Tape::compile(&a, &[leaves[1], three, r1, r1], &leaves).expect("bound");
        assert_eq!(tape.instruction_count(), 1);
        assert_eq!(run(&tape, &[3.0, 7.0, 2.0, 0.0]), vec![7.0, 3.0, 1.5, 1.5]);
    }

    #[test]
    fn registers_are_reused() {
        let (mut a, leaves) = arena();
        let mut e = leaves[0];
        for i in 0..1000 {
            e = a.call1(if i % 2 == 0 { Func1::Sin } else { Func1::Cos }, e);
            e = a.add(e, leaves[1]);
        }
        let tape = Tape::compile(&a, &[e], &leaves).expect("bound");
        assert_eq!(tape.instruction_count(), 2000);
        // 4 inputs, the output, and one temporary reused all the way.
        assert_eq!(tape.work_len(), 6);
        let point = [0.5, 0.1, 0.0, 0.0];
        let tree = a.eval(e, &|id| leaves.iter().position(|&l| l == id).map(|k| point[k]));
        assert_eq!(run(&tape, &point)[0].to_bits(), tree.expect("bound").to_bits());
    }

    #[test]
    fn unbound_leaf_is_an_error() {
        let (mut a, leaves) = arena();
        let e = parse(&mut a, &leaves, "x + t");
        let err = Tape::compile(&a, &[e], &leaves[..2]).expect_err("t is not an input");
        assert_eq!(err, Error::UnboundSymbol { name: "t".into() });
        let e = parse(&mut a, &leaves, "k * 2");
        let err = Tape::compile(&a, &[e], &leaves[..2]).expect_err("k is not an input");
        assert_eq!(err, Error::UnboundSymbol { name: "k".into() });
    }

    #[test]
    fn tape_is_send_sync_clone() {
        fn check<T: Send + Sync + Clone>() {}
        check::<Tape>();
    }
}
