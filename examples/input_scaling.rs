//! How the cost of large inputs grows: a sum of N terms parsed as one law, and a
//! 0-junction of degree D assigned causality and derived. Each size is doubled,
//! and the last column is the time ratio to the size before: about 2 for linear
//! growth, about 4 for quadratic. Best of three runs per size (shared machines
//! are noisy).
//!
//!     cargo run --release --example input_scaling

#![allow(clippy::print_stdout)] // an example that reports its measurements

use std::time::{Duration, Instant};

use bondgraph::causality::Causality;
use bondgraph::prelude::*;
use bondgraph::symbolic::{Arena, SymbolKind};

/// The best of three timings of `run`.
fn best_of_three(mut run: impl FnMut()) -> Duration {
    (0..3)
        .map(|_| {
            let start = Instant::now();
            run();
            start.elapsed()
        })
        .min()
        .expect("three runs")
}

/// `x0 - x1 + x2 - …` with `n` terms, parsed.
fn parse_sum(n: usize) {
    let text: String = (0..n)
        .map(|i| format!("{}x{i}", if i % 2 == 0 { "+" } else { "-" }))
        .collect();
    let mut arena = Arena::new();
    let e = arena
        .parse(&text, &mut |a, name| {
            Some(a.symbol(SymbolKind::State, name))
        })
        .expect("a valid sum");
    assert!(arena.free_symbols(e).len() == n);
}

/// An effort source on a 0-junction with `degree - 1` resistors.
fn hub(degree: usize) -> BondGraph {
    let mut g = BondGraph::new("hub");
    g.add("source", ElementKind::se("1")).unwrap();
    g.add("hub", ElementKind::Zero).unwrap();
    g.bond("source", "hub").unwrap();
    for i in 1..degree {
        let name = format!("r{i}");
        g.add(&name, ElementKind::resistance("1")).unwrap();
        g.bond("hub", &name).unwrap();
    }
    g
}

fn report(what: &str, sizes: &[usize], mut run: impl FnMut(usize)) {
    println!("{what}");
    println!("{:>8} {:>12} {:>8}", "size", "time (ms)", "ratio");
    let mut last: Option<Duration> = None;
    for &n in sizes {
        let t = best_of_three(|| run(n));
        let ratio = last.map_or(String::from("-"), |l| {
            format!("{:.2}", t.as_secs_f64() / l.as_secs_f64())
        });
        println!("{n:>8} {:>12.1} {ratio:>8}", t.as_secs_f64() * 1e3);
        last = Some(t);
    }
    println!();
}

fn main() {
    report(
        "parse a sum of N terms",
        &[10_000, 20_000, 40_000, 80_000],
        parse_sum,
    );
    let degrees = [10_000, 20_000, 40_000, 80_000];
    report("causality of a 0-junction of degree D", &degrees, |d| {
        let g = hub(d);
        assert!(Causality::assign(&g).is_well_posed());
    });
    report("derivation of a 0-junction of degree D", &degrees, |d| {
        let g = hub(d);
        Equations::derive(&g).expect("well-posed");
    });
}
