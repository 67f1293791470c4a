//! A tape compiled to machine code, and its evaluation.

use std::panic::resume_unwind;

use super::super::super::ExternalEval;
use super::abi::{ChunkFn, ExtContext};
use super::memory::CodeMemory;
use super::{helper, loops};

/// A tape compiled to machine code.
pub(crate) struct Native {
    pub(super) chunks: Vec<ChunkFn>,
    pub(super) funcs: Vec<ExternalEval>,
    pub(super) n_inputs: usize,
    pub(super) n_outputs: usize,
    pub(super) work_len: usize,
    pub(super) frame_len: usize,
    pub(super) operations: usize,
    pub(super) mode: Mode,
    /// A second thread for large looped tapes.
    pub(super) helper: Option<helper::Helper>,
    // Declared last: dropped after the pointers above.
    pub(super) _memory: Vec<CodeMemory>,
}

/// How the generated functions use the buffers.
pub(super) enum Mode {
    /// Reading inputs, writing outputs, passing values through the work buffer.
    Straight,
    /// Inputs copied to the front of the work buffer, every value kept there,
    /// outputs gathered at the end. The plan holds the tables the loops read.
    Looped(loops::Plan),
}

impl Native {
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
        super::super::check_lengths(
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
        super::super::check_lengths(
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
