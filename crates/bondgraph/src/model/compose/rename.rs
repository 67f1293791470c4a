//! Renaming the names of an expression's text, for instantiating a component:
//! every name the text uses is handed to a function that says what to write
//! instead; numbers, operators and the names of called functions stay.

/// The text with each name `n` (not a function being called) replaced by
/// `rename(n)`.
pub(super) fn rename(text: &str, rename: &mut dyn FnMut(&str) -> String) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len() + 16);
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_digit() || (c == b'.' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            // A number, with its exponent: the `e5` of `1e5` is no name.
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            if i < b.len() && matches!(b[i], b'e' | b'E') {
                let mut j = i + 1;
                if j < b.len() && matches!(b[j], b'+' | b'-') {
                    j += 1;
                }
                if j < b.len() && b[j].is_ascii_digit() {
                    i = j;
                    while i < b.len() && b[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            out.push_str(&text[start..i]);
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let start = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            let name = &text[start..i];
            let called = text[i..].trim_start().starts_with('(');
            match called {
                true => out.push_str(name),
                false => out.push_str(&rename(name)),
            }
        } else {
            let len = text[i..].chars().next().map_or(1, char::len_utf8);
            out.push_str(&text[i..i + len]);
            i += len;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::rename;

    fn prefixed(text: &str) -> String {
        rename(text, &mut |n| format!("s_{n}"))
    }

    #[test]
    fn names_change_and_numbers_calls_and_operators_stay() {
        assert_eq!(
            prefixed("k*q + 1.5e-3*sin(x)^2"),
            "s_k*s_q + 1.5e-3*sin(s_x)^2"
        );
        assert_eq!(prefixed("2e5 + .5 + e"), "2e5 + .5 + s_e");
        assert_eq!(prefixed("atan2 (y, x) - é"), "atan2 (s_y, s_x) - é");
        assert_eq!(prefixed("q_spring/C_1"), "s_q_spring/s_C_1");
    }
}
