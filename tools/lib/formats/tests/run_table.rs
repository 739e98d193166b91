//! The typed readers of the run tables: rows written with the table writer come back equal,
//! from the part files of an unfinished table and from the finished file; a table missing a
//! column, or holding it with another type, is an error naming the file and the column. The
//! unit system comes back from `oobleck.units`; a table without it is in rate units.

use oobleck_formats::schema::{
    interaction_columns, series_columns, Cell, InteractionColumn, InteractionRow, RunRow, SeriesColumn, SeriesRow,
};
use oobleck_formats::{parts_dir_for, read_interactions, read_series, Column, IoError, Provenance, TableWriter, UnitSystem, Value};
use std::path::Path;

/// Row `k` with a distinct value in every column.
fn distinct<R: RunRow>(k: usize) -> R {
    let mut row = R::default();
    for (n, c) in R::columns().into_iter().enumerate() {
        let x = (1000 * k + n) as u32;
        match row.cell(c) {
            Cell::F64(v) => *v = f64::from(x) + 0.25,
            Cell::I64(v) => *v = -i64::from(x),
            Cell::U32(v) => *v = x,
        }
    }
    row
}

fn provenance() -> Provenance {
    Provenance::new("test", "0", "")
}

/// Write `rows` to `path` in the unit system `units` (no `oobleck.units` when `None`),
/// flushing after every two rows; finish only when asked.
fn write_in(path: &Path, columns: Vec<Column>, units: Option<UnitSystem>, rows: &[Vec<Value>], finish: bool) {
    let mut w = TableWriter::create(path, columns, &provenance(), units).unwrap();
    for (k, r) in rows.iter().enumerate() {
        w.push_row(r).unwrap();
        if k % 2 == 1 {
            w.flush().unwrap();
        }
    }
    if finish {
        w.finish().unwrap();
    } else {
        w.flush().unwrap();
    }
}

/// [`write_in`] in rate units.
fn write(path: &Path, columns: Vec<Column>, rows: &[Vec<Value>], finish: bool) {
    write_in(path, columns, Some(UnitSystem::Rate), rows, finish)
}

#[test]
fn series_rows_round_trip_through_parts_and_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("series.parquet");
    let rows: Vec<SeriesRow> = (0..5).map(distinct).collect();
    let values: Vec<Vec<Value>> = rows.iter().map(SeriesRow::values).collect();
    let cl = Some(UnitSystem::CriticalLoad);
    write_in(&path, series_columns(UnitSystem::CriticalLoad), cl, &values, false);
    assert!(!path.exists() && parts_dir_for(&path).is_dir(), "an unfinished table is part files only");
    let s = read_series(&path).unwrap();
    assert_eq!(s.rows, rows, "read from the part files");
    assert_eq!(s.units(), UnitSystem::CriticalLoad);
    assert_eq!(s.unit(SeriesColumn::Kn), "F_CL/a");
    assert_eq!(s.unit(SeriesColumn::ETA_R), "eta0");
    assert_eq!(s.provenance().unwrap().tool, "test");
    assert_eq!(s.column(|r| r.steps), rows.iter().map(|r| r.steps).collect::<Vec<_>>());
    write_in(&path, series_columns(UnitSystem::CriticalLoad), cl, &values, true);
    assert!(path.is_file() && !parts_dir_for(&path).exists());
    assert_eq!(read_series(&path).unwrap().rows, rows, "read from the finished file");
}

#[test]
fn interaction_rows_round_trip_through_parts_and_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("interactions.parquet");
    let rows: Vec<InteractionRow> = (0..7).map(distinct).collect();
    let values: Vec<Vec<Value>> = rows.iter().map(InteractionRow::values).collect();
    write(&path, interaction_columns(UnitSystem::Rate), &values, false);
    let t = read_interactions(&parts_dir_for(&path)).unwrap();
    assert_eq!(t.rows, rows, "read from the parts directory");
    assert_eq!(t.unit(InteractionColumn::FContactNormal), "F0");
    write(&path, interaction_columns(UnitSystem::Rate), &values, true);
    assert_eq!(read_interactions(&path).unwrap().rows, rows, "read from the finished file");
    let empty = dir.path().join("empty.parquet");
    write(&empty, interaction_columns(UnitSystem::Rate), &[], true);
    assert!(read_interactions(&empty).unwrap().is_empty());
}

#[test]
fn a_missing_or_mistyped_column_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let row: SeriesRow = distinct(0);
    let drop = SeriesColumn::Kt.name();
    let (columns, values): (Vec<Column>, Vec<Value>) = row.fields(UnitSystem::Rate).into_iter().filter(|(c, _)| c.name != drop).unzip();
    let path = dir.path().join("series.parquet");
    write(&path, columns, &[values], true);
    let e = read_series(&path).unwrap_err();
    assert!(matches!(&e, IoError::Missing { object, .. } if object == "column kt"), "{e:?}");
    let text = e.to_string();
    assert!(text.contains("series.parquet") && text.contains("kt"), "{text}");

    let steps = SeriesColumn::Steps.name();
    let (columns, values): (Vec<Column>, Vec<Value>) = row
        .fields(UnitSystem::Rate)
        .into_iter()
        .map(|(c, v)| if c.name == steps { (Column::f64(c.name, c.unit), Value::F64(1.0)) } else { (c, v) })
        .unzip();
    let typed = dir.path().join("typed.parquet");
    write(&typed, columns, &[values], true);
    let text = read_series(&typed).unwrap_err().to_string();
    assert!(text.contains("typed.parquet") && text.contains("column steps") && text.contains("expected I64"), "{text}");

    let text = read_interactions(&path).unwrap_err().to_string();
    assert!(text.contains("series.parquet") && text.contains("column frame"), "a series is no interactions table: {text}");
}

/// The unit system of a run table: `oobleck.units` as written, rate units when the key is
/// absent (the format before tables named their system), an error naming the file and the
/// key when it names no system.
#[test]
fn the_unit_system_is_read_from_the_table() {
    let dir = tempfile::tempdir().unwrap();
    let values: Vec<Vec<Value>> = (0..2).map(|k| distinct::<InteractionRow>(k).values()).collect();
    for u in UnitSystem::ALL {
        let path = dir.path().join(format!("{}.parquet", u.key()));
        write_in(&path, interaction_columns(u), Some(u), &values, true);
        let t = read_interactions(&path).unwrap();
        assert_eq!(t.units(), u);
        assert_eq!(t.unit(InteractionColumn::FRepulsion), u.force_unit());
        let table = oobleck_formats::read_table(&path).unwrap();
        assert_eq!(table.unit_system().unwrap(), Some(u));
        assert_eq!(table.meta(oobleck_formats::UNITS_KEY), Some(u.key()));
        assert_eq!(table.meta(oobleck_formats::UNIT_SYSTEM_KEY), Some(u.describe().as_str()));
    }
    let old = dir.path().join("old.parquet");
    write_in(&old, interaction_columns(UnitSystem::Rate), None, &values, true);
    assert_eq!(read_interactions(&old).unwrap().units(), UnitSystem::Rate);
    let table = oobleck_formats::read_table(&old).unwrap();
    assert_eq!(table.unit_system().unwrap(), None);
    assert_eq!(table.meta(oobleck_formats::UNIT_SYSTEM_KEY), Some(oobleck_formats::units::LENGTHS_ONLY));

    let bad = dir.path().join("bad.parquet");
    let mut w = TableWriter::create(&bad, interaction_columns(UnitSystem::Rate), &provenance(), Some(UnitSystem::Rate)).unwrap();
    w.set_metadata(oobleck_formats::UNITS_KEY, "F0");
    w.push_row(&values[0]).unwrap();
    w.finish().unwrap();
    let text = read_interactions(&bad).unwrap_err().to_string();
    assert!(text.contains("bad.parquet") && text.contains("oobleck.units") && text.contains("\"F0\""), "{text}");
}
