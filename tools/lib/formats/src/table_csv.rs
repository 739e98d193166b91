//! CSV export of a table (RFC 4180, written by the `csv` crate): one header line, then one
//! line per row.
//!
//! Each header cell is the column's name followed by its unit in brackets (`eta_r [eta0]`,
//! `strain` for a dimensionless column), so a spreadsheet or `pandas.read_csv` shows the
//! units without further reading. Floats are written in Rust's shortest round-trip form
//! (`0.1`, `1e-300`, `NaN`, `inf`), so parsing the CSV gives back the same bits.

use std::path::Path;

use crate::table::{Column, ColumnData, Table};
use crate::{write_atomically, IoError};

/// The header cell of a column: its name, and its unit in brackets unless dimensionless.
pub fn header_cell(c: &Column) -> String {
    match c.unit.as_str() {
        "" | "1" => c.name.clone(),
        unit => format!("{} [{unit}]", c.name),
    }
}

/// Write `table` to `path` as CSV, atomically.
pub fn write_csv(table: &Table, path: &Path) -> Result<(), IoError> {
    let rows = table.len();
    if let Some(c) = table.data.iter().position(|d| d.len() != rows) {
        return Err(IoError::invalid(
            &table.source,
            &format!("column {}", table.columns[c].name),
            format!("has {} values, the first column {rows}", table.data[c].len()),
        ));
    }
    write_atomically(path, |tmp| {
        let csv_err = |e: csv::Error| match e.into_kind() {
            csv::ErrorKind::Io(e) => IoError::io(path, e),
            other => IoError::invalid(path, "CSV", format!("{other:?}")),
        };
        let mut w = csv::Writer::from_path(tmp).map_err(csv_err)?;
        w.write_record(table.columns.iter().map(header_cell)).map_err(csv_err)?;
        let mut record: Vec<String> = Vec::with_capacity(table.columns.len());
        for r in 0..rows {
            record.clear();
            record.extend(table.data.iter().map(|d| cell(d, r)));
            w.write_record(&record).map_err(csv_err)?;
        }
        w.flush().map_err(|e| IoError::io(path, e))
    })
}

fn cell(d: &ColumnData, r: usize) -> String {
    match d {
        ColumnData::F64(v) => format!("{:?}", v[r]),
        ColumnData::I64(v) => v[r].to_string(),
        ColumnData::U32(v) => v[r].to_string(),
        ColumnData::Bool(v) => v[r].to_string(),
        ColumnData::Utf8(v) => v[r].clone(),
    }
}
