//! SIGINT and SIGTERM: oobleck-shear finishes the series interval it is in, writes a
//! checkpoint, leaves its outputs resumable, names the checkpoint and exits with
//! 128 + the signal number; `--resume` then completes the run.

use oobleck_e2e::{binary, make_packing, shear_command};
use oobleck_formats::schema::{RunRow, SeriesColumn, SeriesRow};
use oobleck_formats::{read_packing, read_series, Series};
use oobleck_run::checkpoint::Checkpoint;
use std::path::Path;
use std::process::{Child, Command};
use std::time::{Duration, Instant};

/// The run is solved to round-off (`solver.reuse_tol`): a resume from a checkpoint taken off
/// the schedule restarts CG from a cold start, so at the default tolerance (1e-4) the rows
/// after it differ from the uninterrupted run at about that level; solved tightly, a real
/// resume error would stand out above the 1e-6 this test allows.
const SETS: [&str; 5] = [
    "time.strain=0.06",
    "output.series_interval=0.002",
    "output.frame_interval=0.01",
    "output.checkpoint_interval=0.02",
    "solver.reuse_tol=1e-10",
];

/// Columns compared between runs: all but the clocks wall_s and cpu_s.
fn compared() -> Vec<SeriesColumn> {
    SeriesRow::columns().into_iter().filter(|c| !matches!(c, SeriesColumn::WallS | SeriesColumn::CpuS)).collect()
}

/// Wait until the run has written its first series row, so that it is stepping.
fn wait_for_first_row(child: &mut Child, run: &Path) {
    let t0 = Instant::now();
    loop {
        // complete part files only, not the temporary file of one being written
        let parts = std::fs::read_dir(run.join("series.parts"))
            .map(|d| d.filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().starts_with("part-")).count())
            .unwrap_or(0);
        if parts > 0 {
            return;
        }
        assert!(child.try_wait().unwrap().is_none(), "the run ended before its first series row was seen");
        assert!(t0.elapsed() < Duration::from_secs(120), "no series row after 120 s");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn send(signal: &str, pid: u32) {
    let st = Command::new("kill").arg(format!("-{signal}")).arg(pid.to_string()).status().unwrap();
    assert!(st.success(), "kill -{signal} {pid}");
}

/// Rows `rows` of column `col` of a series as bit patterns.
fn bits(t: &Series, col: SeriesColumn, rows: std::ops::Range<usize>) -> Vec<u64> {
    t.rows[rows].iter().map(|r| r.number(col).to_bits()).collect()
}

/// Interrupt a run with `signal`, check what it left, resume it; returns the number of
/// series rows written before the stop and the strain of the checkpoint.
fn interrupt_and_resume(pack: &Path, run: &Path, sets: &[&str], signal: &str, status: i32) -> (usize, f64) {
    let mut child = shear_command(pack, run, sets).stderr(std::process::Stdio::piped()).spawn().unwrap();
    wait_for_first_row(&mut child, run);
    send(signal, child.id());
    let out = child.wait_with_output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(status), "{msg}");
    assert!(msg.contains(&format!("stopped by SIG{signal}")) && msg.contains("checkpoint.toml") && msg.contains("--resume"), "{msg}");
    assert!(!run.join("final.h5").exists(), "an interrupted run must not look complete");
    assert!(!run.join("series.parquet").exists(), "the series stays in part files until the run ends");
    let cp = Checkpoint::read(run).unwrap();
    let rows = cp.series_rows as usize;
    assert!((1..30).contains(&rows), "stopped at a series row before the end: {rows} of 30");
    let strain = f64::from_bits(cp.strain);
    let frames = oobleck_formats::read_frames(&run.join("frames.h5")).unwrap();
    assert!(!frames.is_empty(), "frames written before the stop are readable");
    // resuming the same checkpoint twice gives the same bits
    let twin = run.with_extension("twin");
    copy_dir(run, &twin);
    for dir in [run, twin.as_path()] {
        let resumed = Command::new(binary("oobleck-shear")).arg("--resume").arg(dir).arg("--quiet").output().unwrap();
        assert!(resumed.status.success(), "{}", String::from_utf8_lossy(&resumed.stderr));
        assert!(dir.join("final.h5").exists());
    }
    let (x, y) = (read_series(&run.join("series.parquet")).unwrap(), read_series(&twin.join("series.parquet")).unwrap());
    for col in compared() {
        assert_eq!(bits(&x, col, 0..x.len()), bits(&y, col, 0..y.len()), "{}: two resumes of one checkpoint differ", col.name());
    }
    (rows, strain)
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to.join(e.file_name()));
        } else {
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn sigterm_and_sigint_checkpoint_and_resume() {
    compare_with_uninterrupted(0.45, &[], &[("TERM", 143), ("INT", 130)]);
}

/// With friction (contact histories), stiffness adaptation and stress control, as in the
/// kill test of tests/pipeline.rs.
#[test]
fn sigterm_frictional_stress_controlled_run() {
    let extra = [
        "friction.mu=1",
        "friction.critical_load=1",
        "control.units=critical-load",
        "control.mode=stress",
        "control.stress=50",
        "contact.kn=20000",
        "friction.kt=10000",
        "contact.adapt_strain=0.03",
        "contact.overlap_target=0.01",
    ];
    compare_with_uninterrupted(0.56, &extra, &[("TERM", 143)]);
}

fn compare_with_uninterrupted(phi: f64, extra: &[&str], signals: &[(&str, i32)]) {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, phi, 9);
    let mut sets = SETS.to_vec();
    sets.extend_from_slice(extra);
    let reference = dir.path().join("ref");
    assert!(shear_command(&pack, &reference, &sets).status().unwrap().success());
    let a = read_series(&reference.join("series.parquet")).unwrap();
    for &(signal, status) in signals {
        let run = dir.path().join(signal);
        let (rows, strain) = interrupt_and_resume(&pack, &run, &sets, signal, status);
        // the checkpoint is at the interrupted row, off the periodic schedule (every 10 rows)
        assert_eq!(strain.to_bits(), a.rows[rows - 1].strain.to_bits(), "checkpoint at the strain of row {rows}");
        let b = read_series(&run.join("series.parquet")).unwrap();
        assert_eq!(a.len(), b.len(), "same rows, none duplicated or missing");
        // rows at the same strains (under stress control a row ends at the step that crosses
        // the interval boundary, so its strain follows the round-off of the steps)
        for (k, (x, y)) in a.rows.iter().zip(&b.rows).enumerate() {
            assert!((x.strain - y.strain).abs() <= 1e-9, "strain of row {k}: {} vs {}", x.strain, y.strain);
        }
        // up to the interrupted row the runs are the same computation: equal bit for bit
        for col in compared() {
            assert_eq!(bits(&a, col, 0..rows), bits(&b, col, 0..rows), "{}, rows before the stop", col.name());
        }
        let ia = a.column(|r| r.eta.total);
        let ib = b.column(|r| r.eta.total);
        for k in rows..a.len() {
            assert!((ia[k] - ib[k]).abs() <= 1e-6 * ia[k].abs(), "eta_r row {k}: {} vs {}", ia[k], ib[k]);
        }
        let (fa, fb) = (read_packing(&reference.join("final.h5")).unwrap(), read_packing(&run.join("final.h5")).unwrap());
        assert!((fa.strain - fb.strain).abs() <= 1e-9, "final strain {} vs {}", fa.strain, fb.strain);
        let (ra, rb) = (
            oobleck_formats::read_frames(&reference.join("frames.h5")).unwrap(),
            oobleck_formats::read_frames(&run.join("frames.h5")).unwrap(),
        );
        assert_eq!(ra.len(), rb.len(), "same frames");
        let exact = compared().into_iter().all(|c| bits(&a, c, 0..a.len()) == bits(&b, c, 0..b.len()));
        eprintln!("{signal}: stopped after row {rows}; whole series bit for bit equal: {exact}");
    }
}

/// A second signal while the first is being handled ends the process at once, with the
/// same status and without the message (the outputs are then those of a kill).
#[test]
fn second_signal_exits_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, 0.45, 9);
    let run = dir.path().join("run");
    // long series intervals: the first signal waits for a row that is far away (small steps
    // and round-off solves make each row take about 1.7 s with the test build of
    // 811e0d1, against the 150 ms the two signals take; with disp_max 2.5e-4 a row had
    // become 0.5 s, too close under a loaded machine)
    let sets = [
        "time.strain=0.6",
        "output.series_interval=0.2",
        "output.frame_interval=0",
        "output.checkpoint_interval=0",
        "time.tolerance=0",
        "time.disp_max=1e-4",
        "solver.reuse_tol=1e-12",
    ];
    let mut child = shear_command(&pack, &run, &sets).stderr(std::process::Stdio::piped()).spawn().unwrap();
    wait_for_first_row(&mut child, &run);
    // past the end of the first row's write (directory fsync), well before the second row
    std::thread::sleep(Duration::from_millis(100));
    send("TERM", child.id());
    // apart in time, so the kernel does not merge the two into one pending signal
    std::thread::sleep(Duration::from_millis(50));
    send("TERM", child.id());
    let out = child.wait_with_output().unwrap();
    let msg = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(143), "{:?} {msg}", out.status);
    assert!(!msg.contains("stopped by"), "the second signal must not wait for the row: {msg}");
    assert!(!run.join("final.h5").exists());
}

/// A checkpoint without the `images` field (written before images were tracked) still
/// resumes, with a one-line warning on stderr that the unwrapped images restart at zero;
/// a checkpoint with them resumes without it.
#[test]
fn resume_from_a_checkpoint_without_images_warns_that_they_restart_at_zero() {
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    make_packing(&pack, 60, 0.45, 4);
    let run = dir.path().join("run");
    let sets = ["time.strain=0.02", "output.series_interval=0.002", "output.frame_interval=0.01", "output.checkpoint_interval=0.01"];
    let out = shear_command(&pack, &run, &sets).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let resume = || {
        // the checkpoint stays after the run: without final.h5 the run resumes from it
        std::fs::remove_file(run.join("final.h5")).unwrap();
        let out = Command::new(binary("oobleck-shear")).arg("--resume").arg(&run).arg("--quiet").output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let checkpoint = run.join("checkpoint.toml");
    let text = std::fs::read_to_string(&checkpoint).unwrap();
    assert!(!resume().contains("warning"), "a checkpoint with images");
    let mut table: toml::Table = text.parse().unwrap();
    assert!(table.remove("images").is_some(), "the checkpoint records images");
    std::fs::write(&checkpoint, toml::to_string(&table).unwrap()).unwrap();
    let stderr = resume();
    let warnings: Vec<&str> = stderr.lines().filter(|l| l.contains("warning")).collect();
    assert_eq!(warnings.len(), 1, "{stderr}");
    let w = warnings[0];
    assert!(w.starts_with("oobleck-shear: warning: ") && w.contains("checkpoint.toml") && w.contains("restart at zero"), "{w}");
    assert!(run.join("final.h5").exists());
}
