//! `bondkit formation laws`: the documented JSON, a LaTeX document that
//! compiles, and errors that name what is wrong.

use std::process::{Command, Output};

fn bondkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bondkit"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the binary runs")
}

fn laws(scenario: &str, more: &[&str]) -> String {
    let mut args = vec!["formation", "laws", scenario];
    args.extend_from_slice(more);
    let o = bondkit(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).unwrap()
}

#[test]
fn json_has_one_object_per_robot_with_the_documented_fields() {
    let json: serde_json::Value =
        serde_json::from_str(&laws("scenarios/paper/s1.ron", &["--format", "json"])).unwrap();
    let robots = json.as_array().unwrap();
    let names: Vec<&str> = robots
        .iter()
        .map(|r| r["robot"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["R0", "R1", "R2", "R3", "R4", "R5"]);
    let r1 = &robots[1];
    assert_eq!(r1["role"], "scheme A");
    assert_eq!(r1["equation"], "eq. 2");
    let terms = r1["terms"].as_array().unwrap();
    let sources: Vec<&str> = terms
        .iter()
        .map(|t| t["source"].as_str().unwrap())
        .collect();
    assert_eq!(
        sources,
        ["link to R0", "link to R2", "obstacle 0", "friction"]
    );
    assert_eq!(terms[0]["equation"], "eq. 3-6");
    assert_eq!(terms[3]["ux"], "-b_r * v_x");
    assert_eq!(terms[3]["uy"], "-b_r * v_y");
    // Every name the expressions use is listed with a meaning, or is a parameter.
    let listed: Vec<&str> = r1["symbols"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            assert!(!s["meaning"].as_str().unwrap().is_empty());
            s["name"].as_str().unwrap()
        })
        .chain(
            r1["parameters"]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| p["name"].as_str().unwrap()),
        )
        .collect();
    for text in [&r1["ux"], &r1["uy"]] {
        for word in text
            .as_str()
            .unwrap()
            .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        {
            let numeric = word.chars().next().is_none_or(|c| c.is_ascii_digit());
            assert!(numeric || listed.contains(&word), "`{word}` is not listed");
        }
    }
    assert_eq!(r1["states"][0]["state"], "q_L_R1_R0_k");
    assert_eq!(r1["states"][0]["equals"], "l_R0 - 2");
    assert_eq!(r1["states"][0]["substituted"], true);
}

/// The commands the LaTeX output may use (docs/cli.md lists them): a TeX
/// installation with `amsmath` and `geometry` knows them all.
const LATEX_COMMANDS: &[&str] = &[
    "documentclass",
    "usepackage",
    "allowdisplaybreaks",
    "begin",
    "end",
    "section",
    "subsection",
    "subsubsection",
    "item",
    "frac",
    "sqrt",
    "left",
    "right",
    "cdot",
    "mathrm",
    "operatorname",
    "sin",
    "cos",
    "tan",
    "exp",
    "ln",
    "min",
    "max",
    "infty",
    "textbackslash",
    "quad",
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "varepsilon",
    "zeta",
    "eta",
    "theta",
    "vartheta",
    "iota",
    "kappa",
    "lambda",
    "mu",
    "nu",
    "xi",
    "pi",
    "rho",
    "sigma",
    "tau",
    "phi",
    "varphi",
    "chi",
    "psi",
    "omega",
    "Gamma",
    "Delta",
    "Theta",
    "Lambda",
    "Xi",
    "Pi",
    "Sigma",
    "Phi",
    "Psi",
    "Omega",
    "Upsilon",
    "upsilon",
];

/// A LaTeX-free check that a document compiles: balanced braces, `$` and
/// `\left`/`\right`, environments closed in order, and only known commands.
fn check_latex(doc: &str) {
    let mut depth = 0i64;
    let mut environments: Vec<String> = Vec::new();
    let (mut dollars, mut lefts) = (0usize, 0i64);
    let chars: Vec<char> = doc.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        match chars[i] {
            '\\' => {
                let next = chars.get(i + 1).copied().unwrap_or(' ');
                if !next.is_ascii_alphabetic() {
                    // An escaped character, or \\ (a line break).
                    assert!("\\#$%&_{}^~".contains(next), "bad escape \\{next}");
                    i += 2;
                    continue;
                }
                let start = i + 1;
                i = start;
                while i < chars.len() && chars[i].is_ascii_alphabetic() {
                    i += 1;
                }
                let name: String = chars[start..i].iter().collect();
                assert!(
                    LATEX_COMMANDS.contains(&name.as_str()),
                    "unknown command \\{name}"
                );
                if chars.get(i) == Some(&'*') {
                    i += 1;
                }
                match name.as_str() {
                    "left" => lefts += 1,
                    "right" => lefts -= 1,
                    "begin" | "end" => {
                        let close = doc[..].chars().skip(i).position(|c| c == '}').unwrap();
                        let env: String = chars[i + 1..i + close].iter().collect();
                        if name == "begin" {
                            environments.push(env);
                        } else {
                            assert_eq!(environments.pop().as_deref(), Some(env.as_str()));
                        }
                    }
                    _ => {}
                }
                continue;
            }
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                assert!(depth >= 0, "a `}}` closes nothing");
            }
            '$' => dollars += 1,
            _ => {}
        }
        i += 1;
    }
    assert_eq!(depth, 0, "unbalanced braces");
    assert_eq!(dollars % 2, 0, "unbalanced $");
    assert_eq!(lefts, 0, "unbalanced \\left and \\right");
    assert!(environments.is_empty(), "unclosed {environments:?}");
}

#[test]
fn latex_is_a_standalone_document_with_known_commands_only() {
    for scenario in ["s1.ron", "s1-moving.ron", "s3.ron"] {
        let doc = laws(
            &format!("scenarios/paper/{scenario}"),
            &["--format", "latex"],
        );
        assert!(doc.starts_with("\\documentclass{article}"));
        assert!(doc.contains("\\begin{document}") && doc.trim_end().ends_with("\\end{document}"));
        check_latex(&doc);
    }
}

#[test]
fn the_checker_refuses_what_would_not_compile() {
    let good = "\\begin{document}$x_{1}$\\end{document}";
    check_latex(good);
    for bad in [
        "\\begin{document}$x_{1$\\end{document}",
        "\\begin{document}$x$$\\end{document}",
        "\\begin{document}\\unknown\\end{document}",
        "\\begin{document}\\begin{align*}\\end{document}",
        "\\begin{document}$\\left(x$\\end{document}",
    ] {
        let bad = bad.to_string();
        assert!(
            std::panic::catch_unwind(|| check_latex(&bad)).is_err(),
            "{bad}"
        );
    }
}

#[test]
fn one_robot_is_chosen_by_name_and_an_unknown_one_is_refused() {
    let text = laws("scenarios/paper/s1.ron", &["--robot", "R4"]);
    assert!(text.contains("\nR4 (scheme B, eq. 2)\n"), "{text}");
    assert!(!text.contains("\nR1 ("));
    let o = bondkit(&[
        "formation",
        "laws",
        "scenarios/paper/s1.ron",
        "--robot",
        "R9",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("unknown robot `R9` (its robots: R0, R1, R2, R3, R4, R5)"),
        "{err}"
    );
}

#[test]
fn latex_compiles_with_pdflatex_where_it_is_installed() {
    let found = Command::new("pdflatex").arg("--version").output();
    if !found.is_ok_and(|o| o.status.success()) {
        #[allow(clippy::print_stderr)] // says why the test did nothing
        {
            eprintln!("skipped: pdflatex not found; the LaTeX-free check stands in");
        }
        return;
    }
    let dir = std::env::temp_dir().join(format!("bondkit-laws-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for scenario in ["s1", "s3"] {
        let doc = laws(
            &format!("scenarios/paper/{scenario}.ron"),
            &["--format", "latex"],
        );
        std::fs::write(dir.join(format!("{scenario}.tex")), doc).unwrap();
        let o = Command::new("pdflatex")
            .args(["-interaction=nonstopmode", "-halt-on-error"])
            .arg(format!("{scenario}.tex"))
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
        assert!(dir.join(format!("{scenario}.pdf")).exists());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_malformed_scenario_is_refused_at_its_place() {
    let dir = std::env::temp_dir().join(format!("bondkit-laws-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string("scenarios/paper/s1.ron")
        .unwrap()
        .replace("kp: 61.0", "kp: -61.0");
    let path = dir.join("bad.ron");
    std::fs::write(&path, text).unwrap();
    let o = bondkit(&["formation", "laws", path.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad.ron:21:13: error: K_P must be positive, got -61"),
        "{err}"
    );
    assert!(o.stdout.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn controller_code_is_one_robots_law_in_the_language_asked() {
    let run = |lang: &str| {
        let args = [
            "formation",
            "controller",
            "scenarios/paper/s2.ron",
            "--robot",
            "R3",
            "--format",
            lang,
        ];
        let out = bondkit(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).expect("UTF-8")
    };
    let c = run("c");
    // R3 of S2: its law and nothing of another robot's; the field is a callback.
    assert!(c.contains("void s2_r3_control(const double s["), "{c}");
    assert!(!c.contains("s2_r2_"));
    assert!(c.contains("double phi_fx(double, double);"));
    let rust = run("rust");
    assert!(rust.contains("pub fn control(s: &[f64; "), "{rust}");
    assert!(rust.contains("pub trait Externals"));
    // The robot is required: without it clap says so (exit 2).
    let out = bondkit(&["formation", "controller", "scenarios/paper/s2.ron"]);
    assert_eq!(out.status.code(), Some(2));
}
