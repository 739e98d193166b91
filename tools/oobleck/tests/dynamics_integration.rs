//! Time-integration tests: convergence order of Euler, predictor-corrector and midpoint, and
//! Lees-Edwards consistency of the trajectories.

mod common;

use oobleck::integrate::{Integrator, Simulation};
use oobleck_geometry::Vec3;

/// Three spheres sheared past each other, close enough that lubrication (full level,
/// with rotations) couples them for the whole run; xi_max is large so no pair enters or
/// leaves the range (the dynamics is smooth and the classical orders apply).
fn run(integrator: Integrator, dt: f64, strain: f64) -> Vec<Vec3> {
    let (mut params, simbox, particles) = common::three_spheres();
    params.step.integrator = integrator;
    params.step.dt_fixed = dt;
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    while sim.strain() < strain - 1e-12 {
        sim.step(strain).unwrap();
    }
    for st in sim.balance().states() {
        assert!(st.lub.is_some(), "every pair stays within the lubrication range");
    }
    sim.particles().position.clone()
}

fn error(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

/// Reference: the global error of a p-th order scheme scales as dt^p, so halving dt
/// divides it by 2^p. Measured against a run with a 16x smaller step.
#[test]
fn euler_is_first_order_and_predictor_corrector_second_order() {
    // (the explicit midpoint, the Brownian runs' scheme, is second order too)
    let strain = 0.4;
    let dt0 = 0.02;
    for (integrator, order) in [(Integrator::Euler, 1.0), (Integrator::PredictorCorrector, 2.0), (Integrator::Midpoint, 2.0)] {
        let reference = run(Integrator::PredictorCorrector, dt0 / 64.0, strain);
        let e1 = error(&run(integrator, dt0, strain), &reference);
        let e2 = error(&run(integrator, dt0 / 2.0, strain), &reference);
        let e4 = error(&run(integrator, dt0 / 4.0, strain), &reference);
        let p1 = (e1 / e2).log2();
        let p2 = (e2 / e4).log2();
        eprintln!("{integrator:?}: orders {p1:.3} {p2:.3}, errors {e1:.3e} {e2:.3e} {e4:.3e}");
        assert!(e1 > 1e-8, "the test needs a measurable error: {e1}");
        assert!(
            (p1 - order).abs() < 0.25 && (p2 - order).abs() < 0.25,
            "{integrator:?}: observed orders {p1:.3}, {p2:.3} (errors {e1:.3e} {e2:.3e} {e4:.3e})"
        );
    }
}

/// The image counts make trajectories continuous: `position + images . edge vectors` moves
/// by its velocity times the step (the affine flow at the unwrapped height plus the
/// non-affine velocity), also for particles that cross the Lees-Edwards boundary, through
/// a strain at which the offset wraps by a whole box length and through a shear reversal;
/// and the unwrapped height is `y + n_y ly` (reference: the lattice of images of a
/// Lees-Edwards box, Lees & Edwards, J. Phys. C 5, 1921 (1972)).
#[test]
fn images_make_trajectories_continuous_across_the_boundaries() {
    let (simbox, particles, _) =
        oobleck_packing::generate(&oobleck_packing::PackSpec { n: 60, phi: 0.3, seed: 8, ..Default::default() }).unwrap();
    let mut params = oobleck::SimParams::default();
    params.step.disp_max = 5e-3;
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    let unwrapped = |sim: &Simulation| -> Vec<Vec3> {
        let b = sim.simbox();
        sim.particles()
            .position
            .iter()
            .zip(sim.images())
            .map(|(r, [nx, ny, nz])| r + Vec3::new(nx as f64 * b.lx + ny as f64 * b.le_offset, ny as f64 * b.ly, nz as f64 * b.lz))
            .collect()
    };
    let mut before = unwrapped(&sim);
    let (mut crossings, mut y_crossings, mut reversed) = (0, 0, false);
    let lx_over_ly = sim.simbox().lx / sim.simbox().ly;
    while sim.strain() < 1.5 * lx_over_ly {
        if !reversed && sim.strain() > 1.2 * lx_over_ly {
            sim.set_drive(oobleck::assembly::Drive::Rate(-1.0));
            reversed = true;
        }
        let images_before = sim.images();
        let report = sim.step(f64::INFINITY).unwrap();
        let after = unwrapped(&sim);
        let v = sim.step_velocities();
        for i in 0..after.len() {
            // the velocity at the unwrapped position: affine flow at the mean height, plus du
            let y_mid = 0.5 * (before[i].y + after[i].y);
            let expected = before[i] + (v.du[i] + Vec3::new(v.gamma_dot * y_mid, 0.0, 0.0)) * report.dt;
            assert!((after[i] - expected).norm() < 1e-9 * (1.0 + expected.norm()), "particle {i}: {:?} vs {expected:?}", after[i]);
        }
        for (a, b) in images_before.iter().zip(sim.images()) {
            crossings += usize::from(a[0] != b[0]);
            y_crossings += usize::from(a[1] != b[1]);
        }
        before = after;
    }
    assert!(crossings > 20 && y_crossings > 0, "boundary crossings: {crossings} in x, {y_crossings} in y");
    assert!(reversed);
}
