//! Adaptation of the spring stiffnesses during the first `contact.adapt_strain` of a run:
//! after each series interval, kn (and kt) move so that the largest overlap (stretch) of
//! the interval stays near its target (`contact.overlap_target`, `contact.stretch_target`,
//! units of the smaller radius and of a). A spring at the ceiling
//! [`oobleck_scene::STIFFNESS_MAX`] whose interval still ends above its target stops the
//! run ([`StiffnessCeiling`]): no allowed stiffness holds the contacts, and going on would
//! take ever smaller steps with the overlaps still growing.

use oobleck::integrate::Simulation;
use oobleck_scene::ContactScene;

/// Largest factor by which one adaptation changes a stiffness (up or down).
const ADAPT_FACTOR_MAX: f64 = 2.0;

/// Below this fraction of its target the largest overlap (stretch) makes the spring softer.
const ADAPT_SOFTEN_BELOW: f64 = 0.25;

/// The spring of a [`StiffnessCeiling`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AdaptedSpring {
    /// The normal spring, `contact.kn`, held to `contact.overlap_target`.
    Normal,
    /// The tangential spring, `friction.kt`, held to `contact.stretch_target`.
    Tangential,
}

impl AdaptedSpring {
    /// The scene field of the spring.
    pub fn field(self) -> &'static str {
        match self {
            AdaptedSpring::Normal => "contact.kn",
            AdaptedSpring::Tangential => "friction.kt",
        }
    }

    /// The scene field of its target.
    pub fn target_field(self) -> &'static str {
        match self {
            AdaptedSpring::Normal => "contact.overlap_target",
            AdaptedSpring::Tangential => "contact.stretch_target",
        }
    }

    /// What the target bounds.
    pub fn measure(self) -> &'static str {
        match self {
            AdaptedSpring::Normal => "overlap",
            AdaptedSpring::Tangential => "tangential stretch",
        }
    }
}

/// A spring the adaptation would stiffen beyond [`oobleck_scene::STIFFNESS_MAX`]: the
/// largest overlap (stretch) of the interval is still above its target with the spring at
/// the ceiling.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffnessCeiling {
    /// The spring at its ceiling.
    pub spring: AdaptedSpring,
    /// Its stiffness, at the ceiling, force per a.
    pub stiffness: f64,
    /// The largest overlap (stretch) of the interval, units of a.
    pub largest: f64,
    /// Its target, units of a.
    pub target: f64,
}

impl std::fmt::Display for StiffnessCeiling {
    fn fmt(&self, out: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (spring, target) = (self.spring.field(), self.spring.target_field());
        write!(
            out,
            "{spring} is at its ceiling ({:.3e}) and the largest {} of the last series interval, {:.3e} a, is still above {target} = {:e}: \
             no allowed stiffness holds the contacts (a packing pressed beyond jamming, or a stress too high for it); lower the imposed stress or rate, \
             or raise {target}",
            self.stiffness,
            self.spring.measure(),
            self.largest,
            self.target
        )
    }
}

/// Adapt kn (and kt) of `sim` after an interval whose largest overlap was `max_overlap`
/// and largest tangential stretch `max_stretch`: stiffen by `max/target` when above the
/// target, soften by a factor 2 when below [`ADAPT_SOFTEN_BELOW`] of it (softer springs cost
/// nothing less in this solver but add overlap, so they are softened only when far too
/// stiff), each change within a factor [`ADAPT_FACTOR_MAX`] and the result at most
/// [`oobleck_scene::STIFFNESS_MAX`]; an error, and no change, when a spring already at the
/// ceiling would have to stiffen.
pub(crate) fn adapt_stiffness(
    sim: &mut Simulation,
    contact: &ContactScene,
    max_overlap: f64,
    max_stretch: f64,
) -> Result<(), StiffnessCeiling> {
    let (kn, kt) = sim.stiffness();
    let adapt = |spring, k, largest, target| adapted(k, largest, target).ok_or(StiffnessCeiling { spring, stiffness: k, largest, target });
    let kn = adapt(AdaptedSpring::Normal, kn, max_overlap, contact.overlap_target)?;
    let kt = if kt > 0.0 { adapt(AdaptedSpring::Tangential, kt, max_stretch, contact.stretch_target)? } else { kt };
    sim.set_stiffness(kn, kt);
    Ok(())
}

/// The stiffness after an interval whose largest overlap (stretch) was `largest` against
/// `target`, from `k`; `None` when `k` is at the ceiling and would have to stiffen.
fn adapted(k: f64, largest: f64, target: f64) -> Option<f64> {
    let f = largest / target;
    let next = if largest <= 0.0 {
        k // no contact (or no frictional one) in the interval: nothing to adapt to
    } else if f > 1.0 {
        if k >= oobleck_scene::STIFFNESS_MAX {
            return None;
        }
        k * f.min(ADAPT_FACTOR_MAX)
    } else if f < ADAPT_SOFTEN_BELOW {
        k / ADAPT_FACTOR_MAX
    } else {
        k
    };
    Some(next.min(oobleck_scene::STIFFNESS_MAX))
}

#[cfg(test)]
mod tests {
    use super::*;
    use oobleck_scene::STIFFNESS_MAX;

    #[test]
    fn the_rule_stiffens_by_the_excess_within_its_factor_and_softens_far_below() {
        // (binary fractions: the ratios are exact) above the target by 1.5: stiffer by 1.5;
        // by 10: by the factor's limit 2
        assert_eq!(adapted(1000.0, 0.375, 0.25), Some(1500.0));
        assert_eq!(adapted(1000.0, 2.5, 0.25), Some(2000.0));
        // between a quarter of the target and the target: unchanged; below: softer by 2
        assert_eq!(adapted(1000.0, 0.125, 0.25), Some(1000.0));
        assert_eq!(adapted(1000.0, 0.03125, 0.25), Some(500.0));
        // no contact in the interval: unchanged
        assert_eq!(adapted(1000.0, 0.0, 0.25), Some(1000.0));
    }

    #[test]
    fn a_spring_at_the_ceiling_that_would_stiffen_is_an_error_and_the_ceiling_caps_the_rest() {
        // one step below the ceiling: capped at it
        assert_eq!(adapted(0.75 * STIFFNESS_MAX, 0.1, 0.05), Some(STIFFNESS_MAX));
        // at the ceiling and above the target: no stiffness holds the contacts
        assert_eq!(adapted(STIFFNESS_MAX, 0.051, 0.05), None);
        // at the ceiling and within the target, or softening: allowed
        assert_eq!(adapted(STIFFNESS_MAX, 0.05, 0.05), Some(STIFFNESS_MAX));
        assert_eq!(adapted(STIFFNESS_MAX, 0.001, 0.05), Some(STIFFNESS_MAX / 2.0));
    }
}
