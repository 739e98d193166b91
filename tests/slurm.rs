//! The Slurm template `pipelines/slurm/run-array.sbatch` run as Slurm would run it, with a
//! stand-in `scontrol`: SIGTERM to the batch script (what `--signal=B:TERM@300` sends)
//! stops the run at a checkpoint and requeues the task; the requeued task resumes and
//! finishes the run, with the rows, frames and final strain of an uninterrupted run (the
//! stop adds a checkpoint, which drops the solver's warm start, so the positions agree to
//! round-off grown over the rest of the run, as in `tests/interrupt.rs`); a task whose run
//! is done does nothing.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use oobleck_e2e::{binary, make_packing, shear_command, workspace_root};
use oobleck_formats::{read_frames, read_packing, read_table};

/// The batch script for task 0 of `list`, with `scontrol` recording its arguments in `log`.
fn task(list: &Path, fake_bin: &Path) -> Command {
    let mut c = Command::new("bash");
    c.arg(workspace_root().join("pipelines/slurm/run-array.sbatch"))
        .arg(list)
        .env("SLURM_ARRAY_TASK_ID", "0")
        .env("SLURM_ARRAY_JOB_ID", "77")
        .env("OOBLECK_BIN", binary("oobleck-shear").parent().unwrap())
        .env("PATH", format!("{}:{}", fake_bin.display(), std::env::var("PATH").unwrap()));
    c
}

#[test]
fn a_task_stopped_by_the_time_limit_signal_is_requeued_and_resumes_to_the_same_end() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let pack = d.join("pack.h5");
    make_packing(&pack, 64, 0.45, 3);
    let scene = d.join("scene.toml");
    std::fs::write(&scene, "[time]\nstrain = 1.0\n[output]\nseries_interval = 0.05\nframe_interval = 0.5\ncheckpoint_interval = 0.25\n")
        .unwrap();
    let fake_bin = d.join("bin");
    std::fs::create_dir(&fake_bin).unwrap();
    let log = d.join("scontrol.log");
    std::fs::write(fake_bin.join("scontrol"), format!("#!/bin/sh\necho \"$@\" >> {}\n", log.display())).unwrap();
    Command::new("chmod").arg("+x").arg(fake_bin.join("scontrol")).status().unwrap();
    let out = d.join("run");
    let list = d.join("runs.tsv");
    std::fs::write(&list, format!("# out\tscene\tpacking\n{}\t{}\t{}\n", out.display(), scene.display(), pack.display())).unwrap();

    // first start: stopped by SIGTERM once the run has written its first series row
    let child = task(&list, &fake_bin).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    let t0 = Instant::now();
    let parts = oobleck_formats::parts_dir_for(&out.join("series.parquet"));
    while !parts.is_dir() || std::fs::read_dir(&parts).unwrap().count() == 0 {
        assert!(t0.elapsed() < Duration::from_secs(120), "the run never wrote a row");
        std::thread::sleep(Duration::from_millis(20));
    }
    Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    let first = child.wait_with_output().unwrap();
    let text = String::from_utf8_lossy(&first.stdout).to_string() + &String::from_utf8_lossy(&first.stderr);
    assert!(first.status.success(), "{text}");
    assert!(text.contains("requeued"), "{text}");
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "requeue 77_0\n");
    assert!(out.join("checkpoint.toml").is_file() && !out.join("final.h5").exists(), "{text}");

    // the requeued task resumes and finishes
    let second = task(&list, &fake_bin).output().unwrap();
    assert!(second.status.success(), "{}", String::from_utf8_lossy(&second.stderr));
    assert!(out.join("final.h5").is_file());
    assert_eq!(std::fs::read_to_string(&log).unwrap(), "requeue 77_0\n", "not requeued again");
    // a further start finds the run complete
    let third = task(&list, &fake_bin).output().unwrap();
    assert!(third.status.success() && String::from_utf8_lossy(&third.stdout).contains("is complete"));

    // the same end as an uninterrupted run
    let plain = d.join("plain");
    let o = shear_command(&pack, &plain, &[]).arg("--scene").arg(&scene).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (read_packing(&out.join("final.h5")).unwrap(), read_packing(&plain.join("final.h5")).unwrap());
    assert_eq!(a.strain, b.strain);
    for (p, q) in a.particles.position.iter().zip(&b.particles.position) {
        assert!(a.simbox.separation(p, q).norm() < 1e-3, "{p:?} vs {q:?}");
    }
    let rows = |r: &Path| read_table(&r.join("series.parquet")).unwrap().f64("strain").unwrap().to_vec();
    assert_eq!(rows(&out), rows(&plain), "the same series rows, none missing or repeated");
    assert_eq!(read_frames(&out.join("frames.h5")).unwrap().len(), read_frames(&plain.join("frames.h5")).unwrap().len());
}
