//! Quality summary of any packing (generated or imported): species counts and
//! solid shares, fraction, smallest surface gap `h_ij = |r_ij| - a_i - a_j` and
//! the number of near-contacts, found with the cell list in O(N).

use oobleck_geometry::neighbour::CellList;
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Gap below which a pair counts as a near-contact, units of a.
pub const CLOSE_GAP: f64 = 0.01;
/// Overlap tolerated as round-off, units of a: the generator guarantees every gap
/// `>= -GAP_TOLERANCE` (in practice `>= 0`; the minimisation runs on slightly inflated radii).
pub const GAP_TOLERANCE: f64 = 1e-12;
/// Gaps are searched up to this value (units of a); a packing with no pair closer
/// reports `min_gap = +infinity`.
pub const GAP_SEARCH_RANGE: f64 = 1.0;

/// Summary of a packing.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PackReport {
    /// Spheres of each species (index = species label).
    pub counts: Vec<usize>,
    /// Solid volume (3D) or area (2D) share of each species.
    pub achieved_shares: Vec<f64>,
    /// Solid volume (area in 2D) fraction.
    pub phi: f64,
    /// Smallest surface gap over all pairs, units of a (`+inf` if none below [`GAP_SEARCH_RANGE`]).
    pub min_gap: f64,
    /// The pair with the smallest gap, if any pair is within [`GAP_SEARCH_RANGE`].
    pub min_gap_pair: Option<(usize, usize)>,
    /// Pairs with gap below [`CLOSE_GAP`] (overlaps included).
    pub n_close_pairs: usize,
    /// Pairs with gap below `-GAP_TOLERANCE`.
    pub n_overlapping_pairs: usize,
    /// The round-off tolerance on gaps used for `n_overlapping_pairs`, units of a.
    pub gap_tolerance: f64,
    /// Steps spent by the generator (FIRE plus annealing MD); 0 for a summarised packing.
    pub iterations: usize,
    /// Compression stages used by the generator; 0 for a summarised packing.
    pub stages: usize,
    /// Annealing rounds the generator needed (0 when the first quench succeeded).
    pub anneal_rounds: usize,
}

/// Summarise a packing (counts, shares, fraction, gaps). O(N) with the cell list.
pub fn summarise(simbox: &SimBox, particles: &Particles) -> PackReport {
    let n_species = particles.species.iter().map(|&s| s as usize + 1).max().unwrap_or(0);
    let mut counts = vec![0usize; n_species];
    let mut parts = vec![0.0f64; n_species];
    for (&s, &a) in particles.species.iter().zip(&particles.radius) {
        counts[s as usize] += 1;
        parts[s as usize] += oobleck_geometry::particles::solid_measure(&[a], simbox.dim);
    }
    let total: f64 = parts.iter().sum();
    let achieved_shares = parts.iter().map(|p| if total > 0.0 { p / total } else { 0.0 }).collect();
    let mut report = PackReport {
        counts,
        achieved_shares,
        phi: particles.packing_fraction(simbox),
        min_gap: f64::INFINITY,
        min_gap_pair: None,
        n_close_pairs: 0,
        n_overlapping_pairs: 0,
        gap_tolerance: GAP_TOLERANCE,
        iterations: 0,
        stages: 0,
        anneal_rounds: 0,
    };
    if particles.len() < 2 {
        return report;
    }
    let a = &particles.radius;
    let a_max = a.iter().copied().fold(0.0, f64::max);
    let mut cells = CellList::new(simbox, 2.0 * a_max + GAP_SEARCH_RANGE);
    cells.rebuild(simbox, &particles.position);
    cells.for_each_pair(
        simbox,
        &particles.position,
        |i, j| a[i] + a[j] + GAP_SEARCH_RANGE,
        |i, j, _, r| {
            let gap = r - a[i] - a[j];
            if gap < report.min_gap {
                report.min_gap = gap;
                report.min_gap_pair = Some((i, j));
            }
            if gap < CLOSE_GAP {
                report.n_close_pairs += 1;
            }
            if gap < -GAP_TOLERANCE {
                report.n_overlapping_pairs += 1;
            }
        },
    );
    report
}

impl fmt::Display for PackReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n: usize = self.counts.iter().sum();
        writeln!(f, "spheres            {n}")?;
        for (k, (c, s)) in self.counts.iter().zip(&self.achieved_shares).enumerate() {
            writeln!(f, "  species {k}        {c} spheres, solid share {s:.6}")?;
        }
        writeln!(f, "fraction phi       {:.15}", self.phi)?;
        writeln!(f, "min gap            {:.3e} a (tolerance {:.0e} a)", self.min_gap, self.gap_tolerance)?;
        writeln!(f, "close pairs        {} (gap < {} a)", self.n_close_pairs, CLOSE_GAP)?;
        writeln!(f, "overlapping pairs  {}", self.n_overlapping_pairs)?;
        write!(f, "minimisation       {} steps in {} stages, {} annealing rounds", self.iterations, self.stages, self.anneal_rounds)
    }
}
