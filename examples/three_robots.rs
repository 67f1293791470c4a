//! Three robots held together by virtual springs and dampers, built in Rust:
//! derive the control force of one robot, print it, and check it against the
//! law written by hand.
//!
//! Run with `cargo run --example three_robots`.

#![allow(clippy::print_stdout)] // a program that shows its results

use formation::prelude::*;

/// Gains of every link: stiffness (N/m), damping (N·s/m), natural length (m).
const GAINS: Gains = Gains {
    k: 200.0,
    b: 20.0,
    length: 2.0,
};

/// The force that a spring-damper link pulls a robot at `own` (moving at
/// `own_v`) with, towards a partner at `other` (moving at `other_v`), when the
/// link is stretched by `stretch`: (k·stretch + b·l̇)·û, û pointing at the
/// partner and l̇ the rate the two move apart along it.
fn link_force(own: [f64; 2], own_v: [f64; 2], other: [f64; 2], other_v: [f64; 2]) -> [f64; 2] {
    let d = [other[0] - own[0], other[1] - own[1]];
    let l = d[0].hypot(d[1]);
    let u = [d[0] / l, d[1] / l];
    let rate = (other_v[0] - own_v[0]) * u[0] + (other_v[1] - own_v[1]) * u[1];
    let pull = GAINS.k * (l - GAINS.length) + GAINS.b * rate;
    [pull * u[0], pull * u[1]]
}

fn main() -> Result<()> {
    // A two-level pyramid: the leader R0, and R1 and R2 behind it. R1 and R2
    // each follow R0 (they feel the link, R0 does not) and share one link
    // between them (power-coupled: one force, acting on both).
    let topology = topology::pyramid(2, [0.0, 0.0], 0.0, GAINS.length, |_| GAINS);
    for link in &topology.links {
        println!(
            "link {} <- {} ({:?})",
            link.follower, link.partner, link.coupling
        );
    }
    let formation = Formation::new(topology).mass(1.5).friction(1.0);
    let eq = formation.equations()?;

    // The control force on R1 along x is the rate of its x-momentum.
    let ux = eq.rhs_of("p_R1_mx").expect("R1 has an x-momentum");
    let uy = eq.rhs_of("p_R1_my").expect("R1 has a y-momentum");
    println!("\nderived force on R1:\n  u_x = {}", eq.arena.to_text(ux));

    // A state away from rest: positions, velocities, and each link's spring
    // state at the stretch the positions give.
    let (m, friction) = (formation.mass, formation.friction);
    let q = [[0.3, -0.2], [-1.6, 1.4], [-2.1, -0.7]];
    let v = [[0.5, 0.1], [-0.2, 0.3], [0.4, -0.6]];
    let mut x = eq.initial_state();
    let mut set = |name: &str, value: f64| {
        let i = eq.state_index(name).expect("a state of the formation");
        x[i] = value;
    };
    for (r, (q, v)) in q.iter().zip(&v).enumerate() {
        set(&format!("q_R{r}_x"), q[0]);
        set(&format!("q_R{r}_y"), q[1]);
        set(&format!("p_R{r}_mx"), m * v[0]);
        set(&format!("p_R{r}_my"), m * v[1]);
    }
    for (follower, partner) in [(1, 0), (2, 0), (2, 1)] {
        let (a, b) = (q[follower], q[partner]);
        let stretch = (b[0] - a[0]).hypot(b[1] - a[1]) - GAINS.length;
        set(&format!("q_L_R{follower}_R{partner}_k"), stretch);
    }

    let derived = [
        eq.evaluate(ux, &x, &[], 0.0)?,
        eq.evaluate(uy, &x, &[], 0.0)?,
    ];
    let to_leader = link_force(q[1], v[1], q[0], v[0]);
    let to_neighbour = link_force(q[1], v[1], q[2], v[2]);
    let by_hand = [0, 1].map(|a| to_leader[a] + to_neighbour[a] - friction * v[1][a]);
    println!("\nat the test state:");
    println!("  derived  u = ({:.12}, {:.12})", derived[0], derived[1]);
    println!("  by hand  u = ({:.12}, {:.12})", by_hand[0], by_hand[1]);
    for a in 0..2 {
        assert!((derived[a] - by_hand[a]).abs() < 1e-9 * by_hand[a].abs().max(1.0));
    }
    Ok(())
}
