//! Near-field (lubrication) asymptotic forms of the two-sphere resistance scalar functions.
//!
//! # What is modelled
//!
//! Two rigid spheres of radii `a1` and `a2 = lambda * a1` in Stokes flow (viscosity `eta`),
//! centre-to-centre distance `r`, unit vector `d` pointing from sphere 1 to sphere 2. The
//! resistance tensors coupling force/torque/stresslet on sphere `alpha` to the motion of sphere
//! `beta` are built from scalar functions `X^A_{ab}, Y^A_{ab}, Y^B_{ab}, ...` of the scaled gap
//!
//! ```text
//! xi = s' - 2,   s' = 2 r / (a1 + a2)      (gap scaled by the mean radius (a1 + a2)/2).
//! ```
//!
//! As `xi -> 0` every function has the form
//! `g_sing / xi + g_log ln(1/xi) + O(1) + O(xi ln(1/xi))`. This module provides only the
//! **singular (1/xi) and logarithmic (ln 1/xi) terms**, i.e. the lubrication part that a
//! lubrication-flow DEM keeps; O(1) constants and `xi ln xi` terms are deliberately omitted.
//!
//! Sources of the coefficients `g_k(lambda)`:
//! - `X^A, Y^A, Y^B, Y^C`: D. J. Jeffrey & Y. Onishi, J. Fluid Mech. **139**, 261 (1984),
//!   sections 3 (X^A), 4 (Y^A), 5 (Y^B) and 7 (Y^C);
//! - `X^G, Y^G, Y^H, X^M, Y^M`: D. J. Jeffrey, Phys. Fluids A **4**, 16 (1992), eqs. (19b), (27b),
//!   (35b), (48b), (64b);
//! - both as corrected, rationalised and rescaled to the normalisation below by A. K. Townsend,
//!   Phys. Fluids **35**, 127126 (2023) (arXiv:1802.08226), whose public reference implementation
//!   (repository Pecnut/stokesian-dynamics, `find_resistance_scalars/functions_nearfield.py`,
//!   functions `G1xa`, `G2xa`, `G2ya`, `G2yb`, `G2yc`, `G4yc`, `G1xg`, `G2xg`, `G2yg`, `G2yh`,
//!   `G5yh`, `G1xm`, `G2xm`, `G4xm`, `G5xm`, `G2ym`, `G5ym`) was used to transcribe them; the
//!   equation numbers quoted below are the ones that script gives for each coefficient.
//!
//! # Normalisation (the one of the reference table, for BOTH 11 and 12 functions)
//!
//! All scalars are dimensionless and normalised by powers of `a1` only:
//! `A` by `6 pi eta a1`, `B` and `G` by `4 pi eta a1^2`, `C` and `H` by `8 pi eta a1^3`,
//! `M` by `(20/3) pi eta a1^3`. For example the force on sphere 1 due to the translation
//! `U2` of sphere 2 is `6 pi eta a1 [xa12 d d + ya12 (I - d d)] . U2`.
//! Jeffrey & Onishi instead scale the `12` functions by the mean radius, e.g. `A_12` by
//! `3 pi eta (a1 + a2)`; converting, `f12(this module) = ((1 + lambda)/2)^n f12(Jeffrey-Onishi)`
//! with `n = 1` for A, 2 for B and G, 3 for C, H and M (the 11 functions agree).
//!
//! Sign convention (Jeffrey & Onishi): forces, torques and stresslets are those *exerted by the
//! spheres on the fluid*, so the hydrodynamic force on sphere 1 is minus `F` and `X^A_11 > 0`.
//!
//! Tensor conventions (Jeffrey & Onishi 1984; Jeffrey 1992), with `d` from 1 to 2:
//! `A = X^A d d + Y^A (I - d d)`, `B_ij = Y^B eps_ijk d_k` (torque from translation),
//! `C = X^C d d + Y^C (I - d d)`,
//! `G_ijk = X^G (d_i d_j - delta_ij/3) d_k + Y^G (d_i delta_jk + d_j delta_ik - 2 d_i d_j d_k)`
//! (stresslet from translation), `H_ijk = Y^H (d_i eps_jkl d_l + d_j eps_ikl d_l)` (stresslet
//! from rotation), and `M` (stresslet from strain) with scalars `X^M, Y^M, Z^M`.
//!
//! # Which terms are singular
//!
//! `X^A`, `X^G` and `X^M` start with a `1/xi` squeeze term (plus a log term); all the `Y`
//! functions kept here (`Y^A, Y^B, Y^C, Y^G, Y^H, Y^M`) start with `ln(1/xi)`. `X^C` and `Z^M`
//! have no singular or logarithmic term at all (their first gap dependence is `xi ln xi`), so they
//! are not part of [`PairScalars`].
//!
//! # Relations between the 11, 12, 21 and 22 functions
//!
//! (Verified against the reference table in `tests/resistance_scalars.rs`; see also
//! `docs/lubrication.md`.)
//!
//! 1. **Exchange of labels** (exact, all gaps). Exchanging the spheres maps `lambda -> 1/lambda`
//!    and `d -> -d`. In the a1-normalisation of this module, for a scalar of type with radius power
//!    `n` (A: 1; B, G: 2; C, H, M: 3) and parity `p = -1` for B and G (odd in `d`), `p = +1`
//!    otherwise:
//!    ```text
//!    f22(lambda) = p * lambda^n * f11(1/lambda),     f21(lambda) = p * lambda^n * f12(1/lambda).
//!    ```
//!    The `lambda^n` converts the `a2`-normalisation of the exchanged pair back to `a1` units.
//! 2. **Reciprocity** (exact, all gaps) for the symmetric blocks A, C, M: `f21 = f12`, i.e.
//!    `f12(lambda) = lambda^n f12(1/lambda)`. For B, G, H the reciprocity relates them to the
//!    transposed couplings `B~, G~, H~` (force from rotation, force/torque from strain), not to
//!    themselves.
//! 3. **At singular + log order** (what [`NearFieldCoefficients::evaluate`] returns, not exact):
//!    `xa12 = -xa11`, `ya12 = -ya11`, `yb12 = -yb11`, `xg12 = -xg11`, `yg12 = -yg11`
//!    (these depend only on the relative velocity `U1 - U2`); `xm12 = lambda * xm11` for the
//!    `1/xi` part only; `yc12 = (lambda/4) * yc11`. `yh12`, `ym12` and the log part of `xm12` have
//!    their own coefficients. Consequently also `xa22 = xa11`, `ya22 = ya11` (equal and opposite
//!    lubrication forces). No singular load for a rigid rotation of the pair about the contact
//!    point: `yc11 + yc12 = -(1+lambda)/2 yb11`, `yh11 + yh12 = (1+lambda)/2 yg11`,
//!    `3 (1+lambda) ya11 + 2 (yb11 + yb21) = 0`; nor when both spheres move with the fluid
//!    velocity at the contact point in a strain: `xm11 + xm12 = (2/5)(1+lambda) xg11`,
//!    `ym11 + ym12 = (3/5)(1+lambda) yg11`, `2 (xg11 + xg21) = 3 (1+lambda) xa11`,
//!    `4 (yg11 + yg21) = 3 (1+lambda) ya11` (with the `M` contraction
//!    `M:E = (3/2) X^M (dd - I/3)(d.E.d) + Y^M (...)`).

use super::params::Lubrication;

/// Exponent `n` of `a1` in the normalisation of the `A` scalars (force / velocity ~ `eta a`).
/// Used in the exchange relations of the module doc.
pub const RADIUS_POWER_A: i32 = 1;
/// Exponent `n` of `a1` in the normalisation of the `B` and `G` scalars (torque / velocity,
/// stresslet / velocity ~ `eta a^2`). Used in the exchange relations of the module doc.
pub const RADIUS_POWER_BG: i32 = 2;
/// Exponent `n` of `a1` in the normalisation of the `C`, `H` and `M` scalars (torque / angular
/// velocity, stresslet / angular velocity, stresslet / strain rate ~ `eta a^3`).
pub const RADIUS_POWER_CHM: i32 = 3;

/// Near-field resistance scalars of a pair, "11" (self) and "12" (cross) functions, in the
/// normalisation of the reference file (A by 6 pi eta a1, B,G by 4 pi eta a1^2, C,H by 8 pi eta
/// a1^3, M by 20/3 pi eta a1^3).
///
/// All fields are dimensionless. `f11` is the coupling of sphere 1 to its own motion, `f12` the
/// coupling of sphere 1 (force, torque or stresslet on 1) to the motion of sphere 2, with `d`
/// pointing from 1 to 2. The 21 and 22 functions follow from the 11/12 ones at `1/lambda` by the
/// exchange relations of the module documentation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairScalars {
    /// `X^A_11`: normal force on 1 from normal translation of 1, units of `6 pi eta a1`.
    pub xa11: f64,
    /// `X^A_12`: normal force on 1 from normal translation of 2, units of `6 pi eta a1`.
    pub xa12: f64,
    /// `Y^A_11`: tangential force on 1 from tangential translation of 1, units of `6 pi eta a1`.
    pub ya11: f64,
    /// `Y^A_12`: tangential force on 1 from tangential translation of 2, units of `6 pi eta a1`.
    pub ya12: f64,
    /// `Y^B_11`: torque on 1 from translation of 1, units of `4 pi eta a1^2`.
    pub yb11: f64,
    /// `Y^B_12`: torque on 1 from translation of 2, units of `4 pi eta a1^2`.
    pub yb12: f64,
    /// `Y^C_11`: tangential torque on 1 from rotation of 1, units of `8 pi eta a1^3`.
    pub yc11: f64,
    /// `Y^C_12`: tangential torque on 1 from rotation of 2, units of `8 pi eta a1^3`.
    pub yc12: f64,
    /// `X^G_11`: stresslet on 1 from normal translation of 1, units of `4 pi eta a1^2`.
    pub xg11: f64,
    /// `X^G_12`: stresslet on 1 from normal translation of 2, units of `4 pi eta a1^2`.
    pub xg12: f64,
    /// `Y^G_11`: stresslet on 1 from tangential translation of 1, units of `4 pi eta a1^2`.
    pub yg11: f64,
    /// `Y^G_12`: stresslet on 1 from tangential translation of 2, units of `4 pi eta a1^2`.
    pub yg12: f64,
    /// `Y^H_11`: stresslet on 1 from rotation of 1, units of `8 pi eta a1^3`.
    pub yh11: f64,
    /// `Y^H_12`: stresslet on 1 from rotation of 2, units of `8 pi eta a1^3`.
    pub yh12: f64,
    /// `X^M_11`: stresslet on 1 from the `X` (axisymmetric) strain mode at 1, units of
    /// `(20/3) pi eta a1^3`.
    pub xm11: f64,
    /// `X^M_12`: stresslet on 1 from the `X` strain mode at 2, units of `(20/3) pi eta a1^3`.
    pub xm12: f64,
    /// `Y^M_11`: stresslet on 1 from the `Y` strain mode at 1, units of `(20/3) pi eta a1^3`.
    pub ym11: f64,
    /// `Y^M_12`: stresslet on 1 from the `Y` strain mode at 2, units of `(20/3) pi eta a1^3`.
    pub ym12: f64,
}

impl PairScalars {
    /// `self * s + other * t` field by field (dimensionless, same normalisation as the inputs).
    fn combine(&self, s: f64, other: &PairScalars, t: f64) -> PairScalars {
        PairScalars {
            xa11: self.xa11 * s + other.xa11 * t,
            xa12: self.xa12 * s + other.xa12 * t,
            ya11: self.ya11 * s + other.ya11 * t,
            ya12: self.ya12 * s + other.ya12 * t,
            yb11: self.yb11 * s + other.yb11 * t,
            yb12: self.yb12 * s + other.yb12 * t,
            yc11: self.yc11 * s + other.yc11 * t,
            yc12: self.yc12 * s + other.yc12 * t,
            xg11: self.xg11 * s + other.xg11 * t,
            xg12: self.xg12 * s + other.xg12 * t,
            yg11: self.yg11 * s + other.yg11 * t,
            yg12: self.yg12 * s + other.yg12 * t,
            yh11: self.yh11 * s + other.yh11 * t,
            yh12: self.yh12 * s + other.yh12 * t,
            xm11: self.xm11 * s + other.xm11 * t,
            xm12: self.xm12 * s + other.xm12 * t,
            ym11: self.ym11 * s + other.ym11 * t,
            ym12: self.ym12 * s + other.ym12 * t,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Coefficient functions g_k(lambda), in the a1-normalisation of this module. Names follow
// Jeffrey & Onishi (1984) / Jeffrey (1992): g1 multiplies 1/xi, g2 multiplies ln(1/xi) in the 11
// function; for the 12 functions of C, H and M the papers use separate coefficients (g4: 1/xi or
// log leading term, g5: log term), given here already multiplied by (1 + lambda)^3 / 8 to convert
// from the mean-radius normalisation.
// ---------------------------------------------------------------------------------------------

/// `X^A` 1/xi coefficient `g1 = 2 lambda^2 / (1+lambda)^3` (J&O 1984 sec. 3; Townsend 2023 eq. 10).
fn g1_xa(l: f64) -> f64 {
    2.0 * l * l / (1.0 + l).powi(3)
}

/// `X^A` log coefficient `g2 = lambda (1 + 7 lambda + lambda^2) / (5 (1+lambda)^3)`
/// (J&O 1984 sec. 3; Townsend 2023 eq. 11).
fn g2_xa(l: f64) -> f64 {
    l * (1.0 + 7.0 * l + l * l) / (5.0 * (1.0 + l).powi(3))
}

/// `Y^A` log coefficient `g2 = 4 lambda (2 + lambda + 2 lambda^2) / (15 (1+lambda)^3)`
/// (J&O 1984 eq. 4.16).
fn g2_ya(l: f64) -> f64 {
    4.0 * l * (2.0 + l + 2.0 * l * l) / (15.0 * (1.0 + l).powi(3))
}

/// `Y^B_11` log coefficient `g2 = -lambda (4 + lambda) / (5 (1+lambda)^2)` (J&O 1984 sec. 5,
/// eq. 5.6). Negative: `B_ij U_j = Y^B (U x d)_i` is the torque exerted on the fluid, so the
/// hydrodynamic torque on sphere 1 is along `U1 x d` (drag on the gap side opposing `U1`).
fn g2_yb(l: f64) -> f64 {
    -l * (4.0 + l) / (5.0 * (1.0 + l).powi(2))
}

/// `Y^C_11` log coefficient `g2 = 2 lambda / (5 (1+lambda))` (J&O 1984 sec. 7, eq. 7.10).
fn g2_yc(l: f64) -> f64 {
    2.0 * l / (5.0 * (1.0 + l))
}

/// `Y^C_12` log coefficient in a1-normalisation, `g4 (1+lambda)^3/8 = lambda^2 / (10 (1+lambda))`
/// (J&O 1984 eq. 7.10; rescaled as in Townsend 2023).
fn g4_yc(l: f64) -> f64 {
    l * l / (10.0 * (1.0 + l))
}

/// `X^G` 1/xi coefficient `g1 = 3 lambda^2 / (1+lambda)^3` (Jeffrey 1992 eq. 19b).
fn g1_xg(l: f64) -> f64 {
    3.0 * l * l / (1.0 + l).powi(3)
}

/// `X^G` log coefficient `g2 = 3 (lambda + 12 lambda^2 - 4 lambda^3) / (10 (1+lambda)^3)`
/// (Jeffrey 1992 eq. 19b); changes sign at `lambda = (3 + sqrt 10)/2 ~ 3.08`.
fn g2_xg(l: f64) -> f64 {
    3.0 * (l + 12.0 * l * l - 4.0 * l.powi(3)) / (10.0 * (1.0 + l).powi(3))
}

/// `Y^G` log coefficient `g2 = (4 lambda - lambda^2 + 7 lambda^3) / (10 (1+lambda)^3)`
/// (Jeffrey 1992 eq. 27b).
fn g2_yg(l: f64) -> f64 {
    (4.0 * l - l * l + 7.0 * l.powi(3)) / (10.0 * (1.0 + l).powi(3))
}

/// `Y^H_11` log coefficient `g2 = (2 lambda - lambda^2) / (10 (1+lambda)^2)` (Jeffrey 1992
/// eq. 35b); changes sign at `lambda = 2`.
fn g2_yh(l: f64) -> f64 {
    (2.0 * l - l * l) / (10.0 * (1.0 + l).powi(2))
}

/// `Y^H_12` log coefficient in a1-normalisation, `g5 (1+lambda)^3/8 =
/// (lambda^2 + 7 lambda^3) / (20 (1+lambda)^2)` (Jeffrey 1992 eq. 35b; rescaled as in Townsend).
fn g5_yh(l: f64) -> f64 {
    (l * l + 7.0 * l.powi(3)) / (20.0 * (1.0 + l).powi(2))
}

/// `X^M_11` 1/xi coefficient `g1 = 6 lambda^2 / (5 (1+lambda)^3)` (Jeffrey 1992 eq. 48b).
fn g1_xm(l: f64) -> f64 {
    6.0 * l * l / (5.0 * (1.0 + l).powi(3))
}

/// `X^M_11` log coefficient `g2 = 3 (lambda + 17 lambda^2 - 9 lambda^3) / (25 (1+lambda)^3)`
/// (Jeffrey 1992 eq. 48b).
fn g2_xm(l: f64) -> f64 {
    3.0 * (l + 17.0 * l * l - 9.0 * l.powi(3)) / (25.0 * (1.0 + l).powi(3))
}

/// `X^M_12` 1/xi coefficient in a1-normalisation, `g4 (1+lambda)^3/8 =
/// 6 lambda^3 / (5 (1+lambda)^3)` (Jeffrey 1992 eq. 48b; rescaled as in Townsend).
fn g4_xm(l: f64) -> f64 {
    6.0 * l.powi(3) / (5.0 * (1.0 + l).powi(3))
}

/// `X^M_12` log coefficient in a1-normalisation, `g5 (1+lambda)^3/8 =
/// 3 (-4 lambda^2 + 17 lambda^3 - 4 lambda^4) / (25 (1+lambda)^3)` (Jeffrey 1992 eq. 48b;
/// rescaled as in Townsend); negative outside `1/4 < lambda < 4`.
fn g5_xm(l: f64) -> f64 {
    3.0 * (-4.0 * l * l + 17.0 * l.powi(3) - 4.0 * l.powi(4)) / (25.0 * (1.0 + l).powi(3))
}

/// `Y^M_11` log coefficient `g2 = 6 (lambda - lambda^2 + 4 lambda^3) / (25 (1+lambda)^3)`
/// (Jeffrey 1992 eq. 64b).
fn g2_ym(l: f64) -> f64 {
    6.0 * (l - l * l + 4.0 * l.powi(3)) / (25.0 * (1.0 + l).powi(3))
}

/// `Y^M_12` log coefficient in a1-normalisation, `g5 (1+lambda)^3/8 =
/// 3 (7 lambda^2 - 10 lambda^3 + 7 lambda^4) / (50 (1+lambda)^3)` (Jeffrey 1992 eq. 64b;
/// rescaled as in Townsend).
fn g5_ym(l: f64) -> f64 {
    3.0 * (7.0 * l * l - 10.0 * l.powi(3) + 7.0 * l.powi(4)) / (50.0 * (1.0 + l).powi(3))
}

/// Coefficients depend only on lambda: precompute them once per species pair.
///
/// Holds the coefficient of `1/xi` (`singular`) and of `ln(1/xi)` (`log`) of every field of
/// [`PairScalars`], in the a1-normalisation of this module (dimensionless).
#[derive(Clone, Copy, Debug)]
pub struct NearFieldCoefficients {
    /// Size ratio `a2 / a1` (dimensionless).
    lambda: f64,
    /// Coefficients of `1/xi` (non-zero only for the X^A, X^G, X^M fields).
    singular: PairScalars,
    /// Coefficients of `ln(1/xi)`.
    log: PairScalars,
    /// Coefficients of `ln(1/xi)` of the `Y` fields only (the X fields zero).
    log_y: PairScalars,
}

impl NearFieldCoefficients {
    /// Precompute the near-field coefficients for the size ratio `lambda = a2 / a1`
    /// (dimensionless; any finite `lambda > 0`).
    ///
    /// # Panics
    /// If `lambda` is not finite and strictly positive.
    pub fn new(lambda: f64) -> Self {
        assert!(
            lambda.is_finite() && lambda > 0.0,
            "NearFieldCoefficients::new: size ratio lambda = a2/a1 must be finite and > 0, got {lambda}"
        );
        let l = lambda;
        let singular = PairScalars {
            xa11: g1_xa(l),
            xa12: -g1_xa(l),
            xg11: g1_xg(l),
            xg12: -g1_xg(l),
            xm11: g1_xm(l),
            xm12: g4_xm(l),
            ..PairScalars::default()
        };
        let log = PairScalars {
            xa11: g2_xa(l),
            xa12: -g2_xa(l),
            ya11: g2_ya(l),
            ya12: -g2_ya(l),
            yb11: g2_yb(l),
            yb12: -g2_yb(l),
            yc11: g2_yc(l),
            yc12: g4_yc(l),
            xg11: g2_xg(l),
            xg12: -g2_xg(l),
            yg11: g2_yg(l),
            yg12: -g2_yg(l),
            yh11: g2_yh(l),
            yh12: g5_yh(l),
            xm11: g2_xm(l),
            xm12: g5_xm(l),
            ym11: g2_ym(l),
            ym12: g5_ym(l),
        };
        let log_y = PairScalars { xa11: 0.0, xa12: 0.0, xg11: 0.0, xg12: 0.0, xm11: 0.0, xm12: 0.0, ..log };
        NearFieldCoefficients { lambda, singular, log, log_y }
    }

    /// The size ratio `lambda = a2 / a1` these coefficients were built for (dimensionless).
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Coefficients of `1/xi` of every scalar (dimensionless, a1-normalisation); zero for all
    /// `Y` fields.
    pub fn singular_coefficients(&self) -> PairScalars {
        self.singular
    }

    /// Coefficients of `ln(1/xi)` of every scalar (dimensionless, a1-normalisation).
    pub fn log_coefficients(&self) -> PairScalars {
        self.log
    }

    /// Evaluate at an (already regularised) gap xi_eff > 0: terms in 1/xi_eff and ln(1/xi_eff)
    /// only (no O(1) constants, no xi ln xi terms).
    /// None: all fields zero. Squeeze: only the 1/xi terms of X^A, X^G, X^M (all other fields zero). Full: additionally
    /// X^A's log term and the log terms of Y^A, Y^B, Y^C, Y^G, Y^H, Y^M (and X^G, X^M log terms,
    /// which they have).
    ///
    /// `xi_eff` is the dimensionless gap scaled by the mean radius, `xi = 2 h / (a1 + a2)` with
    /// `h = r - a1 - a2` (or a regularised substitute). The caller must pass `xi_eff > 0`; for
    /// `xi_eff > 1` the log terms change sign, which is the caller's business (cut-off choice).
    /// Returns dimensionless scalars in the normalisation of [`PairScalars`].
    pub fn evaluate(&self, xi_eff: f64, level: Lubrication) -> PairScalars {
        debug_assert!(xi_eff > 0.0, "NearFieldCoefficients::evaluate: xi_eff must be > 0, got {xi_eff}");
        let inv = 1.0 / xi_eff;
        match level {
            Lubrication::None => PairScalars::default(),
            Lubrication::Squeeze => self.singular.combine(inv, &PairScalars::default(), 0.0),
            Lubrication::Full => self.singular.combine(inv, &self.log, inv.ln()),
            Lubrication::Tangential => self.with_factors(inv, inv.ln()),
        }
    }

    /// The scalars with the singular factor `1/xi` and the log factor `ln(1/xi)` replaced by
    /// given numbers, `singular_factor` and `log_factor` (the `Y` log terms only, as at level
    /// [`Lubrication::Tangential`]); dimensionless, in the normalisation of
    /// [`PairScalars`]. The in-contact dashpot of the C++ LF-DEM code is this form with
    /// `4 kn tau` and `log(1/delta)` ([`crate::contact::lfdem`]).
    pub fn with_factors(&self, singular_factor: f64, log_factor: f64) -> PairScalars {
        self.singular.combine(singular_factor, &self.log_y, log_factor)
    }
}
