//! Thermal annealing of soft spheres: molecular dynamics of the harmonic overlap
//! potential at a fixed kinetic temperature (velocity Verlet with isokinetic
//! velocity rescaling, Woodcock, Chem. Phys. Lett. 10, 257, 1971).
//!
//! Thermal motion lets a compressed, nearly jammed configuration rearrange into a
//! better-packed one: a configuration quenched from a better-equilibrated parent
//! jams at a higher fraction (Chaudhuri, Berthier & Sastry, PRL 104, 165701, 2010).
//! Unit masses and stiffness; temperature in units of `k a^2`, time of `sqrt(m/k)`.

use crate::contacts::Contacts;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Velocity-Verlet time step, units of sqrt(m/k) (a harmonic contact lasts ~2.2).
pub const ANNEAL_DT: f64 = 0.1;

/// Run `steps` MD steps at temperature `temperature` (units of k a^2), starting from
/// fresh random velocities drawn from `rng`.
pub(crate) fn anneal(
    simbox: &SimBox,
    contacts: &mut Contacts,
    x: &mut [Vec3],
    radii: &[f64],
    temperature: f64,
    steps: usize,
    rng: &mut ChaCha8Rng,
) {
    let n = x.len();
    let dims = if simbox.dim == Dim::Three { 3 } else { 2 };
    let mut v: Vec<Vec3> = (0..n)
        .map(|_| {
            let z = if dims == 3 { rng.random::<f64>() - 0.5 } else { 0.0 };
            Vec3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, z)
        })
        .collect();
    let target_v2 = temperature * (dims * n) as f64;
    rescale(&mut v, target_v2);
    let mut f = vec![Vec3::zeros(); n];
    if contacts.stale(x) {
        contacts.rebuild(simbox, x, radii);
    }
    contacts.forces(x, &mut f);
    let half = 0.5 * ANNEAL_DT;
    for _ in 0..steps {
        for ((xi, vi), fi) in x.iter_mut().zip(v.iter_mut()).zip(&f) {
            *vi += fi * half;
            *xi += *vi * ANNEAL_DT;
        }
        if contacts.stale(x) {
            contacts.rebuild(simbox, x, radii);
        }
        contacts.forces(x, &mut f);
        for (vi, fi) in v.iter_mut().zip(&f) {
            *vi += fi * half;
        }
        rescale(&mut v, target_v2);
    }
}

/// Remove the mean velocity and scale so that `sum v^2 = target_v2`.
fn rescale(v: &mut [Vec3], target_v2: f64) {
    let mean = v.iter().sum::<Vec3>() / v.len() as f64;
    let mut v2 = 0.0;
    for vi in v.iter_mut() {
        *vi -= mean;
        v2 += vi.norm_squared();
    }
    if v2 > 0.0 {
        let s = (target_v2 / v2).sqrt();
        v.iter_mut().for_each(|vi| *vi *= s);
    }
}
