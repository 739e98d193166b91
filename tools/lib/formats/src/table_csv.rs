//! CSV export of a table: one header line of column names, then one line per row.
//!
//! Floats are written in Rust's shortest round-trip form (`0.1`, `1e-300`,
//! `NaN`, `inf`), so parsing the CSV gives back the same bits. Units are not in
//! the CSV (they are in the Parquet metadata and in `docs/formats.md`). Strings
//! containing a comma, quote or line break are quoted, quotes doubled (RFC 4180).

use std::io::{BufWriter, Write};
use std::path::Path;

use crate::table::{ColumnData, Table};
use crate::{write_atomically, IoError};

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
        let io = |e| IoError::io(path, e);
        let file = std::fs::File::create(tmp).map_err(|e| IoError::io(tmp, e))?;
        let mut w = BufWriter::new(file);
        let header: Vec<String> = table.columns.iter().map(|c| quote(&c.name)).collect();
        writeln!(w, "{}", header.join(",")).map_err(io)?;
        let mut line = String::new();
        for r in 0..rows {
            line.clear();
            for (i, d) in table.data.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                line.push_str(&cell(d, r));
            }
            writeln!(w, "{line}").map_err(io)?;
        }
        w.flush().map_err(io)
    })
}

fn cell(d: &ColumnData, r: usize) -> String {
    match d {
        ColumnData::F64(v) => format!("{:?}", v[r]),
        ColumnData::I64(v) => v[r].to_string(),
        ColumnData::U32(v) => v[r].to_string(),
        ColumnData::Bool(v) => v[r].to_string(),
        ColumnData::Utf8(v) => quote(&v[r]),
    }
}

fn quote(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
