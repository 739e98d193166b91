//! Shell completions and man pages of a tool, from its clap definition.
//!
//! `oobleck-<tool> --generate completion-bash|completion-zsh|completion-fish|man` writes
//! the completion script or the man page (roff) on stdout and exits, whatever else the
//! command line holds; the flag is hidden (not in `--help`) and is read before the tool
//! parses its arguments, so a tool's required arguments need not be given.
//! `make install` uses it.

use std::io::Write;

use clap::CommandFactory;
use clap_complete::Shell;

/// The hidden flag.
pub const FLAG: &str = "--generate";

/// What `--generate` can write.
pub const KINDS: [&str; 4] = ["completion-bash", "completion-zsh", "completion-fish", "man"];

/// Write `kind` (one of [`KINDS`]) for the tool described by `cmd` to `out`.
pub fn write(mut cmd: clap::Command, kind: &str, out: &mut dyn Write) -> anyhow::Result<()> {
    let name = cmd.get_name().to_string();
    let shell = match kind {
        "completion-bash" => Shell::Bash,
        "completion-zsh" => Shell::Zsh,
        "completion-fish" => Shell::Fish,
        "man" => {
            let mut text = Vec::new();
            clap_mangen::Man::new(cmd).render(&mut text)?;
            return Ok(out.write_all(&text)?);
        }
        other => anyhow::bail!("option {FLAG} = {other:?} is out of range: must be one of {}", KINDS.join(", ")),
    };
    // into memory first: clap_complete panics when its writer fails
    let mut text = Vec::new();
    clap_complete::generate(shell, &mut cmd, name, &mut text);
    Ok(out.write_all(&text)?)
}

/// If the command line holds `--generate KIND` (or `--generate=KIND`), write it for the
/// tool's arguments `A` on stdout and exit: 0 done, 2 an unknown kind, 1 stdout failed.
pub fn on_request<A: CommandFactory>() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let kind = args.iter().enumerate().find_map(|(i, a)| match a.strip_prefix(FLAG) {
        Some("") => Some(args.get(i + 1).cloned().unwrap_or_default()),
        Some(rest) => rest.strip_prefix('=').map(str::to_string),
        None => None,
    });
    let Some(kind) = kind else { return };
    let cmd = A::command();
    let tool = cmd.get_name().to_string();
    let mut out = std::io::stdout().lock();
    let status = match write(cmd, &kind, &mut out).and_then(|()| Ok(out.flush()?)) {
        Ok(()) => crate::exit::SUCCESS,
        Err(e) => {
            eprintln!("{}", crate::exit::report(&tool, &e));
            if KINDS.contains(&kind.as_str()) {
                crate::exit::FAILURE
            } else {
                crate::exit::BAD_INPUT
            }
        }
    };
    std::process::exit(status.into());
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tool made of the shared options.
    #[derive(clap::Parser)]
    #[command(name = "oobleck-test", version = crate::VERSION, about = "A test tool.")]
    struct Args {
        #[command(flatten)]
        frames: crate::FrameArgs,
        #[command(flatten)]
        quiet: crate::Quiet,
    }

    #[test]
    fn the_man_page_names_every_long_flag_of_the_command() {
        let mut man = Vec::new();
        write(Args::command(), "man", &mut man).unwrap();
        let man = String::from_utf8(man).unwrap().replace("\\-", "-");
        let mut cmd = Args::command();
        cmd.build();
        let longs: Vec<String> =
            cmd.get_arguments().filter(|a| !a.is_hide_set()).filter_map(|a| a.get_long().map(str::to_string)).collect();
        assert!(longs.len() >= 6, "{longs:?}");
        for l in longs {
            assert!(man.contains(&format!("--{l}")), "--{l} missing from the man page");
        }
        for kind in &KINDS[..3] {
            let mut out = Vec::new();
            write(Args::command(), kind, &mut out).unwrap();
            assert!(String::from_utf8(out).unwrap().contains("oobleck-test"), "{kind}");
        }
        assert!(write(Args::command(), "pdf", &mut Vec::new()).is_err());
    }
}
