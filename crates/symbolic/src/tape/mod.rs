//! Compilation of expressions to a flat register program: `lower` turns arena
//! nodes into a hash-consed IR, `order` plans the execution order, `alloc`
//! allocates registers and selects instructions, and `interpreter` (with the
//! loops in `kernel`) runs the result. `native` generates machine code for the
//! same IR instead, and `tiered` runs one until the other is ready; this module
//! holds the choice between them.

mod alloc;
mod interpreter;
mod kernel;
pub(crate) mod lower;
#[cfg(feature = "native")]
mod native;
mod order;
#[cfg(test)]
mod testing;
#[cfg(test)]
mod tests;
#[cfg(feature = "native")]
mod tiered;

#[cfg(feature = "native")]
use std::sync::Arc;

use super::{Arena, Backend, ExprId, ExternalEval};
use crate::error::{Error, Result};
use interpreter::Program;

/// Panics unless the buffers passed to an evaluation (inputs, outputs, work)
/// have the lengths the tape was compiled for: a caller bug, and for native
/// code what keeps its memory accesses in bounds.
fn check_lengths(got: [usize; 3], want: [usize; 3]) {
    let what = ["inputs", "outputs", "work buffer entries"];
    for ((g, w), what) in got.into_iter().zip(want).zip(what) {
        assert_eq!(g, w, "Tape::eval: wrong number of {what}");
    }
}

/// Operations from which a tiered tape runs looped native code, rather than
/// the interpreter, until its straight-line code is ready (tests take the
/// looped path with small tapes).
#[cfg(feature = "native")]
const LOOPED_FIRST: usize = if cfg!(test) { 16 } else { 20_000 };

/// A compiled tape on one of the backends.
#[derive(Clone)]
pub(crate) enum Code {
    Interpreted(Box<Program>),
    #[cfg(feature = "native")]
    Native(Arc<native::Native>),
    #[cfg(feature = "native")]
    Tiered(Box<tiered::Tiered>),
}

impl Code {
    pub(crate) fn compile(
        arena: &Arena,
        roots: &[ExprId],
        inputs: &[ExprId],
        backend: Backend,
    ) -> Result<Code> {
        let lowered = lower::lower(arena, roots, inputs)?;
        let funcs: Vec<ExternalEval> = lowered
            .funcs
            .iter()
            .map(|&f| arena.store.external(f).eval.clone())
            .collect();
        #[cfg(feature = "native")]
        if backend != Backend::Interpreter {
            let n_inputs = inputs.len();
            let code = match native::Blueprint::new(&lowered, n_inputs, None) {
                // Looped code is for large tapes, whose evaluations would cost
                // more on the interpreter than waiting for the code does.
                Ok(plan) if backend == Backend::Tiered && !plan.is_looped() => {
                    let first = Code::first_tier(&lowered, n_inputs, &funcs, plan.operations());
                    let tiered = tiered::Tiered::start(first, lowered, plan, funcs);
                    return Ok(Code::Tiered(Box::new(tiered)));
                }
                Ok(plan) => plan.generate(&lowered, funcs.clone(), 0, &|| true),
                Err(e) => Err(e),
            };
            match code.map(|code| Code::Native(Arc::new(code))) {
                Ok(code) => return Ok(code),
                Err(native::Unavailable(reason)) if backend == Backend::Native => {
                    return Err(Error::NativeUnavailable { reason });
                }
                // Auto, Tiered: the interpreter computes the same values.
                Err(_) => {}
            }
        }
        #[cfg(not(feature = "native"))]
        if backend == Backend::Native {
            return Err(Error::NativeUnavailable {
                reason: "symbolic was built without its `native` feature".into(),
            });
        }
        Ok(Code::Interpreted(Box::new(alloc::allocate(
            &lowered,
            inputs.len(),
            funcs,
        ))))
    }

    /// What a tiered tape runs until its straight-line code is ready: looped
    /// code from [`LOOPED_FIRST`] operations (when it can be generated), the
    /// interpreter below.
    #[cfg(feature = "native")]
    fn first_tier(
        lowered: &lower::Lowered,
        n_inputs: usize,
        funcs: &[ExternalEval],
        operations: usize,
    ) -> Code {
        let looped = (operations >= LOOPED_FIRST)
            .then(|| {
                native::Blueprint::new(lowered, n_inputs, Some(true))
                    .and_then(|plan| plan.generate(lowered, funcs.to_vec(), 0, &|| true))
                    .ok()
            })
            .flatten();
        match looped {
            Some(code) => Code::Native(Arc::new(code)),
            None => Code::Interpreted(Box::new(alloc::allocate(lowered, n_inputs, funcs.to_vec()))),
        }
    }

    /// False while a tiered tape waits for its straight-line code.
    #[cfg(all(test, feature = "native"))]
    fn settled(&self) -> bool {
        match self {
            Code::Tiered(t) => t.ready().is_some(),
            _ => true,
        }
    }

    pub(crate) fn backend(&self) -> Backend {
        match self {
            Code::Interpreted(_) => Backend::Interpreter,
            #[cfg(feature = "native")]
            Code::Native(_) => Backend::Native,
            #[cfg(feature = "native")]
            Code::Tiered(t) => match t.ready() {
                Some(_) => Backend::Native,
                None => t.first().backend(),
            },
        }
    }

    pub(crate) fn n_inputs(&self) -> usize {
        match self {
            Code::Interpreted(p) => p.n_inputs,
            #[cfg(feature = "native")]
            Code::Native(n) => n.n_inputs(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.first().n_inputs(),
        }
    }

    pub(crate) fn n_outputs(&self) -> usize {
        match self {
            Code::Interpreted(p) => p.n_outputs,
            #[cfg(feature = "native")]
            Code::Native(n) => n.n_outputs(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.first().n_outputs(),
        }
    }

    pub(crate) fn work_len(&self) -> usize {
        match self {
            Code::Interpreted(p) => p.work_len,
            #[cfg(feature = "native")]
            Code::Native(n) => n.work_len(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.work_len(),
        }
    }

    pub(crate) fn instruction_count(&self) -> usize {
        match self {
            Code::Interpreted(p) => p.instruction_count(),
            #[cfg(feature = "native")]
            Code::Native(n) => n.operations(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.first().instruction_count(),
        }
    }

    pub(crate) fn eval(&self, inputs: &[f64], outputs: &mut [f64], work: &mut [f64]) {
        match self {
            Code::Interpreted(p) => p.eval(inputs, outputs, work),
            #[cfg(feature = "native")]
            Code::Native(n) => n.eval(inputs, outputs, work),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.eval(inputs, outputs, work),
        }
    }

    pub(crate) fn in_halves(&self, half: &(dyn Fn(usize) + Sync)) {
        match self {
            Code::Interpreted(_) => {
                half(0);
                half(1);
            }
            #[cfg(feature = "native")]
            Code::Native(n) => n.in_halves(half),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.in_halves(half),
        }
    }

    pub(crate) fn frame_len(&self) -> usize {
        match self {
            // The interpreter keeps the inputs in the first registers.
            Code::Interpreted(p) => p.work_len,
            #[cfg(feature = "native")]
            Code::Native(n) => n.frame_len(),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.frame_len(),
        }
    }

    pub(crate) fn eval_frame(&self, frame: &mut [f64], outputs: &mut [f64]) {
        match self {
            Code::Interpreted(p) => p.eval_frame(frame, outputs),
            #[cfg(feature = "native")]
            Code::Native(n) => n.eval_frame(frame, outputs),
            #[cfg(feature = "native")]
            Code::Tiered(t) => t.eval_frame(frame, outputs),
        }
    }
}
