//! The periodic simulation box with a Lees-Edwards offset.
//!
//! Simple shear with x the flow and y the gradient direction: the periodic image
//! of the box that sits one box height `ly` above is displaced in x by the
//! accumulated offset `delta_x = strain * ly` (Lees & Edwards, J. Phys. C 5, 1921,
//! 1972). The minimum-image separation therefore first removes whole box heights
//! in y, shifting x by the offset for each, and only then wraps x and z.
//!
//! In the 2D monolayer mode the sphere centres lie in the x-y plane (z = 0) and
//! nothing is periodic in z.

use crate::Vec3;
use serde::{Deserialize, Serialize};

/// Spatial dimension of the packing: full 3D, or a monolayer of spheres in the x-y plane.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Dim {
    /// Spheres fill a 3D periodic box.
    Three,
    /// Spheres with centres in the x-y plane; z is not periodic.
    Two,
}

impl Dim {
    /// The dimension in words, for messages: "3D", or "2D (a monolayer)".
    pub fn describe(self) -> &'static str {
        match self {
            Dim::Three => "3D",
            Dim::Two => "2D (a monolayer)",
        }
    }
}

/// Periodic box `[0, lx) x [0, ly) x [0, lz)` with a Lees-Edwards offset in x.
///
/// Lengths in units of the smallest radius `a`. In 2D `lz` is unused for
/// periodicity (it is kept as the slab thickness used for stress normalisation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SimBox {
    /// Box edge along x (flow), units of a.
    pub lx: f64,
    /// Box edge along y (gradient), units of a.
    pub ly: f64,
    /// Box edge along z (vorticity), units of a.
    pub lz: f64,
    /// 3D or 2D monolayer.
    pub dim: Dim,
    /// Lees-Edwards offset: x displacement of the image above in y, kept in `[0, lx)`.
    pub le_offset: f64,
}

impl SimBox {
    /// A 3D box with no Lees-Edwards offset.
    pub fn new_3d(lx: f64, ly: f64, lz: f64) -> Self {
        SimBox { lx, ly, lz, dim: Dim::Three, le_offset: 0.0 }
    }

    /// A 2D monolayer box; `lz` is the slab thickness used to turn forces into stresses.
    pub fn new_2d(lx: f64, ly: f64, lz: f64) -> Self {
        SimBox { lx, ly, lz, dim: Dim::Two, le_offset: 0.0 }
    }

    /// Box volume (3D) or area (2D), in units of a^3 or a^2.
    pub fn measure(&self) -> f64 {
        match self.dim {
            Dim::Three => self.lx * self.ly * self.lz,
            Dim::Two => self.lx * self.ly,
        }
    }

    /// Volume used to normalise stresses: `lx ly lz` in both modes (in 2D `lz` is the slab thickness).
    pub fn stress_volume(&self) -> f64 {
        self.lx * self.ly * self.lz
    }

    /// True when z is a periodic direction.
    pub fn periodic_z(&self) -> bool {
        self.dim == Dim::Three
    }

    /// Set the Lees-Edwards offset from an accumulated strain (offset = strain * ly mod lx).
    pub fn set_strain(&mut self, strain: f64) {
        self.le_offset = (strain * self.ly).rem_euclid(self.lx);
    }

    /// Minimum-image separation `r_j - r_i` under the Lees-Edwards offset.
    ///
    /// Exact for separations shorter than half of every periodic box edge.
    #[inline]
    pub fn separation(&self, ri: &Vec3, rj: &Vec3) -> Vec3 {
        let mut d = rj - ri;
        self.min_image(&mut d);
        d
    }

    /// Reduce a raw difference vector to its minimum image (see [`SimBox::separation`]).
    /// Returns the number of box heights removed in y (the image index `n_y`).
    #[inline]
    pub fn min_image(&self, d: &mut Vec3) -> i32 {
        let ny = (d.y / self.ly).round();
        d.y -= ny * self.ly;
        d.x -= ny * self.le_offset;
        d.x -= (d.x / self.lx).round() * self.lx;
        if self.periodic_z() {
            d.z -= (d.z / self.lz).round() * self.lz;
        }
        ny as i32
    }

    /// Map a position back into the primary box, applying the Lees-Edwards shift in x
    /// for each crossing of a y boundary. Returns the image removed: the counts
    /// `[n_x, n_y, n_z]` of the lattice vectors `(lx, 0, 0)`, `(le_offset, ly, 0)` and
    /// `(0, 0, lz)` with `r_before = r_after + n_x (lx, 0, 0) + n_y (le_offset, ly, 0) +
    /// n_z (0, 0, lz)` (`n_y > 0` when the particle left through the top; `n_z = 0` in 2D).
    #[inline]
    pub fn wrap(&self, r: &mut Vec3) -> [i32; 3] {
        let ny = (r.y / self.ly).floor();
        r.y -= ny * self.ly;
        r.x -= ny * self.le_offset;
        let mut nx = (r.x / self.lx).floor();
        r.x -= nx * self.lx;
        let mut nz = 0.0;
        if self.periodic_z() {
            nz = (r.z / self.lz).floor();
            r.z -= nz * self.lz;
            if r.z >= self.lz {
                r.z -= self.lz;
                nz += 1.0;
            }
        }
        // floor of a tiny negative quotient can leave the edge itself
        if r.x >= self.lx {
            r.x -= self.lx;
            nx += 1.0;
        }
        let mut ny = ny;
        if r.y >= self.ly {
            r.y -= self.ly;
            r.x -= self.le_offset;
            ny += 1.0;
            let k = (r.x / self.lx).floor();
            r.x -= k * self.lx;
            nx += k;
        }
        [nx as i32, ny as i32, nz as i32]
    }

    /// Smallest periodic edge: separations must stay below half of it for the minimum image to be unique.
    pub fn min_periodic_edge(&self) -> f64 {
        if self.periodic_z() {
            self.lx.min(self.ly).min(self.lz)
        } else {
            self.lx.min(self.ly)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lees_edwards_image_is_shifted_by_offset() {
        let mut b = SimBox::new_3d(10.0, 10.0, 10.0);
        b.le_offset = 3.0;
        // particle j just above the top boundary image of i: i at y=9.5, j at y=0.5
        let ri = Vec3::new(5.0, 9.5, 5.0);
        let rj = Vec3::new(8.2, 0.5, 5.0);
        // the image of j above is at (8.2 + 3.0, 10.5); separation = (6.2, 1.0) -> wraps to (-3.8, 1.0)
        let d = b.separation(&ri, &rj);
        assert!((d.y - 1.0).abs() < 1e-12);
        assert!((d.x - (8.2 + 3.0 - 5.0 - 10.0)).abs() < 1e-12);
        // antisymmetry
        let d2 = b.separation(&rj, &ri);
        assert!((d + d2).norm() < 1e-12);
    }

    #[test]
    fn wrap_is_consistent_with_min_image() {
        let mut b = SimBox::new_3d(7.0, 5.0, 6.0);
        b.set_strain(0.77);
        let r0 = Vec3::new(1.0, 4.9, 2.0);
        let mut r = r0 + Vec3::new(0.3, 0.4, -2.5); // leaves through the top and through z=0
        let other = Vec3::new(2.0, 2.0, 2.0);
        let d_before = b.separation(&other, &(r0 + Vec3::new(0.3, 0.4, -2.5)));
        let [_, ny, _] = b.wrap(&mut r);
        assert_eq!(ny, 1);
        assert!(r.y >= 0.0 && r.y < b.ly && r.x >= 0.0 && r.x < b.lx && r.z >= 0.0 && r.z < b.lz);
        let d_after = b.separation(&other, &r);
        assert!((d_before - d_after).norm() < 1e-12);
    }

    /// The image returned by `wrap` gives the position back through the lattice vectors of
    /// the sheared box, for positions many boxes away in every direction.
    #[test]
    fn wrap_returns_the_image_removed() {
        for strain in [0.0, 0.3, 0.77, 1.5, 13.1] {
            let mut b = SimBox::new_3d(7.0, 5.0, 6.0);
            b.set_strain(strain);
            for k in 0..200 {
                let t = k as f64;
                let r0 = Vec3::new(40.0 * (0.37 * t).sin(), 33.0 * (0.71 * t).cos(), 25.0 * (1.3 * t).sin());
                let mut r = r0;
                let [nx, ny, nz] = b.wrap(&mut r);
                assert!(r.x >= 0.0 && r.x < b.lx && r.y >= 0.0 && r.y < b.ly && r.z >= 0.0 && r.z < b.lz, "{r:?}");
                let back = r
                    + Vec3::new(nx as f64 * b.lx, 0.0, 0.0)
                    + Vec3::new(ny as f64 * b.le_offset, ny as f64 * b.ly, 0.0)
                    + Vec3::new(0.0, 0.0, nz as f64 * b.lz);
                assert!((back - r0).norm() < 1e-9, "strain {strain}: {r0:?} -> {r:?} with {:?}", [nx, ny, nz]);
            }
        }
    }
}
