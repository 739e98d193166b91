//! The make-driven pipeline end to end (issue 6): a tiny study-jamming (a few dozen
//! particles, tiny strain) through packings, runs, tables, fits and the plot, checked
//! for finite values, error estimates and consistent provenance; then incrementality:
//! an up-to-date study does nothing, and touching one branch's scene reruns only that
//! branch's runs (and what depends on them). Then the tools' make dependencies (issue 20):
//! a binary rebuilt to the same bytes reruns nothing, a changed source of the plotting tool
//! plans its rebuild and the plot only (no oobleck-shear command), and a plotting binary
//! whose content changed reruns the plot and nothing else.

use oobleck_e2e::{run_make, workspace_root};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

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

/// The lines of a `make -n` plan that would build or run oobleck-shear (the MANIFEST's
/// `oobleck-shear --version`, printed by every study, runs nothing).
fn shear_commands(plan: &str) -> Vec<&str> {
    plan.lines().filter(|l| l.contains("oobleck-shear") && !l.contains("oobleck-shear --version")).collect()
}

fn mtime(path: &Path) -> SystemTime {
    std::fs::metadata(path).unwrap().modified().unwrap()
}

/// Sets a file's modification time without writing it (and without opening it for writing,
/// which a running binary refuses); puts the old time back on drop, unless someone else
/// changed the file meanwhile (an engineer editing the same tree: their time stays).
struct Retime {
    path: PathBuf,
    old: SystemTime,
    new: SystemTime,
}

impl Retime {
    fn set(path: &Path, new: SystemTime) -> Retime {
        let old = mtime(path);
        std::fs::File::open(path).unwrap().set_modified(new).unwrap();
        let new = mtime(path);
        Retime { path: path.to_path_buf(), old, new }
    }
}

impl Drop for Retime {
    fn drop(&mut self) {
        if mtime(&self.path) == self.new {
            std::fs::File::open(&self.path).unwrap().set_modified(self.old).unwrap();
        }
    }
}

/// Puts a content stamp's hash (if it was changed) and time back on drop.
struct RestoreStamp {
    path: PathBuf,
    hash: String,
    old: SystemTime,
}

impl Drop for RestoreStamp {
    fn drop(&mut self) {
        if std::fs::read_to_string(&self.path).ok().as_deref() != Some(self.hash.as_str()) {
            std::fs::write(&self.path, &self.hash).unwrap();
        }
        std::fs::File::open(&self.path).unwrap().set_modified(self.old).unwrap();
    }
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

    // The tools' dependencies. Bring the study up to date again (the two frictional runs).
    make(&out, &scenes, false);
    let up_to_date = make(&out, &scenes, true);
    assert!(shear_commands(&up_to_date).is_empty(), "up to date:\n{up_to_date}");
    let finals: Vec<PathBuf> = ["frictionless", "frictional"]
        .iter()
        .flat_map(|b| ["0.40", "0.50"].map(|phi| study.join(format!("{b}/n40-phi{phi}/final.h5"))))
        .collect();
    let final_times: Vec<SystemTime> = finals.iter().map(|f| mtime(f)).collect();
    let png = study.join("eta_phi-n40.png");
    let bin = workspace_root().join("target/debug");

    // oobleck-shear rebuilt to the same bytes (its time now, its content unchanged): its
    // stamp keeps its time, so neither `make -n` nor `make` reruns a simulation.
    {
        let _t = Retime::set(&bin.join("oobleck-shear"), SystemTime::now());
        let plan = make(&out, &scenes, true);
        assert!(shear_commands(&plan).is_empty(), "a binary of the same bytes reruns nothing:\n{plan}");
        assert!(!plan.contains("oobleck-viscosity --collect") && !plan.contains("oobleck-plot flow-curve"), "{plan}");
        make(&out, &scenes, false);
        let now: Vec<SystemTime> = finals.iter().map(|f| mtime(f)).collect();
        assert_eq!(now, final_times, "no run was redone");
    }

    // A source of the plotting tool newer than its last build: `make -n` plans the rebuild of
    // oobleck-plot and the plot, and nothing of oobleck-shear or oobleck-viscosity (their
    // dep-info files do not list it). Only planned: the source's time is put back after.
    {
        let src = workspace_root().join("tools/oobleck-plot/src/main.rs");
        let _t = Retime::set(&src, SystemTime::now());
        let plan = make(&out, &scenes, true);
        assert!(shear_commands(&plan).is_empty(), "an edit of oobleck-plot lists no oobleck-shear command:\n{plan}");
        assert!(plan.contains("--bin oobleck-plot"), "oobleck-plot is rebuilt:\n{plan}");
        assert!(plan.contains("oobleck-plot flow-curve"), "the plot is redrawn (if the binary changes):\n{plan}");
        assert!(!plan.contains("oobleck-viscosity --collect") && !plan.contains("--bin oobleck-viscosity"), "{plan}");
    }

    // oobleck-plot whose content differs from its stamp (a new build): the plot alone reruns.
    // The stamp says another binary (another hash, and no key, so the binary is hashed
    // again); make rewrites it with the binary's true hash. Its old hash and time are put
    // back after, so that other studies of this tree do not redraw their plots because of
    // this test.
    {
        let stamp = bin.join("oobleck-plot.sha256");
        let restore = RestoreStamp { hash: std::fs::read_to_string(&stamp).unwrap(), old: mtime(&stamp), path: stamp.clone() };
        std::fs::write(&stamp, "0".repeat(64) + "\n").unwrap();
        let _ = std::fs::remove_file(bin.join("oobleck-plot.sha256.key"));
        let plan = make(&out, &scenes, true);
        assert!(shear_commands(&plan).is_empty(), "{plan}");
        assert!(plan.contains("oobleck-plot flow-curve"), "a new oobleck-plot redraws the plot:\n{plan}");
        assert!(!plan.contains("oobleck-viscosity --collect"), "{plan}");
        let png_time = mtime(&png);
        make(&out, &scenes, false);
        assert!(mtime(&png) > png_time, "the plot was redrawn");
        let now: Vec<SystemTime> = finals.iter().map(|f| mtime(f)).collect();
        assert_eq!(now, final_times, "no run was redone");
        assert_eq!(std::fs::read_to_string(&stamp).unwrap(), restore.hash, "the stamp holds the binary's hash again");
    }
}
