//! The packing generator: species counts, box at the exact fraction, random
//! insertion, compression with overlap minimisation, final check.
//!
//! Radii are in units of the smallest radius present (that species has radius 1);
//! spheres are stored species by species (first all of species 0, then 1, ...).
//! Everything is driven by one ChaCha8 stream seeded from `spec.seed`, and all
//! arithmetic is sequential, so the same spec gives the same bits.

use crate::boxsize::box_for;
use crate::compress::compress;
use crate::counts::species_counts;
use crate::error::PackError;
use crate::spec::PackSpec;
use crate::summary::{summarise, PackReport};
use oobleck_geometry::particles::{solid_measure, Particles};
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Generate a packing: `N` spheres at exactly `phi`, every surface gap `>= -`[`crate::GAP_TOLERANCE`]
/// (in practice `>= 0`). Returns the box, the spheres and their summary.
///
/// Species counts follow [`crate::species_counts`] (minimum largest share error). The
/// box measure is the solid measure divided by `phi` with edges in the ratio
/// `spec.aspect` (see [`crate::boxsize`]): in 2D `phi` is the area fraction
/// `sum pi a^2 / (lx ly)` and `lz = 2 a_max` is the slab thickness. Errors name the
/// offending field ([`PackError`]); a target the protocol cannot reach gives
/// [`PackError::NotConverged`].
pub fn generate(spec: &PackSpec) -> Result<(SimBox, Particles, PackReport), PackError> {
    spec.validate()?;
    let counts = species_counts(spec.n, &spec.species, spec.dim);
    let smallest = spec.species.iter().zip(&counts).filter(|(_, &c)| c > 0).map(|(s, _)| s.radius).fold(f64::INFINITY, f64::min);
    let mut radius = Vec::with_capacity(spec.n);
    let mut species = Vec::with_capacity(spec.n);
    for (k, (s, &c)) in spec.species.iter().zip(&counts).enumerate() {
        radius.extend(std::iter::repeat_n(s.radius / smallest, c));
        species.extend(std::iter::repeat_n(k as u32, c));
    }
    let a_max = radius.iter().copied().fold(0.0, f64::max);
    let simbox = box_for(solid_measure(&radius, spec.dim), spec.phi, spec.aspect, spec.dim, a_max)?;
    let mut rng = ChaCha8Rng::seed_from_u64(spec.seed);
    let mut position = random_positions(&simbox, spec.n, &mut rng);
    let effort = compress(&simbox, &mut position, &radius, spec.phi, &mut rng)?;
    let particles = Particles { position, radius, species };
    let mut report = summarise(&simbox, &particles);
    report.iterations = effort.iterations;
    report.stages = effort.stages;
    report.anneal_rounds = effort.anneal_rounds;
    if report.n_overlapping_pairs > 0 {
        return Err(PackError::NotConverged { phi: spec.phi, iterations: effort.iterations, max_overlap: -report.min_gap });
    }
    Ok((simbox, particles, report))
}

/// Uniform random centres in the box (z = 0 in 2D).
fn random_positions(simbox: &SimBox, n: usize, rng: &mut ChaCha8Rng) -> Vec<Vec3> {
    (0..n)
        .map(|_| {
            let x = rng.random::<f64>() * simbox.lx;
            let y = rng.random::<f64>() * simbox.ly;
            let z = if simbox.dim == Dim::Three { rng.random::<f64>() * simbox.lz } else { 0.0 };
            Vec3::new(x, y, z)
        })
        .collect()
}
