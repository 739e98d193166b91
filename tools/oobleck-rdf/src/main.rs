//! `oobleck-rdf`: radial distribution function g(r) of a shear run, total and per
//! species pair, against the centre distance or the scaled gap, the angular
//! g(r, theta) in the flow-gradient plane and the contact-angle distribution,
//! averaged over frames. Methods in `oobleck_analysis::rdf`; columns in
//! `docs/formats.md` ("Analysis outputs").

use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, ValueEnum};
use oobleck_analysis::outputs::run_rdf;
use oobleck_analysis::rdf::{RdfParams, RdfVariable};
use oobleck_cli::{FrameArgs, Quiet};

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Variable {
    /// centre distance r, units of a
    R,
    /// gap over the mean radius of the pair
    Gap,
}

/// g(r) of oobleck-shear frames, with Lees-Edwards minimum images.
#[derive(Parser, Debug)]
#[command(version = oobleck_cli::VERSION, about, after_help = oobleck_cli::exit::EXIT_STATUS_HELP)]
struct Args {
    #[command(flatten)]
    frames: FrameArgs,
    #[command(flatten)]
    quiet: Quiet,
    /// Binning variable.
    #[arg(long, value_enum, default_value_t = Variable::R)]
    variable: Variable,
    /// Lower end of the range [default: 0 for r, -0.2 for gap].
    #[arg(long)]
    min: Option<f64>,
    /// Upper end of the range [default: 6 a for r, 2 for gap, lowered to what half the smallest box edge allows].
    #[arg(long)]
    max: Option<f64>,
    /// Bins of g.
    #[arg(long, default_value_t = 120)]
    bins: usize,
    /// r bins of the angular map g(r, theta).
    #[arg(long, default_value_t = 30)]
    angular_r_bins: usize,
    /// theta bins over [0, pi) (angular map and contact angles).
    #[arg(long, default_value_t = 36)]
    theta_bins: usize,
}

fn main() -> ExitCode {
    oobleck_cli::generate::on_request::<Args>();
    oobleck_cli::exit::main("oobleck-rdf", || run(Args::parse()))
}

fn run(a: Args) -> Result<()> {
    let variable = match a.variable {
        Variable::R => RdfVariable::Distance,
        Variable::Gap => RdfVariable::ScaledGap,
    };
    let (dmin, dmax) = match variable {
        RdfVariable::Distance => (0.0, 6.0),
        RdfVariable::ScaledGap => (-0.2, 2.0),
    };
    let cap_max = a.max.is_none();
    let params = RdfParams {
        variable,
        min: a.min.unwrap_or(dmin),
        max: a.max.unwrap_or(dmax),
        bins: a.bins,
        angular_r_bins: a.angular_r_bins,
        theta_bins: a.theta_bins,
    };
    let input = a.frames.input()?;
    let report = run_rdf(&input, params, cap_max, env!("CARGO_PKG_VERSION"))?;
    a.quiet.report(&report);
    Ok(())
}
