//! Obstacles: their shape (for clearance), their motion, and the virtual
//! spring-damper of the paper's section 4.1.
//!
//! The spring law sees an obstacle as its centre point (eq. 10): the robot at
//! distance l from it feels f(l) = k_o/l³ − μ_F along the direction β from the
//! obstacle to the robot, less the damping b_o·l̇ (eq. 14, with the rate l̇ of
//! eq. 15 for a static obstacle and eq. 22 for a moving one). Clearances are
//! measured to the true shape.

use bondgraph::symbolic::{Arena, ExprId};
use serde::{Deserialize, Serialize};

use crate::check::{finite_point, non_negative, positive};
use crate::error::Result;

/// The shape of an obstacle, centred on its position.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    /// An axis-aligned square.
    Square {
        /// Side length.
        side: f64,
    },
    /// A disc.
    Disc {
        /// Radius.
        radius: f64,
    },
}

/// How an obstacle moves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Motion {
    /// It stays put.
    Static,
    /// It moves at a constant velocity.
    Linear {
        /// Velocity (m/s).
        velocity: [f64; 2],
    },
}

/// An obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    /// Centre at t = 0.
    pub center: [f64; 2],
    /// Shape.
    pub shape: Shape,
    /// Motion.
    pub motion: Motion,
}

/// Gains of the obstacle spring-damper (eq. 11 and 14).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpringDamper {
    /// Spring constant k_o (N·m²).
    pub k: f64,
    /// The offset μ_F (N) that makes the spring pull beyond R_F.
    pub mu: f64,
    /// Damping b_o (N·s/m).
    pub b: f64,
}

impl SpringDamper {
    /// R_F = (k_o/μ_F)^(1/3), the distance beyond which the spring attracts (eq. 12).
    pub fn reach(&self) -> f64 {
        (self.k / self.mu).cbrt()
    }

    /// Checks the gains.
    ///
    /// # Errors
    /// [`crate::Error::BadValue`] for a non-positive k_o or a negative μ_F or b_o.
    pub fn validate(&self) -> Result<()> {
        positive("k of the obstacle spring", "k", self.k)?;
        non_negative("mu of the obstacle spring", "mu", self.mu)?;
        non_negative("b of the obstacle damper", "b", self.b)
    }
}

impl Obstacle {
    /// Velocity of the centre.
    pub fn velocity(&self) -> [f64; 2] {
        match self.motion {
            Motion::Static => [0.0, 0.0],
            Motion::Linear { velocity } => velocity,
        }
    }

    /// Centre at time `t`.
    pub fn center_at(&self, t: f64) -> [f64; 2] {
        let v = self.velocity();
        [self.center[0] + v[0] * t, self.center[1] + v[1] * t]
    }

    /// The centre as expressions of `t` in `arena` (numbers for a static
    /// obstacle).
    pub fn center_in(&self, arena: &mut Arena) -> [ExprId; 2] {
        let v = self.velocity();
        let mut axis = |k: usize| {
            let c = arena.num(self.center[k]);
            match self.motion {
                Motion::Static => c,
                Motion::Linear { .. } => {
                    let (speed, t) = (arena.num(v[k]), arena.time());
                    let travelled = arena.mul(speed, t);
                    arena.add(c, travelled)
                }
            }
        };
        [axis(0), axis(1)]
    }

    /// Signed distance from a point to the shape at time `t`: positive outside,
    /// negative inside.
    pub fn clearance(&self, p: [f64; 2], t: f64) -> f64 {
        let c = self.center_at(t);
        let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
        match self.shape {
            Shape::Disc { radius } => dx.hypot(dy) - radius,
            Shape::Square { side } => {
                let h = side / 2.0;
                let (qx, qy) = (dx.abs() - h, dy.abs() - h);
                let outside = qx.max(0.0).hypot(qy.max(0.0));
                outside + qx.max(qy).min(0.0)
            }
        }
    }

    /// Checks the size.
    ///
    /// # Errors
    /// [`crate::Error::BadValue`] for a non-positive side or radius, or a
    /// centre or velocity that is not finite.
    pub fn validate(&self) -> Result<()> {
        finite_point("centre of an obstacle", "center", self.center)?;
        finite_point("velocity of an obstacle", "velocity", self.velocity())?;
        match self.shape {
            Shape::Square { side } => positive("side of an obstacle", "side", side),
            Shape::Disc { radius } => positive("radius of an obstacle", "radius", radius),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clearance_to_a_square() {
        let o = Obstacle {
            center: [3.5, 3.5],
            shape: Shape::Square { side: 1.0 },
            motion: Motion::Static,
        };
        assert!((o.clearance([5.0, 3.5], 0.0) - 1.0).abs() < 1e-15);
        assert!((o.clearance([3.5, 3.5], 0.0) + 0.5).abs() < 1e-15);
        assert!((o.clearance([3.8, 3.5], 0.0) + 0.2).abs() < 1e-15);
        // Diagonal from the corner (4, 4).
        assert!((o.clearance([5.0, 5.0], 0.0) - 2f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn moving_disc() {
        let o = Obstacle {
            center: [9.0, 2.0],
            shape: Shape::Disc { radius: 0.5 },
            motion: Motion::Linear {
                velocity: [-0.45, 0.45],
            },
        };
        let c = o.center_at(10.0);
        assert!(
            (c[0] - 4.5).abs() < 1e-12 && (c[1] - 6.5).abs() < 1e-12,
            "{c:?}"
        );
        assert!(
            (o.clearance([4.5, 6.5], 10.0) + 0.5).abs() < 1e-12,
            "the centre is 0.5 inside"
        );
        assert!((o.clearance([4.5, 7.5], 10.0) - 0.5).abs() < 1e-12);
        let mut arena = Arena::new();
        let centre = o.center_in(&mut arena);
        let t = arena.time();
        for (e, expected) in centre.into_iter().zip(c) {
            let at_ten = arena.eval(e, &|s| (s == t).then_some(10.0)).unwrap();
            assert!((at_ten - expected).abs() < 1e-12);
        }
    }

    #[test]
    fn reach_of_the_paper_spring() {
        let s = SpringDamper {
            k: 337.0,
            mu: 0.1,
            b: 5.0,
        };
        assert!((s.reach() - 14.99).abs() < 5e-3, "R_F = {}", s.reach());
    }
}
