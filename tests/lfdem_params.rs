//! `oobleck-shear --from-lfdem-params`: an LF-DEM (C++ code) parameter file becomes a scene
//! file that oobleck reads back; an untranslatable one is an error naming the parameter.
//! The parameter files are the copies in `data/reference/lfdem/` (a fresh clone has no
//! `/work/shared`).

use oobleck::contact::ContactModel;
use oobleck::lubrication::Lubrication;
use oobleck_e2e::{binary, workspace_root};
use oobleck_scene::Scene;
use std::process::Command;

#[test]
fn frictional_reference_parameters_become_a_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    let params = workspace_root().join("data/reference/lfdem/params_frictional.txt");
    let scene_path = dir.path().join("scene.toml");
    let out =
        Command::new(binary("oobleck-shear")).arg("--from-lfdem-params").arg(&params).arg("--scene-out").arg(&scene_path).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stdout.is_empty(), "with --scene-out nothing goes to stdout");
    let text = std::fs::read_to_string(&scene_path).unwrap();
    let scene = Scene::from_toml(&text, &[], "scene.toml").unwrap_or_else(|e| panic!("{e}\n{text}"));
    assert_eq!(scene.contact.kn, 20000.0);
    assert_eq!(scene.friction.kt, 10000.0, "kt = 0.5kn");
    assert_eq!(scene.friction.mu, 1.0);
    assert_eq!(scene.contact.model, ContactModel::Lfdem);
    assert_eq!(scene.hydro.lubrication, Lubrication::Tangential);
    assert_eq!(scene.time.strain, 2.0);
    let names: Vec<String> =
        std::fs::read_dir(dir.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["scene.toml"], "no temporary file left beside it");
}

#[test]
fn untranslatable_parameters_exit_2_naming_them() {
    let dir = tempfile::tempdir().unwrap();
    let params = dir.path().join("bad_params.txt");
    std::fs::write(&params, "kn = 2000h;\nfriction_model = 2;\n").unwrap();
    let scene_path = dir.path().join("scene.toml");
    let out =
        Command::new(binary("oobleck-shear")).arg("--from-lfdem-params").arg(&params).arg("--scene-out").arg(&scene_path).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.starts_with("oobleck-shear: error: "), "{stderr}");
    assert!(stderr.contains("bad_params.txt") && stderr.contains("friction_model = 2 (line 2)"), "{stderr}");
    assert!(!scene_path.exists(), "no scene written");
    std::fs::write(&params, "kn = 2000h;\nlub_max_gapp = 0.5;\n").unwrap();
    let out = Command::new(binary("oobleck-shear")).arg("--from-lfdem-params").arg(&params).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("lub_max_gapp") && stderr.contains("bad_params.txt:2"), "{stderr}");
}

#[test]
fn translation_does_not_mix_with_a_run() {
    let params = workspace_root().join("data/reference/lfdem/params_frictionless.txt");
    let out = Command::new(binary("oobleck-shear")).arg("--from-lfdem-params").arg(&params).args(["--packing", "p.h5"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot be used with"), "{}", String::from_utf8_lossy(&out.stderr));
    let out = Command::new(binary("oobleck-shear")).arg("--from-lfdem-params").arg(&params).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(Scene::from_toml(&text, &[], "stdout").unwrap().contact.kn, 2000.0, "without --scene-out the scene goes to stdout");
}
