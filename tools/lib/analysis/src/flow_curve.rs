//! Tables of run summaries: one row per run (a flow curve when the runs differ in
//! shear rate, stress or volume fraction), and which scene parameters differ.
//!
//! Columns (units as in the series): `run` (directory), `phi`, `n_particles`,
//! `shear_rate` (gamma_dot), `strain_from`, `strain_to`, `rows_used`, then for
//! each quantity `q` of [`quantities`]: `q` (mean), `q_err` (block-averaging
//! standard error), `q_tau` (integrated autocorrelation time in strain), and
//! finally `varying`: the scene parameters that differ between the runs of the
//! table, as `key=value` pairs joined by `"; "` (dotted TOML keys; `<absent>` when
//! a run lacks the key; empty for a single run).
//!
//! Parameters are compared key by key after parsing the scene TOML stored in each
//! series' provenance (`oobleck.parameters`), so formatting and key order do
//! not matter; nested tables are flattened to dotted keys and arrays compared as
//! whole values.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::summary::{quantities, RunSummary};
use crate::transient::TransientRule;
use crate::AnalysisError;
use oobleck_formats::{Column, Provenance, TableWriter, Value};

/// Shown in `varying` for a key that a run does not have.
pub const ABSENT: &str = "<absent>";

/// Separator of the `key=value` pairs in `varying`.
pub const VARYING_SEPARATOR: &str = "; ";

/// The columns of a summary table (see the module documentation).
pub fn summary_columns() -> Vec<Column> {
    let mut c = vec![
        Column::utf8("run"),
        Column::f64("phi", "1"),
        Column::i64("n_particles", "1"),
        Column::f64("shear_rate", "gamma_dot"),
        Column::f64("strain_from", "1"),
        Column::f64("strain_to", "1"),
        Column::i64("rows_used", "1"),
    ];
    c.extend(
        quantities()
            .into_iter()
            .map(|q| q.name())
            .flat_map(|q| [Column::f64(q.as_str(), ""), Column::f64(format!("{q}_err"), ""), Column::f64(format!("{q}_tau"), "strain")]),
    );
    c.push(Column::utf8("varying"));
    c
}

/// Columns with the units of the series of `s` (the first run sets them).
fn columns_for(s: &RunSummary) -> Vec<Column> {
    let mut columns = summary_columns();
    if let Some(c) = columns.iter_mut().find(|c| c.name == "shear_rate") {
        c.unit = s.shear_rate_unit.clone();
    }
    for q in &s.quantities {
        for c in columns.iter_mut().filter(|c| c.name == q.name || c.name == format!("{}_err", q.name)) {
            c.unit = q.unit.clone();
        }
    }
    columns
}

/// Flatten a TOML table into dotted keys and displayed values.
fn flatten(prefix: &str, table: &toml::Table, out: &mut BTreeMap<String, String>) {
    for (k, v) in table {
        let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => flatten(&key, t, out),
            other => {
                out.insert(key, other.to_string());
            }
        }
    }
}

/// For each run, the `varying` text: its values of the scene parameters that
/// differ between the runs (see the module documentation).
pub fn varying_parameters(runs: &[RunSummary]) -> Result<Vec<String>, AnalysisError> {
    let mut flat = Vec::with_capacity(runs.len());
    for r in runs {
        let table: toml::Table = r
            .parameters
            .parse()
            .map_err(|e: toml::de::Error| AnalysisError::Parameters { file: r.series_file.clone(), reason: e.to_string() })?;
        let mut map = BTreeMap::new();
        flatten("", &table, &mut map);
        flat.push(map);
    }
    let keys: BTreeSet<&String> = flat.iter().flat_map(|m| m.keys()).collect();
    let differing: Vec<&String> = keys
        .into_iter()
        .filter(|k| {
            let first = flat[0].get(*k);
            flat.iter().any(|m| m.get(*k) != first)
        })
        .collect();
    Ok(flat
        .iter()
        .map(|m| {
            differing
                .iter()
                .map(|k| format!("{k}={}", m.get(*k).map_or(ABSENT, String::as_str)))
                .collect::<Vec<_>>()
                .join(VARYING_SEPARATOR)
        })
        .collect())
}

/// The parameters text of an analysis (for the provenance of its output).
pub fn analysis_parameters(rule: TransientRule, runs: &[RunSummary]) -> String {
    let mut t = toml::Table::new();
    t.insert("transient".into(), toml::Value::String(rule.describe()));
    if let TransientRule::SkipStrain(s) = rule {
        t.insert("skip_strain".into(), toml::Value::Float(s));
    }
    let dirs = runs.iter().map(|r| toml::Value::String(r.run_dir.display().to_string())).collect();
    t.insert("runs".into(), toml::Value::Array(dirs));
    toml::to_string(&t).expect("a table of strings and floats serialises")
}

/// Write the summaries as a table at `path`, one row per run, with `varying`
/// computed over all of them. The provenance should list the files read.
pub fn write_summaries(path: &Path, runs: &[RunSummary], provenance: &Provenance) -> Result<(), AnalysisError> {
    let first = runs.first().ok_or(AnalysisError::NoRuns)?;
    let varying = varying_parameters(runs)?;
    let mut w = TableWriter::create(path, columns_for(first), provenance)?;
    for (r, v) in runs.iter().zip(varying) {
        let mut row = vec![
            Value::Utf8(r.run_dir.display().to_string()),
            Value::F64(r.phi),
            Value::I64(r.n_particles as i64),
            Value::F64(r.shear_rate),
            Value::F64(r.strain_from),
            Value::F64(r.strain_to),
            Value::I64(r.rows_used as i64),
        ];
        for q in &r.quantities {
            row.extend([Value::F64(q.mean()), Value::F64(q.stderr()), Value::F64(q.tau_strain)]);
        }
        row.push(Value::Utf8(v));
        w.push_row(&row)?;
    }
    w.finish()?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(params: &str) -> RunSummary {
        RunSummary {
            run_dir: "r".into(),
            series_file: "r/series.parquet".into(),
            final_file: "r/final.h5".into(),
            phi: 0.5,
            n_particles: 10,
            shear_rate: 1.0,
            shear_rate_unit: "gamma_dot".into(),
            strain_interval: 0.1,
            strain_from: 0.0,
            strain_to: 1.0,
            rows_total: 10,
            rows_used: 10,
            rule: TransientRule::Default,
            parameters: params.into(),
            quantities: vec![],
        }
    }

    #[test]
    fn varying_lists_only_differing_keys_whatever_the_formatting() {
        let a = run("seed = 1\n[contact]\nkn = 1e4\nmu = 0.5\n");
        let b = run("seed   =   1\n\n[contact]\nmu = 0.5\nkn = 2e4\n");
        let c = run("seed = 1\n[contact]\nkn = 1e4\nmu = 0.5\nextra = \"x\"\n");
        let v = varying_parameters(&[a, b, c]).unwrap();
        assert_eq!(v[0], "contact.extra=<absent>; contact.kn=10000.0");
        assert_eq!(v[1], "contact.extra=<absent>; contact.kn=20000.0");
        assert_eq!(v[2], "contact.extra=\"x\"; contact.kn=10000.0");
        assert_eq!(varying_parameters(&[run("a = 1")]).unwrap(), vec![String::new()]);
    }

    #[test]
    fn bad_parameters_name_the_series_file() {
        let e = varying_parameters(&[run("a = = 1")]).unwrap_err().to_string();
        assert!(e.contains("r/series.parquet"), "{e}");
    }
}
