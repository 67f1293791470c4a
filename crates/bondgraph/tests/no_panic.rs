//! Property: no input makes reading, deriving or solving a model for its
//! equilibrium panic. Random mutations of valid model files (characters inserted,
//! deleted, replaced; lines dropped or repeated) must give a model or an error,
//! never a panic.

use bondgraph::equations::Equations;
use bondgraph::model::BondGraph;
use proptest::prelude::*;

#[path = "../../../tests/support/mutation.rs"]
mod mutation;
use mutation::{edit, mutate, texts_in};

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn mutated_model_files_never_panic(which in any::<usize>(), edits in prop::collection::vec(edit(), 1..4)) {
        let texts = texts_in(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/models"));
        let text = mutate(&texts[which % texts.len()], &edits);
        if let Ok(model) = BondGraph::from_ron(&text)
            && let Ok(mut eq) = Equations::derive(&model) {
                let _ = eq.to_text();
                let _ = eq.linear_model();
                let guess = eq.initial_state();
                let _ = eq.equilibrium(&std::collections::HashMap::new(), 0.0, &guess);
            }
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        let _ = BondGraph::from_ron(&text);
    }
}
