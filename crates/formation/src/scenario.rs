//! Scenario files (RON): a formation, its control and obstacles, the horizon and
//! the solver settings of one run. The format is documented in
//! `docs/scenario-format.md`; the paper's scenarios are in `scenarios/paper/`.

use serde::{Deserialize, Serialize};

use crate::check::{finite, finite_point, non_negative, positive};
use crate::error::{Error, Result};
use crate::field_spec::{FieldSpec, SolvedField};
use crate::formation::{ForceLaw, Formation, LeaderControl};
use crate::obstacle::{Obstacle, SpringDamper};
use crate::potential::SolveReport;
use crate::topology::{Gains, Link, Robot, Topology, pyramid};

/// How the robots and links are given.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum FormationSpec {
    /// The paper's pyramid (see [`crate::topology::pyramid`]).
    Pyramid {
        /// Number of levels (3 in the paper: 6 robots).
        levels: u32,
        /// Where the leader starts.
        apex: [f64; 2],
        /// Direction the pyramid opens towards, in degrees.
        axis_degrees: f64,
        /// Spacing of the starting positions; the links' natural length when
        /// absent (the formation then starts in its desired shape).
        #[serde(default)]
        side: Option<f64>,
        /// Gains of level-1 links, level-2 links, …; the last entry serves the
        /// levels beyond.
        gains: Vec<Gains>,
    },
    /// Robots and links written out.
    Explicit {
        /// The robots; the one at level 0 leads.
        robots: Vec<Robot>,
        /// The links.
        links: Vec<Link>,
    },
}

/// Solver settings of a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SolverSpec {
    /// `Dopri5`, `Rodas4` or `Rk4`.
    pub method: MethodSpec,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Fixed step (RK4 only).
    #[serde(default)]
    pub step: Option<f64>,
}

/// The integration method of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MethodSpec {
    /// Dormand–Prince 5(4), adaptive.
    Dopri5,
    /// Rodas4, stiff.
    Rodas4,
    /// Classical RK4, fixed step.
    Rk4,
}

impl Default for SolverSpec {
    fn default() -> Self {
        SolverSpec {
            method: MethodSpec::Dopri5,
            rtol: 1e-9,
            atol: 1e-9,
            step: None,
        }
    }
}

impl SolverSpec {
    /// Checks the settings in the scenario file's own words.
    ///
    /// # Errors
    /// [`Error::BadValue`] for a tolerance that is negative, not finite or (for
    /// `rtol`) not below 1, both tolerances zero, or a step that is not positive
    /// and finite; [`Error::MissingSetting`] for RK4 without a step.
    pub fn validate(&self) -> Result<()> {
        non_negative("relative tolerance", "rtol", self.rtol)?;
        non_negative("absolute tolerance", "atol", self.atol)?;
        if self.rtol >= 1.0 {
            return Err(Error::BadValue {
                what: "relative tolerance".into(),
                field: "rtol",
                expected: "below 1",
                value: self.rtol,
            });
        }
        if self.rtol == 0.0 && self.atol == 0.0 {
            return Err(Error::BadValue {
                what: "tolerances".into(),
                field: "atol",
                expected: "positive when rtol is 0",
                value: self.atol,
            });
        }
        match (self.method, self.step) {
            (_, Some(h)) => positive("step", "step", h),
            (MethodSpec::Rk4, None) => Err(Error::MissingSetting {
                field: "step",
                why: "method Rk4 runs on fixed steps",
                at: "method",
            }),
            (_, None) => Ok(()),
        }
    }

    /// The solver's options.
    pub fn options(&self) -> solver::Options {
        let method = match self.method {
            MethodSpec::Dopri5 => solver::Method::Dopri5,
            MethodSpec::Rodas4 => solver::Method::Rodas4,
            MethodSpec::Rk4 => solver::Method::Rk4,
        };
        let o = solver::Options::new(method).rtol(self.rtol).atol(self.atol);
        match self.step {
            Some(h) => o.fixed_step(h),
            None => o,
        }
    }
}

/// One scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Name (used in reports).
    pub name: String,
    /// A line or two on what the scenario shows.
    #[serde(default)]
    pub description: String,
    /// Robots and links.
    pub formation: FormationSpec,
    /// Mass of every robot.
    pub mass: f64,
    /// Friction of every agent.
    pub friction: f64,
    /// Friction of the leader.
    #[serde(default)]
    pub leader_damping: f64,
    /// The leader's control.
    pub leader: LeaderControl,
    /// Where the leader should end (for the goal error).
    pub goal: [f64; 2],
    /// Obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// The spring-damper avoidance law on every robot, when used.
    #[serde(default)]
    pub avoidance: Option<SpringDamper>,
    /// Extra force laws.
    #[serde(default)]
    pub forces: Vec<ForceLaw>,
    /// A harmonic potential field acting on the robots (strategies 2 and 3).
    #[serde(default)]
    pub field: Option<FieldSpec>,
    /// Simulated time (s).
    pub horizon: f64,
    /// Output interval of the trajectory (s).
    #[serde(default = "default_output_step")]
    pub output_step: f64,
    /// Solver settings.
    #[serde(default)]
    pub solver: SolverSpec,
}

fn default_output_step() -> f64 {
    0.01
}

/// The most levels a scenario's pyramid may have: 45 451 robots, measured to
/// run (Dormand–Prince) in about 2 GB, memory growing linearly with the robots.
/// Deeper pyramids are refused up front rather than left to exhaust a machine:
/// 1 000 levels would need some 20 GB.
pub const MAX_PYRAMID_LEVELS: u32 = 300;

impl Scenario {
    /// Reads a scenario from RON text.
    ///
    /// # Errors
    /// [`Error::Ron`] with line and column.
    pub fn from_ron(text: &str) -> Result<Scenario> {
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        options.from_str(text).map_err(|e| Error::Ron {
            line: e.span.start.line,
            column: e.span.start.col,
            message: e.code.to_string(),
        })
    }

    /// Pretty RON text.
    pub fn to_ron(&self) -> String {
        let options = ron::Options::default()
            .with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME);
        options
            .to_string_pretty(self, ron::ser::PrettyConfig::new().struct_names(true))
            .expect("a scenario always serialises")
    }

    /// The topology the formation spec stands for.
    ///
    /// # Errors
    /// [`Error::BadValue`] for a pyramid with no gains, or with no levels or more
    /// than [`MAX_PYRAMID_LEVELS`].
    pub fn topology(&self) -> Result<Topology> {
        match &self.formation {
            FormationSpec::Explicit { robots, links } => Ok(Topology {
                robots: robots.clone(),
                links: links.clone(),
            }),
            FormationSpec::Pyramid {
                levels,
                apex,
                axis_degrees,
                side,
                gains,
            } => {
                if !(1..=MAX_PYRAMID_LEVELS).contains(levels) {
                    return Err(Error::BadValue {
                        what: "number of pyramid levels".into(),
                        field: "levels",
                        expected: "between 1 and 300 (300 levels take about 2 GB; memory grows with the robots, (levels + 1)(levels + 2)/2)",
                        value: f64::from(*levels),
                    });
                }
                let last = *gains.last().ok_or_else(|| Error::BadValue {
                    what: "pyramid gains".into(),
                    field: "gains",
                    expected: "at least one entry",
                    value: 0.0,
                })?;
                let of_level = |j: u32| gains.get(j as usize - 1).copied().unwrap_or(last);
                let side = side.unwrap_or(last.length);
                positive("pyramid side", "side", side)?;
                finite_point("pyramid apex", "apex", *apex)?;
                finite("pyramid axis", "axis_degrees", *axis_degrees)?;
                Ok(pyramid(
                    *levels,
                    *apex,
                    axis_degrees.to_radians(),
                    side,
                    of_level,
                ))
            }
        }
    }

    /// The output times of a run: every `output_step` from 0, and the horizon.
    ///
    /// # Errors
    /// [`Error::BadValue`] when the horizon or output step is not positive, or
    /// there would be more than [`solver::MAX_OUTPUT_TIMES`] of them.
    pub fn output_times(&self) -> Result<Vec<f64>> {
        positive("horizon", "horizon", self.horizon)?;
        positive("output step", "output_step", self.output_step)?;
        solver::output_times(self.horizon, self.output_step).map_err(|_| Error::BadValue {
            what: "output step".into(),
            field: "output_step",
            expected: "at least horizon / 10⁷",
            value: self.output_step,
        })
    }

    /// Everything a run checks before it starts: the formation (its force laws
    /// included), the field's settings and the output times. [`crate::source::locate`] finds the place
    /// in the file of what it reports.
    ///
    /// # Errors
    /// As [`Scenario::formation`], [`FieldSpec::check`] and
    /// [`Scenario::output_times`].
    pub fn check(&self) -> Result<()> {
        let formation = self.formation()?;
        // Force laws are read where their part of the graph is built.
        if !formation.forces.is_empty() {
            crate::virtual_graph::bond_graph(&formation)?;
        }
        if let Some(field) = &self.field {
            field.check()?;
        }
        self.output_times().map(drop)
    }

    /// The formation, without field forces (the caller adds those).
    ///
    /// # Errors
    /// As [`Scenario::topology`], and the formation's own checks (masses, gains,
    /// obstacles; [`Formation::validate`]).
    pub fn formation(&self) -> Result<Formation> {
        finite_point("goal", "goal", self.goal)?;
        self.solver.validate()?;
        let f = Formation {
            topology: self.topology()?,
            mass: self.mass,
            friction: self.friction,
            leader_damping: self.leader_damping,
            leader: self.leader.clone(),
            obstacles: self.obstacles.clone(),
            avoidance: self.avoidance,
            forces: self.forces.clone(),
            fields: vec![],
        };
        f.validate()?;
        Ok(f)
    }

    /// The formation with its potential field's force, when the scenario has a
    /// field (solved here), and the solved field.
    ///
    /// # Errors
    /// As [`Scenario::formation`], and the field's ([`FieldSpec::solve`]).
    pub fn formation_with_field(&self) -> Result<(Formation, Option<SolvedField>)> {
        self.formation_with_field_progress(|_| {})
    }

    /// As [`Scenario::formation_with_field`], calling `progress` after every
    /// sweep, cycle or iteration of the field's solve
    /// ([`FieldSpec::solve_with_progress`]).
    ///
    /// # Errors
    /// As [`Scenario::formation_with_field`].
    pub fn formation_with_field_progress(
        &self,
        progress: impl FnMut(SolveReport),
    ) -> Result<(Formation, Option<SolvedField>)> {
        let mut formation = self.formation()?;
        let solved = self
            .field
            .as_ref()
            .map(|field| field.solve_with_progress(progress))
            .transpose()?;
        if let Some(s) = &solved {
            formation.fields.push(s.force.clone());
        }
        Ok((formation, solved))
    }
}
