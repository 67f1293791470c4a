//! Recursive-descent parser for infix expressions.
//!
//! Grammar (`^` is right associative and binds tighter than unary minus):
//! ```text
//! expr    = term (("+" | "-") term)*
//! term    = unary (("*" | "/") unary)*
//! unary   = ("-" | "+") unary | power
//! power   = primary ("^" unary)?
//! primary = number | name | name "(" [expr ("," expr)*] ")" | "(" expr ")"
//! ```

use std::ops::Range;

use super::{Arena, ExprId, Func1, Func2};
use crate::error::{Error, Result, SyntaxError};

/// Deepest nesting accepted; far beyond hand-written expressions, far below
/// what would overflow a 2 MiB thread stack.
const MAX_DEPTH: usize = 256;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Tok {
    Num(f64),
    Name,
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    Open,
    Close,
    Comma,
    End,
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    span: Range<usize>,
}

fn syntax<T>(kind: SyntaxError, span: Range<usize>) -> Result<T> {
    Err(Error::Syntax { kind, span })
}

fn lex(src: &str) -> Result<Vec<Token>> {
    let bytes = src.as_bytes();
    let mut toks = Vec::new();
    let mut chars = src.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        if c.is_whitespace() {
            continue;
        }
        let single = match c {
            '+' => Some(Tok::Plus),
            '-' => Some(Tok::Minus),
            '*' => Some(Tok::Star),
            '/' => Some(Tok::Slash),
            '^' => Some(Tok::Caret),
            '(' => Some(Tok::Open),
            ')' => Some(Tok::Close),
            ',' => Some(Tok::Comma),
            _ => None,
        };
        if let Some(tok) = single {
            toks.push(Token {
                tok,
                span: i..i + 1,
            });
            continue;
        }
        // All further tokens are ASCII, so scanning bytes from `i` is safe.
        let scan = |mut j: usize, ok: &dyn Fn(u8) -> bool| {
            while j < bytes.len() && ok(bytes[j]) {
                j += 1;
            }
            j
        };
        let end = if c.is_ascii_alphabetic() || c == '_' {
            let end = scan(i, &|b| b.is_ascii_alphanumeric() || b == b'_');
            toks.push(Token {
                tok: Tok::Name,
                span: i..end,
            });
            end
        } else if c.is_ascii_digit() || c == '.' {
            let mut end = scan(i, &|b| b.is_ascii_digit() || b == b'.');
            if end < bytes.len() && matches!(bytes[end], b'e' | b'E') {
                end += 1;
                if end < bytes.len() && matches!(bytes[end], b'+' | b'-') {
                    end += 1;
                }
                end = scan(end, &|b| b.is_ascii_digit());
            }
            let text = &src[i..end];
            match text.parse::<f64>() {
                Ok(v) => toks.push(Token {
                    tok: Tok::Num(v),
                    span: i..end,
                }),
                Err(_) => return syntax(SyntaxError::BadNumber(text.to_owned()), i..end),
            }
            end
        } else {
            return syntax(SyntaxError::UnexpectedChar(c), i..i + c.len_utf8());
        };
        while chars.next_if(|&(j, _)| j < end).is_some() {}
    }
    toks.push(Token {
        tok: Tok::End,
        span: src.len()..src.len(),
    });
    Ok(toks)
}

/// Whether `src` is exactly one name token.
fn is_name(src: &str) -> bool {
    let mut bytes = src.bytes();
    bytes
        .next()
        .is_some_and(|b| b.is_ascii_alphabetic() || b == b'_')
        && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'_')
}

struct Parser<'a, 'r> {
    src: &'a str,
    toks: Vec<Token>,
    pos: usize,
    depth: usize,
    arena: &'a mut Arena,
    resolve: &'r mut dyn FnMut(&mut Arena, &str) -> Option<ExprId>,
}

pub(super) fn parse(
    arena: &mut Arena,
    src: &str,
    resolve: &mut dyn FnMut(&mut Arena, &str) -> Option<ExprId>,
) -> Result<ExprId> {
    // Most laws are a bare parameter name (`m`, `k`): resolved without lexing.
    if is_name(src)
        && let Some(e) = resolve(arena, src)
    {
        return Ok(e);
    }
    let toks = lex(src)?;
    let mut p = Parser {
        src,
        toks,
        pos: 0,
        depth: 0,
        arena,
        resolve,
    };
    let e = p.expr()?;
    if p.peek() != Tok::End {
        return p.unexpected("an operator or the end");
    }
    Ok(e)
}

impl Parser<'_, '_> {
    fn peek(&self) -> Tok {
        self.toks[self.pos].tok
    }

    fn span(&self) -> Range<usize> {
        self.toks[self.pos].span.clone()
    }

    fn bump(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if t.tok != Tok::End {
            self.pos += 1;
        }
        t
    }

    fn unexpected<T>(&self, expected: &'static str) -> Result<T> {
        let span = self.span();
        if self.peek() == Tok::End {
            return syntax(SyntaxError::UnexpectedEnd, span);
        }
        let found = self.src[span.clone()].to_owned();
        syntax(SyntaxError::UnexpectedToken { expected, found }, span)
    }

    /// A chain `a ± b ± …`, built as one sum: folding it pairwise would rebuild
    /// the growing sum at every operator, quadratic in its length.
    fn expr(&mut self) -> Result<ExprId> {
        let mut terms = vec![self.term()?];
        loop {
            let op = self.peek();
            if !matches!(op, Tok::Plus | Tok::Minus) {
                return Ok(match terms[..] {
                    [single] => single,
                    _ => self.arena.sum(&terms),
                });
            }
            self.bump();
            let rhs = self.term()?;
            terms.push(if op == Tok::Plus {
                rhs
            } else {
                self.arena.neg(rhs)
            });
        }
    }

    /// A chain `a · b / c …`, built as one product for the same reason.
    fn term(&mut self) -> Result<ExprId> {
        let mut factors = vec![self.unary()?];
        loop {
            let op = self.peek();
            if !matches!(op, Tok::Star | Tok::Slash) {
                return Ok(match factors[..] {
                    [single] => single,
                    _ => self.arena.product(&factors),
                });
            }
            self.bump();
            let rhs = self.unary()?;
            factors.push(if op == Tok::Star {
                rhs
            } else {
                let minus_one = self.arena.num(-1.0);
                self.arena.pow(rhs, minus_one)
            });
        }
    }

    /// Every recursion passes through here, so the depth guard sits here.
    fn unary(&mut self) -> Result<ExprId> {
        if self.depth >= MAX_DEPTH {
            return syntax(SyntaxError::TooDeep(MAX_DEPTH), self.span());
        }
        self.depth += 1;
        let r = match self.peek() {
            Tok::Minus => {
                self.bump();
                self.unary().map(|e| self.arena.neg(e))
            }
            Tok::Plus => {
                self.bump();
                self.unary()
            }
            _ => self.power(),
        };
        self.depth -= 1;
        r
    }

    fn power(&mut self) -> Result<ExprId> {
        let base = self.primary()?;
        if self.peek() != Tok::Caret {
            return Ok(base);
        }
        self.bump();
        let exponent = self.unary()?;
        Ok(self.arena.pow(base, exponent))
    }

    fn primary(&mut self) -> Result<ExprId> {
        match self.peek() {
            Tok::Num(v) => {
                self.bump();
                Ok(self.arena.num(v))
            }
            Tok::Open => {
                self.bump();
                let e = self.expr()?;
                if self.peek() != Tok::Close {
                    return self.unexpected("`)`");
                }
                self.bump();
                Ok(e)
            }
            Tok::Name => {
                let span = self.bump().span;
                let src = self.src;
                let name = &src[span.clone()];
                if self.peek() == Tok::Open {
                    return self.call(name, span);
                }
                match (self.resolve)(self.arena, name) {
                    Some(e) => Ok(e),
                    None => syntax(SyntaxError::UnknownName(name.to_owned()), span),
                }
            }
            _ => self.unexpected("a number, a name or `(`"),
        }
    }

    /// A call `name(args)`; the current token is the `(`.
    fn call(&mut self, name: &str, name_span: Range<usize>) -> Result<ExprId> {
        enum Callee {
            F1(Func1),
            F2(Func2),
            External(super::ExternalId, usize),
        }
        let callee = if let Some(f) = Func1::ALL.into_iter().find(|f| f.name() == name) {
            Callee::F1(f)
        } else if let Some(f) = Func2::ALL.into_iter().find(|f| f.name() == name) {
            Callee::F2(f)
        } else if let Some(f) = self.arena.external_by_name(name) {
            Callee::External(f, self.arena.store.external(f).arity)
        } else {
            return syntax(SyntaxError::UnknownFunction(name.to_owned()), name_span);
        };
        self.bump();
        let mut args = Vec::new();
        if self.peek() != Tok::Close {
            loop {
                args.push(self.expr()?);
                match self.peek() {
                    Tok::Comma => {
                        self.bump();
                    }
                    Tok::Close => break,
                    _ => return self.unexpected("`,` or `)`"),
                }
            }
        }
        let close = self.bump().span;
        let expected = match callee {
            Callee::F1(_) => 1,
            Callee::F2(_) => 2,
            Callee::External(_, arity) => arity,
        };
        if args.len() != expected {
            let kind = SyntaxError::WrongArity {
                function: name.to_owned(),
                expected,
                found: args.len(),
            };
            return syntax(kind, name_span.start..close.end);
        }
        Ok(match callee {
            Callee::F1(f) => self.arena.call1(f, args[0]),
            Callee::F2(f) => self.arena.call2(f, args[0], args[1]),
            Callee::External(f, _) => self.arena.external(f, &args)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::super::{Arena, SymbolKind};
    use super::*;

    fn value(src: &str) -> f64 {
        let mut a = Arena::new();
        let e = a.parse(src, &mut |_, _| None).expect(src);
        a.as_num(e).expect("folds to a number")
    }

    fn error(src: &str) -> (SyntaxError, Range<usize>) {
        let mut a = Arena::new();
        a.register_external("f", 2, Arc::new(|v: &[f64]| v[0] + v[1]))
            .expect("fresh name");
        let x = a.symbol(SymbolKind::State, "x");
        match a.parse(src, &mut |_, n| (n == "x").then_some(x)) {
            Err(Error::Syntax { kind, span }) => (kind, span),
            other => panic!("{src}: expected a syntax error, got {other:?}"),
        }
    }

    #[test]
    fn precedence_and_associativity() {
        for (src, v) in [
            ("2^3^2", 512.0),
            ("-2^2", -4.0),
            ("(-2)^2", 4.0),
            ("1-2-3", -4.0),
            ("8/4/2", 1.0),
            ("2*3+4*5", 26.0),
            ("2+3*4^2", 50.0),
            ("2^-1", 0.5),
            ("-2*-3", 6.0),
            ("2 ^ - 2 ^ 2", 0.0625),
            ("+4 - +1", 3.0),
            ("min(3, 1 + 1) * max(.5, 1E0)", 2.0),
            ("  1.5e-3 *\t1e3\n", 1.5),
            ("sqrt(4) + atan2(0, 1) + 2.", 4.0),
        ] {
            assert!(
                (value(src) - v).abs() < 1e-15,
                "{src} = {}, want {v}",
                value(src)
            );
        }
    }

    #[test]
    fn a_long_chain_is_one_node_not_one_per_operator() {
        // Folded pairwise, `x0 + x1 − x2 …` interned every partial sum (n nodes
        // holding n²/2 operands in all, quadratic time and memory); as one sum,
        // the arena holds the n symbols, their negations and one sum.
        let n = 5000;
        let text: String = (0..n)
            .map(|i| format!("{}x{i}", if i % 2 == 0 { "+" } else { "-" }))
            .collect();
        let quotient: String = (0..n).map(|i| format!("/y{i}")).collect();
        for (src, per_term) in [(text, 2), (format!("1{quotient}"), 2)] {
            let mut a = Arena::new();
            let before = a.len();
            let mut names = std::collections::HashMap::new();
            let e = a
                .parse(&src, &mut |a, name| {
                    Some(
                        *names
                            .entry(name.to_string())
                            .or_insert_with(|| a.symbol(SymbolKind::State, name)),
                    )
                })
                .unwrap();
            assert!(
                a.len() - before <= per_term * n + 5,
                "{} nodes for {n} terms",
                a.len() - before
            );
            let x7 = a
                .lookup_symbol(SymbolKind::State, "x7")
                .or(a.lookup_symbol(SymbolKind::State, "y7"))
                .unwrap();
            assert!(a.depends_on(e, x7));
        }
    }

    #[test]
    fn names_calls_and_resolution() {
        let mut a = Arena::new();
        let x = a.symbol(SymbolKind::State, "x");
        let t = a.time();
        let f = a
            .register_external("gain", 1, Arc::new(|v: &[f64]| 2.0 * v[0]))
            .expect("fresh name");
        let e = a
            .parse("gain(x) * t", &mut |a, n| match n {
                "x" => Some(x),
                "t" => Some(a.time()),
                _ => None,
            })
            .expect("parses");
        let g = a.external(f, &[x]).expect("arity 1");
        assert_eq!(e, a.mul(g, t));
        // A built-in name not followed by `(` is an ordinary name.
        let sin = a.symbol(SymbolKind::Parameter, "sin");
        let e = a.parse("sin * 2", &mut |_, _| Some(sin)).expect("parses");
        let two = a.num(2.0);
        assert_eq!(e, a.mul(sin, two));
    }

    #[test]
    fn errors_with_spans() {
        assert_eq!(error("x + y"), (SyntaxError::UnknownName("y".into()), 4..5));
        // A bare name takes a shortcut when it is known, not when it is unknown.
        assert_eq!(error("y_2"), (SyntaxError::UnknownName("y_2".into()), 0..3));
        assert_eq!(
            error("2 * foo(x)"),
            (SyntaxError::UnknownFunction("foo".into()), 4..7)
        );
        let arity = |function: &str, expected, found| SyntaxError::WrongArity {
            function: function.into(),
            expected,
            found,
        };
        assert_eq!(error("1 + sin(x, x)"), (arity("sin", 1, 2), 4..13));
        assert_eq!(error("f(x)"), (arity("f", 2, 1), 0..4));
        assert_eq!(error("min()"), (arity("min", 2, 0), 0..5));
        let unexpected = |expected, found: &str| SyntaxError::UnexpectedToken {
            expected,
            found: found.into(),
        };
        assert_eq!(
            error("x x"),
            (unexpected("an operator or the end", "x"), 2..3)
        );
        assert_eq!(
            error("(x))"),
            (unexpected("an operator or the end", ")"), 3..4)
        );
        assert_eq!(
            error("2x"),
            (unexpected("an operator or the end", "x"), 1..2)
        );
        assert_eq!(error("(x"), (SyntaxError::UnexpectedEnd, 2..2));
        assert_eq!(error(""), (SyntaxError::UnexpectedEnd, 0..0));
        assert_eq!(error("x *"), (SyntaxError::UnexpectedEnd, 3..3));
        assert_eq!(
            error("x * )"),
            (unexpected("a number, a name or `(`", ")"), 4..5)
        );
        assert_eq!(error("f(x; x)"), (SyntaxError::UnexpectedChar(';'), 3..4));
        assert_eq!(error("f(x x)"), (unexpected("`,` or `)`", "x"), 4..5));
        assert_eq!(error("x + é"), (SyntaxError::UnexpectedChar('é'), 4..6));
        assert_eq!(
            error("1.2.3"),
            (SyntaxError::BadNumber("1.2.3".into()), 0..5)
        );
        assert_eq!(error("x + 2e"), (SyntaxError::BadNumber("2e".into()), 4..6));
        assert_eq!(error(" . "), (SyntaxError::BadNumber(".".into()), 1..2));
        let deep = "(".repeat(100_000);
        assert_eq!(error(&deep), (SyntaxError::TooDeep(MAX_DEPTH), 256..257));
        // Just below the limit is fine (and fits the 2 MiB test-thread stack).
        let ok = "(".repeat(MAX_DEPTH - 4) + "-x^-x" + &")".repeat(MAX_DEPTH - 4);
        assert!(Arena::new().parse(&ok, &mut |a, _| Some(a.time())).is_ok());
        let minus = "-".repeat(100_000) + "x";
        assert_eq!(error(&minus).0, SyntaxError::TooDeep(MAX_DEPTH));
    }

    #[test]
    fn never_panics_on_junk() {
        let mut a = Arena::new();
        for src in [
            "é", "((", "))", ",", "^", "x^", "1e+", "sin(", "sin(,)", "∑x", "\u{0}", "f(", "1 2",
        ] {
            let _ = a.parse(src, &mut |_, _| None);
        }
    }
}
