//! Unknown scene keys, sections and enum values, named together with the nearest valid
//! name ("did you mean ...?").
//!
//! [`check_keys`] runs on the TOML tree of the scene text before the `--set` overrides are
//! applied: an unknown key in the text is reported with its line and column, an unknown key
//! of an override with the override. The valid names are those of `Scene::default()`
//! serialised (with its calibrated tolerances resolved), so they follow the structs without a list to keep up to date. The nearest
//! name is the one at the smallest edit distance (Levenshtein with adjacent swaps counted as
//! one edit, `strsim`'s optimal string alignment, case-insensitive, [`typo_distance`]), offered when the distance is at most
//! [`max_distance`] of the word; otherwise the message lists the valid
//! names. A key that is valid in another section says so.

use crate::{Scene, SceneError};

/// Edit distance counting, besides insertions, deletions and substitutions, the swap of
/// two adjacent characters as one edit ("optimal string alignment", `strsim::osa_distance`:
/// "hydor" is 1 from "hydro", where Levenshtein says 2), in characters.
pub fn typo_distance(a: &str, b: &str) -> usize {
    strsim::osa_distance(a, b)
}

/// Largest distance at which a name is offered for `word`: a third of its length, at least 1
/// and at most 3 ("mu" -> "mu_r" is offered, "delta" -> "tau" is not).
pub fn max_distance(word: &str) -> usize {
    (word.chars().count() / 3).clamp(1, 3)
}

/// The candidate nearest to `word` by [`typo_distance`] (case-insensitive), if it is within
/// [`max_distance`];
/// ties go to the first candidate.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let w = word.to_lowercase();
    let mut best: Option<(usize, &'a str)> = None;
    for c in candidates {
        let d = typo_distance(&w, &c.to_lowercase());
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, c));
        }
    }
    best.filter(|(d, _)| *d <= max_distance(word)).map(|(_, c)| c)
}

/// The sections of a scene and the keys of each, alphabetical.
pub fn valid_names() -> Vec<(String, Vec<String>)> {
    // resolved, so that the tolerances left unset for the system are named too
    let mut scene = Scene::default();
    scene.resolve_calibrated(0);
    let tree = toml::Table::try_from(scene).expect("the default scene serialises to a table");
    tree.iter().map(|(section, v)| (section.clone(), v.as_table().map(|t| t.keys().cloned().collect()).unwrap_or_default())).collect()
}

/// What is wrong with one key path, as the end of a message (`None`: the path is valid as
/// far as names go). `section` is the first component, `key` the second if any.
fn explain(names: &[(String, Vec<String>)], section: &str, key: Option<&str>, dotted: bool) -> Option<String> {
    let sections: Vec<&str> = names.iter().map(|(s, _)| s.as_str()).collect();
    let Some((_, keys)) = names.iter().find(|(s, _)| s == section) else {
        // a key of some section written without its section?
        let home: Vec<&str> = names.iter().filter(|(_, k)| k.iter().any(|k| k == section)).map(|(s, _)| s.as_str()).collect();
        let mut m = format!("unknown section \"{section}\"");
        if let Some(s) = nearest(section, sections.iter().copied()) {
            m.push_str(&format!("; did you mean \"{s}\"?"));
        } else if let Some(s) = home.first() {
            m.push_str(&if dotted {
                format!("; \"{section}\" is a key of [{s}]: did you mean \"{s}.{section}\"?")
            } else {
                format!("; \"{section}\" is a key of [{s}]: put it under [{s}]")
            });
        } else {
            m.push_str(&format!("; the sections are {}", sections.join(", ")));
        }
        return Some(m);
    };
    let key = key?;
    if keys.iter().any(|k| k == key) {
        return None;
    }
    let mut m = format!("unknown key \"{key}\" in [{section}]");
    if let Some(k) = nearest(key, keys.iter().map(String::as_str)) {
        m.push_str(&if dotted { format!("; did you mean \"{section}.{k}\"?") } else { format!("; did you mean \"{k}\"?") });
    } else if let Some((s, _)) = names.iter().find(|(_, ks)| ks.iter().any(|k| k == key)) {
        m.push_str(&format!("; \"{key}\" is a key of [{s}], not of [{section}]"));
    } else {
        m.push_str(&format!("; the keys of [{section}] are {}", keys.join(", ")));
    }
    Some(m)
}

/// 1-based line and column (in characters) of byte offset `at` of `text`.
pub fn line_column(text: &str, at: usize) -> (usize, usize) {
    let before = &text[..at.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Byte offset of the key `path` (one or two components) in the TOML `text`.
fn locate(text: &str, path: &[&str]) -> Option<usize> {
    let root = toml::de::DeTable::parse(text).ok()?;
    let mut table = root.get_ref();
    let mut at = None;
    for (depth, name) in path.iter().enumerate() {
        let (k, v) = table.iter().find(|(k, _)| k.get_ref().as_ref() == *name)?;
        at = Some(k.span().start);
        if depth + 1 < path.len() {
            match v.get_ref() {
                toml::de::DeValue::Table(t) => table = t,
                _ => return at,
            }
        }
    }
    at
}

/// Reject unknown sections and keys of the scene `tree` (parsed from `text`) and of the
/// `overrides`, naming the nearest valid name. Values and types are left to serde.
pub fn check_keys(tree: &toml::Table, text: &str, overrides: &[String], file: &str) -> Result<(), SceneError> {
    let names = valid_names();
    for (section, value) in tree {
        // an unknown section is reported at its name, an unknown key at the key
        let problem = match (explain(&names, section, None, false), value.as_table()) {
            (Some(m), _) => Some((vec![section.as_str()], m)),
            (None, Some(t)) => {
                t.keys().find_map(|k| explain(&names, section, Some(k), false).map(|m| (vec![section.as_str(), k.as_str()], m)))
            }
            (None, None) => None,
        };
        if let Some((path, message)) = problem {
            let at = locate(text, &path);
            let place = at.map(|a| line_column(text, a)).map(|(l, c)| format!("line {l}, column {c}: ")).unwrap_or_default();
            return Err(SceneError::Parse { file: file.into(), message: format!("{place}{message}") });
        }
    }
    for ov in overrides {
        let Some((path, _)) = ov.split_once('=') else { continue };
        let keys: Vec<&str> = path.trim().split('.').collect();
        if keys.iter().any(|k| k.is_empty()) {
            continue;
        }
        let section_exists = names.iter().any(|(s, _)| s == keys[0]);
        if keys.len() == 1 && section_exists {
            continue; // replaces a whole section: a type error for serde
        }
        if let Some(message) = explain(&names, keys[0], keys.get(1).copied(), true) {
            return Err(SceneError::Parse { file: format!("--set {ov}"), message });
        }
    }
    Ok(())
}

/// Add "did you mean" to a serde message about an unknown enum value or field, e.g.
/// "unknown variant `ful`, expected one of `none`, `squeeze`, `full`".
pub fn annotate(message: &str) -> String {
    for what in ["unknown variant `", "unknown field `"] {
        let Some(start) = message.find(what) else { continue };
        let rest = &message[start + what.len()..];
        let Some(end) = rest.find('`') else { continue };
        let word = &rest[..end];
        let after = &rest[end + 1..];
        let Some(list) = after.find("expected one of ").map(|k| &after[k + "expected one of ".len()..]) else { continue };
        let list = list.lines().next().unwrap_or("");
        let candidates: Vec<&str> = list.split(", ").map(|c| c.trim().trim_matches('`')).filter(|c| !c.is_empty()).collect();
        if let Some(best) = nearest(word, candidates) {
            return format!("{}; did you mean \"{best}\"?", message.trim_end());
        }
    }
    message.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn typo_distance_counts_a_swap_as_one_edit() {
        assert_eq!(typo_distance("hydor", "hydro"), 1);
        assert_eq!(strsim::levenshtein("hydor", "hydro"), 2, "plain Levenshtein counts the swap twice");
        assert_eq!(typo_distance("xi_mx", "xi_max"), 1);
        assert_eq!(typo_distance("kitten", "sitting"), 3);
        assert_eq!(typo_distance("", "abc"), 3);
        assert_eq!(typo_distance("ab", "ba"), 1);
        assert_eq!(typo_distance("abc", "abc"), 0);
        assert_eq!(typo_distance("été", "ete"), 2, "characters, not bytes");
    }

    #[test]
    fn nearest_within_a_third_of_the_word() {
        let c = ["delta", "xi_max", "phi_max", "one_body"];
        assert_eq!(nearest("xi_mx", c), Some("xi_max"));
        assert_eq!(nearest("XI_MAX", c), Some("xi_max"), "case-insensitive");
        assert_eq!(nearest("phimax", c), Some("phi_max"));
        assert_eq!(nearest("completely_else", c), None);
        assert_eq!(nearest("", c), None);
        assert_eq!(nearest("x", std::iter::empty()), None);
    }

    #[test]
    fn valid_names_follow_the_structs() {
        let n = valid_names();
        let hydro = n.iter().find(|(s, _)| s == "hydro").unwrap();
        assert!(hydro.1.iter().any(|k| k == "xi_max"));
        assert!(n.iter().any(|(s, _)| s == "output"));
        assert!(n.iter().all(|(_, k)| !k.is_empty()));
    }

    #[test]
    fn line_and_column_count_characters() {
        let t = "a = 1\n# é\n  bb = 2\n";
        assert_eq!(line_column(t, 0), (1, 1));
        assert_eq!(line_column(t, t.find("bb").unwrap()), (3, 3));
        assert_eq!(line_column(t, t.len() + 10), (4, 1));
    }

    #[test]
    fn annotate_serde_messages() {
        let m = annotate("unknown variant `ful`, expected one of `none`, `squeeze`, `full`\nin `hydro.lubrication`");
        assert!(m.ends_with("did you mean \"full\"?"), "{m}");
        let m = annotate("unknown variant `zzzzzz`, expected one of `none`, `squeeze`, `full`");
        assert!(!m.contains("did you mean"), "{m}");
        assert_eq!(annotate("invalid type"), "invalid type");
    }
}
