//! `oobleck-accuracy`: accuracy against cost of simulation settings.
//!
//! `oobleck-accuracy --variants VARIANTS.txt --scene NAME=DIR... [-o accuracy.parquet] [--csv F] [--skip-strain S]`
//! reads, for every scene `NAME`, the run `DIR/reference` and the runs `DIR/<variant>` of
//! every variant of the list that applies to the scene (the list format is in
//! `oobleck_analysis::variants`), all started from the same state over the same strain
//! window, and writes one row per (scene, variant) with the CPU seconds and steps per
//! unit strain and, for eta_r, N1 and Z, the variant mean, its paired error against the
//! reference and the statistical error of the reference mean (`oobleck_analysis::accuracy`).
//! The reference itself is a row too (paired error 0, its own cost). All runs must share a
//! unit system (`control.units`): the table's `oobleck.units` and the units of its columns
//! are that system's.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::Parser;
use oobleck_analysis::accuracy::{accuracy_columns, accuracy_row, compare_series, COMPARED};
use oobleck_analysis::summary::SERIES_FILE;
use oobleck_analysis::variants::{read_variants, REFERENCE};
use oobleck_cli::exit::OutputFailure;
use oobleck_formats::{read_series, read_table, write_csv, Column, Provenance, TableWriter, UnitSystem, Value};

/// Default output table, in the current directory.
const OUTPUT: &str = "accuracy.parquet";

/// What `--skip-strain` means here, and why its default is the one of every tool.
const SKIP_STRAIN_NOTE: &str = "--skip-strain: the rows dropped are those the rule drops of the reference run, and the same \
rows of every variant (they share its strain grid), so the paired errors compare one window; the cost covers the whole \
window. The default is the steady-state rule of every tool, right for variants started from a fresh packing; variants \
started from a steady state (a warm-up's final.h5, as `make accuracy-report` does) have no transient to drop and take \
--skip-strain 0 (the pipeline passes ACC_SKIP, default 0), since the rule would drop at least strain 1 of a short window.";

/// Accuracy (paired errors against a reference run) and cost (CPU s per strain) of simulation settings.
#[derive(Parser, Debug)]
#[command(version = oobleck_cli::VERSION, about, after_help = format!("{SKIP_STRAIN_NOTE}\n\n{}", oobleck_cli::exit::EXIT_STATUS_HELP))]
struct Args {
    #[command(flatten)]
    quiet: oobleck_cli::Quiet,
    /// The variant list (NAME SCENES OVERRIDES... per line).
    #[arg(long, value_name = "FILE")]
    variants: PathBuf,
    /// A scene: its name and the directory holding its runs, one subdirectory per variant (repeatable).
    #[arg(long = "scene", value_name = "NAME=DIR", required = true)]
    scenes: Vec<String>,
    #[command(flatten)]
    skip: oobleck_cli::SkipStrain,
    /// Output table (Parquet).
    #[arg(short = 'o', long = "output", value_name = "FILE", default_value = OUTPUT)]
    output: PathBuf,
    /// Also export the table as CSV.
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
}

fn main() -> ExitCode {
    oobleck_cli::generate::on_request::<Args>();
    oobleck_cli::exit::main("oobleck-accuracy", || run(Args::parse()))
}

fn run(args: Args) -> Result<()> {
    let quiet = args.quiet;
    let rule = args.skip.rule()?;
    let variants = read_variants(&args.variants)?;
    let mut scenes = Vec::new();
    for s in &args.scenes {
        let Some((name, dir)) = s.split_once('=').filter(|(n, d)| !n.is_empty() && !d.is_empty()) else {
            bail!("option --scene = {s:?} is not NAME=DIR");
        };
        scenes.push((name.to_string(), PathBuf::from(dir)));
    }
    let mut parameters = toml::Table::new();
    parameters.insert("skip_rule".into(), toml::Value::String(rule.describe()));
    parameters.insert("variants".into(), toml::Value::String(args.variants.display().to_string()));
    parameters.insert("scenes".into(), toml::Value::Array(args.scenes.iter().map(|s| toml::Value::String(s.clone())).collect()));
    // per scene, the strain below which the rows were dropped (of its reference, so of every variant)
    let mut skipped = toml::Table::new();
    let mut provenance = Provenance::new("oobleck-accuracy", env!("CARGO_PKG_VERSION"), String::new());
    provenance.add_input(&args.variants).with_context(|| format!("cannot hash {}", args.variants.display()))?;
    let mut rows = Vec::new();
    let mut units: Option<(Vec<(String, String)>, UnitSystem, PathBuf)> = None;
    for (scene, dir) in &scenes {
        let ref_file = dir.join(REFERENCE).join(SERIES_FILE);
        let reference = read_series(&ref_file).with_context(|| format!("scene {scene}: cannot read the reference run"))?;
        provenance.add_input(&ref_file).with_context(|| format!("cannot hash {}", ref_file.display()))?;
        for v in variants.iter().filter(|v| v.applies_to(scene)) {
            let file = dir.join(&v.name).join(SERIES_FILE);
            let series = read_series(&file).with_context(|| format!("scene {scene}, variant {}: cannot read the run", v.name))?;
            if v.name != REFERENCE {
                provenance.add_input(&file).with_context(|| format!("cannot hash {}", file.display()))?;
            }
            let c = compare_series(&reference, &series, COMPARED, rule)
                .with_context(|| format!("scene {scene}, variant {}: cannot compare with the reference ({})", v.name, rule.describe()))?;
            skipped.insert(scene.clone(), toml::Value::Float(c.strain_from));
            let (_, system, first) = units.get_or_insert_with(|| {
                (c.quantities.iter().map(|q| (q.name.clone(), q.unit.clone())).collect(), c.units, ref_file.clone())
            });
            if c.units != *system {
                bail!(
                    "scene {scene}: {} is in {} units, {} in {} units: one table holds runs of one unit system (control.units)",
                    ref_file.display(),
                    c.units.key(),
                    first.display(),
                    system.key()
                );
            }
            let eta = &c.quantities[0].estimate;
            quiet.line(format_args!(
                "{scene:<20} {:<16} {:>10.2} CPU s/strain  eta_r {:>10.4} error {:>+10.2e} +- {:<9.1e} (reference +- {:.1e})",
                v.name, c.cost.cpu_per_strain, eta.variant_mean, eta.error, eta.error_err, eta.reference_err
            ));
            rows.push(accuracy_row(scene, &v.name, &v.overrides, &c));
        }
    }
    let Some((units, system, _)) = units else {
        bail!("no run compared: no variant of {} applies to the scenes given", args.variants.display())
    };
    parameters.insert("skip_strain".into(), toml::Value::Table(skipped));
    provenance.parameters = toml::to_string(&parameters)?;
    write_table(&args.output, accuracy_columns(&units), &rows, &provenance, system).context(OutputFailure)?;
    quiet.line(format_args!("wrote {} ({} rows)", args.output.display(), rows.len()));
    if let Some(csv) = &args.csv {
        write_csv(&read_table(&args.output)?, csv).context(OutputFailure)?;
        quiet.line(format_args!("wrote {}", csv.display()));
    }
    Ok(())
}

/// Write the accuracy table.
fn write_table(file: &Path, columns: Vec<Column>, rows: &[Vec<Value>], provenance: &Provenance, system: UnitSystem) -> Result<()> {
    let mut t = TableWriter::create(file, columns, provenance, Some(system))?;
    for r in rows {
        t.push_row(r)?;
    }
    t.finish()?;
    Ok(())
}
