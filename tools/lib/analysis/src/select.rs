//! Frame selection and input checks shared by the structure and network tools
//! (`oobleck-rdf`, `oobleck-order`, `oobleck-chains`, `oobleck-plot`, `oobleck-export`).
//!
//! Frames are averaged from the first one at or beyond `skip_strain` (the start-up
//! transient is dropped), then every `every`-th of those. A frame sits "at" a strain
//! up to [`STRAIN_SLACK`] (the writer places frames on output strains up to round-off).

use std::path::PathBuf;

use oobleck_formats::IoError;

/// Strain tolerance of the frame selection.
pub const STRAIN_SLACK: f64 = 1e-9;

/// Why an analysis tool cannot run. Every variant names the option, file or column at fault.
#[derive(Debug, thiserror::Error)]
pub enum ToolError {
    /// A command-line option is outside its range.
    #[error("option {option} = {value} is out of range: must be {range}")]
    Option {
        /// The option (`--every`).
        option: String,
        /// The value given.
        value: String,
        /// The allowed range, in words.
        range: String,
    },
    /// An input file could not be read, or holds what the tool cannot use.
    #[error(transparent)]
    Io(#[from] IoError),
    /// An output file or directory could not be written.
    #[error(transparent)]
    Write(IoError),
    /// The selection keeps no frame.
    #[error("{}: no frame selected ({reason})", file.display())]
    NoFrames {
        /// The frames or interactions file.
        file: PathBuf,
        /// Why.
        reason: String,
    },
    /// A table column is missing, of the wrong type, or holds an unacceptable value.
    #[error("{}: column {column}: {reason}", file.display())]
    Column {
        /// The table.
        file: PathBuf,
        /// The column.
        column: String,
        /// What is wrong.
        reason: String,
    },
}

impl ToolError {
    /// Shorthand for [`ToolError::Option`].
    pub fn option(option: &str, value: impl std::fmt::Display, range: &str) -> Self {
        ToolError::Option { option: option.into(), value: value.to_string(), range: range.into() }
    }
}

/// Which frames to average over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSelection {
    /// Drop frames below this strain.
    pub skip_strain: f64,
    /// Keep every `every`-th frame of the rest (1 = all).
    pub every: usize,
}

impl Default for FrameSelection {
    fn default() -> Self {
        FrameSelection { skip_strain: 0.0, every: 1 }
    }
}

impl FrameSelection {
    /// A checked selection: `skip_strain` finite and >= 0, `every` >= 1.
    pub fn new(skip_strain: f64, every: usize) -> Result<Self, ToolError> {
        if !(skip_strain.is_finite() && skip_strain >= 0.0) {
            return Err(ToolError::option("--skip-strain", skip_strain, "a finite number >= 0"));
        }
        if every == 0 {
            return Err(ToolError::option("--every", every, "an integer >= 1"));
        }
        Ok(FrameSelection { skip_strain, every })
    }

    /// Indices of the selected frames given the strain of every frame; an error
    /// naming `file` when none is left.
    pub fn select(&self, strains: &[f64], file: &std::path::Path) -> Result<Vec<usize>, ToolError> {
        let kept: Vec<usize> = strains
            .iter()
            .enumerate()
            .filter(|(_, s)| **s >= self.skip_strain - STRAIN_SLACK)
            .map(|(k, _)| k)
            .step_by(self.every)
            .collect();
        if kept.is_empty() {
            let last = strains.last().copied().unwrap_or(f64::NAN);
            let reason = if strains.is_empty() {
                "the file holds no frame".to_string()
            } else {
                format!("{} frames, the last at strain {last}, none at or after --skip-strain {}", strains.len(), self.skip_strain)
            };
            return Err(ToolError::NoFrames { file: file.to_path_buf(), reason });
        }
        Ok(kept)
    }

    /// The selection as TOML key-values for a provenance parameters text.
    pub fn to_toml(&self, t: &mut toml::Table) {
        t.insert("skip_strain".into(), toml::Value::Float(self.skip_strain));
        t.insert("every".into(), toml::Value::Integer(self.every as i64));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn selection_skips_the_transient_and_strides() {
        let s = [0.0, 0.1, 0.2, 0.3 - 1e-12, 0.4, 0.5, 0.6];
        let f = std::path::Path::new("frames.h5");
        assert_eq!(FrameSelection::new(0.3, 2).unwrap().select(&s, f).unwrap(), vec![3, 5]);
        assert_eq!(FrameSelection::default().select(&s, f).unwrap().len(), 7);
        let e = FrameSelection::new(1.0, 1).unwrap().select(&s, f).unwrap_err().to_string();
        assert!(e.contains("frames.h5") && e.contains("--skip-strain"), "{e}");
        let e = FrameSelection::new(0.0, 0).unwrap_err().to_string();
        assert!(e.contains("--every") && e.contains(">= 1"), "{e}");
        assert!(FrameSelection::new(-1.0, 1).is_err());
    }
}
