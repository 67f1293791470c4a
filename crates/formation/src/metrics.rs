//! What a run is judged by: tracking and goal errors, clearance to obstacles,
//! formation shape error, closest approach between robots, how far robots leave a
//! field's workspace.

use std::collections::BTreeSet;

use serde::Serialize;

use crate::error::Result;
use crate::formation::LeaderControl;
use crate::run::Run;
use crate::topology::Topology;

/// Distance within which the leader counts as at the goal, for `time_to_goal`.
pub const GOAL_RADIUS: f64 = 0.05;

/// A link stretched by more than this many times the longest natural length
/// means the formation has come apart.
pub const COME_APART: f64 = 10.0;

/// Time series and summary figures of a run.
#[derive(Debug, Clone, Serialize)]
pub struct Metrics {
    /// |q_d − q_leader| at every output time (empty without a trajectory).
    #[serde(skip)]
    pub tracking_error: Vec<f64>,
    /// Largest |l − l₀| over the links at every output time.
    #[serde(skip)]
    pub shape_error: Vec<f64>,
    /// Distance of the leader to the goal at the end.
    pub final_goal_error: f64,
    /// First time after which the leader stays within [`GOAL_RADIUS`] of the goal.
    pub time_to_goal: Option<f64>,
    /// Largest tracking error.
    pub max_tracking_error: Option<f64>,
    /// Tracking error at the end.
    pub final_tracking_error: Option<f64>,
    /// Least signed distance of any robot to any obstacle (negative inside).
    pub min_clearance: Option<f64>,
    /// Least clearance of each robot, in topology order.
    pub min_clearance_per_robot: Vec<Option<f64>>,
    /// Shape error at the end.
    pub final_shape_error: f64,
    /// Largest shape error.
    pub max_shape_error: f64,
    /// Closest approach between any two robots over the run (none for one robot).
    pub min_pair_distance: Option<f64>,
    /// Closest approach between any two robots at the end.
    pub final_min_pair_distance: Option<f64>,
    /// Largest distance of any robot outside the potential field's workspace over
    /// the run ([`outside_distance`]; 0 when every robot stays in, none without a
    /// field).
    pub max_outside_workspace: Option<f64>,
}

/// How far `p` lies outside the rectangle `[[x0, x1], [y0, y1]]`: the distance to
/// its nearest point, 0 inside or on the border.
pub fn outside_distance([[x0, x1], [y0, y1]]: [[f64; 2]; 2], p: [f64; 2]) -> f64 {
    let dx = (x0 - p[0]).max(p[0] - x1).max(0.0);
    let dy = (y0 - p[1]).max(p[1] - y1).max(0.0);
    dx.hypot(dy)
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// A key that orders finite floats as numbers (for a `BTreeSet`).
fn ordered(y: f64) -> u64 {
    let bits = y.to_bits();
    if bits >> 63 == 1 {
        !bits
    } else {
        bits | 1 << 63
    }
}

/// The least distance between two of `points` (none for fewer than two).
///
/// A plane sweep in x keeps the points within the best distance so far behind
/// the sweep line, ordered by y, and compares each new point only with those
/// within that distance in y: O(n log n), where comparing every pair would make
/// the metrics of a 5 000-robot run cost more than its simulation.
fn closest_pair(points: &[[f64; 2]]) -> Option<f64> {
    let mut by_x: Vec<usize> = (0..points.len()).collect();
    by_x.sort_by(|&a, &b| points[a][0].total_cmp(&points[b][0]));
    let mut near: BTreeSet<(u64, usize)> = BTreeSet::new();
    let mut best = f64::INFINITY;
    let mut behind = 0;
    for (ahead, &i) in by_x.iter().enumerate() {
        let [x, y] = points[i];
        while behind < ahead && points[by_x[behind]][0] < x - best {
            let j = by_x[behind];
            near.remove(&(ordered(points[j][1]), j));
            behind += 1;
        }
        let window = (ordered(y - best), 0)..=(ordered(y + best), usize::MAX);
        for &(_, j) in near.range(window) {
            best = best.min(distance(points[i], points[j]));
        }
        near.insert((ordered(y), i));
    }
    (points.len() > 1).then_some(best)
}

impl Metrics {
    /// Whether the formation came apart: at some output time a link of
    /// `topology` stretched by more than [`COME_APART`] times the longest natural
    /// length.
    pub fn came_apart(&self, topology: &Topology) -> bool {
        let longest = topology.links.iter().map(|l| l.length).fold(0.0, f64::max);
        longest > 0.0 && self.max_shape_error > COME_APART * longest
    }

    /// Computes the metrics of a run.
    ///
    /// # Errors
    /// When the scenario's trajectory cannot be compiled.
    pub fn of(run: &Run) -> Result<Metrics> {
        let s = &run.scenario;
        let topo = s.topology()?;
        let leader = topo.leader_index();
        let tracking_error: Vec<f64> = match &s.leader {
            LeaderControl::Tracking { trajectory, .. } => {
                let mut desired = trajectory.compile()?;
                run.times
                    .iter()
                    .zip(&run.positions)
                    .map(|(&t, p)| distance(desired.at(t).position, p[leader]))
                    .collect()
            }
            LeaderControl::Free => vec![],
        };
        let links: Vec<(usize, usize, f64)> = topo
            .links
            .iter()
            .zip(topo.link_indices()?)
            .map(|(l, (a, b))| (a, b, l.length))
            .collect();
        let shape_error: Vec<f64> = run
            .positions
            .iter()
            .map(|p| {
                links
                    .iter()
                    .map(|&(a, b, l0)| (distance(p[a], p[b]) - l0).abs())
                    .fold(0.0, f64::max)
            })
            .collect();
        let min_clearance_per_robot: Vec<Option<f64>> = (0..run.robots.len())
            .map(|r| {
                s.obstacles
                    .iter()
                    .flat_map(|o| {
                        run.times
                            .iter()
                            .zip(&run.positions)
                            .map(move |(&t, p)| o.clearance(p[r], t))
                    })
                    .reduce(f64::min)
            })
            .collect();
        let goal_error: Vec<f64> = run
            .positions
            .iter()
            .map(|p| distance(p[leader], s.goal))
            .collect();
        let last_outside = goal_error.iter().rposition(|&e| e > GOAL_RADIUS);
        let time_to_goal = match last_outside {
            None => run.times.first().copied(),
            Some(i) if i + 1 < run.times.len() => Some(run.times[i + 1]),
            Some(_) => None,
        };
        let last = run.positions.last().expect("a run has its initial point");
        Ok(Metrics {
            final_goal_error: *goal_error.last().expect("non-empty"),
            time_to_goal,
            max_tracking_error: tracking_error.iter().copied().reduce(f64::max),
            final_tracking_error: tracking_error.last().copied(),
            min_clearance: min_clearance_per_robot
                .iter()
                .flatten()
                .copied()
                .reduce(f64::min),
            min_clearance_per_robot,
            final_shape_error: *shape_error.last().expect("non-empty"),
            max_shape_error: shape_error.iter().copied().fold(0.0, f64::max),
            min_pair_distance: run
                .positions
                .iter()
                .filter_map(|p| closest_pair(p))
                .reduce(f64::min),
            final_min_pair_distance: closest_pair(last),
            max_outside_workspace: s.field.as_ref().map(|f| {
                run.positions
                    .iter()
                    .flatten()
                    .map(|&p| outside_distance(f.workspace, p))
                    .fold(0.0, f64::max)
            }),
            tracking_error,
            shape_error,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::{closest_pair, distance, outside_distance};

    #[test]
    #[allow(clippy::float_cmp, reason = "hand-computed distances, exact in binary")]
    fn distance_outside_a_rectangle() {
        let w = [[0.0, 10.0], [0.0, 10.0]];
        // Inside, on the border, beside an edge, beyond a corner (a 3-4-5 triangle).
        assert_eq!(outside_distance(w, [4.0, 9.5]), 0.0);
        assert_eq!(outside_distance(w, [10.0, 0.0]), 0.0);
        assert_eq!(outside_distance(w, [5.0, 12.75]), 2.75);
        assert_eq!(outside_distance(w, [-0.5, 3.0]), 0.5);
        assert_eq!(outside_distance(w, [13.0, -4.0]), 5.0);
        assert_eq!(
            outside_distance([[-2.0, -1.0], [1.0, 3.0]], [-1.0, 0.0]),
            1.0
        );
    }

    /// Every pair compared: the reference for the sweep.
    fn every_pair(p: &[[f64; 2]]) -> Option<f64> {
        let mut least = None;
        for i in 0..p.len() {
            for j in 0..i {
                let d = distance(p[i], p[j]);
                least = Some(least.map_or(d, |l: f64| l.min(d)));
            }
        }
        least
    }

    #[test]
    #[allow(
        clippy::float_cmp,
        reason = "both sides measure the same pair with the same function"
    )]
    fn the_sweep_finds_the_closest_pair() {
        // A small linear congruential generator keeps the test reproducible.
        let mut seed = 12_345_u64;
        let mut uniform = move || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (seed >> 11) as f64 / (1_u64 << 53) as f64 * 20.0 - 10.0
        };
        for n in [0, 1, 2, 3, 10, 200] {
            let p: Vec<[f64; 2]> = (0..n).map(|_| [uniform(), uniform()]).collect();
            assert_eq!(closest_pair(&p), every_pair(&p), "{n} random points");
        }
        // All on one vertical line, and with a repeated point.
        let line: Vec<[f64; 2]> = (0..50).map(|i| [1.0, f64::from(i * i) * 0.1]).collect();
        assert_eq!(closest_pair(&line), every_pair(&line));
        let mut twice = line.clone();
        twice.push(line[7]);
        assert_eq!(closest_pair(&twice), Some(0.0));
        // Negative and positive coordinates on either side of zero.
        let signs = [[-0.5, -0.25], [0.5, 0.25], [-0.1, 0.3], [0.2, -0.3]];
        assert_eq!(closest_pair(&signs), every_pair(&signs));
    }
}
