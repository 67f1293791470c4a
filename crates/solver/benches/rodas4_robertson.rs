//! Rodas4 on Robertson's kinetics to t = 1e5, against
//! `differential-equations`' Radau5 at the same tolerance, both with
//! analytic Jacobians.

// Step and evaluation counts of both solvers are printed once to stderr:
// they are part of what this benchmark reports, next to the timings.
#![allow(clippy::print_stderr)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use differential_equations::prelude::{IVP, ImplicitRungeKutta, Matrix, ODE};
use nalgebra::DMatrix;
use solver::{Method, Options, System, solve};

const T_END: f64 = 1e5;
const RTOL: f64 = 1e-6;
const ATOL: f64 = 1e-10;

struct Robertson;

fn rates(y: &[f64], dy: &mut [f64]) {
    let r1 = 0.04 * y[0];
    let r2 = 3e7 * y[1] * y[1];
    let r3 = 1e4 * y[1] * y[2];
    dy[0] = -r1 + r3;
    dy[1] = r1 - r2 - r3;
    dy[2] = r2;
}

/// The Jacobian entries, row-major.
fn jac(y: &[f64]) -> [[f64; 3]; 3] {
    [
        [-0.04, 1e4 * y[2], 1e4 * y[1]],
        [0.04, -6e7 * y[1] - 1e4 * y[2], -1e4 * y[1]],
        [0.0, 6e7 * y[1], 0.0],
    ]
}

impl System for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        rates(y, dy);
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) -> bool {
        for (r, row) in jac(y).iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                j[(r, c)] = *v;
            }
        }
        true
    }
}

impl ODE<f64, [f64; 3]> for Robertson {
    fn diff(&self, _t: f64, y: &[f64; 3], dy: &mut [f64; 3]) {
        rates(y, dy);
    }
    fn jacobian(&self, _t: f64, y: &[f64; 3], j: &mut Matrix<f64>) {
        for (r, row) in jac(y).iter().enumerate() {
            for (c, v) in row.iter().enumerate() {
                j[(r, c)] = *v;
            }
        }
    }
}

fn ours() -> solver::Solution {
    let opts = Options::new(Method::Rodas4).rtol(RTOL).atol(ATOL);
    solve(&Robertson, 0.0, &[1.0, 0.0, 0.0], T_END, opts).unwrap()
}

fn theirs() -> differential_equations::prelude::Solution<f64, [f64; 3]> {
    IVP::ode(&Robertson, 0.0, T_END, [1.0, 0.0, 0.0])
        .method(ImplicitRungeKutta::radau5().rtol(RTOL).atol(ATOL))
        .solve()
        .unwrap()
}

fn bench(c: &mut Criterion) {
    let (a, b) = (ours(), theirs());
    let (ya, yb) = (a.x.last().unwrap(), b.y.last().unwrap());
    eprintln!(
        "robertson: solver {} steps ({} rejected), {} rhs, {} Jacobians, {} LU, y(1e5) = {ya:?}",
        a.stats.steps,
        a.stats.rejected,
        a.stats.rhs_evals,
        a.stats.jacobian_evals,
        a.stats.lu_decompositions
    );
    eprintln!(
        "robertson: radau5 {} steps ({} rejected), {} rhs, {} Jacobians, {} LU, y(1e5) = {yb:?}",
        b.steps.accepted,
        b.steps.rejected,
        b.evals.function,
        b.evals.jacobian,
        b.evals.decompositions
    );
    let mut group = c.benchmark_group("robertson_1e5");
    group.sample_size(20);
    group.bench_function("solver_rodas4", |bch| bch.iter(|| black_box(ours())));
    group.bench_function("differential-equations_radau5", |bch| {
        bch.iter(|| black_box(theirs()))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
