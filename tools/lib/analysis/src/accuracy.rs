//! Accuracy of a simulation setting: paired comparison of a run against a reference run.
//!
//! Both runs start from the same state (the same warmed-up `final.h5`) and shear over
//! the same strain window, so their trajectories stay correlated for a while and most
//! of the sampling noise is common to both. The systematic error of the variant is then
//! estimated by the paired difference of the interval means (common random numbers /
//! correlated sampling, e.g. Glasserman, "Monte Carlo Methods in Financial Engineering",
//! Springer 2003, sec. 4.2): with `r_i`, `v_i` the reference and variant rows of one
//! column over the kept rows `i = 1..n` of the window and `d_i = v_i - r_i`,
//!
//! - paired error `e = mean(d) = mean(v) - mean(r)`,
//! - its statistical error: the block-averaging standard error of `d` ([`crate::blocking`];
//!   small while the trajectories are correlated, it grows towards `sqrt(2)` times the
//!   error of one mean once they have decorrelated),
//! - the statistical error of the reference mean itself: the block-averaging error of `r`
//!   over the window, the yardstick a systematic error should stay below.
//!
//! Cost: the `cpu_s` column of a series is the process CPU time since the start of the
//! run, and `steps` the steps since its start, both at the end of each row, so the
//! CPU seconds per unit strain are `cpu_s(last row) / window` and the steps per unit strain
//! `steps(last row) / window`, with the window the strain from the start of the run (the
//! start of the first row's interval, see [`crate::transient`]) to the last row.

use std::path::PathBuf;

use crate::blocking::{block_average, BlockingError};
use crate::transient::{first_kept_row, TransientRule};
use oobleck_formats::schema::{RunRow, SeriesColumn};
use oobleck_formats::{Column, IoError, Series, UnitSystem, Value};

/// Two runs are on the same strain grid when their row strains agree to this (absolute,
/// dimensionless strain; rows are written at multiples of the series interval, round-off apart)
/// plus [`GRID_FRACTION`] of the reference's row spacing.
pub const GRID_TOL: f64 = 1e-9;

/// The part of the reference's row spacing (its mean strain between rows) by which two runs'
/// row strains may differ on the same grid. Under rate control the rows land on the output
/// strains to round-off; under stress control the strain rate floats, and a row is written at
/// the end of the step that reaches its output strain, up to one step's strain past it (a few
/// 1e-5 against rows 5e-3 apart in the DST scene of `make accuracy-spring`). Rows 2 % of
/// their interval apart average over intervals that overlap by 98 %.
pub const GRID_FRACTION: f64 = 0.02;

/// Why two runs cannot be compared. Every variant names the series file at fault.
#[derive(Debug, thiserror::Error)]
pub enum AccuracyError {
    /// A file could not be read.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The runs do not share the strain grid (not started from the same state, or a
    /// different window or series interval).
    #[error("{}: row {row} is at strain {variant}, the reference {} has it at {reference}: the runs must start from the same state and share time.strain and output.series_interval", variant_file.display(), reference_file.display())]
    Grid {
        /// The variant series.
        variant_file: PathBuf,
        /// The reference series.
        reference_file: PathBuf,
        /// First row that differs (or the first missing row).
        row: usize,
        /// Its strain in the variant (NaN when missing).
        variant: f64,
        /// Its strain in the reference (NaN when missing).
        reference: f64,
    },
    /// The runs are in different unit systems (`control.units`), so their means differ
    /// in unit.
    #[error("{} is in {} units, the reference {} in {} units: the runs must share control.units", variant_file.display(), variant.key(), reference_file.display(), reference.key())]
    Units {
        /// The variant series.
        variant_file: PathBuf,
        /// The reference series.
        reference_file: PathBuf,
        /// The variant's unit system.
        variant: UnitSystem,
        /// The reference's unit system.
        reference: UnitSystem,
    },
    /// The start of the window cannot be dropped, or a column cannot be averaged (the
    /// errors of the other analyses, naming the file and the column).
    #[error(transparent)]
    Analysis(#[from] crate::AnalysisError),
    /// The cost columns are unusable.
    #[error("{}: {reason}", file.display())]
    Cost {
        /// The series file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// Paired comparison of one column of a variant run against the reference run (units of the column).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairedEstimate {
    /// Mean of the variant's rows.
    pub variant_mean: f64,
    /// Mean of the reference's rows.
    pub reference_mean: f64,
    /// Paired error, `mean(v - r)`.
    pub error: f64,
    /// Block-averaging standard error of the paired error.
    pub error_err: f64,
    /// Block-averaging standard error of the reference mean.
    pub reference_err: f64,
    /// Whether the blocking of the reference met its plateau rule (false: `reference_err` is a lower bound).
    pub reference_converged: bool,
}

/// Paired comparison of the rows `variant` against `reference` (equal lengths, at least
/// [`crate::blocking::MIN_SAMPLES`]); see the module documentation.
pub fn paired_estimate(reference: &[f64], variant: &[f64]) -> Result<PairedEstimate, BlockingError> {
    assert_eq!(reference.len(), variant.len(), "paired rows of unequal length");
    let r = block_average(reference)?;
    let v = block_average(variant)?;
    let d: Vec<f64> = variant.iter().zip(reference).map(|(v, r)| v - r).collect();
    let e = block_average(&d)?;
    Ok(PairedEstimate {
        variant_mean: v.mean,
        reference_mean: r.mean,
        error: e.mean,
        error_err: e.stderr,
        reference_err: r.stderr,
        reference_converged: r.converged,
    })
}

/// The cost of a run over its window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowCost {
    /// Strain from the start of the run to its last row, dimensionless.
    pub window: f64,
    /// CPU seconds per unit strain, s.
    pub cpu_per_strain: f64,
    /// Time steps per unit strain.
    pub steps_per_strain: f64,
}

/// The strain from the start of a series (start of its first row's interval) to its last row.
fn window_of(strain: &[f64]) -> f64 {
    let n = strain.len();
    let interval = if n >= 2 { strain[1] - strain[0] } else { strain[0] };
    strain[n - 1] - (strain[0] - interval)
}

/// The cost of the run whose series has these `strain`, `cpu_s` and `steps` columns
/// (see the module documentation); `None` for an empty series or an empty window.
pub fn window_cost(strain: &[f64], cpu_s: &[f64], steps: &[i64]) -> Option<WindowCost> {
    let (&cpu, &st) = (cpu_s.last()?, steps.last()?);
    if strain.is_empty() {
        return None;
    }
    let window = window_of(strain);
    if !(window > 0.0 && window.is_finite()) {
        return None;
    }
    Some(WindowCost { window, cpu_per_strain: cpu / window, steps_per_strain: st as f64 / window })
}

/// One column of a [`RunComparison`].
#[derive(Clone, Debug, PartialEq)]
pub struct QuantityComparison {
    /// Column name in the series.
    pub name: String,
    /// Its unit (from the reference series).
    pub unit: String,
    /// The paired comparison.
    pub estimate: PairedEstimate,
}

/// A variant run compared with the reference run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunComparison {
    /// Cost of the variant run.
    pub cost: WindowCost,
    /// Rows compared (after the skipped start of the window).
    pub rows_used: usize,
    /// Strain below which rows were dropped (the start of the first compared row's
    /// interval; the start of the run when nothing was skipped).
    pub strain_from: f64,
    /// The unit system of both runs (of the means and errors).
    pub units: UnitSystem,
    /// One entry per requested column, in order.
    pub quantities: Vec<QuantityComparison>,
}

/// Compare the `variant` series with the `reference` series over the rows the transient
/// `rule` keeps of the reference (the same rows of both: they share the grid), for the
/// columns `quantities`. The runs must share the unit system and the strain grid up to
/// [`GRID_TOL`] and [`GRID_FRACTION`].
pub fn compare_series(
    reference: &Series,
    variant: &Series,
    quantities: &[SeriesColumn],
    rule: TransientRule,
) -> Result<RunComparison, AccuracyError> {
    if variant.units() != reference.units() {
        return Err(AccuracyError::Units {
            variant_file: variant.source.clone(),
            reference_file: reference.source.clone(),
            variant: variant.units(),
            reference: reference.units(),
        });
    }
    let rs = reference.column(|r| r.strain);
    let vs = variant.column(|r| r.strain);
    let spacing = if rs.len() > 1 { (rs[rs.len() - 1] - rs[0]) / (rs.len() - 1) as f64 } else { 0.0 };
    let tol = GRID_TOL + GRID_FRACTION * spacing.abs();
    for row in 0..rs.len().max(vs.len()) {
        let (r, v) = (rs.get(row).copied().unwrap_or(f64::NAN), vs.get(row).copied().unwrap_or(f64::NAN));
        if !((r - v).abs() <= tol) {
            return Err(AccuracyError::Grid {
                variant_file: variant.source.clone(),
                reference_file: reference.source.clone(),
                row,
                variant: v,
                reference: r,
            });
        }
    }
    let first = first_kept_row(&rs, rule).map_err(|cause| crate::AnalysisError::Transient { file: reference.source.clone(), cause })?;
    let cost = window_cost(&vs, &variant.column(|r| r.cpu_s), &variant.column(|r| r.steps)).ok_or_else(|| AccuracyError::Cost {
        file: variant.source.clone(),
        reason: "no row, or the strain window is not positive".into(),
    })?;
    let mut out = Vec::with_capacity(quantities.len());
    for &column in quantities {
        let r: Vec<f64> = reference.rows[first..].iter().map(|x| x.number(column)).collect();
        let v: Vec<f64> = variant.rows[first..].iter().map(|x| x.number(column)).collect();
        let estimate = paired_estimate(&r, &v).map_err(|cause| crate::AnalysisError::Column {
            file: variant.source.clone(),
            column: column.name(),
            cause,
        })?;
        out.push(QuantityComparison { name: column.name(), unit: reference.unit(column).to_string(), estimate });
    }
    // the start of row `first`'s interval (rows end at their strain, transient.rs)
    let interval = if rs.len() >= 2 { rs[1] - rs[0] } else { rs[0] };
    let strain_from = rs[first] - interval;
    Ok(RunComparison { cost, rows_used: rs.len() - first, strain_from, units: reference.units(), quantities: out })
}

/// Columns of the series compared by the accuracy report: viscosity, first normal-stress
/// difference, contact number.
pub const COMPARED: &[SeriesColumn] = &[SeriesColumn::ETA_R, SeriesColumn::N1(None), SeriesColumn::Z];

/// Columns of an accuracy table, in order: `scene`, `variant`, `overrides` (the `--set`
/// overrides, space-separated), `window` (strain of the run, 1), `rows_used`,
/// `cpu_s_per_strain` (s), `steps_per_strain` (1), then for each quantity `q` of
/// `quantities` (`(name, unit)`): `q` (the variant mean), `q_error` (paired error against
/// the reference), `q_error_err` (its standard error), `q_ref_err` (standard error of the
/// reference mean), all in the unit of `q`, and `q_ref_converged` (blocking plateau found).
pub fn accuracy_columns(quantities: &[(String, String)]) -> Vec<Column> {
    let mut c = vec![
        Column::utf8("scene"),
        Column::utf8("variant"),
        Column::utf8("overrides"),
        Column::f64("window", "1"),
        Column::i64("rows_used", "1"),
        Column::f64("cpu_s_per_strain", "s"),
        Column::f64("steps_per_strain", "1"),
    ];
    for (q, unit) in quantities {
        c.extend([
            Column::f64(q.as_str(), unit.as_str()),
            Column::f64(format!("{q}_error"), unit.as_str()),
            Column::f64(format!("{q}_error_err"), unit.as_str()),
            Column::f64(format!("{q}_ref_err"), unit.as_str()),
            Column::bool(format!("{q}_ref_converged")),
        ]);
    }
    c
}

/// The row of an accuracy table (see [`accuracy_columns`]) for `comparison` of `variant` in `scene`.
pub fn accuracy_row(scene: &str, variant: &str, overrides: &[String], comparison: &RunComparison) -> Vec<Value> {
    let mut row = vec![
        Value::from(scene),
        Value::from(variant),
        Value::Utf8(overrides.join(" ")),
        Value::F64(comparison.cost.window),
        Value::I64(comparison.rows_used as i64),
        Value::F64(comparison.cost.cpu_per_strain),
        Value::F64(comparison.cost.steps_per_strain),
    ];
    for q in &comparison.quantities {
        let e = &q.estimate;
        row.extend([
            Value::F64(e.variant_mean),
            Value::F64(e.error),
            Value::F64(e.error_err),
            Value::F64(e.reference_err),
            Value::Bool(e.reference_converged),
        ]);
    }
    row
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blocking::tests::ar1;
    use oobleck_formats::schema::SeriesRow;

    #[test]
    fn paired_estimate_of_hand_computed_rows() {
        // Reference rows r = (1, 2, 3, 4), variant v = r + (0.1, 0.3, 0.1, 0.3):
        // mean(v) - mean(r) = 0.2 by hand. The differences d = (0.1, 0.3, 0.1, 0.3) have
        // biased variance c0 = 0.01, so at block length 1 sigma = sqrt(0.01 / 3); with 4
        // samples only that level has MIN_BLOCKS blocks, so it is the estimate.
        let r = [1.0, 2.0, 3.0, 4.0];
        let v = [1.1, 2.3, 3.1, 4.3];
        let p = paired_estimate(&r, &v).unwrap();
        assert!((p.error - 0.2).abs() < 1e-12);
        assert!((p.variant_mean - 2.7).abs() < 1e-12 && (p.reference_mean - 2.5).abs() < 1e-12);
        assert!((p.error_err - (0.01f64 / 3.0).sqrt()).abs() < 1e-12, "{}", p.error_err);
        // reference: c0 = 1.25, sigma = sqrt(1.25 / 3)
        assert!((p.reference_err - (1.25f64 / 3.0).sqrt()).abs() < 1e-12);
        // a run compared with itself: zero error, zero error of the error
        let s = paired_estimate(&r, &r).unwrap();
        assert_eq!((s.error, s.error_err), (0.0, 0.0));
    }

    #[test]
    fn pairing_resolves_a_bias_far_below_the_error_of_one_mean() {
        // Correlated noise common to both runs plus a small independent part and a bias
        // b: the paired error recovers b to within a few of its own (small) standard
        // errors, while the error of one mean is much larger than b.
        let n = 1 << 12;
        let common = ar1(n, 0.95, 1.0, 11);
        let own = ar1(n, 0.5, 0.01, 12);
        let b = 0.02;
        let v: Vec<f64> = common.iter().zip(&own).map(|(c, o)| c + o + b).collect();
        let p = paired_estimate(&common, &v).unwrap();
        assert!(p.reference_err > 5.0 * b, "reference error {} vs bias {b}", p.reference_err);
        assert!(p.error_err < 0.1 * b, "paired error's error {}", p.error_err);
        assert!((p.error - b).abs() < 4.0 * p.error_err, "paired error {} vs bias {b}", p.error);
    }

    #[test]
    fn window_cost_divides_by_the_strain_from_the_start() {
        // Rows every 0.01 from a start at strain 0.4: the last row at 0.6 closes a window of 0.2.
        let strain: Vec<f64> = (1..=20).map(|k| 0.4 + 0.01 * k as f64).collect();
        let cpu: Vec<f64> = (1..=20).map(|k| 1.5 * k as f64).collect();
        let steps: Vec<i64> = (1..=20).map(|k| 7 * k).collect();
        let c = window_cost(&strain, &cpu, &steps).unwrap();
        assert!((c.window - 0.2).abs() < 1e-12);
        assert!((c.cpu_per_strain - 30.0 / 0.2).abs() < 1e-9);
        assert!((c.steps_per_strain - 140.0 / 0.2).abs() < 1e-9);
        assert_eq!(window_cost(&[], &[], &[]), None);
    }

    fn series(strain: Vec<f64>, eta: Vec<f64>) -> Series {
        series_in(strain, eta, UnitSystem::Rate)
    }

    fn series_in(strain: Vec<f64>, eta: Vec<f64>, u: UnitSystem) -> Series {
        let rows = strain
            .iter()
            .zip(&eta)
            .enumerate()
            .map(|(k, (&strain, &eta_r))| {
                let mut r = SeriesRow { strain, cpu_s: (k + 1) as f64, steps: (k + 1) as i64, ..Default::default() };
                r.eta.total = eta_r;
                r
            })
            .collect();
        Series::from_rows("x/series.parquet", rows, u)
    }

    #[test]
    fn compare_series_skips_the_start_and_refuses_other_grids() {
        let strain: Vec<f64> = (1..=10).map(|k| 0.1 * k as f64).collect();
        let r = series(strain.clone(), (0..10).map(|k| k as f64).collect());
        let v = series(strain.clone(), (0..10).map(|k| if k < 2 { 100.0 } else { k as f64 + 0.5 }).collect());
        // skipping strain 0.2 drops the two rows with a large difference
        let c = compare_series(&r, &v, &[SeriesColumn::ETA_R], TransientRule::SkipStrain(0.2)).unwrap();
        assert_eq!(c.rows_used, 8);
        assert!((c.strain_from - 0.2).abs() < 1e-12, "{}", c.strain_from);
        // the default rule (strain 1, or 20 % of the rows) keeps too few of these 10 rows
        let e = compare_series(&r, &v, &[SeriesColumn::ETA_R], TransientRule::Default).unwrap_err().to_string();
        assert!(e.contains("x/series.parquet") && e.contains("strain 1"), "{e}");
        assert!((c.quantities[0].estimate.error - 0.5).abs() < 1e-12);
        assert_eq!(c.quantities[0].unit, "eta0");
        assert!((c.cost.cpu_per_strain - 10.0 / 1.0).abs() < 1e-9);
        // a row 5 % of the spacing off is another grid; 1 % off (a stress-controlled run's
        // row written at the step past its output strain) is the same grid
        let mut shifted = strain.clone();
        shifted[3] += 5e-3;
        let w = series(shifted.clone(), (0..10).map(|k| k as f64).collect());
        let e = compare_series(&r, &w, &[SeriesColumn::ETA_R], TransientRule::SkipStrain(0.0)).unwrap_err().to_string();
        assert!(e.contains("row 3") && e.contains("series_interval"), "{e}");
        shifted[3] -= 4e-3;
        let w = series(shifted, (0..10).map(|k| k as f64).collect());
        assert_eq!(compare_series(&r, &w, &[SeriesColumn::ETA_R], TransientRule::SkipStrain(0.0)).unwrap().rows_used, 10);
        let short = series(strain[..9].to_vec(), (0..9).map(|k| k as f64).collect());
        assert!(compare_series(&r, &short, &[SeriesColumn::ETA_R], TransientRule::SkipStrain(0.0))
            .unwrap_err()
            .to_string()
            .contains("row 9"));
        // the comparison is in the runs' unit system, which they must share
        let b = series_in(strain.clone(), (0..10).map(|k| k as f64).collect(), UnitSystem::Brownian);
        assert_eq!(compare_series(&b, &b, &[SeriesColumn::N1(None)], TransientRule::SkipStrain(0.0)).unwrap().units, UnitSystem::Brownian);
        assert_eq!(
            compare_series(&b, &b, &[SeriesColumn::N1(None)], TransientRule::SkipStrain(0.0)).unwrap().quantities[0].unit,
            UnitSystem::Brownian.stress_unit()
        );
        let e = compare_series(&r, &b, &[SeriesColumn::ETA_R], TransientRule::SkipStrain(0.0)).unwrap_err().to_string();
        assert!(e.contains("brownian units") && e.contains("rate units"), "{e}");
    }
}
