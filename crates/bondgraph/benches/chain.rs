//! The N-mass chain: each mass tied to the previous one by a spring and a damper in
//! parallel, the first to the ground, a force on the last.
//!
//! - `derive/N`: build the bond graph, assign causality, derive the equations, for
//!   N = 40 (80 states), 1 000 and 10 000. Peers on this chain (figures from the
//!   issue): BondGraphTools 107 s and the Python `bondgraph` package 58 s at N = 40.
//! - `derive-composed/10000`: the chain of 10 000 instances of one stage
//!   component (a mass with the spring and damper that tie it to what is
//!   before it: a fixed wall for the first), flattened and derived, against
//!   `derive-composed/flat-10000`, the same graph built element by element.
//! - `rhs/*`: one evaluation of the compiled right-hand side at N = 1 000 against a
//!   hand-written Rust function of the same chain.

use std::hint::black_box;

use std::sync::Arc;

use bondgraph::equations::Equations;
use bondgraph::model::compose::{Component, Power};
use bondgraph::model::{BondGraph, ElementKind};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};

const M: f64 = 1.0;
const K: f64 = 4.0;
const B: f64 = 0.5;
const F: f64 = 1.0;

fn chain(n: usize) -> BondGraph {
    build_chain(n, false)
}

/// The same chain with the elements added masses first, so the states come as
/// p₁ … p_N, q₁ … q_N.
fn chain_grouped(n: usize) -> BondGraph {
    build_chain(n, true)
}

fn build_chain(n: usize, masses_first: bool) -> BondGraph {
    let mut g = BondGraph::new("chain");
    g.parameter("m", M).unwrap();
    g.parameter("k", K).unwrap();
    g.parameter("b", B).unwrap();
    g.input("F", Some("1")).unwrap();
    let mass = |g: &mut BondGraph, i: usize| {
        let v = format!("v{i}");
        g.add(&v, ElementKind::One).unwrap();
        g.add(&format!("mass{i}"), ElementKind::inertance("m"))
            .unwrap();
        g.bond(&v, &format!("mass{i}")).unwrap();
    };
    // The spring and damper share the relative velocity of their two ends.
    let link = |g: &mut BondGraph, i: usize| {
        let v = format!("v{i}");
        let rel = if i == 1 {
            v.clone()
        } else {
            let (node, rel) = (format!("n{i}"), format!("r{i}"));
            g.add(&node, ElementKind::Zero).unwrap();
            g.add(&rel, ElementKind::One).unwrap();
            g.bond(&format!("v{}", i - 1), &node).unwrap();
            g.bond(&node, &v).unwrap();
            g.bond(&node, &rel).unwrap();
            rel
        };
        g.add(&format!("spring{i}"), ElementKind::stiffness("k"))
            .unwrap();
        g.add(&format!("damper{i}"), ElementKind::resistance("b"))
            .unwrap();
        g.bond(&rel, &format!("spring{i}")).unwrap();
        g.bond(&rel, &format!("damper{i}")).unwrap();
    };
    if masses_first {
        (1..=n).for_each(|i| mass(&mut g, i));
        (1..=n).for_each(|i| link(&mut g, i));
    } else {
        for i in 1..=n {
            mass(&mut g, i);
            link(&mut g, i);
        }
    }
    g.add("force", ElementKind::se("F")).unwrap();
    g.bond("force", &format!("v{n}")).unwrap();
    g
}

/// One stage of the composed chain: the mass's 1-junction `v`, and the spring
/// and damper on the relative velocity `base − v` (a 0-junction and a
/// 1-junction), with the gains of the model bound by expression.
fn stage() -> Arc<Component> {
    let mut body = BondGraph::new("stage");
    for p in ["m", "k", "b"] {
        body.parameter(p, 1.0).unwrap();
    }
    body.add("link", ElementKind::Zero).unwrap();
    body.add("rel", ElementKind::One).unwrap();
    body.add("spring", ElementKind::stiffness("k")).unwrap();
    body.add("damper", ElementKind::resistance("b")).unwrap();
    body.add("v", ElementKind::One).unwrap();
    body.add("mass", ElementKind::inertance("m")).unwrap();
    for (from, to) in [
        ("link", "rel"),
        ("rel", "spring"),
        ("rel", "damper"),
        ("link", "v"),
        ("v", "mass"),
    ] {
        body.bond(from, to).unwrap();
    }
    let mut stage = Component::new(body);
    stage.port("base", "link", Power::In).unwrap();
    stage.port("load", "v", Power::Out).unwrap();
    Arc::new(stage)
}

/// The model around the stages: the gains, the force and the wall.
fn chain_ends(name: &str) -> BondGraph {
    let mut g = BondGraph::new(name);
    g.parameter("m", M).unwrap();
    g.parameter("k", K).unwrap();
    g.parameter("b", B).unwrap();
    g.input("F", Some("1")).unwrap();
    g.add("wall", ElementKind::sf("0")).unwrap();
    g.add("end", ElementKind::One).unwrap();
    g.add("force", ElementKind::se("F")).unwrap();
    g.bond("force", "end").unwrap();
    g
}

/// The chain of `n` instances of [`stage`].
fn composed_chain(n: usize, stage: &Arc<Component>) -> BondGraph {
    let mut model = Component::new(chain_ends("chain of stages"));
    for i in 1..=n {
        let s = model.instance(&format!("s{i}"), stage).unwrap();
        for p in ["m", "k", "b"] {
            s.set(p, p).unwrap();
        }
        let before = match i {
            1 => "wall".to_string(),
            _ => format!("s{}.load", i - 1),
        };
        model.connect(&before, &format!("s{i}.base")).unwrap();
    }
    model.connect(&format!("s{n}.load"), "end").unwrap();
    model.flatten().unwrap()
}

/// The graph [`composed_chain`] flattens to, built element by element.
fn composed_chain_flat(n: usize) -> BondGraph {
    let mut g = chain_ends("chain of stages");
    for i in 1..=n {
        let name = |part: &str| format!("s{i}_{part}");
        g.add(&name("link"), ElementKind::Zero).unwrap();
        g.add(&name("rel"), ElementKind::One).unwrap();
        g.add(&name("spring"), ElementKind::stiffness("k")).unwrap();
        g.add(&name("damper"), ElementKind::resistance("b"))
            .unwrap();
        g.add(&name("v"), ElementKind::One).unwrap();
        g.add(&name("mass"), ElementKind::inertance("m")).unwrap();
        for (from, to) in [
            ("link", "rel"),
            ("rel", "spring"),
            ("rel", "damper"),
            ("link", "v"),
            ("v", "mass"),
        ] {
            g.bond(&name(from), &name(to)).unwrap();
        }
    }
    // The bonds between the stages come last, as flattening adds them.
    for i in 1..=n {
        let before = match i {
            1 => "wall".to_string(),
            _ => format!("s{}_v", i - 1),
        };
        g.bond(&before, &format!("s{i}_link")).unwrap();
    }
    g.bond(&format!("s{n}_v"), "end").unwrap();
    g
}

fn bench_derive_composed(c: &mut Criterion) {
    let n = 10_000;
    let stage = stage();
    // Both derive to the same equations.
    let composed = Equations::derive(&composed_chain(n, &stage)).unwrap();
    let flat = Equations::derive(&composed_chain_flat(n)).unwrap();
    assert_eq!(composed.to_text(), flat.to_text());
    let mut group = c.benchmark_group("derive-composed");
    group.sample_size(10);
    group.bench_function(BenchmarkId::from_parameter(n), |bench| {
        bench.iter(|| black_box(Equations::derive(&composed_chain(n, &stage)).unwrap()))
    });
    group.bench_function(BenchmarkId::new("flat", n), |bench| {
        bench.iter(|| black_box(Equations::derive(&composed_chain_flat(n)).unwrap()))
    });
    group.finish();
}

/// The same chain by hand, states ordered as the derivation orders them:
/// per mass i, p_mass_i then q_spring_i.
fn hand_rhs(x: &[f64], dx: &mut [f64]) {
    let n = x.len() / 2;
    let v = |i: usize| x[2 * i] / M;
    // Force of link i on mass i (minus that on mass i−1) and its elongation rate.
    // Link 0 ties mass 0 to the ground and is compressed by its velocity.
    let link = |i: usize| {
        if i == 0 {
            (-(K * x[1] + B * v(0)), v(0))
        } else {
            let rel = v(i - 1) - v(i);
            (K * x[2 * i + 1] + B * rel, rel)
        }
    };
    let mut next = link(0);
    for i in 0..n {
        let (here, rel) = next;
        let pulled = if i + 1 < n {
            next = link(i + 1);
            next.0
        } else {
            -F
        };
        dx[2 * i] = here - pulled;
        dx[2 * i + 1] = rel;
    }
}

fn bench_derive(c: &mut Criterion) {
    let mut group = c.benchmark_group("derive");
    group.sample_size(10);
    for n in [40, 1_000, 10_000] {
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, &n| {
            bench.iter(|| {
                let g = chain(n);
                black_box(Equations::derive(&g).unwrap())
            })
        });
    }
    group.finish();
}

fn bench_rhs(c: &mut Criterion) {
    let n = 1_000;
    let mut eq = Equations::derive(&chain(n)).unwrap();
    // States come as p_mass_i, q_spring_i in element order.
    let names: Vec<&str> = eq.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names[0], "p_mass1");
    assert_eq!(names[1], "q_spring1");
    let mut compiled = eq.compile().unwrap();
    let x: Vec<f64> = (0..2 * n)
        .map(|i| ((i * 7919) % 1000) as f64 / 500.0 - 1.0)
        .collect();
    let (mut a, mut b) = (vec![0.0; 2 * n], vec![0.0; 2 * n]);
    compiled.rhs(0.0, &x, &mut a).unwrap();
    hand_rhs(&x, &mut b);
    for (i, (p, q)) in a.iter().zip(&b).enumerate() {
        assert!(
            (p - q).abs() <= 1e-12 * p.abs().max(1.0),
            "state {i}: {p} vs {q}"
        );
    }
    let mut group = c.benchmark_group("rhs");
    group.bench_function("compiled/1000", |bench| {
        bench.iter(|| compiled.rhs(0.0, black_box(&x), &mut a).unwrap())
    });
    group.bench_function("hand-written/1000", |bench| {
        bench.iter(|| hand_rhs(black_box(&x), &mut b))
    });
    // The same chain with its states grouped by kind, for comparison.
    let mut grouped = Equations::derive(&chain_grouped(n)).unwrap();
    let mut grouped = grouped.compile().unwrap();
    group.bench_function("compiled-grouped/1000", |bench| {
        bench.iter(|| grouped.rhs(0.0, black_box(&x), &mut a).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench_derive, bench_derive_composed, bench_rhs);
criterion_main!(benches);
