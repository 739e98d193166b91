//! Which rule set each step ([`oobleck::step_limit`]): every accepted step is counted once,
//! under the rule whose bound was the smallest, in runs where the binding rule is known in
//! advance: a fixed step, a `dt_max` far below the displacement rule's step, the error
//! control on a smooth frictionless trajectory (only its particle term can act), and a
//! dense frictional run, whose friction springs enter the estimate.

mod common;

use oobleck::integrate::{next_proposal, proposal_limit, Integrator, Simulation, ERROR_SAFETY, STEP_GROWTH_MAX};
use oobleck::step_limit::{StepLimit, StepLimitCounts};
use oobleck::SimParams;
use oobleck_packing::{generate, PackSpec};

/// Run `params` on the three-sphere trajectory of `dynamics_integration.rs` to `strain`
/// (one strain target, so at most one step lands on it): the counts and the steps.
fn three_spheres(strain: f64, configure: impl Fn(&mut SimParams)) -> (StepLimitCounts, u64) {
    let (mut params, simbox, particles) = common::three_spheres();
    params.step.integrator = Integrator::PredictorCorrector;
    configure(&mut params);
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    while sim.strain() < strain - 1e-12 {
        sim.step(strain).unwrap();
    }
    (*sim.step_limits(), sim.steps())
}

/// The proposal is held by the growth limit exactly when the estimate predicts a step
/// beyond it: for `next_proposal`'s rule `dt ERROR_SAFETY / sqrt(ratio)` against
/// `STEP_GROWTH_MAX dt`, below the ratio `(ERROR_SAFETY / STEP_GROWTH_MAX)^2`.
#[test]
fn growth_is_reported_below_its_threshold_ratio() {
    let dt = 1e-3;
    let threshold = (ERROR_SAFETY / STEP_GROWTH_MAX).powi(2);
    for (ratio, expected) in [(0.0, StepLimit::Growth), (0.99 * threshold, StepLimit::Growth), (1.01 * threshold, StepLimit::ErrorContacts)]
    {
        assert_eq!(proposal_limit(dt, 0.0, ratio, StepLimit::ErrorContacts), expected, "ratio {ratio}");
        let held = next_proposal(dt, 0.0, ratio) == STEP_GROWTH_MAX * dt;
        assert_eq!(held, expected == StepLimit::Growth, "next_proposal at ratio {ratio}");
    }
    // a step shortened to land on an output strain grows from the last proposal instead
    assert_eq!(proposal_limit(0.1 * dt, dt, 0.5, StepLimit::ErrorParticles), StepLimit::ErrorParticles);
}

/// A fixed step sets every step but the last, which may be shortened to land on the
/// target strain.
#[test]
fn fixed_steps_are_counted_as_fixed() {
    let (c, steps) = three_spheres(0.05, |p| p.step.dt_fixed = 3e-3);
    assert_eq!(c.total(), steps);
    assert!(c.get(StepLimit::Landing) <= 1, "{c:?}");
    assert_eq!(c.get(StepLimit::Fixed) + c.get(StepLimit::Landing), steps, "{c:?}");
    assert_eq!(steps, (0.05f64 / 3e-3).ceil() as u64);
}

/// With the displacement rule and a `dt_max` of 1e-4 strain (the rule alone takes 4 steps
/// over this strain of 0.01, about 3e-3 each, at disp_max 1e-3), `dt_max` sets every step
/// but the landing one; with a `dt_max` above the rule's steps it sets none.
#[test]
fn dt_max_is_counted_when_it_binds() {
    let (c, steps) = three_spheres(0.01, |p| {
        p.step.tolerance = Some(0.0);
        p.step.dt_max = 1e-4;
    });
    assert_eq!(c.total(), steps);
    assert!(steps >= 100, "{steps} steps at dt_max 1e-4 over strain 0.01");
    assert_eq!(c.get(StepLimit::DtMax) + c.get(StepLimit::Landing), steps, "{c:?}");
    let (c, steps) = three_spheres(0.01, |p| {
        p.step.tolerance = Some(0.0);
        p.step.dt_max = 1.0;
    });
    assert_eq!(c.get(StepLimit::DtMax), 0, "{c:?}");
    assert_eq!(c.get(StepLimit::Displacement) + c.get(StepLimit::Landing), steps, "{c:?}");
}

/// Error control on the smooth frictionless trajectory: after the first step (the
/// displacement rule, no estimate yet), the estimate's particle term or the growth limit
/// sets the steps; nothing frictional is counted, and no stress-control term.
#[test]
fn frictionless_error_control_counts_only_the_particle_term() {
    let (c, steps) = three_spheres(0.4, |p| {
        p.step.tolerance = Some(1e-6);
        p.step.dt_max = 0.05;
    });
    assert_eq!(c.total(), steps);
    assert_eq!(c.get(StepLimit::Displacement), 1, "only the first step: {c:?}");
    assert!(c.get(StepLimit::ErrorParticles) > steps / 2, "{c:?}");
    for l in [StepLimit::ErrorContacts, StepLimit::ErrorShearRate, StepLimit::Springs, StepLimit::Brownian, StepLimit::Fixed] {
        assert_eq!(c.get(l), 0, "{} in a frictionless rate-controlled run: {c:?}", l.name());
    }
}

/// A dense frictional run (N = 100, phi = 0.56, mu = 1) under error control: the friction
/// springs' term sets some steps (their sliding changes count `kt / kn` = 1/2 of the
/// particles', and a sliding contact moves faster than the particles it joins).
#[test]
fn frictional_error_control_counts_the_springs() {
    let (simbox, particles, _) = generate(&PackSpec { n: 100, phi: 0.56, seed: 3, ..PackSpec::default() }).unwrap();
    let mut params = SimParams::default();
    params.model.contact.friction.mu = 1.0;
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    while sim.strain() < 0.01 - 1e-12 {
        sim.step(0.01).unwrap();
    }
    let c = sim.step_limits();
    eprintln!("{} steps ({} rejected): {}", sim.steps(), sim.rejected(), c.summary());
    assert_eq!(c.total(), sim.steps());
    assert!(c.get(StepLimit::ErrorContacts) > 0, "{c:?}");
}
