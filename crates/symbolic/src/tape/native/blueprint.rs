//! What is settled before any code is generated, and the generation.

use cranelift_frontend::FunctionBuilder;
use cranelift_jit::JITModule;

use super::super::super::ExternalEval;
use super::super::lower::{Lowered, Op};
use super::abi::Helpers;
use super::compile::compile_jobs;
use super::runtime::{Mode, Native};
use super::straight::{CHUNK, Layout, emit_chunk, layout};
use super::{Unavailable, helper, loops};

/// Operations from which a tape runs as loops over families of alike trees
/// ([`loops`]) rather than straight-line code.
pub(super) const LOOPS_MIN: usize = 100_000;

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

/// What is settled before any code is generated: the operation count, the
/// mode, and with it the length of the work buffer.
pub(crate) struct Blueprint {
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
    pub(crate) fn new(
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
    pub(crate) fn operations(&self) -> usize {
        self.operations
    }

    /// Whether the code will be looped, which takes long enough to generate
    /// that it runs at once rather than behind the interpreter.
    pub(crate) fn is_looped(&self) -> bool {
        matches!(self.shape, Shape::Looped(_))
    }

    /// The work buffer length the code will take.
    pub(crate) fn work_len(&self) -> usize {
        match &self.shape {
            Shape::Straight(layout) => layout.work_len,
            Shape::Looped(plan) => plan.work_len,
        }
    }

    /// The frame length the code will take (see [`Native::frame_len`]).
    pub(crate) fn frame_len(&self) -> usize {
        match &self.shape {
            Shape::Straight(layout) => self.n_inputs + layout.work_len,
            // The looped plan keeps the inputs at the start of its work buffer.
            Shape::Looped(plan) => plan.work_len,
        }
    }

    /// Generates the code, leaving `busy` processors to other work (an
    /// evaluation running meanwhile), and giving up between functions once
    /// `wanted` says the code is no longer needed.
    pub(crate) fn generate(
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
        let (memory, mode) = match self.shape {
            Shape::Straight(layout) => {
                let starts: Vec<usize> = (0..lowered.ops.len().max(1)).step_by(CHUNK).collect();
                let emit =
                    |b: &mut FunctionBuilder, m: &mut JITModule, h: &Helpers, &start: &usize| {
                        still_wanted()?;
                        let range = start..(start + CHUNK).min(lowered.ops.len());
                        emit_chunk(b, m, h, lowered, &layout, range)
                    };
                let (memory, chunks) = compile_jobs(&starts, &emit, busy)?;
                (memory, Mode::Straight(chunks))
            }
            Shape::Looped(plan) => {
                let emit =
                    |b: &mut FunctionBuilder, m: &mut JITModule, h: &Helpers, job: &loops::Job| {
                        still_wanted()?;
                        loops::emit_job(b, m, h, lowered, &plan, job)
                    };
                let (memory, jobs) = compile_jobs(&plan.jobs, &emit, busy)?;
                (memory, Mode::Looped { plan, jobs })
            }
        };
        Ok(Native {
            funcs,
            n_inputs: self.n_inputs,
            n_outputs: lowered.roots.len(),
            work_len,
            frame_len,
            operations: self.operations,
            helper: match &mode {
                Mode::Looped { plan, .. } => helper::Helper::for_plan(plan),
                Mode::Straight(_) => None,
            },
            mode,
            _memory: memory,
        })
    }
}
