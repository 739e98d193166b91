//! Errors of the packing generator: every variant names the offending input and
//! the allowed range, so a command-line tool can print it as is.

use oobleck_geometry::Dim;
use thiserror::Error;

/// Why a packing could not be generated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PackError {
    /// `n` below the minimum or above the index range.
    #[error("n = {n}: the number of spheres must be in [{min}, {max}]")]
    ParticleCount { n: usize, min: usize, max: usize },
    /// Target volume (3D) or area (2D) fraction outside `(0, max]`.
    #[error("phi = {phi}: the {} fraction must be in (0, {max}] in {} (the densest the generator reaches reliably)", if *.dim == Dim::Three { "volume" } else { "area" }, .dim.describe())]
    PhiOutOfRange { phi: f64, max: f64, dim: Dim },
    /// Empty species table.
    #[error("species: the table is empty; give at least one radius:share pair")]
    NoSpecies,
    /// More species than the count search handles.
    #[error("species: {count} species given, at most {max} are supported")]
    TooManySpecies { count: usize, max: usize },
    /// A species radius that is not positive and finite.
    #[error("species[{index}].radius = {radius}: must be positive and finite")]
    BadRadius { index: usize, radius: f64 },
    /// A species volume share outside `(0, 1]`.
    #[error("species[{index}].volume_share = {share}: must be in (0, 1]")]
    BadShare { index: usize, share: f64 },
    /// Volume shares that do not add up to one.
    #[error("species: volume shares sum to {sum}, must be 1 within {tolerance}")]
    SharesDoNotSum { sum: f64, tolerance: f64 },
    /// An aspect ratio that is not positive and finite.
    #[error("aspect[{axis}] = {value}: must be positive and finite")]
    BadAspect { axis: usize, value: f64 },
    /// A periodic box edge too short for a unique minimum image of touching spheres.
    #[error("box edge {axis} = {edge:.4} a is below {min:.4} a (twice the pair-list reach 2 a_max + skin, needed for a unique minimum image); use more spheres or a less elongated aspect")]
    BoxTooSmall { axis: usize, edge: f64, min: f64 },
    /// A malformed item of a species string such as `"1:0.5,1.4:0.5"`.
    #[error("species string, item {item} ('{text}'): {reason}; expected radius:share, e.g. 1:0.5,1.4:0.5")]
    SpeciesSyntax { item: usize, text: String, reason: String },
    /// The overlap minimisation stopped before every gap was non-negative;
    /// `max_overlap` is in units of a, measured on the radii the minimisation used
    /// (inflated by [`crate::FINAL_INFLATION`] in the final stage).
    #[error("overlap minimisation failed at phi = {phi} after {iterations} iterations (largest overlap {max_overlap:.3e} a): the target is probably above the jamming fraction of this protocol for these species")]
    NotConverged { phi: f64, iterations: usize, max_overlap: f64 },
}
