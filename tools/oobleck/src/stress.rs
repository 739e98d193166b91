//! Bulk stress of the suspension from particle stresslets (Batchelor 1970).
//!
//! `sigma = -p I + 2 eta0 E + (1/V) sum_i S_i`: the solvent's `2 eta0 E` plus the
//! particle stresslets, split by origin: pair lubrication (`-R_SU U + R_SE E` of the
//! pairs), the one-body (Einstein) stresslet, and contact forces through the virial
//! `-(1/V) sum_pairs r_pq F_q` (`r_pq = x_q - x_p`, `F_q` the force on q from p), and
//! likewise for the contact dashpots and the repulsion; with Brownian forces, the
//! Brownian stress `-kT div(R_SU R^-1)` from the midpoint difference of the Brownian
//! force's stresslet ([`crate::brownian`]). Stresslets are accumulated in
//! units of force times a (`6 pi eta a^3 gamma_dot` in rate units); the reported stress
//! is `6 pi S / V`, in units of `eta0 gamma_dot` in rate units and of `F/(6 pi a^2)` in
//! force units, so that `eta_r = 1 + sigma_xy / gamma_dot` in both.

use nalgebra::Matrix3;
use std::f64::consts::PI;

/// Summed stresslets of each origin, units of `6 pi eta0 a^3 gamma_dot`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StressletSums {
    /// Pair lubrication stresslets.
    pub hydro: Matrix3<f64>,
    /// One-body (Einstein) stresslets.
    pub einstein: Matrix3<f64>,
    /// Contact springs (virial).
    pub contact: Matrix3<f64>,
    /// Contact dashpots, normal and tangential (virial).
    pub dashpot: Matrix3<f64>,
    /// Double-layer repulsion (virial).
    pub repulsion: Matrix3<f64>,
    /// Brownian stress (midpoint estimator, [`crate::brownian`]); zero without Brownian forces.
    pub brownian: Matrix3<f64>,
}

impl StressletSums {
    /// Sum of all particle contributions.
    pub fn total(&self) -> Matrix3<f64> {
        self.hydro + self.einstein + self.contact + self.dashpot + self.repulsion + self.brownian
    }

    /// `self += w * other`, for time averages.
    pub fn add_scaled(&mut self, other: &StressletSums, w: f64) {
        self.hydro += other.hydro * w;
        self.einstein += other.einstein * w;
        self.contact += other.contact * w;
        self.dashpot += other.dashpot * w;
        self.repulsion += other.repulsion * w;
        self.brownian += other.brownian * w;
    }

    /// Scale every part.
    pub fn scaled(&self, w: f64) -> StressletSums {
        StressletSums {
            hydro: self.hydro * w,
            einstein: self.einstein * w,
            contact: self.contact * w,
            dashpot: self.dashpot * w,
            repulsion: self.repulsion * w,
            brownian: self.brownian * w,
        }
    }
}

/// Rheological functions of a particle stress tensor given in units of `eta0 gamma_dot`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rheology {
    /// Shear stress sigma_xy (the relative-viscosity contribution), units of eta0 gamma_dot.
    pub sigma_xy: f64,
    /// First normal stress difference sigma_xx - sigma_yy, units of eta0 gamma_dot.
    pub n1: f64,
    /// Second normal stress difference sigma_yy - sigma_zz, units of eta0 gamma_dot.
    pub n2: f64,
    /// Particle pressure -tr(sigma)/3, units of eta0 gamma_dot.
    pub pressure: f64,
}

/// Convert summed stresslets (units `6 pi eta a^3 gamma_dot`) in a volume `v` (units `a^3`)
/// to a stress in units of `eta0 gamma_dot`.
pub fn stress_from_stresslets(s: &Matrix3<f64>, volume: f64) -> Matrix3<f64> {
    s * (6.0 * PI / volume)
}

impl Rheology {
    /// Rheological functions of a (particle) stress tensor in units of eta0 gamma_dot.
    pub fn of(sigma: &Matrix3<f64>) -> Self {
        Rheology {
            sigma_xy: 0.5 * (sigma[(0, 1)] + sigma[(1, 0)]),
            n1: sigma[(0, 0)] - sigma[(1, 1)],
            n2: sigma[(1, 1)] - sigma[(2, 2)],
            pressure: -sigma.trace() / 3.0,
        }
    }
}
