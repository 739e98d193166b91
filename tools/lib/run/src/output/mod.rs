//! The files a run writes as it goes, as writers attached to the step loop.
//!
//! Each file kind is one [`Output`] in a module of its own: [`series`] (`series.parquet`,
//! the interval averages), [`frames`] (`frames.h5`), [`interactions`]
//! (`interactions.parquet`) and [`final_state`] (`final.h5`, or `last_good.h5` on
//! trouble). An output owns its file and its strain schedule; the loop asks each where the
//! next step must end ([`Output::next_stop`]) and tells each of every step. [`checkpoints`]
//! writes `checkpoint.toml` from the state of the simulation and of every output
//! ([`Output::save`]); a resumed run opens the same outputs from the checkpoint, appending
//! ([`Start::Resume`]).

pub(crate) mod checkpoints;
pub(crate) mod final_state;
pub(crate) mod frames;
pub(crate) mod interactions;
pub(crate) mod series;

use crate::checkpoint::Checkpoint;
use oobleck::integrate::{Simulation, StepReport};
use oobleck_formats::{IoError, Provenance, SpeciesRow};
use oobleck_scene::Scene;
use std::path::PathBuf;

/// A file the run writes as it goes. The loop calls, for every step, [`before_step`]
/// (is something due at its start?), then the step to a strain no later than any output's
/// [`next_stop`], then [`after_step`]; at the end [`due_at_end`] / [`at_end`] and
/// [`finish`], or [`on_trouble`] when a step fails.
///
/// [`before_step`]: Output::before_step
/// [`next_stop`]: Output::next_stop
/// [`after_step`]: Output::after_step
/// [`due_at_end`]: Output::due_at_end
/// [`at_end`]: Output::at_end
/// [`finish`]: Output::finish
/// [`on_trouble`]: Output::on_trouble
pub(crate) trait Output {
    /// The strain at which a step must end for this output's next write (infinite when it
    /// writes on no schedule).
    fn next_stop(&self) -> f64 {
        f64::INFINITY
    }

    /// Before a step from accumulated `strain`: note whether a write of the configuration at
    /// the start of the step is due. True when the step must record the start states of its
    /// pairs for it.
    fn before_step(&mut self, _strain: f64) -> bool {
        false
    }

    /// After a step: `sim` is past it, `step` is its report (the observables at its start).
    fn after_step(&mut self, _sim: &Simulation, _step: &StepReport) -> Result<(), IoError> {
        Ok(())
    }

    /// At the end of the run: whether a write of the final state is due at accumulated
    /// `strain` (the loop then observes it without a further step and calls [`at_end`]).
    ///
    /// [`at_end`]: Output::at_end
    fn due_at_end(&self, _strain: f64) -> bool {
        false
    }

    /// Write what is due at the final state, which `sim` has observed.
    fn at_end(&mut self, _sim: &Simulation) -> Result<(), IoError> {
        Ok(())
    }

    /// Record in `checkpoint` what the file holds and when it is next due, so that a resumed
    /// run can cut it back and continue it.
    fn save(&self, _checkpoint: &mut Checkpoint) {}

    /// Numerical trouble stops the run at the state of `sim` (the last good one): leave the
    /// file readable and resumable.
    fn on_trouble(&mut self, _sim: &Simulation) -> Result<(), IoError> {
        Ok(())
    }

    /// The run is done at the state of `sim`: complete the file.
    fn finish(self: Box<Self>, sim: &Simulation) -> Result<(), IoError>;
}

/// The strains of a run: where it started (the packing's strain) and where it ends.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Span {
    /// Accumulated strain at the start of the run.
    pub(crate) start: f64,
    /// Accumulated strain to reach.
    pub(crate) target: f64,
}

/// What the outputs of a run share: where they go and what the state files carry besides
/// the simulation.
pub(crate) struct RunFiles {
    /// The output directory.
    pub(crate) dir: PathBuf,
    /// Provenance of every file.
    pub(crate) provenance: Provenance,
    /// The packing's species table, carried to `final.h5` and the checkpoints.
    pub(crate) species_table: Vec<SpeciesRow>,
    /// Each particle's index in the run's input packing, when known.
    pub(crate) source_index: Option<Vec<u32>>,
    /// Start and target strain.
    pub(crate) span: Span,
}

/// How the outputs open their files.
#[derive(Clone, Copy)]
pub(crate) enum Start<'a> {
    /// A new run: new files.
    New,
    /// A resumed run: the files of the interrupted one, cut back to what `checkpoint` covers
    /// and continued.
    Resume(&'a Checkpoint),
}

/// When a frame is: step count, time, accumulated strain and box strain of its configuration.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameTime {
    pub(crate) step: u64,
    pub(crate) time: f64,
    pub(crate) strain: f64,
    pub(crate) box_strain: f64,
}

impl FrameTime {
    /// The configuration at the start of the step that `sim` has just taken.
    pub(crate) fn step_start(sim: &Simulation, step: &StepReport) -> Self {
        FrameTime { step: sim.steps() - 1, time: sim.time() - step.dt, strain: step.start_strain, box_strain: step.start_box_strain }
    }

    /// The current configuration of `sim`.
    pub(crate) fn now(sim: &Simulation) -> Self {
        FrameTime { step: sim.steps(), time: sim.time(), strain: sim.strain(), box_strain: sim.box_strain() }
    }
}

/// The outputs attached to a run: the series, which also ends the loop's intervals, and
/// the others.
pub(crate) struct Outputs {
    /// `series.parquet`.
    pub(crate) series: Box<series::SeriesOutput>,
    /// The others, in the order they are told.
    attached: Vec<Box<dyn Output>>,
}

impl Outputs {
    /// Open the outputs that `scene` asks for (the series, frames and interactions when
    /// `output.frame_interval > 0`, interactions when `output.interactions`, and the final
    /// state), new or resumed from a checkpoint; `sim` is at the start.
    pub(crate) fn open(files: &RunFiles, scene: &Scene, sim: &Simulation, start: Start<'_>) -> Result<Self, IoError> {
        let o = &scene.output;
        let units = scene.control.units;
        let series = Box::new(series::SeriesOutput::open(files, sim, units, o.series_interval, start)?);
        let mut attached: Vec<Box<dyn Output>> = Vec::new();
        if o.frame_interval > 0.0 {
            attached.push(Box::new(frames::FramesOutput::open(files, sim, units, o.frame_interval, start)?));
            if o.interactions {
                attached.push(Box::new(interactions::InteractionsOutput::open(files, units, o.frame_interval, start)?));
            }
        }
        attached.push(Box::new(final_state::FinalState::new(files)));
        Ok(Outputs { series, attached })
    }

    fn iter(&self) -> impl Iterator<Item = &dyn Output> {
        std::iter::once(self.series.as_ref() as &dyn Output).chain(self.attached.iter().map(|o| o.as_ref()))
    }

    fn iter_mut(&mut self) -> impl Iterator<Item = &mut dyn Output> {
        std::iter::once(self.series.as_mut() as &mut dyn Output).chain(self.attached.iter_mut().map(|o| o.as_mut() as &mut dyn Output))
    }

    /// The earliest [`Output::next_stop`].
    pub(crate) fn next_stop(&self) -> f64 {
        self.iter().map(|o| o.next_stop()).fold(f64::INFINITY, f64::min)
    }

    /// [`Output::before_step`] of each; true when any needs the start states recorded.
    pub(crate) fn before_step(&mut self, strain: f64) -> bool {
        let mut record = false;
        for o in self.iter_mut() {
            record |= o.before_step(strain);
        }
        record
    }

    /// [`Output::after_step`] of each.
    pub(crate) fn after_step(&mut self, sim: &Simulation, step: &StepReport) -> Result<(), IoError> {
        self.iter_mut().try_for_each(|o| o.after_step(sim, step))
    }

    /// True when any output is due at the final state.
    pub(crate) fn due_at_end(&self, strain: f64) -> bool {
        self.iter().any(|o| o.due_at_end(strain))
    }

    /// [`Output::at_end`] of each.
    pub(crate) fn at_end(&mut self, sim: &Simulation) -> Result<(), IoError> {
        self.iter_mut().try_for_each(|o| o.at_end(sim))
    }

    /// [`Output::save`] of each.
    pub(crate) fn save(&self, checkpoint: &mut Checkpoint) {
        self.iter().for_each(|o| o.save(checkpoint));
    }

    /// [`Output::on_trouble`] of each.
    pub(crate) fn on_trouble(&mut self, sim: &Simulation) -> Result<(), IoError> {
        self.iter_mut().try_for_each(|o| o.on_trouble(sim))
    }

    /// [`Output::finish`] of each, the series first.
    pub(crate) fn finish(self, sim: &Simulation) -> Result<(), IoError> {
        let Outputs { series, attached } = self;
        series.finish(sim)?;
        attached.into_iter().try_for_each(|o| o.finish(sim))
    }
}
