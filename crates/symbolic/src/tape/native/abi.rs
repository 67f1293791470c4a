//! What generated code and Rust agree on: the calling conventions of the
//! generated functions and of the Rust functions they call back, the context
//! external calls get, and how a panic in a callback reaches the caller.
//!
//! A panic unwinding out of an `extern "C"` function aborts the process, so
//! none may leave a callback: each one catches it, keeps its payload for the
//! thread it ran on, and returns NaN. Generated code is only ever called
//! through [`call_chunk`] and [`call_job`], which raise the kept payload again
//! once the generated function has returned, so a panicking external function
//! reaches whoever evaluated the tape, on any thread and in every mode.

use std::any::Any;
use std::cell::RefCell;
use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};

use cranelift_codegen::ir::{AbiParam, Type, types};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{FuncId, Linkage, Module};

use super::super::super::num;
use super::super::super::{ExternalEval, Func1};
use super::Unavailable;

/// A function of straight-line code: `(inputs, outputs, work, context)`.
///
/// It reads `inputs`, writes `outputs`, and reads and writes `work`, each at
/// offsets the layout fixed at compile time, and calls external functions
/// through `context`; it returns nothing. A caller keeps these invariants:
/// the three buffers have at least the lengths the tape was compiled for
/// (`n_inputs`, `n_outputs`, `work_len`) and nothing else touches them during
/// the call; the chunks of a tape run in order on the same `work`, each
/// reading what the earlier ones left there; `context` holds the tape's
/// external functions and outlives the call; and the module that holds the
/// code has not been freed.
pub(super) type ChunkFn = unsafe extern "C" fn(*const f64, *mut f64, *mut f64, *const ExtContext);

/// A job of a looped plan: `(rows, rows_end, work, outputs, context)`.
///
/// A family loop runs the rows of its table from `rows` up to `rows_end`
/// (both pointers into the table, at row boundaries, `rows <= rows_end`):
/// each row holds the byte offsets of a tree's leaves in `work` and of its
/// result in `work` or `outputs`. A job of single trees ignores `rows` and
/// `rows_end` (callers pass null). Either kind reads and writes `work` and
/// writes `outputs` only at the offsets its table and its trees hold, and
/// calls external functions through `context`; it returns nothing. A caller
/// keeps these invariants: `work` holds the inputs at its front and has the
/// plan's `work_len`, `outputs` has the tape's `n_outputs`; every level before
/// the job's is complete; no other thread touches the places these rows read
/// or write during the call (the two threads of a shared loop take disjoint
/// rows); the table and `context` (the tape's external functions) outlive the
/// call; and the module that holds the code has not been freed.
pub(super) type JobFn =
    unsafe extern "C" fn(*const u32, *const u32, *mut f64, *mut f64, *const ExtContext);

/// A calling convention of generated functions, as the compiler sees it: its
/// pointer parameters (it returns nothing) and the Rust type of its address.
pub(super) trait Convention: Copy + Send {
    /// Number of parameters, all pointers.
    const POINTERS: usize;

    /// The function at `code` as this type.
    ///
    /// # Safety
    /// `code` is a finalised function of [`Self::POINTERS`] pointer parameters
    /// and no result, generated for this convention.
    unsafe fn from_code(code: *const u8) -> Self;
}

impl Convention for ChunkFn {
    const POINTERS: usize = 4;

    unsafe fn from_code(code: *const u8) -> Self {
        // SAFETY: the caller guarantees `code` is a function of this signature.
        unsafe { std::mem::transmute::<*const u8, ChunkFn>(code) }
    }
}

impl Convention for JobFn {
    const POINTERS: usize = 5;

    unsafe fn from_code(code: *const u8) -> Self {
        // SAFETY: the caller guarantees `code` is a function of this signature.
        unsafe { std::mem::transmute::<*const u8, JobFn>(code) }
    }
}

/// What external calls need at evaluation: the tape's external functions,
/// by index. Only read, so one context serves both threads of a shared loop.
pub(super) struct ExtContext<'a> {
    pub(super) funcs: &'a [ExternalEval],
}

/// `bk_f1`: `(code, x)` → `f(x)` for the unary function `Func1::ALL[code]`.
/// Generated code passes only codes of listed functions.
type F1Callback = extern "C" fn(u32, f64) -> f64;

/// `bk_atan2`, `bk_powf`, `bk_pow`: a function of two floats.
type F2Callback = extern "C" fn(f64, f64) -> f64;

/// `bk_powi`: `(x, n)` → `x^n` for an integer `n`.
type PowiCallback = extern "C" fn(f64, i32) -> f64;

/// `bk_external`: `(context, index, args, len)` → external function `index`
/// of `context` on the `len` arguments at `args`.
///
/// Generated code keeps these invariants: `context` is the one its caller
/// passed in, `index` is below the number of the context's functions (the
/// lowering numbered them), and `args` points at `len` initialised values in
/// the calling function's own stack frame, written just before the call.
type ExternalCallback = unsafe extern "C" fn(*const ExtContext, u32, *const f64, u32) -> f64;

thread_local! {
    /// The payload of a panic a callback caught on this thread, until the
    /// Rust code that called the generated function raises it again.
    static CAUGHT: RefCell<Option<Box<dyn Any + Send>>> = const { RefCell::new(None) };
}

/// The body of every callback: a panic is caught and kept for this thread
/// (the first one, if several), and NaN stands for the value.
fn guarded(body: impl FnOnce() -> f64) -> f64 {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or_else(|payload| {
        CAUGHT.with_borrow_mut(|caught| {
            caught.get_or_insert(payload);
        });
        f64::NAN
    })
}

/// Raises again the panic a callback caught on this thread while generated
/// code ran, if one did.
fn raise_caught() {
    if let Some(payload) = CAUGHT.take() {
        resume_unwind(payload);
    }
}

/// Runs a chunk of straight-line code, then raises any panic its callbacks
/// caught.
///
/// # Safety
/// The invariants of [`ChunkFn`].
pub(super) unsafe fn call_chunk(
    chunk: ChunkFn,
    inputs: *const f64,
    outputs: *mut f64,
    work: *mut f64,
    ctx: &ExtContext,
) {
    // SAFETY: the caller keeps the invariants of `ChunkFn`.
    unsafe { chunk(inputs, outputs, work, ctx) };
    raise_caught();
}

/// Runs a job of a looped plan, then raises any panic its callbacks caught.
///
/// # Safety
/// The invariants of [`JobFn`].
pub(super) unsafe fn call_job(
    job: JobFn,
    rows: (*const u32, *const u32),
    work: *mut f64,
    outputs: *mut f64,
    ctx: &ExtContext,
) {
    // SAFETY: the caller keeps the invariants of `JobFn`.
    unsafe { job(rows.0, rows.1, work, outputs, ctx) };
    raise_caught();
}

extern "C" fn call_f1(code: u32, x: f64) -> f64 {
    guarded(|| num::apply1(Func1::ALL[code as usize], x))
}

extern "C" fn call_atan2(y: f64, x: f64) -> f64 {
    guarded(|| y.atan2(x))
}

extern "C" fn call_powi(a: f64, n: i32) -> f64 {
    guarded(|| num::powi(a, n))
}

extern "C" fn call_powf(a: f64, b: f64) -> f64 {
    guarded(|| a.powf(b))
}

extern "C" fn call_pow(a: f64, b: f64) -> f64 {
    guarded(|| num::pow(a, b))
}

/// # Safety
/// The invariants of [`ExternalCallback`].
unsafe extern "C" fn call_external(
    ctx: *const ExtContext,
    index: u32,
    args: *const f64,
    len: u32,
) -> f64 {
    // Once one call has panicked the evaluation's values are lost: skip the
    // rest of the calls rather than run into the same panic again, row after
    // row.
    if CAUGHT.with_borrow(Option::is_some) {
        return f64::NAN;
    }
    // SAFETY: by the invariants of `ExternalCallback`, `ctx` is the live
    // context of this evaluation, only read, and `args` points at `len`
    // initialised values that nothing writes during the call.
    let (ctx, args) = unsafe { (&*ctx, std::slice::from_raw_parts(args, len as usize)) };
    guarded(|| ctx.funcs[index as usize](args))
}

/// A parameter type of a callback.
#[derive(Clone, Copy)]
enum Param {
    F64,
    I32,
    Pointer,
}

/// A Rust function generated code calls: its symbol, its address (cast from
/// its callback type, so that the two cannot drift apart), and its
/// parameters as declared to Cranelift, which must be those of that type.
/// Every callback returns one `f64`.
struct Callback {
    name: &'static str,
    address: *const u8,
    params: &'static [Param],
}

const F1: Callback = Callback {
    name: "bk_f1",
    address: call_f1 as F1Callback as *const u8,
    params: &[Param::I32, Param::F64],
};
const ATAN2: Callback = Callback {
    name: "bk_atan2",
    address: call_atan2 as F2Callback as *const u8,
    params: &[Param::F64, Param::F64],
};
const POWI: Callback = Callback {
    name: "bk_powi",
    address: call_powi as PowiCallback as *const u8,
    params: &[Param::F64, Param::I32],
};
const POWF: Callback = Callback {
    name: "bk_powf",
    address: call_powf as F2Callback as *const u8,
    params: &[Param::F64, Param::F64],
};
const POW: Callback = Callback {
    name: "bk_pow",
    address: call_pow as F2Callback as *const u8,
    params: &[Param::F64, Param::F64],
};
const EXTERNAL: Callback = Callback {
    name: "bk_external",
    address: call_external as ExternalCallback as *const u8,
    params: &[Param::Pointer, Param::I32, Param::Pointer, Param::I32],
};

/// Makes the callbacks' symbols known to the modules `builder` makes.
pub(super) fn define_callbacks(builder: &mut JITBuilder) {
    for c in [F1, ATAN2, POWI, POWF, POW, EXTERNAL] {
        builder.symbol(c.name, c.address);
    }
}

/// The callbacks as imported into one module.
pub(super) struct Helpers {
    pub(super) f1: FuncId,
    pub(super) atan2: FuncId,
    pub(super) powi: FuncId,
    pub(super) powf: FuncId,
    pub(super) pow: FuncId,
    pub(super) external: FuncId,
}

/// Imports the callbacks into `module`.
pub(super) fn declare_helpers(module: &mut JITModule) -> Result<Helpers, Unavailable> {
    let pointer = module.target_config().pointer_type();
    let mut declare = |c: Callback| -> Result<FuncId, Unavailable> {
        let ty = |p: &Param| -> Type {
            match p {
                Param::F64 => types::F64,
                Param::I32 => types::I32,
                Param::Pointer => pointer,
            }
        };
        let mut sig = module.make_signature();
        sig.params
            .extend(c.params.iter().map(|p| AbiParam::new(ty(p))));
        sig.returns.push(AbiParam::new(types::F64));
        Ok(module.declare_function(c.name, Linkage::Import, &sig)?)
    };
    Ok(Helpers {
        f1: declare(F1)?,
        atan2: declare(ATAN2)?,
        powi: declare(POWI)?,
        powf: declare(POWF)?,
        pow: declare(POW)?,
        external: declare(EXTERNAL)?,
    })
}
