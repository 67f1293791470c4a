//! Where in a scenario file an error comes from, so that a message can give the
//! line and column of the value or name at fault.

use bondgraph::model::file::{find_quoted, line_column, offset_in_string};

use crate::error::Error;

/// The 1-based line and column in the scenario file `text` that `error` is
/// about: the offending number of a bad value, the name of a robot, the links of
/// a cycle. None when the file does not spell the culprit out (the generated
/// robots of a pyramid, say).
pub fn locate(text: &str, error: &Error) -> Option<(usize, usize)> {
    let name_at = |name: &str, from: usize| find_quoted(text, name, from).map(|at| at + 1);
    let offset = match error {
        Error::BadValue { field, value, .. } => bad_value(text, field, *value),
        Error::UnknownRobot { name } => name_at(name, 0),
        Error::NoPartner { name } => definitions(text, name).next(),
        Error::DuplicateRobot { name } => definitions(text, name).nth(1),
        Error::SelfLink { name } => name_at(name, key(text, "links").next().unwrap_or(0)),
        Error::TwoLeaders { second, .. } => definitions(text, second).next(),
        Error::StartsInsideObstacle { robot, .. } => definitions(text, robot)
            .next()
            .or_else(|| key(text, "obstacles").next()),
        Error::UnidirectionalCycle { .. } => key(text, "links").next(),
        Error::MissingSetting { at, .. } => key(text, at).next(),
        Error::ForceLaw { name, axis, error } => {
            // The law's `fx:`/`fy:` after its name, then the place in the
            // string, whose escapes the parsed law no longer has.
            let named = definitions(text, name).next()?;
            let field = key(text, axis).find(|&at| at > named)?;
            let colon = field + text[field..].find(':')? + 1;
            let string = colon + text[colon..].len() - text[colon..].trim_start().len();
            let within = match error.as_ref() {
                bondgraph::symbolic::Error::Syntax { span, .. } => span.start,
                _ => 0,
            };
            offset_in_string(text, string, within)
        }
        Error::FieldTooSlow { .. } => key(text, "field")
            .next()
            .and_then(|field| key(text, "solver").find(|&at| at > field)),
        // A field setting is named by its field in the file and what it is
        // (`nodes.0 (nodes along x)`): the field is its first word.
        Error::BadFieldSetting { name, value } => {
            let field = name.split(['.', ' ']).next().unwrap_or(name);
            bad_value(text, field, *value)
        }
        _ => None,
    }?;
    Some(line_column(text, offset))
}

/// The offsets of the robot name in each `name: "NAME"`.
fn definitions<'a>(text: &'a str, name: &'a str) -> impl Iterator<Item = usize> + 'a {
    key(text, "name").filter_map(move |at| {
        let after = at + text[at..].find(':')? + 1;
        let quote = after + text[after..].find('"')?;
        let named = text[quote + 1..]
            .strip_prefix(name)
            .is_some_and(|rest| rest.starts_with('"'));
        (text[after..quote].trim().is_empty() && named).then_some(quote + 1)
    })
}

/// The offsets of `field:` outside comments, at the start of the field name.
fn key<'a>(text: &'a str, field: &'a str) -> impl Iterator<Item = usize> + 'a {
    text.match_indices(field)
        .map(|(at, _)| at)
        .filter(move |&at| {
            let before = &text[..at];
            let line = &before[before.rfind('\n').map_or(0, |i| i + 1)..];
            let starts_word = !before.ends_with(|c: char| c.is_alphanumeric() || c == '_');
            let rest = text[at + field.len()..].trim_start();
            starts_word && rest.starts_with(':') && !line.contains("//")
        })
}

/// The number equal to `value` in the value of a `field:` (a number, or the
/// numbers of a tuple or list after it), else the first such field.
fn bad_value(text: &str, field: &str, value: f64) -> Option<usize> {
    let mut first = None;
    for at in key(text, field) {
        first.get_or_insert(at);
        let colon = at + text[at..].find(':')? + 1;
        let mut depth = 0_i32;
        let mut start = None;
        // A space after the end closes a number that ends the file.
        let value_chars = text[colon..]
            .char_indices()
            .chain([(text.len() - colon, ' ')]);
        for (i, c) in value_chars {
            let here = colon + i;
            // Words too, for `inf` and `NaN`: the names around them do not
            // read as numbers.
            let in_number = c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+' | '_');
            match (start, in_number) {
                (None, true) => start = Some(here),
                (Some(s), false) => {
                    if number(&text[s..here]).is_some_and(|x| same(x, value)) {
                        return Some(s);
                    }
                    start = None;
                }
                _ => {}
            }
            match c {
                '(' | '[' => depth += 1,
                ')' | ']' => depth -= 1,
                _ => {}
            }
            // The field's value ends at a separator outside its own brackets.
            if depth < 0 || (depth == 0 && matches!(c, ',' | '\n') && start.is_none()) {
                break;
            }
        }
    }
    first
}

/// The value of a number as RON writes it: `1_000.5`, `2.0f64`, `-inf`, `NaN`.
fn number(word: &str) -> Option<f64> {
    let digits = word
        .strip_suffix("f64")
        .or_else(|| word.strip_suffix("f32"))
        .unwrap_or(word);
    digits.replace('_', "").parse().ok()
}

/// Equal as written values are: NaN matches NaN.
#[allow(clippy::float_cmp, reason = "the file's text parses to the very value")]
fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

#[cfg(test)]
mod tests {
    use super::locate;
    use crate::Error;

    const TEXT: &str = "Scenario(
    // horizon: 1.0 in a comment does not count
    name: \"two\",
    formation: Explicit(
        robots: [
            (name: \"A\", level: 0, position: (0.0, 0.0), velocity: (0.0, 0.0)),
            (name: \"B\", level: 1, position: (-2.0, 0.0), velocity: (0.0, 0.0)),
        ],
        links: [(follower: \"B\", partner: \"A\", coupling: Unidirectional, k: 5.0, b: -1.5, length: 2.0)],
    ),
    leader: Tracking(trajectory: MinimumJerk(from: (0.0, 0.0), to: (1.0, 0.0), durations: (2.0, -3.0)), kp: 1.0, kd: 1.0),
    horizon: -1.0,
)";

    fn bad(field: &'static str, value: f64) -> Error {
        Error::BadValue {
            what: field.into(),
            field,
            expected: "positive",
            value,
        }
    }

    #[test]
    fn bad_values_point_at_the_number() {
        assert_eq!(locate(TEXT, &bad("horizon", -1.0)), Some((12, 14)));
        assert_eq!(locate(TEXT, &bad("b", -1.5)), Some((9, 84)));
        // Inside a tuple, the offending member.
        assert_eq!(locate(TEXT, &bad("durations", -3.0)), Some((11, 97)));
        // A value the file does not hold (a count, say): the field itself.
        assert_eq!(locate(TEXT, &bad("durations", 7.0)), Some((11, 80)));
        assert_eq!(locate(TEXT, &bad("mass", 0.0)), None);
        // Not the `horizon:` in the comment on line 2.
        assert_eq!(locate(TEXT, &bad("horizon", 99.0)), Some((12, 5)));
        // A number that ends the file.
        assert_eq!(locate("side: -2", &bad("side", -2.0)), Some((1, 7)));
        // Non-finite values and RON's other ways of writing a number.
        let pair = "at: (NaN, -inf), b: (1_000.5, 2.0f64)";
        assert_eq!(locate(pair, &bad("at", f64::NAN)), Some((1, 6)));
        assert_eq!(locate(pair, &bad("at", f64::NEG_INFINITY)), Some((1, 11)));
        assert_eq!(locate(pair, &bad("b", 1000.5)), Some((1, 22)));
        assert_eq!(locate(pair, &bad("b", 2.0)), Some((1, 31)));
    }

    #[test]
    fn robot_errors_point_at_the_name() {
        let unknown = Error::UnknownRobot { name: "B".into() };
        assert_eq!(locate(TEXT, &unknown), Some((7, 21)));
        let twice = format!("{TEXT}\n(name: \"B\", level: 1)");
        let duplicate = Error::DuplicateRobot { name: "B".into() };
        assert_eq!(locate(&twice, &duplicate), Some((14, 9)));
        let alone = Error::NoPartner { name: "B".into() };
        assert_eq!(locate(TEXT, &alone), Some((7, 21)));
        let generated = Error::NoPartner { name: "R7".into() };
        assert_eq!(locate(TEXT, &generated), None);
    }
}
