//! Layering along the gradient direction: the number-density profile n(y) and the
//! layering peak of its structure factor.
//!
//! Profile: sphere centres (wrapped into the primary box) are binned in y over
//! `[0, ly)`; `n(y) = count / (frames lx lz dy)` (3D, units of 1/a^3) or
//! `count / (frames lx dy)` (2D monolayer, 1/a^2), also given relative to the mean
//! density `N / V`.
//!
//! Layering peak: the one-dimensional structure factor of the centres along y,
//! `S_y(k) = |sum_i exp(i k y_i)|^2 / N` at the wavenumbers allowed by the period,
//! `k_m = 2 pi m / ly` (m = 1, 2, ...), averaged over frames. Uncorrelated positions
//! give `S_y = 1`; N particles in perfect layers of spacing `ly / m` give `S_y(k_m) = N`.
//! The layering peak is the largest `S_y(k_m)` over layer spacings `ly / m` from the
//! smallest sphere diameter up to `ly` (shear-induced layers in monodisperse
//! suspensions are about one diameter apart; cf. Kulkarni & Morris, J. Rheol. 53, 417
//! (2009)); it is reported with its spacing `ly / m`.

use std::f64::consts::PI;

use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};

/// Accumulated density profile and structure factors along y.
#[derive(Clone, Debug)]
pub struct LayerProfile {
    /// Number of y bins.
    pub bins: usize,
    /// Box height ly of the first frame, units of a.
    pub ly: f64,
    /// Counts per bin (sum over frames).
    pub counts: Vec<u64>,
    /// Cross-section of the bins: lx lz (3D) or lx (2D), summed over frames.
    pub cross_section: f64,
    /// Frames accumulated.
    pub frames: usize,
    /// Particles per frame.
    pub n: usize,
    /// Sum over frames of S_y(k_m), m = 1..=m_max.
    pub s_k: Vec<f64>,
    /// Mean density N / V summed over frames.
    pub mean_density_sum: f64,
}

impl LayerProfile {
    /// Empty profile of `bins` bins for a box of height `ly`; structure factors up to
    /// the smallest layer spacing `min_spacing` (units of a).
    pub fn new(bins: usize, ly: f64, min_spacing: f64) -> Self {
        let m_max = ((ly / min_spacing).floor() as usize).max(1);
        LayerProfile { bins, ly, counts: vec![0; bins], cross_section: 0.0, frames: 0, n: 0, s_k: vec![0.0; m_max], mean_density_sum: 0.0 }
    }

    /// Structure factor of one frame at `k_m = 2 pi m / ly`, m = 1..=m_max.
    pub fn structure_factor(ly: f64, pos: &[Vec3], m_max: usize) -> Vec<f64> {
        (1..=m_max)
            .map(|m| {
                let k = 2.0 * PI * m as f64 / ly;
                let (c, s) = pos.iter().fold((0.0, 0.0), |(c, s), r| (c + (k * r.y).cos(), s + (k * r.y).sin()));
                (c * c + s * s) / pos.len().max(1) as f64
            })
            .collect()
    }

    /// Add one frame.
    pub fn add_frame(&mut self, simbox: &SimBox, pos: &[Vec3]) {
        let dy = simbox.ly / self.bins as f64;
        let wrapped: Vec<Vec3> = pos
            .iter()
            .map(|r| {
                let mut w = *r;
                simbox.wrap(&mut w);
                w
            })
            .collect();
        for r in &wrapped {
            let k = ((r.y / dy) as usize).min(self.bins - 1);
            self.counts[k] += 1;
        }
        self.cross_section += match simbox.dim {
            Dim::Three => simbox.lx * simbox.lz,
            Dim::Two => simbox.lx,
        };
        let s_frame = Self::structure_factor(simbox.ly, &wrapped, self.s_k.len());
        for (acc, s) in self.s_k.iter_mut().zip(s_frame) {
            *acc += s;
        }
        self.mean_density_sum += pos.len() as f64 / simbox.measure();
        self.n = pos.len();
        self.frames += 1;
    }

    /// Density of each bin (1/a^3 or 1/a^2), averaged over frames.
    pub fn density(&self) -> Vec<f64> {
        let dy = self.ly / self.bins as f64;
        self.counts.iter().map(|&c| c as f64 / (self.cross_section * dy)).collect()
    }

    /// Mean density over frames.
    pub fn mean_density(&self) -> f64 {
        self.mean_density_sum / self.frames.max(1) as f64
    }

    /// Frame-averaged S_y(k_m), m = 1..
    pub fn s_mean(&self) -> Vec<f64> {
        self.s_k.iter().map(|s| s / self.frames.max(1) as f64).collect()
    }

    /// The layering peak: (largest frame-averaged S_y, its layer spacing ly / m, units of a).
    pub fn peak(&self) -> (f64, f64) {
        let s = self.s_mean();
        let (m, v) = s.iter().enumerate().fold((0, f64::NEG_INFINITY), |best, (k, v)| if *v > best.1 { (k, *v) } else { best });
        (v, self.ly / (m + 1) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Reference: particles in planes y = const spaced by d have S_y(2 pi / d) = N
    /// exactly; uniform positions have <S_y> = 1 with an exponential distribution per
    /// frame, so the frame average of 50 frames lies within 1 +- 4 / sqrt(50).
    #[test]
    fn layers_give_a_peak_at_their_spacing_and_a_gas_gives_none() {
        let b = SimBox::new_3d(10.0, 12.0, 10.0);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut layered = LayerProfile::new(24, b.ly, 2.0);
        let pos: Vec<Vec3> =
            (0..300).map(|i| Vec3::new(rng.random::<f64>() * 10.0, 1.0 + 2.0 * (i % 6) as f64, rng.random::<f64>() * 10.0)).collect();
        layered.add_frame(&b, &pos);
        let (peak, spacing) = layered.peak();
        assert!((peak - 300.0).abs() < 1e-6, "S = {peak}");
        assert!((spacing - 2.0).abs() < 1e-12);
        // the profile: six occupied bins of 50 particles, density 50 / (lx lz dy)
        let d = layered.density();
        let full = 50.0 / (100.0 * 0.5);
        assert_eq!(d.iter().filter(|x| (**x - full).abs() < 1e-12).count(), 6);
        assert!((d.iter().sum::<f64>() * 0.5 / 12.0 - layered.mean_density()).abs() < 1e-12, "profile integrates to the mean density");

        let mut gas = LayerProfile::new(24, b.ly, 2.0);
        for _ in 0..50 {
            let pos: Vec<Vec3> =
                (0..300).map(|_| Vec3::new(rng.random::<f64>() * 10.0, rng.random::<f64>() * 12.0, rng.random::<f64>() * 10.0)).collect();
            gas.add_frame(&b, &pos);
        }
        for (m, s) in gas.s_mean().iter().enumerate() {
            assert!((s - 1.0).abs() < 4.0 / 50f64.sqrt(), "m = {}: S = {s}", m + 1);
        }
    }
}
