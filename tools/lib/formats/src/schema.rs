//! The schemas of the tables a shear run writes: the columns of `series.parquet` and
//! `interactions.parquet` with their units in each unit system, and the names of the files
//! in a run directory. Writers (the run loop) and readers (the analysis tools, tests) take
//! the names from here; `docs/formats.md` describes the meaning of each column.

use crate::units::UnitSystem;
use crate::Column;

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

/// The columns of `series.parquet` (names and units in the unit system `u`), shared with
/// readers and tests.
pub fn series_columns(u: UnitSystem) -> Vec<Column> {
    let s = u.stress_unit();
    let mut c = vec![
        Column::f64("strain", "1"),
        Column::f64("time", u.time_unit()),
        Column::f64("shear_rate", u.rate_unit()),
        Column::f64("stress", s),
        Column::f64("dt_min", u.time_unit()),
        Column::f64("dt_mean", u.time_unit()),
        Column::f64("eta_r", "eta0"),
    ];
    for part in STRESS_PARTS {
        c.push(Column::f64(format!("eta_{part}"), "eta0"));
    }
    for q in ["n1", "n2", "pressure"] {
        c.push(Column::f64(q, s));
        for part in STRESS_PARTS.iter().filter(|p| **p != "einstein") {
            c.push(Column::f64(format!("{q}_{part}"), s));
        }
    }
    c.extend([
        Column::f64("z", "contacts per particle"),
        Column::f64("z_frictional", "frictional contacts per particle"),
        Column::f64("z_sliding", "sliding contacts per particle"),
        Column::f64("max_stretch", "a"),
        Column::f64("kn", &format!("{}/a", u.force_unit())),
        Column::f64("kt", &format!("{}/a", u.force_unit())),
        Column::f64("min_gap", "mean radius of the pair"),
        Column::f64("max_overlap", "smaller radius of the pair"),
        Column::f64("interactions", "pairs"),
        Column::i64("steps", "1"),
        Column::i64("rebuilds", "1"),
        Column::f64("wall_s", "s"),
        Column::f64("cpu_s", "s"),
    ]);
    c
}

/// The columns of `interactions.parquet` (names and units in the unit system `u`).
pub fn interaction_columns(u: UnitSystem) -> Vec<Column> {
    let f = u.force_unit();
    vec![
        Column::i64("frame", "1"),
        Column::f64("strain", "1"),
        Column::u32("i", "1"),
        Column::u32("j", "1"),
        Column::f64("gap", "mean radius of the pair"),
        Column::f64("nx", "1"),
        Column::f64("ny", "1"),
        Column::f64("nz", "1"),
        Column::f64("f_lub_x", f),
        Column::f64("f_lub_y", f),
        Column::f64("f_lub_z", f),
        Column::f64("f_lub_normal", f),
        Column::f64("f_contact_normal", f),
        Column::f64("f_contact_tangential", f),
        Column::f64("f_repulsion", f),
        Column::u32("contact_state", "0 none, 1 frictionless, 2 sticking, 3 sliding"),
    ]
}
