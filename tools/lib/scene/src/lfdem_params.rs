//! Translation of a parameter file of the C++ LF-DEM code (ryseto/LF_DEM, read as its
//! commit [`LFDEM_COMMIT`] reads it) into a complete oobleck scene (TOML), for rerunning
//! a scene of that code:
//!
//! ```text
//! oobleck-pack --from-lfdem CONF.dat -o pack.h5
//! oobleck-shear --from-lfdem-params PARAMS.txt --scene-out scene.toml
//! oobleck-shear --scene scene.toml --packing pack.h5 --out run
//! ```
//!
//! [`parse`] reads the file as that code does (`SimulationInit.cpp`,
//! `Simulation::readParameterFile`; `global.h`, `removeBlank`, `Str2KeyValue`, `getSuffix`,
//! `str2bool`): statements `key = value;`, whitespace anywhere in a statement ignored,
//! `/* ... */` comments between statements; the keys and the kind of each value are those
//! of `Simulation::autoSetParameters`. A force or a time carries a unit suffix (`2000h`,
//! `1e-3h`, `0.5kn`; the suffixes of `unit_longname` in the `Simulation` constructor,
//! `Simulation.cpp`). Stricter than that code, never more lenient about meaning:
//! - a key given twice is refused (that code silently takes the last one);
//! - a comment inside a statement, a `;` inside a comment, an empty statement and a last
//!   statement without `;` are refused (that code keeps only the text after a statement's
//!   last comment, splits at every `;`, and ignores a last statement without `;`);
//! - a plain number with trailing letters is refused (that code's `atof` drops them);
//! - `// ...` line comments are accepted between statements, although that code itself
//!   refuses them (`// is not the syntax to comment out`): a file that uses them is not a
//!   file that code has run.
//!
//! Every parameter the file does not set takes the C++ code's own default
//! (`SimulationInit.cpp`, `Simulation::setDefaultParameters`, with the input scale `h`
//! of a run `LF_DEM -r 1h`), not oobleck's: among those that matter, `friction_model = 1`
//! (Coulomb friction) with `mu_static = 1` and `kt = 0.5kn`, `kn = 2000h`,
//! `time_end = 10h`, `time_interval_output_config = 1e-1h`, `out_data_interaction = true`.
//!
//! [`to_scene_toml`] maps them (the table of [`to_scene_toml`]; rate control in
//! hydrodynamic units is the only case translated: forces in `F0 = 6 pi eta0 a^2
//! gamma_dot`, times in `1/gamma_dot`, so a time is a strain) and relies on these facts of
//! the C++ source:
//! - `mu_dynamic < 0` means `mu_dynamic = mu_static` (`System.cpp`,
//!   `System::setupParametersContacts`), as does the default `-1`;
//! - `friction_model` 0 no friction (`mu_static` set to 0), 1 Coulomb, 2 and 3 the
//!   critical-load laws, 5 and 6 a maximum tangential force (`Contact.cpp`,
//!   `Contact::init` and the `frictionlaw_*` functions; `System::setupParametersContacts`);
//!   a given `critical_load` switches to 2 (`SimulationInit.cpp`,
//!   `Simulation::assertParameterCompatibility`);
//! - a non-positive `contact_relaxation_time` makes the normal in-contact resistance the
//!   lubrication's `1/delta`, a non-positive `contact_relaxation_time_tan` the tangential one
//!   `log(1/delta)`, and a positive `contact_relaxation_time_tan` with lubrication is an
//!   error of that code (`ContactDashpot.cpp`, `ContactDashpot::setDashpotResistanceCoeffs`);
//! - a time in `h` is a strain for `time_end` and the output intervals
//!   (`SimulationInit.cpp`, `Simulation::tagStrainParameters`,
//!   `Simulation::resolveTimeOrStrainParameters`; `Simulation.cpp`, `Simulation::keepRunning`);
//! - the adaptive step is `disp_max` over the fastest particle's (or sliding contact's)
//!   non-affine speed, capped at a strain `disp_max` per step, then at `dt_max` and raised to
//!   `dt_min` when those are positive (`System.cpp`, `System::adaptTimeStep`);
//! - `integration_method` 0 Euler, 1 predictor-corrector, anything else an error
//!   (`System.cpp`, `System::setupParametersIntegrator`); `lubrication_model` `none`,
//!   `normal`, `tangential` (`System::setupParametersLubrication`; `ParameterSet.h`);
//! - `sd_coeff` scales the one-body translational and rotational drags alike (`System.cpp`,
//!   the `FUvalue`/`TWvalue` of the resistance matrix).
//!
//! Whatever cannot be mapped is refused ([`LfdemParamsError`]), naming the file, the
//! parameter and why: unknown keys, known keys with no oobleck counterpart (listed by name),
//! unit suffixes other than `h` where the value matters, values outside oobleck's ranges.

use crate::{Scene, SceneError};
use oobleck::contact::ContactModel;
use oobleck::integrate::Integrator;
use oobleck::lubrication::{Lubrication, Regularisation};
use oobleck::onebody::OneBody;
use oobleck::protocol::ControlMode;
use oobleck_formats::UnitSystem;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use thiserror::Error;

/// The commit of ryseto/LF_DEM whose parameter reading and defaults this module follows.
pub const LFDEM_COMMIT: &str = "00fa7cc0";

/// Where the C++ code's defaults are set.
pub const DEFAULTS_SOURCE: &str = "SimulationInit.cpp, Simulation::setDefaultParameters";

/// Letters that start a unit suffix in the C++ code's `getSuffix` (`global.h`): every
/// lower-case letter but `e`, which stays part of a number's exponent (`1e-3h`).
const SUFFIX_LETTERS: &str = "abcdfghijklmnopqrstuvwxyz";

/// How the C++ code reads a parameter's value (`Simulation::autoSetParameters`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A force with a unit suffix (`str2DimensionalValue("force", ...)`).
    Force,
    /// A time with a unit suffix (`str2DimensionalValue("time", ...)`).
    Time,
    /// A plain number (`atof`).
    Number,
    /// An integer (`atoi`).
    Integer,
    /// `true` or `false` (`str2bool`).
    Boolean,
    /// A word, such as `tangential`.
    Text,
}

/// Every key `Simulation::autoSetParameters` (`SimulationInit.cpp`) accepts, with the kind
/// of its value and its default from `Simulation::setDefaultParameters` (the input scale
/// written as `h`; `None`: no default, the parameter is off unless given).
const KEYS: &[(&str, Kind, Option<&str>)] = &[
    ("simulation_mode", Kind::Integer, Some("0")),
    ("lubrication_model", Kind::Text, Some("tangential")),
    ("friction_model", Kind::Integer, Some("1")),
    ("repulsion", Kind::Force, None),
    ("cohesion", Kind::Force, None),
    ("brownian", Kind::Force, None),
    ("critical_load", Kind::Force, None),
    ("monolayer", Kind::Boolean, Some("false")),
    ("repulsive_length", Kind::Number, Some("0.05")),
    ("repulsive_max_length", Kind::Number, Some("-1")),
    ("vdW_coeffient", Kind::Number, Some("-1")),
    ("vdW_singularity_cutoff", Kind::Number, Some("0.1")),
    ("lub_reduce_parameter", Kind::Number, Some("1e-3")),
    ("contact_relaxation_time", Kind::Time, Some("1e-3h")),
    ("contact_relaxation_time_tan", Kind::Time, Some("-1h")),
    ("disp_max", Kind::Number, Some("1e-3")),
    ("dt_max", Kind::Number, Some("-1")),
    ("dt_min", Kind::Number, Some("-1")),
    ("time_end", Kind::Time, Some("10h")),
    ("integration_method", Kind::Integer, Some("1")),
    ("lub_max_gap", Kind::Number, Some("0.5")),
    ("interaction_range", Kind::Number, Some("-1")),
    ("sd_coeff", Kind::Number, Some("1")),
    ("kn", Kind::Force, Some("2000h")),
    ("kt", Kind::Force, Some("0.5kn")),
    ("kr", Kind::Force, Some("0kn")),
    ("dt", Kind::Number, Some("1e-4")),
    ("Pe_switch", Kind::Number, Some("5")),
    ("mu_static", Kind::Number, Some("1")),
    ("mu_dynamic", Kind::Number, Some("-1")),
    ("mu_rolling", Kind::Number, Some("0")),
    ("time_interval_output_config", Kind::Time, Some("1e-1h")),
    ("time_interval_output_data", Kind::Time, Some("1e-2h")),
    ("log_time_interval", Kind::Boolean, Some("false")),
    ("initial_log_time", Kind::Time, Some("1e-4h")),
    ("nb_output_data_log_time", Kind::Integer, Some("100")),
    ("nb_output_config_log_time", Kind::Integer, Some("100")),
    ("out_data_particle", Kind::Boolean, Some("true")),
    ("out_data_interaction", Kind::Boolean, Some("true")),
    ("out_data_vel_components", Kind::Boolean, Some("false")),
    ("origin_zero_flow", Kind::Boolean, Some("true")),
    ("auto_determine_knkt", Kind::Boolean, Some("false")),
    ("overlap_target", Kind::Number, Some("0.05")),
    ("disp_tan_target", Kind::Number, Some("0.05")),
    ("memory_strain_avg", Kind::Number, Some("0.01")),
    ("memory_strain_k", Kind::Number, Some("0.02")),
    ("start_adjust", Kind::Number, Some("0.2")),
    ("min_kn_auto_det", Kind::Force, Some("1000h")),
    ("max_kn_auto_det", Kind::Force, Some("1000000h")),
    ("min_kt_auto_det", Kind::Force, Some("1000h")),
    ("max_kt_auto_det", Kind::Force, Some("1000000h")),
    ("min_dt_auto_det", Kind::Number, Some("1e-7")),
    ("max_dt_auto_det", Kind::Number, Some("1e-3")),
    ("rest_threshold", Kind::Number, Some("1e-4")),
    ("ft_max", Kind::Force, None),
    ("fixed_dt", Kind::Boolean, Some("false")),
    ("theta_shear", Kind::Number, Some("0")),
    ("strain_reversal", Kind::Number, None),
    ("event_handler", Kind::Text, Some("")),
    ("out_particle_stress", Kind::Text, Some("")),
    ("out_bond_order_parameter6", Kind::Boolean, Some("false")),
    ("out_binary_conf", Kind::Boolean, Some("false")),
    ("np_fixed", Kind::Integer, Some("0")),
    ("keep_input_strain", Kind::Boolean, Some("false")),
    ("brownian_relaxation_time", Kind::Number, Some("1")),
];

/// Text parameters whose double quotes the C++ code removes (`autoSetParameters`).
const QUOTE_STRIPPED: &[&str] = &["event_handler", "out_particle_stress"];

/// The unit of a force or a time: its suffix in the file (`unit_longname`, `Simulation.cpp`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Unit {
    /// `h`: hydrodynamic, force `F0 = 6 pi eta0 a^2 gamma_dot`, time `1/gamma_dot`.
    Hydro,
    /// `r`: the repulsive force scale (`repulsion`).
    Repulsion,
    /// `b`: the Brownian force scale `kT/a` (`brownian`).
    Brownian,
    /// `c`: the cohesive force (`cohesion`).
    Cohesion,
    /// `cl`: the critical load (`critical_load`).
    CriticalLoad,
    /// `ft`: the maximum tangential force (`ft_max`).
    FtMax,
    /// `kn`: relative to the normal stiffness.
    Kn,
    /// `kt`: relative to the tangential stiffness.
    Kt,
    /// `kr`: relative to the rolling stiffness.
    Kr,
    /// `s`: proportional to the imposed shear stress (stress control).
    Stress,
}

impl Unit {
    /// Every unit with its suffix.
    const ALL: [(Unit, &'static str); 10] = [
        (Unit::Hydro, "h"),
        (Unit::Repulsion, "r"),
        (Unit::Brownian, "b"),
        (Unit::Cohesion, "c"),
        (Unit::CriticalLoad, "cl"),
        (Unit::FtMax, "ft"),
        (Unit::Kn, "kn"),
        (Unit::Kt, "kt"),
        (Unit::Kr, "kr"),
        (Unit::Stress, "s"),
    ];

    /// The unit of a suffix, if the C++ code knows it.
    pub fn from_suffix(suffix: &str) -> Option<Unit> {
        Unit::ALL.iter().find(|(_, s)| *s == suffix).map(|(u, _)| *u)
    }

    /// The suffix as written in a parameter file.
    pub fn suffix(self) -> &'static str {
        Unit::ALL.iter().find(|(u, _)| *u == self).map(|(_, s)| *s).unwrap_or("?")
    }

    /// What a value in this unit means, for error messages.
    pub fn meaning(self) -> &'static str {
        match self {
            Unit::Hydro => "hydrodynamic units (force 6 pi eta0 a^2 gamma_dot, time 1/gamma_dot)",
            Unit::Repulsion => "units of the repulsive force `repulsion`",
            Unit::Brownian => "Brownian units (the thermal force kT/a)",
            Unit::Cohesion => "units of the cohesive force `cohesion`",
            Unit::CriticalLoad => "units of the critical load `critical_load`",
            Unit::FtMax => "units of the maximum tangential force `ft_max`",
            Unit::Kn => "units of the normal stiffness kn",
            Unit::Kt => "units of the tangential stiffness kt",
            Unit::Kr => "units of the rolling stiffness kr",
            Unit::Stress => "units proportional to the imposed shear stress (stress control)",
        }
    }
}

/// A parameter's value as read, in the file's own units.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A plain number.
    Number(f64),
    /// An integer.
    Integer(i64),
    /// `true` or `false`.
    Boolean(bool),
    /// A word (double quotes removed where the C++ code removes them).
    Text(String),
    /// A force or a time and its unit: `2000h` is `value` 2000 in [`Unit::Hydro`].
    Dimensional {
        /// The number before the suffix.
        value: f64,
        /// The unit the suffix names.
        unit: Unit,
    },
}

/// Where a parameter's value comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// Set in the file, at this line (1-based: where the statement's text starts).
    File {
        /// Line of the statement.
        line: usize,
    },
    /// Not in the file: the C++ code's default ([`DEFAULTS_SOURCE`]).
    Default,
}

impl fmt::Display for Origin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Origin::File { line } => write!(f, "line {line}"),
            Origin::Default => write!(f, "LF-DEM default"),
        }
    }
}

/// One parameter: the value's text (whitespace removed, as the C++ code reads it), the
/// value and where it comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// The value as written, without whitespace (`0.5kn`).
    pub text: String,
    /// The value read.
    pub value: Value,
    /// File line or default.
    pub origin: Origin,
}

/// The parameters of an LF-DEM run: every key with a value, from the file or the C++
/// code's default.
#[derive(Clone, Debug, PartialEq)]
pub struct LfdemParams {
    entries: BTreeMap<&'static str, Entry>,
}

impl LfdemParams {
    /// The parameter `key` (None: a key without default that the file does not set, or not a key).
    pub fn get(&self, key: &str) -> Option<&Entry> {
        self.entries.get(key)
    }

    /// The parameters the file sets, in key order.
    pub fn from_file(&self) -> impl Iterator<Item = (&'static str, &Entry)> {
        self.entries.iter().filter(|(_, e)| e.origin != Origin::Default).map(|(k, e)| (*k, e))
    }
}

/// A parameter that cannot be translated, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct Refusal {
    /// The LF-DEM parameter.
    pub key: String,
    /// Its value as written.
    pub value: String,
    /// File line or default.
    pub origin: Origin,
    /// Why it cannot be translated.
    pub why: String,
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {} ({}): {}", self.key, self.value, self.origin, self.why)
    }
}

/// Why a parameter file cannot be read or translated; every variant names the file.
#[derive(Debug, Error)]
pub enum LfdemParamsError {
    /// The file's structure (statements, comments).
    #[error("{file}:{line}: {message}")]
    Syntax {
        /// The parameter file.
        file: String,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A key the C++ code does not know (it would stop with "keyword ... is not associated with an parameter").
    #[error("{file}:{line}: unknown LF-DEM parameter `{key}`: not a key of the C++ code (SimulationInit.cpp, Simulation::autoSetParameters){hint}")]
    UnknownKey {
        /// The parameter file.
        file: String,
        /// 1-based line.
        line: usize,
        /// The key.
        key: String,
        /// "; did you mean ...?" or empty.
        hint: String,
    },
    /// A value that does not read as its parameter's kind.
    #[error("{file}:{line}: {key} = {value}: {why}")]
    BadValue {
        /// The parameter file.
        file: String,
        /// 1-based line.
        line: usize,
        /// The parameter.
        key: String,
        /// Its value as written.
        value: String,
        /// What is wrong.
        why: String,
    },
    /// A key given twice.
    #[error("{file}: {key} is given twice (lines {first} and {second}); the C++ code would silently take the last one, this translator refuses to choose: remove one")]
    Duplicate {
        /// The parameter file.
        file: String,
        /// The parameter.
        key: String,
        /// Line of the first statement.
        first: usize,
        /// Line of the second.
        second: usize,
    },
    /// Parameters with no oobleck counterpart (all of them, named).
    #[error("{file}: cannot translate to an oobleck scene: {names}\n  {details}", names = names(refusals), details = details(refusals))]
    Unmappable {
        /// The parameter file.
        file: String,
        /// Each refused parameter and why.
        refusals: Vec<Refusal>,
    },
    /// A value that maps onto a scene field outside oobleck's range.
    #[error("{file}: {param} gives {field} = {mapped}, out of oobleck's range {range}")]
    OutOfRange {
        /// The parameter file.
        file: String,
        /// The LF-DEM parameter, its value and origin: `kn = 2e9h (line 3)`.
        param: String,
        /// The scene field.
        field: String,
        /// The value it would get.
        mapped: f64,
        /// oobleck's range.
        range: String,
    },
    /// The translated scene is refused by oobleck's scene checks for another reason.
    #[error("{file}: the translated scene is refused by oobleck: {source}{from}")]
    Scene {
        /// The parameter file.
        file: String,
        /// The scene check.
        source: SceneError,
        /// " (from LF-DEM: field <- key = value (origin); ...)" for the fields the message names, or empty.
        from: String,
    },
}

/// The refused parameters' names, comma-separated.
fn names(refusals: &[Refusal]) -> String {
    refusals.iter().map(|r| r.key.as_str()).collect::<Vec<_>>().join(", ")
}

/// One line per refusal.
fn details(refusals: &[Refusal]) -> String {
    refusals.iter().map(|r| r.to_string()).collect::<Vec<_>>().join("\n  ")
}

/// The kind and default of a known key (None: not a key of the C++ code).
fn key_info(key: &str) -> Option<(&'static str, Kind, Option<&'static str>)> {
    KEYS.iter().find(|(k, _, _)| *k == key).copied()
}

/// One `key = value` statement of the file, whitespace kept.
struct Statement {
    /// 1-based line where its text starts.
    line: usize,
    /// The text between the previous `;` (or comment) and its own `;`.
    text: String,
}

/// Split the text into statements, checking comments the way the C++ code needs them.
fn statements(text: &str, file: &str) -> Result<Vec<Statement>, LfdemParamsError> {
    let syntax = |line: usize, message: String| LfdemParamsError::Syntax { file: file.into(), line, message };
    let bytes: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut current = String::new();
    let mut start = 0usize;
    let mut line = 1usize;
    let mut i = 0usize;
    while i < bytes.len() {
        let c = bytes[i];
        let next = bytes.get(i + 1).copied();
        if c == '/' && (next == Some('*') || next == Some('/')) {
            let block = next == Some('*');
            if !current.trim().is_empty() {
                return Err(syntax(line, format!("a comment inside the statement `{}`: the C++ code keeps only the text after a statement's last comment; put comments between statements", current.trim())));
            }
            let comment_line = line;
            i += 2;
            let mut closed = !block;
            while i < bytes.len() {
                if block && bytes[i] == '*' && bytes.get(i + 1) == Some(&'/') {
                    i += 2;
                    closed = true;
                    break;
                }
                if !block && bytes[i] == '\n' {
                    break;
                }
                if block && bytes[i] == ';' {
                    return Err(syntax(line, "a `;` inside a /* */ comment: the C++ code splits statements at every `;`, comments included, so it would read this file differently".into()));
                }
                if bytes[i] == '\n' {
                    line += 1;
                }
                i += 1;
            }
            if !closed {
                return Err(syntax(comment_line, "unterminated /* comment".into()));
            }
            continue;
        }
        match c {
            ';' => {
                if current.trim().is_empty() {
                    return Err(syntax(line, "an empty statement (`;` with no `key = value` before it): the C++ code stops on it".into()));
                }
                out.push(Statement { line: start, text: std::mem::take(&mut current) });
            }
            _ => {
                if !c.is_whitespace() && current.trim().is_empty() {
                    start = line;
                }
                current.push(c);
            }
        }
        if c == '\n' {
            line += 1;
        }
        i += 1;
    }
    if !current.trim().is_empty() {
        return Err(syntax(
            start,
            format!("the last statement `{}` has no `;`: the C++ code ignores it; end it with `;` or remove it", current.trim()),
        ));
    }
    Ok(out)
}

/// Read a value of `kind` from its text (whitespace already removed).
fn read_value(key: &str, kind: Kind, text: &str) -> Result<Value, String> {
    let number = |s: &str| -> Result<f64, String> {
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(format!("`{s}` is not a finite number")),
        }
    };
    match kind {
        Kind::Number => number(text).map(Value::Number).map_err(|e| format!("{e} (a plain number: no unit suffix here)")),
        Kind::Integer => text.parse::<i64>().map(Value::Integer).map_err(|_| format!("`{text}` is not an integer")),
        Kind::Boolean => match text {
            "true" => Ok(Value::Boolean(true)),
            "false" => Ok(Value::Boolean(false)),
            _ => Err("must be true or false (the C++ code stops otherwise)".into()),
        },
        Kind::Text => Ok(Value::Text(if QUOTE_STRIPPED.contains(&key) { text.replace('"', "") } else { text.to_string() })),
        Kind::Force | Kind::Time => {
            let Some(at) = text.find(|c| SUFFIX_LETTERS.contains(c)) else {
                return Err(format!(
                    "a {} needs a unit suffix, e.g. `{text}h` for hydrodynamic units (the C++ code stops without one)",
                    if kind == Kind::Force { "force" } else { "time" }
                ));
            };
            let (numeral, suffix) = text.split_at(at);
            let unit = Unit::from_suffix(suffix).ok_or_else(|| {
                let known: Vec<&str> = Unit::ALL.iter().map(|(_, s)| *s).collect();
                format!("unknown unit suffix `{suffix}` (the C++ code knows {})", known.join(", "))
            })?;
            Ok(Value::Dimensional { value: number(numeral)?, unit })
        }
    }
}

/// Read a parameter file (`text`; `file` names it in errors): every statement, then the
/// C++ code's defaults for the keys it does not set.
pub fn parse(text: &str, file: &str) -> Result<LfdemParams, LfdemParamsError> {
    let mut entries: BTreeMap<&'static str, Entry> = BTreeMap::new();
    for st in statements(text, file)? {
        let compact: String = st.text.chars().filter(|c| !c.is_whitespace()).collect();
        let Some((key, value)) = compact.split_once('=') else {
            return Err(LfdemParamsError::Syntax {
                file: file.into(),
                line: st.line,
                message: format!("`{compact}` is not `key = value`"),
            });
        };
        let Some((name, kind, _)) = key_info(key) else {
            let hint =
                crate::suggest::nearest(key, KEYS.iter().map(|(k, _, _)| *k)).map(|n| format!("; did you mean `{n}`?")).unwrap_or_default();
            return Err(LfdemParamsError::UnknownKey { file: file.into(), line: st.line, key: key.into(), hint });
        };
        if value.is_empty() && kind != Kind::Text {
            return Err(LfdemParamsError::BadValue {
                file: file.into(),
                line: st.line,
                key: name.into(),
                value: String::new(),
                why: "no value (the C++ code would read it as 0)".into(),
            });
        }
        let parsed = read_value(name, kind, value).map_err(|why| LfdemParamsError::BadValue {
            file: file.into(),
            line: st.line,
            key: name.into(),
            value: value.into(),
            why,
        })?;
        if let Some(Entry { origin: Origin::File { line: first }, .. }) = entries.get(name) {
            return Err(LfdemParamsError::Duplicate { file: file.into(), key: name.into(), first: *first, second: st.line });
        }
        entries.insert(name, Entry { text: value.into(), value: parsed, origin: Origin::File { line: st.line } });
    }
    for (name, kind, default) in KEYS {
        if let (Some(d), false) = (default, entries.contains_key(name)) {
            let value = read_value(name, *kind, d).unwrap_or_else(|e| panic!("the default of {name} reads: {e}"));
            entries.insert(name, Entry { text: d.to_string(), value, origin: Origin::Default });
        }
    }
    Ok(LfdemParams { entries })
}

/// Read and translate in one go: [`parse`] then [`to_scene_toml`].
pub fn translate(text: &str, file: &str) -> Result<String, LfdemParamsError> {
    to_scene_toml(&parse(text, file)?, file)
}

/// The state of one translation: the scene being built, the comments of its fields, the
/// parameters without effect, the refusals, and which parameters have been looked at.
struct Translator<'a> {
    params: &'a LfdemParams,
    scene: Scene,
    /// Comment lines of a scene field ("section.key").
    notes: BTreeMap<&'static str, Vec<String>>,
    /// The LF-DEM parameter a scene field's value comes from (for range errors).
    sources: BTreeMap<&'static str, &'static str>,
    /// Parameters set in the file that have no effect in oobleck, and why.
    no_effect: Vec<(&'static str, String)>,
    refusals: Vec<Refusal>,
    handled: BTreeSet<&'static str>,
}

impl<'a> Translator<'a> {
    fn new(params: &'a LfdemParams) -> Self {
        Translator {
            params,
            scene: Scene::default(),
            notes: BTreeMap::new(),
            sources: BTreeMap::new(),
            no_effect: Vec::new(),
            refusals: Vec::new(),
            handled: BTreeSet::new(),
        }
    }

    /// The parameter `key` (None: not set and without default), marked as looked at.
    fn take(&mut self, key: &'static str) -> Option<&'a Entry> {
        self.handled.insert(key);
        self.params.get(key)
    }

    /// The entry of a key that always has a value (it has a default).
    fn entry(&mut self, key: &'static str) -> &'a Entry {
        self.take(key).unwrap_or_else(|| panic!("{key} has a default"))
    }

    /// A number parameter (kind checked by [`parse`]).
    fn number(&mut self, key: &'static str) -> f64 {
        match self.entry(key).value {
            Value::Number(v) => v,
            ref other => panic!("{key} is a number, read as {other:?}"),
        }
    }

    /// An integer parameter.
    fn integer(&mut self, key: &'static str) -> i64 {
        match self.entry(key).value {
            Value::Integer(v) => v,
            ref other => panic!("{key} is an integer, read as {other:?}"),
        }
    }

    /// A boolean parameter.
    fn boolean(&mut self, key: &'static str) -> bool {
        match self.entry(key).value {
            Value::Boolean(v) => v,
            ref other => panic!("{key} is a boolean, read as {other:?}"),
        }
    }

    /// A text parameter.
    fn text(&mut self, key: &'static str) -> &'a str {
        match &self.entry(key).value {
            Value::Text(v) => v,
            other => panic!("{key} is a word, read as {other:?}"),
        }
    }

    /// A dimensional parameter's value and unit.
    fn dimensional(&mut self, key: &'static str) -> (f64, Unit) {
        match self.entry(key).value {
            Value::Dimensional { value, unit } => (value, unit),
            ref other => panic!("{key} is a force or time, read as {other:?}"),
        }
    }

    /// "key = text (origin)".
    fn describe(&self, key: &str) -> String {
        match self.params.get(key) {
            Some(e) => format!("{key} = {} ({})", e.text, e.origin),
            None => format!("{key} (not set)"),
        }
    }

    /// Refuse `key` (set or defaulted) with a reason.
    fn refuse(&mut self, key: &'static str, why: impl Into<String>) {
        self.handled.insert(key);
        let (value, origin) = match self.params.get(key) {
            Some(e) => (e.text.clone(), e.origin),
            None => (String::new(), Origin::Default),
        };
        self.refusals.push(Refusal { key: key.into(), value, origin, why: why.into() });
    }

    /// `key` has no effect in oobleck (listed at the top of the scene when the file sets it).
    fn ignore(&mut self, key: &'static str, why: impl Into<String>) {
        if let Some(Entry { origin: Origin::File { .. }, .. }) = self.take(key) {
            self.no_effect.push((key, why.into()));
        }
    }

    /// A comment line on a scene field.
    fn note(&mut self, field: &'static str, text: impl Into<String>) {
        self.notes.entry(field).or_default().push(text.into());
    }

    /// A scene field set from LF-DEM parameter `key`: the comment names it and its value.
    fn from(&mut self, field: &'static str, key: &'static str, how: impl AsRef<str>) {
        let how = how.as_ref();
        let line =
            if how.is_empty() { format!("<- LF-DEM {}", self.describe(key)) } else { format!("<- LF-DEM {}: {how}", self.describe(key)) };
        self.note(field, line);
        self.sources.entry(field).or_insert(key);
    }

    /// A time given in hydrodynamic units (a strain under rate control), or a refusal.
    fn hydro_time(&mut self, key: &'static str, why_needed: &str) -> Option<f64> {
        let (value, unit) = self.dimensional(key);
        if unit == Unit::Hydro {
            return Some(value);
        }
        self.refuse(key, format!("a time in {} (suffix `{}`): {why_needed}; only `h` (rate control in hydrodynamic units: time 1/gamma_dot, a strain) is translated", unit.meaning(), unit.suffix()));
        None
    }
}

/// The stiffnesses kn, kt, kr in hydrodynamic units, each resolved through the others
/// like the C++ code's `Simulation::resolveUnitSystem` (`kt = 0.5kn`), or why not.
fn resolve_stiffnesses(params: &LfdemParams) -> [Result<f64, String>; 3] {
    const NAMES: [&str; 3] = ["kn", "kt", "kr"];
    let read = |k: &str| match params.get(k).map(|e| &e.value) {
        Some(Value::Dimensional { value, unit }) => (*value, *unit),
        other => panic!("{k} is a force with a default, read as {other:?}"),
    };
    let mut known: [Option<f64>; 3] = [None; 3];
    for _pass in 0..NAMES.len() {
        for (i, k) in NAMES.iter().enumerate() {
            let (value, unit) = read(k);
            known[i] = known[i].or(match unit {
                Unit::Hydro => Some(value),
                Unit::Kn => known[0].map(|v| value * v),
                Unit::Kt => known[1].map(|v| value * v),
                Unit::Kr => known[2].map(|v| value * v),
                _ => None,
            });
        }
    }
    let why = |i: usize| {
        let (_, unit) = read(NAMES[i]);
        match unit {
            Unit::Hydro | Unit::Kn | Unit::Kt | Unit::Kr => "defined relative to a stiffness that is itself not in `h` (a circle: the C++ code cannot resolve it either)".to_string(),
            u => format!("a force in {} (suffix `{}`): only `h` (hydrodynamic units, rate control), or a value relative to kn, kt, kr given in `h`, is translated", u.meaning(), u.suffix()),
        }
    };
    [0, 1, 2].map(|i| known[i].ok_or_else(|| why(i)))
}

/// Translate parameters into a complete scene TOML text. `file` names the parameter file
/// in the header and in errors. Each field taken from LF-DEM carries a comment naming the
/// parameter and its value; the parameters of the file that have no effect in oobleck are
/// listed at the top. The text is checked with [`Scene::from_toml`].
///
/// | LF-DEM | oobleck scene |
/// |---|---|
/// | (always) | `contact.model = "lfdem"`, `control.mode = "rate"`, `control.units = "rate"`, `hydro.regularisation = "shift"`, `hydro.einstein_stresslet = false`, `time.disp_fraction = 0`, `time.tolerance = 0`, `time.spring_step_fraction = 0`, `friction.tau_t = 0` |
/// | `lubrication_model` tangential / normal | `hydro.lubrication` "tangential" / "squeeze" |
/// | `lub_max_gap`, `lub_reduce_parameter` | `hydro.xi_max`, `hydro.delta` |
/// | `sd_coeff` 1 / in (0, 1) | `hydro.one_body` "stokes" / "constant" with `one_body_factor` |
/// | `kn` | `contact.kn` |
/// | `contact_relaxation_time` (> 0 / <= 0) | `contact.tau` (the value / 0) |
/// | `friction_model` 0 / 1 | `friction.mu` 0 / `mu_static` |
/// | `mu_dynamic` (< 0 / >= 0) | `friction.mu_dynamic_ratio` (1 / `mu_dynamic / mu_static`) |
/// | `kt`, `kr` (with friction, rolling friction) | `friction.kt`, `friction.kr` |
/// | `mu_rolling` | `friction.mu_r` |
/// | `integration_method` 0 / 1 | `time.integrator` "euler" / "predictor-corrector" |
/// | `disp_max` (and a positive `dt_max`) | `time.disp_max`, `time.dt_max = min(disp_max, dt_max)` |
/// | `fixed_dt`, `dt` | `time.dt_fixed` (0 when adaptive) |
/// | `time_end` (h) | `time.strain` |
/// | `time_interval_output_data`, `time_interval_output_config` (h) | `output.series_interval`, `output.frame_interval` |
/// | `out_data_interaction` | `output.interactions` |
pub fn to_scene_toml(params: &LfdemParams, file: &str) -> Result<String, LfdemParamsError> {
    build(params, file).map(|(_, text)| text)
}

/// The translated scene and its text (the text parsed back gives the scene).
fn build(params: &LfdemParams, file: &str) -> Result<(Scene, String), LfdemParamsError> {
    let mut t = Translator::new(params);
    fixed_settings(&mut t);
    hydrodynamics(&mut t);
    let stiff = resolve_stiffnesses(params);
    contacts(&mut t, &stiff);
    friction(&mut t, &stiff);
    time_stepping(&mut t);
    outputs(&mut t);
    refused_physics(&mut t);
    special_modes(&mut t);
    without_effect(&mut t);
    for (key, entry) in &params.entries {
        if !t.handled.contains(key) {
            t.refusals.push(Refusal {
                key: key.to_string(),
                value: entry.text.clone(),
                origin: entry.origin,
                why: "known to the C++ code but not translated".into(),
            });
        }
    }
    if !t.refusals.is_empty() {
        return Err(LfdemParamsError::Unmappable { file: file.into(), refusals: t.refusals });
    }
    let text = render(&t, file);
    let scene = check(&t, &text, file)?;
    Ok((scene, text))
}

/// What every translated scene has: the C++ code's contact model, stress conventions and
/// unit system.
fn fixed_settings(t: &mut Translator) {
    t.scene.control.mode = ControlMode::Rate;
    t.scene.control.units = UnitSystem::Rate;
    t.scene.control.shear_rate = 1.0;
    t.note("control.mode", "<- LF-DEM: rate control (LF_DEM -r 1h): the only case translated");
    t.note("control.units", "<- LF-DEM: hydrodynamic units `h` (force 6 pi eta0 a^2 gamma_dot, time 1/gamma_dot = strain)");
    t.note("control.shear_rate", "<- LF-DEM: the shear rate is the unit in hydrodynamic units");
    t.scene.hydro.regularisation = Regularisation::Shift;
    t.note("hydro.regularisation", "<- LF-DEM: that code evaluates lubrication at the gap plus lub_reduce_parameter");
    t.scene.hydro.einstein_stresslet = false;
    t.note("hydro.einstein_stresslet", "<- LF-DEM: that code's stress has no Einstein stresslet");
    t.scene.contact.model = ContactModel::Lfdem;
    t.note("contact.model", "<- LF-DEM: that code's in-contact model (lubrication off in contact, a dashpot in its place; docs/model.md)");
    t.scene.contact.cohesion = 0.0;
    t.note("contact.cohesion", "<- LF-DEM: no `cohesion` given");
    t.scene.repulsion.force = 0.0;
    t.note("repulsion.force", "<- LF-DEM: no `repulsion` given");
    t.scene.brownian.pe = 0.0;
    t.note("brownian.pe", "<- LF-DEM: no `brownian` given");
    t.scene.friction.critical_load = 0.0;
    t.note("friction.critical_load", "<- LF-DEM: no `critical_load` given");
}

/// Lubrication and the one-body drag.
fn hydrodynamics(t: &mut Translator) {
    match t.text("lubrication_model") {
        "tangential" => {
            t.scene.hydro.lubrication = Lubrication::Tangential;
            t.from("hydro.lubrication", "lubrication_model", "the 1/(h + delta) squeeze terms and the log(1/(h + delta)) tangential terms");
        }
        "normal" => {
            t.scene.hydro.lubrication = Lubrication::Squeeze;
            t.from("hydro.lubrication", "lubrication_model", "the 1/(h + delta) squeeze terms only");
        }
        "none" => t.refuse("lubrication_model", "no lubrication: oobleck's contact.model = \"lfdem\" (that code's in-contact model) replaces the lubrication in contact and needs it"),
        _ => t.refuse("lubrication_model", "not a lubrication model of the C++ code (System.cpp, System::setupParametersLubrication stops on it); it knows none, normal, tangential"),
    }
    t.scene.hydro.xi_max = t.number("lub_max_gap");
    t.from("hydro.xi_max", "lub_max_gap", "lubrication range, gap in units of the pair's mean radius");
    t.scene.hydro.delta = t.number("lub_reduce_parameter");
    t.from("hydro.delta", "lub_reduce_parameter", "regularisation gap, units of the pair's mean radius");
    let range = t.number("interaction_range");
    if range == -1.0 {
        t.ignore("interaction_range", "-1: pairs interact within the lubrication range, as in oobleck");
    } else {
        t.refuse("interaction_range", "an interaction range other than -1 (the lubrication range 2 + lub_max_gap): oobleck's pairs interact within the lubrication range, with no separate cutoff");
    }
    let s = t.number("sd_coeff");
    if s == 1.0 {
        t.scene.hydro.one_body = OneBody::Stokes;
        t.from("hydro.one_body", "sd_coeff", "the full Stokes drag");
    } else if s > 0.0 && s < 1.0 {
        t.scene.hydro.one_body = OneBody::Constant;
        t.scene.hydro.one_body_factor = s;
        t.from("hydro.one_body", "sd_coeff", "the Stokes drag times a constant");
        t.from("hydro.one_body_factor", "sd_coeff", "that constant (translational and rotational drag alike)");
    } else {
        t.refuse("sd_coeff", "oobleck's one-body drag factor is in (0, 1] (0 leaves the resistance matrix singular, ParameterSet.h)");
    }
}

/// The normal contact: stiffness and the in-contact dashpot.
fn contacts(t: &mut Translator, stiff: &[Result<f64, String>; 3]) {
    t.take("kn");
    match &stiff[0] {
        Ok(kn) => {
            t.scene.contact.kn = *kn;
            t.from("contact.kn", "kn", "normal stiffness, units of F0/a");
        }
        Err(why) => t.refuse("kn", why.clone()),
    }
    let (tau, unit) = t.dimensional("contact_relaxation_time");
    if tau <= 0.0 {
        t.scene.contact.tau = 0.0;
        t.from("contact.tau", "contact_relaxation_time", "not positive: the normal in-contact resistance is the lubrication's 1/delta (ContactDashpot.cpp), which oobleck's \"lfdem\" model reads from tau = 0");
    } else if unit == Unit::Hydro {
        t.scene.contact.tau = tau;
        t.from("contact.tau", "contact_relaxation_time", "normal dashpot 4 kn tau in contact, units of 1/gamma_dot");
    } else {
        t.hydro_time("contact_relaxation_time", "it sets the normal in-contact dashpot");
    }
    let (tau_t, _) = t.dimensional("contact_relaxation_time_tan");
    if tau_t > 0.0 {
        t.refuse("contact_relaxation_time_tan", "positive: a separate tangential dashpot; the C++ code itself refuses it with lubrication (ContactDashpot.cpp), and oobleck's \"lfdem\" model has none");
    } else {
        t.from(
            "contact.model",
            "contact_relaxation_time_tan",
            "not positive: the tangential in-contact resistance is the lubrication's log(1/delta), as in oobleck's \"lfdem\" model",
        );
    }
}

/// Sliding and rolling friction.
fn friction(t: &mut Translator, stiff: &[Result<f64, String>; 3]) {
    t.scene.friction.tau_t = 0.0;
    t.note("friction.tau_t", "<- LF-DEM: no separate tangential dashpot (oobleck's \"lfdem\" model requires 0)");
    t.take("kt");
    t.take("kr");
    if t.take("critical_load").is_some() {
        t.refuse("critical_load", "a critical load switches the C++ code to friction_model 2 (SimulationInit.cpp, Simulation::assertParameterCompatibility), whose Coulomb limit mu_static (F_n - critical_load) is not oobleck's friction.critical_load limit mu F_n (contact/law.rs)");
    }
    let model = t.integer("friction_model");
    match model {
        0 => {
            t.scene.friction.mu = 0.0;
            t.scene.friction.mu_r = 0.0;
            t.from("friction.mu", "friction_model", "no friction (System.cpp sets mu_static = 0)");
            for key in ["mu_static", "mu_dynamic", "kt", "kr"] {
                t.ignore(key, "no friction (friction_model = 0)");
            }
            t.note("friction.kt", format!("oobleck default; no effect without friction (LF-DEM {})", t.describe("kt")));
            let mu_r = t.number("mu_rolling");
            if mu_r > 0.0 {
                t.refuse("mu_rolling", "rolling friction without sliding friction (friction_model = 0): the C++ code refuses it (System.cpp, System::setupParametersContacts)");
            } else {
                t.ignore("mu_rolling", "no friction (friction_model = 0)");
            }
        }
        1 => coulomb(t, stiff),
        2 => t.refuse("friction_model", "2 is the critical-load law (Contact.cpp, frictionlaw_criticalload): friction only while the normal spring force exceeds critical_load, like oobleck's friction.critical_load, but with the Coulomb limit mu_static (F_n - critical_load) where oobleck's is mu F_n, no dynamic coefficient and no rolling limit"),
        3 => t.refuse("friction_model", "3 is the critical-load law with infinite friction (Contact.cpp, frictionlaw_criticalload_mu_inf): above the critical load a contact never slides; oobleck has no such law"),
        5 => t.refuse("friction_model", "5 caps the tangential force at ft_max whatever the normal load (Contact.cpp, frictionlaw_ft_max); oobleck has no such law"),
        6 => t.refuse("friction_model", "6 caps the Coulomb limit at ft_max (Contact.cpp, frictionlaw_coulomb_max); oobleck has no such law"),
        _ => t.refuse("friction_model", "not a friction model of the C++ code (System.cpp, System::setupParametersContacts stops on it); it knows 0 none, 1 Coulomb, 2 and 3 critical load, 5 and 6 maximum tangential force"),
    }
    if model != 0 && model != 1 {
        for key in ["mu_static", "mu_dynamic", "mu_rolling"] {
            t.take(key);
        }
    }
    let ft = if model == 5 || model == 6 { "" } else { " (it acts in friction_model 5 and 6 only)" };
    t.ignore("ft_max", format!("maximum tangential force{ft}"));
}

/// `friction_model = 1`: Coulomb friction, with rolling friction when `mu_rolling > 0`.
fn coulomb(t: &mut Translator, stiff: &[Result<f64, String>; 3]) {
    let mu = t.number("mu_static");
    t.scene.friction.mu = mu;
    t.from("friction.mu", "mu_static", format!("Coulomb friction ({})", t.describe("friction_model")));
    let mu_d = t.number("mu_dynamic");
    if mu_d < 0.0 {
        t.scene.friction.mu_dynamic_ratio = 1.0;
        t.from("friction.mu_dynamic_ratio", "mu_dynamic", "negative: equal to mu_static (System.cpp, System::setupParametersContacts)");
    } else if mu == 0.0 {
        t.refuse("mu_dynamic", "a dynamic coefficient with mu_static = 0: oobleck gives the dynamic coefficient as a fraction of mu");
    } else {
        t.scene.friction.mu_dynamic_ratio = mu_d / mu;
        t.from("friction.mu_dynamic_ratio", "mu_dynamic", "mu_dynamic / mu_static");
    }
    match &stiff[1] {
        Ok(kt) => {
            t.scene.friction.kt = *kt;
            t.from("friction.kt", "kt", "tangential stiffness, units of F0/a");
        }
        Err(why) => t.refuse("kt", why.clone()),
    }
    let mu_r = t.number("mu_rolling");
    if mu_r > 0.0 {
        t.scene.friction.mu_r = mu_r;
        t.from("friction.mu_r", "mu_rolling", "rolling friction coefficient");
        match &stiff[2] {
            Ok(kr) => {
                t.scene.friction.kr = *kr;
                t.from("friction.kr", "kr", "rolling stiffness, units of F0/a");
            }
            Err(why) => t.refuse("kr", why.clone()),
        }
    } else {
        t.scene.friction.mu_r = 0.0;
        t.from("friction.mu_r", "mu_rolling", "no rolling friction");
        t.ignore("kr", "no rolling friction (mu_rolling <= 0)");
        t.note("friction.kr", format!("oobleck default; no effect without rolling friction (LF-DEM {})", t.describe("kr")));
    }
}

/// The integrator, the step rule and the run's end.
fn time_stepping(t: &mut Translator) {
    match t.integer("integration_method") {
        0 => {
            t.scene.time.integrator = Integrator::Euler;
            t.from("time.integrator", "integration_method", "Euler");
        }
        1 => {
            t.scene.time.integrator = Integrator::PredictorCorrector;
            t.from("time.integrator", "integration_method", "predictor-corrector");
        }
        _ => t.refuse(
            "integration_method",
            "the C++ code knows 0 (Euler) and 1 (predictor-corrector) only (System.cpp, System::setupParametersIntegrator)",
        ),
    }
    let disp_max = t.number("disp_max");
    t.scene.time.disp_max = disp_max;
    t.from("time.disp_max", "disp_max", "largest displacement per step, units of a");
    t.scene.time.disp_fraction = 0.0;
    t.note("time.disp_fraction", "<- LF-DEM: the fastest particle (or sliding contact) sets the step (System.cpp, System::adaptTimeStep)");
    t.scene.time.tolerance = Some(0.0);
    t.note("time.tolerance", "<- LF-DEM: the step follows disp_max, not an error estimate (System.cpp, System::adaptTimeStep)");
    t.scene.time.spring_step_fraction = 0.0;
    t.note(
        "time.spring_step_fraction",
        "<- LF-DEM: that code's step rule has no friction-spring limit (System.cpp, System::adaptTimeStep)",
    );
    let dt_max = t.number("dt_max");
    t.scene.time.dt_max = if dt_max > 0.0 { disp_max.min(dt_max) } else { disp_max };
    t.from("time.dt_max", "disp_max", "that code caps a step's strain at disp_max (System.cpp, System::adaptTimeStep)");
    if dt_max > 0.0 {
        t.from("time.dt_max", "dt_max", "and at dt_max");
    } else {
        t.ignore("dt_max", "not positive: no cap beyond disp_max");
    }
    let dt_min = t.number("dt_min");
    if dt_min > 0.0 {
        t.refuse(
            "dt_min",
            "positive: the C++ code raises a shorter step to dt_min (System::adaptTimeStep), oobleck's time.dt_min ends the run instead",
        );
    } else {
        t.ignore("dt_min", "not positive: no lower bound on the step");
        t.note(
            "time.dt_min",
            format!("oobleck's own: a smaller step needed ends the run (LF-DEM {}: no lower bound)", t.describe("dt_min")),
        );
    }
    if t.boolean("fixed_dt") {
        t.scene.time.dt_fixed = t.number("dt");
        t.from("time.dt_fixed", "fixed_dt", "");
        t.from("time.dt_fixed", "dt", "the fixed step, units of 1/gamma_dot");
    } else {
        t.scene.time.dt_fixed = 0.0;
        t.from("time.dt_fixed", "fixed_dt", "adaptive step");
        t.ignore("dt", "the adaptive rule's first step only (fixed_dt = false)");
    }
    if let Some(end) = t.hydro_time(
        "time_end",
        "the C++ run then ends at a time, not at a strain (SimulationInit.cpp, Simulation::resolveTimeOrStrainParameters)",
    ) {
        if end > 0.0 {
            t.scene.time.strain = end;
            t.from("time.strain", "time_end", "a strain (h: time in 1/gamma_dot at rate 1)");
        } else {
            t.refuse("time_end", "not positive: the C++ code would not take a step (Simulation.cpp, Simulation::keepRunning)");
        }
    }
}

/// The output intervals and which tables are written.
fn outputs(t: &mut Translator) {
    let why = "oobleck's outputs fall at strains";
    if let Some(v) = t.hydro_time("time_interval_output_data", why) {
        if v > 0.0 {
            t.scene.output.series_interval = v;
            t.from(
                "output.series_interval",
                "time_interval_output_data",
                "strain between rows; oobleck's rows are means over each interval, that code's data rows instantaneous values",
            );
        } else {
            t.refuse("time_interval_output_data", "not positive: oobleck needs a positive strain between rows");
        }
    }
    if let Some(v) = t.hydro_time("time_interval_output_config", why) {
        if v > 0.0 {
            t.scene.output.frame_interval = v;
            t.from("output.frame_interval", "time_interval_output_config", "strain between frames (that code's par_ and int_ files)");
        } else {
            t.refuse("time_interval_output_config", "not positive: oobleck's frame_interval = 0 means no frames");
        }
    }
    t.scene.output.interactions = t.boolean("out_data_interaction");
    t.from("output.interactions", "out_data_interaction", "per-pair forces at each frame (that code's int_ file)");
    if t.boolean("log_time_interval") {
        t.refuse("log_time_interval", "outputs at logarithmically spaced times: oobleck's are evenly spaced in strain");
    } else {
        t.ignore("log_time_interval", "evenly spaced outputs, as oobleck's");
    }
    for key in ["initial_log_time", "nb_output_data_log_time", "nb_output_config_log_time"] {
        t.ignore(key, "used with log_time_interval = true only");
    }
    t.note("output.checkpoint_interval", "oobleck's own (no LF-DEM counterpart)");
}

/// Forces and flows oobleck's "lfdem" model does not take, refused when given.
fn refused_physics(t: &mut Translator) {
    if t.take("repulsion").is_some() {
        t.refuse("repulsion", "the C++ code's repulsive force (RepulsiveForce.cpp: amplitude times a0 a1/(a0 + a1), cut at repulsive_max_length, also the force unit `r`) has not been mapped onto oobleck's [repulsion]");
    }
    if t.take("cohesion").is_some() {
        t.refuse(
            "cohesion",
            "cohesive contacts: oobleck's contact.model = \"lfdem\" refuses contact.cohesion (not checked against the C++ code)",
        );
    }
    if t.take("brownian").is_some() {
        t.refuse("brownian", "Brownian forces: oobleck's contact.model = \"lfdem\" refuses them (that code's Brownian stress has not been checked against oobleck's)");
    }
    if t.boolean("auto_determine_knkt") {
        t.refuse(
            "auto_determine_knkt",
            "the C++ code's stiffness adaptation (System::adjustContactModelParameters) is not oobleck's contact.adapt_strain rule",
        );
    } else {
        t.scene.contact.adapt_strain = 0.0;
        t.from("contact.adapt_strain", "auto_determine_knkt", "fixed stiffnesses");
    }
}

/// The C++ code's special modes (walls, cylinders, reversal, rotated shear), refused.
fn special_modes(t: &mut Translator) {
    let mode = t.integer("simulation_mode");
    if mode == 0 {
        t.ignore("simulation_mode", "0: the basic simulation");
    } else {
        t.refuse("simulation_mode", "a test or special mode of the C++ code (Simulation.cpp, Simulation::setupOptionalSimulation: fixed particles, walls, Couette cylinders, shear reversal); only 0 (the basic simulation) is translated");
    }
    if t.number("theta_shear") == 0.0 {
        t.ignore("theta_shear", "0: shear along x, as oobleck");
    } else {
        t.refuse("theta_shear", "a shear direction rotated in the flow-vorticity plane: oobleck shears along x only");
    }
    if t.boolean("monolayer") {
        t.refuse("monolayer", "spheres confined to a monolayer (System.cpp): not translated; a 2D configuration (ly = 0) is oobleck's 2D mode through oobleck-pack --from-lfdem");
    } else {
        t.ignore("monolayer", "false: no confinement");
    }
    if t.integer("np_fixed") == 0 {
        t.ignore("np_fixed", "0: no fixed particles");
    } else {
        t.refuse("np_fixed", "fixed (wall) particles: oobleck has no walls");
    }
    if t.text("event_handler").is_empty() {
        t.ignore("event_handler", "none");
    } else {
        t.refuse("event_handler", "an event handler (shear_jamming, fragility: disp_max lowered during the run, the run stopped when jammed; Simulation.cpp): oobleck has none");
    }
    if t.boolean("keep_input_strain") {
        t.refuse("keep_input_strain", "the run's strain would start at the configuration's Lees-Edwards offset over lz (System.cpp): oobleck counts the strain of a run from 0");
    } else {
        t.ignore("keep_input_strain", "false: the strain starts at 0, as oobleck's");
    }
    t.ignore("strain_reversal", "used with simulation_mode = 21 only");
}

/// Parameters that do nothing in an oobleck scene of this kind, listed when the file sets them.
fn without_effect(t: &mut Translator) {
    const GROUPS: &[(&[&str], &str)] = &[
        (&["out_data_particle"], "oobleck always writes frames.h5 at output.frame_interval"),
        (&["origin_zero_flow"], "coordinates of that code's output files; oobleck's files have their own conventions (docs/formats.md)"),
        (
            &["out_data_vel_components", "out_binary_conf", "out_bond_order_parameter6", "out_particle_stress"],
            "an output file of that code only",
        ),
        (
            &["repulsive_length", "repulsive_max_length", "vdW_coeffient", "vdW_singularity_cutoff"],
            "acts with `repulsion` only (not given)",
        ),
        (&["Pe_switch", "brownian_relaxation_time"], "acts in Brownian runs only"),
        (&["rest_threshold"], "acts under stress control only"),
        (
            &[
                "overlap_target",
                "disp_tan_target",
                "memory_strain_avg",
                "memory_strain_k",
                "start_adjust",
                "min_kn_auto_det",
                "max_kn_auto_det",
                "min_kt_auto_det",
                "max_kt_auto_det",
                "min_dt_auto_det",
                "max_dt_auto_det",
            ],
            "acts with auto_determine_knkt = true only",
        ),
    ];
    for (keys, why) in GROUPS {
        for key in keys.iter().copied() {
            t.ignore(key, *why);
        }
    }
}

/// The order of sections and keys of the settings table ([`crate::settings::SETTINGS`]),
/// for a readable output.
fn default_order() -> Vec<(String, Vec<String>)> {
    let mut order: Vec<(String, Vec<String>)> = Vec::new();
    for s in crate::settings::SETTINGS {
        let (section, key) = s.key.split_once('.').expect("settings are section.key");
        match order.last_mut() {
            Some((last, keys)) if last == section => keys.push(key.to_string()),
            _ => order.push((section.to_string(), vec![key.to_string()])),
        }
    }
    order
}

/// The scene text: header, then every section and field with its comments.
fn render(t: &Translator, file: &str) -> String {
    let tree = toml::Value::try_from(&t.scene).expect("a scene serialises");
    let tree = tree.as_table().expect("a scene is a table");
    let mut out = header(t, file);
    let mut sections: Vec<(String, Vec<String>)> = default_order();
    for (name, value) in tree {
        let keys: Vec<String> = value.as_table().map(|tb| tb.keys().cloned().collect()).unwrap_or_default();
        match sections.iter_mut().find(|(s, _)| s == name) {
            Some((_, known)) => {
                let extra: Vec<String> = keys.into_iter().filter(|k| !known.contains(k)).collect();
                known.extend(extra);
            }
            None => sections.push((name.clone(), keys)),
        }
    }
    for (section, keys) in sections {
        let Some(table) = tree.get(&section).and_then(|v| v.as_table()) else { continue };
        out.push_str(&format!("\n[{section}]\n"));
        for key in keys {
            let Some(value) = table.get(&key) else { continue };
            let field = format!("{section}.{key}");
            match t.notes.get(field.as_str()) {
                Some(lines) => lines.iter().for_each(|l| out.push_str(&format!("# {l}\n"))),
                None => out.push_str("# oobleck default (no LF-DEM counterpart)\n"),
            }
            out.push_str(&format!("{key} = {value}\n"));
        }
    }
    out
}

/// The comment block at the top of a translated scene.
fn header(t: &Translator, file: &str) -> String {
    let mut h = format!(
        "# oobleck-shear scene translated from the LF-DEM parameter file {file}\n\
         # (the C++ code ryseto/LF_DEM, parameters and defaults as read at its commit {LFDEM_COMMIT};\n\
         # oobleck_scene::lfdem_params). It assumes a rate-controlled run in hydrodynamic units,\n\
         # `LF_DEM -r 1h CONF PARAMS`: forces in F0 = 6 pi eta0 a^2 gamma_dot, times in 1/gamma_dot\n\
         # (so a time is a strain). Rerun the scene on that code's configuration with:\n\
         #   oobleck-pack --from-lfdem CONF.dat -o pack.h5\n\
         #   oobleck-shear --scene THIS.toml --packing pack.h5 --out run\n\
         # A field taken from LF-DEM has a comment `<- LF-DEM key = value (line N)`, or\n\
         # `(LF-DEM default)` for a parameter the file does not set: the C++ code's default\n\
         # ({DEFAULTS_SOURCE}).\n"
    );
    if t.no_effect.is_empty() {
        h.push_str("#\n# LF-DEM parameters of the file without effect in oobleck: none\n");
    } else {
        h.push_str("#\n# LF-DEM parameters of the file accepted without effect in oobleck:\n");
        for (key, why) in &t.no_effect {
            h.push_str(&format!("#   {}: {why}\n", t.describe(key)));
        }
    }
    h
}

/// Parse the text back with oobleck's scene checks; a range error names the LF-DEM
/// parameter, another error the LF-DEM parameters of the fields it mentions.
fn check(t: &Translator, text: &str, file: &str) -> Result<Scene, LfdemParamsError> {
    match Scene::from_toml(text, &[], &format!("the scene translated from {file}")) {
        Ok(scene) => Ok(scene),
        Err(SceneError::Range { field, value, range, .. }) if t.sources.contains_key(field) => Err(LfdemParamsError::OutOfRange {
            file: file.into(),
            param: t.describe(t.sources[field]),
            field: field.into(),
            mapped: value,
            range: range.into(),
        }),
        Err(source) => {
            let message = source.to_string();
            let from: Vec<String> = t
                .sources
                .iter()
                .filter(|(field, _)| message.contains(**field))
                .map(|(field, key)| format!("{field} <- {}", t.describe(key)))
                .collect();
            let from = if from.is_empty() { String::new() } else { format!(" (from LF-DEM: {})", from.join("; ")) };
            Err(LfdemParamsError::Scene { file: file.into(), source, from })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRICTIONLESS: &str = include_str!("../../../../data/reference/lfdem/params_frictionless.txt");
    const FRICTIONAL: &str = include_str!("../../../../data/reference/lfdem/params_frictional.txt");

    /// Translate and parse back.
    fn scene_of(text: &str) -> (String, Scene) {
        let toml = translate(text, "p.txt").unwrap_or_else(|e| panic!("{e}"));
        let scene = Scene::from_toml(&toml, &[], "x").unwrap_or_else(|e| panic!("{e}\n{toml}"));
        (toml, scene)
    }

    /// The error of a translation that must fail.
    fn error_of(text: &str) -> String {
        match translate(text, "bad.txt") {
            Ok(toml) => panic!("translated:\n{toml}"),
            Err(e) => e.to_string(),
        }
    }

    /// What both reference scenes share.
    fn assert_common(s: &Scene) {
        assert_eq!(s.contact.model, ContactModel::Lfdem);
        assert_eq!(s.control.mode, ControlMode::Rate);
        assert_eq!(s.control.units, UnitSystem::Rate);
        assert_eq!(s.hydro.lubrication, Lubrication::Tangential);
        assert_eq!(s.hydro.regularisation, Regularisation::Shift);
        assert!(!s.hydro.einstein_stresslet);
        assert_eq!(s.hydro.xi_max, 0.5);
        assert_eq!(s.hydro.delta, 1e-3);
        assert_eq!(s.hydro.one_body, OneBody::Stokes);
        assert_eq!(s.contact.tau, 1e-3);
        assert_eq!(s.time.integrator, Integrator::PredictorCorrector);
        assert_eq!(s.time.disp_max, 1e-3);
        assert_eq!(s.time.dt_max, 1e-3);
        assert_eq!(s.time.disp_fraction, 0.0);
        assert_eq!(s.time.spring_step_fraction, 0.0);
        assert_eq!(s.time.tolerance, Some(0.0));
        assert_eq!(s.time.dt_fixed, 0.0);
        assert_eq!(s.output.series_interval, 0.01);
        assert_eq!(s.output.frame_interval, 1.0);
        assert!(!s.output.interactions);
        assert_eq!(s.output.checkpoint_interval, Scene::default().output.checkpoint_interval);
        assert_eq!(s.friction.tau_t, 0.0);
    }

    #[test]
    fn frictionless_reference_translates() {
        let (toml, s) = scene_of(FRICTIONLESS);
        assert_common(&s);
        assert_eq!(s.contact.kn, 2000.0);
        assert_eq!(s.friction.mu, 0.0);
        assert_eq!(s.time.strain, 3.0);
        assert!(toml.contains("# <- LF-DEM kn = 2000h (line 7)"), "{toml}");
        assert!(toml.contains("origin_zero_flow = true (line 18)"), "listed without effect:\n{toml}");
        assert!(toml.contains("out_data_particle = true (line 16)"), "{toml}");
    }

    #[test]
    fn frictional_reference_translates() {
        let (toml, s) = scene_of(FRICTIONAL);
        assert_common(&s);
        assert_eq!(s.contact.kn, 20000.0);
        assert_eq!(s.friction.kt, 10000.0, "kt = 0.5kn of kn = 20000h, given before kn");
        assert_eq!(s.friction.mu, 1.0);
        assert_eq!(s.friction.mu_dynamic_ratio, 1.0, "mu_dynamic defaults to -1: equal to mu_static");
        assert_eq!(s.friction.mu_r, 0.0);
        assert_eq!(s.time.strain, 2.0);
        assert!(toml.contains("# <- LF-DEM kt = 0.5kn (line 8)"), "{toml}");
        assert!(toml.contains("mu_dynamic = -1 (LF-DEM default"), "{toml}");
    }

    /// Every field of the parsed scene equals what the translator built (no rounding in the text).
    #[test]
    fn text_round_trips_the_built_scene() {
        for text in [FRICTIONLESS, FRICTIONAL] {
            let p = parse(text, "p.txt").unwrap();
            let mut t = Translator::new(&p);
            fixed_settings(&mut t);
            hydrodynamics(&mut t);
            let stiff = resolve_stiffnesses(&p);
            contacts(&mut t, &stiff);
            friction(&mut t, &stiff);
            time_stepping(&mut t);
            outputs(&mut t);
            let (scene, toml) = build(&p, "p.txt").unwrap();
            assert_eq!(scene, t.scene, "the text carries every value exactly");
            assert_eq!(Scene::from_toml(&toml, &[], "x").unwrap(), scene);
        }
    }

    /// The C++ code's defaults apply to what the file does not set: friction_model 1,
    /// mu_static 1, kt 0.5 kn, kn 2000, time_end 10, config every 0.1, interactions written.
    #[test]
    fn unset_parameters_take_the_cpp_defaults() {
        let (toml, s) = scene_of("/* nothing set */");
        assert_eq!(s.contact.kn, 2000.0);
        assert_eq!(s.friction.mu, 1.0);
        assert_eq!(s.friction.kt, 1000.0);
        assert_eq!(s.time.strain, 10.0);
        assert_eq!(s.output.frame_interval, 0.1);
        assert!(s.output.interactions);
        assert!(toml.contains("friction_model = 1 (LF-DEM default)"), "{toml}");
        assert!(toml.contains("without effect in oobleck: none"), "{toml}");
    }

    #[test]
    fn comments_and_relative_values() {
        let text = "// a line comment\n/* block\n comment */ kn = 3000 h ;\n  kt = 0.25 kn; // trailing\nkr = 0.5kt;\nmu_rolling = 0.1;\n/* end */";
        let (toml, s) = scene_of(text);
        assert_eq!(s.contact.kn, 3000.0);
        assert_eq!(s.friction.kt, 750.0);
        assert_eq!(s.friction.kr, 375.0, "kr = 0.5kt, kt = 0.25kn");
        assert_eq!(s.friction.mu_r, 0.1);
        assert!(toml.contains("kn = 3000h (line 3)"), "{toml}");
        let p = parse(text, "c.txt").unwrap();
        assert_eq!(p.get("kt").unwrap().value, Value::Dimensional { value: 0.25, unit: Unit::Kn });
        assert_eq!(p.get("kt").unwrap().origin, Origin::File { line: 4 });
    }

    #[test]
    fn comment_inside_a_statement_is_refused() {
        let e = error_of("kn = 2000h /* stiff */;");
        assert!(e.contains("bad.txt:1") && e.contains("comment inside the statement"), "{e}");
        let e = error_of("/* a; b */ kn = 2000h;");
        assert!(e.contains("`;` inside"), "{e}");
        let e = error_of("kn = 2000h");
        assert!(e.contains("no `;`"), "{e}");
        let e = error_of("kn = 2000h;;");
        assert!(e.contains("empty statement"), "{e}");
    }

    #[test]
    fn unknown_key_names_it_and_the_file() {
        let e = error_of("kn = 2000h;\nlub_max_gapp = 0.5;\n");
        assert!(e.contains("bad.txt:2") && e.contains("`lub_max_gapp`") && e.contains("did you mean `lub_max_gap`"), "{e}");
    }

    /// A key given twice is refused (the C++ code would take the last one silently).
    #[test]
    fn duplicate_key_is_refused() {
        let e = error_of("kn = 2000h;\nkn = 3000h;\n");
        assert!(e.contains("kn is given twice") && e.contains("lines 1 and 2") && e.contains("bad.txt"), "{e}");
    }

    #[test]
    fn positive_tangential_relaxation_time_is_refused() {
        let e = error_of("contact_relaxation_time_tan = 1e-3h;");
        assert!(
            e.contains("bad.txt")
                && e.contains("contact_relaxation_time_tan = 1e-3h (line 1)")
                && e.contains("refuses it with lubrication"),
            "{e}"
        );
    }

    #[test]
    fn non_positive_relaxation_time_is_tau_zero() {
        let (_, s) = scene_of("contact_relaxation_time = -1h; friction_model = 0;");
        assert_eq!(s.contact.tau, 0.0);
    }

    #[test]
    fn repulsion_unit_suffix_is_refused() {
        let e = error_of("kn = 100r;");
        assert!(
            e.contains("bad.txt") && e.contains("kn = 100r (line 1)") && e.contains("repulsive force") && e.contains("only `h`"),
            "{e}"
        );
        let e = error_of("time_end = 5b;");
        assert!(e.contains("time_end = 5b") && e.contains("Brownian units"), "{e}");
        let e = error_of("kn = 100x;");
        assert!(e.contains("unknown unit suffix `x`"), "{e}");
        let e = error_of("kn = 100;");
        assert!(e.contains("needs a unit suffix"), "{e}");
    }

    #[test]
    fn unknown_friction_model_is_refused() {
        let e = error_of("friction_model = 99;");
        assert!(e.contains("bad.txt") && e.contains("friction_model = 99 (line 1)") && e.contains("not a friction model"), "{e}");
        let e = error_of("friction_model = 2;");
        assert!(e.contains("critical-load") && e.contains("mu_static (F_n - critical_load)"), "{e}");
        let e = error_of("critical_load = 1h;");
        assert!(e.contains("critical_load = 1h (line 1)"), "{e}");
    }

    #[test]
    fn lubrication_none_is_refused() {
        let e = error_of("lubrication_model = none;");
        assert!(e.contains("bad.txt") && e.contains("lubrication_model = none (line 1)") && e.contains("needs it"), "{e}");
    }

    /// Several refusals are listed together by name.
    #[test]
    fn refusals_are_listed_by_name() {
        let e = error_of("brownian = 10h;\nsimulation_mode = 21;\nauto_determine_knkt = true;");
        assert!(e.contains("cannot translate to an oobleck scene: brownian, auto_determine_knkt, simulation_mode"), "{e}");
    }

    /// A C++ default that cannot be mapped is named as such: rolling friction with the
    /// default kr = 0kn.
    #[test]
    fn unmappable_default_is_named() {
        let e = error_of("mu_rolling = 0.1;");
        assert!(e.contains("kr = 0kn (LF-DEM default") && e.contains("friction.kr") && e.contains("(0, 1e9]"), "{e}");
    }

    #[test]
    fn values_outside_oobleck_ranges_name_the_parameter() {
        let e = error_of("lub_reduce_parameter = 0.5;");
        assert!(e.contains("lub_reduce_parameter = 0.5 (line 1) gives hydro.delta"), "{e}");
        let e = error_of("mu_static = 1; mu_dynamic = 2;");
        assert!(e.contains("mu_dynamic = 2") && e.contains("friction.mu_dynamic_ratio"), "{e}");
        let e = error_of("integration_method = 2;");
        assert!(e.contains("integration_method = 2"), "{e}");
        let e = error_of("sd_coeff = 0;");
        assert!(e.contains("sd_coeff = 0"), "{e}");
        let e = error_of("time_end = -1h;");
        assert!(e.contains("time_end = -1h") && e.contains("not positive"), "{e}");
        let e = error_of("fixed_dt = maybe;");
        assert!(e.contains("true or false"), "{e}");
        let e = error_of("lub_max_gap = 0.5h;");
        assert!(e.contains("plain number"), "{e}");
    }

    #[test]
    fn other_mappings() {
        let (_, s) = scene_of("friction_model = 0; lubrication_model = normal; integration_method = 0; sd_coeff = 0.5; fixed_dt = true; dt = 2e-4; dt_max = 5e-4;");
        assert_eq!(s.hydro.lubrication, Lubrication::Squeeze);
        assert_eq!(s.time.integrator, Integrator::Euler);
        assert_eq!(s.hydro.one_body, OneBody::Constant);
        assert_eq!(s.hydro.one_body_factor, 0.5);
        assert_eq!(s.time.dt_fixed, 2e-4);
        assert_eq!(s.time.dt_max, 5e-4);
        let (_, s) = scene_of("mu_static = 0.8; mu_dynamic = 0.4;");
        assert_eq!(s.friction.mu, 0.8);
        assert_eq!(s.friction.mu_dynamic_ratio, 0.5);
    }

    /// Arbitrary text made of the file's tokens never panics: it translates or is refused.
    #[test]
    fn arbitrary_text_is_refused_without_panic() {
        use rand::{Rng, SeedableRng};
        const TOKENS: &[&str] = &[
            "kn",
            "kt",
            "kr",
            "friction_model",
            "mu_rolling",
            "time_end",
            "lubrication_model",
            "sd_coeff",
            "=",
            ";",
            " ",
            "\n",
            "/*",
            "*/",
            "//",
            "1",
            "-1",
            "0.5",
            "1e-3",
            "h",
            "kn",
            "r",
            "cl",
            "true",
            "none",
            "tangential",
            "\"",
            "é",
            "==",
        ];
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..3000 {
            let n = rng.random_range(0..24);
            let text: String = (0..n).map(|_| TOKENS[rng.random_range(0..TOKENS.len())]).collect();
            let _ = translate(&text, "fuzz.txt");
        }
    }

    /// Every default of the C++ code reads as its kind, and every known key is either
    /// translated, listed without effect, or refused (none falls through).
    #[test]
    fn every_key_is_classified() {
        let mut text = String::new();
        for (key, _, default) in KEYS {
            if let Some(d) = default {
                text.push_str(&format!("{key} = {d};\n"));
            }
        }
        let (toml, _) = scene_of(&text);
        assert!(!toml.contains("not translated"), "{toml}");
        for (key, _, default) in KEYS {
            if default.is_some() {
                assert!(toml.contains(&format!("{key} = ")), "{key} appears in a comment:\n{toml}");
            }
        }
    }
}
