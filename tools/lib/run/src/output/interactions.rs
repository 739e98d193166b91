//! `interactions.parquet`: at every frame (`output.frame_interval`), one row per listed
//! pair in range of an interaction (lubrication, contact or repulsion), with the forces of
//! the configuration the frame shows (force units of the scene).
//!
//! The frame schedule is the one of `frames.h5`: a frame due at the start of a step asks
//! the step to record the start states of its pairs, and its rows are written after the
//! step from them; a frame due at the final strain is written from the observed final
//! state. The table is flushed (one part file) after every frame.

use super::{Output, RunFiles, Start};
use crate::checkpoint::{from_bits, Checkpoint};
use crate::schedule::StrainSchedule;
use oobleck::integrate::{Simulation, StepReport};
use oobleck_formats::schema::{interaction_columns, InteractionRow};
use oobleck_formats::{IoError, TableWriter, UnitSystem};

/// File name in the run directory.
pub(crate) const FILE: &str = "interactions.parquet";

/// The writer of `interactions.parquet`.
pub(crate) struct InteractionsOutput {
    table: TableWriter,
    schedule: StrainSchedule,
    /// Index of the next frame.
    frame: i64,
    /// A frame is due at the start of the step being taken.
    due: bool,
}

impl InteractionsOutput {
    /// Open `interactions.parquet` in `files.dir` with the columns of the unit system
    /// `units`, a frame due every `interval` of strain.
    pub(crate) fn open(files: &RunFiles, units: UnitSystem, interval: f64, start: Start<'_>) -> Result<Self, IoError> {
        let path = files.dir.join(FILE);
        let columns = interaction_columns(units);
        let (table, next, frame) = match start {
            Start::New => (TableWriter::create(&path, columns, &files.provenance, Some(units))?, files.span.start, 0),
            Start::Resume(c) => (
                TableWriter::resume(&path, columns, &files.provenance, Some(units), c.interaction_rows as usize)?,
                from_bits(c.next_frame),
                c.frames as i64,
            ),
        };
        Ok(InteractionsOutput { table, schedule: StrainSchedule::new(interval, next), frame, due: false })
    }

    /// Write the rows of the next frame, at accumulated `strain`, from the start states that
    /// `sim` recorded, and flush them.
    fn write(&mut self, sim: &Simulation, strain: f64) -> Result<(), IoError> {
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
                frame: self.frame,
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
            self.table.push_row(&row.values())?;
        }
        self.table.flush()?;
        self.frame += 1;
        Ok(())
    }
}

impl Output for InteractionsOutput {
    fn next_stop(&self) -> f64 {
        self.schedule.next()
    }

    fn before_step(&mut self, strain: f64) -> bool {
        self.due = self.schedule.take(strain);
        self.due
    }

    fn after_step(&mut self, sim: &Simulation, step: &StepReport) -> Result<(), IoError> {
        if self.due {
            self.write(sim, step.start_strain)?;
        }
        Ok(())
    }

    fn due_at_end(&self, strain: f64) -> bool {
        self.schedule.reached(strain)
    }

    fn at_end(&mut self, sim: &Simulation) -> Result<(), IoError> {
        if self.due_at_end(sim.strain()) {
            self.write(sim, sim.strain())?;
        }
        Ok(())
    }

    fn save(&self, checkpoint: &mut Checkpoint) {
        checkpoint.interaction_rows = (self.table.rows_written() + self.table.rows_buffered()) as u64;
    }

    fn on_trouble(&mut self, _sim: &Simulation) -> Result<(), IoError> {
        self.table.flush()
    }

    fn finish(self: Box<Self>, _sim: &Simulation) -> Result<(), IoError> {
        self.table.finish().map(|_| ())
    }
}
