//! Formation topologies: robots with levels, and the virtual links between them.
//!
//! A link is written *follower ← partner*: the follower receives the partner's
//! position and velocity and feels a virtual spring-damper towards it. With
//! [`Coupling::Unidirectional`] the partner feels nothing (the paper's
//! predecessor-following between levels); with [`Coupling::PowerCoupled`] one
//! force acts on both, equal and opposite (robots of the same level).
//!
//! [`pyramid`], [`line()`], [`vee`] and [`diamond`] build whole topologies in their
//! desired shape.

use serde::{Deserialize, Serialize};

use crate::check::{finite_point, non_negative, positive};
use crate::error::{Error, Result};

mod shapes;

pub use shapes::{Gains, diamond, line, pyramid, vee};

/// One robot: a point mass in the plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Robot {
    /// Unique name (an identifier: it names states and signals).
    pub name: String,
    /// Hierarchy level, 0 for the leader.
    pub level: u32,
    /// Initial position.
    pub position: [f64; 2],
    /// Initial velocity.
    #[serde(default)]
    pub velocity: [f64; 2],
}

/// How a link acts on its two robots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Coupling {
    /// The follower feels the link, the partner does not.
    Unidirectional,
    /// One force, applied to both robots in opposite directions.
    PowerCoupled,
}

/// A virtual spring (stiffness `k`, natural length `length`) and damper (`b`)
/// between two robots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Link {
    /// The robot that feels the link.
    pub follower: String,
    /// The robot whose position and velocity the follower receives.
    pub partner: String,
    /// Unidirectional or power-coupled.
    pub coupling: Coupling,
    /// Spring stiffness (N/m).
    pub k: f64,
    /// Damping (N·s/m).
    pub b: f64,
    /// Natural length (m).
    pub length: f64,
}

/// The paper's interaction schemes, read off the links of an agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Scheme {
    /// Two partners: one on the level above, one on the same level (periphery).
    A,
    /// Four partners: two on the level above, two on the same level (interior).
    B,
    /// Any other number of partners.
    Other {
        /// Partners on the level above (unidirectional links it follows).
        above: usize,
        /// Same-level partners (power-coupled links).
        same: usize,
    },
}

/// Robots and links. The leader is the one robot at level 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Topology {
    /// The robots, in order.
    pub robots: Vec<Robot>,
    /// The links.
    pub links: Vec<Link>,
}

impl Topology {
    /// Checks names, links, values and the structure.
    ///
    /// # Errors
    /// [`Error::NoLeader`] or [`Error::TwoLeaders`] unless exactly one robot is
    /// at level 0, [`Error::DuplicateRobot`], [`Error::UnknownRobot`], [`Error::SelfLink`],
    /// [`Error::BadValue`] for a non-positive stiffness or length or a negative
    /// damping, [`Error::NoPartner`] for a robot that is not the leader and
    /// follows nobody, [`Error::UnidirectionalCycle`].
    pub fn validate(&self) -> Result<()> {
        let mut seen = std::collections::HashSet::new();
        for r in &self.robots {
            finite_point("start of a robot", "position", r.position)?;
            finite_point("start velocity of a robot", "velocity", r.velocity)?;
            if !seen.insert(r.name.as_str()) {
                return Err(Error::DuplicateRobot {
                    name: r.name.clone(),
                });
            }
        }
        let mut leaders = self.robots.iter().filter(|r| r.level == 0);
        let leader = leaders.next().ok_or(Error::NoLeader)?;
        if let Some(second) = leaders.next() {
            return Err(Error::TwoLeaders {
                first: leader.name.clone(),
                second: second.name.clone(),
            });
        }
        self.link_indices()?;
        for l in &self.links {
            if l.follower == l.partner {
                return Err(Error::SelfLink {
                    name: l.follower.clone(),
                });
            }
            let name = format!("{} <- {}", l.follower, l.partner);
            positive(&format!("k of {name}"), "k", l.k)?;
            positive(&format!("length of {name}"), "length", l.length)?;
            non_negative(&format!("b of {name}"), "b", l.b)?;
        }
        let mut linked = vec![false; self.robots.len()];
        for (l, (f, p)) in self.links.iter().zip(self.link_indices()?) {
            linked[f] = true;
            if l.coupling == Coupling::PowerCoupled {
                linked[p] = true;
            }
        }
        for (r, linked) in self.robots.iter().zip(linked) {
            if r.level != 0 && !linked {
                return Err(Error::NoPartner {
                    name: r.name.clone(),
                });
            }
        }
        self.check_acyclic()
    }

    /// The (follower, partner) robot indices of every link, in link order, found
    /// through one name map (so large formations do not search per link).
    ///
    /// # Errors
    /// [`Error::UnknownRobot`] for a link naming no robot.
    pub fn link_indices(&self) -> Result<Vec<(usize, usize)>> {
        let by_name: std::collections::HashMap<&str, usize> = self
            .robots
            .iter()
            .enumerate()
            .map(|(i, r)| (r.name.as_str(), i))
            .collect();
        let find = |name: &str| {
            by_name
                .get(name)
                .copied()
                .ok_or_else(|| Error::UnknownRobot {
                    name: name.to_string(),
                })
        };
        self.links
            .iter()
            .map(|l| Ok((find(&l.follower)?, find(&l.partner)?)))
            .collect()
    }

    /// Index of a robot by name.
    pub fn index(&self, name: &str) -> Result<usize> {
        self.robots
            .iter()
            .position(|r| r.name == name)
            .ok_or_else(|| Error::UnknownRobot {
                name: name.to_string(),
            })
    }

    /// The leader's index (the first robot at level 0).
    pub fn leader_index(&self) -> usize {
        self.robots
            .iter()
            .position(|r| r.level == 0)
            .expect("a validated topology has a leader")
    }

    /// The interaction scheme of a robot, from the links it takes part in.
    pub fn scheme(&self, robot: &str) -> Scheme {
        let above = self
            .links
            .iter()
            .filter(|l| l.coupling == Coupling::Unidirectional && l.follower == robot)
            .count();
        let same = self
            .links
            .iter()
            .filter(|l| {
                l.coupling == Coupling::PowerCoupled && (l.follower == robot || l.partner == robot)
            })
            .count();
        match (above, same) {
            (1, 1) => Scheme::A,
            (2, 2) => Scheme::B,
            _ => Scheme::Other { above, same },
        }
    }

    /// Unidirectional links may not go round: a follower cannot, through a chain
    /// of partners, be its own partner.
    fn check_acyclic(&self) -> Result<()> {
        let n = self.robots.len();
        let mut partners: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (l, (f, p)) in self.links.iter().zip(self.link_indices()?) {
            if l.coupling == Coupling::Unidirectional {
                partners[f].push(p);
            }
        }
        // Iterative depth-first search with colours: 0 new, 1 on the path, 2 done.
        let mut colour = vec![0u8; n];
        for start in 0..n {
            if colour[start] != 0 {
                continue;
            }
            let mut stack = vec![(start, 0usize)];
            colour[start] = 1;
            while let Some(&mut (node, ref mut next)) = stack.last_mut() {
                if let Some(&p) = partners[node].get(*next) {
                    *next += 1;
                    match colour[p] {
                        0 => {
                            colour[p] = 1;
                            stack.push((p, 0));
                        }
                        1 => {
                            let from = stack
                                .iter()
                                .position(|&(s, _)| s == p)
                                .expect("on the path");
                            let robots = stack[from..]
                                .iter()
                                .map(|&(s, _)| self.robots[s].name.clone())
                                .chain([self.robots[p].name.clone()])
                                .collect();
                            return Err(Error::UnidirectionalCycle { robots });
                        }
                        _ => {}
                    }
                } else {
                    colour[node] = 2;
                    stack.pop();
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Gains of every link in the tests' topologies (here and in `shapes`).
    pub(super) fn g() -> Gains {
        Gains {
            k: 1.0,
            b: 1.0,
            length: 2.0,
        }
    }

    #[test]
    fn bad_topologies_are_named() {
        let mut t = pyramid(2, [0.0, 0.0], 0.0, 2.0, |_| g());
        t.links[0].partner = "R9".into();
        assert!(matches!(t.validate(), Err(Error::UnknownRobot { name }) if name == "R9"));
        let mut t = pyramid(2, [0.0, 0.0], 0.0, 2.0, |_| g());
        t.links[0].partner = "R1".into();
        assert!(matches!(t.validate(), Err(Error::SelfLink { .. })));
        let mut t = pyramid(2, [0.0, 0.0], 0.0, 2.0, |_| g());
        t.links.retain(|l| l.follower != "R2" && l.partner != "R2");
        assert!(matches!(t.validate(), Err(Error::NoPartner { name }) if name == "R2"));
        let mut t = line(3, [0.0, 0.0], 0.0, g());
        t.links.push(Link {
            follower: "R1".into(),
            partner: "R2".into(),
            coupling: Coupling::Unidirectional,
            k: 1.0,
            b: 1.0,
            length: 1.0,
        });
        assert!(
            matches!(t.validate(), Err(Error::UnidirectionalCycle { robots }) if robots.len() == 3)
        );
        let mut t = line(2, [0.0, 0.0], 0.0, g());
        t.links[0].k = -1.0;
        assert!(matches!(t.validate(), Err(Error::BadValue { .. })));
        let mut t = line(2, [0.0, 0.0], 0.0, g());
        t.robots[1].name = "R0".into();
        assert!(matches!(t.validate(), Err(Error::DuplicateRobot { .. })));
        let mut t = line(3, [0.0, 0.0], 0.0, g());
        t.robots[2].level = 0;
        assert!(
            matches!(t.validate(), Err(Error::TwoLeaders { first, second }) if first == "R0" && second == "R2")
        );
        let mut t = line(2, [0.0, 0.0], 0.0, g());
        t.robots[0].level = 1;
        assert!(matches!(t.validate(), Err(Error::NoLeader)));
    }
}
