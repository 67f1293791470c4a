//! Where things are in the text of a model file: a small scan of the RON that
//! knows the sections of a model (`parameters`, `inputs`, `elements`, `bonds`,
//! `initial`), so that an error is shown at the definition it is about rather
//! than at the first place its name happens to be written.
//!
//! The scan reads tokens (strings, identifiers, brackets), skipping comments; it
//! never fails: on text it does not understand it records less. Entries are
//! recorded in the order written, which is the order the typed [`ModelFile`]
//! holds them in, so the two are matched by index.
//!
//! [`ModelFile`]: super::ModelFile

/// A string literal: where it starts and where its content starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Str {
    /// Offset of the opening quote (or of the `r` of a raw string).
    pub at: usize,
    /// Offset of the first byte of the content.
    pub content: usize,
    /// Offset just after the content (of the closing quote, or the end of the
    /// text when the string is not closed).
    pub content_end: usize,
    /// The content is written as it reads, without escapes, so that offsets into
    /// the string's value are offsets into the text from `content`.
    pub verbatim: bool,
}

impl Str {
    /// The string literal that starts at `at` (its opening quote, or the `r`
    /// of a raw string `r#"…"#`), and the offset just after it; None when no
    /// string starts there. A string left open runs to the end of the text.
    pub fn at(text: &str, at: usize) -> Option<(Str, usize)> {
        let b = text.as_bytes();
        match b.get(at)? {
            b'"' => {
                let (content_end, verbatim) = quoted_end(b, at + 1);
                let string = Str {
                    at,
                    content: at + 1,
                    content_end,
                    verbatim,
                };
                Some((string, (content_end + 1).min(b.len())))
            }
            b'r' => {
                let hashes = raw_string_hashes(b, at)?;
                let content = at + 2 + hashes;
                let closing = format!("\"{}", "#".repeat(hashes));
                let content_end = text[content..]
                    .find(&closing)
                    .map_or(b.len(), |n| content + n);
                let string = Str {
                    at,
                    content,
                    content_end,
                    verbatim: true,
                };
                Some((string, (content_end + closing.len()).min(b.len())))
            }
            _ => None,
        }
    }

    /// The offset in `text` of byte `decoded` of the string's value, counting
    /// each escape (`\n`, `\u{56}`) as the bytes it stands for.
    pub fn offset_of(&self, text: &str, decoded: usize) -> usize {
        if self.verbatim {
            return self.content + decoded;
        }
        let written = text.get(self.content..self.content_end).unwrap_or("");
        let b = written.as_bytes();
        let (mut i, mut value) = (0, 0);
        while i < b.len() && value < decoded {
            let (wrote, stands_for) = match b[i] {
                b'\\' => escape_lengths(&written[i..]),
                _ => (1, 1),
            };
            i += wrote;
            value += stands_for;
        }
        self.content + i.min(b.len())
    }
}

/// The written length of the escape at the start of `s` and the length of
/// what it stands for, both in bytes.
fn escape_lengths(s: &str) -> (usize, usize) {
    match s.as_bytes().get(1) {
        Some(b'u') => {
            let written = s.find('}').map_or(s.len(), |n| n + 1);
            let value = s
                .get(3..written.saturating_sub(1))
                .and_then(|hex| u32::from_str_radix(hex, 16).ok())
                .and_then(char::from_u32)
                .map_or(1, char::len_utf8);
            (written, value)
        }
        Some(b'x') => (4.min(s.len()), 1),
        _ => (2.min(s.len()), 1),
    }
}

/// An entry of a map section: its key and the strings of its value.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Entry {
    pub key: Str,
    /// Strings in the value (an input's expression), in the order written.
    pub strings: Vec<Labelled>,
}

/// A string with the field or variant it is written in: `effort` for
/// `Se(effort: "F")`, `resistance` for `R(Resistance("b"))`.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Labelled {
    pub label: String,
    pub string: Str,
}

/// One field of a list entry, `key: value`, with the strings of the value.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Field {
    pub key: String,
    pub strings: Vec<Labelled>,
}

/// An entry of `elements` or `bonds`: where it opens and its fields.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Item {
    /// Offset of its `(`.
    pub at: usize,
    pub fields: Vec<Field>,
}

impl Item {
    /// The string of a field written as a plain string (`name: "Ra"`).
    pub fn string(&self, key: &str) -> Option<Str> {
        let field = self.fields.iter().find(|f| f.key == key)?;
        match field.strings.as_slice() {
            [only] if only.label == key => Some(only.string),
            _ => None,
        }
    }

    /// The strings inside field `key` written in field or variant `label`.
    pub fn strings_in<'a>(
        &'a self,
        key: &'a str,
        label: &'a str,
    ) -> impl Iterator<Item = Str> + 'a {
        self.fields
            .iter()
            .filter(move |f| f.key == key)
            .flat_map(|f| &f.strings)
            .filter(move |s| s.label == label)
            .map(|s| s.string)
    }
}

/// The sections of a model file, each entry where it is written.
#[derive(Debug, Clone, Default, PartialEq)]
pub(super) struct Layout {
    pub parameters: Vec<Entry>,
    pub inputs: Vec<Entry>,
    pub elements: Vec<Item>,
    pub bonds: Vec<Item>,
    pub initial: Vec<Entry>,
    pub components: Vec<Item>,
    pub include: Vec<Labelled>,
    pub instances: Vec<Item>,
    pub ports: Vec<Item>,
}

/// The deepest nesting the scan follows (well beyond any model file: RON's
/// reader refuses deeper text before the scan sees it).
const MAX_DEPTH: usize = 256;

impl Layout {
    /// Scans the text of a model file.
    pub fn scan(text: &str) -> Layout {
        let tokens = tokens(text);
        let mut w = Walker {
            tokens: &tokens,
            next: 0,
        };
        let mut layout = Layout::default();
        w.skip_attributes();
        if matches!(w.peek(), Some(Kind::Ident(_))) {
            w.next += 1;
        }
        if !w.eat(b'(') {
            return layout;
        }
        while let Some(kind) = w.peek() {
            let before = w.next;
            match kind {
                Kind::Punct(b')') => break,
                Kind::Ident(key) if w.peek_at(1) == Some(Kind::Punct(b':')) => {
                    w.next += 2;
                    match key {
                        "parameters" => layout.parameters = w.map(),
                        "inputs" => layout.inputs = w.map(),
                        "initial" => layout.initial = w.map(),
                        "elements" => layout.elements = w.list(),
                        "bonds" => layout.bonds = w.list(),
                        "components" => layout.components = w.list(),
                        "instances" => layout.instances = w.list(),
                        "ports" => layout.ports = w.list(),
                        "include" => w.value(key, &mut layout.include, 0),
                        _ => w.value(key, &mut Vec::new(), 0),
                    }
                }
                _ => {}
            }
            if w.next == before {
                w.next += 1;
            }
        }
        layout
    }
}

/// What a parse error happened inside: for each open bracket around it, from
/// the outside in, the identifier written before the bracket (`R` of `R(`) and
/// the field being written in it when the error came (`kind` of `kind: …`).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Frame<'a> {
    pub owner: Option<&'a str>,
    pub key: Option<&'a str>,
}

/// The brackets open at `offset`, from the outside in.
pub(super) fn frames_at(text: &str, offset: usize) -> Vec<Frame<'_>> {
    let tokens = tokens(text);
    let mut frames: Vec<Frame<'_>> = Vec::new();
    let mut last_ident = None;
    for (i, t) in tokens.iter().enumerate().take_while(|(_, t)| t.at < offset) {
        match t.kind {
            Kind::Punct(b'(' | b'[' | b'{') => {
                let owner = (t.kind == Kind::Punct(b'('))
                    .then_some(last_ident)
                    .flatten();
                frames.push(Frame { owner, key: None });
            }
            Kind::Punct(b')' | b']' | b'}') => {
                frames.pop();
            }
            Kind::Punct(b',') => {
                if let Some(f) = frames.last_mut() {
                    f.key = None;
                }
            }
            Kind::Ident(name) if tokens.get(i + 1).map(|t| t.kind) == Some(Kind::Punct(b':')) => {
                if let Some(f) = frames.last_mut() {
                    f.key = Some(name);
                }
            }
            _ => {}
        }
        last_ident = match t.kind {
            Kind::Ident(name) => Some(name),
            _ => None,
        };
    }
    frames
}

/// The text of the token at or after `offset` (a string without its quotes),
/// and where it starts; `None` at the end of the text.
pub(super) fn token_at(text: &str, offset: usize) -> Option<(&str, usize)> {
    let t = tokens(text).into_iter().find(|t| t.end > offset)?;
    let (from, to) = match t.kind {
        Kind::Str(s) => (s.content, s.content_end),
        _ => (t.at, t.end),
    };
    Some((text.get(from..to)?, t.at))
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind<'a> {
    Str(Str),
    Ident(&'a str),
    /// One of `( ) [ ] { } : ,`.
    Punct(u8),
    /// Anything else: a number, an operator, a character of its own.
    Other,
}

#[derive(Debug, Clone, Copy)]
struct Token<'a> {
    kind: Kind<'a>,
    at: usize,
    end: usize,
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// The tokens of RON text, comments skipped. Unclosed strings and comments run
/// to the end of the text.
fn tokens(text: &str) -> Vec<Token<'_>> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let start = i;
        if let Some((string, end)) = Str::at(text, i) {
            out.push(Token {
                kind: Kind::Str(string),
                at: start,
                end,
            });
            i = end;
            continue;
        }
        let kind = match b[i] {
            c if c.is_ascii_whitespace() => {
                i += 1;
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = text[i..].find('\n').map_or(b.len(), |n| i + n);
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = block_comment_end(b, i);
                continue;
            }
            c if is_ident_start(c) => {
                while i < b.len() && is_ident(b[i]) {
                    i += 1;
                }
                Kind::Ident(&text[start..i])
            }
            c @ (b'(' | b')' | b'[' | b']' | b'{' | b'}' | b':' | b',') => {
                i += 1;
                Kind::Punct(c)
            }
            c if c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.') => {
                while i < b.len() && (is_ident(b[i]) || matches!(b[i], b'.' | b'-' | b'+')) {
                    i += 1;
                }
                Kind::Other
            }
            _ => {
                i += text[i..].chars().next().map_or(1, char::len_utf8);
                Kind::Other
            }
        };
        out.push(Token {
            kind,
            at: start,
            end: i,
        });
    }
    out
}

/// The end of a (nested) block comment opening at `start`.
fn block_comment_end(b: &[u8], start: usize) -> usize {
    let mut depth = 0usize;
    let mut i = start;
    while i + 1 < b.len() {
        match (b[i], b[i + 1]) {
            (b'/', b'*') => {
                depth += 1;
                i += 2;
            }
            (b'*', b'/') => {
                depth -= 1;
                i += 2;
                if depth == 0 {
                    return i;
                }
            }
            _ => i += 1,
        }
    }
    b.len()
}

/// The end of the content (the closing quote, or the end of the text) of a
/// string whose content starts at `from`, and whether it has no escapes.
fn quoted_end(b: &[u8], from: usize) -> (usize, bool) {
    let mut verbatim = true;
    let mut i = from;
    while i < b.len() {
        match b[i] {
            b'\\' => {
                verbatim = false;
                i += 2;
            }
            b'"' => return (i, verbatim),
            _ => i += 1,
        }
    }
    (b.len(), verbatim)
}

/// The number of `#` of a raw string `r#…"` starting at `i`, if one starts there.
fn raw_string_hashes(b: &[u8], i: usize) -> Option<usize> {
    let hashes = b[i + 1..].iter().take_while(|&&c| c == b'#').count();
    (b.get(i + 1 + hashes) == Some(&b'"')).then_some(hashes)
}

struct Walker<'t, 'a> {
    tokens: &'t [Token<'a>],
    next: usize,
}

impl<'a> Walker<'_, 'a> {
    fn peek(&self) -> Option<Kind<'a>> {
        self.peek_at(0)
    }

    fn peek_at(&self, ahead: usize) -> Option<Kind<'a>> {
        self.tokens.get(self.next + ahead).map(|t| t.kind)
    }

    fn eat(&mut self, punct: u8) -> bool {
        let found = self.peek() == Some(Kind::Punct(punct));
        if found {
            self.next += 1;
        }
        found
    }

    /// Skips `#![enable(…)]` attributes.
    fn skip_attributes(&mut self) {
        while let Some(t) = self.tokens.get(self.next)
            && t.kind == Kind::Other
            && t.end == t.at + 1
            && self.peek_at(1) == Some(Kind::Other)
        {
            self.next += 2;
            if self.peek() == Some(Kind::Punct(b'[')) {
                self.value("", &mut Vec::new(), 0);
            }
        }
    }

    /// A map section: its entries, each with its key and the strings of its value.
    fn map(&mut self) -> Vec<Entry> {
        let mut entries = Vec::new();
        if !self.eat(b'{') {
            self.value("", &mut Vec::new(), 0);
            return entries;
        }
        while let Some(kind) = self.peek() {
            let before = self.next;
            match kind {
                Kind::Punct(b'}') => {
                    self.next += 1;
                    break;
                }
                Kind::Str(key) if self.peek_at(1) == Some(Kind::Punct(b':')) => {
                    self.next += 2;
                    let mut strings = Vec::new();
                    self.value("", &mut strings, 1);
                    entries.push(Entry { key, strings });
                }
                _ => self.value("", &mut Vec::new(), 1),
            }
            self.eat(b',');
            if self.next == before {
                self.next += 1;
            }
        }
        entries
    }

    /// A list section of `(key: value, …)` entries.
    fn list(&mut self) -> Vec<Item> {
        let mut items = Vec::new();
        if !self.eat(b'[') {
            self.value("", &mut Vec::new(), 0);
            return items;
        }
        while let Some(kind) = self.peek() {
            let before = self.next;
            if kind == Kind::Punct(b']') {
                self.next += 1;
                break;
            }
            if matches!(kind, Kind::Ident(_)) && self.peek_at(1) == Some(Kind::Punct(b'(')) {
                self.next += 1;
            }
            if let Some(Token {
                kind: Kind::Punct(b'('),
                at,
                ..
            }) = self.tokens.get(self.next)
            {
                self.next += 1;
                items.push(Item {
                    at: *at,
                    fields: self.fields(),
                });
            } else {
                self.value("", &mut Vec::new(), 1);
            }
            self.eat(b',');
            if self.next == before {
                self.next += 1;
            }
        }
        items
    }

    /// The `key: value` fields of an entry, up to and with its `)`.
    fn fields(&mut self) -> Vec<Field> {
        let mut fields = Vec::new();
        while let Some(kind) = self.peek() {
            let before = self.next;
            match kind {
                Kind::Punct(b')') => {
                    self.next += 1;
                    break;
                }
                Kind::Ident(key) if self.peek_at(1) == Some(Kind::Punct(b':')) => {
                    self.next += 2;
                    let mut strings = Vec::new();
                    self.value(key, &mut strings, 2);
                    fields.push(Field {
                        key: key.to_string(),
                        strings,
                    });
                }
                _ => self.value("", &mut Vec::new(), 2),
            }
            self.eat(b',');
            if self.next == before {
                self.next += 1;
            }
        }
        fields
    }

    /// One value: every string in it is pushed with the field or variant it is
    /// written in (`label` when none is nearer). Stops before a closing bracket
    /// or a comma that is not its own.
    fn value(&mut self, label: &str, out: &mut Vec<Labelled>, depth: usize) {
        let Some(kind) = self.peek() else { return };
        match kind {
            Kind::Str(string) => {
                self.next += 1;
                out.push(Labelled {
                    label: label.to_string(),
                    string,
                });
            }
            Kind::Ident(name) => {
                self.next += 1;
                if self.eat(b'(') {
                    self.group(b')', &name.to_ascii_lowercase(), out, depth + 1);
                }
            }
            Kind::Punct(open @ (b'(' | b'[' | b'{')) => {
                self.next += 1;
                let close = match open {
                    b'(' => b')',
                    b'[' => b']',
                    _ => b'}',
                };
                self.group(close, label, out, depth + 1);
            }
            Kind::Punct(_) => {}
            Kind::Other => self.next += 1,
        }
    }

    /// The inside of brackets, up to and with `close`.
    fn group(&mut self, close: u8, label: &str, out: &mut Vec<Labelled>, depth: usize) {
        if depth > MAX_DEPTH {
            return;
        }
        while let Some(kind) = self.peek() {
            let before = self.next;
            match kind {
                Kind::Punct(c) if c == close => {
                    self.next += 1;
                    return;
                }
                // A bracket closing something else: the text is malformed.
                Kind::Punct(b')' | b']' | b'}') => return,
                Kind::Punct(b',' | b':') => self.next += 1,
                Kind::Ident(key) if self.peek_at(1) == Some(Kind::Punct(b':')) => {
                    self.next += 2;
                    self.value(key, out, depth);
                }
                _ => self.value(label, out, depth),
            }
            if self.next == before {
                self.next += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r##"// A comment with "Ra" in it, and (brackets.
#![enable(implicit_some)]
Model(
    name: "Ra",
    parameters: { "Ra": 1.0, "La": 1.5e-3 },
    inputs: { "V": "sin(t)", "u": None, "w": Some(r#"2*t"#) },
    elements: [
        /* "Ra" */ (name: "supply", kind: Se(effort: "V")),
        (name: "Ra", kind: R(Both(effort: "Ra*f", flow: "f/\"Ra\""))),
        Element(name: "node", kind: One),
    ],
    bonds: [(from: "supply", to: "node"), (from: "node", to: "Ra", name: "b9", effort_by: To)],
    initial: { "q_x": -0.5 },
)"##;

    fn text_of(s: Str) -> &'static str {
        &TEXT[s.at..s.at + TEXT[s.at + 1..].find('"').unwrap() + 2]
    }

    #[test]
    fn every_section_is_found_in_the_order_written() {
        let l = Layout::scan(TEXT);
        let keys = |entries: &[Entry]| entries.iter().map(|e| text_of(e.key)).collect::<Vec<_>>();
        assert_eq!(keys(&l.parameters), ["\"Ra\"", "\"La\""]);
        assert_eq!(keys(&l.inputs), ["\"V\"", "\"u\"", "\"w\""]);
        assert_eq!(keys(&l.initial), ["\"q_x\""]);
        assert_eq!(l.inputs[0].strings.len(), 1);
        assert!(l.inputs[1].strings.is_empty());
        let raw = l.inputs[2].strings[0].string;
        assert_eq!(&TEXT[raw.content..raw.content + 3], "2*t");
        let names: Vec<&str> = l
            .elements
            .iter()
            .map(|e| text_of(e.string("name").unwrap()))
            .collect();
        assert_eq!(names, ["\"supply\"", "\"Ra\"", "\"node\""]);
        assert_eq!(&TEXT[l.elements[0].at..l.elements[0].at + 6], "(name:");
        let laws: Vec<Str> = l.elements[1].strings_in("kind", "effort").collect();
        assert_eq!(&TEXT[laws[0].content..laws[0].content + 4], "Ra*f");
        let flow: Vec<Str> = l.elements[1].strings_in("kind", "flow").collect();
        assert!(!flow[0].verbatim && laws[0].verbatim);
        // `f/\"Ra\"` reads `f/"Ra"`: its quote is written as an escape,
        // and what follows sits one byte further on.
        assert_eq!(&TEXT[flow[0].offset_of(TEXT, 2)..][..2], "\\\"");
        assert_eq!(&TEXT[flow[0].offset_of(TEXT, 3)..][..2], "Ra");
        assert_eq!(flow[0].offset_of(TEXT, 1), flow[0].content + 1);
        assert_eq!(l.bonds.len(), 2);
        assert_eq!(text_of(l.bonds[1].string("to").unwrap()), "\"Ra\"");
        assert_eq!(text_of(l.bonds[1].string("name").unwrap()), "\"b9\"");
        assert!(l.bonds[0].string("name").is_none());
    }

    #[test]
    fn newtype_laws_are_labelled_by_their_variant() {
        let l = Layout::scan(r#"(elements: [(name: "r", kind: R(Resistance("b")))])"#);
        assert_eq!(l.elements[0].strings_in("kind", "resistance").count(), 1);
    }

    #[test]
    fn frames_name_the_brackets_around_an_offset() {
        let text = "Model(elements: [(name: \"r\", kind: R(2.0))])";
        let frames = frames_at(text, text.find("2.0").unwrap());
        let owners: Vec<Option<&str>> = frames.iter().map(|f| f.owner).collect();
        assert_eq!(owners, [Some("Model"), None, None, Some("R")]);
        assert_eq!(frames[2].key, Some("kind"));
        assert_eq!(token_at(text, text.find("2.0").unwrap()), Some(("2.0", 37)));
        assert_eq!(token_at("x: \"a b\"", 2), Some(("a b", 3)));
    }

    #[test]
    fn text_it_does_not_understand_gives_less_not_a_panic() {
        for text in [
            "",
            "(",
            "Model(elements: [(",
            "\"",
            "r#\"",
            "/*",
            "((((]]]]",
            "é(é:é)",
        ] {
            let _ = Layout::scan(text);
            let _ = frames_at(text, text.len());
            let _ = token_at(text, 0);
        }
    }
}
