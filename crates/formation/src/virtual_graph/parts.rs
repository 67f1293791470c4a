//! The components only a formation has, built here rather than taken from the
//! library: the leader's tracking spring-damper, an obstacle's spring-damper,
//! an expression force law and a field force. Each is instantiated by
//! [`super::bond_graph`] with its parameters bound to the formation's and its
//! signal ports to a robot's signals.

use std::sync::Arc;

use bondgraph::model::compose::{Component, Power};
use bondgraph::model::{BondGraph, CLaw, ElementKind, ExternalFunction};
use bondgraph::symbolic::{ExprId, SymbolKind};

use super::AXES;
use crate::error::{Error, Result};
use crate::formation::{FieldForce, ForceLaw};
use crate::obstacle::{Motion, Obstacle};
use crate::trajectory::Trajectory;

/// The leader's tracking spring-damper (eq. 21), per axis `a`: a modulated
/// flow source `a_ref` with q̇_d(t) and the leader's velocity meet on the
/// 0-junction `a_sum` (port `a`, out to the leader), whose third bond carries
/// q̇_d − q̇ to the 1-junction `a` with the spring K_P (state q_d − q) and the
/// damper K_D. Its parameters `K_P`, `K_D`, like those of the other parts
/// here, keep their default 1 only until an instance binds them.
pub(super) fn tracking(trajectory: &Trajectory) -> Result<Arc<Component>> {
    let mut g = BondGraph::new("tracking");
    g.parameter("K_P", 1.0)?;
    g.parameter("K_D", 1.0)?;
    for (a, law) in AXES.iter().zip(trajectory.laws()) {
        let (reference, sum, k, b) = (
            format!("{a}_ref"),
            format!("{a}_sum"),
            format!("{a}_k"),
            format!("{a}_b"),
        );
        g.add(&reference, ElementKind::msf(&law.velocity))?;
        g.add(&sum, ElementKind::Zero)?;
        g.add(a, ElementKind::One)?;
        g.add(&k, ElementKind::stiffness("K_P"))?;
        g.add(&b, ElementKind::resistance("K_D"))?;
        g.bond(&reference, &sum)?;
        g.bond(&sum, a)?;
        g.bond(a, &k)?;
        g.bond(a, &b)?;
    }
    let mut c = Component::new(g);
    for a in AXES {
        c.port(a, &format!("{a}_sum"), Power::Out)?;
    }
    Ok(Arc::new(c))
}

/// The unit vector from the point (`xf`, `yf`) to (`xp`, `yp`), as text (the
/// library's virtual links write it the same way).
fn direction(xf: &str, yf: &str, xp: &str, yp: &str) -> [String; 2] {
    let length = format!("sqrt(({xp} - {xf})^2 + ({yp} - {yf})^2)");
    [
        format!("({xp} - {xf}) / {length}"),
        format!("({yp} - {yf}) / {length}"),
    ]
}

/// The spring-damper of section 4.1 between a robot (signal ports `xf`, `yf`,
/// ports `follower_x`, `follower_y`) and the obstacle's centre: the shape of
/// the library's `virtual_link_unidirectional` with the centre as the watched
/// partner. The C state is the distance l, so the spring law is
/// μ_F − k_o/l³ towards the obstacle (eq. 14); the flow source `p` carries
/// the obstacle's velocity along the link (eq. 22) and is absent when the
/// obstacle is static (eq. 15).
pub(super) fn obstacle_spring(o: &Obstacle) -> Result<Arc<Component>> {
    let v = o.velocity();
    // The centre as `Obstacle::center_in` has it: a number, or moving with t.
    let centre = |k: usize| match o.motion {
        Motion::Static => format!("({:?})", o.center[k]),
        Motion::Linear { .. } => format!("({:?} + ({:?}) * t)", o.center[k], v[k]),
    };
    let (xp, yp) = (centre(0), centre(1));
    let unit = direction("xf", "yf", &xp, &yp);
    let mut g = BondGraph::new("obstacle_spring");
    for p in ["k_o", "mu_F", "b_o"] {
        g.parameter(p, 1.0)?;
    }
    g.input("xf", None)?;
    g.input("yf", None)?;
    g.add("sum", ElementKind::Zero)?;
    g.add("j", ElementKind::One)?;
    g.add("k", ElementKind::C(CLaw::Effort("mu_F - k_o / q^3".into())))?;
    g.add("b", ElementKind::resistance("b_o"))?;
    g.bond("sum", "j")?;
    g.bond("j", "k")?;
    g.bond("j", "b")?;
    let mut c = Component::new(g);
    for (a, u) in AXES.iter().zip(&unit) {
        let mtf = format!("f{a}");
        let g = c.body_mut();
        g.add(&mtf, ElementKind::mtf(format!("-({u})")))?;
        g.bond(&mtf, "sum")?;
        c.port(&format!("follower_{a}"), &mtf, Power::In)?;
    }
    if v.iter().any(|v| v.abs() > 0.0) {
        let g = c.body_mut();
        let flow = format!(
            "({}) * ({:?}) + ({}) * ({:?})",
            unit[0], v[0], unit[1], v[1]
        );
        g.add("p", ElementKind::msf(flow))?;
        g.bond("p", "sum")?;
    }
    Ok(Arc::new(c))
}

/// An expression force law as a component: modulated effort sources `x`, `y`
/// (ports of the same names, out to the robot) with the law's `fx`, `fy`,
/// whose `x`, `y`, `vx`, `vy` are signal ports. Also returns the formation's
/// parameters (of `parameters`) the law uses, which the component declares
/// for each instance to bind.
pub(super) fn force_law(
    law: &ForceLaw,
    parameters: &[(String, f64)],
) -> Result<(Arc<Component>, Vec<String>)> {
    const SIGNALS: [&str; 4] = ["x", "y", "vx", "vy"];
    let mut g = BondGraph::new(&format!("force_{}", law.name));
    for s in SIGNALS {
        g.input(s, None)?;
    }
    let parse = |g: &mut BondGraph, axis: &'static str, text: &str| -> Result<ExprId> {
        let at_law = |e| Error::ForceLaw {
            name: law.name.clone(),
            axis,
            error: Box::new(e),
        };
        g.arena_mut()
            .parse(text, &mut |a, n| {
                if n == "t" {
                    Some(a.time())
                } else if SIGNALS.contains(&n) {
                    Some(a.symbol(SymbolKind::Input, n))
                } else {
                    parameters
                        .iter()
                        .any(|(p, _)| p == n)
                        .then(|| a.symbol(SymbolKind::Parameter, n))
                }
            })
            .map_err(at_law)
    };
    let forces = [parse(&mut g, "fx", &law.fx)?, parse(&mut g, "fy", &law.fy)?];
    let used: Vec<String> = parameters
        .iter()
        .filter(|(p, _)| g.arena().lookup_symbol(SymbolKind::Parameter, p).is_some())
        .map(|(p, _)| p.clone())
        .collect();
    for (p, value) in parameters.iter().filter(|(p, _)| used.contains(p)) {
        g.parameter(p, *value)?;
    }
    for (a, e) in AXES.iter().zip(forces) {
        g.add(a, ElementKind::mse(e))?;
    }
    Ok((Arc::new(sources(g)?), used))
}

/// A field force as a component: the external functions `NAME_fx`, `NAME_fy`
/// of the position, with their partials `NAME_fx_x`, …, in modulated effort
/// sources `x`, `y` (ports of the same names), the position the signal ports
/// `x`, `y`.
pub(super) fn field(field: &FieldForce) -> Result<Arc<Component>> {
    let name = &field.name;
    let mut g = BondGraph::new(&format!("field_{name}"));
    g.input("x", None)?;
    g.input("y", None)?;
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
    for a in AXES {
        g.add(a, ElementKind::mse(format!("{name}_f{a}(x, y)")))?;
    }
    Ok(Arc::new(sources(g)?))
}

/// A body whose sources `x`, `y` are its ports, out to a robot's junctions.
fn sources(g: BondGraph) -> Result<Component> {
    let mut c = Component::new(g);
    for a in AXES {
        c.port(a, a, Power::Out)?;
    }
    Ok(c)
}
