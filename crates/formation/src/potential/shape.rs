//! Regions of the plane that become Dirichlet nodes: rectangles, discs, polygons.

use crate::check::finite_setting;
use crate::{Error, Result};

/// A closed region of the plane. A node belongs to it when it lies inside or on the
/// boundary.
///
/// Rectangles and discs test their inequalities exactly (`x0 ≤ x ≤ x1`,
/// `(x − c)² + (y − c)² ≤ r²`), the same floating-point tests as the numpy reference
/// problem; polygons count a point within `1e-12` of the polygon's size from an edge as
/// on the boundary.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Axis-aligned rectangle `[min[0], max[0]] × [min[1], max[1]]`.
    Rect {
        /// Lower-left corner.
        min: [f64; 2],
        /// Upper-right corner.
        max: [f64; 2],
    },
    /// Disc.
    Disc {
        /// Centre.
        center: [f64; 2],
        /// Radius.
        radius: f64,
    },
    /// Simple or self-intersecting polygon (even–odd rule), vertices in order, the
    /// last one joined to the first.
    Polygon(Vec<[f64; 2]>),
}

impl Shape {
    /// The rectangle `[x0, x1] × [y0, y1]`.
    pub fn rect(x: [f64; 2], y: [f64; 2]) -> Self {
        Self::Rect {
            min: [x[0], y[0]],
            max: [x[1], y[1]],
        }
    }
    /// The square of half-width `half` centred at `center`.
    pub fn square(center: [f64; 2], half: f64) -> Self {
        Self::rect(
            [center[0] - half, center[0] + half],
            [center[1] - half, center[1] + half],
        )
    }
    /// The disc of `radius` around `center`.
    pub fn disc(center: [f64; 2], radius: f64) -> Self {
        Self::Disc { center, radius }
    }

    /// Checks that the shape is a proper region: finite coordinates, `min ≤ max`,
    /// radius ≥ 0, at least three polygon vertices.
    ///
    /// # Errors
    /// [`Error::BadFieldSetting`] naming the offending quantity.
    pub fn validate(&self) -> Result<()> {
        let finite = finite_setting;
        match self {
            Self::Rect { min, max } => {
                for v in min.iter().chain(max) {
                    finite("rectangle corner", *v)?;
                }
                for a in 0..2 {
                    if max[a] < min[a] {
                        return Err(Error::BadFieldSetting {
                            name: "rectangle extent",
                            value: max[a] - min[a],
                        });
                    }
                }
            }
            Self::Disc { center, radius } => {
                finite("disc centre", center[0])?;
                finite("disc centre", center[1])?;
                finite("disc radius", *radius)?;
                if *radius < 0.0 {
                    return Err(Error::BadFieldSetting {
                        name: "disc radius",
                        value: *radius,
                    });
                }
            }
            Self::Polygon(v) => {
                if v.len() < 3 {
                    return Err(Error::BadFieldSetting {
                        name: "polygon vertex count",
                        value: v.len() as f64,
                    });
                }
                for p in v {
                    finite("polygon vertex", p[0])?;
                    finite("polygon vertex", p[1])?;
                }
            }
        }
        Ok(())
    }

    /// Whether `p` lies inside or on the boundary.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        match self {
            Self::Rect { min, max } => {
                p[0] >= min[0] && p[0] <= max[0] && p[1] >= min[1] && p[1] <= max[1]
            }
            Self::Disc { center, radius } => {
                let (dx, dy) = (p[0] - center[0], p[1] - center[1]);
                dx * dx + dy * dy <= radius * radius
            }
            Self::Polygon(v) => polygon_contains(v, p),
        }
    }
}

/// Even–odd crossing test, with points on (or within round-off of) an edge inside.
fn polygon_contains(v: &[[f64; 2]], p: [f64; 2]) -> bool {
    let size = v
        .iter()
        .flat_map(|q| [(q[0] - v[0][0]).abs(), (q[1] - v[0][1]).abs()])
        .fold(0.0, f64::max);
    let eps = 1e-12 * size;
    let mut inside = false;
    for (k, a) in v.iter().enumerate() {
        let b = v[(k + 1) % v.len()];
        if segment_distance(*a, b, p) <= eps {
            return true;
        }
        // Does the horizontal ray to the right of p cross edge a–b?
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from `p` to the segment `a–b`.
fn segment_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
    let (px, py) = (p[0] - a[0], p[1] - a[1]);
    let len2 = ex * ex + ey * ey;
    let t = if len2 > 0.0 {
        ((px * ex + py * ey) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (px - t * ex).hypot(py - t * ey)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rect_and_disc_are_closed() {
        let r = Shape::rect([3.0, 4.0], [3.0, 4.0]);
        assert!(r.contains([3.0, 4.0]) && r.contains([3.5, 3.5]));
        assert!(!r.contains([2.999, 3.5]));
        let d = Shape::disc([0.0, 0.0], 1.0);
        assert!(d.contains([0.6, 0.8]) && d.contains([1.0, 0.0]));
        assert!(!d.contains([0.8, 0.7]));
    }

    #[test]
    fn polygon_inside_boundary_outside() {
        // An L-shaped polygon.
        let l = Shape::Polygon(vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ]);
        assert!(l.contains([0.5, 0.5]) && l.contains([0.5, 1.5]) && l.contains([1.5, 0.5]));
        assert!(!l.contains([1.5, 1.5]) && !l.contains([-0.1, 0.5]) && !l.contains([2.5, 0.5]));
        // Vertices and edges, including the reflex corner.
        for p in [
            [0.0, 0.0],
            [1.0, 1.0],
            [1.5, 1.0],
            [1.0, 1.7],
            [0.0, 1.0],
            [2.0, 0.3],
        ] {
            assert!(l.contains(p), "{p:?}");
        }
        // On the line of an edge but beyond its end.
        assert!(!l.contains([3.0, 0.0]));
    }

    #[test]
    fn validation() {
        assert!(
            Shape::Polygon(vec![[0.0, 0.0], [1.0, 0.0]])
                .validate()
                .is_err()
        );
        assert!(Shape::disc([0.0, 0.0], -1.0).validate().is_err());
        assert!(Shape::disc([f64::NAN, 0.0], 1.0).validate().is_err());
        assert!(Shape::rect([1.0, 0.0], [0.0, 1.0]).validate().is_err());
        assert!(Shape::square([3.5, 3.5], 0.5).validate().is_ok());
    }
}
