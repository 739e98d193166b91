//! The jamming fraction from the divergence of the viscosity.
//!
//! Near jamming the relative viscosity diverges as `eta_r = A (phi_J - phi)^-2`
//! (Boyer, Guazzelli & Pouliquen, PRL 107, 188301 (2011); Mari et al., J. Rheol. 58,
//! 1693 (2014), fig. 4), so `eta_r^(-1/2) = (phi_J - phi) / sqrt(A)` is linear in phi.
//! The fit is a weighted linear least-squares fit of `y = eta_r^(-1/2)` against phi,
//! with the errors of the means propagated to `sigma_y = eta_err / (2 eta^(3/2))`;
//! `phi_J` is the zero of the line and its standard error follows from the covariance
//! of the two coefficients (first-order propagation).

/// One point of the fit: volume fraction, mean relative viscosity and its standard error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscosityPoint {
    pub phi: f64,
    pub eta_r: f64,
    pub eta_err: f64,
}

/// The fitted divergence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JammingFit {
    /// Jamming volume fraction and its standard error.
    pub phi_j: f64,
    pub phi_j_err: f64,
    /// Amplitude `A` of `eta_r = A (phi_J - phi)^-2`.
    pub amplitude: f64,
    /// Chi-square of the linear fit per degree of freedom (NaN with two points).
    pub chi2_per_dof: f64,
    /// `phi_j_err` times `sqrt(max(1, chi2_per_dof))`.
    pub phi_j_err_scaled: f64,
    /// Points used.
    pub points: usize,
}

/// Why no fit could be made.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum JammingFitError {
    #[error("a jamming fit needs at least 2 points with finite eta_r > 1 and positive errors; got {0}")]
    TooFewPoints(usize),
    #[error("eta_r does not grow with phi (slope of eta_r^-1/2 is {0} >= 0): no divergence to fit")]
    NoDivergence(f64),
}

/// Fit `eta_r = A (phi_J - phi)^-2` to the points (those with finite `eta_r > 0` and
/// positive errors are used).
pub fn fit_jamming(points: &[ViscosityPoint]) -> Result<JammingFit, JammingFitError> {
    let used: Vec<(f64, f64, f64)> = points
        .iter()
        .filter(|p| p.eta_r.is_finite() && p.eta_r > 0.0 && p.eta_err.is_finite() && p.eta_err > 0.0)
        .map(|p| {
            let y = p.eta_r.powf(-0.5);
            let sy = 0.5 * p.eta_err * p.eta_r.powf(-1.5);
            (p.phi, y, 1.0 / (sy * sy))
        })
        .collect();
    if used.len() < 2 {
        return Err(JammingFitError::TooFewPoints(used.len()));
    }
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, w) in &used {
        s += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let det = s * sxx - sx * sx;
    let b1 = (s * sxy - sx * sy) / det;
    let b0 = (sxx * sy - sx * sxy) / det;
    if b1 >= 0.0 {
        return Err(JammingFitError::NoDivergence(b1));
    }
    // covariance of (b0, b1): [[sxx, -sx], [-sx, s]] / det
    let (v00, v11, v01) = (sxx / det, s / det, -sx / det);
    let phi_j = -b0 / b1;
    // d phi_J / d b0 = -1/b1, d phi_J / d b1 = b0 / b1^2
    let (g0, g1) = (-1.0 / b1, b0 / (b1 * b1));
    let var = g0 * g0 * v00 + g1 * g1 * v11 + 2.0 * g0 * g1 * v01;
    let chi2: f64 = used.iter().map(|&(x, y, w)| w * (y - b0 - b1 * x).powi(2)).sum();
    let dof = used.len() as f64 - 2.0;
    let chi2_per_dof = if dof > 0.0 { chi2 / dof } else { f64::NAN };
    let phi_j_err = var.max(0.0).sqrt();
    Ok(JammingFit {
        phi_j,
        phi_j_err,
        amplitude: 1.0 / (b1 * b1),
        chi2_per_dof,
        phi_j_err_scaled: phi_j_err * if chi2_per_dof > 1.0 { chi2_per_dof.sqrt() } else { 1.0 },
        points: used.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn law(phi: f64, phi_j: f64, a: f64) -> f64 {
        a * (phi_j - phi).powi(-2)
    }

    /// Points exactly on the law give back phi_J and A to round-off.
    #[test]
    fn exact_divergence_is_recovered() {
        let pts: Vec<_> = [0.50, 0.54, 0.57, 0.60]
            .iter()
            .map(|&phi| ViscosityPoint { phi, eta_r: law(phi, 0.655, 0.42), eta_err: 0.01 * law(phi, 0.655, 0.42) })
            .collect();
        let f = fit_jamming(&pts).unwrap();
        assert!((f.phi_j - 0.655).abs() < 1e-12 && (f.amplitude - 0.42).abs() < 1e-10, "{f:?}");
        assert!(f.chi2_per_dof < 1e-20);
    }

    /// The stated error is a standard error: with Gaussian noise of the stated size, the
    /// fitted phi_J falls within 2 sigma of the truth in about 95 % of repeated fits
    /// (asserted between 88 % and 99 % over 400 fits) and its scatter matches the mean
    /// stated error within 20 %.
    #[test]
    fn stated_error_matches_the_scatter() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let (mut inside, mut dev2, mut err2) = (0, 0.0, 0.0);
        let trials = 400;
        for _ in 0..trials {
            let pts: Vec<_> = [0.50, 0.53, 0.56, 0.59, 0.61]
                .iter()
                .map(|&phi| {
                    let eta = law(phi, 0.65, 0.5);
                    let err = 0.03 * eta;
                    let g: f64 = {
                        let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
                        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
                    };
                    ViscosityPoint { phi, eta_r: eta + err * g, eta_err: err }
                })
                .collect();
            let f = fit_jamming(&pts).unwrap();
            if (f.phi_j - 0.65).abs() < 2.0 * f.phi_j_err {
                inside += 1;
            }
            dev2 += (f.phi_j - 0.65).powi(2);
            err2 += f.phi_j_err.powi(2);
        }
        let frac = inside as f64 / trials as f64;
        assert!((0.88..=0.99).contains(&frac), "coverage {frac}");
        let ratio = (dev2 / err2).sqrt();
        assert!((0.8..=1.2).contains(&ratio), "scatter / stated error = {ratio}");
    }

    #[test]
    fn no_divergence_is_an_error() {
        let pts = [ViscosityPoint { phi: 0.5, eta_r: 10.0, eta_err: 1.0 }, ViscosityPoint { phi: 0.55, eta_r: 5.0, eta_err: 1.0 }];
        assert!(matches!(fit_jamming(&pts), Err(JammingFitError::NoDivergence(_))));
        assert_eq!(fit_jamming(&pts[..1]), Err(JammingFitError::TooFewPoints(1)));
    }
}
