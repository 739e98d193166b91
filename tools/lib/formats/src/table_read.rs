//! Reading tables back: a single Parquet file, or the parts directory of a table
//! whose writer has not finished (a running or killed run).

use std::fs;
use std::path::{Path, PathBuf};

use arrow_array::{Array, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray, UInt32Array};
use arrow_schema::SchemaRef;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

use crate::table::{check_same_schema, Column, ColumnData, ColumnType, Table, UNIT_KEY};
use crate::IoError;

/// The parts directory of a table file: `out/series.parquet` -> `out/series.parts`.
pub fn parts_dir_for(path: &Path) -> PathBuf {
    path.with_extension("parts")
}

/// The part files `part-NNNNNN.parquet` of a parts directory, by increasing number.
/// Hidden temporary files and anything else are ignored.
pub(crate) fn list_parts(dir: &Path) -> Result<Vec<(u64, PathBuf)>, IoError> {
    let mut parts = Vec::new();
    for entry in fs::read_dir(dir).map_err(|e| IoError::io(dir, e))? {
        let entry = entry.map_err(|e| IoError::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        let number = name
            .strip_prefix("part-")
            .and_then(|r| r.strip_suffix(".parquet"))
            .filter(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|d| d.parse::<u64>().ok());
        if let Some(n) = number {
            parts.push((n, entry.path()));
        }
    }
    parts.sort();
    Ok(parts)
}

fn builder(file: &Path) -> Result<ParquetRecordBatchReaderBuilder<fs::File>, IoError> {
    let f = fs::File::open(file).map_err(|e| IoError::io(file, e))?;
    ParquetRecordBatchReaderBuilder::try_new(f).map_err(|source| IoError::Parquet { file: file.to_path_buf(), source })
}

fn key_values(b: &ParquetRecordBatchReaderBuilder<fs::File>) -> Vec<(String, String)> {
    b.metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| kv.iter().filter(|e| e.key != "ARROW:schema").map(|e| (e.key.clone(), e.value.clone().unwrap_or_default())).collect())
        .unwrap_or_default()
}

/// Schema and row count of a Parquet file, from its footer only.
pub(crate) fn part_rows(file: &Path) -> Result<(SchemaRef, usize), IoError> {
    let b = builder(file)?;
    let rows = b.metadata().file_metadata().num_rows();
    let rows = usize::try_from(rows).map_err(|_| IoError::invalid(file, "footer", format!("row count {rows}")))?;
    Ok((b.schema().clone(), rows))
}

/// Schema, record batches and key-value metadata of a Parquet file.
pub(crate) type Contents = (SchemaRef, Vec<RecordBatch>, Vec<(String, String)>);

/// Schema, record batches and key-value metadata (without `ARROW:schema`) of a Parquet file.
pub(crate) fn read_parquet_batches(file: &Path) -> Result<Contents, IoError> {
    let b = builder(file)?;
    let schema = b.schema().clone();
    let kv = key_values(&b);
    let reader = b.build().map_err(|source| IoError::Parquet { file: file.to_path_buf(), source })?;
    let mut batches = Vec::new();
    for batch in reader {
        batches.push(batch.map_err(|source| IoError::Arrow { file: file.to_path_buf(), source })?);
    }
    Ok((schema, batches, kv))
}

/// Read a table: `path` may be the table file, its parts directory, or the table
/// file's name when only the parts directory exists (the run has not finished).
/// The single file is preferred when both exist.
pub fn read_table(path: &Path) -> Result<Table, IoError> {
    let files: Vec<PathBuf> = if path.is_file() {
        vec![path.to_path_buf()]
    } else {
        let dir = if path.is_dir() { path.to_path_buf() } else { parts_dir_for(path) };
        if !dir.is_dir() {
            let e = std::io::Error::new(std::io::ErrorKind::NotFound, "neither the table file nor its parts directory exists");
            return Err(IoError::io(path, e));
        }
        list_parts(&dir)?.into_iter().map(|(_, p)| p).collect()
    };
    let Some((first, rest)) = files.split_first() else {
        return Err(IoError::invalid(path, "parts", "the parts directory holds no part file"));
    };
    let (schema, batches, metadata) = read_parquet_batches(first)?;
    let columns = columns_of(first, &schema)?;
    let data = columns.iter().map(|c| ColumnData::empty(c.ty)).collect();
    let mut table = Table { source: path.to_path_buf(), columns, data, metadata };
    append_batches(first, &mut table, &batches)?;
    for file in rest {
        let (s, b, _) = read_parquet_batches(file)?;
        check_same_schema(file, &schema, &s)?;
        append_batches(file, &mut table, &b)?;
    }
    Ok(table)
}

/// Column descriptions of a schema; unsupported types are an error naming the column.
fn columns_of(file: &Path, schema: &SchemaRef) -> Result<Vec<Column>, IoError> {
    schema
        .fields()
        .iter()
        .map(|f| match ColumnType::from_arrow(f.data_type()) {
            Some(ty) => Ok(Column { name: f.name().clone(), ty, unit: f.metadata().get(UNIT_KEY).cloned().unwrap_or_default() }),
            None => Err(IoError::invalid(file, &format!("column {}", f.name()), format!("has unsupported type {}", f.data_type()))),
        })
        .collect()
}

fn append_batches(file: &Path, table: &mut Table, batches: &[RecordBatch]) -> Result<(), IoError> {
    for batch in batches {
        for (i, data) in table.data.iter_mut().enumerate() {
            append(file, &table.columns[i].name, data, batch.column(i).as_ref())?;
        }
    }
    Ok(())
}

/// Append the values of an Arrow array to column data of the same type.
fn append(file: &Path, name: &str, data: &mut ColumnData, array: &dyn Array) -> Result<(), IoError> {
    let bad = |reason: &str| IoError::invalid(file, &format!("column {name}"), reason);
    if array.null_count() > 0 {
        return Err(bad("has missing (null) values"));
    }
    let any = array.as_any();
    let ok = match data {
        ColumnData::F64(v) => any.downcast_ref::<Float64Array>().map(|a| v.extend(a.values().iter())),
        ColumnData::I64(v) => any.downcast_ref::<Int64Array>().map(|a| v.extend(a.values().iter())),
        ColumnData::U32(v) => any.downcast_ref::<UInt32Array>().map(|a| v.extend(a.values().iter())),
        ColumnData::Bool(v) => any.downcast_ref::<BooleanArray>().map(|a| v.extend(a.values().iter())),
        ColumnData::Utf8(v) => any.downcast_ref::<StringArray>().map(|a| v.extend(a.iter().map(|s| s.unwrap_or("").to_string()))),
    };
    ok.ok_or_else(|| bad("has an unexpected Arrow type"))
}

/// The part files of a table that has no single file yet: `path` is the parts
/// directory or the table file's name. Used to hash the inputs of an analysis.
pub fn list_parts_of(path: &Path) -> Result<Vec<PathBuf>, IoError> {
    let dir = if path.is_dir() { path.to_path_buf() } else { parts_dir_for(path) };
    Ok(list_parts(&dir)?.into_iter().map(|(_, p)| p).collect())
}
