//! The executable memory of generated code, owned by the tape that runs it.

use cranelift_jit::JITModule;

/// The finalised code; owns the executable memory.
pub(super) struct CodeMemory(pub(super) Option<JITModule>);

// SAFETY: after `finalize_definitions` the module is never used again except to
// free its memory on drop, and the code it holds is immutable and re-entrant, so
// sharing or moving it between threads cannot race.
unsafe impl Send for CodeMemory {}
unsafe impl Sync for CodeMemory {}

impl Drop for CodeMemory {
    fn drop(&mut self) {
        if let Some(module) = self.0.take() {
            // SAFETY: the chunk pointers live in the same `Native` as this memory
            // and are dropped with it; no evaluation can be running, since one
            // borrows the `Native`.
            unsafe { module.free_memory() };
        }
    }
}
