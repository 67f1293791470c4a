//! Rodas4 in a system's sparsity pattern: large stiff chains against their
//! exact solutions, the same answers as the dense path, finite differences
//! over the pattern, and the refusals.

use solver::{Error, MAX_DENSE_STATES, Method, Options, SPARSE_FROM_STATES, System, solve_at};

/// `x' = κ (x_{i−1} − 2 x_i + x_{i+1})` with `x_0 = x_{n+1} = 0`: the heat
/// equation on a line, stiff for a large κ. Its pattern is given when `sparse`,
/// its values by formula when `analytic`.
struct Heat {
    n: usize,
    kappa: f64,
    sparse: bool,
    analytic: bool,
}

impl Heat {
    /// Mode `k` (1-based): the eigenvector `sin(i k π/(n+1))` and its eigenvalue.
    fn mode(&self, k: usize) -> (Vec<f64>, f64) {
        let theta = k as f64 * std::f64::consts::PI / (self.n + 1) as f64;
        let v = (1..=self.n).map(|i| (i as f64 * theta).sin()).collect();
        (v, self.kappa * (2.0 * theta.cos() - 2.0))
    }
}

impl System for Heat {
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.n;
        for i in 0..n {
            let left = if i > 0 { x[i - 1] } else { 0.0 };
            let right = if i + 1 < n { x[i + 1] } else { 0.0 };
            dx[i] = self.kappa * (left - 2.0 * x[i] + right);
        }
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.sparse.then(|| {
            (0..self.n)
                .flat_map(|i| [(i, i.wrapping_sub(1)), (i, i), (i, i + 1)])
                .filter(|&(_, j)| j < self.n)
                .collect()
        })
    }
    fn sparse_jacobian(&self, _t: f64, _x: &[f64], values: &mut [f64]) -> bool {
        if !self.analytic {
            return false;
        }
        let mut k = 0;
        for i in 0..self.n {
            for j in [i.wrapping_sub(1), i, i + 1] {
                if j < self.n {
                    values[k] = if i == j { -2.0 } else { 1.0 } * self.kappa;
                    k += 1;
                }
            }
        }
        true
    }
}

fn rodas(rtol: f64, atol: f64) -> Options {
    Options::new(Method::Rodas4).rtol(rtol).atol(atol)
}

fn largest_gap(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn a_stiff_heat_chain_decays_as_its_modes_do() {
    // Two modes, a slow one and one 10⁴ times faster than the slowest rate.
    let sys = Heat {
        n: 2_000,
        kappa: 1e4,
        sparse: true,
        analytic: true,
    };
    let (slow, rate_slow) = sys.mode(1);
    let (fast, rate_fast) = sys.mode(40);
    let x0: Vec<f64> = slow.iter().zip(&fast).map(|(a, b)| a + b).collect();
    let t = 2.0 / rate_slow.abs();
    let sol = solve_at(&sys, 0.0, &x0, &[t], rodas(1e-8, 1e-10)).expect("runs");
    let exact: Vec<f64> = slow
        .iter()
        .zip(&fast)
        .map(|(a, b)| a * (rate_slow * t).exp() + b * (rate_fast * t).exp())
        .collect();
    assert!(
        largest_gap(&sol.x[0], &exact) < 1e-6,
        "{}",
        largest_gap(&sol.x[0], &exact)
    );
    // Stiff: an explicit method would need |λ_max|·t / 3.3 ≈ 48 000 steps just
    // to stay stable (here |λ_max|·t ≈ 1.6·10⁵).
    assert!(sol.stats.steps < 1_000, "{} steps", sol.stats.steps);
}

/// The heat chain with integrals of its energy beside it,
/// `q_k' = w_k Σ x_i²`: states nothing depends on, whose Jacobian rows are
/// dense (as the works of an energy balance are).
struct HeatWithIntegrals {
    heat: Heat,
    weights: Vec<f64>,
}

impl System for HeatWithIntegrals {
    fn dim(&self) -> usize {
        self.heat.n + self.weights.len()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.heat.n;
        self.heat.rhs(t, &x[..n], &mut dx[..n]);
        let squares: f64 = x[..n].iter().map(|v| v * v).sum();
        for (d, w) in dx[n..].iter_mut().zip(&self.weights) {
            *d = w * squares;
        }
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        let n = self.heat.n;
        let mut entries = self.heat.jacobian_pattern()?;
        entries.extend((0..self.weights.len()).flat_map(|k| (0..n).map(move |j| (n + k, j))));
        Some(entries)
    }
    fn sparse_jacobian(&self, t: f64, x: &[f64], values: &mut [f64]) -> bool {
        let n = self.heat.n;
        let heat = 3 * n - 2;
        self.heat.sparse_jacobian(t, &x[..n], &mut values[..heat]);
        for (row, w) in values[heat..].chunks_mut(n).zip(&self.weights) {
            for (v, xj) in row.iter_mut().zip(&x[..n]) {
                *v = 2.0 * w * xj;
            }
        }
        true
    }
}

#[test]
fn integrals_with_dense_rows_leave_the_factors_linear_in_the_chain() {
    // The weights make the dense rows' entries (2·w·x ≈ 10⁷) far larger than
    // W's diagonal (1/(γh) + 2κ ≈ 10⁵): were those rows pivot candidates,
    // partial pivoting would take them and fill the factors to ~n².
    let n = 2_000;
    let sys = HeatWithIntegrals {
        heat: Heat {
            n,
            kappa: 1e4,
            sparse: true,
            analytic: true,
        },
        weights: vec![5e6, -2e6],
    };
    let (slow, rate) = sys.heat.mode(1);
    let mut x0 = slow.clone();
    x0.extend([0.0, 0.0]);
    let t = 1.0 / rate.abs();
    let sol = solve_at(&sys, 0.0, &x0, &[t], rodas(1e-9, 1e-9)).expect("runs");
    // x = v e^{λt}, so ∫ Σ x_i² = |v|² (e^{2λt} − 1) / (2λ).
    let norm2: f64 = slow.iter().map(|v| v * v).sum();
    let integral = norm2 * ((2.0 * rate * t).exp() - 1.0) / (2.0 * rate);
    for (k, w) in sys.weights.iter().enumerate() {
        let q = sol.x[0][n + k];
        let exact = w * integral;
        assert!(
            ((q - exact) / exact).abs() < 1e-6,
            "integral {k}: {q} against {exact}"
        );
    }
    // W has 3n − 2 + 2n + 2 entries; factors without fill from the dense rows
    // stay within a small multiple of them (n² = 4·10⁶ with it).
    let w_entries = 5 * n;
    assert!(
        sol.stats.lu_entries <= 3 * w_entries,
        "{} entries in the factors of {w_entries}",
        sol.stats.lu_entries
    );
}

/// `x_i' = c (x_{i−1} − x_i)`, `x_{−1} = 0`: upwind advection, a lower
/// bidiagonal (non-symmetric) Jacobian. From `x = e₀` the exact solution is the
/// Poisson pulse `x_k(t) = e^{−ct} (ct)^k / k!`.
struct Advection {
    n: usize,
    c: f64,
}

impl System for Advection {
    fn dim(&self) -> usize {
        self.n
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        for i in 0..self.n {
            let upstream = if i > 0 { x[i - 1] } else { 0.0 };
            dx[i] = self.c * (upstream - x[i]);
        }
    }
    // Entries listed column by column, repeats of nothing: any order is allowed.
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        Some(
            (0..self.n)
                .flat_map(|j| [(j, j), (j + 1, j)])
                .filter(|&(i, _)| i < self.n)
                .collect(),
        )
    }
    fn sparse_jacobian(&self, _t: f64, _x: &[f64], values: &mut [f64]) -> bool {
        let mut k = 0;
        for j in 0..self.n {
            values[k] = -self.c;
            k += 1;
            if j + 1 < self.n {
                values[k] = self.c;
                k += 1;
            }
        }
        true
    }
}

#[test]
fn a_non_symmetric_chain_carries_the_poisson_pulse() {
    let sys = Advection { n: 400, c: 50.0 };
    let mut x0 = vec![0.0; sys.n];
    x0[0] = 1.0;
    let t = 2.0; // ct = 100: the pulse sits near k = 100, ten wide.
    let sol = solve_at(&sys, 0.0, &x0, &[t], rodas(1e-9, 1e-12)).expect("runs");
    let ct = sys.c * t;
    let exact: Vec<f64> = (0..sys.n)
        .map(|k| {
            let ln = -ct + k as f64 * ct.ln() - (1..=k).map(|m| (m as f64).ln()).sum::<f64>();
            ln.exp()
        })
        .collect();
    assert!(
        largest_gap(&sol.x[0], &exact) < 1e-7,
        "{}",
        largest_gap(&sol.x[0], &exact)
    );
}

#[test]
fn sparse_dense_and_differenced_jacobians_give_the_same_run() {
    let make = |sparse, analytic| Heat {
        n: 300,
        kappa: 1e3,
        sparse,
        analytic,
    };
    let (x0, rate) = make(true, true).mode(3);
    let t = 1.0 / rate.abs();
    let run = |sys: &Heat| solve_at(sys, 0.0, &x0, &[t], rodas(1e-7, 1e-9)).expect("runs");
    let sparse = run(&make(true, true));
    let differenced = run(&make(true, false));
    let dense = run(&make(false, false));
    // Differences over the pattern and over every column form the same J, so
    // the sparse and the dense LU solve the same W up to rounding.
    assert_eq!(differenced.stats.steps, dense.stats.steps);
    let gap = largest_gap(&differenced.x[0], &dense.x[0]);
    assert!(gap < 1e-9, "{gap:e}");
    // Differencing costs one right-hand side per state per Jacobian, over the
    // pattern as over the dense columns; the analytic values none.
    assert_eq!(differenced.stats.rhs_evals, dense.stats.rhs_evals);
    assert!(differenced.stats.rhs_evals >= 300 * differenced.stats.jacobian_evals);
    assert!(sparse.stats.rhs_evals < 10 * sparse.stats.steps + 10);
    assert!(largest_gap(&sparse.x[0], &differenced.x[0]) < 1e-7);
    let exact: Vec<f64> = x0.iter().map(|v| v * (-1.0f64).exp()).collect();
    assert!(largest_gap(&sparse.x[0], &exact) < 1e-6);
}

#[test]
fn beyond_the_dense_limit_only_the_sparse_path_runs() {
    let n = MAX_DENSE_STATES + 1;
    let dense = Heat {
        n,
        kappa: 1.0,
        sparse: false,
        analytic: false,
    };
    let x0 = vec![1.0; n];
    match solve_at(&dense, 0.0, &x0, &[1e-3], rodas(1e-6, 1e-9)) {
        Err(Error::DenseTooLarge { states, bytes }) => {
            assert_eq!(states, n);
            assert_eq!(bytes, n * n * 16);
        }
        other => panic!("expected DenseTooLarge, got {other:?}"),
    }
    let sparse = Heat {
        sparse: true,
        analytic: true,
        ..dense
    };
    let (x0, rate) = sparse.mode(1);
    let sol = solve_at(&sparse, 0.0, &x0, &[1.0], rodas(1e-8, 1e-10)).expect("runs");
    let exact: Vec<f64> = x0.iter().map(|v| v * rate.exp()).collect();
    assert!(largest_gap(&sol.x[0], &exact) < 1e-6);
}

#[test]
fn a_pattern_entry_outside_the_system_is_an_error() {
    struct Bad;
    impl System for Bad {
        fn dim(&self) -> usize {
            SPARSE_FROM_STATES
        }
        fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx.copy_from_slice(x);
        }
        fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
            Some(vec![(0, SPARSE_FROM_STATES)])
        }
    }
    let x0 = vec![1.0; SPARSE_FROM_STATES];
    let err = solve_at(&Bad, 0.0, &x0, &[1.0], rodas(1e-6, 1e-9)).unwrap_err();
    assert!(matches!(err, Error::DimensionMismatch { found, .. } if found == SPARSE_FROM_STATES));
}
