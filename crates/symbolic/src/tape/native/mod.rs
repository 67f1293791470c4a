//! Native machine code for a tape, generated with Cranelift.
//!
//! The interpreter pays a dispatch and a memory round trip per operation; here
//! every IR value becomes an SSA value and Cranelift's register allocator keeps
//! it in a machine register. The IR is cut into chunks of at most [`CHUNK`]
//! operations, each compiled to its own function, so that compile time stays
//! linear for models with hundreds of thousands of operations; a value computed
//! in one chunk and used in a later one passes through a slot of the work
//! buffer. Tapes of [`LOOPS_MIN`] operations and more run instead as loops over
//! families of alike trees ([`loops`]): straight-line code for them would be
//! megabytes long, and fetching it at every evaluation would cost more than the
//! arithmetic.
//!
//! The generated code performs exactly the interpreter's floating-point
//! operations in the same order (Cranelift does not reassociate or fuse), and
//! calls the same Rust functions for everything but `+ − × ÷`, negation,
//! `sqrt`, `abs`, `min`, `max`, `sign` and `step`, so both backends agree bit
//! for bit with tree evaluation.

// The one place in bondkit that needs `unsafe`: calling generated code and the
// callbacks it makes. The invariants are stated at each block.
#![allow(unsafe_code)]

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{AbiParam, FuncRef, InstBuilder, MemFlagsData, Type, Value, types};
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module, default_libcall_names};

use super::super::num;
use super::super::{ExternalEval, Func1, Func2};
use super::lower::{Bin, Ir, Lowered, Op, Un};

mod helper;
mod loops;

/// Operations per generated function.
const CHUNK: usize = 4096;

/// Operations from which a tape runs as loops over families of alike trees
/// ([`loops`]) rather than straight-line code.
const LOOPS_MIN: usize = 100_000;

/// Fewest chunks per compiling thread (below this a thread costs more than it
/// saves).
const PARALLEL_MIN_CHUNKS: usize = 4;

/// A generated function: `(inputs, outputs, work, externals context)`.
type ChunkFn = unsafe extern "C" fn(*const f64, *mut f64, *mut f64, *mut f64, *mut ExtContext);

/// What the code of external calls needs at evaluation.
struct ExtContext<'a> {
    funcs: &'a [ExternalEval],
    /// A panic raised by an external function, re-raised after the call.
    panic: Option<Box<dyn Any + Send>>,
}

/// The finalised code; owns the executable memory.
struct CodeMemory(Option<JITModule>);

// SAFETY: after `finalize_definitions` the module is never used again except to
// free its memory on drop, and the code it holds is immutable and re-entrant, so
// sharing or moving it between threads cannot race.
unsafe impl Send for CodeMemory {}
unsafe impl Sync for CodeMemory {}

impl Drop for CodeMemory {
    fn drop(&mut self) {
        if let Some(module) = self.0.take() {
            // SAFETY: the chunk pointers live in the same `Native` as this memory
            // and are dropped with it; no evaluation can be running, since one
            // borrows the `Native`.
            unsafe { module.free_memory() };
        }
    }
}

/// A tape compiled to machine code.
pub(crate) struct Native {
    chunks: Vec<ChunkFn>,
    funcs: Vec<ExternalEval>,
    n_inputs: usize,
    n_outputs: usize,
    work_len: usize,
    frame_len: usize,
    operations: usize,
    mode: Mode,
    /// A second thread for large looped tapes.
    helper: Option<helper::Helper>,
    // Declared last: dropped after the pointers above.
    _memory: Vec<CodeMemory>,
}

/// How the generated functions use the buffers.
enum Mode {
    /// Reading inputs, writing outputs, passing values through the work buffer.
    Straight,
    /// Inputs copied to the front of the work buffer, every value kept there,
    /// outputs gathered at the end. The plan holds the tables the loops read.
    Looped(loops::Plan),
}

/// Why native compilation did not happen; the caller falls back to the
/// interpreter.
#[derive(Debug)]
pub(crate) struct Unavailable(pub(crate) String);

impl<E: std::fmt::Display> From<E> for Unavailable {
    fn from(e: E) -> Self {
        Unavailable(e.to_string())
    }
}

extern "C" fn call_f1(code: u32, x: f64) -> f64 {
    num::apply1(Func1::ALL[code as usize], x)
}

extern "C" fn call_atan2(y: f64, x: f64) -> f64 {
    y.atan2(x)
}

extern "C" fn call_powi(a: f64, n: i32) -> f64 {
    num::powi(a, n)
}

extern "C" fn call_powf(a: f64, b: f64) -> f64 {
    a.powf(b)
}

extern "C" fn call_pow(a: f64, b: f64) -> f64 {
    num::pow(a, b)
}

/// Calls external function `index` on `len` arguments at `args`.
extern "C" fn call_external(ctx: *mut ExtContext, index: u32, args: *const f64, len: u32) -> f64 {
    // SAFETY: `ctx` is the context `Native::eval` passes down, alive and not
    // otherwise borrowed during the call; `args` points at `len` initialised
    // values inside the work buffer, written just before the call.
    let (ctx, args) = unsafe { (&mut *ctx, std::slice::from_raw_parts(args, len as usize)) };
    if ctx.panic.is_some() {
        return f64::NAN;
    }
    let f = &ctx.funcs[index as usize];
    match catch_unwind(AssertUnwindSafe(|| f(args))) {
        Ok(v) => v,
        Err(payload) => {
            ctx.panic = Some(payload);
            f64::NAN
        }
    }
}

/// The helpers generated code calls, with their symbol names.
const HELPERS: [(&str, *const u8); 6] = [
    ("bk_f1", call_f1 as *const u8),
    ("bk_atan2", call_atan2 as *const u8),
    ("bk_powi", call_powi as *const u8),
    ("bk_powf", call_powf as *const u8),
    ("bk_pow", call_pow as *const u8),
    ("bk_external", call_external as *const u8),
];

/// Imported helpers, declared once per module.
struct Helpers {
    f1: FuncId,
    atan2: FuncId,
    powi: FuncId,
    powf: FuncId,
    pow: FuncId,
    external: FuncId,
}

fn declare_helpers(module: &mut JITModule) -> Result<Helpers, Unavailable> {
    let ptr = module.target_config().pointer_type();
    let mut declare = |name: &str, params: &[Type]| -> Result<FuncId, Unavailable> {
        let mut sig = module.make_signature();
        sig.params.extend(params.iter().map(|&t| AbiParam::new(t)));
        sig.returns.push(AbiParam::new(types::F64));
        Ok(module.declare_function(name, Linkage::Import, &sig)?)
    };
    Ok(Helpers {
        f1: declare("bk_f1", &[types::I32, types::F64])?,
        atan2: declare("bk_atan2", &[types::F64, types::F64])?,
        powi: declare("bk_powi", &[types::F64, types::I32])?,
        powf: declare("bk_powf", &[types::F64, types::F64])?,
        pow: declare("bk_pow", &[types::F64, types::F64])?,
        external: declare("bk_external", &[ptr, types::I32, ptr, types::I32])?,
    })
}

fn new_module() -> Result<JITModule, Unavailable> {
    let mut flags = settings::builder();
    // `speed` with the backtracking allocator: the single-pass allocator
    // compiles twice as fast but its spills make the code 2–3× slower.
    flags.set("opt_level", "speed")?;
    flags.set("use_colocated_libcalls", "false")?;
    flags.set("is_pic", "false")?;
    flags.set(
        "enable_verifier",
        if cfg!(debug_assertions) {
            "true"
        } else {
            "false"
        },
    )?;
    let isa = cranelift_native::builder()
        .map_err(Unavailable::from)?
        .finish(settings::Flags::new(flags))?;
    let mut builder = JITBuilder::with_isa(isa, default_libcall_names());
    for (name, ptr) in HELPERS {
        builder.symbol(name, ptr);
    }
    Ok(JITModule::new(builder))
}

/// Largest |n| whose `x^n` is expanded into multiplications.
const INLINE_POWI: u32 = 64;

/// `x^n` by binary powering, multiplying in exactly the order of compiler-rt's
/// `__powidf2` (which `f64::powi` calls), so the result is bit-identical; the
/// leading `1 · x` is exact and skipped.
fn powi_inline(b: &mut FunctionBuilder, x: Value, n: i32) -> Value {
    let mut bits = n.unsigned_abs();
    let mut square = x;
    let mut acc: Option<Value> = None;
    loop {
        if bits & 1 == 1 {
            acc = Some(match acc {
                None => square,
                Some(r) => b.ins().fmul(r, square),
            });
        }
        bits >>= 1;
        if bits == 0 {
            break;
        }
        square = b.ins().fmul(square, square);
    }
    let r = acc.unwrap_or_else(|| b.ins().f64const(1.0));
    if n < 0 {
        let one = b.ins().f64const(1.0);
        b.ins().fdiv(one, r)
    } else {
        r
    }
}

/// Byte offset of slot `i` of an `f64` buffer.
fn offset(i: usize) -> Result<i32, Unavailable> {
    i32::try_from(i * 8).map_err(|_| Unavailable("buffer too large".into()))
}

/// Where each computed value lives between chunks, and the work buffer layout:
/// `[cross-chunk slots | external arguments]`.
struct Layout {
    /// Per IR value: whether a root depends on it.
    needed: Vec<bool>,
    /// Per IR value: its slot when a later chunk reads it.
    slot: Vec<Option<usize>>,
    /// Per IR value: the outputs it is stored to.
    outputs: Vec<Vec<usize>>,
    ext_base: usize,
    work_len: usize,
}

fn chunk_of(i: usize) -> usize {
    i / CHUNK
}

/// Per IR value: whether a root depends on it (lowering leaves some
/// intermediate values unused).
fn needed(lowered: &Lowered) -> Vec<bool> {
    let ops = &lowered.ops;
    let mut needed = vec![false; ops.len()];
    for &r in &lowered.roots {
        needed[r as usize] = true;
    }
    for i in (0..ops.len()).rev() {
        if needed[i] {
            for &a in ops[i].operands() {
                needed[a as usize] = true;
            }
        }
    }
    needed
}

fn layout(lowered: &Lowered, needed: Vec<bool>) -> Layout {
    let ops = &lowered.ops;
    let mut slot = vec![None; ops.len()];
    let mut slots = 0;
    let mut ext_args = 0;
    for (i, op) in ops.iter().enumerate().filter(|&(i, _)| needed[i]) {
        if let Op::Ext(_, args) = op {
            ext_args = ext_args.max(args.len());
        }
        for &a in op.operands() {
            let a = a as usize;
            let computed = !matches!(ops[a], Op::Input(_) | Op::Const(_));
            if computed && chunk_of(a) != chunk_of(i) && slot[a].is_none() {
                slot[a] = Some(slots);
                slots += 1;
            }
        }
    }
    let mut outputs = vec![Vec::new(); ops.len()];
    for (o, &r) in lowered.roots.iter().enumerate() {
        outputs[r as usize].push(o);
    }
    Layout {
        needed,
        slot,
        outputs,
        ext_base: slots,
        work_len: slots + ext_args,
    }
}

/// The pointers a generated function receives. Looped code gets the table
/// rows it runs in `inputs` and `outputs`, and writes the outputs that no
/// other code reads to `results`; straight-line code leaves `results` alone.
struct Params {
    inputs: Value,
    outputs: Value,
    work: Value,
    results: Value,
    ctx: Value,
}

/// The helpers as callable from one function being built.
struct Refs {
    f1: FuncRef,
    atan2: FuncRef,
    powi: FuncRef,
    powf: FuncRef,
    pow: FuncRef,
    external: FuncRef,
}

impl Refs {
    fn new(b: &mut FunctionBuilder, module: &mut JITModule, h: &Helpers) -> Refs {
        let mut r = |f| module.declare_func_in_func(f, b.func);
        Refs {
            f1: r(h.f1),
            atan2: r(h.atan2),
            powi: r(h.powi),
            powf: r(h.powf),
            pow: r(h.pow),
            external: r(h.external),
        }
    }
}

/// Where an external call finds its argument area and context.
struct ExtSite {
    work: Value,
    ctx: Value,
    /// First slot of the argument area in the work buffer.
    base: usize,
}

/// Starts a function of the [`ChunkFn`] signature: its entry block, its
/// parameters, the helpers it may call, and its external-argument area (from
/// slot `ext_base` of the work buffer).
fn begin(
    b: &mut FunctionBuilder,
    module: &mut JITModule,
    helpers: &Helpers,
    ext_base: usize,
) -> (Params, Refs, ExtSite) {
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    let v = b.block_params(block);
    let p = Params {
        inputs: v[0],
        outputs: v[1],
        work: v[2],
        results: v[3],
        ctx: v[4],
    };
    let refs = Refs::new(b, module, helpers);
    let ext = ExtSite {
        work: p.work,
        ctx: p.ctx,
        base: ext_base,
    };
    (p, refs, ext)
}

fn call(b: &mut FunctionBuilder, f: FuncRef, args: &[Value]) -> Value {
    let inst = b.ins().call(f, args);
    b.inst_results(inst)[0]
}

/// Emits one IR operation on operand values `args` (in the order of
/// [`Op::operands`]). Leaves are the caller's business.
fn emit_op(
    b: &mut FunctionBuilder,
    refs: &Refs,
    op: &Op,
    args: &[Value],
    ext: &ExtSite,
) -> Result<Value, Unavailable> {
    let mem = MemFlagsData::trusted();
    Ok(match op {
        Op::Input(_) | Op::Const(_) => unreachable!("leaves are loaded by the caller"),
        Op::Un(u, _) => {
            let x = args[0];
            match u {
                Un::Neg => b.ins().fneg(x),
                Un::Square => b.ins().fmul(x, x),
                Un::Recip => {
                    let one = b.ins().f64const(1.0);
                    b.ins().fdiv(one, x)
                }
                Un::Powi(n) if n.unsigned_abs() <= INLINE_POWI => powi_inline(b, x, *n),
                Un::Powi(n) => {
                    let n = b.ins().iconst(types::I32, i64::from(*n));
                    call(b, refs.powi, &[x, n])
                }
                Un::F1(Func1::Sqrt) => b.ins().sqrt(x),
                Un::F1(Func1::Abs) => b.ins().fabs(x),
                Un::F1(Func1::Sign) => {
                    // x > 0 → 1, x < 0 → -1, else x (keeps 0, -0 and NaN).
                    let zero = b.ins().f64const(0.0);
                    let one = b.ins().f64const(1.0);
                    let minus = b.ins().f64const(-1.0);
                    let pos = b.ins().fcmp(FloatCC::GreaterThan, x, zero);
                    let neg = b.ins().fcmp(FloatCC::LessThan, x, zero);
                    let low = b.ins().select(neg, minus, x);
                    b.ins().select(pos, one, low)
                }
                Un::F1(Func1::Step) => {
                    let zero = b.ins().f64const(0.0);
                    let one = b.ins().f64const(1.0);
                    let ge = b.ins().fcmp(FloatCC::GreaterThanOrEqual, x, zero);
                    b.ins().select(ge, one, zero)
                }
                Un::F1(f) => {
                    let code = Func1::ALL.iter().position(|g| g == f).expect("listed");
                    let code = b.ins().iconst(types::I32, code as i64);
                    call(b, refs.f1, &[code, x])
                }
            }
        }
        Op::Bin(op, _) => {
            let (x, y) = (args[0], args[1]);
            match op {
                Bin::Add => b.ins().fadd(x, y),
                Bin::Sub => b.ins().fsub(x, y),
                Bin::Mul => b.ins().fmul(x, y),
                Bin::Div => b.ins().fdiv(x, y),
                Bin::Powf => call(b, refs.powf, &[x, y]),
                Bin::Pow => call(b, refs.pow, &[x, y]),
                Bin::F2(Func2::Atan2) => call(b, refs.atan2, &[x, y]),
                Bin::F2(Func2::Min) => {
                    let le = b.ins().fcmp(FloatCC::LessThanOrEqual, x, y);
                    b.ins().select(le, x, y)
                }
                Bin::F2(Func2::Max) => {
                    let ge = b.ins().fcmp(FloatCC::GreaterThanOrEqual, x, y);
                    b.ins().select(ge, x, y)
                }
            }
        }
        Op::Sum(_) | Op::Prod(_) => {
            let sum = matches!(op, Op::Sum(_));
            let mut acc = args[0];
            for &y in &args[1..] {
                acc = if sum {
                    b.ins().fadd(acc, y)
                } else {
                    b.ins().fmul(acc, y)
                };
            }
            acc
        }
        Op::Ext(func, _) => {
            for (k, &y) in args.iter().enumerate() {
                b.ins().store(mem, y, ext.work, offset(ext.base + k)?);
            }
            let at = b.ins().iadd_imm_s(ext.work, i64::from(offset(ext.base)?));
            let func = b.ins().iconst(types::I32, i64::from(*func));
            let len = b.ins().iconst(types::I32, args.len() as i64);
            call(b, refs.external, &[ext.ctx, func, at, len])
        }
    })
}

/// Emits the function for IR operations `range`.
fn emit_chunk(
    b: &mut FunctionBuilder,
    module: &mut JITModule,
    helpers: &Helpers,
    lowered: &Lowered,
    layout: &Layout,
    range: std::ops::Range<usize>,
) -> Result<(), Unavailable> {
    let (p, refs, ext) = begin(b, module, helpers, layout.ext_base);
    let mem = MemFlagsData::trusted();
    let ops = &lowered.ops;
    let mut value: Vec<Option<Value>> = vec![None; ops.len()];
    // A value of this chunk, or else a leaf or an earlier chunk's value loaded
    // afresh at each use: a reload from L1 is cheaper than the spills a long
    // live range costs.
    let fetch =
        |b: &mut FunctionBuilder, value: &[Option<Value>], ir: Ir| -> Result<Value, Unavailable> {
            let i = ir as usize;
            if let Some(v) = value[i] {
                return Ok(v);
            }
            Ok(match ops[i] {
                Op::Input(s) => b.ins().load(types::F64, mem, p.inputs, offset(s as usize)?),
                Op::Const(bits) => b.ins().f64const(f64::from_bits(bits)),
                _ => {
                    let s = layout.slot[i].expect("a value read by a later chunk has a slot");
                    b.ins().load(types::F64, mem, p.work, offset(s)?)
                }
            })
        };
    let mut args = Vec::new();
    for i in range.filter(|&i| layout.needed[i]) {
        let v = match &ops[i] {
            Op::Input(_) | Op::Const(_) => fetch(b, &value, i as Ir)?,
            op => {
                args.clear();
                for &a in op.operands() {
                    args.push(fetch(b, &value, a)?);
                }
                emit_op(b, &refs, op, &args, &ext)?
            }
        };
        value[i] = Some(v);
        if let Some(s) = layout.slot[i] {
            b.ins().store(mem, v, p.work, offset(s)?);
        }
        for &o in &layout.outputs[i] {
            b.ins().store(mem, v, p.outputs, offset(o)?);
        }
    }
    b.ins().return_(&[]);
    Ok(())
}

/// Emits the function of one job into the module being built.
type EmitJob<'a, J> = dyn Fn(&mut FunctionBuilder, &mut JITModule, &Helpers, &J) -> Result<(), Unavailable>
    + Sync
    + 'a;

/// Compiles `jobs`, one function each, into one module of their own.
fn compile_group<J>(
    jobs: &[J],
    emit: &EmitJob<J>,
) -> Result<(CodeMemory, Vec<ChunkFn>), Unavailable> {
    let mut module = new_module()?;
    let helpers = declare_helpers(&mut module)?;
    let ptr = module.target_config().pointer_type();
    let mut ctx = module.make_context();
    for _ in 0..5 {
        ctx.func.signature.params.push(AbiParam::new(ptr));
    }
    let signature = ctx.func.signature.clone();
    let mut fctx = FunctionBuilderContext::new();
    let mut ids = Vec::new();
    for job in jobs {
        ctx.func.signature = signature.clone();
        let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
        emit(&mut b, &mut module, &helpers, job)?;
        b.finalize(module.target_config());
        let id = module.declare_anonymous_function(&signature)?;
        module.define_function(id, &mut ctx)?;
        module.clear_context(&mut ctx);
        ids.push(id);
    }
    module.finalize_definitions()?;
    let chunks = ids
        .iter()
        .map(|&id| {
            let code = module.get_finalized_function(id);
            // SAFETY: `code` is a finalised function of exactly this
            // signature (five pointer arguments, no result), made above.
            unsafe { std::mem::transmute::<*const u8, ChunkFn>(code) }
        })
        .collect();
    Ok((CodeMemory(Some(module)), chunks))
}

/// Compiles `jobs` in order. The functions are independent, so large tapes
/// compile on several threads, each into a module of its own, leaving `busy`
/// processors to other work.
fn compile_jobs<J: Sync>(
    jobs: &[J],
    emit: &EmitJob<J>,
    busy: usize,
) -> Result<(Vec<CodeMemory>, Vec<ChunkFn>), Unavailable> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .saturating_sub(busy)
        .min(jobs.len().div_ceil(PARALLEL_MIN_CHUNKS))
        .max(1);
    let per_thread = jobs.len().div_ceil(threads).max(1);
    let parts: Vec<Result<(CodeMemory, Vec<ChunkFn>), Unavailable>> = std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .chunks(per_thread)
            .map(|group| scope.spawn(|| compile_group(group, emit)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(Unavailable("code generator panicked".into())))
            })
            .collect()
    });
    let mut memory = Vec::with_capacity(parts.len());
    let mut chunks = Vec::new();
    for part in parts {
        let (m, c) = part?;
        memory.push(m);
        chunks.extend(c);
    }
    Ok((memory, chunks))
}

/// What is settled before any code is generated: the operation count, the
/// mode, and with it the length of the work buffer.
pub(super) struct Blueprint {
    n_inputs: usize,
    operations: usize,
    shape: Shape,
}

enum Shape {
    Straight(Layout),
    Looped(loops::Plan),
}

impl Blueprint {
    /// Straight-line or looped as `looped` says, or by size when it says
    /// nothing.
    pub(super) fn new(
        lowered: &Lowered,
        n_inputs: usize,
        looped: Option<bool>,
    ) -> Result<Blueprint, Unavailable> {
        let needed = needed(lowered);
        let operations: usize = lowered
            .ops
            .iter()
            .zip(&needed)
            .filter(|&(_, &needed)| needed)
            .map(|(op, _)| match op {
                Op::Input(_) | Op::Const(_) => 0,
                Op::Sum(a) | Op::Prod(a) => a.len() - 1,
                _ => 1,
            })
            .sum();
        let shape = if looped.unwrap_or(operations >= LOOPS_MIN) {
            Shape::Looped(loops::Plan::new(lowered, &needed, n_inputs)?)
        } else {
            Shape::Straight(layout(lowered, needed))
        };
        Ok(Blueprint {
            n_inputs,
            operations,
            shape,
        })
    }

    /// How many arithmetic operations the code will do.
    pub(super) fn operations(&self) -> usize {
        self.operations
    }

    /// Whether the code will be looped, which takes long enough to generate
    /// that it runs at once rather than behind the interpreter.
    pub(super) fn is_looped(&self) -> bool {
        matches!(self.shape, Shape::Looped(_))
    }

    /// The work buffer length the code will take.
    pub(super) fn work_len(&self) -> usize {
        match &self.shape {
            Shape::Straight(layout) => layout.work_len,
            Shape::Looped(plan) => plan.work_len,
        }
    }

    /// The frame length the code will take (see [`Native::frame_len`]).
    pub(super) fn frame_len(&self) -> usize {
        match &self.shape {
            Shape::Straight(layout) => self.n_inputs + layout.work_len,
            // The looped plan keeps the inputs at the start of its work buffer.
            Shape::Looped(plan) => plan.work_len,
        }
    }

    /// Generates the code, leaving `busy` processors to other work (an
    /// evaluation running meanwhile), and giving up between functions once
    /// `wanted` says the code is no longer needed.
    pub(super) fn generate(
        self,
        lowered: &Lowered,
        funcs: Vec<ExternalEval>,
        busy: usize,
        wanted: &(dyn Fn() -> bool + Sync),
    ) -> Result<Native, Unavailable> {
        let (work_len, frame_len) = (self.work_len(), self.frame_len());
        let still_wanted = || match wanted() {
            true => Ok(()),
            false => Err(Unavailable("no longer wanted".into())),
        };
        let (chunks, memory, mode) = match self.shape {
            Shape::Straight(layout) => {
                let starts: Vec<usize> = (0..lowered.ops.len().max(1)).step_by(CHUNK).collect();
                let emit =
                    |b: &mut FunctionBuilder, m: &mut JITModule, h: &Helpers, &start: &usize| {
                        still_wanted()?;
                        let range = start..(start + CHUNK).min(lowered.ops.len());
                        emit_chunk(b, m, h, lowered, &layout, range)
                    };
                let (memory, chunks) = compile_jobs(&starts, &emit, busy)?;
                (chunks, memory, Mode::Straight)
            }
            Shape::Looped(plan) => {
                let emit =
                    |b: &mut FunctionBuilder, m: &mut JITModule, h: &Helpers, job: &loops::Job| {
                        still_wanted()?;
                        loops::emit_job(b, m, h, lowered, &plan, job)
                    };
                let (memory, chunks) = compile_jobs(&plan.jobs, &emit, busy)?;
                (chunks, memory, Mode::Looped(plan))
            }
        };
        Ok(Native {
            chunks,
            funcs,
            n_inputs: self.n_inputs,
            n_outputs: lowered.roots.len(),
            work_len,
            frame_len,
            operations: self.operations,
            helper: match &mode {
                Mode::Looped(plan) => helper::Helper::for_plan(plan),
                Mode::Straight => None,
            },
            mode,
            _memory: memory,
        })
    }
}

impl Native {
    /// Straight-line or looped code as `looped` says, or by size when it
    /// says nothing.
    #[cfg(test)]
    fn compile_as(
        lowered: &Lowered,
        n_inputs: usize,
        funcs: Vec<ExternalEval>,
        looped: Option<bool>,
    ) -> Result<Native, Unavailable> {
        Blueprint::new(lowered, n_inputs, looped)?.generate(lowered, funcs, 0, &|| true)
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

    pub(crate) fn operations(&self) -> usize {
        self.operations
    }

    /// Length of the buffer [`eval_frame`](Self::eval_frame) takes.
    pub(crate) fn frame_len(&self) -> usize {
        self.frame_len
    }

    pub(crate) fn eval(&self, inputs: &[f64], outputs: &mut [f64], work: &mut [f64]) {
        super::check_lengths(
            [inputs.len(), outputs.len(), work.len()],
            [self.n_inputs, self.n_outputs, self.work_len],
        );
        match &self.mode {
            Mode::Straight => self.run_straight(inputs, outputs, work),
            Mode::Looped(plan) => {
                work[..self.n_inputs].copy_from_slice(inputs);
                self.run_looped(plan, outputs, work);
            }
        }
    }

    /// Evaluates with the inputs already in `frame[..n_inputs]` and the rest
    /// of `frame` as work buffer.
    pub(crate) fn eval_frame(&self, frame: &mut [f64], outputs: &mut [f64]) {
        super::check_lengths(
            [self.n_inputs, outputs.len(), frame.len()],
            [self.n_inputs, self.n_outputs, self.frame_len()],
        );
        match &self.mode {
            Mode::Straight => {
                let (inputs, work) = frame.split_at_mut(self.n_inputs);
                self.run_straight(inputs, outputs, work);
            }
            Mode::Looped(plan) => self.run_looped(plan, outputs, frame),
        }
    }

    /// Runs `half(0)` on the helper thread, if the tape has one and it is
    /// free, while `half(1)` runs here; else both here, in turn.
    pub(crate) fn in_halves(&self, half: &(dyn Fn(usize) + Sync)) {
        let paired = self
            .helper
            .as_ref()
            .is_some_and(|h| h.pair(&|| half(0), || half(1)));
        if !paired {
            half(0);
            half(1);
        }
    }

    /// Runs `code` with a context for external calls, re-raising a panic of
    /// an external function once the generated code has returned.
    fn with_context(&self, code: impl FnOnce(&mut ExtContext)) {
        let mut ctx = ExtContext {
            funcs: &self.funcs,
            panic: None,
        };
        code(&mut ctx);
        if let Some(payload) = ctx.panic {
            resume_unwind(payload);
        }
    }

    /// Straight-line code on buffers of the checked lengths.
    fn run_straight(&self, inputs: &[f64], outputs: &mut [f64], work: &mut [f64]) {
        self.with_context(|ctx| {
            for chunk in &self.chunks {
                // SAFETY: the code reads inputs, and reads and writes outputs
                // and work, only at offsets below the lengths the callers
                // checked (the layout fixed them at compile time); `ctx`
                // outlives the call.
                unsafe {
                    let outputs = outputs.as_mut_ptr();
                    chunk(inputs.as_ptr(), outputs, work.as_mut_ptr(), outputs, ctx);
                }
            }
        });
    }

    /// The looped plan on a work buffer of the checked length that starts with
    /// the inputs.
    fn run_looped(&self, plan: &loops::Plan, outputs: &mut [f64], work: &mut [f64]) {
        self.with_context(|ctx| {
            let helped = self
                .helper
                .as_ref()
                .is_some_and(|h| h.run(plan, &self.chunks, work, outputs, ctx));
            if !helped {
                loops::run(plan, &self.chunks, work, outputs, ctx);
            }
        });
        for &(o, s) in &plan.out_slots {
            outputs[o] = work[s];
        }
        for &(o, v) in &plan.out_consts {
            outputs[o] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::super::super::{Arena, ExprId, Func1, SymbolKind};
    use super::super::lower::lower;
    use super::*;

    /// Compiles `roots` both ways and checks every output, bit for bit, against
    /// tree evaluation at `point`.
    /// Returns the number of loops the looped code has.
    fn check_both_modes(a: &Arena, roots: &[ExprId], inputs: &[ExprId], point: &[f64]) -> usize {
        let mut loops = 0;
        let lowered = lower(a, roots, inputs).expect("bound");
        let funcs: Vec<ExternalEval> = lowered
            .funcs
            .iter()
            .map(|&f| a.store.external(f).eval.clone())
            .collect();
        for looped in [false, true] {
            let code = Native::compile_as(&lowered, inputs.len(), funcs.clone(), Some(looped))
                .expect("compiles");
            assert_eq!(matches!(code.mode, Mode::Looped(_)), looped);
            if let Mode::Looped(plan) = &code.mode {
                let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
                if roots.len() >= 4000 && cpus >= 2 {
                    assert!(code.helper.is_some(), "a helper thread");
                }
                loops = plan
                    .jobs
                    .iter()
                    .filter(|j| matches!(j, loops::Job::Family { .. }))
                    .count();
            }
            let mut out = vec![0.0; roots.len()];
            let mut work = vec![0.0; code.work_len()];
            // Twice: the second evaluation finds the helper waiting.
            code.eval(point, &mut out, &mut work);
            code.eval(point, &mut out, &mut work);
            // The same bits with the inputs in place, which stay untouched.
            let mut frame = vec![f64::NAN; code.frame_len()];
            frame[..point.len()].copy_from_slice(point);
            let mut in_place = vec![0.0; roots.len()];
            code.eval_frame(&mut frame, &mut in_place);
            assert!(
                out.iter()
                    .zip(&in_place)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
            assert!(
                frame
                    .iter()
                    .zip(point)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
            for (j, &r) in roots.iter().enumerate() {
                let value = |id| inputs.iter().position(|&l| l == id).map(|k| point[k]);
                let tree = a.eval(r, &value).expect("bound");
                assert!(
                    out[j].to_bits() == tree.to_bits() || (out[j].is_nan() && tree.is_nan()),
                    "looped {looped}, root {j}: {} vs {tree}",
                    out[j]
                );
            }
        }
        loops
    }

    #[test]
    fn families_of_alike_trees_agree_with_tree_eval() {
        // Many copies of one law (a family), a few odd ones out (singles),
        // leaves used twice in a tree, shared values, constant and input roots.
        let mut a = Arena::new();
        let n = 40;
        let x: Vec<ExprId> = (0..n)
            .map(|i| a.symbol(SymbolKind::State, &format!("x{i}")))
            .collect();
        let y: Vec<ExprId> = (0..n)
            .map(|i| a.symbol(SymbolKind::State, &format!("y{i}")))
            .collect();
        let f = a
            .register_external("f", 2, Arc::new(|v: &[f64]| v[0] * 2.0 - v[1]))
            .expect("new");
        let mut roots = Vec::new();
        for (i, &xi) in x.iter().enumerate() {
            let j = (i + 1) % n;
            let src = format!(
                "sqrt((x{i} - x{j})^2 + (y{i} - y{j})^2) * 3 + x{i} / (1 + y{i}^2) - 0.5 * x{i}"
            );
            let e = a
                .parse(&src, &mut |a, name| Some(a.symbol(SymbolKind::State, name)))
                .expect("parses");
            roots.push(e);
            if i % 7 == 0 {
                let g = a.external(f, &[e, xi]).expect("two arguments");
                roots.push(a.call1(Func1::Sin, g));
            }
        }
        let shared = a.add(roots[0], roots[1]);
        let twice = a.mul(shared, shared);
        roots.extend([twice, x[3], a.num(2.5), roots[2]]);
        let inputs: Vec<ExprId> = x.iter().chain(&y).copied().collect();
        let point: Vec<f64> = (0..2 * n).map(|i| (i as f64 * 0.7).sin() * 3.0).collect();
        assert!(check_both_modes(&a, &roots, &inputs, &point) >= 1);
    }

    /// Two levels of large families, the second reading the first: enough
    /// rows to share with a second thread where there is a second processor.
    fn two_levels() -> (Arena, Vec<ExprId>, Vec<ExprId>) {
        let mut a = Arena::new();
        let n = 2_000;
        let (mut roots, mut inputs) = (Vec::new(), Vec::new());
        for i in 0..n {
            let x = a.symbol(SymbolKind::State, &format!("x{i}"));
            let y = a.symbol(SymbolKind::State, &format!("y{i}"));
            inputs.extend([x, y]);
            let xx = a.mul(x, x);
            let sum = a.add(xx, y);
            let r = a.call1(Func1::Sqrt, sum);
            let three = a.num(3.0);
            let r3 = a.mul(r, three);
            let q = a.div(r3, y);
            roots.extend([r, a.add(q, r)]);
        }
        (a, roots, inputs)
    }

    #[test]
    fn families_on_two_levels_agree_with_tree_eval() {
        let (a, roots, inputs) = two_levels();
        let point: Vec<f64> = (0..inputs.len())
            .map(|i| 1.0 + (i as f64 * 0.37).sin())
            .collect();
        assert!(check_both_modes(&a, &roots, &inputs, &point) >= 2);
    }

    #[test]
    fn halves_run_on_the_helper_and_here() {
        let (a, roots, inputs) = two_levels();
        let lowered = lower(&a, &roots, &inputs).expect("bound");
        for looped in [false, true] {
            let code = Native::compile_as(&lowered, inputs.len(), Vec::new(), Some(looped))
                .expect("compiles");
            let here = std::thread::current().id();
            let ran = std::sync::Mutex::new(Vec::new());
            let record = |h: usize| {
                ran.lock()
                    .expect("no panic")
                    .push((h, std::thread::current().id()))
            };
            code.in_halves(&record);
            let mut ran = ran.into_inner().expect("no panic");
            ran.sort_by_key(|&(h, _)| h);
            assert_eq!(ran.iter().map(|&(h, _)| h).collect::<Vec<_>>(), [0, 1]);
            assert_eq!(ran[1].1, here, "the second half runs on the caller");
            assert_eq!(ran[0].1 != here, code.helper.is_some(), "looped {looped}");
            if code.helper.is_some() {
                // A panic on the helper reaches the caller, and the helper
                // carries on.
                let failed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    code.in_halves(&|h| assert!(h != 0, "half 0 fails"));
                }));
                assert!(failed.is_err());
                let count = std::sync::atomic::AtomicUsize::new(0);
                code.in_halves(&|_| {
                    count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                });
                assert_eq!(count.into_inner(), 2);
            }
        }
    }

    #[test]
    fn deep_trees_and_long_tapes_agree_in_both_modes() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let y = a.symbol(SymbolKind::State, "y");
        let mut e = x;
        let mut partial = vec![x];
        for i in 0..5000 {
            e = a.call1(if i % 2 == 0 { Func1::Sin } else { Func1::Cos }, e);
            e = a.add(e, y);
            partial.push(e);
        }
        let early = a.mul(partial[100], partial[4000]);
        check_both_modes(&a, &[e, early], &[x, y], &[0.4, 0.2]);
    }
}
