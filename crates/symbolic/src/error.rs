//! The error type of the crate: what can go wrong while parsing, differentiating,
//! evaluating or compiling expressions.

use std::ops::Range;

/// Everything that can go wrong with an expression. Variants carry the names and
/// positions a user needs to find the cause.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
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
    /// Native code was asked for ([`crate::Backend::Native`]) but cannot be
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
    /// Generated code was asked to use a name that is not an identifier of C
    /// and Rust (letters, digits and `_`, not starting with a digit).
    #[error("`{name}` is not a C or Rust identifier")]
    BadName {
        /// The name.
        name: String,
    },
    /// Two external functions were registered under one name, or a name clashes
    /// with a built-in function.
    #[error("a function named `{name}` exists already")]
    DuplicateFunction {
        /// The clashing name.
        name: String,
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

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
