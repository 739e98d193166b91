//! The make-driven pipeline end to end (issue 6): a tiny study-jamming (a few dozen
//! particles, tiny strain) through packings, runs, tables, fits and the plot, checked
//! for finite values, error estimates and consistent provenance; then incrementality:
//! an up-to-date study does nothing, and touching one branch's scene reruns only that
//! branch's runs (and what depends on them).

use std::path::{Path, PathBuf};
use oobleck_e2e::{run_make, workspace_root};

fn make(out: &Path, scenes: &Path, dry_run: bool) -> String {
    let vars = [
        format!("OUT={}", out.display()),
        "STUDY_BIN=target/debug".into(),
        "N=40".into(),
        "PHI_FRICTIONLESS=0.40 0.50".into(),
        "PHI_FRICTIONAL=0.40 0.50".into(),
        "JAM_STRAIN=0.06".into(),
        "JAM_SKIP=0.01".into(),
        format!("JAM_SCENE_FRICTIONLESS={}", scenes.join("frictionless.toml").display()),
        format!("JAM_SCENE_FRICTIONAL={}", scenes.join("frictional.toml").display()),
    ];
    run_make("study-jamming", &vars, dry_run)
}

fn sha256_hex(path: &Path) -> String {
    use sha2::Digest;
    let bytes = std::fs::read(path).unwrap();
    sha2::Sha256::digest(&bytes).iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn tiny_study_runs_end_to_end_and_reruns_only_what_changed() {
    let dir = tempfile::tempdir().unwrap();
    let scenes = dir.path().join("scenes");
    std::fs::create_dir_all(&scenes).unwrap();
    for (name, shipped) in [("frictionless", "jamming-frictionless.toml"), ("frictional", "jamming-frictional.toml")] {
        let text = std::fs::read_to_string(workspace_root().join("pipelines/scenes").join(shipped)).unwrap();
        let text = text.replace("series_interval = 0.05", "series_interval = 0.004").replace("adapt_strain = 1.0", "adapt_strain = 0.0");
        std::fs::write(scenes.join(format!("{name}.toml")), text).unwrap();
    }
    let out = dir.path().join("runs");
    make(&out, &scenes, false);
    let study = out.join("study-jamming");
    // the flow-curve tables: finite means with errors, and provenance hashes that match
    for branch in ["frictionless", "frictional"] {
        let t = oobleck_formats::read_table(&study.join(format!("flow_curve-{branch}-n40.parquet"))).unwrap();
        assert_eq!(t.len(), 2, "{branch}: one row per phi");
        for col in ["eta_r", "eta_r_err", "z", "n1", "stress"] {
            for v in t.f64(col).unwrap() {
                assert!(v.is_finite(), "{branch} {col}: {v}");
            }
        }
        assert!(t.f64("eta_r_err").unwrap().iter().all(|&e| e > 0.0), "{branch}: errors present");
        let prov = t.provenance().unwrap();
        assert!(!prov.inputs.is_empty());
        for (path, hash) in &prov.inputs {
            let p = if Path::new(path).is_absolute() { PathBuf::from(path) } else { workspace_root().join(path) };
            assert_eq!(&sha256_hex(&p), hash, "{branch}: provenance hash of {path}");
        }
        let fit = oobleck_formats::read_table(&study.join(format!("jamming-{branch}-n40.parquet"))).unwrap();
        assert!(fit.f64("phi_j").unwrap()[0].is_finite());
    }
    assert!(std::fs::metadata(study.join("eta_phi-n40.png")).unwrap().len() > 1000);
    let manifest = std::fs::read_to_string(study.join("MANIFEST")).unwrap();
    assert_eq!(manifest.lines().filter(|l| l.contains("final.h5")).count(), 4, "{manifest}");
    // incrementality
    let again = make(&out, &scenes, true);
    assert!(!again.contains("oobleck-shear --scene") && !again.contains("oobleck-pack "), "an up-to-date study must do nothing:\n{again}");
    std::thread::sleep(std::time::Duration::from_millis(1100));
    let scene = scenes.join("frictional.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    std::fs::write(&scene, text + "\n").unwrap();
    let plan = make(&out, &scenes, true);
    let runs: Vec<&str> = plan.lines().filter(|l| l.contains("oobleck-shear --scene")).collect();
    assert_eq!(runs.len(), 2, "only the two frictional runs rerun:\n{plan}");
    assert!(runs.iter().all(|l| l.contains("frictional/") && !l.contains("frictionless/")), "{plan}");
    assert!(plan.contains("flow_curve-frictional-n40.parquet --csv"), "the frictional table is remade:\n{plan}");
    assert!(!plan.contains("flow_curve-frictionless-n40.parquet --csv"), "the frictionless table is untouched:\n{plan}");
}
