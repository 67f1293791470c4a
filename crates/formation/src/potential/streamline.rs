//! Field lines: streamlines of −∇φ, the paths a robot on pure gradient descent takes.

use super::field::Field;
use crate::check::positive_setting;
use crate::{Error, Result};

/// Why a field line ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineEnd {
    /// The nearest node is a Dirichlet node holding the field's lowest fixed value
    /// (the goal).
    Goal {
        /// That node `(i, j)`.
        node: [usize; 2],
    },
    /// The nearest node is another Dirichlet node (an obstacle, the border).
    Fixed {
        /// That node `(i, j)`.
        node: [usize; 2],
        /// Its value.
        value: f64,
    },
    /// The gradient vanished to round-off or reversed within one step (a saddle point
    /// or a minimum of the interpolant).
    Stall,
    /// The next step would have left the workspace; the last point is on the border.
    Border,
    /// The line reached the length asked for.
    MaxLength,
}

/// A polyline along −∇φ.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldLine {
    /// Points from the start on, `step` apart along the line (the last step may be
    /// shorter).
    pub points: Vec<[f64; 2]>,
    /// Length of the polyline.
    pub length: f64,
    /// Why it ended.
    pub end: LineEnd,
}

/// A combined RK4 direction shorter than this (the stage directions are unit vectors)
/// means the direction turned round within the step.
const REVERSAL: f64 = 0.5;

impl Field {
    /// The streamline of −∇φ from `start`: classical RK4 with step `step` on the
    /// normalised interpolated gradient (the combined direction normalised again, so
    /// each step advances exactly `step` along the polyline). It stops at a Dirichlet node (the goal, an obstacle, the border), at a
    /// stall, at the workspace border or after `max_len`. Take `step` below the grid
    /// spacing so that a line cannot jump over a one-node goal.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] when `step` or `max_len` is not finite and positive;
    /// [`Error::PointOutsideWorkspace`] when `start` is outside the workspace.
    pub fn field_line(&self, start: [f64; 2], step: f64, max_len: f64) -> Result<FieldLine> {
        positive_setting("field-line step", step)?;
        positive_setting("field-line length", max_len)?;
        let l = self.lattice();
        if !l.contains(start) {
            return Err(Error::PointOutsideWorkspace {
                x: start[0],
                y: start[1],
            });
        }
        let mut line = FieldLine {
            points: vec![start],
            length: 0.0,
            end: LineEnd::MaxLength,
        };
        let mut p = start;
        loop {
            if let Some(end) = self.dirichlet_end(p) {
                line.end = end;
                return Ok(line);
            }
            let h = step.min(max_len - line.length);
            if h <= 1e-12 * max_len {
                return Ok(line);
            }
            let Some(dir) = self.rk4_direction(p, h) else {
                line.end = LineEnd::Stall;
                return Ok(line);
            };
            let next = [p[0] + h * dir[0], p[1] + h * dir[1]];
            if !l.contains(next) {
                let [[x0, x1], [y0, y1]] = l.bounds();
                let last = [next[0].clamp(x0, x1), next[1].clamp(y0, y1)];
                line.length += (last[0] - p[0]).hypot(last[1] - p[1]);
                line.points.push(last);
                line.end = LineEnd::Border;
                return Ok(line);
            }
            // The direction is a unit vector: the step is `h` long (counting it so,
            // rather than measuring it, also ends lines shorter than round-off).
            line.length += h;
            line.points.push(next);
            p = next;
        }
    }

    /// [`Field::field_line`] from each of `starts`.
    ///
    /// # Errors
    /// As [`Field::field_line`], for the first start that fails.
    pub fn field_lines(
        &self,
        starts: &[[f64; 2]],
        step: f64,
        max_len: f64,
    ) -> Result<Vec<FieldLine>> {
        starts
            .iter()
            .map(|s| self.field_line(*s, step, max_len))
            .collect()
    }

    /// The end reason when the node nearest to `p` is a Dirichlet node.
    fn dirichlet_end(&self, p: [f64; 2]) -> Option<LineEnd> {
        let [i, j] = self.lattice().nearest(p)?;
        if !self.is_fixed(i, j) {
            return None;
        }
        let value = self.values()[self.lattice().index(i, j)];
        Some(if value <= self.goal_value() {
            LineEnd::Goal { node: [i, j] }
        } else {
            LineEnd::Fixed {
                node: [i, j],
                value,
            }
        })
    }

    /// Unit descent direction at `p`, `None` where the gradient is round-off.
    fn descent(&self, p: [f64; 2]) -> Option<[f64; 2]> {
        let g = self.gradient(p);
        let norm = g[0].hypot(g[1]);
        (norm > self.stall_gradient()).then(|| [-g[0] / norm, -g[1] / norm])
    }

    /// The RK4 combination of unit directions over a step `h`, `None` on a stall.
    fn rk4_direction(&self, p: [f64; 2], h: f64) -> Option<[f64; 2]> {
        let at = |d: [f64; 2], s: f64| [p[0] + s * d[0], p[1] + s * d[1]];
        let k1 = self.descent(p)?;
        let k2 = self.descent(at(k1, 0.5 * h))?;
        let k3 = self.descent(at(k2, 0.5 * h))?;
        let k4 = self.descent(at(k3, h))?;
        let d = [
            (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0]) / 6.0,
            (k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1]) / 6.0,
        ];
        // Normalised, so that every step advances `h` along the polyline.
        let len = d[0].hypot(d[1]);
        (len >= REVERSAL).then(|| [d[0] / len, d[1] / len])
    }
}
