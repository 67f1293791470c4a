//! Dormand–Prince on a 1 000-state linear mass–spring chain (500 masses,
//! springs between neighbours and to ground, light damping) over 10 s,
//! against `differential-equations`' DOPRI5 at the same tolerances.

// The right-hand-side counts of both solvers are printed once to stderr:
// they are part of what this benchmark reports, next to the timings.
#![allow(clippy::print_stderr)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use differential_equations::prelude::{ExplicitRungeKutta, IVP, ODE};
use nalgebra::DVector;
use solver::{Method, Options, System, solve};

const MASSES: usize = 500;
const K_NEIGHBOUR: f64 = 1000.0;
const K_GROUND: f64 = 10.0;
const DAMPING: f64 = 0.1;
const T_END: f64 = 10.0;
const TOL: f64 = 1e-6;

/// State (q_0..q_499, v_0..v_499), unit masses, free ends.
struct Chain;

fn chain_rhs(x: &[f64], dx: &mut [f64]) {
    let (q, v) = x.split_at(MASSES);
    let (dq, dv) = dx.split_at_mut(MASSES);
    dq.copy_from_slice(v);
    for i in 0..MASSES {
        let left = if i > 0 { q[i - 1] - q[i] } else { 0.0 };
        let right = if i + 1 < MASSES { q[i + 1] - q[i] } else { 0.0 };
        dv[i] = K_NEIGHBOUR * (left + right) - K_GROUND * q[i] - DAMPING * v[i];
    }
}

impl System for Chain {
    fn dim(&self) -> usize {
        2 * MASSES
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        chain_rhs(x, dx);
    }
}

impl ODE<f64, DVector<f64>> for Chain {
    fn diff(&self, _t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
        chain_rhs(y.as_slice(), dy.as_mut_slice());
    }
}

/// The first mass displaced: a pulse that travels down the chain.
fn initial() -> Vec<f64> {
    let mut x = vec![0.0; 2 * MASSES];
    x[0] = 1.0;
    x
}

fn ours() -> solver::Solution {
    let opts = Options::new(Method::Dopri5).rtol(TOL).atol(TOL);
    solve(&Chain, 0.0, &initial(), T_END, opts).unwrap()
}

fn theirs() -> differential_equations::prelude::Solution<f64, DVector<f64>> {
    IVP::ode(&Chain, 0.0, T_END, DVector::from_vec(initial()))
        .method(ExplicitRungeKutta::dopri5().rtol(TOL).atol(TOL))
        .solve()
        .unwrap()
}

fn bench(c: &mut Criterion) {
    let (a, b) = (ours(), theirs());
    let diff =
        a.x.last()
            .unwrap()
            .iter()
            .zip(b.y.last().unwrap().iter())
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
    eprintln!(
        "chain: solver {} steps ({} rejected), {} rhs; differential-equations {} steps ({} rejected), {} rhs; max |difference| at t_end {diff:e}",
        a.stats.steps,
        a.stats.rejected,
        a.stats.rhs_evals,
        b.steps.accepted,
        b.steps.rejected,
        b.evals.function
    );
    let mut group = c.benchmark_group("dopri5_chain_1000");
    group.sample_size(10);
    group.bench_function("solver", |bch| bch.iter(|| black_box(ours())));
    group.bench_function("differential-equations", |bch| {
        bch.iter(|| black_box(theirs()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
