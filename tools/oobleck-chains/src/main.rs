//! `oobleck-chains`: contact-network statistics of a shear run per frame: Z with and
//! without rattlers, frictional and sliding fractions, P(f/<f>), the fabric tensor
//! and force chains (clusters of strong contacts: sizes, lengths, orientations,
//! spanning of the gradient direction). Methods in `oobleck_analysis::network` and
//! `graph`; columns in `docs/formats.md` ("Analysis outputs").

use std::process::ExitCode;

use anyhow::Result;
use clap::Parser;
use oobleck_analysis::outputs::{run_chains, ChainOptions};
use oobleck_cli::{FrameArgs, Quiet};

/// Contact networks and force chains of oobleck-shear frames.
#[derive(Parser, Debug)]
#[command(version = oobleck_cli::VERSION, about, after_help = oobleck_cli::exit::EXIT_STATUS_HELP)]
struct Args {
    #[command(flatten)]
    frames: FrameArgs,
    #[command(flatten)]
    quiet: Quiet,
    /// Strong contacts (force chains): normal force above this times the frame's mean.
    #[arg(long, default_value_t = 1.0)]
    threshold: f64,
    /// Bins of P(f/<f>).
    #[arg(long, default_value_t = 50)]
    force_bins: usize,
    /// Upper end of the P(f/<f>) histogram.
    #[arg(long, default_value_t = 5.0)]
    force_max: f64,
}

fn main() -> ExitCode {
    oobleck_cli::generate::on_request::<Args>();
    oobleck_cli::exit::main("oobleck-chains", || run(Args::parse()))
}

fn run(a: Args) -> Result<()> {
    let input = a.frames.input()?;
    let report = run_chains(
        &input,
        ChainOptions { threshold: a.threshold, force_bins: a.force_bins, force_max: a.force_max },
        env!("CARGO_PKG_VERSION"),
    )?;
    a.quiet.report(&report);
    Ok(())
}
