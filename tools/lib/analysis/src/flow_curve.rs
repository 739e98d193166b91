//! Tables of run summaries: one row per run (a flow curve when the runs differ in
//! shear rate, stress or volume fraction), and which scene parameters differ.
//!
//! Columns (units as in the series, in the runs' unit system): `run` (directory), `phi`
//! (of the final packing), `phi_nominal` (asked of `oobleck-pack`, NaN when unknown),
//! `n_particles`, `shear_rate`, `strain_from`, `strain_to`, `rows_used`, then for
//! each quantity `q` of [`quantities`]: `q` (mean), `q_err` (block-averaging
//! standard error), `q_tau` (integrated autocorrelation time in strain), and
//! finally `varying`: the scene parameters that differ between the runs of the
//! table, as `key=value` pairs joined by `"; "` (dotted TOML keys; `<absent>` when
//! a run lacks the key; empty for a single run).
//!
//! The runs of one table must share a unit system ([`common_units`]): the table's
//! `oobleck.units` and the units of its columns are that system's.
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
use oobleck_formats::schema::{RunRow, SeriesColumn, SeriesRow};
use oobleck_formats::{Column, Provenance, TableWriter, UnitSystem, Value};

/// Shown in `varying` for a key that a run does not have.
pub const ABSENT: &str = "<absent>";

/// Separator of the `key=value` pairs in `varying`.
pub const VARYING_SEPARATOR: &str = "; ";

/// The columns of a summary table of runs in the unit system `u` (see the module
/// documentation): each mean and its error in the unit of its series column.
pub fn summary_columns(u: UnitSystem) -> Vec<Column> {
    let mut c = vec![
        Column::utf8("run"),
        Column::f64("phi", "1"),
        Column::f64("phi_nominal", "1"),
        Column::i64("n_particles", "1"),
        Column::f64("shear_rate", SeriesRow::unit(SeriesColumn::ShearRate, u)),
        Column::f64("strain_from", "1"),
        Column::f64("strain_to", "1"),
        Column::i64("rows_used", "1"),
    ];
    c.extend(quantities().into_iter().flat_map(|q| {
        let (name, unit) = (q.name(), SeriesRow::unit(q, u));
        [Column::f64(name.as_str(), unit.as_str()), Column::f64(format!("{name}_err"), unit), Column::f64(format!("{name}_tau"), "strain")]
    }));
    c.push(Column::utf8("varying"));
    c
}

/// The unit system of all the runs; runs in different systems are an error that lists
/// the runs of each system.
pub fn common_units(runs: &[RunSummary]) -> Result<UnitSystem, AnalysisError> {
    let first = runs.first().ok_or(AnalysisError::NoRuns)?.units;
    if runs.iter().all(|r| r.units == first) {
        return Ok(first);
    }
    let groups = UnitSystem::ALL
        .into_iter()
        .filter_map(|u| {
            let dirs: Vec<String> = runs.iter().filter(|r| r.units == u).map(|r| r.run_dir.display().to_string()).collect();
            (!dirs.is_empty()).then(|| format!("{}: {}", u.key(), dirs.join(", ")))
        })
        .collect::<Vec<_>>();
    Err(AnalysisError::MixedUnits(groups.join("; ")))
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

/// The parameters text of an analysis (for the provenance of its output): `skip_rule`, the
/// transient rule in words (as the frame tools record it, `FrameSelection::to_toml`);
/// `runs`, the run directories; `skip_strain`, for each run the strain below which its rows
/// were dropped (`strain_from`, the start of the window averaged; with the default rule
/// what the rule dropped).
pub fn analysis_parameters(rule: TransientRule, runs: &[RunSummary]) -> String {
    let mut t = toml::Table::new();
    t.insert("skip_rule".into(), toml::Value::String(rule.describe()));
    let dirs = runs.iter().map(|r| toml::Value::String(r.run_dir.display().to_string())).collect();
    t.insert("runs".into(), toml::Value::Array(dirs));
    t.insert("skip_strain".into(), toml::Value::Array(runs.iter().map(|r| toml::Value::Float(r.strain_from)).collect()));
    toml::to_string(&t).expect("a table of strings and floats serialises")
}

/// Write the summaries as a table at `path`, one row per run, with `varying`
/// computed over all of them; runs of different unit systems are an error
/// ([`common_units`]). The provenance should list the files read.
pub fn write_summaries(path: &Path, runs: &[RunSummary], provenance: &Provenance) -> Result<(), AnalysisError> {
    let units = common_units(runs)?;
    let varying = varying_parameters(runs)?;
    let mut w = TableWriter::create(path, summary_columns(units), provenance, Some(units))?;
    for (r, v) in runs.iter().zip(varying) {
        let mut row = vec![
            Value::Utf8(r.run_dir.display().to_string()),
            Value::F64(r.phi),
            Value::F64(r.phi_nominal),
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
            phi_nominal: 0.5,
            units: UnitSystem::Rate,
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

    /// One table holds runs of one unit system: runs of several are refused, naming the
    /// runs of each system, and nothing is written.
    #[test]
    fn runs_of_different_unit_systems_are_refused() {
        let in_units = |dir: &str, u: UnitSystem| RunSummary { run_dir: dir.into(), units: u, ..run("a = 1") };
        let same = [in_units("a", UnitSystem::Repulsion), in_units("b", UnitSystem::Repulsion)];
        assert_eq!(common_units(&same).unwrap(), UnitSystem::Repulsion);
        let mixed = [in_units("runs/a", UnitSystem::Rate), in_units("runs/b", UnitSystem::Brownian), in_units("runs/c", UnitSystem::Rate)];
        let e = common_units(&mixed).unwrap_err().to_string();
        assert!(e.contains("rate: runs/a, runs/c; brownian: runs/b"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("flow_curve.parquet");
        let e = write_summaries(&path, &mixed, &Provenance::new("test", "0", "")).unwrap_err().to_string();
        assert!(e.contains("different unit systems"), "{e}");
        assert!(!path.exists());
        // the columns are labelled in the system's units, viscosities in eta0
        let c = summary_columns(UnitSystem::CriticalLoad);
        let unit = |name: &str| c.iter().find(|c| c.name == name).unwrap().unit.clone();
        assert_eq!(unit("shear_rate"), UnitSystem::CriticalLoad.rate_unit());
        assert_eq!(unit("stress_err"), UnitSystem::CriticalLoad.stress_unit());
        assert_eq!(unit("n1_contact"), UnitSystem::CriticalLoad.stress_unit());
        assert_eq!(unit("eta_r"), "eta0");
        assert_eq!(unit("phi_nominal"), "1");
    }

    #[test]
    fn bad_parameters_name_the_series_file() {
        let e = varying_parameters(&[run("a = = 1")]).unwrap_err().to_string();
        assert!(e.contains("r/series.parquet"), "{e}");
    }
}
