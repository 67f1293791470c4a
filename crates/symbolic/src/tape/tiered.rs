//! A tape that runs on code that is quick to make until its straight-line
//! native code, generated on a thread of its own, is ready, and on the native
//! code from then on.
//!
//! Generating straight-line machine code takes a few milliseconds for a model
//! of a few hundred operations, and a fifth of a second for one of 100 000: as
//! long as a short simulation itself. Until it is ready, small tapes run on the
//! interpreter, and those of [`LOOPED_FIRST`](super::LOOPED_FIRST) operations
//! or more on looped native code, which is generated many times faster and runs
//! several times faster than the interpreter. All backends compute the same
//! bits, so the switch cannot show in any result: it only keeps the first
//! evaluations from waiting for the code generator.

use std::sync::{Arc, OnceLock};

use super::lower::Lowered;
use super::native::{Blueprint, Native};
use super::{Code, ExternalEval, check_lengths};

#[derive(Clone)]
pub(crate) struct Tiered {
    /// What runs until the code is ready: the interpreter or looped code.
    first: Code,
    /// Set once by the generating thread: the code, or `None` when generation
    /// failed (the interpreter then runs for good).
    native: Arc<OnceLock<Option<Arc<Native>>>>,
    /// Buffer lengths that suit both backends (each takes a prefix).
    work_len: usize,
    frame_len: usize,
}

impl Tiered {
    /// Starts generating `blueprint`'s code; if no thread can be started, the
    /// tape stays on the interpreter. The generating thread holds the slot
    /// weakly: once every copy of the tape is gone it stops at the next
    /// function.
    pub(super) fn start(
        first: Code,
        lowered: Lowered,
        blueprint: Blueprint,
        funcs: Vec<ExternalEval>,
    ) -> Tiered {
        let work_len = first.work_len().max(blueprint.work_len());
        let frame_len = first.frame_len().max(blueprint.frame_len());
        let native = Arc::new(OnceLock::new());
        let slot = Arc::downgrade(&native);
        let generate = move || {
            let wanted = || slot.strong_count() > 0;
            // The evaluating thread keeps a processor busy meanwhile.
            let code = blueprint.generate(&lowered, funcs, 1, &wanted);
            if let Some(slot) = slot.upgrade() {
                // The only writer.
                let _ = slot.set(code.ok().map(Arc::new));
            }
        };
        // A failed start drops `generate`, leaving the slot empty for good.
        let _ = std::thread::Builder::new()
            .name("bondkit-codegen".into())
            .spawn(generate);
        Tiered {
            first,
            native,
            work_len,
            frame_len,
        }
    }

    /// The native code, once it is ready.
    pub(super) fn ready(&self) -> Option<&Native> {
        self.native.get().and_then(|n| n.as_deref())
    }

    /// The code that runs until the native code is ready.
    pub(super) fn first(&self) -> &Code {
        &self.first
    }

    pub(super) fn work_len(&self) -> usize {
        self.work_len
    }

    pub(super) fn frame_len(&self) -> usize {
        self.frame_len
    }

    pub(super) fn eval(&self, inputs: &[f64], outputs: &mut [f64], work: &mut [f64]) {
        let f = &self.first;
        check_lengths(
            [inputs.len(), outputs.len(), work.len()],
            [f.n_inputs(), f.n_outputs(), self.work_len],
        );
        match self.ready() {
            Some(n) => n.eval(inputs, outputs, &mut work[..n.work_len()]),
            None => f.eval(inputs, outputs, &mut work[..f.work_len()]),
        }
    }

    pub(super) fn eval_frame(&self, frame: &mut [f64], outputs: &mut [f64]) {
        let f = &self.first;
        check_lengths(
            [f.n_inputs(), outputs.len(), frame.len()],
            [f.n_inputs(), f.n_outputs(), self.frame_len],
        );
        match self.ready() {
            Some(n) => n.eval_frame(&mut frame[..n.frame_len()], outputs),
            None => f.eval_frame(&mut frame[..f.frame_len()], outputs),
        }
    }

    pub(super) fn in_halves(&self, half: &(dyn Fn(usize) + Sync)) {
        match self.ready() {
            Some(n) => n.in_halves(half),
            None => self.first.in_halves(half),
        }
    }
}
