//! The variant list of an accuracy study: which settings are compared with the reference.
//!
//! A plain-text file, one variant per line, read by `make` (with awk) to define the runs
//! and by `oobleck-accuracy` to label the table, so both see the same list:
//!
//! ```text
//! # NAME        SCENES   OVERRIDES (scene KEY=VALUE, as oobleck-shear --set)
//! reference     *        time.disp_max=2.5e-4 solver.reuse_max_iter=0 solver.refactor_after=0
//! default       *
//! euler         *        time.integrator=euler
//! no-spring-dt  frictional-0.55  time.spring_step_fraction=0
//! ```
//!
//! `NAME` is the run directory of the variant (letters, digits, `.`, `_`, `-`); `SCENES`
//! is `*` (every scene) or a comma-separated list of scene names; the remaining
//! whitespace-separated tokens are the overrides, each `KEY=VALUE` without spaces.
//! Everything after `#` is a comment. The variant [`REFERENCE`] must be present: every
//! other variant is compared with it.

use std::path::{Path, PathBuf};

/// Name of the reference variant.
pub const REFERENCE: &str = "reference";

/// `SCENES` value meaning every scene.
pub const ALL_SCENES: &str = "*";

/// One line of the variant list.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Variant {
    /// Name (also the run directory).
    pub name: String,
    /// Scenes it runs in; `None` for all.
    pub scenes: Option<Vec<String>>,
    /// Scene overrides `KEY=VALUE`, in order.
    pub overrides: Vec<String>,
}

impl Variant {
    /// Whether the variant runs in `scene`.
    pub fn applies_to(&self, scene: &str) -> bool {
        self.scenes.as_ref().is_none_or(|s| s.iter().any(|x| x == scene))
    }
}

/// A bad line of a variant list.
#[derive(Debug, thiserror::Error)]
#[error("{}: line {line}: {reason}", file.display())]
pub struct VariantsError {
    /// The variant file.
    pub file: PathBuf,
    /// Line number, from 1 (0: the whole file).
    pub line: usize,
    /// What is wrong.
    pub reason: String,
}

fn valid_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "._-".contains(c))
}

/// Parse the text of a variant list read from `file` (named in errors).
pub fn parse_variants(text: &str, file: &Path) -> Result<Vec<Variant>, VariantsError> {
    let err = |line, reason: String| VariantsError { file: file.to_path_buf(), line, reason };
    let mut out: Vec<Variant> = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = k + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut tokens = content.split_whitespace();
        let Some(name) = tokens.next() else { continue };
        if !valid_name(name) {
            return Err(err(line, format!("variant name {name:?} must be letters, digits, '.', '_' or '-'")));
        }
        if out.iter().any(|v| v.name == name) {
            return Err(err(line, format!("variant {name} is listed twice")));
        }
        let scenes = match tokens.next() {
            None => return Err(err(line, format!("variant {name} has no SCENES field ('*' or a comma-separated list of scene names)"))),
            Some(ALL_SCENES) => None,
            Some(list) => {
                let s: Vec<String> = list.split(',').map(str::to_string).collect();
                if let Some(bad) = s.iter().find(|x| !valid_name(x)) {
                    return Err(err(line, format!("scene name {bad:?} in SCENES must be letters, digits, '.', '_' or '-'")));
                }
                Some(s)
            }
        };
        let overrides: Vec<String> = tokens.map(str::to_string).collect();
        if let Some(bad) = overrides.iter().find(|o| !o.split_once('=').is_some_and(|(k, v)| !k.is_empty() && !v.is_empty())) {
            return Err(err(line, format!("override {bad:?} of variant {name} is not KEY=VALUE")));
        }
        out.push(Variant { name: name.to_string(), scenes, overrides });
    }
    if !out.iter().any(|v| v.name == REFERENCE) {
        return Err(err(0, format!("no variant named {REFERENCE}: the list must define the reference run")));
    }
    Ok(out)
}

/// Read and parse a variant list.
pub fn read_variants(file: &Path) -> Result<Vec<Variant>, VariantsError> {
    let text = std::fs::read_to_string(file).map_err(|e| VariantsError {
        file: file.to_path_buf(),
        line: 0,
        reason: format!("cannot read: {e}"),
    })?;
    parse_variants(&text, file)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names_scenes_and_overrides() {
        let text = "# comment\n\nreference * time.disp_max=2.5e-4 solver.reuse_max_iter=0 # f64\ndefault *\nspring a,b time.spring_step_fraction=0\n";
        let v = parse_variants(text, Path::new("v.txt")).unwrap();
        assert_eq!(v.len(), 3);
        assert_eq!(v[0].overrides, vec!["time.disp_max=2.5e-4", "solver.reuse_max_iter=0"]);
        assert!(v[1].overrides.is_empty() && v[1].applies_to("anything"));
        assert!(v[2].applies_to("b") && !v[2].applies_to("c"));
    }

    #[test]
    fn bad_lines_name_file_line_and_field() {
        let cases = [
            ("reference *\nx/y *\n", "line 2"),
            ("reference *\nreference *\n", "twice"),
            ("reference\n", "SCENES"),
            ("reference * time.disp_max\n", "KEY=VALUE"),
            ("default *\n", "no variant named reference"),
        ];
        for (text, want) in cases {
            let e = parse_variants(text, Path::new("v.txt")).unwrap_err().to_string();
            assert!(e.starts_with("v.txt: line") && e.contains(want), "{text:?}: {e}");
        }
    }
}
