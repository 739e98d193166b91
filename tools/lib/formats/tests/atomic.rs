//! Atomic writes: nothing under the final name (and no temporary left) when the writer fails.

use std::fs;
use std::io::Write;
use std::path::Path;

use oobleck_formats::atomic::temp_path_for;
use oobleck_formats::{write_atomically, IoError};

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn success_renames_into_place() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.bin");
    let n = write_atomically(&target, |tmp| -> Result<usize, IoError> {
        assert_eq!(tmp, temp_path_for(&target));
        assert!(tmp.file_name().unwrap().to_string_lossy().starts_with('.'));
        assert!(!target.exists(), "the final name must not exist while writing");
        fs::write(tmp, b"hello").map_err(|e| IoError::Io { file: tmp.into(), source: e })?;
        Ok(5)
    })
    .unwrap();
    assert_eq!(n, 5);
    assert_eq!(fs::read(&target).unwrap(), b"hello");
    assert_eq!(entries(dir.path()), vec!["out.bin"]);
}

#[test]
fn failure_midway_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.bin");
    let r = write_atomically(&target, |tmp| -> Result<(), IoError> {
        let mut f = fs::File::create(tmp).unwrap();
        f.write_all(b"half a fi").unwrap();
        Err(IoError::Invalid { file: tmp.into(), object: "x".into(), reason: "writer failed midway".into() })
    });
    assert!(matches!(r, Err(IoError::Invalid { .. })));
    assert!(!target.exists());
    assert!(entries(dir.path()).is_empty(), "temporary left behind: {:?}", entries(dir.path()));
}

#[test]
fn failure_keeps_the_previous_file() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.bin");
    fs::write(&target, b"old").unwrap();
    let r: Result<(), IoError> = write_atomically(&target, |tmp| {
        fs::write(tmp, b"new but broken").unwrap();
        Err(IoError::Invalid { file: tmp.into(), object: "x".into(), reason: "no".into() })
    });
    assert!(r.is_err());
    assert_eq!(fs::read(&target).unwrap(), b"old");
    assert_eq!(entries(dir.path()), vec!["out.bin"]);
}

#[test]
fn panic_midway_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.bin");
    let t = target.clone();
    let r = std::panic::catch_unwind(move || {
        let _: Result<(), IoError> = write_atomically(&t, |tmp| {
            fs::write(tmp, b"partial").unwrap();
            panic!("writer crashed");
        });
    });
    assert!(r.is_err());
    assert!(!target.exists());
    assert!(entries(dir.path()).is_empty());
}

#[test]
fn writer_that_creates_nothing_is_an_error_naming_the_temp() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("out.bin");
    let r: Result<(), IoError> = write_atomically(&target, |_| Ok(()));
    match r {
        Err(IoError::Io { file, .. }) => assert_eq!(file, temp_path_for(&target)),
        other => panic!("expected an Io error, got {other:?}"),
    }
    assert!(!target.exists());
}

#[test]
fn missing_directory_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("no/such/dir/out.bin");
    let r: Result<(), IoError> =
        write_atomically(&target, |tmp| fs::write(tmp, b"x").map_err(|e| IoError::Io { file: tmp.into(), source: e }));
    assert!(r.is_err());
}

#[test]
fn io_error_converts_to_anyhow() {
    fn send_sync<T: Send + Sync + 'static + std::error::Error>() {}
    send_sync::<IoError>();
    let e: anyhow::Error = IoError::Missing { file: "f.h5".into(), object: "/x".into() }.into();
    assert_eq!(e.to_string(), "f.h5: missing /x");
}
