//! Column tables in Parquet (`series.parquet`, `interactions.parquet`), crash-safe.
//!
//! A table has named, typed columns, each with a unit string stored in the Arrow
//! field metadata under the key `unit`; the file key-value metadata carries the
//! provenance (`oobleck.*`) and the unit system of the numbers: `oobleck.units`, the key
//! of the [`UnitSystem`] (absent for a table of lengths and dimensionless numbers only),
//! and `oobleck.unit_system`, its description ([`UnitSystem::describe`], or
//! [`LENGTHS_ONLY`]).
//!
//! Crash safety with part files: a Parquet file is unreadable until its footer
//! is written, so rows pushed with [`TableWriter::push_row`] are buffered and each
//! [`TableWriter::flush`] writes them as one complete small file
//! `<stem>.parts/part-NNNNNN.parquet` (atomically: hidden temporary name, fsync,
//! rename). At any moment the data up to the last flush can be read, e.g. with
//! `pyarrow.parquet.read_table("series.parts")`. [`TableWriter::finish`] joins the
//! parts, in order, into `<stem>.parquet` (atomically) and then removes the parts
//! directory. Readers ([`crate::read_table`]) take the single file when it exists
//! and the parts directory otherwise.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray, UInt32Array};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use crate::provenance::Provenance;
use crate::table_read::{list_parts, part_rows, parts_dir_for, read_parquet_batches};
use crate::units::{UnitSystem, LENGTHS_ONLY};
use crate::{write_atomically, IoError};

/// Metadata key of the unit system's key ([`UnitSystem::key`]) of a table whose numbers
/// are in a unit system.
pub const UNITS_KEY: &str = "oobleck.units";

/// Metadata key of the description of the unit system ([`UnitSystem::describe`], or
/// [`LENGTHS_ONLY`] for a table of lengths and dimensionless numbers only).
pub const UNIT_SYSTEM_KEY: &str = "oobleck.unit_system";

/// The metadata that states the unit system of a table: `units` is the system of its
/// numbers, `None` when they are lengths (in `a`) and dimensionless numbers only.
pub fn unit_metadata(units: Option<UnitSystem>) -> Vec<(String, String)> {
    match units {
        Some(u) => vec![(UNITS_KEY.to_string(), u.key().to_string()), (UNIT_SYSTEM_KEY.to_string(), u.describe())],
        None => vec![(UNIT_SYSTEM_KEY.to_string(), LENGTHS_ONLY.to_string())],
    }
}

/// Metadata key of the unit of a column (Arrow field metadata).
pub const UNIT_KEY: &str = "unit";

/// Type of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnType {
    /// 64-bit float.
    F64,
    /// 64-bit signed integer.
    I64,
    /// 32-bit unsigned integer.
    U32,
    /// Boolean.
    Bool,
    /// UTF-8 string.
    Utf8,
}

impl ColumnType {
    pub(crate) fn arrow(self) -> DataType {
        match self {
            ColumnType::F64 => DataType::Float64,
            ColumnType::I64 => DataType::Int64,
            ColumnType::U32 => DataType::UInt32,
            ColumnType::Bool => DataType::Boolean,
            ColumnType::Utf8 => DataType::Utf8,
        }
    }

    pub(crate) fn from_arrow(t: &DataType) -> Option<Self> {
        Some(match t {
            DataType::Float64 => ColumnType::F64,
            DataType::Int64 => ColumnType::I64,
            DataType::UInt32 => ColumnType::U32,
            DataType::Boolean => ColumnType::Bool,
            DataType::Utf8 => ColumnType::Utf8,
            _ => return None,
        })
    }
}

/// A named, typed column with its unit (`""` when dimensionless or not applicable).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    /// Column name.
    pub name: String,
    /// Value type.
    pub ty: ColumnType,
    /// Unit, e.g. `"a"`, `"1/gamma_dot"`, `"F0"`.
    pub unit: String,
}

impl Column {
    /// A column of the given type.
    pub fn new(name: impl Into<String>, ty: ColumnType, unit: impl Into<String>) -> Self {
        Column { name: name.into(), ty, unit: unit.into() }
    }
    /// An f64 column.
    pub fn f64(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self::new(name, ColumnType::F64, unit)
    }
    /// An i64 column.
    pub fn i64(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self::new(name, ColumnType::I64, unit)
    }
    /// A u32 column.
    pub fn u32(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self::new(name, ColumnType::U32, unit)
    }
    /// A boolean column (no unit).
    pub fn bool(name: impl Into<String>) -> Self {
        Self::new(name, ColumnType::Bool, "")
    }
    /// A string column (no unit).
    pub fn utf8(name: impl Into<String>) -> Self {
        Self::new(name, ColumnType::Utf8, "")
    }
}

/// One cell of a row.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// For an F64 column.
    F64(f64),
    /// For an I64 column.
    I64(i64),
    /// For a U32 column.
    U32(u32),
    /// For a Bool column.
    Bool(bool),
    /// For a Utf8 column.
    Utf8(String),
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::F64(v)
    }
}
impl From<i64> for Value {
    fn from(v: i64) -> Self {
        Value::I64(v)
    }
}
impl From<u32> for Value {
    fn from(v: u32) -> Self {
        Value::U32(v)
    }
}
impl From<bool> for Value {
    fn from(v: bool) -> Self {
        Value::Bool(v)
    }
}
impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::Utf8(v)
    }
}
impl From<&str> for Value {
    fn from(v: &str) -> Self {
        Value::Utf8(v.to_string())
    }
}

/// The values of one column.
#[derive(Clone, Debug, PartialEq)]
pub enum ColumnData {
    /// f64 values.
    F64(Vec<f64>),
    /// i64 values.
    I64(Vec<i64>),
    /// u32 values.
    U32(Vec<u32>),
    /// Booleans.
    Bool(Vec<bool>),
    /// Strings.
    Utf8(Vec<String>),
}

impl ColumnData {
    /// Empty data of a type.
    pub fn empty(ty: ColumnType) -> Self {
        match ty {
            ColumnType::F64 => ColumnData::F64(Vec::new()),
            ColumnType::I64 => ColumnData::I64(Vec::new()),
            ColumnType::U32 => ColumnData::U32(Vec::new()),
            ColumnType::Bool => ColumnData::Bool(Vec::new()),
            ColumnType::Utf8 => ColumnData::Utf8(Vec::new()),
        }
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            ColumnData::F64(v) => v.len(),
            ColumnData::I64(v) => v.len(),
            ColumnData::U32(v) => v.len(),
            ColumnData::Bool(v) => v.len(),
            ColumnData::Utf8(v) => v.len(),
        }
    }

    /// True when there is no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Append a value of the matching type; gives the value back otherwise.
    fn push(&mut self, v: &Value) -> bool {
        match (self, v) {
            (ColumnData::F64(c), Value::F64(x)) => c.push(*x),
            (ColumnData::I64(c), Value::I64(x)) => c.push(*x),
            (ColumnData::U32(c), Value::U32(x)) => c.push(*x),
            (ColumnData::Bool(c), Value::Bool(x)) => c.push(*x),
            (ColumnData::Utf8(c), Value::Utf8(x)) => c.push(x.clone()),
            _ => return false,
        }
        true
    }

    /// Remove all values, keeping the type.
    fn clear(&mut self) {
        match self {
            ColumnData::F64(v) => v.clear(),
            ColumnData::I64(v) => v.clear(),
            ColumnData::U32(v) => v.clear(),
            ColumnData::Bool(v) => v.clear(),
            ColumnData::Utf8(v) => v.clear(),
        }
    }

    fn to_arrow(&self) -> ArrayRef {
        match self {
            ColumnData::F64(v) => Arc::new(Float64Array::from(v.clone())),
            ColumnData::I64(v) => Arc::new(Int64Array::from(v.clone())),
            ColumnData::U32(v) => Arc::new(UInt32Array::from(v.clone())),
            ColumnData::Bool(v) => Arc::new(BooleanArray::from(v.clone())),
            ColumnData::Utf8(v) => Arc::new(StringArray::from(v.clone())),
        }
    }
}

/// A whole table in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// Where it was read from (for error messages; empty for tables built in memory).
    pub source: PathBuf,
    /// The columns, in order.
    pub columns: Vec<Column>,
    /// The values of each column, same order and equal lengths.
    pub data: Vec<ColumnData>,
    /// File key-value metadata (provenance, unit system).
    pub metadata: Vec<(String, String)>,
}

macro_rules! typed_column {
    ($fn:ident, $variant:ident, $t:ty) => {
        /// The values of the named column, which must have this type.
        pub fn $fn(&self, name: &str) -> Result<&[$t], IoError> {
            match self.data_of(name)? {
                ColumnData::$variant(v) => Ok(v),
                _ => Err(IoError::invalid(&self.source, &format!("column {name}"), concat!("is not of type ", stringify!($t)))),
            }
        }
    };
}

impl Table {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.data.first().map_or(0, ColumnData::len)
    }

    /// True when there is no row.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The column description of `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// The unit of column `name`.
    pub fn unit(&self, name: &str) -> Option<&str> {
        self.column(name).map(|c| c.unit.as_str())
    }

    /// The values of column `name`, of any type.
    pub fn data_of(&self, name: &str) -> Result<&ColumnData, IoError> {
        match self.columns.iter().position(|c| c.name == name) {
            Some(i) => Ok(&self.data[i]),
            None => Err(IoError::Missing { file: self.source.clone(), object: format!("column {name}") }),
        }
    }

    typed_column!(f64, F64, f64);
    typed_column!(i64, I64, i64);
    typed_column!(u32, U32, u32);
    typed_column!(bool, Bool, bool);
    typed_column!(utf8, Utf8, String);

    /// A metadata value.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.metadata.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// The provenance stored in the metadata.
    pub fn provenance(&self) -> Result<Provenance, IoError> {
        Provenance::from_key_values(self.metadata.iter().map(|(k, v)| (k, v)))
            .map_err(|source| IoError::Provenance { file: self.source.clone(), source })
    }

    /// The unit system named by `oobleck.units`; `None` when the key is absent (a table of
    /// lengths and dimensionless numbers, or one written before tables named their system).
    pub fn unit_system(&self) -> Result<Option<UnitSystem>, IoError> {
        units_of(&self.source, &self.metadata)
    }
}

/// The unit system named by `oobleck.units` in `metadata` (of `file`), `None` when absent;
/// a key that names no system is an error.
pub(crate) fn units_of(file: &Path, metadata: &[(String, String)]) -> Result<Option<UnitSystem>, IoError> {
    match metadata.iter().find(|(k, _)| k == UNITS_KEY) {
        None => Ok(None),
        Some((_, v)) => UnitSystem::from_key(v).map(Some).ok_or_else(|| {
            let known: Vec<&str> = UnitSystem::ALL.iter().map(|u| u.key()).collect();
            IoError::invalid(file, UNITS_KEY, format!("{v:?} is not a unit system (one of {})", known.join(", ")))
        }),
    }
}

/// The Arrow schema of a list of columns (units in the field metadata).
pub(crate) fn arrow_schema(columns: &[Column]) -> SchemaRef {
    let fields: Vec<Field> = columns
        .iter()
        .map(|c| Field::new(&c.name, c.ty.arrow(), false).with_metadata(HashMap::from([(UNIT_KEY.to_string(), c.unit.clone())])))
        .collect();
    Arc::new(Schema::new(fields))
}

/// Writes a table as part files, then as one file at [`finish`](TableWriter::finish).
pub struct TableWriter {
    path: PathBuf,
    parts: PathBuf,
    columns: Vec<Column>,
    schema: SchemaRef,
    buffer: Vec<ColumnData>,
    metadata: Vec<(String, String)>,
    next_part: u64,
    rows_written: usize,
}

impl TableWriter {
    /// Start a new table at `path` (e.g. `out/series.parquet`), replacing any earlier
    /// `path` and `<stem>.parts` directory. Nothing is written before the first flush.
    /// `units` is the unit system of the numbers, `None` for a table of lengths and
    /// dimensionless numbers only (see [`unit_metadata`]).
    pub fn create(path: &Path, columns: Vec<Column>, provenance: &Provenance, units: Option<UnitSystem>) -> Result<Self, IoError> {
        check_columns(path, &columns)?;
        let parts = parts_dir_for(path);
        remove_if_exists(path)?;
        if parts.exists() {
            fs::remove_dir_all(&parts).map_err(|e| IoError::io(&parts, e))?;
        }
        Ok(Self::new(path, parts, columns, provenance, units, 1, 0))
    }

    /// Continue a table after a resume, keeping only its first `keep_rows` rows.
    ///
    /// Works on a finished file (moved back into a parts directory) or on the parts
    /// of a killed run. The columns must be the same as the table's (names, types,
    /// units). Asking to keep more rows than the table has is an error. `units` as in
    /// [`TableWriter::create`].
    pub fn resume(
        path: &Path,
        columns: Vec<Column>,
        provenance: &Provenance,
        units: Option<UnitSystem>,
        keep_rows: usize,
    ) -> Result<Self, IoError> {
        check_columns(path, &columns)?;
        let parts = parts_dir_for(path);
        if path.is_file() {
            // A finished table is complete: any parts left beside it are stale.
            if parts.exists() {
                fs::remove_dir_all(&parts).map_err(|e| IoError::io(&parts, e))?;
            }
            fs::create_dir_all(&parts).map_err(|e| IoError::io(&parts, e))?;
            let first = parts.join(part_name(1));
            fs::rename(path, &first).map_err(|e| IoError::io(path, e))?;
        }
        let existing = if parts.is_dir() { list_parts(&parts)? } else { Vec::new() };
        let schema = arrow_schema(&columns);
        // Plan from the footers: parts kept whole, at most one cut short, the rest dropped.
        let mut kept = 0usize;
        let mut next = 1u64;
        let mut cut: Option<(PathBuf, usize)> = None;
        let mut dropped = Vec::new();
        for (number, file) in &existing {
            let (file_schema, rows) = part_rows(file)?;
            check_same_schema(file, &schema, &file_schema)?;
            if kept == keep_rows {
                dropped.push(file.clone());
            } else {
                if kept + rows > keep_rows {
                    cut = Some((file.clone(), keep_rows - kept));
                    kept = keep_rows;
                } else {
                    kept += rows;
                }
                next = number + 1;
            }
        }
        if kept < keep_rows {
            return Err(IoError::invalid(path, "rows", format!("cannot keep {keep_rows} rows: the table has only {kept}")));
        }
        // Drop from the end first, so an interrupted resume always leaves a prefix of the table.
        for file in dropped.iter().rev() {
            fs::remove_file(file).map_err(|e| IoError::io(file, e))?;
        }
        if let Some((file, take)) = cut {
            let (_, batches, metadata) = read_parquet_batches(&file)?;
            let mut left = take;
            let mut head = Vec::new();
            for b in batches {
                let n = b.num_rows().min(left);
                if n > 0 {
                    head.push(b.slice(0, n));
                }
                left -= n;
            }
            write_atomically(&file, |tmp| write_parquet(tmp, &file, &schema, &head, &metadata))?;
        }
        Ok(Self::new(path, parts, columns, provenance, units, next, kept))
    }

    fn new(
        path: &Path,
        parts: PathBuf,
        columns: Vec<Column>,
        provenance: &Provenance,
        units: Option<UnitSystem>,
        next_part: u64,
        rows_written: usize,
    ) -> Self {
        let mut metadata = provenance.to_key_values();
        metadata.extend(unit_metadata(units));
        TableWriter {
            path: path.to_path_buf(),
            parts,
            schema: arrow_schema(&columns),
            buffer: columns.iter().map(|c| ColumnData::empty(c.ty)).collect(),
            columns,
            metadata,
            next_part,
            rows_written,
        }
    }

    /// Add a key-value to the file metadata of the parts written from now on and of the final file.
    pub fn set_metadata(&mut self, key: impl Into<String>, value: impl Into<String>) {
        let key = key.into();
        self.metadata.retain(|(k, _)| *k != key);
        self.metadata.push((key, value.into()));
    }

    /// The columns.
    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    /// Rows pushed but not yet flushed.
    pub fn rows_buffered(&self) -> usize {
        self.buffer.first().map_or(0, ColumnData::len)
    }

    /// Rows already on disk.
    pub fn rows_written(&self) -> usize {
        self.rows_written
    }

    /// Buffer one row; its values must match the columns in number and type.
    pub fn push_row(&mut self, row: &[Value]) -> Result<(), IoError> {
        if row.len() != self.columns.len() {
            return Err(IoError::invalid(&self.path, "row", format!("has {} values for {} columns", row.len(), self.columns.len())));
        }
        if let Some(i) = (0..row.len()).find(|&i| !type_matches(self.columns[i].ty, &row[i])) {
            return Err(IoError::invalid(
                &self.path,
                &format!("column {}", self.columns[i].name),
                format!("value {:?} does not match type {:?}", row[i], self.columns[i].ty),
            ));
        }
        for (c, v) in self.buffer.iter_mut().zip(row) {
            c.push(v);
        }
        Ok(())
    }

    /// Write the buffered rows as the next part file (atomically); no-op when none are buffered.
    pub fn flush(&mut self) -> Result<(), IoError> {
        let rows = self.rows_buffered();
        if rows == 0 {
            return Ok(());
        }
        fs::create_dir_all(&self.parts).map_err(|e| IoError::io(&self.parts, e))?;
        let batch = self.batch()?;
        let file = self.parts.join(part_name(self.next_part));
        write_part_file(&file, &self.schema, &batch, &self.metadata)?;
        self.next_part += 1;
        self.rows_written += rows;
        self.buffer.iter_mut().for_each(ColumnData::clear);
        Ok(())
    }

    /// Flush, join all parts into the single file (atomically) and remove the parts directory.
    pub fn finish(mut self) -> Result<PathBuf, IoError> {
        self.flush()?;
        let parts = if self.parts.is_dir() { list_parts(&self.parts)? } else { Vec::new() };
        let mut batches = Vec::new();
        for (_, file) in &parts {
            let (file_schema, b, _) = read_parquet_batches(file)?;
            check_same_schema(file, &self.schema, &file_schema)?;
            batches.extend(b);
        }
        let path = self.path.clone();
        write_atomically(&path, |tmp| write_parquet(tmp, &path, &self.schema, &batches, &self.metadata))?;
        if self.parts.exists() {
            fs::remove_dir_all(&self.parts).map_err(|e| IoError::io(&self.parts, e))?;
        }
        Ok(path)
    }

    fn batch(&self) -> Result<RecordBatch, IoError> {
        let arrays: Vec<ArrayRef> = self.buffer.iter().map(ColumnData::to_arrow).collect();
        RecordBatch::try_new(self.schema.clone(), arrays).map_err(|source| IoError::Arrow { file: self.path.clone(), source })
    }
}

fn type_matches(ty: ColumnType, v: &Value) -> bool {
    matches!(
        (ty, v),
        (ColumnType::F64, Value::F64(_))
            | (ColumnType::I64, Value::I64(_))
            | (ColumnType::U32, Value::U32(_))
            | (ColumnType::Bool, Value::Bool(_))
            | (ColumnType::Utf8, Value::Utf8(_))
    )
}

/// `part-NNNNNN.parquet`.
pub(crate) fn part_name(n: u64) -> String {
    format!("part-{n:06}.parquet")
}

fn check_columns(path: &Path, columns: &[Column]) -> Result<(), IoError> {
    if columns.is_empty() {
        return Err(IoError::invalid(path, "columns", "a table needs at least one column"));
    }
    for (i, c) in columns.iter().enumerate() {
        if columns[..i].iter().any(|d| d.name == c.name) {
            return Err(IoError::invalid(path, &format!("column {}", c.name), "appears twice"));
        }
    }
    Ok(())
}

fn remove_if_exists(path: &Path) -> Result<(), IoError> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(IoError::io(path, e)),
        _ => Ok(()),
    }
}

/// Names, types and units must agree.
pub(crate) fn check_same_schema(file: &Path, want: &Schema, found: &Schema) -> Result<(), IoError> {
    let describe = |s: &Schema| -> Vec<(String, DataType, Option<String>)> {
        s.fields().iter().map(|f| (f.name().clone(), f.data_type().clone(), f.metadata().get(UNIT_KEY).cloned())).collect()
    };
    let (w, f) = (describe(want), describe(found));
    if w != f {
        return Err(IoError::invalid(file, "schema", format!("columns {f:?} differ from the expected {w:?}")));
    }
    Ok(())
}

/// Write one part file atomically.
fn write_part_file(file: &Path, schema: &SchemaRef, batch: &RecordBatch, metadata: &[(String, String)]) -> Result<(), IoError> {
    write_atomically(file, |tmp| write_parquet(tmp, file, schema, std::slice::from_ref(batch), metadata))
}

/// Write batches to a new Parquet file at `tmp` (errors name `target`).
pub(crate) fn write_parquet(
    tmp: &Path,
    target: &Path,
    schema: &SchemaRef,
    batches: &[RecordBatch],
    metadata: &[(String, String)],
) -> Result<(), IoError> {
    let pq = |source| IoError::Parquet { file: target.to_path_buf(), source };
    let arrow = |source| IoError::Arrow { file: target.to_path_buf(), source };
    // The metadata goes both into the Parquet key-values and into the embedded Arrow
    // schema (`ARROW:schema`), which is where pyarrow takes `schema.metadata` from.
    let kv: Vec<KeyValue> = metadata.iter().map(|(k, v)| KeyValue::new(k.clone(), v.clone())).collect();
    let map: HashMap<String, String> = metadata.iter().cloned().collect();
    let schema: SchemaRef = Arc::new(Schema::new_with_metadata(schema.fields().clone(), map));
    let props = WriterProperties::builder().set_compression(Compression::SNAPPY).set_key_value_metadata(Some(kv)).build();
    let out = fs::File::create(tmp).map_err(|e| IoError::io(tmp, e))?;
    let mut writer = ArrowWriter::try_new(out, schema.clone(), Some(props)).map_err(pq)?;
    for b in batches {
        let b = RecordBatch::try_new(schema.clone(), b.columns().to_vec()).map_err(arrow)?;
        writer.write(&b).map_err(pq)?;
    }
    writer.close().map_err(pq)?;
    Ok(())
}
