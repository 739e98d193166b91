//! The Python example of `docs/python.md`, run as written on two short runs and their flow
//! curve: what it prints agrees with the same numbers read by oobleck's own readers.

use std::process::Command;

use oobleck_e2e::{binary, make_packing, shear_command, workspace_root};
use oobleck_formats::read_table;

/// The first ```python block of `docs/python.md`.
fn example() -> String {
    let doc = std::fs::read_to_string(workspace_root().join("docs/python.md")).unwrap();
    let start = doc.find("```python\n").expect("docs/python.md has a python block") + "```python\n".len();
    let end = start + doc[start..].find("```").unwrap();
    doc[start..end].to_string()
}

#[test]
fn the_python_example_of_the_docs_runs_and_agrees() {
    let dir = tempfile::tempdir().unwrap();
    let mut runs = Vec::new();
    for (k, phi) in [0.45, 0.5].into_iter().enumerate() {
        let pack = dir.path().join(format!("pack-{k}.h5"));
        make_packing(&pack, 64, phi, 3 + k as u64);
        let run = dir.path().join(format!("run-{k}"));
        let sets = ["time.strain=0.1", "output.series_interval=0.01", "output.frame_interval=0.05", "output.interactions=true"];
        let out = shear_command(&pack, &run, &sets).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        runs.push(run);
    }
    let flow = dir.path().join("flow.parquet");
    let out = Command::new(binary("oobleck-viscosity"))
        .arg("--collect")
        .args(&runs)
        .args(["--skip-strain", "0.02", "-o"])
        .arg(&flow)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let script = dir.path().join("example.py");
    std::fs::write(&script, example()).unwrap();
    let out = Command::new("python3").env("HDF5_USE_FILE_LOCKING", "FALSE").arg(&script).arg(&runs[1]).arg(&flow).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(out.status.success(), "the example failed:\n{text}{}", String::from_utf8_lossy(&out.stderr));

    // 1. the steady mean of eta_r over the second half of the strain
    let series = read_table(&runs[1].join("series.parquet")).unwrap();
    let (strain, eta) = (series.f64("strain").unwrap(), series.f64("eta_r").unwrap());
    let half = 0.5 * strain.iter().cloned().fold(f64::MIN, f64::max);
    let kept: Vec<f64> = strain.iter().zip(eta).filter(|(s, _)| **s > half).map(|(_, e)| *e).collect();
    let mean = kept.iter().sum::<f64>() / kept.len() as f64;
    let expected = format!("eta_r = {} [eta0] over {} rows", format_g6(mean), kept.len());
    assert!(text.contains(&expected), "expected {expected:?} in:\n{text}");
    // 2. the flow curve has both runs
    assert!(text.contains("flow curve: 2 runs, phi 0.450 to 0.500"), "{text}");
    assert!(runs[1].join("flow_curve_python.png").is_file());
    // 3. the contacts of the last frame
    let inter = read_table(&runs[1].join("interactions.parquet")).unwrap();
    let frame = inter.i64("frame").unwrap();
    let last = frame.iter().copied().max().unwrap();
    let state = inter.u32("contact_state").unwrap();
    let n = frame.iter().zip(state).filter(|(f, s)| **f == last && **s > 0).count();
    assert!(text.contains(&format!("last frame: {n} contacts")), "expected {n} contacts in:\n{text}");
}

/// Python's `{:.6g}`.
fn format_g6(x: f64) -> String {
    let exp = x.abs().log10().floor() as i32;
    if (-5..6).contains(&exp) {
        let decimals = (5 - exp).max(0) as usize;
        let s = format!("{x:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:e}")
    }
}
