//! Random edits of a text file, for the properties that no mutated input makes
//! bondkit panic (shared by the crates' `no_panic` tests through `#[path]`).

use proptest::prelude::*;

/// One edit of a text: a character inserted, deleted or replaced, a line
/// dropped or repeated (positions taken modulo the text's length).
#[derive(Debug, Clone)]
pub enum Edit {
    Insert(usize, char),
    Delete(usize),
    Replace(usize, char),
    DropLine(usize),
    RepeatLine(usize),
}

/// An edit with characters that matter to RON and to expressions.
pub fn edit() -> impl Strategy<Value = Edit> {
    let ch = prop::sample::select(vec![
        '(', ')', '"', ',', ':', '{', '}', '[', ']', '0', '-', '^', '*', 'x', ' ', '\n', 'é', '/',
        '.', 'e', '9', 'R',
    ]);
    prop_oneof![
        (any::<usize>(), ch.clone()).prop_map(|(i, c)| Edit::Insert(i, c)),
        any::<usize>().prop_map(Edit::Delete),
        (any::<usize>(), ch).prop_map(|(i, c)| Edit::Replace(i, c)),
        any::<usize>().prop_map(Edit::DropLine),
        any::<usize>().prop_map(Edit::RepeatLine),
    ]
}

/// The text after the edit.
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

/// The texts of the files in `dir`, sorted.
pub fn texts_in(dir: &std::path::Path) -> Vec<String> {
    let mut texts: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| std::fs::read_to_string(e.unwrap().path()).unwrap())
        .collect();
    texts.sort();
    texts
}

/// `text` after each of `edits` in turn.
pub fn mutate(text: &str, edits: &[Edit]) -> String {
    edits.iter().fold(text.to_string(), |t, e| apply(&t, e))
}
