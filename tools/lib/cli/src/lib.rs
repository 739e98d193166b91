//! # oobleck-cli
//!
//! Command-line pieces shared by the oobleck binaries, defined once so that every tool
//! spells, documents and checks a flag the same way (clap derives live here, not in the
//! library crates).
//!
//! - [`FrameArgs`]: the run directory, output directory and frame selection of the
//!   structure and network tools (`oobleck-rdf`, `oobleck-order`, `oobleck-chains`).
//! - [`SkipStrain`]: `--skip-strain`, the start-up transient every analysis tool drops.
//! - [`Quiet`]: `--quiet` (`-q`), nothing on stdout but what was asked for.
//! - [`Threads`]: `--threads N`, the worker threads of a simulation.
//! - [`VERSION`] and [`COMMIT`]: `--version` and the provenance's `oobleck.commit`.
//! - [`generate`]: `--generate completion-bash|completion-zsh|completion-fish|man`.
//! - [`exit`]: the exit statuses, the error report and the `main` of every binary.

use std::path::PathBuf;

pub mod exit;
pub mod generate;

/// The git commit this build comes from (`abc1234`, `abc1234-dirty` or `unknown`; see build.rs).
pub const COMMIT: &str = env!("OOBLECK_COMMIT");

/// The version every tool prints for `--version`: `0.1.0 (commit abc1234)`.
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), " (commit ", env!("OOBLECK_COMMIT"), ")");

/// Make every provenance record of this process name [`COMMIT`] (`oobleck.commit`);
/// [`exit::main`] does it first.
pub fn record_commit() {
    oobleck_formats::set_build_commit(COMMIT);
}

use oobleck_analysis::outputs::{Report, ToolInput};
use oobleck_analysis::select::{FrameSelection, ToolError};
use oobleck_analysis::TransientRule;

/// The command-line options shared by `oobleck-rdf`, `oobleck-order` and `oobleck-chains`
/// (flattened into each tool's arguments).
#[derive(Clone, Debug, clap::Args)]
pub struct FrameArgs {
    /// Run directory of oobleck-shear (reads its frames.h5 and interactions.parquet).
    pub run_dir: PathBuf,
    /// Directory for the output tables [default: RUN_DIR] (`--out` as in oobleck-shear: a
    /// tool that writes several files takes a directory, one that writes one file `-o FILE`).
    #[arg(long, visible_alias = "out", value_name = "DIR")]
    pub out_dir: Option<PathBuf>,
    #[command(flatten)]
    pub selection: SelectionArgs,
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
            selection: self.selection.selection()?,
            csv: self.csv,
        })
    }
}

/// `--skip-strain` of every tool that drops the start-up transient of a run (the frame
/// tools through [`SelectionArgs`], `oobleck-viscosity`, `oobleck-accuracy`): one flag, one
/// help text, one default, the steady-state rule [`TransientRule::Default`] of
/// `oobleck_analysis::transient` (each tool records the rule and the strain it skipped in
/// the provenance of what it writes).
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct SkipStrain {
    #[arg(long, value_name = "S", help = skip_strain_help())]
    pub skip_strain: Option<f64>,
}

/// The help of `--skip-strain`, with the default rule as [`TransientRule::describe`] words it.
fn skip_strain_help() -> String {
    format!(
        "Drop the start-up transient: the first S of strain of the run's rows or frames [default: the steady-state rule, {}, \
         counted in series rows or in frames]",
        TransientRule::Default.describe()
    )
}

impl SkipStrain {
    /// The transient rule: [`TransientRule::Default`] unless `--skip-strain` was given; an
    /// error naming the option and its range for a negative or non-finite value.
    pub fn rule(&self) -> Result<TransientRule, ToolError> {
        oobleck_analysis::select::check_skip_strain(self.skip_strain)
    }
}

/// `--skip-strain` ([`SkipStrain`]) and `--every` of the frame tools (`oobleck-rdf`,
/// `-order`, `-chains`, `-export`).
#[derive(Clone, Copy, Debug, clap::Args)]
pub struct SelectionArgs {
    #[command(flatten)]
    pub skip: SkipStrain,
    /// Use every K-th of the remaining frames.
    #[arg(long, value_name = "K", default_value_t = 1)]
    pub every: usize,
}

impl SelectionArgs {
    /// The checked selection.
    pub fn selection(&self) -> Result<FrameSelection, ToolError> {
        FrameSelection::new(self.skip.skip_strain, self.every)
    }
}

/// `--quiet` (`-q`) of every tool (flattened into its arguments): nothing on stdout but
/// what was asked for (a scene by `--print-scene`, say); errors and warnings still go to
/// stderr.
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct Quiet {
    /// Print nothing on stdout but what was asked for (errors and warnings still go to stderr).
    #[arg(short, long, global = true)]
    pub quiet: bool,
}

/// `--threads N` of the simulation tools (flattened into their arguments): the worker
/// threads of the force balance, by default every CPU the process may run on (its
/// affinity mask, which schedulers such as Slurm set). The results are the same bit for
/// bit whatever the count.
#[derive(Clone, Copy, Debug, Default, clap::Args)]
pub struct Threads {
    /// Worker threads [default: the CPUs this process may run on (its affinity mask)];
    /// the results are the same bit for bit whatever the count. The make studies pass 1
    /// (they run `make -j` simulations side by side).
    #[arg(long, value_name = "N")]
    pub threads: Option<std::num::NonZeroUsize>,
}

impl Threads {
    /// The number of worker threads asked for, or the CPUs available.
    pub fn count(&self) -> usize {
        self.threads.map_or_else(oobleck_run::threads::available_threads, |n| n.get())
    }
}

impl Quiet {
    /// Print a line of the tool's report on stdout, unless quiet.
    pub fn line(&self, text: impl std::fmt::Display) {
        if !self.quiet {
            println!("{text}");
        }
    }

    /// Print an analysis report: its lines, then `wrote FILE` for each file written.
    pub fn report(&self, report: &Report) {
        for l in &report.lines {
            self.line(l);
        }
        for f in &report.written {
            self.line(format_args!("wrote {}", f.display()));
        }
    }
}
