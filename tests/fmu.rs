//! `bondkit fmu`: the archive it writes (read back by a zip reader of the
//! test's own), its model description, and its errors. FMPy's checks of the
//! same FMUs are in `tests/fmu/check_fmpy.py` (the FMPy stage of `.ci/run`).

use std::path::Path;
use std::process::{Command, Output};

#[path = "support/scratch.rs"]
mod support;
use support::scratch;

fn bondkit(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bondkit"))
        .args(args)
        .output()
        .expect("bondkit runs")
}

fn has_compiler() -> bool {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let found = Command::new(&cc)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        #[allow(clippy::print_stderr)] // says why the test did nothing
        {
            eprintln!("skipped: no C compiler (`{cc}`) found");
        }
    }
    found
}

fn u16_at(b: &[u8], i: usize) -> usize {
    usize::from(u16::from_le_bytes([b[i], b[i + 1]]))
}

fn u32_at(b: &[u8], i: usize) -> usize {
    u32::from_le_bytes(b[i..i + 4].try_into().expect("4 bytes")) as usize
}

/// The entries of a zip of stored files, read through its central directory
/// (as zip readers do), each checked against its local header.
fn entries(zip: &[u8]) -> Vec<(String, Vec<u8>)> {
    let end = zip.len() - 22;
    assert_eq!(
        &zip[end..end + 4],
        b"PK\x05\x06",
        "end of central directory"
    );
    let (count, mut at) = (u16_at(zip, end + 10), u32_at(zip, end + 16));
    let mut out = Vec::new();
    for _ in 0..count {
        assert_eq!(&zip[at..at + 4], b"PK\x01\x02", "central header");
        assert_eq!(u16_at(zip, at + 10), 0, "stored");
        let size = u32_at(zip, at + 20);
        let name_len = u16_at(zip, at + 28);
        let local = u32_at(zip, at + 42);
        let name = String::from_utf8(zip[at + 46..at + 46 + name_len].to_vec()).expect("UTF-8");
        assert_eq!(
            &zip[local..local + 4],
            b"PK\x03\x04",
            "local header of {name}"
        );
        let data_at = local + 30 + u16_at(zip, local + 26) + u16_at(zip, local + 28);
        out.push((name, zip[data_at..data_at + size].to_vec()));
        at += 46 + name_len + u16_at(zip, at + 30) + u16_at(zip, at + 32);
    }
    out
}

#[test]
fn an_fmu_holds_its_description_sources_and_library() {
    if !has_compiler() {
        return;
    }
    let dir = scratch("contents");
    let fmu = dir.join("msd.fmu");
    let out = bondkit(&[
        "fmu",
        "examples/models/mass-spring-damper.ron",
        "--out",
        fmu.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let zip = std::fs::read(&fmu).expect("written");
    let files = entries(&zip);
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        [
            "modelDescription.xml",
            "sources/model.c",
            "sources/config.h",
            "sources/fmi2.c",
            "binaries/linux64/mass_spring_damper.so"
        ]
    );
    // An ELF shared object.
    assert_eq!(&files[4].1[..4], b"\x7fELF");
    let xml = String::from_utf8(files[0].1.clone()).expect("UTF-8");
    // 3 states, 3 derivatives, the input F, the output x, 3 parameters, with
    // value references 0, 1, … in that order.
    assert_eq!(xml.matches("<ScalarVariable").count(), 11);
    for vr in 0..11 {
        assert!(xml.contains(&format!("valueReference=\"{vr}\"")), "{vr}");
    }
    for needle in [
        r#"<ModelExchange modelIdentifier="mass_spring_damper""#,
        r#"<CoSimulation modelIdentifier="mass_spring_damper""#,
        r#"name="q_spring" valueReference="1""#,
        r#"<Real start="0.1"/>"#,
        r#"name="der(q_spring)" valueReference="4""#,
        r#"<Real derivative="2"/>"#,
        r#"name="F" valueReference="6" description="input; follows sin(t) until set" causality="input""#,
        r#"name="x" valueReference="7""#,
        r#"causality="output""#,
        r#"name="k" valueReference="9" description="parameter" causality="parameter" variability="fixed""#,
        r#"<Real start="50.0"/>"#,
    ] {
        assert!(xml.contains(needle), "{needle} in\n{xml}");
    }
    // The output is variable 8, the derivatives 4 to 6.
    assert!(xml.contains("<Outputs>\n      <Unknown index=\"8\"/>\n    </Outputs>"));
    let derivatives = "<Derivatives>\n      <Unknown index=\"4\"/>\n      <Unknown index=\"5\"/>\n      <Unknown index=\"6\"/>\n    </Derivatives>";
    assert!(xml.contains(derivatives), "{xml}");
    // The same model gives the same FMU.
    let again = dir.join("again.fmu");
    let out = bondkit(&[
        "fmu",
        "examples/models/mass-spring-damper.ron",
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let second = entries(&std::fs::read(&again).expect("written"));
    assert_eq!(files[..4], second[..4]);
    std::fs::remove_dir_all(dir).expect("cleaned up");
}

#[test]
fn a_missing_compiler_is_named() {
    let dir = scratch("no-cc");
    let fmu = dir.join("m.fmu");
    let out = bondkit(&[
        "fmu",
        "examples/models/pendulum.ron",
        "--out",
        fmu.to_str().unwrap(),
        "--cc",
        "/nonexistent/cc",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("no C compiler: `/nonexistent/cc` could not be run"),
        "{err}"
    );
    assert!(!fmu.exists());
    std::fs::remove_dir_all(dir).expect("cleaned up");
}

#[test]
fn the_model_file_is_never_overwritten() {
    let dir = scratch("overwrite");
    let model = dir.join("m.ron");
    std::fs::copy("examples/models/pendulum.ron", &model).expect("copied");
    let out = bondkit(&[
        "fmu",
        model.to_str().unwrap(),
        "--out",
        model.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("refusing to overwrite it"));
    let text = std::fs::read_to_string(&model).expect("still there");
    assert_eq!(
        text,
        std::fs::read_to_string(Path::new("examples/models/pendulum.ron")).unwrap()
    );
    std::fs::remove_dir_all(dir).expect("cleaned up");
}
