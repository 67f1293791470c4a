//! The executable memory of generated code, owned from the moment its module
//! is made, so that it is freed whichever way the compilation ends: with the
//! tape that runs the code, or at once when the compilation fails, panics or is
//! given up.

#[cfg(test)]
use std::sync::atomic::{AtomicUsize, Ordering};

use cranelift_jit::JITModule;

/// A JIT module and the memory of the code in it, freed on drop.
pub(super) struct CodeMemory(Option<JITModule>);

// SAFETY: the module is used by one thread at a time: built and finalised on
// the thread that compiles it, then only kept until it is freed (on whichever
// thread drops it). The code itself is immutable and re-entrant.
unsafe impl Send for CodeMemory {}
// SAFETY: nothing reaches the module through a shared reference, so sharing
// one lets no two threads touch it at once.
unsafe impl Sync for CodeMemory {}

/// Modules alive in this process: whether compilations free what they made
/// (tests only).
#[cfg(test)]
static LIVE: AtomicUsize = AtomicUsize::new(0);

/// The number of JIT modules alive in this process.
#[cfg(test)]
pub(crate) fn live_modules() -> usize {
    LIVE.load(Ordering::SeqCst)
}

impl CodeMemory {
    pub(super) fn new(module: JITModule) -> CodeMemory {
        #[cfg(test)]
        LIVE.fetch_add(1, Ordering::SeqCst);
        CodeMemory(Some(module))
    }

    /// The module, while its code is being generated.
    pub(super) fn module(&mut self) -> &mut JITModule {
        self.0.as_mut().expect("taken only when dropped")
    }
}

impl Drop for CodeMemory {
    fn drop(&mut self) {
        if let Some(module) = self.0.take() {
            // SAFETY: the function pointers into this memory live beside it
            // (in the same `Native`, or in the compilation that made them) and
            // are dropped with it; no evaluation can be running, since one
            // borrows the `Native`.
            unsafe { module.free_memory() };
        }
        #[cfg(test)]
        LIVE.fetch_sub(1, Ordering::SeqCst);
    }
}
