//! Symbolic expressions, and the compiled tapes that evaluate them fast.
//!
//! Everything is a node in an [`Arena`]: numbers, time `t`, named symbols,
//! sums, products, powers, built-in functions and registered external
//! functions. The arena hash-conses (an expression built twice is stored
//! once and gets the same [`ExprId`]), and its constructors keep every node
//! canonical (`a - b` is `a + (-1)·b`, sums are flat and sorted, like terms
//! combine, numbers fold), so structurally equal expressions compare equal
//! by handle. On top of that: substitution, differentiation, parsing infix
//! text with error spans, printing as text, LaTeX or Rust, symbolic solution
//! of small linear systems ([`linsolve`]), and compilation of many roots into
//! one [`Tape`] that evaluates them without allocating — as native machine
//! code generated with Cranelift (feature `native`, on by default) or on a
//! register interpreter, bit for bit the same as [`Arena::eval`].
//!
//! The crate knows nothing of bond graphs; the `bondgraph` crate writes its
//! equations in it.
//!
//! ```
//! use symbolic::{Arena, SymbolKind, Tape};
//!
//! let mut a = Arena::new();
//! let x = a.symbol(SymbolKind::State, "x");
//! let k = a.symbol(SymbolKind::Parameter, "k");
//! // Parse a law, naming the symbols it may use.
//! let e = a.parse("k * x^2 / 2", &mut |_, n| match n {
//!     "x" => Some(x),
//!     "k" => Some(k),
//!     _ => None,
//! })?;
//! let force = a.diff(e, x)?;
//! assert_eq!(a.to_text(force), "x * k");
//! // The same handle when built again: expressions are shared.
//! assert_eq!(a.mul(k, x), force);
//! // Compiled, with the inputs in the order given.
//! let tape = Tape::compile(&a, &[force], &[x, k])?;
//! let (mut out, mut work) = ([0.0], tape.new_work());
//! tape.eval(&[3.0, 2.0], &mut out, &mut work);
//! assert_eq!(out[0], 6.0);
//! # Ok::<(), symbolic::Error>(())
//! ```
//!
//! # Layout
//!
//! `arena` stores and interns nodes, `build` holds the canonicalising
//! constructors, `num` the numeric semantics shared by folding and evaluation,
//! `eval` tree evaluation, `transform` substitution and queries, `diff`
//! differentiation, `factor` common factors out of sums for evaluation, `print`
//! the three printers, [`codegen`] self-contained C and Rust source, `parse` the parser, [`linsolve`] symbolic elimination,
//! and `tape` the compiled evaluator.

mod arena;
mod build;
pub mod codegen;
mod diff;
mod error;
mod eval;
mod factor;
pub mod linsolve;
mod num;
mod parse;
mod print;
#[cfg(test)]
mod proptests;
mod tape;
mod transform;

use std::collections::HashMap;
use std::fmt;
use std::sync::Arc;

pub use error::{Error, Result, SyntaxError};

/// Handle of an expression node inside an [`Arena`]. Equal handles from one arena
/// mean structurally equal (canonical) expressions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub(crate) u32);

/// What a named symbol stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SymbolKind {
    /// A named constant with a value (`k`, `m`).
    Parameter,
    /// A state variable (`p_mass`, `q_spring`).
    State,
    /// An external input (`u`, `V_s`).
    Input,
    /// A signal computed elsewhere (a sensor output, a modulation).
    Signal,
    /// A stand-in that a caller substitutes before the expression is used (the
    /// local `e` and `f` of a resistor's law, say). Made only by
    /// [`Arena::placeholder`], never by parsing, so it cannot clash with a
    /// name in the user's text.
    Placeholder,
}

/// Built-in functions of one argument.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func1 {
    /// sin
    Sin,
    /// cos
    Cos,
    /// tan
    Tan,
    /// square root
    Sqrt,
    /// e^x
    Exp,
    /// natural logarithm
    Ln,
    /// absolute value
    Abs,
    /// sign: -1, 0 or 1 (the derivative of abs)
    Sign,
    /// Heaviside step: 0 for x < 0, 1 for x >= 0 (the derivative of min/max)
    Step,
}

impl Func1 {
    /// Every built-in of one argument.
    const ALL: [Func1; 9] = [
        Func1::Sin,
        Func1::Cos,
        Func1::Tan,
        Func1::Sqrt,
        Func1::Exp,
        Func1::Ln,
        Func1::Abs,
        Func1::Sign,
        Func1::Step,
    ];

    /// The name the parser and the text printer use.
    fn name(self) -> &'static str {
        match self {
            Func1::Sin => "sin",
            Func1::Cos => "cos",
            Func1::Tan => "tan",
            Func1::Sqrt => "sqrt",
            Func1::Exp => "exp",
            Func1::Ln => "ln",
            Func1::Abs => "abs",
            Func1::Sign => "sign",
            Func1::Step => "step",
        }
    }
}

/// Built-in functions of two arguments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func2 {
    /// atan2(y, x)
    Atan2,
    /// smaller of two
    Min,
    /// larger of two
    Max,
}

impl Func2 {
    /// Every built-in of two arguments.
    const ALL: [Func2; 3] = [Func2::Atan2, Func2::Min, Func2::Max];

    /// The name the parser and the text printer use.
    fn name(self) -> &'static str {
        match self {
            Func2::Atan2 => "atan2",
            Func2::Min => "min",
            Func2::Max => "max",
        }
    }
}

/// Handle of a registered external function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExternalId(pub(crate) u32);

/// Numeric body of an external function: arguments in, value out.
pub type ExternalEval = Arc<dyn Fn(&[f64]) -> f64 + Send + Sync>;

/// The operands of a sum, a product or an external call: up to four kept in
/// the node itself, so that most nodes need no allocation of their own and
/// their operands lie next to them.
pub type Operands = smallvec::SmallVec<[ExprId; 4]>;

/// One node of the arena. Constructors keep nodes canonical:
/// subtraction is `Add[a, Mul[-1, b]]`, division is `Mul[a, Pow[b, -1]]`,
/// `Add`/`Mul` are flat with at least two operands, at most one number (first),
/// like terms/factors combined, operands in a deterministic order.
#[derive(Debug, Clone, PartialEq)]
pub enum Node {
    /// A number (never NaN-producing folding is attempted on purpose; -0.0 is 0.0).
    Num(f64),
    /// Time `t`.
    Time,
    /// A named symbol.
    Symbol(SymbolKind, String),
    /// Sum of two or more terms.
    Add(Operands),
    /// Product of two or more factors.
    Mul(Operands),
    /// base ^ exponent
    Pow(ExprId, ExprId),
    /// Built-in function of one argument.
    Call1(Func1, ExprId),
    /// Built-in function of two arguments.
    Call2(Func2, ExprId, ExprId),
    /// Registered external function.
    External(ExternalId, Operands),
}

/// The node of placeholder `name`: a symbol of its own kind, printed `%name`.
fn placeholder_node(name: &str) -> Node {
    Node::Symbol(SymbolKind::Placeholder, format!("%{name}"))
}

/// The expression arena: owns every node, shares equal sub-expressions.
///
/// Numbers fold as far as the result stays meaningful: sums and products of
/// numbers follow IEEE arithmetic, while powers and function calls of numbers
/// fold only to finite results, so `1 / 0` stays `Pow(0, -1)` and `ln(-1)` stays a
/// call. Handles ([`ExprId`], [`ExternalId`]) are only meaningful in the arena
/// that made them; another arena's handles may panic or name other nodes.
#[derive(Clone, Default)]
pub struct Arena {
    store: arena::Store,
    scratch: build::Scratch,
}

impl fmt::Debug for Arena {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Arena").finish_non_exhaustive()
    }
}

impl Arena {
    /// An empty arena.
    pub fn new() -> Self {
        Self::default()
    }
    /// An empty arena with room for `nodes` nodes before it grows: for large
    /// models, growing a table of a million nodes several times costs more
    /// than the nodes themselves.
    pub fn with_capacity(nodes: usize) -> Self {
        Self {
            store: arena::Store::with_capacity(nodes),
            scratch: build::Scratch::default(),
        }
    }
    /// Makes room for `nodes` more nodes.
    pub fn reserve(&mut self, nodes: usize) {
        self.store.reserve(nodes);
    }
    /// The node behind a handle.
    pub fn node(&self, e: ExprId) -> &Node {
        self.store.node(e)
    }
    /// Number of distinct nodes.
    pub fn len(&self) -> usize {
        self.store.nodes.len()
    }
    /// True when the arena holds no node.
    pub fn is_empty(&self) -> bool {
        self.store.nodes.is_empty()
    }

    // ----- leaves -------------------------------------------------------------------
    /// A number.
    pub fn num(&mut self, v: f64) -> ExprId {
        self.make_num(v)
    }
    /// Time `t`.
    pub fn time(&mut self) -> ExprId {
        self.store.intern(Node::Time)
    }
    /// A named symbol of a kind. The same name with another kind is another symbol.
    pub fn symbol(&mut self, kind: SymbolKind, name: &str) -> ExprId {
        self.store.intern(Node::Symbol(kind, name.to_owned()))
    }
    /// A [`SymbolKind::Placeholder`] named `name`: a symbol to substitute
    /// before use. It prints as `%name`, which no parsed name can be, so a
    /// placeholder left in an expression by mistake shows as one.
    pub fn placeholder(&mut self, name: &str) -> ExprId {
        self.store.intern(placeholder_node(name))
    }

    // ----- read-only lookup -----------------------------------------------------------
    /// The handle of `node` when the arena holds it, without adding it (the
    /// read-only twin of interning). `node` must be canonical, as the
    /// constructors make it: a sum written in another order is not found.
    pub fn lookup(&self, node: &Node) -> Option<ExprId> {
        match node {
            Node::Num(v) => self.store.lookup(&Node::Num(num::canonical(*v))),
            _ => self.store.lookup(node),
        }
    }
    /// The handle of time `t`, when some expression uses it.
    pub fn lookup_time(&self) -> Option<ExprId> {
        self.store.lookup(&Node::Time)
    }
    /// The handle of the placeholder `name`, when the arena holds it.
    pub fn lookup_placeholder(&self, name: &str) -> Option<ExprId> {
        self.store.lookup(&placeholder_node(name))
    }
    /// The handle of a symbol, when the arena holds it.
    pub fn lookup_symbol(&self, kind: SymbolKind, name: &str) -> Option<ExprId> {
        self.store.lookup(&Node::Symbol(kind, name.to_owned()))
    }
    /// The value when `e` is a number.
    pub fn as_num(&self, e: ExprId) -> Option<f64> {
        match self.node(e) {
            Node::Num(v) => Some(*v),
            _ => None,
        }
    }
    /// Kind and name when `e` is a symbol.
    pub fn as_symbol(&self, e: ExprId) -> Option<(SymbolKind, &str)> {
        match self.node(e) {
            Node::Symbol(kind, name) => Some((*kind, name)),
            _ => None,
        }
    }

    // ----- canonicalising constructors ---------------------------------------------
    /// a + b
    pub fn add(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.make_sum(&[a, b])
    }
    /// a − b
    pub fn sub(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let nb = self.neg(b);
        self.make_sum(&[a, nb])
    }
    /// a · b
    pub fn mul(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.make_product(&[a, b])
    }
    /// a / b
    pub fn div(&mut self, a: ExprId, b: ExprId) -> ExprId {
        let minus_one = self.make_num(-1.0);
        let rb = self.make_pow(b, minus_one);
        self.make_product(&[a, rb])
    }
    /// −a
    pub fn neg(&mut self, a: ExprId) -> ExprId {
        let minus_one = self.make_num(-1.0);
        self.make_product(&[minus_one, a])
    }
    /// a ^ b
    pub fn pow(&mut self, a: ExprId, b: ExprId) -> ExprId {
        self.make_pow(a, b)
    }
    /// Sum of any number of terms (0 for none).
    pub fn sum(&mut self, terms: &[ExprId]) -> ExprId {
        self.make_sum(terms)
    }
    /// Product of any number of factors (1 for none).
    pub fn product(&mut self, factors: &[ExprId]) -> ExprId {
        self.make_product(factors)
    }
    /// A built-in function of one argument (folded when the argument is a number).
    pub fn call1(&mut self, f: Func1, a: ExprId) -> ExprId {
        self.make_call1(f, a)
    }
    /// A built-in function of two arguments (folded when both are numbers).
    pub fn call2(&mut self, f: Func2, a: ExprId, b: ExprId) -> ExprId {
        self.make_call2(f, a, b)
    }

    // ----- external functions -------------------------------------------------------
    /// Registers an external function by name and arity. Its partial derivatives are
    /// unknown until set with [`Arena::set_partial`].
    ///
    /// # Errors
    /// [`Error::DuplicateFunction`] when the name is taken (also by a built-in).
    pub fn register_external(
        &mut self,
        name: &str,
        arity: usize,
        eval: ExternalEval,
    ) -> Result<ExternalId> {
        let taken = Func1::ALL.iter().any(|f| f.name() == name)
            || Func2::ALL.iter().any(|f| f.name() == name)
            || self.store.external_names.contains_key(name);
        if taken {
            return Err(Error::DuplicateFunction {
                name: name.to_owned(),
            });
        }
        let id = ExternalId(u32::try_from(self.store.externals.len()).expect("too many externals"));
        self.store.externals.push(arena::ExternalDef {
            name: name.to_owned(),
            arity,
            eval,
            partials: vec![None; arity],
        });
        self.store.external_names.insert(name.to_owned(), id);
        Ok(id)
    }
    /// Declares that ∂f/∂(argument `arg`) is the external function `partial`
    /// (same arity, same arguments).
    ///
    /// # Errors
    /// [`Error::Arity`] when the arities differ or `arg` is out of range.
    pub fn set_partial(&mut self, f: ExternalId, arg: usize, partial: ExternalId) -> Result<()> {
        let (arity, partial_arity) = (
            self.store.external(f).arity,
            self.store.external(partial).arity,
        );
        if partial_arity != arity {
            // The partial is the function with the wrong number of arguments.
            return Err(Error::Arity {
                function: self.store.external(partial).name.clone(),
                expected: arity,
                found: partial_arity,
            });
        }
        if arg >= arity {
            // Naming argument `arg` needs at least `arg + 1` arguments.
            return Err(Error::Arity {
                function: self.store.external(f).name.clone(),
                expected: arity,
                found: arg + 1,
            });
        }
        self.store.externals[f.0 as usize].partials[arg] = Some(partial);
        Ok(())
    }
    /// Looks up an external function by name.
    pub fn external_by_name(&self, name: &str) -> Option<ExternalId> {
        self.store.external_names.get(name).copied()
    }
    /// Name of an external function.
    pub fn external_name(&self, f: ExternalId) -> &str {
        &self.store.external(f).name
    }
    /// A call of an external function (not folded: externals may be costly).
    ///
    /// # Errors
    /// [`Error::Arity`] when the number of arguments is wrong.
    pub fn external(&mut self, f: ExternalId, args: &[ExprId]) -> Result<ExprId> {
        let def = self.store.external(f);
        if def.arity != args.len() {
            return Err(Error::Arity {
                function: def.name.clone(),
                expected: def.arity,
                found: args.len(),
            });
        }
        Ok(self.store.intern(Node::External(f, args.into())))
    }

    // ----- transformations ----------------------------------------------------------
    /// Replaces every occurrence of each key of `map` by its value, rebuilding
    /// (and so re-canonicalising) every node above a replacement.
    pub fn substitute<S: std::hash::BuildHasher>(
        &mut self,
        e: ExprId,
        map: &HashMap<ExprId, ExprId, S>,
    ) -> ExprId {
        self.replace(&[e], map)[0]
    }
    /// [`Arena::substitute`] on many roots at once: what they share is rebuilt
    /// once.
    pub fn substitute_all<S: std::hash::BuildHasher>(
        &mut self,
        roots: &[ExprId],
        map: &HashMap<ExprId, ExprId, S>,
    ) -> Vec<ExprId> {
        self.replace(roots, map)
    }
    /// ∂e/∂var, simplified. `var` must be a symbol or `t`.
    ///
    /// # Errors
    /// [`Error::NotDifferentiable`] for an external function without that partial.
    pub fn diff(&mut self, e: ExprId, var: ExprId) -> Result<ExprId> {
        self.derivative(e, var)
    }
    /// ∂e/∂vars, simplified, in one pass over `e` however many `vars` there
    /// are (reverse mode; [`Arena::diff`] passes over `e` once per variable).
    /// Each of `vars` must be a symbol or `t`.
    ///
    /// # Errors
    /// As [`Arena::diff`], for an external function without a partial that a
    /// variable is reached through.
    pub fn gradient(&mut self, e: ExprId, vars: &[ExprId]) -> Result<Vec<ExprId>> {
        self.gradient_of(e, vars)
    }
    /// The Jacobian ∂exprs/∂wrt, one row per expression.
    ///
    /// # Errors
    /// As [`Arena::diff`].
    pub fn jacobian(&mut self, exprs: &[ExprId], wrt: &[ExprId]) -> Result<Vec<Vec<ExprId>>> {
        exprs.iter().map(|&e| self.gradient(e, wrt)).collect()
    }
    /// Re-canonicalises `e` (constructors already do; this is for callers that
    /// want an explicit pass, e.g. after building nodes bottom-up by hand).
    pub fn simplify(&mut self, e: ExprId) -> ExprId {
        self.rebuild_all(e)
    }
    /// Every symbol and `t` that `e` depends on, sorted by handle, no repeats.
    pub fn free_symbols(&self, e: ExprId) -> Vec<ExprId> {
        self.leaves(e)
    }
    /// True when `e` contains `var` anywhere.
    pub fn depends_on(&self, e: ExprId, var: ExprId) -> bool {
        self.contains(e, var)
    }
    /// True when one of `roots` applies `sign` or `step` to an argument that
    /// depends on one of `vars`. Their derivatives are taken as zero, which is
    /// right everywhere but at the jump, so such an expression can have a
    /// constant gradient without being affine (`sign(x)`, `k·step(x)`).
    pub fn jumps_in(&self, roots: &[ExprId], vars: &[ExprId]) -> bool {
        self.has_jump(roots, vars)
    }

    // ----- evaluation and printing --------------------------------------------------
    /// Evaluates `e` by walking the tree; `value` gives each symbol's or `t`'s value.
    /// Slow; for tests and one-off evaluations. Use [`Tape`] in loops.
    ///
    /// # Errors
    /// [`Error::UnboundSymbol`] when `value` returns `None` for a leaf.
    pub fn eval(&self, e: ExprId, value: &dyn Fn(ExprId) -> Option<f64>) -> Result<f64> {
        eval::tree(self, e, value)
    }
    /// Plain infix text that [`Arena::parse`] reads back to the same expression.
    pub fn to_text(&self, e: ExprId) -> String {
        print::text(self, e)
    }
    /// LaTeX math (no surrounding `$`).
    pub fn to_latex(&self, e: ExprId) -> String {
        print::latex(self, e)
    }
    /// A Rust `f64` expression; symbols print as their names, `t` as `t`.
    pub fn to_rust(&self, e: ExprId) -> String {
        print::rust(self, e)
    }
    /// Parses infix text: numbers (`2`, `1.5e-3`), names, `+ - * / ^` (`^` right
    /// associative, binds tighter than unary minus: `-x^2 = -(x^2)`), parentheses,
    /// calls of built-ins (`sin cos tan sqrt exp ln abs sign step atan2 min max`)
    /// and registered externals. `resolve` maps every other name to an expression
    /// (a symbol, `t`, or anything); `None` means the name is unknown.
    ///
    /// # Errors
    /// [`Error::Syntax`] with a byte span into `src`.
    pub fn parse(
        &mut self,
        src: &str,
        resolve: &mut dyn FnMut(&mut Arena, &str) -> Option<ExprId>,
    ) -> Result<ExprId> {
        parse::parse(self, src, resolve)
    }
}

/// Many expressions compiled together: shared sub-expressions are computed
/// once, and evaluation allocates nothing. With [`Backend::Auto`] (the default)
/// the tape is native machine code where the host supports it; otherwise a flat
/// instruction list for the interpreter. Both give the same bits as
/// [`Arena::eval`].
///
/// ```
/// use symbolic::{Arena, SymbolKind, Tape};
///
/// let mut a = Arena::new();
/// let x = a.symbol(SymbolKind::State, "x");
/// let e = a.parse("3 * x^2 + sin(x)", &mut |_, n| (n == "x").then_some(x))?;
/// let tape = Tape::compile(&a, &[e], &[x])?;
/// let (mut out, mut work) = ([0.0], tape.new_work());
/// tape.eval(&[2.0], &mut out, &mut work);
/// assert_eq!(out[0], 12.0 + 2f64.sin());
/// # Ok::<(), symbolic::Error>(())
/// ```
#[derive(Clone)]
pub struct Tape {
    code: tape::Code,
}

impl fmt::Debug for Tape {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Tape")
            .field("backend", &self.backend())
            .finish_non_exhaustive()
    }
}

/// A handle on a [`Tape`]'s helper thread, for work of the caller's own.
///
/// Large looped native tapes, on a machine with two processors, keep a second
/// thread that takes a share of every evaluation. Between evaluations it is
/// idle, and an integrator can use it for its vector work (forming stages,
/// error norms): [`Halves::run`] splits such work in two. Tapes without a
/// helper run both halves on the calling thread, so callers need no second
/// code path.
///
/// ```
/// use std::sync::atomic::{AtomicUsize, Ordering};
/// use symbolic::{Arena, Tape};
///
/// let a = Arena::new();
/// let tape = Tape::compile(&a, &[], &[])?;
/// let done = [AtomicUsize::new(0), AtomicUsize::new(0)];
/// tape.halves().run(&|half| {
///     done[half].fetch_add(1, Ordering::Relaxed);
/// });
/// assert_eq!(done.map(|d| d.into_inner()), [1, 1]);
/// # Ok::<(), symbolic::Error>(())
/// ```
#[derive(Clone, Copy)]
pub struct Halves<'a>(&'a tape::Code);

impl fmt::Debug for Halves<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Halves").finish_non_exhaustive()
    }
}

impl Halves<'_> {
    /// Runs `half(0)` and `half(1)`, which must touch disjoint data: at the
    /// same time when the tape has a helper thread and it is free (`half(0)`
    /// then always on the helper), else one after the other on this thread.
    /// A panic in either half reaches the caller.
    pub fn run(&self, half: &(dyn Fn(usize) + Sync)) {
        self.0.in_halves(half);
    }
}

/// How a [`Tape`] runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// Native code when this build and host can generate it, else the
    /// interpreter.
    #[default]
    Auto,
    /// The register interpreter: no code generation, cheapest to compile.
    Interpreter,
    /// Machine code generated with Cranelift (feature `native`, on by default);
    /// several times faster to evaluate for large models.
    Native,
    /// Code that is quick to make at once, and straight-line native code from
    /// the moment a thread of the tape's own has generated it (as
    /// [`Backend::Auto`] when it cannot): for tapes evaluated right after
    /// compiling, where generating code takes as long as the first part of the
    /// run. What runs first is the interpreter, or from `tape::LOOPED_FIRST`
    /// operations looped native code, generated before returning (many times
    /// faster to make than straight-line code, and several times faster to run
    /// than the interpreter). Results do not change at the switch. Tapes large
    /// enough to run looped for good (from `tape::native::LOOPS_MIN`
    /// operations) generate that code before returning, as with
    /// [`Backend::Auto`]. [`Tape::backend`] tells which backend runs now.
    Tiered,
}

impl Tape {
    /// Compiles `roots` with [`Backend::Auto`]; `inputs` lists the leaves
    /// (symbols or `t`) whose values are passed to [`Tape::eval`], in that order.
    /// (An input may also be any other node, which is then taken as given rather
    /// than computed.)
    ///
    /// # Errors
    /// [`Error::UnboundSymbol`] when a root depends on a leaf not in `inputs`.
    pub fn compile(arena: &Arena, roots: &[ExprId], inputs: &[ExprId]) -> Result<Tape> {
        Tape::compile_with(arena, roots, inputs, Backend::Auto)
    }

    /// As [`Tape::compile`], on the given backend. Both backends compute
    /// bit-identical results.
    ///
    /// # Errors
    /// As [`Tape::compile`]; [`Error::NativeUnavailable`] when
    /// [`Backend::Native`] is asked for and code cannot be generated.
    pub fn compile_with(
        arena: &Arena,
        roots: &[ExprId],
        inputs: &[ExprId],
        backend: Backend,
    ) -> Result<Tape> {
        Ok(Tape {
            code: tape::Code::compile(arena, roots, inputs, backend)?,
        })
    }
    /// The backend this tape runs on ([`Backend::Interpreter`] or
    /// [`Backend::Native`]).
    pub fn backend(&self) -> Backend {
        self.code.backend()
    }
    /// Number of input slots.
    pub fn n_inputs(&self) -> usize {
        self.code.n_inputs()
    }
    /// Number of outputs (roots).
    pub fn n_outputs(&self) -> usize {
        self.code.n_outputs()
    }
    /// Length of the work buffer [`Tape::eval`] needs.
    pub fn work_len(&self) -> usize {
        self.code.work_len()
    }
    /// A work buffer of the right length.
    pub fn new_work(&self) -> Vec<f64> {
        vec![0.0; self.work_len()]
    }
    /// Evaluates every root. Panics only on slice lengths that differ from
    /// `n_inputs`, `n_outputs` and `work_len` (a caller bug, not a data error),
    /// and when an external function panics.
    pub fn eval(&self, inputs: &[f64], outputs: &mut [f64], work: &mut [f64]) {
        self.code.eval(inputs, outputs, work);
    }
    /// Length of the frame [`Tape::eval_frame`] takes: the inputs, then room
    /// to work.
    pub fn frame_len(&self) -> usize {
        self.code.frame_len()
    }
    /// A frame of the right length (inputs zero).
    pub fn new_frame(&self) -> Vec<f64> {
        vec![0.0; self.frame_len()]
    }
    /// Evaluates every root with the inputs read from `frame[..n_inputs]`; the
    /// rest of `frame` is work space, and the inputs are left as they are.
    /// The same values as [`Tape::eval`] without its copy of the inputs: a
    /// caller that writes the inputs straight into the frame, or keeps them
    /// there between evaluations, saves a pass over them. Tapes with the same
    /// inputs can share one buffer, each taking `&mut buffer[..frame_len()]`.
    /// Panics on the conditions of [`Tape::eval`].
    pub fn eval_frame(&self, frame: &mut [f64], outputs: &mut [f64]) {
        self.code.eval_frame(frame, outputs);
    }
    /// The tape's helper thread, lent out for other work between evaluations
    /// (see [`Halves`]).
    pub fn halves(&self) -> Halves<'_> {
        Halves(&self.code)
    }
    /// Number of arithmetic operations and calls one evaluation performs (a
    /// measure of its cost; a shared sub-expression counts once, and each operation
    /// of a batched instruction counts on its own).
    pub fn instruction_count(&self) -> usize {
        self.code.instruction_count()
    }
}
