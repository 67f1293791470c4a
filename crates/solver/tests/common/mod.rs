//! Test problems shared by the integration tests, with exact or published solutions.
// Each test binary uses a different subset of these.
#![allow(dead_code)]

use nalgebra::DMatrix;
use solver::System;

/// x' = -k x.
pub struct Decay {
    pub k: f64,
}

impl System for Decay {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = -self.k * x[0];
    }
}

/// x'' = -ω² x, state (x, x').
pub struct Oscillator {
    pub omega: f64,
}

impl System for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -self.omega * self.omega * x[0];
    }
    fn jacobian(&self, _t: f64, _x: &[f64], j: &mut DMatrix<f64>) -> bool {
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -self.omega * self.omega;
        true
    }
}

/// Mass–spring–damper m x'' + c x' + k x = 0, state (x, v), underdamped.
pub struct SpringDamper {
    pub m: f64,
    pub c: f64,
    pub k: f64,
}

impl SpringDamper {
    /// Exact solution from (x0, v0) at t = 0.
    pub fn exact(&self, x0: f64, v0: f64, t: f64) -> [f64; 2] {
        let sigma = self.c / (2.0 * self.m);
        let wd = (self.k / self.m - sigma * sigma).sqrt();
        let b = (v0 + sigma * x0) / wd;
        let e = (-sigma * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let x = e * (x0 * c + b * s);
        let v = e * (-sigma * (x0 * c + b * s) + wd * (-x0 * s + b * c));
        [x, v]
    }
}

impl System for SpringDamper {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -(self.k * x[0] + self.c * x[1]) / self.m;
    }
}

/// x' = x cos t, x(0) = 1: x = exp(sin t). Non-autonomous, so it exercises
/// the time derivative in Rodas4.
pub struct SinExp;

impl SinExp {
    pub fn exact(t: f64) -> f64 {
        t.sin().exp()
    }
}

impl System for SinExp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[0] * t.cos();
    }
    fn jacobian(&self, t: f64, _x: &[f64], j: &mut DMatrix<f64>) -> bool {
        j[(0, 0)] = t.cos();
        true
    }
}

/// Robertson's chemical kinetics, k1 = 0.04, k2 = 3e7, k3 = 1e4.
pub struct Robertson;

impl System for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, y: &[f64], dy: &mut [f64]) {
        let r1 = 0.04 * y[0];
        let r2 = 3e7 * y[1] * y[1];
        let r3 = 1e4 * y[1] * y[2];
        dy[0] = -r1 + r3;
        dy[1] = r1 - r2 - r3;
        dy[2] = r2;
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut DMatrix<f64>) -> bool {
        j[(0, 0)] = -0.04;
        j[(0, 1)] = 1e4 * y[2];
        j[(0, 2)] = 1e4 * y[1];
        j[(1, 0)] = 0.04;
        j[(1, 1)] = -6e7 * y[1] - 1e4 * y[2];
        j[(1, 2)] = -1e4 * y[1];
        j[(2, 1)] = 6e7 * y[1];
        true
    }
}

/// Van der Pol in the stiff form x1' = x2, x2' = μ (1 − x1²) x2 − x1.
pub struct VanDerPol {
    pub mu: f64,
}

impl System for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = self.mu * (1.0 - x[0] * x[0]) * x[1] - x[0];
    }
    fn jacobian(&self, _t: f64, x: &[f64], j: &mut DMatrix<f64>) -> bool {
        j[(0, 1)] = 1.0;
        j[(1, 0)] = -2.0 * self.mu * x[0] * x[1] - 1.0;
        j[(1, 1)] = self.mu * (1.0 - x[0] * x[0]);
        true
    }
}

/// Hides a system's analytic Jacobian, forcing finite differences.
pub struct NoJacobian<S>(pub S);

impl<S: System> System for NoJacobian<S> {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.0.rhs(t, x, dx)
    }
}

/// Least-squares slope of log(err) against log(h).
pub fn fitted_slope(hs: &[f64], errs: &[f64]) -> f64 {
    let n = hs.len() as f64;
    let lx: Vec<f64> = hs.iter().map(|h| h.ln()).collect();
    let ly: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx).powi(2)).sum();
    sxy / sxx
}

/// Largest absolute component difference.
pub fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}
