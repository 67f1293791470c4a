//! Rodas4: a stiffly accurate Rosenbrock method of order 4 with an embedded
//! order-3 solution and a 3rd-order dense output. Coefficients from Hairer &
//! Wanner, *Solving Ordinary Differential Equations II*, Sect. VI.4 (Table 4.2
//! lists the method, here in the transformed `a`/`c` form of their code RODAS,
//! choice `METH = 1`).
//!
//! For `M x' = f(t, x)` each stage solves, with `W = M/(γh) − J`,
//!
//! `W k_i = f(t + c_i h, x + Σ_j a_ij k_j) + M Σ_j (c_ij / h) k_j + γ_i h ∂f/∂t`.
//!
//! `J` and `∂f/∂t` are formed once per step at its start (analytic when the
//! system provides them, forward differences otherwise), and a state-dependent
//! `M` is likewise frozen at the start of the step. Freezing is exact for a
//! constant `M`. For a varying `M` it leaves a local error of order `h²` times
//! the change of `M`, which the embedded estimate shares and so cannot see:
//! such steps are first-order accurate in the variation of `M`, and the step
//! size must be bounded ([`Options::max_step`](crate::Options)) for accuracy.
//! (For full order, write `M(x) x' = f(x)` as `x' = z, 0 = M(x) z − f(x)`,
//! which has a constant mass matrix.)
//!
//! `W` is kept dense for small systems and for systems with a mass matrix, and
//! in the Jacobian's own sparsity pattern, factorised by a sparse LU, for an
//! ODE from [`SPARSE_FROM_STATES`] states on whose system gives that pattern
//! ([`System::jacobian_pattern`]): module `stage` makes the choice.

mod dense;
mod sparse;
mod stage;

pub use stage::{MAX_DENSE_STATES, SPARSE_FROM_STATES};

use crate::control::ErrorNorm;
use crate::scheme::{Scheme, Trial, combine};
use crate::system::{all_finite, eval_rhs};
use crate::{Error, Stats, System};
use dense::increment;
use stage::StageMatrix;

const GAMMA: f64 = 0.25;
/// Stage times `c_i`.
const C: [f64; 6] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];
/// `γ_i = Σ_j γ_ij`, the weights of `∂f/∂t`.
const D: [f64; 6] = [0.25, -0.1043, 0.1035, -0.3620000000000023e-01, 0.0, 0.0];
/// Stage arguments `a_ij` (stage 6 is evaluated at stage 5's argument plus `k_5`).
#[allow(
    clippy::excessive_precision,
    reason = "digits exactly as published, for checking"
)]
const A: [&[f64]; 5] = [
    &[],
    &[0.1544000000000000e+01],
    &[0.9466785280815826e+00, 0.2557011698983284e+00],
    &[
        0.3314825187068521e+01,
        0.2896124015972201e+01,
        0.9986419139977817e+00,
    ],
    &[
        0.1221224509226641e+01,
        0.6019134481288629e+01,
        0.1253708332932087e+02,
        -0.6878860361058950e+00,
    ],
];
/// Stage couplings `c_ij`, scaled by `M/h` in the stage equations.
#[allow(
    clippy::excessive_precision,
    reason = "digits exactly as published, for checking"
)]
const GC: [&[f64]; 6] = [
    &[],
    &[-0.5668800000000000e+01],
    &[-0.2430093356833875e+01, -0.2063599157091915e+00],
    &[
        -0.1073529058151375e+00,
        -0.9594562251023355e+01,
        -0.2047028614809616e+02,
    ],
    &[
        0.7496443313967647e+01,
        -0.1024680431464352e+02,
        -0.3399990352819905e+02,
        0.1170890893206160e+02,
    ],
    &[
        0.8083246795921522e+01,
        -0.7981132988064893e+01,
        -0.3152159432874371e+02,
        0.1631930543123136e+02,
        -0.6058818238834054e+01,
    ],
];
/// Dense output: `x(θ) = (1−θ) x0 + θ (x1 + (1−θ)(d2 + θ d3))`, `d2`, `d3` from
/// the first five stages with these weights.
#[allow(
    clippy::excessive_precision,
    reason = "digits exactly as published, for checking"
)]
const DENSE: [[f64; 5]; 2] = [
    [
        0.1012623508344586e+02,
        -0.7487995877610167e+01,
        -0.3480091861555747e+02,
        -0.7992771707568823e+01,
        0.1025137723295662e+01,
    ],
    [
        -0.6762803392801253e+00,
        0.6087714651680015e+01,
        0.1643084320892478e+02,
        0.2476722511418386e+02,
        -0.6594389125716872e+01,
    ],
];

#[derive(Debug)]
pub(crate) struct Rodas4 {
    /// `f0`, `ft` and the stage matrix's `J` and `M` belong to the current point.
    fresh: bool,
    f0: Vec<f64>,
    ft: Vec<f64>,
    stage: StageMatrix,
    k: [Vec<f64>; 6],
    u: Vec<f64>,
    fu: Vec<f64>,
    coupling: Vec<f64>,
    b: Vec<f64>,
    /// `x1`, `d2`, `d3` of the last accepted step (`x0` is the integrator's).
    dense: [Vec<f64>; 3],
}

impl Rodas4 {
    /// # Errors
    /// As [`StageMatrix::for_system`].
    pub(crate) fn new<S: System + ?Sized>(sys: &S) -> Result<Self, Error> {
        let v = || vec![0.0; sys.dim()];
        Ok(Self {
            fresh: false,
            f0: v(),
            ft: v(),
            stage: StageMatrix::for_system(sys)?,
            k: [v(), v(), v(), v(), v(), v()],
            u: v(),
            fu: v(),
            coupling: v(),
            b: v(),
            dense: [v(), v(), v()],
        })
    }

    /// Evaluate everything that belongs to the step's starting point: `f`,
    /// `J`, `∂f/∂t` and `M`. Non-finite values here cannot be cured by a
    /// smaller step, so they are an error.
    fn refresh<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        t: f64,
        x: &[f64],
    ) -> Result<(), Error> {
        eval_rhs(sys, stats, t, x, &mut self.f0);
        let stage_ok =
            self.stage
                .refresh(sys, stats, t, x, [&mut self.f0, &mut self.u, &mut self.fu]);
        self.ft.fill(0.0);
        if !sys.time_derivative(t, x, &mut self.ft) {
            let delta = increment(t);
            eval_rhs(sys, stats, t + delta, x, &mut self.fu);
            for ((ft, fu), f0) in self.ft.iter_mut().zip(&self.fu).zip(&self.f0) {
                *ft = (fu - f0) / delta;
            }
        }
        if stage_ok && all_finite(&self.f0) && all_finite(&self.ft) {
            self.fresh = true;
            Ok(())
        } else {
            Err(Error::NonFinite { t })
        }
    }
}

impl Scheme for Rodas4 {
    fn start<S: System + ?Sized>(
        &mut self,
        _sys: &S,
        _stats: &mut Stats,
        _t: f64,
        _x: &[f64],
    ) -> Result<(), Error> {
        // Evaluated lazily by the first attempt, so that rejected attempts
        // from the same point share one Jacobian.
        self.fresh = false;
        Ok(())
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
        if !self.fresh {
            self.refresh(sys, stats, t, x)?;
        }
        let n = x.len();
        stats.lu_decompositions += 1;
        let factored = self.stage.factor(1.0 / (GAMMA * h))?;
        stats.lu_entries = stats.lu_entries.max(self.stage.factor_entries());
        if !factored {
            return Ok(Trial::Singular);
        }
        for i in 0..6 {
            let (done, rest) = self.k.split_at_mut(i);
            let f_stage: &[f64] = match i {
                0 => &self.f0,
                1..=4 => {
                    combine(&mut self.u, Some(x), 1.0, A[i], done);
                    eval_rhs(sys, stats, t + C[i] * h, &self.u, &mut self.fu);
                    &self.fu
                }
                _ => {
                    for (u, k5) in self.u.iter_mut().zip(&done[4]) {
                        *u += k5;
                    }
                    eval_rhs(sys, stats, t + h, &self.u, &mut self.fu);
                    &self.fu
                }
            };
            combine(&mut self.coupling, None, 1.0 / h, GC[i], done);
            self.stage.apply_mass(&self.coupling, &mut self.b);
            for ((b, f), ft) in self.b.iter_mut().zip(f_stage).zip(&self.ft) {
                *b += f + h * D[i] * ft;
            }
            self.stage.solve(&mut self.b);
            rest[0].copy_from_slice(&self.b);
        }
        // The last stage is the local error estimate.
        let err = &self.k[5];
        for j in 0..n {
            x_new[j] = self.u[j] + err[j];
        }
        Ok(if all_finite(x_new) {
            Trial::Done {
                error: norm.rms(x, x_new, err),
            }
        } else {
            Trial::NonFinite
        })
    }

    fn accept(&mut self, x_new: &[f64], _h: f64) {
        let [x1, d2, d3] = &mut self.dense;
        x1.copy_from_slice(x_new);
        combine(d2, None, 1.0, &DENSE[0], &self.k);
        combine(d3, None, 1.0, &DENSE[1], &self.k);
        self.fresh = false;
    }

    fn interpolate(&self, theta: f64, x0: &[f64], out: &mut [f64]) {
        let [x1, d2, d3] = &self.dense;
        let s = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate() {
            *o = s * x0[i] + theta * (x1[i] + s * (d2[i] + theta * d3[i]));
        }
    }
}
