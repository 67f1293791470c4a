//! Native machine code for a tape, generated with Cranelift.
//!
//! The interpreter pays a dispatch and a memory round trip per operation; here
//! every IR value becomes an SSA value and Cranelift's register allocator keeps
//! it in a machine register. The IR is cut into chunks of at most
//! [`CHUNK`](straight::CHUNK) operations, each compiled to its own function, so
//! that compile time stays linear for models with hundreds of thousands of
//! operations; a value computed in one chunk and used in a later one passes
//! through a slot of the work buffer. Tapes of
//! [`LOOPS_MIN`](blueprint::LOOPS_MIN) operations and more run instead as loops
//! over families of alike trees ([`loops`]): straight-line code for them would
//! be megabytes long, and fetching it at every evaluation would cost more than
//! the arithmetic.
//!
//! The generated code performs exactly the interpreter's floating-point
//! operations in the same order (Cranelift does not reassociate or fuse), and
//! calls the same Rust functions for everything but `+ − × ÷`, negation,
//! `sqrt`, `abs`, `min`, `max`, `sign` and `step`, so both backends agree bit
//! for bit with tree evaluation.
//!
//! The files, one idea each: [`abi`] (what generated code and Rust agree on),
//! [`emit`] (one operation's machine code), [`straight`] (straight-line code
//! and its layout), [`loops`] (loops over families of trees), [`compile`]
//! (modules compiled on several threads), [`memory`] (ownership of the
//! executable memory), [`blueprint`] (the plan settled before any code is
//! generated), [`runtime`] (evaluation), [`helper`] (the second thread of large
//! looped tapes).

// The one place in bondkit that needs `unsafe`: calling generated code and the
// callbacks it makes. Each block states why it holds (`// SAFETY:`, which
// clippy::undocumented_unsafe_blocks enforces).
#![allow(unsafe_code)]

mod abi;
mod blueprint;
mod compile;
mod emit;
mod helper;
mod loops;
mod memory;
mod runtime;
mod straight;
#[cfg(test)]
mod tests;

pub(crate) use blueprint::Blueprint;
#[cfg(test)]
pub(crate) use memory::live_modules;
pub(crate) use runtime::Native;

/// Why native compilation did not happen; the caller falls back to the
/// interpreter.
#[derive(Debug)]
pub(crate) struct Unavailable(pub(crate) String);

impl<E: std::fmt::Display> From<E> for Unavailable {
    fn from(e: E) -> Self {
        Unavailable(e.to_string())
    }
}
