//! Harmonic potential fields: solvers against a reference and against exact discrete
//! solutions, the maximum principle, gradients and interpolation, field lines, the
//! force laws of strategies 2 and 3, and bad settings.

use std::sync::Arc;

use formation::Error;
use formation::potential::{
    Cycle, EnergyGradient, Field, ForceLaw, Grid, LineEnd, Multigrid, SaturatedGradient, Shape,
    Solver, Stop,
};
use proptest::prelude::*;

// ----- helpers ------------------------------------------------------------------------

/// The bench problem (`benches/python/laplace_problem.py`) on an n × n grid.
fn bench_problem(n: usize) -> Grid {
    let mut g = Grid::new([0.0, 1.0], [0.0, 1.0], n, n).unwrap();
    g.fix_border(1.0).unwrap();
    g.fix_shape(&Shape::rect([0.30, 0.40], [0.15, 0.70]), 1.0)
        .unwrap();
    g.fix_shape(&Shape::disc([0.65, 0.60], 0.10), 1.0).unwrap();
    g.fix_shape(&Shape::disc([0.85, 0.20], 0.02), 0.0).unwrap();
    g.fix_nearest([0.85, 0.20], 0.0).unwrap();
    g.fill_free(1.0).unwrap();
    g
}

fn multigrid(cycle: Cycle, pre: usize, post: usize) -> Solver {
    Solver::Multigrid(Multigrid {
        cycle,
        pre_smooth: pre,
        post_smooth: post,
    })
}

/// The discrete Laplacian in scaled form, `mean(neighbours) − u`, computed here from the
/// node values alone (independently of the crate's stencil code), at every free node.
fn scaled_laplacian(g: &Grid) -> Vec<f64> {
    let l = g.lattice();
    let [hx, hy] = l.spacing();
    let (wx, wy) = (
        hy * hy / (2.0 * (hx * hx + hy * hy)),
        hx * hx / (2.0 * (hx * hx + hy * hy)),
    );
    let mut out = Vec::new();
    for i in 1..l.nx() - 1 {
        for j in 1..l.ny() - 1 {
            if !g.is_fixed(i, j) {
                let mean = wx * (g.value(i - 1, j) + g.value(i + 1, j))
                    + wy * (g.value(i, j - 1) + g.value(i, j + 1));
                out.push(mean - g.value(i, j));
            }
        }
    }
    out
}

/// Bound on ‖A⁻¹‖∞ for the scaled operator on a workspace of width `lx`:
/// `A = c·(−Δ_h)` with `c = h_x²h_y²/(2(h_x² + h_y²))`, and the discrete torsion function
/// of the strip of width `lx` (exact for the quadratic `x(lx − x)/2`) bounds
/// `‖(−Δ_h)⁻¹‖∞ ≤ lx²/8`; more Dirichlet nodes only lower it. So a residual `r` means an
/// error of at most `lx²/(8c)·r`.
fn inverse_bound(g: &Grid) -> f64 {
    let [hx, hy] = g.lattice().spacing();
    let [[x0, x1], _] = g.lattice().bounds();
    let c = hx * hx * hy * hy / (2.0 * (hx * hx + hy * hy));
    (x1 - x0).powi(2) / (8.0 * c)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Angle in degrees between two vectors.
fn angle_deg(a: [f64; 2], b: [f64; 2]) -> f64 {
    let cross = a[0] * b[1] - a[1] * b[0];
    let dot = a[0] * b[0] + a[1] * b[1];
    cross.atan2(dot).abs().to_degrees()
}

// ----- solvers ------------------------------------------------------------------------

#[test]
fn every_solver_agrees_with_conjugate_gradients() {
    for n in [33, 32, 48] {
        let mut reference = bench_problem(n);
        let tol_ref = 1e-14;
        reference
            .solve(Solver::ConjugateGradient, Stop::residual(tol_ref))
            .unwrap();
        let tol = 1e-10;
        let solvers = [
            Solver::GaussSeidel,
            Solver::Sor { omega: None },
            multigrid(Cycle::V, 2, 2),
            multigrid(Cycle::V, 1, 1),
            multigrid(Cycle::F, 1, 1),
            multigrid(Cycle::F, 2, 0),
        ];
        for solver in solvers {
            let mut g = bench_problem(n);
            let report = g.solve(solver, Stop::residual(tol)).unwrap();
            assert!(report.residual < tol, "{solver:?}: {report:?}");
            // The discrete Laplacian, recomputed here, vanishes to the tolerance.
            let lap = scaled_laplacian(&g);
            assert!(lap.iter().all(|r| r.abs() < tol), "{solver:?} n = {n}");
            // Residuals r and r_ref bound the error by ‖A⁻¹‖∞·(r + r_ref).
            let bound = inverse_bound(&g) * (tol + tol_ref);
            let err = max_abs_diff(g.values(), reference.values());
            assert!(
                err <= bound,
                "{solver:?} n = {n}: error {err:e} > {bound:e}"
            );
            // Fixed nodes are untouched.
            let fixed_equal = (0..n * n)
                .filter(|&k| g.fixed_mask()[k])
                .all(|k| (g.values()[k] - reference.values()[k]).abs() <= 0.0);
            assert!(fixed_equal);
        }
    }
}

#[test]
fn conjugate_gradients_matches_a_dense_solve() {
    // 9 × 7 nodes, an obstacle and a goal: assemble the free-node system densely and
    // solve it by Gaussian elimination with partial pivoting.
    let mut g = Grid::new([0.0, 2.0], [0.0, 1.0], 9, 7).unwrap();
    g.fix_border_with(|p| p[0] + 0.5 * p[1]).unwrap();
    g.fix_shape(&Shape::rect([0.5, 0.75], [0.3, 0.5]), 3.0)
        .unwrap();
    g.fix_nearest([1.5, 0.5], -1.0).unwrap();
    let l = *g.lattice();
    let [hx, hy] = l.spacing();
    let (wx, wy) = (
        hy * hy / (2.0 * (hx * hx + hy * hy)),
        hx * hx / (2.0 * (hx * hx + hy * hy)),
    );
    let free: Vec<usize> = (0..l.len()).filter(|&k| !g.fixed_mask()[k]).collect();
    let pos = |k: usize| free.iter().position(|&f| f == k);
    let m = free.len();
    let mut a = vec![vec![0.0; m + 1]; m];
    for (row, &k) in free.iter().enumerate() {
        a[row][row] = 1.0;
        let [i, j] = l.node_of(k);
        for (ni, nj, w) in [
            (i - 1, j, wx),
            (i + 1, j, wx),
            (i, j - 1, wy),
            (i, j + 1, wy),
        ] {
            let kn = l.index(ni, nj);
            match pos(kn) {
                Some(c) => a[row][c] -= w,
                None => a[row][m] += w * g.values()[kn],
            }
        }
    }
    for c in 0..m {
        let p = (c..m)
            .max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs()))
            .unwrap();
        a.swap(c, p);
        let pivot = a[c].clone();
        for (r, row) in a.iter_mut().enumerate() {
            if r != c {
                let f = row[c] / pivot[c];
                for (x, y) in row.iter_mut().zip(&pivot).skip(c) {
                    *x -= f * y;
                }
            }
        }
    }
    let dense: Vec<f64> = (0..m).map(|r| a[r][m] / a[r][r]).collect();
    g.solve(Solver::ConjugateGradient, Stop::residual(1e-14))
        .unwrap();
    let cg: Vec<f64> = free.iter().map(|&k| g.values()[k]).collect();
    assert!(max_abs_diff(&cg, &dense) < 1e-12, "{cg:?} vs {dense:?}");
}

#[test]
fn discrete_harmonic_polynomials_are_reproduced() {
    // x² − y², xy, x and y satisfy the 5-point equation exactly, also with h_x ≠ h_y,
    // so the discrete solution must equal them to the solve's accuracy.
    type Poly = fn([f64; 2]) -> f64;
    let polys: [(&str, Poly); 4] = [
        ("x² − y²", |p| p[0] * p[0] - p[1] * p[1]),
        ("xy", |p| p[0] * p[1]),
        ("x", |p| p[0]),
        ("y", |p| 2.0 - p[1]),
    ];
    for (nx, ny) in [(31, 17), (24, 24)] {
        for (name, poly) in polys {
            for solver in [
                multigrid(Cycle::V, 2, 2),
                Solver::Sor { omega: None },
                Solver::ConjugateGradient,
            ] {
                let mut g = Grid::new([-1.0, 2.0], [0.0, 1.5], nx, ny).unwrap();
                g.fix_border_with(poly).unwrap();
                // An interior Dirichlet region with the polynomial's values changes nothing.
                g.fix_where(|_, p| Shape::disc([0.5, 0.7], 0.3).contains(p), poly)
                    .unwrap();
                g.fill_free(0.0).unwrap();
                let tol = 1e-13;
                g.solve(solver, Stop::residual(tol)).unwrap();
                let bound = inverse_bound(&g) * tol;
                for i in 0..nx {
                    for j in 0..ny {
                        let exact = poly(g.lattice().node(i, j));
                        let err = (g.value(i, j) - exact).abs();
                        assert!(
                            err <= bound,
                            "{name}, {solver:?}, {nx}×{ny}: {err:e} > {bound:e}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn smooth_harmonic_function_converges_at_second_order() {
    // e^x sin y is harmonic but not discrete-harmonic: the error of the discrete
    // solution is O(h²), so halving h divides it by about 4.
    let exact = |p: [f64; 2]| p[0].exp() * p[1].sin();
    let error = |n: usize| {
        let mut g = Grid::new([0.0, 1.0], [0.0, 1.0], n, n).unwrap();
        g.fix_border_with(exact).unwrap();
        g.solve(multigrid(Cycle::F, 1, 1), Stop::residual(1e-14))
            .unwrap();
        let mut e = 0.0f64;
        for i in 0..n {
            for j in 0..n {
                e = e.max((g.value(i, j) - exact(g.lattice().node(i, j))).abs());
            }
        }
        e
    };
    let (coarse, fine) = (error(17), error(33));
    let ratio = coarse / fine;
    assert!(
        coarse < 1e-4 && (3.5..4.5).contains(&ratio),
        "{coarse:e} / {fine:e} = {ratio}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Random border data and a random interior Dirichlet disc: the solution stays
    /// within the range of the data, and no free node is a strict local minimum or
    /// maximum.
    #[test]
    fn maximum_principle(
        n in 9usize..30,
        seed in prop::collection::vec(-5.0f64..5.0, 8),
        disc in (0.2f64..0.8, 0.2f64..0.8, 0.0f64..0.2, -5.0f64..5.0),
    ) {
        let mut g = Grid::new([0.0, 1.0], [0.0, 1.0], n, n).unwrap();
        // Rough data: a few random Fourier modes along the border.
        g.fix_border_with(|p| {
            let t = p[0] * 3.1 + p[1] * 7.3;
            seed.iter().enumerate().map(|(m, a)| a * (m as f64 * t).sin() + a * 0.1).sum()
        }).unwrap();
        g.fix_shape(&Shape::disc([disc.0, disc.1], disc.2), disc.3).unwrap();
        g.fill_free(0.0).unwrap();
        let tol = 1e-12;
        g.solve(Solver::Multigrid(Multigrid::default()), Stop::residual(tol)).unwrap();
        let fixed: Vec<f64> = (0..n * n).filter(|&k| g.fixed_mask()[k]).map(|k| g.values()[k]).collect();
        let lo = fixed.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = fixed.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let slack = inverse_bound(&g) * tol;
        for i in 1..n - 1 {
            for j in 1..n - 1 {
                if g.is_fixed(i, j) {
                    continue;
                }
                let u = g.value(i, j);
                prop_assert!(u >= lo - slack && u <= hi + slack, "{u} outside [{lo}, {hi}]");
                let nb = [g.value(i - 1, j), g.value(i + 1, j), g.value(i, j - 1), g.value(i, j + 1)];
                let nmin = nb.iter().copied().fold(f64::INFINITY, f64::min);
                let nmax = nb.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                // A free node is the mean of its neighbours up to the residual.
                prop_assert!(u >= nmin - tol && u <= nmax + tol);
            }
        }
    }
}

#[test]
fn budgets_and_stalls_are_errors() {
    let mut g = bench_problem(40);
    let err = g
        .solve(Solver::GaussSeidel, Stop::residual(1e-10).max_iterations(5))
        .unwrap_err();
    assert!(
        matches!(err, Error::FieldNotConverged { iterations: 5, .. }),
        "{err}"
    );
    assert!(
        err.to_string()
            .starts_with("Gauss-Seidel did not reach residual 1e-10 in 5 iterations"),
        "{err}"
    );
    // Every method keeps to its budget, far below what the bench problem needs
    // to reach 1e-10 from its flat start.
    for (solver, budget) in [
        (Solver::Sor { omega: None }, 7),
        (Solver::Multigrid(Multigrid::default()), 2),
    ] {
        let err = bench_problem(40)
            .solve(solver, Stop::residual(1e-10).max_iterations(budget))
            .unwrap_err();
        assert!(
            matches!(err, Error::FieldNotConverged { iterations, .. } if iterations == budget),
            "{}: {err}",
            solver.name()
        );
    }
    let err = g
        .solve(
            Solver::ConjugateGradient,
            Stop::residual(1e-10).max_iterations(3),
        )
        .unwrap_err();
    assert!(
        matches!(err, Error::FieldNotConverged { iterations: 3, .. }),
        "{err}"
    );
    // A tolerance below round-off: multigrid stops making progress.
    let err = g
        .solve(
            Solver::Multigrid(Multigrid::default()),
            Stop::residual(1e-300),
        )
        .unwrap_err();
    match err {
        Error::FieldStalled { residual, .. } => assert!(residual < 1e-14),
        e => panic!("{e}"),
    }
}

#[test]
#[allow(
    clippy::float_cmp,
    reason = "the last report is the very residual returned"
)]
fn every_solver_reports_each_iteration_as_it_goes() {
    for solver in [
        Solver::GaussSeidel,
        Solver::Sor { omega: None },
        Solver::Multigrid(Multigrid::default()),
        Solver::ConjugateGradient,
    ] {
        let mut seen = Vec::new();
        let report = bench_problem(40)
            .solve_with_progress(solver, Stop::residual(1e-10), |r| seen.push(r))
            .unwrap();
        // One report per iteration, numbered 1, 2, …, the last the solve's own
        // count.
        let counts: Vec<usize> = seen.iter().map(|r| r.iterations).collect();
        assert_eq!(
            counts,
            (1..=report.iterations).collect::<Vec<_>>(),
            "{}",
            solver.name()
        );
        let last = seen.last().unwrap();
        assert_eq!(last.levels, report.levels);
        // CG reports the residual of its recurrence; the final report is
        // recomputed from the field, and agrees with it to round-off.
        match solver {
            Solver::ConjugateGradient => assert!(last.residual < 1e-10, "{last:?}"),
            _ => assert_eq!(last.residual, report.residual, "{}", solver.name()),
        }
        assert!(seen[0].residual > report.residual, "{}", solver.name());
    }
}

#[test]
fn already_converged_needs_no_iteration() {
    let mut g = Grid::new([0.0, 1.0], [0.0, 1.0], 12, 9).unwrap();
    g.fix_border(2.0).unwrap();
    g.fill_free(2.0).unwrap();
    for s in [
        Solver::GaussSeidel,
        Solver::ConjugateGradient,
        Solver::Multigrid(Multigrid::default()),
    ] {
        let r = g.solve(s, Stop::residual(1e-12)).unwrap();
        assert_eq!(r.iterations, 0);
    }
}

// ----- bad settings ------------------------------------------------------------------

#[test]
fn bad_settings_are_errors_not_panics() {
    assert!(matches!(
        Grid::new([0.0, 1.0], [0.0, 1.0], 0, 0),
        Err(Error::BadFieldSetting { .. })
    ));
    assert!(Grid::new([0.0, 1.0], [0.0, 1.0], 2, 10).is_err());
    assert!(Grid::new([0.0, 0.0], [0.0, 1.0], 10, 10).is_err());
    assert!(Grid::new([0.0, f64::NAN], [0.0, 1.0], 10, 10).is_err());

    let mut g = bench_problem(12);
    for tol in [f64::NAN, 0.0, -1.0, f64::INFINITY] {
        let e = g.solve(Solver::Multigrid(Multigrid::default()), Stop::residual(tol));
        assert!(
            matches!(
                e,
                Err(Error::BadFieldSetting {
                    name: "tolerance",
                    ..
                })
            ),
            "{e:?}"
        );
    }
    let e = g.solve(Solver::Sor { omega: Some(2.0) }, Stop::residual(1e-6));
    assert!(matches!(
        e,
        Err(Error::BadFieldSetting { name: "omega", .. })
    ));
    let e = g.solve(
        Solver::Sor {
            omega: Some(f64::NAN),
        },
        Stop::residual(1e-6),
    );
    assert!(matches!(
        e,
        Err(Error::BadFieldSetting { name: "omega", .. })
    ));
    let e = g.solve(multigrid(Cycle::V, 0, 0), Stop::residual(1e-6));
    assert!(matches!(e, Err(Error::BadFieldSetting { .. })));
    let e = g.solve(Solver::GaussSeidel, Stop::residual(1e-6).max_iterations(0));
    assert!(matches!(
        e,
        Err(Error::BadFieldSetting {
            name: "max_iterations",
            ..
        })
    ));

    assert!(g.fix_border(f64::NAN).is_err());
    assert!(g.fill_free(f64::INFINITY).is_err());
    assert!(
        g.fix_shape(&Shape::disc([0.5, 0.5], f64::NAN), 1.0)
            .is_err()
    );
    assert!(g.fix_shape(&Shape::Polygon(vec![[0.0, 0.0]]), 1.0).is_err());
    assert!(matches!(
        g.fix_node(12, 0, 1.0),
        Err(Error::NodeOutsideGrid { .. })
    ));
    assert!(matches!(
        g.fix_nearest([2.0, 0.5], 0.0),
        Err(Error::PointOutsideWorkspace { .. })
    ));
    assert!(g.fix_nearest([f64::NAN, 0.5], 0.0).is_err());
    // A rejected value leaves the grid as it was.
    let before = g.clone();
    assert!(
        g.fix_where(
            |_, p| p[0] > 0.5,
            |p| if p[1] > 0.9 { f64::NAN } else { 1.0 }
        )
        .is_err()
    );
    assert_eq!(g, before);

    let mut open = Grid::new([0.0, 1.0], [0.0, 1.0], 10, 10).unwrap();
    open.fix_nearest([0.5, 0.5], 0.0).unwrap();
    assert!(matches!(
        open.solve(Solver::ConjugateGradient, Stop::residual(1e-6)),
        Err(Error::FreeBorderNode { i: 0, j: 0 })
    ));
    assert!(open.max_residual().is_err());
}

// ----- shapes ------------------------------------------------------------------------

#[test]
fn shapes_select_the_nodes_inside_or_on_the_boundary() {
    let mut g = Grid::new([0.0, 10.0], [0.0, 10.0], 11, 11).unwrap();
    // Nodes on integer coordinates: the square [3, 4]² holds 2 × 2 of them.
    assert_eq!(
        g.fix_shape(&Shape::rect([3.0, 4.0], [3.0, 4.0]), 1.0)
            .unwrap(),
        4
    );
    // A disc of radius 1 around a node: the node and its 4 neighbours.
    assert_eq!(g.fix_shape(&Shape::disc([7.0, 7.0], 1.0), 1.0).unwrap(), 5);
    // A triangle with vertices on nodes: (0,0) (4,0) (0,4) holds 15 nodes.
    let tri = Shape::Polygon(vec![[0.0, 0.0], [4.0, 0.0], [0.0, 4.0]]);
    let mut h = Grid::new([0.0, 10.0], [0.0, 10.0], 11, 11).unwrap();
    assert_eq!(h.fix_shape(&tri, 1.0).unwrap(), 15);
    // Outside the square [2, 8]² (7 × 7 nodes inside or on it): 121 − 49.
    assert_eq!(
        h.fix_outside(&Shape::square([5.0, 5.0], 3.0), 0.0).unwrap(),
        72
    );
    assert_eq!(h.fix_border(1.0).unwrap(), 40);
    assert_eq!(g.fix_nearest([6.6, 2.4], 0.0).unwrap(), [7, 2]);
}

// ----- gradient, interpolation, field lines ------------------------------------------

/// A grid whose every node is fixed at `f(position)`.
fn sampled(f: impl Fn([f64; 2]) -> f64, nx: usize, ny: usize) -> Grid {
    let mut g = Grid::new([-1.0, 2.0], [0.5, 2.5], nx, ny).unwrap();
    g.fix_where(|_, _| true, f).unwrap();
    g
}

#[test]
fn node_gradients_are_exact_for_quadratics() {
    let f = |p: [f64; 2]| 3.0 * p[0] * p[0] - 2.0 * p[0] * p[1] + p[1] * p[1] + p[0] - 4.0;
    let grad = |p: [f64; 2]| [6.0 * p[0] - 2.0 * p[1] + 1.0, -2.0 * p[0] + 2.0 * p[1]];
    let field = Field::new(&sampled(f, 13, 9));
    for i in 0..13 {
        for j in 0..9 {
            let g = field.node_gradient(i, j);
            let e = grad(field.lattice().node(i, j));
            assert!(
                (g[0] - e[0]).abs() < 1e-12 && (g[1] - e[1]).abs() < 1e-12,
                "({i}, {j})"
            );
        }
    }
}

#[test]
fn interpolation_is_exact_for_bilinear_functions() {
    let f = |p: [f64; 2]| 0.5 - 1.5 * p[0] + 2.0 * p[1] + 0.75 * p[0] * p[1];
    let field = Field::new(&sampled(f, 10, 7));
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..200 {
        let p = [-1.0 + 3.0 * uniform(), 0.5 + 2.0 * uniform()];
        let jet = field.value_jet(p);
        assert!((jet.value - f(p)).abs() < 1e-12);
        assert!((jet.dx - (-1.5 + 0.75 * p[1])).abs() < 1e-12);
        assert!((jet.dy - (2.0 + 0.75 * p[0])).abs() < 1e-12);
        // The node gradients of a bilinear function are exact and linear, so their
        // interpolation is the exact gradient too.
        let g = field.gradient(p);
        assert!((g[0] - (-1.5 + 0.75 * p[1])).abs() < 1e-12);
        assert!((g[1] - (2.0 + 0.75 * p[0])).abs() < 1e-12);
    }
    // Points outside are clamped onto the workspace.
    assert!((field.value([5.0, -3.0]) - f([2.0, 0.5])).abs() < 1e-12);
    assert!(field.value_jet([5.0, 1.0]).dx.abs() <= 0.0);
}

#[test]
fn field_lines_of_a_single_goal_end_at_the_goal() {
    let mut g = Grid::new([0.0, 10.0], [0.0, 10.0], 60, 60).unwrap();
    g.fix_border(1.0).unwrap();
    g.fix_shape(&Shape::rect([3.0, 4.0], [3.0, 4.0]), 1.0)
        .unwrap();
    let goal = g.fix_nearest([9.0, 9.0], 0.0).unwrap();
    g.solve(
        Solver::Multigrid(Multigrid::default()),
        Stop::residual(1e-12),
    )
    .unwrap();
    let field = Field::new(&g);
    let h = field.lattice().spacing()[0];
    let starts = [[1.0, 8.0], [4.0, 2.3], [8.0, 1.0], [2.0, 5.0], [6.0, 6.5]];
    for line in field.field_lines(&starts, 0.25 * h, 100.0).unwrap() {
        assert_eq!(
            line.end,
            LineEnd::Goal { node: goal },
            "{:?}",
            line.points[0]
        );
        let end = *line.points.last().unwrap();
        let at = field.lattice().node(goal[0], goal[1]);
        assert!((end[0] - at[0]).hypot(end[1] - at[1]) < h);
        // Descent: the potential decreases along the line.
        let values: Vec<f64> = line.points.iter().map(|p| field.value(*p)).collect();
        assert!(values.windows(2).all(|w| w[1] <= w[0] + 1e-12));
        assert!(line.length > 0.0);
    }
    // From inside the obstacle: ends at once on a fixed node.
    let l = field.field_line([3.5, 3.5], 0.01, 10.0).unwrap();
    assert!(matches!(l.end, LineEnd::Fixed { value, .. } if (value - 1.0).abs() < 1e-15));
    assert_eq!(l.points.len(), 1);
    // Length budget.
    let l = field.field_line([1.0, 8.0], 0.05, 0.5).unwrap();
    assert_eq!(l.end, LineEnd::MaxLength);
    assert!((l.length - 0.5).abs() < 1e-9);
    // Bad settings.
    assert!(field.field_line([1.0, 8.0], 0.0, 1.0).is_err());
    assert!(field.field_line([1.0, 8.0], 0.1, f64::NAN).is_err());
    assert!(matches!(
        field.field_line([11.0, 8.0], 0.1, 1.0),
        Err(Error::PointOutsideWorkspace { .. })
    ));
}

#[test]
fn a_flat_field_stalls() {
    let mut g = Grid::new([0.0, 1.0], [0.0, 1.0], 20, 20).unwrap();
    g.fix_border(1.0).unwrap();
    g.fill_free(1.0).unwrap();
    let field = Field::new(&g);
    assert_eq!(
        field.field_line([0.5, 0.5], 0.01, 1.0).unwrap().end,
        LineEnd::Stall
    );
}

// ----- far-field direction -----------------------------------------------------------

/// Fraction of free nodes farther than `min_dist` from the goal whose −∇u direction is
/// more than `deg` degrees off the reference's, and the largest angle.
fn direction_errors(a: &Field, reference: &Field, min_dist: f64, deg: f64) -> (f64, f64) {
    let l = reference.lattice();
    let (mut off, mut count, mut worst) = (0usize, 0usize, 0.0f64);
    for i in 1..l.nx() - 1 {
        for j in 1..l.ny() - 1 {
            let p = l.node(i, j);
            if reference.is_fixed(i, j) || (p[0] - 0.85).hypot(p[1] - 0.20) < min_dist {
                continue;
            }
            let angle = angle_deg(a.node_gradient(i, j), reference.node_gradient(i, j));
            worst = worst.max(angle);
            count += 1;
            off += usize::from(angle > deg);
        }
    }
    (off as f64 / count as f64, worst)
}

#[test]
fn far_field_direction_matches_the_reference_at_tight_tolerance() {
    let n = 200;
    let mut reference = bench_problem(n);
    reference
        .solve(Solver::ConjugateGradient, Stop::residual(1e-14))
        .unwrap();
    let reference = Field::new(&reference);

    let mut tight = bench_problem(n);
    tight
        .solve(
            Solver::Multigrid(Multigrid::default()),
            Stop::residual(1e-12),
        )
        .unwrap();
    let (frac, worst) = direction_errors(&Field::new(&tight), &reference, 0.5, 1.0);
    assert!(
        frac <= 0.0 && worst < 0.1,
        "tight multigrid: {frac} off by > 1°, worst {worst}°"
    );

    // The trap of the bench README: SOR stopped at the 1e-6 rule points the wrong way
    // on many far nodes.
    let mut loose = bench_problem(n);
    loose
        .solve(Solver::Sor { omega: None }, Stop::residual(1e-6))
        .unwrap();
    let (frac, _) = direction_errors(&Field::new(&loose), &reference, 0.5, 10.0);
    assert!(frac > 0.05, "SOR at 1e-6: only {frac} off by > 10°");
}

// ----- force laws ---------------------------------------------------------------------

/// The paper's strategy-2 or -3 field on the 10 m workspace, on a coarse grid.
fn paper_field(n: usize, strategy: u8) -> Arc<Field> {
    let mut g = Grid::new([0.0, 10.0], [0.0, 10.0], n, n).unwrap();
    let square = Shape::rect([3.0, 4.0], [3.0, 4.0]);
    if strategy == 2 {
        g.fix_border(1.0).unwrap();
        g.fix_nearest([9.0, 9.0], 0.0).unwrap();
    } else {
        g.fix_outside(&Shape::square([3.5, 3.5], 2.0), 0.0).unwrap();
    }
    g.fix_shape(&square, 1.0).unwrap();
    g.solve(
        Solver::Multigrid(Multigrid::default()),
        Stop::residual(1e-12),
    )
    .unwrap();
    Arc::new(Field::new(&g))
}

/// Points away from cell edges (the laws are smooth inside a cell).
fn cell_interior_points(field: &Field, count: usize) -> Vec<[f64; 2]> {
    let l = field.lattice();
    let [hx, hy] = l.spacing();
    (0..count)
        .map(|m| {
            let i = (m * 7 + 3) % (l.nx() - 1);
            let j = (m * 11 + 5) % (l.ny() - 1);
            let (t, s) = (
                0.2 + 0.6 * ((m * 37) % 11) as f64 / 10.0,
                0.2 + 0.6 * ((m * 53) % 7) as f64 / 6.0,
            );
            let p = l.node(i, j);
            [p[0] + t * hx, p[1] + s * hy]
        })
        .collect()
}

/// Central finite differences of the force, against the Jacobian.
fn check_jacobian(law: &dyn ForceLaw, p: [f64; 2], eps: f64, scale: f64) {
    let jet = law.eval(p);
    for c in 0..2 {
        let mut a = p;
        let mut b = p;
        a[c] += eps;
        b[c] -= eps;
        let (fa, fb) = (law.eval(a).force, law.eval(b).force);
        for r in 0..2 {
            let fd = (fa[r] - fb[r]) / (2.0 * eps);
            let an = jet.jacobian[r][c];
            assert!(
                (fd - an).abs() <= 1e-6 * scale.max(an.abs()),
                "∂F{r}/∂x{c} at {p:?}: {fd} vs {an}"
            );
        }
    }
}

#[test]
fn strategy_2_force_law() {
    let field = paper_field(40, 2);
    let h = field.lattice().spacing()[0];
    // A small gain: never saturated, F = −k·∇φ exactly.
    let soft = SaturatedGradient::new(Arc::clone(&field), 1.0, 1e6).unwrap();
    for p in cell_interior_points(&field, 60) {
        let f = soft.eval(p);
        let g = field.gradient(p);
        assert!((f.force[0] + g[0]).abs() <= 0.0 && (f.force[1] + g[1]).abs() <= 0.0);
        check_jacobian(&soft, p, 1e-6 * h, 1.0);
    }
    // The paper's gains: saturated almost everywhere, length capped at F_max.
    let law = SaturatedGradient::new(Arc::clone(&field), 1e5, 10.0).unwrap();
    let mut saturated = 0;
    for p in cell_interior_points(&field, 60) {
        let f = law.eval(p);
        let len = f.force[0].hypot(f.force[1]);
        assert!(len <= 10.0 * (1.0 + 1e-12));
        saturated += usize::from(len > 10.0 * (1.0 - 1e-12));
        // Direction of −∇φ.
        let g = field.gradient(p);
        if len > 0.0 {
            assert!(angle_deg([-g[0], -g[1]], f.force) < 1e-9);
        }
        check_jacobian(&law, p, 1e-7 * h, 10.0 / h);
    }
    assert!(saturated > 40, "{saturated} of 60 saturated");
    assert!(SaturatedGradient::new(Arc::clone(&field), 0.0, 1.0).is_err());
    assert!(SaturatedGradient::new(field, 1.0, f64::NAN).is_err());
}

#[test]
fn strategy_3_force_law() {
    let field = paper_field(50, 3);
    let law = EnergyGradient::new(Arc::clone(&field), 1000.0).unwrap();
    let h = field.lattice().spacing()[0];
    for p in cell_interior_points(&field, 80) {
        check_jacobian(&law, p, 1e-6 * h, 1000.0);
    }
    // Repulsive: points away from the obstacle's centre, next to the square.
    for p in [[2.7, 3.5], [4.3, 3.5], [3.5, 2.6], [3.5, 4.4]] {
        let f = law.eval(p).force;
        let out = [p[0] - 3.5, p[1] - 3.5];
        assert!(f[0] * out[0] + f[1] * out[1] > 0.0, "{p:?}: {f:?}");
    }
    // Zero beyond one grid spacing outside the influence square [1.5, 5.5]².
    for p in [
        [1.5 - 1.01 * h, 3.0],
        [5.5 + 1.01 * h, 2.0],
        [8.0, 8.0],
        [3.0, 0.2],
        [0.0, 0.0],
    ] {
        let j = law.eval(p);
        assert!(
            j.force
                .iter()
                .chain(j.jacobian.iter().flatten())
                .all(|v| v.abs() <= 0.0),
            "{p:?}: {j:?}"
        );
    }
    // Continuous across the influence boundary: it tends to zero on the outer cells.
    let near = law.eval([1.5 - 0.99 * h, 3.5]).force;
    let inside = law.eval([1.5 + h, 3.5]).force;
    assert!(near[0].hypot(near[1]) < inside[0].hypot(inside[1]));
    assert!(EnergyGradient::new(field, -1.0).is_err());
}

#[test]
fn force_laws_are_shareable() {
    fn shareable<T: Send + Sync + 'static>(_: &T) {}
    let field = paper_field(20, 2);
    let law: Arc<dyn ForceLaw> =
        Arc::new(SaturatedGradient::new(Arc::clone(&field), 1e5, 10.0).unwrap());
    shareable(&law);
    let worker = {
        let law = Arc::clone(&law);
        std::thread::spawn(move || law.eval([4.0, 2.3]).force)
    };
    let here = law.eval([4.0, 2.3]).force;
    let there = worker.join().unwrap();
    assert!((here[0] - there[0]).abs() <= 0.0 && (here[1] - there[1]).abs() <= 0.0);
}
