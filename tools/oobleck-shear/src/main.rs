//! `oobleck-shear`: simple shear of a packing under rate or stress control (lubrication,
//! contacts, friction, repulsion, Brownian forces).
//!
//! A thin binary: parses arguments, reads the scene and the packing, calls
//! [`oobleck_run::run_shear`] and reports; `--from-lfdem-params` translates a parameter
//! file of the C++ LF-DEM code into a scene instead ([`oobleck_scene::lfdem_params`]).

use anyhow::{bail, Context, Result};
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use oobleck_formats::{read_packing, Provenance};
use oobleck_scene::{settings::default_scene_toml, Scene};
use std::io::IsTerminal;
use std::path::PathBuf;

/// Simple shear of a dense suspension under rate or stress control (lubrication-flow DEM).
#[derive(Parser, Debug)]
#[command(
    version = oobleck_cli::VERSION,
    about,
    after_help = format!(
        "{} Numerical trouble leaves the last good state in last_good.h5; an output directory in use is bad input; \
130 and 143: stopped by SIGINT and SIGTERM (resumable with --resume).",
        oobleck_cli::exit::EXIT_STATUS_HELP
    )
)]
struct Args {
    /// Scene file (TOML); see --print-scene. Without it the default scene is used.
    #[arg(long)]
    scene: Option<PathBuf>,
    /// Packing file (HDF5, from oobleck-pack or a previous run's final.h5).
    #[arg(long, required_unless_present_any = ["print_scene", "resume", "from_lfdem_params"])]
    packing: Option<PathBuf>,
    /// Output directory (also `--out-dir`, as in the analysis tools that write several files).
    #[arg(long, visible_alias = "out-dir", value_name = "DIR", required_unless_present_any = ["print_scene", "resume", "from_lfdem_params", "check"])]
    out: Option<PathBuf>,
    /// Translate a parameter file of the C++ LF-DEM code (ryseto/LF_DEM, a rate-controlled
    /// run `LF_DEM -r 1h`) into a scene, write it (--scene-out, else stdout) and exit
    /// without running; untranslatable parameters are errors naming them.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["packing", "out", "resume", "scene", "set", "print_scene"])]
    from_lfdem_params: Option<PathBuf>,
    /// Where --from-lfdem-params writes the scene (atomically: a temporary file beside it, then a rename).
    #[arg(long, value_name = "FILE", requires = "from_lfdem_params")]
    scene_out: Option<PathBuf>,
    /// Continue the run in this directory from its checkpoint.toml (same scene, same files).
    #[arg(long, value_name = "RUN_DIR", conflicts_with_all = ["packing", "out", "scene", "set"])]
    resume: Option<PathBuf>,
    /// Override a scene field, e.g. --set hydro.xi_max=0.3 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Print the scene and exit: without --scene and --set the complete default scene with a
    /// comment on every field; with them the resolved scene (every field, as the run would
    /// use it and record it).
    #[arg(long, conflicts_with = "resume")]
    print_scene: bool,
    /// Also no progress output on stderr.
    #[command(flatten)]
    quiet: oobleck_cli::Quiet,
    #[command(flatten)]
    threads: oobleck_cli::Threads,
    /// Start even if spheres of the packing overlap by more than 5% of the smaller radius
    /// (the overlaps are listed as a warning).
    #[arg(long, conflicts_with = "resume")]
    allow_overlap: bool,
    /// Map spheres outside the box back into it (periodic images) instead of rejecting the packing.
    #[arg(long, conflicts_with = "resume")]
    wrap_positions: bool,
    /// Check the scene and the packing as a run does before its first step (scene, packing
    /// checks, the box against the interaction range), print a one-line summary and exit
    /// without writing anything (--out is not needed).
    #[arg(long, conflicts_with_all = ["resume", "print_scene", "force"])]
    check: bool,
    /// Replace the outputs of an earlier run in --out (without it such a directory is refused).
    #[arg(long, conflicts_with = "resume")]
    force: bool,
}

mod signals;

/// The text of the scene file and its name for messages (the default scene: empty text).
fn read_scene_text(path: Option<&std::path::Path>) -> Result<(String, String)> {
    Ok(match path {
        Some(p) => (std::fs::read_to_string(p).with_context(|| format!("cannot read the scene {}", p.display()))?, p.display().to_string()),
        None => (String::new(), "<default scene>".to_string()),
    })
}

/// Exit statuses: 0 done, 1 numerical trouble or a failure writing the outputs, 2 bad
/// input, 130 stopped by SIGINT and 143 by SIGTERM (resumable).
/// The environment variable `OOBLECK_INJECT_FAULT` (tests only, see `oobleck_run::fault`)
/// makes the force balance of a chosen step fail.
fn main() {
    oobleck_cli::generate::on_request::<Args>();
    oobleck_cli::record_commit();
    if let Err(e) = run() {
        if let Some(oobleck_run::RunError::Interrupted { signal, strain, checkpoint }) = e.downcast_ref() {
            let dir = checkpoint.parent().map(|d| d.display().to_string()).unwrap_or_default();
            eprintln!(
                "oobleck-shear: stopped by {} at strain {strain:.6} after the series row; checkpoint {}; continue with: oobleck-shear --resume {dir}",
                oobleck_run::interrupt::signal_name(*signal),
                checkpoint.display()
            );
            std::process::exit(oobleck_run::interrupt::exit_status(*signal));
        }
        eprintln!("{}", oobleck_cli::exit::report("oobleck-shear", &e));
        std::process::exit(oobleck_cli::exit::status(&e).into());
    }
}

fn run() -> Result<()> {
    let args = Args::parse();
    if args.print_scene {
        if args.scene.is_none() && args.set.is_empty() {
            print!("{}", default_scene_toml());
        } else {
            let (text, name) = read_scene_text(args.scene.as_deref())?;
            let scene = Scene::from_toml(&text, &args.set, &name)?;
            println!(
                "# the scene resolved from {name}{}; every field with its value ({} for the meaning of each)",
                if args.set.is_empty() { String::new() } else { format!(" with --set {}", args.set.join(" --set ")) },
                "oobleck-shear --print-scene"
            );
            print!("{}", scene.to_toml());
        }
        return Ok(());
    }
    if let Some(params) = &args.from_lfdem_params {
        return translate_lfdem(params, args.scene_out.as_deref());
    }
    // a deliberate fault for tests of the failure path (oobleck_run::fault)
    let fault = oobleck_run::fault::from_env()?;
    if let Some(fault) = fault {
        eprintln!(
            "oobleck-shear: warning: {} is set: a {:?} fault will be injected at step {}",
            oobleck_run::fault::ENV_VAR,
            fault.kind,
            fault.step
        );
    }
    if let Some(dir) = &args.resume {
        if dir.join("final.h5").exists() {
            args.quiet.line(format_args!("{}: the run is already complete (final.h5 exists)", dir.display()));
            return Ok(());
        }
        for w in oobleck_run::resume_warnings(dir)? {
            eprintln!("oobleck-shear: warning: {w}");
        }
        let mut prov = Provenance::new("oobleck-shear", env!("CARGO_PKG_VERSION"), String::new());
        let threads = args.threads.count();
        prov.threads = Some(threads);
        // before the worker threads start: they inherit the blocked signals
        signals::install()?;
        let s = oobleck_run::threads::with_threads(threads, || oobleck_run::resume_shear(dir, &prov, fault, |_| {}))??;
        if !args.quiet.quiet {
            println!("done (resumed): strain {:.4}, {} steps, wall {:.2} s, cpu {:.2} s", s.strain, s.steps, s.wall_seconds, s.cpu_seconds);
        }
        return Ok(());
    }
    let Some(packing_path) = args.packing else { bail!("--packing is required") };
    let (text, name) = read_scene_text(args.scene.as_deref())?;
    let mut scene = Scene::from_toml(&text, &args.set, &name)?;
    let mut packing = read_packing(&packing_path)?;
    // the tolerances left unset become the system's calibrated ones, recorded in the provenance
    scene.resolve_calibrated(packing.particles.len());
    let checks =
        oobleck_packing::check::CheckOptions { allow_overlap: args.allow_overlap, wrap: args.wrap_positions, ..Default::default() };
    let allowed = oobleck_packing::check::check_packing(
        &packing_path.display().to_string(),
        &packing.simbox,
        &mut packing.particles,
        packing.fixed_group.as_deref(),
        &checks,
    )?;
    if let Some(worst) = allowed.first() {
        eprintln!(
            "oobleck-shear: warning: {}: {} pair(s) overlap by more than {} of the smaller radius (allowed by --allow-overlap); worst: {worst}",
            packing_path.display(),
            allowed.len(),
            checks.overlap_tolerance
        );
    }
    if args.check {
        oobleck_run::check_shear(&scene, &packing)?;
        let b = &packing.simbox;
        println!(
            "ok: {} ({} spheres, phi = {:.4}, box {:.4} x {:.4} x {:.4} a) with {name}: a run to strain {} would start; nothing written",
            packing_path.display(),
            packing.particles.len(),
            packing.particles.packing_fraction(b),
            b.lx,
            b.ly,
            b.lz,
            scene.time.strain
        );
        return Ok(());
    }
    let Some(out) = args.out else { bail!("--out is required") };
    let mut prov = Provenance::new("oobleck-shear", env!("CARGO_PKG_VERSION"), scene.to_toml());
    // the seed of the Brownian forces' random stream, when they are on
    prov.seed = scene.thermal_energy().map(|_| scene.brownian.seed);
    prov.add_input(&packing_path).with_context(|| format!("cannot hash {}", packing_path.display()))?;
    // the phi asked of oobleck-pack, recorded now: the packing path may not lead to it from
    // where the run is analysed
    prov.phi_nominal = oobleck_formats::nominal_phi(&packing.provenance);
    if let Some(p) = &args.scene {
        prov.add_input(p).with_context(|| format!("cannot hash {}", p.display()))?;
    }
    let threads = args.threads.count();
    prov.threads = Some(threads);
    let n = packing.particles.len();
    let phi = packing.particles.packing_fraction(&packing.simbox);
    let target = scene.time.strain;
    let tty = std::io::stderr().is_terminal();
    let bar = if args.quiet.quiet || !tty {
        None
    } else {
        let b = ProgressBar::new(1000);
        b.set_style(ProgressStyle::with_template("{bar:40} strain {msg} [{elapsed_precise} < {eta_precise}]").expect("valid template"));
        Some(b)
    };
    let mut last_log = std::time::Instant::now();
    let started = std::time::Instant::now();
    if !args.quiet.quiet {
        // the tolerances as resolved for this system (oobleck::calibration when the scene leaves them unset)
        let (tol, cg) = (scene.time.tolerance.unwrap_or_default(), scene.solver.reuse_tol.unwrap_or_default());
        eprintln!(
            "oobleck-shear: N = {n}, phi = {phi:.4}, strain {target}, {threads} thread(s), time.tolerance {tol:e}, solver.reuse_tol {cg:e} -> {}",
            out.display()
        );
    }
    // after every input check: a refused input leaves an earlier run's outputs alone
    let created = !out.exists();
    oobleck_run::prepare_out_dir(&out, args.force)?;
    // before the worker threads start: they inherit the blocked signals
    signals::install()?;
    let run = oobleck_run::threads::with_threads(threads, || {
        oobleck_run::run_shear(scene, packing, &prov, &out, fault, |p| {
            if let Some(b) = &bar {
                b.set_position((1000.0 * p.strain / p.target) as u64);
                let rate = p.strain / started.elapsed().as_secs_f64().max(1e-9);
                b.set_message(format!("{:.3}/{:.3} ({rate:.3}/s) eta_r {:.3}", p.strain, p.target, p.eta_r));
            } else if !args.quiet.quiet && last_log.elapsed().as_secs_f64() > 10.0 {
                last_log = std::time::Instant::now();
                eprintln!("strain {:.4}/{:.4}, steps {}, eta_r {:.4}", p.strain, p.target, p.steps, p.eta_r);
            }
        })
    })?;
    let summary = match run {
        Ok(s) => s,
        Err(e) => {
            // a set-up error (the box against the scene's range, ...) leaves no empty run
            // directory behind; a run that wrote its last good state keeps it
            if created {
                let _ = oobleck_run::discard_unstarted_out_dir(&out);
            }
            // an input the set-up refused names the packing it came from
            let names_packing = e.is_bad_input() && matches!(e, oobleck_run::RunError::Setup(_) | oobleck_run::RunError::Packing(_));
            let e = anyhow::Error::new(e);
            return Err(if names_packing { e.context(format!("{} cannot start this run", packing_path.display())) } else { e });
        }
    };
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if !args.quiet.quiet {
        let t = summary.times;
        println!(
            "done: strain {:.4}, {} steps ({} rejected), mean eta_r {:.4}; wall {:.2} s, cpu {:.2} s ({:.2} cpu s per unit strain); \
             split: neighbour {:.2} s, assembly {:.2} s, factorisation {:.2} s, solve {:.2} s, stress {:.2} s, output {:.2} s; \
             rebuilds {}; R nnz {}, L nnz {}; factorisations {}, reused-factor CG solves {} ({} iterations, {} dashpot-update passes); steps set by: {}",
            summary.strain,
            summary.steps,
            summary.rejected,
            summary.mean_eta_r,
            summary.wall_seconds,
            summary.cpu_seconds,
            summary.cpu_seconds / target,
            t.neighbour,
            summary.solves.assembly_seconds,
            summary.solves.factor_seconds,
            summary.solves.solve_seconds,
            t.stress,
            summary.output_seconds,
            summary.rebuilds,
            summary.matrix_nnz,
            summary.factor_nnz,
            summary.solves.factorisations,
            summary.solves.reused,
            summary.solves.cg_iterations,
            summary.solves.dashpot_passes,
            summary.step_limits.summary()
        );
    }
    Ok(())
}

/// `--from-lfdem-params`: translate an LF-DEM parameter file into a scene
/// ([`oobleck_scene::lfdem_params`]) and write it to `out` atomically, or to stdout.
fn translate_lfdem(params: &std::path::Path, out: Option<&std::path::Path>) -> Result<()> {
    let text = std::fs::read_to_string(params).with_context(|| format!("cannot read the LF-DEM parameter file {}", params.display()))?;
    let scene = oobleck_scene::lfdem_params::translate(&text, &params.display().to_string())?;
    match out {
        Some(path) => {
            oobleck_formats::write_atomically(path, |tmp| {
                std::fs::write(tmp, &scene).map_err(|source| oobleck_formats::IoError::Io { file: tmp.to_path_buf(), source })
            })?;
        }
        None => print!("{scene}"),
    }
    Ok(())
}
