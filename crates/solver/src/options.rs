//! Integration settings and their validation.

use crate::Error;

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum Method {
    /// Classical 4th-order Runge–Kutta with fixed steps ([`Options::fixed_step`]
    /// required); cubic Hermite dense output.
    Rk4,
    /// Dormand–Prince 5(4), adaptive, FSAL, 4th-order dense output. The default:
    /// the right choice for non-stiff problems.
    #[default]
    Dopri5,
    /// Rodas4, a stiffly accurate linearly implicit (Rosenbrock) method of order
    /// 4(3) with 3rd-order dense output. For stiff problems and for DAEs with a
    /// mass matrix.
    Rodas4,
}

/// Absolute tolerance: one value for all components, or one per component.
#[derive(Debug, Clone, PartialEq)]
pub enum Atol {
    /// The same absolute tolerance for every component.
    Scalar(f64),
    /// One absolute tolerance per component (length must equal the dimension).
    PerComponent(Vec<f64>),
}

/// Settings of an integration, built with chained setters:
///
/// ```
/// use solver::{Method, Options};
/// let opts = Options::new(Method::Rodas4).rtol(1e-8).atol(1e-10).max_step(0.5);
/// assert_eq!(opts.method, Method::Rodas4);
/// ```
///
/// An adaptive step is accepted when the RMS over components of
/// `err_i / (atol_i + rtol · max(|x_i|, |x_new_i|))` is at most 1.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Options {
    /// Integration method (default [`Method::Dopri5`]).
    pub method: Method,
    /// Relative tolerance (default `1e-6`).
    pub rtol: f64,
    /// Absolute tolerance (default `1e-9`).
    pub atol: Atol,
    /// First step size; chosen automatically (Hairer's heuristic) when `None`.
    pub initial_step: Option<f64>,
    /// Upper bound on the step size (default: unbounded).
    pub max_step: f64,
    /// Maximum number of step attempts, accepted or rejected (default 100 000).
    pub max_steps: usize,
    /// Take steps of exactly this size (the last one shortened to land on the
    /// end time) and switch error control off. Required by RK4, optional for
    /// the others (useful for measuring convergence order).
    pub fixed_step: Option<f64>,
    /// Absolute time tolerance to which event times are located on the dense
    /// output (default `1e-12`; never finer than a few ulps of `t`).
    pub event_tol: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self::new(Method::default())
    }
}

impl Options {
    /// Default settings for `method`.
    pub fn new(method: Method) -> Self {
        Self {
            method,
            rtol: 1e-6,
            atol: Atol::Scalar(1e-9),
            initial_step: None,
            max_step: f64::INFINITY,
            max_steps: 100_000,
            fixed_step: None,
            event_tol: 1e-12,
        }
    }

    /// Set the relative tolerance.
    pub fn rtol(mut self, rtol: f64) -> Self {
        self.rtol = rtol;
        self
    }

    /// Set one absolute tolerance for all components.
    pub fn atol(mut self, atol: f64) -> Self {
        self.atol = Atol::Scalar(atol);
        self
    }

    /// Set one absolute tolerance per component.
    pub fn atol_per_component(mut self, atol: Vec<f64>) -> Self {
        self.atol = Atol::PerComponent(atol);
        self
    }

    /// Set the first step size.
    pub fn initial_step(mut self, h: f64) -> Self {
        self.initial_step = Some(h);
        self
    }

    /// Set the largest allowed step size.
    pub fn max_step(mut self, h: f64) -> Self {
        self.max_step = h;
        self
    }

    /// Set the maximum number of step attempts.
    pub fn max_steps(mut self, n: usize) -> Self {
        self.max_steps = n;
        self
    }

    /// Use fixed steps of size `h` without error control.
    pub fn fixed_step(mut self, h: f64) -> Self {
        self.fixed_step = Some(h);
        self
    }

    /// Set the time tolerance for locating events.
    pub fn event_tol(mut self, tol: f64) -> Self {
        self.event_tol = tol;
        self
    }

    /// Check the settings for a system of dimension `dim` and expand the
    /// absolute tolerance to one value per component.
    pub(crate) fn validate(&self, dim: usize) -> Result<Vec<f64>, Error> {
        let atol = match &self.atol {
            Atol::Scalar(a) => vec![*a; dim],
            Atol::PerComponent(v) if v.len() == dim => v.clone(),
            Atol::PerComponent(v) => {
                return Err(Error::DimensionMismatch {
                    what: "atol",
                    expected: dim,
                    found: v.len(),
                });
            }
        };
        let rtol = self.rtol;
        // Every component needs a positive error weight, else a zero state
        // would demand an exact step.
        let weight_ok = |a: f64| a.is_finite() && a >= 0.0 && (a > 0.0 || rtol > 0.0);
        let rtol_ok = rtol.is_finite() && (0.0..1.0).contains(&rtol);
        if let Some(&a) = atol.iter().find(|&&a| !weight_ok(a)) {
            return Err(Error::BadTolerance { rtol, atol: a });
        }
        if !rtol_ok {
            return Err(Error::BadTolerance {
                rtol,
                atol: atol.first().copied().unwrap_or(0.0),
            });
        }
        let positive = |name, value: f64| {
            if value > 0.0 && !value.is_nan() {
                Ok(())
            } else {
                Err(Error::BadOption { name, value })
            }
        };
        positive("max_step", self.max_step)?;
        positive("event_tol", self.event_tol)?;
        if let Some(h) = self.initial_step {
            positive("initial_step", h)?;
        }
        if let Some(h) = self.fixed_step {
            positive("fixed_step", h)?;
            if !h.is_finite() {
                return Err(Error::BadOption {
                    name: "fixed_step",
                    value: h,
                });
            }
        }
        if self.method == Method::Rk4 && self.fixed_step.is_none() {
            return Err(Error::FixedStepRequired);
        }
        Ok(atol)
    }
}
