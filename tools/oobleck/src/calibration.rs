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
//! The frictionless pair holds up to [`FRICTIONLESS_MAX_PARTICLES`]; larger systems keep the
//! frictional pair. The step's bias does not fall with N while the statistical error does,
//! so the criterion is not met there by either pair (at N = 8000 the frictional pair's
//! errors are 1.7 to 3.4 times it, the frictionless pair's 2.2 to 5.7 times), and the
//! subdomain preconditioner's CG iterations cost more: at N = 8000 the frictionless pair
//! costs 1.65 times the frictional one. An explicit setting of either tolerance is kept as given.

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

/// The calibrated tolerances of a system of `n` particles whose contacts carry sliding or
/// rolling friction (`frictional`, [`ContactParams::has_friction`]): [`FRICTIONLESS`] for a
/// frictionless one of at most [`FRICTIONLESS_MAX_PARTICLES`], else [`FRICTIONAL`].
pub fn for_system(frictional: bool, n: usize) -> Tolerances {
    if frictional || n > FRICTIONLESS_MAX_PARTICLES {
        FRICTIONAL
    } else {
        FRICTIONLESS
    }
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
        assert_eq!(for_system(false, FRICTIONLESS_MAX_PARTICLES), FRICTIONLESS);
        assert_eq!(for_system(false, FRICTIONLESS_MAX_PARTICLES + 1), FRICTIONAL);
    }
}
