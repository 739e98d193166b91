//! frames.h5: append and read back, resume with truncation, a killed writer.

use std::path::Path;

use oobleck_formats::{read_frames, FrameRef, FramesWriter, IoError, Provenance};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};

const N: usize = 7;

fn particles() -> Particles {
    Particles {
        position: vec![Vec3::zeros(); N],
        radius: (0..N).map(|i| 1.0 + 0.4 * (i % 2) as f64).collect(),
        species: (0..N).map(|i| (i % 2) as u32).collect(),
    }
}

fn prov() -> Provenance {
    Provenance::new("oobleck-shear", "0.1.0", "rate = 1")
}

/// Deterministic, awkward data of frame `k`.
fn vectors(k: usize, salt: f64) -> Vec<Vec3> {
    (0..N).map(|i| Vec3::new(k as f64 / 3.0 + i as f64, salt * (i as f64).sqrt(), -(k as f64) * 1e-17)).collect()
}

fn simbox(k: usize) -> SimBox {
    let mut b = SimBox::new_3d(12.0, 10.0, 8.0);
    b.set_strain(0.01 * k as f64);
    b
}

/// Image counts of frame `k`, different for every particle and frame.
fn images(k: usize) -> Vec<[i32; 3]> {
    (0..N as i32).map(|i| [i - k as i32, k as i32, -(i % 3)]).collect()
}

fn append(w: &mut FramesWriter, k: usize, rot: bool) {
    let b = simbox(k);
    let (p, v, o) = (vectors(k, 1.0), vectors(k, 2.0), vectors(k, 3.0));
    let im = images(k);
    w.append(&FrameRef {
        step: 100 * k as u64,
        time: 0.01 * k as f64,
        strain: 0.01 * k as f64,
        simbox: &b,
        positions: &p,
        velocities: &v,
        angular_velocities: if rot { Some(&o) } else { None },
        images: &im,
    })
    .unwrap();
}

fn check_frame(f: &oobleck_formats::Frames, k: usize, rot: bool) {
    assert_eq!(f.step[k], 100 * k as u64);
    assert_eq!(f.time[k].to_bits(), (0.01 * k as f64).to_bits());
    assert_eq!(f.strain[k].to_bits(), (0.01 * k as f64).to_bits());
    assert_eq!(f.simbox(k), simbox(k));
    assert_eq!(f.position[k], vectors(k, 1.0));
    assert_eq!(f.velocity[k], vectors(k, 2.0));
    assert_eq!(f.image.as_ref().unwrap()[k], images(k));
    if rot {
        assert_eq!(f.angular_velocity.as_ref().unwrap()[k], vectors(k, 3.0));
    }
}

#[test]
fn append_and_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.h5");
    let mut w = FramesWriter::create(&path, &particles(), Dim::Three, true, oobleck_formats::UnitSystem::Rate, &prov()).unwrap();
    assert_eq!(w.frames(), 0);
    assert!(w.steps().unwrap().is_empty());
    assert_eq!(w.truncate_after_step(5).unwrap(), 0);
    let empty = read_frames(&path).unwrap();
    assert!(empty.is_empty() && empty.position.is_empty() && empty.radius == particles().radius);
    for k in 0..5 {
        append(&mut w, k, true);
    }
    // readable while the writer is open (flushed after each frame), not yet complete
    let f = read_frames(&path).unwrap();
    assert_eq!(f.len(), 5);
    assert!(!f.complete);
    w.finish().unwrap();
    let f = read_frames(&path).unwrap();
    assert!(f.complete);
    assert_eq!(f.radius, particles().radius);
    assert_eq!(f.species, particles().species);
    assert_eq!(f.provenance.tool, "oobleck-shear");
    for k in 0..5 {
        check_frame(&f, k, true);
    }
}

#[test]
fn without_rotation_there_is_no_angular_velocity() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.h5");
    let mut w = FramesWriter::create(&path, &particles(), Dim::Three, false, oobleck_formats::UnitSystem::Rate, &prov()).unwrap();
    append(&mut w, 0, false);
    // giving angular velocities to a file without rotations is an error, and appends nothing
    let b = simbox(1);
    let v = vectors(1, 1.0);
    let im = images(1);
    let frame =
        FrameRef { step: 1, time: 0.1, strain: 0.0, simbox: &b, positions: &v, velocities: &v, angular_velocities: Some(&v), images: &im };
    let err = w.append(&frame).unwrap_err();
    assert_eq!(err.object(), Some("/particles/all/angular_velocity"));
    // wrong particle count
    let short = &v[..N - 1];
    let err = w.append(&FrameRef { positions: short, angular_velocities: None, ..frame }).unwrap_err();
    assert!(matches!(err, IoError::Shape { .. }), "{err:?}");
    assert_eq!(w.frames(), 1);
    w.finish().unwrap();
    let f = read_frames(&path).unwrap();
    assert_eq!(f.len(), 1);
    assert!(f.angular_velocity.is_none());
    let h = hdf5::File::with_options().with_fapl(|p| p.file_locking(false)).open(&path).unwrap();
    assert!(!h.link_exists("/particles/all/angular_velocity"));
    assert_eq!(h.dataset("/particles/all/position/value").unwrap().shape(), vec![1, N, 3]);
}

#[test]
fn resume_truncates_and_continues() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.h5");
    let mut w = FramesWriter::create(&path, &particles(), Dim::Three, true, oobleck_formats::UnitSystem::Rate, &prov()).unwrap();
    for k in 0..6 {
        append(&mut w, k, true);
    }
    w.finish().unwrap();
    // resume from a checkpoint at step 250: frames 0, 1, 2 (steps 0, 100, 200) are kept
    let mut w = FramesWriter::open_append(&path).unwrap();
    assert_eq!(w.frames(), 6);
    assert!(!read_frames(&path).unwrap().complete, "a reopened file is not complete");
    assert_eq!(w.truncate_after_step(250).unwrap(), 3);
    assert!(w.truncate_to(4).is_err(), "cannot grow by truncation");
    for k in 3..5 {
        append(&mut w, k, true);
    }
    w.finish().unwrap();
    let f = read_frames(&path).unwrap();
    assert_eq!(f.step, vec![0, 100, 200, 300, 400]);
    assert!(f.complete);
    for k in 0..5 {
        check_frame(&f, k, true);
    }
}

#[test]
fn series_of_unequal_length_are_cut_to_the_shortest() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.h5");
    let mut w = FramesWriter::create(&path, &particles(), Dim::Three, false, oobleck_formats::UnitSystem::Rate, &prov()).unwrap();
    for k in 0..3 {
        append(&mut w, k, false);
    }
    drop(w);
    // as if killed between the position and the velocity of frame 3
    {
        let h = hdf5::File::with_options().with_fapl(|p| p.file_locking(false)).open_rw(&path).unwrap();
        for name in ["step", "time"] {
            h.dataset(&format!("/particles/all/position/{name}")).unwrap().resize(4).unwrap();
        }
        h.dataset("/particles/all/position/value").unwrap().resize((4, N, 3)).unwrap();
    }
    assert_eq!(read_frames(&path).unwrap().len(), 3);
    let w = FramesWriter::open_append(&path).unwrap();
    assert_eq!(w.frames(), 3);
    drop(w);
    let h = hdf5::File::with_options().with_fapl(|p| p.file_locking(false)).open(&path).unwrap();
    assert_eq!(h.dataset("/particles/all/position/value").unwrap().shape()[0], 3);
}

#[test]
fn two_d_frames_keep_the_dimension() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.h5");
    let mut w = FramesWriter::create(&path, &particles(), Dim::Two, false, oobleck_formats::UnitSystem::Rate, &prov()).unwrap();
    let b = SimBox::new_2d(12.0, 10.0, 2.0);
    let p: Vec<Vec3> = vectors(0, 1.0).iter().map(|r| Vec3::new(r.x, r.y, 0.0)).collect();
    let im = images(0);
    let frame =
        FrameRef { step: 0, time: 0.0, strain: 0.0, simbox: &b, positions: &p, velocities: &p, angular_velocities: None, images: &im };
    w.append(&frame).unwrap();
    let b3 = SimBox::new_3d(12.0, 10.0, 2.0);
    assert!(w.append(&FrameRef { simbox: &b3, ..frame }).is_err(), "a 3D box in a 2D file");
    w.finish().unwrap();
    let f = read_frames(&path).unwrap();
    assert_eq!(f.dim, Dim::Two);
    assert_eq!(f.simbox(0), b);
}

#[test]
fn wrong_files_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let text = dir.path().join("frames.h5");
    std::fs::write(&text, "no").unwrap();
    assert!(read_frames(&text).is_err());
    assert!(FramesWriter::open_append(&text).is_err());
    // a packing is not a frames file
    let pack = dir.path().join("pack.h5");
    oobleck_formats::write_packing(&pack, &SimBox::new_3d(5.0, 5.0, 5.0), &particles(), &[], &prov()).unwrap();
    let err = read_frames(&pack).unwrap_err();
    assert_eq!(err.object(), Some("/parameters@oobleck_format"));
    // a value dataset of the wrong shape
    let path = dir.path().join("f.h5");
    let w = FramesWriter::create(&path, &particles(), Dim::Three, false, oobleck_formats::UnitSystem::Rate, &prov()).unwrap();
    drop(w);
    {
        let h = hdf5::File::with_options().with_fapl(|p| p.file_locking(false)).open_rw(&path).unwrap();
        let g = h.group("/particles/all/velocity").unwrap();
        g.unlink("value").unwrap();
        g.new_dataset::<f64>().shape((0, N, 2)).create("value").unwrap();
    }
    let err = read_frames(&path).unwrap_err();
    assert!(matches!(err, IoError::Shape { .. }), "{err:?}");
    assert_eq!(err.object(), Some("/particles/all/velocity/value"));
    assert!(FramesWriter::create(
        &dir.path().join("e.h5"),
        &Particles { position: vec![], radius: vec![], species: vec![] },
        Dim::Three,
        false,
        oobleck_formats::UnitSystem::Rate,
        &prov()
    )
    .is_err());
}

/// Child half of `killed_writer_leaves_readable_frames`: does nothing unless run by it.
#[test]
#[ignore = "run by killed_writer_leaves_readable_frames in a child process"]
fn child_frames_writer_then_abort() {
    let Ok(path) = std::env::var("OOBLECK_IO_TEST_FRAMES") else {
        return;
    };
    let mut w = FramesWriter::create(Path::new(&path), &particles(), Dim::Three, true, oobleck_formats::UnitSystem::Rate, &prov()).unwrap();
    for k in 0..4 {
        append(&mut w, k, true);
    }
    // killed: no destructor, no HDF5 close, no atexit handlers
    std::process::abort();
}

#[test]
fn killed_writer_leaves_readable_frames() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("frames.h5");
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "child_frames_writer_then_abort", "--include-ignored", "--test-threads=1"])
        .env("OOBLECK_IO_TEST_FRAMES", &path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(!status.success(), "the child should have aborted");
    let f = read_frames(&path).unwrap();
    assert_eq!(f.len(), 4);
    assert!(!f.complete);
    for k in 0..4 {
        check_frame(&f, k, true);
    }
    // and the run can go on
    let mut w = FramesWriter::open_append(&path).unwrap();
    append(&mut w, 4, true);
    w.finish().unwrap();
    assert_eq!(read_frames(&path).unwrap().len(), 5);
}
