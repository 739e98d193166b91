//! The conventions every binary shares (oobleck-cli): exit statuses, error reports on
//! stderr as `<tool>: error: ...`, the statuses documented in `--help`.

use oobleck_e2e::binary;

/// Every binary of the workspace.
const TOOLS: [&str; 9] = [
    "oobleck-pack",
    "oobleck-shear",
    "oobleck-viscosity",
    "oobleck-rdf",
    "oobleck-order",
    "oobleck-chains",
    "oobleck-export",
    "oobleck-accuracy",
    "oobleck-plot",
];

#[test]
fn missing_run_directory_is_bad_input_named_by_the_tool() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-run");
    let m = missing.to_str().unwrap();
    let cases: [(&str, Vec<&str>); 6] = [
        ("oobleck-viscosity", vec![m]),
        ("oobleck-rdf", vec![m]),
        ("oobleck-order", vec![m]),
        ("oobleck-chains", vec![m]),
        ("oobleck-export", vec![m]),
        ("oobleck-plot", vec!["slice", m, "-o", "/dev/null/x.png"]),
    ];
    for (tool, args) in cases {
        let out = std::process::Command::new(binary(tool)).args(&args).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{tool}: {stderr}");
        assert!(stderr.starts_with(&format!("{tool}: error: ")), "{tool}: {stderr}");
        assert!(stderr.contains(m), "{tool} names the path: {stderr}");
        assert!(!missing.exists(), "{tool} created {m}");
    }
}

#[test]
fn accuracy_with_a_missing_scene_directory_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let variants = dir.path().join("variants.txt");
    std::fs::write(&variants, "reference all\n").unwrap();
    let missing = dir.path().join("no-such-scene");
    let out = std::process::Command::new(binary("oobleck-accuracy"))
        .arg("--variants")
        .arg(&variants)
        .arg("--scene")
        .arg(format!("s={}", missing.display()))
        .arg("-o")
        .arg(dir.path().join("a.parquet"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.starts_with("oobleck-accuracy: error: ") && stderr.contains("no-such-scene"), "{stderr}");
}

#[test]
fn failure_to_write_the_outputs_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "").unwrap();
    let out = std::process::Command::new(binary("oobleck-pack"))
        .args(["--n", "20", "--phi", "0.1", "-o"])
        .arg(blocker.join("p.h5"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.starts_with("oobleck-pack: error: ") && stderr.contains("caused by: "), "{stderr}");
}

#[test]
fn every_help_documents_the_exit_statuses() {
    for tool in TOOLS {
        let out = std::process::Command::new(binary(tool)).arg("--help").output().unwrap();
        assert!(out.status.success(), "{tool}");
        let help = String::from_utf8_lossy(&out.stdout);
        assert!(
            help.contains("Exit status: 0 success; 1 numerical trouble or a failure writing the outputs; 2 bad input"),
            "{tool}: {help}"
        );
    }
}

/// `cmd` run, asserting success; its stdout.
fn stdout_of(cmd: &mut std::process::Command) -> String {
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "{:?}: {}", cmd, String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn quiet_prints_nothing_on_stdout() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let pack = d.join("p.h5");
    let cmd = |tool: &str| {
        let mut c = std::process::Command::new(binary(tool));
        c.current_dir(d).arg("--quiet");
        c
    };
    assert_eq!(stdout_of(cmd("oobleck-pack").args(["--n", "60", "--phi", "0.5", "--seed", "4", "-o"]).arg(&pack)), "");
    // a scene directory of oobleck-accuracy: the run is its own reference
    let run = d.join("scene").join("reference");
    let sets = ["time.strain=0.02", "output.series_interval=0.002", "output.frame_interval=0.01"];
    // shear_command passes --quiet
    assert_eq!(stdout_of(&mut oobleck_e2e::shear_command(&pack, &run, &sets)), "");
    let r = run.to_str().unwrap();
    std::fs::write(d.join("variants.txt"), "reference *\n").unwrap();
    for (tool, args) in [
        ("oobleck-viscosity", vec![r, "--skip-strain", "0"]),
        ("oobleck-rdf", vec![r, "--csv", "--skip-strain", "0"]),
        ("oobleck-order", vec![r, "--skip-strain", "0"]),
        ("oobleck-chains", vec![r, "--skip-strain", "0"]),
        ("oobleck-export", vec![r, "--skip-strain", "0"]),
        ("oobleck-plot", vec!["series", "scene/reference/series.parquet", "-o", "s.svg"]),
        (
            "oobleck-accuracy",
            vec!["--variants", "variants.txt", "--scene", "s=scene", "--skip-strain", "0", "-o", "a.parquet", "--csv", "a.csv"],
        ),
    ] {
        assert_eq!(stdout_of(cmd(tool).args(&args)), "", "{tool}");
    }
    assert!(d.join("s.svg").exists() && run.join("rdf.csv").exists() && d.join("a.csv").exists());
    // the tools that write several files take their directory as --out, as oobleck-shear does
    for tool in ["oobleck-rdf", "oobleck-order", "oobleck-chains"] {
        let dest = d.join(format!("out-{tool}"));
        assert_eq!(stdout_of(cmd(tool).arg(&run).args(["--skip-strain", "0", "--out"]).arg(&dest)), "", "{tool}");
        assert!(std::fs::read_dir(&dest).unwrap().count() > 0, "{tool} wrote into --out");
    }
    // what was asked for is still printed
    assert!(stdout_of(cmd("oobleck-shear").arg("--print-scene")).contains("[time]"));
    assert!(
        !stdout_of(std::process::Command::new(binary("oobleck-rdf")).arg(&run).args(["--skip-strain", "0"])).is_empty(),
        "without --quiet a report"
    );
}

/// `--version` names the commit each binary was built from: a commit of this repository that
/// HEAD contains (HEAD itself after `make test`, which builds every binary first; an older
/// one for a binary not relinked since commits were made), and the one the files it writes
/// record in their provenance.
#[test]
fn version_names_the_commit_and_provenance_records_it() {
    let root = oobleck_e2e::workspace_root();
    let git = |args: &[&str]| std::process::Command::new("git").arg("-C").arg(&root).args(args).output().unwrap();
    if !git(&["rev-parse", "--short", "HEAD"]).status.success() {
        return; // not a git checkout: the commit is "unknown"
    }
    let mut commits = Vec::new();
    for tool in TOOLS {
        let out = std::process::Command::new(binary(tool)).arg("--version").output().unwrap();
        assert!(out.status.success(), "{tool}");
        let v = String::from_utf8_lossy(&out.stdout).trim().to_string();
        assert!(v.starts_with(&format!("{tool} 0.1.0 (commit ")) && v.ends_with(')'), "{tool}: {v}");
        commits.push(v[v.find("(commit ").unwrap() + 8..v.len() - 1].to_string());
    }
    for (tool, commit) in TOOLS.iter().zip(&commits) {
        let hash = commit.trim_end_matches("-dirty");
        assert!(hash.len() >= 7 && hash.chars().all(|c| c.is_ascii_hexdigit()), "{tool}: {commit}");
        assert!(git(&["merge-base", "--is-ancestor", hash, "HEAD"]).status.success(), "{tool}: {commit} is a commit that HEAD contains");
    }
    let pack_commit = &commits[TOOLS.iter().position(|t| *t == "oobleck-pack").expect("oobleck-pack is among the tools")];
    let dir = tempfile::tempdir().unwrap();
    let pack = dir.path().join("p.h5");
    oobleck_e2e::make_packing(&pack, 20, 0.1, 1);
    let p = oobleck_formats::read_packing(&pack).unwrap();
    assert_eq!(p.provenance.commit.as_deref(), Some(pack_commit.as_str()));
}

#[test]
fn man_pages_name_every_long_flag_and_completions_are_written() {
    for tool in TOOLS {
        let man = std::process::Command::new(binary(tool)).args(["--generate", "man"]).output().unwrap();
        assert!(man.status.success(), "{tool}");
        let man = String::from_utf8_lossy(&man.stdout).replace("\\-", "-");
        assert!(man.contains(&format!(".TH {tool} 1")), "{tool}");
        // the long flags clap knows of (the tool's --help lists them)
        let help = std::process::Command::new(binary(tool)).arg("--help").output().unwrap();
        let help = String::from_utf8_lossy(&help.stdout).into_owned();
        let flags: Vec<&str> = help
            .split_whitespace()
            .filter_map(|w| w.strip_prefix("--"))
            .map(|w| w.split(['=', ',', '[', '<', ' ']).next().unwrap())
            .filter(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_alphanumeric() || c == '-'))
            .collect();
        assert!(flags.contains(&"help") && flags.contains(&"quiet"), "{tool}: {flags:?}");
        for f in flags {
            assert!(man.contains(&format!("--{f}")), "{tool}: the man page lacks --{f}");
        }
        for shell in ["bash", "zsh", "fish"] {
            let c = std::process::Command::new(binary(tool)).args(["--generate", &format!("completion-{shell}")]).output().unwrap();
            assert!(c.status.success() && String::from_utf8_lossy(&c.stdout).contains(tool), "{tool} {shell}");
        }
    }
    let bad = std::process::Command::new(binary("oobleck-rdf")).args(["--generate", "pdf"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn make_install_puts_binaries_completions_and_man_pages_under_prefix() {
    let prefix = tempfile::tempdir().unwrap();
    let p = prefix.path().display().to_string();
    let plan = oobleck_e2e::run_make("install", &[format!("PREFIX={p}")], true);
    for tool in TOOLS {
        for file in [
            format!("{p}/bin/{tool}"),
            format!("{p}/share/bash-completion/completions/{tool}"),
            format!("{p}/share/zsh/site-functions/_{tool}"),
            format!("{p}/share/fish/vendor_completions.d/{tool}.fish"),
            format!("{p}/share/man/man1/{tool}.1"),
        ] {
            assert!(plan.contains(&file), "make -n install does not write {file}:\n{plan}");
        }
    }
    assert!(plan.contains("cargo build --release --workspace --bins"), "{plan}");
}

/// `--skip-strain` out of range is bad input in every tool that takes it, named with its
/// range by the one check (`oobleck_analysis::select::check_skip_strain`), before any file
/// is read.
#[test]
fn skip_strain_out_of_range_is_bad_input_everywhere() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("no-such-run");
    let m = missing.to_str().unwrap();
    let scene = format!("s={m}");
    for value in ["--skip-strain=-1", "--skip-strain=nan"] {
        let cases: [(&str, Vec<&str>); 6] = [
            ("oobleck-viscosity", vec![m, value]),
            ("oobleck-rdf", vec![m, value]),
            ("oobleck-order", vec![m, value]),
            ("oobleck-chains", vec![m, value]),
            ("oobleck-export", vec![m, value]),
            ("oobleck-accuracy", vec!["--variants", m, "--scene", &scene, value]),
        ];
        for (tool, args) in cases {
            let out = std::process::Command::new(binary(tool)).args(&args).output().unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{tool} {value}: {stderr}");
            assert!(stderr.contains("option --skip-strain = ") && stderr.contains("a finite number >= 0"), "{tool} {value}: {stderr}");
        }
    }
}
