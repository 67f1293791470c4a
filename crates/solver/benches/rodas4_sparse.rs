//! Where Rodas4's sparse LU starts to pay: the heat equation on a square grid
//! (a five-point Laplacian, whose LU fills in as a bond graph's coupled
//! networks do), integrated with the dense and with the sparse stage matrix
//! from `solver::SPARSE_FROM_STATES` (64) states up. Both have analytic Jacobians.
//!
//!     cargo bench -p solver --bench rodas4_sparse

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use nalgebra::DMatrix;
use solver::{Method, Options, System, solve_at};

/// `x' = κ Δx` on a `side × side` grid with zero values beyond its edge.
struct Grid {
    side: usize,
    sparse: bool,
}

const KAPPA: f64 = 100.0;

impl Grid {
    /// The neighbours of node `k` inside the grid.
    fn neighbours(&self, k: usize) -> impl Iterator<Item = usize> + '_ {
        let (i, j, s) = (k / self.side, k % self.side, self.side);
        [
            (i > 0).then(|| k - s),
            (i + 1 < s).then(|| k + s),
            (j > 0).then(|| k - 1),
            (j + 1 < s).then(|| k + 1),
        ]
        .into_iter()
        .flatten()
    }
}

impl System for Grid {
    fn dim(&self) -> usize {
        self.side * self.side
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        for (k, d) in dx.iter_mut().enumerate() {
            let around: f64 = self.neighbours(k).map(|m| x[m]).sum();
            *d = KAPPA * (around - 4.0 * x[k]);
        }
    }
    fn jacobian(&self, _t: f64, _x: &[f64], jac: &mut DMatrix<f64>) -> bool {
        for k in 0..self.dim() {
            jac[(k, k)] = -4.0 * KAPPA;
            for m in self.neighbours(k) {
                jac[(k, m)] = KAPPA;
            }
        }
        true
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.sparse.then(|| {
            (0..self.dim())
                .flat_map(|k| {
                    std::iter::once((k, k)).chain(self.neighbours(k).map(move |m| (k, m)))
                })
                .collect()
        })
    }
    fn sparse_jacobian(&self, _t: f64, _x: &[f64], values: &mut [f64]) -> bool {
        let mut v = values.iter_mut();
        for k in 0..self.dim() {
            *v.next().expect("pattern length") = -4.0 * KAPPA;
            for _ in self.neighbours(k) {
                *v.next().expect("pattern length") = KAPPA;
            }
        }
        true
    }
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("rodas4-heat-grid");
    group.sample_size(10);
    // The smallest size is the threshold itself (below it every system is dense).
    for side in [8, 11, 16, 32] {
        let n = side * side;
        let x0: Vec<f64> = (0..n).map(|k| ((k * 7919) % 13) as f64 / 13.0).collect();
        let opts = Options::new(Method::Rodas4).rtol(1e-6).atol(1e-9);
        for sparse in [false, true] {
            let sys = Grid { side, sparse };
            let name = if sparse { "sparse" } else { "dense" };
            group.bench_with_input(BenchmarkId::new(name, n), &sys, |b, sys| {
                b.iter(|| solve_at(black_box(sys), 0.0, &x0, &[1.0], opts.clone()).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
