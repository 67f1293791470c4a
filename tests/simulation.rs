//! Derived bond-graph equations on the integrators: analytic solutions, and the
//! mass-matrix path for derivative causality that stays implicit.

use bondgraph::equations::Equations;
use bondgraph::model::{BondGraph, ElementKind};
use bondgraph::simulation::ModelSystem;
use solver::{Mass, Method, Options, System, solve_at};

fn mass_spring_damper(m: f64, k: f64, b: f64, x0: f64) -> BondGraph {
    let mut g = BondGraph::new("msd");
    g.parameter("m", m).unwrap();
    g.parameter("k", k).unwrap();
    g.parameter("b", b).unwrap();
    g.add("v", ElementKind::One).unwrap();
    g.add("mass", ElementKind::inertance("m")).unwrap();
    g.add("spring", ElementKind::stiffness("k")).unwrap();
    g.add("damper", ElementKind::resistance("b")).unwrap();
    g.bond("v", "mass").unwrap();
    g.bond("v", "spring").unwrap();
    g.bond("v", "damper").unwrap();
    g.initial("q_spring", x0).unwrap();
    g
}

#[test]
fn damped_oscillator_matches_its_analytic_solution_on_every_method() {
    let (m, k, b, x0) = (2.0, 50.0, 3.0, 0.1);
    let mut eq = Equations::derive(&mass_spring_damper(m, k, b, x0)).unwrap();
    let sys = ModelSystem::new(eq.compile().unwrap());
    let q = eq.states.iter().position(|s| s.name == "q_spring").unwrap();
    // Underdamped: x(t) = e^(−ζω t) (x0 cos ω_d t + ζω x0 / ω_d sin ω_d t).
    let w = (k / m).sqrt();
    let zeta = b / (2.0 * (k * m).sqrt());
    let wd = w * (1.0 - zeta * zeta).sqrt();
    let exact = |t: f64| {
        (-zeta * w * t).exp() * (x0 * (wd * t).cos() + zeta * w * x0 / wd * (wd * t).sin())
    };
    let times: Vec<f64> = (0..=50).map(|i| i as f64 * 0.1).collect();
    for (opts, tol) in [
        (Options::new(Method::Rk4).fixed_step(1e-3), 1e-9),
        (Options::new(Method::Dopri5).rtol(1e-10).atol(1e-12), 1e-8),
        (Options::new(Method::Rodas4).rtol(1e-8).atol(1e-10), 1e-6),
    ] {
        let sol = solve_at(&sys, 0.0, &eq.initial_state(), &times, opts.clone()).unwrap();
        for (t, x) in sol.t.iter().zip(&sol.x) {
            assert!(
                (x[q] - exact(*t)).abs() < tol,
                "{opts:?} at t = {t}: {} vs {}",
                x[q],
                exact(*t)
            );
        }
    }
}

/// Five sprung masses drive one big mass through a 0-junction that adds their
/// velocities: the big mass is in derivative causality and couples all five
/// momenta, a block too large to invert symbolically.
fn differential(masses: &[f64], k: f64, big: f64) -> BondGraph {
    let mut g = BondGraph::new("differential");
    g.parameter("k", k).unwrap();
    g.parameter("M", big).unwrap();
    g.add("sum", ElementKind::Zero).unwrap();
    g.add("carrier", ElementKind::One).unwrap();
    g.bond("sum", "carrier").unwrap();
    for (i, m) in masses.iter().enumerate() {
        let (v, mass, spring, param) = (
            format!("v{i}"),
            format!("m{i}"),
            format!("s{i}"),
            format!("mass{i}"),
        );
        g.parameter(&param, *m).unwrap();
        g.add(&v, ElementKind::One).unwrap();
        g.add(&mass, ElementKind::inertance(&param)).unwrap();
        g.add(&spring, ElementKind::stiffness("k")).unwrap();
        g.bond(&v, &mass).unwrap();
        g.bond(&v, &spring).unwrap();
        g.bond(&v, "sum").unwrap();
        g.initial(&format!("q_{spring}"), 0.1 * (i as f64 + 1.0))
            .unwrap();
    }
    // Added last, so SCAP gives the five masses integral causality first.
    g.add("body", ElementKind::inertance("M")).unwrap();
    g.bond("carrier", "body").unwrap();
    g
}

/// The same dynamics solved by hand: ṗ = g − c·1 with g = −k q and
/// c = M (w·g) / (1 + M Σw), w = 1/m (Sherman–Morrison on E = 1 + M·1·wᵀ).
struct HandDifferential {
    masses: Vec<f64>,
    k: f64,
    big: f64,
}

impl System for HandDifferential {
    fn dim(&self) -> usize {
        2 * self.masses.len()
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.masses.len();
        let w: Vec<f64> = self.masses.iter().map(|m| 1.0 / m).collect();
        let g: Vec<f64> = (0..n).map(|i| -self.k * x[2 * i + 1]).collect();
        let wg: f64 = w.iter().zip(&g).map(|(a, b)| a * b).sum();
        let c = self.big * wg / (1.0 + self.big * w.iter().sum::<f64>());
        for i in 0..n {
            dx[2 * i] = g[i] - c;
            dx[2 * i + 1] = x[2 * i] * w[i];
        }
    }
}

#[test]
fn derivative_causality_runs_through_the_mass_matrix() {
    let masses = [1.0, 1.5, 2.0, 2.5, 3.0];
    let (k, big) = (10.0, 4.0);
    let mut eq = Equations::derive(&differential(&masses, k, big)).unwrap();
    assert_eq!(eq.derivative_elements(), ["body"]);
    assert!(eq.mass.is_some(), "a 5×5 coupling stays implicit");
    let sys = ModelSystem::new(eq.compile().unwrap());
    assert_eq!(sys.mass(), Mass::Constant);
    let names: Vec<String> = eq.states.iter().map(|s| s.name.clone()).collect();
    let expected: Vec<String> = (0..5)
        .flat_map(|i| [format!("p_m{i}"), format!("q_s{i}")])
        .collect();
    assert_eq!(names, expected);
    let hand = HandDifferential {
        masses: masses.to_vec(),
        k,
        big,
    };
    let times: Vec<f64> = (0..=20).map(|i| i as f64 * 0.25).collect();
    let x0 = eq.initial_state();
    let reference = solve_at(
        &hand,
        0.0,
        &x0,
        &times,
        Options::new(Method::Dopri5).rtol(1e-11).atol(1e-13),
    )
    .unwrap();
    let derived = solve_at(
        &sys,
        0.0,
        &x0,
        &times,
        Options::new(Method::Rodas4).rtol(1e-9).atol(1e-11),
    )
    .unwrap();
    for (a, b) in derived.x.iter().zip(&reference.x) {
        for (u, v) in a.iter().zip(b) {
            assert!((u - v).abs() < 1e-6, "{u} vs {v}");
        }
    }
    // Explicit methods refuse the mass matrix rather than ignoring it.
    assert!(solve_at(&sys, 0.0, &x0, &times, Options::new(Method::Dopri5)).is_err());
}

#[test]
fn symbolic_jacobian_matches_finite_differences() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/models/pendulum.ron"
    ))
    .unwrap();
    let mut eq = Equations::derive(&BondGraph::from_ron(&text).unwrap()).unwrap();
    let sys = ModelSystem::new(eq.compile().unwrap());
    let x = [0.3, 0.7];
    let mut jac = nalgebra::DMatrix::zeros(2, 2);
    assert!(sys.jacobian(0.0, &x, &mut jac));
    let h = 1e-6;
    for j in 0..2 {
        let (mut up, mut down) = (x, x);
        up[j] += h;
        down[j] -= h;
        let (mut fu, mut fd) = ([0.0; 2], [0.0; 2]);
        sys.rhs(0.0, &up, &mut fu);
        sys.rhs(0.0, &down, &mut fd);
        for i in 0..2 {
            let fdiff = (fu[i] - fd[i]) / (2.0 * h);
            assert!(
                (jac[(i, j)] - fdiff).abs() < 1e-7,
                "J[{i},{j}] = {} vs {fdiff}",
                jac[(i, j)]
            );
        }
    }
}
