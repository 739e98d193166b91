//! Single-contact tests of the friction, rolling, cohesion and critical-load laws with
//! analytic answers, and the frame invariance of the contact history.

use nalgebra::{Matrix3, Rotation3};
use oobleck::contact::kinematics::PairMotion;
use oobleck::contact::{ContactGeometry, ContactHistory, ContactLaw, ContactParams, ContactState};
use oobleck::lubrication::LubricationParams;
use oobleck_geometry::Vec3;

const KN: f64 = 1e3;
const KT: f64 = 400.0;
const KR: f64 = 250.0;

fn law(edit: impl FnOnce(&mut ContactParams)) -> ContactLaw {
    let mut c = ContactParams { kn: KN, ..Default::default() };
    c.friction.kt = KT;
    c.friction.kr = KR;
    c.friction.mu = 1.0;
    edit(&mut c);
    ContactLaw::new(&c, &LubricationParams::default())
}

/// A pair of unit spheres overlapping by `delta` along `n`.
fn geometry(n: Vec3, delta: f64) -> ContactGeometry {
    ContactGeometry::new(&(n.normalize() * (2.0 - delta)), 1.0, 1.0)
}

fn still() -> Vec3 {
    Vec3::zeros()
}

/// Reference: Coulomb's law with static and dynamic coefficients (Mari et al., J. Rheol.
/// 58, 1693 (2014), eq. 10). Sphere q slides over p at a constant tangential velocity
/// under a constant normal force F_n = kn delta: the tangential force grows as
/// kt v t while it is below mu_s F_n (sticking), then the contact slides at exactly
/// mu_d F_n; reversing the motion makes it stick again at once.
#[test]
fn pressed_pair_sticks_until_mu_fn_then_slides_at_mu_d_fn() {
    let (mu_s, ratio) = (0.8, 0.75);
    let law = law(|s| {
        s.friction.mu = mu_s;
        s.friction.mu_dynamic_ratio = ratio;
    });
    let n = Vec3::new(0.0, 1.0, 0.0);
    let delta = 0.01;
    let g = geometry(n, delta);
    let f_n = KN * delta;
    let e = Matrix3::zeros();
    let v = 0.3; // q moves along x
    let m = PairMotion { du_p: still(), du_q: Vec3::new(v, 0.0, 0.0), dw_p: still(), dw_q: still(), e: &e };
    let dt = 1e-4;
    let mut h = ContactHistory::default();
    let mut peak: f64 = 0.0;
    let mut t = 0.0;
    let mut slid_at = None;
    for _ in 0..2000 {
        h = law.advance(&h, &g, &g, &m, &still(), dt).expect("stays in contact");
        t += dt;
        let f = law.evaluate(&g, Some(&h));
        let ft = f.tangential.norm();
        peak = peak.max(ft);
        match f.state {
            ContactState::Sticking => {
                assert!(slid_at.is_none(), "a sliding contact driven on must keep sliding");
                assert!((ft - KT * v * t).abs() < 1e-9 * ft, "sticking: F_t = kt v t");
                assert!(ft <= mu_s * f_n * (1.0 + 1e-12));
                assert!(f.tangential.x < 0.0, "the force on q opposes its motion");
            }
            ContactState::Sliding => {
                slid_at.get_or_insert(t);
                assert!((ft - ratio * mu_s * f_n).abs() < 1e-12 * f_n, "sliding force {ft} vs mu_d F_n {}", ratio * mu_s * f_n);
            }
            ContactState::Frictionless => panic!("frictional contact reported frictionless"),
        }
    }
    let t_slide = slid_at.expect("the contact slides");
    // sliding starts at the first step where kt v t exceeds mu_s F_n
    let t_expected = mu_s * f_n / (KT * v);
    assert!(t_slide >= t_expected && t_slide < t_expected + 1.5 * dt, "slides at {t_slide}, expected {t_expected}");
    assert!((peak - mu_s * f_n).abs() < KT * v * dt, "peak {peak} vs mu_s F_n {}", mu_s * f_n);
    // reverse: sticks again, the force falls linearly from mu_d F_n
    let back = PairMotion { du_q: Vec3::new(-v, 0.0, 0.0), ..m };
    h = law.advance(&h, &g, &g, &back, &still(), dt).unwrap();
    let f = law.evaluate(&g, Some(&h));
    assert_eq!(f.state, ContactState::Sticking);
    assert!((f.tangential.norm() - (ratio * mu_s * f_n - KT * v * dt)).abs() < 1e-9 * f_n);
}

/// Reference: the rolling spring with its Coulomb-like limit (Luding, Granular Matter 10,
/// 235 (2008), eq. 14): counter-rotating spheres (Omega_p = -Omega_q) roll at
/// v_r = a_pq (Omega_p - Omega_q) x n; the rolling force grows as kr v_r t and is held at
/// mu_r F_n. It acts as opposite couples a_pq n x F_r on the two spheres and no force.
#[test]
fn rolling_resistance_is_limited_at_mu_r_fn() {
    let mu_r = 0.1;
    let law = law(|s| s.friction.mu_r = mu_r);
    let n = Vec3::new(1.0, 0.0, 0.0);
    let delta = 0.02;
    let g = geometry(n, delta);
    let f_n = KN * delta;
    let e = Matrix3::zeros();
    let w = Vec3::new(0.0, 0.0, 0.2);
    let m = PairMotion { du_p: still(), du_q: still(), dw_p: w, dw_q: -w, e: &e };
    // pure counter-rotation about z: the surfaces at the contact move alike, so no
    // sliding (v_s = n x (l_p w - l_q w) = 0 for equal spheres) and pure rolling
    let dt = 1e-4;
    let mut h = ContactHistory::default();
    let v_r = (w * 2.0).cross(&n).norm() * 0.5;
    let mut t = 0.0;
    let mut limited = false;
    for _ in 0..3000 {
        h = law.advance(&h, &g, &g, &m, &still(), dt).unwrap();
        t += dt;
        let f = law.evaluate(&g, Some(&h));
        assert!(f.tangential.norm() < 1e-12, "no sliding in pure rolling");
        let fr = f.rolling.norm();
        assert!(fr <= mu_r * f_n * (1.0 + 1e-12));
        if (fr - mu_r * f_n).abs() < 1e-12 * f_n {
            limited = true;
        } else {
            assert!(!limited, "a limited rolling spring driven on stays at the limit");
            assert!((fr - KR * v_r * t).abs() < 1e-9 * fr.max(1e-300));
        }
        assert!((f.torque_on_p() + f.torque_on_q()).norm() < 1e-12, "rolling couples cancel");
        assert!(f.torque_on_p().dot(&w) < 0.0 || fr == 0.0, "the couple opposes the rolling");
    }
    assert!(limited, "rolling force reached mu_r F_n (needs t > {})", mu_r * f_n / (KR * v_r));
}

/// Reference: cohesion as a pull-off force (module docs of contact::law). Two spheres in
/// contact are pulled apart slowly: the contact (and its spring, now pulling) persists
/// while kn delta + F_a >= 0, so it breaks at delta = -F_a/kn after carrying a tension of
/// exactly F_a; a pair that was not in contact feels no attraction at the same gap.
#[test]
fn cohesive_contact_pulls_off_at_f_a() {
    let f_a = 3.0;
    let law = law(|s| {
        s.cohesion = f_a;
        s.friction.mu = 0.0;
    });
    let n = Vec3::new(0.0, 0.0, 1.0);
    let e = Matrix3::zeros();
    let m = PairMotion { du_p: still(), du_q: still(), dw_p: still(), dw_q: still(), e: &e };
    let mut h = ContactHistory::default();
    let mut largest_tension: f64 = 0.0;
    let mut broke_at = None;
    let step = 1e-5;
    let mut delta = 0.01;
    while delta > -0.01 {
        let (g0, g1) = (geometry(n, delta), geometry(n, delta - step));
        delta -= step;
        match law.advance(&h, &g0, &g1, &m, &still(), 1.0) {
            Some(next) => {
                h = next;
                let f = law.evaluate(&g1, Some(&h));
                largest_tension = largest_tension.max(-f.normal);
            }
            None => {
                broke_at = Some(delta);
                break;
            }
        }
    }
    let broke_at = broke_at.expect("the contact breaks");
    assert!((broke_at + f_a / KN).abs() <= step, "broke at delta {broke_at}, expected {}", -f_a / KN);
    assert!((largest_tension - f_a).abs() <= KN * step, "tension before pull-off {largest_tension} vs F_a {f_a}");
    // no attraction without a formed contact
    let stretched = geometry(Vec3::new(1.0, 0.0, 0.0), -0.5 * f_a / KN);
    assert!(!law.in_contact(&stretched, false));
    assert!(law.in_contact(&stretched, true));
}

/// Reference: the critical-load model (Seto, Mari, Morris & Denn, PRL 111, 218301 (2013)):
/// friction acts only while the normal force exceeds F_CL. A contact with a stretched
/// spring carries no tangential force below the threshold and kt xi above it; crossing
/// below drops the stretch.
#[test]
fn friction_switches_on_above_the_critical_load() {
    let f_cl = 5.0;
    let law = law(|s| s.friction.critical_load = f_cl);
    let n = Vec3::new(0.0, 1.0, 0.0);
    let e = Matrix3::zeros();
    let m = PairMotion { du_p: still(), du_q: Vec3::new(0.1, 0.0, 0.0), dw_p: still(), dw_q: still(), e: &e };
    let below = geometry(n, 0.99 * f_cl / KN);
    let above = geometry(n, 1.01 * f_cl / KN);
    let h = ContactHistory { stretch: Vec3::new(-0.001, 0.0, 0.0), roll: still(), state: ContactState::Sticking };
    let fb = law.evaluate(&below, Some(&h));
    assert_eq!(fb.state, ContactState::Frictionless);
    assert_eq!(fb.tangential, still());
    let fa = law.evaluate(&above, Some(&h));
    assert_eq!(fa.state, ContactState::Sticking);
    assert!((fa.tangential.x - KT * 0.001).abs() < 1e-12);
    let dropped = law.advance(&h, &above, &below, &m, &still(), 1e-3).unwrap();
    assert_eq!(dropped.stretch, still());
    assert_eq!(dropped.state, ContactState::Frictionless);
    let kept = law.advance(&h, &above, &above, &m, &still(), 1e-3).unwrap();
    assert!((kept.stretch.x - (-0.001 + 0.1e-3)).abs() < 1e-15);
}

/// Reference: objectivity. A rigid rotation of the pair (both centres and both spins
/// turning at the same rate, no imposed flow) produces no sliding (the contact point is
/// at the middle of the overlap, so the surface velocities there agree exactly) and must
/// turn the stretch rigidly: after turning the pair by 1 rad about a general axis in 2000
/// steps, the stretch is the rotated initial stretch (error O(dt^2) per step from the
/// twist quadrature; bound 1e-6) and its length is unchanged to round-off.
#[test]
fn tangential_history_turns_rigidly_with_the_pair() {
    let law = law(|s| s.friction.mu_r = 0.5);
    let (a_p, a_q) = (1.0, 1.4);
    let omega = Vec3::new(0.3, -0.5, 0.8).normalize();
    let steps = 2000;
    let dt = 1.0 / steps as f64;
    let e = Matrix3::zeros();
    let mut xp = Vec3::new(0.1, 0.2, -0.3);
    let n0 = Vec3::new(0.4, 0.9, 0.2).normalize();
    let mut xq = xp + n0 * (a_p + a_q - 0.01);
    let xi0 = {
        let t = Vec3::new(1.0, -0.3, 0.5);
        (t - n0 * n0.dot(&t)) * 1e-3
    };
    let psi0 = {
        let t = Vec3::new(-0.2, 0.7, 0.1);
        (t - n0 * n0.dot(&t)) * 1e-3
    };
    let mut h = ContactHistory { stretch: xi0, roll: psi0, state: ContactState::Sticking };
    let step_rot = Rotation3::new(omega * dt);
    for _ in 0..steps {
        let g0 = ContactGeometry::new(&(xq - xp), a_p, a_q);
        let m = PairMotion { du_p: omega.cross(&xp), du_q: omega.cross(&xq), dw_p: omega, dw_q: omega, e: &e };
        let (xp1, xq1) = (step_rot * xp, step_rot * xq);
        let g1 = ContactGeometry::new(&(xq1 - xp1), a_p, a_q);
        h = law.advance(&h, &g0, &g1, &m, &omega, dt).unwrap();
        assert_eq!(h.state, ContactState::Sticking);
        xp = xp1;
        xq = xq1;
    }
    let total = Rotation3::new(omega * 1.0);
    let expect = total * xi0;
    assert!((h.stretch - expect).norm() < 1e-6 * xi0.norm(), "stretch {:?} vs rotated {:?}", h.stretch, expect);
    assert!((h.stretch.norm() - xi0.norm()).abs() < 1e-12 * xi0.norm());
    assert!((h.roll - total * psi0).norm() < 1e-6 * psi0.norm());
}

/// Reference: the sliding displacement after the touching, for a pair whose overlap grows
/// linearly over the step. A pair of unit spheres approaches along n = y at a constant rate
/// while q slides along x at `v`: apart by a gap of 0.002 at the start of a step `dt`,
/// overlapping by 0.006 at its end, it touches at 1/4 of the step, so its stretch at the
/// end is `v dt 3/4` (sticking, well below `mu F_n / kt`). A contact below the critical
/// load `F_CL` at the start and above it at the end gathers from the crossing of `F_CL`
/// (`(f_1 - F_CL) / (f_1 - f_0)` of the step). The `lfdem` model keeps the C++ code's
/// convention: a new contact starts unstretched at the end of its step, one crossing the
/// critical load gathers over the whole step.
#[test]
fn a_contact_formed_within_the_step_starts_its_spring_at_the_touching() {
    let n = Vec3::new(0.0, 1.0, 0.0);
    let e = Matrix3::zeros();
    let (v, dt) = (0.5, 1e-3);
    let m = PairMotion { du_p: still(), du_q: Vec3::new(v, -8.0, 0.0), dw_p: still(), dw_q: still(), e: &e };
    let (apart, touching) = (geometry(n, -0.002), geometry(n, 0.006));
    let spring = law(|_| {});
    let formed = spring.form(&apart, &touching, &m, &still(), dt).expect("in contact at the end");
    assert!((formed.stretch - Vec3::new(v * dt * 0.75, 0.0, 0.0)).norm() < 1e-15, "{:?}", formed.stretch);
    assert_eq!(formed.state, ContactState::Sticking);
    assert!(spring.form(&apart, &geometry(n, -0.001), &m, &still(), dt).is_none(), "still apart");
    // below the critical load at the start, above it at the end
    let f_cl = 3.0;
    let critical = law(|s| s.friction.critical_load = f_cl);
    let (below, above) = (geometry(n, 1e-3), geometry(n, 5e-3));
    let frictionless = ContactHistory::default();
    let crossed = critical.advance(&frictionless, &below, &above, &m, &still(), dt).unwrap();
    let part = (KN * 5e-3 - f_cl) / (KN * 5e-3 - KN * 1e-3);
    assert!((crossed.stretch.x - v * dt * part).abs() < 1e-15, "{} against {}", crossed.stretch.x, v * dt * part);
    assert!((critical.frictional_span(Some(&frictionless), &below, &above) - part).abs() < 1e-12);
    assert_eq!(critical.frictional_span(Some(&frictionless), &above, &above), 1.0);
    // the C++ code's convention
    let lfdem = law(|s| {
        s.model = oobleck::contact::ContactModel::Lfdem;
        s.friction.critical_load = f_cl;
    });
    assert_eq!(lfdem.form(&apart, &touching, &m, &still(), dt).unwrap(), ContactHistory::default());
    let whole = lfdem.advance(&frictionless, &below, &above, &m, &still(), dt).unwrap();
    let scale = lfdem.stiffness_scale(&above);
    assert!(KN * scale * 5e-3 > f_cl && KN * scale * 1e-3 < f_cl);
    assert!((whole.stretch.x - v * dt).abs() < 1e-15, "{}", whole.stretch.x);
}
