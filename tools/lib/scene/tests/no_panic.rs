//! No panic on arbitrary input: property tests (short enough for CI) of the scene parser
//! with its overrides. The cargo-fuzz target `scene` in `fuzz/` runs the same entry point
//! for longer (`make fuzz`).

use oobleck_scene::Scene;
use proptest::prelude::*;

/// Section names, key names (valid, misspelt, foreign) and values (valid, out of range, of
/// the wrong type, extreme) from which scene texts are assembled.
const SECTIONS: [&str; 8] = ["hydro", "contact", "time", "output", "friction", "hydor", "", "control.units"];
const KEYS: [&str; 10] = ["xi_max", "xi_mx", "delta", "kn", "strain", "mode", "units", "lubrication", "é", "a.b"];
const VALUES: [&str; 14] = [
    "0.3",
    "-1",
    "1e309",
    "nan",
    "inf",
    "\"full\"",
    "\"ful\"",
    "true",
    "[1, 2]",
    "{ x = 1 }",
    "1979-05-27",
    "0",
    "\"stress\"",
    "9223372036854775807",
];

fn scene_text() -> impl Strategy<Value = String> {
    prop::collection::vec((0..SECTIONS.len(), prop::collection::vec((0..KEYS.len(), 0..VALUES.len()), 0..4)), 0..4).prop_map(|sections| {
        let mut t = String::new();
        for (s, kv) in sections {
            t.push_str(&format!("[{}]\n", SECTIONS[s]));
            for (k, v) in kv {
                t.push_str(&format!("{} = {}\n", KEYS[k], VALUES[v]));
            }
        }
        t
    })
}

/// An Ok scene must be one that validates; an error must name where it comes from.
fn scene_outcome(text: &str, sets: &[String]) -> Result<(), TestCaseError> {
    match Scene::from_toml(text, sets, "f.toml") {
        Ok(s) => {
            prop_assert!(s.validate("f.toml").is_ok());
            // what a run records must parse back to the same scene
            prop_assert_eq!(Scene::from_toml(&s.to_toml(), &[], "again").unwrap(), s);
        }
        Err(e) => {
            let m = e.to_string();
            prop_assert!(m.starts_with("f.toml") || m.starts_with("--set"), "{}", m);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn scene_arbitrary_text_never_panics(text in "\\PC*") {
        scene_outcome(&text, &[])?;
    }

    #[test]
    fn scene_structured_text_and_overrides_never_panic(
        text in scene_text(),
        sets in prop::collection::vec((0..SECTIONS.len(), 0..KEYS.len(), 0..VALUES.len(), "[=. a-z]{0,3}"), 0..3),
    ) {
        let sets: Vec<String> = sets.iter().map(|(s, k, v, junk)| format!("{}.{}={}{junk}", SECTIONS[*s], KEYS[*k], VALUES[*v])).collect();
        scene_outcome(&text, &sets)?;
    }

    #[test]
    fn scene_arbitrary_overrides_never_panic(sets in prop::collection::vec("\\PC{0,20}", 0..4)) {
        scene_outcome("", &sets)?;
    }
}
