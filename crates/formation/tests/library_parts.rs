//! The library's formation parts (`robot`, `virtual_link`,
//! `virtual_link_unidirectional`) compose into the bond graph the formation
//! builds: the same states, and the same right-hand sides at random states.

use std::collections::HashMap;

use bondgraph::equations::Equations;
use bondgraph::model::BondGraph;
use formation::formation::{Formation, LeaderControl};
use formation::topology::{Coupling, Link, Robot, Topology};
use formation::virtual_graph::bond_graph;

const M: f64 = 1.5;

/// Points spread over [lo, hi): the fractional parts of multiples of the
/// golden ratio (a low-discrepancy sequence, enough to sample states).
struct Spread(f64);
impl Spread {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = (self.0 + 0.618_033_988_749_894_9).fract();
        lo + (hi - lo) * self.0
    }
}

/// Robots A (the leader) and B, B linked to A, both with friction.
fn pair(coupling: Coupling) -> Formation {
    let robot = |name: &str, level, x| Robot {
        name: name.into(),
        level,
        position: [x, 0.0],
        velocity: [0.0, 0.0],
    };
    Formation {
        topology: Topology {
            robots: vec![robot("A", 0, 0.0), robot("B", 1, 2.5)],
            links: vec![Link {
                follower: "B".into(),
                partner: "A".into(),
                coupling,
                k: 20.0,
                b: 9.0,
                length: 2.0,
            }],
        },
        mass: M,
        friction: 0.7,
        leader_damping: 0.4,
        leader: LeaderControl::Free,
        obstacles: vec![],
        avoidance: None,
        forces: vec![],
        fields: vec![],
    }
}

/// The parameters the formation declares, and the link's instance binding
/// the library's link to the robots' position signals.
const HEAD: &str = r#"
    parameters: { "m": 1.5, "b_r": 0.7, "b_L": 0.4, "k_1": 20.0, "b_1": 9.0 },
"#;

const LINK_SIGNALS: &str = r#"signals: { "xf": "B_x", "yf": "B_y", "xp": "A_x", "yp": "A_y" }"#;

fn power_coupled() -> String {
    format!(
        r#"Model(
    name: "pair of library parts",{HEAD}
    instances: [
        (name: "A", component: "robot", parameters: {{ "m": "m", "b": "b_L" }}),
        (name: "B", component: "robot", parameters: {{ "m": "m", "b": "b_r" }}),
        (name: "L_B_A", component: "virtual_link", parameters: {{ "k": "k_1", "b": "b_1" }}, {LINK_SIGNALS}),
    ],
    bonds: [
        (from: "B.x", to: "L_B_A.follower_x"),
        (from: "B.y", to: "L_B_A.follower_y"),
        (from: "A.x", to: "L_B_A.partner_x"),
        (from: "A.y", to: "L_B_A.partner_y"),
    ],
)"#
    )
}

/// The partner is only watched: it is written flat here, as the formation
/// writes it, and its velocity signals feed the link.
fn unidirectional() -> String {
    let axis = |a: &str| {
        format!(
            r#"(name: "A_j{a}", kind: One), (name: "A_m{a}", kind: I(Inertance("m"))),
        (name: "A_{a}", kind: DisplacementSensor), (name: "A_v{a}", kind: FlowSensor),
        (name: "A_f{a}", kind: R(Resistance("b_L"))),"#
        )
    };
    let bonds = |a: &str| {
        format!(
            r#"(from: "A_j{a}", to: "A_m{a}"), (from: "A_j{a}", to: "A_{a}"), (from: "A_j{a}", to: "A_v{a}"), (from: "A_j{a}", to: "A_f{a}"),"#
        )
    };
    format!(
        r#"Model(
    name: "watched pair of library parts",{HEAD}
    instances: [
        (name: "B", component: "robot", parameters: {{ "m": "m", "b": "b_r" }}),
        (name: "L_B_A", component: "virtual_link_unidirectional", parameters: {{ "k": "k_1", "b": "b_1" }},
         signals: {{ "xf": "B_x", "yf": "B_y", "xp": "A_x", "yp": "A_y", "vxp": "A_vx", "vyp": "A_vy" }}),
    ],
    elements: [{} {}],
    bonds: [
        {} {}
        (from: "B.x", to: "L_B_A.follower_x"),
        (from: "B.y", to: "L_B_A.follower_y"),
    ],
)"#,
        axis("x"),
        axis("y"),
        bonds("x"),
        bonds("y")
    )
}

/// Every right-hand side of `a` equals `b`'s for the same state, at random
/// states, to 1e-12 relative.
fn assert_same_dynamics(a: &Equations, b: &Equations) {
    let mut names: Vec<&str> = a.states.iter().map(|s| s.name.as_str()).collect();
    let mut theirs: Vec<&str> = b.states.iter().map(|s| s.name.as_str()).collect();
    names.sort();
    theirs.sort();
    assert_eq!(names, theirs);
    let mut rng = Spread(0.5);
    for _ in 0..50 {
        let x: HashMap<&str, f64> = names
            .iter()
            .map(|&n| {
                // Positions apart so the link has a direction.
                let v = match n {
                    "q_A_x" => rng.uniform(-2.0, 0.0),
                    "q_B_x" => rng.uniform(3.0, 5.0),
                    _ => rng.uniform(-1.0, 1.0),
                };
                (n, v)
            })
            .collect();
        let eval = |eq: &Equations, e| {
            let mut vals: HashMap<_, f64> =
                eq.parameters.iter().map(|(p, v)| (p.symbol, *v)).collect();
            for s in &eq.states {
                vals.insert(s.symbol, x[s.name.as_str()]);
            }
            eq.arena.eval(e, &|e| vals.get(&e).copied()).unwrap()
        };
        for s in &a.states {
            let (here, there) = (
                eval(a, a.rhs_of(&s.name).unwrap()),
                eval(b, b.rhs_of(&s.name).unwrap()),
            );
            assert!(
                (here - there).abs() <= 1e-12 * here.abs().max(there.abs()).max(1.0),
                "d/dt {}: {here} vs {there}",
                s.name
            );
        }
    }
}

#[test]
fn robots_and_a_power_coupled_link_from_the_library_are_the_formations_graph() {
    let composed = Equations::derive(&BondGraph::from_ron(&power_coupled()).unwrap()).unwrap();
    let formation = Equations::derive(&bond_graph(&pair(Coupling::PowerCoupled)).unwrap()).unwrap();
    assert_same_dynamics(&composed, &formation);
    // The link's force reaches both robots: A's momentum depends on the
    // elongation.
    let rhs = composed.arena.to_text(composed.rhs_of("p_A_mx").unwrap());
    assert!(rhs.contains("q_L_B_A_k"), "{rhs}");
}

#[test]
fn a_unidirectional_link_from_the_library_is_the_formations_watched_link() {
    let composed = Equations::derive(&BondGraph::from_ron(&unidirectional()).unwrap()).unwrap();
    let formation =
        Equations::derive(&bond_graph(&pair(Coupling::Unidirectional)).unwrap()).unwrap();
    assert_same_dynamics(&composed, &formation);
    // The partner feels nothing.
    let rhs = composed.arena.to_text(composed.rhs_of("p_A_mx").unwrap());
    assert!(!rhs.contains("q_L_B_A_k"), "{rhs}");
}

/// A formation with every kind of part: A (the leader, tracking, frictionless
/// since `leader_damping` is 0) and B, B linked to A, a moving obstacle and a
/// force law on B.
fn every_part() -> Formation {
    use formation::formation::{ForceLaw, Targets};
    use formation::obstacle::{Motion, Obstacle, Shape, SpringDamper};
    use formation::trajectory::Trajectory;
    let mut f = pair(Coupling::PowerCoupled);
    f.leader_damping = 0.0;
    f.leader = LeaderControl::Tracking {
        trajectory: Trajectory::Constant { point: [1.0, 1.0] },
        kp: 61.0,
        kd: 193.0,
    };
    f.obstacles = vec![Obstacle {
        center: [0.0, 5.0],
        shape: Shape::Disc { radius: 1.0 },
        motion: Motion::Linear {
            velocity: [0.5, 0.0],
        },
    }];
    f.avoidance = Some(SpringDamper {
        k: 337.0,
        mu: 0.1,
        b: 5.0,
    });
    f.forces = vec![ForceLaw {
        name: "push".into(),
        on: Targets::Agents,
        fx: "-k_1 * x".into(),
        fy: "vy".into(),
    }];
    f
}

#[test]
fn the_formation_graph_is_made_of_instances_named_as_the_laws_read_them() {
    let g = bond_graph(&every_part()).unwrap();
    let spans: Vec<(&str, &str)> = g
        .instance_spans()
        .iter()
        .map(|s| (s.path.as_str(), s.component.as_str()))
        .collect();
    assert_eq!(
        spans,
        [
            ("A", "robot_frictionless"),
            ("B", "robot"),
            ("L_B_A", "virtual_link"),
            ("track", "tracking"),
            ("O0_A", "obstacle_spring"),
            ("O0_B", "obstacle_spring"),
            ("push_B", "force_push"),
        ]
    );
    // Robots first, then the link, tracking and obstacle springs, in the
    // order they are added.
    let eq = Equations::derive(&g).unwrap();
    let states: Vec<&str> = eq.states.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(
        states,
        [
            "p_A_mx",
            "q_A_x",
            "p_A_my",
            "q_A_y",
            "p_B_mx",
            "q_B_x",
            "p_B_my",
            "q_B_y",
            "q_L_B_A_k",
            "q_track_x_k",
            "q_track_y_k",
            "q_O0_A_k",
            "q_O0_B_k",
        ]
    );
    // The elements the laws read the forces back by.
    for name in [
        "A_jx",
        "A_mx",
        "B_fy",
        "L_B_A_fx",
        "L_B_A_py",
        "track_x_sum",
        "track_y_ff",
        "O0_B_fx",
        "O0_B_p",
        "push_B_x",
        "push_B_y",
    ] {
        assert!(g.element_id(name).is_ok(), "{name}");
    }
    assert!(g.element_id("A_fx").is_err(), "the leader has no friction");
    // The formation's parameters only: every part's are bound to them.
    let parameters: Vec<&str> = g.parameters().iter().map(|(p, _)| p.as_str()).collect();
    assert_eq!(
        parameters,
        ["m", "b_r", "k_1", "b_1", "K_P", "K_D", "k_o", "mu_F", "b_o"]
    );
}
