//! End to end: oobleck-pack makes a packing, oobleck-shear shears it, and the files
//! they write agree with each other (provenance hashes, strains, frame counts).

use oobleck_e2e::{binary, make_packing, shear_command};
use oobleck_formats::schema::{RunRow, SeriesColumn, SeriesRow};
use oobleck_formats::{read_interactions, read_packing, read_series, sha256_file};
use std::process::Command;

#[test]
fn pack_then_shear_produces_consistent_files() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    let out = Command::new(binary("oobleck-pack")).args(["--n", "60", "--phi", "0.45", "--seed", "3", "-o"]).arg(&pack).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("phi = 0.45"), "{summary}");
    let p = read_packing(&pack).unwrap();
    assert!((p.particles.packing_fraction(&p.simbox) - 0.45).abs() < 1e-12);
    assert_eq!(p.provenance.seed, Some(3));

    let run = dir.path().join("run");
    let out =
        shear_command(&pack, &run, &["time.strain=0.05", "output.series_interval=0.01", "output.frame_interval=0.025"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let series = read_series(&run.join("series.parquet")).unwrap();
    let strain = series.column(|r| r.strain);
    assert_eq!(strain.len(), 5);
    for (k, s) in strain.iter().enumerate() {
        assert!((s - 0.01 * (k + 1) as f64).abs() < 1e-12, "rows land exactly on the output strains: {strain:?}");
    }
    for eta in series.column(|r| r.eta.total) {
        assert!(eta.is_finite() && eta > 1.0, "eta_r = {eta}");
    }
    // no zero-length steps at output or frame boundaries
    for dt in series.column(|r| r.dt_min) {
        assert!(dt > 0.0, "dt_min = {dt}");
    }
    let prov = series.provenance().unwrap();
    let hash = sha256_file(&pack).unwrap();
    assert!(prov.inputs.iter().any(|(_, h)| *h == hash), "series.parquet records the packing's hash");
    let fin = read_packing(&run.join("final.h5")).unwrap();
    assert!((fin.strain - 0.05).abs() < 1e-12);
    let frames = oobleck_formats::read_frames(&run.join("frames.h5")).unwrap();
    assert_eq!(frames.len(), 3, "frames at strain 0, 0.025 and 0.05 (the final strain, a multiple of the interval)");
    assert!((frames.strain[2] - 0.05).abs() < 1e-12, "{:?}", frames.strain);
    assert_eq!(frames.position[2], fin.particles.position, "the last frame is the final state");
    // the run's numbering (docs/formats.md, "Numbering"): frame 0 is the packing, particle k
    // the packing's particle source_index[k], and the numbering is a permutation
    let source = frames.source_index.as_ref().expect("oobleck-shear records source_index");
    let mut sorted = source.clone();
    sorted.sort();
    assert!(sorted.iter().enumerate().all(|(k, &i)| i as usize == k), "a permutation");
    for (k, &i) in source.iter().enumerate() {
        assert_eq!(frames.position[0][k], p.particles.position[i as usize], "frame 0, particle {k}");
        assert_eq!(frames.radius[k], p.particles.radius[i as usize]);
    }
    assert!(source.iter().enumerate().any(|(k, &i)| i as usize != k), "renumbered");
    // final.h5 is in the run's numbering too and says so
    assert_eq!(fin.source_index.as_ref(), Some(source), "final.h5 carries the frames' source_index");
    for (k, &i) in source.iter().enumerate() {
        assert_eq!(fin.particles.radius[k], p.particles.radius[i as usize], "final.h5, particle {k}");
    }
}

/// The tolerances a scene leaves unset are the system's calibrated ones
/// (`oobleck::calibration`): the provenance records the numbers, and the run is the same to
/// the bit as one that sets them; with friction the frictional pair applies.
#[test]
fn unset_tolerances_are_the_calibrated_ones_and_recorded() {
    use oobleck::calibration::{FRICTIONAL, FRICTIONLESS};
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, 0.45, 3);
    let run = |name: &str, sets: &[&str]| {
        let out_dir = dir.path().join(name);
        let mut all = vec!["time.strain=0.02", "output.series_interval=0.02", "output.frame_interval=0"];
        all.extend_from_slice(sets);
        let out = shear_command(&pack, &out_dir, &all).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let fin = read_packing(&out_dir.join("final.h5")).unwrap();
        let scene = oobleck_scene::Scene::from_toml(&fin.provenance.parameters, &[], name).unwrap();
        ((scene.time.tolerance, scene.solver.reuse_tol), fin.particles.position)
    };
    let (recorded, default) = run("default", &[]);
    assert_eq!(recorded, (Some(FRICTIONLESS.step), Some(FRICTIONLESS.cg)));
    let (step, cg) = (format!("time.tolerance={}", FRICTIONLESS.step), format!("solver.reuse_tol={}", FRICTIONLESS.cg));
    let (_, explicit) = run("explicit", &[&step, &cg]);
    assert_eq!(default, explicit, "the unset tolerances are the frictionless pair, to the bit");
    let (step, cg) = (format!("time.tolerance={}", FRICTIONAL.step), format!("solver.reuse_tol={}", FRICTIONAL.cg));
    let (_, tighter) = run("frictional-pair", &[&step, &cg]);
    assert_ne!(default, tighter, "the frictional pair takes other steps");
    let (recorded, _) = run("frictional", &["friction.mu=1"]);
    assert_eq!(recorded, (Some(FRICTIONAL.step), Some(FRICTIONAL.cg)));
}

#[test]
fn bad_input_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    let out = Command::new(binary("oobleck-pack")).args(["--n", "50", "--phi", "0.9", "-o"]).arg(&pack).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("phi"));
    assert!(!pack.exists(), "no file under the output name");

    let ok = Command::new(binary("oobleck-pack")).args(["--n", "60", "--phi", "0.4", "-o"]).arg(&pack).output().unwrap();
    assert!(ok.status.success());
    let out = Command::new(binary("oobleck-shear"))
        .arg("--packing")
        .arg(&pack)
        .arg("--out")
        .arg(dir.path().join("r"))
        .args(["--set", "hydro.delta=-1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("hydro.delta") && msg.contains("(0, 0.1]"), "{msg}");
}

/// Numerical trouble (here: the adaptive step would have to drop below time.dt_min) ends
/// the run with a diagnostic, a non-zero exit, and the last good state on disk.
#[test]
fn numerical_trouble_leaves_the_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, 0.45, 1);
    let run = dir.path().join("run");
    let out = shear_command(&pack, &run, &["time.disp_max=1e-9", "time.dt_min=1e-3"]).output().unwrap();
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("dt_min") && msg.contains("last_good.h5"), "{msg}");
    let last = read_packing(&run.join("last_good.h5")).unwrap();
    let first = read_packing(&pack).unwrap();
    // the run renumbers the particles (docs/formats.md, "Numbering"): compare the spheres
    // as sets, each sorted by position
    let spheres = |p: &oobleck_geometry::particles::Particles| {
        let mut v: Vec<[f64; 4]> = p.position.iter().zip(&p.radius).map(|(r, a)| [r.x, r.y, r.z, *a]).collect();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v
    };
    assert_eq!(spheres(&last.particles), spheres(&first.particles), "the failed step changed nothing");
    assert!(!run.join("final.h5").exists(), "nothing looks complete");
}

/// A run killed with SIGKILL at arbitrary moments and resumed with `--resume` produces the
/// same series (bit for bit, apart from the wall and CPU clocks), frames and final state as
/// the run that was never interrupted.
#[test]
fn killed_and_resumed_run_equals_uninterrupted_run() {
    kill_and_resume(0.45, &[]);
}

/// The same with friction (contact histories in the checkpoint), stiffness adaptation
/// (the adapted kn, kt in the checkpoint) and stress control with the critical-load units.
#[test]
fn killed_and_resumed_frictional_stress_controlled_run_equals_uninterrupted_run() {
    kill_and_resume(
        0.56,
        &[
            "friction.mu=1",
            "friction.critical_load=1",
            "control.units=critical-load",
            "control.mode=stress",
            "control.stress=50",
            "contact.kn=20000",
            "friction.kt=10000",
            "contact.adapt_strain=0.03",
            "contact.overlap_target=0.01",
        ],
    );
}

/// The same in the C++ LF-DEM code's model with friction (`contact.model = "lfdem"`): its
/// stress split by source solves for extra right-hand sides whose warm starts the checkpoint
/// resets like the others, so the resumed run is bit-identical too.
#[test]
fn killed_and_resumed_lfdem_run_equals_uninterrupted_run() {
    kill_and_resume(
        0.55,
        &[
            "contact.model=lfdem",
            "hydro.lubrication=tangential",
            "hydro.einstein_stresslet=false",
            "contact.kn=20000",
            "friction.mu=1",
            "friction.kt=10000",
            "friction.tau_t=0",
        ],
    );
}

/// The same with Brownian forces at Pe = 10 (rate control): the checkpoint carries the
/// position of the random stream, so the resumed run draws the same forces.
#[test]
fn killed_and_resumed_brownian_run_equals_uninterrupted_run() {
    kill_and_resume(0.45, &["brownian.pe=10", "brownian.seed=77", "time.integrator=midpoint"]);
}

/// Brownian forces under stress control in Brownian units (kT = 1, stress in kT/(6 pi a^3);
/// stiffnesses in kT/a, so ten times their rate-unit values at Pe of order 10).
#[test]
fn killed_and_resumed_brownian_stress_controlled_run_equals_uninterrupted_run() {
    kill_and_resume(
        0.45,
        &["control.units=brownian", "control.mode=stress", "control.stress=30", "contact.kn=1e5", "time.integrator=midpoint"],
    );
}

fn kill_and_resume(phi: f64, extra: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, phi, 9);
    let args = |out: &std::path::Path| {
        let mut sets =
            vec!["time.strain=0.06", "output.series_interval=0.002", "output.frame_interval=0.01", "output.checkpoint_interval=0.006"];
        sets.extend_from_slice(extra);
        shear_command(&pack, out, &sets)
    };
    let reference = dir.path().join("ref");
    let t0 = std::time::Instant::now();
    assert!(args(&reference).status().unwrap().success());
    let full = t0.elapsed().as_millis() as u64;
    let killed = dir.path().join("killed");
    // kill at a few fixed fractions of the uninterrupted run's duration, resuming in between
    let mut kills = 0;
    let mut resumes = 0;
    let mut first = true;
    for frac in [0.3, 0.5, 0.8, 0.95] {
        if killed.join("final.h5").exists() {
            break;
        }
        let mut cmd = if first {
            args(&killed)
        } else if !killed.join("checkpoint.toml").exists() {
            // killed before its first checkpoint: start afresh over its partial outputs
            let mut c = args(&killed);
            c.arg("--force");
            c
        } else {
            resumes += 1;
            let mut c = Command::new(binary("oobleck-shear"));
            c.arg("--resume").arg(&killed).arg("--quiet");
            c
        };
        first = false;
        let mut child = cmd.spawn().unwrap();
        std::thread::sleep(std::time::Duration::from_millis((full as f64 * frac * 0.5) as u64));
        if child.try_wait().unwrap().is_none() {
            child.kill().unwrap();
            kills += 1;
        }
        child.wait().unwrap();
    }
    while !killed.join("final.h5").exists() {
        let st = if killed.join("checkpoint.toml").exists() {
            resumes += 1;
            Command::new(binary("oobleck-shear")).arg("--resume").arg(&killed).arg("--quiet").status().unwrap()
        } else {
            args(&killed).arg("--force").status().unwrap()
        };
        assert!(st.success());
    }
    eprintln!("{kills} kills, {resumes} resumes");
    assert!(kills > 0 && resumes > 0, "the test must interrupt and resume the run: {kills} kills, {resumes} resumes");
    let a = read_series(&reference.join("series.parquet")).unwrap();
    let b = read_series(&killed.join("series.parquet")).unwrap();
    assert_eq!(a.len(), b.len(), "same rows, none duplicated or missing");
    // every column but the clocks, bit for bit
    for col in SeriesRow::columns().into_iter().filter(|c| !matches!(c, SeriesColumn::WallS | SeriesColumn::CpuS)) {
        for (k, (p, q)) in a.rows.iter().zip(&b.rows).enumerate() {
            let (p, q) = (p.number(col), q.number(col));
            assert_eq!(p.to_bits(), q.to_bits(), "{} row {k}: {p} vs {q}", col.name());
        }
    }
    let brownian = extra.iter().any(|s| s.starts_with("brownian.") || s.contains("units=brownian"));
    if brownian {
        // the Brownian case must exercise what it claims: a Brownian stress part, the seed recorded
        assert!(a.rows.iter().any(|r| r.eta.parts[5] != 0.0), "no Brownian stress"); // eta_brownian
        assert!(a.provenance().unwrap().seed.is_some(), "the seed of the Brownian forces is in the provenance");
        if extra.iter().any(|s| s.contains("mode=stress")) {
            let rate = a.column(|r| r.shear_rate);
            assert!(rate.iter().any(|&r| r != rate[0]), "the shear rate should follow the stress");
        }
    } else if extra.iter().any(|s| s.contains("model=lfdem")) {
        // the lfdem case must exercise what it claims: frictional contacts, the dashpot part of the split
        assert!(a.rows.iter().any(|r| r.z_frictional > 0.0), "no frictional contacts");
        assert!(a.rows.iter().any(|r| r.eta.parts[3] != 0.0), "no dashpot part");
    // eta_dashpot
    } else if !extra.is_empty() {
        // the frictional case must exercise what it claims: frictional contacts, adapted kn, a varying rate
        assert!(a.rows.iter().any(|r| r.z_frictional > 0.0), "no frictional contacts");
        let kn = a.column(|r| r.kn);
        assert!(kn.iter().any(|&k| k != kn[0]), "kn was not adapted");
        let rate = a.column(|r| r.shear_rate);
        assert!(rate.iter().any(|&r| r != rate[0]), "the shear rate should follow the stress");
    }
    let (fa, fb) = (read_packing(&reference.join("final.h5")).unwrap(), read_packing(&killed.join("final.h5")).unwrap());
    assert_eq!(fa.particles.position, fb.particles.position);
    // the numbering survives the checkpoints: the resumed run's final.h5 maps to the packing
    assert!(fa.source_index.is_some());
    assert_eq!(fa.source_index, fb.source_index, "source_index of final.h5 after kills and resumes");
    let (ra, rb) = (
        oobleck_formats::read_frames(&reference.join("frames.h5")).unwrap(),
        oobleck_formats::read_frames(&killed.join("frames.h5")).unwrap(),
    );
    assert_eq!(ra.len(), rb.len());
    let (ia, ib) = (
        read_interactions(&reference.join("interactions.parquet")).unwrap(),
        read_interactions(&killed.join("interactions.parquet")).unwrap(),
    );
    assert_eq!(ia.len(), ib.len());
    assert_eq!(ia.rows, ib.rows, "the interactions of every frame, equal");
}
