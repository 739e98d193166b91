//! Cell list against the O(N^2) brute force: random configurations, random and
//! extreme Lees-Edwards offsets, mixed radii with per-pair cutoffs, boxes one to
//! three cells wide and larger, 3D and 2D. The pair sets must be identical and
//! no pair may be reported twice.

use oobleck_geometry::neighbour::{brute_force_pairs, CellList};
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;

/// Lubrication range factor of the dynamics: cutoff = (a_i + a_j) * (1 + LUB_RANGE) + skin.
const LUB_RANGE: f64 = 0.25;
/// Verlet skin used in the tests, units of a.
const SKIN: f64 = 0.3;
/// Radius of the large species.
const LARGE: f64 = 1.4;

fn cutoff_for(radii: &[f64]) -> impl Fn(usize, usize) -> f64 + '_ {
    move |i, j| (radii[i] + radii[j]) * (1.0 + LUB_RANGE) + SKIN
}

fn min_cell() -> f64 {
    2.0 * LARGE * (1.0 + LUB_RANGE) + SKIN
}

fn random_config(simbox: &SimBox, n: usize, seed: u64) -> (Vec<Vec3>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let three_d = simbox.periodic_z();
    let pos = (0..n)
        .map(|_| {
            let z = if three_d { rng.random::<f64>() * simbox.lz } else { 0.0 };
            Vec3::new(rng.random::<f64>() * simbox.lx, rng.random::<f64>() * simbox.ly, z)
        })
        .collect();
    let radii = (0..n).map(|_| if rng.random::<bool>() { 1.0 } else { LARGE }).collect();
    (pos, radii)
}

/// Cell-list pairs, checked for order i < j, no duplicates and consistent separations.
fn cell_pairs(simbox: &SimBox, pos: &[Vec3], radii: &[f64], cells: &mut CellList) -> Vec<(usize, usize)> {
    cells.rebuild(simbox, pos);
    let cut = cutoff_for(radii);
    let mut out = Vec::new();
    cells.for_each_pair(simbox, pos, &cut, |i, j, d, r| {
        assert!(i < j, "pair ({i},{j}) not ordered");
        let expect = simbox.separation(&pos[i], &pos[j]);
        assert_eq!(d, expect, "separation of ({i},{j})");
        assert_eq!(r, d.norm());
        assert!(r < cut(i, j));
        out.push((i, j));
    });
    let set: HashSet<_> = out.iter().copied().collect();
    assert_eq!(set.len(), out.len(), "duplicate pairs reported");
    out.sort_unstable();
    out
}

fn check(simbox: &SimBox, n: usize, seed: u64) -> usize {
    let (pos, radii) = random_config(simbox, n, seed);
    let mut cells = CellList::new(simbox, min_cell());
    let got = cell_pairs(simbox, &pos, &radii, &mut cells);
    let want = brute_force_pairs(simbox, &pos, cutoff_for(&radii));
    assert_eq!(got, want, "box {simbox:?} seed {seed}: cell list and brute force differ");
    got.len()
}

/// Offsets to try for a box of width lx and cell width h: zero, tiny, near lx,
/// cell-aligned, half the box, and arbitrary values.
fn offsets(lx: f64, h: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut v =
        vec![0.0, 1e-13, lx * (1.0 - 1e-15), lx - 1e-9, lx - 0.5 * h, h, (2.0 * h).min(lx * (1.0 - 1e-15)), 0.5 * lx, lx * 0.5 + 1e-12];
    for _ in 0..4 {
        v.push(rng.random::<f64>() * lx);
    }
    v.into_iter().map(|o: f64| o.rem_euclid(lx)).collect()
}

#[test]
fn small_boxes_3d_every_width_combination() {
    let mc = min_cell();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut total = 0;
    // widths giving 1, 2, 3 and 5 cells per direction (a width below mc is one cell too)
    let widths = [0.7 * mc, 1.5 * mc, 2.2 * mc, 3.4 * mc, 5.6 * mc];
    for (a, &lx) in widths.iter().enumerate() {
        for &ly in &widths {
            for &lz in widths.iter().skip(a % 2) {
                let mut b = SimBox::new_3d(lx, ly, lz);
                let h = CellList::new(&b, mc).grid().h[0];
                for off in offsets(lx, h, &mut rng) {
                    b.le_offset = off;
                    // dense enough that tiny boxes hold several spheres
                    let n = ((lx * ly * lz) / 6.0).ceil() as usize + 3;
                    total += check(&b, n.min(300), rng.random());
                }
            }
        }
    }
    assert!(total > 10_000, "too few pairs tested: {total}");
}

#[test]
fn small_boxes_2d_every_width_combination() {
    let mc = min_cell();
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let widths = [0.6 * mc, 1.3 * mc, 2.5 * mc, 3.1 * mc, 7.3 * mc];
    let mut total = 0;
    for &lx in &widths {
        for &ly in &widths {
            let mut b = SimBox::new_2d(lx, ly, 2.0 * LARGE);
            let h = CellList::new(&b, mc).grid().h[0];
            for off in offsets(lx, h, &mut rng) {
                b.le_offset = off;
                let n = ((lx * ly) / 2.5).ceil() as usize + 3;
                total += check(&b, n.min(400), rng.random());
            }
        }
    }
    assert!(total > 5_000, "too few pairs tested: {total}");
}

#[test]
fn larger_boxes_3d_and_2d_with_strain() {
    let mut rng = ChaCha8Rng::seed_from_u64(13);
    for k in 0..6 {
        let mut b = SimBox::new_3d(21.3 + k as f64, 17.9, 15.2 + 2.0 * k as f64);
        b.set_strain(rng.random::<f64>() * 3.0);
        check(&b, 1500, rng.random());
        let mut b2 = SimBox::new_2d(40.1, 33.7 + k as f64, 2.8);
        b2.set_strain(rng.random::<f64>() * 3.0);
        check(&b2, 900, rng.random());
    }
}

#[test]
fn grid_is_one_two_three_cells_as_intended() {
    let mc = min_cell();
    for (w, n) in [(0.7, 1), (1.5, 1), (2.2, 2), (3.4, 3), (5.6, 5)] {
        let b = SimBox::new_3d(w * mc, w * mc, w * mc);
        let cells = CellList::new(&b, mc);
        assert_eq!(cells.grid().n, [n, n, n], "width {w} min cells");
        if n > 1 {
            assert!(cells.grid().h[0] > mc);
        }
    }
    let b = SimBox::new_2d(10.5 * mc, 2.5 * mc, 2.8);
    assert_eq!(CellList::new(&b, mc).grid().n, [10, 2, 1]);
}

#[test]
fn pair_order_is_deterministic_and_rebuild_reuses() {
    let mut b = SimBox::new_3d(18.0, 14.0, 12.0);
    b.set_strain(0.37);
    let (pos, radii) = random_config(&b, 800, 5);
    let mut cells = CellList::new(&b, min_cell());
    cells.rebuild(&b, &pos);
    let first = cells.pairs(&b, &pos, cutoff_for(&radii));
    let again = cells.pairs(&b, &pos, cutoff_for(&radii));
    assert_eq!(first, again);
    let mut other = CellList::new(&b, min_cell());
    other.rebuild(&b, &pos);
    assert_eq!(first, other.pairs(&b, &pos, cutoff_for(&radii)));
    // rebuild with a new configuration and offset, then back
    let (pos2, _) = random_config(&b, 800, 6);
    b.set_strain(1.91);
    cells.rebuild(&b, &pos2);
    b.set_strain(0.37);
    cells.rebuild(&b, &pos);
    assert_eq!(first, cells.pairs(&b, &pos, cutoff_for(&radii)));
}

#[test]
fn positions_slightly_outside_are_binned_by_their_image() {
    let mut b = SimBox::new_3d(12.0, 11.0, 10.0);
    b.le_offset = 4.3;
    let (mut pos, radii) = random_config(&b, 400, 9);
    // push some spheres just across each face
    for (k, r) in pos.iter_mut().enumerate().take(60) {
        match k % 6 {
            0 => r.x = b.lx + 1e-9 * k as f64,
            1 => r.x = -1e-9 * k as f64,
            2 => r.y = b.ly + 1e-3,
            3 => r.y = -1e-3,
            4 => r.z = b.lz,
            _ => r.z = -1e-12,
        }
    }
    let mut cells = CellList::new(&b, min_cell());
    let got = cell_pairs(&b, &pos, &radii, &mut cells);
    assert_eq!(got, brute_force_pairs(&b, &pos, cutoff_for(&radii)));
}

#[test]
fn skin_argument_after_moves_and_offset_change() {
    // bin, then move every sphere by at most delta and change the offset:
    // pairs closer than min_cell - 2 delta are all still found
    let delta = 0.2;
    let mut b = SimBox::new_3d(16.0, 13.0, 11.0);
    b.le_offset = 2.0;
    let (pos, _) = random_config(&b, 700, 21);
    let mc = min_cell();
    let mut cells = CellList::new(&b, mc);
    cells.rebuild(&b, &pos);
    let mut rng = ChaCha8Rng::seed_from_u64(22);
    let moved: Vec<Vec3> = pos
        .iter()
        .map(|r| {
            let u = Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
            r + u.normalize() * delta * rng.random::<f64>()
        })
        .collect();
    // a small strain increment moves the images across the y boundary by 0.05 a
    b.le_offset += 0.05;
    let cut = |_: usize, _: usize| mc - 2.0 * delta - 0.05;
    let mut got = cells.pairs(&b, &moved, cut);
    got.sort_unstable();
    assert_eq!(got, brute_force_pairs(&b, &moved, cut));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(160))]
    #[test]
    fn matches_brute_force(
        cells_x in 0.4f64..4.6, cells_y in 0.4f64..4.6, cells_z in 0.4f64..4.6,
        offset_frac in prop_oneof![Just(0.0), Just(1.0 - 1e-15), 0.0f64..1.0],
        n in 2usize..90, seed in any::<u64>(), two_d in any::<bool>(),
    ) {
        let mc = min_cell();
        let mut b = if two_d {
            SimBox::new_2d(cells_x * mc, cells_y * mc, 2.0 * LARGE)
        } else {
            SimBox::new_3d(cells_x * mc, cells_y * mc, cells_z * mc)
        };
        b.le_offset = (offset_frac * b.lx).rem_euclid(b.lx);
        let (pos, radii) = random_config(&b, n, seed);
        let mut cells = CellList::new(&b, mc);
        let got = cell_pairs(&b, &pos, &radii, &mut cells);
        let want = brute_force_pairs(&b, &pos, cutoff_for(&radii));
        prop_assert_eq!(got, want);
    }
}
