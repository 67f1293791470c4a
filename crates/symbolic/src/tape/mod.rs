//! Compilation of expressions to a flat register program: `lower` turns arena
//! nodes into a hash-consed IR, `order` plans the execution order, `alloc`
//! allocates registers and selects instructions, and this module (with the loops
//! in `kernel`) runs the result.
//!
//! Simple arithmetic comes in batches: one instruction applies one operation to
//! many independent register triples, so the interpreter dispatches once per
//! batch rather than once per operation. Where the triples of a batch step
//! through registers with constant strides (as they do for models built from many
//! alike elements, such as a chain of masses and springs) the batch becomes a
//! strided run, which needs no triple table and, when consecutive, runs as a
//! plain loop over slices (see `kernel`).

mod alloc;
mod kernel;
mod lower;
#[cfg(feature = "native")]
mod native;
mod order;
#[cfg(feature = "native")]
mod tiered;

#[cfg(feature = "native")]
use std::sync::Arc;

use super::num;
use super::{Arena, Backend, ExprId, ExternalEval, Func1, Func2};
use crate::error::{Error, Result};

/// Panics unless the buffers passed to an evaluation (inputs, outputs, work)
/// have the lengths the tape was compiled for: a caller bug, and for native
/// code what keeps its memory accesses in bounds.
fn check_lengths(got: [usize; 3], want: [usize; 3]) {
    let what = ["inputs", "outputs", "work buffer entries"];
    for ((g, w), what) in got.into_iter().zip(want).zip(what) {
        assert_eq!(g, w, "Tape::eval: wrong number of {what}");
    }
}

/// Operations from which a tiered tape runs looped native code, rather than
/// the interpreter, until its straight-line code is ready (tests take the
/// looped path with small tapes).
#[cfg(feature = "native")]
const LOOPED_FIRST: usize = if cfg!(test) { 16 } else { 20_000 };

/// A compiled tape on one of the backends.
#[derive(Clone)]
pub(crate) enum Code {
    Interpreted(Box<Program>),
    #[cfg(feature = "native")]
    Native(Arc<native::Native>),
    #[cfg(feature = "native")]
    Tiered(Box<tiered::Tiered>),
}

impl Code {
    pub(crate) fn compile(
        arena: &Arena,
        roots: &[ExprId],
        inputs: &[ExprId],
        backend: Backend,
    ) -> Result<Code> {
        let lowered = lower::lower(arena, roots, inputs)?;
        let funcs: Vec<ExternalEval> = lowered
            .funcs
            .iter()
            .map(|&f| arena.store.external(f).eval.clone())
            .collect();
        #[cfg(feature = "native")]
        if backend != Backend::Interpreter {
            let n_inputs = inputs.len();
            let code = match native::Blueprint::new(&lowered, n_inputs, None) {
                // Looped code is for large tapes, whose evaluations would cost
                // more on the interpreter than waiting for the code does.
                Ok(plan) if backend == Backend::Tiered && !plan.is_looped() => {
                    let first = Code::first_tier(&lowered, n_inputs, &funcs, plan.operations());
                    let tiered = tiered::Tiered::start(first, lowered, plan, funcs);
                    return Ok(Code::Tiered(Box::new(tiered)));
                }
                Ok(plan) => plan.generate(&lowered, funcs.clone(), 0, &|| true),
                Err(e) => Err(e),
            };
            match code.map(|code| Code::Native(Arc::new(code))) {
                Ok(code) => return Ok(code),
                Err(native::Unavailable(reason)) if backend == Backend::Native => {
                    return Err(Error::NativeUnavailable { reason });
                }
                // Auto, Tiered: the interpreter computes the same values.
                Err(_) => {}
            }
        }
        #[cfg(not(feature = "native"))]
        if backend == Backend::Native {
            return Err(Error::NativeUnavailable {
                reason: "symbolic was built without its `native` feature".into(),
            });
        }
        Ok(Code::Interpreted(Box::new(alloc::allocate(
            &lowered,
            inputs.len(),
            funcs,
        ))))
    }

    /// What a tiered tape runs until its straight-line code is ready: looped
    /// code from [`LOOPED_FIRST`] operations (when it can be generated), the
    /// interpreter below.
    #[cfg(feature = "native")]
    fn first_tier(
        lowered: &lower::Lowered,
        n_inputs: usize,
        funcs: &[ExternalEval],
        operations: usize,
    ) -> Code {
        let looped = (operations >= LOOPED_FIRST)
            .then(|| {
                native::Blueprint::new(lowered, n_inputs, Some(true))
                    .and_then(|plan| plan.generate(lowered, funcs.to_vec(), 0, &|| true))
                    .ok()
            })
            .flatten();
        match looped {
            Some(code) => Code::Native(Arc::new(code)),
            None => Code::Interpreted(Box::new(alloc::allocate(lowered, n_inputs, funcs.to_vec()))),
        }
    }

    /// False while a tiered tape waits for its straight-line code.
    #[cfg(all(test, feature = "native"))]
    fn settled(&self) -> bool {
        match self {
            Code::Tiered(t) => t.ready().is_some(),
            _ => true,
        }
    }

    pub(crate) fn backend(&self) -> Backend {
        match self {
            Code::Interpreted(_) => Backend::Interpreter,
            #[cfg(feature = "native")]
            Code::Native(_) => Backend::Native,
            #[cfg(feature = "native")]
            Code::Tiered(t) => match t.ready() {
                Some(_) => Backend::Native,
                None => t.first().backend(),
            },
        }
    }

    pub(crate) fn n_inputs(&self) -> usize {
        match self {
            Code::Interpreted(p) => p.n_inputs,
            #[cfg(feature = "native")]
            Code::Native(n) => n.n_inputs(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.first().n_inputs(),
        }
    }

    pub(crate) fn n_outputs(&self) -> usize {
        match self {
            Code::Interpreted(p) => p.n_outputs,
            #[cfg(feature = "native")]
            Code::Native(n) => n.n_outputs(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.first().n_outputs(),
        }
    }

    pub(crate) fn work_len(&self) -> usize {
        match self {
            Code::Interpreted(p) => p.work_len,
            #[cfg(feature = "native")]
            Code::Native(n) => n.work_len(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.work_len(),
        }
    }

    pub(crate) fn instruction_count(&self) -> usize {
        match self {
            Code::Interpreted(p) => p.instruction_count(),
            #[cfg(feature = "native")]
            Code::Native(n) => n.operations(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.first().instruction_count(),
        }
    }

    pub(crate) fn eval(&self, inputs: &[f64], outputs: &mut [f64], work: &mut [f64]) {
        match self {
            Code::Interpreted(p) => p.eval(inputs, outputs, work),
            #[cfg(feature = "native")]
            Code::Native(n) => n.eval(inputs, outputs, work),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.eval(inputs, outputs, work),
        }
    }

    pub(crate) fn in_halves(&self, half: &(dyn Fn(usize) + Sync)) {
        match self {
            Code::Interpreted(_) => {
                half(0);
                half(1);
            }
            #[cfg(feature = "native")]
            Code::Native(n) => n.in_halves(half),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.in_halves(half),
        }
    }

    pub(crate) fn frame_len(&self) -> usize {
        match self {
            // The interpreter keeps the inputs in the first registers.
            Code::Interpreted(p) => p.work_len,
            #[cfg(feature = "native")]
            Code::Native(n) => n.frame_len(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.frame_len(),
        }
    }

    pub(crate) fn eval_frame(&self, frame: &mut [f64], outputs: &mut [f64]) {
        match self {
            Code::Interpreted(p) => p.eval_frame(frame, outputs),
            #[cfg(feature = "native")]
            Code::Native(n) => n.eval_frame(frame, outputs),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.eval_frame(frame, outputs),
        }
    }
}

/// The operation of a batch. `C` forms take an immediate constant as operand `b`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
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
enum Ins {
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
struct Run {
    d: u32,
    a: u32,
    b: u32,
    sd: u32,
    sa: u32,
    sb: u32,
    len: u32,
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
/// external arguments]`. Roots are computed straight into the output area, so
/// the outputs leave with one copy.
#[derive(Clone)]
pub(crate) struct Program {
    code: Vec<Ins>,
    /// Register triples of the batches.
    tri: Vec<[u32; 3]>,
    runs: Vec<Run>,
    /// Constants read by the `C` operations.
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
    /// `(output, register)` for outputs not computed into the output area
    /// (inputs, constants, repeated roots).
    out_copies: Vec<(u32, u32)>,
    /// First register of the external-argument area.
    scratch: usize,
    work_len: usize,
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

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::super::{SymbolKind, Tape};
    use super::*;
    use crate::error::Error;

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

    /// Both backends (the native one only when built).
    const BACKENDS: &[Backend] = &[
        Backend::Interpreter,
        #[cfg(feature = "native")]
        Backend::Native,
    ];

    // Without the native backend the interpreter is the only kind of code.
    #[cfg_attr(not(feature = "native"), allow(irrefutable_let_patterns))]
    fn interpreted(a: &Arena, roots: &[ExprId], inputs: &[ExprId]) -> (Tape, Program) {
        let tape = Tape::compile_with(a, roots, inputs, Backend::Interpreter).expect("bound");
        let Code::Interpreted(prog) = &tape.code else {
            panic!("asked for the interpreter");
        };
        let prog = (**prog).clone();
        (tape, prog)
    }

    /// Evaluates with and without a frame, which must give the same bits and
    /// leave the frame's inputs as they were.
    fn run(tape: &Tape, inputs: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; tape.n_outputs()];
        let mut work = tape.new_work();
        tape.eval(inputs, &mut out, &mut work);
        let mut frame = tape.new_frame();
        frame[..inputs.len()].copy_from_slice(inputs);
        let mut in_place = vec![0.0; tape.n_outputs()];
        tape.eval_frame(&mut frame, &mut in_place);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&out), bits(&in_place));
        assert_eq!(bits(&frame[..inputs.len()]), bits(inputs));
        out
    }

    #[cfg(feature = "native")]
    #[test]
    fn tiered_tapes_switch_to_native_code_without_changing_a_bit() {
        let (mut a, leaves) = arena();
        let srcs = [
            "x^5 * y^-7 - k^13 + t^-64",
            "sin(x) + cos(y) + tan(k) + sqrt(t) + exp(-x) + ln(y)",
            "atan2(y, x) * min(x, k) - max(y, t)",
            "f(x, y^2, sin(k)) / f(1, 2, 3)",
        ];
        let roots: Vec<ExprId> = srcs.iter().map(|s| parse(&mut a, &leaves, s)).collect();
        let point = [1.3, 0.7, 2.1, 0.25];
        let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
        // One small tape (the interpreter runs first) and one of LOOPED_FIRST
        // operations or more (looped code runs first).
        for (roots, first) in [
            (&roots[2..3], Backend::Interpreter),
            (&roots[..], Backend::Native),
        ] {
            let tree: Vec<u64> = roots
                .iter()
                .map(|&r| {
                    let value = |id| leaves.iter().position(|&l| l == id).map(|k| point[k]);
                    a.eval(r, &value).expect("bound").to_bits()
                })
                .collect();
            let tape = Tape::compile_with(&a, roots, &leaves, Backend::Tiered).expect("bound");
            let Code::Tiered(tiered) = &tape.code else {
                panic!("a tiered tape")
            };
            assert_eq!(tiered.first().backend(), first);
            assert_eq!(bits(run(&tape, &point)), tree);
            let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
            while !tape.code.settled() {
                assert!(
                    std::time::Instant::now() < deadline,
                    "the code is generated"
                );
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
            assert_eq!(tape.backend(), Backend::Native);
            assert_eq!(bits(run(&tape, &point)), tree);
            // A clone shares the generated code.
            assert!(tape.clone().code.settled());
        }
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
            "x^5 * y^-7 - k^13 + t^-64 + x^65 + y^-2 + k^3",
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
        for &backend in BACKENDS {
            let tape = Tape::compile_with(&a, &roots, &leaves, backend).expect("all bound");
            assert_eq!(tape.backend(), backend);
            assert_eq!((tape.n_inputs(), tape.n_outputs()), (4, srcs.len()));
            for point in [
                [1.3, 0.7, 2.1, 0.25],
                [-0.4, 1.9, 0.6, 3.5],
                [2.0, 2.0, 2.0, 2.0],
            ] {
                let out = run(&tape, &point);
                for (i, &r) in roots.iter().enumerate() {
                    let tree = a.eval(r, &|id| {
                        leaves.iter().position(|&l| l == id).map(|k| point[k])
                    });
                    let tree = tree.expect("bound");
                    assert!(
                        tree.to_bits() == out[i].to_bits() || (tree.is_nan() && out[i].is_nan()),
                        "{backend:?} {}: tape {} vs tree {tree}",
                        srcs[i],
                        out[i]
                    );
                }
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
        let (tape, _) = interpreted(&a, &[e], &leaves);
        assert_eq!(tape.instruction_count(), 2000);
        // 4 inputs, the output, and one temporary reused all the way.
        assert_eq!(tape.work_len(), 6);
        let point = [0.5, 0.1, 0.0, 0.0];
        let tree = a.eval(e, &|id| {
            leaves.iter().position(|&l| l == id).map(|k| point[k])
        });
        assert_eq!(
            run(&tape, &point)[0].to_bits(),
            tree.expect("bound").to_bits()
        );
    }

    /// A chain of `n` masses and springs with dampers: roots and inputs, with
    /// parameters as inputs or numbers, states in blocks or interleaved.
    fn chain(
        a: &mut Arena,
        n: usize,
        numeric: bool,
        interleave: bool,
    ) -> (Vec<ExprId>, Vec<ExprId>) {
        let sym = |a: &mut Arena, kind, s: &str, i| a.symbol(kind, &format!("{s}{i}"));
        let p: Vec<ExprId> = (0..n).map(|i| sym(a, SymbolKind::State, "p", i)).collect();
        let q: Vec<ExprId> = (0..n).map(|i| sym(a, SymbolKind::State, "q", i)).collect();
        let mut inputs: Vec<ExprId> = if interleave {
            (0..n).flat_map(|i| [p[i], q[i]]).collect()
        } else {
            p.iter().chain(&q).copied().collect()
        };
        let mut param = |a: &mut Arena, s: &str, base: f64| -> Vec<ExprId> {
            (0..n)
                .map(|i| {
                    if numeric {
                        a.num(base + 0.01 * i as f64)
                    } else {
                        let e = sym(a, SymbolKind::Parameter, s, i);
                        inputs.push(e);
                        e
                    }
                })
                .collect()
        };
        let (m, k, b) = (param(a, "m", 1.0), param(a, "k", 2.0), param(a, "b", 0.1));
        let v: Vec<ExprId> = (0..n).map(|i| a.div(p[i], m[i])).collect();
        let f: Vec<ExprId> = (0..n).map(|i| a.mul(k[i], q[i])).collect();
        let mut dq = vec![v[0]];
        let mut dp = Vec::new();
        for i in 0..n {
            if i > 0 {
                dq.push(a.sub(v[i], v[i - 1]));
            }
            let mut e = f[i];
            if i + 1 < n {
                e = a.sub(e, f[i + 1]);
            }
            let bv = a.mul(b[i], v[i]);
            // A shared constant (stride 0) and an offset term.
            let half = a.num(0.5);
            let hq = a.mul(half, q[i]);
            e = a.sub(e, bv);
            dp.push(a.add(e, hq));
        }
        let roots = if interleave {
            (0..n).flat_map(|i| [dq[i], dp[i]]).collect()
        } else {
            dq.into_iter().chain(dp).collect()
        };
        (roots, inputs)
    }

    #[test]
    fn vectorised_chains_agree_bitwise() {
        for numeric in [false, true] {
            for interleave in [false, true] {
                let mut a = Arena::new();
                let (roots, inputs) = chain(&mut a, 40, numeric, interleave);
                let (tape, prog) = interpreted(&a, &roots, &inputs);
                assert!(prog.runs.len() >= 4, "runs formed");
                let point: Vec<f64> = (0..inputs.len())
                    .map(|i| 1.0 + (i as f64 * 0.37).sin())
                    .collect();
                let out = run(&tape, &point);
                for (j, &r) in roots.iter().enumerate() {
                    let value = |id| inputs.iter().position(|&l| l == id).map(|k| point[k]);
                    let tree = a.eval(r, &value).expect("bound");
                    assert_eq!(
                        out[j].to_bits(),
                        tree.to_bits(),
                        "output {j} ({numeric}, {interleave})"
                    );
                }
            }
        }
    }

    #[test]
    fn runs_reading_between_their_destinations() {
        // Outputs alternate `x_i · 3` and `x_i · 3 + y_i`: the second run writes
        // the odd output slots and reads the even ones, so it cannot be split
        // into slices and steps through registers instead.
        let mut a = Arena::new();
        let x: Vec<ExprId> = (0..20)
            .map(|i| a.symbol(SymbolKind::State, &format!("x{i}")))
            .collect();
        let y: Vec<ExprId> = (0..20)
            .map(|i| a.symbol(SymbolKind::Input, &format!("y{i}")))
            .collect();
        let three = a.num(3.0);
        let mut roots = Vec::new();
        for i in 0..20 {
            let t = a.mul(x[i], three);
            roots.push(t);
            roots.push(a.add(t, y[i]));
        }
        let inputs: Vec<ExprId> = x.iter().chain(&y).copied().collect();
        let (tape, prog) = interpreted(&a, &roots, &inputs);
        assert_eq!(prog.runs.len(), 2);
        let point: Vec<f64> = (0..40).map(|i| i as f64 * 0.25 - 3.0).collect();
        let out = run(&tape, &point);
        for i in 0..20 {
            assert_eq!(out[2 * i].to_bits(), (point[i] * 3.0).to_bits());
            let want = point[i] * 3.0 + point[20 + i];
            assert_eq!(out[2 * i + 1].to_bits(), want.to_bits());
        }
    }

    #[test]
    fn long_tapes_agree_across_chunks() {
        // Far more operations than one generated function holds, with values
        // read thousands of operations after they are made.
        let (mut a, leaves) = arena();
        let mut partial = vec![leaves[0]];
        let mut e = leaves[1];
        for i in 0..6000 {
            let early = partial[i / 7];
            e = a.mul(e, leaves[2]);
            e = a.add(e, early);
            e = a.call1(Func1::Sin, e);
            partial.push(e);
        }
        let roots = [e, partial[3000], partial[10]];
        let point = [0.3, -0.8, 0.9, 0.0];
        let value = |id| leaves.iter().position(|&l| l == id).map(|k| point[k]);
        for &backend in BACKENDS {
            let tape = Tape::compile_with(&a, &roots, &leaves, backend).expect("bound");
            assert_eq!(tape.instruction_count(), 18000);
            let out = run(&tape, &point);
            for (j, &r) in roots.iter().enumerate() {
                let tree = a.eval(r, &value).expect("bound");
                assert_eq!(out[j].to_bits(), tree.to_bits(), "{backend:?} root {j}");
            }
        }
    }

    #[test]
    fn a_panicking_external_panics_the_evaluation() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let f = a
            .register_external(
                "fragile",
                1,
                Arc::new(|v: &[f64]| {
                    assert!(v[0] < 1.0, "fragile: argument too large");
                    v[0]
                }),
            )
            .expect("new");
        let call = a.external(f, &[x]).expect("one argument");
        let root = a.add(call, x);
        for &backend in BACKENDS {
            let tape = Tape::compile_with(&a, &[root], &[x], backend).expect("bound");
            assert_eq!(run(&tape, &[0.25]), vec![0.5]);
            let caught =
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&tape, &[2.0])));
            let payload = caught.expect_err("the external panicked");
            let message = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied());
            assert_eq!(message, Some("fragile: argument too large"), "{backend:?}");
            // The tape stays usable.
            assert_eq!(run(&tape, &[0.5]), vec![1.0]);
        }
    }

    #[test]
    fn asking_for_native_code_reports_whether_it_is_there() {
        let (mut a, leaves) = arena();
        let e = parse(&mut a, &leaves, "x * y + k");
        let native = Tape::compile_with(&a, &[e], &leaves, Backend::Native);
        #[cfg(feature = "native")]
        assert_eq!(
            native.expect("this host is supported").backend(),
            Backend::Native
        );
        #[cfg(not(feature = "native"))]
        assert!(matches!(native, Err(Error::NativeUnavailable { .. })));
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
    fn tape_is_send_sync_clone_and_compact() {
        fn check<T: Send + Sync + Clone>() {}
        check::<Tape>();
        assert_eq!(std::mem::size_of::<Ins>(), 16);
    }
}
