//! One-body hydrodynamic resistance: an isolated sphere in the imposed flow.
//!
//! Stokes drag `6 pi eta a (U - U_inf(x))`, rotational drag `8 pi eta a^3 (Omega - Omega_inf)`
//! and the Einstein stresslet `(20/3) pi eta a^3 E_inf` (Ball & Melrose 1997; planning
//! notes section 6, eqs. 51-52). The planning notes' variants (section 4) scale them:
//! a constant `s` (eq. 8), `s = (phi_max - phi)/phi_max` (eq. 9), or Kumar's isotropic
//! fits of the one-body constants to Stokesian dynamics (Kumar 2010, thesis figs. 6.5-6.6).
//!
//! Rate units: the translational drag of a sphere of radius `a_i` is `a_i`, the
//! rotational `(4/3) a_i^3`, the Einstein stresslet `(10/9) a_i^3 E` (all relative to
//! `6 pi eta a`, `6 pi eta a^3`).

use serde::{Deserialize, Serialize};

/// One-body resistance model (planning notes section 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OneBody {
    /// Isolated-sphere Stokes drag: 6 pi eta a, 8 pi eta a^3, (20/3) pi eta a^3.
    Stokes,
    /// Stokes drag times a constant `s` (eq. 8).
    Constant,
    /// Stokes drag times `s = (phi_max - phi) / phi_max` (eq. 9).
    PhiMax,
    /// Kumar's isotropic fits for log-level lubrication (Kumar 2010, fig. 6.5).
    KumarFull,
    /// Kumar's isotropic fits for squeeze-level lubrication (Kumar 2010, fig. 6.6).
    KumarSqueeze,
}

/// The one-body resistance of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneBodyParams {
    /// Resistance model.
    pub model: OneBody,
    /// The constant factor `s` of [`OneBody::Constant`] (dimensionless).
    pub factor: f64,
    /// `phi_max` of [`OneBody::PhiMax`] (volume fraction).
    pub phi_max: f64,
    /// Include the one-body (Einstein) stresslet (20/3) pi eta a^3 E in the stress.
    pub einstein_stresslet: bool,
}

impl Default for OneBodyParams {
    fn default() -> Self {
        OneBodyParams { model: OneBody::Stokes, factor: 1.0, phi_max: 0.64, einstein_stresslet: true }
    }
}

/// Multipliers of the isolated-sphere resistances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OneBodyFactors {
    /// Multiplier of the translational drag `R_FU`.
    pub fu: f64,
    /// Multiplier of the rotational drag `R_TOmega`.
    pub tw: f64,
    /// Multiplier of the stresslet `R_SE` (0 when the Einstein stresslet is left out).
    pub se: f64,
}

/// Kumar (2010) fig. 6.5, log-level lubrication: `R_FU = 1 + 2.725 phi - 6.583 phi^2`.
const KUMAR_FULL_FU: [f64; 3] = [1.0, 2.725, -6.583];
/// Kumar (2010) fig. 6.5: `R_TOmega = 1 + 0.749 phi - 2.469 phi^2`.
const KUMAR_FULL_TW: [f64; 3] = [1.0, 0.749, -2.469];
/// Kumar (2010) fig. 6.5: `R_SE = 1 + 0.9972 phi + 4.8409 phi^2 - 13.0510 phi^3`.
const KUMAR_FULL_SE: [f64; 4] = [1.0, 0.9972, 4.8409, -13.0510];
/// Kumar (2010) fig. 6.6, squeeze-level lubrication: `R_FU = 1 + 2.16 phi`.
const KUMAR_SQUEEZE_FU: [f64; 2] = [1.0, 2.16];
/// Kumar (2010) fig. 6.6: `R_SE = 1 + 1.33 phi + 2.80 phi^2`.
const KUMAR_SQUEEZE_SE: [f64; 3] = [1.0, 1.33, 2.80];

fn poly(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, &k| acc * x + k)
}

impl OneBodyFactors {
    /// The factors of the model `h` at volume fraction `phi`.
    pub fn new(h: &OneBodyParams, phi: f64) -> Self {
        let (fu, tw, se) = match h.model {
            OneBody::Stokes => (1.0, 1.0, 1.0),
            OneBody::Constant => (h.factor, h.factor, h.factor),
            OneBody::PhiMax => {
                let s = ((h.phi_max - phi) / h.phi_max).max(0.0);
                (s, s, s)
            }
            OneBody::KumarFull => (poly(&KUMAR_FULL_FU, phi), poly(&KUMAR_FULL_TW, phi), poly(&KUMAR_FULL_SE, phi)),
            // Kumar gives no rotational fit at squeeze level: rotation is uncoupled there.
            OneBody::KumarSqueeze => (poly(&KUMAR_SQUEEZE_FU, phi), 1.0, poly(&KUMAR_SQUEEZE_SE, phi)),
        };
        OneBodyFactors { fu, tw, se: if h.einstein_stresslet { se } else { 0.0 } }
    }
}

/// Translational drag coefficient of a sphere of radius `a` (rate units: `6 pi eta a` per `6 pi eta a_min`).
#[inline]
pub fn translational_drag(a: f64) -> f64 {
    a
}

/// Rotational drag coefficient `8 pi eta a^3` in rate units `6 pi eta a_min^3`.
#[inline]
pub fn rotational_drag(a: f64) -> f64 {
    4.0 / 3.0 * a * a * a
}

/// Einstein stresslet coefficient `(20/3) pi eta a^3` in rate units `6 pi eta a_min^3`.
#[inline]
pub fn einstein_stresslet(a: f64) -> f64 {
    10.0 / 9.0 * a * a * a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kumar_fits_and_phi_max() {
        let mut h = OneBodyParams { model: OneBody::KumarFull, ..Default::default() };
        let f = OneBodyFactors::new(&h, 0.5);
        assert!((f.fu - (1.0 + 2.725 * 0.5 - 6.583 * 0.25)).abs() < 1e-12);
        assert!((f.se - (1.0 + 0.9972 * 0.5 + 4.8409 * 0.25 - 13.0510 * 0.125)).abs() < 1e-12);
        h.model = OneBody::PhiMax;
        h.phi_max = 0.64;
        let f = OneBodyFactors::new(&h, 0.32);
        assert!((f.fu - 0.5).abs() < 1e-12);
        h.einstein_stresslet = false;
        assert_eq!(OneBodyFactors::new(&h, 0.32).se, 0.0);
    }
}
