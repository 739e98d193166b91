//! Packing files (`pack.h5`, `final.h5`) in an H5MD 1.1 compatible layout.
//!
//! ```text
//! /h5md                      @version = [1, 1]
//! /h5md/author               @name
//! /h5md/creator              @name = "oobleck", @version
//! /particles/all/box         @dimension = 3, @boundary = periodic x3 (3D) or periodic, periodic, none (2D)
//! /particles/all/box/edges   f64 (3,)   [lx, ly, lz], units of a (2D: lz = slab thickness)
//! /particles/all/position    f64 (N, 3) sphere centres, units of a (2D: z = 0)
//! /particles/all/radius      f64 (N,)   units of a
//! /particles/all/species     u32 (N,)   row index into /parameters/species
//! /parameters                @oobleck_format = "packing", @format_version = 1, @dim = 3 | 2,
//!                            @le_offset (units of a), @strain (dimensionless), @unit_system
//! /parameters/species/{radius, share_asked, share_achieved}  f64 (S,)
//! /parameters/species/count  u64 (S,)
//! /parameters/provenance     string attributes oobleck.* (see `provenance`)
//! ```
//!
//! Axes: x flow, y gradient, z vorticity. Everything is written to a temporary
//! file and renamed (see [`crate::atomic`]); reading validates every shape and
//! value and names the dataset at fault.

use std::path::Path;

use hdf5::File;

use crate::h5md::{self, check_finite};
use crate::h5util::{put, put_dataset, H5Ctx};
use crate::provenance::Provenance;
use crate::{write_atomically, IoError};
use oobleck_geometry::particles::Particles;
use oobleck_geometry::SimBox;
use oobleck_geometry::Vec3;

/// One species of a polydisperse packing.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeciesRow {
    /// Sphere radius, units of a.
    pub radius: f64,
    /// Share of the solid volume (3D) or area (2D) asked for, in [0, 1].
    pub share_asked: f64,
    /// Share obtained with a whole number of spheres, in [0, 1].
    pub share_achieved: f64,
    /// Number of spheres of this species.
    pub count: usize,
}

/// A packing read back from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct PackingFile {
    /// The box, including its Lees-Edwards offset.
    pub simbox: SimBox,
    /// Accumulated shear strain at which the packing was written (0 for a fresh packing).
    pub strain: f64,
    /// Sphere centres, radii and species.
    pub particles: Particles,
    /// The species table (may be empty, e.g. for imported packings).
    pub species_table: Vec<SpeciesRow>,
    /// Where the packing comes from.
    pub provenance: Provenance,
    /// For the end state of a run (`final.h5`, `last_good.h5`): each particle's index in
    /// that run's input packing (`/particles/all/source_index`; `oobleck-shear` renumbers
    /// its input, see docs/formats.md "Numbering"); `None` for a generated packing.
    pub source_index: Option<Vec<u32>>,
}

/// Write a fresh (unsheared, strain 0) packing; see [`write_packing_at_strain`].
pub fn write_packing(
    path: &Path,
    simbox: &SimBox,
    particles: &Particles,
    species_table: &[SpeciesRow],
    provenance: &Provenance,
) -> Result<(), IoError> {
    write_packing_at_strain(path, simbox, particles, species_table, 0.0, None, provenance)
}

/// Write a packing at accumulated `strain` (e.g. `final.h5` of a shear run), atomically,
/// with each particle's index in the run's input when `source_index` is given (see
/// [`PackingFile::source_index`]).
///
/// The data are validated first with the same rules as [`read_packing`], so a
/// file that this writes can always be read back.
pub fn write_packing_at_strain(
    path: &Path,
    simbox: &SimBox,
    particles: &Particles,
    species_table: &[SpeciesRow],
    strain: f64,
    source_index: Option<&[u32]>,
    provenance: &Provenance,
) -> Result<(), IoError> {
    let ctx = H5Ctx::new(path);
    validate(&ctx, simbox, strain, particles, species_table)?;
    if let Some(s) = source_index {
        ctx.check_source_index(h5md::SOURCE_INDEX, s, particles.len())?;
    }
    write_atomically(path, |tmp| {
        let file = H5Ctx::create_unlocked(tmp).map_err(ctx.h5("/"))?;
        write_content(&ctx, &file, simbox, particles, species_table, strain, provenance)?;
        if let Some(s) = source_index {
            h5md::write_source_index(&ctx, &file, s)?;
        }
        file.close().map_err(ctx.h5("/"))
    })
}

fn write_content(
    ctx: &H5Ctx,
    file: &File,
    simbox: &SimBox,
    particles: &Particles,
    species: &[SpeciesRow],
    strain: f64,
    provenance: &Provenance,
) -> Result<(), IoError> {
    let n = particles.len();
    h5md::write_header(file, &provenance.version).map_err(ctx.h5("/h5md"))?;
    let b = h5md::write_box_group(file, simbox.dim).map_err(ctx.h5(h5md::BOX))?;
    put_dataset(&b, "edges", &[3], &[simbox.lx, simbox.ly, simbox.lz], Some("a")).map_err(ctx.h5("/particles/all/box/edges"))?;
    let all = file.group("/particles/all").map_err(ctx.h5("/particles/all"))?;
    let pos: Vec<f64> = particles.position.iter().flat_map(|r| [r.x, r.y, r.z]).collect();
    put_dataset(&all, "position", &[n, 3], &pos, Some("a")).map_err(ctx.h5("/particles/all/position"))?;
    put_dataset(&all, "radius", &[n], &particles.radius, Some("a")).map_err(ctx.h5("/particles/all/radius"))?;
    put_dataset(&all, "species", &[n], &particles.species, None).map_err(ctx.h5("/particles/all/species"))?;

    let p = h5md::write_parameters(file, "packing", simbox.dim, provenance).map_err(ctx.h5(h5md::PARAMETERS))?;
    put(&p, "le_offset", simbox.le_offset).map_err(ctx.h5("/parameters@le_offset"))?;
    put(&p, "strain", strain).map_err(ctx.h5("/parameters@strain"))?;
    let s = p.create_group("species").map_err(ctx.h5("/parameters/species"))?;
    let k = species.len();
    let col = |f: fn(&SpeciesRow) -> f64| species.iter().map(f).collect::<Vec<f64>>();
    put_dataset(&s, "radius", &[k], &col(|r| r.radius), Some("a")).map_err(ctx.h5("/parameters/species/radius"))?;
    put_dataset(&s, "share_asked", &[k], &col(|r| r.share_asked), None).map_err(ctx.h5("/parameters/species/share_asked"))?;
    put_dataset(&s, "share_achieved", &[k], &col(|r| r.share_achieved), None).map_err(ctx.h5("/parameters/species/share_achieved"))?;
    let counts: Vec<u64> = species.iter().map(|r| r.count as u64).collect();
    put_dataset(&s, "count", &[k], &counts, None).map_err(ctx.h5("/parameters/species/count"))?;
    Ok(())
}

/// Read and validate a packing file.
///
/// Checks: H5MD header and oobleck format tag; box edges finite and positive; the
/// boundary matching `/parameters@dim`; positions `(N, 3)` finite; radius and
/// species of length `N`, radii finite and positive; species indices inside the
/// species table (when it is not empty); species columns of equal length.
pub fn read_packing(path: &Path) -> Result<PackingFile, IoError> {
    let ctx = H5Ctx::new(path);
    let file = ctx.open_read()?;
    let params = h5md::check_header(&ctx, &file, "packing")?;
    let dim = h5md::read_dim(&ctx, &file, &params)?;
    let (edges, _) = ctx.read::<f64>(&file, "/particles/all/box/edges", &[Some(3)], "(3,)")?;
    let le_offset = ctx.attr::<f64>(&params, h5md::PARAMETERS, "le_offset")?;
    let strain = ctx.attr::<f64>(&params, h5md::PARAMETERS, "strain")?;
    let (pos, shape) = ctx.read::<f64>(&file, "/particles/all/position", &[None, Some(3)], "(N, 3)")?;
    let n = shape[0];
    let words = format!("({n},) to match /particles/all/position");
    let (radius, _) = ctx.read::<f64>(&file, "/particles/all/radius", &[Some(n)], &words)?;
    let (species, _) = ctx.read::<u32>(&file, "/particles/all/species", &[Some(n)], &words)?;

    let table = read_species_table(&ctx, &file)?;
    let simbox = SimBox { lx: edges[0], ly: edges[1], lz: edges[2], dim, le_offset };
    let particles = Particles { position: pos.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect(), radius, species };
    validate(&ctx, &simbox, strain, &particles, &table)?;
    let source_index = h5md::read_source_index(&ctx, &file, n, &words)?;
    let provenance = h5md::read_provenance(&ctx, &file)?;
    Ok(PackingFile { simbox, strain, particles, species_table: table, provenance, source_index })
}

fn read_species_table(ctx: &H5Ctx, file: &File) -> Result<Vec<SpeciesRow>, IoError> {
    let base = "/parameters/species";
    let (radius, shape) = ctx.read::<f64>(file, &format!("{base}/radius"), &[None], "(S,)")?;
    let k = shape[0];
    let words = format!("({k},) to match {base}/radius");
    let (asked, _) = ctx.read::<f64>(file, &format!("{base}/share_asked"), &[Some(k)], &words)?;
    let (achieved, _) = ctx.read::<f64>(file, &format!("{base}/share_achieved"), &[Some(k)], &words)?;
    let (count, _) = ctx.read::<u64>(file, &format!("{base}/count"), &[Some(k)], &words)?;
    Ok((0..k)
        .map(|i| SpeciesRow { radius: radius[i], share_asked: asked[i], share_achieved: achieved[i], count: count[i] as usize })
        .collect())
}

/// The rules shared by writing and reading; errors name the dataset the value lives in.
fn validate(ctx: &H5Ctx, simbox: &SimBox, strain: f64, particles: &Particles, species: &[SpeciesRow]) -> Result<(), IoError> {
    let edges = [simbox.lx, simbox.ly, simbox.lz];
    check_finite(ctx, "/particles/all/box/edges", &edges)?;
    if let Some(i) = edges.iter().position(|&e| e <= 0.0) {
        return Err(ctx.invalid("/particles/all/box/edges", format!("edge {i} is {}, not positive", edges[i])));
    }
    check_finite(ctx, "/parameters@le_offset", &[simbox.le_offset])?;
    check_finite(ctx, "/parameters@strain", &[strain])?;
    let n = particles.position.len();
    if particles.radius.len() != n {
        return Err(ctx.shape_err("/particles/all/radius", &format!("({n},)"), &[particles.radius.len()]));
    }
    if particles.species.len() != n {
        return Err(ctx.shape_err("/particles/all/species", &format!("({n},)"), &[particles.species.len()]));
    }
    for (i, r) in particles.position.iter().enumerate() {
        if !(r.x.is_finite() && r.y.is_finite() && r.z.is_finite()) {
            return Err(ctx.invalid("/particles/all/position", format!("particle {i} at {r:?} is not finite")));
        }
    }
    if let Some(i) = particles.radius.iter().position(|a| !(a.is_finite() && *a > 0.0)) {
        return Err(ctx.invalid("/particles/all/radius", format!("particle {i} has radius {}, not a positive number", particles.radius[i])));
    }
    if !species.is_empty() {
        if let Some(i) = particles.species.iter().position(|&s| s as usize >= species.len()) {
            return Err(ctx.invalid(
                "/particles/all/species",
                format!("particle {i} has species {} but the table has {} rows", particles.species[i], species.len()),
            ));
        }
    }
    for (name, values) in [
        ("radius", species.iter().map(|s| s.radius).collect::<Vec<_>>()),
        ("share_asked", species.iter().map(|s| s.share_asked).collect()),
        ("share_achieved", species.iter().map(|s| s.share_achieved).collect()),
    ] {
        check_finite(ctx, &format!("/parameters/species/{name}"), &values)?;
    }
    if let Some(i) = species.iter().position(|s| s.radius <= 0.0) {
        return Err(ctx.invalid("/parameters/species/radius", format!("species {i} has a radius that is not positive")));
    }
    Ok(())
}
