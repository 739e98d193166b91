//! The error type of all oobleck file input and output.
//!
//! Every variant names the file; those about the content also name the HDF5
//! object (`/particles/all/radius`), attribute (`/parameters@le_offset`) or table
//! column at fault, so a message alone tells the user what to look at.

use std::path::PathBuf;

use crate::provenance::ProvenanceError;

/// A failure to read or write an oobleck file.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The operating system refused an operation on the file (open, create, rename, fsync...).
    #[error("{}: {source}", file.display())]
    Io {
        /// The file or directory concerned.
        file: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The HDF5 library failed on an object of the file (or the file is not HDF5 at all).
    #[error("{}: HDF5 error at {object}: {source}", file.display())]
    Hdf5 {
        /// The HDF5 file.
        file: PathBuf,
        /// HDF5 path of the object, `/` for the file itself; `group@attr` for attributes.
        object: String,
        /// The library's error.
        #[source]
        source: hdf5::Error,
    },
    /// A dataset, group or attribute that the format requires is absent.
    #[error("{}: missing {object}", file.display())]
    Missing {
        /// The file.
        file: PathBuf,
        /// HDF5 path of the absent object (`group@attr` for attributes) or column name.
        object: String,
    },
    /// A dataset or attribute has the wrong shape.
    #[error("{}: {object} has shape {found:?}, expected {expected}", file.display())]
    Shape {
        /// The file.
        file: PathBuf,
        /// HDF5 path of the object.
        object: String,
        /// The expected shape, in words (`(N, 3)`).
        expected: String,
        /// The shape found in the file.
        found: Vec<usize>,
    },
    /// The content is readable but not acceptable (negative radius, NaN, unknown value...).
    #[error("{}: {object}: {reason}", file.display())]
    Invalid {
        /// The file.
        file: PathBuf,
        /// HDF5 path of the object, or table column, at fault.
        object: String,
        /// What is wrong.
        reason: String,
    },
    /// The provenance key-values of the file are incomplete or malformed.
    #[error("{}: provenance: {source}", file.display())]
    Provenance {
        /// The file.
        file: PathBuf,
        /// What is wrong with the key-values.
        #[source]
        source: ProvenanceError,
    },
    /// The Parquet library failed (not a Parquet file, truncated footer, ...).
    #[error("{}: Parquet error: {source}", file.display())]
    Parquet {
        /// The Parquet file.
        file: PathBuf,
        /// The library's error.
        #[source]
        source: parquet::errors::ParquetError,
    },
    /// The Arrow library failed while building or decoding columns.
    #[error("{}: Arrow error: {source}", file.display())]
    Arrow {
        /// The Parquet file.
        file: PathBuf,
        /// The library's error.
        #[source]
        source: arrow_schema::ArrowError,
    },
}

impl IoError {
    /// The file the error is about.
    pub fn file(&self) -> &std::path::Path {
        match self {
            IoError::Io { file, .. }
            | IoError::Hdf5 { file, .. }
            | IoError::Missing { file, .. }
            | IoError::Shape { file, .. }
            | IoError::Invalid { file, .. }
            | IoError::Provenance { file, .. }
            | IoError::Parquet { file, .. }
            | IoError::Arrow { file, .. } => file,
        }
    }

    /// The dataset, attribute or column the error is about, when there is one.
    pub fn object(&self) -> Option<&str> {
        match self {
            IoError::Hdf5 { object, .. }
            | IoError::Missing { object, .. }
            | IoError::Shape { object, .. }
            | IoError::Invalid { object, .. } => Some(object),
            _ => None,
        }
    }

    /// Shorthand for an [`IoError::Io`].
    pub fn io(file: &std::path::Path, source: std::io::Error) -> Self {
        IoError::Io { file: file.to_path_buf(), source }
    }

    /// Shorthand for an [`IoError::Invalid`].
    pub fn invalid(file: &std::path::Path, object: &str, reason: impl Into<String>) -> Self {
        IoError::Invalid { file: file.to_path_buf(), object: object.to_string(), reason: reason.into() }
    }
}
