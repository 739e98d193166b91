//! The in-contact resistance of the C++ LF-DEM code (ryseto/LF_DEM at 00fa7cc0,
//! `ContactDashpot.cpp`; the model of Mari, Seto, Morris & Denn, J. Rheol. 58, 1693 (2014)).
//!
//! While two spheres overlap, that code switches their lubrication off and puts a dashpot
//! in its place whose resistance is the translation and rotation blocks `A`, `B`, `C` of
//! the lubrication pair at zero gap: the same dependence on the size ratio `lambda` (X^A
//! through `g1(lambda) = 2 lambda^2 / (1 + lambda)^3`, Y^A, Y^B, Y^C through their log
//! coefficients, `g4` for Y^C_12), in the same `a_1`-normalisation
//! ([`crate::lubrication::NearFieldCoefficients::with_factors`]), with
//!
//! - the singular factor `1/(xi + delta)` replaced by `4 kn tau` (`tau` the contact
//!   relaxation time; for two equal unit spheres `X^A_11 = g1(1) 4 kn tau = kn tau` in units
//!   of `6 pi eta a`), or by `1/delta` when `tau <= 0`;
//! - the log factor `log(1/(xi + delta))` replaced by `log(1/delta)` when the lubrication has
//!   tangential terms or the contacts have friction, and by 0 otherwise.
//!
//! It has no `G`, `H`, `M` blocks: no force from the imposed strain and no stresslet of
//! its own. It acts on the full relative velocity of the pair: the part of the imposed flow
//! enters the right-hand side as a force proportional to the rate, evaluated as that code
//! does ([`affine_load`]: the force from the A and B~ blocks on the affine velocities, the
//! torques `a_p n x F_p` and `a_q n x F_p` of that force at the surfaces), and its force
//! enters the stress through the contact virial.
//!
//! The springs of that code are per unit mean radius of the pair (`Contact.cpp`:
//! `kn_scaled = ro_12^2 kn` on the gap scaled by `ro_12`, `kt_scaled = ro_12 kt`), and its
//! lever arms are the radii ([`crate::contact::ContactLaw`] applies both).
//!
//! Units (rate control): resistances in `6 pi eta a` (forces per velocity), forces in
//! `6 pi eta a^2 gamma_dot`, with `a` the smallest radius.

use crate::lubrication::{NearFieldCoefficients, PairResistance, PairScalars};
use oobleck_geometry::Vec3;

/// Coefficient multiplying `kn tau` in the normal dashpot factor (`ContactDashpot.cpp`:
/// "normal_coeff = 4*kn*rtime_normal"; with `g1(1) = 1/4` two equal spheres get `kn tau`).
pub const NORMAL_FACTOR_PER_KN_TAU: f64 = 4.0;

/// The two factors of the dashpot, dimensionless.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LfdemDashpot {
    /// Replaces `1/(xi + delta)` in the X^A terms: `4 kn tau`, or `1/delta` when `tau <= 0`.
    pub normal_factor: f64,
    /// Replaces `log(1/(xi + delta))` in the Y^A, Y^B, Y^C terms: `log(1/delta)`, or 0.
    pub log_factor: f64,
}

impl LfdemDashpot {
    /// The dashpot for normal stiffness `kn` (force per a), relaxation time `tau` (time; `<= 0`:
    /// the lubrication's `1/delta`), regularisation gap `delta` (units of the mean radius),
    /// and whether it has tangential terms (tangential lubrication or friction).
    pub fn new(kn: f64, tau: f64, delta: f64, tangential: bool) -> Self {
        let normal_factor = if tau > 0.0 { NORMAL_FACTOR_PER_KN_TAU * kn * tau } else { 1.0 / delta };
        // that code drops the log terms when delta >= 1 (log(1/delta) <= 0)
        let log_factor = if tangential && delta < 1.0 { (1.0 / delta).ln() } else { 0.0 };
        LfdemDashpot { normal_factor, log_factor }
    }

    /// The same dashpot for another normal stiffness `kn` with relaxation time `tau`: the
    /// normal factor `4 kn tau` follows `kn` (the `1/delta` of `tau <= 0` does not), the log
    /// factor does not depend on it.
    pub fn with_kn(&self, kn: f64, tau: f64) -> Self {
        let normal_factor = if tau > 0.0 { NORMAL_FACTOR_PER_KN_TAU * kn * tau } else { self.normal_factor };
        LfdemDashpot { normal_factor, ..*self }
    }

    /// The dashpot's scalars for the coefficients of one view (dimensionless,
    /// a1-normalisation): X^A, Y^A, Y^B, Y^C with the factors above, the G, H, M fields zero.
    pub fn scalars(&self, c: &NearFieldCoefficients) -> PairScalars {
        let s = c.with_factors(self.normal_factor, self.log_factor);
        PairScalars {
            xa11: s.xa11,
            xa12: s.xa12,
            ya11: s.ya11,
            ya12: s.ya12,
            yb11: s.yb11,
            yb12: s.yb12,
            yc11: s.yc11,
            yc12: s.yc12,
            ..PairScalars::default()
        }
    }

    /// The dashpot of a pair of radii `a_p`, `a_q` (units of a) along `n` (from p to q), from
    /// the coefficients of both views (`cp` with ratio `a_q/a_p`, `cq` with `a_p/a_q`).
    pub fn resistance(&self, a_p: f64, a_q: f64, n: Vec3, cp: &NearFieldCoefficients, cq: &NearFieldCoefficients) -> PairResistance {
        PairResistance::new(a_p, a_q, n, self.scalars(cp), self.scalars(cq))
    }
}

/// The dashpot force on p for the total velocities of the pair, `rel_u = U_p - U_q`
/// (units of a per unit time) and the angular velocities `w_p`, `w_q`: the force rows of p
/// of the A and B~ blocks, `-(A_pp rel_u + B~_pp w_p + B~_pq w_q)` (`ContactDashpot::getForceOnP0`),
/// force units. The force on q is its opposite (that code's convention).
pub fn force_on_p(d: &PairResistance, rel_u: &Vec3, w_p: &Vec3, w_q: &Vec3) -> Vec3 {
    d.forces(rel_u, &Vec3::zeros(), w_p, w_q, &nalgebra::Matrix3::zeros()).f_p
}

/// The load of the imposed flow on a dashpot, per unit shear rate: force on p and torques on
/// p and q (the force on q is `-f_p`), force units and force times a.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AffineLoad {
    pub f_p: Vec3,
    pub t_p: Vec3,
    pub t_q: Vec3,
}

/// The dashpot's force and torques from the affine motion of the pair (per unit shear rate):
/// `u_rel = U_inf(x_p) - U_inf(x_q)` and the imposed angular velocity `w_inf` (units of a
/// and 1 per unit time at unit rate); the torques are those of the force at the surfaces,
/// `a_p n x F_p` on p and `a_q n x F_p` on q (`ContactDashpot::getRFU_Uinf`).
pub fn affine_load(d: &PairResistance, u_rel: &Vec3, w_inf: &Vec3) -> AffineLoad {
    let f_p = force_on_p(d, u_rel, w_inf, w_inf);
    let n = d.p.n;
    let t = n.cross(&f_p);
    AffineLoad { f_p, t_p: t * d.p.a1, t_q: t * d.q.a1 }
}
