//! Property: no scenario file makes reading, checking or locating its errors
//! panic. Random mutations of the paper's scenario files (characters inserted,
//! deleted or replaced; lines dropped or repeated) give a scenario or an error.

use bondgraph::equations::Equations;
use formation::scenario::Scenario;
use formation::source::locate;
use formation::virtual_graph::bond_graph;
use proptest::prelude::*;

fn scenario_texts() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/paper");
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
        '(', ')', '"', ',', ':', '[', ']', '0', '9', '-', '.', 'e', 'x', ' ', '\n', 'é', '/', 'R',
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
    #![proptest_config(ProptestConfig::with_cases(300))]
    #[test]
    fn mutated_scenario_files_never_panic(which in any::<usize>(), edits in prop::collection::vec(edit(), 1..4)) {
        let texts = scenario_texts();
        let mut text = texts[which % texts.len()].clone();
        for e in &edits {
            text = apply(&text, e);
        }
        let Ok(scenario) = Scenario::from_ron(&text) else {
            return Ok(());
        };
        match scenario.formation() {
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
                if let Ok(graph) = bond_graph(&f) {
                    let _ = Equations::derive(&graph);
                }
            }
            Ok(_) => {}
        }
    }
}
