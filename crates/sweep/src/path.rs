//! Name paths: `formation.gains[1].k`, `obstacles[0].center`, `field.law.gain`.
//!
//! A path addresses a value of a scenario's *serde form* (a `serde_json::Value`
//! tree: structs are objects, lists and tuples arrays, an enum variant with
//! fields an object of one key, the variant's name). So every field of every
//! scenario type has a path without code of its own, and a field added to the
//! format tomorrow can be swept the day it lands. An enum's variant is looked
//! through: `formation.levels` reaches `levels` inside `Pyramid(...)`, as the
//! file spells it; `formation.Pyramid.levels` says the same explicitly.

use std::fmt;

use serde_json::Value;

use crate::error::{Error, Result};

/// One step of a path.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Step {
    /// A field of a struct: `.name`.
    Field(String),
    /// An entry of a list or tuple: `[i]`.
    Index(usize),
}

/// A parsed name path.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NamePath {
    text: String,
    steps: Vec<Step>,
}

impl fmt::Display for NamePath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl NamePath {
    /// Parses `name(.name | [index])*`, where a name is a Rust identifier.
    ///
    /// # Errors
    /// [`Error::BadPath`] saying where the text stops being a path.
    pub fn parse(text: &str) -> Result<NamePath> {
        let bad = |message: String| Error::BadPath {
            path: text.to_string(),
            message,
        };
        let mut steps = Vec::new();
        let mut rest = text;
        let mut expect_name = true;
        while !rest.is_empty() || expect_name {
            let at = text.len() - rest.len();
            if expect_name {
                let end = rest
                    .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                let name = &rest[..end];
                if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit()) {
                    return Err(bad(format!(
                        "expected a field name at character {}",
                        at + 1
                    )));
                }
                steps.push(Step::Field(name.to_string()));
                rest = &rest[end..];
                expect_name = false;
            } else if let Some(after) = rest.strip_prefix('.') {
                rest = after;
                expect_name = true;
            } else if let Some(after) = rest.strip_prefix('[') {
                let close = after
                    .find(']')
                    .ok_or_else(|| bad(format!("`[` at character {} is not closed", at + 1)))?;
                let index = after[..close].trim().parse().map_err(|_| {
                    bad(format!(
                        "`[{}]` is not an index (a whole number from 0)",
                        &after[..close]
                    ))
                })?;
                steps.push(Step::Index(index));
                rest = &after[close + 1..];
            } else {
                return Err(bad(format!(
                    "expected `.` or `[` at character {}, found `{}`",
                    at + 1,
                    rest.chars().next().unwrap_or(' ')
                )));
            }
        }
        Ok(NamePath {
            text: text.to_string(),
            steps,
        })
    }

    /// The path as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Replaces the value the path addresses in `root` by `value`.
    ///
    /// # Errors
    /// [`Error::BadPath`] naming the part of the path that does not exist (a field
    /// the struct has not, an index past the end, a value that is empty in the
    /// base scenario), with what is there instead.
    pub fn set(&self, root: &mut Value, value: Value) -> Result<()> {
        *self.slot(root)? = value;
        Ok(())
    }

    /// The value the path addresses in `root`.
    ///
    /// # Errors
    /// As [`NamePath::set`].
    pub fn get(&self, root: &Value) -> Result<Value> {
        let mut copy = root.clone();
        self.slot(&mut copy).map(|v| v.take())
    }

    fn slot<'a>(&self, root: &'a mut Value) -> Result<&'a mut Value> {
        let mut here = root;
        for (walked, step) in self.steps.iter().enumerate() {
            here = through_variant(here, step);
            if let Some(message) = missing(here, step) {
                return Err(Error::BadPath {
                    path: self.text.clone(),
                    message: format!("{}{message}", self.prefix(walked)),
                });
            }
            here = match (step, here) {
                (Step::Field(name), Value::Object(map)) => &mut map[name.as_str()],
                (Step::Index(i), Value::Array(list)) => &mut list[*i],
                _ => unreachable!("`missing` has refused every other pair"),
            };
        }
        Ok(here)
    }

    /// How the first `steps` steps read, as the start of an error message.
    fn prefix(&self, steps: usize) -> String {
        if steps == 0 {
            return "the scenario ".to_string();
        }
        let mut text = String::new();
        for step in &self.steps[..steps] {
            match step {
                Step::Field(name) if text.is_empty() => text.push_str(name),
                Step::Field(name) => {
                    text.push('.');
                    text.push_str(name);
                }
                Step::Index(i) => text.push_str(&format!("[{i}]")),
            }
        }
        format!("`{text}` ")
    }
}

/// The value of an enum variant with fields, `{"Pyramid": {...}}`, when the step
/// does not name the variant itself; else `value`.
fn through_variant<'a>(value: &'a mut Value, step: &Step) -> &'a mut Value {
    let is_variant = match &*value {
        Value::Object(map) => {
            map.len() == 1
                && map.keys().all(|k| {
                    k.starts_with(|c: char| c.is_ascii_uppercase())
                        && !matches!(step, Step::Field(name) if name == k)
                })
        }
        _ => false,
    };
    if !is_variant {
        return value;
    }
    match value {
        Value::Object(map) => map.values_mut().next().expect("one entry"),
        other => other,
    }
}

/// Why `step` cannot be taken from `value` (to follow the path's prefix in a
/// message), or None when it can.
fn missing(value: &Value, step: &Step) -> Option<String> {
    match (step, value) {
        (Step::Field(name), Value::Object(map)) if !map.contains_key(name) => {
            let fields: Vec<&str> = map.keys().map(String::as_str).collect();
            Some(format!(
                "has no field `{name}`; it has {}",
                list_or_nothing(&fields)
            ))
        }
        (Step::Index(i), Value::Array(list)) if *i >= list.len() => Some(format!(
            "has {} {}, so no index {i}",
            list.len(),
            if list.len() == 1 { "entry" } else { "entries" }
        )),
        (Step::Field(_), Value::Object(_)) | (Step::Index(_), Value::Array(_)) => None,
        (_, Value::Null) => Some(
            "is empty in the base scenario (None): give it a value there, or set it whole"
                .to_string(),
        ),
        (Step::Field(name), other) => {
            Some(format!("is {}, which has no field `{name}`", kind(other)))
        }
        (Step::Index(i), other) => Some(format!("is {}, which has no index {i}", kind(other))),
    }
}

fn list_or_nothing(names: &[&str]) -> String {
    if names.is_empty() {
        "none".to_string()
    } else {
        names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// What a value is, for a message.
fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "empty",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a name",
        Value::Array(_) => "a list",
        Value::Object(_) => "a struct",
    }
}

#[cfg(test)]
mod tests {
    use super::NamePath;
    use serde_json::json;

    #[test]
    fn paths_parse_into_fields_and_indices() {
        let p = NamePath::parse("formation.gains[1].k").unwrap();
        assert_eq!(p.steps.len(), 4);
        for bad in [
            "", "a.", ".a", "a[", "a[x]", "a[-1]", "a b", "a..b", "1a", "a]",
        ] {
            assert!(NamePath::parse(bad).is_err(), "{bad:?} parsed");
        }
    }

    #[test]
    fn a_path_sets_one_value_and_looks_through_variants() {
        let mut v = json!({"formation": {"Pyramid": {"levels": 3, "gains": [{"k": 1}, {"k": 2}]}}});
        NamePath::parse("formation.gains[1].k")
            .unwrap()
            .set(&mut v, json!(7.5))
            .unwrap();
        NamePath::parse("formation.Pyramid.levels")
            .unwrap()
            .set(&mut v, json!(9))
            .unwrap();
        assert_eq!(
            v,
            json!({"formation": {"Pyramid": {"levels": 9, "gains": [{"k": 1}, {"k": 7.5}]}}})
        );
    }

    #[test]
    fn a_missing_part_is_named_with_what_is_there() {
        let v =
            json!({"formation": {"Pyramid": {"levels": 3, "gains": [{"k": 1}]}}, "field": null});
        let message = |p: &str| NamePath::parse(p).unwrap().get(&v).unwrap_err().to_string();
        assert_eq!(
            message("formation.gains[4].k"),
            "name path `formation.gains[4].k`: `formation.gains` has 1 entry, so no index 4"
        );
        assert_eq!(
            message("formation.level"),
            "name path `formation.level`: `formation` has no field `level`; it has `gains`, `levels`"
        );
        assert!(message("field.law.gain").contains("`field` is empty in the base scenario"));
        assert!(message("formation.levels.x").contains("`formation.levels` is a number"));
        assert!(message("mass").contains("the scenario has no field `mass`"));
    }
}
