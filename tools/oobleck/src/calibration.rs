//! The calibrated defaults of the two tolerances that set a run's accuracy and cost: the
//! local error of a step (`time.tolerance`, [`crate::integrate::StepParams::tolerance`],
//! units of a) and the relative residual at which CG stops (`solver.reuse_tol`,
//! [`crate::assembly::SolverParams::reuse_tol`]).
//!
//! Two classes of system have their own pair, each the cheapest whose paired errors of eta_r,
//! N1 and Z against a reference converged in both stay below 5 % of the statistical error of
//! a strain-10 production run, averaged over five packings of each N = 500 scene of the
//! calibration (BENCHMARKS.md, "Tolerances by system"; `make accuracy-ensemble`):
//! - with friction (mu = 1, phi = 0.55) the bias is the step's: the CG tolerance moves no
//!   paired error, and a step tolerance of 2e-4 already puts eta_r beyond the criterion;
//! - without friction (phi = 0.50 and 0.56) the step allows three times the tolerance, and
//!   the bias left at the frictional pair was the CG's: a systematic error of N1 (0.6 of
//!   the criterion at phi = 0.50) from solves stopped at 3e-4, 0.4 of it at 1e-4.
//!
//! The frictionless pair holds up to [`FRICTIONLESS_MAX_PARTICLES`]; larger systems take the
//! frictional pair, since there the subdomain preconditioner's CG iterations cost more (at
//! N = 8000 CG to 1e-4 costs 1.65 times CG to 3e-4) and the frictionless step of 3e-4 is
//! the further from the criterion (at N = 8000, 3.2 to 5.2 times it, against 1.7 to 3.5
//! for 1e-4).
//!
//! **The size.** The pairs were calibrated at [`CALIBRATION_PARTICLES`] = 500. The step's
//! bias of an intensive mean does not fall with N (the step follows the worst particle:
//! 1044 steps per strain at N = 8000 against 1040 at N = 500, biases of eta_r 0.0035 and
//! 0.0023), while the statistical error of a strain-10 run, and with it the criterion,
//! falls as N^-1/2. So beyond N = 500 the step tolerance is the pair's times
//! `(500 / N)^x` ([`size_factor`], [`SIZE_EXPONENT`]), with x set at N = 8000, where the
//! loosest step tolerance within the criterion is 1e-5, a tenth of the pair's: x =
//! ln 10 / ln 16 = 0.83. (The bias's growth as the tolerance to the power 2/3 between
//! 1e-5 and 1e-3 would give 3/4, but at 1.25e-5, (500 / 8000)^(3/4) of the pair's, Z is
//! at 1.04 of the criterion: the bias falls more slowly at small tolerances.) At N = 2000
//! the scaled pairs meet the criterion with friction (eta_r at 0.65 of it, against 1.59 for
//! the unscaled pair) and without at phi = 0.50; at phi = 0.56 N1 stays beyond it, at
//! 1.38 +- 0.25 over three packings (2.35 unscaled): it falls only as the tolerance to the
//! power 0.5. Below N = 500 the tolerance is the pair's (not calibrated there). The steps
//! grow as the tolerance to the power -0.57 (N = 8000): 3.7 times the unscaled tolerance's
//! at N = 8000, about 7 times at N = 32,000. The scaled tolerance is rounded to three
//! figures. BENCHMARKS.md, "Tolerances by size"; `make accuracy-size`. An explicit setting
//! of either tolerance is kept as given.

#[cfg(doc)]
use crate::contact::ContactParams;

/// A step tolerance and a CG tolerance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// The local error of a step, units of a ([`crate::integrate::StepParams::tolerance`]).
    pub step: f64,
    /// The relative residual `|b - R x| / |b|` at which CG stops
    /// ([`crate::assembly::SolverParams::reuse_tol`]).
    pub cg: f64,
}

/// With sliding or rolling friction, or beyond [`FRICTIONLESS_MAX_PARTICLES`]: the step at
/// 1e-4 (2e-4 puts eta_r of the frictional scene at 1.2 of the criterion), CG at 3e-4 (the
/// same paired errors as at 1e-6 with friction, and 1.6 times fewer CG iterations than 1e-5).
pub const FRICTIONAL: Tolerances = Tolerances { step: 1e-4, cg: 3e-4 };

/// Without friction, up to [`FRICTIONLESS_MAX_PARTICLES`]: the step at 3e-4 (at 5e-4 eta_r
/// of phi = 0.56 is at 1.0 to 1.2 of the criterion), CG at 1e-4 (at 3e-4 N1 of phi = 0.50
/// is at 1.0 of the criterion).
pub const FRICTIONLESS: Tolerances = Tolerances { step: 3e-4, cg: 1e-4 };

/// The largest system of the frictionless pair: the direct solver's range
/// ([`crate::assembly::balance::AUTO_DIRECT_MAX_PARTICLES`]), where CG iterations are
/// single passes over one factor.
pub const FRICTIONLESS_MAX_PARTICLES: usize = crate::assembly::balance::AUTO_DIRECT_MAX_PARTICLES;

/// The system size of the pairs' calibration (the N = 500 scenes of `make accuracy-ensemble`).
pub const CALIBRATION_PARTICLES: usize = 500;

/// The exponent x of the step tolerance's scaling with the system's size, `(500 / N)^x`:
/// ln 10 / ln 16, so that N = 8000 takes a tenth of the N = 500 tolerance, the loosest
/// within the criterion there (module docs).
pub const SIZE_EXPONENT: f64 = 0.830_482_023_721_841;

/// The factor of the step tolerance of a system of `n` particles against the calibrated
/// pair's: 1 up to [`CALIBRATION_PARTICLES`], `(500 / n)^SIZE_EXPONENT` beyond.
pub fn size_factor(n: usize) -> f64 {
    if n <= CALIBRATION_PARTICLES {
        1.0
    } else {
        (CALIBRATION_PARTICLES as f64 / n as f64).powf(SIZE_EXPONENT)
    }
}

/// The calibrated tolerances of a system of `n` particles whose contacts carry sliding or
/// rolling friction (`frictional`, [`ContactParams::has_friction`]): the pair of its class,
/// [`FRICTIONLESS`] for a frictionless one of at most [`FRICTIONLESS_MAX_PARTICLES`], else
/// [`FRICTIONAL`], with the step tolerance scaled by [`size_factor`].
pub fn for_system(frictional: bool, n: usize) -> Tolerances {
    let class = if frictional || n > FRICTIONLESS_MAX_PARTICLES { FRICTIONAL } else { FRICTIONLESS };
    let step = if n <= CALIBRATION_PARTICLES { class.step } else { three_figures(class.step * size_factor(n)) };
    Tolerances { step, cg: class.cg }
}

/// `x > 0` rounded to three significant figures: a scaled tolerance is a calibrated
/// figure, and the provenance and the start line then record 1e-5 rather than
/// 9.99999999999999e-6.
fn three_figures(x: f64) -> f64 {
    let scale = 10f64.powi(2 - x.log10().floor() as i32);
    (x * scale).round() / scale
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::contact::{ContactModel, ContactParams, FrictionParams};

    /// Sliding or rolling friction, or a system beyond the direct solver's range, selects the
    /// frictional pair; cohesion, a contact law without contacts, or mu = 0 the frictionless one.
    #[test]
    fn the_class_follows_the_friction_and_the_size() {
        let with = |mu: f64, mu_r: f64, model: ContactModel| {
            let c = ContactParams { model, friction: FrictionParams { mu, mu_r, ..Default::default() }, ..Default::default() };
            for_system(c.has_friction(), 500)
        };
        assert_eq!(with(1.0, 0.0, ContactModel::Spring), FRICTIONAL);
        assert_eq!(with(0.0, 0.1, ContactModel::Spring), FRICTIONAL);
        assert_eq!(with(0.0, 0.0, ContactModel::Spring), FRICTIONLESS);
        assert_eq!(with(1.0, 0.0, ContactModel::None), FRICTIONLESS);
        let cohesive = ContactParams { cohesion: 0.5, ..Default::default() };
        assert_eq!(for_system(cohesive.has_friction(), 500), FRICTIONLESS);
        let class = |frictional: bool, n: usize| {
            let t = for_system(frictional, n);
            Tolerances { step: t.step / size_factor(n), ..t }
        };
        // the class's step before the scaling, to the three figures it is rounded to
        let near = |a: f64, b: f64| (a / b - 1.0).abs() < 5e-3;
        assert!(near(class(false, FRICTIONLESS_MAX_PARTICLES).step, FRICTIONLESS.step));
        assert_eq!(class(false, FRICTIONLESS_MAX_PARTICLES).cg, FRICTIONLESS.cg);
        assert!(near(class(false, FRICTIONLESS_MAX_PARTICLES + 1).step, FRICTIONAL.step));
        assert_eq!(class(false, FRICTIONLESS_MAX_PARTICLES + 1).cg, FRICTIONAL.cg);
    }

    /// The step tolerance is the pair's up to N = 500 and falls as N^-x beyond, x = ln 10 /
    /// ln 16: a tenth of the pair's at N = 8000, where 1e-5 is the loosest within the
    /// criterion; doubling N takes it down by 2^-x. The CG tolerance does not depend on the
    /// size within a class.
    #[test]
    fn the_step_tolerance_falls_to_a_tenth_at_n_8000() {
        assert!((SIZE_EXPONENT - 10f64.ln() / 16f64.ln()).abs() < 1e-15);
        for n in [1, 100, CALIBRATION_PARTICLES] {
            assert_eq!(for_system(true, n), FRICTIONAL);
            assert_eq!(for_system(false, n), FRICTIONLESS);
        }
        // rounded to three figures: within 5e-3 of the exact scaling, and 1e-5 exactly at 8000
        let close = |a: f64, b: f64| (a - b).abs() <= 5e-3 * b;
        assert_eq!(for_system(true, 8000).step, 1e-5);
        assert_eq!(for_system(false, 8000).step, 1e-5, "beyond 2000 particles the frictional pair");
        assert_eq!(for_system(true, 2000).step, 3.16e-5);
        assert_eq!(for_system(false, 2000).step, 9.49e-5);
        assert!(close(for_system(false, 2000).step, FRICTIONLESS.step * 4f64.powf(-SIZE_EXPONENT)));
        assert_eq!(for_system(false, 2000).cg, FRICTIONLESS.cg);
        assert_eq!(for_system(true, 32_000).cg, FRICTIONAL.cg);
        for n in [501, 1000, 2000, 2001, 8000, 32_000] {
            let (this, twice) = (for_system(true, n).step, for_system(true, 2 * n).step);
            assert!(close(twice, this * 2f64.powf(-SIZE_EXPONENT)), "n = {n}: {this} -> {twice}");
        }
    }
}
