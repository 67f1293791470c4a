//! FMI 2.0 FMUs (Model Exchange and Co-Simulation) of derived bond-graph
//! equations.
//!
//! An FMU (Functional Mock-up Unit) is a zip file that simulation tools
//! (FMPy, OpenModelica, Simulink, Dymola) load as a model: an XML
//! description of its variables and a shared library implementing the FMI C
//! interface. In Model Exchange the tool integrates the states itself; the
//! FMU gives it the derivatives ẋ = f(t, x, u, p) and the outputs. In
//! Co-Simulation the FMU integrates itself from one communication point to
//! the next; ours with Dormand–Prince 5(4) and adaptive steps.
//!
//! [`export`] builds one from a model's [`Equations`]:
//!
//! - `modelDescription.xml`: the states (with their start values), their
//!   derivatives, the inputs, the sensor outputs and the parameters (fixed:
//!   set before initialisation), each with a description;
//! - `sources/`: the C code of `bondkit derive --format c` (`model.c`), the
//!   FMI functions of both kinds (`fmi2.c`, with our own declarations of the
//!   FMI types)
//!   and `config.h` tying them together;
//! - `binaries/linux64/IDENTIFIER.so`, built from those sources by the system
//!   C compiler (`cc`, or `$CC`).
//!
//! The identifier is the model's name as a C identifier (`DC motor` →
//! `dc_motor`). An input follows the model's law of time (`V = sin(100 t)`)
//! until the importing tool sets it; from then on it holds the value set.
//!
//! ```no_run
//! use bondgraph::prelude::*;
//!
//! let text = std::fs::read_to_string("examples/models/dc-motor.ron")?;
//! let mut eq = Equations::derive(&BondGraph::from_ron(&text)?)?;
//! let zip = fmu::export(&mut eq, &fmu::Options::default())?;
//! std::fs::write("dc-motor.fmu", zip)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Limits
//! One Co-Simulation method (Dormand–Prince 5(4)), Linux 64-bit binaries only,
//! explicit models only (no mass matrix, no implicit algebraic equations), no
//! units (models carry none), no directional derivatives and no saved FMU
//! states.

mod description;
mod error;
mod zip;

use std::path::{Path, PathBuf};
use std::process::Command;

use bondgraph::equations::Equations;
use bondgraph::symbolic::codegen;

pub use error::{Error, Result};

/// The FMI functions, written once for every model.
const FMI2_C: &str = include_str!("fmi2.c");

/// How [`export`] builds the library.
#[derive(Debug, Clone)]
pub struct Options {
    /// The C compiler to run.
    pub compiler: String,
    /// Where to build (a directory of its own is made in it and removed).
    pub build_dir: PathBuf,
    /// Who made the FMU, for its description and the code's header.
    pub generator: String,
}

impl Default for Options {
    /// `$CC` or `cc`, in the system's temporary directory.
    fn default() -> Self {
        Options {
            compiler: std::env::var("CC").unwrap_or_else(|_| "cc".into()),
            build_dir: std::env::temp_dir(),
            generator: format!("bondkit {}", env!("CARGO_PKG_VERSION")),
        }
    }
}

/// A GUID for the FMU from its description: a 128-bit FNV-1a hash, so the
/// same model gives the same FMU.
fn guid(text: &str) -> String {
    let mut h: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    for b in text.bytes() {
        h ^= u128::from(b);
        h = h.wrapping_mul(0x0000_0000_0100_0000_0000_0000_0000_013B);
    }
    let s = format!("{h:032x}");
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &s[..8],
        &s[8..12],
        &s[12..16],
        &s[16..20],
        &s[20..]
    )
}

/// `config.h`: the generated model included, its names given the ones
/// `fmi2.c` uses.
fn config(prefix: &str, guid: &str) -> String {
    let up = prefix.to_uppercase();
    let mut text = format!(
        "/* Ties the generated model to fmi2.c. */\n#include \"model.c\"\n#define BK_GUID \"{guid}\"\n"
    );
    for (ours, theirs) in [
        ("NX", "N_STATES"),
        ("NU", "N_INPUTS"),
        ("NY", "N_OUTPUTS"),
        ("NP", "N_PARAMETERS"),
    ] {
        text += &format!("#define BK_{ours} {up}_{theirs}\n");
    }
    for array in ["STATE_START", "PARAMETER_VALUES"] {
        text += &format!("#define BK_{array} {up}_{array}\n");
    }
    for f in ["rhs", "outputs", "inputs"] {
        text += &format!("#define bk_{f} {prefix}_{f}\n");
    }
    text
}

/// The FMU of `eq` as the bytes of its zip file.
///
/// # Errors
/// [`Error::Model`] for equations that cannot be generated (implicit ones);
/// [`Error::DuplicateName`] when two variables share a name;
/// [`Error::NoCompiler`] when the C compiler does not start and
/// [`Error::CompilerFailed`] when it fails; [`Error::Io`] for the build
/// directory.
pub fn export(eq: &mut Equations, options: &Options) -> Result<Vec<u8>> {
    let unit = bondgraph::codegen::unit(eq, &options.generator)?;
    let model_c = codegen::c(&eq.arena, &unit)?;
    let identifier = unit.prefix.clone();
    let time = eq.arena.lookup_time();
    let defaults: Vec<(_, f64)> = eq.parameters.iter().map(|(p, v)| (p.symbol, *v)).collect();
    let input_start: Vec<f64> = eq
        .inputs
        .iter()
        .map(|u| {
            let at_zero = |law| {
                eq.arena.eval(law, &|s| {
                    if Some(s) == time {
                        Some(0.0)
                    } else {
                        defaults.iter().find(|d| d.0 == s).map(|d| d.1)
                    }
                })
            };
            u.value.map_or(Ok(0.0), at_zero)
        })
        .collect::<std::result::Result<_, _>>()?;
    // The GUID hashes the description without it, and the code.
    let draft = description::write(eq, &identifier, "", &options.generator, &input_start)?;
    let guid = guid(&(draft + &model_c));
    let xml = description::write(eq, &identifier, &guid, &options.generator, &input_start)?;
    let config = config(&identifier, &guid);
    let library = build(
        &options.compiler,
        &options.build_dir,
        &identifier,
        &[
            ("model.c", &model_c),
            ("config.h", &config),
            ("fmi2.c", FMI2_C),
        ],
    )?;
    let entries = vec![
        ("modelDescription.xml".to_string(), xml.into_bytes()),
        ("sources/model.c".into(), model_c.into_bytes()),
        ("sources/config.h".into(), config.into_bytes()),
        ("sources/fmi2.c".into(), FMI2_C.as_bytes().to_vec()),
        (format!("binaries/linux64/{identifier}.so"), library),
    ];
    Ok(zip::archive(&entries))
}

/// Compiles `sources` (`fmi2.c` the main one) into a shared library in a
/// directory of its own under `dir`; returns the library's bytes.
fn build(
    compiler: &str,
    dir: &Path,
    identifier: &str,
    sources: &[(&str, &str)],
) -> Result<Vec<u8>> {
    let dir = dir.join(format!("bondkit-fmu-{}-{identifier}", std::process::id()));
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    let result = (|| {
        for (name, text) in sources {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(io(&path))?;
        }
        let library = dir.join(format!("{identifier}.so"));
        let out = Command::new(compiler)
            .args([
                "-std=c99",
                "-shared",
                "-fPIC",
                "-O2",
                "-ffp-contract=off",
                "-o",
            ])
            .arg(&library)
            .arg(dir.join("fmi2.c"))
            .arg("-lm")
            .output()
            .map_err(|e| Error::NoCompiler {
                compiler: compiler.to_string(),
                reason: e.to_string(),
            })?;
        if !out.status.success() {
            return Err(Error::CompilerFailed {
                compiler: compiler.to_string(),
                stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
            });
        }
        std::fs::read(&library).map_err(io(&library))
    })();
    // The build directory is ours; failing to remove it loses nothing.
    let _ = std::fs::remove_dir_all(&dir);
    result
}

#[cfg(test)]
mod tests {
    use super::guid;

    #[test]
    fn guids_are_braced_hex_and_differ_by_content() {
        let g = guid("a");
        assert_eq!(g.len(), 38);
        assert!(g.starts_with('{') && g.ends_with('}'));
        assert_eq!(g.matches('-').count(), 4);
        assert_ne!(g, guid("b"));
        assert_eq!(g, guid("a"));
    }
}
