//! One robot's view: the symbols of what it senses, and the substitution that
//! takes the bond graph's states and geometry to them.

use std::collections::{HashMap, HashSet};

use bondgraph::symbolic::{Arena, ExprId, Func1, Node, SymbolKind};

use super::{AXES, Parameter, Sensed, SpringState, sensed_symbol};
use crate::error::{Error, Result};
use crate::formation::{Formation, LeaderControl};
use crate::topology::Coupling;
use crate::virtual_graph::names;

/// A spring state counts as consistent when its start is within this relative
/// distance of the geometry's (the graph sets it from the same numbers).
const CONSISTENT: f64 = 1e-12;

pub(super) struct Frame<'a> {
    robot: &'a str,
    states: &'a HashMap<&'a str, (ExprId, f64, usize)>,
    /// Graph expression → sensed expression.
    pub map: HashMap<ExprId, ExprId>,
    /// Every quantity registered, in order.
    sensed: Vec<Sensed>,
    pub springs: Vec<SpringState>,
    /// The mass parameter, which turns momenta into velocities.
    mass: ExprId,
}

impl<'a> Frame<'a> {
    pub fn new(
        arena: &mut Arena,
        f: &Formation,
        states: &'a HashMap<&'a str, (ExprId, f64, usize)>,
        robot: &'a str,
    ) -> Result<Frame<'a>> {
        let mut frame = Frame {
            robot,
            states,
            map: HashMap::new(),
            sensed: Vec::new(),
            springs: Vec::new(),
            mass: arena.symbol(SymbolKind::Parameter, "m"),
        };
        frame.robot_states(arena, robot, "", "own");
        for l in &f.topology.links {
            let follows = l.follower == robot;
            let coupled = l.partner == robot && l.coupling == Coupling::PowerCoupled;
            if follows || coupled {
                let other = if follows { &l.partner } else { &l.follower };
                frame.link(arena, &l.follower, &l.partner, other, l.length);
            }
        }
        if f.avoidance.is_some() {
            frame.obstacles(arena, f);
        }
        if let LeaderControl::Tracking { trajectory, .. } = &f.leader
            && f.topology.robots[f.topology.leader_index()].name == robot
        {
            frame.desired(arena, trajectory)?;
        }
        Ok(frame)
    }

    /// The symbol of a sensed quantity, registered once.
    fn sense(&mut self, arena: &mut Arena, name: String, meaning: String) -> ExprId {
        let symbol = sensed_symbol(arena, &name);
        if !self.sensed.iter().any(|s| s.name == name) {
            self.sensed.push(Sensed {
                name,
                symbol,
                meaning,
            });
        }
        symbol
    }

    fn state(&self, name: &str) -> Option<(ExprId, f64)> {
        self.states.get(name).map(|&(s, v, _)| (s, v))
    }

    /// The start value of state `name` (zero when the graph has none).
    fn start(&self, name: &str) -> f64 {
        self.state(name).map_or(0.0, |(_, v)| v)
    }

    /// Position and momentum states of robot `r` → its sensed position and
    /// velocity, named with `suffix` (`""` for the robot itself, `_R0` for a
    /// partner).
    fn robot_states(&mut self, arena: &mut Arena, r: &str, suffix: &str, whose: &str) {
        let of = |what: &str, a: &str| match whose {
            "own" => format!("own {what}, {a}"),
            robot => format!("{what} of {robot}, {a}"),
        };
        for a in AXES {
            let q = self.sense(arena, format!("q_{a}{suffix}"), of("position", a));
            if let Some((s, _)) = self.state(&names::position_state(r, a)) {
                self.map.insert(s, q);
            }
        }
        for a in AXES {
            let v = self.sense(arena, format!("v_{a}{suffix}"), of("velocity", a));
            if let Some((s, _)) = self.state(&names::momentum_state(r, a)) {
                let p = arena.mul(self.mass, v);
                self.map.insert(s, p);
            }
        }
    }

    /// The position states of robot `r`.
    fn position(&self, arena: &mut Arena, r: &str) -> [ExprId; 2] {
        AXES.map(|a| {
            let name = names::position_state(r, a);
            self.state(&name)
                .map_or_else(|| arena.symbol(SymbolKind::State, &name), |(s, _)| s)
        })
    }

    /// The start position of robot `r`.
    fn start_position(&self, r: &str) -> [f64; 2] {
        AXES.map(|a| self.start(&names::position_state(r, a)))
    }

    /// The geometry of a pair as the graph writes it, from `from` to `to`:
    /// the differences `to − from` and the distance.
    fn geometry(arena: &mut Arena, from: [ExprId; 2], to: [ExprId; 2]) -> ([ExprId; 2], ExprId) {
        let d = [arena.sub(to[0], from[0]), arena.sub(to[1], from[1])];
        let two = arena.num(2.0);
        let squares = [arena.pow(d[0], two), arena.pow(d[1], two)];
        let sum = arena.add(squares[0], squares[1]);
        (d, arena.call1(Func1::Sqrt, sum))
    }

    /// Replaces a pair's geometry: the distance by `length`, the differences by
    /// `sign·length·(cos, sin)`.
    fn replace_geometry(
        &mut self,
        arena: &mut Arena,
        (d, distance): ([ExprId; 2], ExprId),
        length: ExprId,
        direction: [ExprId; 2],
        sign: f64,
    ) {
        self.map.insert(distance, length);
        let sign = arena.num(sign);
        for (d, c) in d.into_iter().zip(direction) {
            let e = arena.product(&[sign, length, c]);
            self.map.insert(d, e);
        }
    }

    /// A link follower ← partner, seen by this robot, whose other end is `other`.
    fn link(&mut self, arena: &mut Arena, follower: &str, partner: &str, other: &str, length: f64) {
        let geometry = {
            let (f, p) = (
                self.position(arena, follower),
                self.position(arena, partner),
            );
            Self::geometry(arena, f, p)
        };
        let l = self.sense(
            arena,
            format!("l_{other}"),
            format!("distance to {other} (eq. 5, 7)"),
        );
        let c = self.sense(
            arena,
            format!("c_{other}"),
            format!("cos α: (q_x_{other} - q_x) / l_{other}, the direction to {other} (eq. 3, 9)"),
        );
        let s = self.sense(
            arena,
            format!("s_{other}"),
            format!("sin α: (q_y_{other} - q_y) / l_{other} (eq. 3, 9)"),
        );
        // The graph's differences point from the follower to the partner.
        let sign = if follower == self.robot { 1.0 } else { -1.0 };
        self.replace_geometry(arena, geometry, l, [c, s], sign);
        self.robot_states(arena, other, &format!("_{other}"), other);
        let elongation = {
            let l0 = arena.num(-length);
            arena.add(l, l0)
        };
        let start = {
            let (a, b) = (self.start_position(follower), self.start_position(partner));
            (b[0] - a[0]).hypot(b[1] - a[1]) - length
        };
        let prefix = names::link(follower, partner);
        self.spring(&names::spring_state(&prefix), elongation, start);
    }

    /// The obstacles' springs on this robot.
    fn obstacles(&mut self, arena: &mut Arena, f: &Formation) {
        let many = f.obstacles.len() > 1;
        for (i, o) in f.obstacles.iter().enumerate() {
            let suffix = if many { format!("_{i}") } else { String::new() };
            let geometry = {
                let (own, centre) = (self.position(arena, self.robot), o.center_in(arena));
                Self::geometry(arena, own, centre)
            };
            let l = self.sense(
                arena,
                format!("l_o{suffix}"),
                format!("distance to the centre of obstacle {i} (eq. 10)"),
            );
            let c = self.sense(
                arena,
                format!("c_beta{suffix}"),
                format!("cos β: the direction from obstacle {i} to the robot (eq. 14)"),
            );
            let s = self.sense(
                arena,
                format!("s_beta{suffix}"),
                "sin β (eq. 14)".to_string(),
            );
            // The graph's differences point from the robot to the obstacle.
            self.replace_geometry(arena, geometry, l, [c, s], -1.0);
            let start = {
                let (q, c) = (self.start_position(self.robot), o.center_at(0.0));
                (q[0] - c[0]).hypot(q[1] - c[1])
            };
            let state = names::spring_state(&names::obstacle(i, self.robot));
            self.spring(&state, l, start);
        }
    }

    /// The leader's desired path: its laws of time → sensed desired position,
    /// velocity and acceleration.
    fn desired(&mut self, arena: &mut Arena, path: &crate::trajectory::Trajectory) -> Result<()> {
        let start = path.compile()?.at(0.0).position;
        let own = self.start_position(self.robot);
        for ((k, a), law) in AXES.iter().enumerate().zip(path.laws()) {
            let mut parse =
                |text: &str| arena.parse(text, &mut |a, n| (n == "t").then(|| a.time()));
            let (velocity, acceleration) = (parse(&law.velocity)?, parse(&law.acceleration)?);
            let q = self.sense(
                arena,
                format!("q_d_{a}"),
                format!("desired position, {a} (eq. 21)"),
            );
            let v = self.sense(arena, format!("v_d_{a}"), format!("desired velocity, {a}"));
            let acc = self.sense(
                arena,
                format!("a_d_{a}"),
                format!("desired acceleration, {a}"),
            );
            // A path that stands still has numbers here, which must stay numbers.
            if arena.as_num(velocity).is_none() {
                self.map.insert(velocity, v);
                // The tracking damper's rate q̇_d − q̇ is one sum, into which
                // the terms of a path of several segments are merged.
                let name = names::momentum_state(self.robot, a);
                if let Some((p, _)) = self.state(&name) {
                    let own = self.map.get(&p).copied().unwrap_or(p);
                    let graph = {
                        let rate = arena.div(p, self.mass);
                        arena.sub(velocity, rate)
                    };
                    let sensed = {
                        let rate = arena.div(own, self.mass);
                        arena.sub(v, rate)
                    };
                    self.map.insert(graph, sensed);
                }
            }
            if arena.as_num(acceleration).is_none() {
                self.map.insert(acceleration, acc);
                // The feed-forward m·q̈_d is one product, in which q̈_d's factors
                // are merged.
                let (graph, sensed) = (
                    arena.mul(self.mass, acceleration),
                    arena.mul(self.mass, acc),
                );
                self.map.insert(graph, sensed);
            }
            let own_q = self.position(arena, self.robot)[k];
            let sensed_q = self.map.get(&own_q).copied().unwrap_or(own_q);
            let offset = arena.sub(q, sensed_q);
            self.spring(&names::tracking_state(a), offset, start[k] - own[k]);
        }
        Ok(())
    }

    /// A spring state that equals `equals` when it starts at `start`.
    fn spring(&mut self, name: &str, equals: ExprId, start: f64) {
        let Some((symbol, initial)) = self.state(name) else {
            return;
        };
        let substituted = (initial - start).abs() <= CONSISTENT * start.abs().max(1.0);
        if substituted {
            self.map.insert(symbol, equals);
        }
        self.springs.push(SpringState {
            state: name.into(),
            equals,
            initial,
            start,
            substituted,
        });
    }

    /// The sensed quantities and parameters that `roots` use, in order, with
    /// what is left of the graph (kept spring states, time).
    pub fn used(
        &self,
        arena: &Arena,
        roots: &[ExprId],
        parameters: &[Parameter],
    ) -> Result<(Vec<Sensed>, Vec<Parameter>)> {
        let free: HashSet<ExprId> = roots.iter().flat_map(|&r| arena.free_symbols(r)).collect();
        let mut symbols: Vec<Sensed> = self
            .sensed
            .iter()
            .filter(|s| free.contains(&s.symbol))
            .cloned()
            .collect();
        let parameters: Vec<Parameter> = parameters
            .iter()
            .filter(|p| free.contains(&p.symbol))
            .cloned()
            .collect();
        let mut rest: Vec<ExprId> = free
            .iter()
            .copied()
            .filter(|e| {
                !symbols.iter().any(|s| s.symbol == *e)
                    && !parameters.iter().any(|p| p.symbol == *e)
            })
            .collect();
        // Time first, then the states left, each in a fixed order.
        rest.sort_unstable_by_key(|&e| (arena.as_symbol(e).is_some(), e));
        for e in rest {
            symbols.push(match arena.node(e) {
                Node::Symbol(_, name) => Sensed {
                    name: name.clone(),
                    symbol: e,
                    meaning: self.kept_meaning(name),
                },
                _ => Sensed {
                    name: "t".into(),
                    symbol: e,
                    meaning: "time".into(),
                },
            });
        }
        let mut seen = HashSet::new();
        for name in symbols
            .iter()
            .map(|s| &s.name)
            .chain(parameters.iter().map(|p| &p.name))
        {
            if !seen.insert(name) {
                return Err(Error::SymbolClash {
                    robot: self.robot.into(),
                    name: name.clone(),
                });
            }
        }
        Ok((symbols, parameters))
    }

    /// What a state left in the law is.
    fn kept_meaning(&self, name: &str) -> String {
        match self.springs.iter().find(|s| s.state == name) {
            Some(s) => format!(
                "controller state: a spring of the virtual bond graph, integrating its rate from {} (not from its geometric start {})",
                s.initial, s.start
            ),
            None => "state of the virtual bond graph".into(),
        }
    }
}
