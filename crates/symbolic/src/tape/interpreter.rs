//! The register interpreter: the program that `alloc` makes, and its
//! evaluation.
//!
//! Simple arithmetic comes in batches: one instruction applies one operation to
//! many independent register triples, so the interpreter dispatches once per
//! batch rather than once per operation. Where the triples of a batch step
//! through registers with constant strides (as they do for models built from many
//! alike elements, such as a chain of masses and springs) the batch becomes a
//! strided run, which needs no triple table and, when consecutive, runs as a
//! plain loop over slices (see `kernel`).

use super::super::num;
use super::super::{ExternalEval, Func1, Func2};
use super::{check_lengths, kernel};

/// The operation of a batch. `C` forms take an immediate constant as operand `b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Add,
    Sub,
    Mul,
    Div,
    /// `a + c`
    AddC,
    /// `a · c`
    MulC,
    /// `a / c`
    DivC,
    /// `c / a`
    CDiv,
    Neg,
    Square,
    Recip,
}

/// One instruction; `d` is the destination register, `a`, `b` operand registers
/// and `k` an index into the immediate constants. Kept at 16 bytes.
#[derive(Clone, Copy, Debug)]
pub(super) enum Ins {
    /// `tri[start..start + len]`: `[d, a, b]` triples, each `d = kind(a, b)`, in
    /// order.
    Batch {
        kind: Kind,
        start: u32,
        len: u32,
    },
    /// `runs[run]`.
    Run {
        kind: Kind,
        run: u32,
    },
    /// `a.powf(c)` for a non-integer constant `c`.
    PowfC {
        d: u32,
        a: u32,
        k: u32,
    },
    Powi {
        d: u32,
        a: u32,
        n: i32,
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

/// `len` operations `d + j·sd = kind(a + j·sa, b + j·sb)` for `j` in `0..len`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Run {
    pub(super) d: u32,
    pub(super) a: u32,
    pub(super) b: u32,
    pub(super) sd: u32,
    pub(super) sa: u32,
    pub(super) sb: u32,
    pub(super) len: u32,
}

#[derive(Clone, Copy)]
pub(super) struct ExtCall {
    pub(super) func: u32,
    pub(super) start: u32,
    pub(super) len: u32,
}

/// The compiled program behind an interpreted [`Tape`](crate::Tape).
///
/// Work buffer layout: `[inputs | register constants | outputs | temporaries |
/// external arguments]`. Roots are computed straight into the output area, so
/// the outputs leave with one copy.
#[derive(Clone)]
pub(crate) struct Program {
    pub(super) code: Vec<Ins>,
    /// Register triples of the batches.
    pub(super) tri: Vec<[u32; 3]>,
    pub(super) runs: Vec<Run>,
    /// Constants read by the `C` operations.
    pub(super) imms: Vec<f64>,
    /// Constants needed in registers, copied in on every evaluation.
    pub(super) consts: Vec<f64>,
    /// Operand registers of `Sum`, `Prod` and `Ext` instructions.
    pub(super) args: Vec<u32>,
    pub(super) calls: Vec<ExtCall>,
    pub(super) funcs: Vec<ExternalEval>,
    pub(super) n_inputs: usize,
    pub(super) n_outputs: usize,
    /// First register of the output area.
    pub(super) out_base: usize,
    /// `(output, register)` for outputs not computed into the output area
    /// (inputs, constants, repeated roots).
    pub(super) out_copies: Vec<(u32, u32)>,
    /// First register of the external-argument area.
    pub(super) scratch: usize,
    pub(super) work_len: usize,
}

impl Program {
    /// Operations executed per evaluation (a batch counts each of its operations).
    pub(crate) fn instruction_count(&self) -> usize {
        let batched: usize = self
            .code
            .iter()
            .map(|ins| match ins {
                Ins::Batch { len, .. } => *len as usize - 1,
                Ins::Run { run, .. } => self.runs[*run as usize].len as usize - 1,
                _ => 0,
            })
            .sum();
        self.code.len() + batched
    }

    pub(crate) fn eval(&self, inputs: &[f64], outputs: &mut [f64], w: &mut [f64]) {
        check_lengths(
            [inputs.len(), outputs.len(), w.len()],
            [self.n_inputs, self.n_outputs, self.work_len],
        );
        w[..self.n_inputs].copy_from_slice(inputs);
        self.run(outputs, w);
    }

    /// Evaluates with the inputs already in the first registers of `w`.
    pub(crate) fn eval_frame(&self, w: &mut [f64], outputs: &mut [f64]) {
        check_lengths(
            [self.n_inputs, outputs.len(), w.len()],
            [self.n_inputs, self.n_outputs, self.work_len],
        );
        self.run(outputs, w);
    }

    fn run(&self, outputs: &mut [f64], w: &mut [f64]) {
        let n = self.n_inputs;
        w[n..n + self.consts.len()].copy_from_slice(&self.consts);
        for ins in &self.code {
            match *ins {
                Ins::Batch { kind, start, len } => {
                    let tri = &self.tri[start as usize..(start + len) as usize];
                    kernel::batch(kind, tri, w, &self.imms);
                }
                Ins::Run { kind, run } => kernel::run(kind, self.runs[run as usize], w, &self.imms),
                Ins::PowfC { d, a, k } => w[d as usize] = w[a as usize].powf(self.imms[k as usize]),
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
