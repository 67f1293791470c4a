//! Register allocation and instruction selection, over the order `order` plans.
//! Registers are allocated by a linear scan that recycles a register after its
//! last use (vector batches take fresh consecutive ones instead). Batches whose
//! triples step evenly become strided runs.

use rustc_hash::FxHashMap as HashMap;

use super::super::ExternalEval;
use super::interpreter::{ExtCall, Ins, Kind, Program, Run};
use super::lower::{Bin, Ir, Lowered, Op, Un};
use super::order::{self, Plan};

/// Shortest strided run worth its own instruction.
const RUN_MIN: usize = 4;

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

/// The batch operation of a simple `op` whose immediate operand is `imm`.
fn kind(op: &Op, imm: Option<usize>) -> Option<Kind> {
    Some(match (op, imm) {
        (Op::Bin(Bin::Add, _), None) => Kind::Add,
        (Op::Bin(Bin::Add, _), Some(_)) => Kind::AddC,
        (Op::Bin(Bin::Sub, _), _) => Kind::Sub,
        (Op::Bin(Bin::Mul, _), None) => Kind::Mul,
        (Op::Bin(Bin::Mul, _), Some(_)) => Kind::MulC,
        (Op::Bin(Bin::Div, _), None) => Kind::Div,
        (Op::Bin(Bin::Div, _), Some(1)) => Kind::DivC,
        (Op::Bin(Bin::Div, _), Some(_)) => Kind::CDiv,
        (Op::Un(Un::Neg, _), _) => Kind::Neg,
        (Op::Un(Un::Square, _), _) => Kind::Square,
        (Op::Un(Un::Recip, _), _) => Kind::Recip,
        _ => return None,
    })
}

/// Emits the operations of one batch: strided runs where the triples step
/// evenly, a triple batch for the rest.
fn emit_batch(
    kind: Kind,
    ops: &[[u32; 3]],
    code: &mut Vec<Ins>,
    tri: &mut Vec<[u32; 3]>,
    runs: &mut Vec<Run>,
) {
    let mut loose = tri.len();
    let flush = |code: &mut Vec<Ins>, tri: &Vec<[u32; 3]>, loose: usize| {
        if tri.len() > loose {
            code.push(Ins::Batch {
                kind,
                start: loose as u32,
                len: (tri.len() - loose) as u32,
            });
        }
    };
    let step = |x: [u32; 3], y: [u32; 3]| -> Option<[u32; 3]> {
        Some([
            y[0].checked_sub(x[0])?,
            y[1].checked_sub(x[1])?,
            y[2].checked_sub(x[2])?,
        ])
    };
    let mut j = 0;
    while j < ops.len() {
        let stride = ops.get(j + 1).and_then(|&next| step(ops[j], next));
        let mut len = 1;
        if let Some(s) = stride {
            while j + len < ops.len() && step(ops[j + len - 1], ops[j + len]) == Some(s) {
                len += 1;
            }
        }
        match stride {
            Some([sd, sa, sb]) if len >= RUN_MIN => {
                flush(code, tri, loose);
                let [d, a, b] = ops[j];
                runs.push(Run {
                    d,
                    a,
                    b,
                    sd,
                    sa,
                    sb,
                    len: len as u32,
                });
                code.push(Ins::Run {
                    kind,
                    run: (runs.len() - 1) as u32,
                });
                loose = tri.len();
                j += len;
            }
            _ => {
                tri.push(ops[j]);
                j += 1;
            }
        }
    }
    flush(code, tri, loose);
}

/// Immediate constants, one per use (not shared: then the immediates of a
/// batch step as evenly as its registers).
#[derive(Default)]
struct Imms {
    values: Vec<f64>,
}

impl Imms {
    fn get(&mut self, op: &Op) -> u32 {
        let Op::Const(bits) = *op else {
            unreachable!("only constants become immediates")
        };
        self.values.push(f64::from_bits(bits));
        (self.values.len() - 1) as u32
    }
}

pub(super) fn allocate(lowered: &Lowered, n_inputs: usize, funcs: Vec<ExternalEval>) -> Program {
    let (ops, roots) = (&lowered.ops[..], &lowered.roots[..]);
    let n = ops.len();
    let is_leaf = |i: usize| matches!(ops[i], Op::Input(_) | Op::Const(_));
    let imm: Vec<Option<usize>> = ops.iter().map(|op| immediate(op, ops)).collect();

    // A value is needed when a root or a needed value uses it; a constant needs a
    // register unless it is only ever an immediate.
    let mut needed = vec![false; n];
    let mut in_reg = vec![false; n];
    for &r in roots {
        needed[r as usize] = true;
        in_reg[r as usize] = true;
    }
    for i in (0..n).rev() {
        if needed[i] {
            for (pos, &o) in ops[i].operands().iter().enumerate() {
                needed[o as usize] = true;
                in_reg[o as usize] |= imm[i] != Some(pos);
            }
        }
    }

    let kinds: Vec<Option<Kind>> = (0..n).map(|i| kind(&ops[i], imm[i])).collect();
    let Plan {
        order,
        vector,
        starts,
    } = order::plan(ops, &needed, &kinds);

    // `last[i]`: position in `order` of the last use; roots are kept to the end.
    let mut last = vec![0usize; n];
    for (p, &i) in order.iter().enumerate() {
        for &o in ops[i].operands() {
            last[o as usize] = p;
        }
    }
    for &r in roots {
        last[r as usize] = usize::MAX;
    }

    // Leaves live in fixed registers, computed roots in their output slot.
    let mut reg = vec![u32::MAX; n];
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
    let out_base = n_inputs + consts.len();
    let mut out_slot: HashMap<Ir, usize> = HashMap::default();
    for (j, &r) in roots.iter().enumerate() {
        if !is_leaf(r as usize) {
            out_slot.entry(r).or_insert(j);
        }
    }
    let slot_of = |i: usize| out_slot.get(&(i as Ir)).map(|&j| (out_base + j) as u32);
    let mut next = (out_base + roots.len()) as u32;
    let mut free: Vec<u32> = Vec::new();
    let mut code = Vec::new();
    let mut tri: Vec<[u32; 3]> = Vec::new();
    let mut runs: Vec<Run> = Vec::new();
    let mut imms = Imms::default();
    let mut args = Vec::new();
    let mut calls = Vec::new();
    let mut max_arity = 0;
    // The batch being filled: its kind and triples.
    let mut open: Option<Kind> = None;
    let mut pending: Vec<[u32; 3]> = Vec::new();
    let mut close = |open: &mut Option<Kind>, pending: &mut Vec<[u32; 3]>, code: &mut Vec<Ins>| {
        if let Some(kind) = open.take() {
            emit_batch(kind, pending, code, &mut tri, &mut runs);
            pending.clear();
        }
    };
    for (p, &i) in order.iter().enumerate() {
        if starts[p] {
            close(&mut open, &mut pending, &mut code);
        }
        let op = &ops[i];
        // Operands are read before the destination is written, so a register
        // freed here may be the destination of this very operation.
        let operands = op.operands();
        for (k, &o) in operands.iter().enumerate() {
            let o = o as usize;
            if !is_leaf(o) && last[o] == p && !operands[..k].contains(&(o as Ir)) {
                free.push(reg[o]);
            }
        }
        let fresh = |next: &mut u32| {
            *next += 1;
            *next - 1
        };
        let d = match slot_of(i) {
            Some(slot) => slot,
            None if vector[p] => fresh(&mut next),
            None => free.pop().unwrap_or_else(|| fresh(&mut next)),
        };
        reg[i] = d;
        let r = |o: &Ir| reg[*o as usize];

        if let Some(kind) = kinds[i] {
            let triple = match (op, imm[i]) {
                (Op::Bin(_, [a, b]), None) => [d, r(a), r(b)],
                (Op::Bin(_, [a, b]), Some(1)) => [d, r(a), imms.get(&ops[*b as usize])],
                (Op::Bin(_, [a, b]), Some(_)) => [d, r(b), imms.get(&ops[*a as usize])],
                (Op::Un(_, [a]), _) => [d, r(a), 0],
                _ => unreachable!("batch kinds are unary or binary"),
            };
            if open.is_some_and(|k| k != kind) {
                close(&mut open, &mut pending, &mut code);
            }
            open = Some(kind);
            pending.push(triple);
            continue;
        }
        close(&mut open, &mut pending, &mut code);
        let mut list = |v: &[Ir]| {
            let start = args.len() as u32;
            args.extend(v.iter().map(r));
            (start, v.len() as u32)
        };
        code.push(match op {
            Op::Bin(Bin::Powf, [a, b]) => Ins::PowfC {
                d,
                a: r(a),
                k: imms.get(&ops[*b as usize]),
            },
            Op::Bin(Bin::Pow, [a, b]) => Ins::Pow {
                d,
                a: r(a),
                b: r(b),
            },
            Op::Bin(Bin::F2(f), [a, b]) => Ins::F2 {
                f: *f,
                d,
                a: r(a),
                b: r(b),
            },
            Op::Un(Un::Powi(n), [a]) => Ins::Powi { d, a: r(a), n: *n },
            Op::Un(Un::F1(f), [a]) => Ins::F1 { f: *f, d, a: r(a) },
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
            _ => unreachable!("leaves and batch kinds are handled above"),
        });
    }
    close(&mut open, &mut pending, &mut code);

    let scratch = next as usize;
    Program {
        code,
        tri,
        runs,
        imms: imms.values,
        consts,
        args,
        calls,
        funcs,
        n_inputs,
        n_outputs: roots.len(),
        out_base,
        out_copies: roots
            .iter()
            .enumerate()
            .filter(|&(j, &r)| out_slot.get(&r) != Some(&j))
            .map(|(j, &r)| (j as u32, reg[r as usize]))
            .collect(),
        scratch,
        work_len: scratch + max_arity,
    }
}
