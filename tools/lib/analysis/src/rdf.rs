//! Radial distribution function g(r) under Lees-Edwards minimum images, total and per
//! species pair; against the centre distance r or against the gap scaled by the
//! pair's mean radius; the angular g(r, theta) in the flow-gradient (x-y) plane; and
//! the distribution of contact angles.
//!
//! Definition (Allen & Tildesley, *Computer Simulation of Liquids*, 2nd ed. 2017,
//! sect. 8.2; Hansen & McDonald, *Theory of Simple Liquids*, ch. 2): for species
//! alpha, beta, `g_ab(bin) = n_ab(bin) / n_ab^ideal(bin)`, the number of pairs found
//! in the bin over the number expected for the same number of pairs placed uniformly
//! in the periodic box: `n^ideal = P_ab V_shell / V` with `P_ab = N_a N_b` (a != b) or
//! `N_a (N_a - 1) / 2`, `V_shell` the shell volume `4/3 pi (r2^3 - r1^3)` (3D) or annulus
//! area `pi (r2^2 - r1^2)` (2D monolayer), `V` the box volume (area). For pairs closer
//! than half the smallest periodic edge the minimum image is unique and this
//! expectation is exact for uniform points, so an ideal gas has g = 1 in every bin up
//! to Poisson noise; the error given is `sqrt(n) / n^ideal`. Counts and ideal counts
//! are summed over frames before dividing; the total g uses the sums over all pairs.
//!
//! Gap variable: `h = (r - a_i - a_j) / ((a_i + a_j) / 2)`, the `gap` of
//! `interactions.parquet`; a bin `[h1, h2)` is the shell `r = s (1 + h / 2)`, `s = a_i + a_j`.
//!
//! Angular map: `theta = atan2(dy, dx)` of the pair separation folded into `[0, pi)`
//! (a pair is counted once, and `theta` and `theta + pi` are the same pair), measured
//! from the flow direction x towards the gradient y; in 3D it is the azimuth of the
//! projection on the x-y plane. Isotropic pairs have a uniform azimuth, so the ideal
//! count of a cell is that of its r shell divided by the number of theta bins.
//!
//! Contact angles: the same `theta` for pairs with `r < a_i + a_j` (negative gap).

use std::f64::consts::PI;

use oobleck_geometry::neighbour::CellList;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};

use crate::select::ToolError;

/// The variable g is binned against.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RdfVariable {
    /// Centre distance, units of a.
    Distance,
    /// Gap over the mean radius of the pair (dimensionless).
    ScaledGap,
}

impl RdfVariable {
    /// Column stem (`r` or `gap`).
    pub fn name(self) -> &'static str {
        match self {
            RdfVariable::Distance => "r",
            RdfVariable::ScaledGap => "gap",
        }
    }
    /// Unit of the variable.
    pub fn unit(self) -> &'static str {
        match self {
            RdfVariable::Distance => "a",
            RdfVariable::ScaledGap => "mean radius of the pair",
        }
    }
}

/// Histogram parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RdfParams {
    /// Binning variable.
    pub variable: RdfVariable,
    /// Lower end of the range (r: >= 0; gap: >= -2).
    pub min: f64,
    /// Upper end of the range.
    pub max: f64,
    /// Number of bins of the 1D g.
    pub bins: usize,
    /// Number of r bins of the angular map (over [0, r_max of the distance range]).
    pub angular_r_bins: usize,
    /// Number of theta bins over [0, pi) (angular map and contact angles).
    pub theta_bins: usize,
}

impl RdfParams {
    /// Check ranges against a box and radii: `max` must keep the largest centre
    /// distance below half the smallest periodic edge.
    pub fn check(&self, simbox: &SimBox, max_radius: f64) -> Result<(), ToolError> {
        if self.bins == 0 {
            return Err(ToolError::option("--bins", self.bins, "an integer >= 1"));
        }
        if self.theta_bins == 0 {
            return Err(ToolError::option("--theta-bins", self.theta_bins, "an integer >= 1"));
        }
        if self.angular_r_bins == 0 {
            return Err(ToolError::option("--angular-r-bins", self.angular_r_bins, "an integer >= 1"));
        }
        let lower = match self.variable {
            RdfVariable::Distance => 0.0,
            RdfVariable::ScaledGap => -2.0,
        };
        if !(self.min.is_finite() && self.min >= lower) {
            return Err(ToolError::option("--min", self.min, &format!("finite and >= {lower}")));
        }
        let half = 0.5 * simbox.min_periodic_edge();
        let limit = match self.variable {
            RdfVariable::Distance => half,
            RdfVariable::ScaledGap => 2.0 * (half / (2.0 * max_radius) - 1.0),
        };
        if !(self.max.is_finite() && self.max > self.min && self.max <= limit) {
            return Err(ToolError::option(
                "--max",
                self.max,
                &format!(
                    "in ({}, {limit}] (the largest centre distance must stay within half the smallest periodic box edge, {half} a)",
                    self.min
                ),
            ));
        }
        Ok(())
    }

    /// Largest centre distance counted, for a pair of radius sum `s`.
    fn r_of(&self, x: f64, s: f64) -> f64 {
        match self.variable {
            RdfVariable::Distance => x,
            RdfVariable::ScaledGap => s * (1.0 + 0.5 * x),
        }
    }
}

/// Accumulated histograms (sum over frames).
#[derive(Clone, Debug)]
pub struct RdfAccumulator {
    /// The parameters.
    pub params: RdfParams,
    /// Number of species (species indices below it).
    pub species: usize,
    /// Frames accumulated.
    pub frames: usize,
    /// Pair counts, `[pair][bin]`, pairs in the order of [`RdfAccumulator::pair_index`].
    pub counts: Vec<Vec<u64>>,
    /// Ideal-gas counts, `[pair][bin]`.
    pub ideal: Vec<Vec<f64>>,
    /// Angular map counts `[r_bin][theta_bin]` (all pairs).
    pub angular: Vec<Vec<u64>>,
    /// Ideal counts of the angular map per r bin (per theta bin: divide by theta_bins).
    pub angular_ideal: Vec<f64>,
    /// Contact-angle counts per theta bin.
    pub contact_angles: Vec<u64>,
}

impl RdfAccumulator {
    /// Empty histograms for `species` species.
    pub fn new(params: RdfParams, species: usize) -> Self {
        let pairs = species * (species + 1) / 2;
        RdfAccumulator {
            params,
            species,
            frames: 0,
            counts: vec![vec![0; params.bins]; pairs],
            ideal: vec![vec![0.0; params.bins]; pairs],
            angular: vec![vec![0; params.theta_bins]; params.angular_r_bins],
            angular_ideal: vec![0.0; params.angular_r_bins],
            contact_angles: vec![0; params.theta_bins],
        }
    }

    /// Index of the unordered species pair (a, b).
    pub fn pair_index(&self, a: usize, b: usize) -> usize {
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        lo * self.species - lo * (lo + 1) / 2 + hi
    }

    /// The species pairs in index order.
    pub fn pairs(&self) -> Vec<(usize, usize)> {
        (0..self.species).flat_map(|a| (a..self.species).map(move |b| (a, b))).collect()
    }

    /// Bin width of the 1D histogram.
    pub fn width(&self) -> f64 {
        (self.params.max - self.params.min) / self.params.bins as f64
    }

    /// Largest centre distance of the angular map: that of the 1D range in r, or the
    /// largest pair's in gap mode.
    fn angular_rmax(&self, max_sum: f64) -> f64 {
        self.params.r_of(self.params.max, max_sum)
    }

    /// Add one configuration. `radius_of_species[s]` is the radius of species s (all
    /// spheres of a species share it; the tool checks this).
    pub fn add_frame(&mut self, simbox: &SimBox, pos: &[Vec3], radius: &[f64], species: &[u32]) {
        let p = self.params;
        let max_radius = radius.iter().copied().fold(0.0, f64::max);
        let max_sum = 2.0 * max_radius;
        let rmax_all = self.angular_rmax(max_sum);
        let mut cells = CellList::new(simbox, rmax_all);
        cells.rebuild(simbox, pos);
        let width = self.width();
        let ar_width = rmax_all / p.angular_r_bins as f64;
        let th_width = PI / p.theta_bins as f64;
        let theta_bin = |d: &Vec3| {
            let t = d.y.atan2(d.x).rem_euclid(PI);
            ((t / th_width) as usize).min(p.theta_bins - 1)
        };
        let rmax_cut = |i: usize, j: usize| p.r_of(p.max, radius[i] + radius[j]);
        let mut counts = std::mem::take(&mut self.counts);
        let mut angular = std::mem::take(&mut self.angular);
        let mut contacts = std::mem::take(&mut self.contact_angles);
        let species_count = self.species;
        let pair_of = |a: usize, b: usize| {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            lo * species_count - lo * (lo + 1) / 2 + hi
        };
        cells.for_each_pair(simbox, pos, rmax_cut, |i, j, d, r| {
            let s = radius[i] + radius[j];
            let x = match p.variable {
                RdfVariable::Distance => r,
                RdfVariable::ScaledGap => (r - s) / (0.5 * s),
            };
            if x >= p.min && x < p.max {
                let k = (((x - p.min) / width) as usize).min(p.bins - 1);
                counts[pair_of(species[i] as usize, species[j] as usize)][k] += 1;
            }
            if r < rmax_all {
                let kr = ((r / ar_width) as usize).min(p.angular_r_bins - 1);
                angular[kr][theta_bin(&d)] += 1;
            }
            if r < s {
                contacts[theta_bin(&d)] += 1;
            }
        });
        self.counts = counts;
        self.angular = angular;
        self.contact_angles = contacts;

        // ideal-gas expectations
        let volume = simbox.measure();
        let shell = |r1: f64, r2: f64| match simbox.dim {
            Dim::Three => 4.0 / 3.0 * PI * (r2.powi(3) - r1.powi(3)),
            Dim::Two => PI * (r2 * r2 - r1 * r1),
        };
        let mut n_of = vec![0u64; self.species];
        let mut radius_of = vec![0.0; self.species];
        for (s, a) in species.iter().zip(radius) {
            n_of[*s as usize] += 1;
            radius_of[*s as usize] = *a;
        }
        let mut total_pairs = 0.0;
        for (a, b) in self.pairs() {
            let pairs = if a == b { (n_of[a] * n_of[a].saturating_sub(1)) as f64 / 2.0 } else { (n_of[a] * n_of[b]) as f64 };
            total_pairs += pairs;
            let s = radius_of[a] + radius_of[b];
            let ip = self.pair_index(a, b);
            for k in 0..p.bins {
                let x1 = p.min + k as f64 * width;
                let r1 = p.r_of(x1, s).max(0.0);
                let r2 = p.r_of(x1 + width, s).max(0.0);
                self.ideal[ip][k] += pairs * shell(r1, r2) / volume;
            }
        }
        for k in 0..p.angular_r_bins {
            let (r1, r2) = (k as f64 * ar_width, (k + 1) as f64 * ar_width);
            self.angular_ideal[k] += total_pairs * shell(r1, r2) / volume;
        }
        self.frames += 1;
    }

    /// Bin edges of the angular map in r.
    pub fn angular_r_edges(&self, max_radius: f64) -> Vec<f64> {
        let rmax = self.angular_rmax(2.0 * max_radius);
        (0..=self.params.angular_r_bins).map(|k| rmax * k as f64 / self.params.angular_r_bins as f64).collect()
    }

    /// Total counts per bin (sum over species pairs).
    pub fn total_counts(&self) -> Vec<u64> {
        (0..self.params.bins).map(|k| self.counts.iter().map(|c| c[k]).sum()).collect()
    }

    /// Total ideal counts per bin.
    pub fn total_ideal(&self) -> Vec<f64> {
        (0..self.params.bins).map(|k| self.ideal.iter().map(|c| c[k]).sum()).collect()
    }
}

/// `g = n / n_ideal` and its Poisson error `sqrt(n) / n_ideal` (NaN where `n_ideal = 0`).
pub fn g_and_error(count: u64, ideal: f64) -> (f64, f64) {
    if ideal > 0.0 {
        (count as f64 / ideal, (count as f64).sqrt() / ideal)
    } else {
        (f64::NAN, f64::NAN)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn params(variable: RdfVariable, min: f64, max: f64, bins: usize) -> RdfParams {
        RdfParams { variable, min, max, bins, angular_r_bins: 8, theta_bins: 6 }
    }

    /// Reference: uniform random points in a periodic box (an ideal gas) have g = 1
    /// exactly in expectation for r below half the box (the minimum image of a uniform
    /// separation is uniform in the box cell). Every bin must lie within 4 sigma of 1,
    /// and the mean squared z-score must be that of unit normal deviates (1 +- 0.5 for
    /// 30 bins: the chi-square of 30 degrees of freedom has relative sd sqrt(2/30) = 0.26).
    #[test]
    fn ideal_gas_has_g_equal_one_within_its_error() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut b = SimBox::new_3d(10.0, 9.0, 11.0);
        b.le_offset = 3.7;
        let n = 600;
        let radius = vec![1.0; n];
        let species: Vec<u32> = (0..n).map(|i| (i % 2) as u32).collect();
        let mut acc = RdfAccumulator::new(params(RdfVariable::Distance, 0.0, 4.5, 30), 2);
        for _ in 0..10 {
            let pos: Vec<Vec3> =
                (0..n).map(|_| Vec3::new(rng.random::<f64>() * b.lx, rng.random::<f64>() * b.ly, rng.random::<f64>() * b.lz)).collect();
            acc.add_frame(&b, &pos, &radius, &species);
        }
        let (c, id) = (acc.total_counts(), acc.total_ideal());
        let mut z2 = 0.0;
        for k in 3..30 {
            let (g, e) = g_and_error(c[k], id[k]);
            let z = (g - 1.0) / e;
            assert!(z.abs() < 4.0, "bin {k}: g = {g} +- {e}");
            z2 += z * z;
        }
        let mean_z2 = z2 / 27.0;
        assert!((0.5..1.6).contains(&mean_z2), "mean z^2 = {mean_z2}");
        // species pairs add up to the total, and the cross pair has N_a N_b pairs
        let pair_sum: u64 = acc.counts.iter().flatten().sum();
        assert_eq!(pair_sum, c.iter().sum::<u64>());
        let ideal_01: f64 = acc.ideal[acc.pair_index(0, 1)].iter().sum();
        let expect = 10.0 * 300.0 * 300.0 * 4.0 / 3.0 * PI * 4.5f64.powi(3) / b.measure();
        assert!((ideal_01 - expect).abs() < 1e-9 * expect);
        // the angular map of an ideal gas is flat too (chi-square per cell ~ 1)
        let mut z2 = 0.0;
        let mut cells = 0;
        for kr in 2..8 {
            for kt in 0..6 {
                let (g, e) = g_and_error(acc.angular[kr][kt], acc.angular_ideal[kr] / 6.0);
                z2 += ((g - 1.0) / e).powi(2);
                cells += 1;
            }
        }
        assert!((0.4..1.7).contains(&(z2 / cells as f64)), "angular mean z^2 = {}", z2 / cells as f64);
    }

    /// Reference: an FCC lattice of cubic cell c has its neighbour shells at
    /// c / sqrt(2), c, c sqrt(3/2), c sqrt(2) with 12, 6, 24, 12 neighbours.
    #[test]
    fn fcc_shells_at_the_known_distances() {
        let c = 2.0 * 2f64.sqrt(); // touching spheres of radius 1
        let cells = 4;
        let pos = crate::steinhardt::lattices::fcc(cells, c);
        let n = pos.len();
        let l = cells as f64 * c;
        let b = SimBox::new_3d(l, l, l);
        let mut acc = RdfAccumulator::new(params(RdfVariable::Distance, 0.0, 0.5 * l, 397), 1);
        acc.add_frame(&b, &pos, &vec![1.0; n], &vec![0; n]);
        let w = acc.width();
        let counts = acc.total_counts();
        let occupied: Vec<(f64, u64)> =
            counts.iter().enumerate().filter(|(_, c)| **c > 0).map(|(k, c)| ((k as f64 + 0.5) * w, *c)).collect();
        let expected = [(c / 2f64.sqrt(), 12u64), (c, 6), (c * 1.5f64.sqrt(), 24), (c * 2f64.sqrt(), 12)];
        for (k, (r, z)) in expected.iter().enumerate() {
            assert!((occupied[k].0 - r).abs() <= w, "shell {k} at {} expected {r}", occupied[k].0);
            assert_eq!(occupied[k].1, z * n as u64 / 2, "shell {k} count");
        }
        // nothing below the nearest-neighbour distance
        assert!(counts.iter().take(((c / 2f64.sqrt() - w) / w) as usize).all(|c| *c == 0));
    }

    #[test]
    fn gap_variable_finds_contacts_at_negative_gap_per_pair() {
        // two species (radius 1 and 1.4) in 2D: one touching-with-overlap pair of each kind
        let b = SimBox::new_2d(20.0, 20.0, 2.0);
        let pos = vec![
            Vec3::new(2.0, 2.0, 0.0),
            Vec3::new(3.85, 2.0, 0.0), // 0-0 pair, r = 1.85, gap = -0.15
            Vec3::new(10.0, 10.0, 0.0),
            Vec3::new(10.0, 12.28, 0.0), // 1-1 pair, s = 2.8, r = 2.28? gap = (2.28-2.8)/1.4
            Vec3::new(15.0, 5.0, 0.0),
            Vec3::new(15.0 + 2.45 * 0.5f64.sqrt(), 5.0 + 2.45 * 0.5f64.sqrt(), 0.0), // 0-1 pair at 45 deg, r = 2.45 > s
        ];
        let radius = vec![1.0, 1.0, 1.4, 1.4, 1.0, 1.4];
        let species = vec![0, 0, 1, 1, 0, 1];
        let mut acc = RdfAccumulator::new(params(RdfVariable::ScaledGap, -0.5, 0.5, 10), 2);
        acc.add_frame(&b, &pos, &radius, &species);
        let bin = |h: f64| ((h + 0.5) / 0.1) as usize;
        assert_eq!(acc.counts[acc.pair_index(0, 0)][bin(-0.15)], 1);
        assert_eq!(acc.counts[acc.pair_index(1, 1)][bin((2.28 - 2.8) / 1.4)], 1);
        assert_eq!(acc.counts[acc.pair_index(0, 1)].iter().sum::<u64>(), 1);
        // contact angles: the 0-0 pair at 0, the 1-1 pair at 90 degrees; the 0-1 pair
        // has a positive gap and is not a contact
        assert_eq!(acc.contact_angles.iter().sum::<u64>(), 2);
        assert_eq!(acc.contact_angles[0], 1);
        assert_eq!(acc.contact_angles[3], 1);
    }

    #[test]
    fn ranges_are_checked_against_the_box() {
        let b = SimBox::new_3d(10.0, 10.0, 10.0);
        assert!(params(RdfVariable::Distance, 0.0, 5.0, 10).check(&b, 1.0).is_ok());
        let e = params(RdfVariable::Distance, 0.0, 5.5, 10).check(&b, 1.0).unwrap_err().to_string();
        assert!(e.contains("--max") && e.contains("5.5"), "{e}");
        assert!(params(RdfVariable::Distance, 0.0, 4.0, 0).check(&b, 1.0).is_err());
        assert!(params(RdfVariable::ScaledGap, -0.2, 3.0, 10).check(&b, 1.0).is_ok());
        assert!(params(RdfVariable::ScaledGap, -3.0, 1.0, 10).check(&b, 1.0).is_err());
    }
}
