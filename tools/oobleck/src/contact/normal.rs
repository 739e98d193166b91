//! Frictionless normal contact: a linear spring on the overlap, optionally with a
//! normal dashpot.
//!
//! Overlap `delta = a_p + a_q - r > 0`; the spring pushes the spheres apart with
//! `F_q = -F_p = kn delta n` (`n` from p to q), the model of the LF-DEM papers
//! (Mari, Seto, Morris & Denn, J. Rheol. 58, 1693 (2014), eq. 8 without friction),
//! with `kn` in units of `F0 / a` chosen so overlaps stay at a few percent of a.
//! The `spring-dashpot` model adds `F_p = -gamma_n n n . (U_p - U_q)` with
//! `gamma_n = 4 kn tau` (the coefficient the C++ LF-DEM code uses for a contact
//! relaxation time `tau`) and switches lubrication off while in contact.

use crate::Vec3;

/// Coefficient multiplying `kn tau` in the normal dashpot of the `spring-dashpot` model.
pub const DASHPOT_KN_TAU_FACTOR: f64 = 4.0;

/// Spring force on q (the force on p is its opposite), units of F0.
#[inline]
pub fn spring_force_on_q(kn: f64, overlap: f64, n: &Vec3) -> Vec3 {
    n * (kn * overlap)
}

/// Normal dashpot coefficient `gamma_n = 4 kn tau`, units of `6 pi eta a`.
#[inline]
pub fn dashpot_coefficient(kn: f64, tau: f64) -> f64 {
    DASHPOT_KN_TAU_FACTOR * kn * tau
}
