//! Packing generator: no overlaps (brute force at small N, cell list at larger N),
//! exact fraction, species-count rule, determinism, the dense targets (0.64 in 3D,
//! 0.84 in 2D), box shape, and the summary.

use oobleck_geometry::particles::Particles;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};
use oobleck_packing::{generate, share_error, species_counts, summarise, PackReport, PackSpec, Species, CLOSE_GAP, GAP_TOLERANCE};

/// Relative tolerance on the achieved fraction.
const PHI_TOL: f64 = 1e-12;

/// All pair gaps by brute force: (min gap, pairs closer than CLOSE_GAP, overlapping pairs).
fn brute_gaps(b: &SimBox, p: &Particles) -> (f64, usize, usize) {
    let mut min = f64::INFINITY;
    let (mut close, mut overlapping) = (0, 0);
    for i in 0..p.len() {
        for j in i + 1..p.len() {
            let gap = b.separation(&p.position[i], &p.position[j]).norm() - p.radius[i] - p.radius[j];
            min = min.min(gap);
            close += usize::from(gap < CLOSE_GAP);
            overlapping += usize::from(gap < -GAP_TOLERANCE);
        }
    }
    (min, close, overlapping)
}

/// Checks every packing must pass; returns the report.
fn check_packing(spec: &PackSpec, brute: bool) -> (SimBox, Particles, PackReport) {
    let (b, p, r) = generate(spec).unwrap_or_else(|e| panic!("{spec:?}: {e}"));
    assert_eq!(p.len(), spec.n);
    assert_eq!(b.dim, spec.dim);
    assert!(((p.packing_fraction(&b) - spec.phi) / spec.phi).abs() < PHI_TOL, "phi {} vs {}", p.packing_fraction(&b), spec.phi);
    assert!(((r.phi - spec.phi) / spec.phi).abs() < PHI_TOL);
    assert_eq!(r.n_overlapping_pairs, 0);
    assert!(r.min_gap >= -GAP_TOLERANCE, "min gap {}", r.min_gap);
    let a_min = p.radius.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(a_min, 1.0, "smallest radius is the unit");
    for x in &p.position {
        assert!(x.x >= 0.0 && x.x < b.lx && x.y >= 0.0 && x.y < b.ly, "{x:?} outside the box");
        match b.dim {
            Dim::Three => assert!(x.z >= 0.0 && x.z < b.lz),
            Dim::Two => assert_eq!(x.z, 0.0),
        }
    }
    if brute {
        let (min, close, overlapping) = brute_gaps(&b, &p);
        assert_eq!(overlapping, 0, "brute force finds overlaps");
        assert!(min >= -GAP_TOLERANCE);
        assert_eq!(r.min_gap, min, "summary min gap equals brute force");
        assert_eq!(r.n_close_pairs, close);
    }
    (b, p, r)
}

#[test]
fn default_system_n500_phi060() {
    let spec = PackSpec::default();
    assert_eq!((spec.n, spec.phi, spec.dim), (500, 0.6, Dim::Three));
    let (b, p, r) = check_packing(&spec, true);
    // species stored in order, radii 1 and 1.4
    let n0 = r.counts[0];
    assert!(p.species[..n0].iter().all(|&s| s == 0) && p.species[n0..].iter().all(|&s| s == 1));
    assert!(p.radius[..n0].iter().all(|&a| a == 1.0) && p.radius[n0..].iter().all(|&a| a == 1.4));
    // cubic box
    assert!((b.lx - b.ly).abs() < 1e-12 && (b.lx - b.lz).abs() < 1e-12);
    assert_eq!(b.le_offset, 0.0);
    println!("{r}");
}

#[test]
fn counts_minimise_the_share_error() {
    let spec = PackSpec::default();
    let counts = species_counts(spec.n, &spec.species, spec.dim);
    assert_eq!(counts.iter().sum::<usize>(), 500);
    let ours = share_error(&counts, &spec.species, spec.dim);
    let mut best = (f64::INFINITY, 0);
    for n0 in 0..=500 {
        let e = share_error(&[n0, 500 - n0], &spec.species, spec.dim);
        if e < best.0 {
            best = (e, n0);
        }
    }
    assert_eq!(counts[0], best.1);
    assert_eq!(ours, best.0);
    // 1.4^3 = 2.744 small spheres per large one for equal volumes: 500 / 3.744 = 133.5
    assert!(counts == vec![366, 134] || counts == vec![367, 133], "{counts:?}");
    // the generator uses exactly these counts, and reports the shares they give
    let (_, _, r) = generate(&PackSpec { n: 500, ..Default::default() }).unwrap();
    assert_eq!(r.counts, counts);
    assert!(((r.achieved_shares[0] - 0.5).abs() - ours).abs() < 1e-12, "{:?} vs error {ours}", r.achieved_shares);
}

#[test]
fn three_species_counts_are_the_global_optimum() {
    let species = vec![
        Species { radius: 1.0, volume_share: 0.2 },
        Species { radius: 1.3, volume_share: 0.5 },
        Species { radius: 2.1, volume_share: 0.3 },
    ];
    for dim in [Dim::Three, Dim::Two] {
        for n in [20usize, 57, 140] {
            let counts = species_counts(n, &species, dim);
            let ours = share_error(&counts, &species, dim);
            let mut best = f64::INFINITY;
            for n0 in 0..=n {
                for n1 in 0..=n - n0 {
                    best = best.min(share_error(&[n0, n1, n - n0 - n1], &species, dim));
                }
            }
            assert_eq!(ours, best, "n = {n} {dim:?}: counts {counts:?}");
        }
    }
}

#[test]
fn same_seed_same_bits_other_seed_other_packing() {
    let spec = PackSpec { n: 300, phi: 0.62, seed: 42, ..Default::default() };
    let (b1, p1, r1) = generate(&spec).unwrap();
    let (b2, p2, r2) = generate(&spec).unwrap();
    assert_eq!(b1, b2);
    let bits = |p: &Particles| p.position.iter().flat_map(|r| [r.x.to_bits(), r.y.to_bits(), r.z.to_bits()]).collect::<Vec<_>>();
    assert_eq!(bits(&p1), bits(&p2));
    assert_eq!(p1.radius, p2.radius);
    assert_eq!(r1, r2);
    let (_, p3, _) = generate(&PackSpec { seed: 43, ..spec.clone() }).unwrap();
    assert_ne!(bits(&p1), bits(&p3));
    assert_eq!(p1.radius, p3.radius, "counts do not depend on the seed");
    // 2D as well
    let spec2 = PackSpec { n: 200, phi: 0.8, dim: Dim::Two, seed: 7, ..Default::default() };
    assert_eq!(bits(&generate(&spec2).unwrap().1), bits(&generate(&spec2).unwrap().1));
}

#[test]
fn dense_3d_phi064() {
    let spec = PackSpec { n: 500, phi: 0.64, seed: 1, ..Default::default() };
    let (_, _, r) = check_packing(&spec, true);
    println!("{r}");
}

#[test]
fn dense_2d_phi084() {
    let spec = PackSpec { n: 500, phi: 0.84, dim: Dim::Two, seed: 1, ..Default::default() };
    let (b, p, r) = check_packing(&spec, true);
    // 2D box: area = solid area / phi, slab thickness = 2 a_max
    let area: f64 = p.radius.iter().map(|a| std::f64::consts::PI * a * a).sum();
    assert!((b.lx * b.ly - area / 0.84).abs() < 1e-9 * b.lx * b.ly);
    assert_eq!(b.lz, 2.8);
    println!("{r}");
}

#[test]
fn larger_packings_checked_with_the_cell_list() {
    for spec in [
        PackSpec { n: 4000, phi: 0.6, seed: 3, ..Default::default() },
        PackSpec { n: 4000, phi: 0.8, dim: Dim::Two, seed: 3, ..Default::default() },
    ] {
        let (_, _, r) = check_packing(&spec, false);
        assert!(r.min_gap >= -GAP_TOLERANCE);
    }
}

#[test]
fn aspect_ratio_and_low_fraction() {
    let spec = PackSpec { n: 400, phi: 0.2, aspect: [2.0, 1.0, 0.5], seed: 9, ..Default::default() };
    let (b, _, r) = check_packing(&spec, true);
    assert!((b.lx / b.ly - 2.0).abs() < 1e-12 && (b.lz / b.ly - 0.5).abs() < 1e-12);
    assert_eq!(r.anneal_rounds, 0);
    let spec2 = PackSpec { n: 300, phi: 0.5, aspect: [1.0, 3.0, 99.0], dim: Dim::Two, seed: 9, ..Default::default() };
    let (b2, _, _) = check_packing(&spec2, true);
    assert!((b2.ly / b2.lx - 3.0).abs() < 1e-12, "2D ignores aspect[2]");
}

#[test]
fn polydisperse_table() {
    let species = oobleck_packing::parse_species("2:0.25, 3:0.25, 5:0.5").unwrap();
    let spec = PackSpec { n: 300, phi: 0.6, species, seed: 5, ..Default::default() };
    let (_, p, r) = check_packing(&spec, true);
    assert_eq!(r.counts.len(), 3);
    let mut radii: Vec<f64> = p.radius.clone();
    radii.dedup();
    assert_eq!(radii, vec![1.0, 1.5, 2.5], "radii in units of the smallest");
}

#[test]
fn summarise_known_configuration() {
    let b = SimBox::new_3d(10.0, 10.0, 10.0);
    // 0-1 touch across the x boundary with gap 0.005; 1-2 overlap by 0.1; 3 far away
    let p = Particles {
        position: vec![Vec3::new(0.5, 5.0, 5.0), Vec3::new(8.495, 5.0, 5.0), Vec3::new(8.495, 7.3, 5.0), Vec3::new(4.0, 1.0, 1.0)],
        radius: vec![1.0, 1.0, 1.4, 1.0],
        species: vec![0, 0, 1, 0],
    };
    let r = summarise(&b, &p);
    assert_eq!(r.counts, vec![3, 1]);
    assert!((r.min_gap + 0.1).abs() < 1e-12);
    assert_eq!(r.min_gap_pair, Some((1, 2)));
    assert_eq!(r.n_close_pairs, 2);
    assert_eq!(r.n_overlapping_pairs, 1);
    let v: f64 = p.radius.iter().map(|a| 4.0 / 3.0 * std::f64::consts::PI * a * a * a).sum();
    assert!((r.phi - v / 1000.0).abs() < 1e-15);
    // far apart only: no gap found within the search range
    let lone = Particles { position: vec![Vec3::new(1.0, 1.0, 1.0), Vec3::new(6.0, 6.0, 6.0)], radius: vec![1.0; 2], species: vec![0; 2] };
    assert_eq!(summarise(&b, &lone).min_gap, f64::INFINITY);
}
