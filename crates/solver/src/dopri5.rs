//! Dormand–Prince 5(4) with first-same-as-last stages and the 4th-order
//! continuous extension of Dormand & Prince (1986), as in Hairer's DOPRI5
//! (Hairer, Nørsett & Wanner, Solving ODEs I, Sect. II.5 and II.6).

use crate::control::ErrorNorm;
use crate::scheme::{BLOCK, Scheme, Terms, Trial, combine_in_halves, first_stage, in_halves};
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
/// Coefficients of the dense-output correction term (Hairer's `d1..d7`).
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
    /// The stages of the last accepted step and its size. Dense output is
    /// formed from them only when asked for: most steps are never
    /// interpolated, and forming Hairer's `rcont` vectors at every step would
    /// cost more memory traffic than the step's own error estimate.
    last: [Vec<f64>; 7],
    h_last: f64,
    /// Where the last step's seventh stage is: in `k[0]` after an accepted
    /// step (first same as last, no attempt overwrites it), in `last[6]` once
    /// a new start has put `f` at another point into `k[0]`.
    seventh_in_k0: bool,
}

impl Dopri5 {
    pub(crate) fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            k: [v(), v(), v(), v(), v(), v(), v()],
            tmp: v(),
            last: [v(), v(), v(), v(), v(), v(), v()],
            h_last: 0.0,
            seventh_in_k0: false,
        }
    }

    /// The weighted norm of the local error `h · Σ E_j k_j` of the candidate
    /// `x_new`, formed block by block without storing it, in two halves;
    /// `None` when the candidate, its derivative or the error is not finite.
    fn error<S: System + ?Sized>(
        &self,
        sys: &S,
        norm: &ErrorNorm,
        x: &[f64],
        x_new: &[f64],
        h: f64,
    ) -> Option<f64> {
        let terms = Terms::new(h, &E, &self.k);
        let half = |range: std::ops::Range<usize>, ()| {
            let mut block = [0.0; BLOCK];
            let mut sum = 0.0;
            let mut finite = true;
            for start in range.clone().step_by(BLOCK) {
                let e = &mut block[..BLOCK.min(range.end - start)];
                terms.block(e, None, start);
                let r = start..start + e.len();
                finite &= all_finite(&x_new[r.clone()]) && all_finite(&self.k[6][r]);
                finite &= all_finite(e);
                sum += norm.sum_squares(start, x, x_new, e);
            }
            (sum, finite)
        };
        let [(s0, f0), (s1, f1)] = in_halves(sys, x.len(), [(), ()], half);
        (f0 && f1).then(|| norm.rms_of_sum(s0 + s1, x.len()))
    }
}

/// The weights `w_j(θ)` of the continuous extension `x(θ) = x0 + h Σ w_j k_j`:
/// Hairer's `x0 + θ r2 + θ(1−θ) r3 + θ²(1−θ) r4 + θ²(1−θ)² r5` with each
/// `rcont` vector written out in the stages (`r2 = h Σ B_j k_j`,
/// `r3 = h k_1 − r2`, `r4 = 2 r2 − h k_1 − h k_7`, `r5 = h Σ D_j k_j`).
fn dense_weights(theta: f64) -> [f64; 7] {
    let s = 1.0 - theta;
    let (w2, w3, w4, w5) = (theta, theta * s, theta * theta * s, theta * theta * s * s);
    std::array::from_fn(|j| {
        let b = B.get(j).copied().unwrap_or(0.0);
        let first = if j == 0 { 1.0 } else { 0.0 };
        let last = if j == 6 { 1.0 } else { 0.0 };
        w2 * b + w3 * (first - b) + w4 * (2.0 * b - first - last) + w5 * D[j]
    })
}

impl Scheme for Dopri5 {
    fn start<S: System + ?Sized>(
        &mut self,
        sys: &S,
        stats: &mut Stats,
        t: f64,
        x: &[f64],
    ) -> Result<(), Error> {
        if self.seventh_in_k0 {
            // Keep the last step's dense output whole.
            std::mem::swap(&mut self.k[0], &mut self.last[6]);
            self.seventh_in_k0 = false;
        }
        first_stage(sys, stats, t, x, &mut self.k[0])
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
        let rows: [&[f64]; 5] = [&A2, &A3, &A4, &A5, &A6];
        for (s, row) in rows.iter().enumerate() {
            let (done, rest) = self.k.split_at_mut(s + 1);
            combine_in_halves(sys, &mut self.tmp, Some(x), h, row, done);
            eval_rhs(sys, stats, t + C[s + 1] * h, &self.tmp, &mut rest[0]);
        }
        combine_in_halves(sys, x_new, Some(x), h, &B, &self.k);
        eval_rhs(sys, stats, t + h, x_new, &mut self.k[6]);
        Ok(match self.error(sys, norm, x, x_new, h) {
            Some(error) => Trial::Done { error },
            None => Trial::NonFinite,
        })
    }

    fn accept(&mut self, _x_new: &[f64], h: f64) {
        std::mem::swap(&mut self.k, &mut self.last);
        self.h_last = h;
        // First same as last: f at the new point starts the next step.
        std::mem::swap(&mut self.k[0], &mut self.last[6]);
        self.seventh_in_k0 = true;
    }

    fn interpolate(&self, theta: f64, x0: &[f64], out: &mut [f64]) {
        let w = dense_weights(theta);
        let seventh = if self.seventh_in_k0 {
            &self.k[0]
        } else {
            &self.last[6]
        };
        let terms = Terms::new(self.h_last, &w[..6], &self.last).with(w[6], self.h_last, seventh);
        terms.blocks(out, Some(x0), 0);
    }
}
