//! Adaptation of the spring stiffnesses during the first `contact.adapt_strain` of a run:
//! after each series interval, kn (and kt) move so that the largest overlap (stretch) of
//! the interval stays near its target (`contact.overlap_target`, `contact.stretch_target`,
//! units of the smaller radius and of a).

use oobleck::integrate::Simulation;
use oobleck_scene::ContactScene;

/// Largest factor by which one adaptation changes a stiffness (up or down).
const ADAPT_FACTOR_MAX: f64 = 2.0;

/// Below this fraction of its target the largest overlap (stretch) makes the spring softer.
const ADAPT_SOFTEN_BELOW: f64 = 0.25;

/// Adapt kn (and kt) of `sim` after an interval whose largest overlap was `max_overlap`
/// and largest tangential stretch `max_stretch`: stiffen by `max/target` when above the
/// target, soften by a factor 2 when below [`ADAPT_SOFTEN_BELOW`] of it (softer springs cost
/// nothing less in this solver but add overlap, so they are softened only when far too
/// stiff), each change within a factor [`ADAPT_FACTOR_MAX`] and the result at most
/// [`oobleck_scene::STIFFNESS_MAX`].
pub(crate) fn adapt_stiffness(sim: &mut Simulation, contact: &ContactScene, max_overlap: f64, max_stretch: f64) {
    let rule = |k: f64, largest: f64, target: f64| {
        let f = largest / target;
        if largest <= 0.0 {
            k // no contact (or no frictional one) in the interval: nothing to adapt to
        } else if f > 1.0 {
            k * f.min(ADAPT_FACTOR_MAX)
        } else if f < ADAPT_SOFTEN_BELOW {
            k / ADAPT_FACTOR_MAX
        } else {
            k
        }
    };
    let (kn, kt) = sim.stiffness();
    let kn = rule(kn, max_overlap, contact.overlap_target).min(oobleck_scene::STIFFNESS_MAX);
    let kt = if kt > 0.0 { rule(kt, max_stretch, contact.stretch_target).min(oobleck_scene::STIFFNESS_MAX) } else { kt };
    sim.set_stiffness(kn, kt);
}
