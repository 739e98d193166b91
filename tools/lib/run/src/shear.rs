//! A rate- or stress-controlled shear run from a packing to its output files: the entry
//! points, which set up the simulation, attach the outputs (module `output`, one writer per
//! file) and hand both to the step loop (module `drive`).
//!
//! Writes into the output directory (layouts in `docs/formats.md`):
//! `series.parquet` (one row per `output.series_interval` of strain, stresses averaged
//! over the interval with weights dt), `frames.h5` (snapshots every
//! `output.frame_interval`), `interactions.parquet` (per frame, every listed pair in
//! range), `checkpoint.toml` (every `output.checkpoint_interval`) and `final.h5` (the end
//! state in the packing format). On numerical trouble the run stops, the tables written so
//! far are flushed, and the last good state is written to `last_good.h5` before the error
//! is returned (no `final.h5`; the tables stay as part files). A fault passed to the run
//! (tests of the failure path, [`oobleck::fault`]) is handed to the simulation.
//!
//! A run from a packing first renumbers its particles in slabs across y (memory locality,
//! [`oobleck_geometry::neighbour::slab_order`]); every output uses the run's numbering, and
//! `frames.h5` records each particle's index in the packing (`source_index`). A resumed run
//! keeps the numbering of its checkpoint.

use crate::checkpoint::{from_bits, Checkpoint};
use crate::output::checkpoints::Checkpoints;
use crate::output::{Outputs, RunFiles, Span, Start};
use oobleck::fault::Fault;
use oobleck::flow::FlowType;
use oobleck::integrate::{ResumeError, Simulation, StepError};
use oobleck_formats::schema::RUN_OUTPUTS;
use oobleck_formats::{IoError, PackingFile, Provenance};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use oobleck_scene::Scene;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A run that could not finish.
#[derive(Debug, Error)]
pub enum RunError {
    /// Numerical trouble; the last good state is in `last_good`.
    #[error("{source}\nthe last good state (strain {strain:.6}) is in {}", last_good.display())]
    Numerical { source: StepError, strain: f64, last_good: PathBuf },
    /// The stiffness adaptation found a spring at its ceiling still too soft for its
    /// target ([`crate::adapt::StiffnessCeiling`]); the last good state is in `last_good`.
    #[error("strain {strain:.6}: {ceiling}\nthe last good state (strain {strain:.6}) is in {}", last_good.display())]
    StiffnessCeiling { ceiling: crate::adapt::StiffnessCeiling, strain: f64, last_good: PathBuf },
    /// The simulation could not be set up.
    #[error(transparent)]
    Setup(StepError),
    /// An output could not be written.
    #[error(transparent)]
    Io(#[from] IoError),
    /// The checkpoint cannot be used.
    #[error("cannot resume: {0}")]
    Checkpoint(String),
    /// The scene cannot be used with this packing.
    #[error(transparent)]
    Scene(#[from] oobleck_scene::SceneError),
    /// The packing cannot start a run in the scene's flow.
    #[error("the packing cannot start this run: {0}")]
    Packing(String),
    /// The output directory holds another run's outputs.
    #[error("{}: the directory holds the outputs of another run ({}); choose another --out, or pass --force to replace them", dir.display(), found.join(", "))]
    OutDirInUse { dir: PathBuf, found: Vec<String> },
    /// Another oobleck-shear holds the output directory's lock ([`LOCK_FILE`]).
    #[error("{}: another oobleck-shear is running in this directory (it holds {}); wait for it, or choose another --out", dir.display(), LOCK_FILE)]
    OutDirLocked { dir: PathBuf },
    /// The output directory could not be created.
    #[error("cannot create the output directory {0}: {1}")]
    OutDir(PathBuf, std::io::Error),
    /// Stopped on request (SIGINT, SIGTERM; see [`crate::interrupt`]) at a series row,
    /// after writing `checkpoint`.
    #[error("stopped by {} at strain {strain:.6}; checkpoint {}", crate::interrupt::signal_name(*signal), checkpoint.display())]
    Interrupted { signal: i32, strain: f64, checkpoint: PathBuf },
}

impl RunError {
    /// Whether the error is the input's (the scene, the packing, the checkpoint, an output
    /// directory in use, a box too small for the scene's interaction range) rather than
    /// numerical trouble, a failed write or an interruption.
    pub fn is_bad_input(&self) -> bool {
        match self {
            RunError::Numerical { .. }
            | RunError::StiffnessCeiling { .. }
            | RunError::Io(_)
            | RunError::OutDir(..)
            | RunError::Interrupted { .. } => false,
            RunError::Setup(e) => matches!(e, StepError::BoxTooSmall { .. } | StepError::FlowBox { .. } | StepError::Fixed { .. }),
            RunError::Checkpoint(_)
            | RunError::Scene(_)
            | RunError::Packing(_)
            | RunError::OutDirInUse { .. }
            | RunError::OutDirLocked { .. } => true,
        }
    }
}

/// Progress reported to the caller after each output row.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// Strain done.
    pub strain: f64,
    /// Strain to reach.
    pub target: f64,
    /// Steps so far.
    pub steps: u64,
    /// Relative viscosity of the last interval.
    pub eta_r: f64,
}

/// What a finished run measured.
#[derive(Clone, Copy, Debug)]
pub struct RunSummary {
    /// Steps taken.
    pub steps: u64,
    /// Steps rejected by the error control (`time.tolerance`) and retried shorter.
    pub rejected: u64,
    /// Steps by the rule that set them ([`oobleck::step_limit`]), the resumed part included.
    pub step_limits: oobleck::step_limit::StepLimitCounts,
    /// Strain reached.
    pub strain: f64,
    /// Wall-clock and CPU seconds.
    pub wall_seconds: f64,
    pub cpu_seconds: f64,
    /// Neighbour-list rebuilds.
    pub rebuilds: u64,
    /// Time split: neighbour search + analysis, assembly + factorisation + solve, stress.
    pub times: oobleck::integrate::PhaseTimes,
    /// Mean relative viscosity over the whole run (dt weighted).
    pub mean_eta_r: f64,
    /// Stored entries of R and of its Cholesky factor at the end.
    pub matrix_nnz: usize,
    pub factor_nnz: usize,
    /// Linear-solve work counters and the assembly / factorisation / solve time split.
    pub solves: oobleck::assembly::SolveStats,
    /// Wall seconds writing outputs (frames, tables, final state).
    pub output_seconds: f64,
}

/// CPU seconds of this process (user + system, all threads), from the POSIX clock
/// `CLOCK_PROCESS_CPUTIME_ID` (nanosecond resolution: the clock ticks of `/proc/self/stat`,
/// 1/100 s, read 0 for a run shorter than a tick); falls back to 0 where unavailable.
pub fn cpu_seconds() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec; clock_gettime only writes into it.
    let status = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    if status != 0 {
        return 0.0;
    }
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// The lock file of a run directory: a run (new or resumed) holds an exclusive advisory
/// lock on it (`flock`) for as long as it runs, so that two runs cannot write into one
/// directory at once. The operating system releases the lock when the process ends, however
/// it ends, so a killed run leaves no stale lock. The file itself stays (removing it would
/// let a third run lock a new file while the second still holds the old one).
pub const LOCK_FILE: &str = ".oobleck-shear.lock";

/// The lock of a run directory, held until dropped.
pub struct RunLock {
    _file: std::fs::File,
}

/// Take the lock of `out` (created when missing), or fail when another process holds it.
pub fn lock_out_dir(out: &Path) -> Result<RunLock, RunError> {
    std::fs::create_dir_all(out).map_err(|e| RunError::OutDir(out.to_path_buf(), e))?;
    let path = out.join(LOCK_FILE);
    let file =
        std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(&path).map_err(|e| RunError::OutDir(path.clone(), e))?;
    match file.try_lock() {
        Ok(()) => Ok(RunLock { _file: file }),
        Err(std::fs::TryLockError::WouldBlock) => Err(RunError::OutDirLocked { dir: out.to_path_buf() }),
        Err(std::fs::TryLockError::Error(e)) => Err(RunError::OutDir(path, e)),
    }
}

/// Make `out` ready for a new run: refuse it when another run holds its lock
/// ([`LOCK_FILE`]) or when it holds another run's outputs ([`RUN_OUTPUTS`]; a `--resume` of
/// a stale `checkpoint.toml`, or a `final.h5` of the earlier run beside the new one's
/// series, would mix the two), or remove those outputs when `replace` is set. Other files
/// are left alone.
pub fn prepare_out_dir(out: &Path, replace: bool) -> Result<(), RunError> {
    let _lock = lock_out_dir(out)?;
    let found: Vec<String> = RUN_OUTPUTS.iter().filter(|f| out.join(f).exists()).map(|f| f.to_string()).collect();
    if found.is_empty() {
        return Ok(());
    }
    if !replace {
        return Err(RunError::OutDirInUse { dir: out.to_path_buf(), found });
    }
    for f in &found {
        let p = out.join(f);
        let removed = if p.is_dir() { std::fs::remove_dir_all(&p) } else { std::fs::remove_file(&p) };
        removed.map_err(|e| RunError::OutDir(p.clone(), e))?;
    }
    Ok(())
}

/// Remove `out` when it holds nothing but its lock file ([`LOCK_FILE`]): what a run that
/// failed before its first output leaves of a directory it created, so that no empty run
/// directory stays behind a refused input. A directory holding anything else is left alone.
pub fn discard_unstarted_out_dir(out: &Path) -> std::io::Result<()> {
    let mut entries = std::fs::read_dir(out)?;
    let only_lock = entries.all(|e| e.is_ok_and(|e| e.file_name() == LOCK_FILE));
    if only_lock {
        let lock = out.join(LOCK_FILE);
        if lock.exists() {
            std::fs::remove_file(lock)?;
        }
        std::fs::remove_dir(out)?;
    }
    Ok(())
}

/// Run `scene` from `packing`, writing into `out`. `progress` is called after every series
/// row; `fault` is injected into the run (tests of the failure path; `None` in production).
pub fn run_shear(
    scene: Scene,
    packing: PackingFile,
    provenance: &Provenance,
    out: &Path,
    fault: Option<Fault>,
    progress: impl FnMut(Progress),
) -> Result<RunSummary, RunError> {
    let phi = packing.particles.packing_fraction(&packing.simbox);
    scene.check_one_body_at(phi, "the scene")?;
    let _lock = lock_out_dir(out)?;
    let start = packing.strain;
    // numbered in slabs across y for memory locality (oobleck_geometry::neighbour::locality); the
    // frames record each particle's index in the packing
    let source_index = oobleck_geometry::neighbour::slab_order(&packing.particles.position);
    let groups = packing.fixed_group.as_ref().map(|g| source_index.iter().map(|&i| g[i as usize]).collect::<Vec<u32>>());
    let mut sim = new_simulation(&scene, packing.simbox, packing.particles.renumbered(&source_index), groups.as_deref(), start, fault)?;
    // a packing that is a run's end state continues its images (unwrapped positions)
    if let Some(image) = &packing.image {
        let renumbered: Vec<[i32; 3]> = source_index.iter().map(|&i| image[i as usize]).collect();
        sim.set_images(&renumbered);
    }
    let files = RunFiles {
        dir: out.to_path_buf(),
        provenance: provenance.clone(),
        species_table: packing.species_table,
        source_index: Some(source_index),
        span: Span { start, target: start + scene.time.strain },
    };
    attach_and_drive(sim, &scene, &files, Start::New, progress)
}

/// What [`run_shear`] checks of `scene` and `packing` before its first step (the scene at
/// the packing's volume fraction, the simulation's set-up: the box against the interaction
/// range, ...), without writing anything; the packing's own checks
/// (`oobleck_packing::check`) come before, as for a run.
pub fn check_shear(scene: &Scene, packing: &PackingFile) -> Result<(), RunError> {
    let phi = packing.particles.packing_fraction(&packing.simbox);
    scene.check_one_body_at(phi, "the scene")?;
    new_simulation(scene, packing.simbox.clone(), packing.particles.clone(), packing.fixed_group.as_deref(), packing.strain, None)?;
    Ok(())
}

/// Continue the run in `out` from its `checkpoint.toml`, appending to its outputs (rows and
/// frames written after the checkpoint are dropped first). The continued run is
/// bit-for-bit the one that was interrupted. `provenance` describes the resuming command;
/// its parameters and inputs are replaced by the run's own. `fault` as for [`run_shear`].
pub fn resume_shear(
    out: &Path,
    provenance: &Provenance,
    fault: Option<Fault>,
    progress: impl FnMut(Progress),
) -> Result<RunSummary, RunError> {
    let _lock = lock_out_dir(out)?;
    let c = Checkpoint::read(out)?;
    let file = out.join(crate::checkpoint::CHECKPOINT_FILE).display().to_string();
    let scene = Scene::from_toml(&c.scene, &[], &file).map_err(|e| RunError::Checkpoint(e.to_string()))?;
    let mut prov = provenance.clone();
    prov.parameters = c.scene.clone();
    prov.inputs = c.inputs.clone();
    prov.phi_nominal = c.phi_nominal.map(from_bits);
    prov.seed = scene.thermal_energy().map(|_| scene.brownian.seed);
    let sim = resumed_simulation(&scene, &c, fault)?;
    let files = RunFiles {
        dir: out.to_path_buf(),
        provenance: prov,
        species_table: c.species_rows(),
        source_index: c.source_index.clone(),
        span: Span { start: from_bits(c.start_strain), target: from_bits(c.target_strain) },
    };
    attach_and_drive(sim, &scene, &files, Start::Resume(&c), progress)
}

/// The warnings of a resume of the run in `out` ([`Checkpoint::resume_warnings`]), for the
/// caller to print before [`resume_shear`] continues the run.
pub fn resume_warnings(out: &Path) -> Result<Vec<String>, RunError> {
    Ok(Checkpoint::read(out)?.resume_warnings(out))
}

/// The box and particles that start a run of `scene`'s flow from a packing in `simbox` at
/// `strain`: the packing itself in simple shear; in planar extension the Kraynik-Reinelt
/// reference cell of the packing's square x-y cross-section, with the packing rotated into
/// it (which keeps it periodic and undistorted: `SimBox::rotate_into_kr_cell`); in a mixed
/// flow the packing's rectangle itself, the reproducible cell when `ly/lx = sqrt(3 lambda)`.
fn flow_start(scene: &Scene, simbox: SimBox, mut particles: Particles, strain: f64) -> Result<(SimBox, Particles), RunError> {
    let stretched = simbox.kr_lattice().is_some();
    let name = scene.flow.kind.name();
    if scene.flow.kind == FlowType::SimpleShear {
        if stretched {
            return Err(RunError::Packing(
                "it is a state of a planar-extension or mixed-flow run (a Kraynik-Reinelt box), and flow.type is simple shear".into(),
            ));
        }
        return Ok((simbox, particles));
    }
    if stretched {
        return Err(RunError::Packing(format!("it is a state of a {name} run; continue that run with --resume")));
    }
    if strain != 0.0 || simbox.le_offset != 0.0 {
        return Err(RunError::Packing(format!(
            "flow.type = \"{name}\" starts from an unsheared packing (strain 0, no Lees-Edwards offset); this one is at strain {strain} (the end state of a shear run?)"
        )));
    }
    let hint = if scene.flow.kind == FlowType::PlanarExtension { " (oobleck-pack --aspect 1:1:z)" } else { "" };
    let cell = flow_cell(scene, &simbox).map_err(|e| RunError::Packing(format!("flow.type = \"{name}\": {e}{hint}")))?;
    if scene.flow.kind == FlowType::PlanarExtension {
        cell.rotate_into_kr_cell(&mut particles.position);
    }
    // (the reproducible cell of a mixed flow is the packing's own rectangle: nothing moves)
    Ok((cell, particles))
}

/// The box of a resumed run of `scene` from the checkpoint's box `b` (edges and strain):
/// a (generalised) Kraynik-Reinelt box in planar extension and the mixed flows.
fn flow_box(scene: &Scene, b: SimBox) -> Result<SimBox, RunError> {
    flow_cell(scene, &b).map_err(|e| RunError::Checkpoint(e.to_string()))
}

/// The box of `scene`'s flow on a packing's or checkpoint's box `b` (its edges and
/// dimension): `b` itself in simple shear, the Kraynik-Reinelt cell of its square
/// cross-section in planar extension, the generalised cell of its rectangle in a mixed flow.
fn flow_cell(scene: &Scene, b: &SimBox) -> Result<SimBox, oobleck_geometry::KrBoxError> {
    match scene.flow.kind {
        FlowType::SimpleShear => Ok(b.clone()),
        FlowType::PlanarExtension => SimBox::kraynik_reinelt_from(b),
        FlowType::Mixed => SimBox::mixed_flow_from(b, scene.flow.lambda),
    }
}

/// The simulation of a new run: `particles` in `simbox` at accumulated `strain`, the fixed
/// particles of `fixed_group` (walls) held.
fn new_simulation(
    scene: &Scene,
    simbox: SimBox,
    particles: Particles,
    fixed_group: Option<&[u32]>,
    strain: f64,
    fault: Option<Fault>,
) -> Result<Simulation, RunError> {
    let (simbox, particles) = flow_start(scene, simbox, particles, strain)?;
    let mut sim = Simulation::from_packing(scene.sim_params(), simbox, particles, strain).map_err(RunError::Setup)?;
    if let Some(g) = fixed_group {
        sim.set_fixed_groups(g).map_err(|e| RunError::Packing(e.to_string()))?;
    }
    sim.set_fault(fault);
    Ok(sim)
}

/// The simulation of a resumed run, from its checkpoint `c`.
fn resumed_simulation(scene: &Scene, c: &Checkpoint, fault: Option<Fault>) -> Result<Simulation, RunError> {
    let state = c.resume_state().map_err(RunError::Checkpoint)?;
    let mut sim = Simulation::resume(scene.sim_params(), flow_box(scene, c.simbox())?, c.particles(), state).map_err(|e| match e {
        ResumeError::Setup(e) => RunError::Setup(e),
        ResumeError::Checkpoint(e) => RunError::Checkpoint(e),
    })?;
    sim.set_fault(fault);
    Ok(sim)
}

/// Attach the outputs of the run of `files` (new or resumed) to `sim` and run the loop.
fn attach_and_drive(
    sim: Simulation,
    scene: &Scene,
    files: &RunFiles,
    start: Start<'_>,
    progress: impl FnMut(Progress),
) -> Result<RunSummary, RunError> {
    let outputs = Outputs::open(files, scene, &sim, start)?;
    let checkpoints = Checkpoints::open(files, scene, start);
    crate::drive::drive(sim, scene, files.span, outputs, checkpoints, &files.dir, progress)
}

#[cfg(test)]
mod tests {
    use super::cpu_seconds;

    /// The CPU clock resolves far below the 10 ms tick of `/proc/self/stat`: spinning until
    /// it changes, the first change is under 1 ms (a tick clock would jump by 10 ms).
    #[test]
    fn the_cpu_clock_resolves_below_a_millisecond() {
        let t0 = cpu_seconds();
        let wall = std::time::Instant::now();
        let mut t = t0;
        while t == t0 && wall.elapsed().as_secs() < 1 {
            t = cpu_seconds();
        }
        assert!(t > t0, "the CPU clock did not advance in 1 s of spinning");
        assert!(t - t0 < 1e-3, "first change {} s", t - t0);
    }
}
