//! Checkpoints of a shear run: the complete state needed to continue it exactly.
//!
//! One TOML file, `checkpoint.toml`, written atomically (temporary name, fsync,
//! rename) at series-row boundaries every `output.checkpoint_interval` of strain.
//! Floating-point state is stored as the IEEE-754 bit patterns (`u64`), so a resumed
//! run starts from exactly the same numbers. At each checkpoint the solver state is
//! reset (neighbour list rebuilt, Cholesky factor and CG warm start dropped) in the
//! run that continues as well as in a resumed one, which is what makes a resumed run
//! bit-for-bit identical to one never interrupted. A Brownian run also stores the position
//! of its random stream, so the resumed run draws the same forces.

use oobleck::contact::{ContactHistory, ContactState};
use oobleck::integrate::ResumeState;
use oobleck::step_limit::{StepLimit, StepLimitCounts};
use oobleck_formats::{write_atomically, IoError, SpeciesRow};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// File name of the checkpoint inside a run directory.
pub const CHECKPOINT_FILE: &str = "checkpoint.toml";

/// Everything a resumed run needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Format version of this file.
    pub format_version: u32,
    /// The scene of the run, TOML.
    pub scene: String,
    /// Strain of the run's start (packing strain) and target strain.
    pub start_strain: u64,
    pub target_strain: u64,
    /// Accumulated strain, time (1/gamma_dot), steps and neighbour-list rebuilds.
    pub strain: u64,
    pub time: u64,
    pub step: u64,
    pub rebuilds: u64,
    /// Next series and frame strains, frames and rows written so far.
    pub next_series: u64,
    pub next_frame: u64,
    pub next_checkpoint: u64,
    pub frames: u64,
    pub series_rows: u64,
    pub interaction_rows: u64,
    /// Box edges (units of a) and dimension.
    pub edges: [u64; 3],
    pub two_d: bool,
    /// Positions (x, y, z interleaved), radii, species.
    pub positions: Vec<u64>,
    pub radii: Vec<u64>,
    pub species: Vec<u32>,
    /// Species table of the packing: (radius, share asked, share achieved, count).
    pub species_table: Vec<(u64, u64, u64, u64)>,
    /// Provenance inputs of the run (path, sha256).
    pub inputs: Vec<(String, String)>,
    /// Contact histories of frictional or cohesive runs: pair (p, q), tangential stretch
    /// (x, y, z), rolling stretch (x, y, z) as bit patterns, state code (1, 2, 3).
    #[serde(default)]
    pub contacts: Vec<(u32, u32, [u64; 3], [u64; 3], u32)>,
    /// Spring stiffnesses (kn, kt) in use, as bit patterns (they differ from the scene's
    /// when `contact.adapt_strain` > 0).
    #[serde(default)]
    pub stiffness: Option<[u64; 2]>,
    /// Signed box strain (bits), when it differs from `strain` after a shear reversal.
    #[serde(default)]
    pub box_strain: Option<u64>,
    /// Position of the Brownian random stream (32-bit words from its start, decimal; a
    /// `u128` does not fit a TOML integer), when Brownian forces are on.
    #[serde(default)]
    pub brownian_stream: Option<String>,
    /// Each particle's index in the run's input packing (the run renumbers it;
    /// `PackingFile::source_index`), carried to `final.h5` of a resumed run.
    #[serde(default)]
    pub source_index: Option<Vec<u32>>,
    /// Each particle's image counts along the box's edge vectors (`Simulation::images`);
    /// absent in checkpoints written before they were tracked (then zero).
    #[serde(default)]
    pub images: Option<Vec<[i32; 3]>>,
    /// Under error control, the step the last error estimate proposed (bits, units of time;
    /// `Simulation::dt_proposal`), so that the continued run takes the steps the run would have.
    #[serde(default)]
    pub dt_proposal: Option<u64>,
    /// Steps rejected by the error control so far.
    #[serde(default)]
    pub rejected: u64,
    /// Steps so far by the rule that set them (names of `oobleck::step_limit::StepLimit`);
    /// absent in checkpoints written before they were counted (then they count from the resume).
    #[serde(default)]
    pub step_limits: BTreeMap<String, u64>,
    /// What set `dt_proposal` (a `StepLimit` name).
    #[serde(default)]
    pub proposal_limit: Option<String>,
    /// The run's provenance `phi_nominal` (bits; `Provenance::phi_nominal`), carried to the
    /// outputs of a resumed run; absent when unknown or in checkpoints written before it was.
    #[serde(default)]
    pub phi_nominal: Option<u64>,
    /// Each particle's fixed group (0 mobile; `Simulation::set_fixed_groups`), when some are fixed.
    #[serde(default)]
    pub fixed_group: Option<Vec<u32>>,
    /// Rows of `walls.parquet` written so far (runs with fixed particles).
    #[serde(default)]
    pub wall_rows: u64,
}

/// Encode contact histories for a checkpoint.
pub fn encode_contacts(kept: &[((u32, u32), ContactHistory)]) -> Vec<(u32, u32, [u64; 3], [u64; 3], u32)> {
    let v = |x: &Vec3| [bits(x.x), bits(x.y), bits(x.z)];
    kept.iter().map(|((p, q), h)| (*p, *q, v(&h.stretch), v(&h.roll), h.state.code())).collect()
}

/// Decode the contact histories of a checkpoint.
pub fn decode_contacts(c: &[(u32, u32, [u64; 3], [u64; 3], u32)]) -> Result<Vec<((u32, u32), ContactHistory)>, String> {
    let v = |b: &[u64; 3]| Vec3::new(from_bits(b[0]), from_bits(b[1]), from_bits(b[2]));
    c.iter()
        .map(|(p, q, t, r, code)| {
            let state = match code {
                1 => ContactState::Frictionless,
                2 => ContactState::Sticking,
                3 => ContactState::Sliding,
                other => return Err(format!("contact ({p}, {q}) has state code {other}; allowed 1, 2, 3")),
            };
            Ok(((*p, *q), ContactHistory { stretch: v(t), roll: v(r), state }))
        })
        .collect()
}

/// Encode the counts of the step rules for a checkpoint (the rules that set some step).
pub fn encode_step_limits(counts: &StepLimitCounts) -> BTreeMap<String, u64> {
    counts.nonzero().map(|(l, n)| (l.name().to_string(), n)).collect()
}

/// Decode the counts of the step rules of a checkpoint.
pub fn decode_step_limits(counts: &BTreeMap<String, u64>) -> Result<StepLimitCounts, String> {
    let mut c = StepLimitCounts::default();
    for (name, &n) in counts {
        c.set(decode_step_limit("step_limits", name)?, n);
    }
    Ok(c)
}

/// The step rule named `name` in the checkpoint's `field`.
fn decode_step_limit(field: &str, name: &str) -> Result<StepLimit, String> {
    StepLimit::from_name(name).ok_or_else(|| {
        let allowed: Vec<_> = StepLimit::ALL.iter().map(|l| l.name()).collect();
        format!("{CHECKPOINT_FILE}: {field}: {name:?} is not a step rule; allowed: {}", allowed.join(", "))
    })
}

/// Bit pattern of an f64.
#[inline]
pub fn bits(x: f64) -> u64 {
    x.to_bits()
}

/// f64 from its bit pattern.
#[inline]
pub fn from_bits(b: u64) -> f64 {
    f64::from_bits(b)
}

impl Checkpoint {
    /// The box of the checkpoint at its strain.
    pub fn simbox(&self) -> SimBox {
        let [lx, ly, lz] = self.edges.map(from_bits);
        let mut b = if self.two_d { SimBox::new_2d(lx, ly, lz) } else { SimBox::new_3d(lx, ly, lz) };
        b.set_strain(from_bits(self.strain));
        b
    }

    /// The particles of the checkpoint.
    pub fn particles(&self) -> Particles {
        let position = self.positions.chunks(3).map(|c| Vec3::new(from_bits(c[0]), from_bits(c[1]), from_bits(c[2]))).collect();
        Particles { position, radius: self.radii.iter().map(|&b| from_bits(b)).collect(), species: self.species.clone() }
    }

    /// The run's state beyond box and particles, for [`oobleck::integrate::Simulation::resume`].
    pub fn resume_state(&self) -> Result<ResumeState, String> {
        let brownian_stream = match &self.brownian_stream {
            Some(pos) => Some(pos.parse::<u128>().map_err(|e| format!("brownian_stream = {pos:?}: {e}"))?),
            None => None,
        };
        Ok(ResumeState {
            strain: from_bits(self.strain),
            time: from_bits(self.time),
            step: self.step,
            rebuilds: self.rebuilds,
            box_strain: self.box_strain.map(from_bits),
            stiffness: self.stiffness.map(|[kn, kt]| (from_bits(kn), from_bits(kt))),
            contacts: decode_contacts(&self.contacts)?,
            brownian_stream,
            images: self.images.clone(),
            dt_proposal: self.dt_proposal.map(from_bits),
            rejected: self.rejected,
            step_limits: decode_step_limits(&self.step_limits)?,
            proposal_limit: self.proposal_limit.as_deref().map(|name| decode_step_limit("proposal_limit", name)).transpose()?,
            fixed_group: self.fixed_group.clone(),
        })
    }

    /// What a resume from this checkpoint of the run in `dir` should warn of, one line each:
    /// a checkpoint without particle images (written before they were tracked) restarts them
    /// at zero, so the unwrapped positions of the rest of the run are off by whole boxes.
    pub fn resume_warnings(&self, dir: &Path) -> Vec<String> {
        let mut w = Vec::new();
        if self.images.is_none() {
            w.push(format!(
                "{}: no particle images (a checkpoint written before they were tracked): the unwrapped images \
                 (particles/image) of this run restart at zero at strain {}",
                dir.join(CHECKPOINT_FILE).display(),
                from_bits(self.strain)
            ));
        }
        w
    }

    /// The packing's species table.
    pub fn species_rows(&self) -> Vec<SpeciesRow> {
        self.species_table
            .iter()
            .map(|&(r, a, b, c)| SpeciesRow {
                radius: from_bits(r),
                share_asked: from_bits(a),
                share_achieved: from_bits(b),
                count: c as usize,
            })
            .collect()
    }

    /// Encode positions, radii and species.
    pub fn encode_particles(p: &Particles, simbox: &SimBox) -> (Vec<u64>, Vec<u64>, [u64; 3], bool) {
        let pos = p.position.iter().flat_map(|x| [bits(x.x), bits(x.y), bits(x.z)]).collect();
        let rad = p.radius.iter().map(|&a| bits(a)).collect();
        (pos, rad, [bits(simbox.lx), bits(simbox.ly), bits(simbox.lz)], simbox.dim == Dim::Two)
    }

    /// Write atomically to `dir/checkpoint.toml`.
    pub fn write(&self, dir: &Path) -> Result<(), IoError> {
        let path = dir.join(CHECKPOINT_FILE);
        let text = toml::to_string(self).map_err(|e| IoError::Invalid {
            file: path.clone(),
            object: "checkpoint".into(),
            reason: e.to_string(),
        })?;
        write_atomically(&path, |tmp| {
            use std::io::Write;
            let mut f = std::fs::File::create(tmp).map_err(|e| IoError::io(tmp, e))?;
            f.write_all(text.as_bytes()).map_err(|e| IoError::io(tmp, e))?;
            f.sync_all().map_err(|e| IoError::io(tmp, e))
        })
    }

    /// Read `dir/checkpoint.toml`.
    pub fn read(dir: &Path) -> Result<Checkpoint, IoError> {
        let path = dir.join(CHECKPOINT_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| IoError::io(&path, e))?;
        let c: Checkpoint = toml::from_str(&text).map_err(|e| IoError::Invalid {
            file: path.clone(),
            object: "checkpoint".into(),
            reason: e.to_string(),
        })?;
        let n = c.radii.len();
        if c.positions.len() != 3 * n || c.species.len() != n {
            return Err(IoError::Invalid {
                file: path,
                object: "positions/radii/species".into(),
                reason: format!("lengths {} / {} / {} do not match", c.positions.len(), n, c.species.len()),
            });
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The counts of the step rules survive a checkpoint's TOML, and a name that is not a
    /// rule is refused with the names allowed.
    #[test]
    fn step_limit_counts_round_trip_through_toml() {
        let mut c = StepLimitCounts::default();
        for (l, n) in [(StepLimit::ErrorContacts, 7), (StepLimit::Springs, 3), (StepLimit::Landing, 1)] {
            for _ in 0..n {
                c.count(l);
            }
        }
        #[derive(Serialize, Deserialize)]
        struct Holder {
            step_limits: BTreeMap<String, u64>,
        }
        let text = toml::to_string(&Holder { step_limits: encode_step_limits(&c) }).unwrap();
        let back: Holder = toml::from_str(&text).unwrap();
        assert_eq!(decode_step_limits(&back.step_limits).unwrap(), c, "{text}");
        let bad = BTreeMap::from([("error".to_string(), 2)]);
        let e = decode_step_limits(&bad).unwrap_err();
        assert!(e.contains(CHECKPOINT_FILE) && e.contains("step_limits") && e.contains("\"error\""), "{e}");
        assert!(e.contains("error_contacts") && e.contains("dt_max"), "the allowed names: {e}");
    }
}
