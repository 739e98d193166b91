//! The adaptive step rule (`disp_max`, `disp_fraction`, `disp_cap` of
//! [`oobleck::integrate::StepParams`];
//! [`oobleck::integrate::step_speed`]): all but `floor(disp_fraction N)` particles move at
//! most `disp_max` in a step, none more than `disp_cap disp_max`, and the step is the
//! largest that allows it; with friction the same holds for the contacts' sliding speeds
//! ([`oobleck::integrate::contact_step_speed`]), with the same number allowed.

use oobleck::assembly::Velocities;
use oobleck::integrate::{contact_step_speed, step_speed, Simulation, DEFAULT_DISP_FRACTION};
use oobleck::SimParams;
use oobleck_geometry::Vec3;
use oobleck_packing::{generate, PackSpec};
use rand::{Rng, SeedableRng};

/// Velocities with speeds drawn from an exponential distribution (the shape of the
/// non-affine speeds' tail in a sheared suspension), in random directions.
fn exponential_speeds(n: usize, seed: u64) -> Velocities {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let du = (0..n)
        .map(|_| {
            let speed = -(1.0 - rng.random::<f64>()).ln();
            let dir = Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5).normalize();
            dir * speed
        })
        .collect();
    Velocities { du, dw: Vec::new(), gamma_dot: 1.0 }
}

/// Against an independent computation (a full sort): the speed is the
/// `(floor(f N) + 1)`-th largest, or the largest over the cap if that is larger; below
/// `1 / f` particles it is the largest.
#[test]
fn step_speed_is_the_quantile_of_the_sorted_speeds_with_the_cap() {
    for (n, f, seed) in [(10, 1e-3, 1), (999, 1e-3, 2), (1000, 1e-3, 3), (5000, 1e-3, 4), (5000, 1e-2, 5), (32_000, 1e-3, 6)] {
        let v = exponential_speeds(n, seed);
        let mut sorted: Vec<f64> = v.du.iter().map(|u| u.norm()).collect();
        sorted.sort_by(|a, b| b.total_cmp(a));
        let k = (f * n as f64).floor() as usize;
        for cap in [1.0, 1.5, 4.0, 100.0] {
            let s = step_speed(&v, f, cap);
            let expected = if k == 0 { sorted[0] } else { sorted[k].max(sorted[0] / cap) };
            assert_eq!(s, expected, "n {n}, f {f}, cap {cap}");
            let faster = sorted.iter().filter(|&&u| u > s).count();
            assert!(faster <= k, "n {n}: {faster} particles faster than the step speed, {k} allowed");
            assert!(sorted[0] <= cap * s * (1.0 + 1e-15), "n {n}: the fastest beyond the cap");
        }
        // f = 0: the fastest particle's rule at any size
        assert_eq!(step_speed(&v, 0.0, 4.0), sorted[0]);
    }
    // one outlier far beyond the rest: the cap sets the step
    let mut v = exponential_speeds(2000, 7);
    v.du[123] = Vec3::new(0.0, 1e3, 0.0);
    assert_eq!(step_speed(&v, 1e-3, 4.0), 1e3 / 4.0);
}

/// Against a full sort: the contacts' step speed allows as many contacts beyond
/// `disp_max` as the particles' rule allows particles, `floor(f N)` with `N` the number of
/// particles (not of contacts): below `1 / f` particles it is the fastest contact's however
/// many contacts there are; with more allowed than there are contacts, the fastest over the
/// cap; no contacts, no bound.
#[test]
fn contact_step_speed_allows_as_many_contacts_as_particles() {
    let f = 1e-3;
    for (n_particles, n_contacts, seed) in [(500, 1500, 11), (999, 3000, 12), (4000, 10_000, 13), (32_000, 90_000, 14), (8000, 5, 15)] {
        let mut speeds: Vec<f64> = exponential_speeds(n_contacts, seed).du.iter().map(|u| u.norm()).collect();
        let mut sorted = speeds.clone();
        sorted.sort_by(|a, b| b.total_cmp(a));
        let k = (f * n_particles as f64).floor() as usize;
        let s = contact_step_speed(&mut speeds, n_particles, f, 4.0);
        let expected = if k == 0 {
            sorted[0]
        } else if k >= n_contacts {
            sorted[0] / 4.0
        } else {
            sorted[k].max(sorted[0] / 4.0)
        };
        assert_eq!(s, expected, "{n_particles} particles, {n_contacts} contacts");
        assert!(sorted.iter().filter(|&&u| u > s).count() <= k);
    }
    assert_eq!(contact_step_speed(&mut [], 4000, f, 4.0), 0.0);
}

/// In a sheared packing (N = 200, phi = 0.5, frictionless): with `disp_fraction = 1e-2`
/// (two particles) at most two particles move farther than `disp_max` in any step and
/// none farther than `disp_cap disp_max`, and in some steps the two do (the rule differs
/// from the fastest particle's); with the default fraction (below one particle at
/// N = 200) the fastest particle moves exactly `disp_max` in every step the other limits
/// leave alone, as before the rule existed.
#[test]
fn sheared_packing_steps_follow_the_rule() {
    let (simbox, particles, _) = generate(&PackSpec { n: 200, phi: 0.5, seed: 3, ..PackSpec::default() }).unwrap();
    for (fraction, allowed) in [(1e-2, 2usize), (DEFAULT_DISP_FRACTION, 0)] {
        let mut params = SimParams::default();
        params.step.disp_fraction = fraction;
        // the displacement rule itself (not the error control of the default)
        params.step.tolerance = Some(0.0);
        let rules = params.step;
        let (disp_max, cap) = (rules.disp_max, rules.disp_cap);
        let mut sim = Simulation::from_packing(params, simbox.clone(), particles.clone(), 0.0).unwrap();
        let mut steps_beyond = 0;
        for step in 0..30 {
            let r = sim.step(1.0).unwrap();
            // sim.velocities() are the step's start velocities, from which dt was chosen
            let disp: Vec<f64> = sim.velocities().du.iter().map(|u| u.norm() * r.dt).collect();
            let beyond = disp.iter().filter(|&&d| d > disp_max * (1.0 + 1e-12)).count();
            let largest = disp.iter().copied().fold(0.0, f64::max);
            assert!(beyond <= allowed, "fraction {fraction}, step {step}: {beyond} particles beyond disp_max, {allowed} allowed");
            assert!(largest <= cap * disp_max * (1.0 + 1e-12), "fraction {fraction}, step {step}: largest displacement {largest}");
            if r.dt * sim.velocities().gamma_dot < rules.dt_max * (1.0 - 1e-12) {
                // not at the dt_max bound: the step is the largest the rule allows
                let mut sorted = disp.clone();
                sorted.sort_by(|a, b| b.total_cmp(a));
                let at_limit =
                    (sorted[allowed] - disp_max).abs() < 1e-12 * disp_max || (sorted[0] - cap * disp_max).abs() < 1e-12 * disp_max;
                assert!(at_limit, "fraction {fraction}, step {step}: displacements {:?} leave room", &sorted[..allowed + 1]);
            }
            steps_beyond += usize::from(beyond > 0);
        }
        if allowed > 0 {
            assert!(steps_beyond > 0, "fraction {fraction}: no step let a particle beyond disp_max");
        }
    }
}
