//! Tapes on every backend against tree evaluation, and the interpreter's
//! batches and registers.

use std::sync::Arc;

use super::super::{Func1, SymbolKind, Tape};
use super::interpreter::{Ins, Program};
use super::testing::panic_message;
#[cfg(feature = "native")]
use super::testing::{alone, within_a_minute};
use super::*;
use crate::error::Error;

fn arena() -> (Arena, Vec<ExprId>) {
    let mut a = Arena::new();
    let leaves = vec![
        a.symbol(SymbolKind::State, "x"),
        a.symbol(SymbolKind::State, "y"),
        a.symbol(SymbolKind::Parameter, "k"),
        a.time(),
    ];
    a.register_external("f", 3, Arc::new(|v: &[f64]| v[0] * v[1] - v[2]))
        .expect("new");
    (a, leaves)
}

fn parse(a: &mut Arena, leaves: &[ExprId], src: &str) -> ExprId {
    let l = leaves.to_vec();
    a.parse(src, &mut |_, n| match n {
        "x" => Some(l[0]),
        "y" => Some(l[1]),
        "k" => Some(l[2]),
        "t" => Some(l[3]),
        _ => None,
    })
    .expect(src)
}

/// Both backends (the native one only when built).
const BACKENDS: &[Backend] = &[
    Backend::Interpreter,
    #[cfg(feature = "native")]
    Backend::Native,
];

// Without the native backend the interpreter is the only kind of code.
#[cfg_attr(not(feature = "native"), allow(irrefutable_let_patterns))]
fn interpreted(a: &Arena, roots: &[ExprId], inputs: &[ExprId]) -> (Tape, Program) {
    let tape = Tape::compile_with(a, roots, inputs, Backend::Interpreter).expect("bound");
    let Code::Interpreted(prog) = &tape.code else {
        panic!("asked for the interpreter");
    };
    let prog = (**prog).clone();
    (tape, prog)
}

/// Evaluates with and without a frame, which must give the same bits and
/// leave the frame's inputs as they were.
fn run(tape: &Tape, inputs: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; tape.n_outputs()];
    let mut work = tape.new_work();
    tape.eval(inputs, &mut out, &mut work);
    let mut frame = tape.new_frame();
    frame[..inputs.len()].copy_from_slice(inputs);
    let mut in_place = vec![0.0; tape.n_outputs()];
    tape.eval_frame(&mut frame, &mut in_place);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&out), bits(&in_place));
    assert_eq!(bits(&frame[..inputs.len()]), bits(inputs));
    out
}

#[cfg(feature = "native")]
#[test]
fn tiered_tapes_switch_to_native_code_without_changing_a_bit() {
    let (mut a, leaves) = arena();
    let srcs = [
        "x^5 * y^-7 - k^13 + t^-64",
        "sin(x) + cos(y) + tan(k) + sqrt(t) + exp(-x) + ln(y)",
        "atan2(y, x) * min(x, k) - max(y, t)",
        "f(x, y^2, sin(k)) / f(1, 2, 3)",
    ];
    let roots: Vec<ExprId> = srcs.iter().map(|s| parse(&mut a, &leaves, s)).collect();
    let point = [1.3, 0.7, 2.1, 0.25];
    let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
    // One small tape (the interpreter runs first) and one of LOOPED_FIRST
    // operations or more (looped code runs first).
    for (roots, first) in [
        (&roots[2..3], Backend::Interpreter),
        (&roots[..], Backend::Native),
    ] {
        let tree: Vec<u64> = roots
            .iter()
            .map(|&r| {
                let value = |id| leaves.iter().position(|&l| l == id).map(|k| point[k]);
                a.eval(r, &value).expect("bound").to_bits()
            })
            .collect();
        let tape = Tape::compile_with(&a, roots, &leaves, Backend::Tiered).expect("bound");
        let Code::Tiered(tiered) = &tape.code else {
            panic!("a tiered tape")
        };
        assert_eq!(tiered.first().backend(), first);
        assert_eq!(bits(run(&tape, &point)), tree);
        let deadline = std::time::Instant::now() + std::time::Duration::from_secs(60);
        while !tape.code.settled() {
            assert!(
                std::time::Instant::now() < deadline,
                "the code is generated"
            );
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        assert_eq!(tape.backend(), Backend::Native);
        assert_eq!(bits(run(&tape, &point)), tree);
        // A clone shares the generated code.
        assert!(tape.clone().code.settled());
    }
}

#[cfg(feature = "native")]
#[test]
fn a_tiered_tape_dropped_at_once_stops_generating_code_and_frees_it() {
    let path = concat!(
        module_path!(),
        "::a_tiered_tape_dropped_at_once_stops_generating_code_and_frees_it"
    );
    alone(path, || {
        within_a_minute(|| {
            let mut a = Arena::new();
            let g: ExternalEval = Arc::new(|v: &[f64]| v[0].sin());
            let g_id = a.register_external("g", 1, Arc::clone(&g)).expect("new");
            // Straight-line code of some 30 000 operations (looped code
            // first): it takes the generating thread long enough that the
            // tape is gone before the code is ready.
            let y = a.symbol(SymbolKind::Input, "y");
            let mut inputs = vec![y];
            let mut roots = Vec::new();
            for i in 0..10_000 {
                let x = a.symbol(SymbolKind::State, &format!("x{i}"));
                inputs.push(x);
                let xy = a.mul(x, y);
                let call = a.external(g_id, &[xy]).expect("one argument");
                roots.push(a.add(call, x));
            }
            let tape = Tape::compile_with(&a, &roots, &inputs, Backend::Tiered).expect("bound");
            assert!(matches!(tape.code, Code::Tiered(_)));
            drop(tape);
            // Once the generating thread has ended, `g` is held here and by
            // the arena alone, and no module is left.
            while Arc::strong_count(&g) > 2 || native::live_modules() > 0 {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        });
    });
}

#[test]
fn agrees_bitwise_with_tree_eval() {
    let (mut a, leaves) = arena();
    let srcs = [
        "x + y",
        "x - y",
        "-x - y + 3",
        "-x + y",
        "x * y * k * t",
        "-x * y / k",
        "x / y / k",
        "2 * x / 3",
        "1 / x",
        "3 / x",
        "1 / x^2 + 1 / y^3",
        "x^-3",
        "x^5 * y^-7 - k^13 + t^-64 + x^65 + y^-2 + k^3",
        "x^2 + y^2 + k^2 + t^2",
        "x^0.3 * y^x",
        "(x + y)^2 - (x - y)^2 * k",
        "sin(x) + cos(y) + tan(k) + sqrt(t) + exp(-x) + ln(y)",
        "abs(x - y) + sign(x - 1) + step(y - 1)",
        "atan2(y, x) * min(x, k) - max(y, t)",
        "atan2(2, x) + min(x, 1)",
        "f(x, y^2, sin(k)) / f(1, 2, 3)",
        "k * (x - y) - 0.5 * (y - t)",
        "x^y^k",
        "3",
        "x",
        "x + y",
        "1 / 0 + x",
    ];
    let roots: Vec<ExprId> = srcs.iter().map(|s| parse(&mut a, &leaves, s)).collect();
    for &backend in BACKENDS {
        let tape = Tape::compile_with(&a, &roots, &leaves, backend).expect("all bound");
        assert_eq!(tape.backend(), backend);
        assert_eq!((tape.n_inputs(), tape.n_outputs()), (4, srcs.len()));
        for point in [
            [1.3, 0.7, 2.1, 0.25],
            [-0.4, 1.9, 0.6, 3.5],
            [2.0, 2.0, 2.0, 2.0],
        ] {
            let out = run(&tape, &point);
            for (i, &r) in roots.iter().enumerate() {
                let tree = a.eval(r, &|id| {
                    leaves.iter().position(|&l| l == id).map(|k| point[k])
                });
                let tree = tree.expect("bound");
                assert!(
                    tree.to_bits() == out[i].to_bits() || (tree.is_nan() && out[i].is_nan()),
                    "{backend:?} {}: tape {} vs tree {tree}",
                    srcs[i],
                    out[i]
                );
            }
        }
    }
}

#[test]
fn shared_work_is_done_once() {
    let (mut a, leaves) = arena();
    // sin(x) appears in both roots: sin, add, mul.
    let r1 = parse(&mut a, &leaves, "sin(x) + y");
    let r2 = parse(&mut a, &leaves, "sin(x) * y");
    let tape = Tape::compile(&a, &[r1, r2], &leaves).expect("bound");
    assert_eq!(tape.instruction_count(), 3);
    // `x / k` is shared by `x / k` and the subtracted term of `y - x / k`: one
    // division and one subtraction, no negation.
    let r1 = parse(&mut a, &leaves, "x / k");
    let r2 = parse(&mut a, &leaves, "y - x / k");
    let tape = Tape::compile(&a, &[r1, r2], &leaves).expect("bound");
    assert_eq!(tape.instruction_count(), 2);
    assert_eq!(run(&tape, &[3.0, 1.0, 2.0, 0.0]), vec![1.5, -0.5]);
    // `-x + y` is one subtraction.
    let r = parse(&mut a, &leaves, "-x + y");
    let tape = Tape::compile(&a, &[r], &leaves).expect("bound");
    assert_eq!(tape.instruction_count(), 1);
    // Leaves, numbers and repeated roots need no instruction.
    let three = a.num(3.0);
    let tape = Tape::compile(&a, &[leaves[1], three, r1, r1], &leaves).expect("bound");
    assert_eq!(tape.instruction_count(), 1);
    assert_eq!(run(&tape, &[3.0, 7.0, 2.0, 0.0]), vec![7.0, 3.0, 1.5, 1.5]);
}

#[test]
fn registers_are_reused() {
    let (mut a, leaves) = arena();
    let mut e = leaves[0];
    for i in 0..1000 {
        e = a.call1(if i % 2 == 0 { Func1::Sin } else { Func1::Cos }, e);
        e = a.add(e, leaves[1]);
    }
    let (tape, _) = interpreted(&a, &[e], &leaves);
    assert_eq!(tape.instruction_count(), 2000);
    // 4 inputs, the output, and one temporary reused all the way.
    assert_eq!(tape.work_len(), 6);
    let point = [0.5, 0.1, 0.0, 0.0];
    let tree = a.eval(e, &|id| {
        leaves.iter().position(|&l| l == id).map(|k| point[k])
    });
    assert_eq!(
        run(&tape, &point)[0].to_bits(),
        tree.expect("bound").to_bits()
    );
}

/// A chain of `n` masses and springs with dampers: roots and inputs, with
/// parameters as inputs or numbers, states in blocks or interleaved.
fn chain(a: &mut Arena, n: usize, numeric: bool, interleave: bool) -> (Vec<ExprId>, Vec<ExprId>) {
    let sym = |a: &mut Arena, kind, s: &str, i| a.symbol(kind, &format!("{s}{i}"));
    let p: Vec<ExprId> = (0..n).map(|i| sym(a, SymbolKind::State, "p", i)).collect();
    let q: Vec<ExprId> = (0..n).map(|i| sym(a, SymbolKind::State, "q", i)).collect();
    let mut inputs: Vec<ExprId> = if interleave {
        (0..n).flat_map(|i| [p[i], q[i]]).collect()
    } else {
        p.iter().chain(&q).copied().collect()
    };
    let mut param = |a: &mut Arena, s: &str, base: f64| -> Vec<ExprId> {
        (0..n)
            .map(|i| {
                if numeric {
                    a.num(base + 0.01 * i as f64)
                } else {
                    let e = sym(a, SymbolKind::Parameter, s, i);
                    inputs.push(e);
                    e
                }
            })
            .collect()
    };
    let (m, k, b) = (param(a, "m", 1.0), param(a, "k", 2.0), param(a, "b", 0.1));
    let v: Vec<ExprId> = (0..n).map(|i| a.div(p[i], m[i])).collect();
    let f: Vec<ExprId> = (0..n).map(|i| a.mul(k[i], q[i])).collect();
    let mut dq = vec![v[0]];
    let mut dp = Vec::new();
    for i in 0..n {
        if i > 0 {
            dq.push(a.sub(v[i], v[i - 1]));
        }
        let mut e = f[i];
        if i + 1 < n {
            e = a.sub(e, f[i + 1]);
        }
        let bv = a.mul(b[i], v[i]);
        // A shared constant (stride 0) and an offset term.
        let half = a.num(0.5);
        let hq = a.mul(half, q[i]);
        e = a.sub(e, bv);
        dp.push(a.add(e, hq));
    }
    let roots = if interleave {
        (0..n).flat_map(|i| [dq[i], dp[i]]).collect()
    } else {
        dq.into_iter().chain(dp).collect()
    };
    (roots, inputs)
}

#[test]
fn vectorised_chains_agree_bitwise() {
    for numeric in [false, true] {
        for interleave in [false, true] {
            let mut a = Arena::new();
            let (roots, inputs) = chain(&mut a, 40, numeric, interleave);
            let (tape, prog) = interpreted(&a, &roots, &inputs);
            assert!(prog.runs.len() >= 4, "runs formed");
            let point: Vec<f64> = (0..inputs.len())
                .map(|i| 1.0 + (i as f64 * 0.37).sin())
                .collect();
            let out = run(&tape, &point);
            for (j, &r) in roots.iter().enumerate() {
                let value = |id| inputs.iter().position(|&l| l == id).map(|k| point[k]);
                let tree = a.eval(r, &value).expect("bound");
                assert_eq!(
                    out[j].to_bits(),
                    tree.to_bits(),
                    "output {j} ({numeric}, {interleave})"
                );
            }
        }
    }
}

#[test]
fn runs_reading_between_their_destinations() {
    // Outputs alternate `x_i · 3` and `x_i · 3 + y_i`: the second run writes
    // the odd output slots and reads the even ones, so it cannot be split
    // into slices and steps through registers instead.
    let mut a = Arena::new();
    let x: Vec<ExprId> = (0..20)
        .map(|i| a.symbol(SymbolKind::State, &format!("x{i}")))
        .collect();
    let y: Vec<ExprId> = (0..20)
        .map(|i| a.symbol(SymbolKind::Input, &format!("y{i}")))
        .collect();
    let three = a.num(3.0);
    let mut roots = Vec::new();
    for i in 0..20 {
        let t = a.mul(x[i], three);
        roots.push(t);
        roots.push(a.add(t, y[i]));
    }
    let inputs: Vec<ExprId> = x.iter().chain(&y).copied().collect();
    let (tape, prog) = interpreted(&a, &roots, &inputs);
    assert_eq!(prog.runs.len(), 2);
    let point: Vec<f64> = (0..40).map(|i| i as f64 * 0.25 - 3.0).collect();
    let out = run(&tape, &point);
    for i in 0..20 {
        assert_eq!(out[2 * i].to_bits(), (point[i] * 3.0).to_bits());
        let want = point[i] * 3.0 + point[20 + i];
        assert_eq!(out[2 * i + 1].to_bits(), want.to_bits());
    }
}

#[test]
fn long_tapes_agree_across_chunks() {
    // Far more operations than one generated function holds, with values
    // read thousands of operations after they are made.
    let (mut a, leaves) = arena();
    let mut partial = vec![leaves[0]];
    let mut e = leaves[1];
    for i in 0..6000 {
        let early = partial[i / 7];
        e = a.mul(e, leaves[2]);
        e = a.add(e, early);
        e = a.call1(Func1::Sin, e);
        partial.push(e);
    }
    let roots = [e, partial[3000], partial[10]];
    let point = [0.3, -0.8, 0.9, 0.0];
    let value = |id| leaves.iter().position(|&l| l == id).map(|k| point[k]);
    for &backend in BACKENDS {
        let tape = Tape::compile_with(&a, &roots, &leaves, backend).expect("bound");
        assert_eq!(tape.instruction_count(), 18000);
        let out = run(&tape, &point);
        for (j, &r) in roots.iter().enumerate() {
            let tree = a.eval(r, &value).expect("bound");
            assert_eq!(out[j].to_bits(), tree.to_bits(), "{backend:?} root {j}");
        }
    }
}

#[test]
fn a_panicking_external_panics_the_evaluation() {
    let mut a = Arena::new();
    let x = a.symbol(SymbolKind::State, "x");
    let f = a
        .register_external(
            "fragile",
            1,
            Arc::new(|v: &[f64]| {
                assert!(v[0] < 1.0, "fragile: argument too large");
                v[0]
            }),
        )
        .expect("new");
    let call = a.external(f, &[x]).expect("one argument");
    let root = a.add(call, x);
    for &backend in BACKENDS {
        let tape = Tape::compile_with(&a, &[root], &[x], backend).expect("bound");
        assert_eq!(run(&tape, &[0.25]), vec![0.5]);
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&tape, &[2.0])));
        let payload = caught.expect_err("the external panicked");
        assert_eq!(
            panic_message(&*payload),
            Some("fragile: argument too large"),
            "{backend:?}"
        );
        // The tape stays usable.
        assert_eq!(run(&tape, &[0.5]), vec![1.0]);
    }
}

#[test]
fn asking_for_native_code_reports_whether_it_is_there() {
    let (mut a, leaves) = arena();
    let e = parse(&mut a, &leaves, "x * y + k");
    let native = Tape::compile_with(&a, &[e], &leaves, Backend::Native);
    #[cfg(feature = "native")]
    assert_eq!(
        native.expect("this host is supported").backend(),
        Backend::Native
    );
    #[cfg(not(feature = "native"))]
    assert!(matches!(native, Err(Error::NativeUnavailable { .. })));
}

#[test]
fn unbound_leaf_is_an_error() {
    let (mut a, leaves) = arena();
    let e = parse(&mut a, &leaves, "x + t");
    let err = Tape::compile(&a, &[e], &leaves[..2]).expect_err("t is not an input");
    assert_eq!(err, Error::UnboundSymbol { name: "t".into() });
    let e = parse(&mut a, &leaves, "k * 2");
    let err = Tape::compile(&a, &[e], &leaves[..2]).expect_err("k is not an input");
    assert_eq!(err, Error::UnboundSymbol { name: "k".into() });
}

#[test]
fn tape_is_send_sync_clone_and_compact() {
    fn check<T: Send + Sync + Clone>() {}
    check::<Tape>();
    assert_eq!(std::mem::size_of::<Ins>(), 16);
}
