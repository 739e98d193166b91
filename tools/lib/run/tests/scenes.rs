//! The shipped scenes (data/scenes/frictionless-phi0.50 and 0.55) on their N = 500
//! packings, for a short strain (the full strain-5 runs are `make check-scenes`, with
//! their figures in BENCHMARKS.md): the run ends without numerical trouble, every output
//! row is finite, overlaps stay small, and the conservation of particles and volume
//! fraction holds through the Lees-Edwards wrapping.

use oobleck_formats::schema::{RunRow, SeriesRow};
mod common;

use oobleck_formats::{read_packing, read_series};
use oobleck_packing::PackSpec;
use oobleck_scene::Scene;

fn run_scene(phi: f64) {
    let path = format!("{}/../../../data/scenes/frictionless-phi{phi:.2}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let scene = Scene::from_toml(
        &text,
        &["time.strain=0.02".into(), "output.series_interval=0.005".into(), "output.frame_interval=0.01".into()],
        &path,
    )
    .unwrap();
    let spec = PackSpec { n: 500, phi, seed: 1, ..PackSpec::default() };
    let (dir, packing, prov) = common::written_packing(&scene, &spec);
    let out = dir.path().join("run");
    let summary = oobleck_run::run_shear(scene, packing, &prov, &out, None, |_| {}).unwrap();
    assert!((summary.strain - 0.02).abs() < 1e-12);
    let t = read_series(&out.join("series.parquet")).unwrap();
    assert_eq!(t.len(), 4);
    for r in &t.rows {
        for c in SeriesRow::columns() {
            assert!(r.number(c).is_finite(), "{}", c.name());
        }
    }
    // relative viscosity above the Einstein value 1 + 2.5 phi: the stress power is the
    // dissipation (at least the one-body part, which gives Einstein's value) plus the
    // rate of change of the spring energy, negligible at these small overlaps
    for eta in t.column(|r| r.eta.total) {
        assert!(eta > 1.0 + 2.5 * phi, "eta_r = {eta}");
    }
    for ov in t.column(|r| r.max_overlap) {
        assert!(ov < 0.05, "overlap {ov} of the smaller radius");
    }
    let fin = read_packing(&out.join("final.h5")).unwrap();
    assert_eq!(fin.particles.len(), 500);
    assert!((fin.particles.packing_fraction(&fin.simbox) - phi).abs() < 1e-12);
    for x in &fin.particles.position {
        assert!(x.x >= 0.0 && x.x < fin.simbox.lx && x.y >= 0.0 && x.y < fin.simbox.ly && x.z >= 0.0 && x.z < fin.simbox.lz);
    }
}

#[test]
fn scene_phi_050_runs_cleanly() {
    run_scene(0.50);
}

#[test]
fn scene_phi_055_runs_cleanly() {
    run_scene(0.55);
}
