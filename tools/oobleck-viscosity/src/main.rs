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
//! the runs (`oobleck::analysis::jamming`). The methods and rules are in `oobleck::analysis`.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::Parser;
use oobleck::analysis::{fit_jamming, flow_curve::analysis_parameters, summarize_run, write_summaries, RunSummary, TransientRule, ViscosityPoint};
use oobleck::io::{read_table, write_csv, Column, Provenance, TableWriter, Value};

/// Output of a single-run analysis, inside the run directory.
const SINGLE_OUTPUT: &str = "viscosity.parquet";

/// Output of `--collect`, in the current directory.
const COLLECT_OUTPUT: &str = "flow_curve.parquet";

/// Steady-state rheology of oobleck-shear runs, with block-averaging errors.
#[derive(Parser, Debug)]
#[command(version, about)]
struct Args {
    /// Run directories (exactly one unless --collect).
    #[arg(required = true)]
    runs: Vec<PathBuf>,
    /// Summarise many runs into one table, one row per run.
    #[arg(long)]
    collect: bool,
    /// Strain to drop at the start, replacing the default rule
    /// (max of strain 1 and 20 % of the rows).
    #[arg(long, value_name = "S")]
    skip_strain: Option<f64>,
    /// Output table (Parquet) [default: RUN_DIR/viscosity.parquet, or flow_curve.parquet with --collect].
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    output: Option<PathBuf>,
    /// Also export the table as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// With --collect: fit eta_r = A (phi_J - phi)^-2 to the runs and write the fit
    /// (phi_j, phi_j_err, phi_j_err_scaled, amplitude, chi2_per_dof, points) to FILE (Parquet) and FILE with
    /// the extension .csv.
    #[arg(long, value_name = "FILE", requires = "collect")]
    fit_jamming: Option<PathBuf>,
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("oobleck-viscosity: error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run(args: Args) -> Result<()> {
    if !args.collect && args.runs.len() != 1 {
        bail!(
            "{} run directories given: give exactly one, or use --collect",
            args.runs.len()
        );
    }
    let rule = TransientRule::from_option(args.skip_strain);
    let summaries = args
        .runs
        .iter()
        .map(|dir| summarize_run(dir, rule).with_context(|| format!("cannot analyse run {}", dir.display())))
        .collect::<Result<Vec<RunSummary>>>()?;
    for s in &summaries {
        println!("{}", s.report());
    }
    let output = match (&args.output, args.collect) {
        (Some(o), _) => o.clone(),
        (None, true) => PathBuf::from(COLLECT_OUTPUT),
        (None, false) => args.runs[0].join(SINGLE_OUTPUT),
    };
    let mut provenance = Provenance::new(
        "oobleck-viscosity",
        env!("CARGO_PKG_VERSION"),
        analysis_parameters(rule, &summaries),
    );
    for s in &summaries {
        for f in [&s.series_file, &s.final_file] {
            provenance
                .add_input(f)
                .with_context(|| format!("cannot hash input {}", f.display()))?;
        }
    }
    write_summaries(&output, &summaries, &provenance)?;
    println!("wrote {}", output.display());
    if let Some(csv) = &args.csv {
        export_csv(&output, csv)?;
        println!("wrote {}", csv.display());
    }
    if let Some(fit_file) = &args.fit_jamming {
        write_jamming_fit(fit_file, &summaries, &provenance)?;
    }
    Ok(())
}

/// Fit the divergence of eta_r(phi) over the runs and write it as a one-row table.
fn write_jamming_fit(file: &Path, summaries: &[RunSummary], provenance: &Provenance) -> Result<()> {
    let points: Vec<ViscosityPoint> = summaries
        .iter()
        .filter_map(|s| {
            let q = s.quantity("eta_r")?;
            Some(ViscosityPoint { phi: s.phi, eta_r: q.blocking.mean, eta_err: q.blocking.stderr })
        })
        .collect();
    let fit = fit_jamming(&points).with_context(|| format!("cannot fit the jamming divergence for {}", file.display()))?;
    println!(
        "jamming fit: phi_J = {:.4} +- {:.4} (scaled by sqrt(chi2/dof): +- {:.4}), A = {:.4}, chi2/dof = {:.3} ({} points)",
        fit.phi_j, fit.phi_j_err, fit.phi_j_err_scaled, fit.amplitude, fit.chi2_per_dof, fit.points
    );
    let columns = vec![
        Column::f64("phi_j", "1"),
        Column::f64("phi_j_err", "1"),
        Column::f64("phi_j_err_scaled", "1"),
        Column::f64("amplitude", "eta0"),
        Column::f64("chi2_per_dof", "1"),
        Column::i64("points", "1"),
    ];
    let mut t = TableWriter::create(file, columns, provenance)?;
    t.push_row(&[
        Value::F64(fit.phi_j),
        Value::F64(fit.phi_j_err),
        Value::F64(fit.phi_j_err_scaled),
        Value::F64(fit.amplitude),
        Value::F64(fit.chi2_per_dof),
        Value::I64(fit.points as i64),
    ])?;
    t.finish()?;
    export_csv(file, &file.with_extension("csv"))?;
    println!("wrote {} and {}", file.display(), file.with_extension("csv").display());
    Ok(())
}

/// Read the written table back and export it as CSV.
fn export_csv(table: &Path, csv: &Path) -> Result<()> {
    let t = read_table(table)?;
    write_csv(&t, csv)?;
    Ok(())
}
