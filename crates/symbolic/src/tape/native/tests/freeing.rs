//! Compilations that fail, panic or are given up free the code they made, and
//! a tiered tape dropped before its code is ready stops generating it.

use std::sync::atomic::{AtomicUsize, Ordering};

use cranelift_codegen::ir::InstBuilder;
use cranelift_frontend::FunctionBuilder;
use cranelift_jit::JITModule;

use super::super::super::testing::alone;
use super::super::abi::{ChunkFn, Helpers};
use super::super::compile::compile_jobs;
use super::super::emit::begin;
use super::super::memory::live_modules;
use super::*;

/// Sixteen functions that return at once, of which `fail` (if any) fails
/// and `panic` (if any) panics: two parts on two processors, the second one
/// failing.
fn compile_sixteen(fail: Option<usize>, panic: Option<usize>) -> Result<usize, Unavailable> {
    let jobs: Vec<usize> = (0..16).collect();
    let emit = |b: &mut FunctionBuilder, m: &mut JITModule, h: &Helpers, &job: &usize| {
        assert!(Some(job) != panic, "job {job} panics");
        if Some(job) == fail {
            return Err(Unavailable(format!("job {job} fails")));
        }
        let (_, _) = begin::<4>(b, m, h);
        b.ins().return_(&[]);
        Ok(())
    };
    let (memory, functions) = compile_jobs::<usize, ChunkFn>(&jobs, &emit, 0)?;
    assert_eq!(live_modules(), memory.len());
    Ok(functions.len())
}

#[test]
fn failed_panicked_and_given_up_compilations_free_their_code() {
    let path = concat!(
        module_path!(),
        "::failed_panicked_and_given_up_compilations_free_their_code"
    );
    alone(path, || {
        assert_eq!(live_modules(), 0);
        assert_eq!(compile_sixteen(None, None).expect("compiles"), 16);
        assert_eq!(live_modules(), 0, "freed with the code");
        // The last function fails, or panics: the first part, the functions
        // the failing part had made, and all their modules are freed.
        assert!(compile_sixteen(Some(15), None).is_err());
        assert_eq!(live_modules(), 0, "freed after a failure");
        assert!(compile_sixteen(None, Some(15)).is_err());
        assert_eq!(live_modules(), 0, "freed after a panic");
        // Given up after two functions, as a tiered tape gives up its
        // straight-line code once it is dropped.
        let (a, roots, inputs) = two_levels();
        let lowered = lower(&a, &roots, &inputs).expect("bound");
        let blueprint = Blueprint::new(&lowered, inputs.len(), Some(false)).expect("planned");
        let asked = AtomicUsize::new(0);
        let wanted = || asked.fetch_add(1, Ordering::Relaxed) < 2;
        assert!(
            blueprint
                .generate(&lowered, Vec::new(), 0, &wanted)
                .is_err()
        );
        assert_eq!(live_modules(), 0, "freed when given up");
    });
}
