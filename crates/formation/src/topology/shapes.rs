//! Shape builders: the paper's pyramid, lines, V and diamond formations, with the
//! robots placed in their desired shape and the links' gains given per level.

use serde::{Deserialize, Serialize};

use super::{Coupling, Link, Robot, Topology};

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
    use crate::topology::Scheme;
    use crate::topology::tests::g;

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
