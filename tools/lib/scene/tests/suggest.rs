//! Unknown scene keys, sections and values are rejected with the nearest valid name and,
//! for the scene text, the line and column.

use oobleck_scene::Scene;

fn err(text: &str, sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::from_toml(text, &sets, "s.toml").unwrap_err().to_string()
}

#[test]
fn typos_in_the_text_name_the_nearest_key_and_the_place() {
    let e = err("[hydro]\nxi_mx = 0.3\n", &[]);
    assert!(e.starts_with("s.toml: line 2, column 1: unknown key \"xi_mx\" in [hydro]"), "{e}");
    assert!(e.contains("did you mean \"xi_max\"?"), "{e}");
    let e = err("[contact]\nkn = 1e4\n\n  overlap_targte = 0.02\n", &[]);
    assert!(e.contains("line 4, column 3") && e.contains("did you mean \"overlap_target\"?"), "{e}");
    let e = err("[time]\nstrian = 2\n", &[]);
    assert!(e.contains("did you mean \"strain\"?"), "{e}");
    let e = err("[friction]\nMU = 1\n", &[]);
    assert!(e.contains("did you mean \"mu\"?"), "{e}");
    // dotted keys are found too
    let e = err("output.serie_interval = 0.1\n", &[]);
    assert!(e.contains("line 1, column 8") && e.contains("did you mean \"series_interval\"?"), "{e}");
}

#[test]
fn unknown_sections_and_misplaced_keys() {
    let e = err("[hydor]\ndelta = 1e-3\n", &[]);
    assert!(e.contains("line 1, column 2: unknown section \"hydor\"; did you mean \"hydro\"?"), "{e}");
    let e = err("[time]\nkn = 1e4\n", &[]);
    assert!(e.contains("\"kn\" is a key of [contact], not of [time]"), "{e}");
    let e = err("strain = 2\n", &[]);
    assert!(e.contains("line 1, column 1") && e.contains("put it under [time]"), "{e}");
    let e = err("[zzzzzzzz]\n", &[]);
    assert!(e.contains("the sections are") && e.contains("hydro"), "{e}");
    let e = err("[hydro]\nqqqqqqqqqqqq = 1\n", &[]);
    assert!(e.contains("the keys of [hydro] are delta, einstein_stresslet, lubrication,"), "{e}");
}

#[test]
fn typos_in_overrides() {
    let e = err("", &["hydro.xi_mx=0.3"]);
    assert!(e.starts_with("--set hydro.xi_mx=0.3: unknown key \"xi_mx\" in [hydro]; did you mean \"hydro.xi_max\"?"), "{e}");
    let e = err("", &["tme.strain=1"]);
    assert!(e.contains("unknown section \"tme\"; did you mean \"time\"?"), "{e}");
    let e = err("", &["strain=1"]);
    assert!(e.contains("did you mean \"time.strain\"?"), "{e}");
    // a valid override and a bad one: the bad one is named
    let e = err("", &["time.strain=1", "output.frame_intervl=0"]);
    assert!(e.contains("--set output.frame_intervl=0") && e.contains("did you mean \"output.frame_interval\"?"), "{e}");
}

#[test]
fn typos_in_values_name_the_nearest_variant() {
    let e = err("[hydro]\nlubrication = \"ful\"\n", &[]);
    assert!(e.contains("did you mean \"full\"?"), "{e}");
    let e = err("", &["contact.model=spring-dashpt"]);
    assert!(e.contains("did you mean \"spring-dashpot\"?"), "{e}");
}

#[test]
fn valid_scenes_still_parse() {
    let s = Scene::from_toml("[hydro]\nxi_max = 0.3\n", &["time.strain=2".into()], "s.toml").unwrap();
    assert_eq!(s.hydro.xi_max, 0.3);
    assert_eq!(s.time.strain, 2.0);
    let mut parsed = 0;
    for dir in ["data/scenes", "pipelines/scenes"] {
        for entry in std::fs::read_dir(format!("{}/../../../{dir}", env!("CARGO_MANIFEST_DIR"))).unwrap() {
            let p = entry.unwrap().path();
            if p.extension().is_some_and(|e| e == "toml") {
                let text = std::fs::read_to_string(&p).unwrap();
                Scene::from_toml(&text, &[], &p.display().to_string()).unwrap();
                parsed += 1;
            }
        }
    }
    assert!(parsed >= 2, "the shipped scenes were not found");
}
