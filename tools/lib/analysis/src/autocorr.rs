//! Integrated autocorrelation time with Sokal's automatic window.
//!
//! A cross-check of the blocking error ([`crate::blocking`]). With the
//! normalised autocorrelation `rho(t) = C(t) / C(0)` of the series
//! (`C(t) = 1/n sum_{i} (x_i - m)(x_{i+t} - m)`, the biased estimator), the
//! windowed integrated time is `tau(M) = 1/2 + sum_{t=1..M} rho(t)`, and the
//! window is the smallest `M` with `M >= c tau(M)` (A. D. Sokal, "Monte Carlo
//! methods in statistical mechanics: foundations and new algorithms", in
//! Functional Integration, Plenum (1997), section 3; c = [`SOKAL_C`]). The
//! standard error of the mean is then `sqrt(2 tau C(0) / n)` and the relative
//! uncertainty of `tau` is `sqrt(2 (2M + 1) / n)` (Sokal eq. 3.19).
//! `tau` is in units of the sampling interval (`1/2` for uncorrelated samples).

use crate::blocking::{mean_of, BlockingError, MIN_SAMPLES};

/// Window factor `c` of Sokal's rule; Sokal recommends 4 to 10 (6 is the common default
/// for roughly exponential decay).
pub const SOKAL_C: f64 = 6.0;

/// Integrated autocorrelation estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutocorrEstimate {
    /// Integrated autocorrelation time, sampling intervals.
    pub tau_int: f64,
    /// Uncertainty of `tau_int`, sampling intervals.
    pub tau_err: f64,
    /// Window `M`, sampling intervals.
    pub window: usize,
    /// Standard error of the mean, units of the data.
    pub stderr: f64,
    /// Whether a window satisfying Sokal's rule was found below `n / 2`.
    pub converged: bool,
}

/// Sokal's automatic-window estimate of the integrated autocorrelation time of `x`.
pub fn integrated_autocorrelation(x: &[f64]) -> Result<AutocorrEstimate, BlockingError> {
    let n = x.len();
    if n < MIN_SAMPLES {
        return Err(BlockingError::TooShort(n));
    }
    if let Some(i) = x.iter().position(|v| !v.is_finite()) {
        return Err(BlockingError::NonFinite(i));
    }
    let m = mean_of(x);
    let d: Vec<f64> = x.iter().map(|v| v - m).collect();
    let cov = |t: usize| d[..n - t].iter().zip(&d[t..]).map(|(a, b)| a * b).sum::<f64>() / n as f64;
    let c0 = cov(0);
    let result = |tau: f64, window: usize, converged: bool| AutocorrEstimate {
        tau_int: tau,
        tau_err: tau * (2.0 * (2 * window + 1) as f64 / n as f64).sqrt(),
        window,
        stderr: (2.0 * tau * c0 / n as f64).max(0.0).sqrt(),
        converged,
    };
    if c0 <= 0.0 {
        return Ok(result(0.5, 0, true));
    }
    let mut tau = 0.5;
    let max_window = n / 2;
    for window in 1..=max_window {
        tau += cov(window) / c0;
        if window as f64 >= SOKAL_C * tau {
            return Ok(result(tau, window, true));
        }
    }
    Ok(result(tau, max_window, false))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blocking::{block_average, tests::ar1};

    #[test]
    fn ar1_tau_matches_analytic() {
        // Reference: AR(1) with lag-1 correlation rho has rho(t) = rho^t, so
        // tau_int = 1/2 (1 + rho) / (1 - rho).
        let rho = 0.8;
        let tau = 0.5 * (1.0 + rho) / (1.0 - rho);
        let x = ar1(1 << 16, rho, 1.0, 11);
        let est = integrated_autocorrelation(&x).unwrap();
        assert!(est.converged);
        assert!((est.tau_int / tau - 1.0).abs() < 0.15, "tau {} vs {tau}", est.tau_int);
        assert!(est.tau_err < 0.1 * est.tau_int);
        // cross-check against blocking: the two standard errors agree within 20 %
        let b = block_average(&x).unwrap();
        assert!((est.stderr / b.stderr - 1.0).abs() < 0.2, "{} vs {}", est.stderr, b.stderr);
    }

    #[test]
    fn white_noise_tau_is_one_half() {
        let est = integrated_autocorrelation(&ar1(1 << 14, 0.0, 1.0, 3)).unwrap();
        assert!((est.tau_int - 0.5).abs() < 0.05, "tau {}", est.tau_int);
        assert!(est.window <= 6);
    }
}
