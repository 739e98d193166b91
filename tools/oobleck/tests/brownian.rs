//! Brownian forces ([`oobleck::brownian`]): free diffusion, the noise covariance, the
//! drift of the midpoint scheme, and the non-Brownian limit of large Peclet number.

mod common;

use oobleck::assembly::{BalanceModel, Drive, ForceBalance, ModelParams};
use oobleck::brownian::{BrownianNoise, BrownianParams};
use oobleck::contact::ContactModel;
use oobleck::integrate::{Integrator, Simulation};
use oobleck::lubrication::Lubrication;
use oobleck::SimParams;
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;

/// Parameters with Brownian forces at Peclet number `pe` (kT = 1/pe; none for pe = 0, as in
/// rate units), the midpoint scheme and a fixed step `dt` (0: adaptive).
fn brownian_params(pe: f64, dt: f64) -> SimParams {
    let mut params = SimParams::default();
    params.model.brownian = (pe > 0.0).then(|| BrownianParams { kt: 1.0 / pe, seed: 1 });
    params.step.integrator = Integrator::Midpoint;
    params.step.dt_fixed = dt;
    params
}

/// Reference: Stokes-Einstein, `D = kT / (6 pi eta a)` and `D_r = kT / (8 pi eta a^3)`;
/// in rate units (drag 1, rotational drag 4/3 for a = 1) `D = kT`, `D_r = 3 kT / 4`.
/// Two spheres far apart (no pair within range: each is free), full lubrication so that
/// rotations are unknowns, no shear (`gamma_dot = 0`). The per-step increments are
/// independent Gaussians of variance `2 D dt` per component, so the estimate
/// `sum dx^2 / (2 dt n)` has the relative standard error `sqrt(2 / n)`; both estimates
/// must lie within 4 standard errors.
#[test]
fn a_free_sphere_diffuses_with_the_stokes_einstein_coefficients() {
    let kt = 0.5;
    let dt = 0.01;
    let params = brownian_params(1.0 / kt, dt);
    assert_eq!(params.model.lubrication.level, Lubrication::Full);
    let simbox = SimBox::new_3d(24.0, 24.0, 24.0);
    let particles =
        Particles { position: vec![Vec3::new(6.0, 6.0, 6.0), Vec3::new(18.0, 18.0, 18.0)], radius: vec![1.0, 1.0], species: vec![0, 0] };
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    sim.set_drive(Drive::Rate(0.0));
    let steps = 3000;
    let (mut sum_t, mut sum_r, mut count) = (0.0, 0.0, 0usize);
    for _ in 0..steps {
        sim.step(f64::INFINITY).unwrap();
        assert!(sim.balance().states().is_empty(), "the spheres must stay out of each other's range");
        let v = sim.step_velocities();
        for i in 0..2 {
            sum_t += (v.du[i] * dt).norm_squared();
            sum_r += (v.dw[i] * dt).norm_squared();
            count += 3;
        }
    }
    let d_t = sum_t / (2.0 * dt * count as f64);
    let d_r = sum_r / (2.0 * dt * count as f64);
    let rel_err = (2.0 / count as f64).sqrt();
    let (d_t0, d_r0) = (kt, 0.75 * kt);
    eprintln!("D = {d_t:.5} (expected {d_t0}), D_r = {d_r:.5} (expected {d_r0}), relative standard error {rel_err:.4}");
    assert!((d_t / d_t0 - 1.0).abs() < 4.0 * rel_err, "translational D = {d_t}, expected {d_t0} +- {}", d_t0 * rel_err);
    assert!((d_r / d_r0 - 1.0).abs() < 4.0 * rel_err, "rotational D_r = {d_r}, expected {d_r0} +- {}", d_r0 * rel_err);
}

/// Five spheres close together (gaps 0.05 to 0.4 of the mean radius, bidisperse, full
/// lubrication: a dense 30 x 30 resistance matrix).
fn dense_cluster() -> (SimBox, Particles, Vec<(u32, u32)>) {
    let simbox = SimBox::new_3d(30.0, 30.0, 30.0);
    let position = vec![
        Vec3::new(15.0, 15.0, 15.0),
        Vec3::new(17.45, 15.1, 15.0),
        Vec3::new(15.9, 17.0, 15.3),
        Vec3::new(16.2, 15.8, 17.25),
        Vec3::new(13.1, 16.2, 14.9),
    ];
    let radius = vec![1.0, 1.4, 1.0, 1.0, 1.2];
    let species = vec![0, 1, 0, 0, 2];
    let pairs = (0..5u32).flat_map(|p| (p + 1..5).map(move |q| (p, q))).collect();
    (simbox, Particles { position, radius, species }, pairs)
}

/// Reference: the fluctuation-dissipation theorem, `<F_B F_B^T> = 2 kT R / dt`. The sample
/// covariance of 20000 draws on a small dense configuration is compared elementwise with
/// the assembled `R`: each element within 5 standard errors
/// (`sqrt((C_ii C_jj + C_ij^2) / n)` for Gaussian samples), and the mean square of the
/// normalised deviations near 1 (a wrong scale or a wrong factor would push it far off).
#[test]
fn the_noise_covariance_is_2kt_r_over_dt() {
    let (simbox, particles, pairs) = dense_cluster();
    let model = BalanceModel::new(&ModelParams::default(), particles.packing_fraction(&simbox));
    let mut balance = ForceBalance::new(model, &particles.radius, &particles.species, pairs).unwrap();
    balance.assemble_at(&simbox, &particles.position, &particles.radius, &particles.species);
    assert!(balance.states().iter().filter(|s| s.lub.is_some()).count() >= 6, "the cluster must be coupled by lubrication");
    balance.factorize_exact().unwrap();
    let (kt, dt) = (0.7, 0.05);
    let target = balance.dense_matrix() * (2.0 * kt / dt);
    let dim = target.nrows();
    let mut noise = BrownianNoise::new(kt, 11);
    let n = 20_000;
    let mut c = nalgebra::DMatrix::<f64>::zeros(dim, dim);
    for _ in 0..n {
        let f = nalgebra::DVector::from_vec(balance.brownian_force(&mut noise, dt));
        c += &f * f.transpose();
    }
    c /= n as f64;
    let (mut worst, mut sum_sq, mut count) = (0.0f64, 0.0, 0);
    for i in 0..dim {
        for j in 0..=i {
            let se = ((target[(i, i)] * target[(j, j)] + target[(i, j)].powi(2)) / n as f64).sqrt();
            let z = (c[(i, j)] - target[(i, j)]) / se;
            worst = worst.max(z.abs());
            sum_sq += z * z;
            count += 1;
        }
    }
    let mean_sq = sum_sq / count as f64;
    eprintln!("{count} elements: largest deviation {worst:.2} standard errors, mean square {mean_sq:.3}");
    assert!(worst < 5.0, "an element of the sample covariance is {worst:.2} standard errors from 2 kT R / dt");
    assert!((mean_sq - 1.0).abs() < 0.3, "mean square normalised deviation {mean_sq:.3}, expected about 1");
}

/// Two spheres at a small gap with full lubrication and nothing else (no contact, no shear).
fn close_pair() -> (SimParams, SimBox, Particles) {
    let mut params = brownian_params(1.0, 1e-4);
    params.model.contact.model = ContactModel::None;
    let simbox = SimBox::new_3d(24.0, 24.0, 24.0);
    let n = Vec3::new(0.6, 0.7, 0.3).normalize();
    let (a, b) = (1.0, 1.4);
    let gap = 0.25; // surface gap, units of a (xi = 0.21)
    let p = Vec3::new(11.0, 12.0, 12.5);
    let particles = Particles { position: vec![p, p + n * (a + b + gap)], radius: vec![a, b], species: vec![0, 1] };
    (params, simbox, particles)
}

/// `kT div M` by central differences of the inverse of the assembled `R` (an independent
/// computation: no noise, no integrator): component `i` is
/// `kT sum_(p,c) d M_(i, 6p+c) / d x_(p,c)`.
fn drift_by_differences(params: &SimParams, simbox: &SimBox, particles: &Particles, kt: f64) -> Vec<f64> {
    let model = BalanceModel::new(&params.model, particles.packing_fraction(simbox));
    let mut balance = ForceBalance::new(model, &particles.radius, &particles.species, vec![(0, 1)]).unwrap();
    let mut mobility = |pos: &[Vec3]| {
        balance.assemble_at(simbox, pos, &particles.radius, &particles.species);
        balance.dense_matrix().try_inverse().unwrap()
    };
    let d = 6;
    let eps = 1e-5;
    let mut div = vec![0.0; 2 * d];
    for p in 0..2 {
        for c in 0..3 {
            let mut plus = particles.position.clone();
            let mut minus = particles.position.clone();
            plus[p][c] += eps;
            minus[p][c] -= eps;
            let dm = (mobility(&plus) - mobility(&minus)) / (2.0 * eps);
            for (i, v) in div.iter_mut().enumerate() {
                *v += kt * dm[(i, p * d + c)];
            }
        }
    }
    div
}

/// Mean and standard error over the samples of the velocity change from the start of a
/// step to the velocity that moved the particles, for each of the 12 unknowns, from
/// `samples` steps each starting from the same configuration.
fn sampled_drift(mut sim: Simulation, samples: usize) -> (Vec<f64>, Vec<f64>) {
    let start = sim.particles().position.clone();
    let mut sum = [0.0; 12];
    let mut sum_sq = [0.0; 12];
    for _ in 0..samples {
        sim.set_positions(&start).unwrap();
        sim.step(f64::INFINITY).unwrap();
        let (u, u0) = (sim.step_velocities(), sim.start_noise_velocities());
        for p in 0..2 {
            for c in 0..3 {
                let x = [u.du[p][c] - u0.du[p][c], u.dw[p][c] - u0.dw[p][c]];
                for (k, v) in x.iter().enumerate() {
                    let i = p * 6 + k * 3 + c;
                    sum[i] += v;
                    sum_sq[i] += v * v;
                }
            }
        }
    }
    let n = samples as f64;
    let mean: Vec<f64> = sum.iter().map(|s| s / n).collect();
    let se = sum_sq.iter().zip(&mean).map(|(s, m)| ((s / n - m * m) / (n - 1.0)).sqrt()).collect();
    (mean, se)
}

/// Reference: the overdamped Langevin equation with configuration-dependent mobility
/// `M = R^-1` needs the drift `kT div M` (Ermak & McCammon, J. Chem. Phys. 69, 1352 (1978);
/// Banchio & Brady 2003, eq. 2.15), which keeps the equilibrium (Boltzmann) distribution
/// stationary: without it pairs drift toward contact. Two spheres at a small gap, no shear,
/// no other force: the mean of `U_mid - U_n` over the noise (the velocity of the step minus
/// the Euler velocity of the same noise, whose mean is zero) must equal `kT div M` computed
/// by finite differences of the assembled `R`, each component within 4.5 standard errors
/// (plus 1% for the O(dt) bias). The relative drift along the line of centres is many
/// standard errors from zero, so a scheme without drift (plain Euler, checked too) fails.
#[test]
fn the_midpoint_step_has_the_drift_that_keeps_equilibrium() {
    let (params, simbox, particles) = close_pair();
    let kt = params.model.brownian.unwrap().kt;
    let expected = drift_by_differences(&params, &simbox, &particles, kt);
    let n = (particles.position[1] - particles.position[0]).normalize();
    let sep = |v: &[f64]| (Vec3::new(v[6], v[7], v[8]) - Vec3::new(v[0], v[1], v[2])).dot(&n);
    let mut sim = Simulation::from_packing(params.clone(), simbox.clone(), particles.clone(), 0.0).unwrap();
    sim.set_drive(Drive::Rate(0.0));
    let (mean, se) = sampled_drift(sim, 40000);
    for i in 0..12 {
        eprintln!("unknown {i}: sampled {:+.5} +- {:.5}, kT div M {:+.5}", mean[i], se[i], expected[i]);
        let tol = 4.5 * se[i] + 0.01 * expected[i].abs();
        assert!((mean[i] - expected[i]).abs() < tol, "unknown {i}: drift {} +- {}, expected {}", mean[i], se[i], expected[i]);
    }
    let se_sep = (0..3).map(|c| se[c].powi(2) + se[6 + c].powi(2)).sum::<f64>().sqrt();
    eprintln!(
        "relative drift along n: sampled {:+.5}, expected {:+.5} (pushing apart), standard error about {se_sep:.5}",
        sep(&mean),
        sep(&expected)
    );
    assert!(sep(&expected) > 10.0 * se_sep, "the test must resolve the drift: {} vs standard error {se_sep}", sep(&expected));
    // plain Euler (which a scene's validation refuses with Brownian forces) has no drift
    let mut euler = params;
    euler.step.integrator = Integrator::Euler;
    let mut sim = Simulation::from_packing(euler, simbox, particles, 0.0).unwrap();
    sim.set_drive(Drive::Rate(0.0));
    let (mean_euler, _) = sampled_drift(sim, 50);
    assert!(mean_euler.iter().all(|m| *m == 0.0), "Euler takes the start velocity: no drift");
    assert!((sep(&mean_euler) - sep(&expected)).abs() > 10.0 * se_sep, "Euler must fail the drift comparison");
}

/// Mean relative viscosity (dt-weighted, stresslets of every part) over `strain` of a
/// sheared run of `particles` at Peclet number `pe` (`None`: no Brownian force) with the
/// noise stream `seed`, and the mean Brownian part.
fn sheared_viscosity(pe: Option<f64>, seed: u64, simbox: &SimBox, particles: &Particles, strain: f64) -> (f64, f64) {
    let mut params = brownian_params(pe.unwrap_or(0.0), 0.0);
    if let Some(b) = params.model.brownian.as_mut() {
        b.seed = seed;
    }
    params.model.contact.kn = 2e4;
    let mut sim = Simulation::from_packing(params, simbox.clone(), particles.clone(), 0.0).unwrap();
    let (mut w, mut s_xy, mut s_b) = (0.0, 0.0, 0.0);
    while sim.strain() < strain - 1e-12 {
        let r = sim.step(strain).unwrap();
        w += r.dt;
        s_xy += r.dt * r.snapshot.stresslets.total()[(0, 1)];
        s_b += r.dt * r.snapshot.stresslets.brownian[(0, 1)];
    }
    let c = 6.0 * std::f64::consts::PI / simbox.stress_volume();
    (1.0 + c * s_xy / w, c * s_b / w)
}

/// Mean and standard error of the mean.
fn mean_and_error(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// Noise streams averaged over in the Peclet-number test.
const SEEDS: [u64; 4] = [1, 2, 3, 4];

/// Reference: the non-Brownian limit, and the sign of the Brownian stress. The Brownian
/// force scales as `Pe^-1/2` against the hydrodynamic forces and, at a given structure,
/// the Brownian stress as `kT = Pe^-1` (Batchelor 1977; Brady 1993), so:
/// - at Pe = 1e4 the viscosity of a run equals that of the same run without Brownian
///   forces (same packing, same strain) within 1 %, for every noise stream;
/// - the Brownian viscosity is positive (Foss & Brady 2000): at Pe = 10 its mean over the
///   noise streams exceeds 3 standard errors of that mean;
/// - from Pe = 10 to 1e4 it falls by at least 100x (1000x at a fixed structure).
///
/// Averaging over streams makes the test one of the physics, not of a realization (a
/// single stream's total viscosity at Pe = 10 lies anywhere from -0.4 % to +2 % of the
/// non-Brownian one in this short run).
#[test]
fn at_large_peclet_number_the_viscosity_approaches_the_non_brownian_one() {
    let (simbox, particles) = common::random_spheres(40, 10.4, 1.4, 0.02, 5);
    let strain = 0.3;
    let (eta_0, _) = sheared_viscosity(None, 1, &simbox, &particles, strain);
    let (mut b_hi, mut b_lo) = (Vec::new(), Vec::new());
    for seed in SEEDS {
        let (eta_hi, b) = sheared_viscosity(Some(1e4), seed, &simbox, &particles, strain);
        assert!((eta_hi / eta_0 - 1.0).abs() < 0.01, "Pe = 1e4, seed {seed}: eta_r {eta_hi} vs non-Brownian {eta_0}");
        b_hi.push(b);
        let (eta_lo, b) = sheared_viscosity(Some(10.0), seed, &simbox, &particles, strain);
        eprintln!("seed {seed}: eta_r non-Brownian {eta_0:.5}, Pe 1e4 {eta_hi:.5} (Brownian part {:.2e}), Pe 10 {eta_lo:.5} (Brownian part {b:.4})", b_hi[b_hi.len() - 1]);
        b_lo.push(b);
    }
    let ((lo, lo_err), (hi, _)) = (mean_and_error(&b_lo), mean_and_error(&b_hi));
    assert!(lo > 3.0 * lo_err, "Pe = 10: Brownian viscosity {lo} +- {lo_err} is not positive");
    assert!(hi.abs() < 1e-2 * lo, "Brownian viscosity at Pe = 1e4 ({hi}) against Pe = 10 ({lo})");
}
