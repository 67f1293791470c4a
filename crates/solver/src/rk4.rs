//! Classical 4th-order Runge–Kutta on fixed steps, with cubic Hermite dense
//! output built from the end-point derivatives.

use crate::control::ErrorNorm;
use crate::scheme::{Scheme, Trial, combine_in_halves, first_stage};
use crate::system::{all_finite, eval_rhs};
use crate::{Error, Stats, System};

const C: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
const A: [&[f64]; 3] = [&[0.5], &[0.0, 0.5], &[0.0, 0.0, 1.0]];
const B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];

#[derive(Debug)]
pub(crate) struct Rk4 {
    /// Stages; `k[0]` is `f` at the current point. The end-point derivative
    /// `f1` of one step is the first stage of the next, so a step costs four
    /// evaluations.
    k: [Vec<f64>; 4],
    f1: Vec<f64>,
    tmp: Vec<f64>,
    /// Hermite data of the last accepted step: its end point and scaled
    /// slopes (the start point is the integrator's).
    dense: [Vec<f64>; 3],
}

impl Rk4 {
    pub(crate) fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            k: [v(), v(), v(), v()],
            f1: v(),
            tmp: v(),
            dense: [v(), v(), v()],
        }
    }
}

impl Scheme for Rk4 {
    fn start<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        t: f64,
        x: &[f64],
    ) -> Result<(), Error> {
        first_stage(sys, stats, t, x, &mut self.k[0])
    }

    fn attempt<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        _norm: &ErrorNorm,
        t: f64,
        x: &[f64],
        h: f64,
        x_new: &mut [f64],
    ) -> Result<Trial, Error> {
        for (s, row) in A.iter().enumerate() {
            let (done, rest) = self.k.split_at_mut(s + 1);
            combine_in_halves(sys, &mut self.tmp, Some(x), h, row, done);
            eval_rhs(sys, stats, t + C[s + 1] * h, &self.tmp, &mut rest[0]);
        }
        combine_in_halves(sys, x_new, Some(x), h, &B, &self.k);
        eval_rhs(sys, stats, t + h, x_new, &mut self.f1);
        Ok(if all_finite(x_new) && all_finite(&self.f1) {
            Trial::Done { error: 0.0 }
        } else {
            Trial::NonFinite
        })
    }

    fn accept(&mut self, x_new: &[f64], h: f64) {
        let [x1, s0, s1] = &mut self.dense;
        x1.copy_from_slice(x_new);
        for i in 0..x_new.len() {
            s0[i] = h * self.k[0][i];
            s1[i] = h * self.f1[i];
        }
        std::mem::swap(&mut self.k[0], &mut self.f1);
    }

    fn interpolate(&self, theta: f64, x0: &[f64], out: &mut [f64]) {
        let [x1, s0, s1] = &self.dense;
        let (t2, t3) = (theta * theta, theta * theta * theta);
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = t3 - 2.0 * t2 + theta;
        let h01 = 3.0 * t2 - 2.0 * t3;
        let h11 = t3 - t2;
        for (i, o) in out.iter_mut().enumerate() {
            *o = h00 * x0[i] + h10 * s0[i] + h01 * x1[i] + h11 * s1[i];
        }
    }
}
