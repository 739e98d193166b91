//! `oobleck-viscosity`: steady-state relative viscosity, normal-stress differences,
//! pressure and contact number of shear runs, with statistical errors.
//!
//! `oobleck-viscosity RUN_DIR [--skip-strain S] [-o out.parquet] [--csv out.csv]`
//! summarises one run directory of `oobleck-shear` (its `series.parquet` and
//! `final.h5`): it drops the start-up transient, prints every mean +- its
//! block-averaging standard error (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461
//! (1989)) with units, and writes a one-row table (default `RUN_DIR/viscosity.parquet`).
//! `oobleck-viscosity --collect RUN_DIR... [-o flow_curve.parquet]` writes one row
//! per run and a `varying` column with the scene parameters that differ between
//! the runs; `--fit-jamming FIT.parquet` adds the fit of eta_r = A (phi_J - phi)^-2 over
//! the runs (`oobleck_analysis::jamming`). The tables are in the unit system of the series
//! (`oobleck.units`), which the runs of one table must share; `phi_nominal` is the phi asked
//! of `oobleck-pack` (`oobleck_analysis::nominal_phi`). The methods and rules are in
//! `oobleck_analysis`; the columns in docs/formats.md, "Analysis outputs".
//!
//! `oobleck-viscosity RUN_DIR --against-lfdem DATA.dat --from 1 --to 3 [--blocks 5]
//! [--markdown FILE] [--csv FILE]` compares the run with a time series of the C++ LF-DEM
//! code over the strain window (from, to] (`oobleck_analysis::lfdem_series`): it prints
//! a table of each side's mean +- block standard error, the difference and its ratio to
//! the combined standard error, and exits with [`EXIT_OUTSIDE`] when a quantity differs by
//! more than two combined standard errors.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::Parser;
use oobleck_analysis::lfdem_ensemble::combine_realizations;
use oobleck_analysis::lfdem_series::{compare_run, CompareOptions, LfdemSeries, DEFAULT_BLOCKS};
use oobleck_analysis::trouton::trouton_ratio;
use oobleck_analysis::{fit_jamming, flow_curve::analysis_parameters, summarize_run, write_summaries, RunSummary, ViscosityPoint};
use oobleck_cli::exit::OutputFailure;
use oobleck_formats::schema::SeriesColumn;
use oobleck_formats::{read_table, write_csv, Column, Provenance, TableWriter, Value};

/// Output of a single-run analysis, inside the run directory.
const SINGLE_OUTPUT: &str = "viscosity.parquet";

/// Output of `--collect`, in the current directory.
const COLLECT_OUTPUT: &str = "flow_curve.parquet";

/// Exit status of `--against-lfdem` when a quantity differs by more than 2 combined SE
/// (2 stays clap's status of a bad command line).
const EXIT_OUTSIDE: u8 = 3;

/// Steady-state rheology of oobleck-shear runs, with block-averaging errors.
#[derive(Parser, Debug)]
#[command(
    version = oobleck_cli::VERSION,
    about,
    after_help = format!(
        "{} With --against-lfdem: 0 every quantity within 2 combined standard errors of LF-DEM, 3 at least one \
quantity differs by more than 2 combined standard errors.",
        oobleck_cli::exit::EXIT_STATUS_HELP
    )
)]
struct Args {
    #[command(flatten)]
    quiet: oobleck_cli::Quiet,
    /// Run directories (exactly one unless --collect, or --against-lfdem with realizations of one scene).
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Summarise many runs into one table, one row per run.
    #[arg(long)]
    collect: bool,
    #[command(flatten)]
    skip: oobleck_cli::SkipStrain,
    /// Output table (Parquet) [default: RUN_DIR/viscosity.parquet, or flow_curve.parquet with --collect].
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: Option<PathBuf>,
    /// Also export the table as CSV (with --against-lfdem: the comparison table).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Compare the run with a time series (data_*.dat) of the C++ LF-DEM code over the strain
    /// window (--from, --to]: means +- standard errors of --blocks consecutive blocks on both
    /// sides; exit status 3 when a quantity differs by more than 2 combined standard errors.
    /// Several run directories are realizations of one scene (runs that differ only by
    /// round-off): oobleck's side is then their mean, with the larger of their scatter's and
    /// their block errors' standard error.
    #[arg(long, value_name = "DATA", requires_all = ["from", "to"], conflicts_with_all = ["collect", "skip_strain", "output", "fit_jamming"])]
    against_lfdem: Option<PathBuf>,
    /// With --against-lfdem: start of the strain window (excluded).
    #[arg(long, value_name = "STRAIN", requires = "against_lfdem", allow_negative_numbers = true)]
    from: Option<f64>,
    /// With --against-lfdem: end of the strain window (included).
    #[arg(long, value_name = "STRAIN", requires = "against_lfdem", allow_negative_numbers = true)]
    to: Option<f64>,
    /// With --against-lfdem: blocks of each side's standard error.
    #[arg(long, value_name = "B", default_value_t = DEFAULT_BLOCKS, requires = "against_lfdem")]
    blocks: usize,
    /// With --against-lfdem: LF-DEM's CPU seconds per unit strain, when known (its data file has none).
    #[arg(long, value_name = "S", requires = "against_lfdem")]
    lfdem_cpu_per_strain: Option<f64>,
    /// With --against-lfdem: also write the comparison as a markdown document.
    #[arg(long, value_name = "FILE", requires = "against_lfdem")]
    markdown: Option<PathBuf>,
    /// With --collect: fit eta_r = A (phi_J - phi)^-2 to the runs and write the fit
    /// (phi_j, phi_j_err, phi_j_err_scaled, amplitude, chi2_per_dof, points) to FILE (Parquet) and FILE with
    /// the extension .csv.
    #[arg(long, value_name = "FILE", requires = "collect")]
    fit_jamming: Option<PathBuf>,
    /// With --collect of exactly two runs, a simple-shear run then a planar-extension run at
    /// the same rate: also write the Trouton ratio eta_ext / eta_shear (eta_ext = 4 eta_r of the
    /// extension run; columns eta_shear, eta_ext, trouton and their _err) to FILE (Parquet) and
    /// FILE with the extension .csv.
    #[arg(long, value_name = "FILE", requires = "collect")]
    trouton: Option<PathBuf>,
}

fn main() -> ExitCode {
    oobleck_cli::generate::on_request::<Args>();
    let args = Args::parse();
    oobleck_cli::exit::main_with_status("oobleck-viscosity", || {
        let all_within = if args.against_lfdem.is_some() { against_lfdem(&args) } else { run(args).map(|()| true) }?;
        Ok(if all_within { oobleck_cli::exit::SUCCESS } else { EXIT_OUTSIDE })
    })
}

/// `--against-lfdem`: compare, print, write the requested files; whether all agree.
fn against_lfdem(args: &Args) -> Result<bool> {
    let quiet = args.quiet;
    let (Some(data), Some(from), Some(to)) = (&args.against_lfdem, args.from, args.to) else {
        bail!("--against-lfdem needs --from and --to");
    };
    let lfdem = LfdemSeries::read(data)?;
    let opts = CompareOptions { blocks: args.blocks, lfdem_cpu_per_strain: args.lfdem_cpu_per_strain, ..CompareOptions::new(from, to) };
    let runs = args
        .runs
        .iter()
        .map(|run_dir| {
            compare_run(run_dir, &lfdem, &opts).with_context(|| format!("cannot compare run {} with {}", run_dir.display(), data.display()))
        })
        .collect::<Result<Vec<_>>>()?;
    let comparison = match &runs[..] {
        [one] => one.clone(),
        _ => combine_realizations(&runs).context("cannot combine the realizations")?,
    };
    quiet.line(format_args!("{}", comparison.report()));
    if let Some(md) = &args.markdown {
        write_text(md, &comparison.to_markdown()).context(OutputFailure)?;
        quiet.line(format_args!("wrote {}", md.display()));
    }
    if let Some(csv) = &args.csv {
        write_text(csv, &comparison.to_csv()).context(OutputFailure)?;
        quiet.line(format_args!("wrote {}", csv.display()));
    }
    Ok(comparison.all_within())
}

/// Write a text file atomically (under a temporary name, then renamed).
fn write_text(path: &Path, text: &str) -> Result<()> {
    oobleck_formats::write_atomically(path, |tmp| std::fs::write(tmp, text).with_context(|| format!("cannot write {}", path.display())))
}

fn run(args: Args) -> Result<()> {
    let quiet = args.quiet;
    if !args.collect && args.runs.len() != 1 {
        bail!("{} run directories given: give exactly one, or use --collect", args.runs.len());
    }
    let rule = args.skip.rule()?;
    let summaries = args
        .runs
        .iter()
        .map(|dir| summarize_run(dir, rule).with_context(|| format!("cannot analyse run {}", dir.display())))
        .collect::<Result<Vec<RunSummary>>>()?;
    for s in &summaries {
        quiet.line(format_args!("{}", s.report()));
    }
    let output = match (&args.output, args.collect) {
        (Some(o), _) => o.clone(),
        (None, true) => PathBuf::from(COLLECT_OUTPUT),
        (None, false) => args.runs[0].join(SINGLE_OUTPUT),
    };
    let mut provenance = Provenance::new("oobleck-viscosity", env!("CARGO_PKG_VERSION"), analysis_parameters(rule, &summaries));
    for s in &summaries {
        for f in [&s.series_file, &s.final_file] {
            provenance.add_input(f).with_context(|| format!("cannot hash input {}", f.display()))?;
        }
    }
    write_summaries(&output, &summaries, &provenance).context(OutputFailure)?;
    quiet.line(format_args!("wrote {}", output.display()));
    if let Some(csv) = &args.csv {
        export_csv(&output, csv).context(OutputFailure)?;
        quiet.line(format_args!("wrote {}", csv.display()));
    }
    if let Some(fit_file) = &args.fit_jamming {
        write_jamming_fit(quiet, fit_file, &summaries, &provenance)?;
    }
    if let Some(file) = &args.trouton {
        write_trouton(quiet, file, &summaries, &provenance)?;
    }
    Ok(())
}

/// The Trouton ratio of a shear and an extension run, printed and written as a one-row table.
fn write_trouton(quiet: oobleck_cli::Quiet, file: &Path, summaries: &[RunSummary], provenance: &Provenance) -> Result<()> {
    let [shear, extension] = summaries else {
        bail!("--trouton needs exactly two runs, a simple-shear run then a planar-extension run ({} given)", summaries.len());
    };
    let t = trouton_ratio(shear, extension).with_context(|| format!("cannot compute the Trouton ratio for {}", file.display()))?;
    quiet.line(format_args!(
        "Trouton ratio {:.4} +- {:.4} (eta_ext {:.4} +- {:.4}, eta_shear {:.4} +- {:.4}, eta0)",
        t.ratio, t.ratio_err, t.eta_ext, t.eta_ext_err, t.eta_shear, t.eta_shear_err
    ));
    let names = [
        ("eta_shear", "eta0"),
        ("eta_shear_err", "eta0"),
        ("eta_ext", "eta0"),
        ("eta_ext_err", "eta0"),
        ("trouton", "1"),
        ("trouton_err", "1"),
    ];
    let columns = names.iter().map(|&(n, u)| Column::f64(n, u)).collect();
    let values = [t.eta_shear, t.eta_shear_err, t.eta_ext, t.eta_ext_err, t.ratio, t.ratio_err].map(Value::F64);
    write_one_row(file, columns, &values, provenance).context(OutputFailure)?;
    quiet.line(format_args!("wrote {} and {}", file.display(), file.with_extension("csv").display()));
    Ok(())
}

/// Fit the divergence of eta_r(phi) over the runs and write it as a one-row table.
fn write_jamming_fit(quiet: oobleck_cli::Quiet, file: &Path, summaries: &[RunSummary], provenance: &Provenance) -> Result<()> {
    let points: Vec<ViscosityPoint> = summaries
        .iter()
        .filter_map(|s| {
            let q = s.quantity(SeriesColumn::ETA_R)?;
            Some(ViscosityPoint { phi: s.phi, eta_r: q.blocking.mean, eta_err: q.blocking.stderr })
        })
        .collect();
    let fit = fit_jamming(&points).with_context(|| format!("cannot fit the jamming divergence for {}", file.display()))?;
    quiet.line(format_args!(
        "jamming fit: phi_J = {:.4} +- {:.4} (scaled by sqrt(chi2/dof): +- {:.4}), A = {:.4}, chi2/dof = {:.3} ({} points)",
        fit.phi_j, fit.phi_j_err, fit.phi_j_err_scaled, fit.amplitude, fit.chi2_per_dof, fit.points
    ));
    let columns = vec![
        Column::f64("phi_j", "1"),
        Column::f64("phi_j_err", "1"),
        Column::f64("phi_j_err_scaled", "1"),
        Column::f64("amplitude", "eta0"),
        Column::f64("chi2_per_dof", "1"),
        Column::i64("points", "1"),
    ];
    // the fit's numbers are volume fractions and viscosities (eta0): no unit system
    write_fit(file, columns, &fit, provenance).context(OutputFailure)?;
    quiet.line(format_args!("wrote {} and {}", file.display(), file.with_extension("csv").display()));
    Ok(())
}

/// Write the jamming fit's table and its CSV copy.
fn write_fit(file: &Path, columns: Vec<Column>, fit: &oobleck_analysis::JammingFit, provenance: &Provenance) -> Result<()> {
    let values = [
        Value::F64(fit.phi_j),
        Value::F64(fit.phi_j_err),
        Value::F64(fit.phi_j_err_scaled),
        Value::F64(fit.amplitude),
        Value::F64(fit.chi2_per_dof),
        Value::I64(fit.points as i64),
    ];
    write_one_row(file, columns, &values, provenance)
}

/// A one-row table (no unit system: its numbers are dimensionless or in eta0) and its CSV
/// copy beside it (`FILE` with the extension .csv).
fn write_one_row(file: &Path, columns: Vec<Column>, values: &[Value], provenance: &Provenance) -> Result<()> {
    let mut t = TableWriter::create(file, columns, provenance, None)?;
    t.push_row(values)?;
    t.finish()?;
    export_csv(file, &file.with_extension("csv"))
}

/// Read the written table back and export it as CSV.
fn export_csv(table: &Path, csv: &Path) -> Result<()> {
    let t = read_table(table)?;
    write_csv(&t, csv)?;
    Ok(())
}
