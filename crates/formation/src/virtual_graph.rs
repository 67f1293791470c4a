//! The virtual bond graph of a formation, built element by element so that the
//! bond-graph core derives the control laws: nothing here writes a force.
//!
//! Per robot `R` and axis `a` (`x`, `y`):
//! - a 1-junction `R_ja` (the robot's velocity on that axis) with the mass
//!   `R_ma` (I, state `p_R_ma`), the friction `R_fa` (R) on agents, a
//!   displacement sensor `R_a` (position signal, state `q_R_a`) and a flow
//!   sensor `R_va` (velocity signal).
//!
//! Per link follower ← partner (prefix `L_F_P`): the elongation rate
//! l̇ = c·(v_Px − v_Fx) + s·(v_Py − v_Fy), with (c, s) the unit vector from F to
//! P computed from the position signals, is summed on a 0-junction from the
//! robots' velocity junctions through MTFs with moduli −c, −s (follower) and
//! c, s (partner, when power-coupled); a unidirectional partner's velocity comes
//! in through a modulated flow source instead, which takes the reaction so the
//! partner feels nothing. The 0-junction feeds a 1-junction carrying the spring
//! (C, state = elongation l − l₀) and the damper (R): the effort there is
//! e = k(l − l₀) + b·l̇ (eq. 4), and the MTFs hand c·e, s·e back to the robots.
//!
//! Obstacle springs (section 4.1) are the same construction with the obstacle's
//! centre as a watched partner: the C state is the distance l (so the spring law
//! is μ_F − k_o/l³ towards the obstacle, f(l) away from it), the flow source
//! carries the obstacle's velocity (eq. 22; absent when static, eq. 15).
//!
//! The leader's tracking law (eq. 21) per axis: a modulated flow source with
//! q̇_d(t) and the leader's velocity junction meet on a 0-junction whose third
//! bond carries q̇_d − q̇ to a 1-junction with the spring K_P (state q_d − q) and
//! the damper K_D; a modulated effort source adds m·q̈_d(t).

use std::collections::HashMap;
use std::sync::Arc;

use bondgraph::model::{BondGraph, CLaw, ElementKind, ExternalFunction};
use bondgraph::symbolic::{ExprId, Func1, SymbolKind};

use crate::error::Result;
use crate::formation::{FieldForce, Formation, LeaderControl};
use crate::topology::Coupling;

const AXES: [&str; 2] = ["x", "y"];

/// The far end of a spring link.
enum Partner<'a> {
    /// A robot bonded to the link: it feels the reaction.
    Coupled(&'a str),
    /// A robot whose position and velocity are only read.
    Watched(&'a str),
    /// A point given as expressions (an obstacle's centre) with its velocity.
    Point {
        position: [ExprId; 2],
        velocity: [f64; 2],
    },
}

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
    /// The prefix of the elements of link follower ← partner.
    pub fn link(follower: &str, partner: &str) -> String {
        format!("L_{follower}_{partner}")
    }
    /// The prefix of the spring-damper between obstacle `i` and robot `r`.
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
    /// The tracking spring-damper's bond to the leader on axis `a`.
    pub fn tracking(a: &str) -> String {
        format!("track_{a}_sum")
    }
    /// The flow source of the desired velocity q̇_d on axis `a`.
    pub fn reference(a: &str) -> String {
        format!("track_{a}_ref")
    }
    /// The tracking spring K_P on axis `a`.
    pub fn tracking_spring(a: &str) -> String {
        format!("track_{a}_k")
    }
    /// The tracking damper K_D on axis `a`.
    pub fn tracking_damper(a: &str) -> String {
        format!("track_{a}_b")
    }
    /// The tracking law's feed-forward effort m·q̈_d on axis `a`.
    pub fn feed_forward(a: &str) -> String {
        format!("track_{a}_ff")
    }
    /// The state of the tracking spring on axis `a` (q_d − q).
    pub fn tracking_state(a: &str) -> String {
        format!("q_track_{a}_k")
    }
    /// The source of force law or field `law` on robot `r` along `a`.
    pub fn force(law: &str, r: &str, a: &str) -> String {
        format!("{law}_{r}_{a}")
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

use names::junction;

/// Builds the virtual bond graph of a formation.
///
/// # Errors
/// [`Formation::validate`]'s errors, and the builder's (which would mean a bug
/// here rather than bad input).
pub fn bond_graph(f: &Formation) -> Result<BondGraph> {
    f.validate()?;
    let mut g = BondGraph::new("formation");
    let topo = &f.topology;
    g.parameter("m", f.mass)?;
    if f.friction > 0.0 {
        g.parameter("b_r", f.friction)?;
    }
    if f.leader_damping > 0.0 {
        g.parameter("b_L", f.leader_damping)?;
    }
    // One parameter pair per distinct link gain set, in order of appearance.
    let mut gain_sets: Vec<(f64, f64)> = Vec::new();
    for l in &topo.links {
        if !gain_sets
            .iter()
            .any(|&(k, b)| k.to_bits() == l.k.to_bits() && b.to_bits() == l.b.to_bits())
        {
            gain_sets.push((l.k, l.b));
            let n = gain_sets.len();
            g.parameter(&format!("k_{n}"), l.k)?;
            g.parameter(&format!("b_{n}"), l.b)?;
        }
    }
    for r in &topo.robots {
        add_robot(&mut g, f, &r.name, r.level, r.position, r.velocity)?;
    }
    let ends = topo.link_indices()?;
    for (l, &(fi, pi)) in topo.links.iter().zip(&ends) {
        let set = 1 + gain_sets
            .iter()
            .position(|&(k, b)| k.to_bits() == l.k.to_bits() && b.to_bits() == l.b.to_bits())
            .expect("every gain set was recorded");
        let partner = match l.coupling {
            Coupling::PowerCoupled => Partner::Coupled(&l.partner),
            Coupling::Unidirectional => Partner::Watched(&l.partner),
        };
        let (a, b) = (topo.robots[fi].position, topo.robots[pi].position);
        let elongation = (b[0] - a[0]).hypot(b[1] - a[1]) - l.length;
        spring_link(
            &mut g,
            &names::link(&l.follower, &l.partner),
            &l.follower,
            &partner,
            CLaw::Stiffness(format!("k_{set}").into()),
            &format!("b_{set}"),
            elongation,
        )?;
    }
    if let LeaderControl::Tracking { trajectory, kp, kd } = &f.leader {
        g.parameter("K_P", *kp)?;
        g.parameter("K_D", *kd)?;
        let leader = &topo.robots[topo.leader_index()];
        let mut desired = trajectory.compile()?;
        let start = desired.at(0.0);
        for (k, (a, law)) in AXES.iter().zip(trajectory.laws()).enumerate() {
            let (sum, track) = (names::tracking(a), format!("track_{a}"));
            let (reference, spring) = (names::reference(a), names::tracking_spring(a));
            let damper = names::tracking_damper(a);
            g.add(&reference, ElementKind::msf(&law.velocity))?;
            g.add(&sum, ElementKind::Zero)?;
            g.add(&track, ElementKind::One)?;
            g.add(&spring, ElementKind::stiffness("K_P"))?;
            g.add(&damper, ElementKind::resistance("K_D"))?;
            let acceleration = law_of_time(&mut g, &law.acceleration)?;
            let m = g.symbol("m")?;
            let feed_forward = g.arena_mut().mul(m, acceleration);
            g.add(&names::feed_forward(a), ElementKind::mse(feed_forward))?;
            g.bond(&reference, &sum)?;
            g.bond(&sum, &junction(&leader.name, a))?;
            g.bond(&sum, &track)?;
            g.bond(&track, &spring)?;
            g.bond(&track, &damper)?;
            g.bond(&names::feed_forward(a), &junction(&leader.name, a))?;
            g.initial(
                &names::tracking_state(a),
                start.position[k] - leader.position[k],
            )?;
        }
    }
    if let Some(spring) = &f.avoidance {
        g.parameter("k_o", spring.k)?;
        g.parameter("mu_F", spring.mu)?;
        g.parameter("b_o", spring.b)?;
        // μ_F − k_o / l³ (eq. 14), with l the spring's own state.
        let law = {
            let (mu, k, l) = (g.symbol("mu_F")?, g.symbol("k_o")?, g.local("q")?);
            let a = g.arena_mut();
            let three = a.num(3.0);
            let cube = a.pow(l, three);
            let pull = a.div(k, cube);
            a.sub(mu, pull)
        };
        for (i, o) in f.obstacles.iter().enumerate() {
            for r in &topo.robots {
                let c = o.center;
                let distance = (r.position[0] - c[0]).hypot(r.position[1] - c[1]);
                let partner = Partner::Point {
                    position: o.center_in(g.arena_mut()),
                    velocity: o.velocity(),
                };
                spring_link(
                    &mut g,
                    &names::obstacle(i, &r.name),
                    &r.name,
                    &partner,
                    CLaw::Effort(law.into()),
                    "b_o",
                    distance,
                )?;
            }
        }
    }
    for law in &f.forces {
        add_force_law(&mut g, f, law)?;
    }
    for field in &f.fields {
        add_field(&mut g, f, field)?;
    }
    Ok(g)
}

/// A robot's junctions, masses, sensors and friction.
fn add_robot(
    g: &mut BondGraph,
    f: &Formation,
    r: &str,
    level: u32,
    position: [f64; 2],
    velocity: [f64; 2],
) -> Result<()> {
    let friction = match (level, f.friction > 0.0, f.leader_damping > 0.0) {
        (0, _, true) => Some("b_L"),
        (0, _, false) => None,
        (_, true, _) => Some("b_r"),
        _ => None,
    };
    for (k, a) in AXES.iter().enumerate() {
        let j = junction(r, a);
        g.add(&j, ElementKind::One)?;
        g.add(&names::mass(r, a), ElementKind::inertance("m"))?;
        g.add(&format!("{r}_{a}"), ElementKind::DisplacementSensor)?;
        g.add(&format!("{r}_v{a}"), ElementKind::FlowSensor)?;
        g.bond(&j, &names::mass(r, a))?;
        g.bond(&j, &format!("{r}_{a}"))?;
        g.bond(&j, &format!("{r}_v{a}"))?;
        if let Some(b) = friction {
            g.add(&names::friction(r, a), ElementKind::resistance(b))?;
            g.bond(&j, &names::friction(r, a))?;
        }
        g.initial(&names::position_state(r, a), position[k])?;
        g.initial(&names::momentum_state(r, a), f.mass * velocity[k])?;
    }
    Ok(())
}

/// One spring-damper between a robot and a partner, on the distance between them.
fn spring_link(
    g: &mut BondGraph,
    prefix: &str,
    follower: &str,
    partner: &Partner,
    spring: CLaw,
    damping: &str,
    initial: f64,
) -> Result<()> {
    let own = position_of(g, follower)?;
    let far = match partner {
        Partner::Coupled(p) | Partner::Watched(p) => position_of(g, p)?,
        Partner::Point { position, .. } => *position,
    };
    // The unit vector (c, s) from the follower to the partner.
    let unit = {
        let a = g.arena_mut();
        let d = [a.sub(far[0], own[0]), a.sub(far[1], own[1])];
        let two = a.num(2.0);
        let squares = [a.pow(d[0], two), a.pow(d[1], two)];
        let sum = a.add(squares[0], squares[1]);
        let length = a.call1(Func1::Sqrt, sum);
        [a.div(d[0], length), a.div(d[1], length)]
    };
    let sum = format!("{prefix}_sum");
    g.add(&sum, ElementKind::Zero)?;
    g.add(prefix, ElementKind::One)?;
    g.add(&names::spring(prefix), ElementKind::C(spring))?;
    g.add(&names::damper(prefix), ElementKind::resistance(damping))?;
    g.bond(&sum, prefix)?;
    g.bond(prefix, &names::spring(prefix))?;
    g.bond(prefix, &names::damper(prefix))?;
    g.initial(&names::spring_state(prefix), initial)?;
    for (a, &u) in AXES.iter().zip(&unit) {
        let mtf = names::follower_side(prefix, a);
        let away = g.arena_mut().neg(u);
        g.add(&mtf, ElementKind::mtf(away))?;
        g.bond(&junction(follower, a), &mtf)?;
        g.bond(&mtf, &sum)?;
    }
    let watched_velocity = match partner {
        Partner::Coupled(p) => {
            for (a, &u) in AXES.iter().zip(&unit) {
                let mtf = names::partner_side(prefix, a);
                g.add(&mtf, ElementKind::mtf(u))?;
                g.bond(&junction(p, a), &mtf)?;
                g.bond(&mtf, &sum)?;
            }
            None
        }
        Partner::Watched(p) => Some([g.symbol(&format!("{p}_vx"))?, g.symbol(&format!("{p}_vy"))?]),
        Partner::Point { velocity, .. } if velocity.iter().any(|v| v.abs() > 0.0) => {
            let a = g.arena_mut();
            Some([a.num(velocity[0]), a.num(velocity[1])])
        }
        Partner::Point { .. } => None,
    };
    if let Some(v) = watched_velocity {
        // The partner's velocity along the link: c·v_x + s·v_y.
        let a = g.arena_mut();
        let along = [a.mul(unit[0], v[0]), a.mul(unit[1], v[1])];
        let flow = a.add(along[0], along[1]);
        let source = names::watched(prefix);
        g.add(&source, ElementKind::msf(flow))?;
        g.bond(&source, &sum)?;
    }
    Ok(())
}

/// An expression of `t` (a desired path's law), parsed into the model's arena.
fn law_of_time(g: &mut BondGraph, text: &str) -> Result<ExprId> {
    Ok(g.arena_mut()
        .parse(text, &mut |a, n| (n == "t").then(|| a.time()))?)
}

/// The position signals of robot `r`.
fn position_of(g: &mut BondGraph, r: &str) -> Result<[ExprId; 2]> {
    Ok([g.symbol(&format!("{r}_x"))?, g.symbol(&format!("{r}_y"))?])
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

/// The robots a force law acts on, by name and level.
pub(crate) fn targets(f: &Formation, on: crate::formation::Targets) -> impl Iterator<Item = &str> {
    f.topology
        .robots
        .iter()
        .filter(move |r| on.includes(r.level))
        .map(|r| r.name.as_str())
}

/// An expression force, instantiated per robot by substituting its own signals
/// for `x`, `y`, `vx`, `vy`.
fn add_force_law(g: &mut BondGraph, f: &Formation, law: &crate::formation::ForceLaw) -> Result<()> {
    let locals = ["x", "y", "vx", "vy"];
    let params: Vec<String> = g.parameters().iter().map(|(n, _)| n.clone()).collect();
    let arena = g.arena_mut();
    let placeholders: Vec<ExprId> = locals.iter().map(|n| arena.placeholder(n)).collect();
    let mut parse = |text: &str| {
        arena.parse(text, &mut |a, n| {
            if n == "t" {
                return Some(a.time());
            }
            if let Some(i) = locals.iter().position(|l| *l == n) {
                return Some(placeholders[i]);
            }
            params
                .iter()
                .any(|p| p == n)
                .then(|| a.symbol(SymbolKind::Parameter, n))
        })
    };
    let templates = [parse(&law.fx)?, parse(&law.fy)?];
    for r in targets(f, law.on) {
        let mut own: HashMap<ExprId, ExprId> = HashMap::with_capacity(locals.len());
        for (n, &p) in locals.iter().zip(&placeholders) {
            own.insert(p, g.symbol(&format!("{r}_{n}"))?);
        }
        for (a, template) in AXES.iter().zip(templates) {
            let e = g.arena_mut().substitute(template, &own);
            let name = names::force(&law.name, r, a);
            g.add(&name, ElementKind::mse(e))?;
            g.bond(&name, &junction(r, a))?;
        }
    }
    Ok(())
}

/// A field force as external functions `NAME_fx`, `NAME_fy` of the position,
/// with their partials `NAME_fx_x`, … , and a modulated effort source per axis.
fn add_field(g: &mut BondGraph, f: &Formation, field: &FieldForce) -> Result<()> {
    let name = &field.name;
    for (k, a) in AXES.iter().enumerate() {
        let force = field.force.clone();
        g.function(ExternalFunction {
            name: format!("{name}_f{a}"),
            arity: 2,
            eval: Arc::new(move |p: &[f64]| force([p[0], p[1]])[k]),
            partials: vec![
                Some(format!("{name}_f{a}_x")),
                Some(format!("{name}_f{a}_y")),
            ],
        })?;
        for (i, wrt) in AXES.iter().enumerate() {
            let jacobian = field.jacobian.clone();
            g.function(ExternalFunction {
                name: format!("{name}_f{a}_{wrt}"),
                arity: 2,
                eval: Arc::new(move |p: &[f64]| jacobian([p[0], p[1]])[k][i]),
                partials: vec![None, None],
            })?;
        }
    }
    for r in targets(f, field.on) {
        for a in AXES {
            let source = names::force(name, r, a);
            g.add(
                &source,
                ElementKind::mse(format!("{name}_f{a}({r}_x, {r}_y)")),
            )?;
            g.bond(&source, &junction(r, a))?;
        }
    }
    Ok(())
}
