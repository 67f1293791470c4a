//! Printers for plain text, LaTeX and Rust.
//!
//! All three share one reading of the canonical form (a [`View`]: sums with signed
//! terms, products with a sign, a coefficient, a numerator and a denominator) and
//! one driver that expands pieces from an explicit stack, so printing never
//! recurses and deep expressions cannot overflow the stack.

use super::num::{self, same};
use super::{Arena, ExprId, ExternalId, Func1, Func2, Node};

/// Binding strength of printed forms: a form is parenthesised where its
/// precedence is below what its position requires.
const SUM: u8 = 1;
const PRODUCT: u8 = 2;
/// A negative number (`-2`). A negated product (`-x`, `-2 * x`) ranks as a
/// product: it reads back the same however the minus binds.
const NEG: u8 = 3;
const POWER: u8 = 4;
const ATOM: u8 = 5;

/// Something to print: a node, or a form derived from one that the arena need not
/// hold as a node.
#[derive(Clone, Copy)]
enum Item {
    Node(ExprId),
    Num(f64),
    /// The negation of a sum's term that is a product with a negative coefficient.
    Neg(ExprId),
    /// `base ^ exponent` with a positive exponent (a denominator factor).
    Pow(ExprId, f64),
}

/// The printable shape of an [`Item`].
enum View {
    Num(f64),
    Leaf(ExprId),
    /// Terms with their sign (`true`: subtracted); a positive term leads if any.
    Sum(Vec<(bool, Item)>),
    Product {
        neg: bool,
        coef: Option<f64>,
        numer: Vec<Item>,
        denom: Vec<Item>,
    },
    Pow(Item, Item),
    Call1(Func1, ExprId),
    Call2(Func2, ExprId, ExprId),
    External(ExternalId, Vec<ExprId>),
}

fn is_negative_term(arena: &Arena, e: ExprId) -> bool {
    match arena.node(e) {
        Node::Mul(ops) => arena.as_num(ops[0]).is_some_and(|c| c < 0.0),
        _ => false,
    }
}

fn view(arena: &Arena, item: Item) -> View {
    let id = match item {
        Item::Num(v) => return View::Num(v),
        Item::Pow(b, e) if same(e, 1.0) => return view(arena, Item::Node(b)),
        Item::Pow(b, e) => return View::Pow(Item::Node(b), Item::Num(e)),
        Item::Neg(id) => {
            let Node::Mul(ops) = arena.node(id) else {
                unreachable!("only products with a negative coefficient are negated")
            };
            return product_view(arena, ops, true);
        }
        Item::Node(id) => id,
    };
    match arena.node(id) {
        Node::Num(v) => View::Num(*v),
        Node::Time | Node::Symbol(..) => View::Leaf(id),
        Node::Add(ops) => {
            let (constant, rest) = match arena.as_num(ops[0]) {
                Some(c) => (Some(c), &ops[1..]),
                None => (None, &ops[..]),
            };
            let mut terms: Vec<(bool, Item)> = rest
                .iter()
                .map(|&t| match is_negative_term(arena, t) {
                    true => (true, Item::Neg(t)),
                    false => (false, Item::Node(t)),
                })
                .collect();
            if let Some(c) = constant {
                terms.push((c < 0.0, Item::Num(c.abs())));
            }
            // Prefer `y - x` to `-x + y`.
            if let Some(i) = terms.iter().position(|&(neg, _)| !neg) {
                let first = terms.remove(i);
                terms.insert(0, first);
            }
            View::Sum(terms)
        }
        Node::Mul(ops) => product_view(arena, ops, false),
        Node::Pow(b, e) => match arena.as_num(*e) {
            Some(v) if reciprocal(arena, *b, *e) => View::Product {
                neg: false,
                coef: None,
                numer: Vec::new(),
                denom: vec![Item::Pow(*b, -v)],
            },
            _ => View::Pow(Item::Node(*b), Item::Node(*e)),
        },
        Node::Call1(f, a) => View::Call1(*f, *a),
        Node::Call2(f, a, b) => View::Call2(*f, *a, *b),
        Node::External(f, args) => View::External(*f, args.to_vec()),
    }
}

/// Whether `b^e` prints as `1 / b^(-e)`: for negative exponents, except on a
/// number (an unfolded `0^-2`), whose positive power would fold when read back.
fn reciprocal(arena: &Arena, b: ExprId, e: ExprId) -> bool {
    match arena.as_num(e) {
        Some(v) => v < 0.0 && (arena.as_num(b).is_none() || same(v, -1.0)),
        None => false,
    }
}

fn product_view(arena: &Arena, ops: &[ExprId], negate: bool) -> View {
    let (c, factors) = match arena.as_num(ops[0]) {
        Some(c) => (c, &ops[1..]),
        None => (1.0, ops),
    };
    let c = if negate { -c } else { c };
    let mut numer = Vec::new();
    let mut denom = Vec::new();
    for &f in factors {
        match arena.node(f) {
            Node::Pow(b, e) if reciprocal(arena, *b, *e) => {
                denom.push(Item::Pow(*b, -arena.as_num(*e).unwrap_or(-1.0)));
            }
            _ => numer.push(Item::Node(f)),
        }
    }
    let mut mag = c.abs();
    // `x / 3` instead of `0.3333333333333333 * x`, when reading it back gives the
    // very same coefficient.
    if mag > 0.0 && mag < 1.0 {
        let d = 1.0 / mag;
        if d.fract() == 0.0 && d <= 1e15 && same(num::pow(d, -1.0), mag) {
            denom.insert(0, Item::Num(d));
            mag = 1.0;
        }
    }
    let neg = c < 0.0;
    if !neg && same(mag, 1.0) && numer.len() == 1 && denom.is_empty() {
        return view(arena, numer[0]);
    }
    View::Product {
        neg,
        coef: (!same(mag, 1.0)).then_some(mag),
        numer,
        denom,
    }
}

/// A piece of output still to be written.
enum Piece {
    Lit(&'static str),
    Owned(String),
    /// A symbol's name (or `t`), as it is.
    Name(ExprId),
    /// An item, parenthesised when its precedence is below the given one.
    Item(Item, u8),
}

/// What differs between the output languages.
trait Style {
    fn parens(&self) -> (&'static str, &'static str);
    fn prec(&self, v: &View) -> u8;
    /// Pieces of `v`, in output order.
    fn expand(&self, arena: &Arena, v: View, out: &mut Vec<Piece>);
}

fn render(arena: &Arena, style: &dyn Style, e: ExprId) -> String {
    // Room for a typical law, so that most renderings never grow a buffer.
    let mut s = String::with_capacity(128);
    let mut stack = Vec::with_capacity(32);
    stack.push(Piece::Item(Item::Node(e), 0));
    let mut buf = Vec::with_capacity(16);
    while let Some(p) = stack.pop() {
        match p {
            Piece::Lit(l) => s.push_str(l),
            Piece::Owned(o) => s.push_str(&o),
            Piece::Name(id) => s.push_str(arena.leaf_name(id)),
            Piece::Item(item, min) => {
                let v = view(arena, item);
                let wrap = style.prec(&v) < min;
                let (open, close) = style.parens();
                if wrap {
                    buf.push(Piece::Lit(open));
                }
                style.expand(arena, v, &mut buf);
                if wrap {
                    buf.push(Piece::Lit(close));
                }
                stack.extend(buf.drain(..).rev());
            }
        }
    }
    s
}

/// Shortest round-trip decimal, in exponent form when very large or small.
fn number(v: f64) -> String {
    let a = v.abs();
    if a.is_infinite() {
        // Reads back as infinity: the literal overflows.
        return if v > 0.0 { "1e999" } else { "-1e999" }.to_owned();
    }
    if a != 0.0 && !(1e-5..1e16).contains(&a) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// Pushes `items` separated by `sep`, each needing precedence `min`.
fn join(out: &mut Vec<Piece>, items: impl IntoIterator<Item = Item>, sep: &'static str, min: u8) {
    for (i, it) in items.into_iter().enumerate() {
        if i > 0 {
            out.push(Piece::Lit(sep));
        }
        out.push(Piece::Item(it, min));
    }
}

fn expand_sum(out: &mut Vec<Piece>, terms: Vec<(bool, Item)>) {
    for (i, (neg, t)) in terms.into_iter().enumerate() {
        out.push(Piece::Lit(match (i, neg) {
            (0, false) => "",
            (0, true) => "-",
            (_, false) => " + ",
            (_, true) => " - ",
        }));
        out.push(Piece::Item(t, PRODUCT));
    }
}

/// The numerator of a product: coefficient and factors joined by `times`, or
/// `one` when there are none. A numerator of one factor is printed at
/// precedence `alone` (0 where braces group it already, as in `\frac`).
fn expand_numer(
    out: &mut Vec<Piece>,
    coef: Option<f64>,
    numer: Vec<Item>,
    times: &'static str,
    one: &'static str,
    alone: u8,
) {
    let count = usize::from(coef.is_some()) + numer.len();
    if count == 0 {
        out.push(Piece::Lit(one));
    }
    let min = if count == 1 { alone } else { NEG };
    join(
        out,
        coef.map(Item::Num).into_iter().chain(numer),
        times,
        min,
    );
}

/// A product written inline as `-c * a * b / d / e` (text and Rust): `one` stands
/// for an empty numerator, each divisor is printed at precedence `divisor`.
fn expand_quotient(
    out: &mut Vec<Piece>,
    neg: bool,
    coef: Option<f64>,
    numer: Vec<Item>,
    denom: Vec<Item>,
    one: &'static str,
    divisor: u8,
) {
    if neg {
        out.push(Piece::Lit("-"));
    }
    expand_numer(out, coef, numer, " * ", one, NEG);
    for d in denom {
        out.push(Piece::Lit(" / "));
        out.push(Piece::Item(d, divisor));
    }
}

fn expand_args(out: &mut Vec<Piece>, args: impl IntoIterator<Item = ExprId>) {
    join(out, args.into_iter().map(Item::Node), ", ", 0);
}

fn common_prec(v: &View) -> u8 {
    match v {
        View::Num(x) if *x < 0.0 => NEG,
        View::Sum(_) => SUM,
        View::Product { .. } => PRODUCT,
        View::Pow(..) => POWER,
        _ => ATOM,
    }
}

/// Infix text that [`super::parse`] reads back to the same node.
struct Text;

impl Style for Text {
    fn parens(&self) -> (&'static str, &'static str) {
        ("(", ")")
    }
    fn prec(&self, v: &View) -> u8 {
        common_prec(v)
    }
    fn expand(&self, arena: &Arena, v: View, out: &mut Vec<Piece>) {
        match v {
            View::Num(x) => out.push(Piece::Owned(if x.is_nan() {
                "NaN".into()
            } else {
                number(x)
            })),
            View::Leaf(id) => out.push(Piece::Name(id)),
            View::Sum(terms) => expand_sum(out, terms),
            View::Product {
                neg,
                coef,
                numer,
                denom,
            } => expand_quotient(out, neg, coef, numer, denom, "1", POWER),
            View::Pow(b, e) => {
                out.push(Piece::Item(b, ATOM));
                out.push(Piece::Lit("^"));
                out.push(Piece::Item(e, POWER));
            }
            View::Call1(f, a) => {
                out.push(Piece::Lit(f.name()));
                out.push(Piece::Lit("("));
                expand_args(out, [a]);
                out.push(Piece::Lit(")"));
            }
            View::Call2(f, a, b) => {
                out.push(Piece::Lit(f.name()));
                out.push(Piece::Lit("("));
                expand_args(out, [a, b]);
                out.push(Piece::Lit(")"));
            }
            View::External(f, args) => {
                out.push(Piece::Owned(format!("{}(", arena.external_name(f))));
                expand_args(out, args);
                out.push(Piece::Lit(")"));
            }
        }
    }
}

pub(super) fn text(arena: &Arena, e: ExprId) -> String {
    render(arena, &Text, e)
}

/// LaTeX math.
struct Latex;

const GREEK: [&str; 35] = [
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "varepsilon",
    "zeta",
    "eta",
    "theta",
    "vartheta",
    "iota",
    "kappa",
    "lambda",
    "mu",
    "nu",
    "xi",
    "pi",
    "rho",
    "sigma",
    "tau",
    "upsilon",
    "phi",
    "varphi",
    "chi",
    "psi",
    "omega",
    "Gamma",
    "Delta",
    "Theta",
    "Lambda",
    "Xi",
    "Pi",
    "Sigma",
    "Phi",
    "Omega",
];

/// One part of a name: Greek letters as macros, single characters and numbers as
/// they are, words upright.
fn latex_word(w: &str) -> String {
    if GREEK.contains(&w) || w == "Psi" || w == "Upsilon" {
        format!("\\{w}")
    } else if w.chars().count() <= 1 || w.chars().all(|c| c.is_ascii_digit()) {
        escape_latex(w)
    } else {
        format!("\\mathrm{{{}}}", escape_latex(w))
    }
}

/// `p_mass` → `p_{\mathrm{mass}}`, `omega_0` → `\omega_{0}`, `x_i_j` → `x_{i,j}`.
fn latex_name(name: &str) -> String {
    match name.split_once('_') {
        Some((head, sub)) if !head.is_empty() && !sub.is_empty() => {
            let parts: Vec<String> = sub.split('_').map(latex_word).collect();
            format!("{}_{{{}}}", latex_word(head), parts.join(","))
        }
        _ => latex_word(name),
    }
}

fn escape_latex(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        if "#$%&_{}".contains(c) {
            out.push('\\');
        }
        out.push(c);
    }
    out
}

/// What goes around the argument of a built-in.
fn latex_func1(f: Func1) -> (&'static str, &'static str) {
    match f {
        Func1::Sin => ("\\sin\\left(", "\\right)"),
        Func1::Cos => ("\\cos\\left(", "\\right)"),
        Func1::Tan => ("\\tan\\left(", "\\right)"),
        Func1::Exp => ("\\exp\\left(", "\\right)"),
        Func1::Ln => ("\\ln\\left(", "\\right)"),
        Func1::Sqrt => ("\\sqrt{", "}"),
        Func1::Abs => ("\\left|", "\\right|"),
        Func1::Sign => ("\\operatorname{sign}\\left(", "\\right)"),
        Func1::Step => ("\\operatorname{step}\\left(", "\\right)"),
    }
}

impl Style for Latex {
    fn parens(&self) -> (&'static str, &'static str) {
        ("\\left(", "\\right)")
    }
    fn prec(&self, v: &View) -> u8 {
        common_prec(v)
    }
    fn expand(&self, arena: &Arena, v: View, out: &mut Vec<Piece>) {
        let call = |out: &mut Vec<Piece>, name: Piece, args: &[ExprId]| {
            out.push(name);
            out.push(Piece::Lit("\\left("));
            expand_args(out, args.iter().copied());
            out.push(Piece::Lit("\\right)"));
        };
        match v {
            View::Num(x) => {
                let s = number(x);
                out.push(Piece::Owned(match s.split_once('e') {
                    _ if x.is_infinite() => if x > 0.0 { "\\infty" } else { "-\\infty" }.into(),
                    _ if x.is_nan() => "\\mathrm{NaN}".into(),
                    Some((m, e)) => format!("{m} \\cdot 10^{{{e}}}"),
                    None => s,
                }));
            }
            View::Leaf(id) => out.push(Piece::Owned(match arena.node(id) {
                Node::Symbol(_, name) => latex_name(name),
                _ => "t".to_owned(),
            })),
            View::Sum(terms) => expand_sum(out, terms),
            View::Product {
                neg,
                coef,
                numer,
                denom,
            } => {
                if neg {
                    out.push(Piece::Lit("-"));
                }
                if denom.is_empty() {
                    expand_numer(out, coef, numer, " \\cdot ", "1", NEG);
                } else {
                    // The braces of \\frac group already: a lone numerator or
                    // denominator needs no parentheses.
                    out.push(Piece::Lit("\\frac{"));
                    expand_numer(out, coef, numer, " \\cdot ", "1", 0);
                    out.push(Piece::Lit("}{"));
                    let min = if denom.len() == 1 { 0 } else { NEG };
                    join(out, denom, " \\cdot ", min);
                    out.push(Piece::Lit("}"));
                }
            }
            View::Pow(b, e) => {
                out.push(Piece::Item(b, ATOM));
                out.push(Piece::Lit("^{"));
                out.push(Piece::Item(e, 0));
                out.push(Piece::Lit("}"));
            }
            View::Call1(f, a) => {
                let (open, close) = latex_func1(f);
                out.push(Piece::Lit(open));
                out.push(Piece::Item(Item::Node(a), 0));
                out.push(Piece::Lit(close));
            }
            View::Call2(f, a, b) => {
                let name = match f {
                    Func2::Atan2 => "\\operatorname{atan2}",
                    Func2::Min => "\\min",
                    Func2::Max => "\\max",
                };
                call(out, Piece::Lit(name), &[a, b]);
            }
            View::External(f, args) => {
                let name = escape_latex(arena.external_name(f));
                call(
                    out,
                    Piece::Owned(format!("\\operatorname{{{name}}}")),
                    &args,
                );
            }
        }
    }
}

pub(super) fn latex(arena: &Arena, e: ExprId) -> String {
    render(arena, &Latex, e)
}

/// A Rust `f64` expression.
struct Rust;

/// A float literal: always with a decimal point or exponent.
fn rust_literal(x: f64) -> String {
    if x.is_nan() {
        return "f64::NAN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 {
            "f64::INFINITY"
        } else {
            "f64::NEG_INFINITY"
        }
        .into();
    }
    let s = number(x);
    if s.contains(['.', 'e']) { s } else { s + ".0" }
}

/// A method receiver: a bare float literal would have an ambiguous type, so it
/// gets an `f64` suffix (and parentheses when negative).
fn receiver(arena: &Arena, item: Item, out: &mut Vec<Piece>) {
    let value = match item {
        Item::Num(x) => Some(x),
        Item::Node(id) => arena.as_num(id),
        _ => None,
    };
    match value {
        Some(x) if x.is_finite() && x < 0.0 => {
            out.push(Piece::Owned(format!("({}_f64)", rust_literal(x))))
        }
        Some(x) if x.is_finite() => out.push(Piece::Owned(format!("{}_f64", rust_literal(x)))),
        _ => out.push(Piece::Item(item, ATOM)),
    }
}

/// How a built-in prints in Rust.
enum RustCall {
    /// A method of `f64`, called on the argument.
    Method(&'static str),
    /// Code around the argument (which appears once).
    Wrap(&'static str, &'static str),
}

fn rust_func1(f: Func1) -> RustCall {
    match f {
        Func1::Sin => RustCall::Method(".sin()"),
        Func1::Cos => RustCall::Method(".cos()"),
        Func1::Tan => RustCall::Method(".tan()"),
        Func1::Sqrt => RustCall::Method(".sqrt()"),
        Func1::Exp => RustCall::Method(".exp()"),
        Func1::Ln => RustCall::Method(".ln()"),
        Func1::Abs => RustCall::Method(".abs()"),
        // `f64::signum` is ±1 at zero, so sign(0) = 0 needs spelling out.
        Func1::Sign => RustCall::Wrap(
            "({ let s: f64 = ",
            "; if s > 0.0 { 1.0 } else if s < 0.0 { -1.0 } else { s } })",
        ),
        Func1::Step => RustCall::Wrap("(if ", " >= 0.0 { 1.0 } else { 0.0 })"),
    }
}

impl Style for Rust {
    fn parens(&self) -> (&'static str, &'static str) {
        ("(", ")")
    }
    fn prec(&self, v: &View) -> u8 {
        match v {
            // Method calls bind tighter than any operator.
            View::Pow(..) => ATOM,
            _ => common_prec(v),
        }
    }
    fn expand(&self, arena: &Arena, v: View, out: &mut Vec<Piece>) {
        let method = |out: &mut Vec<Piece>, recv: ExprId, name: &'static str| {
            receiver(arena, Item::Node(recv), out);
            out.push(Piece::Lit(name));
        };
        match v {
            View::Num(x) => out.push(Piece::Owned(rust_literal(x))),
            View::Leaf(id) => out.push(Piece::Name(id)),
            View::Sum(terms) => expand_sum(out, terms),
            View::Product {
                neg,
                coef,
                numer,
                denom,
            } => expand_quotient(out, neg, coef, numer, denom, "1.0", ATOM),
            View::Pow(b, e) => {
                receiver(arena, b, out);
                let exponent = match e {
                    Item::Num(x) => Some(x),
                    Item::Node(id) => arena.as_num(id),
                    _ => None,
                };
                match exponent {
                    Some(x) => match num::as_int(x) {
                        Some(n) => out.push(Piece::Owned(format!(".powi({n})"))),
                        None => out.push(Piece::Owned(format!(".powf({})", rust_literal(x)))),
                    },
                    None => {
                        out.push(Piece::Lit(".powf("));
                        out.push(Piece::Item(e, 0));
                        out.push(Piece::Lit(")"));
                    }
                }
            }
            View::Call1(f, a) => match rust_func1(f) {
                RustCall::Method(name) => method(out, a, name),
                RustCall::Wrap(open, close) => {
                    out.push(Piece::Lit(open));
                    out.push(Piece::Item(Item::Node(a), 0));
                    out.push(Piece::Lit(close));
                }
            },
            View::Call2(f, a, b) => {
                method(
                    out,
                    a,
                    match f {
                        Func2::Atan2 => ".atan2(",
                        Func2::Min => ".min(",
                        Func2::Max => ".max(",
                    },
                );
                out.push(Piece::Item(Item::Node(b), 0));
                out.push(Piece::Lit(")"));
            }
            View::External(f, args) => {
                out.push(Piece::Owned(format!("{}(", arena.external_name(f))));
                expand_args(out, args);
                out.push(Piece::Lit(")"));
            }
        }
    }
}

pub(super) fn rust(arena: &Arena, e: ExprId) -> String {
    render(arena, &Rust, e)
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;
    use std::sync::Arc;

    use super::super::{Arena, ExprId, SymbolKind};

    /// An arena with a few symbols, `t`, and an external `f(a, b)`.
    fn setup() -> (Arena, HashMap<String, ExprId>) {
        let mut a = Arena::new();
        let mut names = HashMap::new();
        for n in [
            "x", "y", "z", "k", "m", "p_mass", "alpha", "omega_0", "Omega",
        ] {
            names.insert(n.to_owned(), a.symbol(SymbolKind::State, n));
        }
        names.insert("t".to_owned(), a.time());
        a.register_external("f", 2, Arc::new(|v: &[f64]| v[0] * v[1]))
            .expect("fresh name");
        (a, names)
    }

    /// (source, text, LaTeX, Rust)
    const CASES: &[(&str, &str, &str, &str)] = &[
        ("1 + x", "x + 1", "x + 1", "x + 1.0"),
        ("x - y", "x - y", "x - y", "x - y"),
        ("-y + x", "x - y", "x - y", "x - y"),
        ("-x - y", "-x - y", "-x - y", "-x - y"),
        ("1 - x", "1 - x", "1 - x", "1.0 - x"),
        ("x * -2", "-2 * x", "-2 \\cdot x", "-2.0 * x"),
        ("x / 2", "x / 2", "\\frac{x}{2}", "x / 2.0"),
        ("-x / 4", "-x / 4", "-\\frac{x}{4}", "-x / 4.0"),
        ("x / y", "x / y", "\\frac{x}{y}", "x / y"),
        ("x^-1", "1 / x", "\\frac{1}{x}", "1.0 / x"),
        ("x^-2", "1 / x^2", "\\frac{1}{x^{2}}", "1.0 / x.powi(2)"),
        (
            "x*y/(z*k)",
            "x * y / z / k",
            "\\frac{x \\cdot y}{z \\cdot k}",
            "x * y / z / k",
        ),
        (
            "2.5*x/y",
            "2.5 * x / y",
            "\\frac{2.5 \\cdot x}{y}",
            "2.5 * x / y",
        ),
        (
            "(x+y)/(z+k)",
            "(x + y) / (z + k)",
            "\\frac{x + y}{z + k}",
            "(x + y) / (z + k)",
        ),
        (
            "(x+y)*x/(z*(z+k))",
            "x * (x + y) / z / (z + k)",
            "\\frac{x \\cdot \\left(x + y\\right)}{z \\cdot \\left(z + k\\right)}",
            "x * (x + y) / z / (z + k)",
        ),
        (
            "(x+y)^2",
            "(x + y)^2",
            "\\left(x + y\\right)^{2}",
            "(x + y).powi(2)",
        ),
        ("x^0.5", "x^0.5", "x^{0.5}", "x.powf(0.5)"),
        ("x^y", "x^y", "x^{y}", "x.powf(y)"),
        ("x^y^z", "x^y^z", "x^{y^{z}}", "x.powf(y.powf(z))"),
        (
            "(x^y)^z",
            "(x^y)^z",
            "\\left(x^{y}\\right)^{z}",
            "x.powf(y).powf(z)",
        ),
        (
            "(-2)^x",
            "(-2)^x",
            "\\left(-2\\right)^{x}",
            "(-2.0_f64).powf(x)",
        ),
        ("2^x", "2^x", "2^{x}", "2.0_f64.powf(x)"),
        ("-x^2", "-x^2", "-x^{2}", "-x.powi(2)"),
        ("-(x+y)", "-(x + y)", "-\\left(x + y\\right)", "-(x + y)"),
        (
            "k*(x - y)",
            "k * (x - y)",
            "k \\cdot \\left(x - y\\right)",
            "k * (x - y)",
        ),
        (
            "sqrt(x^2 + 1)",
            "sqrt(x^2 + 1)",
            "\\sqrt{x^{2} + 1}",
            "(x.powi(2) + 1.0).sqrt()",
        ),
        (
            "sin(x)^2",
            "sin(x)^2",
            "\\sin\\left(x\\right)^{2}",
            "x.sin().powi(2)",
        ),
        ("exp(-t)", "exp(-t)", "\\exp\\left(-t\\right)", "(-t).exp()"),
        (
            "ln(-2)",
            "ln(-2)",
            "\\ln\\left(-2\\right)",
            "(-2.0_f64).ln()",
        ),
        ("abs(x)", "abs(x)", "\\left|x\\right|", "x.abs()"),
        (
            "atan2(y, x)",
            "atan2(y, x)",
            "\\operatorname{atan2}\\left(y, x\\right)",
            "y.atan2(x)",
        ),
        (
            "max(x, 3)",
            "max(x, 3)",
            "\\max\\left(x, 3\\right)",
            "x.max(3.0)",
        ),
        (
            "f(x, 1)",
            "f(x, 1)",
            "\\operatorname{f}\\left(x, 1\\right)",
            "f(x, 1.0)",
        ),
        (
            "p_mass / m",
            "p_mass / m",
            "\\frac{p_{\\mathrm{mass}}}{m}",
            "p_mass / m",
        ),
        (
            "alpha * omega_0 * Omega",
            "alpha * omega_0 * Omega",
            "\\alpha \\cdot \\omega_{0} \\cdot \\Omega",
            "alpha * omega_0 * Omega",
        ),
        (
            "1.5e-7 * x",
            "1.5e-7 * x",
            "1.5 \\cdot 10^{-7} \\cdot x",
            "1.5e-7 * x",
        ),
        ("1/0", "1 / 0", "\\frac{1}{0}", "1.0 / 0.0"),
        ("0^-2", "0^(-2)", "0^{-2}", "0.0_f64.powi(-2)"),
        (
            "step(x - 1)",
            "step(x - 1)",
            "\\operatorname{step}\\left(x - 1\\right)",
            "(if x - 1.0 >= 0.0 { 1.0 } else { 0.0 })",
        ),
        (
            "sign(x)",
            "sign(x)",
            "\\operatorname{sign}\\left(x\\right)",
            "({ let s: f64 = x; if s > 0.0 { 1.0 } else if s < 0.0 { -1.0 } else { s } })",
        ),
    ];

    #[test]
    fn exact_output_and_round_trip() {
        let (mut a, names) = setup();
        for &(src, text, latex, rust) in CASES {
            let e = a.parse(src, &mut |_, n| names.get(n).copied()).expect(src);
            assert_eq!(a.to_text(e), text, "text of {src}");
            assert_eq!(a.to_latex(e), latex, "LaTeX of {src}");
            assert_eq!(a.to_rust(e), rust, "Rust of {src}");
            let back = a
                .parse(text, &mut |_, n| names.get(n).copied())
                .expect(text);
            assert_eq!(back, e, "round trip of {src}");
        }
    }

    #[test]
    fn extreme_numbers_round_trip() {
        let (mut a, _) = setup();
        for v in [
            1e300,
            1e-300,
            0.1,
            1.0 / 3.0,
            -2.5e-12,
            123456789.125,
            f64::INFINITY,
        ] {
            let e = a.num(v);
            let back = a.parse(&a.to_text(e), &mut |_, _| None).expect("number");
            assert_eq!(back, e, "{v}");
        }
        let e = a.num(2.0);
        assert_eq!(a.to_rust(e), "2.0");
        let e = a.num(1e300);
        assert_eq!(a.to_rust(e), "1e300");
    }

    #[test]
    fn deep_expression_prints_without_recursion() {
        let (mut a, names) = setup();
        let mut e = names["x"];
        for _ in 0..20_000 {
            e = a.call1(super::Func1::Sin, e);
        }
        let s = a.to_text(e);
        assert!(s.starts_with("sin(sin("));
        assert_eq!(s.len(), 20_000 * 5 + 1);
    }
}
