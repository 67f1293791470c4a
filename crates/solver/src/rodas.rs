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

use nalgebra::{DMatrix, DVector, linalg::LU};

use crate::control::ErrorNorm;
use crate::scheme::{Scheme, Trial, combine};
use crate::system::{Mass, all_finite, eval_rhs};
use crate::{Error, Stats, System};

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
    /// `f0`, `ft`, `jac` and `mass` belong to the current point.
    fresh: bool,
    f0: Vec<f64>,
    ft: Vec<f64>,
    jac: DMatrix<f64>,
    /// `None` for the identity; evaluated once if constant.
    mass: Option<DMatrix<f64>>,
    k: [Vec<f64>; 6],
    u: Vec<f64>,
    fu: Vec<f64>,
    coupling: DVector<f64>,
    b: DVector<f64>,
    /// `x1`, `d2`, `d3` of the last accepted step (`x0` is the integrator's).
    dense: [Vec<f64>; 3],
}

impl Rodas4 {
    pub(crate) fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            fresh: false,
            f0: v(),
            ft: v(),
            jac: DMatrix::zeros(n, n),
            mass: None,
            k: [v(), v(), v(), v(), v(), v()],
            u: v(),
            fu: v(),
            coupling: DVector::zeros(n),
            b: DVector::zeros(n),
            dense: [v(), v(), v()],
        }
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
        let n = x.len();
        eval_rhs(sys, stats, t, x, &mut self.f0);
        stats.jacobian_evals += 1;
        self.jac.fill(0.0);
        if !sys.jacobian(t, x, &mut self.jac) {
            // Forward differences with Hairer's increments sqrt(eps · max(1e-5, |x_j|)).
            self.u.copy_from_slice(x);
            for (j, &xj) in x.iter().enumerate() {
                let delta = (f64::EPSILON * xj.abs().max(1e-5)).sqrt();
                self.u[j] = xj + delta;
                eval_rhs(sys, stats, t, &self.u, &mut self.fu);
                self.u[j] = xj;
                for (i, (fu, f0)) in self.fu.iter().zip(&self.f0).enumerate() {
                    self.jac[(i, j)] = (fu - f0) / delta;
                }
            }
        }
        self.ft.fill(0.0);
        if !sys.time_derivative(t, x, &mut self.ft) {
            let delta = (f64::EPSILON * t.abs().max(1e-5)).sqrt();
            eval_rhs(sys, stats, t + delta, x, &mut self.fu);
            for i in 0..n {
                self.ft[i] = (self.fu[i] - self.f0[i]) / delta;
            }
        }
        let kind = sys.mass();
        if kind == Mass::StateDependent || (kind == Mass::Constant && self.mass.is_none()) {
            let m = self.mass.get_or_insert_with(|| DMatrix::zeros(n, n));
            m.fill(0.0);
            sys.mass_matrix(t, x, m);
        }
        let mass_ok = self.mass.as_ref().is_none_or(|m| all_finite(m.as_slice()));
        if all_finite(&self.f0)
            && all_finite(&self.ft)
            && all_finite(self.jac.as_slice())
            && mass_ok
        {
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
        let diag = 1.0 / (GAMMA * h);
        let mut w = -&self.jac;
        match &self.mass {
            None => (0..n).for_each(|i| w[(i, i)] += diag),
            Some(m) => w += m * diag,
        }
        stats.lu_decompositions += 1;
        let lu = LU::new(w);
        if !lu.is_invertible() {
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
            combine(self.coupling.as_mut_slice(), None, 1.0 / h, GC[i], done);
            if let Some(m) = &self.mass {
                self.b.gemv(1.0, m, &self.coupling, 0.0);
            } else {
                self.b.copy_from(&self.coupling);
            }
            for ((b, f), ft) in self.b.iter_mut().zip(f_stage).zip(&self.ft) {
                *b += f + h * D[i] * ft;
            }
            lu.solve_mut(&mut self.b);
            rest[0].copy_from_slice(self.b.as_slice());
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
