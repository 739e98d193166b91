//! Atomic file output: write under a hidden temporary name, fsync, rename.
//!
//! A reader never sees a half-written file under the final name: either the old
//! content (or nothing) or the complete new file. The temporary file
//! `.<name>.<pid>.tmp` sits in the same directory as the target (so the rename
//! stays on one file system) and starts with a dot, so dataset readers such as
//! `pyarrow.dataset` skip it. When writing fails, or the writer panics, the
//! temporary file is removed and the final name is left untouched.

use std::fs;
use std::path::{Path, PathBuf};

use crate::IoError;

/// The temporary name used while writing `path`: `.<name>.<pid>.tmp` in the same directory.
pub fn temp_path_for(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = format!(".{name}.{}.tmp", std::process::id());
    match path.parent() {
        Some(dir) => dir.join(tmp),
        None => PathBuf::from(tmp),
    }
}

/// Removes the temporary file when dropped, unless disarmed (covers errors and panics).
struct TempGuard {
    path: PathBuf,
    armed: bool,
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        if self.armed {
            let _ = fs::remove_file(&self.path);
        }
    }
}

/// Run `write` on a temporary path next to `path`, then fsync the result and
/// rename it to `path` (and fsync the directory).
///
/// `write` must create the file at the path it is given. When `write` fails, or
/// fsync or rename fail, the temporary file is removed, nothing new appears under
/// `path` (a file already there keeps its old content) and the error is returned.
pub fn write_atomically<T, E>(path: &Path, write: impl FnOnce(&Path) -> Result<T, E>) -> Result<T, E>
where
    E: From<IoError>,
{
    let tmp = temp_path_for(path);
    if tmp.exists() {
        // Left over by a killed process of the same pid: stale.
        fs::remove_file(&tmp).map_err(|e| IoError::io(&tmp, e))?;
    }
    let mut guard = TempGuard { path: tmp.clone(), armed: true };
    let value = write(&tmp)?;
    let file = fs::File::open(&tmp).map_err(|e| IoError::io(&tmp, e))?;
    file.sync_all().map_err(|e| IoError::io(&tmp, e))?;
    drop(file);
    fs::rename(&tmp, path).map_err(|e| IoError::io(path, e))?;
    guard.armed = false;
    sync_parent_dir(path);
    Ok(value)
}

/// Make a rename durable by syncing its directory; best effort (not every platform allows it).
pub(crate) fn sync_parent_dir(path: &Path) {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
}
