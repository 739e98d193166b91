//! `oobleck-export` on a synthetic run directory: the GSD file is read back by the
//! independent Rust reader (`oobleck_analysis::gsd::GsdFile`) and by the `gsd`
//! Python package (the reference implementation of the format; installed with pip
//! when missing, the check is skipped with a note when that is impossible).

use std::path::Path;
use std::process::Command;

use oobleck_analysis::gsd::GsdFile;
use oobleck_formats::schema::InteractionRow;
use oobleck_formats::{FrameRef, FramesWriter, Provenance, TableWriter};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;

const BIN: &str = env!("CARGO_BIN_EXE_oobleck-export");

/// Two frames of four particles (two species) in a sheared 3D box; frame 0 has no
/// contact, frame 1 has contacts 0-1 (sticking, f = 2.5) and 2-3 across the y
/// boundary (sliding, f = 0.5), plus a lubrication-only row.
fn write_run(dir: &Path) -> (Vec<Vec<Vec3>>, Vec<SimBox>) {
    let particles = Particles { position: vec![Vec3::zeros(); 4], radius: vec![1.0, 1.0, 1.4, 1.4], species: vec![0, 0, 1, 1] };
    let prov = Provenance::new("test", "0", "");
    let mut fw = FramesWriter::create(
        &dir.join("frames.h5"),
        &particles,
        oobleck_geometry::Dim::Three,
        false,
        oobleck_formats::UnitSystem::Rate,
        &prov,
    )
    .unwrap();
    let mut boxes = Vec::new();
    let mut positions = Vec::new();
    for (k, strain) in [0.0, 0.5].iter().enumerate() {
        let mut b = SimBox::new_3d(12.0, 10.0, 8.0);
        b.set_strain(*strain);
        let pos = vec![
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(2.9, 2.0, 3.0),
            Vec3::new(6.0, 9.5, 4.0),
            Vec3::new(6.0 - 5.0 + 0.2, 0.6, 4.0 + 0.1 * k as f64),
        ];
        let vel = vec![Vec3::new(0.1, 0.0, 0.0); 4];
        fw.append(&FrameRef {
            step: 10 * k as u64,
            time: *strain,
            strain: *strain,
            simbox: &b,
            positions: &pos,
            velocities: &vel,
            angular_velocities: None,
            images: &[[0; 3]; 4],
        })
        .unwrap();
        boxes.push(b);
        positions.push(pos);
    }
    fw.finish().unwrap();
    let mut t = TableWriter::create(
        &dir.join("interactions.parquet"),
        oobleck_formats::schema::interaction_columns(oobleck_formats::UnitSystem::Rate),
        &prov,
        Some(oobleck_formats::UnitSystem::Rate),
    )
    .unwrap();
    let row = |frame: i64, strain: f64, i: u32, j: u32, n: Vec3, gap: f64, fc: f64, state: u32| {
        InteractionRow {
            frame,
            strain,
            i,
            j,
            gap,
            normal: [n.x, n.y, n.z],
            f_contact_normal: fc,
            f_contact_tangential: 0.25 * fc,
            contact_state: state,
            ..Default::default()
        }
        .values()
    };
    t.push_row(&row(0, 0.0, 0, 1, Vec3::x(), -0.05, 0.0, 0)).unwrap();
    t.push_row(&row(1, 0.5, 0, 1, Vec3::x(), -0.05, 2.5, 2)).unwrap();
    t.push_row(&row(1, 0.5, 2, 3, Vec3::y(), -0.01, 0.5, 3)).unwrap();
    t.push_row(&row(1, 0.5, 1, 2, Vec3::y(), 0.3, 0.0, 0)).unwrap();
    t.finish().unwrap();
    (positions, boxes)
}

#[test]
fn gsd_round_trips_through_the_rust_reader_and_python_gsd() {
    let dir = tempfile::tempdir().unwrap();
    let (positions, boxes) = write_run(dir.path());
    let out = dir.path().join("x.gsd");
    let o = Command::new(BIN).arg(dir.path()).args(["--skip-strain", "0"]).arg("-o").arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.path().join("x.gsd.provenance.toml").exists());

    let g = GsdFile::read(&out).unwrap();
    assert_eq!(g.frames(), 2);
    assert_eq!(g.schema, "hoomd");
    for f in 0..2u64 {
        let b = &boxes[f as usize];
        let bx = g.f32s(f, "configuration/box").unwrap();
        assert_eq!(bx[..3], [12.0, 10.0, 8.0]);
        assert!((bx[3] as f64 - b.le_offset / b.ly).abs() < 1e-6, "xy tilt = le_offset / ly");
        assert_eq!(g.u32s(f, "particles/N").unwrap(), vec![4]);
        assert_eq!(g.u32s(f, "particles/typeid").unwrap(), vec![0, 0, 1, 1]);
        assert_eq!(g.strings(f, "particles/types").unwrap(), vec!["s0", "s1"]);
        assert_eq!(g.f32s(f, "particles/diameter").unwrap(), vec![2.0, 2.0, 2.8, 2.8]);
        assert_eq!(g.u64s(f, "configuration/step").unwrap(), vec![10 * f]);
        let p = g.f32s(f, "particles/position").unwrap();
        for (i, r) in positions[f as usize].iter().enumerate() {
            let q = Vec3::new(p[3 * i] as f64 + 6.0, p[3 * i + 1] as f64 + 5.0, p[3 * i + 2] as f64 + 4.0);
            assert!(b.separation(r, &q).norm() < 1e-5, "particle {i}: an image of the original position");
        }
    }
    assert_eq!(g.u32s(0, "bonds/N").unwrap(), vec![0]);
    assert!(g.chunk(0, "bonds/group").is_none());
    assert!(g.f32s(0, "log/bonds/force_normal").unwrap()[0].is_nan(), "placeholder of a frame without contacts");
    assert_eq!(g.u32s(1, "bonds/N").unwrap(), vec![2]);
    assert_eq!(g.u32s(1, "bonds/group").unwrap(), vec![0, 1, 2, 3]);
    assert_eq!(g.u32s(1, "bonds/typeid").unwrap(), vec![1, 2], "sticking, sliding");
    assert_eq!(g.f32s(1, "log/bonds/force_normal").unwrap(), vec![2.5, 0.5]);
    assert_eq!(g.f32s(1, "log/bonds/force_tangential").unwrap(), vec![0.625, 0.125]);

    // the reference reader
    let py = r#"
import sys
import gsd.hoomd
with gsd.hoomd.open(sys.argv[1], 'r') as t:
    assert len(t) == 2, len(t)
    f = t[1]
    b = f.configuration.box
    assert abs(b[0] - 12) < 1e-6 and abs(b[1] - 10) < 1e-6 and abs(b[3] - float(sys.argv[2])) < 1e-6, b
    assert f.particles.N == 4 and list(f.particles.types) == ['s0', 's1']
    assert list(f.particles.typeid) == [0, 0, 1, 1]
    assert f.bonds.N == 2 and f.bonds.group.tolist() == [[0, 1], [2, 3]], f.bonds.group
    assert list(f.bonds.types) == ['frictionless', 'sticking', 'sliding', 'other']
    assert f.log['bonds/force_normal'].tolist() == [2.5, 0.5]
    assert t[0].bonds.N == 0 and t[0].log['bonds/force_normal'].size == 1
    print('python gsd ok', f.particles.position[0].tolist())
"#;
    let tilt = (boxes[1].le_offset / boxes[1].ly).to_string();
    if !python_gsd_available() {
        eprintln!("note: the Python gsd package is unavailable (no python3 or pip install failed): reference-reader check skipped");
        return;
    }
    let o = Command::new("python3").args(["-c", py]).arg(&out).arg(&tilt).output().unwrap();
    assert!(o.status.success(), "python gsd: {}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stdout).contains("python gsd ok"));
}

/// True when `import gsd.hoomd` works, after a `pip install gsd` if needed.
fn python_gsd_available() -> bool {
    let ok = |c: &mut Command| c.output().map(|o| o.status.success()).unwrap_or(false);
    if ok(Command::new("python3").args(["-c", "import gsd.hoomd"])) {
        return true;
    }
    let _ = Command::new("python3").args(["-m", "pip", "install", "--quiet", "gsd"]).status();
    ok(Command::new("python3").args(["-c", "import gsd.hoomd"]))
}

#[test]
fn missing_run_and_bad_options_fail_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let o = Command::new(BIN).arg(dir.path().join("nope")).output().unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("nope") && !e.contains("panicked"), "{e}");
    write_run(dir.path());
    let o = Command::new(BIN).arg(dir.path()).args(["--every", "0"]).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--every"));
    let o = Command::new(BIN).arg(dir.path()).args(["--skip-strain", "3"]).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("frames.h5") && e.contains("no frame selected"), "{e}");
}
