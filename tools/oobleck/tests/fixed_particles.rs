//! Fixed particles (walls) in the force balance (`oobleck::assembly::fixed`).
//!
//! References: the reduced system of a linear balance with prescribed unknowns,
//! `R_mm x_m = b_m - R_mf x_f`, solved here independently from the dense unpinned matrix;
//! force-freeness of every mobile particle (the balance itself); and momentum
//! conservation: pair forces cancel between the two particles of a pair, so the forces
//! of the suspension on the walls sum to the one-body drag on the mobile particles.

mod common;

use oobleck::assembly::{BalanceModel, FixedParticles, ForceBalance, ModelParams};
use oobleck::contact::ContactModel;
use oobleck::flow::ImposedFlow;
use oobleck::lubrication::Lubrication;
use oobleck::onebody::translational_drag;
use oobleck_geometry::Vec3;

/// Thickness of the layers at the bottom and the top of the box whose particles are fixed, units of a.
const WALL_LAYER: f64 = 2.5;

/// The particles below `WALL_LAYER` in group 1, above `ly - WALL_LAYER` in group 2, others mobile.
fn wall_groups(p: &oobleck_geometry::particles::Particles, ly: f64) -> Vec<u32> {
    p.position
        .iter()
        .map(|r| {
            if r.y < WALL_LAYER {
                1
            } else if r.y > ly - WALL_LAYER {
                2
            } else {
                0
            }
        })
        .collect()
}

/// Dense configurations with the particles below `y = 2.5` fixed in group 1 and above
/// `ly - 2.5` in group 2, in frictionless and frictional models, pairs of two fixed
/// particles not listed: the fixed particles move as prescribed, the mobile ones solve the
/// reduced system, are force-free, and the walls' forces balance the mobile drag.
#[test]
fn walls_move_as_prescribed_and_balance_the_mobile_drag() {
    let mut frictional = ModelParams::default();
    frictional.lubrication.level = Lubrication::Full;
    frictional.contact.model = ContactModel::Spring;
    frictional.contact.kn = 1e3;
    frictional.contact.friction.mu = 1.0;
    frictional.contact.friction.kt = 500.0;
    let mut squeeze = ModelParams::default();
    squeeze.lubrication.level = Lubrication::Squeeze;
    squeeze.contact.model = ContactModel::Spring;
    squeeze.contact.kn = 1e3;
    for (name, mut params) in [("squeeze", squeeze), ("full + friction", frictional)] {
        // solved to round-off, to compare with the dense reference
        params.solver.reuse_tol = Some(1e-13);
        params.solver.factor_precision = oobleck::assembly::FactorPrecision::Double;
        let (simbox, p) = common::random_spheres(50, 11.0, 1.4, -0.02, 3);
        let group = wall_groups(&p, simbox.ly);
        let fixed = FixedParticles::new(group.clone(), &p.position, ImposedFlow::default().vorticity());
        assert!(group.iter().filter(|&&g| g == 1).count() > 3 && group.iter().filter(|&&g| g == 2).count() > 3);
        let all: Vec<(u32, u32)> =
            oobleck_geometry::neighbour::brute_force_pairs(&simbox, &p.position, |i, j| p.radius[i] + p.radius[j] + 1.5)
                .into_iter()
                .filter(|&(i, j)| !fixed.both_fixed(i, j))
                .map(|(i, j)| (i as u32, j as u32))
                .collect();
        let model = BalanceModel::new(&params, p.packing_fraction(&simbox));
        let d = model.d;
        // the reference: the unpinned system of the same pairs, reduced by hand
        let mut free = ForceBalance::new(model.clone(), &p.radius, &p.species, all.clone()).unwrap();
        if params.contact.has_friction() {
            free.restore_histories(&common::stretched_contacts(&simbox, &p, &all, 3, 0.05, 0.05));
        }
        free.assemble_at(&simbox, &p.position, &p.radius, &p.species);
        let r = free.dense_matrix();
        let (b_rate, b_force) = free.rhs_parts();
        let b: Vec<f64> = b_rate.iter().zip(b_force).map(|(a, f)| a + f).collect();
        let x_f = fixed.prescribed(d);
        let mobile: Vec<usize> = (0..p.len() * d).filter(|&k| !fixed.is_fixed(k / d)).collect();
        let rmm = nalgebra::DMatrix::from_fn(mobile.len(), mobile.len(), |a, c| r[(mobile[a], mobile[c])]);
        let rhs = nalgebra::DVector::from_fn(mobile.len(), |a, _| {
            b[mobile[a]] - (0..p.len() * d).map(|c| r[(mobile[a], c)] * x_f[c]).sum::<f64>()
        });
        let x_ref = rmm.cholesky().unwrap().solve(&rhs);

        let mut pinned = ForceBalance::new(model, &p.radius, &p.species, all.clone()).unwrap();
        pinned.set_fixed(fixed.clone());
        if params.contact.has_friction() {
            pinned.restore_histories(&common::stretched_contacts(&simbox, &p, &all, 3, 0.05, 0.05));
        }
        let v = pinned.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
        let unknown = |k: usize| if k % d < 3 { v.du[k / d][k % d] } else { v.dw[k / d][k % d - 3] };
        for k in 0..p.len() * d {
            if fixed.is_fixed(k / d) {
                // exactly: the wall stays rigid (the rate is 1)
                assert_eq!(unknown(k), x_f[k], "{name}: fixed unknown {k}");
            }
        }
        let scale = x_ref.amax();
        for (a, &k) in mobile.iter().enumerate() {
            assert!((unknown(k) - x_ref[a]).abs() < 1e-6 * scale, "{name}: mobile unknown {k}: {} against {}", unknown(k), x_ref[a]);
        }
        // force-free mobile particles, and the momentum balance
        let mut net = vec![Vec3::zeros(); p.len()];
        for st in pinned.states() {
            let (i, j) = (st.p as usize, st.q as usize);
            let lub = pinned.lubrication_forces(st, &v);
            let on_q = pinned.contact_force_on_q(st, &v) + st.n() * st.repulsion;
            net[i] += lub.f_p - on_q;
            net[j] += lub.f_q + on_q;
        }
        let drag = |i: usize| -v.du[i] * (pinned.model().one_body.fu * translational_drag(p.radius[i]));
        let mut mobile_drag = Vec3::zeros();
        let mut largest = 0.0f64;
        for i in (0..p.len()).filter(|&i| !fixed.is_fixed(i)) {
            let f = net[i] + drag(i);
            largest = largest.max(net[i].norm());
            assert!(f.norm() < 1e-6 * (1.0 + net[i].norm()), "{name}: mobile particle {i} carries {f:?}");
            mobile_drag += drag(i);
        }
        let walls = pinned.fixed_group_forces(&v);
        assert_eq!(walls.len(), 2);
        assert!(walls[0].norm() > 1e-3 * largest && walls[1].norm() > 1e-3 * largest, "{name}: walls {walls:?}");
        let balance = walls[0] + walls[1] - mobile_drag;
        assert!(balance.norm() < 1e-6 * (walls[0].norm() + walls[1].norm()), "{name}: walls {walls:?}, mobile drag {mobile_drag:?}");
    }
}

/// Along a trajectory (a dense frictional suspension between two layers of fixed particles
/// taken from the same configuration, 60 steps): every wall moves rigidly with the flow at
/// its mean height (y unchanged to the bit, x advanced by `gamma_dot y_g t` up to whole box
/// lengths, to round-off), and at every observed state the walls' forces balance the mobile
/// particles' drag.
#[test]
fn walls_stay_rigid_and_balance_the_drag_along_a_trajectory() {
    let (simbox, p) = common::random_spheres(50, 11.0, 1.4, -0.02, 3);
    let mut params = oobleck::SimParams::default();
    params.model.lubrication.level = Lubrication::Full;
    params.model.contact.model = ContactModel::Spring;
    params.model.contact.kn = 1e3;
    params.model.contact.friction.mu = 1.0;
    params.model.contact.friction.kt = 500.0;
    params.model.solver.reuse_tol = Some(1e-12);
    let group = wall_groups(&p, simbox.ly);
    let start = p.position.clone();
    let mut sim = oobleck::integrate::Simulation::from_packing(params, simbox, p, 0.0).unwrap();
    sim.set_fixed_groups(&group).unwrap();
    let mean_y = |g: u32| {
        let ys: Vec<f64> = start.iter().zip(&group).filter(|(_, &h)| h == g).map(|(r, _)| r.y).collect();
        ys.iter().sum::<f64>() / ys.len() as f64
    };
    let (y1, y2) = (mean_y(1), mean_y(2));
    for step in 0..60 {
        sim.step(f64::INFINITY).unwrap();
        if step % 20 != 19 {
            continue;
        }
        sim.observe().unwrap();
        let v = sim.velocities().clone();
        let walls = sim.balance().fixed_group_forces(&v);
        let drag: Vec3 = (0..group.len())
            .filter(|&i| group[i] == 0)
            .map(|i| -v.du[i] * (sim.balance().model().one_body.fu * translational_drag(sim.particles().radius[i])))
            .sum();
        assert!(
            (walls[0] + walls[1] - drag).norm() < 1e-6 * (walls[0].norm() + walls[1].norm()),
            "step {step}: {walls:?} against {drag:?}"
        );
        let t = sim.time();
        let lx = sim.simbox().lx;
        for (i, (&g, r0)) in group.iter().zip(&start).enumerate().filter(|(_, (&g, _))| g > 0) {
            let r = sim.particles().position[i];
            assert_eq!(r.y, r0.y, "step {step}: wall particle {i} left its height");
            let dx = r.x - r0.x - t * if g == 1 { y1 } else { y2 };
            assert!((dx - (dx / lx).round() * lx).abs() < 1e-9 * lx, "step {step}: wall particle {i} off its wall by {dx}");
        }
    }
}
