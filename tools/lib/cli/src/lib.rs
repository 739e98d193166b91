//! # oobleck-cli
//!
//! Command-line pieces shared by the oobleck binaries, defined once so that every tool
//! spells, documents and checks a flag the same way (clap derives live here, not in the
//! library crates).
//!
//! - [`FrameArgs`]: the run directory, output directory and frame selection of the
//!   structure and network tools (`oobleck-rdf`, `oobleck-order`, `oobleck-chains`).

use std::path::PathBuf;

use oobleck_analysis::outputs::ToolInput;
use oobleck_analysis::select::{FrameSelection, ToolError};

/// The command-line options shared by `oobleck-rdf`, `oobleck-order` and `oobleck-chains`
/// (flattened into each tool's arguments).
#[derive(Clone, Debug, clap::Args)]
pub struct FrameArgs {
    /// Run directory of oobleck-shear (reads its frames.h5 and interactions.parquet).
    pub run_dir: PathBuf,
    /// Directory for the output tables [default: RUN_DIR].
    #[arg(long, value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    /// Drop the frames below this strain (start-up transient).
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub skip_strain: f64,
    /// Use every K-th of the remaining frames.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub every: usize,
    /// Also write each table as CSV beside it (same name, .csv).
    #[arg(long)]
    pub csv: bool,
}

impl FrameArgs {
    /// The tool input these options describe (checks the frame selection).
    pub fn input(self) -> Result<ToolInput, ToolError> {
        Ok(ToolInput {
            out_dir: self.out_dir.unwrap_or_else(|| self.run_dir.clone()),
            run_dir: self.run_dir,
            selection: FrameSelection::new(self.skip_strain, self.every)?,
            csv: self.csv,
        })
    }
}
