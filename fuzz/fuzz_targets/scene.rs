//! Scene parser: the input up to the first NUL byte is the scene text, each further
//! NUL-separated piece a `--set` override. Errors are fine; a panic is a finding.
#![no_main]

use libfuzzer_sys::fuzz_target;
use oobleck_scene::Scene;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let mut pieces = text.split('\0');
    let scene = pieces.next().unwrap_or("");
    let overrides: Vec<String> = pieces.map(String::from).collect();
    if let Ok(s) = Scene::from_toml(scene, &overrides, "fuzz.toml") {
        // a scene that parses must validate and survive its own round trip
        assert!(s.validate("fuzz.toml").is_ok());
        assert_eq!(Scene::from_toml(&s.to_toml(), &[], "again").expect("round trip"), s);
    }
});
