//! Which part of a formation's virtual energy each element of its bond graph
//! is, read from the formation itself (its robots, links, tracking law,
//! obstacles and force laws) through the names the graph was built with.

use bondgraph::equations::{Equations, Share};
use bondgraph::symbolic::ExprId;

use crate::error::{Error, Result};
use crate::formation::{Formation, LeaderControl};
use crate::obstacle::SpringDamper;
use crate::topology::Coupling;
use crate::virtual_graph::names;

const AXES: [&str; 2] = ["x", "y"];

/// A stored part of the virtual energy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Store {
    /// The robots' virtual kinetic energy, Σ p²/2m.
    Kinetic,
    /// The link springs, Σ ½k(l − l₀)².
    Links,
    /// The leader's tracking spring, ½K_P|q_d − q|².
    Tracking,
    /// The obstacle springs, Σ of the integral of eq. (14)'s spring law from
    /// R_F (see [`obstacle_energy`]).
    Obstacles,
}

/// A power flowing into or out of the virtual graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Supplied by the desired path: the tracking law's velocity source and
    /// feed-forward effort (eq. 21).
    Path,
    /// Supplied through unidirectional links, whose partner's velocity enters
    /// as a flow source that takes the reaction.
    Unidirectional,
    /// Supplied by moving obstacles (eq. 22).
    Obstacles,
    /// Supplied by expression force laws and potential-field forces, which
    /// enter as effort sources.
    Forces,
    /// Taken by the dampers and the friction.
    Dissipated,
}

impl Store {
    /// Every part, in column order.
    pub const ALL: [Store; 4] = [
        Store::Kinetic,
        Store::Links,
        Store::Tracking,
        Store::Obstacles,
    ];

    /// The column name.
    pub fn name(self) -> &'static str {
        match self {
            Store::Kinetic => "kinetic",
            Store::Links => "link_springs",
            Store::Tracking => "tracking_spring",
            Store::Obstacles => "obstacle_springs",
        }
    }
}

impl Flow {
    /// Every power, in column order.
    pub const ALL: [Flow; 5] = [
        Flow::Path,
        Flow::Unidirectional,
        Flow::Obstacles,
        Flow::Forces,
        Flow::Dissipated,
    ];

    /// The column name of the power.
    pub fn name(self) -> &'static str {
        match self {
            Flow::Path => "P_path",
            Flow::Unidirectional => "P_unidirectional",
            Flow::Obstacles => "P_obstacles",
            Flow::Forces => "P_forces",
            Flow::Dissipated => "P_dissipated",
        }
    }
}

/// The energy and power expressions of a formation's equations, summed by part;
/// a part the formation has no element of is absent.
#[derive(Debug, Clone, Default)]
pub struct Parts {
    /// Stored energies.
    pub stores: Vec<(Store, ExprId)>,
    /// Powers, each positive when it feeds the graph (dissipation positive
    /// when taken).
    pub flows: Vec<(Flow, ExprId)>,
}

/// What an element is expected to be: a store of some part, or a power of
/// some part (a source's, or a resistor's under [`Flow::Dissipated`]).
#[derive(Debug, Clone, Copy)]
enum Part {
    Store(Store),
    Flow(Flow),
}

/// The terms of each part, collected element by element.
#[derive(Default)]
struct Terms {
    stores: Vec<(Store, Vec<ExprId>)>,
    flows: Vec<(Flow, Vec<ExprId>)>,
}

impl Terms {
    fn store(&mut self, part: Store, h: ExprId) {
        match self.stores.iter_mut().find(|(p, _)| *p == part) {
            Some((_, terms)) => terms.push(h),
            None => self.stores.push((part, vec![h])),
        }
    }

    fn flow(&mut self, part: Flow, p: ExprId) {
        match self.flows.iter_mut().find(|(q, _)| *q == part) {
            Some((_, terms)) => terms.push(p),
            None => self.flows.push((part, vec![p])),
        }
    }

    /// Element `name`'s share under `part`; nothing when the graph has no
    /// such element (settings leave some out: no friction, a static obstacle).
    fn add(&mut self, eq: &mut Equations, name: &str, part: Part) -> Result<()> {
        if !eq.element_names.iter().any(|n| n == name) {
            return Ok(());
        }
        match (eq.energy_share(name)?, part) {
            (Some(Share::Stored(h)), Part::Store(s)) => self.store(s, h),
            (Some(Share::Supplied(p) | Share::Dissipated(p)), Part::Flow(f)) => self.flow(f, p),
            (share, _) => {
                return Err(Error::EnergyPart {
                    element: name.to_string(),
                    expected: format!("{part:?}"),
                    found: format!("{share:?}"),
                });
            }
        }
        Ok(())
    }
}

/// The parts of the virtual energy of `f`, whose derived equations are `eq`.
///
/// # Errors
/// [`bondgraph::Error`]s of the energy bookkeeping, [`Error::EnergyPart`]
/// (both would mean a bug here rather than bad input).
pub fn parts(f: &Formation, eq: &mut Equations) -> Result<Parts> {
    use Part::{Flow as P, Store as S};
    let mut terms = Terms::default();
    let topo = &f.topology;
    for r in &topo.robots {
        for a in AXES {
            terms.add(eq, &names::mass(&r.name, a), S(Store::Kinetic))?;
            terms.add(eq, &names::friction(&r.name, a), P(Flow::Dissipated))?;
        }
    }
    for l in &topo.links {
        let prefix = names::link(&l.follower, &l.partner);
        terms.add(eq, &names::spring(&prefix), S(Store::Links))?;
        terms.add(eq, &names::damper(&prefix), P(Flow::Dissipated))?;
        if l.coupling == Coupling::Unidirectional {
            terms.add(eq, &names::watched(&prefix), P(Flow::Unidirectional))?;
        }
    }
    if let LeaderControl::Tracking { .. } = f.leader {
        for a in AXES {
            terms.add(eq, &names::tracking_spring(a), S(Store::Tracking))?;
            terms.add(eq, &names::tracking_damper(a), P(Flow::Dissipated))?;
            terms.add(eq, &names::reference(a), P(Flow::Path))?;
            terms.add(eq, &names::feed_forward(a), P(Flow::Path))?;
        }
    }
    if let Some(spring) = &f.avoidance {
        for i in 0..f.obstacles.len() {
            for r in &topo.robots {
                let prefix = names::obstacle(i, &r.name);
                // The spring law has no integral from 0 (k_o/l³), so its
                // energy is written here rather than asked of the equations.
                let state = names::spring_state(&prefix);
                let l =
                    eq.state(&state)
                        .map(|s| s.symbol)
                        .ok_or(bondgraph::Error::UnknownName {
                            what: "state",
                            name: state,
                        })?;
                let h = obstacle_energy(eq, spring, l);
                terms.store(Store::Obstacles, h);
                terms.add(eq, &names::damper(&prefix), P(Flow::Dissipated))?;
                terms.add(eq, &names::watched(&prefix), P(Flow::Obstacles))?;
            }
        }
    }
    let laws = f.forces.iter().map(|l| (&l.name, l.on));
    for (name, on) in laws.chain(f.fields.iter().map(|l| (&l.name, l.on))) {
        for r in f.topology.robots.iter().filter(|r| on.includes(r.level)) {
            for a in AXES {
                terms.add(eq, &names::force(name, &r.name, a), P(Flow::Forces))?;
            }
        }
    }
    let a = &mut eq.arena;
    let mut parts = Parts::default();
    for part in Store::ALL {
        if let Some((_, t)) = terms.stores.iter().find(|(p, _)| *p == part) {
            parts.stores.push((part, a.sum(t)));
        }
    }
    for part in Flow::ALL {
        if let Some((_, t)) = terms.flows.iter().find(|(p, _)| *p == part) {
            parts.flows.push((part, a.sum(t)));
        }
    }
    Ok(parts)
}

/// The energy of an obstacle spring at distance `l`: the integral of its
/// effort law μ_F − k_o/s³ (eq. 14, the force f(l) = k_o/l³ − μ_F pushing the
/// robot away) from R_F = (k_o/μ_F)^(1/3), where that force vanishes, to `l`:
/// μ_F·(l − R_F) + k_o/2·(1/l² − 1/R_F²), zero at R_F and positive elsewhere.
/// Without μ_F there is no R_F and the integral runs from infinity: k_o/(2l²).
pub fn obstacle_energy(eq: &mut Equations, spring: &SpringDamper, l: ExprId) -> ExprId {
    let a = &mut eq.arena;
    let (half_k, minus_two) = (a.num(spring.k / 2.0), a.num(-2.0));
    let inverse_square = a.pow(l, minus_two);
    let repulsive = a.mul(half_k, inverse_square);
    if spring.mu <= 0.0 {
        return repulsive;
    }
    let reach = spring.reach();
    let (mu, offset) = (
        a.num(spring.mu),
        a.num(spring.mu * reach + spring.k / (2.0 * reach * reach)),
    );
    let attractive = a.mul(mu, l);
    let sum = a.add(attractive, repulsive);
    a.sub(sum, offset)
}
