//! Error-controlled steps (`time.tolerance`): the controller's rules, the global error
//! against the tolerance on a smooth trajectory, and a dense frictional run whose steps and
//! rejections follow the estimate.

mod common;

use oobleck::integrate::{next_proposal, retry_step, Integrator, Simulation, ERROR_SAFETY, STEP_GROWTH_MAX, STEP_SHRINK_MIN};
use oobleck::SimParams;
use oobleck_geometry::Vec3;
use oobleck_packing::{generate, PackSpec};

/// The proposal after an accepted step: the step predicted to make ERROR_SAFETY times the
/// tolerance for an estimate growing like dt^2, within the growth and shrink limits.
#[test]
fn proposals_follow_the_estimate_within_their_limits() {
    let dt = 1e-3;
    // an estimate at a quarter of the tolerance: twice the step would meet it exactly,
    // so the proposal is ERROR_SAFETY times twice, unless the growth limit is lower
    let p = next_proposal(dt, 0.0, 0.25);
    assert!((p - (2.0 * ERROR_SAFETY).min(STEP_GROWTH_MAX) * dt).abs() < 1e-15, "{p}");
    // no error: the growth limit
    assert_eq!(next_proposal(dt, 0.0, 0.0), STEP_GROWTH_MAX * dt);
    // a step shortened to land on an output strain does not hold back the next one
    let p = next_proposal(0.1 * dt, dt, 1e-6);
    assert_eq!(p, STEP_GROWTH_MAX * dt);
    // but its estimate does, when it predicts the last proposal too long
    let p = next_proposal(0.5 * dt, dt, 1.0);
    assert!((p - 0.5 * dt * ERROR_SAFETY).abs() < 1e-15, "{p}");
    // a large estimate shrinks by at most STEP_SHRINK_MIN
    assert_eq!(next_proposal(dt, 0.0, 1e6), STEP_SHRINK_MIN * dt);
    // a retry shrinks like 1/ratio (a jump's error is linear in dt), at least to STEP_SHRINK_MIN
    assert!((retry_step(dt, 3.0) - dt * ERROR_SAFETY / 3.0).abs() < 1e-15);
    assert_eq!(retry_step(dt, 100.0), STEP_SHRINK_MIN * dt);
}

/// The smooth three-sphere trajectory of `dynamics_integration.rs` (every pair lubricated
/// throughout), run under error control with tolerance `tol`; positions and steps taken.
fn three_spheres(tol: f64, dt_fixed: f64, strain: f64) -> (Vec<Vec3>, u64) {
    let (mut params, simbox, particles) = common::three_spheres();
    params.step.integrator = Integrator::PredictorCorrector;
    params.step.tolerance = Some(tol);
    params.step.dt_fixed = dt_fixed;
    params.step.dt_max = 0.05;
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    while sim.strain() < strain - 1e-12 {
        sim.step(strain).unwrap();
    }
    (sim.particles().position.clone(), sim.steps())
}

/// A frictional run (N = 100, phi = 0.56, mu = 1, CG to round-off so that only the steps
/// differ) to `strain` under the settings `configure` adds: the end positions, steps,
/// rejected steps and the time-averaged shear stresslet.
fn frictional_run(strain: f64, configure: impl Fn(&mut SimParams)) -> (Vec<Vec3>, u64, u64, f64) {
    let (simbox, particles, _) = generate(&PackSpec { n: 100, phi: 0.56, seed: 3, ..PackSpec::default() }).unwrap();
    let mut params = SimParams::default();
    params.model.contact.friction.mu = 1.0;
    params.model.solver.reuse_tol = Some(1e-10);
    configure(&mut params);
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    let mut stress = 0.0;
    while sim.strain() < strain - 1e-12 {
        let r = sim.step(strain).unwrap();
        stress += r.snapshot.stresslets.total()[(0, 1)] * r.dt;
    }
    (sim.particles().position.clone(), sim.steps(), sim.rejected(), stress / sim.time())
}

fn max_distance(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).norm()).fold(0.0, f64::max)
}

/// Reference: for the embedded Euler / Heun pair the controlled step is `dt ~ sqrt(tol)`
/// (the estimate is `dt^2 |dU'|/2`), and Heun's global error `~ dt^2 ~ tol`: a hundred
/// times smaller tolerance takes about ten times the steps and gives about a hundred
/// times smaller error, and the global error stays below the sum of the local tolerances
/// (the estimate is the first-order scheme's error, an upper bound of the second-order
/// one's). Measured against a fixed step 100 times shorter than the finest controlled one.
#[test]
fn global_error_follows_the_tolerance() {
    let strain = 0.4;
    let (coarse, n_coarse) = three_spheres(1e-4, 0.0, strain);
    let (fine, n_fine) = three_spheres(1e-6, 0.0, strain);
    let (reference, _) = three_spheres(0.0, strain / n_fine as f64 / 100.0, strain);
    let (e_coarse, e_fine) = (max_distance(&coarse, &reference), max_distance(&fine, &reference));
    eprintln!("tol 1e-4: {n_coarse} steps, error {e_coarse:.3e}; tol 1e-6: {n_fine} steps, error {e_fine:.3e}");
    let steps_ratio = n_fine as f64 / n_coarse as f64;
    assert!((5.0..20.0).contains(&steps_ratio), "steps {n_coarse} -> {n_fine}: ratio {steps_ratio:.2}, expected about 10");
    let error_ratio = e_coarse / e_fine;
    assert!(error_ratio > 25.0, "error {e_coarse:.3e} -> {e_fine:.3e}: ratio {error_ratio:.1}, expected about 100");
    assert!(e_coarse < n_coarse as f64 * 1e-4, "error {e_coarse:.3e} beyond the {n_coarse} local tolerances");
    assert!(e_fine < n_fine as f64 * 1e-6, "error {e_fine:.3e} beyond the {n_fine} local tolerances");
}

/// A dense frictional suspension (phi = 0.56, mu = 1; contacts forming and breaking,
/// stick-slip transitions, rejected steps): a tighter tolerance takes more steps and comes
/// closer to the converged trajectory, and the global error stays within the sum of the
/// local tolerances. Reference: the run at a tolerance of 1e-7, checked against the
/// displacement rule at disp_max = 3e-5, an independent sequence of steps: every position
/// within 5e-6 a (7.1e-7 measured). That agreement needs the springs of new contacts to
/// start at the touching ([`oobleck::contact::ContactLaw::form`]): started unstretched at
/// the end of the step they formed in, each new contact leaves out a stretch of the order
/// of its sliding displacement over a step, an error of first order in the step that the
/// two step sequences do not share (3.8e-5 a between the same two runs then).
#[test]
fn frictional_run_converges_with_the_tolerance() {
    let strain = 0.02;
    let run = |tol: f64, disp_max: f64| {
        frictional_run(strain, |p| {
            p.step.tolerance = Some(tol);
            p.step.disp_max = disp_max;
        })
    };
    let (reference, _, _, s_ref) = run(1e-7, 1e-3);
    let (loose, n_loose, rej_loose, s_loose) = run(1e-4, 1e-3);
    let (tight, n_tight, rej_tight, s_tight) = run(1e-6, 1e-3);
    // the reference, independently: the displacement rule at a fine step
    let (disp_fine, n_disp_fine, _, s_disp) = run(0.0, 3e-5);
    let e_ref = max_distance(&disp_fine, &reference);
    eprintln!("reference against disp_max 3e-5 ({n_disp_fine} steps): {e_ref:.3e}");
    assert!(e_ref < 5e-6, "the reference and the fine displacement rule differ by {e_ref:.3e}");
    let (e_loose, e_tight) = (max_distance(&loose, &reference), max_distance(&tight, &reference));
    eprintln!("tol 1e-4: {n_loose} steps ({rej_loose} rejected), position error {e_loose:.3e}; tol 1e-6: {n_tight} steps ({rej_tight} rejected), {e_tight:.3e}");
    eprintln!("mean stresslet: reference {s_ref:.4}, disp_max 3e-5 {s_disp:.4}; tol 1e-4 {s_loose:.4}; tol 1e-6 {s_tight:.4}");
    assert!(rej_tight > 0, "the test should exercise rejected steps");
    assert!(n_tight > n_loose, "a tighter tolerance takes more steps: {n_loose} vs {n_tight}");
    assert!(e_tight < 0.1 * e_loose, "a 100 times tighter tolerance: position error {e_loose:.3e} -> {e_tight:.3e}");
    assert!(e_loose < n_loose as f64 * 1e-4, "error {e_loose:.3e} beyond the {n_loose} local tolerances");
    assert!(e_tight < n_tight as f64 * 1e-6, "error {e_tight:.3e} beyond the {n_tight} local tolerances");
}

/// Implicit springs (`time.implicit_springs`) in the stiff case they are for: a dense
/// frictional suspension (phi = 0.56, mu = 1) without the tangential dashpot (tau_t = 0),
/// where the explicit step is held at half the springs' relaxation time against the drag
/// (`SpringStepLimits`). The implicit run takes less than half the steps that limit
/// allows, stays within ten local tolerances of the converged trajectory, and converges to
/// it as the tolerance falls (the implicit dashpot `kt dt` vanishes with the step).
/// Explicit springs under the default limit (their relaxation time against the drag,
/// fraction 1) take at most 0.7 of the steps of half that limit (the default before) and
/// stay within ten local tolerances of the converged trajectory as well: the limit is
/// within the explicit step's stability bound. Reference: explicit springs at a tenth of
/// half the limit, error control at 1e-7.
#[test]
fn implicit_springs_step_beyond_the_explicit_limit() {
    let strain = 0.02;
    let run = |tol: f64, implicit: bool, fraction: f64| {
        let (x, steps, _, stress) = frictional_run(strain, |p| {
            p.step.tolerance = Some(tol);
            p.step.implicit_springs = implicit;
            p.step.spring_step_fraction = fraction;
            p.model.contact.friction.tau_t = 0.0;
        });
        (x, steps, stress)
    };
    let (reference, n_ref, s_ref) = run(1e-7, false, 0.05);
    let (explicit, n_exp, s_exp) = run(1e-5, false, 0.5);
    let (at_limit, n_lim, s_lim) = run(1e-5, false, oobleck::integrate::DEFAULT_SPRING_STEP_FRACTION);
    let e_lim = max_distance(&at_limit, &reference);
    eprintln!("explicit at the default limit: {n_lim} steps, error {e_lim:.3e}, stress {s_lim:.4}");
    assert!(10 * n_lim <= 7 * n_exp, "the default limit should take at most 0.7 of half its steps: {n_lim} against {n_exp}");
    assert!(e_lim < 10.0 * 1e-5, "explicit run at the default limit {e_lim:.3e} from the reference, beyond ten local tolerances");
    let (implicit, n_imp, s_imp) = run(1e-5, true, 0.5);
    let (tight, n_tight, s_tight) = run(1e-6, true, 0.5);
    let (e_exp, e_imp, e_tight) =
        (max_distance(&explicit, &reference), max_distance(&implicit, &reference), max_distance(&tight, &reference));
    eprintln!("reference {n_ref} steps, stress {s_ref:.4}; explicit {n_exp} steps, error {e_exp:.3e}, stress {s_exp:.4}");
    eprintln!("implicit 1e-5: {n_imp} steps, error {e_imp:.3e}, stress {s_imp:.4}; 1e-6: {n_tight} steps, error {e_tight:.3e}, stress {s_tight:.4}");
    assert!(2 * n_imp < n_exp, "implicit springs should step beyond the explicit limit: {n_imp} against {n_exp} steps");
    assert!(e_imp < 10.0 * 1e-5, "implicit run {e_imp:.3e} from the reference, beyond ten local tolerances");
    assert!(e_tight < e_imp / 3.0, "a ten times tighter tolerance: {e_imp:.3e} -> {e_tight:.3e}");
    assert!((s_tight - s_ref).abs() < (s_imp - s_ref).abs(), "stress {s_imp} -> {s_tight}, reference {s_ref}");
}
