//! Desired trajectories of the leader, as expressions of time.
//!
//! A trajectory is written once, as expression text for q_d(t), q̇_d(t) and q̈_d(t)
//! per axis; the bond graph uses the text, and numeric evaluation (tracking errors,
//! plots) compiles the same text, so the two can never disagree.
//!
//! Minimum-jerk segments use σ(s) = 10s³ − 15s⁴ + 6s⁵ with s = t/T clamped to
//! [0, 1]; σ′ and σ″ vanish at both ends, so the clamped expressions are exact
//! derivatives everywhere.

use serde::{Deserialize, Serialize};

use bondgraph::symbolic::{Arena, Backend, ExprId, Tape};

use crate::check::{finite_point, positive};
use crate::error::{Error, Result};

/// A desired path for the leader.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Trajectory {
    /// Stay at one point.
    Constant {
        /// The point.
        point: [f64; 2],
    },
    /// From `from` to `to` with a minimum-jerk time law per axis, the x axis
    /// taking `durations[0]` and the y axis `durations[1]` seconds.
    MinimumJerk {
        /// Start.
        from: [f64; 2],
        /// End.
        to: [f64; 2],
        /// Duration per axis.
        durations: [f64; 2],
    },
    /// Through `points` in turn, one minimum-jerk segment (both axes together)
    /// of `durations[k]` seconds from point k to point k + 1, stopping at each.
    Polyline {
        /// The vertices, at least two.
        points: Vec<[f64; 2]>,
        /// One duration per segment.
        durations: Vec<f64>,
    },
}

/// The expression texts of one axis: position, velocity, acceleration.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisLaw {
    /// q_d(t).
    pub position: String,
    /// q̇_d(t).
    pub velocity: String,
    /// q̈_d(t).
    pub acceleration: String,
}

/// One minimum-jerk move of `delta` over [start, start + duration].
fn segment(delta: f64, start: f64, duration: f64) -> [String; 3] {
    let s = format!("min(max((t - {start}) / {duration}, 0), 1)");
    [
        format!("{delta} * {s}^3 * (10 - 15 * {s} + 6 * {s}^2)"),
        format!("{} * {s}^2 * (1 - {s})^2", 30.0 * delta / duration),
        format!(
            "{} * {s} * (1 - {s}) * (1 - 2 * {s})",
            60.0 * delta / (duration * duration)
        ),
    ]
}

impl Trajectory {
    /// Checks durations and point counts.
    ///
    /// # Errors
    /// [`Error::BadValue`] for a non-positive duration or a polyline with fewer
    /// than two points or a duration count that does not match.
    pub fn validate(&self) -> Result<()> {
        match self {
            Trajectory::Constant { point } => finite_point("desired point", "point", *point),
            Trajectory::MinimumJerk {
                from,
                to,
                durations,
            } => {
                finite_point("start of the path", "from", *from)?;
                finite_point("end of the path", "to", *to)?;
                positive("duration of the x axis", "durations", durations[0])?;
                positive("duration of the y axis", "durations", durations[1])
            }
            Trajectory::Polyline { points, durations } => {
                if points.len() < 2 || durations.len() != points.len() - 1 {
                    return Err(Error::BadValue {
                        what: "number of polyline segments".into(),
                        field: "durations",
                        expected: "one duration per pair of consecutive points",
                        value: durations.len() as f64,
                    });
                }
                for &p in points {
                    finite_point("point of the path", "points", p)?;
                }
                durations
                    .iter()
                    .try_for_each(|&d| positive("segment duration", "durations", d))
            }
        }
    }

    /// The laws of both axes as expression text in `t`.
    pub fn laws(&self) -> [AxisLaw; 2] {
        let axis = |k: usize| -> AxisLaw {
            let (start, moves): (f64, Vec<[String; 3]>) = match self {
                Trajectory::Constant { point } => (point[k], vec![]),
                Trajectory::MinimumJerk {
                    from,
                    to,
                    durations,
                } => (from[k], vec![segment(to[k] - from[k], 0.0, durations[k])]),
                Trajectory::Polyline { points, durations } => {
                    let mut t0 = 0.0;
                    let mut moves = Vec::new();
                    for (w, d) in points.windows(2).zip(durations) {
                        moves.push(segment(w[1][k] - w[0][k], t0, *d));
                        t0 += d;
                    }
                    (points[0][k], moves)
                }
            };
            let join = |i: usize, first: String| {
                moves
                    .iter()
                    .fold(first, |acc, m| format!("{acc} + {}", m[i]))
            };
            AxisLaw {
                position: join(0, format!("{start}")),
                velocity: join(1, "0".into()),
                acceleration: join(2, "0".into()),
            }
        };
        [axis(0), axis(1)]
    }

    /// Compiles the laws for numeric evaluation.
    pub fn compile(&self) -> Result<CompiledTrajectory> {
        let mut arena = Arena::new();
        let laws = self.laws();
        let mut roots: Vec<ExprId> = Vec::new();
        for law in &laws {
            for text in [&law.position, &law.velocity, &law.acceleration] {
                let e = arena.parse(text, &mut |a, n| (n == "t").then(|| a.time()))?;
                roots.push(e);
            }
        }
        let t = arena.time();
        // Evaluated at output times only: not worth generating code for.
        let tape = Tape::compile_with(&arena, &roots, &[t], Backend::Interpreter)?;
        let work = tape.new_work();
        Ok(CompiledTrajectory { tape, work })
    }
}

/// Numeric evaluation of a trajectory.
#[derive(Debug, Clone)]
pub struct CompiledTrajectory {
    tape: Tape,
    work: Vec<f64>,
}

/// Desired position, velocity and acceleration at one time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesiredState {
    /// q_d.
    pub position: [f64; 2],
    /// q̇_d.
    pub velocity: [f64; 2],
    /// q̈_d.
    pub acceleration: [f64; 2],
}

impl CompiledTrajectory {
    /// The desired state at time `t`.
    pub fn at(&mut self, t: f64) -> DesiredState {
        let mut out = [0.0; 6];
        self.tape.eval(&[t], &mut out, &mut self.work);
        DesiredState {
            position: [out[0], out[3]],
            velocity: [out[1], out[4]],
            acceleration: [out[2], out[5]],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// σ and its derivatives written directly, to check the expression text.
    fn sigma(s: f64) -> [f64; 3] {
        let s = s.clamp(0.0, 1.0);
        [
            10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5),
            30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4),
            60.0 * s - 180.0 * s * s + 120.0 * s.powi(3),
        ]
    }

    #[test]
    fn minimum_jerk_matches_the_polynomial() {
        let path = Trajectory::MinimumJerk {
            from: [1.0, 1.0],
            to: [9.0, 9.0],
            durations: [16.0, 20.0],
        };
        let mut c = path.compile().unwrap();
        for i in 0..=250 {
            let t = i as f64 * 0.1;
            let d = c.at(t);
            for (k, duration) in [16.0, 20.0].iter().enumerate() {
                let inside = t < *duration;
                let sg = sigma(t / duration);
                let expect = [
                    1.0 + 8.0 * sg[0],
                    if inside { 8.0 * sg[1] / duration } else { 0.0 },
                    if inside {
                        8.0 * sg[2] / (duration * duration)
                    } else {
                        0.0
                    },
                ];
                let got = [d.position[k], d.velocity[k], d.acceleration[k]];
                for (g, e) in got.iter().zip(expect) {
                    assert!(
                        (g - e).abs() < 1e-12,
                        "t = {t}, axis {k}: {got:?} vs {expect:?}"
                    );
                }
            }
        }
        let end = c.at(30.0).position;
        assert!(
            (end[0] - 9.0).abs() < 1e-12 && (end[1] - 9.0).abs() < 1e-12,
            "{end:?}"
        );
    }

    #[test]
    fn polyline_stops_at_every_vertex() {
        let path = Trajectory::Polyline {
            points: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 3.0]],
            durations: vec![4.0, 6.0],
        };
        path.validate().unwrap();
        let mut c = path.compile().unwrap();
        for (t, p) in [
            (0.0, [0.0, 0.0]),
            (4.0, [2.0, 0.0]),
            (10.0, [2.0, 3.0]),
            (12.0, [2.0, 3.0]),
        ] {
            let d = c.at(t);
            assert!(
                (d.position[0] - p[0]).abs() < 1e-12 && (d.position[1] - p[1]).abs() < 1e-12,
                "{t}: {d:?}"
            );
            assert!(d.velocity[0].abs() < 1e-12 && d.velocity[1].abs() < 1e-12);
        }
        // Halfway through the second segment: x stays, y is halfway.
        let d = c.at(7.0);
        assert!((d.position[1] - 1.5).abs() < 1e-12);
        let bad = Trajectory::Polyline {
            points: vec![[0.0, 0.0]],
            durations: vec![],
        };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn velocity_is_the_derivative_of_position() {
        let path = Trajectory::MinimumJerk {
            from: [0.0, 2.0],
            to: [3.0, -1.0],
            durations: [5.0, 7.0],
        };
        let mut c = path.compile().unwrap();
        let h = 1e-6;
        for i in 1..80 {
            let t = i as f64 * 0.1;
            let (a, b, d) = (c.at(t + h), c.at(t - h), c.at(t));
            for k in 0..2 {
                let fd = (a.position[k] - b.position[k]) / (2.0 * h);
                assert!((fd - d.velocity[k]).abs() < 1e-6);
                let fd2 = (a.velocity[k] - b.velocity[k]) / (2.0 * h);
                assert!((fd2 - d.acceleration[k]).abs() < 1e-5);
            }
        }
    }
}
