//! Each robot's derived control law, read back out of the virtual bond graph in
//! the quantities the robot senses.
//!
//! The bond graph of a formation ([`crate::virtual_graph`]) makes every robot a
//! mass whose momentum changes by the force u = (u_x, u_y) acting on it:
//! ṗ = u. The derived right-hand side of `p_R_mx` is therefore robot R's
//! control force along x, and each bond at the robot's velocity junction
//! contributes one part of it — a link, the tracking law, an obstacle, the
//! friction, a field or a force law. This module takes those derived
//! expressions and rewrites them in what a robot measures instead of the
//! graph's states:
//!
//! - positions and momenta become positions and velocities (p = m·v);
//! - the distance to a partner, sqrt((x_P − x_R)² + (y_P − y_R)²), becomes the
//!   sensed length `l_P`, and the differences x_P − x_R, y_P − y_R become
//!   `l_P·c_P` and `l_P·s_P`, with (c_P, s_P) the sensed direction (cos α,
//!   sin α) of eq. (3); an obstacle's likewise become `l_o`, `c_beta`, `s_beta`
//!   (eq. 10 and 14, β pointing from the obstacle to the robot);
//! - the desired path's velocity and acceleration laws q̇_d(t), q̈_d(t)
//!   become `v_d_x`, `a_d_x`, … (eq. 21);
//! - a spring's state integrates its rate, so it equals a function of the
//!   positions only when it started consistent with them: a link's elongation
//!   is then l − l₀, an obstacle spring's state the distance l_o, the tracking
//!   spring's q_d − q. Where the start agrees this is substituted (and
//!   [`RobotLaw::states`] says so); where it does not, the state stays in the
//!   law as a controller state.
//!
//! What comes out, for an agent of the paper's scheme A, is eq. (3) with (4)
//! and (6) written out, term by term: nothing here writes a force by hand, and
//! `tests/paper_equations.rs` checks the printed laws against the paper.
//!
//! ```
//! use formation::laws::Laws;
//! use formation::scenario::Scenario;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
//! let scenario = Scenario::from_ron(&std::fs::read_to_string(path).unwrap())?;
//! let laws = Laws::of_scenario(&scenario)?;
//! let r1 = laws.robot("R1").unwrap();
//! // R1 follows R0 and is power-coupled with R2: two links, an obstacle, friction.
//! let sources: Vec<String> = r1.terms.iter().map(|t| t.source.to_string()).collect();
//! assert_eq!(sources, ["link to R0", "link to R2", "obstacle 0", "friction"]);
//! assert_eq!(laws.arena.to_text(r1.terms[3].ux), "-b_r * v_x");
//! # Ok::<(), formation::Error>(())
//! ```
//!
//! [`RobotLaw::inputs`] and [`RobotLaw::outputs`] are what a code emitter needs:
//! the sensed symbols in order, and [u_x, u_y], all in [`Laws::arena`];
//! [`controller`] lays them out as a C or Rust source file for the robot.

pub mod controller;
mod frame;
mod render;

use std::collections::HashMap;
use std::fmt;

use bondgraph::equations::Equations;
use bondgraph::model::{BondGraph, ElementKind, End};
use bondgraph::symbolic::{Arena, ExprId, SymbolKind};

use crate::error::{Error, Result};
use crate::formation::Formation;
use crate::scenario::Scenario;
use crate::topology::Scheme;
use crate::virtual_graph::{bond_graph, names};

use frame::Frame;

/// Where a part of a robot's force comes from.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Source {
    /// A virtual spring-damper to a partner (eq. 3–6, 9).
    Link {
        /// The robot at the other end.
        partner: String,
    },
    /// The leader's tracking law (eq. 21).
    Tracking,
    /// The spring-damper of an obstacle (eq. 14 with 15 or 22).
    Obstacle {
        /// Index of the obstacle in the formation.
        index: usize,
    },
    /// The robot's own friction (−b_r·q̇ in eq. 3 and 9, or the leader's damping).
    Friction,
    /// A potential field's force (eq. 19).
    Field {
        /// The field's name.
        name: String,
    },
    /// A force law written as expressions.
    Force {
        /// The law's name.
        name: String,
    },
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Link { partner } => write!(f, "link to {partner}"),
            Source::Tracking => f.write_str("tracking"),
            Source::Obstacle { index } => write!(f, "obstacle {index}"),
            Source::Friction => f.write_str("friction"),
            Source::Field { name } => write!(f, "field {name}"),
            Source::Force { name } => write!(f, "force {name}"),
        }
    }
}

/// One part of a robot's force, from one source.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// What it comes from.
    pub source: Source,
    /// The paper's equations it corresponds to (`"eq. 3-6"`), when it has one.
    pub equation: Option<&'static str>,
    /// Its x component.
    pub ux: ExprId,
    /// Its y component.
    pub uy: ExprId,
}

/// A quantity a robot senses, as a symbol of its law.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensed {
    /// The name the law's text uses (`v_x`, `l_R0`, `c_beta`).
    pub name: String,
    /// Its symbol in [`Laws::arena`].
    pub symbol: ExprId,
    /// What it is.
    pub meaning: String,
}

/// A parameter of the laws, with its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Name (`k_1`, `b_r`, `K_P`).
    pub name: String,
    /// Its symbol in [`Laws::arena`].
    pub symbol: ExprId,
    /// Value.
    pub value: f64,
}

/// A spring state of the bond graph that a robot's law depends on, and what it
/// stands for.
#[derive(Debug, Clone, PartialEq)]
pub struct SpringState {
    /// The state's name in the bond graph (`q_L_R1_R0_k`).
    pub state: String,
    /// The function of sensed quantities it equals when it starts consistent
    /// (`l_R0 - 2`).
    pub equals: ExprId,
    /// Its initial value.
    pub initial: f64,
    /// The value of `equals` at the start.
    pub start: f64,
    /// True when the two agree, so the law has `equals` in place of the state;
    /// false when the state stays in the law.
    pub substituted: bool,
}

/// One robot's control law.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotLaw {
    /// The robot.
    pub robot: String,
    /// Its level (0 for the leader).
    pub level: u32,
    /// Its interaction scheme (agents only).
    pub scheme: Option<Scheme>,
    /// The sensed quantities the law uses, in order: own, partners (in link
    /// order), obstacles, desired path, time, controller states.
    pub symbols: Vec<Sensed>,
    /// The parameters the law uses.
    pub parameters: Vec<Parameter>,
    /// The force along x: the derived ṗ_x.
    pub ux: ExprId,
    /// The force along y.
    pub uy: ExprId,
    /// Its parts, by source; they sum to (ux, uy).
    pub terms: Vec<Term>,
    /// The spring states it depends on.
    pub states: Vec<SpringState>,
}

impl RobotLaw {
    /// The law's inputs: the symbols of [`RobotLaw::symbols`], in order.
    pub fn inputs(&self) -> Vec<ExprId> {
        self.symbols.iter().map(|s| s.symbol).collect()
    }

    /// The law's outputs, [u_x, u_y].
    pub fn outputs(&self) -> [ExprId; 2] {
        [self.ux, self.uy]
    }

    /// The paper's equation for the whole force: (1) for the leader, (2) for an
    /// agent.
    pub fn equation(&self) -> &'static str {
        if self.level == 0 { "eq. 1" } else { "eq. 2" }
    }
}

/// The control laws of a formation's robots, in one arena.
#[derive(Debug, Clone)]
pub struct Laws {
    /// Where every expression of the laws lives.
    pub arena: Arena,
    /// The formation's name (a scenario's name, or `formation`).
    pub name: String,
    /// Every parameter of the bond graph, with its value.
    pub parameters: Vec<Parameter>,
    /// One law per robot, in topology order.
    pub robots: Vec<RobotLaw>,
}

impl Laws {
    /// The laws of a scenario's robots, its potential field (solved here)
    /// included.
    ///
    /// # Errors
    /// The scenario's and field's errors, and those of [`Laws::of`].
    pub fn of_scenario(scenario: &Scenario) -> Result<Laws> {
        let (formation, _) = scenario.formation_with_field()?;
        let mut laws = Laws::of(&formation)?;
        laws.name.clone_from(&scenario.name);
        Ok(laws)
    }

    /// Builds the formation's bond graph, derives it and reads every robot's law.
    ///
    /// # Errors
    /// The bond graph's and the derivation's errors, and those of
    /// [`Laws::from_equations`].
    pub fn of(formation: &Formation) -> Result<Laws> {
        let graph = bond_graph(formation)?;
        let equations = Equations::derive(&graph)?;
        Laws::from_equations(formation, &graph, equations)
    }

    /// Reads every robot's law from equations derived from `graph`, the bond
    /// graph of `formation` (their initial values decide which spring states are
    /// substituted).
    ///
    /// # Errors
    /// The formation's checks ([`Formation::validate`]), [`Error::NotExplicit`]
    /// when the equations have a mass matrix or implicit equations,
    /// [`Error::NoMomentum`] when a robot's mass has no state in them (they are
    /// not of this formation's graph), [`Error::UnattributedForce`] for a bond at a robot that no part
    /// of the formation made, [`Error::SymbolClash`] when a sensed name is also a
    /// parameter's or another quantity's.
    pub fn from_equations(
        formation: &Formation,
        graph: &BondGraph,
        equations: Equations,
    ) -> Result<Laws> {
        formation.validate()?;
        if !equations.is_explicit() {
            return Err(Error::NotExplicit);
        }
        let mut arena = equations.arena;
        let parameters: Vec<Parameter> = equations
            .parameters
            .iter()
            .map(|(p, v)| Parameter {
                name: p.name.clone(),
                symbol: p.symbol,
                value: *v,
            })
            .collect();
        let states: HashMap<&str, (ExprId, f64, usize)> = equations
            .states
            .iter()
            .enumerate()
            .map(|(i, s)| (s.name.as_str(), (s.symbol, s.initial, i)))
            .collect();
        let model = Model {
            formation,
            graph,
            states: &states,
            rhs: &equations.rhs,
            efforts: &equations.efforts,
            parameters: &parameters,
        };
        let robots = formation
            .topology
            .robots
            .iter()
            .map(|r| model.robot_law(&mut arena, &r.name, r.level))
            .collect::<Result<_>>()?;
        Ok(Laws {
            arena,
            name: "formation".into(),
            parameters,
            robots,
        })
    }

    /// The law of one robot.
    pub fn robot(&self, name: &str) -> Option<&RobotLaw> {
        self.robots.iter().find(|r| r.robot == name)
    }

    /// Keeps the law of one robot only.
    ///
    /// # Errors
    /// [`Error::UnknownRobot`] when no robot has that name.
    pub fn only(mut self, name: &str) -> Result<Laws> {
        if self.robot(name).is_none() {
            return Err(Error::UnknownRobot { name: name.into() });
        }
        self.robots.retain(|r| r.robot == name);
        Ok(self)
    }
}

/// What the laws are read from.
struct Model<'a> {
    formation: &'a Formation,
    graph: &'a BondGraph,
    states: &'a HashMap<&'a str, (ExprId, f64, usize)>,
    rhs: &'a [ExprId],
    efforts: &'a [ExprId],
    parameters: &'a [Parameter],
}

const AXES: [&str; 2] = ["x", "y"];

impl Model<'_> {
    fn robot_law(&self, arena: &mut Arena, robot: &str, level: u32) -> Result<RobotLaw> {
        let frame = Frame::new(arena, self.formation, self.states, robot)?;
        let (sources, order) = self.sources(robot);
        let mut roots = Vec::new();
        for a in AXES {
            let momentum = self
                .states
                .get(names::momentum_state(robot, a).as_str())
                .ok_or_else(|| Error::NoMomentum {
                    robot: robot.into(),
                })?;
            roots.push(self.rhs[momentum.2]);
        }
        let parts = self.parts(arena, robot, &sources)?;
        roots.extend(parts.iter().flat_map(|(_, u)| *u));
        let sensed = arena.substitute_all(&roots, &frame.map);
        let scheme = (level != 0).then(|| self.formation.topology.scheme(robot));
        let terms = parts
            .iter()
            .zip(sensed[2..].chunks(2))
            .map(|((source, _), u)| Term {
                source: order[*source].clone(),
                equation: equation(&order[*source], scheme, self.formation),
                ux: u[0],
                uy: u[1],
            })
            .collect();
        let (symbols, parameters) = frame.used(arena, &sensed, self.parameters)?;
        Ok(RobotLaw {
            robot: robot.into(),
            level,
            scheme,
            symbols,
            parameters,
            ux: sensed[0],
            uy: sensed[1],
            terms,
            states: frame.springs,
        })
    }

    /// The parts of `robot`'s force, one per source (an index into the
    /// order of [`Model::sources`]), in that order: the signed efforts of the
    /// bonds at its velocity junctions, whose sum the mass's ṗ is.
    fn parts(
        &self,
        arena: &mut Arena,
        robot: &str,
        sources: &HashMap<String, usize>,
    ) -> Result<Vec<(usize, [ExprId; 2])>> {
        let mut parts: Vec<(usize, [Vec<ExprId>; 2])> = Vec::new();
        for (k, a) in AXES.iter().enumerate() {
            let junction = self.graph.element_id(&names::junction(robot, a))?;
            for &(bond, end) in self.graph.bonds_at(junction) {
                let other = self.graph.element(self.graph.bond_end(bond, end.other()));
                let silent = matches!(
                    other.kind,
                    ElementKind::DisplacementSensor | ElementKind::FlowSensor
                );
                if silent || other.name == names::mass(robot, a) {
                    continue;
                }
                let &source = sources
                    .get(&other.name)
                    .ok_or_else(|| Error::UnattributedForce {
                        robot: robot.into(),
                        element: other.name.clone(),
                    })?;
                // A bond into the junction adds its effort to ṗ, one out of it
                // takes it away.
                let effort = self.efforts[bond.index()];
                let signed = match end {
                    End::To => effort,
                    End::From => arena.neg(effort),
                };
                match parts.iter_mut().find(|(s, _)| *s == source) {
                    Some((_, axes)) => axes[k].push(signed),
                    None => {
                        let mut axes = [Vec::new(), Vec::new()];
                        axes[k].push(signed);
                        parts.push((source, axes));
                    }
                }
            }
        }
        parts.sort_by_key(|(s, _)| *s);
        Ok(parts
            .into_iter()
            .map(|(s, [x, y])| (s, [arena.sum(&x), arena.sum(&y)]))
            .collect())
    }

    /// The source of every element that acts on `robot`, by name, as an
    /// index into the sources in the order terms are listed: links, tracking,
    /// obstacles, friction, fields, force laws.
    fn sources(&self, robot: &str) -> (HashMap<String, usize>, Vec<Source>) {
        let f = self.formation;
        let mut by_name = HashMap::new();
        let mut order: Vec<Source> = Vec::new();
        let mut add = |name: String, source: Source| {
            let i = order.iter().position(|s| *s == source).unwrap_or_else(|| {
                order.push(source);
                order.len() - 1
            });
            by_name.insert(name, i);
        };
        for l in &f.topology.links {
            let (side, partner): (fn(&str, &str) -> String, _) = if l.follower == robot {
                (names::follower_side, &l.partner)
            } else if l.partner == robot {
                (names::partner_side, &l.follower)
            } else {
                continue;
            };
            let prefix = names::link(&l.follower, &l.partner);
            for a in AXES {
                let partner = partner.clone();
                add(side(&prefix, a), Source::Link { partner });
            }
        }
        for a in AXES {
            add(names::tracking(a), Source::Tracking);
            add(names::feed_forward(a), Source::Tracking);
        }
        for i in 0..f.obstacles.len() {
            for a in AXES {
                let side = names::follower_side(&names::obstacle(i, robot), a);
                add(side, Source::Obstacle { index: i });
            }
        }
        for a in AXES {
            add(names::friction(robot, a), Source::Friction);
        }
        for field in &f.fields {
            for a in AXES {
                let name = field.name.clone();
                add(names::force(&name, robot, a), Source::Field { name });
            }
        }
        for law in &f.forces {
            for a in AXES {
                let name = law.name.clone();
                add(names::force(&name, robot, a), Source::Force { name });
            }
        }
        (by_name, order)
    }
}

/// The paper's equations a term corresponds to.
fn equation(source: &Source, scheme: Option<Scheme>, f: &Formation) -> Option<&'static str> {
    match source {
        Source::Link { .. } => Some(match scheme {
            Some(Scheme::A) => "eq. 3-6",
            Some(Scheme::B) => "eq. 4, 7-9",
            _ => "eq. 4-6",
        }),
        Source::Tracking => Some("eq. 21"),
        Source::Obstacle { index } => Some(if f.obstacles[*index].velocity() == [0.0, 0.0] {
            "eq. 14-15"
        } else {
            "eq. 14, 22"
        }),
        // The agents' friction is part of eq. (3) and (9); the leader's damping
        // is not the paper's.
        Source::Friction => match scheme {
            Some(Scheme::B) => Some("eq. 9"),
            Some(_) => Some("eq. 3"),
            None => None,
        },
        Source::Field { .. } => Some("eq. 19"),
        Source::Force { .. } => None,
    }
}

/// The symbol a sensed quantity gets.
fn sensed_symbol(arena: &mut Arena, name: &str) -> ExprId {
    arena.symbol(SymbolKind::Input, name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::{ForceLaw, Targets};
    use crate::topology::{Gains, line};

    /// `text` parsed in the laws' arena with the names of `law`'s symbols and
    /// parameters: the canonical form of what the law should be.
    fn expected(laws: &mut Laws, robot: usize, text: &str) -> ExprId {
        let law = &laws.robots[robot];
        let names: Vec<(String, ExprId)> = law
            .symbols
            .iter()
            .map(|s| (s.name.clone(), s.symbol))
            .chain(law.parameters.iter().map(|p| (p.name.clone(), p.symbol)))
            .collect();
        laws.arena
            .parse(text, &mut |a, n| match n {
                "t" => Some(a.time()),
                _ => names.iter().find(|(m, _)| m == n).map(|&(_, e)| e),
            })
            .unwrap()
    }

    #[test]
    fn a_force_law_and_a_line_of_unidirectional_links() {
        let gains = Gains {
            k: 5.0,
            b: 2.0,
            length: 1.5,
        };
        let f = Formation::new(line(3, [0.0, 0.0], 0.0, gains)).force(ForceLaw {
            name: "pull".into(),
            on: Targets::Agents,
            fx: "-b_r * (x - 1) + sin(t)".into(),
            fy: "-vy * y".into(),
        });
        let mut laws = Laws::of(&f).unwrap();
        let r2 = &laws.robots[2];
        let sources: Vec<String> = r2.terms.iter().map(|t| t.source.to_string()).collect();
        assert_eq!(sources, ["link to R1", "friction", "force pull"]);
        let (force, link) = (r2.terms[2].clone(), r2.terms[0].clone());
        assert_eq!(force.equation, None);
        let names: Vec<&str> = r2.symbols.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "q_x", "q_y", "v_x", "v_y", "l_R1", "c_R1", "s_R1", "v_x_R1", "v_y_R1", "t"
            ]
        );
        assert_eq!(r2.symbols[9].meaning, "time");
        // The law in the robot's own sensed position and velocity.
        assert_eq!(
            force.ux,
            expected(&mut laws, 2, "-b_r * (q_x - 1) + sin(t)")
        );
        assert_eq!(force.uy, expected(&mut laws, 2, "-v_y * q_y"));
        // Eq. (4) along the link, with the rate of eq. (6) multiplied out (the
        // arena does not factor sums); the partner is only watched.
        let rate = "c_R1 * v_x_R1 + s_R1 * v_y_R1 - c_R1 * v_x - s_R1 * v_y";
        let e = format!("k_1 * (l_R1 - 1.5) + b_1 * ({rate})");
        assert_eq!(link.ux, expected(&mut laws, 2, &format!("c_R1 * ({e})")));
        assert_eq!(link.uy, expected(&mut laws, 2, &format!("s_R1 * ({e})")));
        // The leader has no control: nothing acts on it but its partner's
        // reaction, which a unidirectional link does not give.
        assert!(laws.robots[0].terms.is_empty());
        assert_eq!(laws.arena.as_num(laws.robots[0].ux), Some(0.0));
    }

    #[test]
    fn a_path_of_several_segments_is_tracked_in_the_desired_point() {
        let gains = Gains {
            k: 5.0,
            b: 2.0,
            length: 1.5,
        };
        let path = crate::trajectory::Trajectory::Polyline {
            points: vec![[0.0, 0.0], [1.0, 2.0], [3.0, 3.0]],
            durations: vec![2.0, 3.0],
        };
        let f = Formation::new(line(2, [0.0, 0.0], 0.0, gains)).tracking(path, 10.0, 5.0);
        let mut laws = Laws::of(&f).unwrap();
        let term = laws.robots[0].terms[0].clone();
        assert_eq!(term.source, Source::Tracking);
        for (u, a) in [(term.ux, "x"), (term.uy, "y")] {
            let eq21 = format!("m * a_d_{a} + K_P * (q_d_{a} - q_{a}) + K_D * (v_d_{a} - v_{a})");
            assert_eq!(u, expected(&mut laws, 0, &eq21));
        }
        // The time laws of the path are gone: only the desired point is left.
        assert!(laws.robots[0].symbols.iter().all(|s| s.name != "t"));
    }

    #[test]
    fn one_robot_is_kept_by_name() {
        let gains = Gains {
            k: 5.0,
            b: 2.0,
            length: 1.5,
        };
        let laws = Laws::of(&Formation::new(line(2, [0.0, 0.0], 0.0, gains))).unwrap();
        assert_eq!(laws.clone().only("R1").unwrap().robots.len(), 1);
        assert_eq!(
            laws.only("R7").unwrap_err(),
            Error::UnknownRobot { name: "R7".into() }
        );
    }
}
