//! The solver paths solve the same system: the subdomain-preconditioned CG (with and
//! without overlap) and the direct factor give the same velocities to the CG tolerance,
//! and the same trajectory over a short run (the reference is the direct solve with a
//! factorisation at every solve, `reuse_max_iter = 0`).

use oobleck::assembly::SolverMethod;
use oobleck::integrate::Simulation;
use oobleck::SimParams;
use oobleck_geometry::Vec3;
use oobleck_packing::{generate, PackSpec};

fn run(method: SolverMethod, reuse_max_iter: usize, overlap: usize, steps: usize) -> (Vec<Vec3>, Vec<Vec3>, usize) {
    let (simbox, particles, _) = generate(&PackSpec { n: 300, phi: 0.52, seed: 3, ..PackSpec::default() }).unwrap();
    let mut params = SimParams::default();
    let s = &mut params.model.solver;
    s.method = method;
    s.subdomain_size = 60;
    s.subdomain_overlap = overlap;
    s.reuse_max_iter = reuse_max_iter;
    s.reuse_tol = Some(1e-12);
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    let mut first = Vec::new();
    for s in 0..steps {
        sim.step(1.0).unwrap();
        if s == 0 {
            first = sim.velocities().du.clone();
        }
    }
    let (_, factor) = sim.balance().matrix_stats();
    (first, sim.particles().position.clone(), factor)
}

fn max_diff(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

/// The non-affine velocities of the first step agree with the direct solve to 1e-8 of the
/// largest velocity (CG stops at a relative residual of 1e-12; the condition number of
/// the lubrication matrix with the default delta = 1e-3 is below 1e4), and the positions
/// after 40 steps to 1e-8 a. With 5 subdomains of 60 the subdomain factors hold less
/// than the whole factor.
#[test]
fn subdomain_cg_matches_the_direct_solve() {
    let (u_ref, x_ref, factor_ref) = run(SolverMethod::Direct, 0, 0, 40);
    let scale = u_ref.iter().map(|u| u.norm()).fold(0.0, f64::max);
    assert!(scale > 0.1, "the packing moves non-affinely: {scale}");
    for overlap in [0, 1] {
        let (u, x, factor) = run(SolverMethod::Subdomains, 20, overlap, 40);
        let du = max_diff(&u, &u_ref);
        assert!(du < 1e-8 * scale, "overlap {overlap}: velocity difference {du:.3e} of {scale:.3e}");
        let dx = max_diff(&x, &x_ref);
        assert!(dx < 1e-8, "overlap {overlap}: position difference {dx:.3e}");
        if overlap == 0 {
            assert!(factor < factor_ref, "subdomain factors {factor} against the whole factor {factor_ref}");
        }
    }
    let (u, x, _) = run(SolverMethod::Direct, 20, 0, 40);
    assert!(max_diff(&u, &u_ref) < 1e-8 * scale && max_diff(&x, &x_ref) < 1e-8);
}
