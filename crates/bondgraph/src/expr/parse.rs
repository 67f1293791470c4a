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

    fn expr(&mut self) -> Result<ExprId> {
        let mut acc = self.term()?;
        loop {
            let op = self.peek();
            if !matches!(op, Tok::Plus | Tok::Minus) {
                return Ok(acc);
            }
            self.bump();
            let rhs = self.term()?;
            acc = if op == Tok::Plus {
                self.arena.add(acc, rhs)
            } else {
                self.arena.sub(acc, rhs)
            };
        }
    }

    fn term(&mut self) -> Result<ExprId> {
        let mut acc = self.unary()?;
        loop {
            let op = self.peek();
            if !matches!(op, Tok::Star | Tok::Slash) {
                return Ok(acc);
            }
            self.bump();
            let rhs = self.unary()?;
            acc = if op == Tok::Star {
                self.arena.mul(acc, rhs)
            } else {
                self.arena.div(acc, rhs)
            };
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
