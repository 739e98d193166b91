//! What to pack: the species table, number of spheres, target fraction, box shape,
//! dimension and seed; defaults are the standard LF-DEM system (bidisperse,
//! radius ratio 1.4, equal solid volume shares; Seto, Mari, Morris & Denn,
//! PRL 111, 218301, 2013).

use crate::error::PackError;
use oobleck_geometry::Dim;
use serde::{Deserialize, Serialize};

/// Radius ratio large:small of the default bidisperse system.
pub const DEFAULT_RADIUS_RATIO: f64 = 1.4;
/// Default number of spheres.
pub const DEFAULT_N: usize = 500;
/// Default target volume fraction.
pub const DEFAULT_PHI: f64 = 0.6;
/// Tolerance on the sum of the volume shares (must be 1 within this).
pub const SHARE_SUM_TOLERANCE: f64 = 1e-9;
/// Largest number of species (bounds the species-count search, see [`crate::species_counts`]).
pub const MAX_SPECIES: usize = 8;
/// Fewest spheres in a packing.
pub const MIN_PARTICLES: usize = 2;
/// Most spheres in a packing (indices are stored as u32 internally).
pub const MAX_PARTICLES: usize = u32::MAX as usize - 1;

/// One species: a radius and the share of the total solid volume it takes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Species {
    /// Radius, any unit (the generator rescales so the smallest radius present is 1).
    pub radius: f64,
    /// Share of the solid volume (3D) or solid area (2D), in (0, 1]; shares sum to 1.
    pub volume_share: f64,
}

/// The standard bidisperse table: radii 1 and [`DEFAULT_RADIUS_RATIO`], half the solid volume each.
pub fn default_species() -> Vec<Species> {
    vec![Species { radius: 1.0, volume_share: 0.5 }, Species { radius: DEFAULT_RADIUS_RATIO, volume_share: 0.5 }]
}

/// A packing request.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackSpec {
    /// Number of spheres.
    pub n: usize,
    /// Target solid volume fraction (3D) or area fraction (2D), reached exactly.
    pub phi: f64,
    /// Species table.
    pub species: Vec<Species>,
    /// Box aspect ratios `lx : ly : lz` (x flow, y gradient, z vorticity); in 2D only `lx : ly` is used.
    pub aspect: [f64; 3],
    /// 3D, or 2D monolayer (centres in the x-y plane).
    pub dim: Dim,
    /// Seed of the ChaCha8 random stream: same seed, same bits.
    pub seed: u64,
}

impl Default for PackSpec {
    fn default() -> Self {
        PackSpec { n: DEFAULT_N, phi: DEFAULT_PHI, species: default_species(), aspect: [1.0; 3], dim: Dim::Three, seed: 0 }
    }
}

impl PackSpec {
    /// Check every field; the box-size check needs the counts and is done by the generator.
    pub fn validate(&self) -> Result<(), PackError> {
        if !(MIN_PARTICLES..=MAX_PARTICLES).contains(&self.n) {
            return Err(PackError::ParticleCount { n: self.n, min: MIN_PARTICLES, max: MAX_PARTICLES });
        }
        let max = crate::phi_limit(self.dim);
        if !(self.phi > 0.0 && self.phi <= max) {
            return Err(PackError::PhiOutOfRange { phi: self.phi, max, dim: self.dim });
        }
        validate_species(&self.species)?;
        let axes = if self.dim == Dim::Three { 3 } else { 2 };
        for (axis, &value) in self.aspect.iter().enumerate().take(axes) {
            if !(value.is_finite() && value > 0.0) {
                return Err(PackError::BadAspect { axis, value });
            }
        }
        Ok(())
    }
}

/// Check a species table: non-empty, at most [`MAX_SPECIES`], positive finite radii,
/// shares in (0, 1] summing to 1 within [`SHARE_SUM_TOLERANCE`].
pub fn validate_species(species: &[Species]) -> Result<(), PackError> {
    if species.is_empty() {
        return Err(PackError::NoSpecies);
    }
    if species.len() > MAX_SPECIES {
        return Err(PackError::TooManySpecies { count: species.len(), max: MAX_SPECIES });
    }
    for (index, s) in species.iter().enumerate() {
        if !(s.radius.is_finite() && s.radius > 0.0) {
            return Err(PackError::BadRadius { index, radius: s.radius });
        }
        if !(s.volume_share > 0.0 && s.volume_share <= 1.0) {
            return Err(PackError::BadShare { index, share: s.volume_share });
        }
    }
    let sum: f64 = species.iter().map(|s| s.volume_share).sum();
    if (sum - 1.0).abs() > SHARE_SUM_TOLERANCE {
        return Err(PackError::SharesDoNotSum { sum, tolerance: SHARE_SUM_TOLERANCE });
    }
    Ok(())
}

/// Parse a species table written `radius:share,radius:share,...`, e.g. `"1:0.5,1.4:0.5"`.
/// Whitespace around items and numbers is ignored. The result is validated with
/// [`validate_species`].
pub fn parse_species(s: &str) -> Result<Vec<Species>, PackError> {
    let mut out = Vec::new();
    for (item, text) in s.split(',').enumerate() {
        let syntax = |reason: &str| PackError::SpeciesSyntax { item, text: text.trim().to_string(), reason: reason.to_string() };
        let mut parts = text.split(':');
        let (r, v) = match (parts.next(), parts.next(), parts.next()) {
            (Some(r), Some(v), None) => (r.trim(), v.trim()),
            _ => return Err(syntax("not of the form radius:share")),
        };
        let radius: f64 = r.parse().map_err(|_| syntax("radius is not a number"))?;
        let volume_share: f64 = v.parse().map_err(|_| syntax("share is not a number"))?;
        out.push(Species { radius, volume_share });
    }
    validate_species(&out)?;
    Ok(out)
}
