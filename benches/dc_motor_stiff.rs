//! The stiff solver on a derived bond graph: a DC motor whose electrical time
//! constant (La/Ra = 1 ms) is about 10⁴ times shorter than its mechanical one.
//! Rodas4 (with the compiled symbolic Jacobian) against `differential-equations`'
//! radau5 on the same compiled right-hand side and Jacobian, plus Dormand–Prince
//! for contrast. Steps and evaluations are printed once; criterion times the runs.

// The counts printed to stderr are part of what this benchmark reports.
#![allow(clippy::print_stderr)]

use std::hint::black_box;

use bondgraph::equations::Equations;
use bondgraph::model::BondGraph;
use bondgraph::simulation::ModelSystem;
use criterion::{Criterion, criterion_group, criterion_main};
use differential_equations::prelude::{IVP, ImplicitRungeKutta, Matrix, ODE};
use nalgebra::DMatrix;
use solver::{Method, Options, System, solve};

const T_END: f64 = 100.0;
const RTOL: f64 = 1e-6;
const ATOL: f64 = 1e-9;

fn motor() -> (Equations, ModelSystem) {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/models/dc-motor.ron"
    ))
    .unwrap();
    let mut model = BondGraph::from_ron(&text).unwrap();
    for (name, value) in [
        ("Ra", 1.0),
        ("La", 1e-3),
        ("K", 0.05),
        ("J", 0.1),
        ("bm", 0.005),
    ] {
        model.set_parameter(name, value).unwrap();
    }
    let mut eq = Equations::derive(&model).unwrap();
    let sys = ModelSystem::new(eq.compile().unwrap());
    (eq, sys)
}

/// The same compiled system seen through `differential-equations`' trait.
struct Theirs<'a>(&'a ModelSystem);

impl ODE<f64, [f64; 2]> for Theirs<'_> {
    fn diff(&self, t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        self.0.rhs(t, y, dy);
    }
    fn jacobian(&self, t: f64, y: &[f64; 2], j: &mut Matrix<f64>) {
        let mut d = DMatrix::zeros(2, 2);
        self.0.jacobian(t, y, &mut d);
        for r in 0..2 {
            for c in 0..2 {
                j[(r, c)] = d[(r, c)];
            }
        }
    }
}

fn ours(sys: &ModelSystem, method: Method) -> solver::Solution {
    solve(
        sys,
        0.0,
        &[0.0, 0.0],
        T_END,
        Options::new(method).rtol(RTOL).atol(ATOL),
    )
    .unwrap()
}

fn theirs(sys: &ModelSystem) -> differential_equations::prelude::Solution<f64, [f64; 2]> {
    IVP::ode(&Theirs(sys), 0.0, T_END, [0.0, 0.0])
        .method(ImplicitRungeKutta::radau5().rtol(RTOL).atol(ATOL))
        .solve()
        .unwrap()
}

fn bench(c: &mut Criterion) {
    let (mut eq, sys) = motor();
    let a = eq.linear_model().unwrap().expect("the motor is linear").a;
    let eig: Vec<f64> = a.complex_eigenvalues().iter().map(|l| l.re.abs()).collect();
    let ratio =
        eig.iter().cloned().fold(0.0, f64::max) / eig.iter().cloned().fold(f64::INFINITY, f64::min);
    eprintln!("dc motor: eigenvalue magnitudes {eig:?}, stiffness ratio {ratio:.3e}");
    for (name, sol) in [
        ("rodas4", ours(&sys, Method::Rodas4)),
        ("dopri5", ours(&sys, Method::Dopri5)),
    ] {
        let s = sol.stats;
        eprintln!(
            "dc motor: {name} {} steps ({} rejected), {} rhs, {} Jacobians, {} LU, x(T) = {:?}",
            s.steps,
            s.rejected,
            s.rhs_evals,
            s.jacobian_evals,
            s.lu_decompositions,
            sol.x.last().unwrap()
        );
    }
    let r = theirs(&sys);
    eprintln!(
        "dc motor: radau5 {} steps ({} rejected), {} rhs, {} Jacobians, {} LU, x(T) = {:?}",
        r.steps.accepted,
        r.steps.rejected,
        r.evals.function,
        r.evals.jacobian,
        r.evals.decompositions,
        r.y.last().unwrap()
    );
    let mut group = c.benchmark_group("dc_motor_stiff");
    group.sample_size(20);
    group.bench_function("solver_rodas4", |b| {
        b.iter(|| black_box(ours(&sys, Method::Rodas4)))
    });
    group.bench_function("differential-equations_radau5", |b| {
        b.iter(|| black_box(theirs(&sys)))
    });
    group.bench_function("solver_dopri5", |b| {
        b.iter(|| black_box(ours(&sys, Method::Dopri5)))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
