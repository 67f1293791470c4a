//! Strategy 1 (6 robots, 30 s): bondkit's whole path — build the virtual bond
//! graph, derive it, compile it, integrate it — against a hand-written Rust
//! right-hand side of the same dynamics integrated by the same method
//! (Dormand–Prince, rtol = atol = 1e-9). Target: within 2× of the hand-written run.

// The final-state comparison printed once is part of what this benchmark reports.
#![allow(clippy::print_stderr)]

use std::f64::consts::PI;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use formation::run::run;
use formation::scenario::Scenario;
use formation::topology::{Coupling, Gains, pyramid};
use solver::{Method, Options, System, solve_at};

const M: f64 = 1.5;
const BR: f64 = 1.0;
const KP: f64 = 61.0;
const KD: f64 = 193.0;
const KO: f64 = 337.0;
const MU: f64 = 0.1;
const BO: f64 = 5.0;
const OBSTACLE: [f64; 2] = [3.5, 3.5];

/// The paper's laws written directly: state [x, y, vx, vy] per robot.
struct HandS1 {
    links: Vec<(usize, usize, bool, f64, f64, f64)>,
}

fn minimum_jerk(t: f64, duration: f64) -> [f64; 3] {
    let s = (t / duration).clamp(0.0, 1.0);
    [
        1.0 + 8.0 * s.powi(3) * (10.0 - 15.0 * s + 6.0 * s * s),
        8.0 * 30.0 * s * s * (1.0 - s) * (1.0 - s) / duration,
        8.0 * 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s) / (duration * duration),
    ]
}

impl System for HandS1 {
    fn dim(&self) -> usize {
        24
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let mut force = [[0.0f64; 2]; 6];
        for i in 0..6 {
            let (p, v) = ([x[4 * i], x[4 * i + 1]], [x[4 * i + 2], x[4 * i + 3]]);
            let (ox, oy) = (p[0] - OBSTACLE[0], p[1] - OBSTACLE[1]);
            let l = ox.hypot(oy);
            let (c, s) = (ox / l, oy / l);
            let push = KO / (l * l * l) - MU - BO * (c * v[0] + s * v[1]);
            force[i] = [c * push, s * push];
            if i == 0 {
                let (qx, qy) = (minimum_jerk(t, 16.0), minimum_jerk(t, 20.0));
                force[0][0] += M * qx[2] + KD * (qx[1] - v[0]) + KP * (qx[0] - p[0]);
                force[0][1] += M * qy[2] + KD * (qy[1] - v[1]) + KP * (qy[0] - p[1]);
            } else {
                force[i][0] -= BR * v[0];
                force[i][1] -= BR * v[1];
            }
        }
        for &(f, p, coupled, k, b, l0) in &self.links {
            let d = [x[4 * p] - x[4 * f], x[4 * p + 1] - x[4 * f + 1]];
            let l = d[0].hypot(d[1]);
            let (c, s) = (d[0] / l, d[1] / l);
            let rate = c * (x[4 * p + 2] - x[4 * f + 2]) + s * (x[4 * p + 3] - x[4 * f + 3]);
            let e = k * (l - l0) + b * rate;
            force[f][0] += e * c;
            force[f][1] += e * s;
            if coupled {
                force[p][0] -= e * c;
                force[p][1] -= e * s;
            }
        }
        for i in 0..6 {
            dx[4 * i] = x[4 * i + 2];
            dx[4 * i + 1] = x[4 * i + 3];
            dx[4 * i + 2] = force[i][0] / M;
            dx[4 * i + 3] = force[i][1] / M;
        }
    }
}

fn hand() -> (HandS1, Vec<f64>) {
    let gains = |j: u32| {
        if j == 1 {
            Gains {
                k: 20.0,
                b: 9.0,
                length: 2.0,
            }
        } else {
            Gains {
                k: 200.0,
                b: 20.0,
                length: 2.0,
            }
        }
    };
    let t = pyramid(3, [1.0, 1.0], 5.0 * PI / 4.0, 2.0, gains);
    let links = t
        .links
        .iter()
        .map(|l| {
            (
                t.index(&l.follower).unwrap(),
                t.index(&l.partner).unwrap(),
                l.coupling == Coupling::PowerCoupled,
                l.k,
                l.b,
                l.length,
            )
        })
        .collect();
    let x0 = t
        .robots
        .iter()
        .flat_map(|r| [r.position[0], r.position[1], 0.0, 0.0])
        .collect();
    (HandS1 { links }, x0)
}

fn times() -> Vec<f64> {
    (0..=3000).map(|i| i as f64 * 0.01).collect()
}

fn run_hand() -> solver::Solution {
    let (sys, x0) = hand();
    solve_at(
        &sys,
        0.0,
        &x0,
        &times(),
        Options::new(Method::Dopri5).rtol(1e-9).atol(1e-9),
    )
    .unwrap()
}

fn scenario() -> Scenario {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/paper/s1.ron"
    ))
    .unwrap();
    Scenario::from_ron(&text).unwrap()
}

fn bench(c: &mut Criterion) {
    let s = scenario();
    let ours = run(&s).unwrap();
    let theirs = run_hand();
    let last = theirs.x.last().unwrap();
    let worst = ours
        .positions
        .last()
        .unwrap()
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (p[0] - last[4 * i])
                .abs()
                .max((p[1] - last[4 * i + 1]).abs())
        })
        .fold(0.0, f64::max);
    eprintln!(
        "s1: bondkit {} steps, {} rhs; hand-written {} steps, {} rhs; largest final position difference {worst:.2e} m",
        ours.stats.steps, ours.stats.rhs_evals, theirs.stats.steps, theirs.stats.rhs_evals
    );
    let mut group = c.benchmark_group("s1_30s");
    group.sample_size(20);
    group.bench_function("bondkit_build_derive_simulate", |b| {
        b.iter(|| black_box(run(&s).unwrap()))
    });
    group.bench_function("hand_written_rhs", |b| b.iter(|| black_box(run_hand())));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
