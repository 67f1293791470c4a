//! Large systems hand the explicit methods' vector work to
//! `System::in_halves`: the results must be the same bits whether the halves
//! run on two threads, in turn, or partly not at all (the integrator runs what
//! a system leaves undone), and must match the exact solution.

use std::sync::atomic::{AtomicUsize, Ordering};

use solver::{Method, Options, System, solve_at};

/// How a test system runs the halves it is handed.
#[derive(Clone, Copy, PartialEq)]
enum Halves {
    InTurn,
    TwoThreads,
    /// Runs only `half(0)`.
    FirstOnly,
}

/// `x_i' = −λ_i x_i` with rates between 0.1 and 2, just large enough for
/// the split.
struct Decays {
    rates: Vec<f64>,
    halves: Halves,
    calls: AtomicUsize,
}

impl Decays {
    fn new(n: usize, halves: Halves) -> Self {
        let rates = (0..n).map(|i| 0.1 + 1.9 * (i % 97) as f64 / 97.0).collect();
        Self {
            rates,
            halves,
            calls: AtomicUsize::new(0),
        }
    }
}

impl System for Decays {
    fn dim(&self) -> usize {
        self.rates.len()
    }

    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        for ((d, x), k) in dx.iter_mut().zip(x).zip(&self.rates) {
            *d = -k * x;
        }
    }

    fn in_halves(&self, half: &(dyn Fn(usize) + Sync)) {
        self.calls.fetch_add(1, Ordering::Relaxed);
        match self.halves {
            Halves::InTurn => {
                half(0);
                half(1);
            }
            Halves::TwoThreads => std::thread::scope(|s| {
                s.spawn(|| half(0));
                half(1);
            }),
            Halves::FirstOnly => half(0),
        }
    }
}

#[test]
fn split_vector_work_gives_the_same_bits_and_the_exact_solution() {
    let n = 33_000;
    let x0: Vec<f64> = (0..n).map(|i| 1.0 + (i % 13) as f64).collect();
    let times = [0.25, 0.5];
    for method in [Method::Dopri5, Method::Rk4] {
        let opts = || match method {
            Method::Rk4 => Options::new(method).fixed_step(0.05),
            _ => Options::new(method).rtol(1e-7).atol(1e-9),
        };
        let runs: Vec<_> = [Halves::InTurn, Halves::TwoThreads, Halves::FirstOnly]
            .into_iter()
            .map(|halves| {
                let sys = Decays::new(n, halves);
                let sol = solve_at(&sys, 0.0, &x0, &times, opts()).unwrap();
                assert!(sys.calls.load(Ordering::Relaxed) > 0, "the split is used");
                (sys, sol)
            })
            .collect();
        let (sys, first) = &runs[0];
        for (_, other) in &runs[1..] {
            assert_eq!(first.stats.steps, other.stats.steps);
            for (a, b) in first.x.iter().zip(&other.x) {
                assert!(a.iter().zip(b).all(|(a, b)| a.to_bits() == b.to_bits()));
            }
        }
        for (t, x) in first.t.iter().zip(&first.x) {
            for ((x, x0), k) in x.iter().zip(&x0).zip(&sys.rates) {
                let exact = x0 * (-k * t).exp();
                assert!((x - exact).abs() <= 1e-6 * x0, "{method:?} at t = {t}");
            }
        }
    }
}

#[test]
fn small_systems_are_not_split() {
    let sys = Decays::new(1000, Halves::TwoThreads);
    let x0 = vec![1.0; 1000];
    solve_at(&sys, 0.0, &x0, &[1.0], Options::new(Method::Dopri5)).unwrap();
    assert_eq!(sys.calls.load(Ordering::Relaxed), 0);
}
