//! The dashpot update of a reused factor (`solver.dashpot_update`,
//! `oobleck::assembly::dashpot_update`): in a dense frictional run, whose contacts switch
//! their tangential dashpots as they start and stop sticking, the update must leave the
//! trajectory where the solver's tolerance puts it and take most of the CG iterations away.
//! Reference: the same run without the update, both at fixed steps (so that both take the
//! same steps) and solved to a relative residual of 1e-10, against which the update can only
//! move the solution by round-off; and, at the default CG tolerance, the count of CG
//! iterations, which the Woodbury identity makes independent of the switched dashpots
//! (Hager, SIAM Review 31, 221 (1989)).

use oobleck::integrate::Simulation;
use oobleck::SimParams;
use oobleck_geometry::Vec3;
use oobleck_packing::{generate, PackSpec};

/// N = 100, phi = 0.56, mu = 1 (the default dashpot tau_t), `steps` steps of 5e-4: the
/// positions, the CG iterations, the update's solves and the factorisations.
fn run(update: bool, reuse_tol: f64, steps: usize) -> (Vec<Vec3>, u64, u64, u64) {
    let (simbox, particles, _) = generate(&PackSpec { n: 100, phi: 0.56, seed: 3, ..PackSpec::default() }).unwrap();
    let mut params = SimParams::default();
    params.model.contact.friction.mu = 1.0;
    params.model.solver.reuse_tol = Some(reuse_tol);
    params.model.solver.dashpot_update = update;
    params.step.dt_fixed = 5e-4;
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    for _ in 0..steps {
        sim.step(1.0).unwrap();
    }
    let s = sim.balance().stats();
    (sim.particles().position.clone(), s.cg_iterations, s.dashpot_passes, s.factorisations)
}

fn max_distance(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

#[test]
fn the_update_keeps_the_trajectory_and_takes_the_iterations_away() {
    let steps = 100;
    let (x_off, it_off, up_off, f_off) = run(false, 1e-10, steps);
    let (x_on, it_on, up_on, f_on) = run(true, 1e-10, steps);
    let d = max_distance(&x_off, &x_on);
    eprintln!("reuse_tol 1e-10: without {it_off} iterations, {f_off} factorisations; with {it_on} + {up_on} update passes, {f_on} factorisations; positions {d:.2e} a apart");
    assert_eq!(up_off, 0, "no update passes without the update");
    assert!(up_on > 0, "the run should switch dashpots");
    assert!(d < 1e-8, "the update moved the trajectory by {d:.2e} a at a CG tolerance of 1e-10");

    let (_, it_off, _, f_off) = run(false, oobleck::calibration::FRICTIONAL.cg, steps);
    let (_, it_on, up_on, f_on) = run(true, oobleck::calibration::FRICTIONAL.cg, steps);
    eprintln!("default reuse_tol: without {it_off} iterations, {f_off} factorisations; with {it_on} + {up_on} update passes, {f_on} factorisations");
    // N = 100 switches few dashpots per solve, so the continuous change keeps about half
    // the iterations (at N = 500, mu = 1, phi = 0.55 the update takes 4.6 times fewer:
    // BENCHMARKS.md, "Switched dashpots")
    assert!(3 * it_on < 2 * it_off, "the update should take at least a third of the CG iterations away: {it_on} against {it_off}");
}
