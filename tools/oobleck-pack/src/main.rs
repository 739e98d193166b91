//! `oobleck-pack`: initial packings of spheres in a periodic box.
//!
//! A thin binary over [`oobleck_packing`]: generates a packing at an exact volume
//! fraction (or imports one written by the C++ LF-DEM code), writes it in the
//! H5MD-style packing format and prints its summary.

use anyhow::{Context, Result};
use clap::Parser;
use oobleck_formats::{write_packing, Provenance, SpeciesRow};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::{Dim, SimBox};
use oobleck_packing::{PackReport, PackSpec};
use std::path::PathBuf;

/// Make a packing of spheres (bidisperse 1:1.4 by default) at an exact volume fraction.
#[derive(Parser, Debug)]
#[command(version = oobleck_cli::VERSION, about, after_help = oobleck_cli::exit::EXIT_STATUS_HELP)]
struct Args {
    #[command(flatten)]
    quiet: oobleck_cli::Quiet,
    /// Number of spheres (at least 2).
    #[arg(long, default_value_t = 500)]
    n: usize,
    /// Volume fraction (area fraction with --2d).
    #[arg(long, default_value_t = 0.60)]
    phi: f64,
    /// Random seed (same seed, same bits).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Species as radius:share-of-solid-volume, comma separated.
    #[arg(long, default_value = "1:0.5,1.4:0.5")]
    species: String,
    /// Box aspect ratios lx:ly:lz (x flow, y gradient, z vorticity).
    #[arg(long, default_value = "1:1:1")]
    aspect: String,
    /// 2D monolayer: centres in the x-y plane, phi is the area fraction.
    #[arg(long = "2d")]
    two_d: bool,
    /// Import a configuration written by the C++ LF-DEM code instead of generating one.
    #[arg(long, value_name = "FILE")]
    from_lfdem: Option<PathBuf>,
    /// Output packing file (HDF5).
    #[arg(short, long)]
    output: PathBuf,
}

fn main() -> std::process::ExitCode {
    oobleck_cli::generate::on_request::<Args>();
    oobleck_cli::exit::main("oobleck-pack", run)
}

fn parse_aspect(s: &str) -> Result<[f64; 3]> {
    let v: Vec<f64> = s
        .split(':')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--aspect {s}: expected three numbers lx:ly:lz"))?;
    anyhow::ensure!(v.len() == 3, "--aspect {s}: expected three numbers lx:ly:lz");
    Ok([v[0], v[1], v[2]])
}

fn run() -> Result<()> {
    let args = Args::parse();
    let (simbox, particles, report, table, prov) = if let Some(path) = &args.from_lfdem {
        let cfg = oobleck_packing::lfdem::read_lfdem(path).with_context(|| format!("LF-DEM file {}", path.display()))?;
        let scale = cfg.scale;
        let (simbox, particles) = (cfg.simbox, cfg.particles);
        let report = oobleck_packing::summarise(&simbox, &particles);
        let mut prov = Provenance::new(
            "oobleck-pack",
            env!("CARGO_PKG_VERSION"),
            format!(
                "from_lfdem = {:?}\nlength_scale = {scale} # file lengths times this give units of the smallest radius\n",
                path.display().to_string()
            ),
        );
        prov.add_input(path).with_context(|| format!("cannot hash {}", path.display()))?;
        let table = species_table(&report, &particles, None);
        (simbox, particles, report, table, prov)
    } else {
        let spec = PackSpec {
            n: args.n,
            phi: args.phi,
            species: oobleck_packing::parse_species(&args.species)?,
            aspect: parse_aspect(&args.aspect)?,
            dim: if args.two_d { Dim::Two } else { Dim::Three },
            seed: args.seed,
        };
        let (simbox, particles, report) = oobleck_packing::generate(&spec)?;
        let params = spec_toml(&spec);
        let prov = Provenance::new("oobleck-pack", env!("CARGO_PKG_VERSION"), params).with_seed(args.seed);
        let table = species_table(&report, &particles, Some(&spec));
        (simbox, particles, report, table, prov)
    };
    write_packing(&args.output, &simbox, &particles, &table, &prov).context(oobleck_cli::exit::OutputFailure)?;
    print_summary(args.quiet, &simbox, &report, &table, &args.output);
    Ok(())
}

/// The generator's parameters as TOML (recorded as provenance).
fn spec_toml(spec: &PackSpec) -> String {
    toml::to_string(spec).expect("a packing spec serialises")
}

fn species_table(report: &PackReport, particles: &Particles, spec: Option<&PackSpec>) -> Vec<SpeciesRow> {
    let mut radius = vec![f64::NAN; report.counts.len()];
    for (&s, &a) in particles.species.iter().zip(&particles.radius) {
        radius[s as usize] = a;
    }
    (0..report.counts.len())
        .map(|k| SpeciesRow {
            radius: radius[k],
            share_asked: spec.map(|s| s.species.get(k).map(|x| x.volume_share).unwrap_or(0.0)).unwrap_or(report.achieved_shares[k]),
            share_achieved: report.achieved_shares[k],
            count: report.counts[k],
        })
        .collect()
}

fn print_summary(quiet: oobleck_cli::Quiet, simbox: &SimBox, r: &PackReport, table: &[SpeciesRow], out: &std::path::Path) {
    quiet.line(format_args!("packing: {}", out.display()));
    quiet.line(format_args!(
        "  N = {} ({} )",
        r.counts.iter().sum::<usize>(),
        table
            .iter()
            .map(|t| format!("{} of radius {:.4} [share {:.4}, asked {:.4}]", t.count, t.radius, t.share_achieved, t.share_asked))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    quiet.line(format_args!("  phi = {:.12} ({})", r.phi, simbox.dim.describe()));
    quiet.line(format_args!("  box = {:.6} x {:.6} x {:.6} a (units of the smallest radius)", simbox.lx, simbox.ly, simbox.lz));
    quiet.line(format_args!(
        "  min gap = {:.3e} a (overlap tolerance {:.1e} a); pairs with gap < 0.01 a: {}; overlapping pairs: {}",
        r.min_gap, r.gap_tolerance, r.n_close_pairs, r.n_overlapping_pairs
    ));
}
