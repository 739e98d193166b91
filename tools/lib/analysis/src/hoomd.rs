//! Frames and contacts in the HOOMD schema of GSD (what OVITO reads natively), on top
//! of the file layer of [`crate::gsd`].
//!
//! Per frame (gsd `hoomd` schema 1.4 chunk names):
//!
//! | chunk | type, shape | content |
//! |---|---|---|
//! | `configuration/step` | u64 (1) | step of the frame |
//! | `configuration/dimensions` | u8 (1) | 3, or 2 for a monolayer |
//! | `configuration/box` | f32 (6) | `lx, ly, lz, xy, xz, yz`: `xy = t / ly` with `t` the Lees-Edwards offset reduced into `[-lx/2, lx/2)` ([`hoomd_tilt`]: the image above is the lattice vector `(le_offset, ly, 0)`, which is `(t, ly, 0)` plus a whole lx along x), `xz = yz = 0`; units of a |
//! | `particles/N`, `particles/types`, `particles/typeid` | u32, i8 rows, u32 (N) | species `s0`, `s1`, ... |
//! | `particles/position` | f32 (N, 3) | centres shifted to the box centred on 0 and wrapped into the tilted box (x moved by whole lx at fixed y), units of a |
//! | `particles/velocity` | f32 (N, 3) | a per time unit of the run's unit system |
//! | `particles/diameter` | f32 (N) | 2 radius, units of a |
//! | `particles/image` | i32 (N, 3) | image counts along the cell's edge vectors: `position + image . box` is the unwrapped position less `(lx, ly, lz)/2` (frames with images only) |
//! | `bonds/N`, `bonds/types`, `bonds/typeid`, `bonds/group` | u32, i8 rows, u32 (Nb), u32 (Nb, 2) | contacts as bonds i-j; types `frictionless`, `sticking`, `sliding`, `other` (contact_state 1, 2, 3, other; all `frictionless` without a state) |
//! | `log/bonds/force_normal` | f32 (Nb) | normal contact force, force unit of the run's unit system |
//! | `log/bonds/force_tangential` | f32 (Nb) | tangential contact force magnitude, same unit |
//! | `log/configuration/strain`, `log/configuration/le_offset` | f64 (1) | strain; offset in a |
//! | `log/configuration/frame_rotation` | f64 (1) | the angle (radians, about z) of the rotation from the run's axes to the file's: in a Kraynik-Reinelt cell the one that puts the cell's first edge along x ([`hoomd_kr_cell`]; positions, velocities and the box are in the rotated axes, images along the cell's edges), 0 in a box written unrotated. In every frame, since gsd's reader takes a log array missing from a frame from the first frame (failing when that has none): a mixed flow's first frame is its packing's box |
//!
//! Frames without contacts have `bonds/N = 0` and no other `bonds/*` chunk; their
//! `log/bonds/*` arrays hold one NaN placeholder (GSD chunks cannot be empty, and the
//! gsd reader takes a log array that a frame lacks from the first frame).

use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};

use crate::gsd::{GsdType, GsdWriter};
use crate::network::Contact;

/// Bond type names, by `contact_state - 1` (state 0 is no contact; others go to `other`).
pub const BOND_TYPES: [&str; 4] = ["frictionless", "sticking", "sliding", "other"];

/// One frame to export.
pub struct ExportFrame<'a> {
    /// Step number.
    pub step: u64,
    /// Accumulated strain.
    pub strain: f64,
    /// The box with its Lees-Edwards offset.
    pub simbox: &'a SimBox,
    /// Centres, units of a.
    pub positions: &'a [Vec3],
    /// Velocities, a per time unit (optional).
    pub velocities: Option<&'a [Vec3]>,
    /// Radii, units of a.
    pub radius: &'a [f64],
    /// Species indices.
    pub species: &'a [u32],
    /// Image counts along the edge vectors `(lx, 0, 0)`, `(le_offset, ly, 0)`, `(0, 0, lz)` of
    /// `simbox` (as in `frames.h5`), when known.
    pub images: Option<&'a [[i32; 3]]>,
    /// Contacts of the frame.
    pub contacts: &'a [Contact],
}

/// The tilt of the HOOMD cell's y edge along x, units of a: the Lees-Edwards offset reduced
/// into `[-lx/2, lx/2)`, the least-tilted cell of the same lattice (readers such as OVITO
/// draw the cell as stored, and a cell tilted by nearly a box length looks sheared flat).
pub fn hoomd_tilt(b: &SimBox) -> f64 {
    if b.le_offset >= 0.5 * b.lx {
        b.le_offset - b.lx
    } else {
        b.le_offset
    }
}

/// The HOOMD box `[lx, ly, lz, xy, xz, yz]` of a Lees-Edwards box.
pub fn hoomd_box(b: &SimBox) -> [f64; 6] {
    [b.lx, b.ly, b.lz, hoomd_tilt(b) / b.ly, 0.0, 0.0]
}

/// A position `r` as a position in the centred, tilted HOOMD box, and the lattice
/// translation it was moved by: `p = r - (lx, ly, lz)/2 + m_x (lx, 0, 0) + m_y (le_offset, ly, 0)
/// + m_z (0, 0, lz)` (2D: z is not centred).
pub fn hoomd_position(b: &SimBox, r: &Vec3) -> (Vec3, [i32; 3]) {
    let mut w = *r;
    let [nx, ny, nz] = b.wrap(&mut w);
    let xy = hoomd_tilt(b) / b.ly;
    let y = w.y - 0.5 * b.ly;
    let z = if b.dim == Dim::Three { w.z - 0.5 * b.lz } else { w.z };
    let mut x = w.x - 0.5 * b.lx;
    let j = -((x - xy * y) / b.lx).round();
    x += j * b.lx;
    (Vec3::new(x, y, z), [j as i32 - nx, -ny, -nz])
}

/// The GSD image of a particle at `r` with image counts `n` along the edge vectors of `b`
/// (`r + n . edges` unwrapped), given the translation `m` of [`hoomd_position`]: the counts
/// along the HOOMD cell's edge vectors (whose y edge is `(le_offset, ly, 0)` less `q` box
/// lengths, `q` 0 or 1, [`hoomd_tilt`]) such that `p + image . box` is the unwrapped position
/// less `(lx, ly, lz)/2`.
pub fn hoomd_image(b: &SimBox, n: [i32; 3], m: [i32; 3]) -> [i32; 3] {
    let q = if hoomd_tilt(b) == b.le_offset { 0 } else { 1 };
    let d = [n[0] - m[0], n[1] - m[1], n[2] - m[2]];
    [d[0] + q * d[1], d[1], d[2]]
}

/// A Kraynik-Reinelt cell (planar extension) in the HOOMD schema, whose boxes are upper
/// triangular: the rotation `Q` about z that turns the cell's first edge `a1` onto x, and the
/// box `[|a1|, ly, lz, xy, 0, 0]` of the rotated edges `Q a1 = (|a1|, 0, 0)`,
/// `Q a2 = (xy ly, ly, 0)` (`ly = (a1 x a2)_z / |a1|`, the cell's area over `|a1|`).
pub fn hoomd_kr_cell(b: &SimBox) -> (nalgebra::Matrix3<f64>, [f64; 6]) {
    let [a1, a2, _] = b.lattice_vectors();
    let len = a1.norm();
    let (c, s) = (a1.x / len, a1.y / len);
    let q = nalgebra::Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    let r2 = q * a2;
    (q, [len, r2.y, b.lz, r2.x / r2.y, 0.0, 0.0])
}

/// A position `r` of a Kraynik-Reinelt box in the rotated HOOMD cell of [`hoomd_kr_cell`],
/// centred on 0: `Q w - (Q a1 + Q a2 + a3)/2` with `w` the position wrapped into the cell, and
/// the counts `m` of the cell's edges removed by the wrap (`r = w + m . edges`).
fn hoomd_kr_position(b: &SimBox, q: &nalgebra::Matrix3<f64>, r: &Vec3) -> (Vec3, [i32; 3]) {
    let mut w = *r;
    let m = b.wrap(&mut w);
    let [a1, a2, a3] = b.lattice_vectors();
    let mut centre = (a1 + a2) * 0.5;
    if b.dim == Dim::Three {
        centre += a3 * 0.5;
    }
    (q * (w - centre), m)
}

/// Append one frame in the HOOMD schema (see the module documentation) and end it.
/// A Kraynik-Reinelt frame is written in the frame rotated by [`hoomd_kr_cell`] (positions,
/// velocities and the box; the angle of the rotation is logged), its images along the
/// cell's own edges.
pub fn add_frame(w: &mut GsdWriter, f: &ExportFrame, species_count: usize) {
    let b = f.simbox;
    w.chunk("configuration/step", GsdType::U64, 1, 1, &f.step.to_le_bytes());
    let dims: u8 = if b.dim == Dim::Three { 3 } else { 2 };
    w.chunk("configuration/dimensions", GsdType::U8, 1, 1, &[dims]);
    let kr = b.kr_lattice().is_some().then(|| hoomd_kr_cell(b));
    let bx: Vec<f32> = kr.map_or_else(|| hoomd_box(b), |(_, bx)| bx).iter().map(|v| *v as f32).collect();
    w.f32s("configuration/box", 1, &bx);
    let n = f.positions.len() as u32;
    w.u32s("particles/N", 1, &[n]);
    let types: Vec<String> = (0..species_count.max(1)).map(|k| format!("s{k}")).collect();
    w.strings("particles/types", &types);
    w.u32s("particles/typeid", 1, f.species);
    let placed: Vec<(Vec3, [i32; 3])> = match &kr {
        None => f.positions.iter().map(|r| hoomd_position(b, r)).collect(),
        Some((q, _)) => f.positions.iter().map(|r| hoomd_kr_position(b, q, r)).collect(),
    };
    let pos: Vec<f32> = placed.iter().flat_map(|(p, _)| [p.x as f32, p.y as f32, p.z as f32]).collect();
    w.f32s("particles/position", 3, &pos);
    if let Some(images) = f.images {
        let image: Vec<i32> = match kr {
            None => images.iter().zip(&placed).flat_map(|(&n, (_, m))| hoomd_image(b, n, *m)).collect(),
            Some(_) => images.iter().zip(&placed).flat_map(|(n, (_, m))| [n[0] + m[0], n[1] + m[1], n[2] + m[2]]).collect(),
        };
        w.i32s("particles/image", 3, &image);
    }
    if let Some(v) = f.velocities {
        let turn = |u: &Vec3| kr.as_ref().map_or(*u, |(q, _)| q * u);
        let vel: Vec<f32> = v.iter().map(turn).flat_map(|u| [u.x as f32, u.y as f32, u.z as f32]).collect();
        w.f32s("particles/velocity", 3, &vel);
    }
    let diameter: Vec<f32> = f.radius.iter().map(|a| (2.0 * a) as f32).collect();
    w.f32s("particles/diameter", 1, &diameter);
    let nb = f.contacts.len() as u32;
    w.u32s("bonds/N", 1, &[nb]);
    if nb > 0 {
        let names: Vec<String> = BOND_TYPES.iter().map(|s| s.to_string()).collect();
        w.strings("bonds/types", &names);
        let typeid: Vec<u32> = f
            .contacts
            .iter()
            .map(|c| match c.state {
                None | Some(1) => 0,
                Some(2) => 1,
                Some(3) => 2,
                Some(_) => 3,
            })
            .collect();
        w.u32s("bonds/typeid", 1, &typeid);
        let group: Vec<u32> = f.contacts.iter().flat_map(|c| [c.i as u32, c.j as u32]).collect();
        w.u32s("bonds/group", 2, &group);
    }
    // GSD chunks cannot be empty, and gsd's reader takes a log array missing from a
    // frame from the first frame (failing when that has none): a frame without
    // contacts carries a one-element NaN placeholder.
    let (mut fnorm, mut ft): (Vec<f32>, Vec<f32>) = f.contacts.iter().map(|c| (c.f_normal as f32, c.f_tangential as f32)).unzip();
    if nb == 0 {
        fnorm.push(f32::NAN);
        ft.push(f32::NAN);
    }
    w.f32s("log/bonds/force_normal", 1, &fnorm);
    w.f32s("log/bonds/force_tangential", 1, &ft);
    w.f64s("log/configuration/strain", 1, &[f.strain]);
    w.f64s("log/configuration/le_offset", 1, &[b.le_offset]);
    let rotation = kr.as_ref().map_or(0.0, |(q, _)| q[(1, 0)].atan2(q[(0, 0)]));
    w.f64s("log/configuration/frame_rotation", 1, &[rotation]);
    w.end_frame();
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Kraynik-Reinelt cell at strains across its period: the rotated edges are the HOOMD
    /// box's upper-triangular vectors, and each exported position plus its image is the
    /// rotated unwrapped position less the rotated cell centre (the rotation keeps lengths).
    #[test]
    fn kraynik_reinelt_cells_become_rotated_hoomd_boxes() {
        for strain in [0.0, 0.4, 1.0, 1.9] {
            let mut b = SimBox::kraynik_reinelt(9.0, 5.0, Dim::Three);
            b.set_strain(strain);
            let (q, bx) = hoomd_kr_cell(&b);
            let [a1, a2, a3] = b.lattice_vectors();
            let (e1, e2) = (q * a1, q * a2);
            assert!((e1 - Vec3::new(bx[0], 0.0, 0.0)).norm() < 1e-12 && (e2 - Vec3::new(bx[3] * bx[1], bx[1], 0.0)).norm() < 1e-12);
            assert!((q.determinant() - 1.0).abs() < 1e-12 && ((q * q.transpose()) - nalgebra::Matrix3::identity()).norm() < 1e-12);
            for r in [Vec3::new(30.0, -7.0, 2.0), Vec3::new(0.1, 0.2, 4.9), Vec3::new(-12.0, 40.0, -3.0)] {
                let (p, m) = hoomd_kr_position(&b, &q, &r);
                let back = p + e1 * m[0] as f64 + e2 * m[1] as f64 + a3 * m[2] as f64 + q * ((a1 + a2 + a3) * 0.5);
                assert!((back - q * r).norm() < 1e-9, "strain {strain}: {r:?}");
                let s = nalgebra::Matrix3::from_columns(&[e1, e2, a3]).try_inverse().unwrap() * p;
                assert!(s.iter().all(|v| (-0.5 - 1e-12..0.5 + 1e-12).contains(v)), "centred: {s:?}");
            }
        }
    }

    #[test]
    fn positions_land_in_the_tilted_box_as_images_of_the_originals() {
        for offset in [7.5, 2.5, 0.0, 5.0] {
            positions_land_in_the_tilted_box(offset);
        }
    }

    fn positions_land_in_the_tilted_box(offset: f64) {
        let mut b = SimBox::new_3d(10.0, 8.0, 6.0);
        b.le_offset = offset;
        let xy = hoomd_box(&b)[3];
        let t = xy * b.ly;
        assert!((-0.5 * b.lx..0.5 * b.lx).contains(&t), "tilt {t} within half a box");
        assert_eq!((t - b.le_offset) % b.lx, 0.0, "the same lattice: the tilt differs from the offset by whole lx");
        for r in [Vec3::new(0.1, 7.9, 0.2), Vec3::new(9.9, 0.1, 5.9), Vec3::new(5.0, 4.0, 3.0), Vec3::new(0.0, 0.0, 0.0)] {
            let (p, _) = hoomd_position(&b, &r);
            // inside: fractional coordinates in [-1/2, 1/2]
            let sx = (p.x - xy * p.y) / b.lx;
            assert!(sx.abs() <= 0.5 + 1e-12 && (p.y / b.ly).abs() <= 0.5 && (p.z / b.lz).abs() <= 0.5, "{p:?}");
            // an image of r: the minimum-image separation from the shifted original is zero
            let back = p + Vec3::new(0.5 * b.lx, 0.5 * b.ly, 0.5 * b.lz);
            assert!(b.separation(&r, &back).norm() < 1e-9);
        }
    }
}
