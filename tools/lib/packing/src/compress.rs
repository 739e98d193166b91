//! Compression protocol: grow the radii from a low fraction to the target in small
//! stages, relaxing the harmonic overlap energy with FIRE at each stage; if the
//! final relaxation jams, anneal thermally and quench again.
//!
//! The box is fixed (already the final one); at stage k the radii are `lambda_k a_i`
//! with `lambda_k = (phi_k / phi)^(1/d)`, and `phi_{k+1} = min(phi, phi_k (1 + STAGE_GROWTH))`.
//! Intermediate stages stop once every relative overlap is below [`STAGE_OVERLAP`]
//! (or when they jam or exhaust [`MAX_STEPS_PER_STAGE`]; the final stage decides).
//! The final stage runs on radii inflated by `1 + FINAL_INFLATION` and stops when
//! every true gap `|r_ij| - a_i - a_j` is non-negative, i.e. when the inflated
//! overlaps fall below `FINAL_INFLATION (a_i + a_j)`: below the jamming fraction
//! this happens after finitely many steps (the inflated overlaps decay to zero),
//! and it leaves no true overlap.
//!
//! Close to jamming an athermal quench stalls (O'Hern et al., PRE 68, 011306, 2003).
//! Each failed quench is followed by a round of thermal annealing at the target
//! fraction ([`crate::anneal`]) and a new quench: configurations quenched from a
//! better-equilibrated parent jam at a higher fraction (Chaudhuri, Berthier &
//! Sastry, PRL 104, 165701, 2010).

use crate::anneal::anneal;
use crate::contacts::{Contacts, OverlapStats};
use crate::error::PackError;
use crate::fire::{Fire, FIRE_PARAMS};
use oobleck_geometry::neighbour::CellList;
use oobleck_geometry::Vec3;
use oobleck_geometry::{Dim, SimBox};
use rand_chacha::ChaCha8Rng;

/// Fraction at which the growth starts (3D volume fraction).
pub const START_PHI_3D: f64 = 0.30;
/// Fraction at which the growth starts (2D area fraction).
pub const START_PHI_2D: f64 = 0.45;
/// Relative growth of the fraction per stage.
pub const STAGE_GROWTH: f64 = 0.03;
/// Intermediate stages stop when every overlap is below this fraction of the contact distance.
pub const STAGE_OVERLAP: f64 = 1e-2;
/// Relative radius inflation used in the final stage (gives the true gaps a margin).
pub const FINAL_INFLATION: f64 = 1e-3;
/// Safety factor on the final threshold, so round-off cannot leave a true overlap.
const FINAL_THRESHOLD_SAFETY: f64 = 1.0 - 1e-6;
/// Verlet skin of the overlap pair list, units of a.
pub const VERLET_SKIN: f64 = 0.4;
/// FIRE steps allowed per intermediate stage before moving on to the next one.
pub const MAX_STEPS_PER_STAGE: usize = 5_000;
/// FIRE steps allowed per final quench before annealing.
pub const QUENCH_STEPS: usize = 2_000;
/// Annealing temperature, units of k a^2.
pub const ANNEAL_TEMPERATURE: f64 = 1e-3;
/// MD steps per annealing round.
pub const ANNEAL_STEPS: usize = 3_000;
/// Annealing rounds before the generator gives up.
pub const ANNEAL_ROUNDS: usize = 20;
/// Mean squared force per sphere (units of (k a)^2) below which the relaxation is
/// considered at a minimum: if overlaps remain there, the packing is jammed.
const JAMMED_FORCE2: f64 = 1e-26;

/// What the compression spent.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Effort {
    /// FIRE and MD steps in all stages.
    pub iterations: usize,
    /// Compression stages, including the final one.
    pub stages: usize,
    /// Annealing rounds.
    pub anneal_rounds: usize,
}

/// Compress `positions` (radii `radii`, box `simbox` at the target fraction `phi`) until
/// no true overlap remains. Positions are returned wrapped into the box.
///
/// Internally the spheres are renumbered in cell order of their initial positions so
/// that neighbours sit close in memory (the spheres move by a few radii at most); the
/// caller's order is restored on return.
pub(crate) fn compress(
    simbox: &SimBox,
    positions: &mut [Vec3],
    radii: &[f64],
    phi: f64,
    rng: &mut ChaCha8Rng,
) -> Result<Effort, PackError> {
    let a_max = radii.iter().copied().fold(0.0, f64::max);
    let mut cells = CellList::new(simbox, 2.0 * a_max);
    cells.rebuild(simbox, positions);
    let order: Vec<usize> = cells.cell_order().iter().map(|&i| i as usize).collect();
    drop(cells);
    let mut x: Vec<Vec3> = order.iter().map(|&i| positions[i]).collect();
    let a: Vec<f64> = order.iter().map(|&i| radii[i]).collect();
    let effort = compress_in_order(simbox, &mut x, &a, phi, rng)?;
    for (k, &i) in order.iter().enumerate() {
        positions[i] = x[k];
    }
    Ok(effort)
}

fn compress_in_order(simbox: &SimBox, positions: &mut [Vec3], radii: &[f64], phi: f64, rng: &mut ChaCha8Rng) -> Result<Effort, PackError> {
    let (start, d) = match simbox.dim {
        Dim::Three => (START_PHI_3D, 3.0),
        Dim::Two => (START_PHI_2D, 2.0),
    };
    let mut effort = Effort::default();
    let mut contacts = Contacts::new(VERLET_SKIN);
    let mut fire = Fire::new(positions.len(), FIRE_PARAMS);
    let mut stage_radii = vec![0.0; radii.len()];
    let mut phi_k = phi.min(start);
    while phi_k < phi {
        let scale = (phi_k / phi).powf(1.0 / d);
        for (s, a) in stage_radii.iter_mut().zip(radii) {
            *s = a * scale;
        }
        contacts.set_radii(&stage_radii);
        if contacts.stale(positions) {
            contacts.rebuild(simbox, positions, &stage_radii);
        }
        fire.reset();
        effort.stages += 1;
        // an intermediate stage that jams or runs out of steps is not fatal: the final
        // stage anneals and decides
        let outcome = relax(simbox, &mut contacts, &mut fire, positions, &stage_radii, STAGE_OVERLAP, MAX_STEPS_PER_STAGE);
        effort.iterations += outcome.steps;
        phi_k = (phi_k * (1.0 + STAGE_GROWTH)).min(phi);
    }
    // final stage: inflated radii, quench; anneal and re-quench while jammed
    for (s, a) in stage_radii.iter_mut().zip(radii) {
        *s = a * (1.0 + FINAL_INFLATION);
    }
    let threshold = FINAL_INFLATION / (1.0 + FINAL_INFLATION) * FINAL_THRESHOLD_SAFETY;
    contacts.set_radii(&stage_radii);
    if contacts.stale(positions) {
        contacts.rebuild(simbox, positions, &stage_radii);
    }
    effort.stages += 1;
    let mut round = 0;
    loop {
        fire.reset();
        let outcome = relax(simbox, &mut contacts, &mut fire, positions, &stage_radii, threshold, QUENCH_STEPS);
        effort.iterations += outcome.steps;
        if outcome.converged {
            break;
        }
        if round == ANNEAL_ROUNDS {
            return Err(PackError::NotConverged { phi, iterations: effort.iterations, max_overlap: outcome.stats.max_overlap });
        }
        round += 1;
        anneal(simbox, &mut contacts, positions, &stage_radii, ANNEAL_TEMPERATURE, ANNEAL_STEPS, rng);
        effort.iterations += ANNEAL_STEPS;
    }
    effort.anneal_rounds = round;
    for r in positions.iter_mut() {
        simbox.wrap(r);
    }
    Ok(effort)
}

struct Relaxed {
    converged: bool,
    steps: usize,
    stats: OverlapStats,
}

/// FIRE until every relative overlap is at most `threshold`, `max_steps` are spent, or
/// the forces vanish with overlaps left (jammed).
fn relax(
    simbox: &SimBox,
    contacts: &mut Contacts,
    fire: &mut Fire,
    x: &mut [Vec3],
    radii: &[f64],
    threshold: f64,
    max_steps: usize,
) -> Relaxed {
    let mut forces = vec![Vec3::zeros(); x.len()];
    let mut steps = 0;
    loop {
        if contacts.stale(x) {
            contacts.rebuild(simbox, x, radii);
        }
        let stats = contacts.forces(x, &mut forces);
        if stats.max_rel_overlap <= threshold {
            return Relaxed { converged: true, steps, stats };
        }
        let f2: f64 = forces.iter().map(|f| f.norm_squared()).sum();
        if steps >= max_steps || f2 < JAMMED_FORCE2 * x.len() as f64 {
            return Relaxed { converged: false, steps, stats };
        }
        fire.step(x, &forces);
        steps += 1;
    }
}
