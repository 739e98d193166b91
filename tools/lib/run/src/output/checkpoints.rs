//! `checkpoint.toml` ([`crate::checkpoint`]) at the series row that ends every
//! `output.checkpoint_interval` of strain, and on a stop request.
//!
//! A checkpoint holds the state of the simulation (after the solver reset that makes a
//! resumed run bit-for-bit the uninterrupted one), the run's strains, species table,
//! numbering and inputs, and what each output holds and when it is next due
//! ([`super::Output::save`]). An output that the scene does not ask for leaves its fields
//! at their values of a run without it: no rows or frames, the next frame at the start.

use super::{Outputs, RunFiles, Span, Start};
use crate::checkpoint::{bits, encode_contacts, encode_step_limits, from_bits, Checkpoint, CHECKPOINT_FILE};
use crate::schedule::StrainSchedule;
use crate::RunError;
use oobleck::integrate::Simulation;
use oobleck_formats::SpeciesRow;
use oobleck_scene::Scene;
use std::path::PathBuf;

/// The writer of `checkpoint.toml`.
pub(crate) struct Checkpoints {
    dir: PathBuf,
    schedule: StrainSchedule,
    /// The run's scene, TOML.
    scene: String,
    span: Span,
    species_table: Vec<SpeciesRow>,
    source_index: Option<Vec<u32>>,
    inputs: Vec<(String, String)>,
    phi_nominal: Option<f64>,
}

impl Checkpoints {
    /// Checkpoints of the run of `files` under `scene`, every `output.checkpoint_interval`
    /// of strain (none when 0).
    pub(crate) fn open(files: &RunFiles, scene: &Scene, start: Start<'_>) -> Self {
        let interval = scene.output.checkpoint_interval;
        let schedule = match start {
            Start::New => StrainSchedule::after(interval, files.span.start),
            Start::Resume(c) => StrainSchedule::new(interval, from_bits(c.next_checkpoint)),
        };
        Checkpoints {
            dir: files.dir.clone(),
            schedule,
            scene: scene.to_toml(),
            span: files.span,
            species_table: files.species_table.clone(),
            source_index: files.source_index.clone(),
            inputs: files.provenance.inputs.clone(),
            phi_nominal: files.provenance.phi_nominal,
        }
    }

    /// True when a periodic checkpoint is due at the series row just written at accumulated
    /// `strain`; none is written at the end of the run (`done`).
    pub(crate) fn due(&self, strain: f64, done: bool) -> bool {
        !done && self.schedule.reached(strain)
    }

    /// Reset the solver of `sim` and write the checkpoint of it and of `outputs`; a
    /// `scheduled` one moves the schedule on first (one on request leaves it, so the
    /// resumed run keeps the periodic checkpoints of an uninterrupted one). Returns the
    /// path written.
    pub(crate) fn write(&mut self, sim: &mut Simulation, outputs: &Outputs, scheduled: bool) -> Result<PathBuf, RunError> {
        if scheduled {
            self.schedule.advance_past(sim.strain());
        }
        sim.reset_solver().map_err(RunError::Setup)?;
        let mut c = self.state(sim);
        outputs.save(&mut c);
        c.write(&self.dir)?;
        Ok(self.dir.join(CHECKPOINT_FILE))
    }

    /// The checkpoint of `sim`, the outputs' fields at the values of a run without outputs.
    fn state(&self, sim: &Simulation) -> Checkpoint {
        let (positions, radii, edges, two_d) = Checkpoint::encode_particles(sim.particles(), sim.simbox());
        Checkpoint {
            format_version: 1,
            scene: self.scene.clone(),
            start_strain: bits(self.span.start),
            target_strain: bits(self.span.target),
            strain: bits(sim.strain()),
            time: bits(sim.time()),
            step: sim.steps(),
            rebuilds: sim.rebuilds(),
            next_series: bits(f64::INFINITY),
            next_frame: bits(self.span.start),
            next_checkpoint: bits(self.schedule.next()),
            frames: 0,
            series_rows: 0,
            interaction_rows: 0,
            edges,
            two_d,
            positions,
            radii,
            species: sim.particles().species.clone(),
            species_table: self
                .species_table
                .iter()
                .map(|r| (bits(r.radius), bits(r.share_asked), bits(r.share_achieved), r.count as u64))
                .collect(),
            inputs: self.inputs.clone(),
            contacts: encode_contacts(&sim.balance().contact_histories()),
            stiffness: Some([bits(sim.stiffness().0), bits(sim.stiffness().1)]),
            box_strain: Some(bits(sim.box_strain())),
            brownian_stream: sim.noise().map(|b| b.stream_position().to_string()),
            images: Some(sim.images()),
            source_index: self.source_index.clone(),
            dt_proposal: sim.dt_proposal().map(bits),
            rejected: sim.rejected(),
            step_limits: encode_step_limits(sim.step_limits()),
            proposal_limit: sim.dt_proposal().map(|_| sim.proposal_limit().name().to_string()),
            phi_nominal: self.phi_nominal.map(bits),
            fixed_group: sim.fixed().any().then(|| sim.fixed().group.clone()),
            wall_rows: 0,
        }
    }
}
