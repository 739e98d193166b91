//! # oobleck-analysis
//!
//! Analysis of shear-run outputs: steady-state means and their statistical errors.
//!
//! A run directory written by `oobleck-shear` holds `series.parquet` (one row per
//! output interval of strain) and `final.h5` (the end state). The analysis drops
//! the start-up transient ([`transient`]), averages every rheological column over
//! the remaining rows and estimates the standard error of each mean by block
//! averaging ([`blocking`], Flyvbjerg & Petersen 1989), cross-checked by Sokal's
//! integrated autocorrelation time ([`autocorr`]). [`summary`] gathers this for one
//! run; [`flow_curve`] writes one-row-per-run tables and finds the scene
//! parameters that differ between runs.
//!
//! Structure and contact networks of frames (the tools `oobleck-rdf`, `oobleck-order`,
//! `oobleck-chains`, `oobleck-export`), averaged over the frames a [`select`]ion keeps:
//! [`rdf`] (g(r), per species pair, against the gap, angular map, contact angles),
//! [`steinhardt`] (Q6, crystal-like particles), [`layering`] (density profile along
//! the gradient, layering peak), [`velocity_profile`] (mean flow velocity across the
//! gradient, e.g. between walls), [`network`] (coordination, rattlers, fabric, force
//! chains) on the graph logic of [`graph`] (clusters, rattler removal, spanning);
//! [`gsd`] and [`hoomd`] write frames and contacts as GSD files for OVITO.
//!
//! Accuracy against cost of the simulation settings: [`accuracy`] compares a run with a
//! reference run started from the same state (paired errors, CPU seconds per strain) for
//! the settings listed in a [`variants`] file.
//!
//! Extensional rheology: [`trouton`] compares a planar-extension run with a shear run.

pub mod accuracy;
pub mod autocorr;
pub mod blocking;
pub mod flow_curve;
pub mod graph;
pub mod gsd;
pub mod hoomd;
pub mod jamming;
pub mod layering;
pub mod lfdem_ensemble;
pub mod lfdem_series;
pub mod network;
pub mod outputs;
pub mod rdf;
pub mod select;
pub mod steinhardt;
pub mod summary;
pub mod transient;
pub mod trouton;
pub mod variants;
pub mod velocity_profile;

use std::path::PathBuf;

pub use autocorr::{integrated_autocorrelation, AutocorrEstimate};
pub use blocking::{block_average, BlockEstimate, BlockLevel, BlockingError};
pub use flow_curve::{common_units, summary_columns, varying_parameters, write_summaries};
pub use jamming::{fit_jamming, JammingFit, JammingFitError, ViscosityPoint};
pub use summary::{nominal_phi, quantities, summarize_run, QuantitySummary, RunSummary};
pub use transient::{first_kept_row, TransientError, TransientRule};

use oobleck_formats::IoError;

/// Why a run cannot be analysed. Every variant names the file or directory at fault.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The run directory does not exist or is not a directory.
    #[error("{}: not a run directory (does not exist or is not a directory)", .0.display())]
    NotADirectory(PathBuf),
    /// A file could not be read or written.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The series cannot be cut at the transient.
    #[error("{}: {cause}", file.display())]
    Transient {
        /// The series file.
        file: PathBuf,
        /// What is wrong.
        cause: TransientError,
    },
    /// A column cannot be averaged.
    #[error("{}: column {column}: {cause}", file.display())]
    Column {
        /// The series file.
        file: PathBuf,
        /// The column.
        column: String,
        /// What is wrong.
        cause: BlockingError,
    },
    /// The scene parameters in the provenance are not valid TOML.
    #[error("{}: the scene parameters (oobleck.parameters) are not valid TOML: {reason}", file.display())]
    Parameters {
        /// The series file.
        file: PathBuf,
        /// The parser's message.
        reason: String,
    },
    /// Nothing to analyse.
    #[error("no run directory given")]
    NoRuns,
    /// A run made in another flow than the analysis needs.
    #[error("{}: the run's flow.type is \"{found}\", the analysis needs \"{expected}\" here", file.display())]
    Flow {
        /// The series file.
        file: std::path::PathBuf,
        /// The flow needed.
        expected: &'static str,
        /// The run's.
        found: String,
    },
    /// Two runs compared at equal rate whose rates differ.
    #[error("the shear run's rate ({shear}) and the extension run's ({extension}) differ: the Trouton ratio compares equal rates")]
    Rates {
        /// Mean rates of the two runs.
        shear: f64,
        extension: f64,
    },
    /// Runs of different unit systems cannot share a table: the runs of each system
    /// (`rate: a, b; repulsion: c`).
    #[error("the runs are in different unit systems (control.units), which one table cannot hold: {0}")]
    MixedUnits(String),
}
