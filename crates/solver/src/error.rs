//! The one error type of the crate.

use crate::Method;

/// Everything that can go wrong while setting up or running an integration.
///
/// Failures during integration carry the time `t` at which they happened, so a
/// caller can tell a blow-up at `t ≈ 1` from a bad model at `t = 0`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A tolerance is negative, not finite, or every weight for a component is zero.
    #[error("bad tolerance: rtol = {rtol}, atol = {atol} (need finite values >= 0, not both 0)")]
    BadTolerance {
        /// The relative tolerance given.
        rtol: f64,
        /// The (first offending) absolute tolerance given.
        atol: f64,
    },
    /// A numeric option or argument is out of its range.
    #[error("bad option `{name}` = {value}")]
    BadOption {
        /// Name of the option or argument (`"max_step"`, `"t_end"`, `"times"`, ...).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// RK4 has no error estimate, so it needs [`Options::fixed_step`](crate::Options).
    #[error("RK4 needs a fixed step size (Options::fixed_step)")]
    FixedStepRequired,
    /// An explicit method was asked to integrate a system with a mass matrix.
    #[error("{method:?} cannot handle a mass matrix; use Method::Rodas4")]
    MassMatrixUnsupported {
        /// The method that was chosen.
        method: Method,
    },
    /// A vector or matrix has the wrong length.
    #[error("dimension mismatch for {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// Which argument (`"x0"`, `"atol"`, `"output"`, ...).
        what: &'static str,
        /// The system dimension.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// The step size shrank below what floating point can resolve at `t`.
    #[error("step size underflow at t = {} (h = {h:e})", Time(*t))]
    StepSizeUnderflow {
        /// Time of the failure.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// The state or right-hand side became NaN or infinite and no smaller step helped.
    #[error("non-finite state or derivative at t = {}", Time(*t))]
    NonFinite {
        /// Time of the failure.
        t: f64,
    },
    /// [`Options::max_steps`](crate::Options) steps were taken without reaching the end.
    #[error("more than {max} steps needed, stopped at t = {}", Time(*t))]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The step limit.
        max: usize,
    },
    /// The iteration matrix `M/(γh) − J` stayed singular even for smaller steps.
    #[error("singular iteration matrix at t = {}", Time(*t))]
    SingularMatrix {
        /// Time of the failure.
        t: f64,
    },
    /// Rodas4 would need dense `states × states` matrices beyond
    /// [`MAX_DENSE_STATES`](crate::MAX_DENSE_STATES): the system gives no sparse
    /// Jacobian ([`System::jacobian_pattern`](crate::System::jacobian_pattern)),
    /// or it has a mass matrix.
    #[error(
        "Rodas4 would keep dense {states} × {states} matrices, about {} MB, because the \
         system has no sparse Jacobian or has a mass matrix; it takes at most {} states \
         that way: use Dopri5 (or Rk4), which keep none",
        bytes / 1_000_000,
        crate::MAX_DENSE_STATES
    )]
    DenseTooLarge {
        /// The system's states.
        states: usize,
        /// The memory of the Jacobian and its LU factors, in bytes.
        bytes: usize,
    },
    /// The memory for a sparse LU factorisation could not be had.
    #[error("out of memory for the sparse LU factors of {states} states")]
    OutOfMemory {
        /// The system's states.
        states: usize,
    },
    /// Dense output was asked for outside the last step.
    #[error("t = {} is outside the last step [{}, {}]", Time(*t), Time(*start), Time(*end))]
    OutsideStep {
        /// The requested time.
        t: f64,
        /// Start of the last step.
        start: f64,
        /// End of the last step.
        end: f64,
    },
}

impl Error {
    /// The time an integration failed at; `None` for an error of the settings,
    /// found before anything was integrated.
    pub fn time(&self) -> Option<f64> {
        match self {
            Error::StepSizeUnderflow { t, .. }
            | Error::NonFinite { t }
            | Error::TooManySteps { t, .. }
            | Error::SingularMatrix { t }
            | Error::OutsideStep { t, .. } => Some(*t),
            Error::BadTolerance { .. }
            | Error::BadOption { .. }
            | Error::FixedStepRequired
            | Error::MassMatrixUnsupported { .. }
            | Error::DimensionMismatch { .. }
            | Error::DenseTooLarge { .. }
            | Error::OutOfMemory { .. } => None,
        }
    }
}

/// A time as messages show it: ten significant digits at most, in scientific
/// notation when very small or large, so that `0.09999999999999999` reads `0.1`
/// and a time next to zero does not print hundreds of digits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Time(pub f64);

impl std::fmt::Display for Time {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let t = self.0;
        let magnitude = t.abs();
        if t == 0.0 || !t.is_finite() {
            write!(f, "{t}")
        } else if !(1e-4..1e10).contains(&magnitude) {
            // Trailing zeros of the mantissa say nothing.
            let text = format!("{t:.9e}");
            let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            write!(f, "{mantissa}e{exponent}")
        } else {
            // Ten significant digits, then the shortest form of that value.
            let digits = 9 - magnitude.log10().floor() as i32;
            let rounded: f64 = format!("{t:.*}", digits.max(0) as usize)
                .parse()
                .unwrap_or(t);
            write!(f, "{rounded}")
        }
    }
}
