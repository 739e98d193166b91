//! The parameters of pair lubrication: which near-field terms are kept, how the gap
//! singularity is regularised, and the range of the pair hydrodynamics.

use serde::{Deserialize, Serialize};

/// How much of the two-sphere near-field expansion is kept (Jeffrey & Onishi 1984; Jeffrey 1992).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Lubrication {
    /// No pair hydrodynamics: one-body drag only.
    None,
    /// The 1/xi squeeze terms of X^A, X^G, X^M only (no rotational coupling).
    Squeeze,
    /// Squeeze plus the log(1/xi) terms of X^A, X^G, X^M and of Y^A, Y^B, Y^C, Y^G, Y^H, Y^M.
    Full,
    /// The 1/xi terms of X^A, X^G, X^M and the log(1/xi) terms of the Y functions only (no
    /// log terms of the X functions): the C++ LF-DEM code's `lubrication_model = tangential`
    /// (ryseto/LF_DEM, `Lubrication::calcXYFunctions`).
    Tangential,
}

impl Lubrication {
    /// True when the level keeps log(1/xi) terms, which couple the pair to rotation.
    pub fn has_log_terms(self) -> bool {
        matches!(self, Lubrication::Full | Lubrication::Tangential)
    }
}

/// How the gap singularity is regularised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regularisation {
    /// Evaluate at `xi + delta` (and at `delta` while the spheres overlap).
    Shift,
    /// Evaluate at `max(xi, delta)`: the cutoff gap `h*` of the planning notes, eq. (2).
    Cutoff,
}

/// Pair lubrication of a simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LubricationParams {
    /// Which near-field terms are kept (`None`: no pair hydrodynamics).
    pub level: Lubrication,
    /// Gap regularisation.
    pub regularisation: Regularisation,
    /// Regularisation gap `delta`, units of the pair's mean radius.
    pub delta: f64,
    /// Lubrication acts while the gap is below this, units of the pair's mean radius.
    pub xi_max: f64,
}

impl Default for LubricationParams {
    fn default() -> Self {
        LubricationParams { level: Lubrication::Full, regularisation: Regularisation::Shift, delta: 1e-3, xi_max: 0.5 }
    }
}

impl LubricationParams {
    /// The regularised gap at which the near-field forms are evaluated, for the gap `xi`
    /// (units of the pair's mean radius, negative under overlap).
    #[inline]
    pub fn effective_gap(&self, xi: f64) -> f64 {
        match self.regularisation {
            Regularisation::Shift => xi.max(0.0) + self.delta,
            Regularisation::Cutoff => xi.max(self.delta),
        }
    }
}
