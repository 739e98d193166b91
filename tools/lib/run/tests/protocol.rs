//! Protocols: shear reversal and stepped stress sequences.

use oobleck::assembly::Drive;
use oobleck::contact::ContactModel;
use oobleck::integrate::Simulation;
use oobleck::protocol::{ControlMode, ControlStep};
use oobleck_formats::{read_packing, read_series, Provenance};
use oobleck_scene::Scene;

/// Shear forward by `strain`, then back: the largest distance of a particle from its start,
/// and its largest non-affine excursion at the turning point.
fn forward_and_back(disp_max: f64, strain: f64) -> (f64, f64, f64) {
    // a tight cluster of four spheres (gaps 0.1 to 0.3 a) alone in a large box: every pair
    // stays within the lubrication range throughout, so the velocities are smooth in time
    // (a pair crossing xi_max would make them jump and the error first order)
    let simbox = oobleck_geometry::SimBox::new_3d(16.0, 16.0, 16.0);
    let c = oobleck_geometry::Vec3::new(8.0, 8.0, 8.0);
    let position = vec![
        c,
        c + oobleck_geometry::Vec3::new(2.5, 0.0, 0.0),
        c + oobleck_geometry::Vec3::new(1.1, 1.75, 0.3),
        c + oobleck_geometry::Vec3::new(1.2, 0.7, 2.15),
    ];
    let p = oobleck_geometry::particles::Particles { position, radius: vec![1.0, 1.4, 0.9 + 0.1, 1.0], species: vec![0, 1, 0, 0] };
    let mut scene = Scene::default();
    scene.hydro.xi_max = 2.0;
    scene.contact.model = ContactModel::None;
    scene.time.disp_max = disp_max;
    // solves to round-off: the test resolves reversibility at 1e-10 a
    scene.solver.reuse_tol = Some(1e-13);
    let start = p.position.clone();
    let mut sim = Simulation::from_packing(scene.sim_params(), simbox, p, 0.0).unwrap();
    sim.set_drive(Drive::Rate(1.0));
    while sim.strain() < strain - 1e-12 {
        sim.step(strain).unwrap();
    }
    let affine = |x: &oobleck_geometry::Vec3, box_strain: f64| oobleck_geometry::Vec3::new(x.x + box_strain * x.y, x.y, x.z);
    let excursion = start
        .iter()
        .zip(&sim.particles().position)
        .map(|(x0, x)| sim.simbox().separation(&affine(x0, sim.box_strain()), x).norm())
        .fold(0.0, f64::max);
    sim.set_drive(Drive::Rate(-1.0));
    while sim.strain() < 2.0 * strain - 1e-12 {
        sim.step(2.0 * strain).unwrap();
    }
    assert!((sim.strain() - 2.0 * strain).abs() < 1e-12, "accumulated strain {}", sim.strain());
    let back = start.iter().zip(&sim.particles().position).map(|(x0, x)| sim.simbox().separation(x0, x).norm()).fold(0.0, f64::max);
    (back, excursion, sim.box_strain())
}

/// Reference: kinematic reversibility of Stokes flow (Pine, Gollub, Brady & Leshansky,
/// Nature 438, 997 (2005)): without contacts or noise, particles sheared forward by a
/// strain and back by the same strain return to where they started. The predictor-
/// corrector retraces its own steps up to its local error and the solver tolerance
/// (measured: 3e-10 a), far below the cluster's non-affine excursion at the turning
/// point; the box strain, and with it the Lees-Edwards offset, returns to zero while the
/// accumulated strain does not. (With pairs crossing the lubrication cutoff xi_max the
/// velocities jump and the return error grows to about 1e-4 a, first order in the step.)
#[test]
fn reversed_shear_retraces_the_trajectory() {
    let (back, excursion, box_strain) = forward_and_back(4e-4, 0.5);
    assert!(box_strain.abs() < 1e-12, "box strain {box_strain}");
    assert!(excursion > 1e-2, "non-affine excursion {excursion} too small for a meaningful test");
    assert!(back < 1e-6 * excursion, "returned within {back} a (excursion {excursion})");
}

/// A stepped stress sequence under stress control: the total shear stress of every
/// series row equals the value imposed over it (each solve meets its target exactly),
/// the row boundaries include the step, and the rate responds (a larger stress shears
/// faster).
#[test]
fn stepped_stress_sequence_imposes_each_value_over_its_strain() {
    let mut scene = Scene::default();
    scene.control.units = oobleck_formats::UnitSystem::Repulsion;
    scene.control.mode = ControlMode::Stress;
    scene.repulsion.force = 1.0;
    scene.control.stress = 1.0;
    scene.control.steps = vec![ControlStep { from: 0.013, value: 4.0 }];
    scene.time.strain = 0.03;
    scene.output.series_interval = 0.005;
    scene.output.frame_interval = 0.0;
    // under stress control a row ends with the step that crosses its strain: steps below
    // 1e-3 of strain here (the frictional calibrated tolerance) put it within the bound below
    scene.time.tolerance = Some(oobleck::calibration::FRICTIONAL.step);
    scene.validate("test").unwrap();
    let (simbox, particles, _) =
        oobleck_packing::generate(&oobleck_packing::PackSpec { n: 60, phi: 0.45, seed: 2, ..Default::default() }).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    let prov = Provenance::new("test", "0", scene.to_toml());
    oobleck_formats::write_packing(&pack, &simbox, &particles, &[], &prov).unwrap();
    let out = dir.path().join("run");
    oobleck_run::run_shear(scene, read_packing(&pack).unwrap(), &prov, &out, None, |_| {}).unwrap();
    let t = read_series(&out.join("series.parquet")).unwrap();
    let (strain, stress, rate) = (t.column(|r| r.strain), t.column(|r| r.stress), t.column(|r| r.shear_rate));
    let mut before = Vec::new();
    let mut after = Vec::new();
    let mut prev = 0.0;
    for k in 0..t.len() {
        // a row's interval is (previous row's strain, its strain]
        let imposed = if prev >= 0.013 - 1e-9 { 4.0 } else { 1.0 };
        assert!(prev >= 0.013 - 1e-9 || strain[k] <= 0.013 + 1e-3, "the step is a row boundary: row {k} spans {prev}..{}", strain[k]);
        assert!((stress[k] - imposed).abs() < 1e-9 * imposed, "row {k} ({prev}..{}): stress {} vs imposed {imposed}", strain[k], stress[k]);
        if imposed == 1.0 {
            before.push(rate[k])
        } else {
            after.push(rate[k])
        }
        prev = strain[k];
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    assert!(!before.is_empty() && !after.is_empty());
    assert!(mean(&after) > 2.0 * mean(&before), "rate {} then {}", mean(&before), mean(&after));
}
