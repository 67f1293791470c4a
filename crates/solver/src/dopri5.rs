//! Dormand–Prince 5(4) with first-same-as-last stages and the 4th-order
//! continuous extension of Dormand & Prince (1986), as in Hairer's DOPRI5
//! (Hairer, Nørsett & Wanner, Solving ODEs I, Sect. II.5 and II.6).

use crate::scheme::{Scheme, Trial, combine, first_stage};
use crate::system::{all_finite, eval_rhs};
use crate::{Error, Stats, System};

const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A2: [f64; 1] = [0.2];
const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
const A5: [f64; 4] = [
    19372.0 / 6561.0,
    -25360.0 / 2187.0,
    64448.0 / 6561.0,
    -212.0 / 729.0,
];
const A6: [f64; 5] = [
    9017.0 / 3168.0,
    -355.0 / 33.0,
    46732.0 / 5247.0,
    49.0 / 176.0,
    -5103.0 / 18656.0,
];
/// 5th-order weights (`b2 = b7 = 0`); also the 7th stage's row, hence FSAL.
const B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];
/// Difference between the 5th- and the embedded 4th-order weights.
const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];
/// Coefficients of the dense-output correction term.
const D: [f64; 7] = [
    -12715105075.0 / 11282082432.0,
    0.0,
    87487479700.0 / 32700410799.0,
    -10690763975.0 / 1880347072.0,
    701980252875.0 / 199316789632.0,
    -1453857185.0 / 822651844.0,
    69997945.0 / 29380423.0,
];

#[derive(Debug)]
pub(crate) struct Dopri5 {
    /// Stages; `k[0]` is `f` at the current point, `k[6]` at the candidate.
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    /// Hairer's `rcont1..5` of the last accepted step.
    dense: [Vec<f64>; 5],
}

impl Dopri5 {
    pub(crate) fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            k: [v(), v(), v(), v(), v(), v(), v()],
            tmp: v(),
            dense: [v(), v(), v(), v(), v()],
        }
    }
}

impl Scheme for Dopri5 {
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
        t: f64,
        x: &[f64],
        h: f64,
        x_new: &mut [f64],
        err: &mut [f64],
    ) -> Result<Trial, Error> {
        let rows: [&[f64]; 5] = [&A2, &A3, &A4, &A5, &A6];
        for (s, row) in rows.iter().enumerate() {
            let (done, rest) = self.k.split_at_mut(s + 1);
            combine(&mut self.tmp, Some(x), h, row, done);
            eval_rhs(sys, stats, t + C[s + 1] * h, &self.tmp, &mut rest[0]);
        }
        combine(x_new, Some(x), h, &B, &self.k);
        eval_rhs(sys, stats, t + h, x_new, &mut self.k[6]);
        combine(err, None, h, &E, &self.k);
        Ok(
            if all_finite(x_new) && all_finite(&self.k[6]) && all_finite(err) {
                Trial::Done
            } else {
                Trial::NonFinite
            },
        )
    }

    fn accept(&mut self, x: &[f64], x_new: &[f64], h: f64) {
        let [r1, r2, r3, r4, r5] = &mut self.dense;
        for i in 0..x.len() {
            let dx = x_new[i] - x[i];
            let bspl = h * self.k[0][i] - dx;
            r1[i] = x[i];
            r2[i] = dx;
            r3[i] = bspl;
            r4[i] = dx - h * self.k[6][i] - bspl;
        }
        combine(r5, None, h, &D, &self.k);
        self.k.swap(0, 6);
    }

    fn interpolate(&self, theta: f64, out: &mut [f64]) {
        let [r1, r2, r3, r4, r5] = &self.dense;
        let s = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate() {
            *o = r1[i] + theta * (r2[i] + s * (r3[i] + theta * (r4[i] + s * r5[i])));
        }
    }
}
