//! Composed models derive to exactly the equations of the same system written
//! flat (after renaming), and every mistake in a composition is an error at
//! its place.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use bondgraph::Error;
use bondgraph::equations::Equations;
use bondgraph::model::compose::{Component, Power, library};
use bondgraph::model::file::locate;
use bondgraph::model::{BondGraph, ElementKind};
use bondgraph::symbolic::{ExprId, SymbolKind};

fn example(name: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/models")
        .join(name);
    std::fs::read_to_string(path).unwrap()
}

fn derive(text: &str) -> Equations {
    Equations::derive(&BondGraph::from_ron(text).unwrap()).unwrap()
}

/// `text` with every name replaced by `rename(name)`, function names kept.
fn renamed(text: &str, rename: &dyn Fn(&str) -> String) -> String {
    let mut out = String::new();
    let mut word = String::new();
    let flush = |word: &mut String, out: &mut String, next: Option<char>| {
        if !word.is_empty() {
            let is_name = word.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_');
            out.push_str(&match (is_name, next) {
                (true, Some('(')) | (false, _) => word.clone(),
                (true, _) => rename(word),
            });
            word.clear();
        }
    };
    let chars: Vec<char> = text.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        let number_exponent = matches!(c, '+' | '-')
            && word.starts_with(|c: char| c.is_ascii_digit())
            && word.ends_with(['e', 'E']);
        if c.is_ascii_alphanumeric() || c == '_' || c == '.' || number_exponent {
            word.push(c);
        } else {
            flush(&mut word, &mut out, Some(c));
            out.push(c);
        }
        if i + 1 == chars.len() {
            flush(&mut word, &mut out, None);
        }
    }
    out
}

/// The expression `e` of `from`, its names renamed, in `to`'s arena.
fn carried(
    from: &Equations,
    e: ExprId,
    to: &mut Equations,
    rename: &dyn Fn(&str) -> String,
) -> ExprId {
    let text = renamed(&from.arena.to_text(e), rename);
    let mut kinds: HashMap<String, SymbolKind> = HashMap::new();
    for s in &to.states {
        kinds.insert(s.name.clone(), SymbolKind::State);
    }
    for (p, _) in &to.parameters {
        kinds.insert(p.name.clone(), SymbolKind::Parameter);
    }
    for u in &to.inputs {
        kinds.insert(u.name.clone(), SymbolKind::Input);
    }
    to.arena
        .parse(&text, &mut |a, n| match n {
            "t" => Some(a.time()),
            _ => Some(a.symbol(kinds.get(n).copied().unwrap_or(SymbolKind::Signal), n)),
        })
        .unwrap_or_else(|e| panic!("{text}: {e}"))
}

/// The composed model's states, equations, outputs and parameter values are
/// the flat model's once renamed: each right-hand side is the same canonical
/// expression (the same handle in the flat model's arena).
fn assert_same(composed: &Equations, flat: &mut Equations, rename: &dyn Fn(&str) -> String) {
    let names: Vec<String> = composed.states.iter().map(|s| rename(&s.name)).collect();
    let mut flat_names: Vec<String> = flat.states.iter().map(|s| s.name.clone()).collect();
    let mut sorted = names.clone();
    sorted.sort();
    flat_names.sort();
    assert_eq!(sorted, flat_names, "the same states");
    for (s, name) in composed.states.iter().zip(&names) {
        let rhs = composed.rhs_of(&s.name).unwrap();
        let here = carried(composed, rhs, flat, rename);
        let there = flat.rhs_of(name).unwrap();
        assert_eq!(
            flat.arena.to_text(here),
            flat.arena.to_text(there),
            "d/dt {name}"
        );
        assert_eq!(here, there, "d/dt {name}: the same canonical expression");
        assert_eq!(
            s.initial.to_bits(),
            flat.state(name).unwrap().initial.to_bits(),
            "initial {name}"
        );
    }
    assert_eq!(composed.outputs.len(), flat.outputs.len());
    for out in &composed.outputs {
        let here = carried(composed, out.value, flat, rename);
        let there = flat
            .outputs
            .iter()
            .find(|o| o.name == rename(&out.name))
            .unwrap();
        assert_eq!(here, there.value, "output {}", out.name);
    }
    let values: HashMap<String, u64> = flat
        .parameters
        .iter()
        .map(|(p, v)| (p.name.clone(), v.to_bits()))
        .collect();
    for (p, v) in &composed.parameters {
        assert_eq!(
            values.get(&rename(&p.name)),
            Some(&v.to_bits()),
            "parameter {}",
            p.name
        );
    }
    assert_eq!(composed.parameters.len(), flat.parameters.len());
    assert_eq!(
        composed.derivative_elements().len(),
        flat.derivative_elements().len()
    );
}

fn same_names(n: &str) -> String {
    n.to_string()
}

/// The two-mass chain of `two-mass-chain-stages.ron`, written element by element
/// with the names flattening gives.
const TWO_MASS_FLAT: &str = r#"Model(
    name: "two-mass chain, flat",
    parameters: { "stage1_m": 1.0, "stage1_k": 40.0, "stage1_b": 3.0, "stage2_m": 2.0, "stage2_k": 20.0, "stage2_b": 3.0 },
    inputs: { "F": "1" },
    elements: [
        (name: "tip", kind: One), (name: "pull", kind: Se(effort: "F")), (name: "x", kind: DisplacementSensor),
        (name: "wall_fixed_wall", kind: Sf(flow: "0")),
        (name: "stage1_link", kind: Zero), (name: "stage1_stroke", kind: One),
        (name: "stage1_spring", kind: C(Stiffness("stage1_k"))), (name: "stage1_damper", kind: R(Resistance("stage1_b"))),
        (name: "stage1_v", kind: One), (name: "stage1_mass", kind: I(Inertance("stage1_m"))),
        (name: "stage2_link", kind: Zero), (name: "stage2_stroke", kind: One),
        (name: "stage2_spring", kind: C(Stiffness("stage2_k"))), (name: "stage2_damper", kind: R(Resistance("stage2_b"))),
        (name: "stage2_v", kind: One), (name: "stage2_mass", kind: I(Inertance("stage2_m"))),
    ],
    bonds: [
        (from: "wall_fixed_wall", to: "stage1_link"),
        (from: "stage1_link", to: "stage1_stroke"), (from: "stage1_stroke", to: "stage1_spring"),
        (from: "stage1_stroke", to: "stage1_damper"), (from: "stage1_link", to: "stage1_v"), (from: "stage1_v", to: "stage1_mass"),
        (from: "stage1_v", to: "stage2_link"),
        (from: "stage2_link", to: "stage2_stroke"), (from: "stage2_stroke", to: "stage2_spring"),
        (from: "stage2_stroke", to: "stage2_damper"), (from: "stage2_link", to: "stage2_v"), (from: "stage2_v", to: "stage2_mass"),
        (from: "stage2_v", to: "tip"), (from: "pull", to: "tip"), (from: "tip", to: "x"),
    ],
)"#;

#[test]
fn two_stages_derive_as_the_two_mass_chain_written_flat() {
    let composed = derive(&example("two-mass-chain-stages.ron"));
    let mut flat = derive(TWO_MASS_FLAT);
    assert_same(&composed, &mut flat, &same_names);
    // And as by hand: the second stage's spring is compressed by
    // v1 − v2 and pushes the first mass back.
    let text = composed.to_text();
    assert!(
        text.contains("d/dt q_stage2_spring = p_stage1_mass / stage1_m - p_stage2_mass / stage2_m"),
        "{text}"
    );
}

#[test]
fn the_quarter_car_of_library_parts_is_the_flat_quarter_car() {
    let composed = derive(&example("quarter-car.ron"));
    let mut flat = derive(&example("quarter-car-flat.ron"));
    let rename = |n: &str| {
        match n {
            "p_body_mass" => "p_body",
            "p_wheel_mass" => "p_wheel",
            "q_suspension_spring" => "q_spring",
            "q_tyre_spring" => "q_tyre",
            other => other,
        }
        .to_string()
    };
    assert_same(&composed, &mut flat, &rename);
}

/// The DC motor, gear and load of `motor-gear-load.ron`, flat.
const MOTOR_FLAT: &str = r#"Model(
    name: "motor, gear and load, flat",
    parameters: {
        "V0": 12.0, "supply_V": 1.0, "motor_Ra": 2.0, "motor_La": 0.02, "motor_Km": 0.1, "motor_J": 0.002,
        "motor_b": 0.001, "gear_n": 0.2, "load_J": 0.5, "bearing_b": 0.05,
    },
    elements: [
        (name: "output", kind: One), (name: "speed", kind: FlowSensor),
        (name: "supply_voltage_source", kind: Se(effort: "V0 * step(t - 0.1)")),
        (name: "motor_armature", kind: One), (name: "motor_Ra", kind: R(Resistance("motor_Ra"))),
        (name: "motor_La", kind: I(Inertance("motor_La"))), (name: "motor_gy", kind: GY(modulus: "motor_Km")),
        (name: "motor_rotor", kind: One), (name: "motor_J", kind: I(Inertance("motor_J"))),
        (name: "motor_friction", kind: R(Resistance("motor_b"))),
        (name: "gear_gear", kind: TF(modulus: "gear_n")),
        (name: "load_inertia", kind: I(Inertance("load_J"))),
        (name: "bearing_bearing_friction", kind: R(Resistance("bearing_b"))),
    ],
    bonds: [
        (from: "motor_armature", to: "motor_Ra"), (from: "motor_armature", to: "motor_La"),
        (from: "motor_armature", to: "motor_gy"), (from: "motor_gy", to: "motor_rotor"),
        (from: "motor_rotor", to: "motor_J"), (from: "motor_rotor", to: "motor_friction"),
        (from: "supply_voltage_source", to: "motor_armature"), (from: "motor_rotor", to: "gear_gear"),
        (from: "gear_gear", to: "output"), (from: "output", to: "load_inertia"),
        (from: "output", to: "bearing_bearing_friction"), (from: "output", to: "speed"),
    ],
)"#;

#[test]
fn a_dc_motor_driving_a_geared_load_derives_as_written_flat() {
    let composed = derive(&example("motor-gear-load.ron"));
    let flat = derive(MOTOR_FLAT);
    // The source's own `V` is bound to an expression, so it is no parameter.
    let mut flat_without_v = derive(&MOTOR_FLAT.replace("\"supply_V\": 1.0, ", ""));
    assert_same(&composed, &mut flat_without_v, &same_names);
    assert_eq!(flat.parameters.len(), composed.parameters.len() + 1);
    // The load is rigidly geared to the rotor: its inertia, reflected by n²,
    // adds to the rotor's (derivative causality, eliminated).
    assert_eq!(composed.derivative_elements(), ["load_inertia"]);
    let text = composed.to_text();
    assert!(
        text.contains("/ (gear_n^2 * load_J / motor_J + 1)"),
        "{text}"
    );
}

/// One RC stage of a ladder: the series resistor on a 1-junction (`input`),
/// the capacitor to ground on a 0-junction (`output`).
fn rc_stage() -> Arc<Component> {
    let mut body = BondGraph::new("rc_stage");
    body.parameter("R", 1.0).unwrap();
    body.parameter("C", 1e-3).unwrap();
    body.add("series", ElementKind::One).unwrap();
    body.add("r", ElementKind::resistance("R")).unwrap();
    body.add("node", ElementKind::Zero).unwrap();
    body.add("c", ElementKind::compliance("C")).unwrap();
    body.bond("series", "r").unwrap();
    body.bond("series", "node").unwrap();
    body.bond("node", "c").unwrap();
    let mut stage = Component::new(body);
    stage.port("input", "series", Power::In).unwrap();
    stage.port("output", "node", Power::Out).unwrap();
    Arc::new(stage)
}

#[test]
fn a_ladder_of_fifty_rc_stages_built_by_a_loop_derives_as_written_flat() {
    const N: usize = 50;
    let stage = rc_stage();
    let resistor = library::component("resistor").unwrap().unwrap();
    let mut model = BondGraph::new("ladder");
    model.input("V", Some("sin(t)")).unwrap();
    model.add("source", ElementKind::se("V")).unwrap();
    let mut model = Component::new(model);
    for i in 1..=N {
        // Each stage its own values: R_i = i ohm, C_i = i mF.
        let instance = model.instance(&format!("s{i}"), &stage).unwrap();
        instance.set("R", i as f64).unwrap();
        instance.set("C", i as f64 * 1e-3).unwrap();
        let from = match i {
            1 => "source".to_string(),
            _ => format!("s{}.output", i - 1),
        };
        model.connect(&from, &format!("s{i}.input")).unwrap();
    }
    model
        .instance("load", &resistor)
        .unwrap()
        .set("R", 100.0)
        .unwrap();
    model.connect(&format!("s{N}.output"), "load.p").unwrap();
    let composed = Equations::derive(&model.flatten().unwrap()).unwrap();

    let mut flat = BondGraph::new("ladder, flat");
    flat.input("V", Some("sin(t)")).unwrap();
    flat.add("source", ElementKind::se("V")).unwrap();
    for i in 1..=N {
        let name = |part: &str| format!("s{i}_{part}");
        flat.parameter(&name("R"), i as f64).unwrap();
        flat.parameter(&name("C"), i as f64 * 1e-3).unwrap();
        flat.add(&name("series"), ElementKind::One).unwrap();
        flat.add(&name("r"), ElementKind::resistance(name("R")))
            .unwrap();
        flat.add(&name("node"), ElementKind::Zero).unwrap();
        flat.add(&name("c"), ElementKind::compliance(name("C")))
            .unwrap();
        flat.bond(&name("series"), &name("r")).unwrap();
        flat.bond(&name("series"), &name("node")).unwrap();
        flat.bond(&name("node"), &name("c")).unwrap();
        let from = match i {
            1 => "source".to_string(),
            _ => format!("s{}_node", i - 1),
        };
        flat.bond(&from, &name("series")).unwrap();
    }
    flat.parameter("load_R", 100.0).unwrap();
    flat.add("load_resistor", ElementKind::resistance("load_R"))
        .unwrap();
    flat.bond(&format!("s{N}_node"), "load_resistor").unwrap();
    let mut flat = Equations::derive(&flat).unwrap();
    assert_eq!(composed.states.len(), N);
    assert_same(&composed, &mut flat, &same_names);
    // The first capacitor by hand: q̇₁ = (V − q₁/C₁)/R₁ − (q₁/C₁ − q₂/C₂)/R₂.
    let text = composed.arena.to_text(composed.rhs_of("q_s1_c").unwrap());
    assert!(text.contains("V"), "{text}");
}

/// Three levels: `pair` holds two `stage`s (defined inside `pair`), each
/// holding a `kelvin` spring–damper (defined in the model), which takes its
/// gains from the stage by expression.
const THREE_DEEP: &str = r#"Model(
    name: "three deep",
    inputs: { "F": "1" },
    components: [
        (
            name: "kelvin",
            parameters: { "k": 1.0, "b": 1.0 },
            elements: [
                (name: "j", kind: One),
                (name: "spring", kind: C(Stiffness("k"))),
                (name: "damper", kind: R(Resistance("b"))),
            ],
            bonds: [(from: "j", to: "spring"), (from: "j", to: "damper")],
            ports: [(name: "p", element: "j", power: In)],
        ),
        (
            name: "pair",
            components: [
                (
                    name: "stage",
                    parameters: { "m": 1.0, "k": 40.0, "b": 3.0 },
                    instances: [(name: "kv", component: "kelvin", parameters: { "k": "k", "b": "b" })],
                    elements: [
                        (name: "link", kind: Zero),
                        (name: "v", kind: One),
                        (name: "mass", kind: I(Inertance("m"))),
                    ],
                    bonds: [(from: "link", to: "kv.p"), (from: "link", to: "v"), (from: "v", to: "mass")],
                    ports: [(name: "base", element: "link", power: In), (name: "load", element: "v", power: Out)],
                ),
            ],
            instances: [
                (name: "s1", component: "stage"),
                (name: "s2", component: "stage", parameters: { "m": 2.0, "k": 20.0 }),
            ],
            bonds: [(from: "s1.load", to: "s2.base")],
            ports: [(name: "base", element: "s1.base", power: In), (name: "load", element: "s2.load", power: Out)],
        ),
    ],
    instances: [(name: "wall", component: "fixed_wall"), (name: "pair", component: "pair")],
    elements: [(name: "tip", kind: One), (name: "pull", kind: Se(effort: "F")), (name: "x", kind: DisplacementSensor)],
    bonds: [
        (from: "wall.p", to: "pair.base"),
        (from: "pair.load", to: "tip"),
        (from: "pull", to: "tip"),
        (from: "tip", to: "x"),
    ],
)"#;

#[test]
fn nesting_three_deep_derives_as_one_level_and_as_flat() {
    let deep = derive(THREE_DEEP);
    let mut flat = derive(TWO_MASS_FLAT);
    let rename = |n: &str| {
        n.replace("pair_s1_kv_", "stage1_")
            .replace("pair_s2_kv_", "stage2_")
            .replace("pair_s1_", "stage1_")
            .replace("pair_s2_", "stage2_")
    };
    assert_same(&deep, &mut flat, &rename);
    let g = BondGraph::from_ron(THREE_DEEP).unwrap();
    let paths: Vec<&str> = g.instance_spans().iter().map(|s| s.path.as_str()).collect();
    assert_eq!(
        paths,
        [
            "wall",
            "pair",
            "pair_s1",
            "pair_s1_kv",
            "pair_s2",
            "pair_s2_kv"
        ]
    );
    // The spans nest: the pair's elements hold its stages', which hold their
    // spring–dampers'.
    let span = |p: &str| {
        g.instance_spans()
            .iter()
            .find(|s| s.path == p)
            .unwrap()
            .elements
            .clone()
    };
    assert!(
        span("pair").start <= span("pair_s1").start && span("pair_s2_kv").end <= span("pair").end
    );
    assert_eq!(span("pair_s1_kv").len(), 3);
    assert!(g.element_id("pair_s2_kv_spring").is_ok());
}

// ----- errors ------------------------------------------------------------------------

/// The error of building `text`, with the line and column it is at.
fn error_at(text: &str) -> (usize, usize, Error) {
    let derived = BondGraph::from_ron(text).map(|g| {
        Equations::derive(&g)
            .map(|_| ())
            .map_err(|e| locate(text, e))
    });
    match derived {
        Err(Error::At {
            line,
            column,
            error,
        })
        | Ok(Err(Error::At {
            line,
            column,
            error,
        })) => (line, column, *error),
        Ok(Err(e)) | Err(e) => panic!("no position: {e}"),
        Ok(Ok(())) => panic!("no error"),
    }
}

/// The place of the first `needle` in `text` (1-based line and column).
fn place(text: &str, needle: &str) -> (usize, usize) {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} not in the text"));
    line_column(text, at)
}

fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    (line, at - before.rfind('\n').map_or(0, |i| i + 1) + 1)
}

fn chain() -> String {
    example("two-mass-chain-stages.ron")
}

#[test]
fn a_port_left_unconnected_is_shown_at_its_instance() {
    let text = chain().replace("        (from: \"stage2.load\", to: \"tip\"),\n", "");
    let (line, column, e) = error_at(&text);
    assert_eq!(
        e,
        Error::PortUnconnected {
            instance: "stage2".into(),
            port: "load".into()
        }
    );
    assert_eq!((line, column), place(&text, "\"stage2\""));
    assert_eq!(
        e.to_string(),
        "port `load` of instance `stage2` is not connected"
    );
}

#[test]
fn a_port_connected_twice_is_shown_at_the_second_bond() {
    let text = chain().replace(
        "(from: \"pull\", to: \"tip\"),",
        "(from: \"pull\", to: \"tip\"),\n        (from: \"stage1.load\", to: \"tip\"),",
    );
    let (line, column, e) = error_at(&text);
    assert_eq!(
        e,
        Error::PortConnectedTwice {
            instance: "stage1".into(),
            port: "load".into()
        }
    );
    assert_eq!(
        (line, column),
        line_column(&text, text.rfind("\"stage1.load\"").unwrap())
    );
}

#[test]
fn an_unknown_port_names_the_ports_there_are() {
    let text = chain().replace("\"stage1.load\"", "\"stage1.lod\"");
    let (line, column, e) = error_at(&text);
    assert_eq!((line, column), place(&text, "\"stage1.lod\""));
    assert_eq!(
        e.to_string(),
        "instance `stage1` of `stage` has no port `lod`; its ports: `base`, `load`"
    );
}

#[test]
fn an_unknown_component_is_shown_at_its_name() {
    let text = chain().replace("component: \"fixed_wall\"", "component: \"fixed_wal\"");
    let (line, column, e) = error_at(&text);
    assert_eq!((line, column), place(&text, "\"fixed_wal\""));
    assert!(
        matches!(&e, Error::UnknownComponent { name, library } if name == "fixed_wal" && library.contains(&"fixed_wall".to_string())),
        "{e}"
    );
}

#[test]
fn overriding_a_parameter_the_component_lacks_is_shown_at_the_override() {
    let text = chain().replace(
        "{ \"m\": 2.0, \"k\": 20.0 }",
        "{ \"m\": 2.0, \"stiffness\": 20.0 }",
    );
    let (line, column, e) = error_at(&text);
    assert_eq!((line, column), place(&text, "\"stiffness\""));
    assert_eq!(
        e,
        Error::UnknownOverride {
            instance: "stage2".into(),
            component: "stage".into(),
            parameter: "stiffness".into()
        }
    );
}

#[test]
fn a_component_that_contains_itself_reports_the_cycle() {
    let component = |name: &str, part: &str| {
        format!(
            r#"(name: "{name}", instances: [(name: "inner", component: "{part}")], elements: [(name: "j", kind: One)], ports: [(name: "p", element: "j", power: In)])"#
        )
    };
    let model = |components: String| {
        format!(
            "Model(name: \"m\", components: [{components}], instances: [(name: \"top\", component: \"a\")], elements: [(name: \"s\", kind: Se(effort: \"1\"))], bonds: [(from: \"s\", to: \"top.p\")])"
        )
    };
    let direct = model(component("a", "a"));
    let (line, column, e) = error_at(&direct);
    assert_eq!((line, column), place(&direct, "\"top\""));
    assert!(
        e.to_string()
            .ends_with("component `a` contains itself: a → a"),
        "{e}"
    );
    let through = model(format!(
        "{}, {}, {}",
        component("a", "b"),
        component("b", "c"),
        component("c", "a")
    ));
    let (_, _, e) = error_at(&through);
    assert!(
        e.to_string()
            .ends_with("component `a` contains itself: a → b → c → a"),
        "{e}"
    );
}

#[test]
fn a_bond_against_a_ports_power_direction_is_a_conflict_at_the_bond() {
    let text = chain().replace(
        "(from: \"stage2.load\", to: \"tip\")",
        "(from: \"tip\", to: \"stage2.load\")",
    );
    let (line, column, e) = error_at(&text);
    assert_eq!((line, column), place(&text, "\"stage2.load\""));
    assert_eq!(
        e.to_string(),
        "power-direction conflict at port `stage2.load`: power goes out of the component there (`Out`), but bond `b3` points into it"
    );
}

#[test]
fn a_port_passed_on_against_its_direction_is_a_conflict() {
    let text = THREE_DEEP.replace(
        "(name: \"base\", element: \"s1.base\", power: In)",
        "(name: \"base\", element: \"s1.base\", power: Out)",
    );
    let (line, column, e) = error_at(&text);
    assert_eq!((line, column), place(&text, "\"pair\", component"));
    assert!(
        e.to_string().ends_with("power-direction conflict at port `s1.base`: power goes into the component there (`In`), but it is passed on as port `base` (Out)"),
        "{e}"
    );
}

#[test]
fn an_error_inside_an_instance_names_its_path_and_is_shown_at_the_instance() {
    let text = chain().replace("C(Stiffness(\"k\"))", "C(Stiffness(\"k *\"))");
    let (line, column, e) = error_at(&text);
    assert_eq!((line, column), place(&text, "\"stage1\""));
    assert!(
        e.to_string()
            .starts_with("in instance `stage1` of `stage`: in stiffness of `stage1_spring`"),
        "{e}"
    );
}

#[test]
fn component_files_are_found_next_to_the_model_and_errors_name_them() {
    let dir = std::env::temp_dir().join(format!("bondkit-compose-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("parts")).unwrap();
    let chain = chain();
    let (start, end) = (
        chain.find("    components:").unwrap(),
        chain.find("    instances:").unwrap(),
    );
    // The inline stage, as a file of its own.
    let stage = chain[start..end]
        .trim()
        .trim_start_matches("components: [")
        .trim();
    let stage = stage
        .trim_end_matches(',')
        .trim_end_matches(']')
        .trim()
        .trim_end_matches(',');
    std::fs::write(dir.join("parts/stage.ron"), format!("Component{stage}")).unwrap();
    let model = format!(
        "{}    include: [\"parts/stage.ron\"],\n{}",
        &chain[..start],
        &chain[end..]
    );
    let included = Equations::derive(&BondGraph::from_ron_in(&model, &dir).unwrap()).unwrap();
    let mut inline = derive(&chain);
    assert_same(&included, &mut inline, &same_names);

    let missing = model.replace("parts/stage.ron", "parts/stag.ron");
    let e = BondGraph::from_ron_in(&missing, &dir).unwrap_err();
    let Error::At {
        line,
        column,
        error,
    } = e
    else {
        panic!("{e}")
    };
    assert_eq!((line, column), place(&missing, "\"parts/stag.ron\""));
    assert!(matches!(*error, Error::ComponentFile { ref path, .. } if path == "parts/stag.ron"));
    let escaping = model.replace("parts/stage.ron", "../stage.ron");
    let e = BondGraph::from_ron_in(&escaping, &dir).unwrap_err();
    assert!(e.to_string().contains("no absolute path, no `..`"), "{e}");
    let e = BondGraph::from_ron(&model).unwrap_err();
    assert!(e.to_string().contains("no folder to find it in"), "{e}");

    // An error in the component file is shown in that file.
    let bad = std::fs::read_to_string(dir.join("parts/stage.ron"))
        .unwrap()
        .replace("(from: \"v\", to: \"mass\")", "(from: \"v\", to: \"mas\")");
    std::fs::write(dir.join("parts/stage.ron"), &bad).unwrap();
    let e = BondGraph::from_ron_in(&model, &dir).unwrap_err();
    let (l, c) = place(&bad, "\"mas\"");
    assert!(
        e.to_string()
            .contains(&format!("stage.ron: {l}:{c}: unknown element `mas`")),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_library_component_reads_and_builds() {
    for name in library::names() {
        let c = library::component(name).unwrap().unwrap();
        assert_eq!(c.name(), name);
        assert!(!c.ports().is_empty(), "{name} has ports");
        assert!(
            library::text(name).unwrap().starts_with("//"),
            "{name} says what it is"
        );
    }
    assert!(library::component("no such part").is_none());
}
