//! Bond-orientational order: Steinhardt Q_l (global and local, default l = 6) and the
//! fraction of crystal-like particles by the ten Wolde-Frenkel bond criterion.
//!
//! Definitions (Steinhardt, Nelson & Ronchetti, Phys. Rev. B 28, 784 (1983); ten Wolde,
//! Ruiz-Montero & Frenkel, J. Chem. Phys. 104, 9932 (1996)): particle i has the bonds
//! to its neighbours j with `|r_ij| < c (a_i + a_j)`, c the cutoff factor (default
//! [`DEFAULT_CUTOFF_FACTOR`] = 1.2: beyond the first peak of g(r) at contact and short
//! of its first minimum in dense suspensions, which for touching spheres on the
//! textbook lattices keeps the 12 FCC, 6 SC and the 8 + 6 BCC neighbours). With
//! `q_lm(i) = (1 / N_b(i)) sum_j Y_lm(r_ij)`,
//! - local `q_l(i) = sqrt(4 pi / (2l + 1) sum_m |q_lm(i)|^2)`;
//! - global `Q_l = sqrt(4 pi / (2l + 1) sum_m |Qbar_lm|^2)` with
//!   `Qbar_lm = sum_i sum_j Y_lm(r_ij) / sum_i N_b(i)` (bond average). Reference
//!   values: FCC 0.5745, BCC 0.5106 (14 neighbours), HCP 0.4848, SC 0.3536, an ideal
//!   gas ~ 1/sqrt(bonds) -> 0;
//! - bond i-j is *connected* when `d_ij = Re sum_m qhat_lm(i) qhat_lm(j)^* >`
//!   [`DEFAULT_BOND_THRESHOLD`] (0.7), `qhat = q / |q|` over the 2l + 1 components;
//!   a particle is *crystal-like* with at least [`DEFAULT_MIN_BONDS_3D`] (7) connected
//!   bonds in 3D (Auer & Frenkel, Nature 409, 1020 (2001), for hard spheres), 4 in a
//!   2D monolayer (where a hexagonal layer has 6 bonds).
//!
//! The spherical harmonics are built here from the normalised associated Legendre
//! functions by their standard three-term recursion (with the Condon-Shortley phase),
//! for m >= 0; negative m follow from `Y_l,-m = (-1)^m conj(Y_lm)`, so sums over m
//! are taken as the m = 0 term plus twice the real part of the m > 0 terms.

use std::f64::consts::PI;

use nalgebra::Complex;

use oobleck_geometry::neighbour::CellList;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;

use crate::select::ToolError;

/// Default neighbour cutoff as a multiple of the radius sum.
pub const DEFAULT_CUTOFF_FACTOR: f64 = 1.2;
/// Default threshold of d_ij for a connected (solid-like) bond.
pub const DEFAULT_BOND_THRESHOLD: f64 = 0.7;
/// Default minimum number of connected bonds of a crystal-like particle, 3D.
pub const DEFAULT_MIN_BONDS_3D: usize = 7;
/// Same for the 2D monolayer.
pub const DEFAULT_MIN_BONDS_2D: usize = 4;

/// Normalised associated Legendre functions `Pbar_l^m(x)` for m = 0..=l, scaled so
/// that `Y_lm(theta, phi) = Pbar_l^m(cos theta) e^{i m phi}` (orthonormal on the sphere).
pub fn legendre_normalised(l: usize, x: f64) -> Vec<f64> {
    let s = (1.0 - x * x).max(0.0).sqrt();
    let mut out = vec![0.0; l + 1];
    // Pbar_m^m by the diagonal recursion, then up in l at fixed m
    let mut pmm = 1.0 / (4.0 * PI).sqrt();
    for m in 0..=l {
        if m > 0 {
            pmm *= -((2 * m + 1) as f64 / (2 * m) as f64).sqrt() * s;
        }
        if m == l {
            out[m] = pmm;
            break;
        }
        let mut p_prev = pmm; // l = m
        let mut p = x * ((2 * m + 3) as f64).sqrt() * pmm; // l = m + 1
        let a = |ll: usize| (((4 * ll * ll - 1) as f64) / ((ll * ll - m * m) as f64)).sqrt();
        for ll in m + 2..=l {
            let next = a(ll) * (x * p - p_prev / a(ll - 1));
            p_prev = p;
            p = next;
        }
        out[m] = p; // degree l
    }
    out
}

/// `Y_lm(r_hat)` for m = 0..=l, with theta the angle from z and phi the azimuth in x-y.
pub fn ylm(l: usize, d: &Vec3) -> Vec<Complex<f64>> {
    let r = d.norm();
    let x = if r > 0.0 { (d.z / r).clamp(-1.0, 1.0) } else { 1.0 };
    let phi = d.y.atan2(d.x);
    legendre_normalised(l, x).into_iter().enumerate().map(|(m, p)| Complex::from_polar(p, m as f64 * phi)).collect()
}

/// `sum_{m=-l}^{l} a_m conj(b_m)` (real part) from the m >= 0 components.
fn dot_full(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let mut s = (a[0] * b[0].conj()).re;
    for m in 1..a.len() {
        s += 2.0 * (a[m] * b[m].conj()).re;
    }
    s
}

/// Parameters of the bond-order analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrderParams {
    /// Degree l (6).
    pub l: usize,
    /// Neighbour cutoff over the radius sum.
    pub cutoff_factor: f64,
    /// Threshold of d_ij for a connected bond.
    pub bond_threshold: f64,
    /// Minimum connected bonds of a crystal-like particle.
    pub min_bonds: usize,
}

impl OrderParams {
    /// The defaults for 3D or 2D.
    pub fn defaults(two_d: bool) -> Self {
        OrderParams {
            l: 6,
            cutoff_factor: DEFAULT_CUTOFF_FACTOR,
            bond_threshold: DEFAULT_BOND_THRESHOLD,
            min_bonds: if two_d { DEFAULT_MIN_BONDS_2D } else { DEFAULT_MIN_BONDS_3D },
        }
    }

    /// Check the ranges; the cutoff must stay below half the smallest periodic edge.
    pub fn check(&self, simbox: &SimBox, max_radius: f64) -> Result<(), ToolError> {
        if !(1..=12).contains(&self.l) {
            return Err(ToolError::option("--l", self.l, "an integer in [1, 12]"));
        }
        let limit = 0.5 * simbox.min_periodic_edge() / (2.0 * max_radius);
        if !(self.cutoff_factor.is_finite() && self.cutoff_factor > 1.0 && self.cutoff_factor <= limit) {
            return Err(ToolError::option(
                "--cutoff-factor",
                self.cutoff_factor,
                &format!("in (1, {limit}] (the cutoff c (a_i + a_j) must stay within half the smallest periodic box edge)"),
            ));
        }
        if !(self.bond_threshold > -1.0 && self.bond_threshold < 1.0) {
            return Err(ToolError::option("--bond-threshold", self.bond_threshold, "in (-1, 1)"));
        }
        Ok(())
    }
}

/// Result of the bond-order analysis of one configuration.
#[derive(Clone, Debug)]
pub struct BondOrder {
    /// Global Q_l.
    pub q_global: f64,
    /// Local q_l of each particle (NaN without neighbours).
    pub q_local: Vec<f64>,
    /// Neighbours of each particle.
    pub neighbours: Vec<usize>,
    /// Connected bonds of each particle.
    pub connected: Vec<usize>,
    /// Crystal-like flag of each particle.
    pub crystal: Vec<bool>,
}

impl BondOrder {
    /// Fraction of crystal-like particles.
    pub fn crystal_fraction(&self) -> f64 {
        self.crystal.iter().filter(|c| **c).count() as f64 / self.crystal.len().max(1) as f64
    }
    /// Mean local q_l over the particles that have neighbours.
    pub fn q_local_mean(&self) -> f64 {
        let v: Vec<f64> = self.q_local.iter().copied().filter(|q| q.is_finite()).collect();
        v.iter().sum::<f64>() / v.len() as f64
    }
    /// Mean number of neighbours.
    pub fn mean_neighbours(&self) -> f64 {
        self.neighbours.iter().sum::<usize>() as f64 / self.neighbours.len().max(1) as f64
    }
}

/// Bond-order analysis of one configuration (see the module documentation).
pub fn bond_order(simbox: &SimBox, pos: &[Vec3], radius: &[f64], p: &OrderParams) -> BondOrder {
    let n = pos.len();
    let l = p.l;
    let max_radius = radius.iter().copied().fold(0.0, f64::max);
    let mut cells = CellList::new(simbox, p.cutoff_factor * 2.0 * max_radius);
    cells.rebuild(simbox, pos);
    let mut sums = vec![vec![Complex::new(0.0, 0.0); l + 1]; n];
    let mut nb = vec![0usize; n];
    let mut pairs = Vec::new();
    let parity = if l & 1 == 0 { 1.0 } else { -1.0 };
    cells.for_each_pair(
        simbox,
        pos,
        |i, j| p.cutoff_factor * (radius[i] + radius[j]),
        |i, j, d, _| {
            let y = ylm(l, &d);
            for m in 0..=l {
                sums[i][m] += y[m];
                sums[j][m] += y[m] * parity; // Y_lm(-r) = (-1)^l Y_lm(r)
            }
            nb[i] += 1;
            nb[j] += 1;
            pairs.push((i, j));
        },
    );
    let norm = 4.0 * PI / (2 * l + 1) as f64;
    let mut total = vec![Complex::new(0.0, 0.0); l + 1];
    for s in &sums {
        for m in 0..=l {
            total[m] += s[m];
        }
    }
    let bonds: usize = nb.iter().sum();
    let q_global = if bonds > 0 {
        let t: Vec<Complex<f64>> = total.iter().map(|c| c / bonds as f64).collect();
        (norm * dot_full(&t, &t)).sqrt()
    } else {
        f64::NAN
    };
    let mut q_local = vec![f64::NAN; n];
    let mut unit: Vec<Vec<Complex<f64>>> = vec![vec![Complex::new(0.0, 0.0); l + 1]; n];
    for i in 0..n {
        if nb[i] == 0 {
            continue;
        }
        let q: Vec<Complex<f64>> = sums[i].iter().map(|c| c / nb[i] as f64).collect();
        let q2 = dot_full(&q, &q);
        q_local[i] = (norm * q2).sqrt();
        if q2 > 0.0 {
            unit[i] = q.iter().map(|c| c / q2.sqrt()).collect();
        }
    }
    let mut connected = vec![0usize; n];
    for (i, j) in pairs {
        if dot_full(&unit[i], &unit[j]) > p.bond_threshold {
            connected[i] += 1;
            connected[j] += 1;
        }
    }
    let crystal = connected.iter().map(|&c| c >= p.min_bonds).collect();
    BondOrder { q_global, q_local, neighbours: nb, connected, crystal }
}

/// Lattices for the tests: `cells^3` cubic cells of edge `c`, in `[0, cells c)^3`.
#[cfg(test)]
pub(crate) mod lattices {
    use oobleck_geometry::Vec3;

    fn lattice(cells: usize, c: f64, basis: &[[f64; 3]]) -> Vec<Vec3> {
        let mut out = Vec::new();
        for i in 0..cells {
            for j in 0..cells {
                for k in 0..cells {
                    for b in basis {
                        out.push(Vec3::new((i as f64 + b[0]) * c, (j as f64 + b[1]) * c, (k as f64 + b[2]) * c));
                    }
                }
            }
        }
        out
    }
    /// Face-centred cubic.
    pub fn fcc(cells: usize, c: f64) -> Vec<Vec3> {
        lattice(cells, c, &[[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]])
    }
    /// Body-centred cubic.
    pub fn bcc(cells: usize, c: f64) -> Vec<Vec3> {
        lattice(cells, c, &[[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]])
    }
    /// Simple cubic.
    pub fn sc(cells: usize, c: f64) -> Vec<Vec3> {
        lattice(cells, c, &[[0.0, 0.0, 0.0]])
    }
}

#[cfg(test)]
mod tests {
    use super::lattices::*;
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn spherical_harmonics_match_closed_forms() {
        let d = Vec3::new(0.3, -0.7, 0.5);
        let (r, x) = (d.norm(), d.z / d.norm());
        let phi = d.y.atan2(d.x);
        let s = (1.0 - x * x).sqrt();
        let y1 = ylm(1, &d);
        assert!((y1[0].re - (3.0 / (4.0 * PI)).sqrt() * x).abs() < 1e-14);
        let y11 = -(3.0 / (8.0 * PI)).sqrt() * s;
        assert!((y1[1] - Complex::from_polar(y11, phi)).norm() < 1e-14, "Condon-Shortley phase");
        let y6 = ylm(6, &d);
        let y60 = (13.0 / PI).sqrt() / 32.0 * (231.0 * x.powi(6) - 315.0 * x.powi(4) + 105.0 * x * x - 5.0);
        assert!((y6[0].re - y60).abs() < 1e-13 && y6[0].im.abs() < 1e-15);
        let y66 = (3003.0 / PI).sqrt() / 64.0 * s.powi(6);
        assert!((y6[6] - Complex::from_polar(y66, 6.0 * phi)).norm() < 1e-13);
        let y63 = -(1365.0 / PI).sqrt() / 32.0 * s.powi(3) * (11.0 * x.powi(3) - 3.0 * x);
        assert!((y6[3] - Complex::from_polar(y63, 3.0 * phi)).norm() < 1e-13);
        // addition theorem: sum_m |Y_lm|^2 = (2l + 1) / (4 pi), for several l and directions
        for l in 0..=10 {
            for dir in [d, Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 1.0, -0.2)] {
                let y = ylm(l, &dir);
                let sum = dot_full(&y, &y);
                assert!((sum - (2 * l + 1) as f64 / (4.0 * PI)).abs() < 1e-12, "l = {l}");
            }
        }
        let _ = r;
    }

    fn analyse(pos: &[Vec3], edge: f64) -> BondOrder {
        let b = SimBox::new_3d(edge, edge, edge);
        bond_order(&b, pos, &vec![1.0; pos.len()], &OrderParams::defaults(false))
    }

    /// References: Q6 of perfect lattices, Steinhardt et al. 1983 / Mickel et al.,
    /// J. Chem. Phys. 138, 044501 (2013): FCC 0.57452, BCC (8 + 6 neighbours) 0.51069,
    /// SC 0.35355. Touching spheres of radius 1 (nearest distance 2).
    #[test]
    fn lattices_have_their_textbook_q6() {
        let cells = 4;
        let c_fcc = 2.0 * 2f64.sqrt();
        let o = analyse(&fcc(cells, c_fcc), cells as f64 * c_fcc);
        assert!((o.q_global - 0.57452).abs() < 2e-4, "FCC Q6 = {}", o.q_global);
        assert!(o.neighbours.iter().all(|&n| n == 12));
        assert!(o.q_local.iter().all(|q| (q - 0.57452).abs() < 2e-4));
        assert_eq!(o.crystal_fraction(), 1.0);
        let c_bcc = 4.0 / 3f64.sqrt();
        let o = analyse(&bcc(cells, c_bcc), cells as f64 * c_bcc);
        assert!(o.neighbours.iter().all(|&n| n == 14));
        assert!((o.q_global - 0.51069).abs() < 2e-4, "BCC Q6 = {}", o.q_global);
        assert_eq!(o.crystal_fraction(), 1.0);
        let o = analyse(&sc(5, 2.0), 10.0);
        assert!((o.q_global - 0.35355).abs() < 2e-4, "SC Q6 = {}", o.q_global);
    }

    /// An ideal gas has no crystal-like particles (their d_ij are small and random) and
    /// a global Q6 of order 1/sqrt(bonds).
    #[test]
    fn ideal_gas_is_not_crystalline() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let edge = 16.0;
        let pos: Vec<Vec3> =
            (0..600).map(|_| Vec3::new(rng.random::<f64>() * edge, rng.random::<f64>() * edge, rng.random::<f64>() * edge)).collect();
        let o = analyse(&pos, edge);
        assert!(o.mean_neighbours() > 4.0, "{}", o.mean_neighbours());
        assert!(o.crystal_fraction() < 0.02, "crystal fraction {}", o.crystal_fraction());
        let bonds = o.neighbours.iter().sum::<usize>() as f64;
        assert!(o.q_global < 5.0 / bonds.sqrt(), "Q6 = {}", o.q_global);
    }

    /// Reference: six in-plane neighbours at 60 degree steps (theta = pi/2) leave only
    /// m = 0, +-6: q6^2 = 4 pi / 13 (|Y60|^2 + 2 |Y66|^2) = 4/13 (325/1024 + 6006/4096),
    /// q6 = 0.74083. A triangular monolayer (2D mode) has it for every particle, and
    /// with the 2D threshold (4 connected bonds) every particle is crystal-like.
    #[test]
    fn triangular_monolayer() {
        let (nx, ny) = (8, 6);
        let mut pos = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                pos.push(Vec3::new(2.0 * i as f64 + if j % 2 == 1 { 1.0 } else { 0.0 }, 3f64.sqrt() * j as f64, 0.0));
            }
        }
        let b = SimBox::new_2d(2.0 * nx as f64, 3f64.sqrt() * ny as f64, 2.0);
        let o = bond_order(&b, &pos, &vec![1.0; pos.len()], &OrderParams::defaults(true));
        let expect = (4.0f64 / 13.0 * (325.0 / 1024.0 + 6006.0 / 4096.0)).sqrt();
        assert!((expect - 0.74083).abs() < 1e-5);
        assert!(o.neighbours.iter().all(|&n| n == 6));
        assert!(o.q_local.iter().all(|q| (q - expect).abs() < 1e-12));
        assert!((o.q_global - expect).abs() < 1e-12);
        assert_eq!(o.crystal_fraction(), 1.0);
    }

    #[test]
    fn cutoff_range_is_checked() {
        let b = SimBox::new_3d(10.0, 10.0, 10.0);
        let mut p = OrderParams::defaults(false);
        assert!(p.check(&b, 1.0).is_ok());
        p.cutoff_factor = 3.0;
        let e = p.check(&b, 1.0).unwrap_err().to_string();
        assert!(e.contains("--cutoff-factor") && e.contains("2.5"), "{e}");
    }
}
