//! The potential-field force laws of strategies 2 and 3, as functions of position with
//! their Jacobians (for the bond-graph expression engine's external functions).

use std::sync::Arc;

use super::field::Field;
use super::lattice::Jet;
use crate::Result;
use crate::check::positive_setting;

/// A force and its Jacobian at one position.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceJet {
    /// `[F_x, F_y]`.
    pub force: [f64; 2],
    /// `jacobian[r][c] = ∂F_r/∂x_c` with `x_0 = x`, `x_1 = y`.
    pub jacobian: [[f64; 2]; 2],
}

/// A force field in the plane: the seam between potential fields and the formation's
/// bond graphs, which wrap `eval` as external functions `F_x(x, y)`, `F_y(x, y)` with
/// partials from `jacobian`.
///
/// The laws here are continuous. On a bilinear [`Field`] their Jacobian is that of
/// the grid cell holding the point and jumps across cell edges; on a Hermite one it
/// is continuous too, except where a law itself has a kink (the saturation's
/// `|G| = F_max`, the workspace border, outside which the field is constant along
/// the normal).
pub trait ForceLaw: Send + Sync {
    /// Force and Jacobian at `p`.
    fn eval(&self, p: [f64; 2]) -> ForceJet;
}

/// The interpolated gradient `g` and its Jacobian `∂g_r/∂x_c`.
fn gradient_and_jacobian(field: &Field, p: [f64; 2]) -> ([f64; 2], [[f64; 2]; 2]) {
    let [gx, gy] = field.gradient_jets(p);
    ([gx.value, gy.value], [[gx.dx, gx.dy], [gy.dx, gy.dy]])
}

/// Strategy 2: `F = −sat(k_φ·∇φ, F_max)`, where `sat` scales a vector longer than
/// `F_max` down to length `F_max` (scenarios: `k_φ = 1e5 N·m`, `F_max = 10 N`).
///
/// With `G = k_φ·∇φ`: where `|G| ≤ F_max`, `∂F = −∂G`; beyond, `F = −F_max·G/|G|` and
/// `∂F/∂x_c = −(F_max/|G|)·(I − ĜĜᵀ)·∂G/∂x_c`.
#[derive(Debug, Clone)]
pub struct SaturatedGradient {
    field: Arc<Field>,
    gain: f64,
    max_force: f64,
}

impl SaturatedGradient {
    /// The law on `field` with gain `k_φ` and cap `F_max`.
    ///
    /// # Errors
    /// [`crate::Error::BadFieldSetting`] unless both are finite and positive.
    pub fn new(field: Arc<Field>, gain: f64, max_force: f64) -> Result<Self> {
        Ok(Self {
            field,
            gain: positive_setting("gain", gain)?,
            max_force: positive_setting("max_force", max_force)?,
        })
    }
    /// The field.
    pub fn field(&self) -> &Arc<Field> {
        &self.field
    }
}

impl ForceLaw for SaturatedGradient {
    fn eval(&self, p: [f64; 2]) -> ForceJet {
        let (g, dg) = gradient_and_jacobian(&self.field, p);
        let k = self.gain;
        let big_g = [k * g[0], k * g[1]];
        let dbig_g = dg.map(|row| row.map(|d| k * d));
        let norm = big_g[0].hypot(big_g[1]);
        if norm <= self.max_force {
            return ForceJet {
                force: [-big_g[0], -big_g[1]],
                jacobian: dbig_g.map(|row| row.map(|d| -d)),
            };
        }
        let unit = [big_g[0] / norm, big_g[1] / norm];
        let scale = self.max_force / norm;
        let mut jacobian = [[0.0; 2]; 2];
        for c in 0..2 {
            // (I − ûûᵀ)·∂G/∂x_c
            let dc = [dbig_g[0][c], dbig_g[1][c]];
            let along = unit[0] * dc[0] + unit[1] * dc[1];
            for r in 0..2 {
                jacobian[r][c] = -scale * (dc[r] - unit[r] * along);
            }
        }
        ForceJet {
            force: [-self.max_force * unit[0], -self.max_force * unit[1]],
            jacobian,
        }
    }
}

/// Strategy 3: `F = −k_φ·φ·∇φ`, the force of the potential energy `½k_φφ²`
/// (scenarios: `k_φ = 1000 N`, φ = 1 on the obstacle, 0 outside the influence square).
///
/// `φ` is the interpolant of the node values and `∇φ` the interpolated node
/// gradient; `∂F_r/∂x_c = −k_φ·(∂φ/∂x_c·∇φ_r + φ·∂(∇φ_r)/∂x_c)`. On a bilinear field
/// the force is exactly zero on every cell whose four nodes hold φ = 0 — everywhere
/// more than one grid spacing outside the influence square — and falls continuously
/// to zero across the cells that straddle its edge.
#[derive(Debug, Clone)]
pub struct EnergyGradient {
    field: Arc<Field>,
    gain: f64,
}

impl EnergyGradient {
    /// The law on `field` with gain `k_φ`.
    ///
    /// # Errors
    /// [`crate::Error::BadFieldSetting`] unless the gain is finite and positive.
    pub fn new(field: Arc<Field>, gain: f64) -> Result<Self> {
        Ok(Self {
            field,
            gain: positive_setting("gain", gain)?,
        })
    }
    /// The field.
    pub fn field(&self) -> &Arc<Field> {
        &self.field
    }
}

impl ForceLaw for EnergyGradient {
    fn eval(&self, p: [f64; 2]) -> ForceJet {
        let Jet { value: phi, dx, dy } = self.field.value_jet(p);
        let (g, dg) = gradient_and_jacobian(&self.field, p);
        let k = self.gain;
        let dphi = [dx, dy];
        let mut jacobian = [[0.0; 2]; 2];
        for r in 0..2 {
            for c in 0..2 {
                jacobian[r][c] = -k * (dphi[c] * g[r] + phi * dg[r][c]);
            }
        }
        ForceJet {
            force: [-k * phi * g[0], -k * phi * g[1]],
            jacobian,
        }
    }
}
