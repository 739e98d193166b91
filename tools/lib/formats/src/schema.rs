//! The schemas of the tables a shear run writes: the columns of `series.parquet` and
//! `interactions.parquet` with their units in each unit system, and the names of the files
//! in a run directory. Writers (the run loop) and readers (the analysis tools, tests) take
//! the names from here; `docs/formats.md` describes the meaning of each column.

use crate::units::UnitSystem;
use crate::{Column, Value};

/// The files and directories a run writes into its output directory.
pub const RUN_OUTPUTS: [&str; 8] = [
    "final.h5",
    "checkpoint.toml",
    "last_good.h5",
    "series.parquet",
    "series.parts",
    "frames.h5",
    "interactions.parquet",
    "interactions.parts",
];

/// Origins of the particle stress, in the order of the `eta_*` and `*_<part>` columns.
pub const STRESS_PARTS: [&str; 6] = ["hydro", "einstein", "contact", "dashpot", "repulsion", "brownian"];

/// The origins that carry normal stresses and pressure: all but the Einstein stresslet,
/// which is traceless and has no normal-stress differences (`n1_*`, `n2_*`, `pressure_*`).
pub const NORMAL_STRESS_PARTS: [&str; 5] = ["hydro", "contact", "dashpot", "repulsion", "brownian"];

/// A rheological function with its split by origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Split<const K: usize> {
    /// The total.
    pub total: f64,
    /// By origin, in the order of [`STRESS_PARTS`] (K = 6) or [`NORMAL_STRESS_PARTS`] (K = 5).
    pub parts: [f64; K],
}

impl<const K: usize> Default for Split<K> {
    fn default() -> Self {
        Split { total: 0.0, parts: [0.0; K] }
    }
}

/// The index in [`STRESS_PARTS`] of each of [`NORMAL_STRESS_PARTS`].
pub fn normal_part_indices() -> [usize; 5] {
    NORMAL_STRESS_PARTS.map(|name| STRESS_PARTS.iter().position(|p| *p == name).expect("every normal-stress part is a stress part"))
}

/// One row of `series.parquet`: the averages of one output interval (weights dt).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SeriesRow {
    /// Accumulated strain at the end of the interval.
    pub strain: f64,
    /// Time at the end of the interval.
    pub time: f64,
    /// Mean shear rate.
    pub shear_rate: f64,
    /// Mean shear stress (solvent and particles).
    pub stress: f64,
    /// Smallest and mean step of the interval.
    pub dt_min: f64,
    pub dt_mean: f64,
    /// Relative viscosity (`eta_r`, total incl. solvent) and its particle parts
    /// (`eta_<part>`).
    pub eta: Split<6>,
    /// First and second normal-stress differences and the particle pressure, with parts.
    pub n1: Split<5>,
    pub n2: Split<5>,
    pub pressure: Split<5>,
    /// Contacts, frictional contacts and sliding contacts per particle.
    pub z: f64,
    pub z_frictional: f64,
    pub z_sliding: f64,
    /// Largest tangential stretch of the interval.
    pub max_stretch: f64,
    /// Spring stiffnesses in use.
    pub kn: f64,
    pub kt: f64,
    /// Smallest gap and largest overlap of the interval.
    pub min_gap: f64,
    pub max_overlap: f64,
    /// Mean number of listed interacting pairs.
    pub interactions: f64,
    /// Steps and neighbour-list rebuilds so far.
    pub steps: i64,
    pub rebuilds: i64,
    /// Wall-clock and CPU seconds so far.
    pub wall_s: f64,
    pub cpu_s: f64,
}

impl SeriesRow {
    /// The columns of the row in table order, each with its value: the one place where
    /// both are stated (units in the unit system `u`).
    pub fn fields(&self, u: UnitSystem) -> Vec<(Column, Value)> {
        let s = u.stress_unit();
        let f = |c: Column, v: f64| (c, Value::F64(v));
        let mut c = vec![
            f(Column::f64("strain", "1"), self.strain),
            f(Column::f64("time", u.time_unit()), self.time),
            f(Column::f64("shear_rate", u.rate_unit()), self.shear_rate),
            f(Column::f64("stress", s), self.stress),
            f(Column::f64("dt_min", u.time_unit()), self.dt_min),
            f(Column::f64("dt_mean", u.time_unit()), self.dt_mean),
            f(Column::f64("eta_r", "eta0"), self.eta.total),
        ];
        for (part, v) in STRESS_PARTS.iter().zip(self.eta.parts) {
            c.push(f(Column::f64(format!("eta_{part}"), "eta0"), v));
        }
        for (q, split) in [("n1", &self.n1), ("n2", &self.n2), ("pressure", &self.pressure)] {
            c.push(f(Column::f64(q, s), split.total));
            for (part, v) in NORMAL_STRESS_PARTS.iter().zip(split.parts) {
                c.push(f(Column::f64(format!("{q}_{part}"), s), v));
            }
        }
        let stiffness = format!("{}/a", u.force_unit());
        c.extend([
            f(Column::f64("z", "contacts per particle"), self.z),
            f(Column::f64("z_frictional", "frictional contacts per particle"), self.z_frictional),
            f(Column::f64("z_sliding", "sliding contacts per particle"), self.z_sliding),
            f(Column::f64("max_stretch", "a"), self.max_stretch),
            f(Column::f64("kn", &stiffness), self.kn),
            f(Column::f64("kt", &stiffness), self.kt),
            f(Column::f64("min_gap", "mean radius of the pair"), self.min_gap),
            f(Column::f64("max_overlap", "smaller radius of the pair"), self.max_overlap),
            f(Column::f64("interactions", "pairs"), self.interactions),
            (Column::i64("steps", "1"), Value::I64(self.steps)),
            (Column::i64("rebuilds", "1"), Value::I64(self.rebuilds)),
            f(Column::f64("wall_s", "s"), self.wall_s),
            f(Column::f64("cpu_s", "s"), self.cpu_s),
        ]);
        c
    }

    /// The values in table order.
    pub fn values(&self) -> Vec<Value> {
        self.fields(UnitSystem::Rate).into_iter().map(|(_, v)| v).collect()
    }
}

/// The columns of `series.parquet` (names and units in the unit system `u`), shared with
/// readers and tests.
pub fn series_columns(u: UnitSystem) -> Vec<Column> {
    SeriesRow::default().fields(u).into_iter().map(|(c, _)| c).collect()
}

/// One row of `interactions.parquet`: one listed pair at one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct InteractionRow {
    /// Frame index and its strain.
    pub frame: i64,
    pub strain: f64,
    /// The pair (run numbering), i < j.
    pub i: u32,
    pub j: u32,
    /// Surface gap, units of the pair's mean radius.
    pub gap: f64,
    /// Unit vector from i to j (minimum image).
    pub normal: [f64; 3],
    /// Lubrication force on i, and its component along the normal.
    pub f_lub: [f64; 3],
    pub f_lub_normal: f64,
    /// Contact force on j: normal component and magnitude of the tangential part.
    pub f_contact_normal: f64,
    pub f_contact_tangential: f64,
    /// Repulsive force magnitude.
    pub f_repulsion: f64,
    /// 0 none, 1 frictionless, 2 sticking, 3 sliding.
    pub contact_state: u32,
}

impl InteractionRow {
    /// The columns of the row in table order, each with its value (units in `u`).
    pub fn fields(&self, u: UnitSystem) -> Vec<(Column, Value)> {
        let force = u.force_unit();
        let f = |c: Column, v: f64| (c, Value::F64(v));
        vec![
            (Column::i64("frame", "1"), Value::I64(self.frame)),
            f(Column::f64("strain", "1"), self.strain),
            (Column::u32("i", "1"), Value::U32(self.i)),
            (Column::u32("j", "1"), Value::U32(self.j)),
            f(Column::f64("gap", "mean radius of the pair"), self.gap),
            f(Column::f64("nx", "1"), self.normal[0]),
            f(Column::f64("ny", "1"), self.normal[1]),
            f(Column::f64("nz", "1"), self.normal[2]),
            f(Column::f64("f_lub_x", force), self.f_lub[0]),
            f(Column::f64("f_lub_y", force), self.f_lub[1]),
            f(Column::f64("f_lub_z", force), self.f_lub[2]),
            f(Column::f64("f_lub_normal", force), self.f_lub_normal),
            f(Column::f64("f_contact_normal", force), self.f_contact_normal),
            f(Column::f64("f_contact_tangential", force), self.f_contact_tangential),
            f(Column::f64("f_repulsion", force), self.f_repulsion),
            (Column::u32("contact_state", "0 none, 1 frictionless, 2 sticking, 3 sliding"), Value::U32(self.contact_state)),
        ]
    }

    /// The values in table order.
    pub fn values(&self) -> Vec<Value> {
        self.fields(UnitSystem::Rate).into_iter().map(|(_, v)| v).collect()
    }
}

/// The columns of `interactions.parquet` (names and units in the unit system `u`).
pub fn interaction_columns(u: UnitSystem) -> Vec<Column> {
    InteractionRow::default().fields(u).into_iter().map(|(c, _)| c).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every column name appears once, and each value lands in the column of its name: a
    /// row whose every field holds a distinct number is read back by name.
    #[test]
    fn series_columns_carry_their_own_values() {
        let mut row = SeriesRow::default();
        row.eta.parts = [11.0, 12.0, 13.0, 14.0, 15.0, 16.0];
        row.n1 = Split { total: 20.0, parts: [21.0, 22.0, 23.0, 24.0, 25.0] };
        row.pressure.parts[1] = 42.0;
        row.kt = 7.0;
        row.steps = 99;
        let fields = row.fields(UnitSystem::CriticalLoad);
        let mut names: Vec<&str> = fields.iter().map(|(c, _)| c.name.as_str()).collect();
        let value = |name: &str| fields.iter().find(|(c, _)| c.name == name).map(|(_, v)| v.clone()).unwrap();
        assert_eq!(value("eta_einstein"), Value::F64(12.0));
        assert_eq!(value("eta_brownian"), Value::F64(16.0));
        assert_eq!(value("n1"), Value::F64(20.0));
        assert_eq!(value("n1_hydro"), Value::F64(21.0));
        assert_eq!(value("n1_contact"), Value::F64(22.0));
        assert_eq!(value("pressure_contact"), Value::F64(42.0));
        assert_eq!(value("kt"), Value::F64(7.0));
        assert_eq!(value("steps"), Value::I64(99));
        assert_eq!(fields.iter().find(|(c, _)| c.name == "kn").unwrap().0.unit, "F_CL/a");
        let n = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), n, "column names are distinct");
        assert_eq!(normal_part_indices().map(|i| STRESS_PARTS[i]), NORMAL_STRESS_PARTS);
    }
}
