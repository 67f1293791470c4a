//! Loops over families of alike trees, for tapes too large for straight-line
//! code.
//!
//! Straight-line code costs about a dozen bytes of machine code per operation,
//! and a model of several hundred thousand operations streams megabytes of
//! instructions through the processor at every evaluation. But large models
//! repeat themselves: every link of a formation computes its length, its
//! elongation rate and its force the same way from different states. Here the
//! IR is cut into trees at every value used more than once (and at the roots);
//! trees of the same shape, the same constants and the same depth form a family,
//! run as one loop whose body reads its leaves through a table of offsets (four
//! bytes a leaf). Trees without enough relatives run as straight-line code. Each
//! operation is still performed exactly as the interpreter does, so the results
//! stay bit-identical.

use rustc_hash::FxHashMap as HashMap;

use cranelift_codegen::ir::condcodes::IntCC;
use cranelift_codegen::ir::{BlockArg, InstBuilder, MemFlagsData, Value, types};
use cranelift_frontend::FunctionBuilder;
use cranelift_jit::JITModule;
use cranelift_module::Module;

use super::super::lower::{Lowered, Op};
use super::Unavailable;
use super::abi::{ExtContext, Helpers, JobFn, call_job};
use super::emit::{Calls, begin, emit_op, offset};

/// Fewest trees of one shape that make a loop.
const FAMILY_MIN: usize = 8;

/// Operations per function of straight-line trees.
const SINGLES_CHUNK: usize = 4096;

/// One step of a tree's post-order walk.
#[derive(Clone, Copy)]
enum Visit {
    /// A value from outside the tree: an input, a constant or another tree's
    /// root.
    Leaf(usize),
    /// An operation of the tree, whose operands were visited just before.
    Node(usize),
}

/// An operation with its operands erased: what a family's trees share.
fn shape(op: &Op) -> Op {
    match op {
        Op::Un(u, _) => Op::Un(*u, [0]),
        Op::Bin(b, _) => Op::Bin(*b, [0, 0]),
        Op::Sum(v) => Op::Sum(vec![0; v.len()].into()),
        Op::Prod(v) => Op::Prod(vec![0; v.len()].into()),
        Op::Ext(f, v) => Op::Ext(*f, vec![0; v.len()].into()),
        leaf => leaf.clone(),
    }
}

/// A part of a family key.
#[derive(Clone, PartialEq, Eq, Hash)]
enum Key {
    Node(Op),
    Const(u64),
    Param,
}

/// The plan: where values live and which code runs in which order.
pub(super) struct Plan {
    /// Work buffer slot per IR value that is an input or a tree root read by
    /// other trees.
    slot: Vec<Option<usize>>,
    /// The output a tree root that nothing else reads is written to.
    result: Vec<Option<usize>>,
    /// Whether the value roots a tree (or is a leaf): a cut of the IR.
    cut: Vec<bool>,
    /// Jobs in execution order.
    pub(super) jobs: Vec<Job>,
    /// Where each level's jobs end: the jobs of one level are independent of
    /// each other and read only what earlier levels wrote.
    pub(super) level_ends: Vec<usize>,
    pub(super) work_len: usize,
    /// `(output, slot)` and `(output, constant)` for the outputs not written
    /// in place: inputs, constants, and trees that other trees read or that
    /// are several outputs.
    pub(super) out_slots: Vec<(usize, usize)>,
    pub(super) out_consts: Vec<(usize, f64)>,
}

/// A unit of generated code.
pub(super) enum Job {
    /// One loop: the representative tree and, per tree, the byte offsets of its
    /// leaves in the work buffer and of its result (`row` entries a tree), in
    /// the outputs if `to_outputs`, else in the work buffer. The function runs
    /// the table rows between the pointers it gets as its first two arguments,
    /// so that a loop can be shared between threads.
    Family {
        tree: usize,
        table: Vec<u32>,
        row: usize,
        to_outputs: bool,
    },
    /// Trees run one after the other.
    Singles(Vec<usize>),
}

/// The post-order walk of the tree rooted at `root`.
fn walk(ops: &[Op], cut: &[bool], root: usize, out: &mut Vec<Visit>) {
    out.clear();
    // (value, operands pushed)
    let mut stack = vec![(root, false)];
    while let Some((v, expanded)) = stack.pop() {
        if v != root && cut[v] {
            out.push(Visit::Leaf(v));
        } else if expanded {
            out.push(Visit::Node(v));
        } else {
            stack.push((v, true));
            for &a in ops[v].operands().iter().rev() {
                stack.push((a as usize, false));
            }
        }
    }
}

impl Plan {
    pub(super) fn new(
        lowered: &Lowered,
        needed: &[bool],
        n_inputs: usize,
    ) -> Result<Plan, Unavailable> {
        let ops = &lowered.ops;
        let mut uses = vec![0usize; ops.len()];
        for (_, op) in ops.iter().enumerate().filter(|&(i, _)| needed[i]) {
            for &a in op.operands() {
                uses[a as usize] += 1;
            }
        }
        for &r in &lowered.roots {
            uses[r as usize] += 2;
        }
        let cut: Vec<bool> = (0..ops.len())
            .map(|i| needed[i] && (uses[i] != 1 || matches!(ops[i], Op::Input(_) | Op::Const(_))))
            .collect();
        let is_tree = |i: usize| cut[i] && !matches!(ops[i], Op::Input(_) | Op::Const(_));
        // A tree that is one output and read by no other tree (a root counts
        // two uses) is computed straight into the outputs; the work buffer
        // holds the inputs, then the other trees.
        let mut result = vec![None; ops.len()];
        for (o, &r) in lowered.roots.iter().enumerate() {
            let r = r as usize;
            if is_tree(r) && uses[r] == 2 {
                result[r] = Some(o);
            }
        }
        let mut slot = vec![None; ops.len()];
        let mut next = n_inputs;
        for (i, op) in ops.iter().enumerate() {
            if let Op::Input(s) = op {
                slot[i] = Some(*s as usize);
            } else if is_tree(i) && result[i].is_none() {
                slot[i] = Some(next);
                next += 1;
            }
        }
        // Level of each tree (one more than the deepest tree it reads), its key
        // and its leaves, grouped by (level, where it goes, key).
        let mut level = vec![0usize; ops.len()];
        let mut groups: HashMap<(usize, bool, Vec<Key>), Vec<usize>> = HashMap::default();
        let mut order: Vec<(usize, bool, Vec<Key>)> = Vec::new();
        let mut visits = Vec::new();
        for i in (0..ops.len()).filter(|&i| is_tree(i)) {
            walk(ops, &cut, i, &mut visits);
            let mut key = Vec::with_capacity(visits.len());
            let mut depth = 0;
            for v in &visits {
                key.push(match *v {
                    Visit::Leaf(l) => match ops[l] {
                        Op::Const(bits) => Key::Const(bits),
                        _ => {
                            depth = depth.max(level[l]);
                            Key::Param
                        }
                    },
                    Visit::Node(n) => Key::Node(shape(&ops[n])),
                });
            }
            level[i] = depth + 1;
            let k = (level[i], result[i].is_some(), key);
            let members = groups.entry(k.clone()).or_default();
            if members.is_empty() {
                order.push(k);
            }
            members.push(i);
        }
        let byte = |s: usize| -> Result<u32, Unavailable> {
            u32::try_from(s * 8).map_err(|_| Unavailable("work buffer too large".into()))
        };
        let mut levels: Vec<(Vec<Job>, Vec<usize>)> = Vec::new();
        for k in order {
            let members = groups.remove(&k).expect("grouped");
            let lv = k.0;
            if levels.len() < lv {
                levels.resize_with(lv, || (Vec::new(), Vec::new()));
            }
            let (families, singles) = &mut levels[lv - 1];
            if members.len() < FAMILY_MIN {
                singles.extend(members);
                continue;
            }
            let mut table = Vec::new();
            for &m in &members {
                walk(ops, &cut, m, &mut visits);
                for v in &visits {
                    if let Visit::Leaf(l) = *v
                        && !matches!(ops[l], Op::Const(_))
                    {
                        table.push(byte(slot[l].expect("a leaf has a slot"))?);
                    }
                }
                table.push(byte(match result[m] {
                    Some(o) => o,
                    None => slot[m].expect("a tree has a place"),
                })?);
            }
            families.push(Job::Family {
                tree: members[0],
                row: table.len() / members.len(),
                table,
                to_outputs: k.1,
            });
        }
        let mut jobs = Vec::new();
        let mut level_ends = Vec::new();
        for (families, singles) in levels {
            jobs.extend(families);
            let mut chunk = Vec::new();
            let mut size = 0;
            for t in singles {
                walk(ops, &cut, t, &mut visits);
                size += visits.len();
                chunk.push(t);
                if size >= SINGLES_CHUNK {
                    jobs.push(Job::Singles(std::mem::take(&mut chunk)));
                    size = 0;
                }
            }
            if !chunk.is_empty() {
                jobs.push(Job::Singles(chunk));
            }
            level_ends.push(jobs.len());
        }
        // Outputs not written in place, copied out after the run.
        let mut out_slots = Vec::new();
        let mut out_consts = Vec::new();
        for (o, &r) in lowered.roots.iter().enumerate() {
            match (&ops[r as usize], slot[r as usize]) {
                (Op::Const(bits), _) => out_consts.push((o, f64::from_bits(*bits))),
                (_, Some(s)) => out_slots.push((o, s)),
                _ => {}
            }
        }
        Ok(Plan {
            slot,
            result,
            cut,
            jobs,
            level_ends,
            work_len: next,
            out_slots,
            out_consts,
        })
    }
}

fn byte_offset(n: usize) -> Result<i32, Unavailable> {
    i32::try_from(n).map_err(|_| Unavailable("tree too large".into()))
}

/// Emits the tree rooted at `root`; `leaf` supplies the value of each
/// non-constant leaf, in walk order.
fn emit_tree(
    b: &mut FunctionBuilder,
    calls: &mut Calls,
    ops: &[Op],
    visits: &[Visit],
    leaf: &mut dyn FnMut(&mut FunctionBuilder, usize) -> Result<Value, Unavailable>,
) -> Result<Value, Unavailable> {
    let mut values: Vec<Value> = Vec::new();
    for v in visits {
        match *v {
            Visit::Leaf(l) => {
                let x = match ops[l] {
                    Op::Const(bits) => b.ins().f64const(f64::from_bits(bits)),
                    _ => leaf(b, l)?,
                };
                values.push(x);
            }
            Visit::Node(n) => {
                let k = ops[n].operands().len();
                let args = values.split_off(values.len() - k);
                let x = emit_op(b, calls, &ops[n], &args)?;
                values.push(x);
            }
        }
    }
    Ok(values.pop().expect("a tree has a value"))
}

/// Emits the function of one job, of the convention of [`JobFn`].
pub(super) fn emit_job(
    b: &mut FunctionBuilder,
    module: &mut JITModule,
    helpers: &Helpers,
    lowered: &Lowered,
    plan: &Plan,
    job: &Job,
) -> Result<(), Unavailable> {
    let ptr = module.target_config().pointer_type();
    // The convention of `JobFn`.
    let ([rows, rows_end, work, results, _ctx], mut calls) = begin(b, module, helpers);
    let mem = MemFlagsData::trusted();
    let ops = &lowered.ops;
    let mut visits = Vec::new();
    match job {
        Job::Singles(trees) => {
            for &t in trees {
                walk(ops, &plan.cut, t, &mut visits);
                let mut leaf = |b: &mut FunctionBuilder, l: usize| {
                    let s = plan.slot[l].expect("a leaf has a slot");
                    Ok(b.ins().load(types::F64, mem, work, offset(s)?))
                };
                let v = emit_tree(b, &mut calls, ops, &visits, &mut leaf)?;
                let (base, at) = match plan.result[t] {
                    Some(o) => (results, o),
                    None => (work, plan.slot[t].expect("a tree has a place")),
                };
                b.ins().store(mem, v, base, offset(at)?);
            }
            b.ins().return_(&[]);
        }
        Job::Family {
            tree,
            row,
            to_outputs,
            ..
        } => {
            walk(ops, &plan.cut, *tree, &mut visits);
            let params = row - 1;
            // Rows `[start, end)` of the table, which outlives the code (both
            // belong to the same `Native`).
            let (start, end) = (rows, rows_end);
            let body = b.create_block();
            let row_ptr = b.append_block_param(body, ptr);
            let exit = b.create_block();
            let any = b.ins().icmp(IntCC::UnsignedLessThan, start, end);
            b.ins()
                .brif(any, body, &[BlockArg::Value(start)], exit, &[]);
            b.switch_to_block(body);
            let mut k = 0;
            let mut leaf = |b: &mut FunctionBuilder, _l: usize| {
                let at = b.ins().uload32(mem, row_ptr, byte_offset(4 * k)?);
                k += 1;
                let addr = b.ins().iadd(work, at);
                Ok(b.ins().load(types::F64, mem, addr, 0))
            };
            let v = emit_tree(b, &mut calls, ops, &visits, &mut leaf)?;
            let at = b.ins().uload32(mem, row_ptr, byte_offset(4 * params)?);
            let base = if *to_outputs { results } else { work };
            let addr = b.ins().iadd(base, at);
            b.ins().store(mem, v, addr, 0);
            let next = b.ins().iadd_imm_s(row_ptr, 4 * *row as i64);
            let more = b.ins().icmp(IntCC::UnsignedLessThan, next, end);
            b.ins()
                .brif(more, body, &[BlockArg::Value(next)], exit, &[]);
            b.seal_block(body);
            b.switch_to_block(exit);
            b.seal_block(exit);
            b.ins().return_(&[]);
        }
    }
    Ok(())
}

/// Runs rows `rows` of job `j` (all of a `Singles` job).
///
/// # Safety
/// `work` is the tape's work buffer (of the length checked by the caller, the
/// inputs copied in) and `outputs` its outputs (of the checked length), every
/// level before this job's is complete, and no other thread touches the places
/// these rows read or write.
pub(super) unsafe fn run_job(
    plan: &Plan,
    jobs: &[JobFn],
    j: usize,
    rows: std::ops::Range<usize>,
    work: *mut f64,
    outputs: *mut f64,
    ctx: &ExtContext,
) {
    let rows = match &plan.jobs[j] {
        Job::Family { table, row, .. } => {
            let at = |r: usize| table[r * row..].as_ptr();
            (at(rows.start), at(rows.end))
        }
        Job::Singles(_) => (std::ptr::null(), std::ptr::null()),
    };
    // SAFETY: `rows` are row boundaries of this job's table, which lives in
    // `plan` as long as the code; the caller keeps the rest of the invariants
    // of `JobFn` (buffers, levels, other threads).
    unsafe { call_job(jobs[j], rows, work, outputs, ctx) };
}

impl Job {
    /// Rows of a family loop (0 for straight-line trees).
    pub(super) fn rows(&self) -> usize {
        match self {
            Job::Family { table, row, .. } => table.len() / row,
            Job::Singles(_) => 0,
        }
    }
}

/// Runs the plan's jobs, in order, on `work` (inputs already copied in) and
/// `outputs`.
pub(super) fn run(
    plan: &Plan,
    jobs: &[JobFn],
    work: &mut [f64],
    outputs: &mut [f64],
    ctx: &ExtContext,
) {
    let (work, outputs) = (work.as_mut_ptr(), outputs.as_mut_ptr());
    for (j, job) in plan.jobs.iter().enumerate() {
        // SAFETY: one thread, the jobs in plan order, on the checked buffers.
        unsafe { run_job(plan, jobs, j, 0..job.rows(), work, outputs, ctx) };
    }
}
