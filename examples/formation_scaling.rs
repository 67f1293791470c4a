//! How the whole path grows with the formation: pyramids of 10, 30 and 100 levels
//! (55, 465 and 5 050 robots) under strategy 1 (the paper's link gains, the
//! obstacle spring on every robot, the leader tracking its minimum-jerk path),
//! 30 s each. Dormand–Prince at rtol = atol = 1e-6 (the paper runs use 1e-9; at
//! this size the looser tolerance keeps the run short).
//!
//! Each size runs twice: with the scenario's friction b_r = 1 N·s/m, and with
//! b_r = 12 N·s/m, just above the least friction at which a unidirectional link
//! amplifies no frequency of its partner's motion (`formation::cascade`). With
//! b_r = 1 every level amplifies the one before it, so the far levels of a deep
//! pyramid fly apart: the column `shape` (largest |l − l₀| at the end) shows it,
//! and the step count of such a run is the cost of following that blow-up.
//!
//! `rodas4` among the arguments integrates with Rodas4 instead (its stage
//! matrices kept in the Jacobian's sparsity pattern, so memory stays linear in
//! the robots), and `stable` runs only the string-stable friction.
//!
//!     cargo run --release --example formation_scaling [-- LEVELS... [rodas4] [stable]]

#![allow(clippy::print_stdout)] // an example that reports its measurements

use formation::cascade;
use formation::metrics::Metrics;
use formation::scenario::{FormationSpec, MethodSpec, Scenario};

/// The scenario's own friction, and one that makes the cascade string-stable.
const FRICTIONS: [(f64, &str); 2] = [
    (1.0, "the scenario's friction"),
    (12.0, "string-stable friction"),
];

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let levels: Vec<u32> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let method = match args.iter().any(|a| a == "rodas4") {
        true => MethodSpec::Rodas4,
        false => MethodSpec::Dopri5,
    };
    let frictions = match args.iter().any(|a| a == "stable") {
        true => &FRICTIONS[1..],
        false => &FRICTIONS[..],
    };
    let levels = if levels.is_empty() {
        vec![10, 30, 100]
    } else {
        levels
    };
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper/s1.ron"
    ))
    .unwrap();
    let base = Scenario::from_ron(&text).unwrap();
    let deepest = match &base.formation {
        FormationSpec::Pyramid { gains, .. } => gains.last().copied(),
        FormationSpec::Explicit { .. } => None,
    }
    .expect("the S1 pyramid has gains");
    println!(
        "least string-stable friction for the deepest links (k = {}, b = {}): {:.2} N·s/m",
        deepest.k,
        deepest.b,
        cascade::string_stable_friction(base.mass, deepest.k, deepest.b)
    );
    println!("integrator: {method:?}");
    for &(friction, why) in frictions {
        println!(
            "b_r = {friction} N·s/m ({why}): each level amplifies by up to {:.3}",
            cascade::peak_gain(base.mass, deepest.k, deepest.b, friction)
        );
        println!(
            "levels robots  links  states   build(s)  derive(s) compile(s) simulate(s) total(s)  steps rejected  shape(m)"
        );
        let mut previous: Option<(usize, f64)> = None;
        for &l in &levels {
            let mut s = base.clone();
            if let FormationSpec::Pyramid { levels, .. } = &mut s.formation {
                *levels = l;
            }
            s.friction = friction;
            s.solver.method = method;
            s.solver.rtol = 1e-6;
            s.solver.atol = 1e-6;
            s.output_step = 1.0;
            let links = s.topology().unwrap().links.len();
            let run = match formation::run::run(&s) {
                Ok(r) => r,
                Err(e) => {
                    println!("{l:>6}: {e}");
                    continue;
                }
            };
            let shape = Metrics::of(&run).unwrap().final_shape_error;
            let t = run.timings;
            let total = t.build + t.derive + t.compile + t.simulate;
            println!(
                "{l:>6} {:>6} {links:>6} {:>7} {:>10.4} {:>10.4} {:>10.4} {:>11.4} {:>8.3} {:>6} {:>8} {shape:>9.3e}",
                run.robots.len(),
                run.states,
                t.build,
                t.derive,
                t.compile,
                t.simulate,
                total,
                run.stats.steps,
                run.stats.rejected
            );
            if let Some((links0, total0)) = previous {
                println!(
                    "       links x{:.1} -> total time x{:.1}",
                    links as f64 / links0 as f64,
                    total / total0
                );
            }
            previous = Some((links, total));
        }
    }
}
