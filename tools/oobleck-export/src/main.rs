//! `oobleck-export`: frames and contacts of a shear run to a GSD file (HOOMD schema)
//! for OVITO: the box with its Lees-Edwards tilt, diameters, species types, contacts
//! as bonds with their forces as per-bond `log/bonds/*` arrays. Layout in
//! `oobleck_analysis::hoomd` and `docs/formats.md` ("Analysis outputs").

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;
use oobleck_analysis::outputs::{run_export, ToolInput};

/// Export oobleck-shear frames and contacts to GSD.
#[derive(Parser, Debug)]
#[command(version = oobleck_cli::VERSION, about, after_help = oobleck_cli::exit::EXIT_STATUS_HELP)]
struct Args {
    /// Run directory of oobleck-shear (reads its frames.h5 and, when present, interactions.parquet).
    run_dir: PathBuf,
    /// Output GSD file [default: RUN_DIR/frames.gsd].
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: Option<PathBuf>,
    #[command(flatten)]
    selection: oobleck_cli::SelectionArgs,
    #[command(flatten)]
    quiet: oobleck_cli::Quiet,
}

fn main() -> ExitCode {
    oobleck_cli::generate::on_request::<Args>();
    oobleck_cli::exit::main("oobleck-export", || run(Args::parse()))
}

fn run(a: Args) -> Result<()> {
    let output = a.output.unwrap_or_else(|| a.run_dir.join("frames.gsd"));
    let input = ToolInput { out_dir: a.run_dir.clone(), run_dir: a.run_dir, selection: a.selection.selection()?, csv: false };
    let report = run_export(&input, &output, env!("CARGO_PKG_VERSION"))?;
    a.quiet.report(&report);
    Ok(())
}
