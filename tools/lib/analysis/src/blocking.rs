//! Mean and standard error of a correlated time series by block averaging.
//!
//! Method of Flyvbjerg & Petersen, "Error estimates on averages of correlated
//! data", J. Chem. Phys. 91, 461 (1989): the series `x_1..x_n` is repeatedly
//! halved by averaging neighbouring pairs (an odd last sample is dropped). At
//! level `k` there are `n_k` blocks of `B = 2^k` samples; with `c0_k` the biased
//! variance of the block means, the variance of the mean is estimated by
//! `sigma_k^2 = c0_k / (n_k - 1)`, itself uncertain by
//! `delta sigma_k = sigma_k / sqrt(2 (n_k - 1))` (F&P eq. 28). `sigma_k` grows
//! with `k` while the blocks are shorter than the correlation time and then stays
//! on a plateau, the true standard error.
//!
//! Plateau rule (chosen here): the smallest block length `B` with
//! `B^3 > 2 n (sigma_k / sigma_0)^4`, among the levels with at least
//! [`MIN_BLOCKS`] blocks. This is the criterion of Wolff (Comput. Phys. Commun.
//! 156, 143 (2004)) as used by Lee, Kent & Needs (pyblock, Phys. Rev. B 83,
//! 075122 (2011)): `(sigma_k/sigma_0)^2` estimates `2 tau_int`, and the block
//! length balances the bias of too-short blocks (relative `~ tau/B`) against the
//! statistical noise of too-few blocks (relative `~ sqrt(B/n)`). Unlike "first
//! level within its uncertainty of the next" it does not stop early on a chance
//! fluctuation, and unlike "maximum over levels" it is not biased upwards by the
//! noisiest levels. When no level qualifies the series is too short for its
//! correlation time; the last level with [`MIN_BLOCKS`] blocks is used and
//! [`BlockEstimate::converged`] is false (the error is then a lower bound).
//!
//! The samples are taken as equally weighted (rows of `series.parquet` are
//! equally spaced in strain). `tau_int` is in units of the sampling interval,
//! with the convention `Var(mean) = 2 tau_int s^2 / n` (`tau_int = 1/2` for
//! uncorrelated samples).

/// Fewest blocks a level may have to be chosen as the plateau.
pub const MIN_BLOCKS: usize = 4;

/// Fewest samples for which an error can be estimated at all.
pub const MIN_SAMPLES: usize = 2;

/// One halving level of the blocking analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockLevel {
    /// Samples per block, `2^level`.
    pub block_len: usize,
    /// Number of blocks at this level.
    pub n_blocks: usize,
    /// Estimated standard error of the mean, units of the data.
    pub stderr: f64,
    /// Uncertainty of `stderr`, units of the data.
    pub stderr_err: f64,
}

/// Result of a blocking analysis.
#[derive(Clone, Debug, PartialEq)]
pub struct BlockEstimate {
    /// Mean of all samples, units of the data.
    pub mean: f64,
    /// Standard error of the mean at the plateau, units of the data.
    pub stderr: f64,
    /// Uncertainty of `stderr`, units of the data.
    pub stderr_err: f64,
    /// Number of samples.
    pub n_samples: usize,
    /// Effective number of independent samples, `s^2 / stderr^2` (s^2: unbiased sample variance).
    pub n_effective: f64,
    /// Integrated autocorrelation time, sampling intervals: `n / (2 n_effective)`.
    pub tau_int: f64,
    /// Index of the plateau level in `levels`.
    pub plateau: usize,
    /// Whether the plateau rule was met (false: the series is too short, `stderr` a lower bound).
    pub converged: bool,
    /// All levels, from block length 1 up.
    pub levels: Vec<BlockLevel>,
}

/// Why a series cannot be analysed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BlockingError {
    /// Fewer than [`MIN_SAMPLES`] samples.
    #[error("{0} samples, at least {MIN_SAMPLES} are needed")]
    TooShort(usize),
    /// A sample is NaN or infinite.
    #[error("sample {0} is not finite")]
    NonFinite(usize),
}

/// Mean of a slice (not empty).
pub(crate) fn mean_of(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// One level's estimate: (stderr, its uncertainty), for `n >= 2` block means.
fn level_stats(x: &[f64]) -> (f64, f64) {
    let n = x.len();
    let m = mean_of(x);
    let c0 = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n as f64;
    let dof = (n - 1) as f64;
    let s = (c0 / dof).sqrt();
    (s, s / (2.0 * dof).sqrt())
}

/// Block-average `x` (see the module documentation for the method and plateau rule).
pub fn block_average(x: &[f64]) -> Result<BlockEstimate, BlockingError> {
    let n = x.len();
    if n < MIN_SAMPLES {
        return Err(BlockingError::TooShort(n));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(BlockingError::NonFinite(i));
    }
    let mean = mean_of(x);
    let mut levels = Vec::new();
    let mut blocks = x.to_vec();
    let mut block_len = 1usize;
    while blocks.len() >= MIN_SAMPLES {
        let (stderr, stderr_err) = level_stats(&blocks);
        levels.push(BlockLevel { block_len, n_blocks: blocks.len(), stderr, stderr_err });
        blocks = blocks.chunks_exact(2).map(|p| 0.5 * (p[0] + p[1])).collect();
        block_len *= 2;
    }
    let sigma0 = levels[0].stderr;
    let eligible: Vec<usize> = (0..levels.len()).filter(|&k| levels[k].n_blocks >= MIN_BLOCKS).collect();
    let criterion = |l: &BlockLevel| {
        let ratio = if sigma0 > 0.0 { l.stderr / sigma0 } else { 1.0 };
        (l.block_len as f64).powi(3) > 2.0 * n as f64 * ratio.powi(4)
    };
    let found = eligible.iter().copied().find(|&k| criterion(&levels[k]));
    let (plateau, converged) = match (found, eligible.last()) {
        (Some(k), _) => (k, true),
        (None, Some(&last)) => (last, false),
        // fewer than MIN_BLOCKS samples: only the unblocked level exists
        (None, None) => (0, false),
    };
    let chosen = levels[plateau];
    // unbiased sample variance s^2 = n sigma_0^2
    let s2 = n as f64 * sigma0 * sigma0;
    let n_effective = if chosen.stderr > 0.0 { s2 / (chosen.stderr * chosen.stderr) } else { n as f64 };
    Ok(BlockEstimate {
        mean,
        stderr: chosen.stderr,
        stderr_err: chosen.stderr_err,
        n_samples: n,
        n_effective,
        tau_int: n as f64 / (2.0 * n_effective),
        plateau,
        converged,
        levels,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Standard normal deviate by Box-Muller.
    pub(crate) fn gauss(rng: &mut ChaCha8Rng) -> f64 {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }

    /// AR(1) series x_t = rho x_{t-1} + sigma_e e_t, started in its stationary state.
    pub(crate) fn ar1(n: usize, rho: f64, sigma_e: f64, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut x = gauss(&mut rng) * sigma_e / (1.0 - rho * rho).sqrt();
        (0..n)
            .map(|_| {
                x = rho * x + sigma_e * gauss(&mut rng);
                x
            })
            .collect()
    }

    #[test]
    fn white_noise_error_is_s_over_sqrt_n() {
        // Reference: for independent samples the standard error is s / sqrt(n).
        let n = 1 << 14;
        let x = ar1(n, 0.0, 2.0, 7);
        let est = block_average(&x).unwrap();
        let m = mean_of(&x);
        let s = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt();
        let expected = s / (n as f64).sqrt();
        assert!(est.converged);
        assert!((est.stderr / expected - 1.0).abs() < 0.10, "stderr {} vs s/sqrt(n) {}", est.stderr, expected);
        assert!((est.tau_int - 0.5).abs() < 0.15, "tau_int {}", est.tau_int);
        assert!((est.mean - m).abs() < 1e-12);
    }

    #[test]
    fn ar1_error_matches_analytic_variance_of_mean() {
        // Reference: AR(1) with lag-1 correlation rho and stationary variance
        // sigma^2 = sigma_e^2 / (1 - rho^2) has, for large n,
        // Var(mean) = sigma^2 / n * (1 + rho) / (1 - rho).
        let (n, rho, sigma_e) = (1 << 16, 0.9, 1.0);
        let sigma2 = sigma_e * sigma_e / (1.0 - rho * rho);
        let expected = (sigma2 / n as f64 * (1.0 + rho) / (1.0 - rho)).sqrt();
        for seed in [1, 2, 3] {
            let est = block_average(&ar1(n, rho, sigma_e, seed)).unwrap();
            assert!(est.converged, "seed {seed}");
            let ratio = est.stderr / expected;
            assert!((ratio - 1.0).abs() < 0.20, "seed {seed}: stderr {} vs analytic {expected}", est.stderr);
            // naive s/sqrt(n) would be wrong by sqrt((1+rho)/(1-rho)) ~ 4.4
            assert!(est.stderr > 3.0 * est.levels[0].stderr);
            let tau = 0.5 * (1.0 + rho) / (1.0 - rho);
            assert!((est.tau_int / tau - 1.0).abs() < 0.45, "tau_int {} vs {tau}", est.tau_int);
        }
    }

    #[test]
    fn short_series_is_not_converged_and_bad_input_is_refused() {
        let est = block_average(&ar1(16, 0.99, 1.0, 5)).unwrap();
        assert!(!est.converged);
        assert!(est.levels[est.plateau].n_blocks >= MIN_BLOCKS);
        assert_eq!(block_average(&[1.0]), Err(BlockingError::TooShort(1)));
        assert_eq!(block_average(&[1.0, f64::NAN, 2.0]), Err(BlockingError::NonFinite(1)));
        let c = block_average(&[3.0; 64]).unwrap();
        assert_eq!((c.mean, c.stderr), (3.0, 0.0));
    }

    #[test]
    fn levels_halve_and_drop_odd_sample() {
        let est = block_average(&(0..11).map(f64::from).collect::<Vec<_>>()).unwrap();
        let n_blocks: Vec<usize> = est.levels.iter().map(|l| l.n_blocks).collect();
        assert_eq!(n_blocks, vec![11, 5, 2]);
        assert_eq!(est.levels[2].block_len, 4);
    }
}
