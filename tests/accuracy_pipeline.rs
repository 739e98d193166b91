//! `make accuracy-report` end to end (issue 7), tiny: N = 40, a short warm-up and window,
//! three variants through the dev binaries. Checked against independent computations from
//! the run files: the reference compared with itself has zero paired error; a variant's
//! paired error is the difference of the series means; its CPU seconds per strain are the
//! series' last cpu_s over the window (last strain minus the warm-up strain); the rows are
//! the variants that apply to the scene, in the list's order; the plot is a PNG. Then
//! incrementality: an up-to-date report does nothing, and changing one variant's overrides
//! reruns that variant only.

use oobleck_analysis::accuracy::COMPARED;
use oobleck_e2e::run_make;
use oobleck_formats::schema::RunRow;
use std::path::Path;

const WARM: f64 = 0.03;
const WINDOW: f64 = 0.05;

fn make(out: &Path, variants: &Path, dry_run: bool) -> String {
    let vars = [
        format!("ACC_OUT={}", out.display()),
        "STUDY_BIN=target/debug".into(),
        "ACC_N=40".into(),
        "ACC_SCENES=frictionless-0.45".into(),
        format!("ACC_WARM={WARM}"),
        format!("ACC_WINDOW_frictionless={WINDOW}"),
        format!("ACC_VARIANTS={}", variants.display()),
    ];
    run_make("accuracy-report", &vars, dry_run)
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

#[test]
fn tiny_accuracy_report_matches_the_runs_and_reruns_only_what_changed() {
    let dir = tempfile::tempdir().unwrap();
    let variants = dir.path().join("variants.txt");
    let list = "# test list\nreference * time.disp_max=5e-4 solver.reuse_max_iter=0 solver.refactor_after=0\ndefault *\nother-scene frictional-0.55 time.spring_step_fraction=0\ndisp-4e-3 * time.disp_max=4e-3 # coarse\n";
    std::fs::write(&variants, list).unwrap();
    let out = dir.path().join("acc");
    make(&out, &variants, false);
    let t = oobleck_formats::read_table(&out.join("accuracy.parquet")).unwrap();
    assert_eq!(t.utf8("variant").unwrap(), &["reference", "default", "disp-4e-3"], "rows: the variants of the scene, in order");
    assert!(t.utf8("scene").unwrap().iter().all(|s| s == "frictionless-0.45"));
    assert_eq!(t.utf8("overrides").unwrap()[2], "time.disp_max=4e-3");
    assert_eq!(t.unit("eta_r_error"), Some("eta0"));
    let scene = out.join("frictionless-0.45");
    let series = |v: &str| oobleck_formats::read_series(&scene.join(v).join("series.parquet")).unwrap();
    let (r, v) = (series("reference"), series("disp-4e-3"));
    // the reference against itself
    assert_eq!(t.f64("eta_r_error").unwrap()[0], 0.0);
    assert_eq!(t.f64("n1_error_err").unwrap()[0], 0.0);
    assert!((t.f64("eta_r").unwrap()[0] - mean(&r.column(|x| x.eta.total))).abs() < 1e-12);
    assert!(t.f64("eta_r_ref_err").unwrap()[0] > 0.0);
    // a variant: paired error = difference of the means; cost = last cpu_s / window
    for &q in COMPARED {
        let want = mean(&v.column(|x| x.number(q))) - mean(&r.column(|x| x.number(q)));
        let q = q.name();
        let got = t.f64(&format!("{q}_error")).unwrap()[2];
        assert!((got - want).abs() <= 1e-12 * want.abs().max(1.0), "{q}: {got} vs {want}");
    }
    let strain = v.column(|x| x.strain);
    assert!((strain.last().unwrap() - WARM - WINDOW).abs() < 1e-9, "window ends at warm-up + window");
    let cpu = v.rows.last().unwrap().cpu_s / (strain.last().unwrap() - WARM);
    assert!(cpu > 0.0, "the run's CPU time is measured, not a tick count that reads 0");
    let reported = t.f64("cpu_s_per_strain").unwrap()[2];
    assert!((reported - cpu).abs() <= 1e-9 * cpu, "cost {reported} against {cpu} s per strain");
    let steps = v.rows.last().unwrap().steps as f64 / WINDOW;
    assert!((t.f64("steps_per_strain").unwrap()[2] / steps - 1.0).abs() < 1e-6);
    // a coarser step takes fewer steps than the reference (disp_max 8x larger)
    assert!(t.f64("steps_per_strain").unwrap()[2] < t.f64("steps_per_strain").unwrap()[0]);
    let png = std::fs::read(out.join("accuracy.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // incrementality
    let again = make(&out, &variants, true);
    assert!(!again.contains("oobleck-shear --scene"), "an up-to-date report must do nothing:\n{again}");
    std::fs::write(&variants, list.replace("time.disp_max=4e-3 #", "time.disp_max=3e-3 #")).unwrap();
    let changed = make(&out, &variants, true);
    let reruns: Vec<&str> = changed.lines().filter(|l| l.contains("oobleck-shear --scene")).collect();
    assert_eq!(reruns.len(), 1, "{changed}");
    assert!(reruns[0].contains("disp-4e-3") && reruns[0].contains("time.disp_max=3e-3"), "{changed}");
}
