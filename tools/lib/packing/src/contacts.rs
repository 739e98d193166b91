//! Harmonic overlap energy of soft spheres on a Verlet pair list.
//!
//! `E = sum_{ij} (k/2) delta_ij^2` with overlap `delta_ij = a_i + a_j - |r_ij|`
//! when positive (O'Hern, Silbert, Liu & Nagel, PRE 68, 011306, 2003); `k = 1`,
//! energies in units of `k a^2`, forces in `k a`. The pair list holds every pair
//! closer than `a_i + a_j + skin` together with its periodic image shift, and is
//! rebuilt (with the cell list) when a sphere has moved, or grown, by more than half
//! the skin in total: a pair listed at radii `a^b` stays complete for radii
//! `a <= a^b + g` and displacements `<= u` as long as `2 (u + g) <= skin`.
//! Positions are wrapped into the box only at a rebuild, so the stored image
//! shifts stay valid in between and a separation costs three subtractions.

use oobleck_geometry::neighbour::CellList;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;

/// Below this centre distance (units of a) two spheres are "on top of each other" and
/// are pushed apart along x (the direction is then arbitrary but deterministic).
const COINCIDENT: f64 = 1e-12;

/// Overlap statistics of one force evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct OverlapStats {
    /// Total harmonic energy, units of k a^2.
    pub energy: f64,
    /// Largest overlap relative to the contact distance, `max delta_ij / (a_i + a_j)`.
    pub max_rel_overlap: f64,
    /// Largest overlap, units of a.
    pub max_overlap: f64,
}

/// Verlet pair list with image shifts.
pub(crate) struct Contacts {
    /// Verlet skin, units of a.
    skin: f64,
    cells: Option<CellList>,
    pairs: Vec<[u32; 2]>,
    /// `r_ij = r_j - r_i + shift` is the minimum image as of the last rebuild.
    shift: Vec<Vec3>,
    /// Contact distance `a_i + a_j` of each listed pair, units of a.
    reach: Vec<f64>,
    /// Positions at the last rebuild.
    reference: Vec<Vec3>,
    /// Radii at the last rebuild.
    reference_radii: Vec<f64>,
    /// Largest radius growth since the last rebuild, units of a.
    growth: f64,
}

impl Contacts {
    /// Empty list with the given skin (units of a); call [`Contacts::rebuild`] before use.
    pub fn new(skin: f64) -> Self {
        Contacts {
            skin,
            cells: None,
            pairs: Vec::new(),
            shift: Vec::new(),
            reach: Vec::new(),
            reference: Vec::new(),
            reference_radii: Vec::new(),
            growth: 0.0,
        }
    }

    /// Wrap `positions` into the box and list every pair closer than `a_i + a_j + skin`.
    pub fn rebuild(&mut self, simbox: &SimBox, positions: &mut [Vec3], radii: &[f64]) {
        for r in positions.iter_mut() {
            simbox.wrap(r);
        }
        let a_max = radii.iter().copied().fold(0.0, f64::max);
        let min_cell = 2.0 * a_max + self.skin;
        let cells = match &mut self.cells {
            Some(c) if c.min_cell() == min_cell => c,
            slot => slot.insert(CellList::new(simbox, min_cell)),
        };
        cells.rebuild(simbox, positions);
        self.pairs.clear();
        self.shift.clear();
        self.reach.clear();
        let skin = self.skin;
        let (pairs, shift, reach) = (&mut self.pairs, &mut self.shift, &mut self.reach);
        cells.for_each_pair(
            simbox,
            positions,
            |i, j| radii[i] + radii[j] + skin,
            |i, j, d, _| {
                pairs.push([i as u32, j as u32]);
                shift.push(d - (positions[j] - positions[i]));
                reach.push(radii[i] + radii[j]);
            },
        );
        self.reference.clear();
        self.reference.extend_from_slice(positions);
        self.reference_radii.clear();
        self.reference_radii.extend_from_slice(radii);
        self.growth = 0.0;
    }

    /// Change the radii without rebuilding: updates the contact distances and the growth
    /// budget (a later [`Contacts::stale`] accounts for it). Shrinking never invalidates.
    pub fn set_radii(&mut self, radii: &[f64]) {
        for (&[i, j], reach) in self.pairs.iter().zip(self.reach.iter_mut()) {
            *reach = radii[i as usize] + radii[j as usize];
        }
        self.growth = radii.iter().zip(&self.reference_radii).map(|(a, b)| a - b).fold(0.0, f64::max);
    }

    /// True when the largest displacement plus the largest radius growth since the last
    /// rebuild exceeds half the skin (or the list was never built).
    pub fn stale(&self, positions: &[Vec3]) -> bool {
        if self.reference.len() != positions.len() {
            return true;
        }
        let room = 0.5 * self.skin - self.growth;
        if room <= 0.0 {
            return true;
        }
        let limit2 = room * room;
        positions.iter().zip(&self.reference).any(|(r, r0)| (r - r0).norm_squared() > limit2)
    }

    /// Harmonic overlap forces into `forces` (overwritten) and the overlap statistics.
    pub fn forces(&self, positions: &[Vec3], forces: &mut [Vec3]) -> OverlapStats {
        forces.iter_mut().for_each(|f| *f = Vec3::zeros());
        let mut stats = OverlapStats::default();
        for ((&[i, j], shift), &s) in self.pairs.iter().zip(&self.shift).zip(&self.reach) {
            let (i, j) = (i as usize, j as usize);
            let d = positions[j] - positions[i] + shift;
            let r2 = d.norm_squared();
            if r2 >= s * s {
                continue;
            }
            let r = r2.sqrt();
            let delta = s - r;
            let n = if r > COINCIDENT { d / r } else { Vec3::x() };
            let f = n * delta;
            forces[i] -= f;
            forces[j] += f;
            stats.energy += 0.5 * delta * delta;
            stats.max_overlap = stats.max_overlap.max(delta);
            if delta > stats.max_rel_overlap * s {
                stats.max_rel_overlap = delta / s;
            }
        }
        stats
    }
}
