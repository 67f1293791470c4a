//! `bondkit fmu FILE --out model.fmu`: an FMI 2.0 FMU (Model Exchange and
//! Co-Simulation).

use std::path::PathBuf;

use crate::failure::Failure;

#[derive(clap::Args)]
pub struct Args {
    /// The model file (RON).
    file: PathBuf,
    /// The FMU to write.
    #[arg(long)]
    out: PathBuf,
    /// The C compiler that builds its library (default: $CC, else cc).
    #[arg(long)]
    cc: Option<String>,
}

pub fn run(args: &Args) -> Result<(), Failure> {
    crate::output::distinct_files(&[&args.file], &[("--out", &args.out)])?;
    let (mut eq, _) = super::load_and_derive(&args.file)?;
    let mut options = fmu::Options {
        generator: format!(
            "bondkit {} from {}",
            env!("CARGO_PKG_VERSION"),
            args.file.display()
        ),
        ..fmu::Options::default()
    };
    if let Some(cc) = &args.cc {
        options.compiler.clone_from(cc);
    }
    let zip = fmu::export(&mut eq, &options)
        .map_err(|e| Failure::input(format!("{}: {e}", args.file.display())))?;
    std::fs::write(&args.out, zip)
        .map_err(|e| Failure::input(format!("{}: cannot write: {e}", args.out.display())))
}
