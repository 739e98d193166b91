//! Exit statuses and error reports shared by every oobleck binary.
//!
//! A binary's `main` is `oobleck_cli::exit::main("oobleck-<tool>", || run(Args::parse()))`:
//! an error is printed to stderr as `<tool>: error: <message>` followed by one
//! `  caused by: <cause>` line per cause not already part of the message, and the process
//! exits with the status [`status`] gives the error.

use std::fmt;
use std::process::ExitCode;

use oobleck_analysis::select::ToolError;
use oobleck_run::RunError;

/// Success.
pub const SUCCESS: u8 = 0;
/// Numerical trouble, or a failure writing the outputs.
pub const FAILURE: u8 = 1;
/// Bad input: the command line, an unreadable or invalid input file, a bad scene.
pub const BAD_INPUT: u8 = 2;

/// The exit statuses, for each tool's `--help` (`after_help`).
pub const EXIT_STATUS_HELP: &str = "Exit status: 0 success; 1 numerical trouble or a failure writing the outputs; \
2 bad input (command line, unreadable or invalid input file, bad scene, a box too small for the scene's range).";

/// Marks an error as a failure to write the outputs (status [`FAILURE`]): attach it with
/// `anyhow::Context::context(OutputFailure)` around the writing call.
#[derive(Clone, Copy, Debug)]
pub struct OutputFailure;

impl fmt::Display for OutputFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("cannot write the outputs")
    }
}

/// The exit status of an error: [`FAILURE`] for numerical trouble and failures writing
/// outputs ([`OutputFailure`], [`ToolError::Write`], a run's errors that are not
/// [`RunError::is_bad_input`]), [`BAD_INPUT`] for everything else (what is refused before
/// anything is computed).
pub fn status(e: &anyhow::Error) -> u8 {
    if e.downcast_ref::<OutputFailure>().is_some() {
        return FAILURE;
    }
    for cause in e.chain() {
        if let Some(ToolError::Write(_)) = cause.downcast_ref::<ToolError>() {
            return FAILURE;
        }
        if let Some(r) = cause.downcast_ref::<RunError>() {
            return if r.is_bad_input() { BAD_INPUT } else { FAILURE };
        }
    }
    BAD_INPUT
}

/// The report of an error: `<tool>: error: <message>`, then a `caused by:` line for each
/// cause whose text the lines before do not already contain.
pub fn report(tool: &str, e: &anyhow::Error) -> String {
    let mut chain = e.chain();
    let first = chain.next().map(|c| c.to_string()).unwrap_or_default();
    let mut out = format!("{tool}: error: {first}");
    let mut shown = if e.chain().next().is_some_and(|c| c.is::<RunError>()) { String::new() } else { first };
    for cause in chain {
        // a run error's message already carries its causes
        if shown.is_empty() {
            break;
        }
        let text = cause.to_string();
        if text.is_empty() || shown.contains(&text) {
            continue;
        }
        out.push_str(&format!("\n  caused by: {text}"));
        shown.push('\n');
        shown.push_str(&text);
    }
    out
}

/// Run a tool's body: on error print [`report`] to stderr and exit with [`status`].
pub fn main(tool: &str, run: impl FnOnce() -> anyhow::Result<()>) -> ExitCode {
    main_with_status(tool, || run().map(|()| SUCCESS))
}

/// Like [`main`] for a body that chooses its own status on success (a documented
/// disagreement, say).
pub fn main_with_status(tool: &str, run: impl FnOnce() -> anyhow::Result<u8>) -> ExitCode {
    crate::record_commit();
    match run() {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("{}", report(tool, &e));
            ExitCode::from(status(&e))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use anyhow::Context;

    #[test]
    fn statuses_and_reports() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "gone");
        let e = anyhow::Error::from(ToolError::Io(oobleck_formats::IoError::io(std::path::Path::new("run"), io)));
        assert_eq!(status(&e), BAD_INPUT);
        assert_eq!(report("t", &e), "t: error: run: gone");
        let e = anyhow::anyhow!("disk full").context(OutputFailure);
        assert_eq!(status(&e), FAILURE);
        assert_eq!(report("t", &e), "t: error: cannot write the outputs\n  caused by: disk full");
        let e = anyhow::anyhow!("disk full").context(OutputFailure).context("cannot analyse run r");
        assert_eq!(status(&e), FAILURE);
        let e: anyhow::Error = Err::<(), _>(anyhow::anyhow!("x")).context("reading y").unwrap_err();
        assert_eq!(status(&e), BAD_INPUT);
    }
}
