//! What a field scenario's robots do at the walls of its workspace: the first
//! time one leaves it, and the forces on it then — the links pulling it out
//! against the field's force, which strategy 2 caps at `F_max`.

use formation::field_spec::FieldLaw;
use formation::metrics::outside_distance;
use formation::run::Run;
use formation::topology::Coupling;

/// The moment a robot first leaves a field's workspace.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// The first output time with a robot outside.
    pub time: f64,
    /// The robot (the farthest out, if several cross at once).
    pub robot: String,
    /// Its position then.
    pub position: [f64; 2],
    /// Its speed then (m/s).
    pub speed: f64,
    /// |Σ e·(cos α, sin α)|: the net force of its links on it (eq. 3, 4, 9).
    pub link_force: f64,
    /// The largest |e| of any link of the formation then.
    pub largest_link_force: f64,
    /// The largest |e| of any link over the whole run.
    pub largest_link_force_ever: f64,
    /// The field's force on it then, as the law gives it.
    pub field_force: f64,
    /// `k_φ·|∇φ|` there: the force the field would exert without its cap.
    pub field_demand: f64,
    /// The cap `F_max` of a saturated law.
    pub max_force: Option<f64>,
}

/// The link force `e = k(l − l₀) + b·l̇` of link `(a, b)` at output `i`, and its
/// direction from `a` to `b` (eq. 4–6).
fn link_force(
    run: &Run,
    i: usize,
    (a, b): (usize, usize),
    k: f64,
    damping: f64,
    l0: f64,
) -> (f64, [f64; 2]) {
    let (p, v) = (&run.positions[i], &run.velocities[i]);
    let d = [p[b][0] - p[a][0], p[b][1] - p[a][1]];
    let l = d[0].hypot(d[1]);
    let dir = [d[0] / l, d[1] / l];
    let rate = dir[0] * (v[b][0] - v[a][0]) + dir[1] * (v[b][1] - v[a][1]);
    (k * (l - l0) + damping * rate, dir)
}

/// The first crossing of a run with a field, or none when every robot stays in
/// (or the run has no field).
///
/// # Errors
/// The topology's errors (none for a scenario that ran).
pub fn first_crossing(run: &Run) -> formation::Result<Option<Crossing>> {
    let (Some(spec), Some(solved)) = (&run.scenario.field, &run.field) else {
        return Ok(None);
    };
    let outside = |p: [f64; 2]| outside_distance(spec.workspace, p);
    let Some(i) = run
        .positions
        .iter()
        .position(|p| p.iter().any(|&q| outside(q) > 0.0))
    else {
        return Ok(None);
    };
    let p = &run.positions[i];
    let r = (0..p.len())
        .max_by(|&a, &b| outside(p[a]).total_cmp(&outside(p[b])))
        .expect("a robot is outside");
    let topology = run.scenario.topology()?;
    let links: Vec<_> = topology
        .links
        .iter()
        .zip(topology.link_indices()?)
        .collect();
    let ever = (0..run.times.len())
        .flat_map(|k| {
            links
                .iter()
                .map(move |(l, ends)| link_force(run, k, *ends, l.k, l.b, l.length).0.abs())
        })
        .fold(0.0, f64::max);
    let mut net = [0.0; 2];
    let mut largest: f64 = 0.0;
    for &(link, ends) in &links {
        let (e, dir) = link_force(run, i, ends, link.k, link.b, link.length);
        largest = largest.max(e.abs());
        // A power-coupled link pulls both its ends; a unidirectional one only its
        // follower (the first end).
        let sign = if ends.0 == r {
            1.0
        } else if ends.1 == r && link.coupling == Coupling::PowerCoupled {
            -1.0
        } else {
            0.0
        };
        net[0] += sign * e * dir[0];
        net[1] += sign * e * dir[1];
    }
    let g = solved.field.gradient(p[r]);
    let phi = solved.field.value(p[r]);
    let (gain, max_force) = match spec.law {
        FieldLaw::Saturated { gain, max_force } => (gain, Some(max_force)),
        FieldLaw::Energy { gain } => (gain * phi, None),
    };
    let demand = gain * g[0].hypot(g[1]);
    Ok(Some(Crossing {
        time: run.times[i],
        robot: run.robots[r].clone(),
        position: p[r],
        speed: run.velocities[i][r][0].hypot(run.velocities[i][r][1]),
        link_force: net[0].hypot(net[1]),
        largest_link_force: largest,
        largest_link_force_ever: ever,
        field_force: max_force.map_or(demand, |cap| demand.min(cap)),
        field_demand: demand,
        max_force,
    }))
}
