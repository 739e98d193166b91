//! The files of a run opened by the readers the field uses: h5py, pyh5md and MDAnalysis's
//! H5MD reader (`tests/python/h5md_readers.py`), in each unit system: H5MD 1.1 conventions
//! (fixed-length strings, linked `step`/`time`, the Lees-Edwards box as triclinic edge
//! vectors, `id`), and every unit the run's unit system's own; `gsd` and OVITO on the GSD
//! export (`tests/python/gsd_ovito.py`); runs in deforming cells (`tests/python/cell_readers.py`).
//!
//! The Python modules are installed by `make deps` (`tests/python/requirements.txt`); a
//! machine without them fails here with that advice rather than skipping.

use std::path::Path;
use std::process::Command;

use oobleck_e2e::{binary, make_packing, shear_command, unit_system_sets, workspace_root};
use oobleck_formats::UnitSystem;

/// Fail with the install advice when a reader is missing.
fn require_python_readers() {
    let ok = Command::new("python3")
        .args(["-c", "import h5py, pyh5md, MDAnalysis, numpy, pyarrow, gsd, ovito"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    assert!(ok, "python3 with h5py, pyh5md, MDAnalysis, pyarrow, gsd and ovito is needed: `make deps` installs them (tests/python/requirements.txt)");
}

/// Run `tests/python/<script>` with `args`, asserting success; its stdout.
pub fn python(script: &str, args: &[&str]) -> String {
    let path = workspace_root().join("tests/python").join(script);
    let out = Command::new("python3").env("HDF5_USE_FILE_LOCKING", "FALSE").arg(&path).args(args).output().unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert!(out.status.success(), "{script} failed:\n{text}");
    text
}

/// A short run in unit system `u` (with the interactions that system needs), then the
/// readers' checks on its frames, final state and packing.
fn check_run_in(u: UnitSystem) {
    require_python_readers();
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("pack.h5");
    make_packing(&pack, 64, 0.45, 5);
    let run = dir.path().join("run");
    let system = unit_system_sets(u);
    let mut sets = vec!["time.strain=0.1", "output.frame_interval=0.05"];
    sets.extend(system.iter().map(String::as_str));
    let out = shear_command(&pack, &run, &sets).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let text = python("h5md_readers.py", &[&s(&run), &s(&pack), u.key(), u.time_unit(), &u.velocity_unit()]);
    assert!(text.contains(&format!("ok 64 particles, 3 frames, units {}", u.key())), "{text}");
}

#[test]
fn rate_units_read_by_h5py_pyh5md_and_mdanalysis() {
    check_run_in(UnitSystem::Rate);
}

#[test]
fn repulsion_units_read_by_h5py_pyh5md_and_mdanalysis() {
    check_run_in(UnitSystem::Repulsion);
}

#[test]
fn critical_load_units_with_rotations_read_by_h5py_pyh5md_and_mdanalysis() {
    check_run_in(UnitSystem::CriticalLoad);
}

#[test]
fn brownian_units_read_by_h5py_pyh5md_and_mdanalysis() {
    check_run_in(UnitSystem::Brownian);
}

/// Run `oobleck-shear` on `pack` into `run` with `sets`, export its frames with
/// `oobleck-export` (every frame); the GSD file, beside the run.
fn run_and_export(pack: &Path, run: &Path, sets: &[&str]) -> std::path::PathBuf {
    let out = shear_command(pack, run, sets).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let gsd = run.with_file_name("frames.gsd");
    let out = Command::new(binary("oobleck-export")).arg(run).args(["--skip-strain", "0"]).arg("-o").arg(&gsd).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    gsd
}

/// A frictional run with contacts (critical-load units), exported to GSD and opened with
/// `gsd` and OVITO: particle count, radii, the cell and its tilt (the Lees-Edwards lattice,
/// tilted by at most half a box), positions inside the cell as lattice images of the
/// run's, bonds per frame with their normal forces as in `interactions.parquet`, a frame
/// without contacts, and the unit system in the side file.
#[test]
fn gsd_export_read_by_gsd_and_ovito() {
    require_python_readers();
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("pack.h5");
    make_packing(&pack, 64, 0.5, 3);
    let run = dir.path().join("run");
    let system = unit_system_sets(UnitSystem::CriticalLoad);
    let mut sets = vec!["time.strain=0.1", "output.frame_interval=0.05", "output.interactions=true"];
    sets.extend(system.iter().map(String::as_str));
    let gsd = run_and_export(&pack, &run, &sets);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let text = python("gsd_ovito.py", &[&s(&run), &s(&gsd), "critical-load"]);
    assert!(text.contains("ok 64 particles, 3 frames,"), "{text}");
}

/// A planar-extension run through a remap of its Kraynik-Reinelt cell, read by h5py and
/// MDAnalysis (the cell of every frame is the stretched, rotated square; positions inside
/// it; the unwrapped trajectory continuous and affine between frames up to the particles'
/// own motion; MDAnalysis's lengths and angle those of the edges), and its GSD export by
/// `gsd` and OVITO (the rotated cell is the HOOMD box, positions plus images the rotated
/// unwrapped positions, OVITO's cell holds every particle and reads the images).
#[test]
fn extension_frames_and_gsd_read_by_h5py_mdanalysis_gsd_and_ovito() {
    let sets = ["flow.type=planar-extension", "time.strain=2.4", "output.frame_interval=0.3"];
    let text = deforming_cell_read(&sets, "extension");
    assert!(text.contains("ok 64 particles, 9 frames"), "{text}");
}

/// A run of 64 spheres at phi = 0.4 in a deforming cell under `sets` (with its interactions,
/// for the export's bonds), exported to GSD and checked by `cell_readers.py FLOW`: its output.
fn deforming_cell_read(sets: &[&str], flow: &str) -> String {
    require_python_readers();
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("pack.h5");
    make_packing(&pack, 64, 0.4, 3);
    let run = dir.path().join("run");
    let mut sets = sets.to_vec();
    sets.push("output.interactions=true");
    let gsd = run_and_export(&pack, &run, &sets);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    python("cell_readers.py", &[&s(&run), &s(&gsd), flow])
}

/// A mixed flow (Fuller's lambda = 1/3, in the cube that is its generalised Kraynik-Reinelt
/// cell) through a remap (strain period arccosh(2) (1 + lambda)/sqrt(lambda) = 3.04), read
/// by the same readers with the same checks: every frame's cell is exp(G s) times the cube,
/// with s the strain since the remap (docs/model.md, "Flows").
#[test]
fn mixed_flow_frames_and_gsd_read_by_h5py_mdanalysis_gsd_and_ovito() {
    let lambda = format!("{}", 1.0 / 3.0);
    let lambda_set = format!("flow.lambda={lambda}");
    let sets = ["flow.type=mixed", &lambda_set, "time.strain=3.6", "output.frame_interval=0.3"];
    let text = deforming_cell_read(&sets, &format!("mixed:{lambda}"));
    assert!(text.contains("ok 64 particles, 13 frames"), "{text}");
}
