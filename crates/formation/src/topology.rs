//! Formation topologies: robots with levels, and the virtual links between them.
//!
//! A link is written *follower ← partner*: the follower receives the partner's
//! position and velocity and feels a virtual spring-damper towards it. With
//! [`Coupling::Unidirectional`] the partner feels nothing (the paper's
//! predecessor-following between levels); with [`Coupling::PowerCoupled`] one
//! force acts on both, equal and opposite (robots of the same level).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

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

/// `value`, the scenario field `field` of `what`, must be positive.
pub(crate) fn positive(what: &str, field: &'static str, value: f64) -> Result<()> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(Error::BadValue {
            what: what.to_string(),
            field,
            expected: "positive",
            value,
        })
    }
}

/// `value`, the scenario field `field` of `what`, must be zero or positive.
pub(crate) fn non_negative(what: &str, field: &'static str, value: f64) -> Result<()> {
    if value >= 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(Error::BadValue {
            what: what.to_string(),
            field,
            expected: "zero or positive",
            value,
        })
    }
}

/// Link gains for one level (links whose follower, or both robots, are at it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// Stiffness.
    pub k: f64,
    /// Damping.
    pub b: f64,
    /// Natural length.
    pub length: f64,
}

/// The paper's pyramid: level j has j + 1 robots; robot i of level j follows
/// robots i − 1 and i of level j − 1 (those that exist) and is power-coupled to
/// its neighbours on its own level. Robots are named `R0`, `R1`, … level by level.
///
/// Positions: a mesh of equilateral triangles of side `side` (the desired shape
/// when `side` is the links' natural length), the leader at `apex`, the pyramid
/// opening around the direction `axis` (radians) with its rows perpendicular to it.
///
/// `gains(j)` gives the gains of level-j links (j ≥ 1).
pub fn pyramid(
    levels: u32,
    apex: [f64; 2],
    axis: f64,
    side: f64,
    gains: impl Fn(u32) -> Gains,
) -> Topology {
    let mut robots = Vec::new();
    let mut links = Vec::new();
    let name = |j: u32, i: u32| {
        let (j, i) = (u64::from(j), u64::from(i));
        format!("R{}", j * (j + 1) / 2 + i)
    };
    for j in 0..levels {
        let g = gains(j.max(1));
        // Row j sits j·h along the axis, h the height of an equilateral triangle.
        let h = side * 3f64.sqrt() / 2.0;
        let (ax, ay) = (axis.cos(), axis.sin());
        let (px, py) = (-ay, ax);
        for i in 0..=j {
            let across = (i as f64 - j as f64 / 2.0) * side;
            let along = j as f64 * h;
            robots.push(Robot {
                name: name(j, i),
                level: j,
                position: [
                    apex[0] + along * ax + across * px,
                    apex[1] + along * ay + across * py,
                ],
                velocity: [0.0, 0.0],
            });
            if j == 0 {
                continue;
            }
            let mut follow = |partner: String, coupling| {
                links.push(Link {
                    follower: name(j, i),
                    partner,
                    coupling,
                    k: g.k,
                    b: g.b,
                    length: g.length,
                })
            };
            if i >= 1 {
                follow(name(j - 1, i - 1), Coupling::Unidirectional);
            }
            if i < j {
                follow(name(j - 1, i), Coupling::Unidirectional);
            }
            if i >= 1 {
                follow(name(j, i - 1), Coupling::PowerCoupled);
            }
        }
    }
    Topology { robots, links }
}

/// A line: each robot follows the one before it.
pub fn line(count: usize, start: [f64; 2], axis: f64, gains: Gains) -> Topology {
    let robots: Vec<Robot> = (0..count)
        .map(|i| Robot {
            name: format!("R{i}"),
            level: i as u32,
            position: [
                start[0] + i as f64 * gains.length * axis.cos(),
                start[1] + i as f64 * gains.length * axis.sin(),
            ],
            velocity: [0.0, 0.0],
        })
        .collect();
    let links = (1..count)
        .map(|i| Link {
            follower: format!("R{i}"),
            partner: format!("R{}", i - 1),
            coupling: Coupling::Unidirectional,
            k: gains.k,
            b: gains.b,
            length: gains.length,
        })
        .collect();
    Topology { robots, links }
}

/// A V: two lines trailing from the leader at ± `half_angle` about `axis`.
pub fn vee(per_arm: usize, apex: [f64; 2], axis: f64, half_angle: f64, gains: Gains) -> Topology {
    let mut robots = vec![Robot {
        name: "R0".into(),
        level: 0,
        position: apex,
        velocity: [0.0, 0.0],
    }];
    let mut links = Vec::new();
    for (arm, angle) in [axis - half_angle, axis + half_angle]
        .into_iter()
        .enumerate()
    {
        for i in 1..=per_arm {
            let name = format!("R{}", arm * per_arm + i);
            let partner = if i == 1 {
                "R0".to_string()
            } else {
                format!("R{}", arm * per_arm + i - 1)
            };
            let d = i as f64 * gains.length;
            robots.push(Robot {
                name: name.clone(),
                level: i as u32,
                position: [apex[0] + d * angle.cos(), apex[1] + d * angle.sin()],
                velocity: [0.0, 0.0],
            });
            links.push(Link {
                follower: name,
                partner,
                coupling: Coupling::Unidirectional,
                k: gains.k,
                b: gains.b,
                length: gains.length,
            });
        }
    }
    Topology { robots, links }
}

/// A diamond: a leader, two wing robots following it and coupled to each other,
/// and a tail robot following both wings.
pub fn diamond(apex: [f64; 2], axis: f64, gains: Gains) -> Topology {
    let mut t = pyramid(2, apex, axis, gains.length, |_| gains);
    let h = gains.length * 3f64.sqrt();
    t.robots.push(Robot {
        name: "R3".into(),
        level: 2,
        position: [apex[0] + h * axis.cos(), apex[1] + h * axis.sin()],
        velocity: [0.0, 0.0],
    });
    for wing in ["R1", "R2"] {
        t.links.push(Link {
            follower: "R3".into(),
            partner: wing.into(),
            coupling: Coupling::Unidirectional,
            k: gains.k,
            b: gains.b,
            length: gains.length,
        });
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g() -> Gains {
        Gains {
            k: 1.0,
            b: 1.0,
            length: 2.0,
        }
    }

    #[test]
    fn the_paper_pyramid() {
        let t = pyramid(3, [0.0, 0.0], 0.0, 2.0, |_| g());
        t.validate().unwrap();
        let names: Vec<&str> = t.robots.iter().map(|r| r.name.as_str()).collect();
        assert_eq!(names, ["R0", "R1", "R2", "R3", "R4", "R5"]);
        let links: Vec<(String, String, Coupling)> = t
            .links
            .iter()
            .map(|l| (l.follower.clone(), l.partner.clone(), l.coupling))
            .collect();
        use Coupling::*;
        let expected = [
            ("R1", "R0", Unidirectional),
            ("R2", "R0", Unidirectional),
            ("R2", "R1", PowerCoupled),
            ("R3", "R1", Unidirectional),
            ("R4", "R1", Unidirectional),
            ("R4", "R2", Unidirectional),
            ("R4", "R3", PowerCoupled),
            ("R5", "R2", Unidirectional),
            ("R5", "R4", PowerCoupled),
        ];
        assert_eq!(links.len(), expected.len());
        for (got, want) in links.iter().zip(expected) {
            assert_eq!((got.0.as_str(), got.1.as_str(), got.2), want);
        }
        for (r, scheme) in [
            ("R1", Scheme::A),
            ("R2", Scheme::A),
            ("R3", Scheme::A),
            ("R4", Scheme::B),
            ("R5", Scheme::A),
        ] {
            assert_eq!(t.scheme(r), scheme, "{r}");
        }
        // In its desired shape every link is at its natural length.
        for l in &t.links {
            let (a, b) = (
                &t.robots[t.index(&l.follower).unwrap()],
                &t.robots[t.index(&l.partner).unwrap()],
            );
            let d = ((a.position[0] - b.position[0]).powi(2)
                + (a.position[1] - b.position[1]).powi(2))
            .sqrt();
            assert!(
                (d - 2.0).abs() < 1e-12,
                "{} <- {}: {d}",
                l.follower,
                l.partner
            );
        }
    }

    #[test]
    fn bigger_pyramids_have_interior_scheme_b() {
        let t = pyramid(10, [0.0, 0.0], 1.0, 2.0, |_| g());
        t.validate().unwrap();
        assert_eq!(t.robots.len(), 55);
        // Robot i of level j has two partners above and two beside it exactly when
        // it is not at either end of its row: j − 1 robots per level from 2 on.
        let b_count = t
            .robots
            .iter()
            .filter(|r| t.scheme(&r.name) == Scheme::B)
            .count();
        assert_eq!(b_count, (2..10).map(|j| j - 1).sum::<usize>());
        let a_count = t
            .robots
            .iter()
            .filter(|r| t.scheme(&r.name) == Scheme::A)
            .count();
        assert_eq!(a_count, 2 * 9, "the two edges of levels 1 to 9");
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

    #[test]
    fn other_shapes_are_valid() {
        line(4, [0.0, 0.0], 0.0, g()).validate().unwrap();
        let v = vee(3, [0.0, 0.0], std::f64::consts::PI, 0.5, g());
        v.validate().unwrap();
        assert_eq!(v.robots.len(), 7);
        let d = diamond([0.0, 0.0], 0.0, g());
        d.validate().unwrap();
        assert_eq!(d.scheme("R3"), Scheme::Other { above: 2, same: 0 });
    }
}
