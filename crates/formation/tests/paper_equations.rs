//! The control laws that come out of the derived virtual bond graphs, against the
//! paper's equations written out here independently: eq. (3)–(6) for scheme A,
//! (9) for scheme B, the power coupling, (14) with (15) or (22), and (21), at
//! random states whose link states agree with the geometry.

use std::collections::HashMap;
use std::f64::consts::PI;

use bondgraph::equations::Equations;
use bondgraph::symbolic::ExprId;
use formation::formation::{Formation, LeaderControl};
use formation::obstacle::{Motion, Obstacle, Shape, SpringDamper};
use formation::topology::{Coupling, Gains, Robot, Topology, pyramid};
use formation::trajectory::Trajectory;
use formation::virtual_graph::bond_graph;

const M: f64 = 1.5;
const BR: f64 = 1.0;
const KP: f64 = 61.0;
const KD: f64 = 193.0;
const KO: f64 = 337.0;
const MU: f64 = 0.1;
const BO: f64 = 5.0;

struct Rng(u64);
impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn paper_formation(obstacle: Obstacle) -> Formation {
    let gains = |level: u32| match level {
        1 => Gains {
            k: 20.0,
            b: 9.0,
            length: 2.0,
        },
        _ => Gains {
            k: 200.0,
            b: 20.0,
            length: 2.0,
        },
    };
    Formation {
        topology: pyramid(3, [1.0, 1.0], 5.0 * PI / 4.0, 2.0, gains),
        mass: M,
        friction: BR,
        leader_damping: 0.0,
        leader: LeaderControl::Tracking {
            trajectory: Trajectory::MinimumJerk {
                from: [1.0, 1.0],
                to: [9.0, 9.0],
                durations: [16.0, 20.0],
            },
            kp: KP,
            kd: KD,
        },
        obstacles: vec![obstacle],
        avoidance: Some(SpringDamper {
            k: KO,
            mu: MU,
            b: BO,
        }),
        forces: vec![],
        fields: vec![],
    }
}

/// q_d, q̇_d, q̈_d of one axis: 1 + 8σ(t/T), the minimum-jerk law of the scenario files.
fn desired(t: f64, duration: f64) -> [f64; 3] {
    if t >= duration {
        return [9.0, 0.0, 0.0];
    }
    let s = t / duration;
    [
        1.0 + 8.0 * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5)),
        8.0 * (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / duration,
        8.0 * (60.0 * s - 180.0 * s * s + 120.0 * s.powi(3)) / (duration * duration),
    ]
}

/// A random state: positions, velocities and time, with every link state set
/// from the geometry it stands for.
struct Sample {
    q: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    t: f64,
}

fn sample(rng: &mut Rng, topo: &Topology, obstacle: &Obstacle) -> Sample {
    loop {
        let n = topo.robots.len();
        let q: Vec<[f64; 2]> = (0..n)
            .map(|_| [rng.uniform(-3.0, 10.0), rng.uniform(-3.0, 10.0)])
            .collect();
        let v: Vec<[f64; 2]> = (0..n)
            .map(|_| [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)])
            .collect();
        let t = rng.uniform(0.0, 30.0);
        let c = obstacle.center_at(t);
        let apart = (0..n).all(|i| {
            (0..i).all(|j| (q[i][0] - q[j][0]).hypot(q[i][1] - q[j][1]) > 0.3)
                && (q[i][0] - c[0]).hypot(q[i][1] - c[1]) > 0.3
        });
        if apart {
            return Sample { q, v, t };
        }
    }
}

fn values(eq: &Equations, topo: &Topology, f: &Formation, s: &Sample) -> HashMap<ExprId, f64> {
    let mut vals: HashMap<ExprId, f64> =
        eq.parameters.iter().map(|(p, v)| (p.symbol, *v)).collect();
    let mut set = |name: String, v: f64| {
        let st = eq.state(&name).unwrap_or_else(|| panic!("no state {name}"));
        vals.insert(st.symbol, v);
    };
    for (i, r) in topo.robots.iter().enumerate() {
        set(format!("q_{}_x", r.name), s.q[i][0]);
        set(format!("q_{}_y", r.name), s.q[i][1]);
        set(format!("p_{}_mx", r.name), M * s.v[i][0]);
        set(format!("p_{}_my", r.name), M * s.v[i][1]);
        let c = f.obstacles[0].center_at(s.t);
        set(
            format!("q_O0_{}_k", r.name),
            (s.q[i][0] - c[0]).hypot(s.q[i][1] - c[1]),
        );
    }
    for l in &topo.links {
        let (a, b) = (
            topo.index(&l.follower).unwrap(),
            topo.index(&l.partner).unwrap(),
        );
        let d = (s.q[b][0] - s.q[a][0]).hypot(s.q[b][1] - s.q[a][1]);
        set(format!("q_L_{}_{}_k", l.follower, l.partner), d - l.length);
    }
    let leader = topo.leader_index();
    set("q_track_x_k".into(), desired(s.t, 16.0)[0] - s.q[leader][0]);
    set("q_track_y_k".into(), desired(s.t, 20.0)[0] - s.q[leader][1]);
    vals
}

/// The paper's force on robot `i`: eq. (2) with (3)/(9) for agents, eq. (1)
/// with (21) for the leader, and (14) with (15)/(22) for both.
fn paper_force(topo: &Topology, obstacle: &Obstacle, s: &Sample, i: usize) -> [f64; 2] {
    let (q, v) = (s.q[i], s.v[i]);
    let mut u = [0.0, 0.0];
    let r = &topo.robots[i];
    if r.level == 0 {
        let (dx, dy) = (desired(s.t, 16.0), desired(s.t, 20.0));
        u[0] = M * dx[2] + KD * (dx[1] - v[0]) + KP * (dx[0] - q[0]);
        u[1] = M * dy[2] + KD * (dy[1] - v[1]) + KP * (dy[0] - q[1]);
    } else {
        // Partners: links it follows, and power-coupled links it is the partner of.
        for l in &topo.links {
            let other = if l.follower == r.name {
                &l.partner
            } else if l.coupling == Coupling::PowerCoupled && l.partner == r.name {
                &l.follower
            } else {
                continue;
            };
            let j = topo.index(other).unwrap();
            let li = (s.q[j][0] - q[0]).hypot(s.q[j][1] - q[1]); // eq. (5)
            let (ci, si) = ((s.q[j][0] - q[0]) / li, (s.q[j][1] - q[1]) / li);
            let rate = ci * (s.v[j][0] - v[0]) + si * (s.v[j][1] - v[1]); // eq. (6)
            let e = l.k * (li - l.length) + l.b * rate; // eq. (4)
            u[0] += e * ci;
            u[1] += e * si;
        }
        u[0] -= BR * v[0];
        u[1] -= BR * v[1];
    }
    let c = obstacle.center_at(s.t);
    let vo = obstacle.velocity();
    let lo = (q[0] - c[0]).hypot(q[1] - c[1]); // eq. (10)
    let (cb, sb) = ((q[0] - c[0]) / lo, (q[1] - c[1]) / lo);
    let rate = cb * (v[0] - vo[0]) + sb * (v[1] - vo[1]); // eq. (22); (15) when vo = 0
    let push = KO / lo.powi(3) - MU - BO * rate; // eq. (11), (14)
    u[0] += cb * push;
    u[1] += sb * push;
    u
}

fn check(obstacle: Obstacle, seed: u64) {
    let f = paper_formation(obstacle);
    let eq = Equations::derive(&bond_graph(&f).unwrap()).unwrap();
    assert!(eq.is_explicit());
    let topo = &f.topology;
    let time = eq.arena.lookup_time();
    let mut rng = Rng(seed);
    let mut worst = 0.0f64;
    for _ in 0..120 {
        let s = sample(&mut rng, topo, &f.obstacles[0]);
        let vals = values(&eq, topo, &f, &s);
        for (i, r) in topo.robots.iter().enumerate() {
            let expected = paper_force(topo, &f.obstacles[0], &s, i);
            for (k, axis) in ["x", "y"].iter().enumerate() {
                let state = eq
                    .states
                    .iter()
                    .position(|st| st.name == format!("p_{}_m{axis}", r.name))
                    .unwrap();
                let derived = eq
                    .arena
                    .eval(eq.rhs[state], &|e| {
                        if Some(e) == time {
                            Some(s.t)
                        } else {
                            vals.get(&e).copied()
                        }
                    })
                    .unwrap();
                let err = (derived - expected[k]).abs() / expected[k].abs().max(1.0);
                worst = worst.max(err);
                assert!(
                    err <= 1e-9,
                    "{} {axis}: derived {derived}, paper {}",
                    r.name,
                    expected[k]
                );
            }
        }
    }
    assert!(worst < 1e-9);
}

#[test]
fn strategy_one_static_obstacle_matches_the_paper() {
    check(
        Obstacle {
            center: [3.5, 3.5],
            shape: Shape::Square { side: 1.0 },
            motion: Motion::Static,
        },
        0x5eed,
    );
}

#[test]
fn strategy_one_moving_obstacle_matches_eq_22() {
    check(
        Obstacle {
            center: [9.0, 2.0],
            shape: Shape::Square { side: 1.0 },
            motion: Motion::Linear {
                velocity: [-0.45, 0.45],
            },
        },
        0xfeed,
    );
}

/// Two robots and one link, nothing else acting: the link's forces alone.
fn pair(coupling: Coupling) -> (Equations, Formation) {
    let robot = |name: &str, level, x| Robot {
        name: name.into(),
        level,
        position: [x, 0.0],
        velocity: [0.0, 0.0],
    };
    let topology = Topology {
        robots: vec![robot("A", 0, 0.0), robot("B", 1, 2.5)],
        links: vec![formation::topology::Link {
            follower: "B".into(),
            partner: "A".into(),
            coupling,
            k: 20.0,
            b: 9.0,
            length: 2.0,
        }],
    };
    let f = Formation {
        topology,
        mass: M,
        friction: 0.0,
        leader_damping: 0.0,
        leader: LeaderControl::Free,
        obstacles: vec![],
        avoidance: None,
        forces: vec![],
        fields: vec![],
    };
    (Equations::derive(&bond_graph(&f).unwrap()).unwrap(), f)
}

fn forces(eq: &Equations, q: [[f64; 2]; 2], v: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut vals: HashMap<ExprId, f64> =
        eq.parameters.iter().map(|(p, v)| (p.symbol, *v)).collect();
    for (i, r) in ["A", "B"].iter().enumerate() {
        for (k, a) in ["x", "y"].iter().enumerate() {
            vals.insert(eq.state(&format!("q_{r}_{a}")).unwrap().symbol, q[i][k]);
            vals.insert(
                eq.state(&format!("p_{r}_m{a}")).unwrap().symbol,
                M * v[i][k],
            );
        }
    }
    let l = (q[0][0] - q[1][0]).hypot(q[0][1] - q[1][1]);
    vals.insert(eq.state("q_L_B_A_k").unwrap().symbol, l - 2.0);
    let mut out = [[0.0; 2]; 2];
    for (i, r) in ["A", "B"].iter().enumerate() {
        for (k, a) in ["x", "y"].iter().enumerate() {
            let s = eq
                .states
                .iter()
                .position(|s| s.name == format!("p_{r}_m{a}"))
                .unwrap();
            out[i][k] = eq
                .arena
                .eval(eq.rhs[s], &|e| vals.get(&e).copied())
                .unwrap();
        }
    }
    out
}

/// Random positions (B to the right of A, so they never meet) and velocities.
fn pair_state(rng: &mut Rng) -> ([[f64; 2]; 2], [[f64; 2]; 2]) {
    let q = [
        [rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)],
        [rng.uniform(3.0, 5.0), rng.uniform(-2.0, 2.0)],
    ];
    let v = [
        [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
        [rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)],
    ];
    (q, v)
}

#[test]
fn power_coupled_links_push_both_robots_equally_and_oppositely() {
    let (eq, _) = pair(Coupling::PowerCoupled);
    let mut rng = Rng(7);
    for _ in 0..100 {
        let (q, v) = pair_state(&mut rng);
        let u = forces(&eq, q, v);
        for k in 0..2 {
            assert!(
                (u[0][k] + u[1][k]).abs() <= 1e-12 * u[0][k].abs().max(1.0),
                "{u:?}"
            );
        }
        assert!(u[1][0].abs() > 1e-6, "the link acts");
    }
}

#[test]
fn a_unidirectional_partner_feels_nothing() {
    let (eq, _) = pair(Coupling::Unidirectional);
    let mut rng = Rng(8);
    for _ in 0..100 {
        let (q, v) = pair_state(&mut rng);
        let u = forces(&eq, q, v);
        assert!(
            u[0][0].abs() + u[0][1].abs() < 1e-300,
            "the partner A feels no reaction: {u:?}"
        );
        // The follower feels eq. (4) along the unit vector to A.
        let l = (q[0][0] - q[1][0]).hypot(q[0][1] - q[1][1]);
        let (c, s) = ((q[0][0] - q[1][0]) / l, (q[0][1] - q[1][1]) / l);
        let e = 20.0 * (l - 2.0) + 9.0 * (c * (v[0][0] - v[1][0]) + s * (v[0][1] - v[1][1]));
        assert!((u[1][0] - e * c).abs() < 1e-9 && (u[1][1] - e * s).abs() < 1e-9);
    }
}
