//! A tape compiled to machine code, and its evaluation.

use super::super::super::ExternalEval;
use super::abi::{ChunkFn, ExtContext, JobFn, call_chunk};
use super::memory::CodeMemory;
use super::{helper, loops};

/// A tape compiled to machine code.
pub(crate) struct Native {
    pub(super) funcs: Vec<ExternalEval>,
    pub(super) n_inputs: usize,
    pub(super) n_outputs: usize,
    pub(super) work_len: usize,
    pub(super) frame_len: usize,
    pub(super) operations: usize,
    /// The generated functions, and how they use the buffers.
    pub(super) mode: Mode,
    /// A second thread for large looped tapes.
    pub(super) helper: Option<helper::Helper>,
    // Declared last: dropped after the function pointers above.
    pub(super) _memory: Vec<CodeMemory>,
}

/// The generated functions, and how they use the buffers.
pub(super) enum Mode {
    /// Chunks of straight-line code, run in order: reading inputs, writing
    /// outputs, passing values through the work buffer.
    Straight(Vec<ChunkFn>),
    /// The jobs of a looped plan, one function each: inputs copied to the
    /// front of the work buffer, every value kept there, outputs gathered at
    /// the end. The plan holds the tables the loops read.
    Looped { plan: loops::Plan, jobs: Vec<JobFn> },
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
            Mode::Straight(chunks) => self.run_straight(chunks, inputs, outputs, work),
            Mode::Looped { plan, jobs } => {
                work[..self.n_inputs].copy_from_slice(inputs);
                self.run_looped(plan, jobs, outputs, work);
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
            Mode::Straight(chunks) => {
                let (inputs, work) = frame.split_at_mut(self.n_inputs);
                self.run_straight(chunks, inputs, outputs, work);
            }
            Mode::Looped { plan, jobs } => self.run_looped(plan, jobs, outputs, frame),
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

    /// Straight-line code on buffers of the checked lengths.
    fn run_straight(
        &self,
        chunks: &[ChunkFn],
        inputs: &[f64],
        outputs: &mut [f64],
        work: &mut [f64],
    ) {
        let ctx = ExtContext { funcs: &self.funcs };
        for &chunk in chunks {
            // SAFETY: the invariants of `ChunkFn`: the callers checked the
            // buffers' lengths against the tape's, the borrows keep other code
            // off them, the chunks run in order, `ctx` holds the tape's
            // functions and `self` the memory of the code.
            unsafe {
                call_chunk(
                    chunk,
                    inputs.as_ptr(),
                    outputs.as_mut_ptr(),
                    work.as_mut_ptr(),
                    &ctx,
                );
            }
        }
    }

    /// The looped plan on a work buffer of the checked length that starts with
    /// the inputs.
    fn run_looped(
        &self,
        plan: &loops::Plan,
        jobs: &[JobFn],
        outputs: &mut [f64],
        work: &mut [f64],
    ) {
        let ctx = ExtContext { funcs: &self.funcs };
        let helped = self
            .helper
            .as_ref()
            .is_some_and(|h| h.run(plan, jobs, work, outputs, &ctx));
        if !helped {
            loops::run(plan, jobs, work, outputs, &ctx);
        }
        for &(o, s) in &plan.out_slots {
            outputs[o] = work[s];
        }
        for &(o, v) in &plan.out_consts {
            outputs[o] = v;
        }
    }
}
