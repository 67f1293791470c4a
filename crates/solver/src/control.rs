//! Step-size control shared by the adaptive methods: the error norm, the
//! initial step heuristic and the step-size controllers.

use crate::Stats;
use crate::system::{System, eval_rhs};

/// Weighted RMS norm with weights `atol_i + rtol · max(|x0_i|, |x1_i|)`.
#[derive(Debug, Clone)]
pub(crate) struct ErrorNorm {
    rtol: f64,
    atol: Vec<f64>,
}

impl ErrorNorm {
    pub(crate) fn new(rtol: f64, atol: Vec<f64>) -> Self {
        Self { rtol, atol }
    }

    /// Norm of `v`, weighted by the larger of the two states component-wise.
    pub(crate) fn rms(&self, x0: &[f64], x1: &[f64], v: &[f64]) -> f64 {
        self.rms_of_sum(self.sum_squares(0, x0, x1, v), v.len())
    }

    /// The norm from the sum of squares of [`sum_squares`](Self::sum_squares)
    /// over all `n` components.
    pub(crate) fn rms_of_sum(&self, sum: f64, n: usize) -> f64 {
        if n == 0 { 0.0 } else { (sum / n as f64).sqrt() }
    }

    /// `Σ (v_j / w_i)²` with `i = start + j`: the weighted squares of a block
    /// `v` of components, so that a method can measure its error block by
    /// block without storing it.
    pub(crate) fn sum_squares(&self, start: usize, x0: &[f64], x1: &[f64], v: &[f64]) -> f64 {
        let range = start..start + v.len();
        // Four partial sums, so that the additions need not wait on each other.
        let mut lanes = [0.0f64; 4];
        for (((v, atol), x0), x1) in v
            .chunks(4)
            .zip(self.atol[range.clone()].chunks(4))
            .zip(x0[range.clone()].chunks(4))
            .zip(x1[range].chunks(4))
        {
            for l in 0..v.len() {
                let scale = atol[l] + self.rtol * x0[l].abs().max(x1[l].abs());
                lanes[l] += (v[l] / scale).powi(2);
            }
        }
        (lanes[0] + lanes[1]) + (lanes[2] + lanes[3])
    }
}

/// Hairer's starting step (Hairer, Nørsett & Wanner, Solving ODEs I, II.4):
/// make an explicit Euler step small relative to `x0`, then size the step so
/// that the estimated local error of a method of order `order` is about 0.01.
/// Costs two right-hand-side evaluations.
pub(crate) fn initial_step<S: System + ?Sized>(
    sys: &S,
    stats: &mut Stats,
    norm: &ErrorNorm,
    t0: f64,
    x0: &[f64],
    order: f64,
    h_max: f64,
) -> f64 {
    let n = x0.len();
    let mut f0 = vec![0.0; n];
    eval_rhs(sys, stats, t0, x0, &mut f0);
    let d0 = norm.rms(x0, x0, x0);
    let d1 = norm.rms(x0, x0, &f0);
    let h0 = if d0 < 1e-10 || d1 < 1e-10 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(h_max);
    let x1: Vec<f64> = x0.iter().zip(&f0).map(|(x, f)| x + h0 * f).collect();
    let mut f1 = vec![0.0; n];
    eval_rhs(sys, stats, t0 + h0, &x1, &mut f1);
    let df: Vec<f64> = f1.iter().zip(&f0).map(|(a, b)| a - b).collect();
    let d2 = norm.rms(x0, x0, &df) / h0;
    let dmax = d1.max(d2);
    let h1 = if dmax <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / dmax).powf(1.0 / order)
    };
    let h = (100.0 * h0).min(h1).min(h_max);
    // A NaN derivative makes every estimate NaN; the first step attempt then
    // reports it, so any finite positive guess will do here.
    if h.is_finite() && h > 0.0 { h } else { 1e-6 }
}

/// How the next step size is chosen after an accepted step.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Law {
    /// PI control, `q = err^-(1/k − 0.75β) · err_prev^β` (Hairer's DOPRI5, β = 0.04):
    /// damps the step-size oscillations of a pure I controller on mildly
    /// stiff stretches.
    Pi { beta: f64 },
    /// Gustafsson's predictive controller as used in Hairer's RODAS: takes the
    /// smaller of the I-controller factor and one extrapolated from the
    /// previous step, which avoids the rejection cascades of stiff transients.
    Predictive,
}

const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;

/// Step-size controller for an error estimate that scales like `h^order`.
#[derive(Debug, Clone)]
pub(crate) struct Controller {
    order: f64,
    law: Law,
    err_prev: f64,
    h_prev: f64,
    has_prev: bool,
    rejected_last: bool,
}

impl Controller {
    pub(crate) fn new(order: f64, law: Law) -> Self {
        let mut c = Self {
            order,
            law,
            err_prev: 0.0,
            h_prev: 0.0,
            has_prev: false,
            rejected_last: false,
        };
        c.reset();
        c
    }

    /// Forget the step history (after a restart).
    pub(crate) fn reset(&mut self) {
        self.err_prev = 1e-4;
        self.has_prev = false;
        self.rejected_last = false;
    }

    /// Judge a step of size `h` with error norm `err`: returns whether it is
    /// accepted and the size to try next.
    pub(crate) fn judge(&mut self, h: f64, err: f64) -> (bool, f64) {
        let k = self.order;
        // A zero error would ask for an infinite step; the clamp caps it anyway.
        let err = err.max(1e-10);
        if err > 1.0 {
            self.rejected_last = true;
            let q = (SAFETY * err.powf(-1.0 / k)).max(MIN_FACTOR);
            return (false, h * q);
        }
        let mut q = match self.law {
            Law::Pi { beta } => {
                SAFETY * err.powf(-(1.0 / k - 0.75 * beta)) * self.err_prev.powf(beta)
            }
            Law::Predictive => {
                let q_i = SAFETY * err.powf(-1.0 / k);
                if self.has_prev {
                    let q_pred =
                        SAFETY * (h / self.h_prev) * (self.err_prev / (err * err)).powf(1.0 / k);
                    q_i.min(q_pred)
                } else {
                    q_i
                }
            }
        }
        .clamp(MIN_FACTOR, MAX_FACTOR);
        // Growing right after a rejection invites another one.
        if self.rejected_last {
            q = q.min(1.0);
        }
        self.err_prev = match self.law {
            Law::Pi { .. } => err.max(1e-4),
            Law::Predictive => err.max(1e-2),
        };
        self.h_prev = h;
        self.has_prev = true;
        self.rejected_last = false;
        (true, h * q)
    }
}
