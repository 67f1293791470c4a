//! Property: no scenario file makes reading, checking, locating its errors,
//! deriving its bond graph or reading its control laws panic. Random mutations of the paper's scenario files (characters inserted,
//! deleted or replaced; lines dropped or repeated) give a scenario or an error.

use bondgraph::equations::Equations;
use formation::laws::Laws;
use formation::scenario::Scenario;
use formation::source::locate;
use formation::virtual_graph::bond_graph;
use proptest::prelude::*;

#[path = "../../../tests/support/mutation.rs"]
mod mutation;
use mutation::{edit, mutate, texts_in};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn mutated_scenario_files_never_panic(which in any::<usize>(), edits in prop::collection::vec(edit(), 1..4)) {
        let texts = texts_in(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper"));
        let text = mutate(&texts[which % texts.len()], &edits);
        let Ok(scenario) = Scenario::from_ron(&text) else {
            return Ok(());
        };
        match scenario.formation().and_then(|f| scenario.output_times().map(|_| f)) {
            Err(e) => {
                if let Some((line, column)) = locate(&text, &e) {
                    // A position is always inside the file.
                    let shown = text.lines().nth(line - 1).unwrap_or("");
                    prop_assert!(column <= shown.chars().count() + 1, "{line}:{column} of {text}");
                }
            }
            // Small formations are also built and derived (large ones would
            // only make the test slow).
            Ok(f) if f.topology.robots.len() <= 50 => {
                // ... and every robot's law is read from the equations.
                if let Ok(graph) = bond_graph(&f)
                    && let Ok(eq) = Equations::derive(&graph)
                {
                    let _ = Laws::from_equations(&f, &graph, eq);
                }
            }
            Ok(_) => {}
        }
    }
}
