//! The one error type of the crate.

use std::ops::Range;

/// Everything that can go wrong while building, parsing, analysing or evaluating a
/// bond graph. Variants carry the names and positions a user needs to find the cause.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    // ----- expressions -------------------------------------------------------------
    /// An expression string could not be parsed. `span` is a byte range into the
    /// string that was parsed.
    #[error("{kind}")]
    Syntax {
        /// What is wrong.
        kind: SyntaxError,
        /// Byte range of the offending text in the parsed string.
        span: Range<usize>,
    },
    /// A symbol (or `t`) had no value when an expression was evaluated or compiled.
    #[error("symbol `{name}` has no value here")]
    UnboundSymbol {
        /// Name of the symbol.
        name: String,
    },
    /// Native code was asked for ([`crate::expr::Backend::Native`]) but cannot be
    /// generated here.
    #[error("native code generation is unavailable: {reason}")]
    NativeUnavailable {
        /// What stopped it (built without the `native` feature, unsupported host,
        /// a code generator error).
        reason: String,
    },
    /// A function has no derivative with respect to one of its arguments.
    #[error("`{function}` has no derivative with respect to argument {argument}")]
    NotDifferentiable {
        /// Function name.
        function: String,
        /// Zero-based argument index.
        argument: usize,
    },
    /// An external function was called with the wrong number of arguments.
    #[error("`{function}` takes {expected} argument(s), got {found}")]
    Arity {
        /// Function name.
        function: String,
        /// Arguments it takes.
        expected: usize,
        /// Arguments it was given.
        found: usize,
    },
    /// Two external functions were registered under one name, or a name clashes
    /// with a built-in function.
    #[error("a function named `{name}` exists already")]
    DuplicateFunction {
        /// The clashing name.
        name: String,
    },

    // ----- model ---------------------------------------------------------------------
    /// A name that is not an identifier (or is `t`, which means time).
    #[error("`{name}` is not a valid name: use letters, digits and `_`, not starting with a digit")]
    InvalidName {
        /// The name.
        name: String,
    },
    /// A name given twice.
    #[error("{what} `{name}` is defined twice")]
    DuplicateName {
        /// What kind of thing (element, bond, parameter, input, initial value).
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A name that refers to nothing.
    #[error("unknown {what} `{name}`")]
    UnknownName {
        /// What kind of thing was looked for.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A bond names an element that does not exist.
    #[error("unknown element `{name}`")]
    UnknownElement {
        /// The name.
        name: String,
    },
    /// A bond handle or name that does not exist.
    #[error("unknown bond `{name}`")]
    UnknownBond {
        /// The name.
        name: String,
    },
    /// A bond from an element to itself.
    #[error("element `{element}` is bonded to itself")]
    SelfBond {
        /// The element.
        element: String,
    },
    /// A value that is NaN or infinite.
    #[error("`{name}` is not a finite number")]
    NonFinite {
        /// What the value is for.
        name: String,
    },
    /// An element with the wrong number of bonds.
    #[error("{kind} element `{element}` needs {expected} bond(s), has {found}")]
    PortCount {
        /// The element.
        element: String,
        /// Its type (`C`, `TF`, `0`, …).
        kind: &'static str,
        /// How many bonds it takes.
        expected: String,
        /// How many it has.
        found: usize,
    },
    /// A bond pointing the wrong way for its element.
    #[error("bond `{bond}` at `{element}` must point {expected}")]
    BondDirection {
        /// The element.
        element: String,
        /// The bond.
        bond: String,
        /// The direction it must have.
        expected: &'static str,
    },
    /// An error inside one expression of an element (the span in `error` is relative
    /// to that expression's text).
    #[error("in {field} of `{element}`: {error}")]
    InExpression {
        /// The element (or `parameters`, `inputs`).
        element: String,
        /// Which of its expressions.
        field: &'static str,
        /// The expression text.
        text: String,
        /// What went wrong.
        error: Box<Error>,
    },
    /// A model or scenario file that is not valid RON or does not fit the format.
    #[error("{line}:{column}: {message}")]
    Ron {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What the RON reader said.
        message: String,
    },
    /// An error in a file's content, with the position of the text it comes from.
    #[error("{line}:{column}: {error}")]
    At {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong there.
        error: Box<Error>,
    },

    // ----- causality and equations ---------------------------------------------------
    /// Causality cannot be assigned consistently: the model is ill-posed.
    #[error("{}", conflicts.iter().map(|c| c.to_string()).collect::<Vec<_>>().join("; "))]
    CausalConflict {
        /// Every conflict found.
        conflicts: Vec<ConflictReport>,
    },
    /// A storage element in derivative causality whose law is not linear.
    #[error("`{element}` is in derivative causality, which needs a linear law")]
    NonlinearDerivative {
        /// The element.
        element: String,
    },
    /// Newton's method found no solution of the algebraic equations.
    #[error("the algebraic equations have no solution near the last one at t = {t}")]
    AlgebraicFailure {
        /// Time of the evaluation.
        t: f64,
    },
    /// An operation that needs explicit equations ẋ = f(x, u, t) met a model with
    /// a mass matrix or implicit algebraic equations.
    #[error("the equations are implicit (derivative causality or an unsolved algebraic loop)")]
    NotExplicit,
    /// Derivative causality needs the time derivative of an input given without an
    /// expression of `t`.
    #[error(
        "`{element}` is in derivative causality and needs the derivative of input `{input}`: give the input as an expression of t"
    )]
    NoInputDerivative {
        /// The input.
        input: String,
        /// The element in derivative causality.
        element: String,
    },
}

/// What is wrong with an expression string.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SyntaxError {
    /// A character that starts no token.
    #[error("unexpected character `{0}`")]
    UnexpectedChar(char),
    /// The text ended where more was needed.
    #[error("unexpected end of expression")]
    UnexpectedEnd,
    /// A token that does not fit here.
    #[error("expected {expected}, found `{found}`")]
    UnexpectedToken {
        /// What the parser was looking for.
        expected: &'static str,
        /// The text it found.
        found: String,
    },
    /// A name that is not a known symbol.
    #[error("unknown name `{0}`")]
    UnknownName(String),
    /// A call to a function that does not exist.
    #[error("unknown function `{0}`")]
    UnknownFunction(String),
    /// A call with the wrong number of arguments.
    #[error("`{function}` takes {expected} argument(s), got {found}")]
    WrongArity {
        /// Function name.
        function: String,
        /// Arguments it takes.
        expected: usize,
        /// Arguments it was given.
        found: usize,
    },
    /// A malformed number literal.
    #[error("malformed number `{0}`")]
    BadNumber(String),
    /// Parentheses, unary minus or powers nested deeper than the parser allows
    /// (a guard against stack overflow on hostile input).
    #[error("expression nested deeper than {0} levels")]
    TooDeep(usize),
}

/// One causal conflict, by name.
#[derive(Debug, Clone, PartialEq)]
pub struct ConflictReport {
    /// What went wrong.
    pub kind: crate::causality::ConflictKind,
    /// The element where the demands met.
    pub at: String,
    /// Its type (`0`, `1`, `TF`, …).
    pub at_type: &'static str,
    /// The bond on which they met.
    pub bond: String,
    /// The elements whose demands collided.
    pub involved: Vec<String>,
}

impl std::fmt::Display for ConflictReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        use crate::causality::ConflictKind as K;
        let what = match self.kind {
            K::TwoEfforts => "two efforts imposed",
            K::TwoFlows => "two flows imposed",
            K::NoEffort => "no element imposes the effort",
            K::NoFlow => "no element imposes the flow",
            K::TwoPort => "its two bonds disagree",
            K::Forced => "a fixed causality is forced the other way",
        };
        let names: Vec<String> = self.involved.iter().map(|n| format!("`{n}`")).collect();
        write!(
            f,
            "causal conflict at {} `{}` (bond `{}`): {what}; involved: {}",
            self.at_type,
            self.at,
            self.bond,
            names.join(", ")
        )
    }
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
