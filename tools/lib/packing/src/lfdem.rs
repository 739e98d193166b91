//! Import (and export) of the text configurations of the C++ LF-DEM code
//! (Mari, Seto, Morris & Denn, J. Rheol. 58, 1693, 2014; github.com/rmari/LF_DEM).
//!
//! File layout:
//! ```text
//! # np1 np2 vf lx ly lz vf1 vf2 disp
//! # 300 200 0.6 20 20 20 0.3 0.3 0
//! x y z a          <- one line per sphere, the first np1 of species 0, then np2 of species 1
//! ```
//! Header fields are matched by name (any order; `vf1`, `vf2` optional, unknown names
//! ignored). LF-DEM axes are x flow, y vorticity, z gradient, box `[0,lx]x[0,ly]x[0,lz]`;
//! `ly = 0` is a 2D monolayer in the x-z plane. oobleck has x flow, y gradient, z
//! vorticity, so `ours = (x, z_lfdem, y_lfdem)` for positions and box edges, and the
//! Lees-Edwards offset (the shift `disp` of the image above in the gradient direction)
//! becomes `le_offset = disp mod lx`. In 2D the oobleck slab thickness `lz` is set to
//! twice the largest radius (the convention of [`crate::generate()`]).
//!
//! Units: all lengths are divided by the smallest radius in the file, so the smallest
//! sphere has radius 1 (the factor is returned as [`LfdemConfig::scale`]). Spheres are
//! wrapped into the primary box. Every problem is reported with its 1-based line number;
//! the parser never panics.

use oobleck_geometry::particles::Particles;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};
use std::path::Path;
use thiserror::Error;

/// Header fields that must be present.
const REQUIRED_FIELDS: [&str; 7] = ["np1", "np2", "vf", "lx", "ly", "lz", "disp"];
/// Numbers per sphere line: x y z a.
const PARTICLE_FIELDS: usize = 4;
/// Largest sphere count accepted from a header (guards allocations on corrupt files).
const MAX_FILE_PARTICLES: f64 = 1e9;

/// What was wrong with an LF-DEM file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LfdemError {
    /// The file could not be read.
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    /// A header line is missing or does not start with `#`.
    #[error("line {line}: expected a header line starting with '#' ({expected})")]
    MissingHeader { line: usize, expected: &'static str },
    /// Header names and values differ in number.
    #[error("line 2: {values} header values for {names} header names on line 1")]
    HeaderMismatch { names: usize, values: usize },
    /// A required header field is absent.
    #[error("line 1: header field '{name}' is missing (need np1 np2 vf lx ly lz disp)")]
    MissingField { name: &'static str },
    /// A header value is not a number or out of range.
    #[error("line 2: header field {name} = '{text}': {reason}")]
    BadHeaderValue { name: String, text: String, reason: &'static str },
    /// A sphere line has the wrong number of fields.
    #[error("line {line}: expected {PARTICLE_FIELDS} numbers 'x y z a', found {found} fields")]
    FieldCount { line: usize, found: usize },
    /// A sphere line holds something that is not a finite number.
    #[error("line {line}: field {column} ('{text}') is not a finite number")]
    BadNumber { line: usize, column: usize, text: String },
    /// A sphere radius that is not positive.
    #[error("line {line}: radius {radius} must be positive")]
    BadRadius { line: usize, radius: f64 },
    /// A 2D (ly = 0) file with a sphere off the plane y = 0.
    #[error("line {line}: y = {y} but the header has ly = 0 (2D monolayer needs y = 0)")]
    OffPlane { line: usize, y: f64 },
    /// Lengths in units of the smallest radius that are not finite (a tiny radius, huge coordinates).
    #[error("line {line}: with the smallest radius {a_min} (this line) as unit, {what} is not a finite number")]
    Overflow { line: usize, a_min: f64, what: &'static str },
    /// More or fewer sphere lines than np1 + np2.
    #[error("line {line}: found {found} sphere lines, the header announces np1 + np2 = {expected}")]
    ParticleCount { line: usize, expected: usize, found: usize },
}

/// Header values as written in the file (LF-DEM axes and units).
#[derive(Clone, Debug, PartialEq)]
pub struct LfdemHeader {
    /// Spheres of species 0.
    pub np1: usize,
    /// Spheres of species 1.
    pub np2: usize,
    /// Volume (area) fraction announced by the file.
    pub vf: f64,
    /// Flow edge.
    pub lx: f64,
    /// Vorticity edge (0 in 2D).
    pub ly: f64,
    /// Gradient edge.
    pub lz: f64,
    /// Fraction of species 0, if present.
    pub vf1: Option<f64>,
    /// Fraction of species 1, if present.
    pub vf2: Option<f64>,
    /// Lees-Edwards shear displacement.
    pub disp: f64,
}

/// An imported configuration in oobleck axes and units.
#[derive(Clone, Debug, PartialEq)]
pub struct LfdemConfig {
    /// Box in oobleck axes, lengths in units of the smallest radius.
    pub simbox: SimBox,
    /// Spheres (species 0: first np1 lines, species 1: the rest), smallest radius 1.
    pub particles: Particles,
    /// The raw header.
    pub header: LfdemHeader,
    /// Factor that turned file lengths into oobleck lengths (1 / smallest file radius).
    pub scale: f64,
}

/// Read and parse an LF-DEM configuration file.
pub fn read_lfdem(path: &Path) -> Result<LfdemConfig, LfdemError> {
    let text = std::fs::read_to_string(path).map_err(|e| LfdemError::Io { path: path.display().to_string(), message: e.to_string() })?;
    parse_lfdem(&text)
}

/// Parse the text of an LF-DEM configuration (see the module doc for the mapping).
pub fn parse_lfdem(text: &str) -> Result<LfdemConfig, LfdemError> {
    let mut lines = text.lines().enumerate().map(|(k, l)| (k + 1, l));
    let names = header_tokens(lines.next(), 1, "field names: # np1 np2 vf lx ly lz vf1 vf2 disp")?;
    let values = header_tokens(lines.next(), 2, "field values")?;
    let header = parse_header(&names, &values)?;
    let expected = header.np1 + header.np2;
    let two_d = header.ly == 0.0;
    // a sphere line has at least 8 bytes: never reserve more than the text can hold
    let mut raw: Vec<([f64; 3], f64)> = Vec::with_capacity(expected.min(text.len() / 8 + 1));
    let mut last_line = 2;
    let mut smallest = (f64::INFINITY, 0);
    for (line, content) in lines {
        last_line = line;
        if content.trim().is_empty() {
            continue;
        }
        if raw.len() == expected {
            return Err(LfdemError::ParticleCount { line, expected, found: raw.len() + 1 });
        }
        let fields: Vec<&str> = content.split_whitespace().collect();
        if fields.len() != PARTICLE_FIELDS {
            return Err(LfdemError::FieldCount { line, found: fields.len() });
        }
        let mut v = [0.0; PARTICLE_FIELDS];
        for (column, (slot, text)) in v.iter_mut().zip(&fields).enumerate() {
            *slot = text.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| LfdemError::BadNumber {
                line,
                column: column + 1,
                text: text.to_string(),
            })?;
        }
        if v[3] <= 0.0 {
            return Err(LfdemError::BadRadius { line, radius: v[3] });
        }
        if two_d && v[1] != 0.0 {
            return Err(LfdemError::OffPlane { line, y: v[1] });
        }
        if v[3] < smallest.0 {
            smallest = (v[3], line);
        }
        raw.push(([v[0], v[1], v[2]], v[3]));
    }
    if raw.len() != expected {
        return Err(LfdemError::ParticleCount { line: last_line, expected, found: raw.len() });
    }
    let cfg = to_oobleck(header, &raw);
    let b = &cfg.simbox;
    let what = if !cfg.scale.is_finite() {
        Some("1/radius")
    } else if ![b.lx, b.ly, b.lz, b.le_offset].iter().all(|x| x.is_finite()) {
        Some("a box edge")
    } else if !cfg.particles.radius.iter().all(|a| a.is_finite()) {
        Some("a radius")
    } else if !cfg.particles.position.iter().all(|r| r.iter().all(|x| x.is_finite())) {
        Some("a position")
    } else {
        None
    };
    match what {
        Some(what) => Err(LfdemError::Overflow { line: smallest.1, a_min: smallest.0, what }),
        None => Ok(cfg),
    }
}

/// Tokens of a header line after its leading '#'.
fn header_tokens<'a>(line: Option<(usize, &'a str)>, number: usize, expected: &'static str) -> Result<Vec<&'a str>, LfdemError> {
    match line {
        Some((_, l)) if l.trim_start().starts_with('#') => Ok(l.trim_start()[1..].split_whitespace().collect()),
        _ => Err(LfdemError::MissingHeader { line: number, expected }),
    }
}

fn parse_header(names: &[&str], values: &[&str]) -> Result<LfdemHeader, LfdemError> {
    if names.len() != values.len() {
        return Err(LfdemError::HeaderMismatch { names: names.len(), values: values.len() });
    }
    for name in REQUIRED_FIELDS {
        if !names.contains(&name) {
            return Err(LfdemError::MissingField { name });
        }
    }
    let lookup = |name: &str| names.iter().position(|n| *n == name).map(|k| values[k]);
    let bad = |name: &str, text: &str, reason: &'static str| LfdemError::BadHeaderValue {
        name: name.to_string(),
        text: text.to_string(),
        reason,
    };
    let number = |name: &str| -> Result<Option<f64>, LfdemError> {
        match lookup(name) {
            None => Ok(None),
            Some(t) => t.parse::<f64>().ok().filter(|x| x.is_finite()).map(Some).ok_or_else(|| bad(name, t, "not a finite number")),
        }
    };
    let required = |name: &str| number(name).map(|v| v.unwrap_or_default());
    let count = |name: &str| -> Result<usize, LfdemError> {
        let v = required(name)?;
        if v < 0.0 || v.fract() != 0.0 || v > MAX_FILE_PARTICLES {
            return Err(bad(name, lookup(name).unwrap_or_default(), "must be a non-negative integer"));
        }
        Ok(v as usize)
    };
    let (np1, np2) = (count("np1")?, count("np2")?);
    if np1 + np2 == 0 {
        return Err(bad("np1", lookup("np1").unwrap_or_default(), "np1 + np2 must be at least 1"));
    }
    let (lx, ly, lz) = (required("lx")?, required("ly")?, required("lz")?);
    for (name, v) in [("lx", lx), ("lz", lz)] {
        if v <= 0.0 {
            return Err(bad(name, lookup(name).unwrap_or_default(), "box edge must be positive"));
        }
    }
    if ly < 0.0 {
        return Err(bad("ly", lookup("ly").unwrap_or_default(), "box edge must be positive (or 0 for 2D)"));
    }
    Ok(LfdemHeader { np1, np2, vf: required("vf")?, lx, ly, lz, vf1: number("vf1")?, vf2: number("vf2")?, disp: required("disp")? })
}

/// Map LF-DEM axes and units onto oobleck's.
fn to_oobleck(header: LfdemHeader, raw: &[([f64; 3], f64)]) -> LfdemConfig {
    let a_min = raw.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
    let a_max = raw.iter().map(|r| r.1).fold(0.0, f64::max);
    let scale = 1.0 / a_min;
    let mut simbox = if header.ly == 0.0 {
        SimBox::new_2d(header.lx * scale, header.lz * scale, 2.0 * a_max * scale)
    } else {
        SimBox::new_3d(header.lx * scale, header.lz * scale, header.ly * scale)
    };
    let offset = (header.disp * scale).rem_euclid(simbox.lx);
    simbox.le_offset = if offset < simbox.lx { offset } else { 0.0 };
    let mut position = Vec::with_capacity(raw.len());
    let mut radius = Vec::with_capacity(raw.len());
    let mut species = Vec::with_capacity(raw.len());
    for (k, ([x, y, z], a)) in raw.iter().enumerate() {
        let mut r = Vec3::new(x * scale, z * scale, y * scale);
        simbox.wrap(&mut r);
        if simbox.dim == Dim::Two {
            r.z = 0.0;
        }
        position.push(r);
        radius.push(a * scale);
        species.push(u32::from(k >= header.np1));
    }
    LfdemConfig { simbox, particles: Particles { position, radius, species }, header, scale }
}

/// Write a packing in the LF-DEM format (the inverse mapping of [`parse_lfdem`], lengths
/// unchanged). Species 0 must come first; every other label is written as species 1
/// (the format has two groups). Returns `None` if a species-0 sphere follows another one.
pub fn to_lfdem_string(simbox: &SimBox, particles: &Particles) -> Option<String> {
    let np1 = particles.species.iter().take_while(|&&s| s == 0).count();
    if particles.species[np1..].contains(&0) {
        return None;
    }
    let np2 = particles.len() - np1;
    let part = |range: std::ops::Range<usize>| oobleck_geometry::particles::solid_measure(&particles.radius[range], simbox.dim);
    let measure = simbox.measure();
    let (vf1, vf2) = (part(0..np1) / measure, part(np1..particles.len()) / measure);
    let ly = if simbox.dim == Dim::Three { simbox.lz } else { 0.0 };
    let mut out = String::new();
    out.push_str("# np1 np2 vf lx ly lz vf1 vf2 disp\n");
    out.push_str(&format!("# {np1} {np2} {} {} {ly} {} {vf1} {vf2} {}\n", vf1 + vf2, simbox.lx, simbox.ly, simbox.le_offset));
    for (r, a) in particles.position.iter().zip(&particles.radius) {
        let y = if simbox.dim == Dim::Three { r.z } else { 0.0 };
        out.push_str(&format!("{} {y} {} {a}\n", r.x, r.y));
    }
    Some(out)
}
