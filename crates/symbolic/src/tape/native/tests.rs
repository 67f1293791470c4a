//! Native code against tree evaluation, in both modes; panics and the
//! freeing of code in modules of their own.

mod freeing;
mod panics;

use std::sync::Arc;

use super::super::super::{Arena, ExprId, ExternalEval, Func1, SymbolKind};
use super::super::lower::{Lowered, lower};
use super::runtime::Mode;
use super::*;

/// Straight-line or looped code as `looped` says, or by size when it
/// says nothing.
fn compile_as(
    lowered: &Lowered,
    n_inputs: usize,
    funcs: Vec<ExternalEval>,
    looped: Option<bool>,
) -> Result<Native, Unavailable> {
    Blueprint::new(lowered, n_inputs, looped)?.generate(lowered, funcs, 0, &|| true)
}

/// Compiles `roots` both ways and checks every output, bit for bit, against
/// tree evaluation at `point`.
/// Returns the number of loops the looped code has.
fn check_both_modes(a: &Arena, roots: &[ExprId], inputs: &[ExprId], point: &[f64]) -> usize {
    let mut loops = 0;
    let lowered = lower(a, roots, inputs).expect("bound");
    let funcs: Vec<ExternalEval> = lowered
        .funcs
        .iter()
        .map(|&f| a.store.external(f).eval.clone())
        .collect();
    for looped in [false, true] {
        let code =
            compile_as(&lowered, inputs.len(), funcs.clone(), Some(looped)).expect("compiles");
        assert_eq!(matches!(code.mode, Mode::Looped { .. }), looped);
        if let Mode::Looped { plan, .. } = &code.mode {
            let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
            if roots.len() >= 4000 && cpus >= 2 {
                assert!(code.helper.is_some(), "a helper thread");
            }
            loops = plan
                .jobs
                .iter()
                .filter(|j| matches!(j, loops::Job::Family { .. }))
                .count();
        }
        let mut out = vec![0.0; roots.len()];
        let mut work = vec![0.0; code.work_len()];
        // Twice: the second evaluation finds the helper waiting.
        code.eval(point, &mut out, &mut work);
        code.eval(point, &mut out, &mut work);
        // The same bits with the inputs in place, which stay untouched.
        let mut frame = vec![f64::NAN; code.frame_len()];
        frame[..point.len()].copy_from_slice(point);
        let mut in_place = vec![0.0; roots.len()];
        code.eval_frame(&mut frame, &mut in_place);
        assert!(
            out.iter()
                .zip(&in_place)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        assert!(
            frame
                .iter()
                .zip(point)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        for (j, &r) in roots.iter().enumerate() {
            let value = |id| inputs.iter().position(|&l| l == id).map(|k| point[k]);
            let tree = a.eval(r, &value).expect("bound");
            assert!(
                out[j].to_bits() == tree.to_bits() || (out[j].is_nan() && tree.is_nan()),
                "looped {looped}, root {j}: {} vs {tree}",
                out[j]
            );
        }
    }
    loops
}

#[test]
fn families_of_alike_trees_agree_with_tree_eval() {
    // Many copies of one law (a family), a few odd ones out (singles),
    // leaves used twice in a tree, shared values, constant and input roots.
    let mut a = Arena::new();
    let n = 40;
    let x: Vec<ExprId> = (0..n)
        .map(|i| a.symbol(SymbolKind::State, &format!("x{i}")))
        .collect();
    let y: Vec<ExprId> = (0..n)
        .map(|i| a.symbol(SymbolKind::State, &format!("y{i}")))
        .collect();
    let f = a
        .register_external("f", 2, Arc::new(|v: &[f64]| v[0] * 2.0 - v[1]))
        .expect("new");
    let mut roots = Vec::new();
    for (i, &xi) in x.iter().enumerate() {
        let j = (i + 1) % n;
        let src = format!(
            "sqrt((x{i} - x{j})^2 + (y{i} - y{j})^2) * 3 + x{i} / (1 + y{i}^2) - 0.5 * x{i}"
        );
        let e = a
            .parse(&src, &mut |a, name| Some(a.symbol(SymbolKind::State, name)))
            .expect("parses");
        roots.push(e);
        if i % 7 == 0 {
            let g = a.external(f, &[e, xi]).expect("two arguments");
            roots.push(a.call1(Func1::Sin, g));
        }
    }
    let shared = a.add(roots[0], roots[1]);
    let twice = a.mul(shared, shared);
    roots.extend([twice, x[3], a.num(2.5), roots[2]]);
    let inputs: Vec<ExprId> = x.iter().chain(&y).copied().collect();
    let point: Vec<f64> = (0..2 * n).map(|i| (i as f64 * 0.7).sin() * 3.0).collect();
    assert!(check_both_modes(&a, &roots, &inputs, &point) >= 1);
}

/// Two levels of large families, the second reading the first: enough
/// rows to share with a second thread where there is a second processor.
fn two_levels() -> (Arena, Vec<ExprId>, Vec<ExprId>) {
    let mut a = Arena::new();
    let n = 2_000;
    let (mut roots, mut inputs) = (Vec::new(), Vec::new());
    for i in 0..n {
        let x = a.symbol(SymbolKind::State, &format!("x{i}"));
        let y = a.symbol(SymbolKind::State, &format!("y{i}"));
        inputs.extend([x, y]);
        let xx = a.mul(x, x);
        let sum = a.add(xx, y);
        let r = a.call1(Func1::Sqrt, sum);
        let three = a.num(3.0);
        let r3 = a.mul(r, three);
        let q = a.div(r3, y);
        roots.extend([r, a.add(q, r)]);
    }
    (a, roots, inputs)
}

#[test]
fn families_on_two_levels_agree_with_tree_eval() {
    let (a, roots, inputs) = two_levels();
    let point: Vec<f64> = (0..inputs.len())
        .map(|i| 1.0 + (i as f64 * 0.37).sin())
        .collect();
    assert!(check_both_modes(&a, &roots, &inputs, &point) >= 2);
}

#[test]
fn halves_run_on_the_helper_and_here() {
    let (a, roots, inputs) = two_levels();
    let lowered = lower(&a, &roots, &inputs).expect("bound");
    for looped in [false, true] {
        let code = compile_as(&lowered, inputs.len(), Vec::new(), Some(looped)).expect("compiles");
        let here = std::thread::current().id();
        let ran = std::sync::Mutex::new(Vec::new());
        let record = |h: usize| {
            ran.lock()
                .expect("no panic")
                .push((h, std::thread::current().id()))
        };
        code.in_halves(&record);
        let mut ran = ran.into_inner().expect("no panic");
        ran.sort_by_key(|&(h, _)| h);
        assert_eq!(ran.iter().map(|&(h, _)| h).collect::<Vec<_>>(), [0, 1]);
        assert_eq!(ran[1].1, here, "the second half runs on the caller");
        assert_eq!(ran[0].1 != here, code.helper.is_some(), "looped {looped}");
    }
}

#[test]
fn deep_trees_and_long_tapes_agree_in_both_modes() {
    let mut a = Arena::new();
    let x = a.symbol(SymbolKind::State, "x");
    let y = a.symbol(SymbolKind::State, "y");
    let mut e = x;
    let mut partial = vec![x];
    for i in 0..5000 {
        e = a.call1(if i % 2 == 0 { Func1::Sin } else { Func1::Cos }, e);
        e = a.add(e, y);
        partial.push(e);
    }
    let early = a.mul(partial[100], partial[4000]);
    check_both_modes(&a, &[e, early], &[x, y], &[0.4, 0.2]);
}
