//! The `lfdem` model against the C++ LF-DEM code's own output (ryseto/LF_DEM at 00fa7cc0,
//! `data/reference/lfdem/`, README there): its configurations, imported with
//! `oobleck_packing::lfdem`, sheared with its parameters, must give the stresses its time series
//! records. At strain 0 the configuration is the same in both codes, so the stress is
//! compared to the printed digits; over the first strain 0.2 the trajectories have not yet
//! diverged (the dynamics is chaotic only on longer strains), so the interval means follow
//! the instantaneous rows within a per cent.

use oobleck::assembly::{BalanceModel, ForceBalance};
use oobleck::contact::ContactModel;
use oobleck::integrate::Simulation;
use oobleck::lubrication::Lubrication;
use oobleck::stress::{stress_from_stresslets, Rheology, StressletSums};
use oobleck::SimParams;
use oobleck_packing::lfdem::read_lfdem;
use std::path::PathBuf;

fn reference(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/reference/lfdem").join(name)
}

/// Rows of an LF-DEM data file (1-based column `k` is `row[k - 1]`).
fn data_rows(name: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(reference(name)).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect()
}

/// The reference runs, as in their parameter files (`params_*.txt`): tangential
/// lubrication, delta 1e-3, lub_max_gap 0.5, contact relaxation time 1e-3, Stokes drag, no
/// Einstein stresslet, predictor-corrector, disp_max 1e-3 (fastest particle, strain per
/// step at most disp_max); `reuse_max_iter = 0`: exact factorisations, so the
/// comparison at strain 0 is not limited by a CG tolerance.
fn params(frictional: bool) -> SimParams {
    let mut p = SimParams::default();
    let m = &mut p.model;
    m.contact.model = ContactModel::Lfdem;
    m.lubrication.level = Lubrication::Tangential;
    m.lubrication.delta = 1e-3;
    m.lubrication.xi_max = 0.5;
    m.one_body.einstein_stresslet = false;
    m.contact.tau = 1e-3;
    m.solver.reuse_max_iter = 0;
    m.solver.refactor_after = 0;
    if frictional {
        m.contact.kn = 20000.0;
        m.contact.friction.mu = 1.0;
        m.contact.friction.kt = 10000.0;
        m.contact.friction.tau_t = 0.0;
    } else {
        m.contact.kn = 2000.0;
    }
    p.step.disp_max = 1e-3;
    p.step.dt_max = 1e-3;
    p.step.disp_fraction = 0.0;
    p
}

/// Reference: row 0 (strain 0) of both reference series: viscosity (col 4) and its
/// hydrodynamic part (col 7, solvent included), N1 (col 10), N2 (col 11), particle pressure
/// (col 12, which has a lubrication part in that code's stresslet convention), the number of
/// interactions (col 20) and the minimum gap (col 15), printed to 6 significant digits; the frictional
/// configuration (min gap 2.6e-4) tests the strongest lubrication.
#[test]
fn stress_of_the_reference_configurations_at_strain_0_equals_the_cpp_codes() {
    for (conf, data, frictional) in [
        ("D3N500VF0.55Bidi1.4_0.5Cubic_1_.dat", "data_phi055_frictionless.dat", false),
        ("D3N500VF0.52Bidi1.4_oobleck_seed2.dat", "data_phi052_mu1.dat", true),
    ] {
        let c = read_lfdem(&reference(conf)).unwrap();
        let (simbox, p) = (c.simbox, c.particles);
        let params = params(frictional);
        let model = BalanceModel::new(&params.model, p.packing_fraction(&simbox));
        let range = |i: usize, j: usize| model.interaction_range(p.radius[i], p.radius[j]) + 0.1;
        let pairs = oobleck_geometry::neighbour::brute_force_pairs(&simbox, &p.position, range)
            .into_iter()
            .map(|(i, j)| (i as u32, j as u32))
            .collect();
        let mut b = ForceBalance::new(model, &p.radius, &p.species, pairs).unwrap();
        let v = b.solve(&simbox, &p.position, &p.radius, &p.species).unwrap();
        let s = b.stresslets_by_source(&v, &p.radius).unwrap();
        let stress = |m: &nalgebra::Matrix3<f64>| Rheology::of(&stress_from_stresslets(m, simbox.stress_volume()));
        let all = stress(&s.total());
        let hydro = stress(&s.hydro);
        let row = &data_rows(data)[0];
        assert_eq!(row[1], 0.0, "row 0 is at strain 0");
        let close = |what: &str, ours: f64, theirs: f64| {
            // 6 printed digits of a value of order 10, and round-off of the solve
            assert!((ours - theirs).abs() <= 2e-5 * (1.0 + row[3].abs()), "{conf}: {what} {ours} against the C++ code's {theirs}");
        };
        close("viscosity", 1.0 + all.sigma_xy, row[3]);
        close("hydro part", 1.0 + hydro.sigma_xy, row[6]);
        close("N1", all.n1, row[9]);
        close("N2", all.n2, row[10]);
        close("pressure", all.pressure, row[11]);
        let interactions = b.states().iter().filter(|st| st.lub.is_some() || st.in_contact()).count();
        assert_eq!(interactions as f64, row[19], "{conf}: interactions");
        assert!((b.min_gap() - row[14]).abs() <= 5e-6 * row[14], "{conf}: min gap {} against {}", b.min_gap(), row[14]);
    }
}

/// Reference: the frictionless series over strain 0-0.2 (rows every 0.01, instantaneous).
/// The same configuration, sheared in both codes, follows the same trajectory while the
/// contact network forms (Z from 0 to 1.7); each interval mean of oobleck is compared with
/// the mean of the two rows bounding its interval. Viscosity and each of its parts
/// (contact, dashpot, hydro), N1, N2 and the pressure within 3 % of the viscosity, Z within
/// 0.03 (measured: at most 1.2 % and 0.001 up to strain 0.3).
#[test]
fn early_shear_follows_the_cpp_codes_trajectory() {
    const END: f64 = 0.2;
    const INTERVAL: f64 = 0.01;
    let c = read_lfdem(&reference("D3N500VF0.55Bidi1.4_0.5Cubic_1_.dat")).unwrap();
    let (simbox, p) = (c.simbox, c.particles);
    let n = p.len() as f64;
    let volume = simbox.stress_volume();
    let mut params = params(false);
    params.model.solver.reuse_max_iter = 20;
    params.model.solver.refactor_after = 5;
    let rows = data_rows("data_phi055_frictionless.dat");
    let row_at = |s: f64| rows.iter().find(|r| (r[1] - s).abs() < 1e-6).unwrap_or_else(|| panic!("no row at strain {s}"));
    let mut sim = Simulation::from_packing(params, simbox, p, 0.0).unwrap();
    let mut k = 1;
    while (k as f64) * INTERVAL <= END + 1e-9 {
        let end = k as f64 * INTERVAL;
        let (mut sums, mut contacts, mut w) = (StressletSums::default(), 0.0, 0.0);
        while sim.strain() < end - 1e-12 {
            let r = sim.step(end).unwrap();
            sums.add_scaled(&r.snapshot.stresslets, r.dt);
            contacts += r.snapshot.census.contacts as f64 * r.dt;
            w += r.dt;
        }
        let mean = sums.scaled(1.0 / w);
        let stress = |m: &nalgebra::Matrix3<f64>| Rheology::of(&stress_from_stresslets(m, volume));
        let (all, contact, dashpot, hydro) = (stress(&mean.total()), stress(&mean.contact), stress(&mean.dashpot), stress(&mean.hydro));
        let (a, b) = (row_at(end - INTERVAL), row_at(end));
        let theirs = |col: usize| 0.5 * (a[col - 1] + b[col - 1]);
        let eta = theirs(4);
        let ours = [1.0 + all.sigma_xy, contact.sigma_xy, dashpot.sigma_xy, 1.0 + hydro.sigma_xy, all.n1, all.n2, all.pressure];
        for (what, value, col) in [
            ("viscosity", ours[0], 4),
            ("contact part", ours[1], 5),
            ("dashpot part", ours[2], 6),
            ("hydro part", ours[3], 7),
            ("N1", ours[4], 10),
            ("N2", ours[5], 11),
            ("pressure", ours[6], 12),
        ] {
            assert!((value - theirs(col)).abs() <= 0.03 * eta, "strain {end}: {what} {value} against the C++ code's {}", theirs(col));
        }
        let z = 2.0 * contacts / w / n;
        assert!((z - theirs(18)).abs() <= 0.03, "strain {end}: Z {z} against {}", theirs(18));
        k += 1;
    }
}
