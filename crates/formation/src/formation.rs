//! A formation: its topology, its robots' dynamics, the leader's control, the
//! obstacles and any extra force laws.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::check::{non_negative, positive};
use crate::error::{Error, Result};
use crate::obstacle::{Obstacle, SpringDamper};
use crate::topology::Topology;
use crate::trajectory::Trajectory;

/// How the leader is driven.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum LeaderControl {
    /// Eq. (21): F_T = m·q̈_d + K_D(q̇_d − q̇) + K_P(q_d − q), as a spring K_P and
    /// a damper K_D to the desired point plus the feed-forward effort m·q̈_d.
    Tracking {
        /// The desired trajectory.
        trajectory: Trajectory,
        /// K_P (N/m), the same on both axes.
        kp: f64,
        /// K_D (N·s/m), the same on both axes.
        kd: f64,
    },
    /// No tracking law (strategy 2: the leader follows the field).
    Free,
}

/// Which robots a force law acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Targets {
    /// Every robot.
    All,
    /// The leader only.
    Leader,
    /// Every robot but the leader.
    Agents,
}

impl Targets {
    /// True when the law acts on a robot of this level.
    pub fn includes(self, level: u32) -> bool {
        match self {
            Targets::All => true,
            Targets::Leader => level == 0,
            Targets::Agents => level != 0,
        }
    }
}

/// An extra force written as expressions of the robot's own `x`, `y`, `vx`,
/// `vy`, of `t`, and of the formation's parameters (`m`, `b_r`, …): a custom
/// obstacle law, a goal pull. Applied to each target robot as a modulated effort
/// source on each axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ForceLaw {
    /// A name for the law (names its elements).
    pub name: String,
    /// The robots it acts on.
    pub on: Targets,
    /// Force along x.
    pub fx: String,
    /// Force along y.
    pub fy: String,
}

/// Force of a position-dependent field, with its Jacobian.
pub type FieldFn = Arc<dyn Fn([f64; 2]) -> [f64; 2] + Send + Sync>;
/// Jacobian `[[∂Fx/∂x, ∂Fx/∂y], [∂Fy/∂x, ∂Fy/∂y]]` of a field force.
pub type FieldJacobian = Arc<dyn Fn([f64; 2]) -> [[f64; 2]; 2] + Send + Sync>;

/// A force that depends on position only, given numerically (a potential field
/// on a grid). It enters the bond graph as external functions with their
/// partial derivatives, so it goes through the same derivation as every other
/// law.
#[derive(Clone)]
pub struct FieldForce {
    /// A name (an identifier; names the external functions).
    pub name: String,
    /// The robots it acts on.
    pub on: Targets,
    /// The force.
    pub force: FieldFn,
    /// Its Jacobian.
    pub jacobian: FieldJacobian,
}

impl std::fmt::Debug for FieldForce {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FieldForce")
            .field("name", &self.name)
            .field("on", &self.on)
            .finish_non_exhaustive()
    }
}

/// Everything the virtual bond graph is built from.
#[derive(Debug, Clone)]
pub struct Formation {
    /// Robots and links.
    pub topology: Topology,
    /// Mass of every robot (kg).
    pub mass: f64,
    /// Friction b_r of every agent (N·s/m), eq. (3) and (9).
    pub friction: f64,
    /// Friction of the leader (N·s/m), zero in strategies 1 and 3.
    pub leader_damping: f64,
    /// The leader's control.
    pub leader: LeaderControl,
    /// Obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The spring-damper avoidance law of section 4.1, on every robot and
    /// obstacle; `None` when obstacles act through fields instead.
    pub avoidance: Option<SpringDamper>,
    /// Extra force laws written as expressions.
    pub forces: Vec<ForceLaw>,
    /// Position-dependent field forces.
    pub fields: Vec<FieldForce>,
}

impl Formation {
    /// Checks every part and the start: no robot may start inside an obstacle.
    ///
    /// # Errors
    /// The topology's errors, [`Error::BadValue`], [`Error::StartsInsideObstacle`].
    pub fn validate(&self) -> Result<()> {
        self.topology.validate()?;
        positive("mass", "mass", self.mass)?;
        non_negative("friction", "friction", self.friction)?;
        non_negative("leader damping", "leader_damping", self.leader_damping)?;
        if let LeaderControl::Tracking { trajectory, kp, kd } = &self.leader {
            trajectory.validate()?;
            positive("K_P", "kp", *kp)?;
            positive("K_D", "kd", *kd)?;
        }
        if let Some(a) = &self.avoidance {
            a.validate()?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            o.validate()?;
            for r in &self.topology.robots {
                if o.clearance(r.position, 0.0) < 0.0 {
                    return Err(Error::StartsInsideObstacle {
                        robot: r.name.clone(),
                        obstacle: i,
                    });
                }
            }
        }
        Ok(())
    }
}

/// Building a formation in code: [`Formation::new`] gives the paper's robots
/// (m = 1.5 kg, b_r = 1 N·s/m) with no leader control, obstacle or extra
/// force, and each method sets one part.
///
/// ```
/// use formation::prelude::*;
///
/// let gains = Gains { k: 200.0, b: 20.0, length: 2.0 };
/// let topology = topology::line(3, [0.0, 0.0], 0.0, gains);
/// let formation = Formation::new(topology).mass(2.0).friction(0.5);
/// let mut eq = formation.equations()?;
/// // Three robots, each with two positions and two momenta, and two springs.
/// assert_eq!(eq.states.len(), 3 * 4 + 2);
/// let run = eq.simulate(1.0).run()?;
/// // Started at rest with every link at its natural length, nothing moves.
/// assert!(run.output("R2_x").unwrap().iter().all(|x| (x - 4.0).abs() < 1e-12));
/// # Ok::<(), formation::Error>(())
/// ```
impl Formation {
    /// Mass of every robot when not set (kg), as in the paper's section 5.
    pub const DEFAULT_MASS: f64 = 1.5;
    /// Friction of every agent when not set (N·s/m).
    pub const DEFAULT_FRICTION: f64 = 1.0;

    /// A formation of `topology` with the defaults above.
    pub fn new(topology: Topology) -> Formation {
        Formation {
            topology,
            mass: Self::DEFAULT_MASS,
            friction: Self::DEFAULT_FRICTION,
            leader_damping: 0.0,
            leader: LeaderControl::Free,
            obstacles: Vec::new(),
            avoidance: None,
            forces: Vec::new(),
            fields: Vec::new(),
        }
    }
    /// Mass of every robot (kg).
    pub fn mass(mut self, mass: f64) -> Self {
        self.mass = mass;
        self
    }
    /// Friction b_r of every agent (N·s/m).
    pub fn friction(mut self, friction: f64) -> Self {
        self.friction = friction;
        self
    }
    /// Friction of the leader (N·s/m).
    pub fn leader_damping(mut self, damping: f64) -> Self {
        self.leader_damping = damping;
        self
    }
    /// The leader tracks `trajectory` with the law of eq. (21).
    pub fn tracking(mut self, trajectory: Trajectory, kp: f64, kd: f64) -> Self {
        self.leader = LeaderControl::Tracking { trajectory, kp, kd };
        self
    }
    /// Adds an obstacle.
    pub fn obstacle(mut self, obstacle: Obstacle) -> Self {
        self.obstacles.push(obstacle);
        self
    }
    /// Robots avoid the obstacles through the spring-damper of section 4.1.
    pub fn avoidance(mut self, law: SpringDamper) -> Self {
        self.avoidance = Some(law);
        self
    }
    /// Adds a force law written as expressions.
    pub fn force(mut self, law: ForceLaw) -> Self {
        self.forces.push(law);
        self
    }
    /// Adds a position-dependent field force.
    pub fn field(mut self, field: FieldForce) -> Self {
        self.fields.push(field);
        self
    }
}
