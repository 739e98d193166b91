//! Steady-state summary of one shear run directory.
//!
//! Reads `<run>/series.parquet` and `<run>/final.h5`, drops the start-up
//! transient ([`crate::transient`]) and reports, for every rheological column of
//! [`quantities`], the mean over the kept rows with its block-averaging standard
//! error ([`crate::blocking`]) and Sokal's integrated autocorrelation time
//! ([`crate::autocorr`]) as a cross-check. Also: the volume fraction phi of the
//! final packing, the volume fraction asked of `oobleck-pack` for the packing the run
//! started from ([`nominal_phi`]), the number of particles, the mean shear rate and the
//! strain range averaged over. Every mean is in the unit of its column in the series, in
//! the run's unit system (`oobleck.units` of the series): stresses, normal-stress
//! differences and pressures in its stress unit, the shear rate in its rate unit,
//! viscosities in `eta0`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::autocorr::{integrated_autocorrelation, AutocorrEstimate};
use crate::blocking::{block_average, mean_of, BlockEstimate};
use crate::transient::{first_kept_row, TransientRule};
use crate::AnalysisError;
use oobleck_formats::schema::{RunRow, SeriesColumn, NORMAL_STRESS_PARTS, STRESS_PARTS};
use oobleck_formats::{read_packing, read_series, Provenance, UnitSystem};

/// Name of the series table in a run directory.
pub const SERIES_FILE: &str = "series.parquet";

/// Name of the end-state packing in a run directory.
pub const FINAL_FILE: &str = "final.h5";

/// Columns of the series that are averaged, in report order: the relative viscosity, the
/// shear stress, the viscosity parts, the normal-stress differences and the pressure with
/// their parts, and the contact numbers.
pub fn quantities() -> Vec<SeriesColumn> {
    use SeriesColumn::*;
    let mut q = vec![Eta(None), Stress];
    q.extend((0..STRESS_PARTS.len()).map(|k| Eta(Some(k))));
    let normal: [fn(Option<usize>) -> SeriesColumn; 3] = [N1, N2, Pressure];
    for f in normal {
        q.push(f(None));
        q.extend((0..NORMAL_STRESS_PARTS.len()).map(|k| f(Some(k))));
    }
    q.extend([Z, ZFrictional, ZSliding]);
    q
}

/// Mean and error of one column.
#[derive(Clone, Debug, PartialEq)]
pub struct QuantitySummary {
    /// The column of the series.
    pub column: SeriesColumn,
    /// Its name in the series.
    pub name: String,
    /// Unit of the column (from the series).
    pub unit: String,
    /// Mean and block-averaging standard error, units of the column.
    pub blocking: BlockEstimate,
    /// Sokal's integrated autocorrelation estimate (cross-check).
    pub autocorr: AutocorrEstimate,
    /// Integrated autocorrelation time from blocking, in strain (dimensionless).
    pub tau_strain: f64,
}

impl QuantitySummary {
    /// Mean, units of the column.
    pub fn mean(&self) -> f64 {
        self.blocking.mean
    }
    /// Standard error of the mean, units of the column.
    pub fn stderr(&self) -> f64 {
        self.blocking.stderr
    }
}

/// The steady-state summary of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSummary {
    /// The run directory as given.
    pub run_dir: PathBuf,
    /// The series file read.
    pub series_file: PathBuf,
    /// The final packing read.
    pub final_file: PathBuf,
    /// Volume (3D) or area (2D) fraction of the final packing.
    pub phi: f64,
    /// The volume fraction asked of `oobleck-pack` for the run's packing ([`nominal_phi`];
    /// NaN when unknown).
    pub phi_nominal: f64,
    /// The unit system of the series (and so of every mean).
    pub units: UnitSystem,
    /// Number of particles.
    pub n_particles: usize,
    /// Mean shear rate over the kept rows, units of [`RunSummary::shear_rate_unit`].
    pub shear_rate: f64,
    /// Unit of the shear rate (from the series: `gamma_dot` in rate units).
    pub shear_rate_unit: String,
    /// Strain between rows (output interval), dimensionless.
    pub strain_interval: f64,
    /// Start of the strain range averaged over (start of the first kept interval).
    pub strain_from: f64,
    /// End of the strain range averaged over (strain of the last row).
    pub strain_to: f64,
    /// Rows in the series.
    pub rows_total: usize,
    /// Rows averaged.
    pub rows_used: usize,
    /// The transient rule applied.
    pub rule: TransientRule,
    /// Scene parameters (TOML text) from the provenance of the series.
    pub parameters: String,
    /// One entry per column of [`quantities`], in that order.
    pub quantities: Vec<QuantitySummary>,
}

impl RunSummary {
    /// The summary of a column, when it is one of [`quantities`].
    pub fn quantity(&self, column: SeriesColumn) -> Option<&QuantitySummary> {
        self.quantities.iter().find(|q| q.column == column)
    }

    /// A readable multi-line report: value +- error with units.
    pub fn report(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "run            {}", self.run_dir.display());
        let _ = writeln!(s, "particles      {}", self.n_particles);
        let nominal = if self.phi_nominal.is_nan() { "unknown".to_string() } else { self.phi_nominal.to_string() };
        let _ = writeln!(s, "phi            {:.6} (asked of oobleck-pack: {nominal})", self.phi);
        let _ = writeln!(s, "units          {}", self.units.key());
        let _ = writeln!(s, "shear rate     {:.6e} {}", self.shear_rate, self.shear_rate_unit);
        let _ = writeln!(
            s,
            "strain         {:.4} .. {:.4} ({} of {} rows, every {:.4}; {})",
            self.strain_from,
            self.strain_to,
            self.rows_used,
            self.rows_total,
            self.strain_interval,
            self.rule.describe()
        );
        let _ = writeln!(s, "{:<18} {:>14}   {:<12} {:>10} {:>10}  unit", "quantity", "mean", "+- stderr", "tau_strain", "tau_sokal");
        for q in &self.quantities {
            let flag = if q.blocking.converged { "" } else { " (not converged: error is a lower bound)" };
            let _ = writeln!(
                s,
                "{:<18} {:>14.6e} +- {:<12.3e} {:>10.4} {:>10.4}  {}{}",
                q.name,
                q.mean(),
                q.stderr(),
                q.tau_strain,
                q.autocorr.tau_int * self.strain_interval,
                q.unit,
                flag
            );
        }
        s
    }
}

/// Summarise the run in `run_dir` (see the module documentation).
pub fn summarize_run(run_dir: &Path, rule: TransientRule) -> Result<RunSummary, AnalysisError> {
    if !run_dir.is_dir() {
        return Err(AnalysisError::NotADirectory(run_dir.to_path_buf()));
    }
    let series_file = run_dir.join(SERIES_FILE);
    let final_file = run_dir.join(FINAL_FILE);
    let series = read_series(&series_file)?;
    let provenance = series.provenance()?;
    let strain = series.column(|r| r.strain);
    let shear_rate = series.column(|r| r.shear_rate);
    let first = first_kept_row(&strain, rule).map_err(|cause| AnalysisError::Transient { file: series_file.clone(), cause })?;
    let n = strain.len();
    let strain_interval = if n >= 2 { strain[1] - strain[0] } else { strain[0] };
    let columns = quantities();
    let mut summaries = Vec::with_capacity(columns.len());
    for column in columns {
        let x = series.rows[first..].iter().map(|r| r.number(column)).collect::<Vec<f64>>();
        let column_err = |cause| AnalysisError::Column { file: series_file.clone(), column: column.name(), cause };
        let blocking = block_average(&x).map_err(column_err)?;
        let autocorr = integrated_autocorrelation(&x).map_err(column_err)?;
        summaries.push(QuantitySummary {
            column,
            name: column.name(),
            unit: series.unit(column).to_string(),
            tau_strain: blocking.tau_int * strain_interval,
            blocking,
            autocorr,
        });
    }
    let packing = read_packing(&final_file)?;
    Ok(RunSummary {
        run_dir: run_dir.to_path_buf(),
        series_file,
        final_file,
        phi: packing.particles.packing_fraction(&packing.simbox),
        phi_nominal: nominal_phi(&provenance),
        units: series.units(),
        n_particles: packing.particles.len(),
        shear_rate: mean_of(&shear_rate[first..]),
        shear_rate_unit: series.unit(SeriesColumn::ShearRate).to_string(),
        strain_interval,
        strain_from: strain[first] - strain_interval,
        strain_to: strain[n - 1],
        rows_total: n,
        rows_used: n - first,
        rule,
        parameters: provenance.parameters,
        quantities: summaries,
    })
}

/// The volume fraction asked of `oobleck-pack` for the packing the run of `provenance`
/// started from ([`oobleck_formats::nominal_phi`]: recorded by `oobleck-shear` in the run's
/// own provenance, or for older runs followed back along the recorded packing path); NaN
/// when unknown.
pub fn nominal_phi(provenance: &Provenance) -> f64 {
    oobleck_formats::nominal_phi(provenance).unwrap_or(f64::NAN)
}
