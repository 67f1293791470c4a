//! The virtual energy of runs (`formation::energy`): hand-computed energies of
//! small formations, the power balance of the paper's scenarios, and the
//! passivity of a formation that nothing drives.

use formation::energy::{self, Energy};
use formation::run::run;
use formation::scenario::Scenario;

fn paper(name: &str) -> Scenario {
    let path = format!(
        "{}/../../scenarios/paper/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::from_ron(&std::fs::read_to_string(&path).unwrap())
        .unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Two robots of mass 1.5 joined by one power-coupled link (k = 10, b = 2,
/// l₀ = 2), both with friction 0.5, starting 3 m apart at rest; `extra` is
/// spliced into the scenario (obstacles, avoidance).
fn pair(extra: &str, velocity: (f64, f64)) -> Scenario {
    let text = format!(
        "Scenario(
            name: \"pair\",
            description: \"two robots, one link\",
            formation: Explicit(
                robots: [
                    (name: \"A\", level: 0, position: (0.0, 0.0), velocity: {velocity:?}),
                    (name: \"B\", level: 1, position: (3.0, 0.0)),
                ],
                links: [(follower: \"B\", partner: \"A\", coupling: PowerCoupled, k: 10.0, b: 2.0, length: 2.0)],
            ),
            mass: 1.5,
            friction: 0.5,
            leader_damping: 0.5,
            leader: Free,
            goal: (0.0, 0.0),
            {extra}
            horizon: 10.0,
            output_step: 0.05,
        )"
    );
    Scenario::from_ron(&text).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn column<'a>(e: &'a Energy, name: &str) -> &'a [f64] {
    e.column(name)
        .unwrap_or_else(|| panic!("no column {name}: {:?}", names(e)))
}

fn names(e: &Energy) -> Vec<&str> {
    e.columns.iter().map(|(n, _)| n.as_str()).collect()
}

/// The largest rise of the stored energy from one output time to a later one.
fn largest_rise(h: &[f64]) -> f64 {
    let mut low = f64::INFINITY;
    let mut rise: f64 = 0.0;
    for &v in h {
        rise = rise.max(v - low);
        low = low.min(v);
    }
    rise
}

#[test]
fn a_stretched_link_starts_with_half_k_stretch_squared_and_loses_it_to_the_dampers() {
    let s = pair("", (0.0, 0.0));
    let r = run(&s).unwrap();
    let e = energy::of(&r).unwrap();
    assert_eq!(
        names(&e),
        [
            "kinetic",
            "link_springs",
            "H",
            "P_dissipated",
            "energy_residual"
        ]
    );
    assert_eq!(e.times, r.times);
    // At rest, stretched by 3 − 2 = 1 m: ½·10·1² = 5 J, all in the spring.
    assert!(column(&e, "kinetic")[0].abs() < 1e-300);
    assert!((column(&e, "link_springs")[0] - 5.0).abs() < 1e-12);
    assert!((e.summary.initial - 5.0).abs() < 1e-12);
    // The robots release the spring: kinetic energy appears (½m(v_A² + v_B²)).
    let k = column(&e, "kinetic");
    assert!(k.iter().any(|&v| v > 0.1), "the robots move");
    // Nothing feeds the pair: the energy never rises, and what it lost went
    // into the dampers and the friction.
    let h = column(&e, "H");
    assert!(largest_rise(h) < 1e-9, "rise {}", largest_rise(h));
    assert!(
        e.summary.last < 0.05 * 5.0,
        "mostly dissipated: {}",
        e.summary.last
    );
    let dissipated = e.summary.work["dissipated"];
    assert!(
        (e.summary.last + dissipated - 5.0).abs() < 1e-6 * 5.0,
        "{} + {dissipated}",
        e.summary.last
    );
    assert!(column(&e, "P_dissipated").iter().all(|&p| p >= 0.0));
    assert!(e.summary.relative_residual < 1e-6, "{:?}", e.summary);
    // It never rose, so its largest value is its first.
    assert!(
        (e.summary.largest - 5.0).abs() < 1e-12,
        "{}",
        e.summary.largest
    );
    assert!(
        e.summary.trajectory_gap < 1e-6,
        "{}",
        e.summary.trajectory_gap
    );
}

#[test]
fn the_kinetic_energy_at_the_start_is_half_m_v_squared() {
    // The leader starts at (1, 2) m/s with the link stretched: ½·1.5·5 + 5 J.
    let s = pair("", (1.0, 2.0));
    let e = energy::of(&run(&s).unwrap()).unwrap();
    assert!((column(&e, "kinetic")[0] - 3.75).abs() < 1e-12);
    assert!((e.summary.initial - 8.75).abs() < 1e-12);
}

#[test]
fn a_static_obstacle_stores_energy_but_never_feeds_any() {
    // The leader runs at the obstacle at 2 m/s; the obstacle spring's energy
    // at distance l is μ(l − R_F) + k/2 (1/l² − 1/R_F²), R_F = (k/μ)^(1/3).
    let extra = "obstacles: [(center: (0.0, 2.5), shape: Disc(radius: 0.3), motion: Static)],
                 avoidance: (k: 2.0, mu: 0.25, b: 1.0),";
    let s = pair(extra, (0.0, 2.0));
    let r = run(&s).unwrap();
    let e = energy::of(&r).unwrap();
    assert_eq!(
        names(&e),
        [
            "kinetic",
            "link_springs",
            "obstacle_springs",
            "H",
            "P_dissipated",
            "energy_residual"
        ]
    );
    let (k, mu) = (2.0_f64, 0.25_f64);
    let reach = (k / mu).cbrt();
    let spring = |l: f64| mu * (l - reach) + k / 2.0 * (1.0 / (l * l) - 1.0 / (reach * reach));
    let by_hand = spring(2.5) + spring(3.0_f64.hypot(2.5));
    assert!((column(&e, "obstacle_springs")[0] - by_hand).abs() < 1e-12);
    let h = column(&e, "H");
    let scale = e.summary.largest;
    assert!(largest_rise(h) < 1e-8 * scale, "rise {}", largest_rise(h));
    assert!(e.summary.relative_residual < 1e-6, "{:?}", e.summary);
    assert!(e.summary.passivity_excess < 1e-8 * scale, "{:?}", e.summary);
    // The leader did press the obstacle spring: its energy rose for a while,
    // taken from the robots' motion, while the total never did.
    let o = column(&e, "obstacle_springs");
    assert!(largest_rise(o) > 0.01, "the spring was pressed: {o:?}");
}

/// The balance of a paper scenario closes to integration error.
fn balances(name: &str) -> Energy {
    let s = paper(name);
    let r = run(&s).unwrap();
    let e = energy::of(&r).unwrap();
    assert!(
        e.summary.relative_residual < 1e-6,
        "{name}: {:?}",
        e.summary
    );
    assert!(e.summary.trajectory_gap < 1e-4, "{name}: {:?}", e.summary);
    e
}

#[test]
fn s1_balances_and_its_energy_comes_from_the_path_and_the_unidirectional_links() {
    let e = balances("s1.ron");
    assert_eq!(
        names(&e),
        [
            "kinetic",
            "link_springs",
            "tracking_spring",
            "obstacle_springs",
            "H",
            "P_path",
            "P_unidirectional",
            "P_dissipated",
            "energy_residual"
        ]
    );
    // The pyramid starts at rest in its shape on the path's start: only the
    // obstacle springs hold energy, and their sum is known by hand.
    assert!(column(&e, "kinetic")[0].abs() < 1e-300);
    assert!(column(&e, "link_springs")[0].abs() < 1e-20);
    assert!(column(&e, "tracking_spring")[0].abs() < 1e-20);
    let s = paper("s1.ron");
    let f = s.formation().unwrap();
    let spring = f.avoidance.unwrap();
    let reach = spring.reach();
    let c = f.obstacles[0].center;
    let by_hand: f64 = f
        .topology
        .robots
        .iter()
        .map(|r| {
            let l = (r.position[0] - c[0]).hypot(r.position[1] - c[1]);
            spring.mu * (l - reach) + spring.k / 2.0 * (1.0 / (l * l) - 1.0 / (reach * reach))
        })
        .sum();
    assert!((e.summary.initial - by_hand).abs() < 1e-12 * by_hand.abs().max(1.0));
    assert!(e.summary.work["path"] > 1.0, "{:?}", e.summary.work);
}

#[test]
fn the_moving_obstacle_feeds_energy_in_and_the_balance_still_closes() {
    let e = balances("s1-moving.ron");
    assert!(names(&e).contains(&"P_obstacles"), "{:?}", names(&e));
    assert!(e.summary.work["obstacles"] > 1.0, "{:?}", e.summary.work);
}

#[test]
fn the_field_of_s3_is_a_power_and_its_balance_closes() {
    let e = balances("s3.ron");
    assert!(names(&e).contains(&"P_forces"), "{:?}", names(&e));
    assert!(e.summary.work.contains_key("forces"));
}

#[test]
fn the_folded_start_holds_the_most_energy_the_run_ever_has() {
    // Compressed links at rest: their ½k(l − l₀)² is all the energy, and what
    // the path and the links feed in later never lifts H above it again.
    let e = balances("fold.ron");
    let s = paper("fold.ron");
    let f = s.formation().unwrap();
    let position = |name: &str| {
        f.topology
            .robots
            .iter()
            .find(|r| r.name == name)
            .unwrap()
            .position
    };
    let links: f64 = f
        .topology
        .links
        .iter()
        .map(|l| {
            let (a, b) = (position(&l.follower), position(&l.partner));
            let stretch = (a[0] - b[0]).hypot(a[1] - b[1]) - l.length;
            0.5 * l.k * stretch * stretch
        })
        .sum();
    assert!((column(&e, "link_springs")[0] - links).abs() < 1e-9 * links);
    assert!((e.summary.largest - e.summary.initial).abs() < 1e-12 * e.summary.initial);
}
