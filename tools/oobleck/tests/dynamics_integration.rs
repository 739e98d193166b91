//! Time-integration tests: convergence order of Euler, predictor-corrector and midpoint, and
//! Lees-Edwards consistency of the trajectories.

use oobleck::integrate::{Integrator, Simulation};
use oobleck::SimParams;
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;

/// Three spheres sheared past each other, close enough that lubrication (full level,
/// with rotations) couples them for the whole run; xi_max is large so no pair enters or
/// leaves the range (the dynamics is smooth and the classical orders apply).
fn run(integrator: Integrator, dt: f64, strain: f64) -> Vec<Vec3> {
    let mut params = SimParams::default();
    params.step.integrator = integrator;
    params.step.dt_fixed = dt;
    params.model.lubrication.xi_max = 2.0;
    // the truncation errors measured reach 1e-7: solve to round-off so that the solver's
    // tolerance does not add to them
    params.model.solver.reuse_tol = 1e-12;
    let simbox = SimBox::new_3d(24.0, 24.0, 24.0);
    let particles = Particles {
        position: vec![Vec3::new(10.0, 12.0, 12.0), Vec3::new(12.2, 14.3, 12.3), Vec3::new(13.5, 11.0, 11.6)],
        radius: vec![1.0, 1.4, 1.0],
        species: vec![0, 1, 0],
    };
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
