//! Property: no input makes reading or deriving a model panic. Random mutations of
//! valid model files (characters inserted, deleted, replaced; lines dropped or
//! repeated) must give a model or an error, never a panic.

use bondgraph::equations::Equations;
use bondgraph::model::BondGraph;
use proptest::prelude::*;

fn example_texts() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/models");
    let mut texts: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect();
    texts.sort();
    texts
}

#[derive(Debug, Clone)]
enum Edit {
    Insert(usize, char),
    Delete(usize),
    Replace(usize, char),
    DropLine(usize),
    RepeatLine(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    let ch = prop::sample::select(vec![
        '(', ')', '"', ',', ':', '{', '}', '[', ']', '0', '-', '^', '*', 'x', ' ', '\n', 'é', '/',
        '.', 'e',
    ]);
    prop_oneof![
        (any::<usize>(), ch.clone()).prop_map(|(i, c)| Edit::Insert(i, c)),
        any::<usize>().prop_map(Edit::Delete),
        (any::<usize>(), ch).prop_map(|(i, c)| Edit::Replace(i, c)),
        any::<usize>().prop_map(Edit::DropLine),
        any::<usize>().prop_map(Edit::RepeatLine),
    ]
}

fn apply(text: &str, edit: &Edit) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    let mut lines: Vec<&str> = text.lines().collect();
    match *edit {
        Edit::Insert(i, c) => chars.insert(i % (chars.len() + 1), c),
        Edit::Delete(i) if !chars.is_empty() => {
            chars.remove(i % chars.len());
        }
        Edit::Replace(i, c) if !chars.is_empty() => {
            let n = chars.len();
            chars[i % n] = c;
        }
        Edit::DropLine(i) if !lines.is_empty() => {
            lines.remove(i % lines.len());
            return lines.join("\n");
        }
        Edit::RepeatLine(i) if !lines.is_empty() => {
            let l = lines[i % lines.len()];
            lines.insert(i % lines.len(), l);
            return lines.join("\n");
        }
        _ => {}
    }
    chars.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn mutated_model_files_never_panic(which in any::<usize>(), edits in prop::collection::vec(edit(), 1..4)) {
        let texts = example_texts();
        let mut text = texts[which % texts.len()].clone();
        for e in &edits {
            text = apply(&text, e);
        }
        if let Ok(model) = BondGraph::from_ron(&text)
            && let Ok(mut eq) = Equations::derive(&model) {
                let _ = eq.to_text();
                let _ = eq.linear_model();
            }
    }

    #[test]
    fn random_text_never_panics(text in "\\PC{0,200}") {
        let _ = BondGraph::from_ron(&text);
    }
}
