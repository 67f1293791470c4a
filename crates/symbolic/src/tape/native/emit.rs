//! The machine code of one IR operation, and the start of every generated
//! function.

use cranelift_codegen::ir::condcodes::FloatCC;
use cranelift_codegen::ir::{
    FuncRef, InstBuilder, MemFlagsData, StackSlot, StackSlotData, StackSlotKind, Type, Value, types,
};
use cranelift_frontend::FunctionBuilder;
use cranelift_jit::JITModule;
use cranelift_module::Module;

use super::super::super::{Func1, Func2};
use super::super::lower::{Bin, Op, Un};
use super::Unavailable;
use super::abi::Helpers;

/// Largest |n| whose `x^n` is expanded into multiplications.
pub(super) const INLINE_POWI: u32 = 64;

/// `x^n` by binary powering, multiplying in exactly the order of compiler-rt's
/// `__powidf2` (which `f64::powi` calls), so the result is bit-identical; the
/// leading `1 · x` is exact and skipped.
pub(super) fn powi_inline(b: &mut FunctionBuilder, x: Value, n: i32) -> Value {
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
pub(super) fn offset(i: usize) -> Result<i32, Unavailable> {
    i32::try_from(i * 8).map_err(|_| Unavailable("buffer too large".into()))
}

/// What one function being built calls back: the callbacks as callable from
/// it, its context parameter, and the room for the arguments of its external
/// calls.
pub(super) struct Calls {
    f1: FuncRef,
    atan2: FuncRef,
    powi: FuncRef,
    powf: FuncRef,
    pow: FuncRef,
    external: FuncRef,
    ctx: Value,
    pointer: Type,
    /// The arguments of an external call, in the function's own stack frame
    /// rather than in the work buffer: two threads running the same loop
    /// each have their own. Made at the first external call and grown to the
    /// widest.
    args: Option<StackSlot>,
}

impl Calls {
    /// Room for `n` arguments.
    fn arg_area(&mut self, b: &mut FunctionBuilder, n: usize) -> Result<StackSlot, Unavailable> {
        let size = u32::try_from(n * 8).map_err(|_| Unavailable("too many arguments".into()))?;
        Ok(match self.args {
            Some(slot) => {
                let data = &mut b.func.sized_stack_slots[slot];
                data.size = data.size.max(size);
                slot
            }
            None => *self
                .args
                .insert(b.create_sized_stack_slot(StackSlotData::new(
                    StackSlotKind::ExplicitSlot,
                    size,
                    // Aligned for `f64`: 2³ bytes.
                    3,
                ))),
        })
    }
}

/// Starts a function of `N` pointer parameters, the last its context (the
/// conventions of [`super::abi`] say what the others are): its entry block,
/// its parameters, and the callbacks it may make.
pub(super) fn begin<const N: usize>(
    b: &mut FunctionBuilder,
    module: &mut JITModule,
    helpers: &Helpers,
) -> ([Value; N], Calls) {
    let block = b.create_block();
    b.append_block_params_for_function_params(block);
    b.switch_to_block(block);
    b.seal_block(block);
    let params: [Value; N] = b
        .block_params(block)
        .try_into()
        .expect("the signature has N parameters");
    let mut r = |f| module.declare_func_in_func(f, b.func);
    let calls = Calls {
        f1: r(helpers.f1),
        atan2: r(helpers.atan2),
        powi: r(helpers.powi),
        powf: r(helpers.powf),
        pow: r(helpers.pow),
        external: r(helpers.external),
        ctx: params[N - 1],
        pointer: module.target_config().pointer_type(),
        args: None,
    };
    (params, calls)
}

fn call(b: &mut FunctionBuilder, f: FuncRef, args: &[Value]) -> Value {
    let inst = b.ins().call(f, args);
    b.inst_results(inst)[0]
}

/// Emits one IR operation on operand values `args` (in the order of
/// [`Op::operands`]). Leaves are the caller's business.
pub(super) fn emit_op(
    b: &mut FunctionBuilder,
    calls: &mut Calls,
    op: &Op,
    args: &[Value],
) -> Result<Value, Unavailable> {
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
                    call(b, calls.powi, &[x, n])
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
                    call(b, calls.f1, &[code, x])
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
                Bin::Powf => call(b, calls.powf, &[x, y]),
                Bin::Pow => call(b, calls.pow, &[x, y]),
                Bin::F2(Func2::Atan2) => call(b, calls.atan2, &[x, y]),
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
            let area = calls.arg_area(b, args.len())?;
            let at = b.ins().stack_addr(calls.pointer, area, 0);
            for (k, &y) in args.iter().enumerate() {
                b.ins().store(MemFlagsData::trusted(), y, at, offset(k)?);
            }
            let func = b.ins().iconst(types::I32, i64::from(*func));
            let len = b.ins().iconst(types::I32, args.len() as i64);
            call(b, calls.external, &[calls.ctx, func, at, len])
        }
    })
}
