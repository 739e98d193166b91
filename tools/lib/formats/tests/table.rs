//! Parquet tables: round trip with units and provenance, part files readable after
//! a kill, resume with truncation, CSV export.

use std::path::Path;

use oobleck_formats::{parts_dir_for, read_table, write_csv, Column, ColumnData, IoError, Provenance, TableWriter, UnitSystem, Value};

/// The unit system of the test table's columns.
const UNITS: Option<UnitSystem> = Some(UnitSystem::Rate);

fn prov() -> Provenance {
    let mut p = Provenance::new("oobleck-shear", "0.1.0", "[run]\nstrain = 10\n");
    p.seed = Some(42);
    // a fixed creation time: two calls of this fixture must give equal records
    p.created = "2026-01-01T00:00:00Z".into();
    p
}

fn columns() -> Vec<Column> {
    vec![
        Column::i64("step", ""),
        Column::f64("time", "1/gamma_dot"),
        Column::f64("sigma_xy", "eta0 gamma_dot"),
        Column::u32("contacts", ""),
        Column::bool("jammed"),
        Column::utf8("note"),
    ]
}

fn row(i: usize) -> Vec<Value> {
    vec![
        Value::I64(i as i64 * 10 - 5),
        Value::F64(i as f64 / 3.0),
        Value::F64(if i == 2 { f64::NAN } else { 1e-300 * i as f64 - 0.1 }),
        Value::U32(u32::MAX - i as u32),
        Value::Bool(matches!(i % 2, 0)),
        Value::Utf8(format!("row {i}, \"quoted\"")),
    ]
}

fn check_rows(t: &oobleck_formats::Table, n: usize) {
    assert_eq!(t.len(), n);
    for i in 0..n {
        assert_eq!(t.i64("step").unwrap()[i], i as i64 * 10 - 5);
        assert_eq!(t.f64("time").unwrap()[i].to_bits(), (i as f64 / 3.0).to_bits());
        let s = t.f64("sigma_xy").unwrap()[i];
        if i == 2 {
            assert!(s.is_nan());
        } else {
            assert_eq!(s.to_bits(), (1e-300 * i as f64 - 0.1).to_bits());
        }
        assert_eq!(t.u32("contacts").unwrap()[i], u32::MAX - i as u32);
        assert_eq!(t.bool("jammed").unwrap()[i], matches!(i % 2, 0));
        assert_eq!(t.utf8("note").unwrap()[i], format!("row {i}, \"quoted\""));
    }
}

fn write_rows(w: &mut TableWriter, range: std::ops::Range<usize>) {
    for i in range {
        w.push_row(&row(i)).unwrap();
    }
}

#[test]
fn round_trip_with_units_and_provenance() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.parquet");
    let mut w = TableWriter::create(&path, columns(), &prov(), UNITS).unwrap();
    w.set_metadata("oobleck.table", "series");
    write_rows(&mut w, 0..3);
    w.flush().unwrap();
    write_rows(&mut w, 3..7);
    assert_eq!((w.rows_written(), w.rows_buffered()), (3, 4));
    assert_eq!(w.finish().unwrap(), path);
    assert!(!parts_dir_for(&path).exists(), "parts are removed at finish");
    let t = read_table(&path).unwrap();
    check_rows(&t, 7);
    assert_eq!(t.columns, columns());
    assert_eq!(t.unit("time"), Some("1/gamma_dot"));
    assert_eq!(t.provenance().unwrap(), prov());
    assert_eq!(t.meta("oobleck.table"), Some("series"));
    assert_eq!(t.meta("oobleck.units"), Some("rate"));
    assert_eq!(t.meta("oobleck.unit_system"), Some(UnitSystem::Rate.describe().as_str()));
    assert!(t.meta("ARROW:schema").is_none());
}

#[test]
fn rows_of_the_wrong_shape_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.parquet");
    let mut w = TableWriter::create(&path, columns(), &prov(), UNITS).unwrap();
    assert!(w.push_row(&row(0)[..5]).is_err());
    let mut r = row(0);
    r[1] = Value::I64(3);
    let err = w.push_row(&r).unwrap_err();
    assert_eq!(err.object(), Some("column time"));
    assert_eq!(w.rows_buffered(), 0, "a refused row adds nothing");
    assert!(TableWriter::create(&path, vec![Column::f64("a", ""), Column::f64("a", "")], &prov(), UNITS).is_err());
    let t = {
        w.push_row(&row(0)).unwrap();
        w.finish().unwrap();
        read_table(&path).unwrap()
    };
    assert!(matches!(t.f64("step"), Err(IoError::Invalid { .. })), "step is i64");
    assert!(matches!(t.f64("nope"), Err(IoError::Missing { .. })));
}

#[test]
fn dropped_writer_leaves_the_flushed_rows_readable() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.parquet");
    let mut w = TableWriter::create(&path, columns(), &prov(), UNITS).unwrap();
    write_rows(&mut w, 0..2);
    w.flush().unwrap();
    write_rows(&mut w, 2..5);
    w.flush().unwrap();
    write_rows(&mut w, 5..8); // never flushed
    drop(w);
    assert!(!path.exists());
    let parts = parts_dir_for(&path);
    let names: Vec<String> = std::fs::read_dir(&parts).unwrap().map(|e| e.unwrap().file_name().into_string().unwrap()).collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // by the file name, or by the parts directory
    check_rows(&read_table(&path).unwrap(), 5);
    let t = read_table(&parts).unwrap();
    check_rows(&t, 5);
    assert_eq!(t.provenance().unwrap(), prov());
}

#[test]
fn resume_keeps_a_prefix_and_continues() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.parquet");
    let mut w = TableWriter::create(&path, columns(), &prov(), UNITS).unwrap();
    for chunk in [0..3, 3..6, 6..9] {
        write_rows(&mut w, chunk);
        w.flush().unwrap();
    }
    drop(w);
    // the checkpoint was taken after row 4: keep 4 rows (cut inside the second part)
    let mut w = TableWriter::resume(&path, columns(), &prov(), UNITS, 4).unwrap();
    assert_eq!(w.rows_written(), 4);
    write_rows(&mut w, 4..6);
    w.flush().unwrap();
    check_rows(&read_table(&path).unwrap(), 6);
    write_rows(&mut w, 6..7);
    w.finish().unwrap();
    check_rows(&read_table(&path).unwrap(), 7);
    // resuming a finished table, at a part boundary and at zero rows
    let mut w = TableWriter::resume(&path, columns(), &prov(), UNITS, 7).unwrap();
    write_rows(&mut w, 7..8);
    w.finish().unwrap();
    check_rows(&read_table(&path).unwrap(), 8);
    let w = TableWriter::resume(&path, columns(), &prov(), UNITS, 0).unwrap();
    w.finish().unwrap();
    assert_eq!(read_table(&path).unwrap().len(), 0);
    // asking for more rows than there are, or other columns, is an error
    let mut w = TableWriter::create(&path, columns(), &prov(), UNITS).unwrap();
    write_rows(&mut w, 0..2);
    w.flush().unwrap();
    drop(w);
    assert!(TableWriter::resume(&path, columns(), &prov(), UNITS, 3).is_err());
    let mut other = columns();
    other[1].unit = "s".into();
    assert!(TableWriter::resume(&path, other, &prov(), UNITS, 1).is_err());
}

#[test]
fn hidden_temporaries_in_the_parts_directory_are_ignored() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.parquet");
    let mut w = TableWriter::create(&path, columns(), &prov(), UNITS).unwrap();
    write_rows(&mut w, 0..3);
    w.flush().unwrap();
    drop(w);
    // a killed atomic write leaves a hidden, incomplete temporary
    std::fs::write(parts_dir_for(&path).join(".part-000002.parquet.123.tmp"), b"PAR1 garbage").unwrap();
    check_rows(&read_table(&path).unwrap(), 3);
}

#[test]
fn corrupt_and_missing_tables_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("none.parquet");
    assert!(matches!(read_table(&missing), Err(IoError::Io { .. })));
    let text = dir.path().join("text.parquet");
    std::fs::write(&text, "time,step\n1,2\n").unwrap();
    let err = read_table(&text).unwrap_err();
    assert!(matches!(err, IoError::Parquet { .. }), "{err:?}");
    assert!(err.to_string().contains("text.parquet"));
    // a file without its footer (what a killed single-file writer would leave)
    let good = dir.path().join("good.parquet");
    let mut w = TableWriter::create(&good, columns(), &prov(), UNITS).unwrap();
    write_rows(&mut w, 0..50);
    w.finish().unwrap();
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.path().join("cut.parquet");
    std::fs::write(&cut, &bytes[..bytes.len() - 20]).unwrap();
    assert!(read_table(&cut).is_err());
    let empty = dir.path().join("empty.parts");
    std::fs::create_dir(&empty).unwrap();
    assert!(read_table(&empty).is_err());
}

#[test]
fn csv_export_round_trips_floats() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.parquet");
    let mut w = TableWriter::create(&path, columns(), &prov(), UNITS).unwrap();
    write_rows(&mut w, 0..4);
    w.finish().unwrap();
    let t = read_table(&path).unwrap();
    let csv = dir.path().join("series.csv");
    write_csv(&t, &csv).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "step,time [1/gamma_dot],sigma_xy [eta0 gamma_dot],contacts,jammed,note", "units in the header");
    assert_eq!(lines.len(), 5);
    assert_eq!(lines[1], format!("-5,0.0,-0.1,{},true,\"row 0, \"\"quoted\"\"\"", u32::MAX));
    assert!(lines[3].contains(",NaN,"), "{}", lines[3]);
    let time: Vec<f64> = lines[1..].iter().map(|l| l.split(',').nth(1).unwrap().parse().unwrap()).collect();
    let ColumnData::F64(orig) = t.data_of("time").unwrap() else { panic!() };
    assert_eq!(time.iter().map(|x| x.to_bits()).collect::<Vec<_>>(), orig.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
}

/// Child half of `killed_writer_leaves_readable_parts`: does nothing unless run by it.
#[test]
#[ignore = "run by killed_writer_leaves_readable_parts in a child process"]
fn child_table_writer_then_abort() {
    let Ok(path) = std::env::var("OOBLECK_IO_TEST_TABLE") else {
        return;
    };
    let mut w = TableWriter::create(Path::new(&path), columns(), &prov(), UNITS).unwrap();
    write_rows(&mut w, 0..3);
    w.flush().unwrap();
    write_rows(&mut w, 3..6);
    w.flush().unwrap();
    write_rows(&mut w, 6..9);
    std::process::abort();
}

#[test]
fn killed_writer_leaves_readable_parts() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.parquet");
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "child_table_writer_then_abort", "--include-ignored", "--test-threads=1"])
        .env("OOBLECK_IO_TEST_TABLE", &path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(!status.success(), "the child should have aborted");
    check_rows(&read_table(&path).unwrap(), 6);
}
