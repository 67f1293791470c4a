//! Straight-line code: the IR cut into chunks of [`CHUNK`] operations, one
//! function each, and the work buffer slots through which a value passes from
//! one chunk to a later one.

use cranelift_codegen::ir::{InstBuilder, MemFlagsData, Value, types};
use cranelift_frontend::FunctionBuilder;
use cranelift_jit::JITModule;

use super::super::lower::{Ir, Lowered, Op};
use super::Unavailable;
use super::abi::Helpers;
use super::emit::{begin, emit_op, offset};

/// Operations per generated function.
pub(super) const CHUNK: usize = 4096;

/// Where each computed value lives between chunks; the work buffer holds
/// nothing else.
pub(super) struct Layout {
    /// Per IR value: whether a root depends on it.
    pub(super) needed: Vec<bool>,
    /// Per IR value: its slot when a later chunk reads it.
    pub(super) slot: Vec<Option<usize>>,
    /// Per IR value: the outputs it is stored to.
    pub(super) outputs: Vec<Vec<usize>>,
    pub(super) work_len: usize,
}

pub(super) fn chunk_of(i: usize) -> usize {
    i / CHUNK
}

pub(super) fn layout(lowered: &Lowered, needed: Vec<bool>) -> Layout {
    let ops = &lowered.ops;
    let mut slot = vec![None; ops.len()];
    let mut slots = 0;
    for (i, op) in ops.iter().enumerate().filter(|&(i, _)| needed[i]) {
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
        work_len: slots,
    }
}

/// Emits the function for IR operations `range`, of the convention of
/// [`ChunkFn`](super::abi::ChunkFn).
pub(super) fn emit_chunk(
    b: &mut FunctionBuilder,
    module: &mut JITModule,
    helpers: &Helpers,
    lowered: &Lowered,
    layout: &Layout,
    range: std::ops::Range<usize>,
) -> Result<(), Unavailable> {
    // The convention of `ChunkFn`.
    let ([inputs, outputs, work, _ctx], mut calls) = begin(b, module, helpers);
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
                Op::Input(s) => b.ins().load(types::F64, mem, inputs, offset(s as usize)?),
                Op::Const(bits) => b.ins().f64const(f64::from_bits(bits)),
                _ => {
                    let s = layout.slot[i].expect("a value read by a later chunk has a slot");
                    b.ins().load(types::F64, mem, work, offset(s)?)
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
                emit_op(b, &mut calls, op, &args)?
            }
        };
        value[i] = Some(v);
        if let Some(s) = layout.slot[i] {
            b.ins().store(mem, v, work, offset(s)?);
        }
        for &o in &layout.outputs[i] {
            b.ins().store(mem, v, outputs, offset(o)?);
        }
    }
    b.ins().return_(&[]);
    Ok(())
}
