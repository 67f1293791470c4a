//! The two interpolants of a potential field: bicubic Hermite reproduces
//! quadratics with their derivatives, is C¹ across cell edges where bilinear is
//! not, gives the force laws exact Jacobians; and what every field does outside
//! its workspace (the force at the nearest point of the border).

// Clamping copies values: equal bits are the claim.
#![allow(clippy::float_cmp)]

use std::sync::Arc;

use formation::potential::{
    EnergyGradient, Field, ForceLaw, Grid, Interpolation, Multigrid, SaturatedGradient, Shape,
    Solver, Stop,
};

const BOTH: [Interpolation; 2] = [Interpolation::Bilinear, Interpolation::Hermite];

/// A xorshift stream of uniform numbers in [0, 1).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Strategy 2's field (border and square high, goal low) on the 10 m workspace.
fn navigation_field(n: usize, interpolation: Interpolation) -> Arc<Field> {
    let mut g = Grid::new([0.0, 10.0], [0.0, 10.0], n, n).unwrap();
    g.fix_border(1.0).unwrap();
    g.fix_shape(&Shape::rect([3.0, 4.0], [3.0, 4.0]), 1.0)
        .unwrap();
    g.fix_nearest([9.0, 9.0], 0.0).unwrap();
    g.fill_free(1.0).unwrap();
    g.solve(
        Solver::Multigrid(Multigrid::default()),
        Stop::residual(1e-12),
    )
    .unwrap();
    Arc::new(Field::with_interpolation(&g, interpolation))
}

#[test]
fn hermite_reproduces_a_quadratic_and_its_gradient_exactly() {
    // The node differences of a quadratic are exact (first and second), so the
    // Hermite patches hold exactly φ and ∇φ, and their derivatives the Hessian.
    let [a, b, c, d, e] = [0.7, -1.3, 0.45, 2.0, -0.6];
    let phi = |x: f64, y: f64| a * x * x + b * x * y + c * y * y + d * x + e * y + 0.25;
    let grad = |x: f64, y: f64| [2.0 * a * x + b * y + d, b * x + 2.0 * c * y + e];
    let hessian = [[2.0 * a, b], [b, 2.0 * c]];
    let mut g = Grid::new([-1.0, 2.0], [0.5, 2.5], 11, 8).unwrap();
    g.fix_where(|_, _| true, |p| phi(p[0], p[1])).unwrap();
    let field = Field::with_interpolation(&g, Interpolation::Hermite);
    assert_eq!(field.interpolation(), Interpolation::Hermite);
    let mut u = uniform(0x9e37_79b9_7f4a_7c15);
    for _ in 0..300 {
        let p = [-1.0 + 3.0 * u(), 0.5 + 2.0 * u()];
        let jet = field.value_jet(p);
        let exact = grad(p[0], p[1]);
        assert!((jet.value - phi(p[0], p[1])).abs() < 1e-12, "{p:?}");
        assert!((jet.dx - exact[0]).abs() < 1e-11 && (jet.dy - exact[1]).abs() < 1e-11);
        for (r, g) in field.gradient_jets(p).iter().enumerate() {
            assert!((g.value - exact[r]).abs() < 1e-11, "{p:?}");
            assert!((g.dx - hessian[r][0]).abs() < 1e-9 && (g.dy - hessian[r][1]).abs() < 1e-9);
        }
    }
}

/// The largest jump of the gradient's Jacobian across the cell edges crossed by
/// a horizontal and a vertical line through the free space (edges 10 to 39 of a
/// 50-node grid), relative to its
/// largest entry there.
fn relative_jacobian_jump(field: &Field) -> f64 {
    let h = field.lattice().spacing()[0];
    let eps = 1e-9 * h;
    let jacobian = |p: [f64; 2]| {
        let [gx, gy] = field.gradient_jets(p);
        [gx.dx, gx.dy, gy.dx, gy.dy]
    };
    let (mut jump, mut size) = (0.0f64, 0.0f64);
    for k in 10..40 {
        let edge = k as f64 * h;
        for (below, above) in [
            ([edge - eps, 6.3], [edge + eps, 6.3]),
            ([1.7, edge - eps], [1.7, edge + eps]),
        ] {
            let (a, b) = (jacobian(below), jacobian(above));
            for (x, y) in a.iter().zip(&b) {
                jump = jump.max((x - y).abs());
                size = size.max(x.abs());
            }
        }
    }
    jump / size
}

#[test]
fn hermite_is_c1_across_cell_edges_where_bilinear_is_not() {
    let hermite = navigation_field(50, Interpolation::Hermite);
    let bilinear = navigation_field(50, Interpolation::Bilinear);
    let (smooth, kinked) = (
        relative_jacobian_jump(&hermite),
        relative_jacobian_jump(&bilinear),
    );
    assert!(smooth < 1e-6, "Hermite's Jacobian jumps by {smooth}");
    assert!(kinked > 1e-2, "bilinear's Jacobian jumps by only {kinked}");
}

#[test]
fn hermite_force_laws_have_exact_jacobians() {
    for (field, law) in [
        {
            let f = navigation_field(40, Interpolation::Hermite);
            let law: Box<dyn ForceLaw> =
                Box::new(SaturatedGradient::new(Arc::clone(&f), 1e5, 10.0).unwrap());
            (f, law)
        },
        {
            let f = navigation_field(40, Interpolation::Hermite);
            let law: Box<dyn ForceLaw> =
                Box::new(EnergyGradient::new(Arc::clone(&f), 1000.0).unwrap());
            (f, law)
        },
    ] {
        let h = field.lattice().spacing()[0];
        let mut u = uniform(0x2545_f491_4f6c_dd1d);
        for _ in 0..200 {
            // Anywhere, cell edges included: the Jacobian is continuous there.
            let p = [0.3 + 9.4 * u(), 0.3 + 9.4 * u()];
            let jet = law.eval(p);
            let eps = 1e-6 * h;
            for c in 0..2 {
                let (mut a, mut b) = (p, p);
                a[c] += eps;
                b[c] -= eps;
                let (fa, fb) = (law.eval(a).force, law.eval(b).force);
                for r in 0..2 {
                    let fd = (fa[r] - fb[r]) / (2.0 * eps);
                    let an = jet.jacobian[r][c];
                    let scale = jet
                        .jacobian
                        .iter()
                        .flatten()
                        .fold(1e-3, |m, v| v.abs().max(m));
                    assert!(
                        (fd - an).abs() <= 1e-5 * scale,
                        "∂F{r}/∂x{c} at {p:?}: {fd} vs {an}"
                    );
                }
            }
        }
    }
}

#[test]
fn outside_the_workspace_the_force_is_the_force_at_the_nearest_border_point() {
    for interpolation in BOTH {
        let field = navigation_field(40, interpolation);
        let law = SaturatedGradient::new(Arc::clone(&field), 1e5, 10.0).unwrap();
        let mut u = uniform(0x1234_5678_9abc_def1);
        for _ in 0..100 {
            // Up to 3 m beyond any side or corner.
            let p = [-3.0 + 16.0 * u(), -3.0 + 16.0 * u()];
            let nearest = [p[0].clamp(0.0, 10.0), p[1].clamp(0.0, 10.0)];
            let (outside, border) = (law.eval(p), law.eval(nearest));
            assert_eq!(outside.force, border.force, "{p:?} ({interpolation:?})");
            for c in 0..2 {
                let clamped = !(0.0..=10.0).contains(&p[c]);
                for r in 0..2 {
                    let expected = if clamped { 0.0 } else { border.jacobian[r][c] };
                    assert_eq!(outside.jacobian[r][c], expected, "{p:?}, column {c}");
                }
            }
        }
        // On the border the field pushes back in: the force on the left edge points
        // right, on the top edge down (φ = 1 there, lower inside).
        assert!(law.eval([-2.0, 5.0]).force[0] > 0.0);
        assert!(law.eval([5.0, 12.7]).force[1] < 0.0);
    }
}
