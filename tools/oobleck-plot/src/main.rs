//! `oobleck-plot`: PNG or SVG pictures of oobleck outputs (format from the output's
//! extension). Figures in the `oobleck_plot` library of this crate.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};
use oobleck_plot::{figures, render};

/// Plots of oobleck runs and analyses.
#[derive(Parser, Debug)]
#[command(version = oobleck_cli::VERSION, about, after_help = oobleck_cli::exit::EXIT_STATUS_HELP)]
struct Args {
    #[command(flatten)]
    quiet: oobleck_cli::Quiet,
    #[command(subcommand)]
    what: What,
    /// Output image (.png or .svg).
    #[arg(short = 'o', long = "output", value_name = "FILE", global = true, default_value = "plot.png")]
    output: PathBuf,
    /// Width in pixels.
    #[arg(long, default_value_t = 800, global = true)]
    width: u32,
    /// Height in pixels.
    #[arg(long, default_value_t = 600, global = true)]
    height: u32,
}

#[derive(Subcommand, Debug)]
enum What {
    /// A column against another of a table (series.parquet, chains.parquet, order.parquet...).
    Series {
        /// The table.
        table: PathBuf,
        /// Columns on the vertical axis, one line each, comma-separated (sharing a unit), e.g.
        /// `eta_r,eta_hydro,eta_contact,eta_dashpot` or `n1,n2`.
        #[arg(long, value_delimiter = ',', default_value = "eta_r")]
        y: Vec<String>,
        /// Column on the horizontal axis.
        #[arg(long, default_value = "strain")]
        x: String,
        /// Logarithmic vertical axis.
        #[arg(long)]
        log_y: bool,
    },
    /// A flow curve (log-log, error bars from the `<y>_err` column) of an oobleck-viscosity --collect table.
    FlowCurve {
        /// The tables (one curve each).
        #[arg(required = true)]
        tables: Vec<PathBuf>,
        /// Column on the vertical axis.
        #[arg(long, default_value = "eta_r")]
        y: String,
        /// Column on the horizontal axis (phi, shear_rate...).
        #[arg(long, default_value = "phi")]
        x: String,
        /// Linear horizontal axis (for phi), instead of logarithmic.
        #[arg(long)]
        linear_x: bool,
    },
    /// Cost (CPU s per strain) against the relative paired error of an oobleck-accuracy table, log-log.
    Accuracy {
        /// The table.
        table: PathBuf,
        /// Quantity whose error is plotted (eta_r, n1, z).
        #[arg(long, default_value = "eta_r")]
        y: String,
    },
    /// g(r) from an oobleck-rdf rdf.parquet.
    Rdf {
        /// The table.
        table: PathBuf,
        /// Pairs to draw (all, 0-0, 0-1...); every pair when absent.
        #[arg(long)]
        pair: Vec<String>,
    },
    /// The g(r, theta) map from an oobleck-rdf rdf_angular.parquet.
    RdfMap {
        /// The table.
        table: PathBuf,
        /// Upper end of the colour scale [default: the largest g].
        #[arg(long)]
        g_max: Option<f64>,
    },
    /// P(f/<f>) from an oobleck-chains force_distribution.parquet.
    Force {
        /// The table.
        table: PathBuf,
    },
    /// Cluster sizes from an oobleck-chains cluster_sizes.parquet.
    Clusters {
        /// The table.
        table: PathBuf,
    },
    /// A slice of one frame: particles and contact forces.
    Slice {
        /// Run directory of oobleck-shear.
        run_dir: PathBuf,
        /// Frame index [default: the last].
        #[arg(long)]
        frame: Option<usize>,
        /// Height of the slice plane along z, units of a (3D) [default: mid-box].
        #[arg(long)]
        z: Option<f64>,
        /// Extra width in pixels of the line of the largest force.
        #[arg(long, default_value_t = 6.0)]
        max_width: f64,
    },
}

fn main() -> ExitCode {
    oobleck_cli::generate::on_request::<Args>();
    oobleck_cli::exit::main("oobleck-plot", || run(Args::parse()))
}

fn run(a: Args) -> Result<()> {
    let quiet = a.quiet;
    let size = (a.width, a.height);
    let params = format!("{:?}", a.what);
    let version = env!("CARGO_PKG_VERSION");
    match &a.what {
        What::Series { table, y, x, log_y } => {
            render(&figures::series(table, x, y, *log_y)?, &a.output, size, &figures::provenance(version, &params, &[table.clone()])?)?
        }
        What::FlowCurve { tables, y, x, linear_x } => {
            render(&figures::flow_curve(tables, x, y, !*linear_x)?, &a.output, size, &figures::provenance(version, &params, tables)?)?
        }
        What::Accuracy { table, y } => {
            render(&figures::accuracy(table, y)?, &a.output, size, &figures::provenance(version, &params, &[table.clone()])?)?
        }
        What::Rdf { table, pair } => {
            render(&figures::rdf(table, pair)?, &a.output, size, &figures::provenance(version, &params, &[table.clone()])?)?
        }
        What::RdfMap { table, g_max } => {
            render(&figures::rdf_map(table, *g_max)?, &a.output, size, &figures::provenance(version, &params, &[table.clone()])?)?
        }
        What::Force { table } => {
            render(&figures::force_distribution(table)?, &a.output, size, &figures::provenance(version, &params, &[table.clone()])?)?
        }
        What::Clusters { table } => {
            render(&figures::cluster_sizes(table)?, &a.output, size, &figures::provenance(version, &params, &[table.clone()])?)?
        }
        What::Slice { run_dir, frame, z, max_width } => {
            let fig = figures::slice(run_dir, *frame, *z, *max_width)?;
            let inputs = [run_dir.join("frames.h5"), run_dir.join("interactions.parquet")];
            render(&fig, &a.output, size, &figures::provenance(version, &params, &inputs)?)?
        }
    }
    quiet.line(format_args!("wrote {}", a.output.display()));
    Ok(())
}
