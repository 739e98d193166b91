//! Small HDF5 helpers that turn library failures into [`IoError`]s naming the
//! file and the object, and check existence and shapes before reading.

use hdf5::types::{TypeDescriptor, VarLenAscii, VarLenUnicode};
use hdf5::{Dataset, Datatype, File, Group, H5Type, Location};
use std::path::{Path, PathBuf};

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

    /// Read a scalar string attribute: fixed-length (as H5MD asks and oobleck writes) or
    /// variable-length (as h5py writes by default), ASCII or UTF-8.
    pub fn attr_string(&self, loc: &Location, loc_name: &str, name: &str) -> Result<String, IoError> {
        let object = format!("{loc_name}@{name}");
        let a = self.attr_obj(loc, loc_name, name)?;
        if !a.is_scalar() {
            return Err(self.shape_err(&object, "scalar string", &a.shape()));
        }
        let mut v = self.read_strings(&a, &object)?;
        Ok(v.pop().unwrap_or_default())
    }

    /// Read a 1D string-array attribute (fixed- or variable-length, ASCII or UTF-8).
    pub fn attr_strings(&self, loc: &Location, loc_name: &str, name: &str) -> Result<Vec<String>, IoError> {
        let object = format!("{loc_name}@{name}");
        let a = self.attr_obj(loc, loc_name, name)?;
        if a.ndim() != 1 {
            return Err(self.shape_err(&object, "1D string array", &a.shape()));
        }
        self.read_strings(&a, &object)
    }

    /// Every string of attribute `a`, whatever its string type.
    fn read_strings(&self, a: &hdf5::Attribute, object: &str) -> Result<Vec<String>, IoError> {
        let dtype = a.dtype().map_err(self.h5(object))?;
        match dtype.to_descriptor().map_err(self.h5(object))? {
            TypeDescriptor::VarLenUnicode => {
                Ok(a.read_raw::<VarLenUnicode>().map_err(self.h5(object))?.iter().map(|s| s.to_string()).collect())
            }
            TypeDescriptor::VarLenAscii => {
                Ok(a.read_raw::<VarLenAscii>().map_err(self.h5(object))?.iter().map(|s| s.to_string()).collect())
            }
            TypeDescriptor::FixedAscii(width) | TypeDescriptor::FixedUnicode(width) => {
                let count = a.size();
                let mut buf = vec![0u8; width * count];
                // SAFETY: `buf` holds `count` elements of the attribute's own type (`width`
                // bytes each), so reading in that type converts nothing and writes exactly
                // `buf.len()` bytes.
                let rc = unsafe { hdf5_sys::h5a::H5Aread(a.id(), dtype.id(), buf.as_mut_ptr().cast()) };
                if rc < 0 {
                    return Err(self.invalid(object, "the fixed-length string could not be read"));
                }
                buf.chunks(width.max(1))
                    .map(|c| {
                        let end = c.iter().position(|&b| b == 0).unwrap_or(c.len());
                        let text = String::from_utf8_lossy(&c[..end]);
                        // space-padded strings (H5T_STR_SPACEPAD) keep no trailing blanks
                        Ok(text.trim_end_matches(' ').to_string())
                    })
                    .collect()
            }
            other => Err(self.invalid(object, format!("expected a string, found {other:?}"))),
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

/// Write a scalar string attribute: fixed-length UTF-8, NUL-padded, as H5MD 1.1 asks of
/// its string attributes.
pub(crate) fn put_str(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    put_fixed_strings(loc, name, &[value], false)
}

/// Write a 1D string-array attribute (fixed-length, as [`put_str`]).
pub(crate) fn put_strs(loc: &Location, name: &str, values: &[&str]) -> hdf5::Result<()> {
    put_fixed_strings(loc, name, values, true)
}

/// Write `values` as one fixed-length string type as wide as the longest (at least one byte,
/// HDF5's smallest string), scalar when `!array`.
fn put_fixed_strings(loc: &Location, name: &str, values: &[&str], array: bool) -> hdf5::Result<()> {
    if let Some(s) = values.iter().find(|s| s.contains('\0')) {
        return Err(hdf5::Error::from(format!("attribute {name}: string {s:?} holds a NUL byte")));
    }
    let width = values.iter().map(|s| s.len()).max().unwrap_or(0).max(1);
    let dtype = Datatype::from_descriptor(&TypeDescriptor::FixedUnicode(width))?;
    let builder = loc.new_attr_builder().empty_as(&dtype);
    let attr = if array { builder.shape(values.len()).create(name)? } else { builder.create(name)? };
    let mut buf = vec![0u8; width * values.len()];
    for (k, s) in values.iter().enumerate() {
        buf[k * width..k * width + s.len()].copy_from_slice(s.as_bytes());
    }
    // SAFETY: `buf` holds `values.len()` elements of `dtype` (`width` bytes each), the
    // attribute's own type, so HDF5 converts nothing and reads exactly `buf.len()` bytes.
    let rc = unsafe { hdf5_sys::h5a::H5Awrite(attr.id(), dtype.id(), buf.as_ptr().cast()) };
    if rc < 0 {
        return Err(hdf5::Error::from(format!("attribute {name}: writing the string failed")));
    }
    Ok(())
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

/// Create a fixed-shape dataset with the given data (C order) and an optional unit (in
/// [`crate::h5md::UNIT_ATTR`]).
pub(crate) fn put_dataset<T: H5Type>(group: &Group, name: &str, shape: &[usize], data: &[T], unit: Option<&str>) -> hdf5::Result<Dataset> {
    let ds = group.new_dataset::<T>().shape(shape.to_vec()).create(name)?;
    if !data.is_empty() {
        ds.write_raw(data)?;
    }
    if let Some(u) = unit {
        put_str(&ds, crate::h5md::UNIT_ATTR, u)?;
    }
    Ok(ds)
}
