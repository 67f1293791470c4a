//! Random well-posed (mostly) bond graphs for property tests.

use bondgraph::model::{BondGraph, ElementKind, Law, RLaw};

use super::Rng;

/// Which resistor laws a random graph uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ResistorLaws {
    /// `Resistance(k)` only: every equation stays explicit and linear in the resistors.
    Linear,
    /// Every law form, linear and odd-power: `Resistance`, `Effort`, `Flow`, `Both`.
    Mixed,
}

/// A resistor with parameter `k`, in one of the law forms `resistors` allows.
fn resistor(k: &str, resistors: ResistorLaws, rng: &mut Rng) -> ElementKind {
    if resistors == ResistorLaws::Linear {
        return ElementKind::resistance(k);
    }
    let law = |text: String| Law::from(text.as_str());
    let cubic = rng.uniform(0.0, 1.0) < 0.5;
    ElementKind::R(match pick(rng, 4) {
        0 => RLaw::Resistance(law(k.to_string())),
        1 if cubic => RLaw::Effort(law(format!("{k} * f^3"))),
        1 => RLaw::Effort(law(format!("{k} * f"))),
        2 if cubic => RLaw::Flow(law(format!("{k} * e^3"))),
        2 => RLaw::Flow(law(format!("e / {k}"))),
        _ => RLaw::Both {
            effort: law(format!("{k} * f")),
            flow: law(format!("e / {k}")),
        },
    })
}

fn pick(rng: &mut Rng, n: usize) -> usize {
    (rng.uniform(0.0, n as f64) as usize).min(n - 1)
}

/// A random bond graph: a tree of junctions joined by bonds, TFs or GYs, sometimes
/// one extra link closing a loop, each junction carrying storage, resistors (with
/// the laws `resistors` allows) and, here and there, a source driven by a sine of
/// time.
pub fn random_graph(seed: u64, resistors: ResistorLaws) -> BondGraph {
    let mut rng = Rng::new(seed);
    let mut g = BondGraph::new(&format!("random {seed}"));
    let mut next_param = 0;
    let mut param = |g: &mut BondGraph, rng: &mut Rng| {
        next_param += 1;
        let name = format!("k{next_param}");
        g.parameter(&name, rng.uniform(0.5, 2.0)).unwrap();
        name
    };
    let n_junctions = 2 + pick(&mut rng, 4);
    for j in 0..n_junctions {
        let kind = if rng.uniform(0.0, 1.0) < 0.5 {
            ElementKind::Zero
        } else {
            ElementKind::One
        };
        g.add(&format!("j{j}"), kind).unwrap();
    }
    let mut link = |g: &mut BondGraph, rng: &mut Rng, a: usize, b: usize, tag: &str| {
        let (a, b) = (format!("j{a}"), format!("j{b}"));
        let roll = rng.uniform(0.0, 1.0);
        if roll < 0.6 {
            g.bond(&a, &b).unwrap();
        } else {
            let m = param(g, rng);
            let name = format!("two_port{tag}");
            let kind = if roll < 0.8 {
                ElementKind::tf(&m)
            } else {
                ElementKind::gy(&m)
            };
            g.add(&name, kind).unwrap();
            g.bond(&a, &name).unwrap();
            g.bond(&name, &b).unwrap();
        }
    };
    for j in 1..n_junctions {
        let parent = pick(&mut rng, j);
        link(&mut g, &mut rng, parent, j, &j.to_string());
    }
    if n_junctions > 2 && rng.uniform(0.0, 1.0) < 0.3 {
        let a = pick(&mut rng, n_junctions);
        let b = (a + 1 + pick(&mut rng, n_junctions - 1)) % n_junctions;
        link(&mut g, &mut rng, a, b, "_extra");
    }
    let mut sources = 0;
    let mut count = 0;
    for j in 0..n_junctions {
        let junction = format!("j{j}");
        for _ in 0..1 + pick(&mut rng, 3) {
            count += 1;
            let name = format!("e{count}");
            let roll = rng.uniform(0.0, 1.0);
            if roll < 0.15 && sources < 2 {
                sources += 1;
                let u = format!("u{sources}");
                let (amp, w) = (rng.uniform(0.5, 2.0), rng.uniform(0.5, 3.0));
                g.input(&u, Some(&format!("{amp}*sin({w}*t) + 0.3")))
                    .unwrap();
                let kind = if rng.uniform(0.0, 1.0) < 0.5 {
                    ElementKind::se(&u)
                } else {
                    ElementKind::sf(&u)
                };
                g.add(&name, kind).unwrap();
                g.bond(&name, &junction).unwrap();
                continue;
            }
            let p = param(&mut g, &mut rng);
            let kind = match pick(&mut rng, 4) {
                0 => ElementKind::compliance(&p),
                1 => ElementKind::stiffness(&p),
                2 => ElementKind::inertance(&p),
                _ => resistor(&p, resistors, &mut rng),
            };
            g.add(&name, kind).unwrap();
            g.bond(&junction, &name).unwrap();
        }
    }
    g
}
