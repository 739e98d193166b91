//! Provenance: key-value round trip, input hashing, timestamp form, malformed key-values.

use oobleck_formats::{sha256_file, Provenance, ProvenanceError};

fn sample() -> Provenance {
    Provenance {
        tool: "oobleck-pack".into(),
        version: "0.1.0".into(),
        commit: Some("abc1234-dirty".into()),
        command_line: vec!["oobleck-pack".into(), "--phi".into(), "0.55".into(), "a, b = \"c\"".into()],
        parameters: "phi = 0.55\n[species]\nradius = [1.0, 1.4]\n".into(),
        seed: Some(u64::MAX),
        threads: Some(3),
        inputs: vec![("in/a.txt".into(), "ab".repeat(32)), ("in/b.h5".into(), "0f".repeat(32))],
        created: "2024-05-01T12:00:00Z".into(),
        phi_nominal: Some(0.4),
    }
}

#[test]
fn key_values_round_trip_and_are_prefixed() {
    let p = sample();
    let kv = p.to_key_values();
    assert!(kv.iter().all(|(k, _)| k.starts_with("oobleck.")));
    assert!(kv.iter().any(|(k, v)| k == "oobleck.seed" && v == "18446744073709551615"));
    assert!(kv.iter().any(|(k, v)| k == "oobleck.commit" && v == "abc1234-dirty"));
    assert!(kv.iter().any(|(k, v)| k == "oobleck.phi_nominal" && v == "0.4"), "{kv:?}");
    assert!(kv.iter().any(|(k, v)| k == "oobleck.threads" && v == "3"));
    // extra keys (units, Arrow schema) are ignored; order does not matter
    let mut shuffled: Vec<(String, String)> = kv.into_iter().rev().collect();
    shuffled.push(("oobleck.unit_system".into(), "a".into()));
    shuffled.push(("ARROW:schema".into(), "xyz".into()));
    assert_eq!(Provenance::from_key_values(shuffled).unwrap(), p);
}

#[test]
fn no_seed_no_inputs_round_trip() {
    let mut p = sample();
    p.seed = None;
    p.inputs.clear();
    p.command_line.clear();
    p.commit = None;
    p.phi_nominal = None;
    p.threads = None;
    let kv = p.to_key_values();
    assert!(!kv.iter().any(|(k, _)| k == "oobleck.seed" || k == "oobleck.commit" || k == "oobleck.phi_nominal" || k == "oobleck.threads"));
    assert_eq!(Provenance::from_key_values(kv).unwrap(), p);
}

#[test]
fn many_arguments_keep_their_order() {
    let mut p = sample();
    p.command_line = (0..25).map(|i| format!("arg{i}")).collect();
    let back = Provenance::from_key_values(p.to_key_values()).unwrap();
    assert_eq!(back.command_line, p.command_line);
}

#[test]
fn malformed_key_values_are_errors() {
    let kv = sample().to_key_values();
    let without = |key: &str| kv.iter().filter(|(k, _)| k != key).cloned().collect::<Vec<_>>();
    assert_eq!(Provenance::from_key_values(without("oobleck.tool")), Err(ProvenanceError::Missing("oobleck.tool".into())));
    assert!(
        matches!(Provenance::from_key_values(without("oobleck.command_line.1")), Err(ProvenanceError::Gap(k)) if k == "oobleck.command_line.1")
    );
    assert!(matches!(Provenance::from_key_values(without("oobleck.input.0.sha256")), Err(ProvenanceError::Gap(_))));
    let mut bad_seed = kv.clone();
    bad_seed.iter_mut().find(|(k, _)| k == "oobleck.seed").unwrap().1 = "-3".into();
    assert!(matches!(Provenance::from_key_values(bad_seed), Err(ProvenanceError::BadValue { key, .. }) if key == "oobleck.seed"));
    for phi in ["0.4x", "1.5", "nan"] {
        let mut bad_phi = kv.clone();
        bad_phi.iter_mut().find(|(k, _)| k == "oobleck.phi_nominal").unwrap().1 = phi.into();
        let e = Provenance::from_key_values(bad_phi).unwrap_err();
        assert!(e.to_string().contains("oobleck.phi_nominal") && e.to_string().contains("(0, 1)"), "{phi}: {e}");
    }
    let mut bad_hash = kv;
    bad_hash.iter_mut().find(|(k, _)| k == "oobleck.input.1.sha256").unwrap().1 = "xyz".into();
    assert!(matches!(Provenance::from_key_values(bad_hash), Err(ProvenanceError::BadValue { .. })));
}

#[test]
fn new_takes_the_command_line_and_a_utc_timestamp() {
    let p = Provenance::new("t", "1", "x = 1");
    assert_eq!(p.command_line, std::env::args().collect::<Vec<_>>());
    let c = p.created.as_bytes();
    assert_eq!(c.len(), 20, "{}", p.created);
    assert!(p.created.ends_with('Z') && c[4] == b'-' && c[7] == b'-' && c[10] == b'T' && c[13] == b':');
    assert!(p.created.as_str() > "2020" && p.created.as_str() < "2200", "{}", p.created);
}

#[test]
fn add_input_hashes_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("abc.txt");
    std::fs::write(&f, b"abc").unwrap();
    let mut p = Provenance::new("t", "1", "");
    p.add_input(&f).unwrap();
    // FIPS 180-2 test vector
    assert_eq!(p.inputs[0].1, "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    assert_eq!(p.inputs[0].0, f.to_string_lossy());
    // the empty file, and a file larger than the read buffer
    let e = dir.path().join("empty");
    std::fs::write(&e, b"").unwrap();
    assert_eq!(sha256_file(&e).unwrap(), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    let big = dir.path().join("big");
    std::fs::write(&big, vec![b'a'; 1_000_000]).unwrap();
    assert_eq!(sha256_file(&big).unwrap(), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
    assert!(p.add_input(dir.path().join("missing")).is_err());
    assert_eq!(p.inputs.len(), 1);
}
