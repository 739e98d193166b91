//! The in-contact dashpot of the `lfdem` model against the formulas of the C++ LF-DEM code
//! (ryseto/LF_DEM 00fa7cc0, `ContactDashpot.cpp`, `LubricationFunctions.h`), written out
//! here independently of `oobleck::contact::lfdem`, and the relaxation of a pressed pair.

use oobleck::assembly::{BalanceModel, ForceBalance};
use oobleck::contact::ContactModel;
use oobleck::integrate::Simulation;
use oobleck::lubrication::Lubrication;
use oobleck::SimParams;
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;

mod common;

const KN: f64 = 2000.0;
const TAU: f64 = 1e-3;
const DELTA: f64 = 1e-3;

// The near-field coefficient functions of the C++ code (J&O 1984, Jeffrey 1992 forms).
fn g1_xa(l: f64) -> f64 {
    2.0 * l * l / (1.0 + l).powi(3)
}
fn g2_ya(l: f64) -> f64 {
    (4.0 / 15.0) * l * (2.0 + l + 2.0 * l * l) / (1.0 + l).powi(3)
}
fn g2_yb(l: f64) -> f64 {
    -(1.0 / 5.0) * l * (4.0 + l) / (1.0 + l).powi(2)
}
fn g2_yc(l: f64) -> f64 {
    (2.0 / 5.0) * l / (1.0 + l)
}
fn g4_yc(l: f64) -> f64 {
    (4.0 / 5.0) * l * l / (1.0 + l).powi(4)
}

/// The scalars of that code's dashpot for spheres `a0`, `a1`: XA[0], XA[1], YA[0], YA[1],
/// YB[0], YB[2], YC[0], YC[1] (in its notation), in units of `6 pi eta a`.
struct Dashpot {
    xa: [f64; 2],
    ya: [f64; 2],
    yb0: f64,
    yb2: f64,
    yc: [f64; 2],
}

fn dashpot(a0: f64, a1: f64, tangential: bool) -> Dashpot {
    let l = a1 / a0;
    let ro = a0 + a1;
    let nf = 4.0 * KN * TAU;
    let lf = if tangential { (1.0 / DELTA).ln() } else { 0.0 };
    Dashpot {
        xa: [a0 * g1_xa(l) * nf, ro / 2.0 * (-2.0 / (1.0 + l)) * g1_xa(l) * nf],
        ya: [a0 * g2_ya(l) * lf, ro / 2.0 * (-2.0 / (1.0 + l)) * g2_ya(l) * lf],
        yb0: a0 * a0 * (2.0 / 3.0) * g2_yb(l) * lf,
        yb2: ro * ro / 6.0 * (4.0 * l * l / (1.0 + l).powi(2)) * g2_yb(1.0 / l) * lf,
        yc: [a0.powi(3) * (4.0 / 3.0) * g2_yc(l) * lf, ro.powi(3) / 6.0 * g4_yc(l) * lf],
    }
}

/// The `lfdem` model at lubrication `level` with friction `mu` (no tangential dashpot), no
/// Einstein stresslet.
fn params(level: Lubrication, mu: f64) -> SimParams {
    let mut p = SimParams::default();
    let m = &mut p.model;
    m.contact.model = ContactModel::Lfdem;
    m.lubrication.level = level;
    m.lubrication.delta = DELTA;
    m.contact.kn = KN;
    m.contact.tau = TAU;
    m.one_body.einstein_stresslet = false;
    m.contact.friction.mu = mu;
    m.contact.friction.tau_t = 0.0;
    p
}

/// Two spheres of radii `a0`, `a1` overlapping by `overlap` along `n`, in a box large enough
/// that no image interacts.
fn pair(a0: f64, a1: f64, n: Vec3, overlap: f64) -> (SimBox, Particles) {
    let simbox = SimBox::new_3d(20.0, 20.0, 20.0);
    let x0 = Vec3::new(10.0, 10.0, 10.0);
    let x1 = x0 + n.normalize() * (a0 + a1 - overlap);
    (simbox, Particles { position: vec![x0, x1], radius: vec![a0, a1], species: vec![0, 1] })
}

/// Reference: `ContactDashpot::getForceOnP0_nonaffine` and the C blocks of
/// `ContactDashpot::RFU_DBlocks`/`RFU_ODBlock` with the scalars of `calcDashpotResistances`
/// (written out above): the force on sphere 0 for random velocities of both spheres is
/// `-(XA0 n n.v0 + XA1 n n.v1) - YA0 (I - n n) v0 - YA1 (I - n n) v1 - YB0 n x w0 - YB2 n x w1`,
/// the torque on sphere 0 for rotations alone `-(YC0 w0 + YC1 w1)` tangentially; at size
/// ratios 1, 1.4 and 1/1.4, with tangential lubrication (log terms on) and at squeeze level
/// without friction (log terms off, the normal part alone). Read off the assembled matrix
/// of a pair in contact (lubrication is off there), minus the one-body drag.
#[test]
fn in_contact_blocks_equal_the_cpp_codes_formulas() {
    let n = Vec3::new(0.3, -0.5, 0.8).normalize();
    let nn = n * n.transpose();
    let t = |v: &Vec3| v - nn * v;
    let (v0, v1) = (Vec3::new(0.4, -1.1, 0.3), Vec3::new(-0.7, 0.2, 0.9));
    let (w0, w1) = (Vec3::new(0.5, 0.8, -0.6), Vec3::new(-0.2, 0.3, 1.1));
    for (a0, a1) in [(1.0, 1.0), (1.0, 1.4), (1.4, 1.0)] {
        for (lub, tangential) in [(Lubrication::Tangential, true), (Lubrication::Squeeze, false)] {
            let params = params(lub, 0.0);
            let (simbox, p) = pair(a0, a1, n, 0.01);
            let model = BalanceModel::new(&params.model, p.packing_fraction(&simbox));
            let d = model.d;
            let mut b = ForceBalance::new(model, &p.radius, &p.species, vec![(0, 1)]).unwrap();
            b.assemble_at(&simbox, &p.position, &p.radius, &p.species);
            assert!(b.states()[0].lub.is_none() && b.states()[0].contact.as_ref().is_some_and(|c| c.dashpot.is_some()));
            let mut r = b.dense_matrix();
            for (i, a) in [a0, a1].iter().enumerate() {
                for c in 0..3 {
                    r[(i * d + c, i * d + c)] -= a;
                    if d == 6 {
                        r[(i * d + 3 + c, i * d + 3 + c)] -= 4.0 / 3.0 * a.powi(3);
                    }
                }
            }
            let mut x = nalgebra::DVector::zeros(2 * d);
            for c in 0..3 {
                x[c] = v0[c];
                x[d + c] = v1[c];
                if d == 6 {
                    x[3 + c] = w0[c];
                    x[d + 3 + c] = w1[c];
                }
            }
            let f = -(&r * &x);
            let k = dashpot(a0, a1, tangential);
            let (w0, w1) = if d == 6 { (w0, w1) } else { (Vec3::zeros(), Vec3::zeros()) };
            let expected = -(n * (k.xa[0] * n.dot(&v0) + k.xa[1] * n.dot(&v1)))
                - t(&v0) * k.ya[0]
                - t(&v1) * k.ya[1]
                - n.cross(&w0) * k.yb0
                - n.cross(&w1) * k.yb2;
            let got = Vec3::new(f[0], f[1], f[2]);
            let scale = expected.norm();
            assert!((got - expected).norm() <= 1e-12 * scale, "a = ({a0}, {a1}) {lub:?}: force {got} against {expected}");
            if d == 6 {
                let mut xr = nalgebra::DVector::zeros(2 * d);
                for c in 0..3 {
                    xr[3 + c] = w0[c];
                    xr[d + 3 + c] = w1[c];
                }
                let tr = -(&r * &xr);
                let torque = Vec3::new(tr[3], tr[4], tr[5]);
                let expected = -(t(&w0) * k.yc[0] + t(&w1) * k.yc[1]);
                assert!((torque - expected).norm() <= 1e-12 * expected.norm(), "a = ({a0}, {a1}): torque {torque} against {expected}");
            } else {
                assert_eq!(d, 3, "squeeze level without friction solves no rotations");
            }
        }
    }
}

/// Reference: `ContactDashpot::getRFU_Uinf`: the imposed flow loads the dashpot with the force
/// of its A and B~ blocks on the affine velocities, `F0 = -(XA0 n n + YA0 (I - n n)) (U_inf(x0) -
/// U_inf(x1)) - (YB0 + YB2) n x Omega_inf` (the A blocks depend on the relative velocity only),
/// `-F0` on sphere 1, and the torques `a0 n x F0` and `a1 n x F0`: the right-hand side per unit
/// shear rate of a pair in contact, U_inf = y e_x, Omega_inf = -e_z/2, with friction on.
#[test]
fn the_imposed_flow_loads_the_dashpot_as_in_the_cpp_code() {
    let n = Vec3::new(0.6, 0.7, -0.2).normalize();
    let nn = n * n.transpose();
    for (a0, a1) in [(1.0, 1.0), (1.0, 1.4), (1.4, 1.0)] {
        let params = params(Lubrication::Tangential, 1.0);
        let (simbox, p) = pair(a0, a1, n, 0.01);
        let model = BalanceModel::new(&params.model, p.packing_fraction(&simbox));
        let mut b = ForceBalance::new(model, &p.radius, &p.species, vec![(0, 1)]).unwrap();
        b.assemble_at(&simbox, &p.position, &p.radius, &p.species);
        let (rate, _) = b.rhs_parts();
        let r = p.position[1] - p.position[0];
        let du = -Vec3::new(r.y, 0.0, 0.0);
        let w_inf = Vec3::new(0.0, 0.0, -0.5);
        let k = dashpot(a0, a1, true);
        let f0 = -(nn * du * k.xa[0] + (du - nn * du) * k.ya[0]) - n.cross(&w_inf) * (k.yb0 + k.yb2);
        let expected = [f0, n.cross(&f0) * a0, -f0, n.cross(&f0) * a1];
        for (block, e) in expected.iter().enumerate() {
            let got = Vec3::new(rate[3 * block], rate[3 * block + 1], rate[3 * block + 2]);
            assert!((got - e).norm() <= 1e-12 * f0.norm(), "a = ({a0}, {a1}) block {block}: {got} against {e}");
        }
    }
}

/// Reference: a pressed pair relaxes exponentially. Two spheres touching along the
/// vorticity axis (where the shear neither presses nor pulls them and no tangential motion
/// arises) with overlap `delta`: the spring `k delta` with `k = kn (a0 + a1)/2` (the code's
/// springs per unit mean radius) pushes them apart against the dashpot `X = a0 g1(lambda) 4 kn
/// tau` on their relative velocity and the Stokes drags `a0`, `a1`; with the mobilities
/// `m = 1/a0 + 1/a1` the relative velocity is `k delta m / (1 + X m)`, so the overlap decays
/// with the time constant `T = (1 + X m) / (k m)`. Integrated by the simulation to `3 T`;
/// within 0.5 % of `delta0 exp(-t/T)` at every step.
#[test]
fn a_pressed_pair_relaxes_with_the_time_constant_of_its_spring_and_dashpot() {
    for (a0, a1) in [(1.0, 1.0), (1.0, 1.4)] {
        let delta0 = 0.02;
        let (simbox, p) = pair(a0, a1, Vec3::new(0.0, 0.0, 1.0), delta0);
        let l = a1 / a0;
        let k = KN * (a0 + a1) / 2.0;
        let x = a0 * g1_xa(l) * 4.0 * KN * TAU;
        let m = 1.0 / a0 + 1.0 / a1;
        let t_relax = (1.0 + x * m) / (k * m);
        let mut params = params(Lubrication::Tangential, 0.0);
        params.step.dt_fixed = t_relax / 200.0;
        let mut sim = Simulation::from_packing(params, simbox, p, 0.0).unwrap();
        let end = 3.0 * t_relax;
        let mut checked = 0;
        while sim.time() < end {
            sim.step(f64::INFINITY).unwrap();
            let overlap = a0 + a1 - sim.simbox().separation(&sim.particles().position[0], &sim.particles().position[1]).norm();
            let expected = delta0 * (-sim.time() / t_relax).exp();
            assert!(
                (overlap - expected).abs() <= 5e-3 * expected,
                "a = ({a0}, {a1}), t = {}: overlap {overlap} against {expected}",
                sim.time()
            );
            checked += 1;
        }
        assert!(checked >= 500);
    }
}

/// Reference: linearity of the force balance. The velocities are the sum of the responses
/// `R^-1 b` to each source of the right-hand side, so the stress split by source
/// (`ForceBalance::stresslets_by_source`) must (a) add up to the stress split by force, and
/// (b) give each part as its force's virial plus the lubrication stresslet of its source's
/// response, here computed with a dense LU solve of the assembled matrix against the
/// springs' and the repulsion's forces and torques assembled in the test. A dense random
/// packing with overlaps, friction (random stretches) and repulsion, at size ratio 1.4.
#[test]
fn the_stress_split_by_source_is_the_sum_of_the_responses() {
    use oobleck::lubrication::StressletConvention;
    use oobleck::repulsion::Repulsion;
    let (simbox, p) = common::random_spheres(55, 11.0, 1.4, -0.05, 4);
    let mut params = params(Lubrication::Tangential, 1.0);
    let m = &mut params.model;
    m.contact.friction.kt = 500.0;
    m.repulsion = Some(Repulsion { force: 3.0, debye_length: 0.05 });
    m.solver.reuse_max_iter = 0;
    m.solver.refactor_after = 0;
    let model = BalanceModel::new(&params.model, p.packing_fraction(&simbox));
    let d = model.d;
    let pairs: Vec<(u32, u32)> =
        oobleck_geometry::neighbour::brute_force_pairs(&simbox, &p.position, |i, j| p.radius[i] + p.radius[j] + 1.5)
            .into_iter()
            .map(|(i, j)| (i as u32, j as u32))
            .collect();
    let mut b = ForceBalance::new(model, &p.radius, &p.species, pairs.clone()).unwrap();
    b.restore_histories(&common::stretched_contacts(&simbox, &p, &pairs, 5, 0.01, 0.0));
    let v = b.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
    let by_force = b.stresslets(&v, &p.radius);
    let by_source = b.stresslets_by_source(&v, &p.radius).unwrap();
    let scale = by_force.total().norm();
    assert!((by_source.total() - by_force.total()).norm() <= 1e-8 * scale, "totals {} against {}", by_source.total(), by_force.total());
    // (b): the responses to the springs and to the repulsion, by a dense solve
    let n = p.len();
    let mut b_contact = nalgebra::DVector::zeros(n * d);
    let mut b_rep = nalgebra::DVector::zeros(n * d);
    let put = |x: &mut nalgebra::DVector<f64>, i: usize, o: usize, f: &Vec3| {
        for c in 0..3 {
            x[i * d + o + c] += f[c];
        }
    };
    let (mut contacts, mut repelled) = (0, 0);
    for st in b.states() {
        let (i, j) = (st.p as usize, st.q as usize);
        if let Some(c) = &st.contact {
            contacts += 1;
            let f_q = c.static_force_on_q();
            put(&mut b_contact, i, 0, &(-f_q));
            put(&mut b_contact, j, 0, &f_q);
            put(&mut b_contact, i, 3, &c.torque_on_p());
            put(&mut b_contact, j, 3, &c.torque_on_q());
        }
        if st.repulsion != 0.0 {
            repelled += 1;
            let f_q = st.n() * st.repulsion;
            put(&mut b_rep, i, 0, &(-f_q));
            put(&mut b_rep, j, 0, &f_q);
        }
    }
    assert!(contacts > 5 && repelled > 5, "{contacts} contacts, {repelled} repelled pairs");
    let lu = b.dense_matrix().lu();
    let gu = |x: &nalgebra::DVector<f64>| {
        let u = lu.solve(x).unwrap();
        let mut s = nalgebra::Matrix3::zeros();
        for st in b.states() {
            if let Some(lub) = &st.lub {
                let (i, j) = (st.p as usize, st.q as usize);
                let at = |k: usize, o: usize| Vec3::new(u[k * d + o], u[k * d + o + 1], u[k * d + o + 2]);
                let (sp, sq) = lub.stresslets_with(
                    &at(i, 0),
                    &at(j, 0),
                    &at(i, 3),
                    &at(j, 3),
                    &nalgebra::Matrix3::zeros(),
                    StressletConvention::Lfdem,
                );
                s += sp + sq;
            }
        }
        s
    };
    let contact = by_force.contact + by_force.dashpot + gu(&b_contact);
    let repulsion = by_force.repulsion + gu(&b_rep);
    assert!((by_source.contact - contact).norm() <= 1e-8 * scale, "contact part {} against {}", by_source.contact, contact);
    assert!((by_source.repulsion - repulsion).norm() <= 1e-8 * scale, "repulsion part {} against {}", by_source.repulsion, repulsion);
    assert!(
        by_source.dashpot.norm() > 0.0 && (by_source.contact - by_force.contact).norm() > 1e-3 * scale,
        "the split moves stress between the parts"
    );
}
