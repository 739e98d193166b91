//! Frictional and stress-controlled dynamics: the Coulomb limits hold in a dense sheared
//! packing, contact histories are unaffected by the Lees-Edwards boundary, and stress
//! control is the rate-controlled balance at the rate that carries the imposed stress.

mod common;
use common::random_spheres;
use oobleck::assembly::{BalanceModel, Drive, ForceBalance};
use oobleck::contact::ContactState;
use oobleck::integrate::Simulation;
use oobleck::repulsion::Repulsion;
use oobleck::SimParams;
use oobleck_geometry::particles::Particles;
use oobleck_geometry::Vec3;
use oobleck_packing::{generate, PackSpec};

fn frictional_params() -> SimParams {
    let mut s = SimParams::default();
    s.model.contact.friction.mu = 1.0;
    s.model.contact.friction.mu_dynamic_ratio = 0.9;
    s
}

/// Reference: Coulomb's law, |F_t| <= mu_s F_n for sticking contacts and |F_t| = mu_d F_n
/// for sliding ones (Mari et al., J. Rheol. 58, 1693 (2014), eq. 10), checked on every
/// contact at every step of a dense (phi = 0.56) frictional run under shear, which must
/// have both sticking and sliding contacts.
#[test]
fn dense_frictional_shear_obeys_coulomb_at_every_step() {
    let (simbox, particles, _) = generate(&PackSpec { n: 100, phi: 0.56, seed: 3, ..PackSpec::default() }).unwrap();
    let params = frictional_params();
    let f = &params.model.contact.friction;
    let (mu_s, mu_d) = (f.mu, f.mu * f.mu_dynamic_ratio);
    let kn = params.model.contact.kn;
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    let (mut sticking, mut sliding) = (0usize, 0usize);
    while sim.strain() < 0.3 - 1e-12 {
        let report = sim.step(0.3).unwrap();
        assert!(report.snapshot.census.max_overlap < 0.1);
        for st in sim.balance().states() {
            let Some(c) = &st.contact else { continue };
            let f_n = kn * st.overlap;
            let f_t = c.tangential.norm();
            match c.state {
                ContactState::Sticking => {
                    sticking += 1;
                    assert!(f_t <= mu_s * f_n * (1.0 + 1e-9), "sticking beyond mu_s F_n: {f_t} > {}", mu_s * f_n);
                }
                ContactState::Sliding => {
                    sliding += 1;
                    assert!((f_t - mu_d * f_n).abs() <= 1e-9 * f_n, "sliding force {f_t} vs mu_d F_n {}", mu_d * f_n);
                }
                ContactState::Frictionless => panic!("friction without critical load is never off"),
            }
        }
    }
    assert!(sticking > 0 && sliding > 0, "sticking {sticking}, sliding {sliding}");
}

/// Two spheres pressed together along the compressional axis of the shear, once in the
/// middle of the box and once straddling the Lees-Edwards boundary (the same pair shifted
/// by Ly/2 in y, so one sphere's image across the sheared boundary is its partner).
fn pair_run(shift_y: f64) -> Vec<(Vec3, f64)> {
    let l = 12.0;
    let mut simbox = oobleck_geometry::SimBox::new_3d(l, l, l);
    simbox.set_strain(0.0);
    let n = Vec3::new(1.0, -1.0, 0.0).normalize();
    let xp = Vec3::new(6.0, 6.0 + shift_y, 6.0);
    let mut xq = xp + n * 1.99;
    simbox.wrap(&mut xq);
    let mut xp = xp;
    simbox.wrap(&mut xp);
    let particles = Particles { position: vec![xp, xq], radius: vec![1.0, 1.0], species: vec![0, 0] };
    let mut params = frictional_params();
    params.step.dt_fixed = 2e-3;
    params.model.contact.kn = 100.0; // soft, so the contact lasts through the compressional quadrant
    params.model.contact.friction.kt = 50.0;
    // the two runs are compared to 1e-8: solve to round-off, not to the default tolerance
    params.model.solver.reuse_tol = Some(1e-12);
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    let mut out = Vec::new();
    while sim.strain() < 1.0 - 1e-12 {
        sim.step(1.0).unwrap();
        let h = sim.balance().contact_histories();
        let stretch = h.first().map(|(_, h)| h.stretch).unwrap_or_else(Vec3::zeros);
        let overlap = sim.balance().states().first().map(|s| s.overlap).unwrap_or(0.0);
        out.push((stretch, overlap));
    }
    out
}

/// Reference: Galilean invariance of Lees-Edwards boundaries (Lees & Edwards, J. Phys. C
/// 5, 1921 (1972)): shifting a configuration in the gradient direction changes only the
/// affine velocity, so relative motion, contact forces and spring histories are the same
/// whether a contact lies inside the box or across the sheared boundary.
#[test]
fn contact_history_survives_the_lees_edwards_boundary() {
    let inside = pair_run(0.0);
    let across = pair_run(6.0 - 0.6);
    assert_eq!(inside.len(), across.len());
    let scale = inside.iter().map(|(s, _)| s.norm()).fold(0.0, f64::max);
    assert!(scale > 1e-4, "the contact should stretch its spring: {scale}");
    let in_contact = inside.iter().filter(|(_, o)| *o > 0.0).count();
    assert!(in_contact > 50, "the pair should stay in contact for a while: {in_contact} steps");
    for (k, ((s1, o1), (s2, o2))) in inside.iter().zip(&across).enumerate() {
        assert!((s1 - s2).norm() <= 1e-8 * scale, "step {k}: stretch {s1:?} vs {s2:?}");
        assert!((o1 - o2).abs() <= 1e-10, "step {k}: overlap {o1} vs {o2}");
    }
}

/// Reference: linearity of the Stokes force balance in the shear rate (Mari et al., PNAS
/// 112, 15326 (2015), Methods): the stress-controlled solve must return the velocities of
/// the rate-controlled solve at the shear rate it found, and at that rate the total shear
/// stress (solvent + particles) must be the imposed one.
#[test]
fn stress_control_is_rate_control_at_the_rate_that_carries_the_stress() {
    let (simbox, p) = random_spheres(50, 11.0, 1.4, -0.02, 3);
    let mut params = frictional_params();
    // the repulsion is the force unit
    params.model.repulsion = Some(Repulsion { force: 1.0, debye_length: 0.02 });
    params.model.drive = Drive::Stress(7.0);
    // solves to round-off: the identities are checked at 1e-9
    params.model.solver.reuse_tol = Some(1e-13);
    let model = BalanceModel::new(&params.model, p.packing_fraction(&simbox));
    let pairs: Vec<(u32, u32)> =
        oobleck_geometry::neighbour::brute_force_pairs(&simbox, &p.position, |i, j| p.radius[i] + p.radius[j] + 1.0)
            .into_iter()
            .map(|(i, j)| (i as u32, j as u32))
            .collect();
    let mut b = ForceBalance::new(model.clone(), &p.radius, &p.species, pairs.clone()).unwrap();
    let v = b.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
    assert!(v.gamma_dot > 0.0 && v.gamma_dot.is_finite());
    let s = b.stresslets(&v, &p.radius);
    let sigma = v.gamma_dot + s.total()[(0, 1)] * 6.0 * std::f64::consts::PI / simbox.stress_volume();
    assert!((sigma - 7.0).abs() < 1e-9 * 7.0, "total shear stress {sigma}");
    let mut rate_model = model;
    rate_model.drive = Drive::Rate(v.gamma_dot);
    let mut br = ForceBalance::new(rate_model, &p.radius, &p.species, pairs).unwrap();
    let vr = br.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
    let scale = v.max_speed();
    for (a, b) in v.du.iter().zip(&vr.du).chain(v.dw.iter().zip(&vr.dw)) {
        assert!((a - b).norm() < 1e-9 * scale, "{a:?} vs {b:?}");
    }
}
