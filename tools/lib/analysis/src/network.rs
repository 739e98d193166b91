//! Contact-network statistics of one frame: coordination number with and without
//! rattlers, frictional and sliding fractions, the normal-force distribution, the
//! fabric tensor, and force chains (clusters of strong contacts) with their sizes,
//! lengths, orientations and whether they span the gradient direction.
//!
//! Contacts come from `interactions.parquet` read as typed rows
//! ([`ContactFrames::from_interactions`]): a row is a contact when `contact_state > 0`
//! (0 none, 1 frictionless, 2 sticking frictional, 3 sliding frictional; any other
//! positive state counts as a contact of unknown kind and is reported in
//! `contacts_unknown_state`). Contacts without a state ([`Contact::state`] `None`, from
//! other sources) make the frictional and sliding fractions NaN.
//!
//! - `Z = 2 N_c / N`; rattlers are removed iteratively (fewer than d + 1 contacts, 4 in
//!   3D and 3 in 2D, for frictionless networks; fewer than [`FRICTIONAL_MIN_CONTACTS`] = 2
//!   when the frame has frictional contacts, since friction lets two contacts hold a
//!   sphere; see [`crate::graph::non_rattlers`]) and `Z_nr = 2 N_c' / N'` over the rest.
//! - Normal force `f = f_contact_normal` (in the force unit of the run's unit system,
//!   `oobleck.units` of the interactions; positive pushes the spheres apart); `<f>` its
//!   mean over the frame's contacts; `P(f / <f>)` is histogrammed by the tool.
//! - Fabric tensor `R = <n n>` over contacts (Oda, Soils Found. 12, 17 (1972)); its
//!   anisotropy `a = sqrt(3/2 R':R')` (3D) or `sqrt(2 R':R')` (2D), R' the deviator,
//!   0 for isotropic and 1 for all contacts along one axis; `fabric_angle` is the
//!   direction of the largest principal axis of the x-y block, degrees in [0, 180)
//!   from x towards y (about 135 deg along the compressional axis of simple shear).
//! - Force chains: contacts with `f > threshold <f>` (default threshold 1: above the
//!   mean, Radjai et al., Phys. Rev. Lett. 80, 61 (1998)) link particles into clusters
//!   ([`crate::graph::clusters`]). For each cluster, unwrapped by its bond vectors
//!   `r n` (the minimum-image separation of the simulation, Lees-Edwards shift
//!   included): its size (particles), its length (the largest distance between two
//!   members, units of a), its orientation (principal axis of the x-y gyration
//!   tensor, degrees in [0, 180)), and whether it wraps the periodic y direction
//!   ([`crate::graph::winding`]): a strong cluster that is connected to its own image
//!   one box height above (through the Lees-Edwards shifted image) **spans the
//!   gradient direction**.

use std::collections::BTreeMap;

use oobleck_formats::schema::InteractionColumn;
use oobleck_formats::Interactions;
use oobleck_geometry::Dim;
use oobleck_geometry::Vec3;

use crate::graph::{clusters, non_rattlers, winding, Bond};
use crate::select::ToolError;

/// Contact state: no contact.
pub const STATE_NONE: u32 = 0;
/// Contact state: frictionless contact.
pub const STATE_FRICTIONLESS: u32 = 1;
/// Contact state: sticking frictional contact.
pub const STATE_STICKING: u32 = 2;
/// Contact state: sliding frictional contact.
pub const STATE_SLIDING: u32 = 3;

/// Fewest contacts of a non-rattler in a frictional network: with tangential forces two
/// contacts can balance the force and torque on a sphere (frictionless spheres need d + 1).
pub const FRICTIONAL_MIN_CONTACTS: usize = 2;

/// One contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Particles.
    pub i: usize,
    /// Second particle.
    pub j: usize,
    /// Unit normal from i to j.
    pub n: Vec3,
    /// Centre distance, units of a.
    pub r: f64,
    /// Normal force, force unit of the run.
    pub f_normal: f64,
    /// Tangential force magnitude, force unit of the run (0 when absent).
    pub f_tangential: f64,
    /// Contact state, `None` when unknown (contacts not read from an interactions table).
    pub state: Option<u32>,
}

/// The contacts of each frame of an interactions table.
#[derive(Clone, Debug)]
pub struct ContactFrames {
    /// Frame index -> (strain, contacts).
    pub frames: BTreeMap<i64, (f64, Vec<Contact>)>,
}

impl ContactFrames {
    /// The contacts of the interactions table `table`, by frame; `radius` gives the radii
    /// (the centre distance is `(a_i + a_j)(1 + gap / 2)`). Particle indices must be
    /// below `radius.len()`.
    pub fn from_interactions(table: &Interactions, radius: &[f64]) -> Result<Self, ToolError> {
        let path = &table.source;
        let mut frames: BTreeMap<i64, (f64, Vec<Contact>)> = BTreeMap::new();
        let n = radius.len();
        for (k, row) in table.rows.iter().enumerate() {
            let entry = frames.entry(row.frame).or_insert_with(|| (row.strain, Vec::new()));
            if row.contact_state == STATE_NONE {
                continue;
            }
            let (i, j) = (row.i as usize, row.j as usize);
            if i >= n || j >= n || i == j {
                return Err(ToolError::Column {
                    file: path.clone(),
                    column: names(&[InteractionColumn::I, InteractionColumn::J]),
                    reason: format!("row {k} has the pair ({i}, {j}); the frames hold {n} particles"),
                });
            }
            let [nx, ny, nz] = row.normal;
            let normal = Vec3::new(nx, ny, nz);
            if !(normal.norm() - 1.0).abs().lt(&1e-6) || !row.f_contact_normal.is_finite() || !row.gap.is_finite() {
                use InteractionColumn::*;
                return Err(ToolError::Column {
                    file: path.clone(),
                    column: names(&[Normal(0), Normal(1), Normal(2), Gap, FContactNormal]),
                    reason: format!("row {k}: not a unit normal or not finite"),
                });
            }
            let s = radius[i] + radius[j];
            entry.1.push(Contact {
                i,
                j,
                n: normal,
                r: s * (1.0 + 0.5 * row.gap),
                f_normal: row.f_contact_normal,
                f_tangential: row.f_contact_tangential.abs(),
                state: Some(row.contact_state),
            });
        }
        Ok(ContactFrames { frames })
    }
}

/// The names of some columns, for messages: `nx, ny, nz`.
fn names(columns: &[InteractionColumn]) -> String {
    columns.iter().map(|c| c.name()).collect::<Vec<_>>().join(", ")
}

/// Statistics of one force-chain cluster.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainCluster {
    /// Particles in the cluster.
    pub size: usize,
    /// Largest distance between two members (unwrapped), units of a.
    pub length: f64,
    /// Principal-axis direction in the x-y plane, degrees in [0, 180).
    pub angle_deg: f64,
    /// Wraps the periodic x, y, z directions.
    pub wraps: [bool; 3],
}

/// Statistics of the contact network of one frame.
#[derive(Clone, Debug)]
pub struct NetworkStats {
    /// Contacts.
    pub contacts: usize,
    /// Contacts with a state above 3.
    pub contacts_unknown_state: usize,
    /// Z = 2 N_c / N.
    pub z: f64,
    /// Z over the non-rattlers.
    pub z_nonrattler: f64,
    /// Fraction of particles that are rattlers.
    pub rattler_fraction: f64,
    /// Fraction of contacts in states 2 or 3 (NaN without states or contacts).
    pub frictional_fraction: f64,
    /// Fraction of contacts in state 3.
    pub sliding_fraction: f64,
    /// Mean normal force, force unit of the run.
    pub f_mean: f64,
    /// Fabric tensor components xx, yy, zz, xy, xz, yz.
    pub fabric: [f64; 6],
    /// Fabric anisotropy in [0, 1].
    pub fabric_anisotropy: f64,
    /// Fabric principal direction in x-y, degrees in [0, 180).
    pub fabric_angle_deg: f64,
    /// Contacts above the strong-force threshold.
    pub strong_contacts: usize,
    /// The strong clusters.
    pub chains: Vec<ChainCluster>,
}

impl NetworkStats {
    /// True when a strong cluster wraps the gradient (y) direction.
    pub fn spans_gradient(&self) -> bool {
        self.chains.iter().any(|c| c.wraps[1])
    }
    /// Size of the largest strong cluster (0 without).
    pub fn largest_chain(&self) -> usize {
        self.chains.iter().map(|c| c.size).max().unwrap_or(0)
    }
    /// Size-weighted mean length of the strong clusters (NaN without).
    pub fn mean_chain_length(&self) -> f64 {
        let w: usize = self.chains.iter().map(|c| c.size).sum();
        self.chains.iter().map(|c| c.length * c.size as f64).sum::<f64>() / w as f64
    }
    /// Size-weighted mean orientation (nematic average of the angles), degrees in [0, 180),
    /// and its order parameter in [0, 1].
    pub fn mean_chain_angle(&self) -> (f64, f64) {
        let (mut c, mut s, mut w) = (0.0, 0.0, 0.0);
        for ch in &self.chains {
            let t = 2.0 * ch.angle_deg.to_radians();
            c += ch.size as f64 * t.cos();
            s += ch.size as f64 * t.sin();
            w += ch.size as f64;
        }
        ((0.5 * s.atan2(c)).to_degrees().rem_euclid(180.0), (c * c + s * s).sqrt() / w)
    }
}

/// Direction (degrees in [0, 180)) of the largest principal axis of a symmetric 2x2
/// matrix `[[xx, xy], [xy, yy]]`.
fn principal_angle(xx: f64, yy: f64, xy: f64) -> f64 {
    (0.5 * (2.0 * xy).atan2(xx - yy)).to_degrees().rem_euclid(180.0)
}

/// Network statistics of one frame of `n` particles (see the module documentation).
pub fn network_stats(
    n: usize,
    dim: Dim,
    edges: [f64; 3],
    le_offset: f64,
    contacts: &[Contact],
    strong_threshold: f64,
    has_state: bool,
) -> NetworkStats {
    let nc = contacts.len();
    let pairs: Vec<(usize, usize)> = contacts.iter().map(|c| (c.i, c.j)).collect();
    let frictional = contacts.iter().any(|c| c.state.is_some_and(|s| s == STATE_STICKING || s == STATE_SLIDING));
    let k = if frictional {
        FRICTIONAL_MIN_CONTACTS
    } else {
        match dim {
            Dim::Three => 4,
            Dim::Two => 3,
        }
    };
    let alive = non_rattlers(n, &pairs, k);
    let n_alive = alive.iter().filter(|a| **a).count();
    let c_alive = pairs.iter().filter(|(i, j)| alive[*i] && alive[*j]).count();
    let frac = |pred: &dyn Fn(u32) -> bool| {
        if !has_state || nc == 0 {
            f64::NAN
        } else {
            contacts.iter().filter(|c| c.state.is_some_and(pred)).count() as f64 / nc as f64
        }
    };
    let f_mean = contacts.iter().map(|c| c.f_normal).sum::<f64>() / nc as f64;
    let mut fab = [if nc > 0 { 0.0 } else { f64::NAN }; 6];
    for c in contacts {
        let v = c.n;
        for (slot, x) in fab.iter_mut().zip([v.x * v.x, v.y * v.y, v.z * v.z, v.x * v.y, v.x * v.z, v.y * v.z]) {
            *slot += x / nc as f64;
        }
    }
    let (third, scale) = match dim {
        Dim::Three => (1.0 / 3.0, 1.5),
        Dim::Two => (0.5, 2.0),
    };
    let dev = [fab[0] - third, fab[1] - third, if dim == Dim::Three { fab[2] - third } else { 0.0 }];
    let dd = dev.iter().map(|d| d * d).sum::<f64>() + 2.0 * (fab[3] * fab[3] + fab[4] * fab[4] + fab[5] * fab[5]);
    let anisotropy = if nc > 0 { (scale * dd).sqrt() } else { f64::NAN };

    // force chains
    let threshold = strong_threshold * f_mean;
    let strong: Vec<&Contact> = contacts.iter().filter(|c| nc > 0 && c.f_normal > threshold).collect();
    let strong_pairs: Vec<(usize, usize)> = strong.iter().map(|c| (c.i, c.j)).collect();
    let bonds: Vec<Bond> = strong.iter().map(|c| Bond { i: c.i, j: c.j, d: c.n * c.r }).collect();
    let mut member_of = vec![usize::MAX; n];
    let groups = clusters(n, &strong_pairs);
    for (g, nodes) in groups.iter().enumerate() {
        for &i in nodes {
            member_of[i] = g;
        }
    }
    let mut bonds_of: Vec<Vec<Bond>> = vec![Vec::new(); groups.len()];
    for b in bonds {
        bonds_of[member_of[b.i]].push(b);
    }
    let chains = groups
        .iter()
        .zip(&bonds_of)
        .map(|(nodes, bonds)| {
            let w = winding(nodes, bonds, edges, le_offset);
            let u = &w.unwrapped;
            let mut length: f64 = 0.0;
            for a in 0..u.len() {
                for b in a + 1..u.len() {
                    length = length.max((u[a] - u[b]).norm());
                }
            }
            let centre = u.iter().sum::<Vec3>() / u.len() as f64;
            let (mut xx, mut yy, mut xy) = (0.0, 0.0, 0.0);
            for p in u {
                let d = p - centre;
                xx += d.x * d.x;
                yy += d.y * d.y;
                xy += d.x * d.y;
            }
            ChainCluster { size: nodes.len(), length, angle_deg: principal_angle(xx, yy, xy), wraps: w.wraps }
        })
        .collect();
    NetworkStats {
        contacts: nc,
        contacts_unknown_state: contacts.iter().filter(|c| c.state.is_some_and(|s| s > STATE_SLIDING)).count(),
        z: 2.0 * nc as f64 / n as f64,
        z_nonrattler: if n_alive > 0 { 2.0 * c_alive as f64 / n_alive as f64 } else { 0.0 },
        rattler_fraction: (n - n_alive) as f64 / n as f64,
        frictional_fraction: frac(&|s| s == STATE_STICKING || s == STATE_SLIDING),
        sliding_fraction: frac(&|s| s == STATE_SLIDING),
        f_mean,
        fabric: fab,
        fabric_anisotropy: anisotropy,
        fabric_angle_deg: if nc > 0 { principal_angle(fab[0], fab[1], fab[3]) } else { f64::NAN },
        strong_contacts: strong.len(),
        chains,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use oobleck_formats::schema::InteractionRow;
    use oobleck_formats::UnitSystem;
    use oobleck_geometry::SimBox;

    fn contact(b: &SimBox, pos: &[Vec3], i: usize, j: usize, f: f64, state: u32) -> Contact {
        let d = b.separation(&pos[i], &pos[j]);
        Contact { i, j, n: d / d.norm(), r: d.norm(), f_normal: f, f_tangential: 0.0, state: Some(state) }
    }

    /// A ring of four spheres, each with two contacts: every sphere is a rattler when the
    /// contacts are frictionless (fewer than 4), none when they are frictional (at least 2).
    #[test]
    fn rattler_rule_follows_friction() {
        let b = SimBox::new_3d(30.0, 30.0, 30.0);
        let pos = vec![Vec3::new(10.0, 10.0, 10.0), Vec3::new(12.0, 10.0, 10.0), Vec3::new(12.0, 12.0, 10.0), Vec3::new(10.0, 12.0, 10.0)];
        for (state, rattlers) in [(STATE_FRICTIONLESS, 1.0), (STATE_STICKING, 0.0)] {
            let c: Vec<Contact> = (0..4).map(|i| contact(&b, &pos, i, (i + 1) % 4, 1.0, state)).collect();
            let st = network_stats(4, Dim::Three, [b.lx, b.ly, b.lz], 0.0, &c, 1.0, true);
            assert_eq!(st.rattler_fraction, rattlers, "state {state}");
        }
    }

    /// A hand-built 3D network: a regular octahedron (6 particles, each touching 4:
    /// 12 contacts, no rattler) plus a dimer (2 rattlers with 1 contact each) and an
    /// isolated particle; Z = 2 * 13 / 9, Z_nr = 2 * 12 / 6 = 4, rattlers 3/9.
    #[test]
    fn octahedron_with_rattlers() {
        let b = SimBox::new_3d(30.0, 30.0, 30.0);
        let s = 2f64.sqrt();
        let mut pos = vec![
            Vec3::new(10.0 + s, 10.0, 10.0),
            Vec3::new(10.0 - s, 10.0, 10.0),
            Vec3::new(10.0, 10.0 + s, 10.0),
            Vec3::new(10.0, 10.0 - s, 10.0),
            Vec3::new(10.0, 10.0, 10.0 + s),
            Vec3::new(10.0, 10.0, 10.0 - s),
        ];
        pos.extend([Vec3::new(20.0, 20.0, 20.0), Vec3::new(22.0, 20.0, 20.0), Vec3::new(5.0, 25.0, 5.0)]);
        let mut c = Vec::new();
        for i in 0..6 {
            for j in i + 1..6 {
                if (pos[i] - pos[j]).norm() < 2.1 {
                    c.push(contact(&b, &pos, i, j, 1.0, if i == 0 { STATE_SLIDING } else { STATE_STICKING }));
                }
            }
        }
        assert_eq!(c.len(), 12);
        c.push(contact(&b, &pos, 6, 7, 5.0, STATE_FRICTIONLESS));
        let st = network_stats(9, Dim::Three, [b.lx, b.ly, b.lz], 0.0, &c, 1.0, true);
        assert_eq!(st.contacts, 13);
        assert!((st.z - 26.0 / 9.0).abs() < 1e-12);
        assert!((st.z_nonrattler - 4.0).abs() < 1e-12);
        assert!((st.rattler_fraction - 3.0 / 9.0).abs() < 1e-12);
        assert!((st.frictional_fraction - 12.0 / 13.0).abs() < 1e-12);
        assert!((st.sliding_fraction - 4.0 / 13.0).abs() < 1e-12, "particle 0 has 4 sliding contacts");
        // <f> = 17/13: only the dimer is above it; one strong cluster of 2, length 2
        assert_eq!(st.strong_contacts, 1);
        assert_eq!(st.chains.len(), 1);
        assert_eq!(st.chains[0].size, 2);
        assert!((st.chains[0].length - 2.0).abs() < 1e-12);
        assert!(st.chains[0].angle_deg.abs() < 1e-9 || (st.chains[0].angle_deg - 180.0).abs() < 1e-9);
        assert!(!st.spans_gradient());
        // the octahedron's 12 edges plus one x bond: trace 1
        assert!((st.fabric[0] + st.fabric[1] + st.fabric[2] - 1.0).abs() < 1e-12);
    }

    /// Fabric: all contacts along one axis give anisotropy 1; the 6 contacts of a
    /// particle at the faces of a cube give 0. A 2D chain at 45 degrees has angle 45.
    #[test]
    fn fabric_anisotropy_limits() {
        let b = SimBox::new_3d(30.0, 30.0, 30.0);
        let pos = vec![Vec3::new(5.0, 5.0, 5.0), Vec3::new(7.0, 5.0, 5.0), Vec3::new(9.0, 5.0, 5.0)];
        let c = vec![contact(&b, &pos, 0, 1, 1.0, 1), contact(&b, &pos, 1, 2, 1.0, 1)];
        let st = network_stats(3, Dim::Three, [30.0; 3], 0.0, &c, 1.0, true);
        assert!((st.fabric_anisotropy - 1.0).abs() < 1e-12);
        let mut pos = vec![Vec3::new(10.0, 10.0, 10.0)];
        for d in [Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), Vec3::z(), -Vec3::z()] {
            pos.push(Vec3::new(10.0, 10.0, 10.0) + 2.0 * d);
        }
        let c: Vec<Contact> = (1..7).map(|j| contact(&b, &pos, 0, j, 1.0, 1)).collect();
        let st = network_stats(7, Dim::Three, [30.0; 3], 0.0, &c, 1.0, true);
        assert!(st.fabric_anisotropy.abs() < 1e-12);
        let b2 = SimBox::new_2d(30.0, 30.0, 2.0);
        let pos: Vec<Vec3> = (0..3).map(|k| Vec3::new(5.0 + 1.5 * k as f64, 5.0 + 1.5 * k as f64, 0.0)).collect();
        let c = vec![contact(&b2, &pos, 0, 1, 1.0, 1), contact(&b2, &pos, 1, 2, 1.0, 1)];
        let st = network_stats(3, Dim::Two, [30.0, 30.0, 2.0], 0.0, &c, 0.5, true);
        assert!((st.fabric_angle_deg - 45.0).abs() < 1e-9);
        assert!((st.fabric_anisotropy - 1.0).abs() < 1e-12);
        assert!((st.chains[0].angle_deg - 45.0).abs() < 1e-9);
        assert_eq!(st.chains[0].size, 3);
    }

    /// A strong chain through the Lees-Edwards shifted image spans the gradient
    /// direction; the same chain with one weak link does not; without states the
    /// fractions are NaN.
    #[test]
    fn strong_chain_spans_through_the_shifted_image() {
        let mut b = SimBox::new_2d(12.0, 8.0, 2.0);
        b.le_offset = 4.0;
        let pos: Vec<Vec3> = (0..4).map(|k| Vec3::new(2.0 + k as f64, 1.0 + 2.0 * k as f64, 0.0)).collect();
        let edges = [b.lx, b.ly, b.lz];
        let mut c: Vec<Contact> = [(0, 1), (1, 2), (2, 3), (3, 0)].iter().map(|&(i, j)| contact(&b, &pos, i, j, 2.0, 1)).collect();
        // weak side contacts to a fifth particle lower the mean below 2
        let mut all = pos.clone();
        all.push(Vec3::new(4.0, 2.0, 0.0));
        c.push(contact(&b, &all, 1, 4, 0.1, 1));
        let st = network_stats(5, Dim::Two, edges, b.le_offset, &c, 1.0, true);
        assert_eq!(st.strong_contacts, 4);
        assert!(st.spans_gradient());
        assert_eq!(st.largest_chain(), 4);
        c[3].f_normal = 0.2; // the closing contact becomes weak
        let st = network_stats(5, Dim::Two, edges, b.le_offset, &c, 1.0, true);
        assert!(!st.spans_gradient());
        for x in c.iter_mut() {
            x.state = None;
        }
        let st = network_stats(5, Dim::Two, edges, b.le_offset, &c, 1.0, false);
        assert!(st.frictional_fraction.is_nan() && st.sliding_fraction.is_nan());
    }

    fn table(states: [u32; 3]) -> Interactions {
        let gap = [-0.01, 0.2, -0.02];
        let pairs = [(0, 0, 1), (0, 1, 2), (1, 0, 2)];
        let rows = (0..3)
            .map(|k| InteractionRow {
                frame: pairs[k].0,
                strain: 0.1 * pairs[k].0 as f64,
                i: pairs[k].1,
                j: pairs[k].2,
                gap: gap[k],
                normal: [1.0, 0.0, 0.0],
                f_contact_normal: [1.0, 0.0, 2.0][k],
                contact_state: states[k],
                ..Default::default()
            })
            .collect();
        Interactions::from_rows("inter.parquet", rows, UnitSystem::Rate)
    }

    /// Rows in state 0 are no contacts, unknown states count as contacts (and are
    /// reported); a pair beyond the particles or a normal that is not a unit vector is an
    /// error naming the file and the columns.
    #[test]
    fn contact_states_and_bad_rows() {
        let radius = [1.0; 3];
        let cf = ContactFrames::from_interactions(&table([2, 0, 7]), &radius).unwrap();
        assert_eq!(cf.frames[&0].1.len(), 1);
        assert_eq!(cf.frames[&1].0, 0.1);
        assert_eq!(cf.frames[&1].1[0].state, Some(7));
        assert!((cf.frames[&0].1[0].r - 2.0 * (1.0 - 0.005)).abs() < 1e-12, "r = (a_i + a_j)(1 + gap / 2)");
        let st = network_stats(3, Dim::Three, [10.0; 3], 0.0, &cf.frames[&1].1, 1.0, true);
        assert_eq!(st.contacts_unknown_state, 1);
        assert_eq!(st.frictional_fraction, 0.0);
        let e = ContactFrames::from_interactions(&table([1, 1, 1]), &radius[..2]).unwrap_err().to_string();
        assert!(e.contains("inter.parquet") && e.contains("i, j") && e.contains("2 particles"), "{e}");
        let mut bad = table([1, 1, 1]);
        bad.rows[1].normal = [1.0, 1.0, 0.0];
        let e = ContactFrames::from_interactions(&bad, &radius).unwrap_err().to_string();
        assert!(e.contains("inter.parquet") && e.contains("nx, ny, nz") && e.contains("row 1"), "{e}");
    }
}
