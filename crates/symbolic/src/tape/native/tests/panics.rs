//! Panics reach the caller of an evaluation from every place they can start:
//! either half of the helper pair, and an external function called from
//! straight-line code, from a loop, or from the helper thread. None aborts the
//! process or leaves a thread waiting, and the tape stays usable.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::ThreadId;

use super::super::super::testing::{panic_message, within_a_minute};
use super::*;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn eval(code: &Native, point: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; code.n_outputs()];
    let mut work = vec![0.0; code.work_len()];
    code.eval(point, &mut out, &mut work);
    out
}

#[test]
fn a_panic_in_either_half_reaches_the_caller() {
    within_a_minute(|| {
        let (a, roots, inputs) = two_levels();
        let lowered = lower(&a, &roots, &inputs).expect("bound");
        let code = compile_as(&lowered, inputs.len(), Vec::new(), Some(true)).expect("compiles");
        let point: Vec<f64> = (0..inputs.len()).map(|i| 1.0 + i as f64 * 0.01).collect();
        let before = eval(&code, &point);
        let paired = code.helper.is_some();
        for failing in [&[0][..], &[1], &[0, 1]] {
            let caught = catch_unwind(AssertUnwindSafe(|| {
                code.in_halves(&|h| assert!(!failing.contains(&h), "half {h} fails"));
            }));
            let payload = caught.expect_err("a half panicked");
            // Of two panics the caller's own half's is raised; without a
            // helper the halves run in turn, and the first one stops.
            let raised = if paired {
                failing[failing.len() - 1]
            } else {
                failing[0]
            };
            let message = format!("half {raised} fails");
            assert_eq!(panic_message(&*payload), Some(message.as_str()));
            // Both halves run again, and so do evaluations, which the
            // helper shares.
            let count = AtomicUsize::new(0);
            code.in_halves(&|_| {
                count.fetch_add(1, Ordering::Relaxed);
            });
            assert_eq!(count.into_inner(), 2);
            assert_eq!(bits(&eval(&code, &point)), bits(&before));
        }
    });
}

/// `n` trees `fragile(x_i) · 3 + x_i`, one family: enough rows for a loop
/// shared with a helper thread. `fragile` panics on arguments above 100,
/// recording the thread it panicked on in `panicked_on`.
fn fragile_family(
    n: usize,
    panicked_on: Arc<Mutex<Vec<ThreadId>>>,
) -> (Arena, Vec<ExprId>, Vec<ExprId>) {
    let mut a = Arena::new();
    let fragile = move |v: &[f64]| {
        if v[0] > 100.0 {
            panicked_on
                .lock()
                .expect("never poisoned")
                .push(std::thread::current().id());
            panic!("fragile: argument too large");
        }
        v[0].sin()
    };
    let f = a
        .register_external("fragile", 1, Arc::new(fragile))
        .expect("new");
    let (mut roots, mut inputs) = (Vec::new(), Vec::new());
    for i in 0..n {
        let x = a.symbol(SymbolKind::State, &format!("x{i}"));
        inputs.push(x);
        let call = a.external(f, &[x]).expect("one argument");
        let three = a.num(3.0);
        let scaled = a.mul(call, three);
        roots.push(a.add(scaled, x));
    }
    (a, roots, inputs)
}

#[test]
fn a_panicking_external_reaches_the_caller_from_every_thread_and_mode() {
    within_a_minute(|| {
        let n = 1_200;
        let panicked_on = Arc::new(Mutex::new(Vec::new()));
        let (a, roots, inputs) = fragile_family(n, Arc::clone(&panicked_on));
        let lowered = lower(&a, &roots, &inputs).expect("bound");
        let funcs: Vec<ExternalEval> = lowered
            .funcs
            .iter()
            .map(|&f| a.store.external(f).eval.clone())
            .collect();
        let calm: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let value = |id| inputs.iter().position(|&l| l == id).map(|k| calm[k]);
        let tree: Vec<f64> = roots
            .iter()
            .map(|&r| a.eval(r, &value).expect("bound"))
            .collect();
        let here = std::thread::current().id();
        for looped in [false, true] {
            let code = compile_as(&lowered, n, funcs.clone(), Some(looped)).expect("compiles");
            let shared = looped && code.helper.is_some();
            if looped && std::thread::available_parallelism().map_or(1, |n| n.get()) >= 2 {
                assert!(shared, "a helper thread shares the loop");
            }
            // The helper runs the first rows of a shared loop, the caller
            // the last ones.
            for rows in [&[0][..], &[n - 1], &[0, n - 1]] {
                let mut point = calm.clone();
                for &r in rows {
                    point[r] = 1e3;
                }
                panicked_on.lock().expect("never poisoned").clear();
                let caught = catch_unwind(AssertUnwindSafe(|| eval(&code, &point)));
                let payload = caught.expect_err("the external panicked");
                assert_eq!(
                    panic_message(&*payload),
                    Some("fragile: argument too large"),
                    "looped {looped}, rows {rows:?}"
                );
                let on = panicked_on.lock().expect("never poisoned").clone();
                // Once one call has panicked, the rest of its loop is
                // skipped; a helper that starts after the caller has given
                // up runs nothing.
                let most = if shared { rows.len() } else { 1 };
                assert!((1..=most).contains(&on.len()), "{} panics", on.len());
                if shared && rows == [0] {
                    assert!(on[0] != here, "the helper's row panicked on the helper");
                } else if rows == [n - 1] {
                    assert_eq!(on[0], here, "the caller's row panicked here");
                }
                assert_eq!(bits(&eval(&code, &calm)), bits(&tree), "usable after");
            }
        }
    });
}
