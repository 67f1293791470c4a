//! The virtual bond graph of a formation, composed of parts so that the
//! bond-graph core derives the control laws: nothing here writes a force.
//!
//! The graph is a [`Component`] of instances, flattened into one plain bond
//! graph (instance `R1` + element `mx` is `R1_mx`, see
//! [`bondgraph::model::compose`]):
//!
//! - each robot `R` is an instance `R` of the library's `robot` (friction `b`
//!   bound to `b_r`, or to `b_L` for a damped leader) or `robot_frictionless`:
//!   per axis `a` the velocity junction `R_ja`, the mass `R_ma` (state
//!   `p_R_ma`), the friction `R_fa`, the position signal `R_a` (state `q_R_a`)
//!   and the velocity signal `R_va`;
//! - each link follower ← partner is an instance `L_F_P` of the library's
//!   `virtual_link` (power-coupled) or `virtual_link_unidirectional`, its
//!   signal ports bound to the robots' position (and, unidirectional, the
//!   partner's velocity) signals: the spring `L_F_P_k` (state = elongation
//!   l − l₀) and damper `L_F_P_b` on the 1-junction `L_F_P_j` give
//!   e = k(l − l₀) + b·l̇ (eq. 4), and the direction-modulated transformers
//!   `L_F_P_fa`, `L_F_P_pa` hand it to the robots;
//! - the parts only a formation has are components built in `parts`: the
//!   leader's tracking spring-damper (eq. 21, instance `track`: per axis the
//!   reference flow `track_a_ref`, the junctions `track_a_sum`, `track_a`,
//!   the spring `track_a_k` with state q_d − q, the damper `track_a_b`), the
//!   obstacle springs (section 4.1, instances `O{i}_R`, built like a
//!   unidirectional link to the obstacle's centre) and the expression force
//!   laws and field forces (instances `NAME_R` with sources `NAME_R_a`);
//! - the tracking law's feed-forward m·q̈_d(t) is an element `track_a_ff` of
//!   the formation's own body.
//!
//! The 1-junction of a link or obstacle spring is `L_F_P_j` or `O{i}_R_j`
//! (the library's element `j`); every other name is the one `names` gives.
//!
//! A robot's velocity junction takes one bond per part acting on it, so its
//! instance is the library robot's body with one port per such bond.
//! Instances are added robots first, then links, tracking, obstacles, force
//! laws and fields, and the bonds to the robots in that order too. That
//! order matters beyond the states' order: the derived sums and products are
//! ordered by when their terms first entered the expression arena, so it is
//! what keeps the floating-point results of every scenario to the last digit.

mod parts;

use std::sync::Arc;

use bondgraph::model::compose::{Component, Override, Power, library};
use bondgraph::model::{BondGraph, ElementKind};

use crate::error::Result;
use crate::formation::{Formation, LeaderControl, Targets};
use crate::topology::Coupling;
use crate::trajectory::Trajectory;

const AXES: [&str; 2] = ["x", "y"];

/// The element names the graph is built with, which [`crate::laws`] reads the
/// derived forces back by.
pub(crate) mod names {
    /// The velocity junction of robot `r` on axis `a`.
    pub fn junction(r: &str, a: &str) -> String {
        format!("{r}_j{a}")
    }
    /// The mass of robot `r` on axis `a`.
    pub fn mass(r: &str, a: &str) -> String {
        format!("{r}_m{a}")
    }
    /// The friction of robot `r` on axis `a`.
    pub fn friction(r: &str, a: &str) -> String {
        format!("{r}_f{a}")
    }
    /// The instance of link follower ← partner, the prefix of its elements.
    pub fn link(follower: &str, partner: &str) -> String {
        format!("L_{follower}_{partner}")
    }
    /// The instance of the spring-damper between obstacle `i` and robot `r`.
    pub fn obstacle(i: usize, r: &str) -> String {
        format!("O{i}_{r}")
    }
    /// The transformer by which a spring link acts on its follower along `a`.
    pub fn follower_side(prefix: &str, a: &str) -> String {
        format!("{prefix}_f{a}")
    }
    /// The transformer by which a power-coupled link acts on its partner.
    pub fn partner_side(prefix: &str, a: &str) -> String {
        format!("{prefix}_p{a}")
    }
    /// The spring (C) of a spring-damper link.
    pub fn spring(prefix: &str) -> String {
        format!("{prefix}_k")
    }
    /// The damper (R) of a spring-damper link.
    pub fn damper(prefix: &str) -> String {
        format!("{prefix}_b")
    }
    /// The flow source carrying a watched partner's velocity into a link (a
    /// unidirectional link's partner, a moving obstacle).
    pub fn watched(prefix: &str) -> String {
        format!("{prefix}_p")
    }
    /// The state of a spring link's C element.
    pub fn spring_state(prefix: &str) -> String {
        format!("q_{prefix}_k")
    }
    /// The instance of the leader's tracking law.
    pub const TRACKING: &str = "track";
    /// The tracking spring-damper's bond to the leader on axis `a`.
    pub fn tracking(a: &str) -> String {
        format!("{TRACKING}_{a}_sum")
    }
    /// The flow source of the desired velocity q̇_d on axis `a`.
    pub fn reference(a: &str) -> String {
        format!("{TRACKING}_{a}_ref")
    }
    /// The tracking spring K_P on axis `a`.
    pub fn tracking_spring(a: &str) -> String {
        format!("{TRACKING}_{a}_k")
    }
    /// The tracking damper K_D on axis `a`.
    pub fn tracking_damper(a: &str) -> String {
        format!("{TRACKING}_{a}_b")
    }
    /// The tracking law's feed-forward effort m·q̈_d on axis `a`.
    pub fn feed_forward(a: &str) -> String {
        format!("{TRACKING}_{a}_ff")
    }
    /// The state of the tracking spring on axis `a` (q_d − q).
    pub fn tracking_state(a: &str) -> String {
        format!("q_{TRACKING}_{a}_k")
    }
    /// The instance of force law or field `law` on robot `r`.
    pub fn force_part(law: &str, r: &str) -> String {
        format!("{law}_{r}")
    }
    /// The source of force law or field `law` on robot `r` along `a`.
    pub fn force(law: &str, r: &str, a: &str) -> String {
        format!("{}_{a}", force_part(law, r))
    }
    /// The position state of robot `r` on axis `a`.
    pub fn position_state(r: &str, a: &str) -> String {
        format!("q_{r}_{a}")
    }
    /// The momentum state of robot `r` on axis `a`.
    pub fn momentum_state(r: &str, a: &str) -> String {
        format!("p_{r}_m{a}")
    }
}

/// A bond between a robot's velocity junction and another part, recorded
/// before the robots are instantiated (each is a port of its robot).
struct Wire {
    /// The robot, by index in the topology.
    robot: usize,
    /// `x` or `y`.
    axis: &'static str,
    /// The other end: a port of an instance (`L_R1_R0.follower_x`) or an
    /// element of the formation's own body (`track_x_ff`).
    far: String,
    /// Which way power crosses the robot's port.
    power: Power,
}

impl Wire {
    /// The robot's port for this bond, named after the other end.
    fn robot_port(&self) -> String {
        self.far.replace('.', "_")
    }
}

/// An instance to add: its name, component, parameters and signal ports.
struct Part {
    name: String,
    component: Arc<Component>,
    overrides: Vec<(String, Override)>,
}

/// The parts after the robots, in the order they are instantiated, and the
/// bonds that tie them to the robots.
#[derive(Default)]
struct Plan {
    parts: Vec<Part>,
    wires: Vec<Wire>,
}

impl Plan {
    fn part(&mut self, name: &str, component: &Arc<Component>, overrides: Vec<(String, Override)>) {
        self.parts.push(Part {
            name: name.to_string(),
            component: Arc::clone(component),
            overrides,
        });
    }

    /// A bond between `robot`'s junction on `axis` and `far`.
    fn wire(&mut self, robot: usize, axis: &'static str, far: String, power: Power) {
        self.wires.push(Wire {
            robot,
            axis,
            far,
            power,
        });
    }
}

/// Overrides binding each name to its expression (text of the formation's names).
fn bind<'a>(pairs: impl IntoIterator<Item = (&'a str, String)>) -> Vec<(String, Override)> {
    pairs
        .into_iter()
        .map(|(name, text)| (name.to_string(), Override::Expr(text)))
        .collect()
}

/// Overrides binding each parameter to the formation's of the same name.
fn same_names(parameters: &[&str]) -> Vec<(String, Override)> {
    bind(parameters.iter().map(|&p| (p, p.to_string())))
}

/// A component of the library.
fn from_library(name: &str) -> Result<Arc<Component>> {
    library::component(name)
        .unwrap_or_else(|| {
            Err(bondgraph::Error::UnknownComponent {
                name: name.to_string(),
                library: library::names().map(str::to_string).collect(),
            })
        })
        .map_err(Into::into)
}

/// Builds the virtual bond graph of a formation.
///
/// # Errors
/// [`Formation::validate`]'s errors, a force law's that does not parse, and
/// the composition's (which would mean a bug here rather than bad input).
pub fn bond_graph(f: &Formation) -> Result<BondGraph> {
    f.validate()?;
    let mut top = Component::new(BondGraph::new("formation"));
    let g = top.body_mut();
    let gain_sets = declare_parameters(g, f)?;
    for r in &f.topology.robots {
        for (k, a) in AXES.iter().enumerate() {
            g.initial(&names::position_state(&r.name, a), r.position[k])?;
            g.initial(&names::momentum_state(&r.name, a), f.mass * r.velocity[k])?;
        }
    }
    let mut plan = Plan::default();
    add_links(&mut plan, g, f, &gain_sets)?;
    if let LeaderControl::Tracking { trajectory, .. } = &f.leader {
        add_tracking(&mut plan, g, f, trajectory)?;
    }
    if f.avoidance.is_some() {
        add_obstacles(&mut plan, g, f)?;
    }
    for law in &f.forces {
        let (part, used) = parts::force_law(law, g.parameters())?;
        add_sources(&mut plan, f, &law.name, law.on, &part, &used);
    }
    for field in &f.fields {
        let part = parts::field(field)?;
        add_sources(&mut plan, f, &field.name, field.on, &part, &[]);
    }
    add_robots(&mut top, f, &plan)?;
    for part in plan.parts {
        let instance = top.instance(&part.name, &part.component)?;
        for (parameter, value) in part.overrides {
            instance.set(&parameter, value)?;
        }
    }
    for w in &plan.wires {
        let robot = format!("{}.{}", f.topology.robots[w.robot].name, w.robot_port());
        match w.power {
            Power::Out => top.connect(&robot, &w.far)?,
            Power::In => top.connect(&w.far, &robot)?,
        }
    }
    Ok(top.flatten()?)
}

/// The formation's parameters, in the order the laws list them; returns the
/// distinct link gain sets (k_n, b_n).
fn declare_parameters(g: &mut BondGraph, f: &Formation) -> Result<Vec<(f64, f64)>> {
    g.parameter("m", f.mass)?;
    if f.friction > 0.0 {
        g.parameter("b_r", f.friction)?;
    }
    if f.leader_damping > 0.0 {
        g.parameter("b_L", f.leader_damping)?;
    }
    // One parameter pair per distinct link gain set, in order of appearance.
    let mut gain_sets: Vec<(f64, f64)> = Vec::new();
    for l in &f.topology.links {
        if !gain_sets.iter().any(|&set| same_gains(set, l.k, l.b)) {
            gain_sets.push((l.k, l.b));
            let n = gain_sets.len();
            g.parameter(&format!("k_{n}"), l.k)?;
            g.parameter(&format!("b_{n}"), l.b)?;
        }
    }
    if let LeaderControl::Tracking { kp, kd, .. } = &f.leader {
        g.parameter("K_P", *kp)?;
        g.parameter("K_D", *kd)?;
    }
    if let Some(spring) = &f.avoidance {
        g.parameter("k_o", spring.k)?;
        g.parameter("mu_F", spring.mu)?;
        g.parameter("b_o", spring.b)?;
    }
    Ok(gain_sets)
}

/// True when gain set `(k, b)` is exactly `k`, `b`.
fn same_gains((k, b): (f64, f64), k2: f64, b2: f64) -> bool {
    k.to_bits() == k2.to_bits() && b.to_bits() == b2.to_bits()
}

/// The robots as instances of the library's `robot` (friction `b_r`, or `b_L`
/// for a damped leader) or `robot_frictionless`, each with a port per bond of
/// the plan at its junctions.
fn add_robots(top: &mut Component, f: &Formation, plan: &Plan) -> Result<()> {
    let robot = from_library("robot")?;
    let frictionless = from_library("robot_frictionless")?;
    for (i, r) in f.topology.robots.iter().enumerate() {
        let friction = match (r.level, f.friction > 0.0, f.leader_damping > 0.0) {
            (0, _, true) => Some("b_L"),
            (0, _, false) => None,
            (_, true, _) => Some("b_r"),
            _ => None,
        };
        let base = if friction.is_some() {
            &robot
        } else {
            &frictionless
        };
        let mut own = Component::new(base.body().clone());
        for w in plan.wires.iter().filter(|w| w.robot == i) {
            own.port(&w.robot_port(), &format!("j{}", w.axis), w.power)?;
        }
        let instance = top.instance(&r.name, &Arc::new(own))?;
        instance.set("m", "m")?;
        if let Some(b) = friction {
            instance.set("b", b)?;
        }
    }
    Ok(())
}

/// The links as instances of the library's virtual links, with the initial
/// elongations of their springs.
fn add_links(
    plan: &mut Plan,
    g: &mut BondGraph,
    f: &Formation,
    gain_sets: &[(f64, f64)],
) -> Result<()> {
    let topo = &f.topology;
    let coupled = from_library("virtual_link")?;
    let watched = from_library("virtual_link_unidirectional")?;
    let ends = topo.link_indices()?;
    for (l, &(fi, pi)) in topo.links.iter().zip(&ends) {
        let set = 1 + gain_sets
            .iter()
            .position(|&set| same_gains(set, l.k, l.b))
            .expect("every gain set was recorded");
        let name = names::link(&l.follower, &l.partner);
        let (follower, partner) = (&l.follower, &l.partner);
        let mut overrides = bind([
            ("k", format!("k_{set}")),
            ("b", format!("b_{set}")),
            ("xf", format!("{follower}_x")),
            ("yf", format!("{follower}_y")),
            ("xp", format!("{partner}_x")),
            ("yp", format!("{partner}_y")),
        ]);
        for a in AXES {
            plan.wire(fi, a, format!("{name}.follower_{a}"), Power::Out);
        }
        let component = match l.coupling {
            Coupling::PowerCoupled => {
                for a in AXES {
                    plan.wire(pi, a, format!("{name}.partner_{a}"), Power::Out);
                }
                &coupled
            }
            Coupling::Unidirectional => {
                overrides.extend(bind([
                    ("vxp", format!("{partner}_vx")),
                    ("vyp", format!("{partner}_vy")),
                ]));
                &watched
            }
        };
        plan.part(&name, component, overrides);
        let (a, b) = (topo.robots[fi].position, topo.robots[pi].position);
        let elongation = (b[0] - a[0]).hypot(b[1] - a[1]) - l.length;
        g.initial(&names::spring_state(&name), elongation)?;
    }
    Ok(())
}

/// The leader's tracking law (eq. 21): the spring-damper part
/// [`parts::tracking`] and, per axis, the feed-forward m·q̈_d(t) as a
/// modulated effort source of the formation's own body.
fn add_tracking(
    plan: &mut Plan,
    g: &mut BondGraph,
    f: &Formation,
    trajectory: &Trajectory,
) -> Result<()> {
    let leader = f.topology.leader_index();
    plan.part(
        names::TRACKING,
        &parts::tracking(trajectory)?,
        same_names(&["K_P", "K_D"]),
    );
    let start = trajectory.compile()?.at(0.0);
    for (k, (a, law)) in AXES.iter().zip(trajectory.laws()).enumerate() {
        // An expression built here, not a part's text law: text is parsed
        // after the parameters' symbols, which would put m first in the
        // product and change the last digits of every tracking run.
        let acceleration = g
            .arena_mut()
            .parse(&law.acceleration, &mut |a, n| (n == "t").then(|| a.time()))?;
        let m = g.symbol("m")?;
        let feed_forward = g.arena_mut().mul(m, acceleration);
        g.add(&names::feed_forward(a), ElementKind::mse(feed_forward))?;
        plan.wire(leader, a, format!("{}.{a}", names::TRACKING), Power::In);
        plan.wire(leader, a, names::feed_forward(a), Power::In);
        g.initial(
            &names::tracking_state(a),
            start.position[k] - f.topology.robots[leader].position[k],
        )?;
    }
    Ok(())
}

/// The obstacle springs, one instance of [`parts::obstacle_spring`] per
/// obstacle and robot, with their initial distances.
fn add_obstacles(plan: &mut Plan, g: &mut BondGraph, f: &Formation) -> Result<()> {
    for (i, o) in f.obstacles.iter().enumerate() {
        let spring = parts::obstacle_spring(o)?;
        for (ri, r) in f.topology.robots.iter().enumerate() {
            let c = o.center;
            let distance = (r.position[0] - c[0]).hypot(r.position[1] - c[1]);
            let name = names::obstacle(i, &r.name);
            let mut overrides = same_names(&["k_o", "mu_F", "b_o"]);
            overrides.extend(bind([
                ("xf", format!("{}_x", r.name)),
                ("yf", format!("{}_y", r.name)),
            ]));
            plan.part(&name, &spring, overrides);
            for a in AXES {
                plan.wire(ri, a, format!("{name}.follower_{a}"), Power::Out);
            }
            g.initial(&names::spring_state(&name), distance)?;
        }
    }
    Ok(())
}

/// One instance of a force part (a force law's or a field's) per robot it
/// acts on, its signal ports bound to the robot's signals and the parameters
/// it uses to the formation's.
fn add_sources(
    plan: &mut Plan,
    f: &Formation,
    law: &str,
    on: Targets,
    part: &Arc<Component>,
    parameters: &[String],
) {
    for (i, r) in f.topology.robots.iter().enumerate() {
        if !on.includes(r.level) {
            continue;
        }
        let name = names::force_part(law, &r.name);
        let mut overrides = bind(parameters.iter().map(|p| (p.as_str(), p.clone())));
        let signals = part
            .body()
            .inputs()
            .iter()
            .map(|(s, _)| (s.as_str(), format!("{}_{s}", r.name)));
        overrides.extend(bind(signals));
        plan.part(&name, part, overrides);
        for a in AXES {
            plan.wire(i, a, format!("{name}.{a}"), Power::In);
        }
    }
}

impl Formation {
    /// The formation's virtual bond graph ([`bond_graph`], which checks the
    /// formation first).
    ///
    /// # Errors
    /// As [`bond_graph`].
    pub fn bond_graph(&self) -> Result<bondgraph::model::BondGraph> {
        bond_graph(self)
    }

    /// The derived equations of the virtual bond graph.
    ///
    /// # Errors
    /// As [`Formation::bond_graph`], and the derivation's errors.
    pub fn equations(&self) -> Result<bondgraph::equations::Equations> {
        Ok(bondgraph::equations::Equations::derive(
            &self.bond_graph()?,
        )?)
    }
}
