//! Start-up transient of a shear run: which rows of `series.parquet` to average.
//!
//! Each row of the series holds averages over one output interval of strain that
//! *ends* at the row's `strain` (see `oobleck_run`), so the first row's interval
//! starts at `strain[0] - d` with `d = strain[1] - strain[0]`, the start of the run.
//! Skipping a strain `S` keeps the rows whose whole interval lies after
//! `start + S`, i.e. the rows with `strain[i] - strain[0] >= S` (up to a relative
//! tolerance [`STRAIN_TOL`]).
//!
//! Default rule: drop the first [`DEFAULT_SKIP_STRAIN`] of strain or the first
//! [`DEFAULT_SKIP_FRACTION`] of the rows, whichever removes more. The strain part
//! covers the shear start-up of a dense suspension, where the contact network
//! is built and the stress overshoot decays over a strain of order one (e.g.
//! Mari, Seto, Morris & Denn, J. Rheol. 58, 1693 (2014), which averages after
//! the first strain units); the fraction part protects long runs whose slow
//! relaxation outlasts a unit strain, at a modest cost in statistics. An explicit
//! `--skip-strain S` replaces the whole default rule by the strain rule with `S`.
//! At least [`MIN_KEPT_ROWS`] rows must remain.

/// Strain dropped at the start by the default rule (dimensionless strain).
pub const DEFAULT_SKIP_STRAIN: f64 = 1.0;

/// Share of the rows dropped at the start by the default rule.
pub const DEFAULT_SKIP_FRACTION: f64 = 0.2;

/// Fewest rows that must remain after the transient for an average.
pub const MIN_KEPT_ROWS: usize = 8;

/// Relative tolerance on strain comparisons (strains accumulate rounding error).
pub const STRAIN_TOL: f64 = 1e-9;

/// How the start-up transient is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TransientRule {
    /// Drop `max(DEFAULT_SKIP_STRAIN of strain, DEFAULT_SKIP_FRACTION of the rows)`.
    Default,
    /// Drop exactly the given strain (dimensionless, `>= 0`).
    SkipStrain(f64),
}

impl TransientRule {
    /// A rule from the optional `--skip-strain` value.
    pub fn from_option(skip_strain: Option<f64>) -> Self {
        skip_strain.map_or(TransientRule::Default, TransientRule::SkipStrain)
    }

    /// Words describing the rule, for reports and provenance.
    pub fn describe(&self) -> String {
        match self {
            TransientRule::Default => format!("skip max(strain {DEFAULT_SKIP_STRAIN}, {:.0} % of the rows)", 100.0 * DEFAULT_SKIP_FRACTION),
            TransientRule::SkipStrain(s) => format!("skip strain {s}"),
        }
    }
}

/// Why the transient cannot be removed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TransientError {
    /// The skip strain is negative or not finite.
    #[error("skip strain {0} must be finite and >= 0")]
    BadSkip(f64),
    /// The strain column is not finite or not increasing at row `0`.
    #[error("the strain column is not finite and increasing at row {0}")]
    BadStrain(usize),
    /// Too few rows remain.
    #[error("only {kept} of {total} rows remain after the transient ({rule}), at least {MIN_KEPT_ROWS} are needed")]
    TooFewRows {
        /// Rows remaining.
        kept: usize,
        /// Rows in the series.
        total: usize,
        /// The rule applied.
        rule: String,
    },
}

/// Index of the first row to keep (rows `first..` are averaged).
pub fn first_kept_row(strain: &[f64], rule: TransientRule) -> Result<usize, TransientError> {
    let n = strain.len();
    let first = first_after_transient(strain, rule)?;
    let kept = n.saturating_sub(first);
    if kept < MIN_KEPT_ROWS {
        return Err(TransientError::TooFewRows { kept, total: n, rule: rule.describe() });
    }
    Ok(first)
}

/// Index of the first of the increasing `strain` values (series rows, frames) the rule
/// keeps, `strain.len()` when it keeps none; no minimum count (see [`first_kept_row`]).
/// The one definition of the rule, for `oobleck-viscosity` and the frame tools.
pub fn first_after_transient(strain: &[f64], rule: TransientRule) -> Result<usize, TransientError> {
    let n = strain.len();
    for (i, s) in strain.iter().enumerate() {
        if !s.is_finite() || (i > 0 && *s <= strain[i - 1]) {
            return Err(TransientError::BadStrain(i));
        }
    }
    let skip = match rule {
        TransientRule::Default => DEFAULT_SKIP_STRAIN,
        TransientRule::SkipStrain(s) if s.is_finite() && s >= 0.0 => s,
        TransientRule::SkipStrain(s) => return Err(TransientError::BadSkip(s)),
    };
    let by_strain = match strain.first() {
        None => 0,
        Some(&s0) => {
            let tol = STRAIN_TOL * s0.abs().max(skip).max(1.0);
            strain.iter().position(|&s| s - s0 >= skip - tol).unwrap_or(n)
        }
    };
    let first = match rule {
        TransientRule::Default => by_strain.max((DEFAULT_SKIP_FRACTION * n as f64).ceil() as usize),
        TransientRule::SkipStrain(_) => by_strain,
    };
    Ok(first.min(n))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows every `d` of strain from `start + d`, as `oobleck-shear` writes them.
    fn strains(start: f64, d: f64, n: usize) -> Vec<f64> {
        (1..=n).map(|i| start + d * i as f64).collect()
    }

    #[test]
    fn default_takes_the_larger_of_strain_and_fraction() {
        // 0.1 spacing, 100 rows (strain 10): strain 1 drops 10 rows, 20 % drops 20.
        assert_eq!(first_kept_row(&strains(0.0, 0.1, 100), TransientRule::Default), Ok(20));
        // 0.01 spacing, 200 rows (strain 2): strain 1 drops 100 rows (row 100 has strain 1.01,
        // its interval [1.0, 1.01] lies after strain 1), 20 % drops 40.
        assert_eq!(first_kept_row(&strains(0.0, 0.01, 200), TransientRule::Default), Ok(100));
    }

    #[test]
    fn skip_strain_overrides_and_is_relative_to_the_run_start() {
        // a run restarted at strain 5: the skip counts from there
        let s = strains(5.0, 0.25, 40);
        assert_eq!(first_kept_row(&s, TransientRule::SkipStrain(0.0)), Ok(0));
        assert_eq!(first_kept_row(&s, TransientRule::SkipStrain(0.5)), Ok(2));
        assert_eq!(first_kept_row(&s, TransientRule::SkipStrain(0.6)), Ok(3));
    }

    #[test]
    fn too_few_rows_and_bad_input_are_errors() {
        let s = strains(0.0, 0.1, 12);
        assert!(matches!(first_kept_row(&s, TransientRule::Default), Err(TransientError::TooFewRows { kept: 2, total: 12, .. })));
        assert_eq!(first_kept_row(&s, TransientRule::SkipStrain(-1.0)), Err(TransientError::BadSkip(-1.0)));
        assert_eq!(first_kept_row(&[0.1, 0.3, 0.2], TransientRule::SkipStrain(0.0)), Err(TransientError::BadStrain(2)));
    }
}
