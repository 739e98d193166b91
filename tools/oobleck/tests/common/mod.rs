//! Shared helpers of the physics tests.
/// Random sequential addition of `n` spheres with radii alternating 1 and `ratio`
/// in a cubic box of edge `l`, keeping every gap >= `min_gap`; deterministic in `seed`.
#[allow(dead_code)]
pub fn random_spheres(
    n: usize,
    l: f64,
    ratio: f64,
    min_gap: f64,
    seed: u64,
) -> (oobleck_geometry::SimBox, oobleck_geometry::particles::Particles) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let simbox = oobleck_geometry::SimBox::new_3d(l, l, l);
    let mut pos: Vec<oobleck_geometry::Vec3> = Vec::new();
    let mut rad = Vec::new();
    let mut species = Vec::new();
    let mut tries = 0;
    while pos.len() < n {
        tries += 1;
        assert!(tries < 10_000_000, "random_spheres: could not place {n} spheres");
        let a = if pos.len() % 2 == 0 { 1.0 } else { ratio };
        let x = oobleck_geometry::Vec3::new(rng.random::<f64>() * l, rng.random::<f64>() * l, rng.random::<f64>() * l);
        if pos.iter().zip(&rad).all(|(y, b)| simbox.separation(y, &x).norm() >= a + b + min_gap) {
            pos.push(x);
            rad.push(a);
            species.push(if a == 1.0 { 0 } else { 1 });
        }
    }
    (simbox, oobleck_geometry::particles::Particles { position: pos, radius: rad, species })
}

/// Contact histories for the touching pairs among `pairs`, with random tangential spring
/// stretches of size up to `stretch / 2` per component and rolling stretches up to `roll / 2`
/// (both in the tangent plane; units of a), drawn in that order per pair; deterministic in `seed`.
#[allow(dead_code)]
pub fn stretched_contacts(
    simbox: &oobleck_geometry::SimBox,
    p: &oobleck_geometry::particles::Particles,
    pairs: &[(u32, u32)],
    seed: u64,
    stretch: f64,
    roll: f64,
) -> Vec<((u32, u32), oobleck::contact::ContactHistory)> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut kept = Vec::new();
    for &(i, j) in pairs {
        let r = simbox.separation(&p.position[i as usize], &p.position[j as usize]);
        if r.norm() < p.radius[i as usize] + p.radius[j as usize] {
            let n = r.normalize();
            let mut rand_t = |s: f64| {
                let v = oobleck_geometry::Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5) * s;
                v - n * n.dot(&v)
            };
            let stretch = rand_t(stretch);
            let roll = rand_t(roll);
            kept.push(((i, j), oobleck::contact::ContactHistory { stretch, roll, state: Default::default() }));
        }
    }
    kept
}

/// Three spheres sheared past each other, close enough that lubrication (full level, with
/// rotations) couples them for a run of strain 0.4, with xi_max large enough that no pair
/// enters or leaves the range and CG solved to round-off: a smooth trajectory, on which the
/// classical orders of the integrators and of the error control apply. The parameters are
/// the defaults otherwise.
#[allow(dead_code)]
pub fn three_spheres() -> (oobleck::SimParams, oobleck_geometry::SimBox, oobleck_geometry::particles::Particles) {
    use oobleck_geometry::Vec3;
    let mut params = oobleck::SimParams::default();
    params.model.lubrication.xi_max = 2.0;
    // the truncation errors measured reach 1e-7: the solver's tolerance must not add to them
    params.model.solver.reuse_tol = Some(1e-12);
    let simbox = oobleck_geometry::SimBox::new_3d(24.0, 24.0, 24.0);
    let particles = oobleck_geometry::particles::Particles {
        position: vec![Vec3::new(10.0, 12.0, 12.0), Vec3::new(12.2, 14.3, 12.3), Vec3::new(13.5, 11.0, 11.6)],
        radius: vec![1.0, 1.4, 1.0],
        species: vec![0, 1, 0],
    };
    (params, simbox, particles)
}
