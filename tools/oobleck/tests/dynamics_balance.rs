//! Force-balance tests: two-sphere squeeze law, frame invariance, exchange symmetry,
//! positive definiteness, 3N/6N equivalence and the power balance.

use nalgebra::Matrix3;
use oobleck::assembly::{BalanceModel, ForceBalance, ModelParams, Velocities};
use oobleck::contact::ContactModel;
use oobleck::lubrication::{Lubrication, NearFieldCoefficients, PairResistance, Regularisation};
use oobleck::repulsion::Repulsion;
use oobleck_geometry::Vec3;

mod common;
use common::random_spheres;

fn pair(a_p: f64, a_q: f64, n: Vec3, xi: f64, level: Lubrication) -> PairResistance {
    let sp = NearFieldCoefficients::new(a_q / a_p).evaluate(xi, level);
    let sq = NearFieldCoefficients::new(a_p / a_q).evaluate(xi, level);
    PairResistance::new(a_p, a_q, n, sp, sq)
}

/// Reference: leading-order squeeze force between approaching spheres,
/// F = 6 pi eta (a1 a2/(a1+a2))^2 V / h (Jeffrey & Onishi 1984, X^A_11 ~ g1/xi;
/// planning notes eq. 37). In rate units (forces per 6 pi eta a^2 gamma_dot) the
/// coefficient is (a1 a2/(a1+a2))^2 / h.
#[test]
fn squeeze_force_is_the_leading_order_lubrication_law() {
    for &(a_p, a_q) in &[(1.0, 1.0), (1.0, 1.4), (1.4, 1.0), (1.0, 3.0)] {
        for &h in &[1e-3, 1e-4, 1e-5] {
            let xi = 2.0 * h / (a_p + a_q);
            let n = Vec3::new(0.6, -0.0, 0.8);
            let lub = pair(a_p, a_q, n, xi, Lubrication::Squeeze);
            let v = 0.37; // q approaches p along -n
            let z = Vec3::zeros();
            let f = lub.forces(&z, &(-n * v), &z, &z, &Matrix3::zeros());
            let expected = (a_p * a_q / (a_p + a_q)).powi(2) / h * v;
            // p is pushed away from q (along -n); q is slowed (along +n)
            assert!((f.f_p.dot(&n) + expected).abs() < 1e-12 * expected, "{a_p} {a_q} {h}: {} vs {}", f.f_p.dot(&n), -expected);
            assert!((f.f_q.dot(&n) - expected).abs() < 1e-12 * expected);
            assert!((f.f_p + f.f_q).norm() < 1e-9 * expected, "momentum");
        }
    }
}

/// Reference: frame invariance of pair drag (Ball & Melrose 1997, sect. 2): a rigid-body
/// motion U_i = V + W x x_i, Omega_i = W of the pair, with no ambient flow, produces no
/// pair force and no torque. Translation cancels exactly (X11 = -X12 at the kept orders).
/// Rotation cancels exactly at contact; at a gap xi the lever arm r = (a_p + a_q)(1 + xi/2)
/// exceeds the contact value, so the residual is O(xi ln 1/xi) (measured: it scales so,
/// from xi = 1e-6 to 1e-2), bounded here by xi (1 + ln 1/xi) times the cancelling terms.
#[test]
fn rigid_body_motion_gives_no_pair_force() {
    let e0 = Matrix3::zeros();
    for &(a_p, a_q) in &[(1.0, 1.0), (1.0, 1.4), (1.4, 1.0), (1.0, 4.0)] {
        for &xi in &[1e-4, 1e-3, 1e-2] {
            let n = Vec3::new(0.3, 0.5, -0.7).normalize();
            let r = 0.5 * (a_p + a_q) * (2.0 + xi);
            let xp = Vec3::new(0.2, -0.1, 0.4);
            let xq = xp + n * r;
            let lub = pair(a_p, a_q, n, xi, Lubrication::Full);
            // translation: exact cancellation
            let v = Vec3::new(0.4, -1.2, 0.7);
            let z = Vec3::zeros();
            let f = lub.forces(&v, &v, &z, &z, &e0);
            let scale = lub.forces(&v, &z, &z, &z, &e0).f_p.norm();
            for g in [f.f_p, f.f_q, f.t_p, f.t_q] {
                assert!(g.norm() <= 1e-12 * scale, "translation {a_p} {a_q} {xi}: {g:?}");
            }
            // rotation about an arbitrary centre
            let w = Vec3::new(-0.3, 0.8, 0.5);
            let (up, uq) = (w.cross(&xp), w.cross(&xq));
            let f = lub.forces(&up, &uq, &w, &w, &e0);
            let scale = lub.forces(&z, &(uq - up), &z, &z, &e0).f_p.norm();
            for g in [f.f_p, f.f_q, f.t_p, f.t_q] {
                assert!(
                    g.norm() <= xi * (1.0 + (1.0 / xi).ln()) * scale + 1e-12,
                    "rotation {a_p} {a_q} {xi}: {} vs scale {scale}",
                    g.norm()
                );
            }
        }
    }
}

/// Exchange symmetry (Jeffrey & Onishi 1984, eqs. 1.3-1.4; lambda <-> 1/lambda): the pair
/// seen with its spheres swapped gives the transposed blocks and the swapped forces.
#[test]
fn exchanging_the_spheres_permutes_the_blocks() {
    let e = oobleck::flow::ImposedFlow::default().rate_of_strain();
    for &(a_p, a_q) in &[(1.0, 1.4), (1.0, 2.5)] {
        let xi = 3e-3;
        let n = Vec3::new(0.1, 0.9, -0.3).normalize();
        let pq = pair(a_p, a_q, n, xi, Lubrication::Full).blocks();
        let qp = pair(a_q, a_p, -n, xi, Lubrication::Full).blocks();
        let close = |a: &Matrix3<f64>, b: &Matrix3<f64>| (a - b).norm() <= 1e-12 * (1.0 + a.norm());
        assert!(close(&pq.a_pp, &qp.a_qq) && close(&pq.a_qq, &qp.a_pp));
        assert!(close(&pq.a_pq, &qp.a_pq.transpose()), "A12 from the two views");
        assert!(close(&pq.c_pq, &qp.c_pq.transpose()), "C12 from the two views");
        assert!(close(&pq.b_pq, &qp.b_qp) && close(&pq.b_qp, &qp.b_pq));
        let f1 = pair(a_p, a_q, n, xi, Lubrication::Full).strain_forces(&e);
        let f2 = pair(a_q, a_p, -n, xi, Lubrication::Full).strain_forces(&e);
        assert!((f1.f_p - f2.f_q).norm() < 1e-12 * f1.f_p.norm() && (f1.t_p - f2.t_q).norm() < 1e-12 * (1.0 + f1.t_p.norm()));
    }
}

fn dense_model(level: Lubrication, contact: ContactModel) -> ModelParams {
    let mut m = ModelParams::default();
    m.lubrication.level = level;
    m.contact.model = contact;
    m.contact.kn = 1e3;
    m
}

fn all_pairs_within(simbox: &oobleck_geometry::SimBox, p: &oobleck_geometry::particles::Particles, range: f64) -> Vec<(u32, u32)> {
    oobleck_geometry::neighbour::brute_force_pairs(simbox, &p.position, |i, j| p.radius[i] + p.radius[j] + range)
        .into_iter()
        .map(|(i, j)| (i as u32, j as u32))
        .collect()
}

/// The assembled resistance matrix is symmetric positive definite (it is a sum of
/// one-body drag and pair dissipation matrices) on dense random configurations with
/// mixed radii, at both lubrication levels and both regularisations.
#[test]
fn resistance_matrix_is_symmetric_positive_definite() {
    for seed in 0..3 {
        let (simbox, p) = random_spheres(60, 11.5, 1.4, 1e-4, seed);
        for level in [Lubrication::Squeeze, Lubrication::Full] {
            let mut params = dense_model(level, ContactModel::Spring);
            if seed == 2 {
                params.lubrication.regularisation = Regularisation::Cutoff;
            }
            let model = BalanceModel::new(&params, p.packing_fraction(&simbox));
            let pairs = all_pairs_within(&simbox, &p, 1.5);
            let mut b = ForceBalance::new(model, &p.radius, &p.species, pairs).unwrap();
            b.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
            let m = b.dense_matrix();
            assert_eq!(m, m.transpose());
            let eig = m.symmetric_eigen().eigenvalues;
            let min = eig.min();
            // the one-body drag alone bounds the spectrum from below by min(a, 4/3 a^3) = 1
            assert!(min > 0.999, "seed {seed} {level:?}: smallest eigenvalue {min}");
            let lubricated = b.states().iter().filter(|s| s.lub.is_some()).count();
            assert!(lubricated > 20, "the configuration should be dense: {lubricated} lubricated pairs");
        }
    }
}

/// Only the listed pairs that act get a state: with a list reaching 1.5 a beyond contact
/// and lubrication to xi_max = 0.5, the states are exactly the listed pairs within xi_max
/// or overlapping (checked against the geometry of every listed pair, computed here
/// independently), each carrying its index in the list; the smallest gap is still taken
/// over the whole list.
#[test]
fn states_are_the_acting_listed_pairs() {
    let (simbox, p) = random_spheres(60, 11.5, 1.4, 1e-4, 5);
    let params = dense_model(Lubrication::Full, ContactModel::Spring);
    let model = BalanceModel::new(&params, p.packing_fraction(&simbox));
    let xi_max = model.lubrication.xi_max;
    let pairs = all_pairs_within(&simbox, &p, 1.5);
    let mut b = ForceBalance::new(model, &p.radius, &p.species, pairs.clone()).unwrap();
    b.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
    let mut acting = Vec::new();
    let mut min_gap = f64::INFINITY;
    for (k, &(i, j)) in pairs.iter().enumerate() {
        let (i, j) = (i as usize, j as usize);
        let r = simbox.separation(&p.position[i], &p.position[j]).norm();
        let xi = 2.0 * r / (p.radius[i] + p.radius[j]) - 2.0;
        min_gap = min_gap.min(xi);
        if xi < xi_max || r < p.radius[i] + p.radius[j] {
            acting.push(k as u32);
        }
    }
    let states: Vec<u32> = b.states().iter().map(|s| s.k).collect();
    assert!(acting.len() < pairs.len() && acting.len() > 20, "{} acting of {} listed", acting.len(), pairs.len());
    assert_eq!(states, acting);
    for s in b.states() {
        assert_eq!((s.p, s.q), pairs[s.k as usize]);
    }
    assert!((b.min_gap() - min_gap).abs() < 1e-12, "{} vs {min_gap}", b.min_gap());
}

/// The states of an evaluation depend neither on what the list held before (its storage
/// is kept from one evaluation to the next) nor on the thread count: a list evaluated at
/// a configuration A and then at B holds, field by field to
/// the bit (their `Debug` text), the states of a fresh list evaluated at B, in pools of
/// 1 and 2 threads (the list is long enough for the parallel evaluation), with contacts
/// kept, formed and broken between A and B.
#[test]
fn states_depend_neither_on_the_last_evaluation_nor_on_the_threads() {
    use rand::{Rng, SeedableRng};
    let (simbox, a) = random_spheres(300, 20.0, 1.4, -0.3, 3);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let b: Vec<Vec3> =
        a.position.iter().map(|x| x + Vec3::new(rng.random(), rng.random(), rng.random()) * 0.2 - Vec3::repeat(0.1)).collect();
    let params = dense_model(Lubrication::Full, ContactModel::Spring);
    let model = BalanceModel::new(&params, a.packing_fraction(&simbox));
    let pairs = all_pairs_within(&simbox, &a, 1.5);
    assert!(pairs.len() > 1000, "{} listed pairs", pairs.len());
    let contacts = |x: &[Vec3]| -> std::collections::BTreeSet<u32> {
        let mut f = ForceBalance::new(model.clone(), &a.radius, &a.species, pairs.clone()).unwrap();
        f.evaluate_pairs(&simbox, x, &a.radius, &a.species);
        f.states().iter().filter(|s| s.contact.is_some()).map(|s| s.k).collect()
    };
    let (ca, cb) = (contacts(&a.position), contacts(&b));
    assert!(ca.intersection(&cb).count() > 10, "contacts kept: {}", ca.intersection(&cb).count());
    assert!(cb.difference(&ca).count() > 0 && ca.difference(&cb).count() > 0, "contacts formed and broken");
    let text = |threads: usize, before: Option<&[Vec3]>| -> String {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut f = ForceBalance::new(model.clone(), &a.radius, &a.species, pairs.clone()).unwrap();
            if let Some(x) = before {
                f.evaluate_pairs(&simbox, x, &a.radius, &a.species);
            }
            f.evaluate_pairs(&simbox, &b, &a.radius, &a.species);
            format!("{:?}", f.states())
        })
    };
    let fresh = text(1, None);
    for threads in [1, 2] {
        assert!(text(threads, Some(&a.position)) == fresh, "{threads} threads, evaluated at A before B");
        assert!(text(threads, Some(&b)) == fresh, "{threads} threads, evaluated at B twice");
        assert!(text(threads, None) == fresh, "{threads} threads, a fresh list");
    }
}

/// At squeeze level nothing couples to rotation: solving with 6 unknowns per particle
/// gives the same translational velocities as with 3, and zero non-affine rotation.
#[test]
fn three_and_six_unknowns_agree_without_rotational_coupling() {
    let (simbox, p) = random_spheres(50, 11.0, 1.4, 1e-4, 7);
    let mut params = dense_model(Lubrication::Squeeze, ContactModel::Spring);
    // CG (refining the single-precision factor) to round-off, so the comparison is at 1e-10
    params.solver.reuse_tol = Some(1e-13);
    let m3 = BalanceModel::new(&params, p.packing_fraction(&simbox));
    assert_eq!(m3.d, 3);
    let mut m6 = m3.clone();
    m6.d = 6;
    let pairs = all_pairs_within(&simbox, &p, 1.5);
    let v3 =
        ForceBalance::new(m3, &p.radius, &p.species, pairs.clone()).unwrap().solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
    let v6 = ForceBalance::new(m6, &p.radius, &p.species, pairs).unwrap().solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
    let scale = v3.max_speed();
    assert!(scale > 0.1);
    for (a, b) in v3.du.iter().zip(&v6.du) {
        assert!((a - b).norm() < 1e-10 * scale);
    }
    assert!(v6.dw.iter().all(|w| w.norm() < 1e-12));
}

/// Models for the power balance: every contact and surface force the balance knows.
fn power_models() -> Vec<(&'static str, ModelParams)> {
    let mut out = Vec::new();
    for level in [Lubrication::Squeeze, Lubrication::Full] {
        out.push(("frictionless", dense_model(level, ContactModel::Spring)));
    }
    for level in [Lubrication::Squeeze, Lubrication::Tangential] {
        out.push(("lfdem frictionless", dense_model(level, ContactModel::Lfdem)));
    }
    let mut lf = dense_model(Lubrication::Tangential, ContactModel::Lfdem);
    lf.contact.friction.mu = 1.0;
    lf.contact.friction.tau_t = 0.0;
    lf.contact.friction.kt = 500.0;
    out.push(("lfdem friction", lf));
    let mut fr = dense_model(Lubrication::Full, ContactModel::Spring);
    fr.contact.friction.mu = 1.0;
    fr.contact.friction.mu_r = 0.1;
    fr.contact.friction.kt = 500.0;
    fr.contact.friction.kr = 300.0;
    out.push(("friction + rolling", fr.clone()));
    out.push((IMPLICIT_SPRINGS, fr));
    let mut all = dense_model(Lubrication::Squeeze, ContactModel::Spring);
    all.contact.friction.mu = 0.5;
    all.contact.friction.mu_dynamic_ratio = 0.8;
    all.contact.friction.mu_r = 0.05;
    all.contact.friction.kt = 300.0;
    all.contact.friction.kr = 300.0;
    all.contact.cohesion = 2.0;
    all.repulsion = Some(Repulsion { force: 3.0, debye_length: 0.05 });
    out.push(("friction + cohesion + repulsion", all));
    out
}

/// The power-balance model whose sticking springs act implicitly over [`IMPLICIT_TIME`]
/// (`ContactLaw::implicit_time`: a tangential dashpot `kt IMPLICIT_TIME` beside theirs).
const IMPLICIT_SPRINGS: &str = "friction + rolling, implicit springs";
const IMPLICIT_TIME: f64 = 0.01;

/// The dense configuration of the power-balance models (50 spheres, a small negative
/// min_gap: some overlaps, so contact springs act), its pairs within 1.5 a and a balance.
fn power_model_balance(
    name: &str,
    params: &ModelParams,
) -> (oobleck_geometry::SimBox, oobleck_geometry::particles::Particles, Vec<(u32, u32)>, ForceBalance) {
    let (simbox, p) = random_spheres(50, 11.0, 1.4, -0.02, 3);
    let model = BalanceModel::new(params, p.packing_fraction(&simbox));
    let pairs = all_pairs_within(&simbox, &p, 1.5);
    let mut b = ForceBalance::new(model, &p.radius, &p.species, pairs.clone()).unwrap();
    if name == IMPLICIT_SPRINGS {
        b.set_implicit_time(IMPLICIT_TIME);
    }
    (simbox, p, pairs, b)
}

/// The assembled matrix is the linear response of the pair forces: for random non-affine
/// velocities `x` (and no imposed flow), `R x` equals minus the sum of the one-body drag,
/// the lubrication forces and torques ([`ForceBalance::lubrication_forces`], from the
/// 3 x 3 tensors of `PairResistance::blocks`) and the dashpot forces and torques
/// ([`ForceBalance::dashpot_force_on_q`], from the contact kinematics) evaluated pair by
/// pair; an independent computation of every block the assembly writes, in every model
/// of the power balance below (both lubrication levels, dashpots, friction, rolling,
/// implicit springs, whose part of the dashpot must equal the change of the spring over the
/// implicit time by the law's update `ContactLaw::advance`).
#[test]
fn assembled_matrix_is_the_response_of_the_pair_forces() {
    use rand::{Rng, SeedableRng};
    for (name, params) in power_models() {
        let (simbox, p, pairs, mut b) = power_model_balance(name, &params);
        if params.contact.has_friction() {
            // unstretched springs: the contacts stick, so their tangential dashpots act
            let touching = pairs.iter().filter(|&&(i, j)| {
                simbox.separation(&p.position[i as usize], &p.position[j as usize]).norm() < p.radius[i as usize] + p.radius[j as usize]
            });
            let kept: Vec<_> = touching.map(|&k| (k, oobleck::contact::ContactHistory::default())).collect();
            b.restore_histories(&kept);
        }
        b.assemble_at(&simbox, &p.position, &p.radius, &p.species);
        let d = b.model().d;
        let n = p.len();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let mut rand3 = || Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5);
        let v = Velocities {
            du: (0..n).map(|_| rand3()).collect(),
            dw: if d == 6 { (0..n).map(|_| rand3()).collect() } else { Vec::new() },
            gamma_dot: 0.0,
        };
        let mut x = nalgebra::DVector::zeros(n * d);
        for i in 0..n {
            for c in 0..3 {
                x[i * d + c] = v.du[i][c];
                if d == 6 {
                    x[i * d + 3 + c] = v.dw[i][c];
                }
            }
        }
        let rx = b.dense_matrix() * &x;
        // minus the forces: drag, lubrication, dashpots
        let mut f = nalgebra::DVector::zeros(n * d);
        let ob = b.model().one_body;
        for i in 0..n {
            for c in 0..3 {
                f[i * d + c] += ob.fu * oobleck::onebody::translational_drag(p.radius[i]) * v.du[i][c];
                if d == 6 {
                    f[i * d + 3 + c] += ob.tw * oobleck::onebody::rotational_drag(p.radius[i]) * v.dw[i][c];
                }
            }
        }
        let mut add = |i: usize, o: usize, g: &Vec3| {
            if o < d {
                for c in 0..3 {
                    f[i * d + o + c] -= g[c];
                }
            }
        };
        let (mut lubricated, mut dashpots, mut tangential, mut implicit) = (0, 0, 0, 0);
        for st in b.states() {
            let (i, j) = (st.p as usize, st.q as usize);
            if st.lub.is_some() {
                lubricated += 1;
                let l = b.lubrication_forces(st, &v);
                add(i, 0, &l.f_p);
                add(j, 0, &l.f_q);
                add(i, 3, &l.t_p);
                add(j, 3, &l.t_q);
            }
            if let Some(dp) = st.contact.as_deref().and_then(|c| c.dashpot.as_ref()) {
                // the lfdem dashpot: the A, B, C blocks of its PairResistance, as lubrication
                dashpots += 1;
                let l = dp.forces(&v.du[i], &v.du[j], &v.dw(i), &v.dw(j), &nalgebra::Matrix3::zeros());
                add(i, 0, &l.f_p);
                add(j, 0, &l.f_q);
                add(i, 3, &l.t_p);
                add(j, 3, &l.t_q);
            }
            if let Some(c) = st.contact.as_deref() {
                if c.gamma_t > 0.0 {
                    dashpots += 1;
                    tangential += usize::from(c.gamma_t > 0.0);
                    let f_q = b.dashpot_force_on_q(st, &v);
                    add(j, 0, &f_q);
                    add(i, 0, &(-f_q));
                    // the tangential part acts at the contact point: torque l n_i x F_i
                    let nn = st.n();
                    let ft_q = f_q - nn * nn.dot(&f_q);
                    add(i, 3, &(nn.cross(&(-ft_q)) * c.geometry.lever_p));
                    add(j, 3, &((-nn).cross(&ft_q) * c.geometry.lever_q));
                    if name == IMPLICIT_SPRINGS {
                        // the implicit part of the dashpot is the spring's change over
                        // IMPLICIT_TIME at these velocities, by the law's own update
                        implicit += 1;
                        let law = &b.model().contact;
                        let e = nalgebra::Matrix3::zeros();
                        let m =
                            oobleck::contact::kinematics::PairMotion { du_p: v.du[i], du_q: v.du[j], dw_p: v.dw(i), dw_q: v.dw(j), e: &e };
                        let h = oobleck::contact::ContactHistory::default();
                        let stepped = law.advance(&h, &c.geometry, &c.geometry, &m, &Vec3::zeros(), IMPLICIT_TIME).unwrap();
                        assert_eq!(stepped.state, oobleck::contact::ContactState::Sticking, "{name}");
                        let spring_change = -stepped.stretch * law.kt();
                        let own = law.friction.unwrap().gamma_t;
                        let implicit_part = ft_q * ((c.gamma_t - own) / c.gamma_t);
                        assert!(
                            (implicit_part - spring_change).norm() < 1e-12 * spring_change.norm().max(1e-300),
                            "{name}: implicit dashpot {implicit_part:?}, spring change {spring_change:?}"
                        );
                    }
                }
            }
        }
        if name == IMPLICIT_SPRINGS {
            assert!(implicit > 0, "{name}: no implicit spring");
        }
        assert!(lubricated > 20, "{name}: {lubricated} lubricated pairs");
        if params.contact.model == ContactModel::Lfdem {
            assert!(dashpots > 0, "{name}: no dashpot in contact");
        }
        if params.contact.has_friction() && params.contact.model != ContactModel::Lfdem {
            assert!(tangential > 0, "{name}: no tangential dashpot");
        }
        let scale = rx.amax();
        let err = (&rx - &f).amax();
        assert!(err < 1e-12 * scale, "{name}: |R x - F| = {err:e} of {scale:e} ({dashpots} dashpots)");
    }
}

/// Energy conservation: the work done by the imposed flow on the particles,
/// V sigma_p : E (the particle stress; the solvent's own 2 eta E : E is left out),
/// equals the dissipation (the quadratic form of the grand resistance matrix:
/// lubrication, one-body drag, normal and tangential dashpots) plus the power spent
/// against the velocity-independent forces (contact springs, sliding friction, rolling
/// couples, repulsion): -sum_pairs [F_q.(dU_q - dU_p + E r) + T_p.dOmega_p + T_q.dOmega_q]
/// (the vorticity terms cancel because the pair forces carry no net torque).
/// The dissipation is computed from the assembled matrix, the contact forces from their
/// own functions, so this checks the solve, the dashpot blocks, the contact virials and
/// the Onsager symmetry R_SU = R_FE^T of the stresslets. Frictional contacts get random
/// spring stretches (some beyond the Coulomb limit, so some slide).
/// The balance holds in every imposed flow: simple shear, planar extension and a mixed flow
/// (whose strain forces, dashpot loads and stresslets all come from the flow's `E`).
#[test]
fn stress_power_equals_dissipation_plus_elastic_power() {
    use oobleck::flow::{FlowParams, FlowType, ImposedFlow};
    let flows = [
        FlowParams { kind: FlowType::SimpleShear, lambda: 0.0 },
        FlowParams { kind: FlowType::PlanarExtension, lambda: 0.0 },
        FlowParams { kind: FlowType::Mixed, lambda: 0.4 },
    ];
    for (name, mut params, kind) in power_models().into_iter().flat_map(|(n, m)| flows.map(|k| (n, m.clone(), k))) {
        params.flow = kind;
        let e = ImposedFlow::from_params(&kind).rate_of_strain();
        if params.contact.model == ContactModel::Lfdem {
            // the C++ code's conventions break the Onsager symmetry this balance rests on:
            // its dashpot's affine load carries surface-lever torques rather than B and C,
            // and its rotation stresslet uses the Y^M coefficients (contact::lfdem)
            continue;
        }
        let (simbox, p, pairs, mut b) = power_model_balance(name, &params);
        if params.contact.has_friction() {
            b.restore_histories(&common::stretched_contacts(&simbox, &p, &pairs, 5, 0.1, 0.1));
        }
        let v: Velocities = b.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
        let d = b.model().d;
        let contacts: Vec<_> = b.states().iter().filter_map(|s| s.contact.as_deref().map(|c| (s, *c))).collect();
        assert!(!contacts.is_empty());
        if params.contact.has_friction() {
            let states: Vec<_> = contacts.iter().map(|(_, c)| c.state).collect();
            assert!(
                states.contains(&oobleck::contact::ContactState::Sticking) && states.contains(&oobleck::contact::ContactState::Sliding),
                "{name}: {states:?}"
            );
        }
        let mut x = nalgebra::DVector::zeros(p.len() * d);
        for i in 0..p.len() {
            for c in 0..3 {
                x[i * d + c] = v.du[i][c];
                if d == 6 {
                    x[i * d + 3 + c] = v.dw[i][c];
                }
            }
        }
        // dissipation: dV.R.dV - 2 dV.(R_FE:E) + E:R_SE:E
        let r = b.dense_matrix();
        let mut b_e = nalgebra::DVector::zeros(p.len() * d);
        let mut ere = 0.0;
        let z = Vec3::zeros();
        let mut add = |i: usize, o: usize, f: &Vec3| {
            for c in 0..3 {
                b_e[i * d + o + c] += f[c];
            }
        };
        for st in b.states() {
            let (i, j) = (st.p as usize, st.q as usize);
            if let Some(lub) = &st.lub {
                let sf = lub.strain_forces(&e);
                add(i, 0, &sf.f_p);
                add(j, 0, &sf.f_q);
                if d == 6 {
                    add(i, 3, &sf.t_p);
                    add(j, 3, &sf.t_q);
                }
                let (s0p, s0q) = lub.stresslets(&z, &z, &z, &z, &e);
                ere += (s0p + s0q).dot(&e);
            }
            if let Some(c) = &st.contact {
                let n = st.n();
                if c.gamma_t > 0.0 {
                    let va = e * st.r_vec - n * n.dot(&(e * st.r_vec));
                    let f = va * c.gamma_t;
                    add(i, 0, &f);
                    add(j, 0, &(-f));
                    add(i, 3, &(n.cross(&f) * c.geometry.lever_p));
                    add(j, 3, &(n.cross(&f) * c.geometry.lever_q));
                    ere += c.gamma_t * va.norm_squared();
                }
            }
        }
        let ein: f64 = p.radius.iter().map(|&a| oobleck::onebody::einstein_stresslet(a)).sum::<f64>() * b.model().one_body.se;
        ere += ein * e.dot(&e);
        let dissipation = x.dot(&(&r * &x)) - 2.0 * x.dot(&b_e) + ere;
        // power against the static forces
        let mut elastic = 0.0;
        for st in b.states() {
            let (i, j) = (st.p as usize, st.q as usize);
            let rel = v.du[j] - v.du[i] + e * st.r_vec;
            elastic -= (st.n() * st.repulsion).dot(&rel);
            if let Some(c) = &st.contact {
                elastic -= c.static_force_on_q().dot(&rel);
                if d == 6 {
                    elastic -= c.torque_on_p().dot(&v.dw[i]) + c.torque_on_q().dot(&v.dw[j]);
                }
            }
        }
        let s = b.stresslets(&v, &p.radius);
        let power = s.total().dot(&e);
        let scale = power.abs().max(dissipation.abs());
        assert!(dissipation > 0.0);
        assert!(
            (power - (dissipation + elastic)).abs() < 1e-9 * scale,
            "{name} {kind:?} {:?} {:?}: power {power}, dissipation {dissipation}, elastic {elastic}",
            params.lubrication.level,
            params.contact.model
        );
    }
}

/// Reference: Jeffrey (1992) near-field relation 2 (X^G_11 + X^G_21) = 3 (1 + lambda) X^A_11
/// (and its Y counterpart): two spheres that both move with the imposed straining flow
/// at their contact point have no relative velocity, so no singular squeeze force acts.
/// This fixes the sign and size of the strain forces R_FE : E relative to R_FU: with a
/// wrong sign the 1/xi terms would add instead of cancel.
#[test]
fn spheres_moving_with_the_flow_at_contact_feel_no_squeeze() {
    let e = oobleck::flow::ImposedFlow::default().rate_of_strain();
    for &(a_p, a_q) in &[(1.0, 1.0), (1.0, 1.4), (1.4, 1.0), (1.0, 3.0)] {
        let n = Vec3::new(1.0, 1.0, 0.3).normalize(); // along the compressional-extensional axes
        for &xi in &[1e-5, 1e-4, 1e-3] {
            for level in [Lubrication::Squeeze, Lubrication::Full] {
                let lub = pair(a_p, a_q, n, xi, level);
                let z = Vec3::zeros();
                // dU = E (x_c - x): x_c - x_p = a_p n, x_c - x_q = -a_q n
                let (dup, duq) = (e * n * a_p, -(e * n) * a_q);
                let f = lub.forces(&dup, &duq, &z, &z, &e);
                // the separate parts are O(1/xi); their sum must be O(log)
                let squeeze_part = lub.forces(&dup, &duq, &z, &z, &nalgebra::Matrix3::zeros()).f_p.dot(&n).abs();
                assert!(squeeze_part * xi > 1e-3, "the test must probe a singular term");
                let bound = 2.0 * (1.0 + (1.0 / xi).ln()) * (a_p + a_q).powi(2);
                assert!(
                    f.f_p.dot(&n).abs() < bound,
                    "{a_p} {a_q} {xi} {level:?}: normal force {} vs separate parts {squeeze_part}",
                    f.f_p.dot(&n)
                );
            }
        }
    }
}

/// The reused-factor CG path solves the same equations as a fresh factorisation: along a
/// short sheared trajectory (the matrix changes at every step) both give the same
/// velocities to the CG tolerance, and the reuse really happens.
#[test]
fn reused_factor_cg_matches_direct_solves() {
    use oobleck::integrate::Simulation;
    let (simbox, p) = random_spheres(60, 11.5, 1.4, 1e-3, 11);
    let mut direct = oobleck::SimParams::default();
    direct.model.solver.reuse_max_iter = 0;
    direct.step.dt_fixed = 2e-3;
    direct.step.integrator = oobleck::integrate::Integrator::Euler;
    for precision in [oobleck::assembly::FactorPrecision::Double, oobleck::assembly::FactorPrecision::Single] {
        let mut reuse = direct.clone();
        reuse.model.solver.reuse_max_iter = 20;
        reuse.model.solver.refactor_after = 8;
        reuse.model.solver.reuse_tol = Some(1e-10);
        reuse.model.solver.factor_precision = precision;
        let mut a = Simulation::from_packing(direct.clone(), simbox.clone(), p.clone(), 0.0).unwrap();
        let mut b = Simulation::from_packing(reuse, simbox.clone(), p.clone(), 0.0).unwrap();
        for _ in 0..30 {
            a.step(1.0).unwrap();
            b.step(1.0).unwrap();
            let scale = a.velocities().max_speed();
            for (u, v) in a.velocities().du.iter().zip(&b.velocities().du) {
                assert!((u - v).norm() < 1e-6 * scale, "{precision:?}: {u} vs {v}");
            }
        }
        assert!(b.balance().stats().reused > 10, "{:?}", b.balance().stats());
        assert!(b.balance().stats().factorisations < a.balance().stats().factorisations);
    }
}

/// The springs' part of the step's error estimate (`ForceBalance::contact_errors`) is the
/// difference between the springs a step with velocities `v` and the Euler step with `v0`
/// carry to the step's end, counted `kt / kn` times for the tangential stretch and
/// `kr / kn` times for the rolling one. For sticking contacts, evaluated here by hand from
/// the contact kinematics (Mari et al. 2014, eq. 9; Luding 2008, eq. 9) and the rigid turn
/// of the stretches about the line of centres by the pair's mean spin (docs/model.md,
/// "History in a turning pair"): a change of one particle's translation changes the stretch
/// by `dt` times the change of sliding velocity; a change of its rotation also turns the
/// stretches by a different angle. Contacts not touching the particle do not change.
#[test]
fn contact_errors_of_sticking_contacts_are_the_change_of_their_springs() {
    use nalgebra::{Rotation3, Unit};
    let (name, params) = power_models().into_iter().find(|(n, _)| *n == "friction + rolling").unwrap();
    let (simbox, p, pairs, mut b) = power_model_balance(name, &params);
    let kept = common::stretched_contacts(&simbox, &p, &pairs, 5, 1e-3, 1e-3);
    b.restore_histories(&kept);
    let v0: Velocities = b.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
    let model = b.model().clone();
    let law = model.contact;
    let f = law.friction.unwrap();
    let (wt, wr) = (f.kt / law.kn, f.kr / law.kn);
    let (e, w_inf) = (model.flow.rate_of_strain() * v0.gamma_dot, model.flow.vorticity() * v0.gamma_dot);
    let dt = 1e-3;
    let frictional: Vec<_> = b.states().iter().filter(|s| s.contact.as_deref().is_some_and(|c| c.state.is_frictional())).cloned().collect();
    let k = frictional[0].p as usize;
    let (delta, omega) = (Vec3::new(0.3, -0.2, 0.5), Vec3::new(-0.1, 0.4, 0.2));
    let mut moved = v0.clone();
    moved.du[k] += delta;
    let mut spun = v0.clone();
    spun.dw[k] += omega;
    let (err_moved, err_spun) = (
        b.contact_errors(&v0, &moved, dt, &simbox, &p.position, &p.radius),
        b.contact_errors(&v0, &spun, dt, &simbox, &p.position, &p.radius),
    );
    assert_eq!(err_moved.len(), frictional.len());
    let history = |st: &oobleck::assembly::PairState| kept.iter().find(|(pq, _)| *pq == (st.p, st.q)).map(|(_, h)| *h).unwrap_or_default();
    let (mut touching, mut checked) = (0, 0);
    for ((st, em), es) in frictional.iter().zip(&err_moved).zip(&err_spun) {
        let c = st.contact.as_deref().unwrap();
        let g = &c.geometry;
        let (i, j) = (st.p as usize, st.q as usize);
        // the springs at the step's end by hand: stretch + velocity dt, turned about n by
        // the mean spin's component along n times dt (the start and end normals agree here)
        let springs = |v: &Velocities| {
            let s = (v.du[j] - v.du[i] + e * (g.n * g.r)) - g.n * g.n.dot(&(v.du[j] - v.du[i] + e * (g.n * g.r)))
                + g.n.cross(&(v.dw(i) * g.lever_p + v.dw(j) * g.lever_q));
            let r = (v.dw(i) - v.dw(j)).cross(&g.n) * g.reduced_radius;
            let spin = (v.dw(i) + v.dw(j)) * 0.5 + w_inf;
            let turn = Rotation3::from_axis_angle(&Unit::new_normalize(g.n), spin.dot(&g.n) * dt);
            let h = history(st);
            (turn * (h.stretch + s * dt), turn * (h.roll + r * dt))
        };
        // sticking in both updates, rolling within its limit (spring model, no cohesion or
        // critical load: the load is kn times the overlap)
        let load = law.kn * g.overlap;
        let sticks = |v: &Velocities| {
            let (xi, psi) = springs(v);
            f.kt * xi.norm() <= f.mu_static * load && f.kr * psi.norm() <= f.mu_rolling * load
        };
        if !(sticks(&v0) && sticks(&moved) && sticks(&spun)) {
            continue;
        }
        checked += 1;
        let (xi0, psi0) = springs(&v0);
        let error = |v: &Velocities| {
            let (xi, psi) = springs(v);
            (wt * (xi - xi0).norm()).max(wr * (psi - psi0).norm())
        };
        let (want_moved, want_spun) = (error(&moved), error(&spun));
        if i == k || j == k {
            touching += 1;
            // a translation changes the stretch by dt times the change of sliding velocity
            assert!((want_moved - wt * dt * (delta - g.n * g.n.dot(&delta)).norm()).abs() < 1e-12, "{want_moved}");
        } else {
            assert_eq!((want_moved, want_spun), (0.0, 0.0));
        }
        assert!((em - want_moved).abs() <= 1e-9 * want_moved + 1e-16, "moved: {em} against {want_moved}");
        assert!((es - want_spun).abs() <= 1e-9 * want_spun + 1e-16, "spun: {es} against {want_spun}");
    }
    assert!(touching > 0 && checked > frictional.len() / 2, "{touching} touching k, {checked} of {} sticking", frictional.len());
}

/// A contact that slides in both updates is held at its Coulomb limit, `mu F / kt` along
/// its trial stretch (docs/model.md, "Friction"), so the springs' error counts only the
/// turn of the trial stretch: a change of sliding velocity along it changes nothing, and
/// one of size `beta` across it turns the stretch by `atan(beta dt / |trial|)`, a change
/// of `2 (mu F / kt) sin(angle / 2)`, by hand; the displacement of the velocity change,
/// `beta dt`, is 25 times larger here.
#[test]
fn contact_errors_of_sliding_contacts_count_the_turn_of_the_stretch_only() {
    let (name, params) = power_models().into_iter().find(|(n, _)| *n == "friction + rolling").unwrap();
    let (simbox, p, pairs, mut b) = power_model_balance(name, &params);
    // the most overlapping pair, stretched 1 a across its normal: far beyond its limit
    let (i, j) = *pairs
        .iter()
        .max_by(|a, c| {
            let overlap = |&(i, j): &(u32, u32)| {
                p.radius[i as usize] + p.radius[j as usize] - simbox.separation(&p.position[i as usize], &p.position[j as usize]).norm()
            };
            overlap(a).total_cmp(&overlap(c))
        })
        .unwrap();
    let n = simbox.separation(&p.position[i as usize], &p.position[j as usize]).normalize();
    let across_n = n.cross(&Vec3::z()).normalize();
    let h = oobleck::contact::ContactHistory { stretch: across_n, roll: Vec3::zeros(), state: oobleck::contact::ContactState::Sliding };
    b.restore_histories(&[((i, j), h)]);
    let v0: Velocities = b.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
    let model = b.model().clone();
    let law = model.contact;
    let f = law.friction.unwrap();
    let wt = f.kt / law.kn;
    let dt = 1e-3;
    let frictional: Vec<_> = b.states().iter().filter(|s| s.contact.as_deref().is_some_and(|c| c.state.is_frictional())).cloned().collect();
    let at = frictional.iter().position(|s| (s.p, s.q) == (i, j)).expect("the stretched pair is frictional");
    let g = frictional[at].contact.as_deref().unwrap().geometry;
    let e = model.flow.rate_of_strain() * v0.gamma_dot;
    let m0 = oobleck::contact::kinematics::PairMotion {
        du_p: v0.du[i as usize],
        du_q: v0.du[j as usize],
        dw_p: v0.dw(i as usize),
        dw_q: v0.dw(j as usize),
        e: &e,
    };
    let trial = h.stretch + oobleck::contact::kinematics::sliding_velocity(&g, &m0) * dt;
    let cap = f.mu_dynamic * law.kn * g.overlap / f.kt;
    assert!(trial.norm() > 10.0 * cap, "the contact slides: trial {} against the limit {cap}", trial.norm());
    let along = trial.normalize();
    let across = n.cross(&along);
    let beta = 0.5;
    // moving q changes its sliding velocity by the tangential part of the change
    let mut outward = v0.clone();
    outward.du[j as usize] += along * beta;
    let mut turned = v0.clone();
    turned.du[j as usize] += across * beta;
    let e_out = b.contact_errors(&v0, &outward, dt, &simbox, &p.position, &p.radius)[at];
    let e_turn = b.contact_errors(&v0, &turned, dt, &simbox, &p.position, &p.radius)[at];
    assert!(e_out <= 1e-12 * wt * beta * dt, "a change along the stretch counts nothing: {e_out}");
    let angle = (beta * dt / trial.norm()).atan();
    let want = wt * 2.0 * cap * (0.5 * angle).sin();
    assert!((e_turn - want).abs() <= 1e-9 * want, "across: {e_turn} against {want}");
    assert!(wt * beta * dt > 25.0 * e_turn, "the displacement of the change, {}, against {e_turn}", wt * beta * dt);
}
