//! The control laws that come out of the derived virtual bond graphs, against the
//! paper's equations written out here independently: eq. (3)–(6) for scheme A,
//! (9) for scheme B, the power coupling, (14) with (15) or (22), and (21), at
//! random states whose link states agree with the geometry. The laws that
//! `formation::laws` prints are read back with the symbolic parser and held to
//! the same equations.

use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::Arc;

use bondgraph::equations::Equations;
use bondgraph::symbolic::{Arena, ExprId, SymbolKind};
use formation::formation::{Formation, LeaderControl};
use formation::laws::Laws;
use formation::obstacle::{Motion, Obstacle, Shape, SpringDamper};
use formation::scenario::Scenario;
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

/// Where random positions are drawn: around the paper's workspace, or inside
/// it where a potential field is defined.
const EVERYWHERE: [f64; 2] = [-3.0, 10.0];
const IN_THE_FIELD: [f64; 2] = [0.2, 9.8];

/// A random state: positions, velocities and time, with every link state set
/// from the geometry it stands for.
struct Sample {
    q: Vec<[f64; 2]>,
    v: Vec<[f64; 2]>,
    t: f64,
}

fn sample(rng: &mut Rng, topo: &Topology, obstacle: &Obstacle, [lo, hi]: [f64; 2]) -> Sample {
    loop {
        let n = topo.robots.len();
        let q: Vec<[f64; 2]> = (0..n)
            .map(|_| [rng.uniform(lo, hi), rng.uniform(lo, hi)])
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
    let own = if topo.robots[i].level == 0 {
        tracking(s, i)
    } else {
        formation_control(topo, s, i)
    };
    let avoid = spring_obstacle(obstacle, s, i);
    [own[0] + avoid[0], own[1] + avoid[1]]
}

/// Eq. (21): F_T = m·q̈_d + K_D(q̇_d − q̇) + K_P(q_d − q).
fn tracking(s: &Sample, i: usize) -> [f64; 2] {
    let (q, v) = (s.q[i], s.v[i]);
    let (dx, dy) = (desired(s.t, 16.0), desired(s.t, 20.0));
    [
        M * dx[2] + KD * (dx[1] - v[0]) + KP * (dx[0] - q[0]),
        M * dy[2] + KD * (dy[1] - v[1]) + KP * (dy[0] - q[1]),
    ]
}

/// F_C of eq. (3) and (9), with (4)–(8) and the friction b_r.
fn formation_control(topo: &Topology, s: &Sample, i: usize) -> [f64; 2] {
    let (q, v) = (s.q[i], s.v[i]);
    let r = &topo.robots[i];
    let mut u = [0.0, 0.0];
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
    [u[0] - BR * v[0], u[1] - BR * v[1]]
}

/// F_o of eq. (14) with (10), (11) and the rate of (15), or (22) for a moving
/// obstacle.
fn spring_obstacle(obstacle: &Obstacle, s: &Sample, i: usize) -> [f64; 2] {
    let (q, v) = (s.q[i], s.v[i]);
    let c = obstacle.center_at(s.t);
    let vo = obstacle.velocity();
    let lo = (q[0] - c[0]).hypot(q[1] - c[1]); // eq. (10)
    let (cb, sb) = ((q[0] - c[0]) / lo, (q[1] - c[1]) / lo);
    let rate = cb * (v[0] - vo[0]) + sb * (v[1] - vo[1]); // eq. (22); (15) when vo = 0
    let push = KO / lo.powi(3) - MU - BO * rate; // eq. (11), (14)
    [cb * push, sb * push]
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
        let s = sample(&mut rng, topo, &f.obstacles[0], EVERYWHERE);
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

/// The value of a sensed quantity of robot `i`, by its documented name,
/// computed here from the positions and velocities (eq. 5, 3, 10, 14).
fn sensed(topo: &Topology, obstacle: &Obstacle, s: &Sample, i: usize, name: &str) -> f64 {
    let (q, v) = (s.q[i], s.v[i]);
    let axis = |a: &str| usize::from(a == "y");
    let partner = |p: &str| {
        topo.index(p)
            .unwrap_or_else(|_| panic!("no robot in `{name}`"))
    };
    let length = |j: usize| (s.q[j][0] - q[0]).hypot(s.q[j][1] - q[1]);
    let c = obstacle.center_at(s.t);
    let lo = (q[0] - c[0]).hypot(q[1] - c[1]);
    let (dx, dy) = (desired(s.t, 16.0), desired(s.t, 20.0));
    let parts: Vec<&str> = name.splitn(3, '_').collect();
    match parts.as_slice() {
        ["t"] => s.t,
        ["q", a] => q[axis(a)],
        ["v", a] => v[axis(a)],
        ["q", "d", a] => [dx, dy][axis(a)][0],
        ["v", "d", a] => [dx, dy][axis(a)][1],
        ["a", "d", a] => [dx, dy][axis(a)][2],
        ["q", a, p] => s.q[partner(p)][axis(a)],
        ["v", a, p] => s.v[partner(p)][axis(a)],
        ["l", "o"] => lo,
        ["c", "beta"] => (q[0] - c[0]) / lo,
        ["s", "beta"] => (q[1] - c[1]) / lo,
        ["l", p] => length(partner(p)),
        ["c", p] => (s.q[partner(p)][0] - q[0]) / length(partner(p)),
        ["s", p] => (s.q[partner(p)][1] - q[1]) / length(partner(p)),
        _ => panic!("a sensed quantity the docs do not name: `{name}`"),
    }
}

/// Per robot, its name and the texts of u_x and u_y.
type PrintedLaws = Vec<(String, [String; 2])>;

/// From the text of `Laws::to_text`: the parameters, and the robots' laws.
fn printed(text: &str) -> (HashMap<String, f64>, PrintedLaws) {
    let mut lines = text.lines();
    let params = lines
        .find_map(|l| l.strip_prefix("parameters: "))
        .expect("a parameter line");
    let params = params
        .split(", ")
        .map(|p| {
            let (n, v) = p.split_once(" = ").unwrap();
            (n.to_string(), v.parse().unwrap())
        })
        .collect();
    let mut robots = Vec::new();
    let mut lines = lines.peekable();
    while let Some(line) = lines.next() {
        if line.is_empty() {
            let header = lines.next().unwrap();
            let robot = header.split(' ').next().unwrap().to_string();
            let ux = lines.next().unwrap().strip_prefix("  ux = ").unwrap();
            let uy = lines.next().unwrap().strip_prefix("  uy = ").unwrap();
            robots.push((robot, [ux.to_string(), uy.to_string()]));
        }
    }
    (params, robots)
}

/// Prints a scenario's laws, reads every robot's back and holds them to
/// `expected` at 100 random states, to 1e-12. A field's force functions are
/// registered with the parser under the names the laws call them by.
fn printed_laws_match(
    file: &str,
    seed: u64,
    expected: impl Fn(&Formation, &Sample, usize) -> [f64; 2],
) {
    let path = format!(
        "{}/../../scenarios/paper/{file}",
        env!("CARGO_MANIFEST_DIR")
    );
    let scenario = Scenario::from_ron(&std::fs::read_to_string(path).unwrap()).unwrap();
    let (f, _) = scenario.formation_with_field().unwrap();
    let (topo, obstacle) = (&f.topology, &f.obstacles[0]);
    let (params, robots) = printed(&Laws::of_scenario(&scenario).unwrap().to_text());
    let names: Vec<&str> = robots.iter().map(|(r, _)| r.as_str()).collect();
    assert_eq!(names, ["R0", "R1", "R2", "R3", "R4", "R5"]);
    let mut arena = Arena::new();
    for field in &f.fields {
        for k in 0..2 {
            let force = field.force.clone();
            let name = format!("{}_f{}", field.name, ["x", "y"][k]);
            let eval = Arc::new(move |p: &[f64]| force([p[0], p[1]])[k]);
            arena.register_external(&name, 2, eval).unwrap();
        }
    }
    let mut symbols: HashMap<ExprId, String> = HashMap::new();
    let laws: Vec<[ExprId; 2]> = robots
        .iter()
        .map(|(_, texts)| {
            texts.clone().map(|text| {
                arena
                    .parse(&text, &mut |a, n| {
                        let e = a.symbol(SymbolKind::Input, n);
                        symbols.insert(e, n.to_string());
                        Some(e)
                    })
                    .unwrap()
            })
        })
        .collect();
    let range = if f.fields.is_empty() {
        EVERYWHERE
    } else {
        IN_THE_FIELD
    };
    let mut rng = Rng(seed);
    for _ in 0..100 {
        let s = sample(&mut rng, topo, obstacle, range);
        for (i, law) in laws.iter().enumerate() {
            let expected = expected(&f, &s, i);
            let value = |e: ExprId| {
                let name = &symbols[&e];
                Some(
                    params
                        .get(name)
                        .copied()
                        .unwrap_or_else(|| sensed(topo, obstacle, &s, i, name)),
                )
            };
            for k in 0..2 {
                let got = arena.eval(law[k], &value).unwrap();
                let err = (got - expected[k]).abs() / expected[k].abs().max(1.0);
                assert!(
                    err <= 1e-12,
                    "{} u[{k}]: printed law {got}, paper {}",
                    names[i],
                    expected[k]
                );
            }
        }
    }
}

/// Strategy 1: eq. (1) and (2) with the spring-damper obstacle.
fn strategy_one(f: &Formation, s: &Sample, i: usize) -> [f64; 2] {
    paper_force(&f.topology, &f.obstacles[0], s, i)
}

/// Strategies 2 and 3: the field's force F_o (eq. 19, in the scenario's
/// saturated or energy form) on every robot, with eq. (21) or the leader's
/// damping b_L for the leader, F_C for the agents.
fn with_field(f: &Formation, s: &Sample, i: usize) -> [f64; 2] {
    let own = match (&f.leader, f.topology.robots[i].level) {
        (LeaderControl::Tracking { .. }, 0) => tracking(s, i),
        (LeaderControl::Free, 0) => [-f.leader_damping * s.v[i][0], -f.leader_damping * s.v[i][1]],
        _ => formation_control(&f.topology, s, i),
    };
    let field = (f.fields[0].force)(s.q[i]);
    [own[0] + field[0], own[1] + field[1]]
}

#[test]
fn the_printed_s1_laws_of_all_six_robots_are_the_paper_equations() {
    printed_laws_match("s1.ron", 0xa11, strategy_one);
}

#[test]
fn the_printed_laws_with_a_moving_obstacle_follow_eq_22() {
    printed_laws_match("s1-moving.ron", 0xb22, strategy_one);
}

#[test]
fn the_printed_laws_of_strategy_two_are_the_field_and_the_formation() {
    printed_laws_match("s2.ron", 0xc33, with_field);
}

#[test]
fn the_printed_laws_of_strategy_three_add_the_field_to_eq_21() {
    printed_laws_match("s3.ron", 0xd44, with_field);
}

/// A robot's law evaluated in its own arena, the sensed quantities computed
/// from `s`, the names in `extra` given their values.
fn evaluate(
    laws: &Laws,
    robot: usize,
    f: &Formation,
    s: &Sample,
    extra: &[(&str, f64)],
) -> [f64; 2] {
    let law = &laws.robots[robot];
    let value = |e: ExprId| {
        if let Some(p) = law.parameters.iter().find(|p| p.symbol == e) {
            return Some(p.value);
        }
        let name = &law.symbols.iter().find(|x| x.symbol == e)?.name;
        Some(match extra.iter().find(|(n, _)| n == name) {
            Some(&(_, v)) => v,
            None => sensed(&f.topology, &f.obstacles[0], s, robot, name),
        })
    };
    let eval = |e| laws.arena.eval(e, &value).unwrap();
    let u = [eval(law.ux), eval(law.uy)];
    // The terms by source add up to the whole force.
    let (mut sx, mut sy) = (0.0, 0.0);
    for t in &law.terms {
        sx += eval(t.ux);
        sy += eval(t.uy);
    }
    for (sum, whole) in [(sx, u[0]), (sy, u[1])] {
        assert!(
            (sum - whole).abs() <= 1e-12 * whole.abs().max(1.0),
            "{sum} != {whole}"
        );
    }
    u
}

#[test]
fn an_elongation_state_that_starts_off_the_geometry_stays_in_the_law() {
    let f = paper_formation(Obstacle {
        center: [3.5, 3.5],
        shape: Shape::Square { side: 1.0 },
        motion: Motion::Static,
    });
    let graph = bond_graph(&f).unwrap();
    let mut eq = Equations::derive(&graph).unwrap();
    let offset = 0.25;
    let state = eq
        .states
        .iter_mut()
        .find(|s| s.name == "q_L_R1_R0_k")
        .unwrap();
    state.initial += offset;
    let laws = Laws::from_equations(&f, &graph, eq).unwrap();
    let r1 = topology_index(&f, "R1");
    let law = &laws.robots[r1];
    let kept: Vec<(&str, bool)> = law
        .states
        .iter()
        .map(|s| (s.state.as_str(), s.substituted))
        .collect();
    assert_eq!(
        kept,
        [
            ("q_L_R1_R0_k", false),
            ("q_L_R2_R1_k", true),
            ("q_O0_R1_k", true)
        ]
    );
    assert!(law.symbols.iter().any(|s| s.name == "q_L_R1_R0_k"));
    // The state, wherever it is, adds k_1·(state − (l − l₀)) along the link
    // to eq. (4).
    let mut rng = Rng(0x5a5a);
    for _ in 0..100 {
        let s = sample(&mut rng, &f.topology, &f.obstacles[0], EVERYWHERE);
        let r0 = topology_index(&f, "R0");
        let (d, l) = {
            let (a, b) = (s.q[r1], s.q[r0]);
            ([b[0] - a[0], b[1] - a[1]], (b[0] - a[0]).hypot(b[1] - a[1]))
        };
        let drift = rng.uniform(-1.0, 1.0);
        let got = evaluate(&laws, r1, &f, &s, &[("q_L_R1_R0_k", l - 2.0 + drift)]);
        let paper = paper_force(&f.topology, &f.obstacles[0], &s, r1);
        for k in 0..2 {
            let expected = paper[k] + 20.0 * drift * d[k] / l;
            assert!((got[k] - expected).abs() <= 1e-12 * expected.abs().max(1.0));
        }
    }
}

fn topology_index(f: &Formation, name: &str) -> usize {
    f.topology.index(name).unwrap()
}

#[test]
fn every_term_is_labelled_with_its_source_and_equation() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper/s1.ron");
    let scenario = Scenario::from_ron(&std::fs::read_to_string(path).unwrap()).unwrap();
    let laws = Laws::of_scenario(&scenario).unwrap();
    let labels = |robot: &str| -> Vec<String> {
        laws.robot(robot)
            .unwrap()
            .terms
            .iter()
            .map(|t| format!("{} {}", t.source, t.equation.unwrap_or("-")))
            .collect()
    };
    assert_eq!(labels("R0"), ["tracking eq. 21", "obstacle 0 eq. 14-15"]);
    assert_eq!(
        labels("R1"),
        [
            "link to R0 eq. 3-6",
            "link to R2 eq. 3-6",
            "obstacle 0 eq. 14-15",
            "friction eq. 3"
        ]
    );
    // The interior agent of scheme B: two partners above, two on its level.
    assert_eq!(
        labels("R4"),
        [
            "link to R1 eq. 4, 7-9",
            "link to R2 eq. 4, 7-9",
            "link to R3 eq. 4, 7-9",
            "link to R5 eq. 4, 7-9",
            "obstacle 0 eq. 14-15",
            "friction eq. 9"
        ]
    );
    // Every robot's law is in sensed quantities: no state of the bond graph
    // and no time is left, every spring state was substituted.
    for law in &laws.robots {
        assert!(law.states.iter().all(|s| s.substituted), "{}", law.robot);
        for s in &law.symbols {
            assert!(
                !s.name.starts_with("q_L") && !s.name.starts_with("p_") && s.name != "t",
                "{}: {}",
                law.robot,
                s.name
            );
        }
        // The terms evaluate to the whole force.
        let mut rng = Rng(0x77);
        let f = scenario.formation().unwrap();
        let s = sample(&mut rng, &f.topology, &f.obstacles[0], EVERYWHERE);
        let i = topology_index(&f, &law.robot);
        let got = evaluate(&laws, i, &f, &s, &[]);
        let paper = paper_force(&f.topology, &f.obstacles[0], &s, i);
        assert!((got[0] - paper[0]).abs() <= 1e-12 * paper[0].abs().max(1.0));
    }
}
