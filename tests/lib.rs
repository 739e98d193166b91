//! Helpers of the end-to-end tests: locate the workspace's built binaries.
use std::path::PathBuf;

/// The workspace root (where the Makefile is).
pub fn workspace_root() -> PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap().to_path_buf()
}

/// `make [-n] TARGET VARS...` in the workspace root, asserting success; returns stdout and
/// stderr together.
pub fn run_make(target: &str, vars: &[String], dry_run: bool) -> String {
    let mut c = std::process::Command::new("make");
    c.current_dir(workspace_root()).arg("--no-print-directory");
    if dry_run {
        c.arg("-n");
    }
    let o = c.arg(target).args(vars).output().expect("make runs");
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "make failed:\n{text}");
    text
}

/// Path of a binary built by `cargo build --workspace --bins` in the same profile as the tests.
pub fn binary(name: &str) -> PathBuf {
    let root = workspace_root();
    let target = std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| root.join("target"));
    let profile = if cfg!(debug_assertions) { "debug" } else { "release" };
    let p = target.join(profile).join(name);
    assert!(p.exists(), "{} is missing: build the binaries first (`make test` does: cargo build --workspace --bins)", p.display());
    p
}

/// `oobleck-pack --n N --phi PHI --seed SEED -o PATH`, asserting success.
pub fn make_packing(path: &std::path::Path, n: usize, phi: f64, seed: u64) {
    let out = std::process::Command::new(binary("oobleck-pack"))
        .args(["--n", &n.to_string(), "--phi", &phi.to_string(), "--seed", &seed.to_string(), "-o"])
        .arg(path)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// An `oobleck-shear --packing P --out O --quiet` command with `--set` overrides, not yet run.
pub fn shear_command(packing: &std::path::Path, out: &std::path::Path, sets: &[&str]) -> std::process::Command {
    let mut c = std::process::Command::new(binary("oobleck-shear"));
    c.arg("--packing").arg(packing).arg("--out").arg(out).arg("--quiet");
    for s in sets {
        c.args(["--set", s]);
    }
    c
}

/// The `--set` lines of a short run in unit system `units`: the system itself and what it
/// needs (repulsion units a repulsion; critical-load units friction with a critical load;
/// Brownian units Brownian forces, at Pe = 10 with the midpoint scheme they require).
pub fn unit_system_sets(units: oobleck_formats::UnitSystem) -> Vec<String> {
    use oobleck_formats::UnitSystem;
    let needs: &[&str] = match units {
        UnitSystem::Rate => &[],
        UnitSystem::Repulsion => &["repulsion.force=1"],
        UnitSystem::CriticalLoad => &["friction.mu=1", "friction.critical_load=1"],
        UnitSystem::Brownian => &["control.shear_rate=10", "time.integrator=\"midpoint\""],
    };
    std::iter::once(format!("control.units=\"{}\"", units.key())).chain(needs.iter().map(|s| s.to_string())).collect()
}
