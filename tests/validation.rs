//! oobleck-shear rejects bad inputs before it writes anything: packings with overlapping
//! spheres or spheres outside the box (unless relaxed by a flag), scenes with unknown keys
//! (naming the nearest valid key).

use oobleck_e2e::{make_packing, shear_command};
use oobleck_formats::{write_packing, Provenance};

/// A 4 x 4 x 4 lattice of unit spheres 3.5 apart (phi = 0.10) with sphere 1 moved to 1.9
/// from sphere 0 (overlap 0.1 of the radius, no other pair closer than 2.5), or with
/// sphere 2 moved one box edge out in x (an image of its place).
fn damaged(dir: &std::path::Path, what: &str) -> std::path::PathBuf {
    let mut position = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                position.push(oobleck_geometry::Vec3::new(0.5 + 3.5 * i as f64, 0.5 + 3.5 * j as f64, 0.5 + 3.5 * k as f64));
            }
        }
    }
    let n = position.len();
    let mut particles = oobleck_geometry::particles::Particles { position, radius: vec![1.0; n], species: vec![0; n] };
    let simbox = oobleck_geometry::SimBox::new_3d(14.0, 14.0, 14.0);
    match what {
        "overlap" => particles.position[1] = particles.position[0] + oobleck_geometry::Vec3::new(1.9, 1.9, 0.0) / 2f64.sqrt(),
        _ => particles.position[2].x += simbox.lx,
    }
    let path = dir.join(format!("{what}.h5"));
    write_packing(&path, &simbox, &particles, &[], &Provenance::new("test", "0", String::new())).unwrap();
    path
}

#[test]
fn overlapping_packing_is_rejected_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let pack = damaged(dir.path(), "overlap");
    let run = dir.path().join("run");
    let out = shear_command(&pack, &run, &["time.strain=0.004", "output.series_interval=0.002"]).output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "bad input exits with status 2: {msg}");
    assert!(
        msg.contains("overlap.h5: 1 pair(s)") && msg.contains("spheres 0 and 1 overlap by 0.1000") && msg.contains("--allow-overlap"),
        "{msg}"
    );
    assert!(!run.exists(), "nothing written for a rejected packing");
    let out = shear_command(&pack, &run, &["time.strain=0.004", "output.series_interval=0.002"]).arg("--allow-overlap").output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{msg}");
    assert!(msg.contains("warning") && msg.contains("spheres 0 and 1"), "{msg}");
    assert!(run.join("final.h5").exists());
}

#[test]
fn sphere_outside_the_box_is_rejected_unless_wrapped() {
    let dir = tempfile::tempdir().unwrap();
    let pack = damaged(dir.path(), "outside");
    let run = dir.path().join("run");
    let out = shear_command(&pack, &run, &["time.strain=0.004", "output.series_interval=0.002"]).output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{msg}");
    assert!(msg.contains("outside.h5") && msg.contains("sphere 2 at") && msg.contains("outside in x"), "{msg}");
    let out = shear_command(&pack, &run, &["time.strain=0.004", "output.series_interval=0.002"]).arg("--wrap-positions").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn scene_typos_name_the_nearest_key() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 40, 0.3, 2);
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, "[time]\nstrain = 0.01\n\n[hydro]\n  xi_mx = 0.3\n").unwrap();
    let out = shear_command(&pack, &dir.path().join("a"), &[]).arg("--scene").arg(&scene).output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(msg.contains("s.toml: line 5, column 3: unknown key \"xi_mx\" in [hydro]; did you mean \"xi_max\"?"), "{msg}");
    let out = shear_command(&pack, &dir.path().join("b"), &["output.checkpoint_intervall=0.5"]).output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(msg.contains("did you mean \"output.checkpoint_interval\"?"), "{msg}");
}

/// `--print-scene` with `--scene` and `--set` prints the resolved scene: read back, it is
/// the scene the run would use (the file's values, then the overrides), not the default;
/// a bad override is refused there too, naming the field.
#[test]
fn print_scene_prints_the_resolved_scene() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("s.toml");
    std::fs::write(&scene, "[time]\nstrain = 0.7\n\n[contact]\nkn = 3000\n").unwrap();
    let out = std::process::Command::new(oobleck_e2e::binary("oobleck-shear"))
        .arg("--print-scene")
        .arg("--scene")
        .arg(&scene)
        .args(["--set", "hydro.xi_max=0.3"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let printed = oobleck_scene::Scene::from_toml(&text, &[], "printed").unwrap();
    assert_eq!(printed.time.strain, 0.7);
    assert_eq!(printed.contact.kn, 3000.0);
    assert_eq!(printed.hydro.xi_max, 0.3);
    let expected =
        oobleck_scene::Scene::from_toml("[time]\nstrain = 0.7\n\n[contact]\nkn = 3000\n", &["hydro.xi_max=0.3".into()], "x").unwrap();
    assert_eq!(printed, expected);
    let out = std::process::Command::new(oobleck_e2e::binary("oobleck-shear"))
        .args(["--print-scene", "--set", "hydro.delta=-1"])
        .output()
        .unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("hydro.delta"));
}

/// A new run never mixes with an old one: starting in a directory that holds another run's
/// outputs is refused (naming them, nothing touched), and `--force` replaces them, so a
/// `--resume` afterwards does not find the earlier run's checkpoint or final state.
#[test]
fn a_reused_out_directory_is_refused_unless_forced() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 40, 0.3, 2);
    let out = dir.path().join("run");
    let first = shear_command(
        &pack,
        &out,
        &["time.strain=0.02", "output.series_interval=0.01", "output.frame_interval=0", "output.checkpoint_interval=0.01"],
    )
    .output()
    .unwrap();
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    let final_hash = oobleck_formats::sha256_file(out.join("final.h5")).unwrap();
    let again =
        shear_command(&pack, &out, &["time.strain=0.01", "output.series_interval=0.01", "output.frame_interval=0"]).output().unwrap();
    let msg = String::from_utf8_lossy(&again.stderr);
    assert!(!again.status.success() && msg.contains("final.h5") && msg.contains("--force"), "{msg}");
    assert_eq!(oobleck_formats::sha256_file(out.join("final.h5")).unwrap(), final_hash, "the refused run touched nothing");
    let forced = shear_command(
        &pack,
        &out,
        &["time.strain=0.01", "output.series_interval=0.01", "output.frame_interval=0", "output.checkpoint_interval=0"],
    )
    .arg("--force")
    .output()
    .unwrap();
    assert!(forced.status.success(), "{}", String::from_utf8_lossy(&forced.stderr));
    assert!(!out.join("checkpoint.toml").exists(), "the earlier run's checkpoint is gone");
    let fin = oobleck_formats::read_packing(&out.join("final.h5")).unwrap();
    assert!((fin.strain - 0.01).abs() < 1e-12, "final.h5 is the new run's");
}

/// Two runs in one directory at once: the second is refused while the first holds the
/// directory's lock (also with --force, which must not remove the running run's files), and
/// the lock goes with the first run's process, even when it is killed.
#[test]
fn a_running_run_locks_its_directory() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 64, 0.4, 2);
    let out = dir.path().join("run");
    let mut first = shear_command(&pack, &out, &["time.strain=50", "output.series_interval=0.01", "output.frame_interval=0"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let parts = oobleck_formats::parts_dir_for(&out.join("series.parquet"));
    let t0 = std::time::Instant::now();
    while !parts.is_dir() || std::fs::read_dir(&parts).unwrap().count() == 0 {
        assert!(t0.elapsed().as_secs() < 120, "the first run never wrote a row");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    for force in [false, true] {
        let mut c = shear_command(&pack, &out, &["time.strain=0.01"]);
        if force {
            c.arg("--force");
        }
        let second = c.output().unwrap();
        let msg = String::from_utf8_lossy(&second.stderr);
        assert_eq!(second.status.code(), Some(2), "{msg}");
        assert!(msg.contains("another oobleck-shear is running"), "{msg}");
        assert!(parts.is_dir(), "the running run's series is still there");
    }
    first.kill().unwrap();
    first.wait().unwrap();
    let after = shear_command(&pack, &out, &["time.strain=0.01", "output.frame_interval=0"]).arg("--force").output().unwrap();
    assert!(after.status.success(), "the lock went with the killed process: {}", String::from_utf8_lossy(&after.stderr));
}

#[test]
fn check_validates_without_writing() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.h5");
    make_packing(&good, 60, 0.5, 4);
    let run = dir.path().join("run");
    let out = shear_command(&good, &run, &["time.strain=0.004"]).arg("--check").output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(stdout.starts_with("ok: ") && stdout.contains("good.h5") && stdout.contains("60 spheres"), "{stdout}");
    assert!(!run.exists(), "--check writes nothing");
    // without --out as well
    let out = std::process::Command::new(oobleck_e2e::binary("oobleck-shear")).arg("--packing").arg(&good).arg("--check").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let overlapping = damaged(dir.path(), "overlap");
    let out = shear_command(&overlapping, &run, &[]).arg("--check").output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{msg}");
    assert!(msg.starts_with("oobleck-shear: error: ") && msg.contains("overlap.h5"), "{msg}");
    let out = shear_command(&good, &run, &["hydro.xi_mx=0.3"]).arg("--check").output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{msg}");
    assert!(msg.contains("xi_max"), "{msg}");
    assert!(!run.exists());
}

/// A box too small for the scene's interaction range (N = 60 at phi = 0.5 gives an edge of
/// 9.03 a; neighbour.skin = 3 puts the range at 6.5 a, above half the edge) is the input's
/// fault: exit 2, a message that names the packing and the field to change, and no run
/// directory left behind; a directory the user made beforehand stays.
#[test]
fn box_too_small_for_the_range_is_bad_input_and_leaves_no_run_dir() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("small.h5");
    make_packing(&pack, 60, 0.5, 4);
    let run = dir.path().join("run");
    let sets = ["neighbour.skin=3", "time.strain=0.01"];
    let out = shear_command(&pack, &run, &sets).output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{msg}");
    assert!(
        msg.contains("small.h5 cannot start this run") && msg.contains("neighbour.skin") && msg.contains("below half the edge"),
        "{msg}"
    );
    assert!(!run.exists(), "no empty run directory after a refused set-up");
    std::fs::create_dir(&run).unwrap();
    let out = shear_command(&pack, &run, &sets).output().unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(run.is_dir(), "a directory that existed before the run is left in place");
}
