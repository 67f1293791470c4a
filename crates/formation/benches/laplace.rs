//! The harmonic-potential benchmark: exactly the problem of the Python baseline
//! `benches/python/laplace_problem.py` (n × n nodes on the unit square, u = 1 on
//! the border, the rectangle [0.30, 0.40] × [0.15, 0.70] and the disc of radius 0.10 at
//! (0.65, 0.60); u = 0 on the disc of radius 0.02 at (0.85, 0.20) and its nearest node;
//! initial guess u = 1; stop when the largest scaled residual over the free nodes is
//! below 1e-6), solved by Gauss–Seidel, SOR and multigrid.
//!
//! `cargo bench -p formation --bench laplace` runs criterion on the fast cases
//! (small sample sizes), then prints a table of every case (iterations, median wall
//! time, ns per node) and the far-field direction accuracy on the 500² grid.
//! Environment: `LAPLACE_TABLE=0` skips the table, `LAPLACE_SLOW=0` skips the long
//! runs (Gauss–Seidel on 500², SOR on 1000², the 500² direction study).

// A benchmark reports by printing its table.
#![allow(clippy::print_stdout)]

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion};
use formation::potential::{Cycle, Field, Grid, Multigrid, Shape, SolveReport, Solver, Stop};

/// The bench problem on `n × n` nodes.
fn problem(n: usize) -> Grid {
    let mut g = Grid::new([0.0, 1.0], [0.0, 1.0], n, n).expect("grid");
    g.fix_border(1.0).expect("border");
    g.fix_shape(&Shape::rect([0.30, 0.40], [0.15, 0.70]), 1.0)
        .expect("rectangle");
    g.fix_shape(&Shape::disc([0.65, 0.60], 0.10), 1.0)
        .expect("disc");
    g.fix_shape(&Shape::disc([0.85, 0.20], 0.02), 0.0)
        .expect("goal");
    g.fix_nearest([0.85, 0.20], 0.0).expect("goal node");
    g.fill_free(1.0).expect("initial guess");
    g
}

const TOL: f64 = 1e-6;

fn multigrid(cycle: Cycle, pre: usize, post: usize) -> Solver {
    Solver::Multigrid(Multigrid {
        cycle,
        pre_smooth: pre,
        post_smooth: post,
    })
}

/// Solves a fresh copy of `base` `repeats` times; the last report and the median time.
fn timed(base: &Grid, solver: Solver, tol: f64, repeats: usize) -> (SolveReport, Duration, Grid) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats {
        let mut g = base.clone();
        let t = Instant::now();
        let report = g.solve(solver, Stop::residual(tol)).expect("solve");
        times.push(t.elapsed());
        last = Some((report, g));
    }
    times.sort();
    let (report, g) = last.expect("at least one repeat");
    (report, times[times.len() / 2], g)
}

fn criterion_benches(c: &mut Criterion) {
    let mut group = c.benchmark_group("laplace");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(500));
    for n in [100, 500, 1000, 2000] {
        let base = problem(n);
        group.bench_with_input(BenchmarkId::new("multigrid", n), &base, |b, base| {
            b.iter_batched(
                || base.clone(),
                |mut g| {
                    black_box(g.solve(Solver::Multigrid(Multigrid::default()), Stop::residual(TOL)))
                },
                criterion::BatchSize::LargeInput,
            );
        });
    }
    for n in [100, 500] {
        let base = problem(n);
        group.bench_with_input(BenchmarkId::new("sor", n), &base, |b, base| {
            b.iter_batched(
                || base.clone(),
                |mut g| black_box(g.solve(Solver::Sor { omega: None }, Stop::residual(TOL))),
                criterion::BatchSize::LargeInput,
            );
        });
    }
    group.finish();
}

/// Angle in degrees between two vectors.
fn angle_deg(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] * b[1] - a[1] * b[0])
        .atan2(a[0] * b[0] + a[1] * b[1])
        .abs()
        .to_degrees()
}

/// Share of free nodes whose descent direction is more than 10° off the reference's,
/// and the largest |u − u_ref|.
fn direction_study(field: &Field, reference: &Field) -> (f64, f64) {
    let l = reference.lattice();
    let (mut off, mut count) = (0usize, 0usize);
    for i in 1..l.nx() - 1 {
        for j in 1..l.ny() - 1 {
            if !reference.is_fixed(i, j) {
                count += 1;
                let angle = angle_deg(field.node_gradient(i, j), reference.node_gradient(i, j));
                off += usize::from(angle > 10.0);
            }
        }
    }
    let err = field
        .values()
        .iter()
        .zip(reference.values())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    (100.0 * off as f64 / count as f64, err)
}

/// Quantile `q` of |∇u|·h over the free nodes (the gradient per cell).
fn gradient_quantile(field: &Field, q: f64) -> f64 {
    let l = field.lattice();
    let h = l.spacing()[0];
    let mut g: Vec<f64> = Vec::new();
    for i in 1..l.nx() - 1 {
        for j in 1..l.ny() - 1 {
            if !field.is_fixed(i, j) {
                let d = field.node_gradient(i, j);
                g.push(d[0].hypot(d[1]) * h);
            }
        }
    }
    g.sort_by(f64::total_cmp);
    g[((g.len() - 1) as f64 * q).round() as usize]
}

fn table(slow: bool) {
    println!();
    println!("RESULT-TABLE bench problem, tol {TOL:e}, median wall time of the repeats");
    println!(
        "{:<22} {:>5} {:>9} {:>8} {:>12} {:>10} {:>10}",
        "method", "n", "free", "iters", "time_s", "ns/node", "residual"
    );
    let default_mg = Solver::Multigrid(Multigrid::default());
    let mut cases: Vec<(&str, Solver, usize, usize)> = vec![
        ("gauss-seidel", Solver::GaussSeidel, 100, 3),
        ("sor-rb", Solver::Sor { omega: None }, 100, 5),
        ("sor-rb", Solver::Sor { omega: None }, 500, 3),
        ("multigrid (default)", default_mg, 100, 9),
        ("multigrid (default)", default_mg, 500, 7),
        ("multigrid (default)", default_mg, 1000, 7),
        ("multigrid (default)", default_mg, 2000, 5),
        ("multigrid V(2,2)", multigrid(Cycle::V, 2, 2), 1000, 7),
        ("multigrid V(1,1)", multigrid(Cycle::V, 1, 1), 1000, 7),
        ("multigrid F(1,1)", multigrid(Cycle::F, 1, 1), 1000, 7),
        ("multigrid F(2,1)", multigrid(Cycle::F, 2, 1), 1000, 7),
    ];
    if slow {
        cases.push(("sor-rb", Solver::Sor { omega: None }, 1000, 1));
        cases.push(("gauss-seidel", Solver::GaussSeidel, 500, 1));
    }
    for (name, solver, n, repeats) in cases {
        let base = problem(n);
        let (report, t, _) = timed(&base, solver, TOL, repeats);
        let secs = t.as_secs_f64();
        println!(
            "{:<22} {:>5} {:>9} {:>8} {:>12.6} {:>10.2} {:>10.3e}",
            name,
            n,
            base.free_count(),
            report.iterations,
            secs,
            secs / (n * n) as f64 * 1e9,
            report.residual
        );
    }
    if slow {
        far_field();
    }
}

/// The direction study of the bench README on 500²: −∇u of each solve against conjugate
/// gradients at 1e-14.
fn far_field() {
    let n = 500;
    let base = problem(n);
    let (cg, t_cg, reference) = timed(&base, Solver::ConjugateGradient, 1e-14, 1);
    let reference = Field::new(&reference);
    println!();
    println!(
        "RESULT-DIRECTIONS 500²: reference CG at 1e-14 ({} iterations, {:.2} s); \
         |grad u| per cell over free nodes: 1% {:.2e}, 10% {:.2e}, 50% {:.2e}",
        cg.iterations,
        t_cg.as_secs_f64(),
        gradient_quantile(&reference, 0.01),
        gradient_quantile(&reference, 0.10),
        gradient_quantile(&reference, 0.50),
    );
    println!(
        "{:<22} {:>8} {:>8} {:>12} {:>12}",
        "method", "tol", "iters", "% off >10°", "max |u-ref|"
    );
    let cases = [
        (
            "multigrid (default)",
            Solver::Multigrid(Multigrid::default()),
            1e-6,
        ),
        (
            "multigrid (default)",
            Solver::Multigrid(Multigrid::default()),
            1e-9,
        ),
        (
            "multigrid (default)",
            Solver::Multigrid(Multigrid::default()),
            1e-12,
        ),
        ("sor-rb", Solver::Sor { omega: None }, 1e-6),
        ("gauss-seidel", Solver::GaussSeidel, 1e-6),
    ];
    for (name, solver, tol) in cases {
        let (report, _, g) = timed(&base, solver, tol, 1);
        let (off, err) = direction_study(&Field::new(&g), &reference);
        println!(
            "{:<22} {:>8.0e} {:>8} {:>12.3} {:>12.3e}",
            name, tol, report.iterations, off, err
        );
    }
}

fn main() {
    let env_on = |name: &str| std::env::var(name).map_or(true, |v| v != "0");
    let mut c = Criterion::default().configure_from_args();
    criterion_benches(&mut c);
    c.final_summary();
    if env_on("LAPLACE_TABLE") {
        table(env_on("LAPLACE_SLOW"));
    }
}
