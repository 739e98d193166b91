//! A rate- or stress-controlled shear run from a packing to its output files.
//!
//! Writes into the output directory (layouts in `docs/formats.md`):
//! `series.parquet` (one row per `output.series_interval` of strain, stresses averaged
//! over the interval with weights dt), `frames.h5` (snapshots every
//! `output.frame_interval`), `interactions.parquet` (per frame, every listed pair in
//! range) and `final.h5` (the end state in the packing format). On numerical trouble
//! the run stops, the tables written so far are closed, and the last good state is
//! written to `last_good.h5` before the error is returned (no `final.h5`; the tables stay
//! as part files). A fault passed to the run (tests of the failure path, [`oobleck::fault`]) is handed to the simulation.
//!
//! A run from a packing first renumbers its particles in slabs across y (memory locality,
//! [`oobleck_geometry::neighbour::slab_order`]); every output uses the run's numbering, and
//! `frames.h5` records each particle's index in the packing (`source_index`). A resumed run
//! keeps the numbering of its checkpoint.

use crate::checkpoint::{bits, from_bits, Checkpoint};
use oobleck::fault::Fault;
use oobleck::integrate::{ResumeError, Simulation, Snapshot, StepError};
use oobleck::stress::{stress_from_stresslets, Rheology, StressletSums};
use oobleck_formats::schema::{interaction_columns, normal_part_indices, series_columns, InteractionRow, SeriesRow, Split, RUN_OUTPUTS};
use oobleck_formats::{FrameRef, FramesWriter, IoError, PackingFile, Provenance, TableWriter};
use oobleck_geometry::Vec3;
use oobleck_scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;
use thiserror::Error;

/// Relative tolerance of strain comparisons: an output strain counts as reached when the
/// accumulated strain is within this (relative, at least absolute 1e-12) of it, so sums of
/// steps that land on it up to round-off do not miss or repeat a row.
const STRAIN_TOLERANCE: f64 = 1e-12;

/// The comparison slack around strain `x`.
#[inline]
fn slack(x: f64) -> f64 {
    STRAIN_TOLERANCE * x.abs().max(1.0)
}

/// A run that could not finish.
#[derive(Debug, Error)]
pub enum RunError {
    /// Numerical trouble; the last good state is in `last_good`.
    #[error("{source}\nthe last good state (strain {strain:.6}) is in {}", last_good.display())]
    Numerical { source: StepError, strain: f64, last_good: PathBuf },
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
    /// The output directory holds another run's outputs.
    #[error("{}: the directory holds the outputs of another run ({}); choose another --out, or pass --force to replace them", dir.display(), found.join(", "))]
    OutDirInUse { dir: PathBuf, found: Vec<String> },
    /// The output directory could not be created.
    #[error("cannot create the output directory {0}: {1}")]
    OutDir(PathBuf, std::io::Error),
    /// Stopped on request (SIGINT, SIGTERM; see [`crate::interrupt`]) at a series row,
    /// after writing `checkpoint`.
    #[error("stopped by {} at strain {strain:.6}; checkpoint {}", crate::interrupt::signal_name(*signal), checkpoint.display())]
    Interrupted { signal: i32, strain: f64, checkpoint: PathBuf },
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

/// Accumulates dt-weighted averages over one output interval.
#[derive(Default)]
struct IntervalAverage {
    weight: f64,
    stresslets: StressletSums,
    contacts: f64,
    frictional: f64,
    sliding: f64,
    gamma_dot: f64,
    interactions: f64,
    min_gap: f64,
    max_overlap: f64,
    max_stretch: f64,
    dt_min: f64,
    steps: u64,
}

impl IntervalAverage {
    fn new() -> Self {
        IntervalAverage { min_gap: f64::INFINITY, dt_min: f64::INFINITY, ..Default::default() }
    }
    fn add(&mut self, s: &Snapshot, dt: f64) {
        self.weight += dt;
        self.stresslets.add_scaled(&s.stresslets, dt);
        self.contacts += s.contacts as f64 * dt;
        self.frictional += s.frictional as f64 * dt;
        self.sliding += s.sliding as f64 * dt;
        self.gamma_dot += s.gamma_dot * dt;
        self.max_stretch = self.max_stretch.max(s.max_stretch);
        self.interactions += s.interactions as f64 * dt;
        self.min_gap = self.min_gap.min(s.min_gap);
        self.max_overlap = self.max_overlap.max(s.max_overlap);
        self.dt_min = self.dt_min.min(dt);
        self.steps += 1;
    }
}

/// Where a run stands: the loop counters that a checkpoint saves.
struct LoopState {
    start_strain: f64,
    target: f64,
    next_series: f64,
    next_frame: f64,
    next_checkpoint: f64,
    frame_index: i64,
}

/// The open output files of a run.
struct Writers {
    series: TableWriter,
    interactions: Option<TableWriter>,
    frames: Option<FramesWriter>,
}

/// Make `out` ready for a new run: refuse it when it holds another run's outputs
/// ([`RUN_OUTPUTS`]; a `--resume` of a stale `checkpoint.toml`, or a `final.h5` of the
/// earlier run beside the new one's series, would mix the two), or remove them when
/// `replace` is set. Other files are left alone.
pub fn prepare_out_dir(out: &Path, replace: bool) -> Result<(), RunError> {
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
    std::fs::create_dir_all(out).map_err(|e| RunError::OutDir(out.to_path_buf(), e))?;
    let start_strain = packing.strain;
    // numbered in slabs across y for memory locality (oobleck_geometry::neighbour::locality); the
    // frames record each particle's index in the packing
    let source_index = oobleck_geometry::neighbour::slab_order(&packing.particles.position);
    let particles = packing.particles.renumbered(&source_index);
    let mut sim = Simulation::from_packing(scene.sim_params(), packing.simbox, particles, start_strain).map_err(RunError::Setup)?;
    sim.set_fault(fault);
    let has_rotation = sim.balance().model().d == 6;
    let o = &scene.output;
    let writers = Writers {
        series: TableWriter::create(&out.join("series.parquet"), series_columns(scene.control.units), provenance)?,
        interactions: if o.interactions && o.frame_interval > 0.0 {
            Some(TableWriter::create(&out.join("interactions.parquet"), interaction_columns(scene.control.units), provenance)?)
        } else {
            None
        },
        frames: if o.frame_interval > 0.0 {
            let mut frames = FramesWriter::create(&out.join("frames.h5"), sim.particles(), sim.simbox().dim, has_rotation, provenance)?;
            frames.set_source_index(&source_index)?;
            Some(frames)
        } else {
            None
        },
    };
    let state = LoopState {
        start_strain,
        target: start_strain + scene.time.strain,
        next_series: start_strain + o.series_interval,
        next_frame: start_strain,
        next_checkpoint: if o.checkpoint_interval > 0.0 { start_strain + o.checkpoint_interval } else { f64::INFINITY },
        frame_index: 0,
    };
    drive(sim, &scene, state, writers, &packing.species_table, Some(&source_index), provenance, out, progress)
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
    let c = Checkpoint::read(out)?;
    let file = out.join(crate::checkpoint::CHECKPOINT_FILE).display().to_string();
    let scene = Scene::from_toml(&c.scene, &[], &file).map_err(|e| RunError::Checkpoint(e.to_string()))?;
    let mut prov = provenance.clone();
    prov.parameters = c.scene.clone();
    prov.inputs = c.inputs.clone();
    prov.seed = scene.thermal_energy().map(|_| scene.brownian.seed);
    let state = c.resume_state().map_err(RunError::Checkpoint)?;
    let mut sim = Simulation::resume(scene.sim_params(), c.simbox(), c.particles(), state).map_err(|e| match e {
        ResumeError::Setup(e) => RunError::Setup(e),
        ResumeError::Checkpoint(e) => RunError::Checkpoint(e),
    })?;
    sim.set_fault(fault);
    let o = &scene.output;
    let writers = Writers {
        series: TableWriter::resume(&out.join("series.parquet"), series_columns(scene.control.units), &prov, c.series_rows as usize)?,
        interactions: if o.interactions && o.frame_interval > 0.0 {
            Some(TableWriter::resume(
                &out.join("interactions.parquet"),
                interaction_columns(scene.control.units),
                &prov,
                c.interaction_rows as usize,
            )?)
        } else {
            None
        },
        frames: if o.frame_interval > 0.0 {
            let mut f = FramesWriter::open_append(&out.join("frames.h5"))?;
            f.truncate_to(c.frames as usize)?;
            Some(f)
        } else {
            None
        },
    };
    let state = LoopState {
        start_strain: from_bits(c.start_strain),
        target: from_bits(c.target_strain),
        next_series: from_bits(c.next_series),
        next_frame: from_bits(c.next_frame),
        next_checkpoint: from_bits(c.next_checkpoint),
        frame_index: c.frames as i64,
    };
    drive(sim, &scene, state, writers, &c.species_rows(), c.source_index.as_deref(), &prov, out, progress)
}

/// The step loop shared by fresh and resumed runs.
#[allow(clippy::too_many_arguments)]
fn drive(
    mut sim: Simulation,
    scene: &Scene,
    st: LoopState,
    writers: Writers,
    species_table: &[oobleck_formats::SpeciesRow],
    source_index: Option<&[u32]>,
    provenance: &Provenance,
    out: &Path,
    mut progress: impl FnMut(Progress),
) -> Result<RunSummary, RunError> {
    let wall0 = Instant::now();
    let cpu0 = cpu_seconds();
    let Writers { mut series, mut interactions, mut frames } = writers;
    let LoopState { start_strain, target, mut next_series, mut next_frame, mut next_checkpoint, mut frame_index } = st;
    let n = sim.particles().len();
    let volume = sim.simbox().stress_volume();
    let si = scene.output.series_interval;
    let fi = scene.output.frame_interval;
    let ci = scene.output.checkpoint_interval;
    let schedule = oobleck::protocol::Schedule::new(&scene.control_params());
    let mut avg = IntervalAverage::new();
    let mut total = StressletSums::default();
    let mut total_w = 0.0;
    let mut total_rate = 0.0;
    let mut output_seconds = 0.0;
    let e_scale = |s: &nalgebra::Matrix3<f64>| stress_from_stresslets(s, volume);
    loop {
        // A frame is due at the start of this step; the step then runs to the next boundary.
        let at_frame = fi > 0.0 && sim.strain() >= next_frame - slack(next_frame);
        if at_frame {
            next_frame += fi;
        }
        // under stress control with Brownian forces a step's shear rate can be negative (the
        // strain of a finite system fluctuates), so the strain may dip below the start
        let since = (sim.strain() - start_strain).max(0.0);
        sim.set_drive(schedule.drive_at(since + slack(since)));
        let change = start_strain + schedule.next_change(since + slack(since));
        let boundary = next_series.min(if fi > 0.0 { next_frame } else { f64::INFINITY }).min(target).min(change);
        sim.set_record_start_states(at_frame && interactions.is_some());
        let report = match sim.step(boundary.max(sim.strain())) {
            Ok(r) => r,
            Err(source) => {
                return Err(stop_on_trouble(source, &sim, &mut series, interactions.as_mut(), species_table, source_index, provenance, out))
            }
        };
        // The snapshot describes the configuration at the start of the step.
        if at_frame {
            let t_out = Instant::now();
            let at = FrameTime {
                step: sim.steps() - 1,
                time: sim.time() - report.dt,
                strain: report.start_strain,
                box_strain: report.start_box_strain,
            };
            write_frame(&sim, &at, frame_index, frames.as_mut(), interactions.as_mut())?;
            frame_index += 1;
            output_seconds += t_out.elapsed().as_secs_f64();
        }
        avg.add(&report.snapshot, report.dt);
        total.add_scaled(&report.snapshot.stresslets, report.dt);
        total_rate += report.snapshot.gamma_dot * report.dt;
        total_w += report.dt;
        let done = sim.strain() >= target - slack(target) || (scene.time.time_max > 0.0 && sim.time() >= scene.time.time_max);
        let at_change = sim.strain() >= change - slack(change);
        if sim.strain() >= next_series - slack(next_series) || done || at_change {
            let w = avg.weight;
            let mean = avg.stresslets.scaled(1.0 / w);
            let gamma_dot = avg.gamma_dot / w;
            let parts =
                [mean.hydro, mean.einstein, mean.contact, mean.dashpot, mean.repulsion, mean.brownian].map(|m| Rheology::of(&e_scale(&m)));
            let all = Rheology::of(&e_scale(&mean.total()));
            let eta_r = 1.0 + all.sigma_xy / gamma_dot;
            let normal = |k: usize| Split {
                total: [all.n1, all.n2, all.pressure][k],
                parts: normal_part_indices().map(|i| [parts[i].n1, parts[i].n2, parts[i].pressure][k]),
            };
            let per_particle = |x: f64| 2.0 * x / w / n as f64;
            let row = SeriesRow {
                strain: sim.strain(),
                time: sim.time(),
                shear_rate: gamma_dot,
                stress: gamma_dot + all.sigma_xy,
                dt_min: avg.dt_min,
                dt_mean: w / avg.steps as f64,
                eta: Split { total: eta_r, parts: parts.map(|p| p.sigma_xy / gamma_dot) },
                n1: normal(0),
                n2: normal(1),
                pressure: normal(2),
                z: per_particle(avg.contacts),
                z_frictional: per_particle(avg.frictional),
                z_sliding: per_particle(avg.sliding),
                max_stretch: avg.max_stretch,
                kn: sim.stiffness().0,
                kt: sim.stiffness().1,
                min_gap: avg.min_gap,
                max_overlap: avg.max_overlap,
                interactions: avg.interactions / w,
                steps: sim.steps() as i64,
                rebuilds: sim.rebuilds() as i64,
                wall_s: wall0.elapsed().as_secs_f64(),
                cpu_s: cpu_seconds() - cpu0,
            }
            .values();
            let t_out = Instant::now();
            series.push_row(&row)?;
            series.flush()?;
            output_seconds += t_out.elapsed().as_secs_f64();
            progress(Progress { strain: sim.strain() - start_strain, target: scene.time.strain, steps: sim.steps(), eta_r });
            if sim.strain() - start_strain < scene.contact.adapt_strain {
                adapt_stiffness(&mut sim, &scene, &avg);
            }
            avg = IntervalAverage::new();
            while next_series <= sim.strain() + slack(sim.strain()) {
                next_series += si;
            }
            let interrupt = if done { None } else { crate::interrupt::requested() };
            let scheduled = !done && sim.strain() >= next_checkpoint - slack(next_checkpoint);
            if scheduled || interrupt.is_some() {
                while scheduled && next_checkpoint <= sim.strain() + slack(sim.strain()) {
                    next_checkpoint += ci;
                }
                let t_out = Instant::now();
                sim.reset_solver().map_err(RunError::Setup)?;
                let cp = make_checkpoint(
                    &sim,
                    &scene,
                    species_table,
                    source_index,
                    provenance,
                    [start_strain, target, next_series, next_frame, next_checkpoint],
                    frame_index,
                    &series,
                    interactions.as_ref(),
                );
                cp.write(out)?;
                output_seconds += t_out.elapsed().as_secs_f64();
                if let Some(signal) = interrupt {
                    return Err(RunError::Interrupted {
                        signal,
                        strain: sim.strain(),
                        checkpoint: out.join(crate::checkpoint::CHECKPOINT_FILE),
                    });
                }
            }
        }
        if done {
            break;
        }
    }
    let t_out = Instant::now();
    // a frame due at the final strain (the strain a multiple of the frame interval): the
    // final state, observed without a further step
    if fi > 0.0 && sim.strain() >= next_frame - slack(next_frame) {
        if let Err(source) = sim.observe() {
            return Err(stop_on_trouble(source, &sim, &mut series, interactions.as_mut(), species_table, source_index, provenance, out));
        }
        let at = FrameTime { step: sim.steps(), time: sim.time(), strain: sim.strain(), box_strain: sim.box_strain() };
        write_frame(&sim, &at, frame_index, frames.as_mut(), interactions.as_mut())?;
    }
    series.finish()?;
    if let Some(t) = interactions {
        t.finish()?;
    }
    if let Some(f) = frames {
        f.finish()?;
    }
    oobleck_formats::write_packing_at_strain(
        &out.join("final.h5"),
        sim.simbox(),
        sim.particles(),
        species_table,
        sim.strain(),
        source_index,
        provenance,
    )?;
    output_seconds += t_out.elapsed().as_secs_f64();
    let mean_eta = 1.0 + Rheology::of(&e_scale(&total.scaled(1.0 / total_w).total())).sigma_xy / (total_rate / total_w);
    let (matrix_nnz, factor_nnz) = sim.balance().matrix_stats();
    Ok(RunSummary {
        steps: sim.steps(),
        strain: sim.strain(),
        wall_seconds: wall0.elapsed().as_secs_f64(),
        cpu_seconds: cpu_seconds() - cpu0,
        rebuilds: sim.rebuilds(),
        times: sim.times(),
        mean_eta_r: mean_eta,
        matrix_nnz,
        factor_nnz,
        solves: sim.balance().stats(),
        output_seconds,
    })
}

/// Largest factor by which one adaptation changes a stiffness (up or down).
const ADAPT_FACTOR_MAX: f64 = 2.0;

/// Below this fraction of its target the largest overlap (stretch) makes the spring softer.
const ADAPT_SOFTEN_BELOW: f64 = 0.25;

/// Adapt kn (and kt) after an output interval so the largest overlap (stretch) stays near
/// its target: stiffen by `max/target` when above the target, soften by a factor 2 when
/// below [`ADAPT_SOFTEN_BELOW`] of it (softer springs cost nothing less in this solver but
/// add overlap, so they are softened only when far too stiff), each change within a
/// factor [`ADAPT_FACTOR_MAX`].
fn adapt_stiffness(sim: &mut Simulation, scene: &Scene, avg: &IntervalAverage) {
    let rule = |k: f64, largest: f64, target: f64| {
        let f = largest / target;
        if largest <= 0.0 {
            k // no contact (or no frictional one) in the interval: nothing to adapt to
        } else if f > 1.0 {
            k * f.min(ADAPT_FACTOR_MAX)
        } else if f < ADAPT_SOFTEN_BELOW {
            k / ADAPT_FACTOR_MAX
        } else {
            k
        }
    };
    let (kn, kt) = sim.stiffness();
    let kn = rule(kn, avg.max_overlap, scene.contact.overlap_target).min(oobleck_scene::STIFFNESS_MAX);
    let kt = if kt > 0.0 { rule(kt, avg.max_stretch, scene.contact.stretch_target).min(oobleck_scene::STIFFNESS_MAX) } else { kt };
    sim.set_stiffness(kn, kt);
}

/// Numerical trouble in a step or an observation: flush the tables so far and write the last
/// good state (the current one) to `last_good.h5`; the error to return (an I/O error if
/// that writing fails).
#[allow(clippy::too_many_arguments)]
fn stop_on_trouble(
    source: StepError,
    sim: &Simulation,
    series: &mut TableWriter,
    interactions: Option<&mut TableWriter>,
    species_table: &[oobleck_formats::SpeciesRow],
    source_index: Option<&[u32]>,
    provenance: &Provenance,
    out: &Path,
) -> RunError {
    let last_good = out.join("last_good.h5");
    let saved = (|| {
        series.flush()?;
        if let Some(t) = interactions {
            t.flush()?;
        }
        oobleck_formats::write_packing_at_strain(
            &last_good,
            sim.simbox(),
            sim.particles(),
            species_table,
            sim.strain(),
            source_index,
            provenance,
        )
    })();
    match saved {
        Ok(()) => RunError::Numerical { source, strain: sim.strain(), last_good },
        Err(e) => RunError::Io(e),
    }
}

/// When a frame is: step count, time, accumulated strain and box strain of its configuration.
struct FrameTime {
    step: u64,
    time: f64,
    strain: f64,
    box_strain: f64,
}

/// Append frame `frame_index` (the configuration that the simulation's last positions,
/// velocities and start states describe) to the frames and interactions writers that are on.
fn write_frame(
    sim: &Simulation,
    at: &FrameTime,
    frame_index: i64,
    frames: Option<&mut FramesWriter>,
    interactions: Option<&mut TableWriter>,
) -> Result<(), IoError> {
    if let Some(fw) = frames {
        let pos = sim.last_positions();
        let v = sim.velocities();
        let u: Vec<Vec3> = v.du.iter().zip(pos).map(|(du, x)| du + Vec3::new(v.gamma_dot * x.y, 0.0, 0.0)).collect();
        let w: Vec<Vec3> = v.dw.iter().map(|dw| dw + oobleck::assembly::balance::shear_vorticity() * v.gamma_dot).collect();
        let mut b = sim.simbox().clone();
        b.set_strain(at.box_strain);
        let has_rotation = sim.balance().model().d == 6;
        fw.append(&FrameRef {
            step: at.step,
            time: at.time,
            strain: at.strain,
            simbox: &b,
            positions: pos,
            velocities: &u,
            angular_velocities: if has_rotation { Some(&w) } else { None },
        })?;
    }
    if let Some(t) = interactions {
        write_interactions(t, sim, frame_index, at.strain)?;
        t.flush()?;
    }
    Ok(())
}

fn write_interactions(t: &mut TableWriter, sim: &Simulation, frame: i64, strain: f64) -> Result<(), IoError> {
    let b = sim.balance();
    let v = sim.velocities();
    for st in sim.start_states() {
        if st.lub.is_none() && !st.in_contact() && st.repulsion == 0.0 {
            continue;
        }
        let n = st.n();
        let f = b.lubrication_forces(st, v).f_p;
        let fc = b.contact_force_on_q(st, v);
        let fc_n = fc.dot(&n);
        let row = InteractionRow {
            frame,
            strain,
            i: st.p,
            j: st.q,
            gap: st.xi,
            normal: [n.x, n.y, n.z],
            f_lub: [f.x, f.y, f.z],
            f_lub_normal: f.dot(&n),
            f_contact_normal: fc_n,
            f_contact_tangential: (fc - n * fc_n).norm(),
            f_repulsion: st.repulsion,
            contact_state: st.contact.as_ref().map_or(0, |c| c.state.code()),
        };
        t.push_row(&row.values())?;
    }
    Ok(())
}

/// The checkpoint of the current state (`loop_strains`: start, target, next series,
/// next frame, next checkpoint).
#[allow(clippy::too_many_arguments)]
fn make_checkpoint(
    sim: &Simulation,
    scene: &Scene,
    species_table: &[oobleck_formats::SpeciesRow],
    source_index: Option<&[u32]>,
    provenance: &Provenance,
    loop_strains: [f64; 5],
    frames: i64,
    series: &TableWriter,
    interactions: Option<&TableWriter>,
) -> Checkpoint {
    let (positions, radii, edges, two_d) = Checkpoint::encode_particles(sim.particles(), sim.simbox());
    let [start, target, next_series, next_frame, next_checkpoint] = loop_strains.map(bits);
    Checkpoint {
        format_version: 1,
        scene: scene.to_toml(),
        start_strain: start,
        target_strain: target,
        strain: bits(sim.strain()),
        time: bits(sim.time()),
        step: sim.steps(),
        rebuilds: sim.rebuilds(),
        next_series,
        next_frame,
        next_checkpoint,
        frames: frames as u64,
        series_rows: (series.rows_written() + series.rows_buffered()) as u64,
        interaction_rows: interactions.map(|t| t.rows_written() + t.rows_buffered()).unwrap_or(0) as u64,
        edges,
        two_d,
        positions,
        radii,
        species: sim.particles().species.clone(),
        species_table: species_table
            .iter()
            .map(|r| (bits(r.radius), bits(r.share_asked), bits(r.share_achieved), r.count as u64))
            .collect(),
        inputs: provenance.inputs.clone(),
        contacts: crate::checkpoint::encode_contacts(&sim.balance().contact_histories()),
        stiffness: Some([bits(sim.stiffness().0), bits(sim.stiffness().1)]),
        box_strain: Some(bits(sim.box_strain())),
        brownian_stream: sim.noise().map(|b| b.stream_position().to_string()),
        source_index: source_index.map(<[u32]>::to_vec),
    }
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
