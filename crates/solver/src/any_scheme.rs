//! [`AnyScheme`]: the method an integrator runs, chosen at run time from
//! [`Method`] (the schemes know nothing of each other; this module knows them all).

use crate::control::{ErrorNorm, Law};
use crate::dopri5::Dopri5;
use crate::rk4::Rk4;
use crate::rodas::Rodas4;
use crate::scheme::{Scheme, Trial};
use crate::{Error, Method, Stats, System};

/// The method chosen at run time.
#[derive(Debug)]
pub(crate) enum AnyScheme {
    Rk4(Rk4),
    Dopri5(Dopri5),
    Rodas4(Rodas4),
}

impl AnyScheme {
    /// # Errors
    /// Rodas4's refusal of a system it cannot hold ([`Error::DenseTooLarge`]).
    pub(crate) fn new<S: System + ?Sized>(method: Method, sys: &S) -> Result<Self, Error> {
        let dim = sys.dim();
        Ok(match method {
            Method::Rk4 => Self::Rk4(Rk4::new(dim)),
            Method::Dopri5 => Self::Dopri5(Dopri5::new(dim)),
            Method::Rodas4 => Self::Rodas4(Rodas4::new(sys)?),
        })
    }

    /// The power of `h` the error estimate scales with, and the controller
    /// that suits the method. (RK4 runs on fixed steps and never asks.)
    pub(crate) fn control(&self) -> (f64, Law) {
        match self {
            Self::Rk4(_) | Self::Dopri5(_) => (5.0, Law::Pi { beta: 0.04 }),
            Self::Rodas4(_) => (4.0, Law::Predictive),
        }
    }
}

macro_rules! each {
    ($self:ident, $m:ident => $e:expr) => {
        match $self {
            AnyScheme::Rk4($m) => $e,
            AnyScheme::Dopri5($m) => $e,
            AnyScheme::Rodas4($m) => $e,
        }
    };
}

impl Scheme for AnyScheme {
    fn start<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        t: f64,
        x: &[f64],
    ) -> Result<(), Error> {
        each!(self, m => m.start(sys, stats, t, x))
    }

    fn attempt<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        norm: &ErrorNorm,
        t: f64,
        x: &[f64],
        h: f64,
        x_new: &mut [f64],
    ) -> Result<Trial, Error> {
        each!(self, m => m.attempt(sys, stats, norm, t, x, h, x_new))
    }

    fn accept(&mut self, x_new: &[f64], h: f64) {
        each!(self, m => m.accept(x_new, h))
    }

    fn interpolate(&self, theta: f64, x0: &[f64], out: &mut [f64]) {
        each!(self, m => m.interpolate(theta, x0, out))
    }
}
