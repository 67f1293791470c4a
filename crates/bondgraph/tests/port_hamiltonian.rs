//! The port-Hamiltonian form at random states: for every model in
//! `examples/models/` and the random bond graphs of the power-balance property,
//! J is skew, R symmetric positive semi-definite, (J − R)∇H + G·u is the
//! derived ẋ and G_yᵀ∇H + D·u the sources' conjugate variables; and on models
//! small enough to derive by hand, the matrices are the hand-derived ones.

mod common;

use std::collections::HashMap;

use bondgraph::equations::{Dissipation, Equations, PortHamiltonian};
use bondgraph::model::BondGraph;
use bondgraph::symbolic::ExprId;
use common::Rng;
use common::random::{ResistorLaws, random_graph};

/// Values of every symbol at one random point: parameters, states, inputs
/// (their expression of `t` when they have one), and the ports (their values).
struct At {
    values: HashMap<ExprId, f64>,
    t: f64,
}

impl At {
    fn random(eq: &Equations, ph: &PortHamiltonian, rng: &mut Rng) -> At {
        let t = rng.uniform(0.0, 5.0);
        let mut at = At {
            values: eq.parameters.iter().map(|(p, v)| (p.symbol, *v)).collect(),
            t,
        };
        for s in &eq.states {
            at.values.insert(s.symbol, rng.uniform(-2.0, 2.0));
        }
        for u in &eq.inputs {
            let v = match u.value {
                Some(e) => at.eval(eq, e),
                None => rng.uniform(-1.0, 1.0),
            };
            at.values.insert(u.symbol, v);
        }
        for p in &ph.ports {
            let v = at.eval(eq, p.value);
            at.values.insert(p.symbol, v);
        }
        at
    }

    fn eval(&self, eq: &Equations, e: ExprId) -> f64 {
        let time = eq.arena.lookup_time();
        eq.arena
            .eval(e, &|s| {
                if Some(s) == time {
                    Some(self.t)
                } else {
                    self.values.get(&s).copied()
                }
            })
            .expect("every leaf has a value")
    }

    fn matrix(&self, eq: &Equations, m: &[Vec<ExprId>]) -> Vec<Vec<f64>> {
        m.iter()
            .map(|row| row.iter().map(|&e| self.eval(eq, e)).collect())
            .collect()
    }
}

/// `m·v` with the sum of the terms' magnitudes, the scale of its rounding.
fn times(m: &[Vec<f64>], v: &[f64]) -> Vec<(f64, f64)> {
    m.iter()
        .map(|row| {
            row.iter().zip(v).fold((0.0, 0.0), |(s, mag), (a, b)| {
                (s + a * b, mag + (a * b).abs())
            })
        })
        .collect()
}

/// Every (row, column) of an n × n matrix.
fn pairs(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).flat_map(move |r| (0..n).map(move |c| (r, c)))
}

/// Checks the form at five random states; `what` names the model in messages.
fn check_form(eq: &Equations, ph: &PortHamiltonian, seed: u64, what: &str) {
    let mut rng = Rng::new(seed);
    for _ in 0..5 {
        let at = At::random(eq, ph, &mut rng);
        let j = at.matrix(eq, &ph.j);
        let n = j.len();
        let scale = |a: f64| a.abs().max(1.0);
        for (r, c) in pairs(n) {
            assert!(
                (j[r][c] + j[c][r]).abs() <= 1e-12 * scale(j[r][c]),
                "{what}: J[{r}][{c}] = {}, J[{c}][{r}] = {}",
                j[r][c],
                j[c][r]
            );
        }
        let grad: Vec<f64> = ph.grad.iter().map(|&g| at.eval(eq, g)).collect();
        let u: Vec<f64> = ph.ports.iter().map(|p| at.values[&p.symbol]).collect();
        let g = at.matrix(eq, &ph.g);
        let mut terms: Vec<Vec<(f64, f64)>> = vec![times(&j, &grad), times(&g, &u)];
        match &ph.dissipation {
            Dissipation::Matrix(r) => {
                let r = at.matrix(eq, r);
                let largest = r.iter().flatten().fold(1.0f64, |m, v| m.max(v.abs()));
                for (a, b) in pairs(n) {
                    assert!(
                        (r[a][b] - r[b][a]).abs() <= 1e-12 * largest,
                        "{what}: R is not symmetric at [{a}][{b}]"
                    );
                }
                let sym = nalgebra::DMatrix::from_fn(n, n, |a, b| r[a][b]);
                for ev in sym.symmetric_eigen().eigenvalues.iter() {
                    assert!(*ev >= -1e-12 * largest, "{what}: R has the eigenvalue {ev}");
                }
                let minus_r: Vec<Vec<f64>> = r
                    .iter()
                    .map(|row| row.iter().map(|v| -v).collect())
                    .collect();
                terms.push(times(&minus_r, &grad));
            }
            Dissipation::Map { g_r, resistors } => {
                let v: Vec<f64> = resistors.iter().map(|r| at.eval(eq, r.output)).collect();
                terms.push(times(&at.matrix(eq, g_r), &v));
            }
        }
        for (i, &rhs) in eq.rhs.iter().enumerate() {
            let derived = at.eval(eq, rhs);
            let (form, magnitude) = terms
                .iter()
                .fold((0.0, 0.0), |(s, m), t| (s + t[i].0, m + t[i].1));
            assert!(
                (form - derived).abs() <= 1e-12 * magnitude.max(derived.abs()).max(1e-300),
                "{what}: d/dt {} is {derived}, the form gives {form}",
                eq.states[i].name
            );
        }
        if let Some((gy, d)) = &ph.output_map {
            let gy_t: Vec<Vec<f64>> = {
                let gy = at.matrix(eq, gy);
                (0..u.len())
                    .map(|c| gy.iter().map(|row| row[c]).collect())
                    .collect()
            };
            let (a, b) = (times(&gy_t, &grad), times(&at.matrix(eq, d), &u));
            for (k, p) in ph.ports.iter().enumerate() {
                let y = at.eval(eq, p.output);
                let (form, magnitude) = (a[k].0 + b[k].0, a[k].1 + b[k].1);
                assert!(
                    (form - y).abs() <= 1e-12 * magnitude.max(y.abs()).max(1e-300),
                    "{what}: y of {} is {y}, the form gives {form}",
                    p.element
                );
            }
        }
    }
}

fn example_models() -> Vec<(String, BondGraph)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/models");
    let mut models: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    models.sort();
    models
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            let g = BondGraph::from_ron(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            (p.display().to_string(), g)
        })
        .collect()
}

#[test]
fn every_example_model_has_a_port_hamiltonian_form_that_reproduces_its_equations() {
    let models = example_models();
    assert!(models.len() >= 7);
    for (i, (path, g)) in models.iter().enumerate() {
        let mut eq = Equations::derive(g).unwrap();
        let ph = eq
            .port_hamiltonian(g)
            .unwrap_or_else(|e| panic!("{path}: {e}"));
        check_form(&eq, &ph, 100 + i as u64, path);
    }
}

#[test]
fn random_bond_graphs_have_port_hamiltonian_forms_that_reproduce_their_equations() {
    let (mut checked, mut with_derivative, mut with_gyrators) = (0, 0, 0);
    for seed in 0..400 {
        let g = random_graph(seed, ResistorLaws::Linear);
        let Ok(mut eq) = Equations::derive(&g) else {
            continue;
        };
        if eq.states.is_empty() {
            continue;
        }
        match eq.port_hamiltonian(&g) {
            Ok(ph) => {
                check_form(&eq, &ph, 5000 + seed, &format!("seed {seed}"));
                checked += 1;
                with_derivative += usize::from(!eq.causality.derivative.is_empty());
                with_gyrators += usize::from(g.elements().any(|(_, e)| e.kind.type_name() == "GY"));
            }
            // Implicit equations, and derivative causality beyond what is
            // eliminated symbolically, have no form: they must say so.
            Err(e) => assert!(
                e.to_string().starts_with("no port-Hamiltonian form"),
                "seed {seed}: {e}"
            ),
        }
    }
    assert!(checked >= 150, "only {checked} forms checked");
    assert!(
        with_derivative >= 3,
        "only {with_derivative} with derivative causality"
    );
    assert!(with_gyrators >= 20, "only {with_gyrators} with gyrators");
}

fn load(name: &str) -> (BondGraph, Equations, PortHamiltonian) {
    let path = format!(
        "{}/../../examples/models/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    let g = BondGraph::from_ron(&std::fs::read_to_string(path).unwrap()).unwrap();
    let mut eq = Equations::derive(&g).unwrap();
    let ph = eq.port_hamiltonian(&g).unwrap();
    (g, eq, ph)
}

fn assert_matrix(got: &[Vec<f64>], expected: &[&[f64]], what: &str) {
    assert_eq!(got.len(), expected.len(), "{what}: rows");
    for (r, (a, b)) in got.iter().zip(expected).enumerate() {
        assert_eq!(a.len(), b.len(), "{what}: columns");
        for (c, (x, y)) in a.iter().zip(b.iter()).enumerate() {
            assert!(
                (x - y).abs() <= 1e-12 * y.abs().max(1.0),
                "{what}[{r}][{c}] = {x}, expected {y}"
            );
        }
    }
}

/// Series RLC, by hand: with ∇H = (p/L, q/C) (the current and the capacitor
/// voltage), the loop's voltages sum to ṗ = V − R·i − v_C and q̇ = i, so
/// J = [[0, −1], [1, 0]], R = [[R, 0], [0, 0]], G = (1, 0)ᵀ and y = i.
#[test]
fn series_rlc_matrices_are_the_hand_derived_ones() {
    let (_, eq, ph) = load("series-rlc.ron");
    let names: Vec<&str> = eq.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["p_inductor", "q_capacitor"]);
    let mut rng = Rng::new(3);
    let at = At::random(&eq, &ph, &mut rng);
    assert_matrix(&at.matrix(&eq, &ph.j), &[&[0.0, -1.0], &[1.0, 0.0]], "J");
    let Dissipation::Matrix(r) = &ph.dissipation else {
        panic!("linear resistors give a matrix")
    };
    assert_matrix(&at.matrix(&eq, r), &[&[10.0, 0.0], &[0.0, 0.0]], "R");
    assert_matrix(&at.matrix(&eq, &ph.g), &[&[1.0], &[0.0]], "G");
    let (gy, d) = ph.output_map.as_ref().unwrap();
    assert_matrix(&at.matrix(&eq, gy), &[&[1.0], &[0.0]], "G_y");
    assert_matrix(&at.matrix(&eq, d), &[&[0.0]], "D");
    let q_hessian = at.matrix(&eq, ph.hessian.as_ref().unwrap());
    assert_matrix(&q_hessian, &[&[1.0 / 0.1, 0.0], &[0.0, 1.0 / 1e-3]], "Q");
}

/// The pendulum's H = p²/(2ml²) + m·g·l·(1 − cos θ), its gradient the angular
/// velocity and the gravity moment; the pivot's friction c is R.
#[test]
fn pendulum_energy_integrates_its_gravity_law() {
    let (_, eq, ph) = load("pendulum.ron");
    let (m, g, l, c) = (1.0, 9.81, 0.5, 0.05);
    let mut rng = Rng::new(4);
    for _ in 0..10 {
        let at = At::random(&eq, &ph, &mut rng);
        let p = at.values[&eq.state("p_inertia").unwrap().symbol];
        let th = at.values[&eq.state("q_gravity").unwrap().symbol];
        let h = p * p / (2.0 * m * l * l) + m * g * l * (1.0 - th.cos());
        assert!((at.eval(&eq, ph.hamiltonian) - h).abs() <= 1e-12 * h.max(1.0));
        let grad: Vec<f64> = ph.grad.iter().map(|&e| at.eval(&eq, e)).collect();
        assert!((grad[0] - p / (m * l * l)).abs() <= 1e-12);
        assert!((grad[1] - m * g * l * th.sin()).abs() <= 1e-12);
        let Dissipation::Matrix(r) = &ph.dissipation else {
            panic!("a linear pivot")
        };
        assert_matrix(&at.matrix(&eq, r), &[&[c, 0.0], &[0.0, 0.0]], "R");
    }
    assert!(ph.hessian.is_none(), "H is not quadratic");
}

/// Two masses on one velocity: H = ½(m1 + m2)·v² with v = p_front/m1, so
/// ∇H = (m1 + m2)/m1²·p_front, and ṗ_front = m1/(m1 + m2)·(F − b·v): with
/// M = A·Q⁻¹, R = b·m1²/(m1 + m2)² and G = m1/(m1 + m2).
#[test]
fn derivative_causality_is_eliminated_into_the_form() {
    let (_, eq, ph) = load("two-rigid-masses.ron");
    let (m1, m2, b) = (1.0, 3.0, 0.5);
    let mut rng = Rng::new(5);
    let at = At::random(&eq, &ph, &mut rng);
    let Dissipation::Matrix(r) = &ph.dissipation else {
        panic!("a linear drag")
    };
    let s = m1 + m2;
    assert_matrix(&at.matrix(&eq, r), &[&[b * m1 * m1 / (s * s)]], "R");
    assert_matrix(&at.matrix(&eq, &ph.g), &[&[m1 / s]], "G");
    assert_matrix(
        &at.matrix(&eq, ph.hessian.as_ref().unwrap()),
        &[&[s / (m1 * m1)]],
        "Q",
    );
}

/// A nonlinear damper (e = b·f³) is a resistive port: its column of G_R is
/// minus the mass's row, and the form still reproduces ẋ.
#[test]
fn nonlinear_resistors_become_a_dissipation_map() {
    use bondgraph::model::{ElementKind, RLaw};
    let mut g = BondGraph::new("cubic damper");
    g.parameter("m", 2.0).unwrap();
    g.parameter("k", 5.0).unwrap();
    g.parameter("b", 0.7).unwrap();
    g.input("F", Some("sin(t)")).unwrap();
    g.add("force", ElementKind::se("F")).unwrap();
    g.add("v", ElementKind::One).unwrap();
    g.add("mass", ElementKind::inertance("m")).unwrap();
    g.add("spring", ElementKind::stiffness("k")).unwrap();
    g.add("damper", ElementKind::R(RLaw::Effort("b*f^3".into())))
        .unwrap();
    for (a, b) in [
        ("force", "v"),
        ("v", "mass"),
        ("v", "spring"),
        ("v", "damper"),
    ] {
        g.bond(a, b).unwrap();
    }
    let mut eq = Equations::derive(&g).unwrap();
    let ph = eq.port_hamiltonian(&g).unwrap();
    let Dissipation::Map { g_r, resistors } = &ph.dissipation else {
        panic!("a cubic damper is not a matrix")
    };
    assert_eq!(resistors.len(), 1);
    let mut rng = Rng::new(6);
    let at = At::random(&eq, &ph, &mut rng);
    assert_matrix(&at.matrix(&eq, g_r), &[&[-1.0], &[0.0]], "G_R");
    let p = at.values[&eq.state("p_mass").unwrap().symbol];
    let w = at.eval(&eq, resistors[0].input);
    assert!(
        (w - p / 2.0).abs() <= 1e-12,
        "the damper's input is the velocity"
    );
    let v = at.eval(&eq, resistors[0].output);
    assert!((v - 0.7 * w.powi(3)).abs() <= 1e-12);
    check_form(&eq, &ph, 7, "cubic damper");
}
