//! `series.parquet`: one row per `output.series_interval` of strain, with the stresses and
//! counts averaged over the interval with weights dt ([`IntervalAverage`]).
//!
//! A row also ends at a change of the protocol and at the end of the run, so the last
//! interval of a segment may be shorter. The rows end the loop's intervals: the loop adapts
//! the stiffness, writes checkpoints and polls stop requests after a row. The output also
//! keeps the dt-weighted relative viscosity over the whole run for the summary. With fixed
//! particles (walls) it also writes `walls.parquet`: per interval and group, the
//! dt-weighted force of the suspension on the group and its traction on the wall area
//! `lx lz` (in stress units, `6 pi F / (lx lz)` as the stresslets' `6 pi S / V`).

use super::{Output, RunFiles, Start};
use crate::checkpoint::{bits, from_bits, Checkpoint};
use crate::schedule::StrainSchedule;
use oobleck::flow::ImposedFlow;
use oobleck::integrate::{Simulation, Snapshot, StepReport};
use oobleck::stress::{stress_from_stresslets, Rheology, StressletSums};
use oobleck_formats::schema::{normal_part_indices, series_columns, wall_columns, SeriesRow, Split, WallRow};
use oobleck_formats::{IoError, TableWriter, UnitSystem};
use oobleck_geometry::Vec3;
use std::time::Instant;

/// File name in the run directory.
pub(crate) const FILE: &str = "series.parquet";

/// The walls' table, beside it (runs with fixed particles).
pub(crate) const WALLS_FILE: &str = "walls.parquet";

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
    /// Force on each fixed group, times dt.
    fixed_forces: Vec<Vec3>,
}

impl IntervalAverage {
    fn new() -> Self {
        IntervalAverage { min_gap: f64::INFINITY, dt_min: f64::INFINITY, ..Default::default() }
    }

    /// Add the observables `s` of a step of length `dt`.
    fn add(&mut self, s: &Snapshot, dt: f64) {
        self.weight += dt;
        self.stresslets.add_scaled(&s.stresslets, dt);
        self.contacts += s.census.contacts as f64 * dt;
        self.frictional += s.census.frictional as f64 * dt;
        self.sliding += s.census.sliding as f64 * dt;
        self.gamma_dot += s.gamma_dot * dt;
        self.max_stretch = self.max_stretch.max(s.max_stretch);
        self.interactions += s.census.interactions as f64 * dt;
        self.min_gap = self.min_gap.min(s.min_gap);
        self.max_overlap = self.max_overlap.max(s.census.max_overlap);
        self.dt_min = self.dt_min.min(dt);
        self.steps += 1;
        self.fixed_forces.resize(s.fixed_forces.len(), Vec3::zeros());
        for (a, f) in self.fixed_forces.iter_mut().zip(&s.fixed_forces) {
            *a += f * dt;
        }
    }
}

/// Wall-clock and CPU time since the start of the loop, for the `wall_s` and `cpu_s` columns.
pub(crate) struct Clock {
    wall: Instant,
    cpu: f64,
}

impl Clock {
    /// Start now.
    pub(crate) fn start() -> Self {
        Clock { wall: Instant::now(), cpu: crate::cpu_seconds() }
    }

    /// Wall-clock seconds since the start.
    pub(crate) fn wall_seconds(&self) -> f64 {
        self.wall.elapsed().as_secs_f64()
    }

    /// CPU seconds of the process since the start.
    pub(crate) fn cpu_seconds(&self) -> f64 {
        crate::cpu_seconds() - self.cpu
    }
}

/// The writer of `series.parquet`.
pub(crate) struct SeriesOutput {
    table: TableWriter,
    schedule: StrainSchedule,
    interval: IntervalAverage,
    /// Particles, and the volume that turns stresslet sums into stresses (units of a^3).
    particles: usize,
    volume: f64,
    /// The imposed flow: its driven stress ([`ImposedFlow::driven_stress`]) makes `eta_r`.
    flow: ImposedFlow,
    /// With fixed particles: `walls.parquet` and the wall area `lx lz` (units of a^2).
    walls: Option<(TableWriter, f64)>,
    /// Over the whole run (this segment of it when resumed): dt-weighted stresslet sums,
    /// shear rate and weight.
    run_stresslets: StressletSums,
    run_rate: f64,
    run_weight: f64,
}

impl SeriesOutput {
    /// Open `series.parquet` in `files.dir` with the columns of the unit system `units`,
    /// a row due every `interval` of strain; `sim` is at the start.
    pub(crate) fn open(files: &RunFiles, sim: &Simulation, units: UnitSystem, interval: f64, start: Start<'_>) -> Result<Self, IoError> {
        let path = files.dir.join(FILE);
        let (table, next) = match start {
            Start::New => (TableWriter::create(&path, series_columns(units), &files.provenance, Some(units))?, files.span.start + interval),
            Start::Resume(c) => (
                TableWriter::resume(&path, series_columns(units), &files.provenance, Some(units), c.series_rows as usize)?,
                from_bits(c.next_series),
            ),
        };
        let walls = if sim.fixed().any() {
            let path = files.dir.join(WALLS_FILE);
            let columns = wall_columns(units);
            let table = match start {
                Start::New => TableWriter::create(&path, columns, &files.provenance, Some(units))?,
                Start::Resume(c) => TableWriter::resume(&path, columns, &files.provenance, Some(units), c.wall_rows as usize)?,
            };
            Some((table, sim.simbox().lx * sim.simbox().lz))
        } else {
            None
        };
        Ok(SeriesOutput {
            walls,
            table,
            schedule: StrainSchedule::new(interval, next),
            interval: IntervalAverage::new(),
            particles: sim.particles().len(),
            volume: sim.simbox().stress_volume(),
            flow: sim.balance().model().flow,
            run_stresslets: StressletSums::default(),
            run_rate: 0.0,
            run_weight: 0.0,
        })
    }

    /// The rheological functions of stresslet sums `s`, and the stress the rate works against.
    fn rheology(&self, s: &nalgebra::Matrix3<f64>) -> (Rheology, f64) {
        self.rheology_of_stress(&stress_from_stresslets(s, self.volume))
    }

    /// [`SeriesOutput::rheology`] of the stress `sigma` itself.
    fn rheology_of_stress(&self, sigma: &nalgebra::Matrix3<f64>) -> (Rheology, f64) {
        (Rheology::of(sigma), self.flow.driven_stress(sigma))
    }

    /// End the interval when its row is due at the strain of `sim`, or when `force` (a
    /// change of the protocol, the end of the run): write the row, start the next interval
    /// and return the row. `clock` gives the `wall_s` and `cpu_s` columns.
    pub(crate) fn end_interval(&mut self, sim: &Simulation, force: bool, clock: &Clock) -> Result<Option<SeriesRow>, IoError> {
        if !(self.schedule.reached(sim.strain()) || force) {
            return Ok(None);
        }
        let avg = &self.interval;
        let w = avg.weight;
        let mean = avg.stresslets.scaled(1.0 / w);
        let gamma_dot = avg.gamma_dot / w;
        let (parts, driven): (Vec<Rheology>, Vec<f64>) =
            [mean.hydro, mean.einstein, mean.contact, mean.dashpot, mean.repulsion, mean.brownian].iter().map(|m| self.rheology(m)).unzip();
        let sigma = stress_from_stresslets(&mean.total(), self.volume);
        let (all, all_driven) = self.rheology_of_stress(&sigma);
        let (n_plane, n_normal) = self.flow.inviscid_parts(&sigma);
        let normal = |k: usize| Split {
            total: [all.n1, all.n2, all.pressure][k],
            parts: normal_part_indices().map(|i| [parts[i].n1, parts[i].n2, parts[i].pressure][k]),
        };
        let per_particle = |x: f64| 2.0 * x / w / self.particles as f64;
        let row = SeriesRow {
            strain: sim.strain(),
            time: sim.time(),
            shear_rate: gamma_dot,
            stress: gamma_dot + all_driven,
            dt_min: avg.dt_min,
            dt_mean: w / avg.steps as f64,
            eta: Split { total: 1.0 + all_driven / gamma_dot, parts: std::array::from_fn(|k| driven[k] / gamma_dot) },
            n1: normal(0),
            n2: normal(1),
            pressure: normal(2),
            n_plane,
            n_normal,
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
            wall_s: clock.wall_seconds(),
            cpu_s: clock.cpu_seconds(),
        };
        self.table.push_row(&row.values())?;
        self.table.flush()?;
        if let Some((walls, area)) = &mut self.walls {
            for (g, f) in avg.fixed_forces.iter().enumerate() {
                let force = f / w;
                let traction = force * (6.0 * std::f64::consts::PI / *area);
                let wall =
                    WallRow { strain: row.strain, time: row.time, group: g as u32 + 1, force: force.into(), traction: traction.into() };
                walls.push_row(&wall.values())?;
            }
            walls.flush()?;
        }
        self.interval = IntervalAverage::new();
        self.schedule.advance_past(sim.strain());
        Ok(Some(row))
    }

    /// Mean relative viscosity over the run so far (dt weighted).
    pub(crate) fn mean_eta_r(&self) -> f64 {
        let mean = self.run_stresslets.scaled(1.0 / self.run_weight);
        1.0 + self.rheology(&mean.total()).1 / (self.run_rate / self.run_weight)
    }
}

impl Output for SeriesOutput {
    fn next_stop(&self) -> f64 {
        self.schedule.next()
    }

    fn after_step(&mut self, _sim: &Simulation, step: &StepReport) -> Result<(), IoError> {
        self.interval.add(&step.snapshot, step.dt);
        self.run_stresslets.add_scaled(&step.snapshot.stresslets, step.dt);
        self.run_rate += step.snapshot.gamma_dot * step.dt;
        self.run_weight += step.dt;
        Ok(())
    }

    fn save(&self, checkpoint: &mut Checkpoint) {
        checkpoint.next_series = bits(self.schedule.next());
        checkpoint.series_rows = (self.table.rows_written() + self.table.rows_buffered()) as u64;
        if let Some((walls, _)) = &self.walls {
            checkpoint.wall_rows = (walls.rows_written() + walls.rows_buffered()) as u64;
        }
    }

    fn on_trouble(&mut self, _sim: &Simulation) -> Result<(), IoError> {
        if let Some((walls, _)) = &mut self.walls {
            walls.flush()?;
        }
        self.table.flush()
    }

    fn finish(self: Box<Self>, _sim: &Simulation) -> Result<(), IoError> {
        if let Some((walls, _)) = self.walls {
            walls.finish()?;
        }
        self.table.finish().map(|_| ())
    }
}
