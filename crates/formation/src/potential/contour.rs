//! Contour lines of values on a lattice, by marching squares.

use super::lattice::Lattice;

/// Marching squares: the segments where the node values `values` cross `level`,
/// cell by cell, each crossing placed by linear interpolation along the cell's
/// edge. A cell crossed on two edges gives one segment, a saddle cell (crossed on
/// all four) two. Segments are `[start, end]` in workspace coordinates, in no
/// particular direction, and are not joined into polylines.
///
/// # Panics
/// When `values` has fewer entries than the lattice has nodes (they are indexed
/// as [`Lattice::index`] says).
pub fn contour(lattice: &Lattice, values: &[f64], level: f64) -> Vec<[[f64; 2]; 2]> {
    assert!(
        values.len() >= lattice.len(),
        "{} values for a lattice of {} nodes",
        values.len(),
        lattice.len()
    );
    let mut segments = Vec::new();
    for i in 0..lattice.nx() - 1 {
        for j in 0..lattice.ny() - 1 {
            // Corners counter-clockwise from (i, j).
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let mut crossings = Vec::with_capacity(4);
            for k in 0..4 {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                let (va, vb) = (
                    values[lattice.index(a.0, a.1)],
                    values[lattice.index(b.0, b.1)],
                );
                if (va < level) != (vb < level) {
                    let w = (level - va) / (vb - va);
                    let (pa, pb) = (lattice.node(a.0, a.1), lattice.node(b.0, b.1));
                    crossings.push([pa[0] + w * (pb[0] - pa[0]), pa[1] + w * (pb[1] - pa[1])]);
                }
            }
            for pair in crossings.chunks_exact(2) {
                segments.push([pair[0], pair[1]]);
            }
        }
    }
    segments
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_field_has_straight_contours_and_a_saddle_cell_two_segments() {
        // φ = x on [0, 2] × [0, 2]: the level 0.5 is the line x = 0.5, one segment
        // per cell of the first column, together spanning the height.
        let l = Lattice::new([0.0, 2.0], [0.0, 2.0], 3, 3).unwrap();
        let x: Vec<f64> = (0..l.len())
            .map(|k| l.node_of(k))
            .map(|[i, j]| l.node(i, j)[0])
            .collect();
        let segments = contour(&l, &x, 0.5);
        assert_eq!(segments.len(), 2);
        let mut height = 0.0;
        for [a, b] in &segments {
            assert!(
                (a[0] - 0.5).abs() < 1e-12 && (b[0] - 0.5).abs() < 1e-12,
                "{a:?} {b:?}"
            );
            height += (b[1] - a[1]).abs();
        }
        assert!((height - 2.0).abs() < 1e-12);
        // Levels outside the values cross nothing.
        assert!(contour(&l, &x, 3.0).is_empty());
        assert!(contour(&l, &x, -1.0).is_empty());
        // A checkerboard cell: high on one diagonal, low on the other.
        let mut v = vec![0.0; l.len()];
        v[l.index(0, 0)] = 1.0;
        v[l.index(1, 1)] = 1.0;
        let saddle: Vec<_> = contour(&l, &v, 0.5)
            .into_iter()
            .filter(|[a, b]| a[0].max(b[0]) <= 1.0 && a[1].max(b[1]) <= 1.0)
            .collect();
        assert_eq!(saddle.len(), 2, "{saddle:?}");
        for [a, b] in saddle {
            // Each segment cuts off a corner: its ends lie on two adjacent edges, at
            // their midpoints.
            for p in [a, b] {
                assert!(p.iter().any(|c| (c - 0.5).abs() < 1e-12), "{p:?}");
            }
        }
    }
}
