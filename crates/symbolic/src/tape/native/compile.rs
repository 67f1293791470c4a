//! Compilation of generated functions into JIT modules, on several threads
//! for large tapes. A compilation that fails, panics or is given up frees the
//! modules it has made so far, and its other threads stop at their next
//! function.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};

use cranelift_codegen::ir::AbiParam;
use cranelift_codegen::settings::{self, Configurable};
use cranelift_frontend::{FunctionBuilder, FunctionBuilderContext};
use cranelift_jit::{JITBuilder, JITModule};
use cranelift_module::{Module, default_libcall_names};

use super::Unavailable;
use super::abi::{Convention, Helpers, declare_helpers, define_callbacks};
use super::memory::CodeMemory;

/// Fewest chunks per compiling thread (below this a thread costs more than it
/// saves).
const PARALLEL_MIN_CHUNKS: usize = 4;

/// A module for generated code, on this host, that knows the callbacks:
/// owned at once, so that its memory is freed whichever way the compilation
/// ends.
fn new_module() -> Result<CodeMemory, Unavailable> {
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
    define_callbacks(&mut builder);
    Ok(CodeMemory::new(JITModule::new(builder)))
}

/// Emits the function of one job into the module being built.
pub(super) type EmitJob<'a, J> = dyn Fn(&mut FunctionBuilder, &mut JITModule, &Helpers, &J) -> Result<(), Unavailable>
    + Sync
    + 'a;

/// Compiles `jobs`, one function of convention `F` each, into one module of
/// their own; gives up before the next function once `failed` is set.
fn compile_group<J, F: Convention>(
    jobs: &[J],
    emit: &EmitJob<J>,
    failed: &AtomicBool,
) -> Result<(CodeMemory, Vec<F>), Unavailable> {
    // Any error below drops `memory`, which frees what was defined so far.
    let mut memory = new_module()?;
    let module = memory.module();
    let helpers = declare_helpers(module)?;
    let ptr = module.target_config().pointer_type();
    let mut ctx = module.make_context();
    for _ in 0..F::POINTERS {
        ctx.func.signature.params.push(AbiParam::new(ptr));
    }
    let signature = ctx.func.signature.clone();
    let mut fctx = FunctionBuilderContext::new();
    let mut ids = Vec::new();
    for job in jobs {
        if failed.load(Ordering::Relaxed) {
            return Err(Unavailable("another part failed".into()));
        }
        ctx.func.signature = signature.clone();
        let mut b = FunctionBuilder::new(&mut ctx.func, &mut fctx);
        emit(&mut b, module, &helpers, job)?;
        b.finalize(module.target_config());
        let id = module.declare_anonymous_function(&signature)?;
        module.define_function(id, &mut ctx)?;
        module.clear_context(&mut ctx);
        ids.push(id);
    }
    module.finalize_definitions()?;
    let functions = ids
        .iter()
        .map(|&id| {
            let code = module.get_finalized_function(id);
            // SAFETY: `code` is a finalised function of `signature`, the
            // `F::POINTERS` pointer parameters and no result of convention
            // `F`, emitted above for it.
            unsafe { F::from_code(code) }
        })
        .collect();
    Ok((memory, functions))
}

/// Compiles `jobs` in order, one function of convention `F` each. The
/// functions are independent, so large tapes compile on several threads, each
/// into a module of its own, leaving `busy` processors to other work.
pub(super) fn compile_jobs<J: Sync, F: Convention>(
    jobs: &[J],
    emit: &EmitJob<J>,
    busy: usize,
) -> Result<(Vec<CodeMemory>, Vec<F>), Unavailable> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .saturating_sub(busy)
        .min(jobs.len().div_ceil(PARALLEL_MIN_CHUNKS))
        .max(1);
    let per_thread = jobs.len().div_ceil(threads).max(1);
    // Set by the first part to fail, so that the others give up too.
    let failed = AtomicBool::new(false);
    let compile = |group: &[J]| {
        // A panic is a failure like any other; the module it was building
        // is freed as it unwinds.
        let part = catch_unwind(AssertUnwindSafe(|| compile_group(group, emit, &failed)))
            .unwrap_or_else(|_| Err(Unavailable("code generator panicked".into())));
        if part.is_err() {
            failed.store(true, Ordering::Relaxed);
        }
        part
    };
    let parts: Vec<Result<(CodeMemory, Vec<F>), Unavailable>> = std::thread::scope(|scope| {
        let handles: Vec<_> = jobs
            .chunks(per_thread)
            .map(|group| scope.spawn(|| compile(group)))
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(Unavailable("code generator panicked".into())))
            })
            .collect()
    });
    // On an error the parts made so far, and those after it, are dropped,
    // which frees their memory.
    let mut memory = Vec::with_capacity(parts.len());
    let mut functions = Vec::new();
    for part in parts {
        let (m, f) = part?;
        memory.push(m);
        functions.extend(f);
    }
    Ok((memory, functions))
}
