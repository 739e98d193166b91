//! Small HDF5 helpers that turn library failures into [`IoError`]s naming the
//! file and the object, and check existence and shapes before reading.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use hdf5::types::{VarLenAscii, VarLenUnicode};
use hdf5::{Dataset, File, Group, H5Type, Location};

use crate::IoError;

/// Context of one HDF5 file: its path, for error messages.
#[derive(Clone, Debug)]
pub(crate) struct H5Ctx {
    /// The file on disk.
    pub path: PathBuf,
}

impl H5Ctx {
    pub fn new(path: &Path) -> Self {
        H5Ctx { path: path.to_path_buf() }
    }

    /// Wrap an HDF5 error about `object`.
    pub fn h5(&self, object: &str) -> impl Fn(hdf5::Error) -> IoError + '_ {
        let object = object.to_string();
        move |source| IoError::Hdf5 { file: self.path.clone(), object: object.clone(), source }
    }

    pub fn missing(&self, object: &str) -> IoError {
        IoError::Missing { file: self.path.clone(), object: object.to_string() }
    }

    pub fn invalid(&self, object: &str, reason: impl Into<String>) -> IoError {
        IoError::invalid(&self.path, object, reason)
    }

    /// Check that `source` (dataset `object`) numbers `n` particles: length `n` and a
    /// permutation of `0..n` (each particle of the input appears once).
    pub fn check_source_index(&self, object: &str, source: &[u32], n: usize) -> Result<(), IoError> {
        if source.len() != n {
            return Err(self.shape_err(object, &format!("({n},)"), &[source.len()]));
        }
        let mut seen = vec![false; n];
        for (k, &i) in source.iter().enumerate() {
            let i = i as usize;
            if i >= n {
                return Err(self.invalid(object, format!("particle {k}: index {i} out of range [0, {n})")));
            }
            if std::mem::replace(&mut seen[i], true) {
                return Err(self.invalid(object, format!("particle {k}: index {i} appears twice (not a permutation of 0..{n})")));
            }
        }
        Ok(())
    }

    pub fn shape_err(&self, object: &str, expected: &str, found: &[usize]) -> IoError {
        IoError::Shape { file: self.path.clone(), object: object.to_string(), expected: expected.to_string(), found: found.to_vec() }
    }

    /// Open an existing file read-only; a missing file is an [`IoError::Io`], a file that
    /// is not HDF5 an [`IoError::Hdf5`] at `/`.
    ///
    /// oobleck does not use HDF5's file locks (neither here nor in [`H5Ctx::open_rw`]),
    /// so a `frames.h5` can be read, by oobleck or h5py, while its writer is running.
    pub fn open_read(&self) -> Result<File, IoError> {
        std::fs::metadata(&self.path).map_err(|e| IoError::io(&self.path, e))?;
        File::with_options().with_fapl(|p| p.file_locking(false)).open(&self.path).map_err(self.h5("/"))
    }

    /// Create (truncate) a file without taking HDF5's file lock (see [`H5Ctx::open_read`]).
    pub fn create_unlocked(path: &Path) -> hdf5::Result<File> {
        File::with_options().with_fapl(|p| p.file_locking(false)).create(path)
    }

    /// Open an existing file for reading and writing.
    pub fn open_rw(&self) -> Result<File, IoError> {
        std::fs::metadata(&self.path).map_err(|e| IoError::io(&self.path, e))?;
        File::with_options().with_fapl(|p| p.file_locking(false)).open_rw(&self.path).map_err(self.h5("/"))
    }

    /// True when every component of the absolute path `object` exists as a link.
    pub fn exists(file: &File, object: &str) -> bool {
        let mut prefix = String::new();
        for part in object.split('/').filter(|p| !p.is_empty()) {
            prefix.push('/');
            prefix.push_str(part);
            if !file.link_exists(&prefix) {
                return false;
            }
        }
        true
    }

    pub fn group(&self, file: &File, object: &str) -> Result<Group, IoError> {
        if !Self::exists(file, object) {
            return Err(self.missing(object));
        }
        file.group(object).map_err(self.h5(object))
    }

    pub fn dataset(&self, file: &File, object: &str) -> Result<Dataset, IoError> {
        if !Self::exists(file, object) {
            return Err(self.missing(object));
        }
        file.dataset(object).map_err(self.h5(object))
    }

    /// Read a whole dataset in C order, checking its shape against `expected`
    /// (`None` = any length along that axis; described in words by `words`).
    pub fn read<T: H5Type>(
        &self,
        file: &File,
        object: &str,
        expected: &[Option<usize>],
        words: &str,
    ) -> Result<(Vec<T>, Vec<usize>), IoError> {
        let ds = self.dataset(file, object)?;
        let shape = ds.shape();
        let ok = shape.len() == expected.len() && shape.iter().zip(expected).all(|(s, e)| e.is_none_or(|e| e == *s));
        if !ok {
            return Err(self.shape_err(object, words, &shape));
        }
        let data = ds.read_raw::<T>().map_err(self.h5(object))?;
        Ok((data, shape))
    }

    /// Read a whole dataset, keeping only its first `n` entries along axis 0.
    pub fn read_rows<T: H5Type>(&self, ds: &Dataset, object: &str, n: usize) -> Result<Vec<T>, IoError> {
        let shape = ds.shape();
        let row: usize = shape.iter().skip(1).product();
        let mut data = ds.read_raw::<T>().map_err(self.h5(object))?;
        data.truncate(n * row);
        Ok(data)
    }

    fn attr_obj(&self, loc: &Location, loc_name: &str, name: &str) -> Result<hdf5::Attribute, IoError> {
        let object = format!("{loc_name}@{name}");
        let names = loc.attr_names().map_err(self.h5(&object))?;
        if !names.iter().any(|n| n == name) {
            return Err(self.missing(&object));
        }
        loc.attr(name).map_err(self.h5(&object))
    }

    /// Read a scalar numeric attribute `loc_name@name`.
    pub fn attr<T: H5Type>(&self, loc: &Location, loc_name: &str, name: &str) -> Result<T, IoError> {
        let object = format!("{loc_name}@{name}");
        let a = self.attr_obj(loc, loc_name, name)?;
        if !a.is_scalar() {
            return Err(self.shape_err(&object, "scalar", &a.shape()));
        }
        a.read_scalar::<T>().map_err(self.h5(&object))
    }

    /// Read a 1D numeric attribute `loc_name@name`.
    pub fn attr_vec<T: H5Type>(&self, loc: &Location, loc_name: &str, name: &str) -> Result<Vec<T>, IoError> {
        let object = format!("{loc_name}@{name}");
        let a = self.attr_obj(loc, loc_name, name)?;
        if a.ndim() != 1 {
            return Err(self.shape_err(&object, "1D array", &a.shape()));
        }
        a.read_raw::<T>().map_err(self.h5(&object))
    }

    /// Read a scalar string attribute (variable-length UTF-8 or ASCII).
    pub fn attr_string(&self, loc: &Location, loc_name: &str, name: &str) -> Result<String, IoError> {
        let object = format!("{loc_name}@{name}");
        let a = self.attr_obj(loc, loc_name, name)?;
        if !a.is_scalar() {
            return Err(self.shape_err(&object, "scalar string", &a.shape()));
        }
        match a.read_scalar::<VarLenUnicode>() {
            Ok(s) => Ok(s.as_str().to_string()),
            Err(_) => a.read_scalar::<VarLenAscii>().map(|s| s.as_str().to_string()).map_err(self.h5(&object)),
        }
    }

    /// Read a 1D string-array attribute (variable-length UTF-8 or ASCII).
    pub fn attr_strings(&self, loc: &Location, loc_name: &str, name: &str) -> Result<Vec<String>, IoError> {
        let object = format!("{loc_name}@{name}");
        let a = self.attr_obj(loc, loc_name, name)?;
        if a.ndim() != 1 {
            return Err(self.shape_err(&object, "1D string array", &a.shape()));
        }
        match a.read_raw::<VarLenUnicode>() {
            Ok(v) => Ok(v.iter().map(|s| s.as_str().to_string()).collect()),
            Err(_) => a.read_raw::<VarLenAscii>().map(|v| v.iter().map(|s| s.as_str().to_string()).collect()).map_err(self.h5(&object)),
        }
    }

    /// All attributes of `loc` whose names start with `prefix`, read as strings.
    pub fn string_attrs_with_prefix(&self, loc: &Location, loc_name: &str, prefix: &str) -> Result<Vec<(String, String)>, IoError> {
        let names = loc.attr_names().map_err(self.h5(loc_name))?;
        let mut out = Vec::new();
        for n in names.into_iter().filter(|n| n.starts_with(prefix)) {
            let v = self.attr_string(loc, loc_name, &n)?;
            out.push((n, v));
        }
        Ok(out)
    }
}

/// Convert to an HDF5 variable-length UTF-8 string (fails on interior NUL bytes).
pub(crate) fn vlu(s: &str) -> hdf5::Result<VarLenUnicode> {
    VarLenUnicode::from_str(s).map_err(|e| hdf5::Error::from(format!("string {s:?}: {e}")))
}

/// Write a scalar string attribute.
pub(crate) fn put_str(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    loc.new_attr::<VarLenUnicode>().create(name)?.write_scalar(&vlu(value)?)
}

/// Write a 1D string-array attribute.
pub(crate) fn put_strs(loc: &Location, name: &str, values: &[&str]) -> hdf5::Result<()> {
    let v = values.iter().map(|s| vlu(s)).collect::<hdf5::Result<Vec<_>>>()?;
    loc.new_attr::<VarLenUnicode>().shape(v.len()).create(name)?.write_raw(&v)
}

/// Write a scalar numeric attribute.
pub(crate) fn put<T: H5Type>(loc: &Location, name: &str, value: T) -> hdf5::Result<()> {
    loc.new_attr::<T>().create(name)?.write_scalar(&value)
}

/// Write a 1D numeric attribute.
pub(crate) fn put_vec<T: H5Type>(loc: &Location, name: &str, values: &[T]) -> hdf5::Result<()> {
    loc.new_attr::<T>().shape(values.len()).create(name)?.write_raw(values)
}

/// Create or overwrite a scalar numeric attribute.
pub(crate) fn set<T: H5Type>(loc: &Location, name: &str, value: T) -> hdf5::Result<()> {
    if loc.attr_names()?.iter().any(|n| n == name) {
        loc.attr(name)?.write_scalar(&value)
    } else {
        put(loc, name, value)
    }
}

/// Create a fixed-shape dataset with the given data (C order) and an optional `unit` attribute.
pub(crate) fn put_dataset<T: H5Type>(group: &Group, name: &str, shape: &[usize], data: &[T], unit: Option<&str>) -> hdf5::Result<Dataset> {
    let ds = group.new_dataset::<T>().shape(shape.to_vec()).create(name)?;
    if !data.is_empty() {
        ds.write_raw(data)?;
    }
    if let Some(u) = unit {
        put_str(&ds, "unit", u)?;
    }
    Ok(ds)
}
