//! Source code from expressions: self-contained C and Rust that compute what
//! [`Arena::eval`] computes, for programs that run without bondkit.
//!
//! A [`Unit`] is one source file: a comment header, integer and array
//! constants, and [`Function`]s. Each function takes named scalar and array
//! arguments, whose entries are leaves of the arena (symbols or `t`), and
//! writes a list of named output expressions into one output array:
//!
//! ```
//! use symbolic::codegen::{Arg, Function, Unit};
//! use symbolic::{Arena, SymbolKind};
//!
//! let mut a = Arena::new();
//! let x = a.symbol(SymbolKind::State, "x");
//! let k = a.symbol(SymbolKind::Parameter, "k");
//! let force = a.parse("-k * x", &mut |_, n| match n {
//!     "x" => Some(x),
//!     "k" => Some(k),
//!     _ => None,
//! })?;
//! let mut unit = Unit::new("spring", "a linear spring");
//! unit.functions.push(Function {
//!     name: "force".into(),
//!     doc: "The spring's force.".into(),
//!     args: vec![Arg::scalar("x", x), Arg::scalar("k", k)],
//!     output: "f".into(),
//!     values: vec![("f".into(), force)],
//! });
//! let c = symbolic::codegen::c(&a, &unit)?;
//! assert!(c.contains("void spring_force(double x, double k, double f[1])"));
//! let rust = symbolic::codegen::rust(&a, &unit)?;
//! assert!(rust.contains("pub fn force(x: f64, k: f64, f: &mut [f64; 1])"));
//! # Ok::<(), symbolic::Error>(())
//! ```
//!
//! # How the code is laid out
//!
//! The output expressions of a function are lowered together, as for a
//! [`crate::Tape`]: the arena's sharing and a second hash-consing pass give
//! each distinct sub-expression one temporary, emitted in dependency order,
//! so the code grows linearly with the number of distinct nodes even when an
//! expression printed as a tree would grow exponentially. Sums, products,
//! divisions and powers are computed in the order tree evaluation uses, so a
//! C compiler that does not contract `a * b + c` into a fused multiply-add
//! (`-ffp-contract=off`) reproduces bondkit's results bit for bit.
//!
//! External functions become callbacks the user supplies: in C a declared
//! `double NAME(double, ...)` to link against, in Rust a method of a trait
//! the generated code declares (`Externals`), passed as a last argument to
//! every function.

mod c;
mod rust;

use crate::error::{Error, Result};
use crate::tape::lower::{self, Bin, Op, Un};
use crate::{Arena, ExprId, Func1, Func2};

/// One generated source file.
#[derive(Debug, Clone, PartialEq)]
pub struct Unit {
    /// Prefix of every C name (`PREFIX_rhs`, `PREFIX_N_STATES`); the Rust code
    /// is meant to be a module of this name and uses no prefix.
    pub prefix: String,
    /// The header comment, one line per entry.
    pub header: Vec<String>,
    /// Integer constants (sizes).
    pub sizes: Vec<Size>,
    /// Constant arrays of numbers or names.
    pub arrays: Vec<Array>,
    /// The functions.
    pub functions: Vec<Function>,
}

impl Unit {
    /// An empty unit with a prefix and one header line.
    pub fn new(prefix: &str, header: &str) -> Unit {
        Unit {
            prefix: prefix.to_string(),
            header: vec![header.to_string()],
            sizes: Vec::new(),
            arrays: Vec::new(),
            functions: Vec::new(),
        }
    }
}

/// A named integer constant.
#[derive(Debug, Clone, PartialEq)]
pub struct Size {
    /// Its name, upper case (`N_STATES`).
    pub name: String,
    /// What it counts.
    pub doc: String,
    /// Its value.
    pub value: usize,
}

/// A named constant array.
#[derive(Debug, Clone, PartialEq)]
pub struct Array {
    /// Its name, upper case (`STATE_NAMES`).
    pub name: String,
    /// What it holds.
    pub doc: String,
    /// Its entries.
    pub values: Values,
}

/// The entries of an [`Array`].
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// Numbers.
    Numbers(Vec<f64>),
    /// Names (strings).
    Names(Vec<String>),
}

impl Values {
    fn len(&self) -> usize {
        match self {
            Values::Numbers(v) => v.len(),
            Values::Names(v) => v.len(),
        }
    }
}

/// One argument of a [`Function`].
#[derive(Debug, Clone, PartialEq)]
pub enum Arg {
    /// A scalar: the leaf it binds.
    Scalar {
        /// The argument's name.
        name: String,
        /// The leaf (symbol or `t`).
        leaf: ExprId,
    },
    /// An array: entry `i` binds `leaves[i]`.
    Array {
        /// The argument's name.
        name: String,
        /// The leaves, in order.
        leaves: Vec<ExprId>,
    },
}

impl Arg {
    /// A scalar argument.
    pub fn scalar(name: &str, leaf: ExprId) -> Arg {
        Arg::Scalar {
            name: name.to_string(),
            leaf,
        }
    }
    /// An array argument.
    pub fn array(name: &str, leaves: Vec<ExprId>) -> Arg {
        Arg::Array {
            name: name.to_string(),
            leaves,
        }
    }
    fn name(&self) -> &str {
        match self {
            Arg::Scalar { name, .. } | Arg::Array { name, .. } => name,
        }
    }
}

/// A function from its arguments to an array of output values.
#[derive(Debug, Clone, PartialEq)]
pub struct Function {
    /// Its name (prefixed in C).
    pub name: String,
    /// Its doc comment.
    pub doc: String,
    /// Its arguments, in order.
    pub args: Vec<Arg>,
    /// Name of the output array, the last argument.
    pub output: String,
    /// The outputs: a name (for the comment) and the expression.
    pub values: Vec<(String, ExprId)>,
}

/// Writes `unit` as a C file (C99 with `<math.h>`).
///
/// # Errors
/// [`Error::UnboundSymbol`] when an output depends on a leaf that no argument
/// binds; [`Error::BadName`] for a name that is not an identifier.
pub fn c(arena: &Arena, unit: &Unit) -> Result<String> {
    emit(
        arena,
        unit,
        &c::C {
            prefix: unit.prefix.clone(),
        },
    )
}

/// Writes `unit` as a Rust module (no dependencies, no `unsafe`).
///
/// # Errors
/// As [`c`].
pub fn rust(arena: &Arena, unit: &Unit) -> Result<String> {
    emit(arena, unit, &rust::Rust)
}

/// A reference to a value in generated code: a literal, an argument, or a
/// temporary. Always an atom of the target's syntax (no operator in it at top
/// level), so it can be an operand as it is.
type Atom = String;

/// What differs between C and Rust.
trait Target {
    /// A number literal.
    fn literal(&self, x: f64) -> Atom;
    /// Entry `i` of array argument `name` (the same in C and Rust).
    fn element(&self, name: &str, i: usize) -> Atom {
        format!("{name}[{i}]")
    }
    /// A built-in of one argument; may register a helper.
    fn func1(&self, f: Func1, a: &str, helpers: &mut Helpers) -> String;
    /// A built-in of two arguments.
    fn func2(&self, f: Func2, a: &str, b: &str) -> String;
    /// `a^n` for an integer `n` other than 2 and -1.
    fn powi(&self, a: &str, n: i32, helpers: &mut Helpers) -> String;
    /// `a^b` with a non-integer constant `b`.
    fn powf(&self, a: &str, b: &str) -> String;
    /// `a^b` deciding at run time (as `num::pow`).
    fn pow(&self, a: &str, b: &str, helpers: &mut Helpers) -> String;
    /// A call of external function `name`.
    fn external(&self, name: &str, args: &[Atom]) -> String;
    /// The file's opening: header comment and what it includes.
    fn open(&self, unit: &Unit, externals: &[(String, usize)], out: &mut String);
    /// An integer constant.
    fn size(&self, unit: &Unit, size: &Size, out: &mut String);
    /// A constant array.
    fn array(&self, unit: &Unit, array: &Array, out: &mut String);
    /// The helpers used, before the functions.
    fn helpers(&self, helpers: &Helpers, out: &mut String);
    /// A function's signature and opening brace; `unused` names the
    /// arguments its values do not read.
    fn function_open(
        &self,
        unit: &Unit,
        f: &Function,
        externals: bool,
        unused: &[&str],
        out: &mut String,
    );
    /// `let`/`const double` of temporary `k`.
    fn temporary(&self, k: usize, value: &str, out: &mut String);
    /// Entry `i` of the output array gets `value`.
    fn assign(&self, output: &str, i: usize, value: &str, out: &mut String);
}

/// Which helper functions the code calls (emitted once each, before use).
#[derive(Debug, Default)]
struct Helpers {
    powi: bool,
    pow: bool,
}

/// Formats `x` so that it reads back to the same bits (shortest round trip).
fn round_trip(x: f64) -> String {
    let s = format!("{x:?}");
    if s.contains(['.', 'e']) { s } else { s + ".0" }
}

/// Name of temporary `k`.
fn temp(k: usize) -> Atom {
    format!("v{k}")
}

fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn check_name(name: &str) -> Result<()> {
    if is_identifier(name) {
        Ok(())
    } else {
        Err(Error::BadName {
            name: name.to_string(),
        })
    }
}

/// The external functions the unit's outputs call, by name and arity, sorted.
fn externals_of(arena: &Arena, unit: &Unit) -> Vec<(String, usize)> {
    let roots: Vec<ExprId> = unit
        .functions
        .iter()
        .flat_map(|f| f.values.iter().map(|&(_, e)| e))
        .collect();
    let mut found: Vec<(String, usize)> = crate::arena::post_order(&arena.store, &roots, |_| true)
        .into_iter()
        .filter_map(|id| match arena.node(id) {
            crate::Node::External(f, args) => {
                Some((arena.external_name(*f).to_string(), args.len()))
            }
            _ => None,
        })
        .collect();
    found.sort();
    found.dedup();
    found
}

fn emit(arena: &Arena, unit: &Unit, target: &dyn Target) -> Result<String> {
    check_name(&unit.prefix)?;
    let externals = externals_of(arena, unit);
    let names = unit
        .sizes
        .iter()
        .map(|s| &s.name)
        .chain(unit.arrays.iter().map(|a| &a.name))
        .chain(externals.iter().map(|e| &e.0));
    for name in names {
        check_name(name)?;
    }
    let mut out = String::new();
    target.open(unit, &externals, &mut out);
    for size in &unit.sizes {
        target.size(unit, size, &mut out);
    }
    for array in &unit.arrays {
        target.array(unit, array, &mut out);
    }
    let mut helpers = Helpers::default();
    let mut bodies = String::new();
    for f in &unit.functions {
        body(
            arena,
            unit,
            f,
            target,
            !externals.is_empty(),
            &mut helpers,
            &mut bodies,
        )?;
    }
    target.helpers(&helpers, &mut out);
    out += &bodies;
    Ok(out)
}

/// Writes function `f`: its outputs lowered together, one temporary for each
/// operation in dependency order.
fn body(
    arena: &Arena,
    unit: &Unit,
    f: &Function,
    target: &dyn Target,
    externals: bool,
    helpers: &mut Helpers,
    out: &mut String,
) -> Result<()> {
    check_name(&f.name)?;
    check_name(&f.output)?;
    let mut leaves = Vec::new();
    let mut slots: Vec<Atom> = Vec::new();
    for arg in &f.args {
        check_name(arg.name())?;
        match arg {
            Arg::Scalar { name, leaf } => {
                leaves.push(*leaf);
                slots.push(name.clone());
            }
            Arg::Array { name, leaves: ls } => {
                leaves.extend(ls);
                slots.extend((0..ls.len()).map(|i| target.element(name, i)));
            }
        }
    }
    let roots: Vec<ExprId> = f.values.iter().map(|&(_, e)| e).collect();
    let lowered = lower::lower(arena, &roots, &leaves)?;
    let live = live_ops(&lowered);
    // The argument of each input slot, and which slots the values read.
    let owner: Vec<&str> = f
        .args
        .iter()
        .flat_map(|a| match a {
            Arg::Scalar { name, .. } => vec![name.as_str()],
            Arg::Array { name, leaves } => vec![name.as_str(); leaves.len()],
        })
        .collect();
    let mut read = vec![false; owner.len()];
    for (op, &live) in lowered.ops.iter().zip(&live) {
        if let (Op::Input(s), true) = (op, live) {
            read[*s as usize] = true;
        }
    }
    let unused: Vec<&str> = f
        .args
        .iter()
        .map(Arg::name)
        .filter(|&name| !owner.iter().zip(&read).any(|(o, &r)| *o == name && r))
        .collect();
    target.function_open(unit, f, externals, &unused, out);
    // The atom of every IR value: leaves and numbers inline, the rest temporaries.
    let mut atoms: Vec<Atom> = Vec::with_capacity(lowered.ops.len());
    let mut temps = 0;
    for (op, live) in lowered.ops.iter().zip(live) {
        let at = |i: &u32| atoms[*i as usize].as_str();
        let value = match op {
            // Nodes of the arena that evaluation reads otherwise (the `b^-1`
            // of `a / b`) are lowered but never used.
            _ if !live => {
                atoms.push(String::new());
                continue;
            }
            Op::Input(s) => {
                atoms.push(slots[*s as usize].clone());
                continue;
            }
            Op::Const(bits) => {
                atoms.push(target.literal(f64::from_bits(*bits)));
                continue;
            }
            Op::Un(u, [a]) => {
                let a = at(a);
                match *u {
                    Un::Neg => format!("-{a}"),
                    Un::Square => format!("{a} * {a}"),
                    Un::Recip => format!("{} / {a}", target.literal(1.0)),
                    Un::Powi(n) => target.powi(a, n, helpers),
                    Un::F1(f) => target.func1(f, a, helpers),
                }
            }
            Op::Bin(b, [x, y]) => {
                let (x, y) = (at(x), at(y));
                match *b {
                    Bin::Add => format!("{x} + {y}"),
                    Bin::Sub => format!("{x} - {y}"),
                    Bin::Mul => format!("{x} * {y}"),
                    Bin::Div => format!("{x} / {y}"),
                    Bin::Powf => target.powf(x, y),
                    Bin::Pow => target.pow(x, y, helpers),
                    Bin::F2(f) => target.func2(f, x, y),
                }
            }
            // Both languages fold `a + b + c` from the left, as evaluation does.
            Op::Sum(terms) => join(terms.iter().map(at), " + "),
            Op::Prod(factors) => join(factors.iter().map(at), " * "),
            Op::Ext(func, args) => {
                let name = arena.external_name(lowered.funcs[*func as usize]);
                let args: Vec<Atom> = args.iter().map(|a| at(a).to_string()).collect();
                target.external(name, &args)
            }
        };
        target.temporary(temps, &value, out);
        atoms.push(temp(temps));
        temps += 1;
    }
    for (i, root) in lowered.roots.iter().enumerate() {
        target.assign(&f.output, i, &atoms[*root as usize], out);
    }
    out.push_str("}\n");
    Ok(())
}

/// Which IR values the roots need.
fn live_ops(lowered: &lower::Lowered) -> Vec<bool> {
    let mut live = vec![false; lowered.ops.len()];
    for &r in &lowered.roots {
        live[r as usize] = true;
    }
    // Operands come before their users, so one backward pass suffices.
    for i in (0..live.len()).rev() {
        if live[i] {
            for &o in lowered.ops[i].operands() {
                live[o as usize] = true;
            }
        }
    }
    live
}

fn join<'a>(items: impl Iterator<Item = &'a str>, sep: &str) -> String {
    items.collect::<Vec<_>>().join(sep)
}

/// A comment block, each line starting with `lead` (no trailing spaces).
fn comment(lines: &[String], lead: &str, out: &mut String) {
    for l in lines.iter().flat_map(|line| line.lines()) {
        out.push_str(format!("{lead}{l}").trim_end());
        out.push('\n');
    }
}

/// The names of the output values, for a function's doc comment.
fn output_doc(f: &Function) -> String {
    if f.values.is_empty() {
        return "nothing (no values)".into();
    }
    let names: Vec<String> = f
        .values
        .iter()
        .enumerate()
        .map(|(i, (name, _))| format!("{}[{i}] = {name}", f.output))
        .collect();
    names.join(", ")
}

/// The length of `array`, at least one: C has no empty arrays, so an empty
/// one holds a dummy entry and its size constant says 0.
fn stored_len(array: &Array) -> usize {
    array.values.len().max(1)
}

#[cfg(test)]
mod tests;
