//! What generated code and Rust agree on: the signature of generated
//! functions, the context external calls get, and the Rust functions generated
//! code calls, with their symbols.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};

use cranelift_codegen::ir::{AbiParam, Type, types};
use cranelift_jit::JITModule;
use cranelift_module::{FuncId, Linkage, Module};

use super::super::super::num;
use super::super::super::{ExternalEval, Func1};
use super::Unavailable;

/// A generated function: `(inputs, outputs, work, externals context)`.
pub(super) type ChunkFn =
    unsafe extern "C" fn(*const f64, *mut f64, *mut f64, *mut f64, *mut ExtContext);

/// What the code of external calls needs at evaluation.
pub(super) struct ExtContext<'a> {
    pub(super) funcs: &'a [ExternalEval],
    /// A panic raised by an external function, re-raised after the call.
    pub(super) panic: Option<Box<dyn Any + Send>>,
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
pub(super) const HELPERS: [(&str, *const u8); 6] = [
    ("bk_f1", call_f1 as *const u8),
    ("bk_atan2", call_atan2 as *const u8),
    ("bk_powi", call_powi as *const u8),
    ("bk_powf", call_powf as *const u8),
    ("bk_pow", call_pow as *const u8),
    ("bk_external", call_external as *const u8),
];

/// Imported helpers, declared once per module.
pub(super) struct Helpers {
    pub(super) f1: FuncId,
    pub(super) atan2: FuncId,
    pub(super) powi: FuncId,
    pub(super) powf: FuncId,
    pub(super) pow: FuncId,
    pub(super) external: FuncId,
}

pub(super) fn declare_helpers(module: &mut JITModule) -> Result<Helpers, Unavailable> {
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
