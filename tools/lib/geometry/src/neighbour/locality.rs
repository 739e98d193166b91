//! A numbering of the particles for memory locality: slabs across the gradient direction.
//!
//! The per-step work (assembly, the CG products, the subdomain solves) runs over pairs and
//! reads and writes the blocks and vector entries of both particles of each pair. With the
//! random numbering of a generated packing, the second particle of a pair is anywhere in
//! memory, and beyond a few thousand particles (vectors and blocks out of the 2 MB level-2
//! cache per core) every such access misses the cache. Numbered slab by slab along y, then
//! by cells in z and x within a slab, the two particles of a pair are at most one slab
//! apart: a window of a few hundred kB.
//!
//! Slabs across y suit simple shear: the flow carries particles along x, so a slab keeps
//! its particles (only the slow non-affine diffusion mixes neighbouring slabs), and the
//! numbering stays local for the whole run, not only at its start. The idea is the
//! usual space-filling renumbering of particle codes (e.g. Anderson, Lorenz & Travesset,
//! J. Comput. Phys. 227, 5342 (2008), sect. 4.3, with a Hilbert curve), ordered here to
//! survive the shear.

use crate::Vec3;

/// Thickness of a slab and edge of the cells within it, units of a (the smallest
/// diameter: a pair in lubrication range spans at most two slabs).
pub const LOCALITY_CELL: f64 = 2.0;

/// The particles in slab order: `order[k]` is the index of the particle that comes `k`-th,
/// sorted by (slab in y, cell in z, cell in x) of width [`LOCALITY_CELL`], ties by index
/// (so the order is a deterministic function of the positions).
pub fn slab_order(positions: &[Vec3]) -> Vec<u32> {
    let cell = |v: f64| (v / LOCALITY_CELL).floor() as i64;
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.sort_by_key(|&i| {
        let r = &positions[i as usize];
        (cell(r.y), cell(r.z), cell(r.x))
    });
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Reference: the definition. The order is a permutation; along it the slab index never
    /// decreases, within a slab the z cell never decreases, within a z cell the x cell
    /// never decreases, and equal cells keep increasing indices.
    #[test]
    fn slab_order_sorts_by_slab_then_cell() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let positions: Vec<Vec3> =
            (0..2000).map(|_| Vec3::new(rng.random::<f64>() * 30.0, rng.random::<f64>() * 30.0, rng.random::<f64>() * 30.0)).collect();
        let order = slab_order(&positions);
        let mut seen = vec![false; positions.len()];
        for &i in &order {
            assert!(!seen[i as usize]);
            seen[i as usize] = true;
        }
        let key = |i: u32| {
            let r = positions[i as usize];
            ((r.y / LOCALITY_CELL).floor() as i64, (r.z / LOCALITY_CELL).floor() as i64, (r.x / LOCALITY_CELL).floor() as i64, i)
        };
        for w in order.windows(2) {
            assert!(key(w[0]) < key(w[1]), "{:?} before {:?}", key(w[0]), key(w[1]));
        }
        // the random numbering was not already sorted
        assert!(order.iter().enumerate().any(|(k, &i)| k as u32 != i));
    }
}
