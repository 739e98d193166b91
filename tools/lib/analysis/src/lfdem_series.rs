//! Comparison of an oobleck run with a time series of the C++ LF-DEM code
//! (ryseto/LF_DEM, its `data_*.dat` output).
//!
//! # The LF-DEM data file
//! Plain text: lines starting with `#` are the header and comments; a header line
//! `#k: name` names the 1-based column `k` (`#k-m: name` names the columns `k..=m`);
//! every other non-blank line is one row of whitespace-separated numbers, all rows of
//! the same width. A row that does not parse is an error naming the file and the line
//! ([`LfdemSeries::read`]). The columns used here (LF_DEM at 00fa7cc0, rate control,
//! "hydro units": stresses in `eta0 gamma_dot`, time in `1/gamma_dot`):
//! 2 cumulated shear strain, 3 shear rate, 4 viscosity (total shear stress over the
//! shear rate, solvent included), 5 its contact part, 6 its dashpot part, 7 its
//! hydrodynamic part (lubrication, one-body drag and the solvent's 1), 10 N1 viscosity,
//! 11 N2 viscosity, 12 particle pressure, 13 its contact part, 18 contacts per particle,
//! 23 time step. Its rows are *instantaneous* values at the row's strain.
//!
//! # The mapping ([`QUANTITIES`])
//! oobleck's viscosity parts exclude the solvent: `eta_r = 1 + sum of eta_*` (see
//! [`oobleck_formats::schema::series_columns`]), so LF-DEM's hydrodynamic part (7) is compared with
//! `1 + eta_hydro + eta_einstein`, its contact part (5) with `eta_contact + eta_repulsion`
//! (LF-DEM has no repulsion in these runs), its dashpot part (6) with `eta_dashpot`.
//! Normal-stress differences and pressures are divided by the shear rate on both sides
//! (oobleck's `n1`, `n2`, `pressure`, `pressure_contact` over `shear_rate`; LF-DEM's 12
//! and 13 over 3, whose 10 and 11 already are over the rate), which gives viscosities in
//! `eta0`. The contact number `z` is compared with column 18.
//!
//! # The window and the averages
//! On both sides the rows taken are those whose strain lies in the half-open window
//! `(from, to]` (up to [`STRAIN_TOL`]): for oobleck, whose rows are means over the output
//! interval `output.series_interval` that *ends* at the row's `strain`, these are the
//! intervals inside `[from, to]` when `from` lies on the output grid; for LF-DEM, whose
//! rows are instantaneous, each row stands for the interval of strain that ends at it
//! (right-point rule). This is the convention of the LF-DEM reference README: its strain
//! 1-3 window has 200 rows (strains 1.01 .. 3.00), not the 201 of `[1, 3]`, and only the
//! half-open window reproduces its printed means. Both series must reach `to`.
//!
//! Each side's mean is the mean of its window rows. Its standard error is that of `B`
//! consecutive blocks ([`DEFAULT_BLOCKS`] = 5 unless told): the rows are cut in order
//! into `B` blocks whose lengths differ by at most one (the first `n mod B` blocks one
//! row longer, as numpy's `array_split`), and with `m_b` the block means and `m` their
//! plain mean, `SE = sqrt( sum_b (m_b - m)^2 / (B (B - 1)) )`, the *sample* standard
//! deviation of the block means over `sqrt(B)`. With the README's windows (200 and 100
//! rows) the blocks are equal, and this reproduces its tables to the printed digits;
//! the population variance (divisor `B^2`) gives errors smaller by `sqrt(4/5)` and does
//! not. (The Flyvbjerg-Petersen plateau of [`crate::blocking`] needs power-of-two block
//! lengths and at least 4 blocks; with one or two units of strain a fixed, small number
//! of blocks is the usual estimate, uncertain by a factor 1.5-2 as the README says.)
//!
//! For each quantity: the difference `d = mean_oobleck - mean_lfdem`, the combined
//! standard error `s = sqrt(se_oobleck^2 + se_lfdem^2)` (independent runs), and
//! agreement when `|d| <= ` [`AGREEMENT_SE`]` s`.
//!
//! # Cost
//! oobleck: the CPU seconds per unit strain over the window from the `cpu_s` column
//! (process CPU time since the start, or since the resume, of the run, at the end of each
//! row): the sum of its increments over the window rows (a decrease marks a resume, whose
//! increment is then the row's own value) over the strain from the end of the last row
//! before the window (the start of the run for the first row) to the last window row;
//! steps per unit strain likewise from `steps`. LF-DEM's data file has no CPU time (it may
//! be given, [`CompareOptions::lfdem_cpu_per_strain`]); its steps per unit strain are
//! estimated as `1 / mean(dt * shear rate)` over the window rows (columns 23 and 3; the dt
//! of an instantaneous row is the step taken there, so this is an estimate).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::blocking::mean_of;
use crate::summary::SERIES_FILE;
use crate::transient::STRAIN_TOL;
use oobleck_formats::{read_table, IoError, Table};

/// Blocks of the standard error unless told otherwise (the LF-DEM reference README's choice).
pub const DEFAULT_BLOCKS: usize = 5;

/// Fewest blocks: the sample variance of the block means needs two.
pub const MIN_BLOCKS: usize = 2;

/// Agreement: `|difference| <= AGREEMENT_SE * combined standard error`.
pub const AGREEMENT_SE: f64 = 2.0;

/// The viscosity of the solvent, in `eta0`: LF-DEM's hydrodynamic part includes it,
/// oobleck's `eta_*` parts do not.
pub const SOLVENT_VISCOSITY: f64 = 1.0;

/// LF-DEM column (1-based): cumulated shear strain.
pub const COL_STRAIN: usize = 2;
/// LF-DEM column: shear rate, `gamma_dot` (1 in hydro units under rate control).
pub const COL_SHEAR_RATE: usize = 3;
/// LF-DEM column: viscosity, `eta0` (total, solvent included).
pub const COL_VISCOSITY: usize = 4;
/// LF-DEM column: contact part of the viscosity, `eta0`.
pub const COL_VISCOSITY_CONTACT: usize = 5;
/// LF-DEM column: dashpot part of the viscosity, `eta0`.
pub const COL_VISCOSITY_DASHPOT: usize = 6;
/// LF-DEM column: hydrodynamic part of the viscosity incl. the solvent, `eta0`.
pub const COL_VISCOSITY_HYDRO: usize = 7;
/// LF-DEM column: N1 over the shear rate, `eta0`.
pub const COL_N1: usize = 10;
/// LF-DEM column: N2 over the shear rate, `eta0`.
pub const COL_N2: usize = 11;
/// LF-DEM column: particle pressure `-tr(sigma)/3`, `eta0 gamma_dot`.
pub const COL_PRESSURE: usize = 12;
/// LF-DEM column: contact part of the particle pressure, `eta0 gamma_dot`.
pub const COL_PRESSURE_CONTACT: usize = 13;
/// LF-DEM column: contacts per particle.
pub const COL_Z: usize = 18;
/// LF-DEM column: frictional contacts per particle.
pub const COL_Z_FRICTIONAL: usize = 19;
/// LF-DEM column: time step, `1/gamma_dot`.
pub const COL_DT: usize = 23;

/// Why a series cannot be read or compared. Every variant names the file at fault.
#[derive(Debug, thiserror::Error)]
pub enum LfdemError {
    /// The data file cannot be read.
    #[error("{}: {source}", file.display())]
    Read {
        /// The data file.
        file: PathBuf,
        /// The system's error.
        source: std::io::Error,
    },
    /// A row or header line of the data file is malformed.
    #[error("{}:{line}: {reason}", file.display())]
    BadLine {
        /// The data file.
        file: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// The data file has no row.
    #[error("{}: no data row", .0.display())]
    Empty(PathBuf),
    /// The header names more columns than the rows have.
    #[error("{}: the header names {named} columns, the rows have {width}", file.display())]
    Header {
        /// The data file.
        file: PathBuf,
        /// Highest column the header names.
        named: usize,
        /// Values per row.
        width: usize,
    },
    /// The run directory does not exist or is not a directory.
    #[error("{}: not a run directory (does not exist or is not a directory)", .0.display())]
    NotADirectory(PathBuf),
    /// A column the comparison needs is not in the data file.
    #[error("{}: no column {column} (the rows have {width})", file.display())]
    NoColumn {
        /// The data file.
        file: PathBuf,
        /// 1-based column.
        column: usize,
        /// Values per row.
        width: usize,
    },
    /// The oobleck series cannot be read or lacks a column.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The window does not fit a series.
    #[error("{}: {reason}", file.display())]
    Window {
        /// The series file.
        file: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The options are invalid.
    #[error("{0}")]
    Options(String),
}

/// A time series written by the C++ LF-DEM code.
#[derive(Clone, Debug, PartialEq)]
pub struct LfdemSeries {
    /// The file it was read from.
    pub file: PathBuf,
    /// The code's version from a `# LF_DEM version V` line, if any.
    pub version: Option<String>,
    /// Column names from the header: `names[k - 1]` names column `k` (empty if unnamed).
    pub names: Vec<String>,
    /// The values, column by column: `columns[k - 1][row]`.
    pub columns: Vec<Vec<f64>>,
}

/// Prefix of the header comment that gives the code's version.
const VERSION_PREFIX: &str = "LF_DEM version";

impl LfdemSeries {
    /// Read a data file (format in the module documentation).
    pub fn read(file: &Path) -> Result<Self, LfdemError> {
        let text = std::fs::read_to_string(file).map_err(|source| LfdemError::Read { file: file.to_path_buf(), source })?;
        Self::parse(&text, file)
    }

    /// Parse the text of a data file; `file` names it in errors.
    pub fn parse(text: &str, file: &Path) -> Result<Self, LfdemError> {
        let bad = |line: usize, reason: String| LfdemError::BadLine { file: file.to_path_buf(), line, reason };
        let mut names: Vec<String> = Vec::new();
        let mut version = None;
        let mut columns: Vec<Vec<f64>> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = raw.trim();
            if line.is_empty() {
                continue;
            }
            if let Some(comment) = line.strip_prefix('#') {
                let comment = comment.trim();
                if let Some(v) = comment.strip_prefix(VERSION_PREFIX) {
                    version = Some(v.trim().to_string());
                }
                if let Some((range, name)) = header_column(comment).map_err(|r| bad(line_no, r))? {
                    if names.len() < *range.end() {
                        names.resize(*range.end(), String::new());
                    }
                    for k in range {
                        names[k - 1] = name.to_string();
                    }
                }
                continue;
            }
            let values = line
                .split_whitespace()
                .enumerate()
                .map(|(k, w)| w.parse::<f64>().map_err(|_| bad(line_no, format!("value {} ({w:?}) is not a number", k + 1))))
                .collect::<Result<Vec<f64>, LfdemError>>()?;
            if columns.is_empty() {
                columns = vec![Vec::new(); values.len()];
            } else if values.len() != columns.len() {
                return Err(bad(line_no, format!("{} values, the rows above have {}", values.len(), columns.len())));
            }
            for (c, v) in columns.iter_mut().zip(values) {
                c.push(v);
            }
        }
        if columns.is_empty() {
            return Err(LfdemError::Empty(file.to_path_buf()));
        }
        if names.len() > columns.len() {
            return Err(LfdemError::Header { file: file.to_path_buf(), named: names.len(), width: columns.len() });
        }
        names.resize(columns.len(), String::new());
        Ok(LfdemSeries { file: file.to_path_buf(), version, names, columns })
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// True when there is no row.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The values of 1-based column `k`.
    pub fn column(&self, k: usize) -> Result<&[f64], LfdemError> {
        k.checked_sub(1).and_then(|i| self.columns.get(i)).map(Vec::as_slice).ok_or_else(|| LfdemError::NoColumn {
            file: self.file.clone(),
            column: k,
            width: self.columns.len(),
        })
    }

    /// The header's name of 1-based column `k` (empty when unnamed).
    pub fn name(&self, k: usize) -> Option<&str> {
        k.checked_sub(1).and_then(|i| self.names.get(i)).map(String::as_str)
    }
}

/// A header comment `k: name` or `k-m: name` (after the `#`): the 1-based columns and
/// the name; `None` for any other comment.
fn header_column(comment: &str) -> Result<Option<(std::ops::RangeInclusive<usize>, &str)>, String> {
    let Some((head, name)) = comment.split_once(':') else {
        return Ok(None);
    };
    let head = head.trim();
    if head.is_empty() || !head.bytes().all(|b| b.is_ascii_digit() || b == b'-') {
        return Ok(None);
    }
    let number = |s: &str| s.parse::<usize>().ok().filter(|&k| k >= 1);
    let range = match head.split_once('-') {
        Some((a, b)) => number(a).zip(number(b)).map(|(a, b)| a..=b),
        None => number(head).map(|k| k..=k),
    };
    match range {
        Some(r) if r.start() <= r.end() => Ok(Some((r, name.trim()))),
        _ => Err(format!("header line `#{comment}`: bad column number")),
    }
}

/// Mean and standard error of a window by `blocks` consecutive blocks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlockMean {
    /// Mean of the rows, units of the data.
    pub mean: f64,
    /// Standard error of the mean, units of the data (module documentation).
    pub stderr: f64,
    /// Rows averaged.
    pub rows: usize,
    /// Blocks of the error.
    pub blocks: usize,
}

/// Mean of `x` and the standard error of `blocks` consecutive blocks (module
/// documentation); `None` when `x` has fewer rows than blocks or `blocks < MIN_BLOCKS`.
pub fn block_mean(x: &[f64], blocks: usize) -> Option<BlockMean> {
    let n = x.len();
    if blocks < MIN_BLOCKS || n < blocks {
        return None;
    }
    let (short, longer) = (n / blocks, n % blocks);
    let mut means = Vec::with_capacity(blocks);
    let mut start = 0;
    for b in 0..blocks {
        let len = short + usize::from(b < longer);
        means.push(mean_of(&x[start..start + len]));
        start += len;
    }
    let m = mean_of(&means);
    let b = blocks as f64;
    let var = means.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (b * (b - 1.0));
    Some(BlockMean { mean: mean_of(x), stderr: var.sqrt(), rows: n, blocks })
}

/// The rows whose strain lies in `(from, to]`, up to [`STRAIN_TOL`] relative to
/// `max(1, |to|)`.
pub fn window_rows(strain: &[f64], from: f64, to: f64) -> Vec<usize> {
    let tol = STRAIN_TOL * to.abs().max(1.0);
    (0..strain.len()).filter(|&i| strain[i] > from + tol && strain[i] <= to + tol).collect()
}

/// One compared quantity: an LF-DEM column and the oobleck columns that make it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LfdemQuantity {
    /// Short name (the table's and CSV's key).
    pub name: &'static str,
    /// Words for the report.
    pub label: &'static str,
    /// Unit of the compared values.
    pub unit: &'static str,
    /// 1-based LF-DEM column.
    pub lfdem_column: usize,
    /// Whether the LF-DEM column is divided by its shear rate (column 3).
    pub lfdem_per_rate: bool,
    /// oobleck series columns summed.
    pub oobleck_columns: &'static [&'static str],
    /// Added to the oobleck sum, units of the quantity.
    pub oobleck_offset: f64,
    /// Whether the oobleck sum is divided by its `shear_rate`.
    pub oobleck_per_rate: bool,
}

/// The compared quantities, in report order (mapping in the module documentation).
pub const QUANTITIES: &[LfdemQuantity] = &[
    LfdemQuantity {
        name: "eta_r",
        label: "eta_r",
        unit: "eta0",
        lfdem_column: COL_VISCOSITY,
        lfdem_per_rate: false,
        oobleck_columns: &["eta_r"],
        oobleck_offset: 0.0,
        oobleck_per_rate: false,
    },
    LfdemQuantity {
        name: "eta_contact",
        label: "contact part",
        unit: "eta0",
        lfdem_column: COL_VISCOSITY_CONTACT,
        lfdem_per_rate: false,
        oobleck_columns: &["eta_contact", "eta_repulsion"],
        oobleck_offset: 0.0,
        oobleck_per_rate: false,
    },
    LfdemQuantity {
        name: "eta_dashpot",
        label: "dashpot part",
        unit: "eta0",
        lfdem_column: COL_VISCOSITY_DASHPOT,
        lfdem_per_rate: false,
        oobleck_columns: &["eta_dashpot"],
        oobleck_offset: 0.0,
        oobleck_per_rate: false,
    },
    LfdemQuantity {
        name: "eta_hydro",
        label: "hydro part incl. solvent",
        unit: "eta0",
        lfdem_column: COL_VISCOSITY_HYDRO,
        lfdem_per_rate: false,
        oobleck_columns: &["eta_hydro", "eta_einstein"],
        oobleck_offset: SOLVENT_VISCOSITY,
        oobleck_per_rate: false,
    },
    LfdemQuantity {
        name: "n1",
        label: "N1/gamma_dot",
        unit: "eta0",
        lfdem_column: COL_N1,
        lfdem_per_rate: false,
        oobleck_columns: &["n1"],
        oobleck_offset: 0.0,
        oobleck_per_rate: true,
    },
    LfdemQuantity {
        name: "n2",
        label: "N2/gamma_dot",
        unit: "eta0",
        lfdem_column: COL_N2,
        lfdem_per_rate: false,
        oobleck_columns: &["n2"],
        oobleck_offset: 0.0,
        oobleck_per_rate: true,
    },
    LfdemQuantity {
        name: "pressure",
        label: "pressure/gamma_dot",
        unit: "eta0",
        lfdem_column: COL_PRESSURE,
        lfdem_per_rate: true,
        oobleck_columns: &["pressure"],
        oobleck_offset: 0.0,
        oobleck_per_rate: true,
    },
    LfdemQuantity {
        name: "pressure_contact",
        label: "contact pressure/gamma_dot",
        unit: "eta0",
        lfdem_column: COL_PRESSURE_CONTACT,
        lfdem_per_rate: true,
        oobleck_columns: &["pressure_contact"],
        oobleck_offset: 0.0,
        oobleck_per_rate: true,
    },
    LfdemQuantity {
        name: "z",
        label: "Z",
        unit: "contacts per particle",
        lfdem_column: COL_Z,
        lfdem_per_rate: false,
        oobleck_columns: &["z"],
        oobleck_offset: 0.0,
        oobleck_per_rate: false,
    },
];

/// How to compare.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompareOptions {
    /// Start of the strain window (excluded), dimensionless.
    pub from: f64,
    /// End of the strain window (included), dimensionless.
    pub to: f64,
    /// Blocks of each side's standard error.
    pub blocks: usize,
    /// LF-DEM's CPU seconds per unit strain, when known from elsewhere (s).
    pub lfdem_cpu_per_strain: Option<f64>,
}

impl CompareOptions {
    /// The window `(from, to]` with [`DEFAULT_BLOCKS`] blocks and no LF-DEM cost.
    pub fn new(from: f64, to: f64) -> Self {
        CompareOptions { from, to, blocks: DEFAULT_BLOCKS, lfdem_cpu_per_strain: None }
    }

    fn check(&self) -> Result<(), LfdemError> {
        if !(self.from.is_finite() && self.to.is_finite() && self.from < self.to) {
            return Err(LfdemError::Options(format!("strain window ({}, {}]: need finite from < to", self.from, self.to)));
        }
        if self.blocks < MIN_BLOCKS {
            return Err(LfdemError::Options(format!("{} blocks: at least {MIN_BLOCKS} are needed", self.blocks)));
        }
        Ok(())
    }
}

/// One side's values of the window of a quantity.
fn side_estimate(file: &Path, name: &str, values: &[f64], opts: &CompareOptions) -> Result<BlockMean, LfdemError> {
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(LfdemError::Window { file: file.to_path_buf(), reason: format!("{name}: window row {i} is not finite") });
    }
    block_mean(values, opts.blocks).ok_or_else(|| LfdemError::Window {
        file: file.to_path_buf(),
        reason: format!("{} rows in strain ({}, {}], fewer than the {} blocks", values.len(), opts.from, opts.to, opts.blocks),
    })
}

/// One quantity compared.
#[derive(Clone, Debug, PartialEq)]
pub struct QuantityComparison {
    /// What is compared.
    pub quantity: LfdemQuantity,
    /// oobleck's mean and error, units of the quantity.
    pub oobleck: BlockMean,
    /// LF-DEM's mean and error, units of the quantity.
    pub lfdem: BlockMean,
    /// `oobleck.mean - lfdem.mean`, units of the quantity.
    pub difference: f64,
    /// `sqrt(oobleck.stderr^2 + lfdem.stderr^2)`, units of the quantity.
    pub combined_se: f64,
    /// `difference / combined_se` (0 when both are 0, infinite when only the SE is).
    pub ratio: f64,
    /// `|difference| <= AGREEMENT_SE * combined_se`.
    pub within: bool,
}

impl QuantityComparison {
    pub(crate) fn new(quantity: LfdemQuantity, oobleck: BlockMean, lfdem: BlockMean) -> Self {
        let difference = oobleck.mean - lfdem.mean;
        let combined_se = oobleck.stderr.hypot(lfdem.stderr);
        let ratio = if difference == 0.0 { 0.0 } else { difference / combined_se };
        QuantityComparison {
            quantity,
            oobleck,
            lfdem,
            difference,
            combined_se,
            ratio,
            within: difference.abs() <= AGREEMENT_SE * combined_se,
        }
    }
}

/// The cost of one side over the window.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cost {
    /// CPU seconds per unit strain (s), when known.
    pub cpu_per_strain: Option<f64>,
    /// Time steps per unit strain, when known.
    pub steps_per_strain: Option<f64>,
}

/// An oobleck run compared with an LF-DEM series.
#[derive(Clone, Debug, PartialEq)]
pub struct LfdemComparison {
    /// The oobleck series files: one, or one per realization ([`crate::lfdem_ensemble`]),
    /// each a file or a name, for a table built in memory.
    pub oobleck_files: Vec<PathBuf>,
    /// The LF-DEM data file.
    pub lfdem_file: PathBuf,
    /// The LF-DEM version named in its header.
    pub lfdem_version: Option<String>,
    /// The options used.
    pub options: CompareOptions,
    /// oobleck's rows in the window (of all realizations).
    pub oobleck_rows: usize,
    /// Realizations on oobleck's side: 1 for one run, whose errors are its blocks';
    /// more for an ensemble, whose errors are those of [`crate::lfdem_ensemble`].
    pub realizations: usize,
    /// LF-DEM's rows in the window.
    pub lfdem_rows: usize,
    /// One entry per [`QUANTITIES`] entry, in order.
    pub quantities: Vec<QuantityComparison>,
    /// oobleck's cost over the window.
    pub oobleck_cost: Cost,
    /// LF-DEM's cost over the window.
    pub lfdem_cost: Cost,
}

/// Compare the run in `run_dir` (its `series.parquet`, or the parts of a running run)
/// with an LF-DEM series.
pub fn compare_run(run_dir: &Path, lfdem: &LfdemSeries, opts: &CompareOptions) -> Result<LfdemComparison, LfdemError> {
    if !run_dir.is_dir() {
        return Err(LfdemError::NotADirectory(run_dir.to_path_buf()));
    }
    let table = read_table(&run_dir.join(SERIES_FILE))?;
    compare_series(&table, lfdem, opts)
}

/// Check that a series' last strain reaches `to`.
fn check_reaches(file: &Path, strain: &[f64], opts: &CompareOptions) -> Result<(), LfdemError> {
    let last = strain.last().copied().unwrap_or(f64::NEG_INFINITY);
    if last < opts.to - STRAIN_TOL * opts.to.abs().max(1.0) {
        return Err(LfdemError::Window {
            file: file.to_path_buf(),
            reason: format!("the series ends at strain {last}, before the end of the window {}", opts.to),
        });
    }
    Ok(())
}

/// Compare an oobleck series table with an LF-DEM series (module documentation).
pub fn compare_series(table: &Table, lfdem: &LfdemSeries, opts: &CompareOptions) -> Result<LfdemComparison, LfdemError> {
    opts.check()?;
    let ofile = table.source.clone();
    let ostrain = table.f64("strain")?;
    check_reaches(&ofile, ostrain, opts)?;
    let orows = window_rows(ostrain, opts.from, opts.to);
    let orate = table.f64("shear_rate")?;

    let lstrain = lfdem.column(COL_STRAIN)?;
    check_reaches(&lfdem.file, lstrain, opts)?;
    let lrows = window_rows(lstrain, opts.from, opts.to);
    let lrate = lfdem.column(COL_SHEAR_RATE)?;

    let mut quantities = Vec::with_capacity(QUANTITIES.len());
    for q in QUANTITIES {
        let cols = q.oobleck_columns.iter().map(|c| table.f64(c)).collect::<Result<Vec<&[f64]>, IoError>>()?;
        let ovalues: Vec<f64> = orows
            .iter()
            .map(|&i| {
                let sum = q.oobleck_offset + cols.iter().map(|c| c[i]).sum::<f64>();
                if q.oobleck_per_rate {
                    sum / orate[i]
                } else {
                    sum
                }
            })
            .collect();
        let lcol = lfdem.column(q.lfdem_column)?;
        let lvalues: Vec<f64> = lrows.iter().map(|&i| if q.lfdem_per_rate { lcol[i] / lrate[i] } else { lcol[i] }).collect();
        let o = side_estimate(&ofile, q.name, &ovalues, opts)?;
        let l = side_estimate(&lfdem.file, q.name, &lvalues, opts)?;
        quantities.push(QuantityComparison::new(*q, o, l));
    }

    let oobleck_cost = oobleck_cost(table, ostrain, &orows);
    let lfdem_steps = lfdem.column(COL_DT).ok().and_then(|dt| {
        let strain_per_step: Vec<f64> = lrows.iter().map(|&i| dt[i] * lrate[i]).collect();
        let m = if strain_per_step.is_empty() { 0.0 } else { mean_of(&strain_per_step) };
        (m > 0.0).then(|| 1.0 / m)
    });
    Ok(LfdemComparison {
        oobleck_files: vec![ofile],
        lfdem_file: lfdem.file.clone(),
        lfdem_version: lfdem.version.clone(),
        options: *opts,
        oobleck_rows: orows.len(),
        realizations: 1,
        lfdem_rows: lrows.len(),
        quantities,
        oobleck_cost,
        lfdem_cost: Cost { cpu_per_strain: opts.lfdem_cpu_per_strain, steps_per_strain: lfdem_steps },
    })
}

/// The sum of the increments of a cumulative counter over the window rows `rows`; a
/// decrease marks a restart (a resumed run), whose increment is the row's own value.
fn window_increments(counter: &[f64], rows: &[usize]) -> f64 {
    rows.iter()
        .map(|&i| {
            let previous = if i == 0 { 0.0 } else { counter[i - 1] };
            if counter[i] >= previous {
                counter[i] - previous
            } else {
                counter[i]
            }
        })
        .sum()
}

/// The strain at the start of row `i`'s interval: the previous row's strain, or for the
/// first row its strain less the interval to the next (the start of the run).
fn interval_start(strain: &[f64], i: usize) -> f64 {
    match i {
        0 if strain.len() >= 2 => strain[0] - (strain[1] - strain[0]),
        0 => 0.0,
        _ => strain[i - 1],
    }
}

/// oobleck's cost over the window rows (module documentation); unknown parts are `None`.
fn oobleck_cost(table: &Table, strain: &[f64], rows: &[usize]) -> Cost {
    let (Some(&first), Some(&last)) = (rows.first(), rows.last()) else {
        return Cost { cpu_per_strain: None, steps_per_strain: None };
    };
    let span = strain[last] - interval_start(strain, first);
    let per_strain = |total: f64| (span > 0.0 && total.is_finite()).then(|| total / span);
    let cpu = table.f64("cpu_s").ok().and_then(|c| per_strain(window_increments(c, rows)));
    let steps = table.i64("steps").ok().and_then(|s| {
        let s: Vec<f64> = s.iter().map(|&v| v as f64).collect();
        per_strain(window_increments(&s, rows))
    });
    Cost { cpu_per_strain: cpu, steps_per_strain: steps }
}

/// Significant digits of a printed standard error.
const SE_SIGNIFICANT: i32 = 2;
/// Fewest decimals printed (the README's tables print 3).
const MIN_DECIMALS: i32 = 3;
/// Most decimals printed.
const MAX_DECIMALS: i32 = 8;

/// Decimals to print a value with standard error `se`: [`SE_SIGNIFICANT`] digits of the
/// error, within [`MIN_DECIMALS`, `MAX_DECIMALS`].
fn decimals(se: f64) -> usize {
    let d = if se > 0.0 && se.is_finite() { SE_SIGNIFICANT - 1 - se.log10().floor() as i32 } else { MIN_DECIMALS };
    d.clamp(MIN_DECIMALS, MAX_DECIMALS) as usize
}

/// `mean +- se` with decimals set by the error.
fn pm(mean: f64, se: f64, plus_minus: &str) -> String {
    let d = decimals(se);
    format!("{mean:.d$} {plus_minus} {se:.d$}")
}

/// A cost in words.
fn cost_words(c: &Cost) -> String {
    let cpu = c.cpu_per_strain.map_or("CPU time unknown".to_string(), |v| format!("{v:.0} CPU s per unit strain"));
    let steps = c.steps_per_strain.map_or("steps unknown".to_string(), |v| format!("{v:.0} steps per unit strain"));
    format!("{cpu}, {steps}")
}

impl LfdemComparison {
    /// Whether every quantity agrees within [`AGREEMENT_SE`] combined standard errors.
    pub fn all_within(&self) -> bool {
        self.quantities.iter().all(|q| q.within)
    }

    /// The quantities that do not agree.
    pub fn outside(&self) -> Vec<&QuantityComparison> {
        self.quantities.iter().filter(|q| !q.within).collect()
    }

    /// Table rows: quantity, oobleck, LF-DEM, difference, ratio, verdict.
    fn rows(&self, plus_minus: &str) -> Vec<[String; 6]> {
        self.quantities
            .iter()
            .map(|q| {
                let d = decimals(q.combined_se);
                [
                    format!("{} ({})", q.quantity.label, q.quantity.unit),
                    pm(q.oobleck.mean, q.oobleck.stderr, plus_minus),
                    pm(q.lfdem.mean, q.lfdem.stderr, plus_minus),
                    format!("{:.d$} {plus_minus} {:.d$}", q.difference, q.combined_se),
                    format!("{:.2}", q.ratio),
                    if q.within { "yes".into() } else { "NO".into() },
                ]
            })
            .collect()
    }

    /// Column titles of the table.
    fn titles(&self) -> [String; 6] {
        [
            "quantity".into(),
            "oobleck mean +- SE".into(),
            "LF-DEM mean +- SE".into(),
            "difference +- combined SE".into(),
            "difference / combined SE".into(),
            format!("within {AGREEMENT_SE} SE?"),
        ]
    }

    /// One line saying what was compared.
    fn what(&self) -> String {
        let errors = if self.realizations > 1 {
            format!(
                "oobleck: the mean of {} realizations, its standard error the larger of their scatter's and of their {}-block errors combined; LF-DEM: standard errors from {} consecutive blocks",
                self.realizations, self.options.blocks, self.options.blocks
            )
        } else {
            format!("standard errors from {} consecutive blocks on each side", self.options.blocks)
        };
        format!(
            "strain window ({}, {}]: {} oobleck rows, {} LF-DEM rows; {errors}; combined SE = sqrt(SE_oobleck^2 + SE_LF-DEM^2)",
            self.options.from, self.options.to, self.oobleck_rows, self.lfdem_rows
        )
    }

    /// The oobleck series files, joined for a title line.
    fn files(&self, quote: &str) -> String {
        self.oobleck_files.iter().map(|f| format!("{quote}{}{quote}", f.display())).collect::<Vec<_>>().join(", ")
    }

    /// The verdict in words.
    fn verdict(&self) -> String {
        let out = self.outside();
        if out.is_empty() {
            format!("all {} quantities within {AGREEMENT_SE} combined SE", self.quantities.len())
        } else {
            let names: Vec<&str> = out.iter().map(|q| q.quantity.name).collect();
            format!("{} of {} quantities outside {AGREEMENT_SE} combined SE: {}", out.len(), self.quantities.len(), names.join(", "))
        }
    }

    /// A plain-text report: the table in aligned columns, the costs and the verdict.
    pub fn report(&self) -> String {
        let titles = self.titles();
        let rows = self.rows("+-");
        let mut width = titles.clone().map(|t| t.len());
        for r in &rows {
            for (w, c) in width.iter_mut().zip(r) {
                *w = (*w).max(c.len());
            }
        }
        let mut s = String::new();
        let _ = writeln!(s, "{} against LF-DEM {}", self.files(""), self.lfdem_file.display());
        let _ = writeln!(s, "{}", self.what());
        for r in std::iter::once(&titles).chain(&rows) {
            let cells: Vec<String> = r.iter().zip(&width).map(|(c, w)| format!("{c:<w$}")).collect();
            let _ = writeln!(s, "{}", cells.join(" | ").trim_end());
        }
        let _ = writeln!(s, "cost: oobleck {}; LF-DEM {}", cost_words(&self.oobleck_cost), cost_words(&self.lfdem_cost));
        let _ = write!(s, "{}", self.verdict());
        s
    }

    /// A markdown document: what was compared, the table, the costs and the verdict.
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let version = self.lfdem_version.as_deref().map_or(String::new(), |v| format!(" (LF_DEM version {v})"));
        let _ = writeln!(s, "# oobleck against LF-DEM{version}\n");
        let _ = writeln!(s, "- oobleck series: {}", self.files("`"));
        let _ = writeln!(s, "- LF-DEM series: `{}`", self.lfdem_file.display());
        let _ = writeln!(s, "- {}", self.what());
        let _ = writeln!(s, "- agreement: |difference| <= {AGREEMENT_SE} combined SE\n");
        let titles = self.titles();
        let _ = writeln!(s, "| {} |", titles.join(" | "));
        let _ = writeln!(s, "|{}", "---|".repeat(titles.len()));
        for r in self.rows("±") {
            let _ = writeln!(s, "| {} |", r.join(" | "));
        }
        let _ =
            writeln!(s, "\nCost over the window: oobleck {}; LF-DEM {}.\n", cost_words(&self.oobleck_cost), cost_words(&self.lfdem_cost));
        let _ = writeln!(s, "Result: {}.", self.verdict());
        s
    }

    /// CSV: one row per quantity, with a header line.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "quantity,unit,oobleck_mean,oobleck_se,oobleck_rows,lfdem_mean,lfdem_se,lfdem_rows,difference,combined_se,ratio,within\n",
        );
        for q in &self.quantities {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{}",
                q.quantity.name,
                q.quantity.unit,
                q.oobleck.mean,
                q.oobleck.stderr,
                q.oobleck.rows,
                q.lfdem.mean,
                q.lfdem.stderr,
                q.lfdem.rows,
                q.difference,
                q.combined_se,
                q.ratio,
                q.within
            );
        }
        s
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use oobleck_formats::{Column, ColumnData};

    /// The reference data copied into the repository (data/reference/lfdem/).
    fn reference(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../data/reference/lfdem").join(name)
    }

    /// Round to the digits the README prints.
    fn rounded(x: f64, decimals: i32) -> f64 {
        let f = 10f64.powi(decimals);
        (x * f).round() / f
    }

    /// The README's summary table: (column, mean, 5-block SE), strain window, rows, mean dt.
    fn check_table(file: &str, from: f64, to: f64, rows: usize, table: &[(usize, f64, f64)], dt: f64) {
        let s = LfdemSeries::read(&reference(file)).unwrap();
        assert_eq!(s.version.as_deref(), Some("00fa7cc0"));
        let idx = window_rows(s.column(COL_STRAIN).unwrap(), from, to);
        assert_eq!(idx.len(), rows, "{file}: rows in ({from}, {to}]");
        for &(col, mean, se) in table {
            let c = s.column(col).unwrap();
            let x: Vec<f64> = idx.iter().map(|&i| c[i]).collect();
            let b = block_mean(&x, DEFAULT_BLOCKS).unwrap();
            assert_eq!(
                (rounded(b.mean, 3), rounded(b.stderr, 3)),
                (mean, se),
                "{file} column {col} ({}): {} +- {}",
                s.name(col).unwrap(),
                b.mean,
                b.stderr
            );
        }
        let dts = s.column(COL_DT).unwrap();
        let m = mean_of(&idx.iter().map(|&i| dts[i]).collect::<Vec<_>>());
        assert_eq!(format!("{m:.3e}"), format!("{dt:.3e}"));
    }

    #[test]
    fn reader_reproduces_the_frictionless_summary_of_the_readme() {
        // /work/shared/reference/lfdem/README.md, "Summary": strain 1-3, 200 rows, 5 blocks.
        check_table(
            "data_phi055_frictionless.dat",
            1.0,
            3.0,
            200,
            &[
                (COL_VISCOSITY, 24.458, 0.723),
                (COL_VISCOSITY_CONTACT, 17.400, 0.734),
                (COL_VISCOSITY_DASHPOT, 0.339, 0.006),
                (COL_VISCOSITY_HYDRO, 6.718, 0.075),
                (COL_N1, -4.073, 0.341),
                (COL_N2, -4.905, 0.751),
                (COL_PRESSURE, 25.979, 1.174),
                (COL_Z, 2.823, 0.024),
            ],
            2.980e-4,
        );
    }

    #[test]
    fn reader_reproduces_the_frictional_summary_of_the_readme() {
        // the README's "Frictional run" table: strain 1-2, 5 blocks.
        check_table(
            "data_phi052_mu1.dat",
            1.0,
            2.0,
            100,
            &[
                (COL_VISCOSITY, 127.533, 3.175),
                (COL_VISCOSITY_CONTACT, 121.670, 3.153),
                (COL_VISCOSITY_DASHPOT, 0.446, 0.014),
                (COL_VISCOSITY_HYDRO, 5.417, 0.041),
                (COL_N1, 3.788, 9.930),
                (COL_N2, -59.573, 5.673),
                (COL_PRESSURE, 190.288, 6.384),
                (COL_Z, 2.993, 0.020),
                (COL_Z_FRICTIONAL, 2.993, 0.020),
            ],
            1.176e-4,
        );
    }

    #[test]
    fn reader_names_columns_and_parts_of_a_viscosity() {
        let s = LfdemSeries::read(&reference("data_phi055_frictionless.dat")).unwrap();
        assert_eq!(s.columns.len(), 29);
        assert_eq!(s.len(), 301);
        assert_eq!(s.name(COL_STRAIN), Some("cumulated shear strain"));
        assert_eq!(s.name(COL_VISCOSITY), Some("viscosity"));
        assert_eq!(s.name(COL_Z), Some("contact number"));
        assert_eq!(s.name(28), Some("shear strain"));
        // the README: 4 = 5 + 6 + 7 on every row
        let (v, c, d, h) = (s.column(4).unwrap(), s.column(5).unwrap(), s.column(6).unwrap(), s.column(7).unwrap());
        for i in 0..s.len() {
            assert!((v[i] - (c[i] + d[i] + h[i])).abs() < 1e-4 * v[i].abs().max(1.0), "row {i}");
        }
        assert!(s.column(30).unwrap_err().to_string().contains("no column 30"));
    }

    #[test]
    fn a_bad_row_names_the_file_and_the_line() {
        let f = Path::new("some/data.dat");
        let text = "# LF_DEM version x\n#1: time\n#2: strain\n\n0 0\n1 0.5\n2 abc\n";
        let e = LfdemSeries::parse(text, f).unwrap_err().to_string();
        assert!(e.contains("some/data.dat:7") && e.contains("abc"), "{e}");
        let e = LfdemSeries::parse("1 2 3\n4 5\n", f).unwrap_err().to_string();
        assert!(e.contains("some/data.dat:2") && e.contains("2 values"), "{e}");
        let e = LfdemSeries::parse("#5-3: x\n1 2\n", f).unwrap_err().to_string();
        assert!(e.contains(":1:") && e.contains("column number"), "{e}");
        assert!(LfdemSeries::parse("# nothing\n", f).unwrap_err().to_string().contains("no data row"));
        let e = LfdemSeries::parse("#3: c\n1 2\n", f).unwrap_err().to_string();
        assert!(e.contains("names 3 columns, the rows have 2"), "{e}");
        let ok = LfdemSeries::parse("# a comment: with a colon\n#2-3: pair\n1 2 3\n", f).unwrap();
        assert_eq!(ok.names, vec!["".to_string(), "pair".into(), "pair".into()]);
    }

    #[test]
    fn blocks_split_like_array_split_and_use_the_sample_variance() {
        // 7 rows in 3 blocks: lengths 3, 2, 2.
        let x = [1.0, 2.0, 3.0, 10.0, 20.0, 5.0, 7.0];
        let b = block_mean(&x, 3).unwrap();
        let m = [2.0, 15.0, 6.0];
        let mm = (2.0 + 15.0 + 6.0) / 3.0;
        let var = m.iter().map(|v: &f64| (v - mm).powi(2)).sum::<f64>() / (3.0 * 2.0);
        assert!((b.stderr - var.sqrt()).abs() < 1e-12);
        assert!((b.mean - 48.0 / 7.0).abs() < 1e-12);
        assert_eq!(block_mean(&x, 8), None);
        assert_eq!(block_mean(&x, 1), None);
        assert_eq!(block_mean(&[2.0; 10], 5).unwrap().stderr, 0.0);
    }

    #[test]
    fn window_is_half_open_with_a_tolerance() {
        let strain = [0.9, 1.0 + 1e-12, 1.1, 1.2, 2.0 - 1e-12, 2.1];
        assert_eq!(window_rows(&strain, 1.0, 2.0), vec![2, 3, 4]);
    }

    /// Values exactly representable (multiples of 1/1024), so sums are exact.
    fn dyadic(k: usize, scale: f64) -> f64 {
        ((k * 37 % 101) as f64 * scale).round() / 1024.0
    }

    /// A synthetic LF-DEM series and the oobleck series of the same values.
    pub(crate) fn synthetic(rows: usize, interval: f64) -> (LfdemSeries, Table) {
        let width = COL_DT;
        let mut cols = vec![vec![0.0; rows]; width];
        for i in 0..rows {
            let strain = interval * (i + 1) as f64;
            for (k, c) in cols.iter_mut().enumerate() {
                c[i] = dyadic(i + 3 * k, 64.0 + k as f64);
            }
            cols[COL_STRAIN - 1][i] = strain;
            cols[COL_SHEAR_RATE - 1][i] = 1.0;
            cols[COL_DT - 1][i] = 1.0 / 1024.0;
            cols[COL_VISCOSITY - 1][i] =
                cols[COL_VISCOSITY_CONTACT - 1][i] + cols[COL_VISCOSITY_DASHPOT - 1][i] + cols[COL_VISCOSITY_HYDRO - 1][i];
        }
        let lfdem = LfdemSeries { file: "synthetic.dat".into(), version: None, names: vec![String::new(); width], columns: cols.clone() };
        let get = |c: usize| cols[c - 1].clone();
        let hydro: Vec<f64> = get(COL_VISCOSITY_HYDRO).iter().map(|h| h - SOLVENT_VISCOSITY).collect();
        let f = |name: &str, v: Vec<f64>| (Column::f64(name, "x"), ColumnData::F64(v));
        let zeros = vec![0.0; rows];
        let columns = vec![
            f("strain", get(COL_STRAIN)),
            f("shear_rate", get(COL_SHEAR_RATE)),
            f("eta_r", get(COL_VISCOSITY)),
            f("eta_contact", get(COL_VISCOSITY_CONTACT)),
            f("eta_repulsion", zeros.clone()),
            f("eta_dashpot", get(COL_VISCOSITY_DASHPOT)),
            f("eta_hydro", hydro),
            f("eta_einstein", zeros),
            f("n1", get(COL_N1)),
            f("n2", get(COL_N2)),
            f("pressure", get(COL_PRESSURE)),
            f("pressure_contact", get(COL_PRESSURE_CONTACT)),
            f("z", get(COL_Z)),
            f("cpu_s", (1..=rows).map(|k| 2.0 * k as f64).collect()),
            (Column::i64("steps", "1"), ColumnData::I64((1..=rows as i64).map(|k| 10 * k).collect())),
        ];
        let (columns, data) = columns.into_iter().unzip();
        (lfdem, Table { source: "run/series.parquet".into(), columns, data, metadata: vec![] })
    }

    pub(crate) fn set_column(t: &mut Table, name: &str, f: impl Fn(f64) -> f64) {
        let i = t.columns.iter().position(|c| c.name == name).unwrap();
        if let ColumnData::F64(v) = &mut t.data[i] {
            v.iter_mut().for_each(|x| *x = f(*x));
        }
    }

    #[test]
    fn a_series_compared_with_itself_agrees_with_difference_zero() {
        let (lfdem, table) = synthetic(300, 0.01);
        let c = compare_series(&table, &lfdem, &CompareOptions::new(1.0, 3.0)).unwrap();
        assert_eq!((c.oobleck_rows, c.lfdem_rows), (200, 200));
        assert_eq!(c.quantities.len(), QUANTITIES.len());
        for q in &c.quantities {
            assert_eq!(q.difference, 0.0, "{}", q.quantity.name);
            assert_eq!(q.oobleck, q.lfdem, "{}", q.quantity.name);
            assert!(q.combined_se > 0.0 && q.within, "{}", q.quantity.name);
        }
        assert!(c.all_within());
        // cost: rows 101..=300 of cpu 2 s and 10 steps each over strain 2
        assert!((c.oobleck_cost.cpu_per_strain.unwrap() - 200.0).abs() < 1e-9);
        assert!((c.oobleck_cost.steps_per_strain.unwrap() - 1000.0).abs() < 1e-9);
        assert_eq!(c.lfdem_cost, Cost { cpu_per_strain: None, steps_per_strain: Some(1024.0) });
        assert!(c.report().contains("all 9 quantities within 2 combined SE"), "{}", c.report());
        let md = c.to_markdown();
        assert!(md.contains("| eta_r (eta0) |") && md.contains("| yes |") && !md.contains("| NO |"), "{md}");
        assert_eq!(c.to_csv().lines().count(), 1 + QUANTITIES.len());
    }

    #[test]
    fn a_shift_by_three_combined_se_fails_and_by_one_and_a_half_passes() {
        let (lfdem, mut table) = synthetic(300, 0.01);
        let opts = CompareOptions::new(1.0, 3.0);
        let base = compare_series(&table, &lfdem, &opts).unwrap();
        let se = base.quantities[0].combined_se;
        set_column(&mut table, "eta_r", |x| x + 1.5 * se);
        let c = compare_series(&table, &lfdem, &opts).unwrap();
        assert!(c.all_within() && (c.quantities[0].ratio - 1.5).abs() < 1e-9);
        set_column(&mut table, "eta_r", |x| x + 1.5 * se);
        let c = compare_series(&table, &lfdem, &opts).unwrap();
        let q = &c.quantities[0];
        assert!((q.ratio - 3.0).abs() < 1e-9 && !q.within, "{q:?}");
        assert!(!c.all_within());
        assert_eq!(c.outside().len(), 1);
        assert!(c.report().contains("1 of 9 quantities outside 2 combined SE: eta_r"), "{}", c.report());
        assert!(c.to_markdown().contains("| NO |"));
        // the hydro part is compared with 1 + eta_hydro + eta_einstein: dropping the 1 fails
        let (lfdem, mut table) = synthetic(300, 0.01);
        set_column(&mut table, "eta_hydro", |x| x + SOLVENT_VISCOSITY);
        let c = compare_series(&table, &lfdem, &opts).unwrap();
        assert_eq!(c.outside().iter().map(|q| q.quantity.name).collect::<Vec<_>>(), vec!["eta_hydro"]);
    }

    #[test]
    fn windows_beyond_a_series_and_bad_options_are_refused() {
        let (lfdem, table) = synthetic(150, 0.01);
        let e = compare_series(&table, &lfdem, &CompareOptions::new(1.0, 3.0)).unwrap_err().to_string();
        assert!(e.contains("run/series.parquet") && e.contains("ends at strain 1.5"), "{e}");
        let e = compare_series(&table, &lfdem, &CompareOptions::new(1.0, 0.5)).unwrap_err().to_string();
        assert!(e.contains("from < to"), "{e}");
        let e = compare_series(&table, &lfdem, &CompareOptions { blocks: 60, ..CompareOptions::new(1.0, 1.5) }).unwrap_err().to_string();
        assert!(e.contains("50 rows") && e.contains("60 blocks"), "{e}");
    }

    #[test]
    fn cost_counts_the_increments_across_a_resume() {
        // rows at strain 0.1..1.0; the run was resumed after row 4 (cpu restarts at 0)
        let strain: Vec<f64> = (1..=10).map(|k| 0.1 * k as f64).collect();
        let cpu = [1.0, 2.0, 3.0, 4.0, 0.5, 1.5, 2.5, 3.5, 4.5, 5.5];
        let rows = window_rows(&strain, 0.2, 1.0);
        assert_eq!(rows, (2..10).collect::<Vec<_>>());
        assert!((window_increments(&cpu, &rows) - (1.0 + 1.0 + 0.5 + 5.0)).abs() < 1e-12);
        assert!((interval_start(&strain, 0) - 0.0).abs() < 1e-12);
        assert!((interval_start(&strain, 2) - 0.2).abs() < 1e-12);
    }
}
