//! oobleck's side of an LF-DEM comparison ([`crate::lfdem_series`]) from several
//! realizations of the same scene: runs that differ only by round-off, such as the same
//! configuration at CG tolerances a few per cent apart.
//!
//! A dense frictional suspension's trajectory is chaotic, so its realizations part after a
//! strain of order one, and over a window of one or two strains their window means scatter
//! more than one run's block error says: the blocks of a short window are correlated,
//! and the block estimate of the error is itself uncertain by a factor of 1.5 to 2 with
//! five blocks. The ensemble's estimate of a quantity is the mean `m` of the `K`
//! realizations' window means `m_r`. Its standard error is the larger of two estimates:
//! - the scatter of the realizations, `sqrt( sum_r (m_r - m)^2 / (K (K - 1)) )`, which
//!   holds whatever the correlations within a run, when the realizations are independent;
//! - the block errors `s_r` of the runs combined, `sqrt( sum_r s_r^2 ) / K`, so that a few
//!   realizations that happen to agree do not claim more than their runs' own errors.
//!
//! Realizations that part late share part of their window, which makes the scatter an
//! underestimate; the larger of the two guards against that only in part, so the more
//! realizations the better (and they cost a run each).

use crate::lfdem_series::{BlockMean, LfdemComparison, LfdemError, QuantityComparison};

/// The fewest realizations of an ensemble (a scatter needs two).
pub const MIN_REALIZATIONS: usize = 2;

/// The comparison of an ensemble of realizations with the same LF-DEM series, from the
/// comparisons of its runs one by one ([`crate::lfdem_series::compare_run`], the same data
/// file and options): oobleck's means and errors as in the module documentation, the
/// LF-DEM side as in each (the same), the costs the realizations' means.
pub fn combine_realizations(runs: &[LfdemComparison]) -> Result<LfdemComparison, LfdemError> {
    let Some(first) = runs.first().filter(|_| runs.len() >= MIN_REALIZATIONS) else {
        return Err(LfdemError::Options(format!("{} realizations: an ensemble needs at least {MIN_REALIZATIONS}", runs.len())));
    };
    for r in runs {
        if r.lfdem_file != first.lfdem_file || r.options != first.options || r.quantities.len() != first.quantities.len() {
            return Err(LfdemError::Options(format!(
                "{}: compared with {} over ({}, {}], not with {} over ({}, {}] as the first realization",
                r.oobleck_files.iter().map(|f| f.display().to_string()).collect::<Vec<_>>().join(", "),
                r.lfdem_file.display(),
                r.options.from,
                r.options.to,
                first.lfdem_file.display(),
                first.options.from,
                first.options.to
            )));
        }
    }
    let k = runs.len() as f64;
    let quantities = (0..first.quantities.len())
        .map(|i| {
            let sides: Vec<&BlockMean> = runs.iter().map(|r| &r.quantities[i].oobleck).collect();
            let mean = sides.iter().map(|b| b.mean).sum::<f64>() / k;
            let scatter = (sides.iter().map(|b| (b.mean - mean).powi(2)).sum::<f64>() / (k * (k - 1.0))).sqrt();
            let blocks = sides.iter().map(|b| b.stderr * b.stderr).sum::<f64>().sqrt() / k;
            let rows = sides.iter().map(|b| b.rows).sum();
            let oobleck = BlockMean { mean, stderr: scatter.max(blocks), rows, blocks: first.options.blocks };
            QuantityComparison::new(first.quantities[i].quantity, oobleck, first.quantities[i].lfdem)
        })
        .collect();
    let mean_of = |values: Vec<Option<f64>>| values.into_iter().sum::<Option<f64>>().map(|s| s / k);
    let mut out = first.clone();
    out.oobleck_files = runs.iter().flat_map(|r| r.oobleck_files.iter().cloned()).collect();
    out.oobleck_rows = runs.iter().map(|r| r.oobleck_rows).sum();
    out.realizations = runs.iter().map(|r| r.realizations).sum();
    out.quantities = quantities;
    out.oobleck_cost.cpu_per_strain = mean_of(runs.iter().map(|r| r.oobleck_cost.cpu_per_strain).collect());
    out.oobleck_cost.steps_per_strain = mean_of(runs.iter().map(|r| r.oobleck_cost.steps_per_strain).collect());
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lfdem_series::tests::{set_column, synthetic};
    use crate::lfdem_series::{compare_series, CompareOptions};

    /// Three realizations: the LF-DEM series itself shifted by +d, 0 and -d in eta_r. The
    /// ensemble's mean is LF-DEM's (difference 0 to round-off), and with d far above the
    /// block errors its error is the scatter's, d / sqrt(3) (the sample deviation of
    /// (d, 0, -d) is d); the other quantities, equal in every realization, keep the block
    /// errors combined, s / sqrt(3).
    #[test]
    fn the_ensemble_error_is_the_scatter_or_the_combined_blocks() {
        let opts = CompareOptions::new(1.0, 3.0);
        let d = 50.0;
        let runs: Vec<LfdemComparison> = [d, 0.0, -d]
            .into_iter()
            .map(|shift| {
                let (lfdem, mut table) = synthetic(300, 0.01);
                set_column(&mut table, "eta_r", |x| x + shift);
                compare_series(&table, &lfdem, &opts).unwrap()
            })
            .collect();
        let e = combine_realizations(&runs).unwrap();
        assert_eq!((e.realizations, e.oobleck_files.len(), e.oobleck_rows), (3, 3, 600));
        let eta = &e.quantities[0];
        assert_eq!(eta.quantity.name, "eta_r");
        assert!(eta.difference.abs() < 1e-9, "difference {}", eta.difference);
        assert!((eta.oobleck.stderr - d / 3f64.sqrt()).abs() < 1e-9 * d, "SE {}", eta.oobleck.stderr);
        assert!(eta.oobleck.stderr > 10.0 * runs[0].quantities[0].oobleck.stderr);
        for (q, single) in e.quantities.iter().zip(&runs[0].quantities).skip(1) {
            assert!(q.difference.abs() < 1e-12 && q.within, "{}", q.quantity.name);
            let want = single.oobleck.stderr / 3f64.sqrt();
            assert!(
                (q.oobleck.stderr - want).abs() <= 1e-12 * want.max(1e-300),
                "{}: {} against {want}",
                q.quantity.name,
                q.oobleck.stderr
            );
        }
        assert!(e.all_within());
        assert!(e.report().contains("the mean of 3 realizations"));
    }

    /// A realization shifted by 3 combined SE of one run fails alone, and passes in an
    /// ensemble with two unshifted ones only when the ensemble's error allows it: its mean
    /// is shifted by 1 SE, its error at least the scatter's.
    #[test]
    fn a_shifted_realization_is_diluted_by_the_others_and_counted_in_the_error() {
        let opts = CompareOptions::new(1.0, 3.0);
        let (lfdem, table) = synthetic(300, 0.01);
        let single = compare_series(&table, &lfdem, &opts).unwrap();
        let shift = 3.0 * single.quantities[0].oobleck.stderr.hypot(single.quantities[0].lfdem.stderr);
        let mut shifted = table.clone();
        set_column(&mut shifted, "eta_r", |x| x + shift);
        let alone = compare_series(&shifted, &lfdem, &opts).unwrap();
        assert!(!alone.quantities[0].within);
        let e = combine_realizations(&[alone, single.clone(), single]).unwrap();
        let eta = &e.quantities[0];
        assert!((eta.difference - shift / 3.0).abs() < 1e-9 * shift);
        let scatter = shift / 3.0; // sample deviation of (s, 0, 0) is s / sqrt(3), over sqrt(3)
        assert!(eta.oobleck.stderr >= scatter * (1.0 - 1e-12), "{} below the scatter {scatter}", eta.oobleck.stderr);
        assert!(eta.within);
    }

    /// Fewer than two realizations, or realizations compared over other windows, are refused.
    #[test]
    fn one_realization_or_different_windows_are_refused() {
        let (lfdem, table) = synthetic(300, 0.01);
        let a = compare_series(&table, &lfdem, &CompareOptions::new(1.0, 3.0)).unwrap();
        let b = compare_series(&table, &lfdem, &CompareOptions::new(1.0, 2.0)).unwrap();
        assert!(combine_realizations(std::slice::from_ref(&a)).unwrap_err().to_string().contains("at least 2"));
        assert!(combine_realizations(&[a, b]).unwrap_err().to_string().contains("not with"));
    }
}
