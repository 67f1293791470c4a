//! The formation network of the Python baseline `benches/python/formation.py`,
//! run by bondkit and by scipy side by side on the same machine in the same run.
//!
//! The network: a strip of triangles (links i–i+1 and i–i+2, power-coupled,
//! k = 200, b = 20, l₀ = 2), friction 1 on every robot, three disc obstacles with
//! the surface-distance law max(k_o/s³ − μ, 0) (s the distance to the disc's
//! surface), and a pull of 10 N towards the goal on the leader. The initial state
//! is the script's own (its seeded perturbation), read through its `build()`.
//! bondkit builds the same network as a formation — the obstacle and goal laws
//! written as expressions — derives it and integrates 20 s with Dormand–Prince at
//! rtol 1e-6, atol 1e-8, as scipy's RK45 does.
//!
//!     cargo run --release --example formation_network -- 1000
//!
//! Needs a Python with the packages of `benches/python/requirements.txt` (see
//! `benches/python/README.md`): `$HOME/.venvs/bench/bin/python`, or the one named
//! by `BONDKIT_PYTHON`. The scripts are those of the repository's
//! `benches/python`, or of the directory named by `BONDKIT_BENCH_DIR`.

#![allow(clippy::print_stdout)] // an example that reports its measurements

use std::process::Command;
use std::time::Instant;

use bondgraph::equations::{CompileOptions, Equations};
use formation::formation::{ForceLaw, Formation, LeaderControl, Targets};
use formation::scenario::{FormationSpec, MethodSpec, Scenario, SolverSpec};
use formation::topology::{Coupling, Link, Robot};
use formation::virtual_graph::bond_graph;

const K: f64 = 200.0;
const B: f64 = 20.0;
const L0: f64 = 2.0;

struct Baseline {
    python: String,
    dir: String,
}

impl Baseline {
    fn locate() -> Baseline {
        let home = std::env::var("HOME").unwrap_or_default();
        Baseline {
            python: std::env::var("BONDKIT_PYTHON")
                .unwrap_or(format!("{home}/.venvs/bench/bin/python")),
            dir: std::env::var("BONDKIT_BENCH_DIR")
                .unwrap_or(concat!(env!("CARGO_MANIFEST_DIR"), "/benches/python").to_string()),
        }
    }

    fn python(&self, args: &[&str]) -> Option<String> {
        let out = Command::new(&self.python)
            .args(args)
            .current_dir(&self.dir)
            .env("OMP_NUM_THREADS", "1")
            .env("OPENBLAS_NUM_THREADS", "1")
            .output()
            .ok()?;
        out.status
            .success()
            .then(|| String::from_utf8_lossy(&out.stdout).into_owned())
    }

    /// The script's RESULT line as JSON.
    fn result(&self, args: &[&str]) -> Option<serde_json::Value> {
        let text = self.python(args)?;
        let line = text.lines().find_map(|l| l.strip_prefix("RESULT "))?;
        serde_json::from_str(line).ok()
    }
}

/// The script's network: (y0, links, obstacles (cx, cy, r), goal).
type Network = (Vec<f64>, Vec<(usize, usize)>, Vec<[f64; 3]>, [f64; 2]);

fn network(b: &Baseline, n: usize) -> Option<Network> {
    let code = format!(
        "import json, formation as f\ny0, E, o, g = f.build({n})\nprint(json.dumps([y0.tolist(), E.tolist(), o.tolist(), g.tolist()]))"
    );
    let text = b.python(&["-c", &code])?;
    let v: serde_json::Value = serde_json::from_str(text.trim()).ok()?;
    let y0: Vec<f64> = serde_json::from_value(v[0].clone()).ok()?;
    let e: Vec<(usize, usize)> = serde_json::from_value(v[1].clone()).ok()?;
    let o: Vec<[f64; 3]> = serde_json::from_value(v[2].clone()).ok()?;
    let g: [f64; 2] = serde_json::from_value(v[3].clone()).ok()?;
    Some((y0, e, o, g))
}

fn scenario(n: usize, (y0, links, obstacles, goal): &Network) -> Scenario {
    let robots = (0..n)
        .map(|i| Robot {
            name: format!("R{i}"),
            level: u32::from(i != 0),
            position: [y0[i], y0[n + i]],
            velocity: [y0[2 * n + i], y0[3 * n + i]],
        })
        .collect();
    let links = links
        .iter()
        .map(|&(i, j)| Link {
            follower: format!("R{i}"),
            partner: format!("R{j}"),
            coupling: Coupling::PowerCoupled,
            k: K,
            b: B,
            length: L0,
        })
        .collect();
    let mut forces: Vec<ForceLaw> = obstacles
        .iter()
        .enumerate()
        .map(|(k, &[cx, cy, r])| {
            let d = format!("sqrt((x - ({cx}))^2 + (y - ({cy}))^2)");
            let g = format!("max(1 / ({d} - ({r}))^3 - 0.125, 0) / {d}");
            ForceLaw {
                name: format!("disc{k}"),
                on: Targets::All,
                fx: format!("{g} * (x - ({cx}))"),
                fy: format!("{g} * (y - ({cy}))"),
            }
        })
        .collect();
    let [gx, gy] = *goal;
    let pull = format!("10 / max(sqrt((({gx}) - x)^2 + (({gy}) - y)^2), 1)");
    forces.push(ForceLaw {
        name: "goal".into(),
        on: Targets::Leader,
        fx: format!("{pull} * (({gx}) - x)"),
        fy: format!("{pull} * (({gy}) - y)"),
    });
    Scenario {
        name: format!("network {n}"),
        description: String::new(),
        formation: FormationSpec::Explicit { robots, links },
        mass: 1.5,
        friction: 1.0,
        leader_damping: 1.0,
        leader: LeaderControl::Free,
        goal: *goal,
        obstacles: vec![],
        avoidance: None,
        forces,
        field: None,
        horizon: 20.0,
        output_step: 20.0,
        solver: SolverSpec {
            method: MethodSpec::Dopri5,
            rtol: 1e-6,
            atol: 1e-8,
            step: None,
        },
    }
}

/// CPU seconds this process has used, all threads together (Linux: the
/// `utime` and `stime` fields of `/proc/self/stat`, in ticks of 1/100 s).
fn process_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command name, which is in parentheses.
    let fields: Vec<&str> = stat.rsplit_once(')')?.1.split_whitespace().collect();
    let ticks = |i: usize| fields.get(i)?.parse::<f64>().ok();
    Some((ticks(11)? + ticks(12)?) / 100.0)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// CPU time of one evaluation of the compiled right-hand side at the start,
/// once its straight-line code has been generated (the first evaluations run
/// on looped code while a thread generates it).
fn rhs_time(formation: &Formation) -> f64 {
    let mut eq = Equations::derive(&bond_graph(formation).unwrap()).unwrap();
    let mut c = eq
        .compile_with(&CompileOptions::new().jacobian(false))
        .unwrap();
    let x0 = eq.initial_state();
    let mut dx = vec![0.0; x0.len()];
    let warm_up = Instant::now();
    while warm_up.elapsed().as_secs_f64() < 1.5 {
        c.rhs(0.0, &x0, &mut dx).unwrap();
    }
    let reps = 2000;
    let samples = (0..7)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..reps {
                c.rhs(0.0, std::hint::black_box(&x0), &mut dx).unwrap();
            }
            t.elapsed().as_secs_f64() / reps as f64
        })
        .collect();
    median(samples)
}

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1000);
    let baseline = Baseline::locate();
    let Some(net) = network(&baseline, n) else {
        println!(
            "the Python baseline is not available ({} in {}): nothing to compare",
            baseline.python, baseline.dir
        );
        return;
    };
    let s = scenario(n, &net);
    let formation = s.formation().unwrap();
    let cpu_before = process_cpu_seconds();
    let runs: Vec<formation::run::Run> = (0..3).map(|_| formation::run::run(&s).unwrap()).collect();
    let cpu_per_run = cpu_before
        .zip(process_cpu_seconds())
        .map(|(a, b)| (b - a) / 3.0);
    let total = |r: &formation::run::Run| {
        r.timings.build + r.timings.derive + r.timings.compile + r.timings.simulate
    };
    let ours = median(runs.iter().map(total).collect());
    let simulate = median(runs.iter().map(|r| r.timings.simulate).collect());
    let run = &runs[0];
    let last = run.positions.last().unwrap();
    let (links, leader) = (&net.1, last[0]);
    let stretch = links
        .iter()
        .map(|&(i, j)| ((last[i][0] - last[j][0]).hypot(last[i][1] - last[j][1]) - L0).abs())
        .fold(0.0, f64::max);
    let per_rhs = rhs_time(&formation);
    println!(
        "bondkit, N = {n}: {} states, {} steps, {} rhs evaluations",
        run.states, run.stats.steps, run.stats.rhs_evals
    );
    println!(
        "  build {:.4} s, derive {:.4} s, compile {:.4} s, simulate {:.4} s, total {ours:.4} s (median of 3)",
        run.timings.build, run.timings.derive, run.timings.compile, run.timings.simulate
    );
    if let Some(cpu) = cpu_per_run {
        println!("  CPU time of all threads {cpu:.4} s per run (mean of 3)");
    }
    println!(
        "  one right-hand side {:.1} µs = {:.1} ns per agent",
        per_rhs * 1e6,
        per_rhs / n as f64 * 1e9
    );
    println!(
        "  final leader ({:.6}, {:.6}), largest final stretch {stretch:.6}",
        leader[0], leader[1]
    );
    let ns = n.to_string();
    if let Some(r) = baseline.result(&["formation.py", "ivp", &ns, "RK45"]) {
        let cpu = r["cpu_s"].as_f64().unwrap_or(f64::NAN);
        let fl = &r["final_leader"];
        let (fx, fy) = (
            fl[0].as_f64().unwrap_or(f64::NAN),
            fl[1].as_f64().unwrap_or(f64::NAN),
        );
        println!(
            "scipy RK45: {cpu:.4} s CPU, {} evaluations, {} steps",
            r["nfev"], r["steps"]
        );
        println!(
            "  final leader ({fx:.6}, {fy:.6}), largest final stretch {:.6}",
            r["final_max_stretch"].as_f64().unwrap_or(f64::NAN)
        );
        println!(
            "  ratio scipy / bondkit: {:.1}x in total, {:.1}x simulation only; final leaders {:.2e} m apart",
            cpu / ours,
            cpu / simulate,
            (fx - leader[0]).hypot(fy - leader[1])
        );
    }
    for imp in ["numpy", "numba"] {
        if let Some(r) = baseline.result(&["formation.py", "rhs", &ns, "--impl", imp]) {
            let per_agent = r["cpu_ns_per_agent"].as_f64().unwrap_or(f64::NAN);
            println!(
                "{imp} right-hand side: {per_agent:.1} ns per agent; bondkit / {imp} = {:.2}",
                per_rhs / n as f64 * 1e9 / per_agent
            );
        }
    }
}
