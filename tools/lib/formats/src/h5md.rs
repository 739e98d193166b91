//! Parts shared by the H5MD files (packings and frames): the `/h5md` header, the
//! box attributes, the `/parameters` group with the oobleck format tag, and the
//! provenance attributes.
//!
//! H5MD 1.1 (de Buyl, Colberg & Höfling, Comput. Phys. Commun. 185, 1546, 2014).
//! The box is always declared with `dimension = 3` because positions are always
//! stored with 3 components (H5MD ties the last axis of `position` to
//! `dimension`); the 2D monolayer is a 3D box whose z boundary is `"none"`, with
//! `edges[2]` the slab thickness `lz`, and `/parameters@dim = 2`.

use hdf5::{File, Group};

use crate::h5util::{put, put_dataset, put_str, put_strs, put_vec, H5Ctx};
use crate::provenance::Provenance;
use crate::IoError;
use oobleck_geometry::Dim;

/// HDF5 path of the provenance attributes.
pub const PROVENANCE: &str = "/parameters/provenance";
/// HDF5 path of the oobleck parameters group.
pub const PARAMETERS: &str = "/parameters";
/// HDF5 path of the simulation box group.
pub const BOX: &str = "/particles/all/box";
/// HDF5 path of each particle's index in the input it was renumbered from (frames and
/// end states of `oobleck-shear`; docs/formats.md, "Numbering").
pub const SOURCE_INDEX: &str = "/particles/all/source_index";
/// Description of the unit system, stored as `/parameters@unit_system`.
pub const UNIT_SYSTEM: &str = crate::table::UNIT_SYSTEM;

/// Write `/h5md` (version 1.1, author, creator) into a new file.
pub fn write_header(file: &File, creator_version: &str) -> hdf5::Result<()> {
    let h5md = file.create_group("h5md")?;
    put_vec::<i32>(&h5md, "version", &[1, 1])?;
    let author = h5md.create_group("author")?;
    let user = std::env::var("USER").or_else(|_| std::env::var("LOGNAME")).unwrap_or_else(|_| "unknown".into());
    put_str(&author, "name", &user)?;
    let creator = h5md.create_group("creator")?;
    put_str(&creator, "name", "oobleck")?;
    put_str(&creator, "version", creator_version)?;
    Ok(())
}

/// The H5MD boundary attribute of a box of dimension `dim`.
pub fn boundary(dim: Dim) -> [&'static str; 3] {
    match dim {
        Dim::Three => ["periodic", "periodic", "periodic"],
        Dim::Two => ["periodic", "periodic", "none"],
    }
}

/// Create `/particles/all/box` with its `dimension` and `boundary` attributes.
pub fn write_box_group(file: &File, dim: Dim) -> hdf5::Result<Group> {
    let all = file.create_group("particles")?.create_group("all")?;
    let b = all.create_group("box")?;
    put::<i32>(&b, "dimension", 3)?;
    put_strs(&b, "boundary", &boundary(dim))?;
    Ok(b)
}

/// Create `/parameters` with the format tag, version, dimension and unit system, and
/// `/parameters/provenance` with the provenance key-values as string attributes.
pub fn write_parameters(file: &File, format: &str, dim: Dim, prov: &Provenance) -> hdf5::Result<Group> {
    let p = file.create_group("parameters")?;
    put_str(&p, "oobleck_format", format)?;
    put::<i32>(&p, "format_version", 1)?;
    put::<i32>(&p, "dim", if dim == Dim::Three { 3 } else { 2 })?;
    put_str(&p, "unit_system", UNIT_SYSTEM)?;
    let g = p.create_group("provenance")?;
    for (k, v) in prov.to_key_values() {
        put_str(&g, &k, &v)?;
    }
    Ok(p)
}

/// Check `/h5md@version` (major 1) and `/parameters@oobleck_format == format`.
pub fn check_header(ctx: &H5Ctx, file: &File, format: &str) -> Result<Group, IoError> {
    let h5md = ctx.group(file, "/h5md")?;
    let version = ctx.attr_vec::<i64>(&h5md, "/h5md", "version")?;
    if version.len() != 2 || version[0] != 1 {
        return Err(ctx.invalid("/h5md@version", format!("H5MD version {version:?} is not 1.x")));
    }
    let params = ctx.group(file, PARAMETERS)?;
    let found = ctx.attr_string(&params, PARAMETERS, "oobleck_format")?;
    if found != format {
        return Err(ctx.invalid("/parameters@oobleck_format", format!("this is an oobleck {found:?} file, expected {format:?}")));
    }
    let fv = ctx.attr::<i64>(&params, PARAMETERS, "format_version")?;
    if fv != 1 {
        return Err(ctx.invalid("/parameters@format_version", format!("unsupported format version {fv}")));
    }
    Ok(params)
}

/// Read the dimension from `/parameters@dim` and check it against the box boundary.
pub fn read_dim(ctx: &H5Ctx, file: &File, params: &Group) -> Result<Dim, IoError> {
    let dim = match ctx.attr::<i64>(params, PARAMETERS, "dim")? {
        3 => Dim::Three,
        2 => Dim::Two,
        d => return Err(ctx.invalid("/parameters@dim", format!("dimension {d} is neither 2 nor 3"))),
    };
    let b = ctx.group(file, BOX)?;
    let d = ctx.attr::<i64>(&b, BOX, "dimension")?;
    if d != 3 {
        return Err(ctx.invalid("/particles/all/box@dimension", format!("{d}, expected 3")));
    }
    let found = ctx.attr_strings(&b, BOX, "boundary")?;
    if found != boundary(dim) {
        return Err(ctx.invalid(
            "/particles/all/box@boundary",
            format!("{found:?} does not match /parameters@dim = {}", if dim == Dim::Three { 3 } else { 2 }),
        ));
    }
    Ok(dim)
}

/// Read the provenance from `/parameters/provenance`.
pub fn read_provenance(ctx: &H5Ctx, file: &File) -> Result<Provenance, IoError> {
    let g = ctx.group(file, PROVENANCE)?;
    let kv = ctx.string_attrs_with_prefix(&g, PROVENANCE, crate::provenance::PREFIX)?;
    Provenance::from_key_values(kv).map_err(|source| IoError::Provenance { file: ctx.path.clone(), source })
}

/// Check that every value is finite, naming `object` and the first bad index otherwise.
pub fn check_finite(ctx: &H5Ctx, object: &str, values: &[f64]) -> Result<(), IoError> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(i) => Err(ctx.invalid(object, format!("entry {i} is {}, not a finite number", values[i]))),
    }
}

/// Write [`SOURCE_INDEX`] (checked by the caller with [`H5Ctx::check_source_index`]).
pub fn write_source_index(ctx: &H5Ctx, file: &File, source: &[u32]) -> Result<(), IoError> {
    let all = file.group("/particles/all").map_err(ctx.h5("/particles/all"))?;
    put_dataset(&all, "source_index", &[source.len()], source, None).map_err(ctx.h5(SOURCE_INDEX))?;
    Ok(())
}

/// Read [`SOURCE_INDEX`] when the file has it, checked to number the file's `n` particles
/// (`words`: the expected shape, for the error).
pub fn read_source_index(ctx: &H5Ctx, file: &File, n: usize, words: &str) -> Result<Option<Vec<u32>>, IoError> {
    if !H5Ctx::exists(file, SOURCE_INDEX) {
        return Ok(None);
    }
    let (source, _) = ctx.read::<u32>(file, SOURCE_INDEX, &[Some(n)], words)?;
    ctx.check_source_index(SOURCE_INDEX, &source, n)?;
    Ok(Some(source))
}
