//! Numerical failure end to end: a fault injected into the force balance of a chosen step
//! (`OOBLECK_INJECT_FAULT`, see `oobleck_run::fault`) makes oobleck-shear stop with a
//! diagnostic naming the step, the strain and the cause, exit non-zero, and leave the last
//! good state and the outputs written so far readable, with nothing that looks complete.

use oobleck_e2e::{make_packing, shear_command};
use oobleck_formats::{read_packing, read_series};
use std::path::Path;

/// Series and frame intervals of the runs (strain).
const SERIES: f64 = 0.005;
const FRAMES: f64 = 0.01;
/// Step in which the fault fires: well inside the run (about 22 steps per 0.01 of strain
/// at the tolerances of [`sets`], so near strain 0.045), after several series rows and frames.
const FAULT_STEP: u64 = 100;

/// The runs' settings: the strain, the output intervals, and the step and CG tolerances
/// the fault step and the comparison below are chosen for (the frictional calibrated pair,
/// `oobleck::calibration::FRICTIONAL`, in this frictionless scene).
fn sets(strain: &str) -> Vec<String> {
    vec![
        format!("time.strain={strain}"),
        format!("output.series_interval={SERIES}"),
        format!("output.frame_interval={FRAMES}"),
        "time.tolerance=1e-4".into(),
        "solver.reuse_tol=3e-4".into(),
    ]
}

/// Run with `fault` (`<kind>@<step>`) and check everything a failed run must leave;
/// returns the strain of the last good state.
fn failed_run(pack: &Path, run: &Path, fault: &str, cause: &str) -> f64 {
    let s = sets("0.2");
    let s: Vec<&str> = s.iter().map(String::as_str).collect();
    let out = shear_command(pack, run, &s).env(oobleck_run::fault::ENV_VAR, fault).output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "a numerical failure exits with status 1: {msg}");
    // the diagnostic: step, strain, cause, where the last good state is
    assert!(msg.contains(&format!("step {FAULT_STEP}, strain ")), "names the step: {msg}");
    assert!(msg.contains(cause), "names the cause ({cause}): {msg}");
    let last_good = run.join("last_good.h5");
    assert!(msg.contains(&last_good.display().to_string()), "names the last good state: {msg}");
    let good = read_packing(&last_good).unwrap();
    let strain = good.strain;
    let named = msg.split(&format!("step {FAULT_STEP}, strain ")).nth(1).unwrap().split(':').next().unwrap().trim().parse::<f64>().unwrap();
    assert!((named - strain).abs() < 1e-6, "the diagnostic's strain {named} is the last good state's {strain}");
    assert!(strain > 3.0 * FRAMES && strain < 0.2, "failed inside the run, after a few frames: strain {strain}");
    assert!(good.particles.position.iter().all(|x| x.iter().all(|c| c.is_finite())), "the last good state is finite");
    // in the run's numbering, which it records like the frames do (docs/formats.md, "Numbering")
    let frames = oobleck_formats::read_frames(&run.join("frames.h5")).unwrap();
    assert!(good.source_index.is_some());
    assert_eq!(good.source_index, frames.source_index, "last_good.h5 carries the run's source_index");
    // nothing half-written looks complete
    assert!(!run.join("final.h5").exists(), "a failed run must not write final.h5");
    assert!(!run.join("series.parquet").exists(), "the series stays in part files");
    // the series so far: one row per interval up to the failure, on the strain grid
    let series = read_series(&run.join("series.parquet")).unwrap();
    let rows = series.column(|r| r.strain);
    let expected = (strain / SERIES + 1e-9).floor() as usize;
    assert_eq!(rows.len(), expected, "every series row before strain {strain}: {rows:?}");
    for (k, s) in rows.iter().enumerate() {
        assert!((s - SERIES * (k + 1) as f64).abs() < 1e-12, "row {k} at strain {s}");
    }
    assert!(series.rows.iter().all(|r| r.eta.total.is_finite() && r.eta.total > 1.0));
    // the frames so far: the ones at strains 0, FRAMES, ... up to the failure
    let frames = oobleck_formats::read_frames(&run.join("frames.h5")).unwrap();
    assert_eq!(frames.len(), (strain / FRAMES).ceil() as usize, "frames before strain {strain}");
    strain
}

/// The last good state is the state the run had reached: a fault-free run of the same
/// scene to the last good strain ends in the same configuration, to the CG tolerance: its
/// last step is shortened to land on that strain, so where the failed run's error control
/// rejected a first attempt and retried shorter, the fault-free run takes the retried
/// length at once and CG solves from another warm start (relative residual
/// `solver.reuse_tol` = 3e-4: about 1e-6 a here, against 3e-3 a for one step too many or too few).
fn same_as_fault_free(pack: &Path, run: &Path, strain: f64) {
    let clean = run.with_extension("clean");
    let s = sets(&format!("{strain:?}"));
    let s: Vec<&str> = s.iter().map(String::as_str).collect();
    let out = shear_command(pack, &clean, &s).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let fin = read_packing(&clean.join("final.h5")).unwrap();
    let good = read_packing(&run.join("last_good.h5")).unwrap();
    assert_eq!(fin.strain, good.strain);
    let worst =
        fin.particles.position.iter().zip(&good.particles.position).map(|(a, b)| fin.simbox.separation(a, b).norm()).fold(0.0, f64::max);
    assert!(worst < 1e-5, "last good state vs fault-free state at the same strain: largest distance {worst:e} a");
}

/// A failed Cholesky factorisation (a negative diagonal entry made at step 100): the
/// "not positive definite" diagnostic; the last good state is the fault-free state.
#[test]
fn injected_factorisation_failure_stops_with_the_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, 0.45, 3);
    let run = dir.path().join("run");
    let strain = failed_run(&pack, &run, &format!("factorisation@{FAULT_STEP}"), "not positive definite");
    same_as_fault_free(&pack, &run, strain);
}

/// A NaN in the force balance of step 100: the "non-finite velocity" diagnostic, and the
/// NaN does not reach the state on disk.
#[test]
fn injected_nan_stops_with_a_finite_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, 0.45, 3);
    let run = dir.path().join("run");
    failed_run(&pack, &run, &format!("nan@{FAULT_STEP}"), "non-finite velocity");
}

/// A malformed fault is bad input: a clear error naming the variable and the allowed form.
#[test]
fn malformed_fault_is_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, 0.45, 3);
    let out = shear_command(&pack, &dir.path().join("run"), &["time.strain=0.01"])
        .env(oobleck_run::fault::ENV_VAR, "cholesky@ten")
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "bad input");
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains(oobleck_run::fault::ENV_VAR) && msg.contains("factorisation") && msg.contains("nan"), "{msg}");
}

/// The stiffness adaptation at its ceiling (`oobleck_scene::STIFFNESS_MAX`, 1e9): with an
/// overlap target (1e-9 a) that no allowed spring can hold in a dense packing (phi = 0.60,
/// where contacts carry forces of order one, so overlaps of order 1e-9 a even at kn = 1e9),
/// kn climbs by at most the rule's factor 2 per series row to the ceiling, and the next row
/// still above the target stops the run with the diagnostic, exit status 1 and the last
/// good state at the named strain, not a run that goes on with ever smaller steps.
#[test]
fn adaptation_at_the_stiffness_ceiling_stops_with_the_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 100, 0.60, 3);
    let run = dir.path().join("run");
    let target = 1e-9;
    let sets = [
        "contact.kn=2e8".to_string(),
        "contact.adapt_strain=1".to_string(),
        format!("contact.overlap_target={target}"),
        "time.strain=0.05".to_string(),
        format!("output.series_interval={SERIES}"),
        "output.frame_interval=0".to_string(),
    ];
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    let out = shear_command(&pack, &run, &sets).output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "numerical trouble exits with status 1: {msg}");
    assert!(msg.contains("contact.kn is at its ceiling (1.000e9)") && msg.contains("contact.overlap_target = 1e-9"), "{msg}");
    let last_good = run.join("last_good.h5");
    assert!(msg.contains(&last_good.display().to_string()), "names the last good state: {msg}");
    assert!(!run.join("final.h5").exists(), "a stopped run must not write final.h5");
    let good = read_packing(&last_good).unwrap();
    let named = msg.split("strain ").nth(1).unwrap().split(':').next().unwrap().trim().parse::<f64>().unwrap();
    assert!((named - good.strain).abs() < 1e-6, "the diagnostic's strain {named} is the last good state's {}", good.strain);
    // the rows: kn from 2e8 up by at most 2 per row to the ceiling, the last still above the target
    let series = read_series(&run.join("series.parquet")).unwrap();
    let kn = series.column(|r| r.kn);
    let overlap = series.column(|r| r.max_overlap);
    assert!(kn.len() >= 3, "at least the rows that climb to the ceiling: {kn:?}");
    assert_eq!(kn[0], 2e8, "the first row runs at the scene's kn");
    for w in kn.windows(2) {
        assert!(w[1] >= w[0] && w[1] <= 2.0 * w[0], "kn rises by at most the rule's factor 2 per row: {kn:?}");
    }
    assert_eq!(*kn.last().unwrap(), oobleck_scene::STIFFNESS_MAX, "the last row ran at the ceiling: {kn:?}");
    assert!(*overlap.last().unwrap() > target, "the last row's overlap is above the target: {overlap:?}");
    assert!((series.column(|r| r.strain).last().unwrap() - good.strain).abs() < 1e-9, "the last good state is the last row's");
}
