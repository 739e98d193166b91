//! `frames.h5`: snapshots of a run appended frame by frame, H5MD 1.1 time series
//! (conventions in [`crate::h5md`]).
//!
//! ```text
//! /h5md ...                                   as in packing files
//! /particles/all/box                          @dimension = 3, @boundary
//! /particles/all/box/edges/{step,time,value}  value f64 (F, 3, 3): rows (lx, 0, 0), (le_offset, ly, 0), (0, 0, lz), units of a
//! /particles/all/position/{step,time,value}   value f64 (F, N, 3), units of a
//! /particles/all/velocity/{step,time,value}   value f64 (F, N, 3), units of a per time unit
//! /particles/all/angular_velocity/{...}       value f64 (F, N, 3), per time unit (only with rotations)
//! /particles/all/image/{step,time,value}      value i32 (F, N, 3): image counts along the edge vectors, so that
//!                                             position + image . edges is the unwrapped position
//! /particles/all/radius, species              f64 / u32 (N,), time-independent
//! /particles/all/id                           u32 (N,): each particle's index in the run's
//!                                             input packing (oobleck-shear renumbers)
//! /observables/strain/{step,time,value}       value f64 (F,), dimensionless
//! /parameters                                 @oobleck_format = "frames", @format_version = 2,
//!                                             @dim, @units, @unit_system, @complete = 0 | 1
//! /parameters/provenance                      string attributes oobleck.*
//! ```
//!
//! `step` is i64 (F,), `time` f64 (F,) in the time unit of the run's unit system
//! (`@units`; each dataset's unit is in its `oobleck_unit` attribute). Every element's
//! `step` and `time` are hard links to those of `position`, as H5MD recommends for data
//! sampled together. The frame axis is unlimited and chunked one frame per chunk. The file
//! is flushed after every frame, so a killed run leaves a readable file with the frames up
//! to the last completed append; `@complete` becomes 1 only at [`FramesWriter::finish`].

use std::path::Path;

use hdf5::{Dataset, Extent, File, Group, SimpleExtents};

use crate::h5md::{self, UNIT_ATTR};
use crate::h5util::{put_dataset, put_str, set, H5Ctx};
use crate::provenance::Provenance;
use crate::units::UnitSystem;
use crate::{write_atomically, IoError};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};

/// The shape of one frame of a series.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum FrameShape {
    /// One 3-vector per particle, `(N, 3)`.
    PerParticle,
    /// The box's edge vectors, `(3, 3)`.
    EdgeVectors,
    /// The box's edge lengths, `(3,)` (format version 1).
    EdgeLengths,
    /// One number, `()`.
    Scalar,
}

/// What a series holds, which fixes its unit in each unit system.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Quantity {
    Length,
    Velocity,
    AngularVelocity,
    Dimensionless,
    /// Whole periodic images (integers).
    ImageCount,
}

impl Quantity {
    /// The unit of the quantity in unit system `u`.
    pub fn unit(self, u: UnitSystem) -> String {
        match self {
            Quantity::Length => "a".to_string(),
            Quantity::Velocity => u.velocity_unit(),
            Quantity::AngularVelocity => u.rate_unit().to_string(),
            Quantity::Dimensionless | Quantity::ImageCount => "1".to_string(),
        }
    }
}

/// One time series of the file: an H5MD element with `step`, `time` and `value`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SeriesSpec {
    /// HDF5 path of the element group.
    pub path: &'static str,
    /// Shape of one frame of `value`.
    pub shape: FrameShape,
    /// What `value` holds.
    pub quantity: Quantity,
}

impl SeriesSpec {
    /// Shape of one frame of `value` for `n` particles.
    pub fn inner_shape(&self, n: usize) -> Vec<usize> {
        match self.shape {
            FrameShape::PerParticle => vec![n, 3],
            FrameShape::EdgeVectors => vec![3, 3],
            FrameShape::EdgeLengths => vec![3],
            FrameShape::Scalar => vec![],
        }
    }
}

/// Path of the position series, which owns the `step` and `time` that every series links to
/// (and whose length defines the frame count).
pub(crate) const POSITION: &str = "/particles/all/position";
pub(crate) const VELOCITY: &str = "/particles/all/velocity";
pub(crate) const ANGULAR_VELOCITY: &str = "/particles/all/angular_velocity";
pub(crate) const IMAGE: &str = "/particles/all/image";
pub(crate) const EDGES: &str = "/particles/all/box/edges";
pub(crate) const STRAIN: &str = "/observables/strain";

/// The series of a file, in a fixed order, `position` first.
pub(crate) fn series_specs(has_rotation: bool) -> Vec<SeriesSpec> {
    let pp = |path, quantity| SeriesSpec { path, shape: FrameShape::PerParticle, quantity };
    let mut v = vec![pp(POSITION, Quantity::Length), pp(VELOCITY, Quantity::Velocity)];
    if has_rotation {
        v.push(pp(ANGULAR_VELOCITY, Quantity::AngularVelocity));
    }
    v.push(pp(IMAGE, Quantity::ImageCount));
    v.push(SeriesSpec { path: EDGES, shape: FrameShape::EdgeVectors, quantity: Quantity::Length });
    v.push(SeriesSpec { path: STRAIN, shape: FrameShape::Scalar, quantity: Quantity::Dimensionless });
    v
}

/// One snapshot to append.
#[derive(Clone, Copy, Debug)]
pub struct FrameRef<'a> {
    /// Integration step number.
    pub step: u64,
    /// Time, in the time unit of the file's unit system.
    pub time: f64,
    /// Accumulated shear strain (dimensionless).
    pub strain: f64,
    /// The box: its edges and Lees-Edwards offset (units of a) are recorded.
    pub simbox: &'a SimBox,
    /// Sphere centres, units of a, one per particle.
    pub positions: &'a [Vec3],
    /// Sphere velocities, units of a per time unit.
    pub velocities: &'a [Vec3],
    /// Angular velocities, per time unit; required exactly when the file has rotations.
    pub angular_velocities: Option<&'a [Vec3]>,
    /// Image counts `[n_x, n_y, n_z]` along the box's edge vectors (`position + n_x (lx, 0, 0)
    /// + n_y (le_offset, ly, 0) + n_z (0, 0, lz)` is the unwrapped position), one per particle.
    pub images: &'a [[i32; 3]],
}

/// The open `value` dataset of one series.
struct Series {
    spec: SeriesSpec,
    value: Dataset,
}

/// Appends frames to a `frames.h5` file.
pub struct FramesWriter {
    ctx: H5Ctx,
    file: File,
    params: Group,
    n: usize,
    dim: Dim,
    has_rotation: bool,
    frames: usize,
    /// `position/step` and `position/time`, which every series links to.
    step: Dataset,
    time: Dataset,
    series: Vec<Series>,
}

impl FramesWriter {
    /// Create (or replace) `path` for the particles' radii and species (positions are
    /// not stored until the first [`append`](Self::append)), with times and velocities in
    /// unit system `units`. Every particle's `id` is its index until
    /// [`set_source_index`](Self::set_source_index) says otherwise. The empty skeleton is
    /// written atomically, so the file under `path` is always a valid frames file.
    pub fn create(
        path: &Path,
        particles: &Particles,
        dim: Dim,
        has_rotation: bool,
        units: UnitSystem,
        provenance: &Provenance,
    ) -> Result<Self, IoError> {
        let ctx = H5Ctx::new(path);
        let n = particles.radius.len();
        if n == 0 {
            return Err(ctx.invalid("/particles/all/radius", "a frames file needs at least one particle"));
        }
        if particles.species.len() != n {
            return Err(ctx.shape_err("/particles/all/species", &format!("({n},)"), &[particles.species.len()]));
        }
        if let Some(i) = particles.radius.iter().position(|a| !(a.is_finite() && *a > 0.0)) {
            let reason = format!("particle {i} has radius {}, not a positive number", particles.radius[i]);
            return Err(ctx.invalid("/particles/all/radius", reason));
        }
        write_atomically(path, |tmp| {
            let file = H5Ctx::create_unlocked(tmp).map_err(ctx.h5("/"))?;
            h5md::write_header(&file, &provenance.version).map_err(ctx.h5("/h5md"))?;
            h5md::write_box_group(&file, dim).map_err(ctx.h5(h5md::BOX))?;
            file.create_group("observables").map_err(ctx.h5("/observables"))?;
            let all = file.group("/particles/all").map_err(ctx.h5("/particles/all"))?;
            put_dataset(&all, "radius", &[n], &particles.radius, Some("a")).map_err(ctx.h5("/particles/all/radius"))?;
            put_dataset(&all, "species", &[n], &particles.species, None).map_err(ctx.h5("/particles/all/species"))?;
            let identity: Vec<u32> = (0..n as u32).collect();
            h5md::write_id(&ctx, &file, &identity)?;
            for spec in series_specs(has_rotation) {
                create_series(&file, &spec, n, units).map_err(ctx.h5(spec.path))?;
            }
            let p = h5md::write_parameters(&file, "frames", dim, Some(units), provenance).map_err(ctx.h5(h5md::PARAMETERS))?;
            set::<i32>(&p, "complete", 0).map_err(ctx.h5("/parameters@complete"))?;
            file.close().map_err(ctx.h5("/"))
        })?;
        Self::open_append(path)
    }

    /// Reopen an existing frames file to append more frames (after a resume).
    ///
    /// A run killed in the middle of an append can leave some series one frame
    /// longer than others; they are all cut to the shortest. `@complete` is reset to 0.
    pub fn open_append(path: &Path) -> Result<Self, IoError> {
        let ctx = H5Ctx::new(path);
        let file = ctx.open_rw()?;
        let h5md::Header { params, version } = h5md::check_header(&ctx, &file, "frames")?;
        if version != h5md::FORMAT_VERSION as i64 {
            return Err(ctx.invalid(
                "/parameters@format_version",
                format!("version {version}: a run can only append to frames of version {} (start it again)", h5md::FORMAT_VERSION),
            ));
        }
        let dim = h5md::read_dim(&ctx, &file, &params)?;
        let radius = ctx.dataset(&file, "/particles/all/radius")?;
        let n = radius.shape().first().copied().unwrap_or(0);
        let has_rotation = H5Ctx::exists(&file, ANGULAR_VELOCITY);
        let step = ctx.dataset(&file, &format!("{POSITION}/step"))?;
        let time = ctx.dataset(&file, &format!("{POSITION}/time"))?;
        let mut series = Vec::new();
        for spec in series_specs(has_rotation) {
            let value = ctx.dataset(&file, &format!("{}/value", spec.path))?;
            check_series_shapes(&ctx, &spec, n, &step, &time, &value)?;
            series.push(Series { spec, value });
        }
        let frames = [&step, &time].into_iter().chain(series.iter().map(|s| &s.value)).map(frame_count).min().unwrap_or(0);
        let w = FramesWriter { ctx, file, params, n, dim, has_rotation, frames, step, time, series };
        w.resize_all(frames)?;
        set::<i32>(&w.params, "complete", 0).map_err(w.ctx.h5("/parameters@complete"))?;
        w.flush()?;
        Ok(w)
    }

    /// Record for each particle its index in the input it was renumbered from (its H5MD
    /// `id`, `/particles/all/id`).
    pub fn set_source_index(&mut self, source: &[u32]) -> Result<(), IoError> {
        self.ctx.check_source_index(h5md::ID, source, self.n)?;
        let id = self.ctx.dataset(&self.file, h5md::ID)?;
        id.write_raw(source).map_err(self.ctx.h5(h5md::ID))?;
        self.flush()
    }

    /// Number of frames in the file.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Number of particles.
    pub fn n_particles(&self) -> usize {
        self.n
    }

    /// True when the file stores angular velocities.
    pub fn has_rotation(&self) -> bool {
        self.has_rotation
    }

    /// Step numbers of the frames in the file.
    pub fn steps(&self) -> Result<Vec<u64>, IoError> {
        let path = format!("{POSITION}/step");
        let s: Vec<i64> = self.ctx.read_rows(&self.step, &path, self.frames)?;
        Ok(s.into_iter().map(|v| v.max(0) as u64).collect())
    }

    /// Keep only the first `frames` frames (e.g. those up to the checkpoint a run resumes from).
    pub fn truncate_to(&mut self, frames: usize) -> Result<(), IoError> {
        if frames > self.frames {
            return Err(self.ctx.invalid(POSITION, format!("cannot truncate to {frames} frames: the file has only {}", self.frames)));
        }
        self.resize_all(frames)?;
        self.frames = frames;
        self.flush()
    }

    /// Keep only the frames whose step is at most `step`; returns the number kept.
    pub fn truncate_after_step(&mut self, step: u64) -> Result<usize, IoError> {
        let keep = self.steps()?.iter().take_while(|&&s| s <= step).count();
        self.truncate_to(keep)?;
        Ok(keep)
    }

    /// Append one frame and flush the file.
    pub fn append(&mut self, frame: &FrameRef) -> Result<(), IoError> {
        let ctx = &self.ctx;
        if frame.images.len() != self.n {
            return Err(ctx.shape_err(&format!("{IMAGE}/value"), &format!("({}, 3) per frame", self.n), &[frame.images.len(), 3]));
        }
        for (name, v) in [(POSITION, Some(frame.positions)), (VELOCITY, Some(frame.velocities))]
            .into_iter()
            .chain([(ANGULAR_VELOCITY, frame.angular_velocities)])
        {
            match v {
                Some(v) if v.len() != self.n => {
                    return Err(ctx.shape_err(&format!("{name}/value"), &format!("({}, 3) per frame", self.n), &[v.len(), 3]))
                }
                Some(_) if name == ANGULAR_VELOCITY && !self.has_rotation => {
                    return Err(ctx.invalid(ANGULAR_VELOCITY, "the file was created without rotations"))
                }
                None if self.has_rotation => {
                    return Err(ctx.invalid(ANGULAR_VELOCITY, "the file has rotations: angular velocities are required"))
                }
                _ => {}
            }
        }
        if frame.simbox.dim != self.dim {
            return Err(ctx.invalid("/parameters@dim", "the frame's box dimension differs from the file's"));
        }
        let step =
            i64::try_from(frame.step).map_err(|_| ctx.invalid(&format!("{POSITION}/step"), format!("step {} exceeds i64", frame.step)))?;
        let b = frame.simbox;
        let k = self.frames;
        self.resize_all(k + 1)?;
        self.step.write_slice(&[step][..], k..k + 1).map_err(ctx.h5(&format!("{POSITION}/step")))?;
        self.time.write_slice(&[frame.time][..], k..k + 1).map_err(ctx.h5(&format!("{POSITION}/time")))?;
        for s in &self.series {
            let err = ctx.h5(s.spec.path);
            let vectors = match s.spec.path {
                POSITION => Some(frame.positions),
                VELOCITY => Some(frame.velocities),
                ANGULAR_VELOCITY => frame.angular_velocities,
                _ => None,
            };
            match (vectors, s.spec.path) {
                (Some(v), _) => {
                    let rows: Vec<[f64; 3]> = v.iter().map(|r| [r.x, r.y, r.z]).collect();
                    s.value.write_slice::<&[[f64; 3]], f64, _, _>(&rows[..], (k, .., ..)).map_err(&err)?;
                }
                (None, IMAGE) => s.value.write_slice::<&[[i32; 3]], i32, _, _>(frame.images, (k, .., ..)).map_err(&err)?,
                (None, EDGES) => {
                    let e = h5md::edge_vectors(b);
                    let rows = [[e[0], e[1], e[2]], [e[3], e[4], e[5]], [e[6], e[7], e[8]]];
                    s.value.write_slice::<&[[f64; 3]], f64, _, _>(&rows[..], (k, .., ..)).map_err(&err)?
                }
                (None, _) => s.value.write_slice(&[frame.strain][..], k..k + 1).map_err(&err)?,
            }
        }
        self.frames = k + 1;
        self.flush()
    }

    /// Mark the file complete (`/parameters@complete = 1`), flush and close it.
    pub fn finish(self) -> Result<(), IoError> {
        set::<i32>(&self.params, "complete", 1).map_err(self.ctx.h5("/parameters@complete"))?;
        self.flush()?;
        let FramesWriter { ctx, file, params, step, time, series, .. } = self;
        drop(series);
        drop((step, time));
        drop(params);
        file.close().map_err(ctx.h5("/"))
    }

    /// Push everything written so far to the operating system (H5Fflush).
    pub fn flush(&self) -> Result<(), IoError> {
        self.file.flush().map_err(self.ctx.h5("/"))
    }

    fn resize_all(&self, frames: usize) -> Result<(), IoError> {
        self.step.resize(frames).map_err(self.ctx.h5(&format!("{POSITION}/step")))?;
        self.time.resize(frames).map_err(self.ctx.h5(&format!("{POSITION}/time")))?;
        for s in &self.series {
            let err = self.ctx.h5(s.spec.path);
            let mut shape = vec![frames];
            shape.extend(s.spec.inner_shape(self.n));
            s.value.resize(shape).map_err(&err)?;
        }
        Ok(())
    }
}

/// Length of a dataset along its frame axis.
fn frame_count(d: &Dataset) -> usize {
    d.shape().first().copied().unwrap_or(0)
}

/// Create the empty, resizable `value` of a series, with its `step` and `time`: new datasets
/// for `position`, hard links to those of `position` for every other series.
fn create_series(file: &File, spec: &SeriesSpec, n: usize, units: UnitSystem) -> hdf5::Result<()> {
    let g = create_groups(file, spec.path)?;
    if spec.path == POSITION {
        let step = g.new_dataset::<i64>().chunk(vec![1024]).shape(SimpleExtents::resizable([0])).create("step")?;
        drop(step);
        let time = g.new_dataset::<f64>().chunk(vec![1024]).shape(SimpleExtents::resizable([0])).create("time")?;
        put_str(&time, UNIT_ATTR, units.time_unit())?;
    } else {
        g.link_hard(&format!("{POSITION}/step"), "step")?;
        g.link_hard(&format!("{POSITION}/time"), "time")?;
    }
    let inner = spec.inner_shape(n);
    let mut extents = vec![Extent::resizable(0)];
    extents.extend(inner.iter().map(|&d| Extent::fixed(d)));
    let mut chunk = vec![if inner.is_empty() { 1024 } else { 1 }];
    chunk.extend(&inner);
    let value = match spec.quantity {
        Quantity::ImageCount => g.new_dataset::<i32>().chunk(chunk).shape(SimpleExtents::from_vec(extents)).create("value")?,
        _ => g.new_dataset::<f64>().chunk(chunk).shape(SimpleExtents::from_vec(extents)).create("value")?,
    };
    put_str(&value, UNIT_ATTR, &spec.quantity.unit(units))?;
    Ok(())
}

/// Create the group at `path` and any missing parents.
fn create_groups(file: &File, path: &str) -> hdf5::Result<Group> {
    let mut g = file.group("/")?;
    for part in path.split('/').filter(|p| !p.is_empty()) {
        g = if g.link_exists(part) { g.group(part)? } else { g.create_group(part)? };
    }
    Ok(g)
}

/// Shapes: `step`, `time` 1D; `value` = (F, inner...) with the expected inner shape.
pub(crate) fn check_series_shapes(
    ctx: &H5Ctx,
    spec: &SeriesSpec,
    n: usize,
    step: &Dataset,
    time: &Dataset,
    value: &Dataset,
) -> Result<(), IoError> {
    for (name, d) in [("step", step), ("time", time)] {
        if d.ndim() != 1 {
            return Err(ctx.shape_err(&format!("{}/{name}", spec.path), "(F,)", &d.shape()));
        }
    }
    let inner = spec.inner_shape(n);
    let shape = value.shape();
    if shape.len() != inner.len() + 1 || shape[1..] != inner[..] {
        let words = format!("(F{})", inner.iter().map(|d| format!(", {d}")).collect::<String>());
        return Err(ctx.shape_err(&format!("{}/value", spec.path), &words, &shape));
    }
    Ok(())
}
