//! Provenance: what made a file, from what, and when.
//!
//! Every oobleck output carries a [`Provenance`]: the tool and its version, the
//! command line, the complete parameters (TOML or JSON text), the random seed, the
//! SHA-256 of every input file and the UTC creation time. In files it is stored as
//! flat string key-values whose keys start with `oobleck.` (HDF5 string attributes,
//! Parquet key-value metadata), see [`Provenance::to_key_values`]:
//!
//! | key | value |
//! | --- | --- |
//! | `oobleck.tool`, `oobleck.version`, `oobleck.created`, `oobleck.parameters` | as in the struct |
//! | `oobleck.commit` | git commit the tool was built from ([`set_build_commit`]), absent when unknown |
//! | `oobleck.seed` | decimal, absent when there is no seed |
//! | `oobleck.threads` | worker threads of the run, decimal (it changes no result), absent when not recorded |
//! | `oobleck.command_line.<i>` | argument `i` (0 = program), `i` = 0, 1, ... |
//! | `oobleck.input.<i>.path`, `oobleck.input.<i>.sha256` | input file `i` and its hash (lowercase hex) |
//! | `oobleck.phi_nominal` | the phi asked of `oobleck-pack` for the packing a run started from ([`nominal_phi`]), decimal; absent when unknown |

use std::fs::File;
use std::io::Read;
use std::path::Path;

use crate::packing_h5::read_packing;
use sha2::{Digest, Sha256};

/// Key prefix of all provenance key-values.
pub const PREFIX: &str = "oobleck.";

/// Where a file comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// Name of the program that wrote the file (`oobleck-pack`, ...).
    pub tool: String,
    /// Version of that program.
    pub version: String,
    /// Git commit the program was built from (`abc1234`, `abc1234-dirty`, `unknown`), when
    /// the program recorded one ([`set_build_commit`]).
    pub commit: Option<String>,
    /// The program's arguments, the program itself first.
    pub command_line: Vec<String>,
    /// The complete parameters of the run, TOML or JSON text.
    pub parameters: String,
    /// Seed of the random generator, when the run used one.
    pub seed: Option<u64>,
    /// Worker threads the run used, when recorded (a simulation's results do not depend on it).
    pub threads: Option<usize>,
    /// Input files read by the run: (path as given, SHA-256 in lowercase hex).
    pub inputs: Vec<(String, String)>,
    /// Creation time, UTC ISO-8601 (`2024-05-01T12:00:00Z`).
    pub created: String,
    /// The volume fraction asked of `oobleck-pack` for the packing the run started from
    /// (`oobleck-shear` records it from its packing at the start, [`nominal_phi`]), when known.
    pub phi_nominal: Option<f64>,
}

/// The build commit [`Provenance::new`] records, set once by the program.
static BUILD_COMMIT: std::sync::OnceLock<String> = std::sync::OnceLock::new();

/// Set the git commit that every [`Provenance::new`] of this process records (the
/// binaries do, at start, from `oobleck-cli`); later calls are ignored.
pub fn set_build_commit(commit: &str) {
    let _ = BUILD_COMMIT.set(commit.to_string());
}

/// Why a set of key-values is not a valid provenance record.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ProvenanceError {
    /// A required key is absent.
    #[error("missing key {0}")]
    Missing(String),
    /// A key has a value that cannot be parsed.
    #[error("key {key} has invalid value {value:?}: {reason}")]
    BadValue {
        /// The key.
        key: String,
        /// Its value.
        value: String,
        /// What is wrong.
        reason: String,
    },
    /// An indexed key (`oobleck.command_line.<i>`, `oobleck.input.<i>.*`) skips an index
    /// or lacks a companion key.
    #[error("indexed keys are not contiguous from 0: missing {0}")]
    Gap(String),
}

impl Provenance {
    /// A record for a run of `tool` at `version` with the given parameters text,
    /// taking the command line from `std::env::args_os` (non-UTF-8 bytes replaced)
    /// the creation time from the system clock and the commit from [`set_build_commit`].
    /// No seed, no inputs yet.
    pub fn new(tool: impl Into<String>, version: impl Into<String>, parameters: impl Into<String>) -> Self {
        Provenance {
            tool: tool.into(),
            version: version.into(),
            commit: BUILD_COMMIT.get().cloned(),
            command_line: std::env::args_os().map(|a| a.to_string_lossy().into_owned()).collect(),
            parameters: parameters.into(),
            seed: None,
            threads: None,
            inputs: Vec::new(),
            created: crate::utc::now_iso8601(),
            phi_nominal: None,
        }
    }

    /// Set the random seed (builder style).
    pub fn with_seed(mut self, seed: u64) -> Self {
        self.seed = Some(seed);
        self
    }

    /// Record an input file: its path as given and the SHA-256 of its content.
    pub fn add_input(&mut self, path: impl AsRef<Path>) -> std::io::Result<()> {
        let path = path.as_ref();
        let hash = sha256_file(path)?;
        self.inputs.push((path.to_string_lossy().into_owned(), hash));
        Ok(())
    }

    /// The record as `oobleck.*` string key-values (see the module documentation).
    pub fn to_key_values(&self) -> Vec<(String, String)> {
        let mut kv = vec![
            (key("tool"), self.tool.clone()),
            (key("version"), self.version.clone()),
            (key("created"), self.created.clone()),
            (key("parameters"), self.parameters.clone()),
        ];
        if let Some(commit) = &self.commit {
            kv.push((key("commit"), commit.clone()));
        }
        if let Some(seed) = self.seed {
            kv.push((key("seed"), seed.to_string()));
        }
        if let Some(phi) = self.phi_nominal {
            kv.push((key("phi_nominal"), phi.to_string()));
        }
        if let Some(threads) = self.threads {
            kv.push((key("threads"), threads.to_string()));
        }
        for (i, arg) in self.command_line.iter().enumerate() {
            kv.push((format!("{PREFIX}command_line.{i}"), arg.clone()));
        }
        for (i, (path, hash)) in self.inputs.iter().enumerate() {
            kv.push((format!("{PREFIX}input.{i}.path"), path.clone()));
            kv.push((format!("{PREFIX}input.{i}.sha256"), hash.clone()));
        }
        kv
    }

    /// Rebuild a record from key-values; keys that are not provenance keys
    /// (other `oobleck.*` metadata, `ARROW:schema`, ...) are ignored.
    pub fn from_key_values<I, K, V>(kv: I) -> Result<Self, ProvenanceError>
    where
        I: IntoIterator<Item = (K, V)>,
        K: AsRef<str>,
        V: AsRef<str>,
    {
        let map: std::collections::BTreeMap<String, String> =
            kv.into_iter().map(|(k, v)| (k.as_ref().to_string(), v.as_ref().to_string())).collect();
        let get = |name: &str| -> Result<String, ProvenanceError> {
            let k = key(name);
            map.get(&k).cloned().ok_or(ProvenanceError::Missing(k))
        };
        let seed = optional::<u64>(&map, "seed")?;
        let phi_nominal = match map.get(&key("phi_nominal")) {
            None => None,
            Some(v) => Some(v.parse::<f64>().ok().filter(|p| *p > 0.0 && *p < 1.0).ok_or_else(|| ProvenanceError::BadValue {
                key: key("phi_nominal"),
                value: v.clone(),
                reason: "not a volume fraction in (0, 1)".into(),
            })?),
        };
        let threads = optional::<usize>(&map, "threads")?;
        let command_line = indexed(&map, "command_line.", "")?;
        let paths = indexed(&map, "input.", ".path")?;
        let hashes = indexed(&map, "input.", ".sha256")?;
        if paths.len() != hashes.len() {
            let i = paths.len().min(hashes.len());
            let which = if paths.len() < hashes.len() { "path" } else { "sha256" };
            return Err(ProvenanceError::Gap(format!("{PREFIX}input.{i}.{which}")));
        }
        for (i, h) in hashes.iter().enumerate() {
            if h.len() != 64 || !h.bytes().all(|b| b.is_ascii_hexdigit()) {
                return Err(ProvenanceError::BadValue {
                    key: format!("{PREFIX}input.{i}.sha256"),
                    value: h.clone(),
                    reason: "not 64 hexadecimal digits".into(),
                });
            }
        }
        Ok(Provenance {
            tool: get("tool")?,
            version: get("version")?,
            commit: map.get(&key("commit")).cloned(),
            command_line,
            parameters: get("parameters")?,
            seed,
            threads,
            inputs: paths.into_iter().zip(hashes).collect(),
            created: get("created")?,
            phi_nominal,
        })
    }
}

/// `oobleck.<name>`.
fn key(name: &str) -> String {
    format!("{PREFIX}{name}")
}

/// The optional key `oobleck.<name>` of `map` parsed as a `T`; absent: `None`.
fn optional<T: std::str::FromStr>(map: &std::collections::BTreeMap<String, String>, name: &str) -> Result<Option<T>, ProvenanceError>
where
    T::Err: std::fmt::Display,
{
    let k = key(name);
    match map.get(&k) {
        None => Ok(None),
        Some(v) => v.parse::<T>().map(Some).map_err(|e| ProvenanceError::BadValue { key: k, value: v.clone(), reason: e.to_string() }),
    }
}

/// Values of the keys `oobleck.<head><i><tail>` for i = 0, 1, ..., which must be contiguous.
fn indexed(map: &std::collections::BTreeMap<String, String>, head: &str, tail: &str) -> Result<Vec<String>, ProvenanceError> {
    let prefix = key(head);
    let mut found: Vec<(usize, String)> = Vec::new();
    for (k, v) in map.range(prefix.clone()..) {
        let Some(rest) = k.strip_prefix(&prefix) else { break };
        let Some(index) = rest.strip_suffix(tail) else { continue };
        // `input.0.path` must not be taken as index "0.path" when tail is empty.
        if let Ok(i) = index.parse::<usize>() {
            if index.bytes().all(|b| b.is_ascii_digit()) {
                found.push((i, v.clone()));
            }
        }
    }
    found.sort_by_key(|(i, _)| *i);
    for (expect, (i, _)) in found.iter().enumerate() {
        if *i != expect {
            return Err(ProvenanceError::Gap(format!("{prefix}{expect}{tail}")));
        }
    }
    Ok(found.into_iter().map(|(_, v)| v).collect())
}

/// Longest chain of runs [`nominal_phi`] follows back to their packing (a run from the end
/// state of a run from the end state of ...).
const MAX_CHAIN: usize = 16;

/// The volume fraction asked of `oobleck-pack` (its parameter `phi`) for the packing of the
/// file `provenance` describes: the `phi` of a packing made by `oobleck-pack`; for a file of
/// `oobleck-shear`, the `phi_nominal` it recorded at its start; for a run that recorded none
/// (written before it did), its input 0 (the packing, `--packing`), read at the path the
/// provenance records (relative to the current directory) when its SHA-256 is the recorded
/// one, and so on back along a chain of runs.
///
/// None when unknown: the packing was not made by `oobleck-pack` (an imported packing), or
/// an old run's input is missing, moved or changed.
pub fn nominal_phi(provenance: &Provenance) -> Option<f64> {
    let mut prov = provenance.clone();
    for _ in 0..MAX_CHAIN {
        match prov.tool.as_str() {
            "oobleck-pack" => {
                let table = prov.parameters.parse::<toml::Table>().ok()?;
                return table.get("phi").and_then(toml::Value::as_float);
            }
            "oobleck-shear" if prov.phi_nominal.is_some() => return prov.phi_nominal,
            "oobleck-shear" => {}
            _ => return None,
        }
        let (path, hash) = prov.inputs.first()?;
        let path = Path::new(path);
        if sha256_file(path).ok().as_ref() != Some(hash) {
            return None;
        }
        prov = read_packing(path).ok()?.provenance;
    }
    None
}

/// SHA-256 of a file's content, lowercase hexadecimal (64 digits).
pub fn sha256_file(path: impl AsRef<Path>) -> std::io::Result<String> {
    let mut file = File::open(path)?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = match file.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        hasher.update(&buf[..n]);
    }
    let digest = hasher.finalize();
    Ok(digest.iter().map(|b| format!("{b:02x}")).collect())
}
