//! Hard cases for the solver and the integrator: jammed-density packings, stiff springs,
//! strongly overlapping starts. Each asserts bounds, not just that it ran.

mod common;
use common::random_spheres;
use oobleck::assembly::Drive;
use oobleck::integrate::{Simulation, StepParams, StepReport};
use oobleck::lubrication::Regularisation;
use oobleck::repulsion::Repulsion;
use oobleck::SimParams;
use oobleck_geometry::particles::Particles;
use oobleck_geometry::Vec3;
use oobleck_packing::{generate, PackSpec};

fn max_overlap(sim: &Simulation) -> f64 {
    sim.balance()
        .states()
        .iter()
        .map(|s| s.overlap / sim.particles().radius[s.p as usize].min(sim.particles().radius[s.q as usize]))
        .fold(0.0, f64::max)
}

/// The checks every hard case makes at every step: nothing non-finite (positions,
/// velocities, stresslets), the largest overlap below the bound the test states, the step
/// never below the default `dt_min` (every case here steps by the default rules); and the range of steps taken, to show that dt adapts.
struct Watch {
    overlap_bound: f64,
    worst_overlap: f64,
    dt_lo: f64,
    dt_hi: f64,
    steps: usize,
}

impl Watch {
    fn new(overlap_bound: f64) -> Self {
        Watch { overlap_bound, worst_overlap: 0.0, dt_lo: f64::INFINITY, dt_hi: 0.0, steps: 0 }
    }

    fn check(&mut self, sim: &Simulation, r: &StepReport) {
        let k = self.steps;
        assert!(sim.particles().position.iter().all(|x| x.iter().all(|c| c.is_finite())), "step {k}: non-finite position");
        let v = sim.velocities();
        assert!(
            v.du.iter().chain(&v.dw).all(|u| u.iter().all(|c| c.is_finite())) && v.gamma_dot.is_finite(),
            "step {k}: non-finite velocity"
        );
        assert!(r.snapshot.stresslets.total().iter().all(|s| s.is_finite()), "step {k}: non-finite stress");
        // overlaps at the start of the step and at the last solve of the step
        let overlap = r.snapshot.census.max_overlap.max(max_overlap(sim));
        self.worst_overlap = self.worst_overlap.max(overlap);
        assert!(overlap < self.overlap_bound, "step {k}: overlap {overlap} above the bound {}", self.overlap_bound);
        assert!(r.dt >= StepParams::default().dt_min && r.dt.is_finite(), "step {k}: dt {} below dt_min", r.dt);
        self.dt_lo = self.dt_lo.min(r.dt);
        self.dt_hi = self.dt_hi.max(r.dt);
        self.steps += 1;
    }
}

/// Frictionless phi = 0.64 (near random close packing of the 1:1.4 system) under rate
/// control over strain 0.02 with kn = 1e4: every step solves with finite velocities and
/// stress; overlaps stay below 5 % of a (kn delta balances contact loads of O(100) F0 at
/// this density); and the adaptive step shrinks below dt_max / 10 (the non-affine speeds
/// are O(10) gamma_dot a near jamming, so disp_max / speed ~ 1e-4 while dt_max = 1e-2).
#[test]
fn phi_064_rate_control_stays_bounded() {
    let (simbox, particles, _) = generate(&PackSpec { n: 200, phi: 0.64, seed: 5, ..PackSpec::default() }).unwrap();
    let mut sim = Simulation::from_packing(SimParams::default(), simbox, particles, 0.0).unwrap();
    let mut watch = Watch::new(0.05);
    while sim.strain() < 0.02 - 1e-12 {
        let r = sim.step(0.02).unwrap();
        watch.check(&sim, &r);
    }
    eprintln!("phi 0.64: {} steps, dt {:.2e} to {:.2e}, largest overlap {:.4}", watch.steps, watch.dt_lo, watch.dt_hi, watch.worst_overlap);
    assert!(watch.dt_lo < StepParams::default().dt_max * 0.1, "dt adapts: {}", watch.dt_lo);
}

/// Stiff springs (kn = 1e6 F0/a): overlaps stay below 1e-3 a (force balance: the contact
/// loads here are O(100 F0), so kn delta ~ load gives delta ~ 1e-4); no NaN; the step
/// adapts (the error estimate of the default tolerance sets it, not the cap): it stays
/// below dt_max / 2 and varies from step to step by more than 10 %.
#[test]
fn stiff_springs_keep_overlaps_tiny() {
    let (simbox, particles, _) = generate(&PackSpec { n: 150, phi: 0.55, seed: 2, ..PackSpec::default() }).unwrap();
    let mut params = SimParams::default();
    params.model.contact.kn = 1e6;
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    let mut watch = Watch::new(1e-3);
    while sim.strain() < 0.02 - 1e-12 {
        let r = sim.step(0.02).unwrap();
        // the last step is shortened to land on the strain: leave it out of the range
        if sim.strain() < 0.02 - 1e-12 {
            watch.check(&sim, &r);
        }
    }
    eprintln!("kn 1e6: {} steps, dt {:.2e} to {:.2e}, largest overlap {:.2e}", watch.steps, watch.dt_lo, watch.dt_hi, watch.worst_overlap);
    assert!(
        watch.dt_hi < 0.5 * StepParams::default().dt_max && watch.dt_hi > 1.1 * watch.dt_lo,
        "dt adapts: {} to {}",
        watch.dt_lo,
        watch.dt_hi
    );
}

/// A start with overlaps up to 15 % of a: the springs push the spheres apart without
/// numerical trouble (no NaN, the overlap never grows beyond its start, well below the
/// runaway limit MAX_OVERLAP = 0.3), and within strain 0.1 the largest overlap falls below
/// half its start (the overlap relaxation time is about R/kn ~ (1/(4 delta))/kn ~ 0.03
/// here). The step adapts: short while the springs drive fast relaxation (disp_max over
/// speeds ~ kn overlap / R), then longer (at least 3 times) once they have relaxed.
#[test]
fn overlapping_start_relaxes() {
    let (simbox, particles) = random_spheres(80, 12.0, 1.4, -0.15, 4);
    let mut sim = Simulation::from_packing(SimParams::default(), simbox, particles, 0.0).unwrap();
    let r = sim.step(0.01).unwrap();
    let initial = r.snapshot.census.max_overlap;
    assert!(initial > 0.05 && initial <= 0.15 + 1e-12, "initial overlap {initial}");
    let mut watch = Watch::new(initial + 1e-12);
    watch.check(&sim, &r);
    let dt_start = r.dt;
    while sim.strain() < 0.1 - 1e-12 {
        let r = sim.step(0.1).unwrap();
        watch.check(&sim, &r);
    }
    let r = sim.step(0.2).unwrap();
    watch.check(&sim, &r);
    let last = max_overlap(&sim);
    eprintln!(
        "15 % start: {} steps, dt {dt_start:.2e} first, {:.2e} to {:.2e}, overlap {initial:.3} -> {last:.3}",
        watch.steps, watch.dt_lo, watch.dt_hi
    );
    assert!(last < 0.5 * initial, "overlap {initial} -> {last}");
    assert!(watch.dt_hi > 3.0 * dt_start, "dt adapts: first {dt_start}, largest {}", watch.dt_hi);
}

/// A start with overlaps beyond the runaway bound MAX_OVERLAP = 0.3 of the smaller radius
/// stops at the first step with a diagnostic that names the largest overlap and its pair,
/// and leaves the state as it was. Three overlapping pairs of unit spheres, overlaps 0.35
/// (particles 0 and 1), then 0.1 and 0.45 (the last four particles), with a lattice of
/// separated spheres between them in the numbering, so that the census runs over several
/// blocks of pairs: the error names the 0.45 pair, the last two particles, not the first
/// pair beyond the bound.
#[test]
fn runaway_overlap_names_the_worst_pair() {
    let l = 40.0;
    let simbox = oobleck_geometry::SimBox::new_3d(l, l, l);
    let pair = |x: Vec3, overlap: f64| [x, x + Vec3::new(2.0 - overlap, 0.0, 0.0)];
    let mut position = Vec::from(pair(Vec3::new(5.0, 5.0, 5.0), 0.35));
    // gap 0.05 between lattice neighbours: more than two blocks of 1024 pairs
    for i in 0..12 {
        for j in 0..12 {
            for k in 0..6 {
                position.push(Vec3::new(1.5 + 2.05 * i as f64, 12.0 + 2.05 * j as f64, 12.0 + 2.05 * k as f64));
            }
        }
    }
    position.extend(pair(Vec3::new(17.0, 5.0, 5.0), 0.1));
    position.extend(pair(Vec3::new(29.0, 5.0, 5.0), 0.45));
    let n = position.len();
    let particles = Particles { position: position.clone(), radius: vec![1.0; n], species: vec![0; n] };
    let mut sim = Simulation::from_packing(SimParams::default(), simbox, particles, 0.0).unwrap();
    let err = sim.step(0.01).unwrap_err();
    // the pairs of the evaluation the census ran over
    assert!(sim.balance().states().len() > 2048, "{} pairs", sim.balance().states().len());
    match err {
        oobleck::integrate::StepError::RunawayOverlap { overlap, p, q, step, .. } => {
            assert!((overlap - 0.45).abs() < 1e-9, "overlap {overlap}");
            assert_eq!((p as usize, q as usize, step), (n - 2, n - 1, 0));
        }
        other => panic!("expected a runaway overlap, got {other}"),
    }
    assert_eq!(sim.particles().position, position, "the state is unchanged");
    assert_eq!(sim.strain(), 0.0);
}

// ------------------------------------------------------------------------------------------------
// Two spheres pushed together by a constant force
// ------------------------------------------------------------------------------------------------

/// Constant force pressing the two spheres together, F0 (= 6 pi eta0 a^2 gamma_dot).
const PUSH: f64 = 1.0;
/// Regularisation gap of the squeeze tests (`shift`: the lubrication is evaluated at xi + delta).
const SQUEEZE_DELTA: f64 = 1e-6;

/// Bound on the drift of the model-minus-exact squeeze resistance over gaps 1e-5 to 1e-2:
/// the omitted `xi ln(1/xi)` terms of `X^A_11 - X^A_12`, with an O(1) coefficient, are at
/// most ~5e-2 at xi = 1e-2; 0.01 leaves a factor 4 over the measured drift 2.4e-3.
const SQUEEZE_TRUNCATION: f64 = 0.01;

/// Squeeze resistance of two equal spheres in the model, units of 6 pi eta a: the one-body
/// drags of both plus twice the near-field X^A_11 at the regularised gap `x`,
/// `1 + 2 (1/(4x) + (9/40) ln(1/x))` (Jeffrey & Onishi, J. Fluid Mech. 139, 261 (1984),
/// sect. 3, lambda = 1: g1 = 2 l^2/(1+l)^3 = 1/4, g2 = l(1+7l+l^2)/(5(1+l)^3) = 9/40).
/// Written out here, independently of `oobleck::lubrication`.
fn squeeze_resistance(x: f64) -> f64 {
    1.0 + 2.0 * (0.25 / x + 0.225 * (1.0 / x).ln())
}

/// Time for the gap to close from `h0` to `h` at constant force `f`: the integral of
/// `dh / |dh/dt|` with `|dh/dt| = 2 f / squeeze_resistance(h + delta)`, in closed form
/// (`int ln(1/x) dx = x (1 + ln(1/x))`).
fn closing_time(h0: f64, h: f64, f: f64, delta: f64) -> f64 {
    let (x0, x1) = (h0 + delta, h + delta);
    let log_part = |x: f64| x * (1.0 + (1.0 / x).ln());
    ((x0 - x1) + 0.5 * (x0 / x1).ln() + 0.45 * (log_part(x0) - log_part(x1))) / (2.0 * f)
}

/// Two unit spheres at gap `h` along the vorticity axis z, pushed together by `PUSH`, in a
/// simulation with `shift` regularisation at `SQUEEZE_DELTA` and the default contact springs
/// (inactive: the spheres never touch in these tests). Along z the imposed shear moves
/// both spheres alike and exerts no pair force (`n.E.n = 0`, `E.n = 0`), so the lubrication
/// alone resists the push, whatever the shear rate.
fn pushed_pair(h: f64) -> Simulation {
    let l = 12.0;
    let simbox = oobleck_geometry::SimBox::new_3d(l, l, l);
    let xp = Vec3::new(6.0, 6.0, 4.0);
    let xq = xp + Vec3::new(0.0, 0.0, 2.0 + h);
    let particles = Particles { position: vec![xp, xq], radius: vec![1.0, 1.0], species: vec![0, 0] };
    let mut params = SimParams::default();
    params.model.lubrication.regularisation = Regularisation::Shift;
    params.model.lubrication.delta = SQUEEZE_DELTA;
    // the solved speed is compared with the law to 1e-8: solve to round-off
    params.model.solver.reuse_tol = Some(1e-12);
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    sim.set_external_forces(vec![Vec3::new(0.0, 0.0, PUSH), Vec3::new(0.0, 0.0, -PUSH)]);
    sim
}

/// Surface gap and approach speed `dh/dt` of the pair (from the velocities of the solve at
/// the start of the last step, i.e. at the gap `h` of that configuration).
fn gap_and_speed(sim: &Simulation) -> (f64, f64) {
    let x = sim.last_positions();
    let h = (x[1] - x[0]).norm() - 2.0;
    let v = sim.velocities();
    (h, (v.du[1] - v.du[0]).z)
}

/// The exact `X^A_11 - X^A_12` of two equal spheres (squeeze resistance including the
/// far field) at the tabulated gaps `xi <= 0.01`, from the reference table of Townsend
/// (Phys. Fluids 35, 127126 (2023); data/reference/README.md).
fn exact_squeeze_resistance() -> Vec<(f64, f64)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/reference/two_sphere_resistance_scalars.txt");
    let text = std::fs::read_to_string(path).unwrap();
    let mut x11 = Vec::new();
    let mut x12 = Vec::new();
    for line in text.lines().skip(2) {
        let v: Vec<f64> = line.split_whitespace().map(|t| t.parse().unwrap()).collect();
        let (xi, lambda, gamma, xa) = (v[0] - 2.0, v[1], v[2], v[3]);
        if lambda == 1.0 && xi <= 0.01 + 1e-12 {
            if gamma == 0.0 {
                x11.push((xi, xa))
            } else {
                x12.push((xi, xa))
            }
        }
    }
    assert_eq!(x11.len(), x12.len());
    x11.iter()
        .zip(&x12)
        .map(|(a, b)| {
            assert!((a.0 - b.0).abs() < 1e-12);
            (a.0, a.1 - b.1)
        })
        .collect()
}

/// Reference: the squeeze flow between two equal spheres. The solved approach speed at the
/// regularised gap `x = h + delta` must be `dh/dt = -2F / (1 + 2 X^A_11(x))` with the
/// Jeffrey & Onishi near-field X^A_11 written out independently ([`squeeze_resistance`]):
/// relative error 1e-8 (the reused-factor CG solves to a residual 1e-10) at gaps 1e-6 to
/// 1e-2. And that law must be the exact two-sphere hydrodynamics up to the O(1) terms it
/// omits: against Townsend's tabulated `X^A_11 - X^A_12`, the model's resistance differs by
/// less than 1 (in 6 pi eta a; the model keeps 1 for the two one-body drags where the exact
/// O(1) constant of `X^A_11 - X^A_12` is what it is), i.e. by < 2e-5 relative at xi = 1e-5,
/// and that difference is the same constant at every tabulated gap 1e-5 to 1e-2 up to the
/// omitted `xi ln(1/xi)` terms ([`SQUEEZE_TRUNCATION`]): a wrong 1/xi or log coefficient
/// would make it drift like 1/xi or ln(1/xi). (Measured: -0.3456 at 1e-5, -0.3480 at 1e-2.)
#[test]
fn squeeze_speed_is_the_lubrication_law_down_to_gap_1e_6() {
    let mut worst = 0.0f64;
    for h in [1e-6, 3e-6, 1e-5, 1e-4, 1e-3, 1e-2] {
        let mut sim = pushed_pair(h);
        sim.step(1.0).unwrap();
        let (h0, speed) = gap_and_speed(&sim);
        assert!((h0 - h).abs() < 1e-12);
        let law = -2.0 * PUSH / squeeze_resistance(h + SQUEEZE_DELTA);
        let err = (speed - law).abs() / law.abs();
        eprintln!("gap {h:e}: dh/dt {speed:.9e}, law {law:.9e}, relative error {err:.2e}");
        worst = worst.max(err);
    }
    assert!(worst < 1e-8, "approach speed vs the lubrication law: worst relative error {worst:e}");
    let table = exact_squeeze_resistance();
    let offset = squeeze_resistance(table[0].0) - table[0].1;
    for &(xi, exact) in &table {
        let model = squeeze_resistance(xi);
        eprintln!("xi {xi:e}: model {model:.6}, exact {exact:.6}, difference {:.4}", model - exact);
        assert!((model - exact).abs() < 1.0, "xi {xi}: model {model} vs exact {exact}");
        assert!((model - exact - offset).abs() < SQUEEZE_TRUNCATION, "xi {xi}: the difference drifts from {offset} to {}", model - exact);
    }
}

/// Two spheres pushed together by a constant force F = 1 F0 from gap 0.4 to gap 1e-6 under
/// `shift` regularisation (delta = 1e-6): lubrication alone resists, so the gap must close
/// as `dh/dt = -2F / (1 + 2 X^A_11(h + delta))` ([`squeeze_resistance`]). Checked at every step:
/// the gap stays positive and decreases, the solved speed is that law (relative 1e-8), no
/// NaN, no overlap; the elapsed time when the gap is h equals the closed-form
/// [`closing_time`] to within the predictor-corrector's error (in the lubrication regime
/// `d(h + delta)/dt ~ -z (h + delta)/dt` with z = 4 F dt; Heun's step decays by
/// 1 - z + z^2/2 instead of e^-z, z^3/6 too little, so after `steps` steps the gap is
/// reached later by at most steps z^3/24; z <= 4 F dt_max = 0.04); and the step adapts,
/// from disp_max / speed at the open gap up to the dt_max cap as the speed falls (~4 F h).
#[test]
fn pushed_pair_closes_by_the_lubrication_law_and_stays_apart() {
    let h_start = 0.4;
    let h_end = 1e-6;
    let mut sim = pushed_pair(h_start);
    let (mut dt_first, mut steps) = (0.0, 0);
    let mut dt_last: f64;
    let mut last_gap = f64::INFINITY;
    let mut worst_speed = 0.0f64;
    let mut worst_time = 0.0f64;
    loop {
        let r = sim.step(1e6).unwrap();
        let (h, speed) = gap_and_speed(&sim);
        assert!(h > 0.0 && h < last_gap, "step {steps}: gap {h:e} after {last_gap:e}");
        assert!(speed.is_finite() && r.snapshot.census.max_overlap == 0.0);
        let law = -2.0 * PUSH / squeeze_resistance(h + SQUEEZE_DELTA);
        worst_speed = worst_speed.max((speed - law).abs() / law.abs());
        let t = sim.time() - r.dt; // the time of the configuration at gap h
        worst_time = worst_time.max((t - closing_time(h_start, h, PUSH, SQUEEZE_DELTA)).abs());
        if steps == 0 {
            dt_first = r.dt;
        }
        dt_last = r.dt;
        steps += 1;
        last_gap = h;
        if h < h_end {
            break;
        }
        assert!(steps < 10_000, "the gap should reach {h_end:e}: it is {h:e}");
    }
    let end_gap = (sim.particles().position[1] - sim.particles().position[0]).norm() - 2.0;
    assert!(end_gap > 0.0, "gap after the last step {end_gap:e}");
    eprintln!("{steps} steps to gap {last_gap:e}; dt {dt_first:.3e} -> {dt_last:.3e}; speed error {worst_speed:.2e}; time error {worst_time:.2e} (closing time {:.4})", closing_time(h_start, last_gap, PUSH, SQUEEZE_DELTA));
    assert!(worst_speed < 1e-8, "approach speed vs the lubrication law: {worst_speed:e}");
    let z = 4.0 * PUSH * StepParams::default().dt_max;
    let time_tol = steps as f64 * z.powi(3) / 24.0;
    assert!(worst_time < time_tol, "time vs the closed-form closing time: {worst_time:e} (bound {time_tol:e})");
    let dt_cap = StepParams::default().dt_max;
    assert!(dt_first < 0.5 * dt_cap && (dt_last - dt_cap).abs() < 1e-12, "dt adapts: {dt_first} -> {dt_last}");
}

// ------------------------------------------------------------------------------------------------
// Frictional jamming under stress control
// ------------------------------------------------------------------------------------------------

/// Imposed shear stress of the jamming test, units of sigma_0 = F_R0/(6 pi a^2): ten times
/// the stress scale of the repulsion, so the repulsion cannot keep the spheres apart and the
/// contacts carry the load (the frictional branch of Mari et al., PNAS 112, 15326 (2015)).
const JAM_STRESS: f64 = 10.0;

/// The shear rate of each step of a stress-controlled run of 150 spheres at phi = 0.60
/// with friction `mu` (always on in contact) and double-layer repulsion F_R0 = 1 (the force
/// unit; Debye length 0.02 a), kn = 2000 sigma and kt = kn/2 (as in the dst study), until
/// time `t_end` (units 6 pi eta0 a^2 / F_R0), each step checked by `watch`.
fn stress_controlled_run(mu: f64, t_end: f64, watch: &mut Watch) -> (Vec<(f64, f64)>, Simulation) {
    let (simbox, particles, _) = generate(&PackSpec { n: 100, phi: 0.60, seed: 11, ..PackSpec::default() }).unwrap();
    let mut params = SimParams::default();
    let m = &mut params.model;
    m.drive = Drive::Stress(JAM_STRESS);
    m.repulsion = Some(Repulsion { force: 1.0, debye_length: 0.02 });
    m.contact.friction.mu = mu;
    m.contact.kn = 2000.0 * JAM_STRESS;
    m.contact.friction.kt = 1000.0 * JAM_STRESS;
    let mut sim = Simulation::from_packing(params, simbox, particles, 0.0).unwrap();
    let mut rates = Vec::new();
    while sim.time() < t_end {
        let r = sim.step(f64::INFINITY).unwrap();
        watch.check(&sim, &r);
        rates.push((sim.time() - r.dt, r.snapshot.gamma_dot));
    }
    (rates, sim)
}

/// Mean shear rate over the last fifth of the run's time (dt weighted).
fn late_rate(rates: &[(f64, f64)], t_end: f64) -> f64 {
    let from = 0.8 * t_end;
    let mut w = 0.0;
    let mut sum = 0.0;
    for pair in rates.windows(2) {
        let ((t0, g), (t1, _)) = (pair[0], pair[1]);
        if t0 >= from {
            sum += g * (t1 - t0);
            w += t1 - t0;
        }
    }
    sum / w
}

/// mu = 1 at phi = 0.60 under stress control: above frictional jamming (phi_J = 0.570 +-
/// 0.004 for mu = 1, docs/studies.md; about 0.58 in Mari et al., J. Rheol. 58, 1693 (2014))
/// and below frictionless jamming (about 0.64), so at a stress well above the critical
/// load the frictional suspension must stop flowing while the frictionless one at the same
/// density and stress keeps flowing. Over time 1.2 (strain ~0.025; N = 100 to stay fast):
/// with mu = 1 the mean rate of the last fifth falls below 1/10 of the initial rate (the
/// initial configuration has no contacts, so both runs start at the same lubrication-only
/// rate) and below 1/5 of the frictionless run's, while the frictionless run keeps more than
/// 0.3 of its initial rate; no NaN, overlaps below 5 % of a, dt never below dt_min and
/// varying by more than a factor 2. (Measured: late/start 0.053 with mu = 1, 0.69 with mu = 0.)
#[test]
fn frictional_phi_060_jams_under_stress_control() {
    let t_end = 1.2;
    let mut frictional = Watch::new(0.05);
    let (rates, sim) = stress_controlled_run(1.0, t_end, &mut frictional);
    let mut frictionless = Watch::new(0.05);
    let (rates0, _) = stress_controlled_run(0.0, t_end, &mut frictionless);
    let start = rates[0].1;
    assert!((start - rates0[0].1).abs() < 1e-9 * start, "same start: {start} vs {}", rates0[0].1);
    let (late, late0) = (late_rate(&rates, t_end), late_rate(&rates0, t_end));
    eprintln!(
        "phi 0.60, sigma {JAM_STRESS}: start rate {start:.4e}; late rate mu=1 {late:.4e} (strain {:.4}, {} steps, dt {:.2e} to {:.2e}, overlap {:.4}), mu=0 {late0:.4e} ({} steps, overlap {:.4})",
        sim.strain(), frictional.steps, frictional.dt_lo, frictional.dt_hi, frictional.worst_overlap, frictionless.steps, frictionless.worst_overlap
    );
    assert!(late < start / 10.0, "mu = 1 jams: late rate {late:e} vs start {start:e}");
    assert!(late < late0 / 5.0, "mu = 1 {late:e} vs mu = 0 {late0:e}");
    assert!(late0 > 0.3 * start, "mu = 0 keeps flowing: late rate {late0:e} vs start {start:e}");
    assert!(frictional.dt_hi > 2.0 * frictional.dt_lo, "dt adapts: {} to {}", frictional.dt_lo, frictional.dt_hi);
}
