//! Frame selection and input checks shared by the structure and network tools
//! (`oobleck-rdf`, `oobleck-order`, `oobleck-chains`, `oobleck-plot`, `oobleck-export`).
//!
//! Frames are averaged from the first one at or beyond `skip_strain` of strain after the
//! first frame, the start of the run (the start-up transient is dropped), then every
//! `every`-th of those. A frame sits "at" a strain
//! up to [`STRAIN_SLACK`] (the writer places frames on output strains up to round-off).

use std::path::PathBuf;

use oobleck_formats::IoError;

use crate::transient::{first_after_transient, TransientRule, DEFAULT_SKIP_STRAIN};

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

/// The transient rule of an optional `--skip-strain` value, checked: finite and >= 0 when
/// given (an error naming the option and its range otherwise). Every tool's check.
pub fn check_skip_strain(skip_strain: Option<f64>) -> Result<TransientRule, ToolError> {
    if let Some(s) = skip_strain.filter(|s| !(s.is_finite() && *s >= 0.0)) {
        return Err(ToolError::option("--skip-strain", s, "a finite number >= 0"));
    }
    Ok(TransientRule::from_option(skip_strain))
}

/// Which frames to average over.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameSelection {
    /// Drop the frames of this first strain of the run (below the first frame's strain + it);
    /// `None`: the default transient rule of
    /// [`TransientRule::Default`] applied to the frames' strains.
    pub skip_strain: Option<f64>,
    /// Keep every `every`-th frame of the rest (1 = all).
    pub every: usize,
}

impl Default for FrameSelection {
    fn default() -> Self {
        FrameSelection { skip_strain: None, every: 1 }
    }
}

/// The frames a [`FrameSelection`] keeps.
#[derive(Clone, Debug, PartialEq)]
pub struct Selected {
    /// Indices of the kept frames.
    pub kept: Vec<usize>,
    /// The strain below which frames were dropped (the given `--skip-strain`, or what the
    /// default rule dropped).
    pub skip_strain: f64,
    /// The rule, in words.
    pub rule: String,
}

impl Selected {
    /// The report line: the strain skipped, by which rule, and how many frames remain.
    pub fn describe(&self, frames: usize) -> String {
        format!("skipped strain {} ({}): {} of {frames} frames used", self.skip_strain, self.rule, self.kept.len())
    }
}

impl FrameSelection {
    /// A checked selection: `skip_strain` finite and >= 0 when given ([`check_skip_strain`]),
    /// `every` >= 1.
    pub fn new(skip_strain: Option<f64>, every: usize) -> Result<Self, ToolError> {
        check_skip_strain(skip_strain)?;
        if every == 0 {
            return Err(ToolError::option("--every", every, "an integer >= 1"));
        }
        Ok(FrameSelection { skip_strain, every })
    }

    /// The selected frames given the strain of every frame; an error naming `file` when
    /// none is left.
    pub fn select(&self, strains: &[f64], file: &std::path::Path) -> Result<Selected, ToolError> {
        let rule = TransientRule::from_option(self.skip_strain);
        let skip = match self.skip_strain {
            // the first S of strain of the run, which starts at the first frame (as the
            // series rows' rule counts from the start of the run)
            Some(s) => strains.first().map_or(s, |s0| s0 + s),
            None => {
                let first = first_after_transient(strains, rule)
                    .map_err(|e| ToolError::NoFrames { file: file.to_path_buf(), reason: e.to_string() })?;
                match strains.get(first) {
                    Some(s) => *s,
                    // the rule keeps nothing
                    None => strains.last().map_or(0.0, |last| last + DEFAULT_SKIP_STRAIN),
                }
            }
        };
        let kept: Vec<usize> =
            strains.iter().enumerate().filter(|(_, s)| **s >= skip - STRAIN_SLACK).map(|(k, _)| k).step_by(self.every).collect();
        if kept.is_empty() {
            let last = strains.last().copied().unwrap_or(f64::NAN);
            let reason = if strains.is_empty() {
                "the file holds no frame".to_string()
            } else {
                format!(
                    "{} frames, the last at strain {last}, none kept by --skip-strain ({}; --skip-strain 0 keeps them all)",
                    strains.len(),
                    rule.describe()
                )
            };
            return Err(ToolError::NoFrames { file: file.to_path_buf(), reason });
        }
        Ok(Selected { kept, skip_strain: skip, rule: rule.describe() })
    }

    /// The selection as TOML key-values for a provenance parameters text: the strain
    /// actually skipped, the rule and the stride.
    pub fn to_toml(&self, selected: &Selected, t: &mut toml::Table) {
        t.insert("skip_strain".into(), toml::Value::Float(selected.skip_strain));
        t.insert("skip_rule".into(), toml::Value::String(selected.rule.clone()));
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
        assert_eq!(FrameSelection::new(Some(0.3), 2).unwrap().select(&s, f).unwrap().kept, vec![3, 5]);
        assert_eq!(FrameSelection::new(Some(0.0), 1).unwrap().select(&s, f).unwrap().kept.len(), 7);
        let e = FrameSelection::new(Some(1.0), 1).unwrap().select(&s, f).unwrap_err().to_string();
        assert!(e.contains("frames.h5") && e.contains("--skip-strain"), "{e}");
        let e = FrameSelection::new(Some(0.0), 0).unwrap_err().to_string();
        assert!(e.contains("--every") && e.contains(">= 1"), "{e}");
        assert!(FrameSelection::new(Some(-1.0), 1).is_err());
        // the default: the viscosity rule (strain 1 or 20 % of the frames, whichever drops more)
        let long: Vec<f64> = (0..=100).map(|k| 0.1 * k as f64).collect();
        let d = FrameSelection::default().select(&long, f).unwrap();
        assert_eq!((d.kept[0], d.kept.len()), (21, 80));
        assert!((d.skip_strain - 2.1).abs() < 1e-12 && d.rule.contains("20 %"), "{d:?}");
        let short: Vec<f64> = (0..=30).map(|k| 0.1 * k as f64).collect();
        let d = FrameSelection::default().select(&short, f).unwrap();
        assert_eq!((d.kept[0], d.skip_strain), (10, 1.0));
        let e = FrameSelection::default().select(&s, f).unwrap_err().to_string();
        assert!(e.contains("--skip-strain 0"), "{e}");
        // a run continued from strain 2: --skip-strain counts from its start, as the rule does
        let later: Vec<f64> = (0..=30).map(|k| 2.0 + 0.1 * k as f64).collect();
        let d = FrameSelection::new(Some(0.5), 1).unwrap().select(&later, f).unwrap();
        assert_eq!((d.kept[0], d.kept.len()), (5, 26));
        assert!((d.skip_strain - 2.5).abs() < 1e-12, "{d:?}");
        let d = FrameSelection::default().select(&later, f).unwrap();
        assert!((d.skip_strain - 3.0).abs() < 1e-12, "{d:?}");
    }
}
